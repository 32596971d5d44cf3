"""The Fetch model: joint data and named configurations (``models/fetch/fetch.yaml``).

The spec half of this module imports no Drake; :func:`add_fetch` (Drake) adds the
URDF to a plant. Positions ``q`` of the Fetch are always in the order of
:attr:`FetchSpec.joint_names` (the plant's position order for the ``fetch`` model
instance): base_x, base_y, base_theta, torso, head (2), arm (7), fingers (2).
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import yaml

from models import model_path

if TYPE_CHECKING:
    from pydrake.multibody.plant import MultibodyPlant
    from pydrake.multibody.tree import ModelInstanceIndex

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
class FetchSpec:
    """Joint table, joint groups and named configurations of the Fetch."""

    joints: tuple[JointSpec, ...]
    groups: dict[str, tuple[str, ...]]
    configurations: dict[str, dict[str, float]]

    @property
    def joint_names(self) -> tuple[str, ...]:
        return tuple(j.name for j in self.joints)

    def index(self, joint_name: str) -> int:
        """Index of ``joint_name`` in the Fetch's q."""
        try:
            return self.joint_names.index(joint_name)
        except ValueError:
            raise KeyError(f"Fetch has no joint '{joint_name}' (joints: "
                           f"{', '.join(self.joint_names)})") from None

    def indices(self, group: str) -> list[int]:
        """Indices in q of a joint group (base, torso, head, arm, gripper)."""
        if group not in self.groups:
            known = ", ".join(self.groups)
            raise KeyError(f"unknown Fetch joint group '{group}' (groups: {known})")
        return [self.index(n) for n in self.groups[group]]

    def lower(self) -> np.ndarray:
        return np.array([j.lower for j in self.joints])

    def upper(self) -> np.ndarray:
        return np.array([j.upper for j in self.joints])

    def velocity_limits(self) -> np.ndarray:
        return np.array([j.velocity for j in self.joints])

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


@functools.cache
def load_fetch_spec() -> FetchSpec:
    """The Fetch spec from ``models/fetch/fetch.yaml``."""
    path = model_path("fetch", "fetch.yaml")
    data = yaml.safe_load(path.read_text(encoding="utf-8"))
    joints = tuple(JointSpec(**{k: (float(v) if k not in ("name", "type") else v)
                                for k, v in j.items()}) for j in data["joints"])
    groups = {k: tuple(v) for k, v in data["groups"].items()}
    configs = {k: {j: float(x) for j, x in v.items()} for k, v in data["configurations"].items()}
    return FetchSpec(joints=joints, groups=groups, configurations=configs)


def fetch_urdf_path() -> str:
    """Absolute path of ``models/fetch/fetch.urdf``."""
    return str(model_path("fetch", "fetch.urdf"))


def add_fetch(plant: MultibodyPlant) -> ModelInstanceIndex:
    """Parse the Fetch URDF into ``plant`` (before Finalize); returns its model instance."""
    from pydrake.multibody.parsing import Parser

    (model,) = Parser(plant).AddModels(fetch_urdf_path())
    return model
