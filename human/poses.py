"""Joint postures of the humanoid (models/human/humanoid.urdf) for the motion clips.

Joint conventions follow the URDF: 0 = standing with arms at the sides; pitch, elbow,
wrist and knee positive = flexion (limb forward / bent), spine and neck positive = bend
forward, shoulder roll positive = arm raised sideways.
"""

from __future__ import annotations

import math

from pact_drake.world import HUMANOID_JOINTS

N_JOINTS = len(HUMANOID_JOINTS)
JOINT_INDEX = {name: k for k, name in enumerate(HUMANOID_JOINTS)}


def joints(**angles: float) -> tuple[float, ...]:
    """A joint vector in HUMANOID_JOINTS order; unspecified joints are 0."""
    q = [0.0] * N_JOINTS
    for name, value in angles.items():
        q[JOINT_INDEX[name]] = float(value)
    return tuple(q)


STAND = joints()


STAND = joints()
# A carried object held close to the chest (the hand ~0.37 m in front of the pelvis
# axis): the walking footprint covers it (human.motion.MotionConfig.footprint_radius).
CARRY = joints(r_shoulder_pitch=-0.1, r_elbow=2.0, r_wrist=0.3)


def activity_cycle(motion: str, phase: float, seated: bool) -> tuple[float, ...]:
    """Joints at a phase (0..1) of one activity cycle."""
    w = math.sin(2.0 * math.pi * phase)
    sit = dict(l_hip_pitch=1.5, r_hip_pitch=1.5, l_knee=1.5, r_knee=1.5) if seated else {}
    table = {
        "read": dict(l_shoulder_pitch=0.9, r_shoulder_pitch=0.9, l_elbow=1.4, r_elbow=1.4,
                     neck_pitch=0.45, r_wrist=0.15 * w),
        "type": dict(l_shoulder_pitch=0.6, r_shoulder_pitch=0.6, l_elbow=1.1, r_elbow=1.1,
                     neck_pitch=0.3, l_wrist=0.2 * w, r_wrist=-0.2 * w),
        "watch": dict(l_shoulder_pitch=0.3, r_shoulder_pitch=0.3, l_elbow=1.0, r_elbow=1.0,
                      spine_pitch=-0.15, neck_pitch=-0.05 * w),
        "brush_teeth": dict(r_shoulder_pitch=0.9, r_shoulder_roll=0.3, r_elbow=2.2,
                            r_wrist=0.3 * w, neck_pitch=0.2),
        "cook": dict(spine_pitch=0.15, r_shoulder_pitch=0.7, l_shoulder_pitch=0.6, r_elbow=1.0,
                     l_elbow=1.0, r_shoulder_roll=0.3 + 0.2 * w, neck_pitch=0.4),
        "stir": dict(spine_pitch=0.15, r_shoulder_pitch=0.7, r_elbow=1.1,
                     r_shoulder_roll=0.3 + 0.25 * w, l_shoulder_pitch=0.4, l_elbow=0.9,
                     neck_pitch=0.4),
        "drink": dict(r_shoulder_pitch=0.5 + 0.3 * max(0.0, w), r_elbow=1.4 + 0.9 * max(0.0, w),
                      neck_pitch=-0.3 * max(0.0, w)),
        "eat": dict(r_shoulder_pitch=0.5 + 0.3 * max(0.0, w), r_elbow=1.3 + 1.0 * max(0.0, w),
                    l_shoulder_pitch=0.4, l_elbow=1.2, neck_pitch=0.3),
        "wipe": dict(spine_pitch=0.4, r_shoulder_pitch=0.9, r_elbow=0.4,
                     r_shoulder_roll=0.35 + 0.3 * w, neck_pitch=0.4),
        "sit": dict(l_shoulder_pitch=0.2, r_shoulder_pitch=0.2, l_elbow=0.8, r_elbow=0.8,
                    neck_pitch=0.05 * w),
        "rest": dict(spine_pitch=-0.3, l_shoulder_pitch=0.45, r_shoulder_pitch=0.45,
                     l_elbow=0.9, r_elbow=0.9,
                     neck_pitch=-0.1 + 0.05 * w),
        "write": dict(r_shoulder_pitch=0.5, r_elbow=1.4, r_wrist=0.15 * w, l_shoulder_pitch=0.4,
                      l_elbow=1.2, neck_pitch=0.5, spine_pitch=0.2),
        "play": dict(l_shoulder_pitch=0.7, r_shoulder_pitch=0.7, l_elbow=1.2, r_elbow=1.2,
                     l_wrist=0.3 * w, r_wrist=0.3 * w, neck_pitch=0.3),
        "stretch": dict(l_shoulder_pitch=1.5 + 1.3 * max(0.0, w),
                        r_shoulder_pitch=1.5 + 1.3 * max(0.0, w),
                        spine_pitch=0.3 * max(0.0, -w)),
        "exercise": dict(l_shoulder_pitch=1.4, r_shoulder_pitch=1.4),
        "wash": dict(spine_pitch=0.25, l_shoulder_pitch=0.7, r_shoulder_pitch=0.7, l_elbow=1.2,
                     r_elbow=1.2, l_wrist=0.3 * w, r_wrist=-0.3 * w, neck_pitch=0.4),
        "fold": dict(spine_pitch=0.3, l_shoulder_pitch=0.8, r_shoulder_pitch=0.8,
                     l_elbow=0.6 + 0.4 * w, r_elbow=0.6 + 0.4 * w, neck_pitch=0.4),
        "water": dict(r_shoulder_pitch=0.8, r_elbow=0.5, r_wrist=0.4 + 0.3 * w),
        "call": dict(r_shoulder_pitch=0.6, r_shoulder_roll=0.4, r_elbow=2.4, neck_pitch=0.1 * w),
        "groom": dict(l_shoulder_pitch=1.4, r_shoulder_pitch=1.4, l_elbow=2.0, r_elbow=2.0,
                      r_wrist=0.3 * w),
    }  # fmt: skip
    angles = dict(table.get(motion, table["sit"]))
    angles.update({k: v for k, v in sit.items() if k not in angles})
    if motion == "exercise":  # squats
        depth = 0.6 * max(0.0, w)
        angles.update(l_hip_pitch=depth, r_hip_pitch=depth, l_knee=2 * depth, r_knee=2 * depth,
                      spine_pitch=0.3 * depth)  # fmt: skip
    return joints(**angles)
