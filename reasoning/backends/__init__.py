"""LLM backends: one chat protocol, an OpenAI-compatible client, an in-process llama.cpp model."""

from .base import (
    BACKEND_FILE,
    BackendError,
    CachedBackend,
    CallCounter,
    CallStats,
    ChatBackend,
    ChatRequest,
    ChatResponse,
    TextChat,
    TokenLogprob,
    backend_url,
    known_model,
    request_key,
    write_json_atomic,
)
from .gguf import llama_cpp_available, smollm2_gguf_path

__all__ = [
    "BACKEND_FILE",
    "BackendError",
    "CachedBackend",
    "CallCounter",
    "CallStats",
    "ChatBackend",
    "ChatRequest",
    "ChatResponse",
    "TextChat",
    "TokenLogprob",
    "backend_url",
    "known_model",
    "request_key",
    "write_json_atomic",
    "llama_cpp_available",
    "smollm2_gguf_path",
    "make_backend",
]


def make_backend(
    kind: str = "openai",
    *,
    cache_dir: str | None = None,
    cache_mode: str = "read_write",
    **kwargs,
) -> ChatBackend:
    """Build a backend by name: ``openai`` (any OpenAI-compatible server, vLLM) or
    ``llama_cpp`` (in-process GGUF); optionally wrapped in a disk cache."""
    if kind == "openai":
        from .openai_backend import OpenAIBackend

        backend: ChatBackend = OpenAIBackend(**kwargs)
    elif kind in ("llama_cpp", "llama-cpp", "local"):
        from .llama_cpp_backend import LlamaCppBackend

        backend = LlamaCppBackend(**kwargs)
    else:
        raise ValueError(f"unknown LLM backend kind {kind!r}; use 'openai' or 'llama_cpp'")
    if cache_dir is not None:
        backend = CachedBackend(backend, cache_dir, cache_mode)
    return backend
