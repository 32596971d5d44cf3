"""The one chat protocol every LLM backend speaks, plus caching and call counting.

A backend turns a :class:`ChatRequest` (OpenAI chat-completions shaped messages,
temperature, seed, token limit, log-probability flag, stop strings) into a
:class:`ChatResponse`. Temperature 0 with a fixed seed gives repeatable
answers on the backends shipped here.

Wrappers compose around any backend:

- :class:`CachedBackend` stores every response on disk, keyed by a canonical
  JSON hash of (backend model id, full request), so a sweep can be replayed
  without a server (``mode="replay_only"`` raises on a miss, naming the prompt
  key). The directory's ``backend.json`` names the model and server that
  answered, so a replay needs neither.
- :class:`CallCounter` counts calls, tokens and wall seconds and names the model
  and server that answered; a policy resets it at the start of every decision.
- :class:`TextChat` is the plain ``messages -> text`` call of a backend, for
  callers that cannot import this package (the LLM-driven person in ``human/``).

Every file here is written atomically (:func:`write_json_atomic`).
"""

from __future__ import annotations

import contextlib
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
BACKEND_FILE = "backend.json"  # in a cache directory: the model and server that answered


def write_json_atomic(path: Path, data: Any) -> None:
    """Write ``data`` as JSON to ``path`` so that a concurrent reader never sees half a file."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            json.dump(data, f, ensure_ascii=False)
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise


def backend_url(backend: Any) -> str:
    """Where a backend's answers come from (its ``base_url``), '' when it does not say."""
    return str(getattr(backend, "base_url", "") or "")


def known_model(backend: Any) -> str | None:
    """A backend's model id where it is known without asking a server, else None."""
    while backend is not None:
        for attr in ("_model_id", "_model"):  # CachedBackend, OpenAIBackend (lazy ids)
            if getattr(backend, attr, None):
                return str(getattr(backend, attr))
        if isinstance(vars(backend).get("model_id"), str):  # a plain attribute: llama.cpp
            return vars(backend)["model_id"]
        backend = getattr(backend, "inner", None)
    return None


class CachedBackend:
    """A disk cache of responses around another backend.

    ``mode="read_write"``: hits come from disk, misses go to ``inner`` and are
    stored. ``mode="replay_only"``: nothing reaches a server (``inner`` may be
    None); a miss raises :class:`BackendError` (kind ``cache_miss``) naming the
    prompt key. Without ``inner`` the model id is ``model_id`` or, when that is
    None, the one the directory's ``backend.json`` recorded.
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
        if inner is None and mode != "replay_only":
            raise ValueError("CachedBackend without an inner backend needs mode replay_only")
        self.inner = inner
        self.mode = mode
        self.directory = Path(directory)
        self._recorded = self._read_backend_file()
        if inner is None and model_id is None:
            models = sorted({m["model"] for m in self._recorded})
            if len(models) != 1:
                found = f"models {models}" if models else f"no {BACKEND_FILE}"
                raise ValueError(
                    f"replay_only cache {self.directory}: {found}; name the model "
                    "(model_id, PACT_LLM_MODEL) to replay")
            model_id = models[0]
        if mode == "read_write":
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

    @property
    def base_url(self) -> str:
        """The server behind the cache: ``inner``'s, else the one recorded for the model."""
        if self.inner is not None:
            return backend_url(self.inner)
        urls = [m.get("base_url", "") for m in self._recorded if m["model"] == self.model_id]
        return urls[0] if urls else ""

    def _read_backend_file(self) -> list[dict[str, str]]:
        path = self.directory / BACKEND_FILE
        if not path.is_file():
            return []
        try:
            entries = json.loads(path.read_text(encoding="utf-8"))["backends"]
            return [{"model": str(e["model"]), "base_url": str(e.get("base_url", ""))}
                    for e in entries]
        except (OSError, ValueError, KeyError, TypeError) as exc:
            raise BackendError(f"corrupt {path}: {exc}", kind="cache_miss") from exc

    def _note_backend(self) -> None:
        entry = {"model": self.model_id, "base_url": self.base_url}
        if entry in self._recorded:
            return
        self._recorded = [*self._read_backend_file(), entry]  # another process may add one
        unique = [dict(t) for t in dict.fromkeys(tuple(sorted(e.items()))
                                                 for e in self._recorded)]
        write_json_atomic(self.directory / BACKEND_FILE, {"backends": unique})
        self._recorded = unique

    def path_of(self, key: str) -> Path:
        """The file of one prompt key."""
        return self.directory / key[:2] / f"{key}.json"

    def complete(self, request: ChatRequest) -> ChatResponse:
        key = request_key(self.model_id, request)
        path = self.path_of(key)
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
                f"replay_only cache {self.directory} has no entry for prompt key {key} "
                f"(model '{self.model_id}', last message {_preview(request)}): this request "
                "was never recorded; record it first (--llm-cache read_write with a server)",
                kind="cache_miss",
            )
        response = self.inner.complete(request)
        self.misses += 1
        record = {
            "model": self.model_id,
            "base_url": self.base_url,
            "request": request.to_json(),
            "response": response.to_json(),
        }
        self._note_backend()
        write_json_atomic(path, record)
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
    model: str | None = None  # the model id that answered (None: no call answered)
    base_url: str = ""  # the server that answered

    def as_info(self) -> dict[str, Any]:
        info: dict[str, Any] = {
            "calls": self.calls,
            "cached_calls": self.cached_calls,
            "prompt_tokens": self.prompt_tokens,
            "completion_tokens": self.completion_tokens,
            "llm_seconds": round(self.llm_seconds, 4),
        }
        if self.model is not None:
            info["llm_model"] = self.model
            info["llm_url"] = self.base_url
        return info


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

    @property
    def base_url(self) -> str:
        return backend_url(self.inner)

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
            self.stats.model = self.inner.model_id  # resolved by the call that answered
            self.stats.base_url = backend_url(self.inner)
        return response


class TextChat:
    """``chat(messages, temperature=, max_tokens=, seed=) -> text`` through a backend."""

    def __init__(self, backend: ChatBackend) -> None:
        self.backend = backend

    @property
    def model_id(self) -> str:
        return self.backend.model_id

    def __call__(self, messages: list[Message], *, temperature: float, max_tokens: int,
                 seed: int) -> str:
        request = ChatRequest(messages=tuple(messages), temperature=temperature, seed=seed,
                              max_tokens=max_tokens)
        return self.backend.complete(request).text
