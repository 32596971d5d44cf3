"""The planning world's checker-added shapes: objects, the person's clearance, the
held object; and OMPL solves that end on a collision-check budget."""

import dataclasses
import time

import numpy as np
import pytest
from pact_drake.planners.collision import PlanningWorld
from pact_drake.planners.config import PlanningConfig
from pact_drake.planners.ompl_util import PlanningTimeout, plan_path
from pact_drake.planners.person_shapes import PersonShapes, grown, signature
from pydrake.math import RigidTransform

from pact_drake.catalog import load_object_kinds, load_scene
from pact_drake.fetch import load_fetch_spec

M = load_fetch_spec()
CFG = PlanningConfig()


@pytest.fixture(scope="module")
def world():
    return PlanningWorld(load_scene("apartment"), load_object_kinds(), CFG)


def _person_at(x: float, y: float) -> np.ndarray:
    """The humanoid's q standing upright at (x, y), facing +x."""
    q = PersonShapes().default_positions()
    q[4:7] = [x, y, 0.95]
    return q


def _first_contact(world: PlanningWorld, person_xy, start_xy, direction) -> float:
    """Distance (m) from the start at which the stowed Fetch, driven towards the
    person in 5 mm steps, first collides."""
    for k in range(400):
        d = 0.005 * k
        base = np.array([start_xy[0] + d * direction[0], start_xy[1] + d * direction[1], 0.0])
        if not world.is_free(M.with_base(M.stow, base)):
            return d
    raise AssertionError("never collided")


def test_the_person_is_kept_at_the_clearance(world):
    catalog = world.catalog
    x0, y0 = catalog.robot_start[:2]
    person = (x0 + 1.6, y0)
    # Nothing in between (checked without the person first).
    free_world = PlanningWorld(catalog, world.kinds, CFG, with_human=False)
    assert all(free_world.is_free(M.with_base(M.stow, [x0 + 0.005 * k, y0, 0.0]))
               for k in range(300)), "the test corridor must be empty"
    tight = PlanningWorld(catalog, world.kinds,
                          dataclasses.replace(CFG, person_clearance_m=CFG.padding_m))
    tight.set_person_positions(_person_at(*person))
    world.set_person_positions(_person_at(*person))
    d_tight = _first_contact(tight, person, (x0, y0), (1.0, 0.0))
    d_clear = _first_contact(world, person, (x0, y0), (1.0, 0.0))
    # The grown person stops the robot (clearance - padding) earlier, to the step.
    assert d_tight - d_clear == pytest.approx(CFG.person_clearance_m - CFG.padding_m, abs=0.006)
    pairs = world.colliding_pairs(M.with_base(M.stow, [x0 + d_clear, y0, 0.0]), CFG.padding_m)
    assert any(name.startswith("person:") for pair in pairs for name in pair)
    # Moving the person away frees the same configuration.
    world.set_person_positions(_person_at(x0 + 3.5, y0 + 3.0))
    assert d_clear < 1.5  # inside the corridor checked empty above
    assert world.is_free(M.with_base(M.stow, [x0 + d_clear, y0, 0.0]))


def test_objects_are_in_the_world_until_removed(world):
    oid = "red_mug"
    X = world.object_pose(oid)
    p = X.translation()
    # The mug moved to where the hand is: the hand is in the mug.
    ready = M.with_base(M.ready, world.catalog.robot_start)
    grasp_z = world.X_WG(ready).translation()[2]
    base = np.array([p[0] - 0.75, p[1], 0.0])
    q = M.with_base(M.ready, base)
    X_WG = world.X_WG(q).translation()
    world.set_object_pose(oid, RigidTransform(X.rotation(), [X_WG[0], X_WG[1], grasp_z]))
    try:
        assert not world.is_free(q)
        assert any(oid in pair for pair in world.colliding_pairs(q, CFG.padding_m))
        with world.without_object(oid):
            assert not any(oid in pair for pair in world.colliding_pairs(q, CFG.padding_m))
        assert not world.is_free(q), "the object is back after without_object"
    finally:
        world.set_object_pose(oid, X)


