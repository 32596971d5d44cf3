"""Sampling MotionClips (pure numpy, no Drake): the humanoid pose at a clip time.

A *person pose* is the 18-vector ``[x, y, z, yaw, *joints]`` with the pelvis (x, y,
z, yaw) in W and the joint angles in :data:`pact_drake.world.HUMANOID_JOINTS` order.
"""

from __future__ import annotations

import math

import numpy as np

from pact_drake.world import HUMANOID_JOINTS, MotionClip

POSE_SIZE = 4 + len(HUMANOID_JOINTS)
STANDING_PELVIS_HEIGHT = 0.93  # pelvis frame above the floor, standing straight


def standing_pose(x: float, y: float, yaw: float) -> np.ndarray:
    """The person standing upright, arms at the sides, at (x, y) facing ``yaw``."""
    pose = np.zeros(POSE_SIZE)
    pose[:4] = (x, y, STANDING_PELVIS_HEIGHT, yaw)
    return pose


def validate_clip(clip: MotionClip) -> None:
    """Raise ValueError naming the clip and field if it is malformed."""
    n = len(clip.times)
    if n == 0:
        raise ValueError(f"motion clip '{clip.name}': times is empty")
    if len(clip.pelvis) != n or len(clip.joints) != n:
        raise ValueError(f"motion clip '{clip.name}': expected {n} pelvis and joints keyframes, "
                         f"got {len(clip.pelvis)} and {len(clip.joints)}")
    if any(b < a for a, b in zip(clip.times, clip.times[1:], strict=False)):
        raise ValueError(f"motion clip '{clip.name}': times must be non-decreasing")
    for k, (p, j) in enumerate(zip(clip.pelvis, clip.joints, strict=True)):
        if len(p) != 4:
            raise ValueError(f"motion clip '{clip.name}': pelvis[{k}] needs (x, y, z, yaw)")
        if len(j) != len(HUMANOID_JOINTS):
            raise ValueError(f"motion clip '{clip.name}': joints[{k}] needs "
                             f"{len(HUMANOID_JOINTS)} angles, got {len(j)}")
    if clip.object_id is not None and (clip.pick_time is None or clip.place_time is None
                                       or clip.place_position is None):
        raise ValueError(f"motion clip '{clip.name}': an object clip needs pick_time, "
                         "place_time and place_position")


_LAST_KEYFRAMES: list = [None, None, None]  # [clip, times, keys] of the last clip sampled


def _keyframes(clip: MotionClip) -> tuple[np.ndarray, np.ndarray]:
    """The clip's times and keyframe poses as arrays (the last clip's are reused: a
    playing clip is sampled every physics step)."""
    if _LAST_KEYFRAMES[0] is not clip:
        keys = np.hstack([np.asarray(clip.pelvis, dtype=float),
                          np.asarray(clip.joints, dtype=float)])
        _LAST_KEYFRAMES[:] = [clip, np.asarray(clip.times, dtype=float), keys]
    return _LAST_KEYFRAMES[1], _LAST_KEYFRAMES[2]


def sample_clip(clip: MotionClip, t: float) -> np.ndarray:
    """The person pose at clip time ``t`` (clamped to the clip), keyframes linearly
    interpolated (yaw along the shorter way round)."""
    times, keys = _keyframes(clip)
    if t <= times[0] or len(times) == 1:
        return keys[0].copy()
    if t >= times[-1]:
        return keys[-1].copy()
    k = int(np.searchsorted(times, t, side="right")) - 1
    t0, t1 = times[k], times[k + 1]
    a = 0.0 if t1 <= t0 else (t - t0) / (t1 - t0)
    pose = (1 - a) * keys[k] + a * keys[k + 1]
    dyaw = math.remainder(keys[k + 1][3] - keys[k][3], 2 * math.pi)
    pose[3] = keys[k][3] + a * dyaw
    return pose
