"""The Drake station: every scene builds and rests, the Fetch tracks commands, the
person animates and carries objects."""

from __future__ import annotations

import numpy as np
import pytest
from pydrake.geometry import Role
from pydrake.trajectories import PiecewisePolynomial

from pact_drake.catalog import list_scenes, receptacle_under
from pact_drake.scenario import load_scenario
from pact_drake.sim.station import build_station
from pact_drake.world import HUMANOID_JOINTS, MotionClip

SCENES = list_scenes()
EXPORTED_PORTS = ("fetch_state", "fetch_desired_state", "fetch_desired_positions",
                  "body_poses", "contact_results", "query_object", "person_pose")


def make_station(scene: str, *overrides: str):
    return build_station(load_scenario("default", [f"station.scene={scene}", *overrides]))


@pytest.fixture(scope="module")
def apartment():
    return make_station("apartment")


def test_five_scenes_exist():
    assert len(SCENES) == 5


@pytest.mark.parametrize("scene", SCENES)
def test_scene_builds_and_rests_for_one_second(scene):
    # Every object simulated every step (no sleeping): the resting contact physics itself.
    station = make_station(scene, "station.sleep_resting_objects=false")
    catalog = station.catalog
    # Every receptacle's furniture and every catalog object exists in the plant.
    names = {station.scene_graph.model_inspector().GetName(g)
             for g in station.scene_graph.model_inspector().GetAllGeometryIds(Role.kProximity)}
    for rec in catalog.receptacles:
        assert station.handles.scene.furniture_geometries[rec.furniture], rec.furniture
        assert f"furniture/{rec.furniture}/box0" in names
    for obj in catalog.objects:
        body = station.object_body(obj.id)
        assert body.name() == obj.id
        assert body.default_mass() == pytest.approx(station.kinds[obj.kind].mass)
        assert body.is_floating_base_body()
    before = {oid: station.object_pose(oid).translation().copy() for oid in station.object_ids()}
    q0 = station.fetch_positions()
    station.advance(1.0)
    assert station.time == pytest.approx(1.0)
    np.testing.assert_allclose(station.fetch_positions(), q0, atol=1e-3)
    for obj in catalog.objects:
        p = station.object_pose(obj.id).translation()
        moved = np.linalg.norm(p - before[obj.id])
        assert moved < 0.01, f"{scene}: {obj.id} moved {moved:.4f} m at rest"
        surface = catalog.receptacle(obj.receptacle).center[2]
        bottom = p[2] - station.object_half_height(obj.id)
        assert bottom > surface - 0.01, f"{scene}: {obj.id} sank through {obj.receptacle}"


def test_exported_ports(apartment):
    diagram = apartment.diagram
    for name in EXPORTED_PORTS:
        assert diagram.HasOutputPort(name), name
    pose = diagram.GetOutputPort("person_pose").Eval(apartment.context)
    assert len(pose) == 4 + len(HUMANOID_JOINTS)
    state = diagram.GetOutputPort("fetch_state").Eval(apartment.context)
    np.testing.assert_allclose(state[:15], apartment.fetch_positions())


def test_fetch_starts_stowed_at_robot_start(apartment):
    q = apartment.fetch_positions()
    np.testing.assert_allclose(q[:3], apartment.catalog.robot_start, atol=1e-3)
    stow = apartment.fetch_spec.configuration("stow", base=apartment.catalog.robot_start)
    np.testing.assert_allclose(q, stow, atol=1e-3)


