"""The one chat protocol every LLM backend speaks, plus caching and call counting.

A backend turns a :class:`ChatRequest` (OpenAI chat-completions shaped messages,
temperature, seed, token limit, log-probability flag, stop strings) into a
:class:`ChatResponse`. Temperature 0 with a fixed seed gives repeatable
answers on the backends shipped here.

Wrappers compose around any backend:

- :class:`CachedBackend` stores every response on disk, keyed by a canonical
  JSON hash of (backend model id, full request), so a sweep can be replayed
  without a server (``mode="replay_only"`` raises on a miss).
- :class:`CallCounter` counts calls, tokens and wall seconds; a policy resets
  it at the start of every decision.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import os
import tempfile
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Protocol, runtime_checkable

Message = dict[str, Any]  # {"role": "system"|"user"|"assistant", "content": str | list[part]}


class BackendError(RuntimeError):
    """The backend could not answer: server down, timeout, bad reply, cache miss."""

    def __init__(self, message: str, *, url: str | None = None, kind: str = "error") -> None:
        super().__init__(message)
        self.url = url
        self.kind = kind  # unreachable | timeout | http | cache_miss | model | error


@dataclass(frozen=True)
class ChatRequest:
    """One chat-completion request; every field is part of the cache key."""

    messages: tuple[Message, ...]
    temperature: float = 0.0
    seed: int = 0
    max_tokens: int = 64
    logprobs: bool = False
    top_logprobs: int = 0  # alternatives per generated token when logprobs is set
    stop: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        if not self.messages:
            raise ValueError("ChatRequest needs at least one message")
        for i, m in enumerate(self.messages):
            if not isinstance(m, dict) or "role" not in m or "content" not in m:
                raise ValueError(f"ChatRequest.messages[{i}] must be a dict with role and content")
        if self.max_tokens < 1:
            raise ValueError(f"ChatRequest.max_tokens must be >= 1, got {self.max_tokens}")

    def to_json(self) -> dict[str, Any]:
        return {
            "messages": [dict(m) for m in self.messages],
            "temperature": float(self.temperature),
            "seed": int(self.seed),
            "max_tokens": int(self.max_tokens),
            "logprobs": bool(self.logprobs),
            "top_logprobs": int(self.top_logprobs),
            "stop": list(self.stop),
        }


@dataclass(frozen=True)
class TokenLogprob:
    """Log-probability of one generated token, with the top alternatives."""

    token: str
    logprob: float
    top: tuple[tuple[str, float], ...] = ()


@dataclass(frozen=True)
class ChatResponse:
    text: str
    prompt_tokens: int
    completion_tokens: int
    latency_s: float
    finish_reason: str = ""
    model: str = ""
    logprobs: tuple[TokenLogprob, ...] | None = None  # None where the backend offers none
    cached: bool = False

    def to_json(self) -> dict[str, Any]:
        d = dataclasses.asdict(self)
        if self.logprobs is not None:
            d["logprobs"] = [
                {"token": t.token, "logprob": t.logprob, "top": [list(x) for x in t.top]}
                for t in self.logprobs
            ]
        return d

    @staticmethod
    def from_json(d: dict[str, Any]) -> ChatResponse:
        lp = d.get("logprobs")
        logprobs = None
        if lp is not None:
            logprobs = tuple(
                TokenLogprob(
                    t["token"], float(t["logprob"]), tuple((a, float(b)) for a, b in t["top"])
                )
                for t in lp
            )
        return ChatResponse(
            text=d["text"],
            prompt_tokens=int(d["prompt_tokens"]),
            completion_tokens=int(d["completion_tokens"]),
            latency_s=float(d["latency_s"]),
            finish_reason=d.get("finish_reason", ""),
            model=d.get("model", ""),
            logprobs=logprobs,
            cached=bool(d.get("cached", False)),
        )


@runtime_checkable
class ChatBackend(Protocol):
    """What a policy or head needs from an LLM."""

    model_id: str  # names the model; part of the cache key
    supports_vision: bool  # accepts image_url content parts

    def complete(self, request: ChatRequest) -> ChatResponse: ...


def request_key(model_id: str, request: ChatRequest) -> str:
    """SHA-256 of the canonical JSON of (model id, request)."""
    payload = {"model": model_id, "request": request.to_json()}
    blob = json.dumps(payload, sort_keys=True, separators=(",", ":"), ensure_ascii=False)
    return hashlib.sha256(blob.encode("utf-8")).hexdigest()


CACHE_MODES = ("read_write", "replay_only")


class CachedBackend:
    """A disk cache of responses around another backend.

    ``mode="read_write"``: hits come from disk, misses go to ``inner`` and are
    stored. ``mode="replay_only"``: nothing reaches a server (``inner`` may be
    None, then ``model_id`` must be given); a miss raises :class:`BackendError`.
    """

    def __init__(
        self,
        inner: ChatBackend | None,
        directory: str | os.PathLike[str],
        mode: str = "read_write",
        *,
        model_id: str | None = None,
    ) -> None:
        if mode not in CACHE_MODES:
            raise ValueError(f"CachedBackend mode must be one of {CACHE_MODES}, got {mode!r}")
        if inner is None and (mode != "replay_only" or model_id is None):
            raise ValueError(
                "CachedBackend without an inner backend needs replay_only and model_id"
            )
        self.inner = inner
        self.mode = mode
        self.directory = Path(directory)
        self.directory.mkdir(parents=True, exist_ok=True)
        self._model_id = model_id  # None: asked of ``inner`` on first use (no call here)
        self.supports_vision = bool(getattr(inner, "supports_vision", False))
        self.hits = 0
        self.misses = 0

    @property
    def model_id(self) -> str:
        if self._model_id is None:
            self._model_id = self.inner.model_id  # type: ignore[union-attr]
        return self._model_id

    def _path(self, key: str) -> Path:
        return self.directory / key[:2] / f"{key}.json"

    def complete(self, request: ChatRequest) -> ChatResponse:
        key = request_key(self.model_id, request)
        path = self._path(key)
        if path.exists():
            try:
                stored = json.loads(path.read_text(encoding="utf-8"))
                response = ChatResponse.from_json(stored["response"])
            except (OSError, ValueError, KeyError) as exc:
                raise BackendError(f"corrupt cache entry {path}: {exc}", kind="cache_miss") from exc
            self.hits += 1
            return dataclasses.replace(response, cached=True)
        if self.mode == "replay_only" or self.inner is None:
            raise BackendError(
                f"replay_only cache {self.directory} has no entry {key[:12]} for model "
                f"'{self.model_id}' (first message: {_preview(request)})",
                kind="cache_miss",
            )
        response = self.inner.complete(request)
        self.misses += 1
        record = {
            "model": self.model_id,
            "request": request.to_json(),
            "response": response.to_json(),
        }
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=path.parent, suffix=".tmp")
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            json.dump(record, f, ensure_ascii=False)
        os.replace(tmp, path)  # atomic: a concurrent reader never sees half a file
        return response


def _preview(request: ChatRequest, n: int = 60) -> str:
    content = request.messages[-1]["content"]
    text = content if isinstance(content, str) else json.dumps(content)[:n]
    return repr(text[:n])


@dataclass
class CallStats:
    calls: int = 0
    cached_calls: int = 0
    prompt_tokens: int = 0
    completion_tokens: int = 0
    llm_seconds: float = 0.0
    errors: list[str] = field(default_factory=list)

    def as_info(self) -> dict[str, Any]:
        return {
            "calls": self.calls,
            "cached_calls": self.cached_calls,
            "prompt_tokens": self.prompt_tokens,
            "completion_tokens": self.completion_tokens,
            "llm_seconds": round(self.llm_seconds, 4),
        }


class CallCounter:
    """Counts calls, tokens and seconds through a backend; ``reset()`` per decision.

    Failed calls count as calls too (they cost time) and their error text is kept.
    """

    def __init__(self, inner: ChatBackend) -> None:
        self.inner = inner
        self.supports_vision = bool(getattr(inner, "supports_vision", False))
        self.stats = CallStats()
        self._lock = threading.Lock()

    @property
    def model_id(self) -> str:
        return self.inner.model_id

    def reset(self) -> None:
        with self._lock:
            self.stats = CallStats()

    def complete(self, request: ChatRequest) -> ChatResponse:
        t0 = time.perf_counter()
        try:
            response = self.inner.complete(request)
        except BackendError as exc:
            with self._lock:
                self.stats.calls += 1
                self.stats.llm_seconds += time.perf_counter() - t0
                self.stats.errors.append(str(exc))
            raise
        with self._lock:
            self.stats.calls += 1
            self.stats.cached_calls += int(response.cached)
            self.stats.prompt_tokens += response.prompt_tokens
            self.stats.completion_tokens += response.completion_tokens
            self.stats.llm_seconds += time.perf_counter() - t0
        return response
