"""The Fetch model: joint data and named configurations (``models/fetch/fetch.yaml``).

This module imports no Drake (:func:`pact_drake.sim.fetch_plant.add_fetch` adds the
URDF to a plant). Positions ``q`` of the Fetch are always in the order of
:attr:`FetchSpec.joint_names` (the plant's position order for the ``fetch`` model
instance): base_x, base_y, base_theta, torso, head (2), arm (7), fingers (2).
"""

from __future__ import annotations

import functools
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import yaml

from pact_drake.models import SAFE_LOADER, model_path

FETCH_MODEL = "fetch"
GRASP_FRAME = "grasp_frame"
BASE_JOINTS = ("base_x", "base_y", "base_theta")
ARM_JOINTS = (
    "shoulder_pan_joint",
    "shoulder_lift_joint",
    "upperarm_roll_joint",
    "elbow_flex_joint",
    "forearm_roll_joint",
    "wrist_flex_joint",
    "wrist_roll_joint",
)
FINGER_JOINTS = ("l_gripper_finger_joint", "r_gripper_finger_joint")


@dataclass(frozen=True)
class JointSpec:
    """One Fetch joint: limits in rad or m, velocity limit, actuator effort limit."""

    name: str
    type: str
    lower: float
    upper: float
    velocity: float
    effort: float


@dataclass(frozen=True)
class DriveSpec:
    """The differential-drive base: wheel separation and radius (m), the ground speed
    (m/s) and acceleration (m/s^2) limits of either wheel, the longest reverse drive (m)."""

    wheel_separation: float
    wheel_radius: float
    max_wheel_speed: float
    max_wheel_accel: float
    max_reverse: float


@dataclass(frozen=True, eq=False)
class FetchSpec:
    """Joint table, joint groups and named configurations of the Fetch.

    Index arrays (``base``, ``torso``, ``arm``, ``arm_torso``, ``head``,
    ``gripper``) select entries of a Fetch position vector; ``lower``,
    ``upper`` and ``velocity`` are per-joint arrays in the same order;
    ``stow`` and ``ready`` are the named configurations with the base at 0;
    ``drive`` is the differential-drive base's wheel data.
    """

    joints: tuple[JointSpec, ...]
    groups: dict[str, tuple[str, ...]]
    configurations: dict[str, dict[str, float]]
    drive: DriveSpec
    names: tuple[str, ...] = field(init=False)
    lower: np.ndarray = field(init=False)
    upper: np.ndarray = field(init=False)
    velocity: np.ndarray = field(init=False)
    base: np.ndarray = field(init=False)
    torso: np.ndarray = field(init=False)
    arm: np.ndarray = field(init=False)
    arm_torso: np.ndarray = field(init=False)
    head: np.ndarray = field(init=False)
    gripper: np.ndarray = field(init=False)
    stow: np.ndarray = field(init=False)
    ready: np.ndarray = field(init=False)

    def __post_init__(self) -> None:
        names = tuple(j.name for j in self.joints)
        put = functools.partial(object.__setattr__, self)
        put("names", names)
        put("lower", np.array([j.lower for j in self.joints]))
        put("upper", np.array([j.upper for j in self.joints]))
        put("velocity", np.array([j.velocity for j in self.joints]))
        for group in ("base", "torso", "arm", "head", "gripper"):
            put(group, np.array(self.indices(group), dtype=int))
        put("arm_torso", np.concatenate([self.torso, self.arm]))
        put("stow", self.configuration("stow"))
        put("ready", self.configuration("ready"))

    @property
    def joint_names(self) -> tuple[str, ...]:
        return self.names

    @property
    def n(self) -> int:
        return len(self.names)

    def index(self, joint_name: str) -> int:
        """Index of ``joint_name`` in the Fetch's q."""
        try:
            return self.names.index(joint_name)
        except ValueError:
            raise KeyError(f"Fetch has no joint '{joint_name}' (joints: "
                           f"{', '.join(self.names)})") from None

    def indices(self, group: str) -> list[int]:
        """Indices in q of a joint group (base, torso, head, arm, gripper)."""
        if group not in self.groups:
            known = ", ".join(self.groups)
            raise KeyError(f"unknown Fetch joint group '{group}' (groups: {known})")
        return [self.index(n) for n in self.groups[group]]

    def velocity_limits(self) -> np.ndarray:
        return self.velocity.copy()

    def configuration(self, name: str, base: tuple[float, float, float] = (0.0, 0.0, 0.0)
                      ) -> np.ndarray:
        """Full q of a named configuration (stow, ready) with the base at (x, y, yaw)."""
        if name not in self.configurations:
            raise KeyError(f"unknown Fetch configuration '{name}' (known: "
                           f"{', '.join(self.configurations)})")
        q = np.zeros(len(self.joints))
        for joint, value in self.configurations[name].items():
            q[self.index(joint)] = value
        q[[self.index(n) for n in BASE_JOINTS]] = base
        return q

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


@functools.cache
def load_fetch_spec() -> FetchSpec:
    """The Fetch spec from ``models/fetch/fetch.yaml`` (the one loader of it)."""
    path = model_path("fetch", "fetch.yaml")
    data = yaml.load(path.read_text(encoding="utf-8"), Loader=SAFE_LOADER)
    joints = tuple(JointSpec(**{k: (float(v) if k not in ("name", "type") else v)
                                for k, v in j.items()}) for j in data["joints"])
    groups = {k: tuple(v) for k, v in data["groups"].items()}
    configs = {k: {j: float(x) for j, x in v.items()} for k, v in data["configurations"].items()}
    return FetchSpec(joints=joints, groups=groups, configurations=configs,
                     drive=_drive_spec(data.get("drive"), path))


def _drive_spec(data: object, path: Path) -> DriveSpec:
    """The ``drive`` section of fetch.yaml: every field present and positive."""
    fields = DriveSpec.__dataclass_fields__
    if not isinstance(data, dict):
        raise ValueError(f"{path}: 'drive' must be a mapping with {', '.join(fields)}")
    unknown = sorted(set(data) - set(fields))
    missing = [f for f in fields if f not in data]
    if unknown or missing:
        raise ValueError(f"{path}: 'drive' has unknown fields {unknown} / misses {missing}")
    values = {k: float(data[k]) for k in fields}
    bad = [k for k, v in values.items() if not v > 0.0]
    if bad:
        raise ValueError(f"{path}: 'drive.{bad[0]}' must be > 0, got {values[bad[0]]}")
    return DriveSpec(**values)


def fetch_urdf_path() -> str:
    """Absolute path of ``models/fetch/fetch.urdf``."""
    return str(model_path("fetch", "fetch.urdf"))