def test_fetch_tracks_a_swapped_trajectory(apartment):
    spec = apartment.fetch_spec
    q_start = apartment.fetch_positions()
    # A self-collision-free motion: drive, lift the torso, turn the head, open the hand.
    q_goal = q_start.copy()
    q_goal[:3] += [0.3, -0.2, 0.4]
    for joint, value in (("torso_lift_joint", 0.3), ("head_pan_joint", 0.5),
                         ("head_tilt_joint", 0.3), ("wrist_roll_joint", 1.0),
                         ("l_gripper_finger_joint", 0.04), ("r_gripper_finger_joint", 0.04)):
        q_goal[spec.index(joint)] = value
    t0 = apartment.time
    traj = PiecewisePolynomial.CubicShapePreserving(
        [0.0, 4.0], np.column_stack([q_start, q_goal]), zero_end_point_derivatives=True
    )
    apartment.command_trajectory(traj, start_time=t0)
    apartment.advance(2.0)
    q_mid, _ = apartment.command_source.desired(apartment.context)
    np.testing.assert_allclose(apartment.fetch_positions(), q_mid, atol=0.02)
    apartment.advance(2.5)
    np.testing.assert_allclose(apartment.fetch_positions(), q_goal, atol=5e-3)
    # Swap to a hold: the robot stays.
    apartment.hold_fetch()
    q_hold = apartment.fetch_positions()
    apartment.advance(0.5)
    np.testing.assert_allclose(apartment.fetch_positions(), q_hold, atol=2e-3)
    apartment.set_fetch_positions(q_start)
    np.testing.assert_allclose(apartment.fetch_positions(), q_start)
    apartment.advance(0.2)
    np.testing.assert_allclose(apartment.fetch_positions(), q_start, atol=2e-3)


def test_person_is_in_scene_graph_and_measured(apartment):
    person = apartment.person_geometry_ids()
    assert len(person) >= 15
    q_fetch = apartment.fetch_positions()
    x, y, yaw = q_fetch[0], q_fetch[1], q_fetch[2]
    standing = np.zeros(4 + len(HUMANOID_JOINTS))
    standing[:4] = (x + 0.75 * np.cos(yaw), y + 0.75 * np.sin(yaw), 0.93, yaw + np.pi)
    apartment.set_person_pose(standing)
    near = apartment.person_fetch_distance()
    standing[:2] = (x + 1.6 * np.cos(yaw), y + 1.6 * np.sin(yaw))
    apartment.set_person_pose(standing)
    far = apartment.person_fetch_distance()
    assert 0.0 < near < far
    assert far - near == pytest.approx(0.85, abs=0.1)
    # The person is kinematic: overlapping the robot does not disturb the physics.
    standing[:2] = (x, y)
    apartment.set_person_pose(standing)
    assert apartment.person_fetch_distance() < 0
    q = apartment.fetch_positions()
    apartment.advance(0.2)
    np.testing.assert_allclose(apartment.fetch_positions(), q, atol=2e-3)
    assert apartment.person_positions().shape == (7 + len(HUMANOID_JOINTS),)


def _carry_clip(station, obj, target):
    """Walk to the object, pick it, walk to the target, set it down."""
    source = station.catalog.receptacle(obj.receptacle)
    p_WO = station.object_pose(obj.id).translation()
    reach = [0.0] * len(HUMANOID_JOINTS)
    reach[HUMANOID_JOINTS.index("r_shoulder_pitch")] = 1.0
    rest = [0.0] * len(HUMANOID_JOINTS)
    start = (p_WO[0] - 0.6, p_WO[1], 0.93, 0.0)
    end = (target.center[0] - 0.6, target.center[1], 0.93, 0.0)
    assert source.id != target.id
    return MotionClip(
        name="carry", times=(0.0, 0.8, 1.6, 2.4),
        pelvis=(start, start, end, end),
        joints=(tuple(rest), tuple(reach), tuple(reach), tuple(rest)),
        object_id=obj.id, pick_time=0.8, place_time=2.0,
        place_position=(target.center[0], target.center[1], target.center[2]),
        place_yaw=0.25,
    )


