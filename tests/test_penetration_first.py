"""Penetration-first collision checks (planners.penetration_first): the checker's answers,
in full scenes, and the path PlanningWorld.are_free takes."""

import numpy as np
import pytest
from pact_drake.planners.collision import PlanningWorld
from pact_drake.planners.config import PlanningConfig
from pact_drake.planners.finger_padding import fine_fingers
from pact_drake.planners.ompl_util import path_valid, plan_path
from pact_drake.planners.penetration_first import RATE_THRESHOLD, PenetrationFirst
from pact_drake.planners.person_shapes import PersonShapes
from pydrake.math import RigidTransform

from pact_drake.catalog import load_object_kinds, load_scene
from pact_drake.fetch import load_fetch_spec
from tests.counter_samples import checker_verdicts, counter_configurations

M = load_fetch_spec()


@pytest.fixture(scope="module")
def world():
    return PlanningWorld(load_scene("apartment"), load_object_kinds(), PlanningConfig())


def _penetrates(world: PlanningWorld, Q: np.ndarray) -> np.ndarray:
    fast = world._penetration_first
    out = []
    for q in Q:
        world.checker.UpdateContextPositions(fast.context, q)
        out.append(fast.context.GetQueryObject().HasCollisions())
    return np.array(out)


@pytest.mark.parametrize("case", ["empty hand", "holding", "fine fingers"])
def test_penetration_first_gives_the_checkers_answers(world, case):
    counter = world.catalog.receptacle("kitchen_counter").center
    q_person = PersonShapes().default_positions()
    q_person[4:7] = [counter[0] + 0.9, counter[1] + 0.9, 0.95]  # beside the robot
    world.set_person_positions(q_person)
    held = world.catalog.objects[0].id
    Q = counter_configurations(world, 1200, seed=len(case))
    if case == "holding":
        world.attach(held, RigidTransform([0.0, 0.0, 0.0]))
    try:
        with fine_fingers(world, case == "fine fingers"):
            fast = world._penetration_first
            assert fast is not None and fast.usable()
            got = fast.are_free(Q)
            truth = checker_verdicts(world, Q)
            penetrating = _penetrates(world, Q)
    finally:
        if case == "holding":
            world.detach(world.object_pose(held))
    assert np.array_equal(got, truth)
    # Each step decides some: a penetration, and a gap within the padding only.
    assert penetrating.sum() > 50
    assert np.sum(~truth & ~penetrating) > 0
    assert truth.sum() > 50


def test_a_negative_padding_is_refused_and_would_disagree(world):
    """Positive control: with a padding below 0 (touching allowed) penetration no longer
    implies the checker's collision, so the comparison above would fail; ``usable``
    says no and PlanningWorld.are_free goes back to the checker."""
    saved = np.array(world.checker.GetPaddingMatrix(), copy=True)
    padding = saved.copy()
    padding[padding > 0] = -0.03
    world.checker.SetPaddingMatrix(padding)
    try:
        fast = world._penetration_first
        Q = counter_configurations(world, 600, seed=11)
        truth = checker_verdicts(world, Q)
        assert not fast.usable()
        assert np.any(fast.are_free(Q) != truth)
        fast.colliding_rate = 1.0
        assert np.array_equal(world.are_free(Q[:, world.fetch_slice]), truth)
    finally:
        world.checker.SetPaddingMatrix(saved)


def test_a_padding_changed_between_calls_is_in_force_at_once(world):
    """The padding's extremes and rows are kept between calls, refreshed when the
    checker's matrix changes: a larger padding set after a call decides the next one
    (batch and single), as it does the checker's."""
    fast = world._penetration_first
    Q = counter_configurations(world, 600, seed=5)
    before = fast.are_free(Q)
    saved = np.array(world.checker.GetPaddingMatrix(), copy=True)
    padding = saved.copy()
    padding[padding > 0] = 0.05
    world.checker.SetPaddingMatrix(padding)
    try:
        assert fast.usable()
        truth = checker_verdicts(world, Q)
        batch = fast.are_free(Q)
        single = np.array([fast.is_free(q) for q in Q])
    finally:
        world.checker.SetPaddingMatrix(saved)
    assert np.array_equal(batch, truth) and np.array_equal(single, truth)
    assert np.sum(before & ~truth) > 0  # positive control: the new padding changed verdicts
    assert np.array_equal(fast.are_free(Q), before)  # and the old one is back in force


