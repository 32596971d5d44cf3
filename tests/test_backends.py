"""LLM backends: the chat protocol, the disk cache, call counting, the two real backends."""

from __future__ import annotations

import time

import pytest
from pact_drake.reasoning.backends import (
    BackendError,
    CachedBackend,
    CallCounter,
    ChatRequest,
    llama_cpp_available,
    make_backend,
    request_key,
)
from pact_drake.reasoning.backends.openai_backend import OpenAIBackend
from pact_drake.reasoning.backends.server import free_port

from tests.fixtures.llm_server import llm_server  # noqa: F401  (session fixture)

QUESTION = ({"role": "user", "content": "Name one fruit. Answer with one word."},)


def test_request_validation_names_the_field():
    with pytest.raises(ValueError, match="at least one message"):
        ChatRequest(messages=())
    with pytest.raises(ValueError, match=r"messages\[0\]"):
        ChatRequest(messages=({"text": "hi"},))
    with pytest.raises(ValueError, match="max_tokens"):
        ChatRequest(messages=QUESTION, max_tokens=0)


def test_request_key_is_canonical():
    a = ChatRequest(messages=({"role": "user", "content": "x"},), seed=1)
    b = ChatRequest(messages=({"content": "x", "role": "user"},), seed=1)  # key order differs
    assert request_key("m", a) == request_key("m", b)
    assert request_key("m", a) != request_key("m", ChatRequest(messages=a.messages, seed=2))
    assert request_key("m", a) != request_key("other-model", a)
    assert len(request_key("m", a)) == 64


def test_unreachable_server_gives_a_clear_error_naming_the_url():
    port = free_port()
    url = f"http://127.0.0.1:{port}/v1"
    backend = OpenAIBackend(base_url=url, model="any", timeout_s=2.0, max_retries=1, backoff_s=0.01)
    t0 = time.perf_counter()
    with pytest.raises(BackendError, match="unreachable") as err:
        backend.complete(ChatRequest(messages=QUESTION, max_tokens=4))
    assert err.value.url == url and url in str(err.value)
    assert err.value.kind == "unreachable"
    assert "2 tries" in str(err.value)
    assert time.perf_counter() - t0 < 10.0


def test_settings_come_from_the_environment(monkeypatch):
    monkeypatch.setenv("PACT_LLM_BASE_URL", "http://127.0.0.1:9/v1/")
    monkeypatch.setenv("PACT_LLM_MODEL", "qwen-test")
    monkeypatch.setenv("PACT_LLM_VISION", "1")
    backend = make_backend("openai")
    assert backend.base_url == "http://127.0.0.1:9/v1"
    assert backend.model_id == "qwen-test"
    assert backend.supports_vision
    with pytest.raises(ValueError, match="unknown LLM backend"):
        make_backend("nope")


def test_llama_threads_come_from_the_environment(monkeypatch):
    from pact_drake.reasoning.backends.llama_cpp_backend import LlamaCppConfig
    from pact_drake.reasoning.backends.server import LlamaServer, ServerConfig

    monkeypatch.delenv("PACT_LLM_THREADS", raising=False)
    assert ServerConfig().n_threads == 2 and LlamaCppConfig().n_threads == 2
    monkeypatch.setenv("PACT_LLM_THREADS", "1")
    assert ServerConfig().n_threads == 1 and LlamaCppConfig().n_threads == 1
    assert ServerConfig(n_threads=3).n_threads == 3  # an explicit value wins
    args = LlamaServer(model_path="model.gguf", port=free_port()).command()
    assert args[args.index("--n_threads") + 1] == "1"
    monkeypatch.setenv("PACT_LLM_THREADS", "many")
    with pytest.raises(ValueError, match="PACT_LLM_THREADS='many'"):
        ServerConfig()


