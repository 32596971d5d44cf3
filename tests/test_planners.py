"""Collision checking, OMPL wrappers, grasp IK and base/arm planning in a real scene."""

import math

import numpy as np
import pytest
from pact_drake.planners.arm_planner import UNTUCK_TORSO, ArmPlanner
from pact_drake.planners.base_planner import BasePlanner, base_limits
from pact_drake.planners.collision import PlanningWorld
from pact_drake.planners.config import PlanningConfig
from pact_drake.planners.diff_drive import body_velocity, is_turn_drive_turn
from pact_drake.planners.grasp import FINGERTIP_REACH_M, SLIDE_STEP_M, GraspFailure, GraspPlanner
from pact_drake.planners.grasp_geometry import depth_inside, footprint_radius, free_sides
from pact_drake.planners.ompl_util import (
    PlanningTimeout,
    all_valid,
    plan_path,
    planner_class,
    shortcut,
)
from pact_drake.planners.pick_place import GoalFailure, plan_goal, plan_stow, stow_here
from pact_drake.planners.retime import limit_ratios, sample_trajectory
from pydrake.math import RigidTransform

from pact_drake.catalog import load_object_kinds, load_scene
from pact_drake.fetch import load_fetch_spec
from pact_drake.world import Goal

M = load_fetch_spec()
CFG = PlanningConfig()


@pytest.fixture(scope="module")
def world():
    return PlanningWorld(load_scene("apartment"), load_object_kinds(), CFG)


def stowed(base):
    return M.with_base(M.stow, np.asarray(base, float))


def test_free_and_colliding_configurations(world):
    start = world.catalog.robot_start
    assert world.is_free(stowed(start))
    counter = world.catalog.receptacle("kitchen_counter")
    inside = stowed([counter.center[0], counter.center[1], 0.0])  # base inside the counter
    assert not world.is_free(inside)
    assert any(b == "world" for pair in world.colliding_pairs(inside) for b in pair)


def test_held_object_is_counted_and_filtered_against_the_hand(world):
    base = np.array(world.catalog.robot_start)
    q = M.with_base(M.ready, base)
    assert world.is_free(q)
    X_WG = world.X_WG(q)
    # A long box held 0.3 m below the grasp frame reaches into the floor: a collision
    # only because of the held object.
    oid = "cereal_box"  # 0.27 m tall
    X_GO = RigidTransform([0.0, 0.0, 0.0])
    with world.holding(oid, X_GO):
        assert world.is_free(q), "an object in the fingers must not collide with the hand"
    X_low = RigidTransform(
        X_WG.rotation().inverse().multiply(np.array([0.0, 0.0, -X_WG.translation()[2] + 0.05]))
    )
    with world.holding(oid, X_low):
        assert not world.is_free(q)
        assert any(b == f"held:{oid}" for pair in world.colliding_pairs(q) for b in pair)
    assert world.is_free(q)  # detached again


def test_planner_names_resolve_and_bad_name_is_clear():
    assert planner_class("RRTConnect").__name__ == "RRTConnect"
    with pytest.raises(ValueError, match="RRTConnect"):
        planner_class("NoSuchPlanner")
    with pytest.raises(ValueError, match="unknown OMPL planner"):
        ArmPlanner.__init__(object.__new__(ArmPlanner), None, PlanningConfig(arm_planner="Foo"), 0)


def _ring_problem(seed, planner="RRTConnect"):
    return plan_path(
        lower=np.full(2, -1.0),
        upper=np.full(2, 1.0),
        is_valid=lambda q: abs(q[1]) > 0.2 or abs(q[0]) > 0.8,
        start=np.array([-0.9, 0.0]),
        goals=[np.array([0.0, 0.5]), np.array([0.0, -0.5])],
        planner=planner,
        time_limit_s=1.0,
        edge_step=0.01,
        seed=seed,
        name="ring",
    )


def test_same_seed_same_path_different_seed_different_path():
    a, b, c = _ring_problem(3), _ring_problem(3), _ring_problem(4)
    np.testing.assert_array_equal(a, b)
    assert a.shape != c.shape or not np.array_equal(a, c)
    for planner in ("RRT", "RRTstar", "BITstar"):
        path = _ring_problem(5, planner)
        assert path[0, 0] == -0.9 and abs(path[-1, 1]) == 0.5


