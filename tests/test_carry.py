"""turned_to_heading: a held object turned about the vertical keeps its tilt, and the
gripper's approach then points along the base's heading (analytic cases)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from pact_drake.planners.carry import MIN_HEADING_TURN_RAD, turned_to_heading
from pydrake.math import RollPitchYaw, RotationMatrix


def _approach_heading(R: RotationMatrix) -> float:
    a = R.col(0)
    return math.atan2(a[1], a[0])


@pytest.mark.parametrize("pitch", [0.0, 0.3, -0.5])
@pytest.mark.parametrize("yaw_from, heading", [(1.6, 0.0), (-2.0, 3.0), (0.5, 7.0)])
def test_the_approach_turns_to_the_heading_and_keeps_its_tilt(pitch, yaw_from, heading):
    R = RollPitchYaw(0.4, pitch, yaw_from).ToRotationMatrix()
    turned = turned_to_heading(R, heading)
    assert turned is not None
    assert math.remainder(_approach_heading(turned) - heading, 2 * math.pi) == pytest.approx(
        0.0, abs=1e-12)
    # A turn about the vertical: every axis keeps its height (the held object its tilt).
    np.testing.assert_allclose(turned.matrix()[2], R.matrix()[2], atol=1e-12)
    assert np.allclose(turned.matrix() @ turned.matrix().T, np.eye(3), atol=1e-12)


def test_no_turn_for_a_top_grasp_or_one_already_facing():
    down = RotationMatrix.MakeYRotation(math.pi / 2)  # approach (x axis) straight down
    assert abs(down.col(0)[2] + 1.0) < 1e-12
    assert turned_to_heading(down, 1.0) is None
    facing = RollPitchYaw(0.0, 0.2, 1.0 + MIN_HEADING_TURN_RAD / 2).ToRotationMatrix()
    assert turned_to_heading(facing, 1.0) is None
    # Control: the same gripper a little farther off the heading is turned.
    off = RollPitchYaw(0.0, 0.2, 1.0 + 2 * MIN_HEADING_TURN_RAD).ToRotationMatrix()
    assert turned_to_heading(off, 1.0) is not None

