"""ASK-ToT: a depth-D, breadth-B tree over reasoning branches, then a summary.

Per depth, each of B branches costs three calls (generate a focus, analyze
the decision under it, score it 0/1/2); the best-scoring branch (first on a
tie) extends the path. Calls: D*B*3 + 1 (13 with D = B = 2). An unparseable
focus uses the raw text as the focus; an unparseable score counts as 0; both
are recorded as parse failures.
"""

from __future__ import annotations

from ..ask_policy import AskContext
from . import prompts as P
from .base import PromptingPolicy
from .parse import parse_prefixed, parse_score


class ToTPolicy(PromptingPolicy):
    name = "ASK-ToT"
    max_calls = 13

    def _reason(self, ctx: AskContext) -> bool | None:
        cfg = self.config
        path: list[str] = []
        scores: list[list[int]] = []
        for depth in range(1, cfg.depth + 1):
            branches: list[tuple[int, str]] = []
            focuses: list[str] = []
            for _ in range(cfg.breadth):
                g = self._call(
                    "generate",
                    P.tot_generate(depth, path, [f[:80] for f in focuses]),
                    cfg.step_max_tokens,
                )
                focus = parse_prefixed(g.text, "Focus")
                if focus is None:
                    self._failed("generate", g.text)
                    focus = " ".join(g.text.split())[:120] or "consistency of the predictions"
                focuses.append(focus)
                a = self._call("analyze", P.tot_analyze(focus), cfg.step_max_tokens)
                analysis = " ".join(a.text.split())
                s = self._call("score", P.tot_score(focus, analysis), cfg.score_max_tokens)
                score = parse_score(s.text)
                if score is None:
                    self._failed("score", s.text)
                    score = 0
                branches.append((score, f"{focus} -> {analysis}"))
            scores.append([sc for sc, _ in branches])
            best = max(range(len(branches)), key=lambda i: (branches[i][0], -i))
            path.append(branches[best][1])
        self._decision["branch_scores"] = scores
        ask = self._final_decision("summary", P.summary(ctx.stage, path))
        return ask