def test_timeout_names_the_goal():
    with pytest.raises(PlanningTimeout, match="walled-in"):
        plan_path(
            lower=np.zeros(2),
            upper=np.ones(2),
            is_valid=lambda q: abs(q[0] - 0.5) > 0.1,
            start=np.array([0.1, 0.5]),
            goals=[np.array([0.9, 0.5])],
            planner="RRTConnect",
            time_limit_s=0.2,
            edge_step=0.01,
            seed=1,
            name="walled-in",
        )


def test_grasp_ik_satisfies_its_constraints(world):
    planner = GraspPlanner(world, CFG, np.random.default_rng(0))
    pick = planner.plan_pick("red_mug")
    X_WG = pick.X_WO.multiply(pick.candidate.X_OG)
    X = planner.ik.X_WG(pick.q_grasp)
    assert np.linalg.norm(X.translation() - X_WG.translation()) < 2e-3
    R_err = X.rotation().inverse().multiply(X_WG.rotation()).ToAngleAxis().angle()
    assert R_err < 0.011
    assert np.all(pick.q_grasp >= M.lower - 1e-9) and np.all(pick.q_grasp <= M.upper + 1e-9)
    np.testing.assert_array_equal(pick.q_grasp[M.base], pick.base)
    assert world.is_free(pick.q_pregrasp)
    with world.without_object("red_mug"):
        assert world.is_free(pick.q_grasp)


def test_place_spots_lie_within_reach_of_an_accessible_edge(world):
    # The bed (1.3 x 1.4 m) is reachable from its +x and -y sides only.
    planner = GraspPlanner(world, CFG, np.random.default_rng(0))
    bed = world.catalog.receptacle("bed")
    sides = free_sides(world.catalog, bed)
    assert sorted(sd.name for sd in sides) == ["+x", "-y"]
    spots = planner.sample_placements(bed, world.kinds["soap_bar"], "soap_bar", 12)
    assert len(spots) >= 6
    for p in spots:
        u, v = p[0] - bed.center[0], p[1] - bed.center[1]
        depth = min(bed.extent[0] / 2 - u, bed.extent[1] / 2 + v)  # in from +x / -y
        assert -1e-9 <= depth <= CFG.place_edge_reach_m + 1e-9
    # Standoffs face an accessible side first.
    base = planner._standoffs(bed, spots[0])[0]
    assert base[0] > bed.center[0] + bed.extent[0] / 2 or base[1] < bed.center[1] - 0.7


def test_low_shelf_pick_uses_a_side_grasp(world):
    planner = GraspPlanner(world, CFG, np.random.default_rng(0))
    pick = planner.plan_pick("red_book")  # on bookshelf_low, surface at 0.35 m
    assert world.catalog.object("red_book").receptacle == "bookshelf_low"
    assert not pick.candidate.is_top
    with world.without_object("red_book"):
        assert world.is_free(pick.q_grasp)


def test_unreachable_and_boxed_in_objects_fail_with_reasons(world):
    planner = GraspPlanner(world, CFG, np.random.default_rng(0))
    with pytest.raises(GraspFailure) as high:
        planner.plan_pick("old_teddy_bear")  # on wardrobe_top, 2 m up
    assert high.value.reason == "unreachable"
    with pytest.raises(GraspFailure) as boxed:
        planner.plan_pick("model_car")  # inside the display case
    assert boxed.value.reason in ("no_ik", "unreachable")


