"""Oracle-Ask: asks exactly when the (privileged) oracle says the kept set is wrong.

An upper-bound reference, not a robot policy: the callable is supplied by the
episode, which knows the latent need. The robot's reasoning never sees it.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from reasoning.ask_policy import AskContext, AskDecision, AskPolicy
from reasoning.policies._common import check_stage


class OracleAskPolicy(AskPolicy):
    name = "oracle_ask"

    def __init__(
        self, stage: str, seed: int, config: Any, oracle: Callable[[AskContext], bool]
    ) -> None:
        self.stage = check_stage(stage)
        if not callable(oracle):
            raise TypeError(f"OracleAskPolicy oracle must be callable, got {type(oracle).__name__}")
        self.oracle = oracle

    def decide(self, ctx: AskContext) -> AskDecision:
        verdict = self.oracle(ctx)
        if not isinstance(verdict, bool | np.bool_):
            raise TypeError(
                f"OracleAskPolicy oracle must return bool, got {type(verdict).__name__}"
            )
        wrong = bool(verdict)
        return AskDecision(ask=wrong, probability=float(wrong), info={"oracle_wrong": wrong})
