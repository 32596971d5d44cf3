"""The carry posture: how the Fetch holds an object between the pick and the place.

The object is held close over the base, at the grasp's orientation relative to the
base, so that a lifted object travels as it was taken. Turned about the vertical, a
held object stays as upright as it was, so the gripper may also be turned to point
along the base's heading: a gripper pointing aside (an object taken from the side of
the base) holds the arm out, and the base's turns in place then sweep it wide.
"""

from __future__ import annotations

import math

import numpy as np
from pact_drake.planners.collision import PlanningWorld
from pact_drake.planners.config import PlanningConfig
from pact_drake.planners.grasp import GraspPlanner
from pydrake.math import RigidTransform, RollPitchYaw, RotationMatrix

# Grasp-frame spots (forward of the base centre, height; None = carry_height_m) tried
# in turn for the carry posture.
CARRY_SPOTS = ((0.3, None), (0.3, 1.2), (0.4, None), (0.4, 0.9), (0.3, 0.9), (0.5, None))
# Sideways offsets (m, + to the base's left) of the carry spots, tried when none straight
# ahead is free (the person or furniture in front of the pick standoff).
CARRY_ASIDE_M = (-0.15, 0.15)
# A gripper turned less than this towards the heading holds the arm as it was.
MIN_HEADING_TURN_RAD = math.radians(10)
# A gripper whose approach is within about 11 degrees of vertical has no heading.
MIN_HORIZONTAL_APPROACH = 0.2


def turned_to_heading(R_WG: RotationMatrix, yaw: float) -> RotationMatrix | None:
    """``R_WG`` turned about the vertical so that the gripper's approach (its x axis)
    points along ``yaw``; None where that changes little (less than
    ``MIN_HEADING_TURN_RAD``) or the approach is near vertical (a top grasp)."""
    a = R_WG.col(0)
    if math.hypot(a[0], a[1]) < MIN_HORIZONTAL_APPROACH:
        return None
    turn = math.remainder(yaw - math.atan2(a[1], a[0]), 2 * math.pi)
    if abs(turn) < MIN_HEADING_TURN_RAD:
        return None
    return RotationMatrix.MakeZRotation(turn).multiply(R_WG)


def carry_posture(
    world: PlanningWorld, config: PlanningConfig, grasp: GraspPlanner, q: np.ndarray,
    R_WG: RotationMatrix | None = None,
) -> np.ndarray:
    """An arm posture holding the object close over the base (else: keep the lift pose).

    The gripper keeps its orientation at ``q`` (or takes ``R_WG``). The spots straight
    ahead of the base first (``CARRY_SPOTS``); where none is free (the person stands in
    front of the pick standoff), the same spots to either side (``CARRY_ASIDE_M``), and
    the grasp planner's notes say so. The lift pose, the last resort, holds the object
    out low over the pick surface: it meets the next receptacle's edge at every place
    standoff."""
    m = grasp.model
    x, y, yaw = q[m.base]
    R_WB = RollPitchYaw(0, 0, yaw).ToRotationMatrix()
    R = world.X_WG(q).rotation() if R_WG is None else R_WG
    # Keep the gripper's orientation relative to the base; bring it in and up
    # (a level side grasp cannot come in close at shoulder height: lower then).
    for aside in (0.0, *CARRY_ASIDE_M):
        for forward, height in CARRY_SPOTS:
            height = config.carry_height_m if height is None else height
            p = np.array([x, y, 0.0]) + R_WB.multiply(np.array([forward, aside, 0.0]))
            p[2] = height
            sol = grasp.ik.solve(RigidTransform(R, p), q, [q, m.ready], accept=world.is_free)
            if sol is not None:
                if aside:
                    side = "left" if aside > 0 else "right"
                    grasp.notes.append(
                        f"carried to the robot's {side} ({abs(aside):.2f} m aside): no carry "
                        "posture straight ahead of the base was free")
                return sol
    return q
