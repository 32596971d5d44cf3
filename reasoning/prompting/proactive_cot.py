"""ASK-ProactiveCoT: T turns of (select a sub-question, solve it), then a summary.

Calls per decision: 2T + 1 (5 with T = 2). An unparseable selection falls back
to a fixed sub-question for that turn (counted as a parse failure).
"""

from __future__ import annotations

from ..ask_policy import AskContext
from . import prompts as P
from .base import PromptingPolicy
from .parse import parse_prefixed

DEFAULT_SUB_QUESTIONS = (
    "Do the Yes predictions fit the person's profile, history and the time of day?",
    "Are the predictions consistent with each other, and is budget left to ask?",
)


class ProactiveCoTPolicy(PromptingPolicy):
    name = "ASK-ProactiveCoT"
    max_calls = 5

    def _reason(self, ctx: AskContext) -> bool | None:
        cfg = self.config
        records: list[str] = []
        for turn in range(1, cfg.turns + 1):
            r = self._call("select", P.pcot_select(turn, cfg.turns, records), cfg.step_max_tokens)
            question = parse_prefixed(r.text, "Selected sub question")
            if question is None:
                self._failed("select", r.text)
                question = DEFAULT_SUB_QUESTIONS[(turn - 1) % len(DEFAULT_SUB_QUESTIONS)]
            solved = self._call("solve", P.pcot_solve(question), cfg.step_max_tokens)
            records.append(f"{question} -> {' '.join(solved.text.split())}")
        return self._final_decision("summary", P.summary(ctx.stage, records))
