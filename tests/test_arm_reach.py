"""ArmReach: the reach bound never rejects a pose the arm reaches, is tight at the
straight arm, and what it rejects the solver cannot solve either."""

from __future__ import annotations

import numpy as np
import pytest
from pact_drake.planners.ik import FetchIK
from pydrake.math import RigidTransform


@pytest.fixture(scope="module")
def ik() -> FetchIK:
    return FetchIK()


def _straight_arm(ik: FetchIK) -> np.ndarray:
    m = ik.model
    q = m.with_base(m.ready, (0.4, 0.2, -0.7)).copy()
    q[m.arm] = 0.0  # the arm's links in a line, pointing forward
    q[m.torso] = 0.2
    return q


def test_no_reachable_pose_is_rejected(ik):
    m = ik.model
    rng = np.random.default_rng(7)
    for _ in range(300):
        q = m.with_base(m.ready, (*rng.uniform(-3, 3, 2), rng.uniform(-np.pi, np.pi))).copy()
        q[m.arm_torso] = rng.uniform(m.lower[m.arm_torso], m.upper[m.arm_torso])
        X_WG = ik.X_WG(q)
        torso = float(q[m.torso][0])
        assert ik.reach.wrist_distance(X_WG, q, (torso, torso)) <= ik.reach.reach_m + 1e-9
        assert not ik.reach.out_of_reach(X_WG, q, hold_torso=True)
        assert not ik.reach.out_of_reach(X_WG, q, hold_torso=False)


def test_the_bound_is_the_straight_arms_reach(ik):
    q = _straight_arm(ik)
    torso = float(q[ik.model.torso][0])
    distance = ik.reach.wrist_distance(ik.X_WG(q), q, (torso, torso))
    assert distance == pytest.approx(ik.reach.reach_m, abs=1e-9)
    assert ik.reach.reach_m == pytest.approx(0.219 + 0.133 + 0.197 + 0.1245, abs=1e-9)


def test_what_is_rejected_is_unsolvable_and_costs_no_solve(ik):
    m = ik.model
    q = _straight_arm(ik)
    X = ik.X_WG(q)
    forward = X.rotation().matrix()[:, 0]
    beyond = RigidTransform(X.rotation(), X.translation() + forward * (ik.reach.margin_m + 0.003))
    # The torso held at the straight arm's height: the target is out of reach.
    assert ik.reach.out_of_reach(beyond, q, hold_torso=True)
    solves, skipped = ik.num_solves, ik.num_out_of_reach
    assert ik.solve(beyond, q, [q, m.ready], hold_torso=True) is None
    assert (ik.num_solves, ik.num_out_of_reach) == (solves, skipped + 1)
    # Control: the solver itself, run past the bound, finds no solution from either seed,
    # while the straight arm's own pose is solved.
    unbounded = FetchIK()
    unbounded.reach.out_of_reach = lambda *args: False
    assert unbounded.solve(beyond, q, [q, m.ready], hold_torso=True) is None
    assert unbounded.num_solves == 2
    assert unbounded.solve(X, q, [m.ready], hold_torso=True) is not None
    # A target 0.15 m above the straight arm: beyond reach with the torso held, within
    # reach (and solved) with the torso free to rise.
    above = RigidTransform(X.rotation(), X.translation() + np.array([0.0, 0.0, 0.15]))
    assert ik.reach.out_of_reach(above, q, hold_torso=True)
    assert not ik.reach.out_of_reach(above, q, hold_torso=False)
    assert ik.solve(above, q, [q, m.ready]) is not None
