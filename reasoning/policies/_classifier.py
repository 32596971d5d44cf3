"""The supervised ask classifier ASK-SFT and ASK-L2D share.

An MLP maps standardized ask features to one logit, P(ask | x) = sigmoid.
Every judged decision's ``(features, needed)`` pair is kept; at day end the
model trains (warm start) for ``epochs`` passes over all pairs so far, with the
subclass's loss. Feature standardization statistics are refit on all pairs at
each day end. Subclasses set :attr:`name`, :meth:`loss` and :meth:`threshold`.

Until the classifier is calibrated (trained at a day end on at least
``min_calibration`` labels of both classes) it decides by the uncertainty
default of :mod:`reasoning.policies._default`, never by an untrained network.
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
from torch import nn


@dataclass
class ClassifierConfig:
    """Hyperparameters of the ASK-SFT / ASK-L2D classifier."""

    hidden: int = 64  # hidden-layer width
    n_hidden: int = 2  # hidden layers
    learning_rate: float = 1e-3  # AdamW step size
    weight_decay: float = 0.01  # AdamW weight decay (the paper's fine-tuning value)
    epochs: int = 20  # passes over all labels so far, each day end
    batch_size: int = 64  # minibatch size
    max_grad_norm: float = 1.0  # gradient-norm clip
    norm_obs: bool = True  # standardize features with statistics of all labels so far
    min_calibration: int = 24  # labels (both classes) before the classifier decides


def _classifier_config_from(config: Any) -> ClassifierConfig:
    """Defaults, with the robot config's ``policy_hidden``/``policy_lr``/``policy_epochs``."""
    cfg = ClassifierConfig()
    for ours, theirs in (
        ("hidden", "policy_hidden"),
        ("learning_rate", "policy_lr"),
        ("epochs", "policy_epochs"),
    ):
        if hasattr(config, theirs):
            cfg = dataclasses.replace(
                cfg, **{ours: type(getattr(cfg, ours))(getattr(config, theirs))}
            )
    return cfg


