"""ASK-ZeroShot: the rule prompt over the pre-ask state, one call, parsed to Ask/NoAsk."""

from __future__ import annotations

from ..ask_policy import AskContext
from .base import PromptingPolicy
from .prompts import final_question


class ZeroShotPolicy(PromptingPolicy):
    name = "ASK-ZeroShot"
    max_calls = 1

    def _reason(self, ctx: AskContext) -> bool | None:
        return self._final_decision("decision", final_question(ctx.stage), logprobs=True)