def test_planning_world_takes_the_cheaper_path_with_the_same_answers(world):
    fast = world._penetration_first
    Q = counter_configurations(world, 400, seed=3)
    truth = checker_verdicts(world, Q)
    assert 0.3 < 1 - truth.mean() < 0.9  # mostly colliding: the rate crosses the threshold
    fast.colliding_rate = 0.0
    calls = []
    original = fast.are_free
    fast.are_free = lambda full, *rest: calls.append(len(full)) or original(full, *rest)
    try:
        answers = np.concatenate([world.are_free(Q[k:k + 40, world.fetch_slice])
                                  for k in range(0, len(Q), 40)])
    finally:
        del fast.are_free
    assert np.array_equal(answers, truth)
    assert fast.colliding_rate > RATE_THRESHOLD
    assert calls and sum(calls) < len(Q)  # the checker's batches first, then this path
    fast.record(np.ones(500, bool))  # a run of free configurations: back to the checker
    assert not fast.worth_it()


def test_a_checker_filtering_the_robot_against_the_scene_is_not_supported(world):
    gripper = world.plant.GetBodyByName("gripper_link", world.fetch)
    world.checker.SetCollisionFilteredBetween(gripper, world.plant.world_body(), True)
    try:
        fast = PenetrationFirst(world.checker, world.plant)
        assert not fast.supported and "environment" in fast.reason
        assert not fast.usable()
        assert not world._penetration_first.usable()  # its filters are not the checker's now
    finally:
        world.checker.SetCollisionFilteredBetween(gripper, world.plant.world_body(), False)
    assert world._penetration_first.usable()


def test_an_all_or_nothing_check_stops_at_the_first_collision(world):
    """``validity(...).all_free`` is ``np.all`` of the batch's verdicts on every path; on
    the penetration-first and the padded-twins paths it checks no row after the first
    colliding one."""
    fast = world._penetration_first
    twins = world._twins
    Q = counter_configurations(world, 480, seed=7)[:, world.fetch_slice]
    valid = world.validity(world.full_q(M.ready)[world.fetch_slice], np.arange(Q.shape[1]))
    truth = checker_verdicts(world, np.array([world.full_q(q) for q in Q]))
    paths = (("checker", 0.0, None), ("penetration first", 1.0, twins), ("twins", 0.0, twins))
    try:
        for path, rate, kept in paths:
            world._twins = kept
            for k in range(0, len(Q), 8):
                fast.colliding_rate = rate
                before = world.num_checks
                assert valid.all_free(Q[k:k + 8]) == bool(truth[k:k + 8].all())
                checked = world.num_checks - before
                if path != "checker" and not truth[k:k + 8].all():
                    assert checked == int(np.argmin(truth[k:k + 8])) + 1, path
                else:
                    assert checked == 8, path
    finally:
        world._twins = twins
    # Positive control: the batches above held collisions before their last row.
    assert any(not truth[k:k + 7].all() for k in range(0, len(Q), 8))


def test_a_search_is_the_same_with_all_or_nothing_checks(world):
    """An OMPL search sees the same verdicts and spends the same budget whether edges
    are answered by ``all_free`` (stopping early) or by whole batches."""
    fast = world._penetration_first
    Q = counter_configurations(world, 400, seed=9)
    free = Q[checker_verdicts(world, Q)][:, world.fetch_slice]
    idx = np.asarray(M.arm_torso)
    posture = free[0]
    start = free[0][idx]
    goal = next(q[idx] for q in free[1:]  # one the straight edge cannot reach
                if not path_valid(np.array([start, q[idx]]), world.validity(posture, idx), 0.05))
    lo = world.plant.GetPositionLowerLimits()[world.fetch_slice][idx]
    hi = world.plant.GetPositionUpperLimits()[world.fetch_slice][idx]
    full = world.validity(posture, idx)

    def whole(x):
        return full(x)

    whole.batch = full.batch
    paths, checks = [], []
    for valid in (full, whole):
        fast.colliding_rate = 0.5
        before = world.num_checks
        paths.append(plan_path(lower=lo, upper=hi, is_valid=valid, start=start, goals=[goal],
                               planner="RRTConnect", time_limit_s=60.0, edge_step=0.05, seed=5,
                               name="all-or-nothing", check_budget=20_000))
        checks.append(world.num_checks - before)
    assert np.array_equal(paths[0], paths[1])
    assert len(paths[0]) > 2  # a search, not the straight edge
    assert checks[0] < checks[1]  # the early stops spared Drake some checks
