"""Grasp candidates from an object's primitive shape (no IK, no scene).

The Fetch gripper frame G (``grasp_frame`` in fetch.urdf) sits between the
finger pads: +x is the approach direction, y runs across the fingers, z is
normal to both. The pads are 0.06 m long along x and 0.03 m tall along z; the
palm face lies ``PALM_OFFSET`` behind G's origin.

A candidate is ``X_OG``: the gripper pose in the object frame O (origin at the
object's geometric centre, z up when upright). The set is discrete on purpose
so that the physics station can build one weld constraint per candidate
before Finalize() (a SAP weld's relative pose is fixed at creation).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from pydrake.math import RigidTransform, RotationMatrix

from pact_drake.world import ObjectKind

PAD_HALF_LENGTH = 0.03  # pad extent along G's x, either side of G's origin
PAD_HALF_HEIGHT = 0.015  # pad extent along G's z
PALM_OFFSET = 0.035  # palm face, behind G's origin along -x
MAX_HALF_OPENING = 0.05  # finger joint upper limit (half gap)
OPEN_MARGIN = 0.012  # extra half-gap when opening around an object (up to the limit)
FIT_MARGIN = 0.002  # an object fits if its half width plus this is within the opening
SQUEEZE = 0.004  # half-gap below the object's half width when closed


@dataclass(frozen=True)
class GraspCandidate:
    """One way to hold an object.

    Attributes:
        name: "top_<deg>" or "side_<deg>" (angle about the object's z).
        X_OG: gripper pose in the object frame.
        half_width: object half width across the fingers (m).
        open_half_gap: finger joint value before closing.
        closed_half_gap: finger joint value commanded when closed.
        approach_O: unit approach direction in O (G's x axis).
    """

    name: str
    X_OG: RigidTransform
    half_width: float
    open_half_gap: float
    closed_half_gap: float
    approach_O: np.ndarray

    @property
    def is_top(self) -> bool:
        return self.name.startswith("top")


def _top_rotation(yaw: float) -> RotationMatrix:
    """G's x down, G's y horizontal at ``yaw`` about O's z."""
    y = np.array([math.cos(yaw), math.sin(yaw), 0.0])
    x = np.array([0.0, 0.0, -1.0])
    z = np.cross(x, y)
    return RotationMatrix(np.column_stack([x, y, z]))


def _side_rotation(yaw: float) -> RotationMatrix:
    """G's x horizontal, pointing at O's centre from direction ``yaw``; G's z up."""
    x = np.array([-math.cos(yaw), -math.sin(yaw), 0.0])  # approach towards centre
    z = np.array([0.0, 0.0, 1.0])
    y = np.cross(z, x)
    return RotationMatrix(np.column_stack([x, y, z]))


def _width_across(kind: ObjectKind, across_yaw: float) -> float:
    """Object full width along the horizontal direction ``across_yaw`` (in O)."""
    if kind.shape != "box":
        return float(kind.size[0])
    c, s = abs(math.cos(across_yaw)), abs(math.sin(across_yaw))
    return float(c * kind.size[0] + s * kind.size[1])


def _depth_along(kind: ObjectKind, yaw: float) -> float:
    return _width_across(kind, yaw)


def grasp_candidates(kind: ObjectKind, *, clearance_margin: float = 0.015) -> list[GraspCandidate]:
    """Top and side grasps of a box, cylinder or sphere, in a fixed order.

    Boxes get the four axis-aligned directions; round shapes get eight
    directions 45 degrees apart. A grasp is kept only if the object fits the
    open fingers. ``clearance_margin`` keeps pads and palm off the support.
    """
    h = float(kind.size[2])
    round_shape = kind.shape in ("cylinder", "sphere")
    yaws = (
        [k * math.pi / 4 for k in range(8)] if round_shape else [k * math.pi / 2 for k in range(4)]
    )
    out: list[GraspCandidate] = []
    for yaw in yaws:
        # Top grasp: fingers close along direction ``yaw``.
        width = _width_across(kind, yaw)
        half = width / 2
        if half + FIT_MARGIN <= MAX_HALF_OPENING:
            # Lowest G height keeping pads above the support; palm above the top.
            z_pads = -h / 2 + PAD_HALF_LENGTH + clearance_margin
            z_palm = h / 2 - PALM_OFFSET + 0.008
            z = max(z_pads, z_palm)
            out.append(
                GraspCandidate(
                    name=f"top_{round(math.degrees(yaw)) % 360}",
                    X_OG=RigidTransform(_top_rotation(yaw), [0.0, 0.0, z]),
                    half_width=half,
                    open_half_gap=min(MAX_HALF_OPENING, half + OPEN_MARGIN),
                    closed_half_gap=max(0.0, half - SQUEEZE),
                    approach_O=np.array([0.0, 0.0, -1.0]),
                )
            )
    for yaw in yaws:
        # Side grasp from direction ``yaw``: fingers close across it.
        width = _width_across(kind, yaw + math.pi / 2)
        half = width / 2
        if half + FIT_MARGIN > MAX_HALF_OPENING:
            continue
        depth_half = _depth_along(kind, yaw) / 2
        if h < 2 * PAD_HALF_HEIGHT + 0.01:
            continue  # too flat to pinch from the side
        # Object centre sits ``offset`` ahead of G so the palm face clears it.
        # (The pads then overlap the object by at least PAD_HALF_LENGTH + ~3 cm.)
        offset = max(0.0, depth_half - PALM_OFFSET + 0.008)
        # Grasp height: centre, but the pads' lower edge and palm keep off the support.
        z = max(0.0, -h / 2 + 0.03 + clearance_margin)
        z = min(z, h / 2 - PAD_HALF_HEIGHT)
        direction = np.array([math.cos(yaw), math.sin(yaw), 0.0])
        p_OG = direction * offset + np.array([0.0, 0.0, z])
        out.append(
            GraspCandidate(
                name=f"side_{round(math.degrees(yaw)) % 360}",
                X_OG=RigidTransform(_side_rotation(yaw), p_OG),
                half_width=half,
                open_half_gap=min(MAX_HALF_OPENING, half + OPEN_MARGIN),
                closed_half_gap=max(0.0, half - SQUEEZE),
                approach_O=-direction,
            )
        )
    return out
