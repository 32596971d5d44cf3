"""Penetration-first collision checks (planners.penetration_first): the checker's answers,
in full scenes, and the path PlanningWorld.are_free takes."""

import numpy as np
import pytest
from pact_drake.planners.collision import PersonShapes, PlanningWorld
from pact_drake.planners.config import PlanningConfig
from pact_drake.planners.finger_padding import fine_fingers
from pact_drake.planners.penetration_first import RATE_THRESHOLD, PenetrationFirst
from pydrake.math import RigidTransform

from pact_drake.catalog import load_object_kinds, load_scene
from pact_drake.fetch import load_fetch_spec

M = load_fetch_spec()


@pytest.fixture(scope="module")
def world():
    return PlanningWorld(load_scene("apartment"), load_object_kinds(), PlanningConfig())


def _configurations(world: PlanningWorld, n: int, seed: int) -> np.ndarray:
    """Full plant q's: the base beside the kitchen counter, the torso and arm anywhere."""
    rng = np.random.default_rng(seed)
    counter = world.catalog.receptacle("kitchen_counter").center
    lo = world.plant.GetPositionLowerLimits()[world.fetch_slice]
    hi = world.plant.GetPositionUpperLimits()[world.fetch_slice]
    idx = np.asarray(M.arm_torso)
    Q = np.tile(world.full_q(M.ready), (n, 1))
    fetch = Q[:, world.fetch_slice]
    fetch[:, M.base] = np.column_stack([counter[0] + rng.uniform(-0.6, 0.6, n),
                                        counter[1] + 0.75 + rng.uniform(-0.1, 0.2, n),
                                        -np.pi / 2 + rng.uniform(-0.5, 0.5, n)])
    fetch[:, idx] = rng.uniform(np.maximum(lo[idx], -3.0), np.minimum(hi[idx], 3.0),
                                (n, len(idx)))
    Q[:, world.fetch_slice] = fetch
    return Q


def _checker(world: PlanningWorld, Q: np.ndarray) -> np.ndarray:
    return np.asarray(world.checker.CheckConfigsCollisionFree(list(Q)), bool)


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
    Q = _configurations(world, 1200, seed=len(case))
    if case == "holding":
        world.attach(held, RigidTransform([0.0, 0.0, 0.0]))
    try:
        with fine_fingers(world, case == "fine fingers"):
            fast = world._penetration_first
            assert fast is not None and fast.usable()
            got = fast.are_free(Q)
            truth = _checker(world, Q)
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
        Q = _configurations(world, 600, seed=11)
        truth = _checker(world, Q)
        assert not fast.usable()
        assert np.any(fast.are_free(Q) != truth)
        fast.colliding_rate = 1.0
        assert np.array_equal(world.are_free(Q[:, world.fetch_slice]), truth)
    finally:
        world.checker.SetPaddingMatrix(saved)


def test_planning_world_takes_the_cheaper_path_with_the_same_answers(world):
    fast = world._penetration_first
    Q = _configurations(world, 400, seed=3)
    truth = _checker(world, Q)
    assert 0.3 < 1 - truth.mean() < 0.9  # mostly colliding: the rate crosses the threshold
    fast.colliding_rate = 0.0
    calls = []
    original = fast.are_free
    fast.are_free = lambda full: calls.append(len(full)) or original(full)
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