def test_cache_modes_are_checked(tmp_path):
    with pytest.raises(ValueError, match="mode"):
        CachedBackend(None, tmp_path, "write_only", model_id="m")
    with pytest.raises(ValueError, match="replay_only"):
        CachedBackend(None, tmp_path, "read_write")
    replay = CachedBackend(None, tmp_path, "replay_only", model_id="m")
    with pytest.raises(BackendError, match="replay_only cache") as err:
        replay.complete(ChatRequest(messages=QUESTION))
    assert err.value.kind == "cache_miss"


# ----------------------------------------------------------- against a real server


@pytest.mark.llm
def test_openai_backend_is_repeatable_and_counts_tokens(llm_server):  # noqa: F811
    backend = OpenAIBackend(base_url=llm_server.base_url, timeout_s=120.0)
    assert backend.model_id == llm_server.model_id
    request = ChatRequest(messages=QUESTION, temperature=0.0, seed=7, max_tokens=8)
    first = backend.complete(request)
    second = backend.complete(request)
    assert first.text and first.text == second.text
    assert first.prompt_tokens > 5 and 1 <= first.completion_tokens <= 8
    assert first.latency_s > 0 and not first.cached
    assert first.finish_reason in ("stop", "length")


@pytest.mark.llm
def test_logprobs_where_offered(llm_server):  # noqa: F811
    # The test server runs without --logits_all: no logprobs, and the backend says so
    # instead of failing.
    backend = OpenAIBackend(base_url=llm_server.base_url, timeout_s=120.0)
    r = backend.complete(
        ChatRequest(messages=QUESTION, max_tokens=3, logprobs=True, top_logprobs=3)
    )
    assert r.text and r.logprobs is None
    assert backend.logprobs_offered is False


@pytest.mark.llm
def test_cache_replays_without_the_server(llm_server, tmp_path):  # noqa: F811
    live = OpenAIBackend(base_url=llm_server.base_url, timeout_s=120.0)
    cached = CachedBackend(live, tmp_path, "read_write")
    request = ChatRequest(messages=QUESTION, seed=3, max_tokens=6)
    fresh = cached.complete(request)
    again = cached.complete(request)
    assert (cached.misses, cached.hits) == (1, 1)
    assert not fresh.cached and again.cached and again.text == fresh.text
    replay = CachedBackend(None, tmp_path, "replay_only", model_id=live.model_id)
    replayed = replay.complete(request)
    assert replayed.text == fresh.text and replayed.cached
    assert replayed.prompt_tokens == fresh.prompt_tokens
    with pytest.raises(BackendError, match="no entry"):
        replay.complete(ChatRequest(messages=QUESTION, seed=4, max_tokens=6))


@pytest.mark.llm
def test_call_counter_counts_and_resets(llm_server):  # noqa: F811
    counter = CallCounter(OpenAIBackend(base_url=llm_server.base_url, timeout_s=120.0))
    for seed in (1, 2):
        counter.complete(ChatRequest(messages=QUESTION, seed=seed, max_tokens=4))
    stats = counter.stats
    assert stats.calls == 2 and stats.prompt_tokens > 10 and stats.completion_tokens >= 2
    assert stats.llm_seconds > 0
    counter.reset()
    assert counter.stats.calls == 0 and counter.stats.prompt_tokens == 0


@pytest.mark.llm
@pytest.mark.skipif(not llama_cpp_available(), reason="llama_cpp is not importable (llm extra)")
def test_llama_cpp_backend_in_process():
    from pact_drake.reasoning.backends.llama_cpp_backend import LlamaCppBackend

    backend = LlamaCppBackend(n_threads=2, n_ctx=512, logits_all=True)
    request = ChatRequest(messages=QUESTION, seed=11, max_tokens=5, logprobs=True, top_logprobs=3)
    a = backend.complete(request)
    b = backend.complete(request)
    assert a.text and a.text == b.text
    assert a.logprobs is not None and len(a.logprobs) == a.completion_tokens
    assert all(t.logprob <= 0.0 and len(t.top) >= 1 for t in a.logprobs)
    with pytest.raises(BackendError, match="text-only"):
        backend.complete(
            ChatRequest(messages=({"role": "user", "content": [{"type": "text", "text": "hi"}]},))
        )