def test_a_shape_and_pose_set_again_is_left_as_it_is(world):
    """Setting a geometry to the shape and pose it has is skipped (no ChangeShape, the
    caches kept); every other change is applied. Positive control: the mug moved into the
    hand collides, and once put back the pairs are as before."""
    oid = "red_mug"
    X = world.object_pose(oid)
    p = X.translation()
    q = M.with_base(M.ready, np.array([p[0] - 0.75, p[1], 0.0]))
    X_in_hand = RigidTransform(X.rotation(), world.X_WG(q).translation())
    world.set_object_pose(oid, X)  # a shape registered with the world is set once
    version = world._geometry_version
    pairs_before = world.colliding_pairs(q, CFG.padding_m)
    world.set_object_pose(oid, RigidTransform(X))  # equal to the pose it has
    assert world._geometry_version == version
    try:
        world.set_object_pose(oid, X_in_hand)
        assert world._geometry_version == version + 1
        assert not world.is_free(q)
        world.set_object_pose(oid, RigidTransform(X_in_hand))
        assert world._geometry_version == version + 1 and not world.is_free(q)
    finally:
        world.set_object_pose(oid, X)
    assert world._geometry_version == version + 2
    assert world.colliding_pairs(q, CFG.padding_m) == pairs_before


def test_shape_signatures():
    from pydrake.geometry import Box, Capsule, Cylinder, Ellipsoid, Sphere

    assert signature(Box(1, 2, 3)) == signature(Box(1, 2, 3)) == ("box", 1, 2, 3)
    assert signature(Capsule(0.1, 0.5)) != signature(Cylinder(0.1, 0.5))
    assert signature(Sphere(0.1)) != signature(Ellipsoid(0.1, 0.1, 0.1))
    assert signature(grown(Sphere(0.1), 0.05)) == ("sphere", pytest.approx(0.15))
    assert signature(Box(1, 2, 3)) != signature(Box(1, 2, 3.001))


def test_grown_shapes():
    from pydrake.geometry import Box, Capsule, Cylinder, Sphere

    assert grown(Box(1, 2, 3), 0.1).width() == pytest.approx(1.2)
    assert grown(Sphere(0.1), 0.05).radius() == pytest.approx(0.15)
    capsule = grown(Capsule(0.1, 0.5), 0.05)
    assert (capsule.radius(), capsule.length()) == pytest.approx((0.15, 0.5))
    cylinder = grown(Cylinder(0.1, 0.5), 0.05)
    assert (cylinder.radius(), cylinder.length()) == pytest.approx((0.15, 0.6))
    assert grown(Box(1, 1, 1), 0.0).width() == 1


def _ring(seed: int, is_valid, budget, time_limit_s=30.0):
    return plan_path(
        lower=np.full(2, -1.0), upper=np.full(2, 1.0), is_valid=is_valid,
        start=np.array([-0.9, 0.0]), goals=[np.array([0.9, 0.0])], planner="RRTConnect",
        time_limit_s=time_limit_s, edge_step=0.01, seed=seed, name="ring",
        check_budget=budget,
    )


def _wall(q) -> bool:
    return abs(q[0]) > 0.1 or abs(q[1]) > 0.8


def test_a_check_budget_makes_a_solve_independent_of_speed():
    fast = _ring(5, _wall, 50_000)
    rng = np.random.default_rng(0)

    def slow(q) -> bool:  # a loaded machine: every check takes a random while
        time.sleep(float(rng.uniform(0.0, 2e-5)))
        return _wall(q)

    np.testing.assert_array_equal(_ring(5, slow, 50_000), fast)
    assert len(fast) > 2  # it did search (the straight edge is blocked)


def test_an_exhausted_budget_is_a_clear_timeout():
    with pytest.raises(PlanningTimeout, match="within 30 collision checks"):
        _ring(5, _wall, 30)
    with pytest.raises(PlanningTimeout, match=r"0\.01 s cap"):
        _ring(5, lambda q: time.sleep(0.002) or _wall(q), 10**9, time_limit_s=0.01)


