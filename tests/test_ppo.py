"""ASK-RL's PPO: GAE analytically, learning a toy ask problem, determinism, checkpoints."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest
import torch
from pact_drake.reasoning.ask_env import synthetic_contexts
from pact_drake.reasoning.ask_features import FEATURE_DIM, FEATURE_INDEX
from pact_drake.reasoning.policies import AskRLPolicy, PolicyCheckpointError, PPOConfig
from pact_drake.reasoning.policies.ask_rl import RunningMeanStd, compute_gae
from pact_drake.reasoning.policies.rewards import ask_reward

COSTS = SimpleNamespace(c_ask=0.3, c_err=1.0)


pytestmark = pytest.mark.usefixtures("one_torch_thread")


def test_gae_matches_hand_computation():
    r = torch.tensor([1.0, -1.0, 0.7, 1.0])
    v = torch.tensor([0.5, 0.2, -0.1, 0.3])
    d = torch.tensor([0.0, 1.0, 0.0, 1.0])  # two episodes of two steps
    gamma, lam = 0.9, 0.8
    adv, ret = compute_gae(r, v, d, gamma, lam)
    d1 = -1.0 - 0.2  # terminal: no bootstrap
    d0 = 1.0 + gamma * 0.2 - 0.5
    d3 = 1.0 - 0.3
    d2 = 0.7 + gamma * 0.3 - (-0.1)
    expected = torch.tensor([d0 + gamma * lam * d1, d1, d2 + gamma * lam * d3, d3])
    torch.testing.assert_close(adv, expected)
    torch.testing.assert_close(ret, expected + v)


def test_gae_limits():
    r = torch.tensor([1.0, 2.0, 3.0])
    v = torch.tensor([0.1, 0.2, 0.3])
    d = torch.tensor([0.0, 0.0, 1.0])
    adv0, _ = compute_gae(r, v, d, gamma=0.0, lam=0.95)
    torch.testing.assert_close(adv0, r - v)  # gamma = 0: one-step advantage
    adv1, ret1 = compute_gae(r, v, d, gamma=0.5, lam=1.0)  # lambda = 1: Monte Carlo return
    torch.testing.assert_close(ret1, torch.tensor([1 + 0.5 * 2 + 0.25 * 3, 2 + 0.5 * 3, 3.0]))
    with pytest.raises(ValueError, match="episode"):
        compute_gae(r, v, torch.zeros(3), 0.9, 0.9)


def test_running_mean_std_matches_numpy():
    rng = np.random.default_rng(0)
    data = rng.normal(2.0, 3.0, size=(50, 4))
    rms = RunningMeanStd(4)
    for chunk in np.array_split(data, 7):
        rms.update(chunk)
    np.testing.assert_allclose(rms.mean, data.mean(0))
    np.testing.assert_allclose(rms.var, data.var(0))


def _toy(seed: int, n: int) -> tuple[np.ndarray, np.ndarray]:
    """Feature 0 ~ N(0, 1) decides the need; three noise features; the rest constant."""
    rng = np.random.default_rng(seed)
    x = np.zeros((n, FEATURE_DIM), np.float32)
    x[:, :4] = rng.normal(size=(n, 4))
    x[:, 4] = 1.0
    return x, x[:, 0] > 0


def _greedy_accuracy(policy: AskRLPolicy, x: np.ndarray, y: np.ndarray) -> float:
    explore, policy.explore = policy.explore, False
    acc = float(np.mean([policy.decide_features(f).ask == n for f, n in zip(x, y, strict=True)]))
    policy.explore = explore
    return acc


def test_ppo_learns_toy_ask_problem():
    """Ask iff feature 0 > 0 is optimal (P(needed) is 0 or 1 on each side of 0).
    PPO's own rule: sampled actions (explore=True) on each day's trajectory."""
    policy = AskRLPolicy("intent", 0, COSTS, ppo_config=PPOConfig(explore=True, gamma=0.5))
    x, y = _toy(0, 80 * 12)
    x_test, y_test = _toy(1, 400)
    before = _greedy_accuracy(policy, x_test, y_test)
    stats = {}
    for day in range(80):
        for f, needed in zip(
            x[day * 12 : (day + 1) * 12], y[day * 12 : (day + 1) * 12], strict=True
        ):
            decision = policy.decide_features(f)
            policy.record_features(f, decision.ask, ask_reward(decision.ask, needed, COSTS.c_ask))
        stats = policy.end_of_day(day)
    after = _greedy_accuracy(policy, x_test, y_test)
    assert after > 0.9, f"greedy accuracy {after:.3f} (before training {before:.3f})"
    for key in (
        "policy_loss",
        "value_loss",
        "entropy",
        "approx_kl",
        "clipfrac",
        "explained_variance",
        "mean_reward",
        "ask_rate",
        "n_transitions",
    ):
        assert key in stats and np.isfinite(stats[key]), key
    assert stats["n_transitions"] == 12


def _run_days(seed: int, days: int = 3) -> tuple[list[bool], dict[str, float], dict]:
    policy = AskRLPolicy("task", seed, COSTS)
    data = synthetic_contexts(5, days * 12, stage="task")
    asks, stats = [], {}
    for day in range(days):
        for ctx, needed in data[day * 12 : (day + 1) * 12]:
            decision = policy.decide(ctx)
            asks.append(decision.ask)
            policy.record(ctx, decision, decision.ask, needed)
        stats = policy.end_of_day(day)
    return asks, stats, policy.state_dict()


def test_same_seed_same_decisions_and_updates():
    a1, s1, st1 = _run_days(3)
    a2, s2, st2 = _run_days(3)
    assert a1 == a2
    assert s1 == s2
    for k, v in st1["learner"]["agent"].items():
        assert torch.equal(v, st2["learner"]["agent"][k]), k
    _, _, st3 = _run_days(4)  # control: another seed, another network
    assert any(not torch.equal(v, st3["learner"]["agent"][k])
               for k, v in st1["learner"]["agent"].items())


def test_checkpoint_roundtrip_and_refusal(tmp_path):
    from pact_drake.reasoning.policies import load_policy_state, save_policy_state

    _, _, state = _run_days(3)
    policy = AskRLPolicy("task", 99, COSTS)
    policy.load_state_dict(state)
    ctx, _ = synthetic_contexts(8, 1, stage="task")[0]
    clone = AskRLPolicy("task", 3, COSTS)
    clone.load_state_dict(state)
    assert policy.decide(ctx) == clone.decide(ctx)  # same weights, same generator state

    save_policy_state(clone, tmp_path / "rl.pt")
    fresh = AskRLPolicy("task", 0, COSTS)
    load_policy_state(fresh, tmp_path / "rl.pt")
    assert fresh.decide(ctx) == policy.decide(ctx)

    wide = AskRLPolicy("task", 0, COSTS, ppo_config=PPOConfig(hidden=16))
    with pytest.raises(PolicyCheckpointError, match="shape"):
        wide.load_state_dict(state)
    with pytest.raises(PolicyCheckpointError, match="stage"):
        AskRLPolicy("intent", 0, COSTS).load_state_dict(state)
    with pytest.raises(PolicyCheckpointError, match="version"):
        AskRLPolicy("task", 0, COSTS).load_state_dict({**state, "version": 0})
    with pytest.raises(PolicyCheckpointError, match="kind"):
        AskRLPolicy("task", 0, COSTS).load_state_dict({**state, "kind": "ask_sft"})
    (tmp_path / "junk.pt").write_bytes(b"not a checkpoint")
    with pytest.raises(PolicyCheckpointError, match="junk.pt"):
        load_policy_state(fresh, tmp_path / "junk.pt")


def test_budget_refusal_rewards_the_skip_that_happened():
    policy = AskRLPolicy("intent", 0, COSTS)
    ctx, _ = synthetic_contexts(0, 1, stage="intent")[0]
    decision = policy.decide(ctx)
    forced = type(decision)(ask=True, probability=decision.probability, info=decision.info)
    policy.record(ctx, forced, asked=False, needed=True)
    assert policy.learner.buffer[0][1] == 0  # a refused question is not an Ask sample
    assert policy.learner.buffer[0][4] == -1.0  # the reward of the skip that happened
    assert policy.replay[-1][1] is True  # the label still teaches the replay


def test_greedy_rl_defaults_then_learns_by_replay():
    """Greedy ASK-RL: the uncertainty default before any update (no coin flip), then
    the full-information replay over all days learns the toy rule without exploring."""
    policy = AskRLPolicy("intent", 0, COSTS)
    assert not policy.explore
    d = policy.decide_features(np.zeros(FEATURE_DIM, np.float32))
    assert d.info["fallback"] and not d.info["explore"]
    x, y = _toy(0, 20 * 12)
    x_test, y_test = _toy(1, 400)
    for day in range(20):
        for f, needed in zip(x[day * 12:(day + 1) * 12], y[day * 12:(day + 1) * 12],
                             strict=True):
            decision = policy.decide_features(f)
            policy.record_features(f, decision.ask, ask_reward(decision.ask, needed,
                                                              COSTS.c_ask))
            policy.replay.append((f, bool(needed)))
        stats = policy.end_of_day(day)
    assert stats["replay_n"] == 240.0
    assert not policy.decide_features(x_test[0]).info["fallback"]
    assert _greedy_accuracy(policy, x_test, y_test) > 0.9


def test_standardizing_never_amplifies_and_hides_a_feature_that_never_varied():
    """Analytic: (x - mean) / sqrt(max(var, floor)); a feature with zero variance so far is 0."""
    rms = RunningMeanStd(3)
    rms.update(np.array([[0.0, 1.0, 5.0], [0.0, 3.0, 5.0], [0.0, 2.0, 5.0]]))
    x = np.array([0.1, 2.5, 9.0])
    z = rms.normalize(x, clip=10.0, var_floor=1.0)
    # column 1 varies (var 2/3 < floor 1): centred, not amplified; columns 0 and 2 never varied
    np.testing.assert_allclose(z, [0.0, 0.5, 0.0], atol=1e-6)
    z0 = rms.normalize(x, clip=10.0, var_floor=0.0)
    np.testing.assert_allclose(z0, [0.0, 0.5 / np.sqrt(2.0 / 3.0), 0.0], atol=1e-4)
    fresh = RunningMeanStd(3)  # no statistics yet: the identity
    np.testing.assert_allclose(fresh.normalize(x, clip=10.0, var_floor=1.0), x, atol=1e-6)
    rms.update(np.array([[1.0, 2.0, 5.0]]))  # control: once it has varied, column 0 counts
    assert rms.normalize(x, clip=10.0, var_floor=0.0)[0] != 0.0


def _task_day(rng: np.random.Generator, with_history: bool) -> np.ndarray:
    """Twelve task-stage feature vectors; day 0 has no history, later days do."""
    i = FEATURE_INDEX
    x = np.zeros((12, FEATURE_DIM), np.float32)
    x[:, i["stage_task"]] = x[:, i["budget_frac"]] = 1.0
    x[:, i["top_score"]] = rng.uniform(0.5, 0.9, 12)
    x[:, i["margin"]] = rng.uniform(0.2, 0.7, 12)
    x[:, i["score_entropy"]] = rng.uniform(0.3, 0.8, 12)
    if with_history:
        x[:, i["day_scaled"]] = 0.1
        x[:, i["hist_n_retrieved"]] = 5.0
        x[:, i["hist_ask_frac"]] = 1.0
        x[:, i["hist_max_score"]] = rng.uniform(0.4, 0.8, 12)
        x[:, i["hist_agreement"]] = rng.uniform(0.0, 1.0, 12)
    return x


@pytest.mark.parametrize("needed", [True, False])
def test_one_day_of_labels_carries_to_a_day_with_history(needed):
    """Day 0 has no history, so its history features never vary; on day 1 they jump.
    After one day of identical labels the greedy policy keeps that lesson on day 1 (the
    features the networks never saw move are hidden, and the replay moves the policy),
    whichever the lesson: ask when every question was needed, skip when none was."""
    for seed in range(5):
        rng = np.random.default_rng(seed)
        policy = AskRLPolicy("task", seed, COSTS)
        day0, day1 = _task_day(rng, False), _task_day(rng, True)
        moved = (day0.std(0) == 0) & (day1 != day0[0]).any(0)
        assert moved.any()  # the premise: features constant on day 0 move on day 1
        for f in day0:
            decision = policy.decide_features(f)
            policy.record_features(f, decision.ask, ask_reward(decision.ask, needed, COSTS.c_ask))
            policy.replay.append((f, needed))
        policy.end_of_day(0)
        asks = [policy.decide_features(f).ask for f in day1]
        assert asks == [needed] * 12, f"seed {seed}: day-1 asks {asks}"
