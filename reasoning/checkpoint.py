"""Robot checkpoints: torch.save of plain tensors and numbers, loaded with
``weights_only=True``; a checkpoint for another model (version, shapes,
vocabulary, config) is refused with :class:`CheckpointError`."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import torch

CHECKPOINT_VERSION = 1
CHECKPOINT_FILE = "robot.pt"
HISTORY_FILE = "history.jsonl"


class CheckpointError(RuntimeError):
    """A checkpoint that does not match this robot (or is unreadable)."""


def save_checkpoint(directory: Path, payload: dict[str, Any], fingerprint: dict[str, Any]) -> Path:
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    path = directory / CHECKPOINT_FILE
    torch.save({"version": CHECKPOINT_VERSION, "fingerprint": fingerprint, **payload}, path)
    return path


def load_checkpoint(directory: Path, fingerprint: dict[str, Any]) -> dict[str, Any]:
    path = Path(directory) / CHECKPOINT_FILE
    if not path.exists():
        raise CheckpointError(f"no checkpoint at {path}")
    try:
        data = torch.load(path, weights_only=True)
    except Exception as err:  # unpickling refused or corrupt file
        raise CheckpointError(f"{path}: cannot be loaded safely: {err}") from err
    if not isinstance(data, dict) or data.get("version") != CHECKPOINT_VERSION:
        got = data.get("version") if isinstance(data, dict) else type(data).__name__
        raise CheckpointError(f"{path}: checkpoint version {got!r}, expected {CHECKPOINT_VERSION}")
    saved = data.get("fingerprint", {})
    for key, value in fingerprint.items():
        if saved.get(key) != value:
            raise CheckpointError(
                f"{path}: checkpoint '{key}' is {saved.get(key)!r}, this robot has {value!r}")
    return data
