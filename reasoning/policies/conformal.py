"""ASK-Conformal: split conformal prediction over the candidate set (KnowNo-style).

Beyond the paper. Each decision's candidate scores are normalized to a
distribution p over candidates (:func:`~reasoning.ask_features.normalized_scores`,
or a softmax when ``score_kind="logit"``). Calibration: for every judged
decision, the nonconformity is s = 1 - max p over the candidates the judge
marked correct (s = 1 when none is correct, so the set cannot cover it). With
the n calibration scores of *earlier* days, q_hat is the
ceil((n+1)(1-eps))/n empirical quantile (q_hat = 1, i.e. every candidate,
when that level exceeds 1). The prediction set is every candidate with
p >= 1 - q_hat; the policy asks unless the set is exactly one candidate
(an empty set also asks). Under exchangeability the set contains a correct
candidate with probability >= 1 - eps; the empirical coverage is reported.

Labels arrive through :meth:`AskConformalPolicy.record_labels` (the robot's
learning step passes ``Feedback.intent_candidate_labels`` or
``Feedback.task_candidate_labels``); ``record`` alone does not calibrate.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from pact_drake.reasoning.ask_features import FEATURE_INDEX, ask_features, normalized_scores
from pact_drake.reasoning.ask_policy import AskContext, AskDecision, AskPolicy
from pact_drake.reasoning.policies._common import PolicyCheckpointError, check_header, check_stage
from pact_drake.reasoning.policies._default import DefaultRule, default_ask, paced
from pact_drake.reasoning.policies._pacing import BudgetPacer


@dataclass
class ConformalConfig:
    """Settings of the conformal ask policy."""

    epsilon: float = 0.2  # miscoverage target: coverage >= 1 - epsilon
    score_kind: str = "probability"  # "probability": p = s / sum s; "logit": softmax(s)
    min_calibration: int = 20  # calibration scores before the sets decide (default rule until)


def conformal_quantile(scores: Sequence[float], epsilon: float) -> float:
    """The split-conformal q_hat: the ceil((n+1)(1-eps))/n quantile (1.0 if that exceeds 1)."""
    n = len(scores)
    if n == 0:
        return 1.0
    k = math.ceil((n + 1) * (1.0 - epsilon))
    if k > n:
        return 1.0
    return float(np.sort(np.asarray(scores, np.float64))[k - 1])


class AskConformalPolicy(AskPolicy):
    name = "ask_conformal"
    VERSION = 1

    def __init__(
        self, stage: str, seed: int, config: Any, *, conformal_config: ConformalConfig | None = None
    ) -> None:
        self.stage = check_stage(stage)
        if conformal_config is None:  # defaults, epsilon from the robot's target coverage
            conformal_config = ConformalConfig()
            if hasattr(config, "conformal_coverage"):
                eps = 1.0 - float(config.conformal_coverage)
                conformal_config = dataclasses.replace(conformal_config, epsilon=eps)
        self.cfg = conformal_config
        if not 0.0 < self.cfg.epsilon < 1.0:
            raise ValueError(f"ConformalConfig.epsilon must be in (0, 1), got {self.cfg.epsilon}")
        if self.cfg.score_kind not in ("probability", "logit"):
            raise ValueError(
                f"ConformalConfig.score_kind must be 'probability' or 'logit', "
                f"got {self.cfg.score_kind!r}"
            )
        self.calibration: list[float] = []  # nonconformity scores of earlier days
        self.pending: list[float] = []  # today's, joined at end_of_day
        self.pacer = BudgetPacer()  # spreads the budget over the day (reasoning.policies._pacing)
        self.q_hat = 1.0
        self.n_judged = 0
        self.n_covered = 0

    # -- the prediction set --
    def distribution(self, ctx: AskContext) -> np.ndarray:
        scores = np.array([float(c.score) for c in ctx.candidates], np.float64)
        bad = np.flatnonzero(~np.isfinite(scores))
        if bad.size:
            raise ValueError(
                f"{self.name}: candidate {int(bad[0])} score {scores[bad[0]]} is not finite "
                f"(stage {ctx.stage}, day {ctx.state.day}, hour {ctx.state.hour})"
            )
        if scores.size == 0:
            return scores
        if self.cfg.score_kind == "logit":
            z = np.exp(scores - scores.max())
            return z / z.sum()
        return normalized_scores(scores)

    def prediction_set(self, ctx: AskContext) -> tuple[int, ...]:
        """Indices of the candidates with p >= 1 - q_hat."""
        return self._set_of(self.distribution(ctx))

    def _set_of(self, p: np.ndarray) -> tuple[int, ...]:
        return tuple(int(i) for i in np.flatnonzero(p >= 1.0 - self.q_hat - 1e-12))

    @property
    def coverage(self) -> float:
        """Empirical coverage of the sets judged so far (nan before any)."""
        return self.n_covered / self.n_judged if self.n_judged else float("nan")

    @property
    def calibrated(self) -> bool:
        """Enough calibration scores for a q_hat below 1 and the configured minimum."""
        eps = self.cfg.epsilon
        need = max(self.cfg.min_calibration, math.ceil((1.0 - eps) / eps))
        return len(self.calibration) >= need

    def decide(self, ctx: AskContext) -> AskDecision:
        if not self.calibrated:  # the uncertainty default until calibrated
            ask, u, info = default_ask(ask_features(ctx))
            return self.pacer.gate(ctx, AskDecision(
                ask=ask, probability=u,
                info={**info, "q_hat": self.q_hat, "n_calibration": len(self.calibration)}))
        p = self.distribution(ctx)
        chosen = self._set_of(p)
        info = {
            "prediction_set": list(chosen),
            "set_size": len(chosen),
            "q_hat": self.q_hat,
            "n_calibration": len(self.calibration),
            "coverage": self.coverage,
            "target_coverage": 1.0 - self.cfg.epsilon,
        }
        ask = len(chosen) != 1
        x = ask_features(ctx)
        if ask and float(x[FEATURE_INDEX["budget_pace"]]) < 0.0:  # paced under the budget
            _, u, _ = default_ask(x)
            ask = u > paced(x, 0.0 + DefaultRule().threshold)
            info["paced"] = True
        # the value the pacer ranks: how little of the distribution the top candidate holds
        value = 1.0 - float(p.max()) if p.size else 1.0
        return self.pacer.gate(ctx, AskDecision(ask=ask, probability=value, info=info))

    def record(self, ctx: AskContext, decision: AskDecision, asked: bool, needed: bool) -> None:
        self.pacer.observe(decision)

    # -- calibration --
    def record_labels(self, ctx: AskContext, labels: Sequence[bool]) -> None:
        """Judged correctness of each of ``ctx.candidates`` (same order and length)."""
        if len(labels) != len(ctx.candidates):
            raise ValueError(
                f"{self.name}.record_labels: {len(labels)} labels for {len(ctx.candidates)} "
                f"candidates (stage {ctx.stage}, day {ctx.state.day}, hour {ctx.state.hour})"
            )
        if not ctx.candidates:
            return
        p = self.distribution(ctx)
        true_idx = [i for i, ok in enumerate(labels) if ok]
        self.pending.append(1.0 - float(p[true_idx].max()) if true_idx else 1.0)
        chosen = set(self.prediction_set(ctx))
        self.n_judged += 1
        self.n_covered += int(any(i in chosen for i in true_idx))

    def end_of_day(self, day: int) -> dict[str, float]:
        self.calibration.extend(self.pending)
        n_new = len(self.pending)
        self.pending = []
        self.q_hat = conformal_quantile(self.calibration, self.cfg.epsilon)
        return {
            "q_hat": self.q_hat,
            "n_calibration": float(len(self.calibration)),
            "n_new": float(n_new),
            "coverage": self.coverage,
            "target_coverage": 1.0 - self.cfg.epsilon,
        }

    def state_dict(self) -> dict[str, Any]:
        return {
            "kind": self.name,
            "version": self.VERSION,
            "stage": self.stage,
            "conformal_config": dataclasses.asdict(self.cfg),
            "calibration": list(self.calibration),
            "pending": list(self.pending),
            "q_hat": self.q_hat,
            "n_judged": self.n_judged,
            "n_covered": self.n_covered,
            "pacer": self.pacer.state_dict(),
        }

    def load_state_dict(self, state: dict[str, Any]) -> None:
        check_header(state, self.name, self.VERSION, self.stage)
        try:
            calibration = [float(v) for v in state["calibration"]]
            pending = [float(v) for v in state["pending"]]
            q_hat = float(state["q_hat"])
            n_judged, n_covered = int(state["n_judged"]), int(state["n_covered"])
        except (KeyError, TypeError, ValueError) as exc:
            raise PolicyCheckpointError(f"{self.name} checkpoint: {exc}") from exc
        if not all(0.0 <= v <= 1.0 for v in calibration + pending + [q_hat]):
            raise PolicyCheckpointError(f"{self.name} checkpoint: scores must lie in [0, 1]")
        self.calibration, self.pending, self.q_hat = calibration, pending, q_hat
        self.n_judged, self.n_covered = n_judged, n_covered
        self.pacer.load_state_dict(state.get("pacer"))