def test_play_clip_moves_an_object_between_receptacles():
    station = make_station("apartment")
    catalog = station.catalog
    obj = catalog.objects[0]
    target = next(r for r in catalog.receptacles
                  if r.id != obj.receptacle and r.clearance is None and r.room ==
                  catalog.receptacle(obj.receptacle).room)
    others = {o.id: station.object_pose(o.id).translation().copy()
              for o in catalog.objects if o.id != obj.id}
    clip = _carry_clip(station, obj, target)
    t0 = station.time
    station.play_clip(clip)
    assert station.time == pytest.approx(t0 + clip.duration + station.config.settle_seconds)
    X_WO = station.object_pose(obj.id)
    landed = receptacle_under(catalog, tuple(X_WO.translation()), station.object_half_height(
        obj.id))
    assert landed is not None and landed.id == target.id
    np.testing.assert_allclose(X_WO.translation()[:2], target.center[:2], atol=0.01)
    for oid, p in others.items():
        assert np.linalg.norm(station.object_pose(oid).translation() - p) < 0.01, oid
    np.testing.assert_allclose(station.person_pose()[:2], clip.pelvis[-1][:2], atol=1e-9)


def test_object_rides_in_the_hand_while_carried(apartment):
    catalog = apartment.catalog
    obj = catalog.objects[1]
    target = next(r for r in catalog.receptacles
                  if r.id != obj.receptacle and r.clearance is None)
    clip = _carry_clip(apartment, obj, target)
    t0 = apartment.time
    # Watch every simulation increment: while carried, the object stays at the hand.
    samples = []
    simulator = apartment.simulator

    class Spy:
        def __getattr__(self, name):
            return getattr(simulator, name)

        def AdvanceTo(self, t):  # noqa: N802 (Drake's name)
            simulator.AdvanceTo(t)
            s = t - t0
            if clip.pick_time + 0.1 < s < clip.place_time - 0.1:
                X_WH = apartment.animator.kinematics.hand_pose(apartment.person_pose())
                p_WO = apartment.object_pose(obj.id).translation()
                samples.append(np.linalg.norm(p_WO - X_WH.translation()))

    apartment.simulator = Spy()
    try:
        apartment.play_clip(clip)
    finally:
        apartment.simulator = simulator
    assert samples and max(samples) < 0.2


def test_unknown_object_in_clip_is_rejected(apartment):
    clip = MotionClip(name="bad", times=(0.0, 1.0), pelvis=((0, 0, 0.93, 0),) * 2,
                      joints=((0.0,) * 14,) * 2, object_id="no_such_thing", pick_time=0.2,
                      place_time=0.5, place_position=(0, 0, 0))
    with pytest.raises(KeyError, match="no_such_thing"):
        apartment.play_clip(clip)


def test_sleeping_objects_stay_put_and_wake_near_hands():
    station = make_station("apartment")
    station.advance(0.3)
    asleep = set(station.sleeping_objects())
    assert len(asleep) > len(station.object_ids()) // 2
    poses = {oid: station.object_pose(oid).translation().copy() for oid in asleep}
    station.advance(1.0)
    for oid in asleep & set(station.sleeping_objects()):
        np.testing.assert_array_equal(station.object_pose(oid).translation(), poses[oid])
    # The person's hand next to a sleeping object wakes it.
    oid = sorted(asleep)[0]
    p = station.object_pose(oid).translation()
    pose = np.zeros(4 + len(HUMANOID_JOINTS))
    pose[:4] = (p[0] - 0.3, p[1] + 0.2, 0.93, 0.0)
    station.set_person_pose(pose)
    station.advance(0.2)
    assert oid not in station.sleeping_objects()
    # A teleported object wakes, falls onto its surface and settles there.
    other = next(o for o in station.catalog.objects if o.id in station.sleeping_objects())
    X = station.object_pose(other.id)
    lifted = X.translation() + [0, 0, 0.05]
    station.set_object_pose(other.id, type(X)(X.rotation(), lifted))
    assert other.id not in station.sleeping_objects()
    station.advance(1.0)
    np.testing.assert_allclose(station.object_pose(other.id).translation(), X.translation(),
                               atol=0.01)
    # Sleep reads every object's position from q at once: the bodies' own poses, exactly.
    sleep = station.sleep
    read = sleep._positions(sleep._plant_context())
    np.testing.assert_array_equal(read, [station.object_pose(oid).translation()
                                         for oid, _, _ in sleep._bodies()])


def test_sleep_off_simulates_everything():
    station = make_station("apartment", "station.sleep_resting_objects=false")
    station.advance(0.5)
    assert station.sleeping_objects() == []
