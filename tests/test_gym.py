"""AskEnv registered with Gymnasium (``pact_drake/Ask-v0``) and trained by stable-baselines3."""

from __future__ import annotations

import subprocess
import sys
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from pact_drake.reasoning.ask_env import ENV_ID, AskEnv, SyntheticConfig, need_probability
from pact_drake.reasoning.policies.rewards import ask_reward, optimal_ask_threshold


def test_make_builds_the_registered_env():
    env = gym.make(ENV_ID, seed=2, n=90, c_ask=0.4, episode_length=6)
    inner = env.unwrapped
    assert isinstance(inner, AskEnv)
    assert (len(inner.needed), inner.c_ask, inner.episode_length) == (90, 0.4, 6)
    np.testing.assert_array_equal(inner.features, AskEnv.synthetic(2, 90).features)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(inner, skip_render_check=True)
    obs, _ = env.reset(seed=5)
    steps, terminated = 0, False
    while not terminated:
        obs, reward, terminated, truncated, info = env.step(1)
        assert reward == pytest.approx(ask_reward(True, info["needed"], 0.4))
        steps += 1
    assert steps == 6


def test_make_takes_recorded_decisions():
    base = AskEnv.synthetic(0, 20)
    decisions = list(zip(base.features, base.needed, strict=True))
    env = gym.make(ENV_ID, decisions=decisions, episode_length=4)
    np.testing.assert_array_equal(env.unwrapped.features, base.features)
    a, _ = env.reset(seed=1)
    b, _ = gym.make(ENV_ID, decisions=decisions, episode_length=4).reset(seed=1)
    np.testing.assert_array_equal(a, b)


def test_make_with_the_module_prefix_in_a_fresh_process():
    code = ("import gymnasium as gym; "
            "env = gym.make('pact_drake.reasoning.ask_env:pact_drake/Ask-v0'); "
            "print(type(env.unwrapped).__name__, env.observation_space.shape)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=120, check=True).stdout
    assert out.startswith("AskEnv (")


@pytest.mark.slow
def test_stable_baselines3_ppo_learns_the_registered_env(tmp_path):
    sb3 = pytest.importorskip("stable_baselines3", reason="the 'rl' extra (stable-baselines3)")
    import torch

    threads = torch.get_num_threads()
    torch.set_num_threads(1)  # restored below: later tests see the process as it was
    try:
        _train_and_check(sb3, tmp_path)
    finally:
        torch.set_num_threads(threads)


def _train_and_check(sb3, log_dir) -> None:
    env = gym.make(ENV_ID, seed=0, n=600, c_ask=0.3)
    # a contextual bandit in episodes: no credit to assign across decisions (gamma 0)
    model = sb3.PPO("MlpPolicy", env, seed=0, n_steps=240, batch_size=60, gamma=0.0,
                    gae_lambda=0.0, learning_rate=1e-3, device="cpu", verbose=0)
    # SB3's default logger leaves an empty SB3-<date> folder in the system's temp dir.
    from stable_baselines3.common.logger import configure

    model.set_logger(configure(str(log_dir), []))
    held_out = AskEnv.synthetic(seed=1, n=600)  # decisions PPO never saw

    def mean_reward(actions) -> float:
        return float(np.mean([ask_reward(bool(a), bool(n), 0.3)
                              for a, n in zip(actions, held_out.needed, strict=True)]))

    before = mean_reward(model.predict(held_out.features, deterministic=True)[0])
    model.learn(total_timesteps=4800)
    actions = model.predict(held_out.features, deterministic=True)[0]
    after = mean_reward(actions)
    never, always = mean_reward(np.zeros(600)), mean_reward(np.ones(600))
    cfg = SyntheticConfig()
    bayes = mean_reward([need_probability(f, cfg) > optimal_ask_threshold(0.3)
                         for f in held_out.features])
    # learned to ask where asking pays: better than either constant policy and than
    # where it started, within reach of the generator's Bayes-optimal rule
    assert after > max(never, always, before) + 0.05, (before, after, never, always, bayes)
    assert after > bayes - 0.15, (after, bayes)
    assert 0.05 < float(np.mean(actions)) < 0.6
