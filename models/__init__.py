"""Data-only model files (Fetch, scenes, objects, humanoid, vocabularies).

Installed as package data of ``pact_drake.models`` and found through
:mod:`importlib.resources`; always locate files through :func:`model_path`,
never by paths relative to the checkout.
"""

from __future__ import annotations

from importlib.resources import files
from pathlib import Path

import yaml

# The safe YAML loader for data files: libyaml's parser where PyYAML has it (the same
# objects as yaml.SafeLoader, about 7x faster).
SAFE_LOADER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)

_ROOT = files(__name__)
if not isinstance(_ROOT, Path):  # Drake, MiniLM and YAML readers need real files
    raise ImportError(f"pact_drake.models must be installed as files, not in an archive ({_ROOT})")
MODELS_DIR = _ROOT.resolve()


def model_path(*parts: str) -> Path:
    """Absolute path of a file under ``models/``; raises if it is missing."""
    path = MODELS_DIR.joinpath(*parts)
    if not path.exists():
        raise FileNotFoundError(f"model file not found: models/{'/'.join(parts)} ({path})")
    return path