def test_base_plan_respects_speed_limits_and_avoids_collisions(world):
    q0 = stowed(world.catalog.robot_start)
    goal = np.array([7.1, 1.07, -math.pi / 2])  # in front of the kitchen counter
    plan = BasePlanner(world, CFG, seed=0).plan(q0, goal, "to counter")
    vel, acc = base_limits(CFG)
    v, a = limit_ratios(plan.timed.trajectory, vel, acc)
    assert v <= 1.0 + 1e-9 and a <= 1.0 + 1e-9
    # The planar speed (not only each axis) keeps max_base_speed.
    v_planar, a_planar = limit_ratios(plan.timed.trajectory, vel, acc, planar=(0, 1))
    assert v_planar <= 1.0 + 1e-9 and a_planar <= 1.0 + 1e-9
    assert plan.timed.duration_s == pytest.approx(plan.timed.trajectory.end_time())
    for xyt in sample_trajectory(plan.timed.trajectory, 0.05):
        assert world.is_free(M.with_base(q0, xyt))
    np.testing.assert_allclose(plan.path[-1][:2], goal[:2])
    # A differential drive: turns in place and straight drives, never sideways.
    assert is_turn_drive_turn(plan.path) and len(plan.path) >= 3
    traj = plan.timed.trajectory
    for t in np.linspace(0.0, traj.end_time(), 301):
        yaw = traj.value(t).ravel()[2]
        xd, yd, _ = traj.EvalDerivative(t, 1).ravel()
        assert abs(body_velocity(yaw, xd, yd)[1]) < 1e-9
    np.testing.assert_allclose(traj.value(traj.end_time()).ravel(), plan.path[-1], atol=1e-12)
    assert abs(math.remainder(plan.path[-1][2] - goal[2], 2 * math.pi)) < 1e-9


def test_torso_rises_during_the_drive(world):
    q0 = stowed(world.catalog.robot_start)
    goal = np.array([7.1, 1.07, -math.pi / 2])
    plan = BasePlanner(world, CFG, seed=0).plan(q0, goal, "to counter, torso up", torso_to=0.3)
    torso = int(M.torso[0])
    assert list(plan.indices) == [*M.base, torso]
    traj = plan.timed.trajectory
    assert traj.value(traj.end_time()).ravel()[3] == pytest.approx(0.3)
    vel, acc = base_limits(CFG)
    v_torso = float(world.plant.GetVelocityUpperLimits()[world.fetch_slice][torso])
    v, _ = limit_ratios(traj, np.append(vel, v_torso),
                        np.append(acc, v_torso * CFG.accel_scale), planar=(0, 1))
    assert v <= 1.0 + 1e-9
    for x in sample_trajectory(traj, 0.05):
        q = M.with_base(q0, x[:3])
        q[torso] = x[3]
        assert world.is_free(q)
    assert is_turn_drive_turn(plan.path[:, :3])
    np.testing.assert_allclose(plan.path[-1], traj.value(traj.end_time()).ravel(), atol=1e-12)


