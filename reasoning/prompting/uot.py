"""ASK-UoT: uncertainty reduction over the candidate decision set {Ask, NoAsk}.

Each turn: one call writes 3 verification questions; for each, one call
predicts its answer and one call estimates which decisions would remain
(reduction = decisions ruled out); the check with the largest reduction
(first on a tie) is executed (one call) and the set is updated (one call).
When one decision remains, it is returned at once; after T turns a final
call resolves what is left. Calls: at most T*(1 + 3*2 + 2) + 1 (19 with T = 2).

Parse fallbacks (each counted): missing questions are replaced by fixed
checks; an unreadable estimate counts as no reduction; an unreadable or
empty update keeps the set unchanged.
"""

from __future__ import annotations

from ..ask_policy import AskContext
from . import prompts as P
from .base import PromptingPolicy
from .parse import ASK, DECISIONS, parse_numbered, parse_remaining

DEFAULT_CHECKS = (
    "Is any question left in today's ask budget?",
    "Do the Yes candidates fit the person's profile, traits and history at this hour?",
    "Do the classifier predictions agree with each other and with the observation?",
)


class UoTPolicy(PromptingPolicy):
    name = "ASK-UoT"
    max_calls = 19

    def _reason(self, ctx: AskContext) -> bool | None:
        cfg = self.config
        remaining: tuple[str, ...] = DECISIONS
        records: list[str] = []
        for _turn in range(cfg.turns):
            g = self._call("generate", P.uot_generate(records, remaining), cfg.step_max_tokens)
            checks = parse_numbered(g.text, "Q", cfg.uot_checks)
            if any(c is None for c in checks):
                self._failed("generate", g.text)
            checks = [
                c if c is not None else DEFAULT_CHECKS[i % len(DEFAULT_CHECKS)]
                for i, c in enumerate(checks)
            ]
            reductions = []
            for check in checks:
                sim = self._call("simulate", P.uot_simulate(check), cfg.step_max_tokens)
                predicted = " ".join(sim.text.split())
                est = self._call(
                    "estimate", P.uot_estimate(check, predicted, remaining), cfg.decision_max_tokens
                )
                after = parse_remaining(est.text)
                if after is None:
                    self._failed("estimate", est.text)
                    reductions.append(0)
                else:
                    kept = [d for d in remaining if d in after]
                    reductions.append(len(remaining) - len(kept) if kept else 0)
            best = max(range(len(checks)), key=lambda i: (reductions[i], -i))
            check = checks[best]
            ex = self._call("execute", P.uot_execute(check), cfg.step_max_tokens)
            result = " ".join(ex.text.split())
            up = self._call(
                "update", P.uot_update(check, result, remaining), cfg.decision_max_tokens
            )
            after = parse_remaining(up.text)
            if after is None:
                self._failed("update", up.text)
            else:
                kept = tuple(d for d in remaining if d in after)
                remaining = kept or remaining
            records.append(f"{check} -> {result} (remaining: {', '.join(remaining)})")
            self._decision.setdefault("reductions", []).append(reductions)
            if len(remaining) == 1:
                self._decision["early_stop"] = True
                return remaining[0] == ASK
        return self._final_decision("resolve", P.summary(ctx.stage, records))
