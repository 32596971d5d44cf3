"""Padded twins (planners.padded_twins): "surely free" only where the checker finds the
configuration free, in full scenes with the person, a held object and fine fingers, and
the checker's answers from PlanningWorld; positive controls for a missed mirror and for
a padding beyond the twins' growth."""

import numpy as np
import pytest
from pact_drake.planners.collision import PlanningWorld
from pact_drake.planners.config import PlanningConfig
from pact_drake.planners.finger_padding import fine_fingers
from pact_drake.planners.padded_twins import padded
from pact_drake.planners.person_shapes import PersonShapes
from pydrake.geometry import Box, Capsule, Cylinder, Ellipsoid, Sphere
from pydrake.math import RigidTransform

from pact_drake.catalog import load_object_kinds, load_scene
from pact_drake.fetch import load_fetch_spec
from tests.counter_samples import checker_verdicts, counter_configurations

M = load_fetch_spec()


@pytest.fixture(scope="module")
def world():
    world = PlanningWorld(load_scene("apartment"), load_object_kinds(), PlanningConfig())
    counter = world.catalog.receptacle("kitchen_counter").center
    q_person = PersonShapes().default_positions()
    q_person[4:7] = [counter[0] + 0.9, counter[1] + 0.9, 0.95]  # beside the robot
    world.set_person_positions(q_person)
    return world


def _surely(world: PlanningWorld, Q: np.ndarray) -> np.ndarray:
    return np.array([world._twins.surely_free(q) for q in Q])


def test_padded_shapes_grow_by_the_margin_on_every_side():
    box = padded(Box(0.2, 0.4, 0.6), 0.01)
    assert (box.width(), box.depth(), box.height()) == pytest.approx((0.22, 0.42, 0.62))
    assert padded(Sphere(0.1), 0.01).radius() == pytest.approx(0.11)
    capsule = padded(Capsule(0.05, 0.3), 0.01)
    assert (capsule.radius(), capsule.length()) == pytest.approx((0.06, 0.3))
    cylinder = padded(Cylinder(0.05, 0.3), 0.01)
    assert (cylinder.radius(), cylinder.length()) == pytest.approx((0.06, 0.32))
    with pytest.raises(TypeError, match="Ellipsoid"):
        padded(Ellipsoid(0.1, 0.2, 0.3), 0.01)


@pytest.mark.parametrize("case", ["empty hand", "holding", "fine fingers"])
def test_twins_say_free_only_where_the_checker_does(world, case):
    held = world.catalog.objects[0].id
    Q = counter_configurations(world, 1200, seed=10 + len(case))
    if case == "holding":
        world.attach(held, RigidTransform([0.0, 0.0, 0.0]))
    try:
        with fine_fingers(world, case == "fine fingers"):
            assert world._twins is not None and world._twins.usable()
            truth = checker_verdicts(world, Q)
            surely = _surely(world, Q)
            world._penetration_first.colliding_rate = 0.0  # twins first
            assert world._twins_first()
            got = world.are_free(Q[:, world.fetch_slice])
            one_by_one = [world.is_free(q) for q in Q[:200, world.fetch_slice]]
    finally:
        if case == "holding":
            world.detach(world.object_pose(held))
    assert not np.any(surely & ~truth)
    assert np.array_equal(got, truth)
    assert one_by_one == truth[:200].tolist()
    # Not vacuous: most free configurations are answered by the twins, and some are not.
    assert surely.sum() > 0.8 * truth.sum() > 100
    assert np.sum(truth & ~surely) > 0


def test_a_held_object_the_twins_missed_would_be_called_free(world, monkeypatch):
    """Positive control: without ``mirror`` the copy's hand stays empty, and configurations
    where the held object collides read surely free."""
    held = world.catalog.objects[0].id
    Q = counter_configurations(world, 1200, seed=7)
    monkeypatch.setattr(world._twins, "mirror", lambda *args: None)
    world.attach(held, RigidTransform([0.0, 0.0, 0.0]))
    try:
        truth = checker_verdicts(world, Q)
        surely = _surely(world, Q)
    finally:
        world.detach(world.object_pose(held))
    assert np.sum(surely & ~truth) > 0


def test_a_padding_beyond_the_twins_turns_them_off(world):
    """A padding larger than the twins' growth: ``usable`` is False and PlanningWorld
    still gives the checker's answers; the twins alone would call colliding ones free
    (positive control)."""
    Q = counter_configurations(world, 800, seed=3)
    saved = np.array(world.checker.GetPaddingMatrix(), copy=True)
    grown = saved + 0.05
    np.fill_diagonal(grown, saved.diagonal())
    fetch_bodies = [int(b) for b in world.plant.GetBodyIndices(world.fetch)]
    grown[np.ix_(fetch_bodies, fetch_bodies)] = saved[np.ix_(fetch_bodies, fetch_bodies)]
    world.checker.SetPaddingMatrix(grown)
    try:
        assert not world._twins.usable()
        assert not world._twins_first()
        truth = checker_verdicts(world, Q)
        got = world.are_free(Q[:, world.fetch_slice])
        surely = _surely(world, Q)
    finally:
        world.checker.SetPaddingMatrix(saved)
    assert world._twins.usable()
    assert np.array_equal(got, truth)
    assert np.sum(surely & ~truth) > 0


def test_twins_can_be_turned_off():
    config = PlanningConfig(padded_twins=False)
    world = PlanningWorld(load_scene("apartment"), load_object_kinds(), config)
    assert world._twins is None and not world._twins_first()
