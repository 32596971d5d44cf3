"""Suite-wide settings: offline model loading, deterministic threads."""

import atexit
import os
import shutil
import tempfile

import pytest

os.environ.setdefault("HF_HUB_OFFLINE", "1")
os.environ.setdefault("TRANSFORMERS_OFFLINE", "1")
os.environ.setdefault("TOKENIZERS_PARALLELISM", "false")
# The tests' own embedding store (pact_drake.embedding_store), not the user's; the
# process that made it removes it at exit (a process started with the variable set,
# such as a test's subprocess, uses that store).
if "PACT_EMBEDDING_CACHE" not in os.environ:
    _store_dir = tempfile.mkdtemp(prefix="pact-test-embeddings-")
    atexit.register(shutil.rmtree, _store_dir, True)
    os.environ["PACT_EMBEDDING_CACHE"] = os.path.join(_store_dir, "embeddings.sqlite")


@pytest.fixture
def one_torch_thread():
    """Tiny networks: one torch thread is fastest and avoids contention on shared CPUs."""
    import torch

    n = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(n)