def test_a_person_inside_the_clearance_shrinks_it_until_the_robot_can_move(world):
    catalog = world.catalog
    x0, y0 = catalog.robot_start[:2]
    q = M.with_base(M.stow, [x0, y0, 0.0])
    world.set_person_positions(_person_at(x0 + 3.5, y0 + 3.0))
    far = world.person_margin_m
    assert far == pytest.approx(CFG.person_clearance_m - CFG.padding_m)
    tight = PlanningWorld(catalog, world.kinds,
                          dataclasses.replace(CFG, person_clearance_m=CFG.padding_m))
    tight.set_person_positions(_person_at(x0 + 1.6, y0))
    touch = _first_contact(tight, None, (x0, y0), (1.0, 0.0))
    # The person 5 cm farther than where the bare (padding-only) person is touched:
    # the robot, where it stands, is inside the full clearance only.
    person = (x0 + 1.6 - touch + 0.05, y0)
    world.q_full[world.fetch_slice] = q  # the Fetch stands here (what sync_from sets)
    world.set_person_positions(_person_at(*person))
    assert 0.0 <= world.person_margin_m < far
    assert world.is_free(q), "the robot must be able to move away from the person"
    assert not world.is_free(M.with_base(M.stow, [x0 + 0.06, y0, 0.0])), \
        "the person's body still blocks the way towards them"
    world.set_person_positions(_person_at(x0 + 3.5, y0 + 3.0))
    assert world.person_margin_m == far


def test_a_person_against_the_robot_is_left_out_where_they_touch(world):
    x0, y0 = world.catalog.robot_start[:2]
    q = M.with_base(M.stow, [x0, y0, 0.0])
    world.q_full[world.fetch_slice] = q
    world.set_person_positions(_person_at(x0 + 0.35, y0))  # legs against the base
    assert world.person_margin_m == 0.0 and world.person_left_out
    assert world.is_free(q), "the robot must be able to move away"
    world.set_person_positions(_person_at(x0 + 3.5, y0 + 3.0))
    assert world.person_left_out == []


def test_a_moved_sphere_is_measured_where_it_is():
    """A fruit moved into the hand collides, and is named, where it now is; the person's
    head sphere counts at the person's head. Positive control: the raw anchored sphere
    (Drake measures distances to it at its pose from before ``ChangeShape``) reads free."""
    world = PlanningWorld(load_scene("apartment"), load_object_kinds(), CFG)
    fruit = next(o.id for o in world.catalog.objects if world.kinds[o.kind].shape == "sphere")
    counter = world.catalog.receptacle("kitchen_counter").center
    q = M.with_base(M.ready, (counter[0], counter[1] + 1.2, -np.pi / 2))
    assert world.is_free(q)
    X_WG = world.X_WG(q)
    world.set_object_pose(fruit, X_WG)
    assert not world.is_free(q)
    assert any(fruit in pair for pair in world.colliding_pairs(q))
    # The raw sphere, moved the same way: the checker no longer sees it.
    gid, shape = world._object_geometry[fruit]
    source = world.plant.get_source_id()

    def raw(model, context) -> None:
        model.scene_graph().ChangeShape(context.scene_graph_context(), source, gid, shape, X_WG)

    world.checker.PerformOperationAgainstAllModelContexts(raw)
    assert world.checker.CheckConfigCollisionFree(world.full_q(q))
    # The person's head sphere is measured at the person's head: its distance to the
    # floor (top face at z = 0) is its centre's height less its (grown) radius.
    x0, y0 = world.catalog.robot_start[:2]
    world.set_person_positions(_person_at(x0 + 2.0, y0))
    inspector = world.diagram.scene_graph().model_inspector()
    floor = next(g for g in inspector.GetAllGeometryIds() if inspector.GetName(g) == "floor")
    head = [(g, s) for g, s in world._person_geometry
            if "/head/" in inspector.GetName(g) and type(s).__name__ == "Sphere"]
    assert len(head) == 1
    gid, shape = head[0]
    poses = {inspector.GetName(g): X for (g, _), (_, X, _) in zip(
        world._person_geometry, PersonShapes().poses(_person_at(x0 + 2.0, y0)), strict=True)}
    z = poses[inspector.GetName(gid)].translation()[2]
    query = world._model_context.GetQueryObject()
    radius = shape.radius() + world.person_margin_m
    assert query.ComputeSignedDistancePairClosestPoints(gid, floor).distance == pytest.approx(
        z - radius, abs=1e-5)
