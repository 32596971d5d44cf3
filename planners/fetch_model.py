"""The Fetch's joint data (models/fetch/fetch.yaml) as arrays in plant order."""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np
import yaml

from models import model_path


@dataclass(frozen=True)
class FetchModel:
    """Joint names, limits and named configurations of the Fetch.

    Index arrays (``base``, ``arm_torso``, ``gripper``) select entries of a
    Fetch position vector (the order of the plant's ``fetch`` instance).
    """

    names: tuple[str, ...]
    lower: np.ndarray
    upper: np.ndarray
    velocity: np.ndarray
    base: np.ndarray
    torso: np.ndarray
    arm: np.ndarray
    arm_torso: np.ndarray
    head: np.ndarray
    gripper: np.ndarray
    stow: np.ndarray
    ready: np.ndarray

    @property
    def n(self) -> int:
        return len(self.names)

    def index(self, name: str) -> int:
        return self.names.index(name)

    def with_gripper(self, q: np.ndarray, half_gap: float) -> np.ndarray:
        out = np.array(q, float)
        out[self.gripper] = half_gap
        return out

    def with_base(self, q: np.ndarray, base: np.ndarray) -> np.ndarray:
        out = np.array(q, float)
        out[self.base] = base
        return out

    def with_arm(self, q: np.ndarray, arm_torso: np.ndarray) -> np.ndarray:
        out = np.array(q, float)
        out[self.arm_torso] = arm_torso
        return out

    def is_stowed(self, q: np.ndarray) -> bool:
        """The seven arm joints of ``q`` are in the stow posture (the torso may be anywhere)."""
        return bool(np.max(np.abs(np.asarray(q)[self.arm] - self.stow[self.arm])) < 1e-3)


@lru_cache(maxsize=1)
def load_fetch_model() -> FetchModel:
    path = model_path("fetch", "fetch.yaml")
    data = yaml.safe_load(open(path))
    joints = data["joints"]
    names = tuple(j["name"] for j in joints)
    groups = data["groups"]

    def idx(group: list[str]) -> np.ndarray:
        return np.array([names.index(n) for n in group], dtype=int)

    def config(name: str) -> np.ndarray:
        values = data["configurations"][name]
        return np.array([float(values.get(n, 0.0)) for n in names])

    torso, arm = idx(groups["torso"]), idx(groups["arm"])
    return FetchModel(
        names=names,
        lower=np.array([float(j["lower"]) for j in joints]),
        upper=np.array([float(j["upper"]) for j in joints]),
        velocity=np.array([float(j["velocity"]) for j in joints]),
        base=idx(groups["base"]),
        torso=torso,
        arm=arm,
        arm_torso=np.concatenate([torso, arm]),
        head=idx(groups["head"]),
        gripper=idx(groups["gripper"]),
        stow=config("stow"),
        ready=config("ready"),
    )
