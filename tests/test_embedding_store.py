"""The disk store of sentence embeddings (pact_drake.embedding_store): the same bits as
computing them, no model load where every text is stored, and a store that fails is
skipped, never trusted."""

import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

from pact_drake import embedding
from pact_drake.embedding_store import ENV, EmbeddingStore, default_path, fingerprint

TEXTS = ["put the mug in the sink", "a tidy bookshelf", "water the plants"]


def test_a_store_returns_what_was_put_for_its_key_only(tmp_path):
    path = tmp_path / "e.sqlite"
    store = EmbeddingStore(path, "k1", 4)
    v = np.array([0.1, 0.2, 0.3, 0.4], np.float32)
    store.put({"a": v})
    assert np.array_equal(EmbeddingStore(path, "k1", 4).get(["a", "b"])["a"], v)
    assert EmbeddingStore(path, "k2", 4).get(["a"]) == {}  # another setup's rows
    assert EmbeddingStore(path, "k1", 8).get(["a"]) == {}  # a vector of the wrong length
    store.put({"a": np.zeros(4, np.float32)})  # a stored text keeps its vector
    assert np.array_equal(store.get(["a"])["a"], v)


def test_fingerprints_and_paths(monkeypatch, tmp_path):
    assert fingerprint("pad 16") == fingerprint("pad 16") != fingerprint("pad 8")
    monkeypatch.setenv(ENV, "off")
    assert default_path() is None
    monkeypatch.setenv(ENV, str(tmp_path / "x.sqlite"))
    assert default_path() == tmp_path / "x.sqlite"
    monkeypatch.delenv(ENV)
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    assert default_path() == tmp_path / "pact-drake" / "embeddings.sqlite"


def test_a_store_that_cannot_open_is_skipped_with_a_warning(tmp_path, caplog):
    blocker = tmp_path / "a-file"
    blocker.write_text("not a folder")
    store = EmbeddingStore(blocker / "e.sqlite", "k", 4)
    assert store.get(["a"]) == {}
    store.put({"a": np.zeros(4, np.float32)})
    assert "not used" in caplog.text


def test_embed_with_a_broken_store_still_computes(monkeypatch, tmp_path):
    blocker = tmp_path / "a-file"
    blocker.write_text("")
    monkeypatch.setenv(ENV, str(blocker / "e.sqlite"))
    monkeypatch.setattr(embedding, "_cache", {})
    vectors = embedding.embed(TEXTS[:1])
    assert vectors.shape == (1, embedding.EMBEDDING_DIM)
    assert np.linalg.norm(vectors[0]) == pytest.approx(1.0, abs=1e-5)


_PROBE = textwrap.dedent("""
    import json, sys
    from pact_drake.embedding import embed
    vectors = embed(json.loads(sys.argv[1]))
    print(json.dumps({"bits": vectors.tobytes().hex(),
                      "loaded": "sentence_transformers" in sys.modules}))
""")


def _fresh_process(texts: list[str], cache: str) -> dict:
    env = {**os.environ, ENV: cache}
    out = subprocess.run([sys.executable, "-c", _PROBE, json.dumps(texts)], env=env,
                         capture_output=True, text=True, timeout=600, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


@pytest.mark.slow
def test_a_fresh_process_reads_the_same_bits_without_loading_the_model(tmp_path):
    cache = str(tmp_path / "e.sqlite")
    first = _fresh_process(TEXTS, cache)
    assert first["loaded"]  # nothing stored yet: the model computed them
    second = _fresh_process(list(reversed(TEXTS)) + TEXTS, cache)
    assert not second["loaded"]
    a = np.frombuffer(bytes.fromhex(first["bits"]), np.float32).reshape(3, -1)
    b = np.frombuffer(bytes.fromhex(second["bits"]), np.float32).reshape(6, -1)
    assert np.array_equal(b[3:], a) and np.array_equal(b[:3], a[::-1])
    # Positive control: without the store a fresh process loads the model again.
    off = _fresh_process(TEXTS, "off")
    assert off["loaded"] and off["bits"] == first["bits"]
    assert Path(cache).stat().st_size > 0
