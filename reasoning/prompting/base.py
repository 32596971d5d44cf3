"""What every prompting ask policy shares: config, calls, accounting, fallback.

A subclass implements :meth:`PromptingPolicy._reason`, which makes its LLM
calls through :meth:`PromptingPolicy._call` and returns the parsed final
decision (None when the final answer could not be parsed). ``decide`` wraps
it: it resets the per-decision :class:`~reasoning.backends.CallCounter`,
turns a :class:`~reasoning.backends.BackendError` or an unparseable answer
into the documented fallback (:func:`~reasoning.prompting.parse.fallback_ask`)
and fills ``AskDecision.info`` with calls, tokens, wall seconds, parse
failures and raw failed texts.
"""

from __future__ import annotations

import dataclasses
import logging
import math
import time
import zlib
from dataclasses import dataclass
from typing import Any

from pact_drake.world import Stage

from ..ask_policy import AskContext, AskDecision, AskPolicy
from ..backends.base import BackendError, CallCounter, ChatBackend, ChatRequest, ChatResponse
from .parse import fallback_ask, parse_decision
from .prompts import NO_ASK_SENTENCE, PromptLimits, system_message

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class PromptingConfig:
    """Settings of the prompting ask policies (defaults = the paper's structure)."""

    temperature: float = 0.0  # 0 + the per-call seed: repeatable answers
    decision_max_tokens: int = 24  # the final Ask/NoAsk answer
    step_max_tokens: int = 48  # intermediate reasoning (sub-questions, analyses)
    score_max_tokens: int = 4  # ToT branch score (one digit)
    turns: int = 2  # T of ProactiveCoT and UoT
    depth: int = 2  # D of ToT
    breadth: int = 2  # B of ToT
    uot_checks: int = 3  # verification steps per UoT turn
    history_items: int = 4  # retrieved records shown in the prompt
    max_candidates: int = 6  # candidates shown in the prompt
    use_logprobs: bool = True  # single-step: P(ask) from the first answer token, where offered
    top_logprobs: int = 5
    fallback_threshold: float = 0.5  # fallback_ask: ask iff top score < this and budget left
    raw_chars: int = 300  # characters of a failed answer kept in info["raw"]
    trace_chars: int = 160  # characters per step kept in info["trace"]

    def __post_init__(self) -> None:
        for name in (
            "decision_max_tokens",
            "step_max_tokens",
            "score_max_tokens",
            "turns",
            "depth",
            "breadth",
            "uot_checks",
        ):
            if getattr(self, name) < 1:
                raise ValueError(f"PromptingConfig.{name} must be >= 1, got {getattr(self, name)}")

    @property
    def limits(self) -> PromptLimits:
        return PromptLimits(history_items=self.history_items, max_candidates=self.max_candidates)


def coerce_config(config: Any) -> PromptingConfig:
    """Accept a PromptingConfig, a dict of its fields, an object with a
    ``prompting`` attribute (e.g. a robot config), or None (defaults)."""
    if config is None:
        return PromptingConfig()
    if isinstance(config, PromptingConfig):
        return config
    inner = getattr(config, "prompting", None)
    if inner is not None:
        return coerce_config(inner)
    if isinstance(config, dict):
        names = {f.name for f in dataclasses.fields(PromptingConfig)}
        unknown = sorted(set(config) - names)
        if unknown:
            raise ValueError(f"PromptingConfig: unknown fields {unknown}")
        return PromptingConfig(**config)
    return PromptingConfig()  # another component's config: no prompting fields in it


def call_seed(seed: int, ctx: AskContext, index: int) -> int:
    """A per-call seed from the policy seed, the decision point and the call index."""
    key = f"{seed}|{ctx.state.day}|{ctx.state.hour}|{ctx.stage}|{index}"
    return zlib.crc32(key.encode()) & 0x7FFFFFFF