class ClassifierAskPolicy(AskPolicy):
    """Base: MLP P(ask | features), all labels kept, day-end training."""

    name = "classifier"
    VERSION = 1

    def __init__(
        self,
        stage: str,
        seed: int,
        config: Any,
        *,
        classifier_config: ClassifierConfig | None = None,
    ) -> None:
        self.stage = check_stage(stage)
        self.c_ask, self.c_err = check_costs(config)
        self.cfg = classifier_config or _classifier_config_from(config)
        self.generator = torch.Generator().manual_seed(policy_seed(seed, stage, self.name))
        self.model = make_mlp(FEATURE_DIM, self.cfg.hidden, self.cfg.n_hidden, 1, self.generator)
        self.optimizer = ForeachAdam(
            self.model.parameters(), lr=self.cfg.learning_rate, weight_decay=self.cfg.weight_decay,
            decoupled_weight_decay=True,
        )
        self.obs_mean = np.zeros(FEATURE_DIM, np.float64)
        self.obs_std = np.ones(FEATURE_DIM, np.float64)
        self.features: list[np.ndarray] = []
        self.labels: list[bool] = []
        self.n_trained_days = 0
        self.calibrated = False  # trained on enough labels of both classes
        self.pacer = BudgetPacer()  # spreads the budget over the day (reasoning.policies._pacing)

    # -- subclass hooks --
    def loss(self, p_ask: torch.Tensor, logits: torch.Tensor, needed: torch.Tensor) -> torch.Tensor:
        raise NotImplementedError

    def threshold(self) -> float:
        """Ask iff P(ask | x) is strictly above this."""
        raise NotImplementedError

    # -- decisions --
    def should_ask(self, p_ask: float) -> bool:
        """The decision rule: P(ask) > threshold (strict)."""
        return p_ask > self.threshold()

    @torch.no_grad()
    def probability(self, x: np.ndarray) -> float:
        """P(ask | features), computed in float64 from the model's logit."""
        logit = float(self.model(as_batch(self._standardize(check_features(x))))[0, 0])
        return 1.0 / (1.0 + np.exp(-logit))

    def decide_features(self, x: np.ndarray) -> AskDecision:
        """The classifier's decision once calibrated; the default rule before
        (its probability is then the uncertainty the default thresholds)."""
        if not self.calibrated:
            ask, u, info = default_ask(check_features(x))
            return AskDecision(ask=ask, probability=u,
                               info={**info, "n_labels": len(self.labels)})
        p = self.probability(x)
        thr = paced(x, self.threshold())
        info = {"p_ask": p, "threshold": self.threshold(), "paced_threshold": thr,
                "n_labels": len(self.labels), "fallback": False}
        return AskDecision(ask=p > thr, probability=p, info=info)

    def decide(self, ctx: AskContext) -> AskDecision:
        return self.pacer.gate(ctx, self.decide_features(ask_features(ctx)))

    def record_features(self, x: np.ndarray, needed: bool) -> None:
        self.features.append(check_features(x))
        self.labels.append(bool(needed))

    def record(self, ctx: AskContext, decision: AskDecision, asked: bool, needed: bool) -> None:
        self.record_features(ask_features(ctx), needed)
        self.pacer.observe(decision)

    def _standardize(self, x: np.ndarray) -> np.ndarray:
        if not self.cfg.norm_obs:
            return x
        return ((x - self.obs_mean) / self.obs_std).astype(np.float32)

    # -- day-end training --
    def end_of_day(self, day: int) -> dict[str, float]:
        n = len(self.labels)
        if n == 0:
            return {"n_labels": 0.0}
        raw = np.stack(self.features).astype(np.float64)
        if self.cfg.norm_obs:
            self.obs_mean = raw.mean(0)
            self.obs_std = np.where(raw.std(0) > 1e-6, raw.std(0), 1.0)
        x = torch.as_tensor(self._standardize(raw))
        y = torch.tensor(self.labels, dtype=torch.float32)
        losses: list[float] = []
        for _epoch in range(self.cfg.epochs):
            order = torch.randperm(n, generator=self.generator)
            for start in range(0, n, self.cfg.batch_size):
                mb = order[start : start + self.cfg.batch_size]
                logits = self.model(x[mb]).squeeze(-1)
                loss = self.loss(torch.sigmoid(logits), logits, y[mb])
                self.optimizer.zero_grad()
                loss.backward()
                nn.utils.clip_grad_norm_(self.model.parameters(), self.cfg.max_grad_norm)
                self.optimizer.step()
                losses.append(float(loss.detach()))
        self.n_trained_days += 1
        labels_arr = np.asarray(self.labels, bool)
        self.calibrated = bool(n >= self.cfg.min_calibration and labels_arr.any()
                               and not labels_arr.all())
        with torch.no_grad():
            p = torch.sigmoid(self.model(x).squeeze(-1)).double().numpy()
        asks = p > self.threshold()
        labels = np.asarray(self.labels)
        return {
            "n_labels": float(n),
            "label_rate": float(labels.mean()),
            "loss_first": losses[0],
            "loss_last": losses[-1],
            "train_accuracy": float((asks == labels).mean()),
            "train_ask_rate": float(asks.mean()),
            "mean_p_ask": float(p.mean()),
            "threshold": self.threshold(),
            "calibrated": float(self.calibrated),
        }

    # -- checkpoints --
    def state_dict(self) -> dict[str, Any]:
        return {
            "kind": self.name,
            "version": self.VERSION,
            "stage": self.stage,
            "feature_dim": FEATURE_DIM,
            "classifier_config": dataclasses.asdict(self.cfg),
            "model": self.model.state_dict(),
            "optimizer": self.optimizer.state_dict(),
            "generator": self.generator.get_state(),
            "obs_mean": self.obs_mean.tolist(),
            "obs_std": self.obs_std.tolist(),
            "features": [f.tolist() for f in self.features],
            "labels": list(self.labels),
            "n_trained_days": self.n_trained_days,
            "calibrated": self.calibrated,
            "pacer": self.pacer.state_dict(),
        }

    def load_state_dict(self, state: dict[str, Any]) -> None:
        check_header(state, self.name, self.VERSION, self.stage)
        if state.get("feature_dim") != FEATURE_DIM:
            raise PolicyCheckpointError(
                f"{self.name} checkpoint has feature_dim {state.get('feature_dim')}, "
                f"this build has {FEATURE_DIM}"
            )
        load_module_state(self.model, state.get("model"), self.name, "model")
        try:
            self.optimizer.load_state_dict(state["optimizer"])
            self.generator.set_state(state["generator"])
            mean = np.asarray(state["obs_mean"], np.float64)
            std = np.asarray(state["obs_std"], np.float64)
            feats = [check_features(np.asarray(f, np.float32)) for f in state["features"]]
            labels = [bool(v) for v in state["labels"]]
        except (KeyError, ValueError, RuntimeError, TypeError) as exc:
            raise PolicyCheckpointError(f"{self.name} checkpoint: {exc}") from exc
        if mean.shape != (FEATURE_DIM,) or std.shape != (FEATURE_DIM,) or len(feats) != len(labels):
            raise PolicyCheckpointError(
                f"{self.name} checkpoint: obs statistics or label buffer have the wrong shape"
            )
        self.obs_mean, self.obs_std = mean, std
        self.features, self.labels = feats, labels
        self.n_trained_days = int(state.get("n_trained_days", 0))
        self.calibrated = bool(state.get("calibrated", False))
        self.pacer.load_state_dict(state.get("pacer"))