def test_torso_samples_at_the_target_are_answered_as_the_checker_would(world):
    """A drive that raises the torso: the samples at the target height go through the
    base's guard in that posture, the rest to the checker; either way the answer is
    the checker's on every sample. Positive controls: a collision among either part."""
    q0 = stowed(world.catalog.robot_start)
    goal = np.array([7.1, 1.07, -math.pi / 2])
    planner = BasePlanner(world, CFG, seed=0)
    plan = planner.plan(q0, goal, "to counter, torso up", torso_to=0.3)
    samples = sample_trajectory(plan.timed.trajectory, CFG.check_step_s)
    target = float(samples[-1, 3])
    settled = samples[:, 3] == target
    assert 0 < settled.sum() < len(samples) - 5  # both parts are there
    every = world.validity(q0, np.append(M.base, M.torso[0]))
    assert planner._torso_samples_free(q0, samples, target) and all_valid(samples, every)
    counter = world.catalog.receptacle("kitchen_counter")
    for part in (settled, ~settled):
        hitting = samples.copy()
        hitting[np.flatnonzero(part)[len(np.flatnonzero(part)) // 2], :2] = counter.center[:2]
        assert not all_valid(hitting, every)
        assert not planner._torso_samples_free(q0, hitting, target)


def test_arm_plan_within_joint_limits(world):
    base = np.array(world.catalog.robot_start)
    q0 = stowed(base)
    goal = M.with_base(M.ready, base)
    plan = ArmPlanner(world, CFG, seed=0).plan(q0, [goal], "unstow")
    arm = ArmPlanner(world, CFG, seed=0)
    for x in sample_trajectory(plan.timed.trajectory, 0.02):
        assert np.all(x >= arm.lower - 1e-5) and np.all(x <= arm.upper + 1e-5)
    v, a = limit_ratios(plan.timed.trajectory, arm.vel, arm.vel * CFG.accel_scale)
    assert v <= 1.0 + 1e-9 and a <= 1.0 + 1e-9


def test_threaded_planner_is_refused_not_deadlocked():
    with pytest.raises(ValueError, match="second thread"):
        planner_class("PRM")


def test_shortcut_drops_needless_waypoints_but_keeps_clear_of_obstacles():
    # A wall at x = 0.5 for y < 0.8: the path must pass above it.
    def valid(q):
        return not (abs(q[0] - 0.5) < 0.05 and q[1] < 0.8)

    path = np.array([[0.0, 0.0], [0.0, 0.5], [0.0, 0.9], [0.5, 0.9], [1.0, 0.9], [1.0, 0.0]])
    short = shortcut(path, valid, 0.01)
    assert len(short) < len(path)
    np.testing.assert_array_equal(short[0], path[0])
    np.testing.assert_array_equal(short[-1], path[-1])
    for a, b in zip(short[:-1], short[1:], strict=True):
        for t in np.linspace(0.0, 1.0, 200):
            assert valid(a + (b - a) * t)


def test_batched_validity_checks_whole_edges_and_finds_a_clear_path():
    # Same ring problem, but the validity function offers a batch form (as
    # PlanningWorld.validity does): OMPL's motion checks then come as whole edges.
    def single(q):
        return abs(q[1]) > 0.2 or abs(q[0]) > 0.8

    batches = []

    def batch(X):
        batches.append(len(X))
        return np.array([single(x) for x in X])

    single.batch = batch
    for planner in ("RRTConnect", "RRT", "KPIECE1", "BITstar"):
        batches.clear()
        path = plan_path(
            lower=np.full(2, -1.0), upper=np.full(2, 1.0), is_valid=single,
            start=np.array([-0.9, 0.0]), goals=[np.array([0.0, 0.5])], planner=planner,
            # A check budget ends the search, so loaded cores cannot fail it; the
            # wall-clock limit only caps a pathological solve.
            time_limit_s=60.0, edge_step=0.01, seed=3, name="ring, batched",
            check_budget=20_000,
        )
        assert len(batches) > 10 and max(batches) > 1, planner
        np.testing.assert_array_equal(path[-1], [0.0, 0.5])
        for a, b in zip(path[:-1], path[1:], strict=True):  # clear at a quarter edge step
            n = int(np.ceil(np.max(np.abs(b - a)) / 0.0025))
            for t in np.linspace(0.0, 1.0, n + 1):
                assert single(a + (b - a) * t), planner


def _grasp_frame_depth(planner, q, rec, outward):
    """How far the grasp frame at q lies inside rec's edge along ``outward``."""
    return depth_inside(rec, planner.ik.X_WG(q).translation(), outward)


def test_shelf_pick_comes_in_and_slides_out_past_the_front_edge(world):
    planner = GraspPlanner(world, CFG, np.random.default_rng(0))
    pick = planner.plan_pick("red_book")  # bookshelf_low: under a board
    shelf = world.catalog.receptacle("bookshelf_low")
    X_WG = pick.X_WO.multiply(pick.candidate.X_OG)
    out = -np.array(X_WG.rotation().col(0))  # back along the approach
    assert _grasp_frame_depth(planner, pick.q_pregrasp, shelf, out) + FINGERTIP_REACH_M < 0
    # The lifted book slides out along the approach axis as far as the arm reaches
    # from this standoff (the arm planner takes it from there).
    assert pick.extraction is not None
    X_WO_out = planner.ik.X_WG(pick.extraction[-1]).multiply(pick.X_GO)
    slid = depth_inside(shelf, pick.X_WO.translation(), out)
    slid -= depth_inside(shelf, X_WO_out.translation(), out)
    assert slid >= SLIDE_STEP_M - 0.01
    with world.holding("red_book", pick.X_GO):
        steps = np.vstack([pick.q_lift, pick.extraction])
        assert all(planner._edge_free(a, b) for a, b in zip(steps[:-1], steps[1:], strict=True))


def test_shelf_place_slides_a_tall_object_in_from_outside(world):
    # The water bottle (0.22 m) stands on the dining table; the low shelf has 0.38 m
    # of clearance: no top grasp fits under its board, so the pick takes a side grasp
    # even where a top grasp would come first.
    planner = GraspPlanner(world, CFG, np.random.default_rng(0))
    shelf = world.catalog.receptacle("bookshelf_low")
    pick = planner.plan_pick("water_bottle", target=shelf)
    assert not pick.candidate.is_top
    with world.holding("water_bottle", pick.X_GO):
        place = planner.plan_place(pick, shelf.id)
        assert place.insertion is not None and place.slides_complete
        X_WG = place.X_WO.multiply(pick.candidate.X_OG)
        out = -np.array(X_WG.rotation().col(0))  # back along the approach
        X_WO_in = planner.ik.X_WG(place.insertion[0]).multiply(pick.X_GO)
        radius = footprint_radius(world.kinds["water_bottle"])
        assert depth_inside(shelf, X_WO_in.translation(), out) + radius < 0
        steps = np.vstack([place.insertion, place.q_preplace])
        assert all(planner._edge_free(a, b) for a, b in zip(steps[:-1], steps[1:], strict=True))
    assert _grasp_frame_depth(planner, place.q_retreat, shelf, out) + FINGERTIP_REACH_M < 0


def _restored(world):
    """Put the planning world's objects back where they are now (plan_goal moves them)."""
    poses = {o.id: world.object_pose(o.id) for o in world.catalog.objects}

    def restore():
        if world.held is not None:
            world.detach(poses[world.held.object_id])
        for oid, X in poses.items():
            world.set_object_pose(oid, X)

    return restore


def test_plan_goal_rejects_unknown_kinds_objects_and_receptacles(world):
    q = stowed(world.catalog.robot_start)
    for goal, match in [
        (Goal("fetch_me", "red_mug", "dining_table"), "unknown goal kind"),
        (Goal("pick_place", "no_such_mug", "dining_table"), "no object 'no_such_mug'"),
        (Goal("pick_place", "red_mug", "no_such_table"), "no receptacle 'no_such_table'"),
    ]:
        with pytest.raises(GoalFailure, match=match) as info:
            plan_goal(world, CFG, q, goal, 0, "goal1")
        assert info.value.reason == "not_found"


def test_plan_goal_is_one_continuous_plan_and_same_seed_same_plan(world):
    q0 = stowed(world.catalog.robot_start)
    goal = Goal("pick_place", "red_mug", "dining_table")
    restore = _restored(world)
    plans = []
    try:
        for _ in range(2):
            plans.append(plan_goal(world, CFG, q0, goal, 7, "goal1:red_mug->dining_table", M))
            restore()
    finally:
        restore()
    plan = plans[0]
    names = [s.name for s in plan.segments]
    assert names[0] == "navigate" and names[-1] == "close gripper"
    assert [s.event for s in plan.segments if s.event] == ["grasp", "release"]
    assert names.index("transport") > names.index("carry") > names.index("lift")
    q = q0
    for seg in plan.segments:  # each motion starts where the one before ends
        traj = seg.trajectory
        np.testing.assert_allclose(traj.value(traj.start_time()).ravel(), q, atol=1e-9)
        q = traj.value(traj.end_time()).ravel()
    x, y, yaw = q[M.base]
    np.testing.assert_allclose([x, y], plan.place.base[:2], atol=1e-9)
    assert abs(math.remainder(yaw - plan.place.base[2], 2 * math.pi)) < 1e-9
    assert plan.duration == pytest.approx(sum(s.duration for s in plan.segments))
    again = plans[1]
    assert [s.name for s in again.segments] == names
    for a, b in zip(plan.segments, again.segments, strict=True):
        np.testing.assert_array_equal(a.trajectory.get_segment_times(),
                                      b.trajectory.get_segment_times())
        np.testing.assert_array_equal(a.trajectory.value(a.trajectory.end_time()),
                                      b.trajectory.value(b.trajectory.end_time()))


def test_stow_here_and_plan_stow(world):
    base = np.array(world.catalog.robot_start)
    assert plan_stow(world, CFG, stowed(base), 0, "stow") == []
    q = M.with_gripper(M.with_base(M.ready, base), 0.03)
    target = stow_here(world, M, q)
    assert M.is_stowed(target) and np.all(target[M.gripper] == 0.0)
    assert target[M.torso[0]] >= UNTUCK_TORSO
    motions = plan_stow(world, CFG, q, 0, "stow")
    assert len(motions) == 2  # the arm, then the gripper closes
    np.testing.assert_allclose(motions[0].value(0.0).ravel(), q, atol=1e-9)
    end = motions[-1].value(motions[-1].end_time()).ravel()
    np.testing.assert_allclose(end, target, atol=1e-6)