class PromptingPolicy(AskPolicy):
    """Base class of ASK-ZeroShot .. ASK-UoT."""

    name = "prompting"
    max_calls = 1  # per decision under the default config (the paper's table)

    def __init__(
        self, stage: str, seed: int, config: Any = None, backend: ChatBackend | None = None
    ) -> None:
        if stage not in (*Stage.ALL, "any"):
            raise ValueError(f"{type(self).__name__}: stage must be one of {Stage.ALL} or 'any'")
        if backend is None:
            raise ValueError(
                f"{self.name} needs an LLM backend (set PACT_LLM_BASE_URL for a vLLM / "
                "llama_cpp.server endpoint, or use the llama_cpp backend)"
            )
        self.stage = stage
        self.seed = int(seed)
        self.config = coerce_config(config)
        self.counter = backend if isinstance(backend, CallCounter) else CallCounter(backend)
        self._decision: dict[str, Any] = {}

    # -- one decision ----------------------------------------------------------

    def decide(self, ctx: AskContext) -> AskDecision:
        if self.stage != "any" and ctx.stage != self.stage:
            raise ValueError(f"{self.name} policy built for stage {self.stage!r} got {ctx.stage!r}")
        self.counter.reset()
        if ctx.budget_left <= 0:
            # b_t = 0 forces NoAsk whatever the model says (Algorithm 1), so the
            # model is not called: no question could follow its answer.
            info = {"method": self.name, "stage": ctx.stage, **self.counter.stats.as_info(),
                    "wall_s": 0.0, "parse_failures": 0, "raw": [], "fallback": None,
                    "trace": [], "skipped": "no_budget"}
            return AskDecision(ask=False, probability=None, info=info)
        self._decision = {
            "ctx": ctx,
            "index": 0,
            "parse_failures": 0,
            "raw": [],
            "trace": [],
            "probability": None,
        }
        t0 = time.perf_counter()
        fallback = None
        error = None
        try:
            ask = self._reason(ctx)
            if ask is None:
                fallback = "parse_failure"
        except BackendError as exc:
            ask = None
            fallback = "backend_error"
            error = str(exc)
            log.warning(
                "%s (%s stage, day %d %02d:00): %s",
                self.name,
                ctx.stage,
                ctx.state.day,
                ctx.state.hour,
                exc,
            )
        if ask is None:
            ask = fallback_ask(ctx, self.config.fallback_threshold)
        d = self._decision
        info: dict[str, Any] = {
            "method": self.name,
            "stage": ctx.stage,
            **self.counter.stats.as_info(),
            "wall_s": round(time.perf_counter() - t0, 4),
            "parse_failures": d["parse_failures"],
            "raw": list(d["raw"]),
            "fallback": fallback,
            "trace": list(d["trace"]),
        }
        if error is not None:
            info["backend_error"] = error
        for key in ("branch_scores", "reductions", "early_stop"):
            if key in d:
                info[key] = d[key]
        probability = d["probability"] if fallback is None else None
        return AskDecision(ask=bool(ask), probability=probability, info=info)

    def _reason(self, ctx: AskContext) -> bool | None:
        raise NotImplementedError

    # -- helpers for subclasses -------------------------------------------------

    def _system(self, ctx: AskContext) -> str:
        return system_message(ctx, self.config.limits)

    def _call(
        self, step: str, user: str, max_tokens: int, *, examples: tuple = (), logprobs: bool = False
    ) -> ChatResponse:
        """One LLM call: the shared system prefix, optional example turns, then ``user``."""
        d = self._decision
        ctx: AskContext = d["ctx"]
        messages = [
            {"role": "system", "content": self._system(ctx)},
            *examples,
            {"role": "user", "content": user},
        ]
        request = ChatRequest(
            messages=tuple(messages),
            temperature=self.config.temperature,
            seed=call_seed(self.seed, ctx, d["index"]),
            max_tokens=max_tokens,
            logprobs=logprobs,
            top_logprobs=self.config.top_logprobs if logprobs else 0,
        )
        d["index"] += 1
        response = self.counter.complete(request)
        d["trace"].append({"step": step, "text": response.text[: self.config.trace_chars]})
        return response

    def _failed(self, step: str, text: str) -> None:
        """Record an unparseable answer."""
        d = self._decision
        d["parse_failures"] += 1
        d["raw"].append({"step": step, "text": text[: self.config.raw_chars]})
        log.info("%s: unparseable %s answer: %r", self.name, step, text[:120])

    def _final_decision(
        self, step: str, user: str, *, examples: tuple = (), logprobs: bool = False
    ) -> bool | None:
        """The Ask/NoAsk call shared by every policy; None if unparseable."""
        ctx: AskContext = self._decision["ctx"]
        want_lp = logprobs and self.config.use_logprobs
        response = self._call(
            step, user, self.config.decision_max_tokens, examples=examples, logprobs=want_lp
        )
        ask = parse_decision(response.text, ctx.stage)
        if ask is None:
            self._failed(step, response.text)
        elif want_lp:
            self._decision["probability"] = ask_probability(response, ctx.stage)
        return ask


def ask_probability(response: ChatResponse, stage: str) -> float | None:
    """P(ask) from the first answer token: the ask sentence's first word against the
    no-ask sentence's, renormalized over the two (None if either is missing)."""
    from .prompts import ASK_SENTENCE

    if not response.logprobs or not response.text.strip():
        return None
    first_word = response.text.strip().strip("\"'").split()[0]
    if first_word not in (ASK_SENTENCE[stage].split()[0], NO_ASK_SENTENCE.split()[0]):
        return None  # the answer does not start with either sentence
    first = response.logprobs[0]
    alternatives = dict(first.top) if first.top else {first.token: first.logprob}
    ask_word = ASK_SENTENCE[stage].split()[0]
    no_word = NO_ASK_SENTENCE.split()[0]
    p_ask = sum(math.exp(lp) for t, lp in alternatives.items() if t.strip() == ask_word)
    p_no = sum(math.exp(lp) for t, lp in alternatives.items() if t.strip() == no_word)
    if p_ask + p_no <= 0.0:
        return None
    return p_ask / (p_ask + p_no)
