"""The joint-state streams' serialiser: the bytes protobuf writes for the same message."""

from __future__ import annotations

import numpy as np
import pytest

from pact_drake.logs.joint_encoding import JointStatesEncoder
from pact_drake.logs.mcap_log import joint_states

NAMES = ["base_x", "torso_lift_joint", "r_gripper_finger_joint", "j" * 200]  # a long name too


@pytest.mark.parametrize("with_velocities", [True, False])
@pytest.mark.parametrize("t_ns", [0, 7, 999_999_999, 1_000_000_000, 86_400 * 10**9 + 123])
def test_encoded_joint_states_are_the_reference_bytes(with_velocities, t_ns):
    rng = np.random.default_rng(t_ns % 89)
    q = rng.normal(size=len(NAMES)) * 3
    v = rng.normal(size=len(NAMES)) if with_velocities else None
    q[0], q[1] = 0.0, -0.0  # optional fields: written even when zero
    encoder = JointStatesEncoder(NAMES, with_velocities)
    assert encoder.encode(q, v, t_ns) == joint_states(NAMES, q, v, t_ns).SerializeToString()


def test_a_changed_number_changes_the_bytes():
    # Positive control: the comparison above can fail.
    q, v = np.ones(len(NAMES)), np.zeros(len(NAMES))
    moved = q.copy()
    moved[2] += 1e-12
    encoder = JointStatesEncoder(NAMES, True)
    assert encoder.encode(moved, v, 5) != joint_states(NAMES, q, v, 5).SerializeToString()
    assert (JointStatesEncoder(NAMES, False).encode(q, None, 5)
            != joint_states(NAMES, q, v, 5).SerializeToString())
