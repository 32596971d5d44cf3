"""Data-only model files (Fetch, scenes, objects, humanoid, vocabularies).

Shipped as package data; always locate files through :func:`model_path`,
never by paths relative to the checkout.
"""

from __future__ import annotations

from pathlib import Path

MODELS_DIR = Path(__file__).resolve().parent


def model_path(*parts: str) -> Path:
    """Absolute path of a file under ``models/``; raises if it is missing."""
    path = MODELS_DIR.joinpath(*parts)
    if not path.exists():
        raise FileNotFoundError(f"model file not found: models/{'/'.join(parts)} ({path})")
    return path
