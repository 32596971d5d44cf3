"""A necessary condition for the Fetch's grasp-frame IK: is the target within the arm's reach?

The wrist-flex joint's centre lies on the wrist-roll axis, which is the grasp frame's
x axis, a fixed distance behind the grasp frame. So a target grasp pose fixes that
centre, up to the IK's tolerances. The centre is at most the sum of the fixed joint
offsets from the shoulder-lift joint's centre (triangle inequality along the chain),
and the shoulder-lift centre lies on a horizontal circle around the shoulder-pan axis,
at a height set by the torso. A target whose wrist centre is farther than that from
every point of the circle, at every torso height the IK may use, has no solution:
every seed would fail, so the solver need not be run.
"""

from __future__ import annotations

import math

import numpy as np
from pydrake.math import RigidTransform
from pydrake.multibody.plant import MultibodyPlant

from pact_drake.fetch import FetchSpec

_CHAIN = ("shoulder_lift_link", "upperarm_roll_link", "elbow_flex_link",
          "forearm_roll_link", "wrist_flex_link")
_SLACK_M = 0.001  # beyond the tolerances' own bound, for the solver's feasibility slack


class ArmReach:
    """Rejects grasp-frame targets beyond the arm's reach at a fixed base pose."""

    def __init__(self, plant: MultibodyPlant, spec: FetchSpec, grasp_frame_name: str,
                 *, position_tolerance: float, angle_tolerance: float) -> None:
        self._plant = plant
        self._context = plant.CreateDefaultContext()
        self._spec = spec
        self._pan = plant.GetFrameByName("shoulder_pan_link")
        q = spec.ready.copy()
        X = [self._pose(q, name) for name in ("shoulder_pan_link", *_CHAIN)]
        p_PL = (X[0].inverse() @ X[1]).translation()  # lift centre in the pan frame
        self._circle_radius = float(math.hypot(p_PL[0], p_PL[1]))
        self._circle_height = float(p_PL[2])
        self.reach_m = float(sum(np.linalg.norm(b.translation() - a.translation())
                                 for a, b in zip(X[1:-1], X[2:], strict=True)))
        roll = spec.index("wrist_roll_joint")
        for turn in (0.0, 1.0):  # on the roll axis at two roll angles: on it at every one
            q_roll = q.copy()
            q_roll[roll] += turn
            X_GW = self._pose(q_roll, grasp_frame_name).inverse()
            p_G_wrist = (X_GW @ self._pose(q_roll, _CHAIN[-1])).translation()
            if abs(p_G_wrist[1]) > 1e-9 or abs(p_G_wrist[2]) > 1e-9:
                raise ValueError(
                    f"the wrist-flex centre is off the grasp frame's x axis: {p_G_wrist}")
        self._wrist_back = float(-p_G_wrist[0])
        m = spec
        low, high = float(m.lower[m.torso][0]), float(m.upper[m.torso][0])
        lift = self._pan_frame(q, low).inverse() @ self._pan_frame(q, high).translation()
        if np.max(np.abs(lift - [0.0, 0.0, high - low])) > 1e-9:
            raise ValueError(f"the torso does not lift along the shoulder-pan axis: {lift}")
        self.margin_m = (math.sqrt(3.0) * position_tolerance
                         + 2.0 * math.sin(angle_tolerance / 2.0) * abs(self._wrist_back)
                         + _SLACK_M)

    def _pose(self, q: np.ndarray, frame: str) -> RigidTransform:
        self._plant.SetPositions(self._context, q)
        return self._plant.GetFrameByName(frame).CalcPoseInWorld(self._context)

    def _pan_frame(self, q_fixed: np.ndarray, torso: float) -> RigidTransform:
        q = np.array(q_fixed, float)
        q[self._spec.torso] = torso
        self._plant.SetPositions(self._context, q)
        return self._pan.CalcPoseInWorld(self._context)

    def wrist_distance(self, X_WG: RigidTransform, q_fixed: np.ndarray,
                       torso_range: tuple[float, float]) -> float:
        """Least distance from the target's wrist centre to the shoulder-lift circle."""
        p_W = X_WG.translation() - X_WG.rotation().matrix()[:, 0] * self._wrist_back
        # The torso lifts along the pan frame's z axis (checked at construction), which
        # the pan joint turns about: one pose, at the lowest torso height, serves.
        p_low = self._pan_frame(q_fixed, torso_range[0]).inverse() @ p_W
        rise = torso_range[1] - torso_range[0]
        radial = math.hypot(p_low[0], p_low[1]) - self._circle_radius
        z = p_low[2] - self._circle_height
        dz = max(-z, 0.0, z - rise)
        return math.hypot(radial, dz)

    def out_of_reach(self, X_WG: RigidTransform, q_fixed: np.ndarray,
                     hold_torso: bool) -> bool:
        """True only where no configuration within the tolerances reaches ``X_WG``."""
        m = self._spec
        if hold_torso:
            torso = float(np.clip(q_fixed[m.torso][0], m.lower[m.torso][0], m.upper[m.torso][0]))
            span = (torso, torso)
        else:
            span = (float(m.lower[m.torso][0]), float(m.upper[m.torso][0]))
        return self.wrist_distance(X_WG, q_fixed, span) > self.reach_m + self.margin_m
