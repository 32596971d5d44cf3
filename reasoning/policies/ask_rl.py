"""ASK-RL: a PPO actor-critic over ask features, updated at the end of each day.

Read top to bottom like CleanRL's ``ppo.py``: every hyperparameter lives in
:class:`PPOConfig`, :func:`compute_gae` is the advantage estimate, and
:meth:`PPOLearner.update` is the clipped-objective loop written out, returning
every number it computes.

The robot holds one instance per stage (intent, task). A decision is one
transition: observation = :func:`~reasoning.ask_features.ask_features`,
action 1 = Ask / 0 = NoAsk, reward = the paper's table
(:func:`~reasoning.policies.rewards.ask_reward`) computed from the judged
``needed`` label and the question actually asked. A day's transitions form one
episode (the last one is terminal); :meth:`AskRLPolicy.end_of_day` runs PPO
on it and clears the buffer.

Decision-time choice: greedy (P(ask) > 0.5) by default, as at evaluation;
with ``PPOConfig.explore`` (or ``policy.explore = True`` on one instance) the
action is *sampled* with the policy's own seeded ``torch.Generator`` and
``info["explore"]`` records it. Before its first update the policy decides by
the uncertainty default (:mod:`reasoning.policies._default`), not a coin flip.

Learning across days: besides the PPO step on the day's trajectory, every
judged decision of every day so far is replayed (``replay_epochs`` passes, and
at least ``replay_min_steps`` gradient steps, so that the first days' few
decisions move the policy): the judged ``needed`` label gives the reward of
*both* actions, so the actor maximises the exact expected reward
E_{a~pi}[r(a)] = p r(Ask) + (1 - p) r(NoAsk) of the paper's table, the question
cost c_ask included (asking where the question cannot change A_t costs c_ask,
skipping a needed one costs 1).
"Needed" is whether a question could change A_t
(:func:`~reasoning.ask_policy.question_needed`, rule ``assistance``): at the
intent stage the kept intents were wrong and no task question's answer set A_t
to 1 afterwards; at the task stage the tasks kept before asking would not have
scored A_t = 1 (the judge's task label passes a right but incomplete set).
The budget is enforced outside the policy; when the policy wanted to ask but
the budget refused, the transition is the skip that actually happened (a
refused question is never an Ask sample).

Features are standardized with the running statistics of earlier days, never
amplified (variance floor ``obs_var_floor``), and a feature that has not varied
yet reads 0: on day 0 there is no history, and a network that never saw the
history features move would read their first values as noise.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any

import numpy as np
import torch
from pact_drake.reasoning.ask_features import FEATURE_DIM, ask_features, check_features
from pact_drake.reasoning.ask_policy import AskContext, AskDecision, AskPolicy
from pact_drake.reasoning.optimizer import ForeachAdam
from pact_drake.reasoning.policies._common import (
    PolicyCheckpointError,
    check_costs,
    check_header,
    check_stage,
    load_module_state,
    policy_seed,
)
from pact_drake.reasoning.policies._default import default_ask, paced
from pact_drake.reasoning.policies._mlp import as_batch, make_mlp
from pact_drake.reasoning.policies._pacing import BudgetPacer
from pact_drake.reasoning.policies.rewards import ask_reward
from torch import nn


@dataclass
class PPOConfig:
    """Every PPO hyperparameter of ASK-RL."""

    hidden: int = 64  # width of each hidden layer (actor and critic)
    n_hidden: int = 2  # hidden layers per network
    learning_rate: float = 1e-3  # Adam step size
    adam_eps: float = 1e-5
    gamma: float = 0.9  # discount inside a day's trajectory (decisions couple via the budget)
    gae_lambda: float = 0.95  # GAE lambda
    update_epochs: int = 8  # passes over the day's transitions per update
    num_minibatches: int = 2  # minibatches per epoch (fewer if the day is short)
    norm_adv: bool = True  # normalize advantages per minibatch
    clip_coef: float = 0.2  # PPO ratio clip
    clip_vloss: bool = True  # clip the value loss around the old values
    ent_coef: float = 0.01  # entropy bonus
    vf_coef: float = 0.5  # value-loss weight
    max_grad_norm: float = 0.5  # global gradient-norm clip
    target_kl: float | None = None  # stop the epoch loop early above this KL
    explore: bool = False  # True: sample actions (recorded); False: greedy P(ask) > 0.5
    replay_epochs: int = 30  # day-end passes of the full-information replay over all days
    replay_min_steps: int = 100  # at least this many replay steps a day, so few decisions move it
    replay_batch: int = 128  # minibatch of the replay
    norm_obs: bool = True  # standardize features with running statistics (updated at day end)
    obs_clip: float = 10.0  # clip standardized features to +-obs_clip
    obs_var_floor: float = 1.0  # standardize by at least this variance: never amplify a feature


def compute_gae(
    rewards: torch.Tensor, values: torch.Tensor, dones: torch.Tensor, gamma: float, lam: float
) -> tuple[torch.Tensor, torch.Tensor]:
    """Generalized advantage estimates and returns of one batch of transitions.

    ``dones[t] = 1`` marks ``t`` as the last transition of its episode (no
    bootstrap past it); the batch must end with an episode end.
    delta_t = r_t + gamma V_{t+1} (1 - d_t) - V_t,
    A_t = delta_t + gamma lam (1 - d_t) A_{t+1}, returns = A + V.
    """
    n = rewards.shape[0]
    if n and dones[-1] != 1:
        raise ValueError("compute_gae: the last transition must end an episode (dones[-1] == 1)")
    advantages = torch.zeros_like(rewards)
    last = torch.zeros(())
    for t in reversed(range(n)):
        not_done = 1.0 - dones[t]
        next_value = values[t + 1] if t + 1 < n else torch.zeros(())
        delta = rewards[t] + gamma * next_value * not_done - values[t]
        last = delta + gamma * lam * not_done * last
        advantages[t] = last
    return advantages, advantages + values


class RunningMeanStd:
    """Running mean and variance of feature vectors (parallel-batch Welford)."""

    def __init__(self, dim: int) -> None:
        self.mean = np.zeros(dim, np.float64)
        self.var = np.ones(dim, np.float64)
        self.count = 0.0

    def update(self, batch: np.ndarray) -> None:
        b_mean, b_var, b_count = batch.mean(0), batch.var(0), float(batch.shape[0])
        if b_count == 0:
            return
        if self.count == 0:
            self.mean, self.var, self.count = b_mean, b_var, b_count
            return
        delta, total = b_mean - self.mean, self.count + b_count
        m2 = self.var * self.count + b_var * b_count + delta**2 * self.count * b_count / total
        self.mean, self.var, self.count = self.mean + delta * b_count / total, m2 / total, total

    def normalize(self, x: np.ndarray, clip: float, var_floor: float = 0.0) -> np.ndarray:
        """Standardized ``x``, clipped to +-``clip``; divided by at least ``var_floor``'s root.

        Once statistics exist, a feature that has never varied is 0: it carries no
        information yet, and a network that never saw it move must not read its first move
        (day 0 has no history; on day 1 the history features would otherwise jump).
        """
        z = (x - self.mean) / np.sqrt(np.maximum(self.var, var_floor) + 1e-8)
        if self.count:
            z = np.where(self.var > 0.0, z, 0.0)
        return np.clip(z, -clip, clip).astype(np.float32)


class ActorCritic(nn.Module):
    """Separate actor (2 logits: NoAsk, Ask) and critic (1 value) MLPs."""

    def __init__(self, cfg: PPOConfig, generator: torch.Generator) -> None:
        super().__init__()
        self.critic = make_mlp(FEATURE_DIM, cfg.hidden, cfg.n_hidden, 1, generator, 1.0)
        self.actor = make_mlp(FEATURE_DIM, cfg.hidden, cfg.n_hidden, 2, generator, 0.01)

    def value(self, x: torch.Tensor) -> torch.Tensor:
        return self.critic(x).squeeze(-1)

    def dist(self, x: torch.Tensor) -> torch.distributions.Categorical:
        return torch.distributions.Categorical(logits=self.actor(x))


class PPOLearner:
    """PPO on feature vectors: act, buffer transitions, update at episode end."""

    def __init__(self, cfg: PPOConfig, seed: int) -> None:
        self.cfg = cfg
        self.generator = torch.Generator().manual_seed(seed)
        self.agent = ActorCritic(cfg, self.generator)
        self.optimizer = ForeachAdam(self.agent.parameters(), lr=cfg.learning_rate,
                                     eps=cfg.adam_eps)
        self.obs_rms = RunningMeanStd(FEATURE_DIM)
        self.buffer: list[tuple[np.ndarray, int, float, float, float]] = []
        self.raw_obs: list[np.ndarray] = []
        self.n_updates = 0

    def _obs(self, x: np.ndarray) -> np.ndarray:
        """What the networks see: standardized features when ``norm_obs``."""
        if not self.cfg.norm_obs:
            return np.asarray(x, np.float32)
        return self.obs_rms.normalize(np.asarray(x, np.float64), self.cfg.obs_clip,
                                      self.cfg.obs_var_floor)

    @torch.no_grad()
    def act(self, x: np.ndarray, explore: bool) -> tuple[int, float, float, float]:
        """(action, P(ask), log-prob of action, value) for one feature vector."""
        xb = as_batch(self._obs(x))
        dist = self.agent.dist(xb)
        p_ask = float(dist.probs[0, 1])
        if explore:
            u = float(torch.rand((), generator=self.generator))
            action = int(u < p_ask)
        else:
            action = int(p_ask > 0.5)
        log_prob = float(dist.log_prob(torch.tensor([action]))[0])
        return action, p_ask, log_prob, float(self.agent.value(xb)[0])

    @torch.no_grad()
    def evaluate(self, x: np.ndarray, action: int) -> tuple[float, float]:
        """(log-prob of ``action``, value) under the current networks."""
        xb = as_batch(self._obs(x))
        log_prob = self.agent.dist(xb).log_prob(torch.tensor([int(action)]))[0]
        return float(log_prob), float(self.agent.value(xb)[0])

    def store(self, x: np.ndarray, action: int, reward: float) -> None:
        log_prob, value = self.evaluate(x, action)
        self.buffer.append((self._obs(x), int(action), log_prob, value, reward))
        self.raw_obs.append(np.asarray(x, np.float64))

    def end_episode(self) -> dict[str, float]:
        """PPO update on the buffered episode, then clear it. Returns all stats.

        Observations were standardized with the statistics of earlier days (so
        the stored log-probabilities match); the statistics absorb this day's
        features after the update.
        """
        if not self.buffer:
            return {"n_transitions": 0.0}
        obs = torch.as_tensor(np.stack([b[0] for b in self.buffer]))
        actions = torch.tensor([b[1] for b in self.buffer])
        logprobs = torch.tensor([b[2] for b in self.buffer])
        values = torch.tensor([b[3] for b in self.buffer])
        rewards = torch.tensor([b[4] for b in self.buffer])
        dones = torch.zeros_like(rewards)
        dones[-1] = 1.0
        self.buffer = []
        stats = self.update(obs, actions, logprobs, values, rewards, dones)
        self.obs_rms.update(np.stack(self.raw_obs))
        self.raw_obs = []
        stats["mean_reward"] = float(rewards.mean())
        stats["ask_rate"] = float(actions.float().mean())
        return stats

    def update(
        self,
        obs: torch.Tensor,
        actions: torch.Tensor,
        logprobs: torch.Tensor,
        values: torch.Tensor,
        rewards: torch.Tensor,
        dones: torch.Tensor,
    ) -> dict[str, float]:
        """The clipped PPO update over one batch (CleanRL's loop, written out)."""
        cfg = self.cfg
        advantages, returns = compute_gae(rewards, values, dones, cfg.gamma, cfg.gae_lambda)
        batch_size = obs.shape[0]
        num_minibatches = max(1, min(cfg.num_minibatches, batch_size // 2))
        minibatch_size = int(np.ceil(batch_size / num_minibatches))

        clipfracs: list[float] = []
        pg_loss = v_loss = entropy_loss = old_approx_kl = approx_kl = torch.zeros(())
        epochs_run = 0
        for _epoch in range(cfg.update_epochs):
            epochs_run += 1
            order = torch.randperm(batch_size, generator=self.generator)
            for start in range(0, batch_size, minibatch_size):
                mb = order[start : start + minibatch_size]
                dist = self.agent.dist(obs[mb])
                newlogprob = dist.log_prob(actions[mb])
                entropy = dist.entropy()
                newvalue = self.agent.value(obs[mb])
                logratio = newlogprob - logprobs[mb]
                ratio = logratio.exp()

                with torch.no_grad():
                    old_approx_kl = (-logratio).mean()
                    approx_kl = ((ratio - 1) - logratio).mean()
                    clipfracs.append(float(((ratio - 1.0).abs() > cfg.clip_coef).float().mean()))

                mb_adv = advantages[mb]
                if cfg.norm_adv and mb.numel() > 1:
                    mb_adv = (mb_adv - mb_adv.mean()) / (mb_adv.std() + 1e-8)

                # Policy loss (clipped surrogate).
                pg_loss1 = -mb_adv * ratio
                pg_loss2 = -mb_adv * torch.clamp(ratio, 1 - cfg.clip_coef, 1 + cfg.clip_coef)
                pg_loss = torch.max(pg_loss1, pg_loss2).mean()

                # Value loss (optionally clipped around the old values).
                if cfg.clip_vloss:
                    v_unclipped = (newvalue - returns[mb]) ** 2
                    v_clipped = values[mb] + torch.clamp(
                        newvalue - values[mb], -cfg.clip_coef, cfg.clip_coef
                    )
                    v_loss = 0.5 * torch.max(v_unclipped, (v_clipped - returns[mb]) ** 2).mean()
                else:
                    v_loss = 0.5 * ((newvalue - returns[mb]) ** 2).mean()

                entropy_loss = entropy.mean()
                loss = pg_loss - cfg.ent_coef * entropy_loss + v_loss * cfg.vf_coef

                self.optimizer.zero_grad()
                loss.backward()
                nn.utils.clip_grad_norm_(self.agent.parameters(), cfg.max_grad_norm)
                self.optimizer.step()

            if cfg.target_kl is not None and float(approx_kl) > cfg.target_kl:
                break

        y_pred, y_true = values.numpy(), returns.numpy()
        var_y = float(np.var(y_true))
        explained_var = float("nan") if var_y == 0 else 1.0 - float(np.var(y_true - y_pred)) / var_y
        self.n_updates += 1
        return {
            "n_transitions": float(batch_size),
            "learning_rate": float(self.optimizer.param_groups[0]["lr"]),
            "policy_loss": float(pg_loss.detach()),
            "value_loss": float(v_loss.detach()),
            "entropy": float(entropy_loss.detach()),
            "old_approx_kl": float(old_approx_kl),
            "approx_kl": float(approx_kl),
            "clipfrac": float(np.mean(clipfracs)) if clipfracs else 0.0,
            "explained_variance": explained_var,
            "epochs": float(epochs_run),
            "mean_advantage": float(advantages.mean()),
            "mean_return": float(returns.mean()),
            "updates": float(self.n_updates),
        }

    def state_dict(self) -> dict[str, Any]:
        return {
            "agent": self.agent.state_dict(),
            "optimizer": self.optimizer.state_dict(),
            "generator": self.generator.get_state(),
            "n_updates": self.n_updates,
            "obs_mean": self.obs_rms.mean.tolist(),
            "obs_var": self.obs_rms.var.tolist(),
            "obs_count": self.obs_rms.count,
            # today's transitions, so a mid-day resume trains on the whole day
            "buffer": [
                [obs.tolist(), action, log_prob, value, reward]
                for obs, action, log_prob, value, reward in self.buffer
            ],
            "raw_obs": [x.tolist() for x in self.raw_obs],
        }

    def load_state_dict(self, state: dict[str, Any], kind: str) -> None:
        load_module_state(self.agent, state.get("agent"), kind, "agent")
        try:
            self.optimizer.load_state_dict(state["optimizer"])
            self.generator.set_state(state["generator"])
        except (KeyError, ValueError, RuntimeError, TypeError) as exc:
            raise PolicyCheckpointError(f"{kind} checkpoint optimizer/generator: {exc}") from exc
        mean, var = state.get("obs_mean"), state.get("obs_var")
        if not (isinstance(mean, list) and isinstance(var, list)) or not (
            len(mean) == len(var) == FEATURE_DIM
        ):
            raise PolicyCheckpointError(
                f"{kind} checkpoint: obs_mean/obs_var must be lists of length {FEATURE_DIM}"
            )
        self.obs_rms.mean = np.asarray(mean, np.float64)
        self.obs_rms.var = np.asarray(var, np.float64)
        self.obs_rms.count = float(state.get("obs_count", 0.0))
        self.n_updates = int(state.get("n_updates", 0))
        try:
            self.buffer = [
                (np.asarray(o, np.float32), int(a), float(lp), float(v), float(r))
                for o, a, lp, v, r in state.get("buffer", [])
            ]
            self.raw_obs = [np.asarray(x, np.float64) for x in state.get("raw_obs", [])]
        except (TypeError, ValueError) as exc:
            raise PolicyCheckpointError(f"{kind} checkpoint: malformed day buffer: {exc}") from exc
        if len(self.buffer) != len(self.raw_obs):
            raise PolicyCheckpointError(f"{kind} checkpoint: buffer and raw_obs lengths differ")


class AskRLPolicy(AskPolicy):
    """ASK-RL: PPO actor-critic, one instance per stage, end-of-day updates."""

    name = "ask_rl"
    VERSION = 1
    # The reward prices a question by whether it could change A_t (issue 15): an intent
    # question that a task question's answer made moot earns -c_ask, and skipping the task
    # question over a right but incomplete task set costs 1.
    ask_labels = "assistance"

    def __init__(
        self, stage: str, seed: int, config: Any, *, ppo_config: PPOConfig | None = None
    ) -> None:
        self.stage = check_stage(stage)
        self.c_ask, self.c_err = check_costs(config)
        if ppo_config is None:  # defaults, with the robot config's network width
            ppo_config = PPOConfig()
            if hasattr(config, "policy_hidden"):
                ppo_config = dataclasses.replace(ppo_config, hidden=int(config.policy_hidden))
        self.ppo = ppo_config
        self.explore = self.ppo.explore  # sample (training) or greedy; settable per instance
        self.learner = PPOLearner(self.ppo, policy_seed(seed, stage, self.name))
        self.replay: list[tuple[np.ndarray, bool]] = []  # (features, needed) of every day
        self.pacer = BudgetPacer()  # spreads the budget over the day (reasoning.policies._pacing)

    # -- decisions on feature vectors (also what the Gymnasium env drives) --
    def decide_features(self, x: np.ndarray) -> AskDecision:
        x = check_features(x)
        action, p_ask, log_prob, value = self.learner.act(x, self.explore)
        info = {"p_ask": p_ask, "value": value, "log_prob": log_prob, "explore": self.explore,
                "fallback": False}
        if self.learner.n_updates == 0 and not self.explore:  # untrained: the default rule
            ask, u, default_info = default_ask(x)
            return AskDecision(ask=ask, probability=u, info={**info, **default_info})
        if not self.explore:  # greedy, paced under the budget
            thr = paced(x, 0.5)
            info["paced_threshold"] = thr
            return AskDecision(ask=p_ask > thr, probability=p_ask, info=info)
        return AskDecision(ask=bool(action), probability=p_ask, info=info)

    def record_features(self, x: np.ndarray, wanted_ask: bool, reward: float) -> None:
        self.learner.store(check_features(x), int(wanted_ask), float(reward))

    # -- the AskPolicy interface --
    def decide(self, ctx: AskContext) -> AskDecision:
        decision = self.decide_features(ask_features(ctx))
        return decision if self.explore else self.pacer.gate(ctx, decision)

    def record(self, ctx: AskContext, decision: AskDecision, asked: bool, needed: bool) -> None:
        self.pacer.observe(decision)
        x = ask_features(ctx)
        reward = ask_reward(asked, needed, self.c_ask)
        self.record_features(x, asked, reward)  # a refused question is the skip it became
        self.replay.append((check_features(x), bool(needed)))

    def end_of_day(self, day: int) -> dict[str, float]:
        stats = self.learner.end_episode()
        stats.update(self._replay_update())
        return stats

    def _replay_update(self) -> dict[str, float]:
        """Full-information replay: maximise E_{a~pi}[r(a)] over every judged decision."""
        n = len(self.replay)
        if n == 0:
            return {"replay_n": 0.0}
        learner, cfg = self.learner, self.ppo
        x = torch.as_tensor(np.stack([learner._obs(f) for f, _ in self.replay]))
        needed = torch.tensor([nd for _, nd in self.replay], dtype=torch.float32)
        r_ask = needed * (1.0 - self.c_ask) - (1.0 - needed) * self.c_ask
        r_skip = 1.0 - 2.0 * needed
        losses = []
        batches = -(-n // cfg.replay_batch)
        for _ in range(max(cfg.replay_epochs, -(-cfg.replay_min_steps // batches))):
            order = torch.randperm(n, generator=learner.generator)
            for start in range(0, n, cfg.replay_batch):
                mb = order[start:start + cfg.replay_batch]
                dist = learner.agent.dist(x[mb])
                p = dist.probs[:, 1]
                loss = -(p * r_ask[mb] + (1.0 - p) * r_skip[mb]).mean() \
                    - cfg.ent_coef * dist.entropy().mean()
                learner.optimizer.zero_grad()
                loss.backward()
                nn.utils.clip_grad_norm_(learner.agent.parameters(), cfg.max_grad_norm)
                learner.optimizer.step()
                losses.append(float(loss.detach()))
        with torch.no_grad():
            asks = (learner.agent.dist(x).probs[:, 1] > 0.5).float()
        return {"replay_n": float(n), "replay_loss_first": losses[0],
                "replay_loss_last": losses[-1], "replay_ask_rate": float(asks.mean()),
                "replay_label_rate": float(needed.mean())}

    def state_dict(self) -> dict[str, Any]:
        return {
            "kind": self.name,
            "version": self.VERSION,
            "stage": self.stage,
            "feature_dim": FEATURE_DIM,
            "ppo_config": dataclasses.asdict(self.ppo),
            "learner": self.learner.state_dict(),
            "replay": [[f.tolist(), nd] for f, nd in self.replay],
            "pacer": self.pacer.state_dict(),
        }

    def load_state_dict(self, state: dict[str, Any]) -> None:
        check_header(state, self.name, self.VERSION, self.stage)
        if state.get("feature_dim") != FEATURE_DIM:
            raise PolicyCheckpointError(
                f"{self.name} checkpoint has feature_dim {state.get('feature_dim')}, "
                f"this build has {FEATURE_DIM}"
            )
        learner = state.get("learner")
        if not isinstance(learner, dict):
            raise PolicyCheckpointError(f"{self.name} checkpoint has no 'learner' dict")
        self.learner.load_state_dict(learner, self.name)
        try:
            self.replay = [(check_features(np.asarray(f, np.float32)), bool(nd))
                           for f, nd in state.get("replay", [])]
        except (TypeError, ValueError) as exc:
            raise PolicyCheckpointError(f"{self.name} checkpoint: malformed replay: {exc}") from exc
        self.pacer.load_state_dict(state.get("pacer"))
