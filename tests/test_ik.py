"""FetchIK: a reachable grasp pose is solved within its tolerances, and the program it
reuses across seeds of one target gives the bits a fresh program gives."""

from __future__ import annotations

import numpy as np
import pytest
from pact_drake.planners.ik import FetchIK


@pytest.fixture(scope="module")
def target():
    ik = FetchIK()
    m = ik.model
    q = m.with_base(m.ready, (1.0, -0.5, 0.3)).copy()
    q[m.arm] += np.array([0.3, -0.2, 0.1, 0.25, -0.1, 0.2, 0.15])
    return q, ik.X_WG(q)


def test_a_reachable_pose_is_solved_within_tolerance(target):
    q_target, X_WG = target
    ik = FetchIK()
    m = ik.model
    sol = ik.solve(X_WG, q_target, [m.ready])
    assert sol is not None
    X = ik.X_WG(sol)
    slack = 1e-6  # the solver's feasibility tolerance: a solution may sit on the bound
    assert np.all(np.abs(X.translation() - X_WG.translation()) <= ik.position_tolerance + slack)
    angle = X.rotation().InvertAndCompose(X_WG.rotation()).ToAngleAxis().angle()
    assert angle <= ik.angle_tolerance + slack
    fixed = np.setdiff1d(np.arange(m.n), m.arm_torso)
    assert np.array_equal(sol[fixed], q_target[fixed])  # base, head and fingers held
    assert np.all(sol >= m.lower) and np.all(sol <= m.upper)


def test_the_reused_program_gives_a_fresh_programs_bits(target):
    q_target, X_WG = target
    m = FetchIK().model
    seeds = [m.stow, m.ready]
    searched = FetchIK()
    first = searched.solve(X_WG, q_target, [seeds[0]], accept=lambda q: False)
    program = searched._last_program
    again = searched.solve(X_WG, q_target, [seeds[1]])
    assert first is None and searched._last_program is program  # the program was reused
    fresh = FetchIK().solve(X_WG, q_target, [seeds[1]])
    assert again is not None and np.array_equal(again, fresh)
    # Another target builds another program.
    moved = X_WG.multiply(np.array([0.0, 0.0, 0.02]))
    searched.solve(type(X_WG)(X_WG.rotation(), moved), q_target, [seeds[1]])
    assert searched._last_program is not program


def test_a_base_turned_many_whole_turns_stays_where_it_is(target):
    """The base's yaw is not wrapped: after a day of driving it can hold many whole
    turns, and the IK must solve at that yaw, not at a yaw clipped to a limit."""
    q_target, _ = target
    ik = FetchIK()
    m = ik.model
    q = q_target.copy()
    q[m.base[2]] += 12 * 2 * np.pi  # 75.7 rad: past the old +-20 pi limit
    X_WG = ik.X_WG(q)
    sol = ik.solve(X_WG, q, [m.ready])
    assert sol is not None
    assert np.array_equal(sol[m.base], q[m.base])
    np.testing.assert_allclose(ik.X_WG(sol).translation(), X_WG.translation(),
                               atol=np.sqrt(3) * ik.position_tolerance + 1e-6)
