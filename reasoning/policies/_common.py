"""Pieces the ask policies share: seeds, costs, checkpoint checks, file I/O."""

from __future__ import annotations

from pathlib import Path
from typing import Any, Protocol

import numpy as np
import torch

from pact_drake.world import Stage


class PolicyCheckpointError(ValueError):
    """A state dict that does not match the policy (kind, version, stage or shape)."""


class CostConfig(Protocol):
    """What the policies read from the robot's config (``reasoning.config.RobotConfig``)."""

    c_ask: float  # cost of interrupting the person with a question
    c_err: float  # cost of acting wrongly without asking


def check_stage(stage: str) -> str:
    if stage not in Stage.ALL:
        raise ValueError(f"ask policy stage must be one of {Stage.ALL}, got {stage!r}")
    return stage


def check_costs(config: Any) -> tuple[float, float]:
    """(c_ask, c_err) from ``config``, validated."""
    for attr in ("c_ask", "c_err"):
        if not hasattr(config, attr):
            raise ValueError(f"ask policy config {type(config).__name__} has no field {attr!r}")
    c_ask, c_err = float(config.c_ask), float(config.c_err)
    if not (np.isfinite(c_ask) and c_ask >= 0.0):
        raise ValueError(f"config.c_ask must be finite and >= 0, got {c_ask}")
    if not (np.isfinite(c_err) and c_err > 0.0):
        raise ValueError(f"config.c_err must be finite and > 0, got {c_err}")
    return c_ask, c_err


def policy_seed(seed: int, stage: str, salt: str) -> int:
    """A 63-bit seed for one policy instance: distinct per stage and policy kind."""
    words = [int(seed) & 0xFFFFFFFF, Stage.ALL.index(stage)] + [ord(c) for c in salt]
    return int(np.random.SeedSequence(words).generate_state(2, np.uint64)[0] >> np.uint64(1))


def check_header(state: Any, kind: str, version: int, stage: str) -> None:
    """Refuse a state dict of another policy kind, version or stage."""
    if not isinstance(state, dict):
        raise PolicyCheckpointError(f"{kind} checkpoint must be a dict, got {type(state).__name__}")
    if state.get("kind") != kind:
        raise PolicyCheckpointError(
            f"checkpoint is for policy kind {state.get('kind')!r}, this policy is {kind!r}"
        )
    if state.get("version") != version:
        raise PolicyCheckpointError(
            f"{kind} checkpoint version {state.get('version')!r} != supported version {version}"
        )
    if state.get("stage") != stage:
        raise PolicyCheckpointError(
            f"{kind} checkpoint is for stage {state.get('stage')!r}, this policy is {stage!r}"
        )


def load_module_state(module: torch.nn.Module, state: Any, kind: str, what: str) -> None:
    """``module.load_state_dict`` with shape mismatches turned into PolicyCheckpointError."""
    if not isinstance(state, dict):
        raise PolicyCheckpointError(f"{kind} checkpoint field {what!r} is not a state dict")
    own = module.state_dict()
    missing = sorted(set(own) - set(state))
    extra = sorted(set(state) - set(own))
    if missing or extra:
        raise PolicyCheckpointError(
            f"{kind} checkpoint field {what!r}: missing keys {missing}, unexpected keys {extra}"
        )
    for key, tensor in own.items():
        got = state[key]
        if not isinstance(got, torch.Tensor) or tuple(got.shape) != tuple(tensor.shape):
            shape = tuple(got.shape) if isinstance(got, torch.Tensor) else type(got).__name__
            raise PolicyCheckpointError(
                f"{kind} checkpoint field {what!r}: {key} has shape {shape}, "
                f"model expects {tuple(tensor.shape)}"
            )
    module.load_state_dict(state)


def save_policy_state(policy: Any, path: str | Path) -> None:
    """Write ``policy.state_dict()`` to ``path`` (torch format, tensors and plain data)."""
    torch.save(policy.state_dict(), Path(path))


def load_policy_state(policy: Any, path: str | Path) -> None:
    """Load a file written by :func:`save_policy_state` (``weights_only=True``)."""
    path = Path(path)
    try:
        state = torch.load(path, map_location="cpu", weights_only=True)
    except Exception as exc:  # unpickling refused or corrupt file
        raise PolicyCheckpointError(f"cannot load ask-policy checkpoint {path}: {exc}") from exc
    try:
        policy.load_state_dict(state)
    except PolicyCheckpointError as exc:
        raise PolicyCheckpointError(f"{path}: {exc}") from exc
