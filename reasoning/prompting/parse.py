"""Strict parsers of model answers, and the documented fallback decision.

A parser returns ``None`` when the text does not hold exactly what the
prompt asked for; the policy then records the text (``info["raw"]``), counts
it (``info["parse_failures"]``) and uses a fallback.

Fallback rule (:func:`fallback_ask`): when the final decision cannot be read
(garbage answer, cut answer, server down or too slow), the robot asks iff the
head's best candidate scores below ``threshold`` (0.5 by default), or there
is no candidate at all, and at least one question of today's budget is left.
A confident head acts; an unsure one asks while it still may.
"""

from __future__ import annotations

import re

from pact_drake.world import Stage

from ..ask_policy import AskContext
from .prompts import ASK_SENTENCE, NO_ASK_SENTENCE

ASK = "Ask"
NO_ASK = "NoAsk"
DECISIONS = (ASK, NO_ASK)


def _norm(text: str) -> str:
    """Lower case, straight quotes, single spaces, no punctuation."""
    text = text.lower().replace("\u2019", "'")
    text = re.sub(r"[^a-z0-9' ]+", " ", text)
    return " ".join(text.split())


_NO_ASK_FORMS = (_norm(NO_ASK_SENTENCE), "i don't need to ask a question")
_LABEL_FORMS = {"ask": True, "noask": False, "no ask": False, "no_ask": False, "don't ask": False}


def parse_decision(text: str, stage: str) -> bool | None:
    """True = ask, False = do not ask, None = not parseable.

    Accepted: exactly one of the two rule sentences (the stage's ask question or
    "I do not need to ask a question."), case and punctuation aside; or the
    whole answer being a bare label (Ask / NoAsk / No ask). Both sentences, or
    neither, is a failure.
    """
    if stage not in Stage.ALL:
        raise ValueError(f"parse_decision: unknown stage {stage!r}")
    norm = _norm(text)
    if not norm:
        return None
    has_no_ask = any(f in norm for f in _NO_ASK_FORMS)
    has_ask = _norm(ASK_SENTENCE[stage]) in norm
    if has_ask != has_no_ask:
        return has_ask
    if has_ask and has_no_ask:
        return None
    bare = text.strip().strip(".!\"'` ").lower()
    return _LABEL_FORMS.get(bare)


def parse_prefixed(text: str, prefix: str) -> str | None:
    """The rest of the first line that starts with ``prefix`` (case aside), stripped."""
    pattern = re.compile(rf"^\s*[*#>\-]*\s*{re.escape(prefix)}\s*[:\-]\s*(.+?)\s*$", re.I | re.M)
    m = pattern.search(text)
    if not m:
        return None
    value = m.group(1).strip().strip("[]<>\"' ")
    return value or None


def parse_numbered(text: str, prefix: str = "Q", n: int = 3) -> list[str | None]:
    """``Q1: ..`` .. ``Qn: ..`` lines; missing ones are None."""
    return [parse_prefixed(text, f"{prefix}{i}") for i in range(1, n + 1)]


def parse_score(text: str) -> int | None:
    """A ToT branch score: the answer must be a single digit 0, 1 or 2 (a trailing
    "pts"/"points"/"." is tolerated)."""
    m = re.fullmatch(r"\s*\**\s*([012])\s*\**\s*(?:pts?|points?)?\s*\.?\s*", text, re.I)
    return int(m.group(1)) if m else None


def parse_remaining(text: str) -> tuple[str, ...] | None:
    """The ``Remaining:`` line of UoT as a tuple of decisions (order Ask, NoAsk)."""
    value = parse_prefixed(text, "Remaining")
    if value is None:
        return None
    tokens = {_norm(t).replace(" ", "") for t in re.split(r"[,/&]|\band\b", value)}
    tokens.discard("")
    out = []
    if "ask" in tokens:
        out.append(ASK)
    if tokens & {"noask", "no_ask", "notask", "dontask"}:
        out.append(NO_ASK)
    if not out or len(out) != len(tokens):
        return None
    return tuple(out)


def fallback_ask(ctx: AskContext, threshold: float = 0.5) -> bool:
    """The documented fallback decision (see the module docstring)."""
    if ctx.budget_left <= 0:
        return False
    if not ctx.candidates:
        return True
    return max(c.score for c in ctx.candidates) < threshold
