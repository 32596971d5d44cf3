"""Pacing under the daily budget: spend the questions where the need ranks highest.

A policy that asks whenever its own rule says so spends a small budget first
come, first served: by noon the day's questions are gone. The pacer keeps the
policy's recent decision values (its P(ask), or the default rule's
uncertainty), one per judged decision, and lets a wanted question through only
if its value ranks in the top ``b / s`` of them, with ``b`` questions left and
``s`` decision hours left today (this one included): the questions left are
spread over the hours left, each going to a step whose need is among the
highest the policy has seen. With at least as many questions as hours left,
or before the pacer has ``min_values`` values, every wanted question passes.

Values of the uncalibrated default and of the calibrated policy are not on
one scale, so each mode ranks only against its own values.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from pact_drake.reasoning.ask_features import DAY_LAST_HOUR
from pact_drake.reasoning.ask_policy import AskContext, AskDecision


def hours_left(hour: int) -> int:
    """Decision hours left today, this one included (at least 1)."""
    return max(DAY_LAST_HOUR - int(hour) + 1, 1)


@dataclass
class BudgetPacer:
    """Rank-based gate on wanted questions (see the module docstring)."""

    window: int = 48  # recent values kept per mode (four days of twelve steps)
    min_values: int = 12  # values of a mode before it gates
    values: dict[str, list[float]] = field(default_factory=dict)

    @staticmethod
    def _mode(decision: AskDecision) -> str:
        return "default" if decision.info.get("fallback") else "policy"

    def observe(self, decision: AskDecision) -> None:
        """Keep one judged decision's value (its probability); no value, nothing kept."""
        if decision.probability is None or not np.isfinite(decision.probability):
            return
        kept = self.values.setdefault(self._mode(decision), [])
        kept.append(float(decision.probability))
        del kept[:-self.window]

    def gate(self, ctx: AskContext, decision: AskDecision) -> AskDecision:
        """``decision``, its ask withdrawn if its value does not rank high enough."""
        if not decision.ask or decision.probability is None:
            return decision
        past = self.values.get(self._mode(decision), [])
        left = hours_left(ctx.state.hour)
        if ctx.budget_left >= left or len(past) < self.min_values:
            return decision
        share = ctx.budget_left / left
        bar = float(np.quantile(np.asarray(past), 1.0 - share))
        ask = float(decision.probability) >= bar
        info = {**decision.info, "pace_bar": bar, "pace_share": share,
                "pace_withheld": not ask}
        return dataclasses.replace(decision, ask=ask, info=info)

    def state_dict(self) -> dict[str, Any]:
        return {"window": self.window, "min_values": self.min_values,
                "values": {k: list(v) for k, v in sorted(self.values.items())}}

    def load_state_dict(self, state: dict[str, Any] | None) -> None:
        """Restore; a checkpoint from before pacing existed (None) starts empty."""
        if not state:
            self.values = {}
            return
        self.values = {str(k): [float(x) for x in v] for k, v in state["values"].items()}
