"""The arm path's torso moves monotonically where that is collision-free (planners.arm_planner)."""

from __future__ import annotations

import numpy as np
from pact_drake.planners.arm_planner import monotone_torso
from pact_drake.planners.retime import retime_path

# torso (m) then seven arm joints (rad): the torso goes up 0.3 m and back down while the
# arm moves one joint by 1.2 rad; the straight path's torso would stay at 0.1 m.
WIGGLE = np.array([
    [0.1, 0.0, 0, 0, 0, 0, 0, 0],
    [0.4, 0.6, 0, 0, 0, 0, 0, 0],
    [0.1, 1.2, 0, 0, 0, 0, 0, 0],
])
VEL = np.array([0.1, 1.256, 1.454, 1.571, 1.521, 1.571, 2.268, 2.268])  # the Fetch's limits


def _free(q: np.ndarray) -> bool:
    return True


def test_a_torso_that_goes_up_and_down_is_made_monotone_and_the_motion_shorter():
    out = monotone_torso(WIGGLE, _free, 0.01)
    np.testing.assert_allclose(out[:, 0], 0.1)  # start and end height are both 0.1 m
    np.testing.assert_array_equal(out[:, 1:], WIGGLE[:, 1:])  # the arm's path is kept
    timed = [retime_path(p, vel_limits=VEL, acc_limits=1.5 * VEL, is_valid=None,
                         check_step_s=0.02, name="wiggle").trajectory
             for p in (WIGGLE, out)]
    before, after = (t.end_time() - t.start_time() for t in timed)
    assert before > 6.0  # 0.6 m of torso travel at 0.1 m/s
    assert after < 0.5 * before


def test_the_torso_follows_the_arm_between_different_heights():
    path = WIGGLE.copy()
    path[-1, 0] = 0.3
    out = monotone_torso(path, _free, 0.01)
    np.testing.assert_allclose(out[:, 0], [0.1, 0.2, 0.3])  # half the arm's way: half up


def test_the_path_is_kept_where_the_monotone_torso_would_collide():
    def torso_must_rise(q: np.ndarray) -> bool:  # an obstacle under the arm at mid-motion
        return not (0.4 < q[1] < 0.8 and q[0] < 0.3)

    assert monotone_torso(WIGGLE, torso_must_rise, 0.01) is WIGGLE


def test_a_monotone_torso_is_left_alone():
    path = WIGGLE.copy()
    path[:, 0] = [0.1, 0.2, 0.35]
    assert monotone_torso(path, _free, 0.01) is path
