"""Seed derivation: every random stream derives from the scenario's ``random_seed``.

``derive_rng(seed, "human", "person_01")`` always gives the same numpy Generator for
the same seed and names, independent of the order streams are created in and of
Python's hash randomisation. No Drake import here.
"""

from __future__ import annotations

import hashlib

import numpy as np


def _name_key(name: str | int) -> int:
    """A stable 32-bit key for a stream name (``hash()`` is salted per process)."""
    if isinstance(name, int) and not isinstance(name, bool):
        if name < 0:
            raise ValueError(f"stream keys must be non-negative integers or strings, got {name}")
        return name
    digest = hashlib.sha256(str(name).encode("utf-8")).digest()
    return int.from_bytes(digest[:4], "little")


def seed_sequence(seed: int, *names: str | int) -> np.random.SeedSequence:
    """The SeedSequence of the stream ``names`` under the root ``seed``."""
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"random_seed must be a non-negative integer, got {seed!r}")
    return np.random.SeedSequence(entropy=int(seed), spawn_key=tuple(_name_key(n) for n in names))


def derive_rng(seed: int, *names: str | int) -> np.random.Generator:
    """A numpy Generator for the stream ``names`` (e.g. ``"planning", day``) under ``seed``."""
    return np.random.default_rng(seed_sequence(seed, *names))


def derive_seed(seed: int, *names: str | int) -> int:
    """A 31-bit integer seed for libraries that take one (OMPL, torch, Drake RandomGenerator)."""
    return int(seed_sequence(seed, *names).generate_state(1, dtype=np.uint32)[0] & 0x7FFFFFFF)
