"""Real goals that failed in episodes, replayed from the station state they met.

Each entry of ``tests/data/hard_goals.json`` was recorded when a goal failed in a
kinematic episode (the README default run and Oracle runs, apartment and family
house, before the flat-grasp / free-surface / other-standoff work): the scene,
the goal, the Fetch's configuration, the person's pose and every object's pose.
The test rebuilds that state in a station and runs the real planner and the
kinematic executor; every goal must now succeed on its target (or, where the
entry allows it, on another free receptacle of the same kind in the same room,
which the plan must say). The last entries come from `benchmarks/planning.py --goals
needs` over all 1200 goals, where the robot goes on from a scene's earlier goals.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from pact_drake.planners.collision import PlanningWorld
from pact_drake.planners.config import PlanningConfig
from pact_drake.planners.finger_padding import FINGER_BODIES, fine_fingers
from pact_drake.planners.grasp import GraspPlanner
from pact_drake.planners.grasp_geometry import (
    FINE_PADDING,
    FLAT_TIP_CLEARANCE,
    PAD_HALF_LENGTH,
    TILT_RAD,
    TILT_TIP_CLEARANCE,
    grasp_candidates,
)
from pact_drake.planners.pick_place import plan_goal, substitutes
from pact_drake.planners.surface import SurfaceMap
from pydrake.common.eigen_geometry import Quaternion
from pydrake.math import RigidTransform, RotationMatrix

from pact_drake.catalog import load_object_kinds, load_scene
from pact_drake.scenario import load_scenario
from pact_drake.sim.execution import AssistanceExecutor, build_assistance_station
from pact_drake.world import Goal

DATA = Path(__file__).parent / "data" / "hard_goals.json"
SEED = 20260613
# Generous OMPL limits: the test checks that a plan exists, not how fast it is found
# on a loaded machine (benchmarks/planning.py measures speed).
LIMITS = ["planning.arm_time_limit_s=30", "planning.base_time_limit_s=30"]

KINDS = load_object_kinds()
FLAT = ("phone", "tv_remote", "notebook", "power_bank", "marker", "soap_bar")


@pytest.fixture(scope="module")
def world():
    return PlanningWorld(load_scene("apartment"), KINDS, PlanningConfig())


@pytest.mark.parametrize("name", FLAT)
def test_flat_objects_get_top_grasps_across_the_short_side_tips_below_the_top(name):
    kind = KINDS[name]
    everything = grasp_candidates(kind)
    cands = [c for c in everything if not c.is_tilted]
    assert cands and all(c.is_top and c.flat for c in cands), name
    tilted = [c for c in everything if c.is_tilted]  # one per top grasp, after them
    assert everything == cands + tilted and len(tilted) == len(cands)
    short = min(kind.size[0], kind.size[1])
    assert cands[0].half_width == pytest.approx(short / 2)
    h = kind.size[2]
    for c in tilted:  # the lowest pad corner just above the support, the approach tilted
        R, p = c.X_OG.rotation().matrix(), c.X_OG.translation()
        corners = [p + R @ np.array([x, 0.0, z]) for x in (-PAD_HALF_LENGTH, PAD_HALF_LENGTH)
                   for z in (-0.015, 0.015)]
        assert min(q[2] for q in corners) == pytest.approx(-h / 2 + FLAT_TIP_CLEARANCE)
        assert -c.approach_O[2] == pytest.approx(np.cos(TILT_RAD)) and c.flat
    for c in cands:
        tips = c.X_OG.translation()[2] - PAD_HALF_LENGTH  # fingertips, in the object frame
        assert tips == pytest.approx(-h / 2 + FLAT_TIP_CLEARANCE)
        assert -h / 2 < tips < h / 2  # above the support, below the object's top
        assert c.open_half_gap > c.half_width > c.closed_half_gap
    # The station's welds use the default margin: the same poses as the planner's.
    other = grasp_candidates(kind, clearance_margin=0.03)
    assert [c.X_OG.GetAsMatrix4().tolist() for c in other] == [
        c.X_OG.GetAsMatrix4().tolist() for c in everything
    ]


def _values(cands) -> list[tuple]:
    return [(c.name, c.X_OG.GetAsMatrix4().tolist(), c.half_width, c.open_half_gap,
             c.closed_half_gap, c.approach_O.tolist(), c.flat) for c in cands]


def test_grasp_candidates_are_computed_once_per_shape_size_and_margin():
    """The set is remembered per (shape, size, margin): the same candidates for an equal
    kind, a new list each call, read-only arrays; another size or margin gets its own."""
    import dataclasses

    from pact_drake.planners import grasp_geometry

    kind = KINDS["mug"]
    first, again = grasp_candidates(kind), grasp_candidates(dataclasses.replace(kind))
    assert _values(first) == _values(again) and first is not again
    with pytest.raises(ValueError):
        first[0].approach_O[0] = 1.0
    taller = dataclasses.replace(kind, size=(kind.size[0], kind.size[1], kind.size[2] + 0.05))
    assert _values(grasp_candidates(taller)) == _values(grasp_geometry._candidates(taller, 0.015))
    assert _values(grasp_candidates(taller)) != _values(first)
    wider = _values(grasp_candidates(kind, clearance_margin=0.03))
    assert wider == _values(grasp_geometry._candidates(kind, 0.03)) != _values(first)


def test_tall_objects_keep_their_grasps():
    for name in ("mug", "sugar_box", "plush_toy", "toothpaste"):
        cands = grasp_candidates(KINDS[name])
        assert not any(c.flat for c in cands) and any(not c.is_top for c in cands), name
    for name in ("mug", "sugar_box", "plush_toy", "cracker_box", "book"):  # the palm meets them
        assert not any(c.is_tilted for c in grasp_candidates(KINDS[name])), name


@pytest.mark.parametrize("name", ("toy_car", "toy_block", "rubiks_cube"))
def test_low_objects_get_tilted_top_grasps_the_palm_clear(name):
    """A low (not flat) object also gets tilted top grasps, after its side grasps, the
    lowest pad corner TILT_TIP_CLEARANCE above the support whatever the margin (the
    station's welds agree with the planner), the palm box off the object's box."""
    kind = KINDS[name]
    everything = grasp_candidates(kind)
    tilted = [c for c in everything if c.is_tilted]
    assert tilted and everything[-len(tilted):] == tilted and not any(c.flat for c in tilted)
    assert any(c.is_side for c in everything)
    other = grasp_candidates(kind, clearance_margin=0.03)
    assert [c.X_OG.GetAsMatrix4().tolist() for c in other if c.is_tilted] == [
        c.X_OG.GetAsMatrix4().tolist() for c in tilted]
    h, half = kind.size[2], np.asarray(kind.size) / 2
    for c in tilted:
        R, p = c.X_OG.rotation().matrix(), c.X_OG.translation()
        corners = [p + R @ np.array([x, 0.0, z]) for x in (-PAD_HALF_LENGTH, PAD_HALF_LENGTH)
                   for z in (-0.015, 0.015)]
        assert min(q[2] for q in corners) == pytest.approx(-h / 2 + TILT_TIP_CLEARANCE)
        assert -c.approach_O[2] == pytest.approx(np.cos(TILT_RAD))
        # Points of the palm box (behind its face, 0.035 behind G) all stay out of the object.
        g = np.linspace(-1, 1, 9)
        palm = [p + R @ np.array([-0.085 + 0.05 * a, 0.065 * b, 0.03 * d])
                for a in g for b in g for d in g]
        assert all(np.any(np.abs(q) > half) for q in palm), c.name


def test_fine_fingers_lowers_finger_scene_padding_and_restores_it(world):
    checker, plant = world.checker, world.plant
    before = checker.GetPaddingMatrix().copy()
    finger = plant.GetBodyByName(FINGER_BODIES[0], world.fetch).index()
    palm = plant.GetBodyByName("gripper_link", world.fetch).index()
    scene = plant.world_body().index()
    with fine_fingers(world):
        assert checker.GetPaddingBetween(finger, scene) == pytest.approx(FINE_PADDING)
        assert checker.GetPaddingBetween(palm, scene) == before[int(palm), int(scene)]
    assert before[int(finger), int(scene)] == pytest.approx(world.config.padding_m)
    np.testing.assert_array_equal(checker.GetPaddingMatrix(), before)


def test_phone_on_the_desk_is_pinched_low_with_fine_padding(world):
    planner = GraspPlanner(world, world.config, np.random.default_rng(0))
    pick = planner.plan_pick("phone")
    assert pick.candidate.flat
    # The grasp needs the fine padding: at the world's own padding it touches the desk.
    with world.without_object("phone"):
        assert not world.is_free(pick.q_grasp)
        with fine_fingers(world):
            assert world.is_free(pick.q_grasp)
    tips = world.X_WG(pick.q_grasp).translation()[2] - PAD_HALF_LENGTH
    X = world.object_pose("phone").translation()
    h = KINDS["phone"].size[2]
    assert X[2] - h / 2 < tips < X[2] + h / 2


def test_surface_map_keeps_off_objects_and_edges(world):
    rec = world.catalog.receptacle("kitchen_counter")
    smap = SurfaceMap(world, world.config, rec, KINDS["sugar_box"], "sugar_box")
    assert smap.obstacles
    for ob in smap.obstacles[:3]:  # an object's own centre never fits
        assert not smap.fits(smap.to_world(ob.centre), rec.yaw)
    far_off = smap.to_world(np.array([rec.extent[0], 0.0]))
    assert not smap.fits(far_off, rec.yaw)
    spots = smap.free_spots(np.random.default_rng(3), 10)
    again = smap.free_spots(np.random.default_rng(3), 10)
    assert len(spots) >= 3
    assert [p.tolist() for p, _ in spots] == [p.tolist() for p, _ in again]
    for p, yaws in spots:
        assert yaws and all(smap.fits(p, y) for y in yaws)


def test_substitutes_share_kind_and_room():
    catalog = load_scene("apartment")
    assert substitutes(catalog, "kitchen_counter") == ["coffee_counter"]
    assert substitutes(catalog, "bed") == []


@pytest.mark.slow
def test_a_full_counter_sends_the_object_to_another_counter_of_the_room():
    catalog = load_scene("apartment")
    config = PlanningConfig(arm_time_limit_s=30, base_time_limit_s=30)
    world = PlanningWorld(catalog, KINDS, config)
    counter = catalog.receptacle("kitchen_counter")
    carried = next(o.id for o in catalog.objects if o.receptacle == "dining_table")
    fillers = [o for o in catalog.objects if o.receptacle not in ("dining_table", "coffee_counter")]
    grid = [(u, v) for u in np.arange(-0.6, 0.61, 0.15) for v in (-0.2, -0.05, 0.1, 0.25)]
    assert len(fillers) >= len(grid)
    for obj, (u, v) in zip(fillers, grid, strict=False):  # a counter crowded end to end
        z = counter.center[2] + KINDS[obj.kind].size[2] / 2
        p = [counter.center[0] + u, counter.center[1] + v, z]
        world.set_object_pose(obj.id, RigidTransform(RotationMatrix(), p))
    start = world.catalog.robot_start
    m = GraspPlanner(world, config, np.random.default_rng(0)).model
    plan = plan_goal(world, config, m.with_base(m.stow, np.array(start)),
                     Goal("pick_place", carried, "kitchen_counter"), SEED, "substitute")
    assert plan.substitute_receptacle == "coffee_counter"
    assert plan.placed_goal.receptacle == "coffee_counter"
    assert any("instead of 'kitchen_counter'" in note for note in plan.notes), plan.notes
    coffee = catalog.receptacle("coffee_counter")
    p = plan.place.X_WO.translation()
    assert abs(p[0] - coffee.center[0]) <= coffee.extent[0] / 2
    assert abs(p[1] - coffee.center[1]) <= coffee.extent[1] / 2


def load_cases() -> list[dict]:
    """The recorded failing goals (a list of dicts; see the module docstring)."""
    return json.loads(DATA.read_text())


def replay(case: dict, fidelity: str = "kinematic", seed: int = SEED):
    """Rebuild ``case``'s station state and execute its goal; (executor, GoalOutcome)."""
    scenario = load_scenario("default", [f"station.scene={case['scene']}", *LIMITS])
    station = build_assistance_station(scenario)
    for object_id, pose in case["objects"].items():
        X = RigidTransform(Quaternion(np.array(pose[3:]) / np.linalg.norm(pose[3:])), pose[:3])
        station.set_object_pose(object_id, X)
    station.set_person_pose(np.array(case["person_pose"]))
    station.set_fetch_positions(np.array(case["fetch_q"]))
    executor = AssistanceExecutor(station, scenario.planning, seed, fidelity)
    outcome = executor.execute_goal(Goal("pick_place", case["object"], case["target"]))
    return executor, outcome


CASES = load_cases() if DATA.exists() else []


@pytest.mark.slow
@pytest.mark.parametrize(
    "case", CASES, ids=[f"{c['scene']}-{c['object']}-{c['target']}" for c in CASES]
)
def test_recorded_failing_goal_now_succeeds(case):
    executor, outcome = replay(case)
    goal = f"{case['object']} -> {case['target']}"
    assert outcome.success, f"{goal}: {outcome.reason} {outcome.message}"
    plan = executor.last_plan
    if plan.substitute_receptacle is not None:
        assert case.get("substitute_ok", False), plan.notes
        assert any(plan.substitute_receptacle in n for n in plan.notes)


# Shelf goals of the people's needs (benchmarks/planning.py --goals needs, seed 0) that
# failed with no_ik before tilted grasps of flat objects, sideways side grasps inside a
# shelf and the slides out towards the robot: a marker lying along the shelf (tilted
# grasp), a book standing with its cover to the front (a side grasp from inside the
# shelf), a plate set down on the top pantry shelf (a top grasp with little room above),
# a phone set down on a top shelf (the goal planned again with a tilted grasp).
SHELF_GOALS = (
    ("townhouse", "blue_marker", "dining_table"),
    ("townhouse", "yellow_book", "bookshelf_middle"),
    ("apartment", "white_plate", "pantry_top"),
    ("cottage", "phone", "towel_shelf_top"),  # a top grasp finds no place: picked tilted
)


@pytest.mark.slow
@pytest.mark.parametrize("scene,object_id,target", SHELF_GOALS,
                         ids=[f"{s}-{o}-{t}" for s, o, t in SHELF_GOALS])
def test_shelf_goal_that_was_no_ik_now_succeeds(scene, object_id, target):
    scenario = load_scenario("default", [f"station.scene={scene}", *LIMITS])
    station = build_assistance_station(scenario)
    executor = AssistanceExecutor(station, scenario.planning, 0, "kinematic")
    outcome = executor.execute_goal(Goal("pick_place", object_id, target))
    assert outcome.success, f"{object_id} -> {target}: {outcome.reason} {outcome.message}"
    plan = executor.last_plan
    assert plan.substitute_receptacle is None
    shelf = station.catalog.receptacle(
        target if station.catalog.receptacle(target).clearance else
        station.catalog.object(object_id).receptacle)
    assert shelf.clearance is not None
    # Under the board the hand moves in and out as straight chains, not free arm motions.
    under = plan.pick.extraction if shelf.id != target else plan.place.insertion
    assert under is not None and len(under) > 0


def _case(object_id: str, target: str) -> dict:
    return next(c for c in CASES if c["object"] == object_id and c["target"] == target)


@pytest.mark.slow
def test_a_neighbour_blocking_every_grasp_is_moved_aside_first():
    """The README default day: a cereal box the person set 4 cm beside a cracker box meets
    the palm in every grasp of the cracker box (before: no_ik). The robot moves the
    cereal box aside on the same counter, clear of the cracker box's grasp room, then
    does the goal; both end on their receptacles."""
    from pact_drake.planners.grasp_geometry import footprint_radius
    from pact_drake.planners.pick_place import GRASP_ROOM_M, close_neighbours

    case = _case("cracker_box", "dining_table")
    executor, outcome = replay(case)
    assert outcome.success, f"{outcome.reason} {outcome.message}"
    plan = executor.last_plan
    assert plan.prelude is not None and plan.prelude.goal.object_id == "cereal_box"
    assert plan.prelude.placed_goal.receptacle == "kitchen_counter"
    assert plan.notes[0].startswith("moved 'cereal_box' aside on 'kitchen_counter' first")
    assert plan.duration > plan.prelude.duration > 0
    st = executor.station
    cereal = st.object_pose("cereal_box").translation()
    counter = st.catalog.receptacle("kitchen_counter")
    assert abs(cereal[0] - counter.center[0]) <= counter.extent[0] / 2
    assert abs(cereal[1] - counter.center[1]) <= counter.extent[1] / 2
    start = np.array(case["objects"]["cracker_box"][:2])
    room = footprint_radius(KINDS["cracker_box"]) + GRASP_ROOM_M
    assert np.linalg.norm(cereal[:2] - start) > room + footprint_radius(KINDS["cereal_box"])
    # The rule that found it: the cereal box is the cracker box's nearest close neighbour.
    world = PlanningWorld(load_scene("apartment"), KINDS, PlanningConfig())
    for object_id, pose in case["objects"].items():
        X = RigidTransform(Quaternion(np.array(pose[3:]) / np.linalg.norm(pose[3:])), pose[:3])
        world.set_object_pose(object_id, X)
    assert close_neighbours(world, "cracker_box")[0] == "cereal_box"


@pytest.mark.slow
def test_carry_posture_goes_aside_when_the_person_stands_in_front():
    """The README default day: an upright book picked from the sofa with the person
    standing in front of the robot. No carry posture straight ahead was free, the arm
    kept the lift pose (the book held out low), and the book met the bed's edge at every
    place standoff (before: no_ik, "no collision-free placement"). The carry posture now
    goes to the side away from the person."""
    executor, outcome = replay(_case("green_book", "bed"))
    assert outcome.success, f"{outcome.reason} {outcome.message}"
    assert any(n.startswith("carried to the robot's") for n in executor.last_plan.notes)
    assert executor.last_plan.prelude is None


@pytest.mark.slow
def test_a_low_object_picked_from_above_goes_under_a_board_in_a_tilted_grasp():
    """The README default day: a toy car (4.5 cm, not flat) lying along the TV stand has
    no side grasp facing the robot; picked from above, a vertical hand found no place
    under the top pantry shelf's board (before: no_ik, "no collision-free placement").
    The goal is planned once more with a tilted top grasp (the wrist lower)."""
    executor, outcome = replay(_case("red_toy_car", "pantry_top"))
    assert outcome.success, f"{outcome.reason} {outcome.message}"
    plan = executor.last_plan
    assert plan.pick.candidate.is_tilted and not plan.pick.candidate.flat
    assert plan.notes[0].startswith("picked in a tilted grasp"), plan.notes
    assert plan.place.insertion is not None and plan.substitute_receptacle is None


@pytest.mark.slow
def test_an_object_no_grasp_of_which_suits_the_shelf_is_turned_first():
    """The README default day: a bleach bottle (25 cm) the person set down lengthwise on
    the sink. Its side grasps come in along the counter, not from the robot, and a top
    grasp leaves no room under the pantry board (before: no_ik, "no collision-free grasp
    ... from any standoff"). The robot sets it down on the sink turned (a top grasp),
    a side grasp facing it, then takes it to the shelf in that side grasp."""
    case = _case("bleach_cleanser", "pantry_middle")
    executor, outcome = replay(case)
    assert outcome.success, f"{outcome.reason} {outcome.message}"
    plan = executor.last_plan
    assert plan.prelude is not None and plan.prelude.goal.object_id == "bleach_cleanser"
    assert plan.prelude.placed_goal.receptacle == "kitchen_sink"
    assert plan.prelude.pick.candidate.is_top and plan.pick.candidate.is_side
    assert plan.notes[0].startswith("set 'bleach_cleanser' down on 'kitchen_sink' first")
    assert plan.duration > plan.prelude.duration > 0


@pytest.mark.slow
def test_a_carry_posture_holding_the_arm_aside_is_turned_to_the_heading():
    """The needs benchmark, family house: a tumbler taken from the china cabinet with the
    arm swung fully to the side (the robot came from an earlier goal). As lifted, the
    gripper pointed aside, the carry posture held the arm out, and every turn in place
    on the way to the nightstand swept it into furniture (before: collision). The carry
    posture is found again with the gripper turned to the base's heading."""
    executor, outcome = replay(_case("tumbler", "nightstand"))
    assert outcome.success, f"{outcome.reason} {outcome.message}"
    assert executor.last_plan.notes[0].startswith(
        "carried with the gripper turned to the base's heading"), executor.last_plan.notes


@pytest.mark.slow
def test_a_base_turned_many_whole_turns_plans_its_carry_at_its_own_heading():
    """The needs benchmark, townhouse: after 23 goals the base's unwrapped yaw was 69.1
    rad, past the old +-20 pi limit of its joint; the IK clipped it and solved the carry
    posture for a base turned 270 degrees (before: the carry's goal configuration in
    collision). The joint is continuous now."""
    case = _case("red_mug", "desk")
    assert case["fetch_q"][2] > 20 * np.pi
    executor, outcome = replay(case)
    assert outcome.success, f"{outcome.reason} {outcome.message}"


@pytest.mark.slow
def test_a_low_towel_under_a_board_is_picked_in_a_pitched_side_grasp():
    """The needs benchmark, townhouse: a folded towel (6 cm) on the towel shelf's low
    shelf, a board 38 cm above it. A level side grasp's wrist met the shelf's surface and
    every top or tilted hand the board (before: no_ik on all 20 such goals). The last tier
    pitches the side grasps 10 degrees down: the fingers where they were, the wrist 5 cm
    higher."""
    executor, outcome = replay(_case("white_towel", "dining_table"))
    assert outcome.success, f"{outcome.reason} {outcome.message}"
    plan = executor.last_plan
    assert plan.pick.candidate.is_pitched and plan.pick.candidate.is_side
    assert any(n.startswith("picked 'white_towel' in a side grasp pitched") for n in plan.notes)
