"""Suite-wide settings: offline model loading, deterministic threads."""

import os
import tempfile

import pytest

os.environ.setdefault("HF_HUB_OFFLINE", "1")
os.environ.setdefault("TRANSFORMERS_OFFLINE", "1")
os.environ.setdefault("TOKENIZERS_PARALLELISM", "false")
# The tests' own embedding store (pact_drake.embedding_store), not the user's.
os.environ.setdefault("PACT_EMBEDDING_CACHE", os.path.join(
    tempfile.mkdtemp(prefix="pact-test-embeddings-"), "embeddings.sqlite"))


@pytest.fixture
def one_torch_thread():
    """Tiny networks: one torch thread is fastest and avoids contention on shared CPUs."""
    import torch

    n = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(n)
