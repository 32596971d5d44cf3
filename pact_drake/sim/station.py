"""The Drake station: one factory builds the diagram from a typed Scenario.

Diagram (``build_station``)::

    FetchCommandSource --desired_state--> MultibodyPlant (discrete, SAP, PD actuators)
    GravityCompensation --spatial_forces--> MultibodyPlant (carries sleeping objects)
    HumanAnimator --geometry_pose--> SceneGraph <--> MultibodyPlant
    SceneGraph --> MeshcatVisualizer (when asked)

The plant holds the Fetch (model instance ``fetch``), the scene welded to the world
(``scene``) and the movable objects as free bodies (``objects``, body name = object
id). The Fetch is position-controlled by the plant's built-in PD actuators; its
command (hold a configuration or follow a trajectory) can be swapped at any time.
The person is kinematic: a SceneGraph geometry source animated from MotionClips;
its geometry is parked out of the plant's contact (the plant cannot take contact with
foreign geometry), and :meth:`Station.person_fetch_distance` unparks it to measure.
Every contact filter of the station's context (the person, carried and sleeping
objects) is an exclusion or a parked set in ``station.filters``
(:mod:`pact_drake.sim.contact_filters`).

Sleeping objects (``station.sleep_resting_objects``, on by default): resting objects
farther than ``wake_radius`` from the robot's gripper/wrist/elbow and the person's
hands are taken out of contact and their weight carried, so they stay exactly
still at almost no cost; :mod:`pact_drake.sim.object_sleep`. Sleep is decided in
:meth:`Station.advance` / :meth:`Station.advance_to` / :meth:`Station.play_clip`:
always advance through those (or call :meth:`Station.wake_all` before stepping
``station.simulator`` yourself, e.g. after restoring a saved state).

Exported diagram ports: ``fetch_state`` (plant state of the Fetch [q; v]),
``fetch_desired_state`` (actuator-ordered [q_d; v_d]), ``fetch_desired_positions``
(full q_d), ``body_poses``, ``contact_results``, ``query_object``, ``person_pose``
(18-vector [x, y, z, yaw, HUMANOID_JOINTS...]).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from pydrake.geometry import (
    GeometryId,
    Meshcat,
    MeshcatVisualizer,
    MeshcatVisualizerParams,
    Role,
    SceneGraph,
)
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.multibody.math import SpatialVelocity
from pydrake.multibody.plant import (
    AddMultibodyPlant,
    MultibodyPlant,
    MultibodyPlantConfig,
)
from pydrake.multibody.tree import (
    JointActuatorIndex,
    ModelInstanceIndex,
    PdControllerGains,
    RigidBody,
)
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import Context, Diagram, DiagramBuilder
from pydrake.trajectories import Trajectory

from pact_drake.catalog import load_object_kinds, load_scene
from pact_drake.clips import standing_pose
from pact_drake.fetch import (
    BASE_JOINTS,
    FINGER_JOINTS,
    FetchSpec,
    load_fetch_spec,
)
from pact_drake.scenario import Scenario, StationConfig
from pact_drake.scene_builder import SceneHandles, add_scene
from pact_drake.sim.contact_filters import ContactFilters
from pact_drake.sim.fetch_command import FetchCommandSource
from pact_drake.sim.fetch_plant import add_fetch
from pact_drake.sim.human_animator import X_HO_CARRY, HumanAnimator
from pact_drake.sim.object_sleep import WAKE_LINKS, GravityCompensation, ObjectSleep
from pact_drake.world import MotionClip, ObjectKind, SceneCatalog

FETCH_START_CONFIGURATION = "stow"


@dataclass
class StationHandles:
    """What exists before ``plant.Finalize()``; given to ``before_finalize`` hooks."""

    fetch: ModelInstanceIndex
    scene: SceneHandles
    catalog: SceneCatalog
    kinds: dict[str, ObjectKind]
    scene_graph: SceneGraph


def _apply_gains(plant: MultibodyPlant, fetch: ModelInstanceIndex, config: StationConfig) -> None:
    """PD gains on every Fetch actuator (before Finalize, when the per-model actuator
    index list is still empty: walk all actuators)."""
    count = 0
    for i in range(plant.num_actuators()):
        actuator = plant.get_joint_actuator(JointActuatorIndex(i))
        if actuator.model_instance() != fetch:
            continue
        count += 1
        name = actuator.joint().name()
        if name in BASE_JOINTS:
            kp, kd = config.base_kp, config.base_kd
        elif name == "torso_lift_joint":
            kp, kd = config.torso_kp, config.torso_kd
        elif name in FINGER_JOINTS:
            kp, kd = config.gripper_kp, config.gripper_kd
        else:
            kp, kd = config.arm_kp, config.arm_kd
        actuator.set_controller_gains(PdControllerGains(p=kp, d=kd))
    if count == 0:
        raise RuntimeError("the Fetch model has no actuators: check fetch.urdf's transmissions")


def _fetch_joint_order(plant: MultibodyPlant, fetch: ModelInstanceIndex, spec: FetchSpec
                       ) -> tuple[list[int], list[int]]:
    """(global position index per Fetch q entry, q index per actuator in plant order)."""
    joints = [plant.get_joint(j) for j in plant.GetJointIndices(fetch)]
    joints = sorted((j for j in joints if j.num_positions() == 1), key=lambda j: j.position_start())
    names = tuple(j.name() for j in joints)
    if names != spec.joint_names:
        raise RuntimeError(f"fetch.yaml joint order {spec.joint_names} does not match the "
                           f"plant's {names}")
    q_index = {name: i for i, name in enumerate(names)}
    actuator_order = [
        q_index[plant.get_joint_actuator(a).joint().name()]
        for a in plant.GetJointActuatorIndices(fetch)
    ]
    return [j.position_start() for j in joints], actuator_order


class Station:
    """The built station: diagram, simulator, context and convenience accessors."""

    def __init__(
        self,
        scenario: Scenario,
        diagram: Diagram,
        plant: MultibodyPlant,
        scene_graph: SceneGraph,
        command_source: FetchCommandSource,
        animator: HumanAnimator,
        handles: StationHandles,
        meshcat: Meshcat | None,
        sleep_support: GravityCompensation,
    ) -> None:
        self.scenario = scenario
        self.config = scenario.station
        self.diagram = diagram
        self.plant = plant
        self.scene_graph = scene_graph
        self.command_source = command_source
        self.animator = animator
        self.handles = handles
        self.catalog = handles.catalog
        self.kinds = handles.kinds
        self.fetch = handles.fetch
        self.meshcat = meshcat
        self.sleep_support = sleep_support
        # Called with (trajectory, start_time) by command_trajectory (logging, drawing).
        self.trajectory_listeners: list[Callable[[Trajectory, float], None]] = []
        self.fetch_spec = load_fetch_spec()
        self._fetch_q_global, _ = _fetch_joint_order(plant, self.fetch, self.fetch_spec)
        self.simulator = Simulator(diagram)
        self.context = self.simulator.get_mutable_context()
        # Every contact filter of the station context (person, carried, sleeping).
        self.filters = ContactFilters(scene_graph, self.context)
        # Grasp weld constraint ids by (object id, grasp candidate name), set by the
        # builder that added them (pact_drake.sim.execution.build_assistance_station).
        self.grasp_welds: dict[tuple[str, str], object] = {}
        self.sleep = ObjectSleep(
            plant, scene_graph, self.context, sleep_support, handles.scene.object_bodies,
            self.config, [plant.GetBodyByName(name, self.fetch) for name in WAKE_LINKS],
            self._person_hand_points,
            lambda object_id: self.filters.active(("carried", object_id)), self.filters,
        )
        self._filter_person_from_physics(True)
        self.simulator.Initialize()

    # ---- contexts -------------------------------------------------------
    def plant_context(self) -> Context:
        """The plant's (mutable) context inside the station's root context."""
        return self.plant.GetMyMutableContextFromRoot(self.context)

    def scene_graph_context(self) -> Context:
        return self.scene_graph.GetMyMutableContextFromRoot(self.context)

    def query_object(self):
        """SceneGraph's QueryObject now (plant, scene and person geometry)."""
        return self.scene_graph.get_query_output_port().Eval(self.scene_graph_context())

    def person_geometry_ids(self) -> list[GeometryId]:
        """The humanoid's proximity geometries in the station's SceneGraph."""
        inspector = self.scene_graph.model_inspector()
        return [
            gid
            for _, frame_id in self.animator.geometry_frames
            for gid in inspector.GetGeometries(frame_id, Role.kProximity)
        ]

    def _filter_person_from_physics(self, on: bool) -> None:
        """The person is kinematic: take its geometry out of contact with the plant's.

        Parked in ``self.filters`` (out of the broad phase while it moves every step),
        so :meth:`person_fetch_distance` can bring it back to measure.
        """
        if on:
            self.filters.park("person", self.animator.source_id,
                              frozenset(g.get_value() for g in self.person_geometry_ids()))
        else:
            self.filters.unpark("person")

    def person_fetch_distance(self, max_distance: float = 2.0) -> float:
        """Smallest signed distance between the person and the Fetch (``max_distance``
        if nothing is closer)."""
        fetch_bodies = set(self.plant.GetBodyIndices(self.fetch))
        fetch_geometries = {
            g for b in fetch_bodies
            for g in self.plant.GetCollisionGeometriesForBody(self.plant.get_body(b))
        }
        person = self.person_geometry_ids()
        self._filter_person_from_physics(False)
        best = max_distance
        try:
            query = self.query_object()
            for id_A in person:
                for id_B in fetch_geometries:
                    pair = query.ComputeSignedDistancePairClosestPoints(id_A, id_B)
                    best = min(best, pair.distance)
        finally:
            self._filter_person_from_physics(True)
        return best

    @property
    def time(self) -> float:
        return self.context.get_time()

    # ---- the Fetch -------------------------------------------------------
    @property
    def fetch_joint_names(self) -> tuple[str, ...]:
        """Names of the Fetch's q entries, in order."""
        return self.fetch_spec.joint_names

    def fetch_index(self, joint_name: str) -> int:
        """Index of a joint in the Fetch's q."""
        return self.fetch_spec.index(joint_name)

    def fetch_indices(self, group: str) -> list[int]:
        """Indices in the Fetch's q of a joint group: base, torso, head, arm, gripper."""
        return self.fetch_spec.indices(group)

    def fetch_position_indices(self) -> list[int]:
        """Index in the plant's full q of each Fetch q entry."""
        return list(self._fetch_q_global)

    def fetch_positions(self) -> np.ndarray:
        """The Fetch's q (15) now."""
        return self.plant.GetPositions(self.plant_context(), self.fetch).copy()

    def fetch_velocities(self) -> np.ndarray:
        return self.plant.GetVelocities(self.plant_context(), self.fetch).copy()

    def set_fetch_positions(self, q: np.ndarray) -> None:
        """Teleport the Fetch to ``q`` (zero velocity) and hold it there."""
        q = np.asarray(q, dtype=float)
        self.plant.SetPositions(self.plant_context(), self.fetch, q)
        self.plant.SetVelocities(self.plant_context(), self.fetch, np.zeros_like(q))
        self.command_source.hold(self.context, q)

    def hold_fetch(self, q: np.ndarray | None = None) -> None:
        """Command the Fetch to hold ``q`` (default: where it is)."""
        self.command_source.hold(self.context, self.fetch_positions() if q is None else q)

    def command_trajectory(self, trajectory: Trajectory, start_time: float | None = None) -> None:
        """Command the Fetch to follow ``trajectory`` (full q) from ``start_time`` (now).

        Each of ``trajectory_listeners`` (e.g. the episode logger) is called with
        ``(trajectory, start_time)`` first.
        """
        start = self.context.get_time() if start_time is None else start_time
        for listener in self.trajectory_listeners:
            listener(trajectory, start)
        self.command_source.set_trajectory(self.context, trajectory, start_time)

    def X_WG(self) -> RigidTransform:
        """Pose of the Fetch's grasp frame in W."""
        frame = self.plant.GetFrameByName("grasp_frame", self.fetch)
        return frame.CalcPoseInWorld(self.plant_context())

    # ---- objects ---------------------------------------------------------
    def object_body(self, object_id: str) -> RigidBody:
        """The free body of a catalog object (KeyError naming the scene if unknown)."""
        if object_id not in self.handles.scene.object_bodies:
            raise KeyError(f"scene '{self.catalog.name}' has no object '{object_id}'")
        return self.plant.get_body(self.handles.scene.object_bodies[object_id])

    def object_ids(self) -> list[str]:
        return list(self.handles.scene.object_bodies)

    def object_pose(self, object_id: str) -> RigidTransform:
        """X_WO: pose of the object's centre in W."""
        return self.plant.EvalBodyPoseInWorld(self.plant_context(), self.object_body(object_id))

    def object_poses(self) -> dict[str, RigidTransform]:
        return {oid: self.object_pose(oid) for oid in self.object_ids()}

    def set_object_pose(self, object_id: str, X_WO: RigidTransform) -> None:
        """Teleport an object (zero velocity); it wakes up and physics settles it."""
        body = self.object_body(object_id)
        self.wake_object(object_id)
        self.plant.SetFreeBodyPose(self.plant_context(), body, X_WO)
        self.plant.SetFreeBodySpatialVelocity(self.plant_context(), body,
                                              SpatialVelocity.Zero())

    def set_object_collisions(self, object_id: str, enabled: bool) -> None:
        """Switch an object's contacts with everything else off (while it is carried by
        the kinematic person) or back on: an exclusion in ``self.filters``."""
        key = ("carried", object_id)
        if not enabled and not self.filters.active(key):
            body = self.object_body(object_id)
            mine = list(self.plant.GetCollisionGeometriesForBody(body))
            inspector = self.scene_graph.model_inspector()
            others = [g for g in inspector.GetAllGeometryIds(Role.kProximity) if g not in mine]
            self.filters.exclude(key, mine, others)
        elif enabled:
            self.filters.remove(key)

    def object_half_height(self, object_id: str) -> float:
        return self.kinds[self.catalog.object(object_id).kind].size[2] / 2

    # ---- the person -------------------------------------------------------
    def animator_context(self) -> Context:
        return self.animator.GetMyMutableContextFromRoot(self.context)

    def person_pose(self) -> np.ndarray:
        """The person's 18-vector pose [x, y, z, yaw, HUMANOID_JOINTS...] now."""
        return self.animator.pose_at(self.animator_context()).copy()

    def person_positions(self) -> np.ndarray:
        """The humanoid.urdf plant's q (pelvis quaternion, xyz, joints) now, for loading
        the person into a planning plant."""
        return self.animator.kinematics.positions(self.person_pose())

    def person_body_poses(self) -> dict[str, RigidTransform]:
        """World pose of every humanoid link now."""
        return self.animator.kinematics.body_poses(self.person_pose())

    def set_person_pose(self, pose: np.ndarray) -> None:
        """Make the person hold ``pose`` (18-vector)."""
        self.animator.hold(self.animator_context(), pose)

    # ---- simulation -------------------------------------------------------
    def advance(self, seconds: float) -> None:
        """Simulate ``seconds`` of physics."""
        if seconds > 0:
            self.advance_to(self.context.get_time() + seconds)

    def advance_to(self, t: float) -> None:
        """Simulate up to time ``t``, deciding object sleep every ``sleep_check_period``."""
        if not self.config.sleep_resting_objects:
            if t > self.context.get_time():
                self.simulator.AdvanceTo(t)
            return
        while self.context.get_time() < t - 1e-12:
            self.sleep.update()
            self.simulator.AdvanceTo(min(self.context.get_time() + self.config.sleep_check_period,
                                         t))

    # ---- sleeping objects (pact_drake.sim.object_sleep) ----------------------
    def sleeping_objects(self) -> list[str]:
        """Ids of the objects asleep now (see :mod:`pact_drake.sim.object_sleep`)."""
        return self.sleep.sleeping_objects()

    def wake_object(self, object_id: str) -> None:
        """Wake one object now (it then stays awake for at least one sleep period)."""
        self.sleep.wake_object(object_id)

    def wake_all(self) -> None:
        self.sleep.wake_all()

    def _person_hand_points(self) -> list[np.ndarray]:
        hands = self.person_body_poses()
        return [hands[name].translation() for name in ("r_hand", "l_hand")]

    def play_clip(self, clip: MotionClip, realtime: bool = False) -> None:
        """Animate the person through ``clip``, carrying its object if it has one.

        Between ``pick_time`` and ``place_time`` (clip times) the object rides in the
        right hand (its free-body pose is set every increment, velocity zero); at
        ``place_time`` it is set down with its bottom at ``place_position``, yaw
        ``place_yaw``; after the clip, physics settles it for ``settle_seconds``.
        """
        carried = clip.object_id
        if carried is not None:
            self.object_body(carried)  # fail early on unknown ids
        t_start = self.context.get_time()
        self.animator.play(self.animator_context(), clip, t_start)
        self.simulator.set_target_realtime_rate(1.0 if realtime else 0.0)
        clip0 = clip.times[0]
        t_end = t_start + clip.duration
        placed = False
        step = self.config.clip_step
        carry_step = min(step, 0.02)
        while True:
            now = self.context.get_time()
            s = now - t_start + clip0
            carrying = carried is not None and clip.pick_time <= s < clip.place_time
            if carried is not None and not placed and s >= clip.place_time:
                self._set_down(clip)
                placed = True
            elif carrying:
                self.set_object_collisions(carried, False)
                X_WH = self.animator.kinematics.hand_pose(self.person_pose())
                self.set_object_pose(carried, X_WH @ X_HO_CARRY)
            if now >= t_end - 1e-9:
                break
            if self.config.sleep_resting_objects:
                self.sleep.update()
            dt = carry_step if carrying else step
            if carried is not None and not placed:
                # Land exactly on pick and place times.
                for event in (clip.pick_time, clip.place_time):
                    t_event = t_start + event - clip0
                    if now + 1e-9 < t_event < now + dt:
                        dt = t_event - now
            self.simulator.AdvanceTo(min(now + dt, t_end))
        if carried is not None and not placed:
            self._set_down(clip)
        # Hold the clip's last pose: the same pose, without sampling the clip every step.
        self.set_person_pose(self.person_pose())
        self.advance(self.config.settle_seconds)
        self.simulator.set_target_realtime_rate(0.0)

    def _set_down(self, clip: MotionClip) -> None:
        self.set_object_collisions(clip.object_id, True)
        x, y, z = clip.place_position
        p_WO = np.array([x, y, z + self.object_half_height(clip.object_id)])
        self.set_object_pose(clip.object_id, RigidTransform(RollPitchYaw(0, 0, clip.place_yaw),
                                                            p_WO))

    # ---- visualisation ------------------------------------------------------
    def publish(self) -> None:
        """Force a visualiser publish of the current state."""
        self.diagram.ForcedPublish(self.context)


def build_station(
    scenario: Scenario,
    *,
    meshcat: Meshcat | None = None,
    before_finalize: Callable[[MultibodyPlant, StationHandles], None] | None = None,
    before_build: Callable[[DiagramBuilder, MultibodyPlant, HumanAnimator, StationHandles],
                           None] | None = None,
) -> Station:
    """Build the station diagram for ``scenario`` and return a ready :class:`Station`.

    Args:
        scenario: the typed scenario (``scenario.station`` configures the build).
        meshcat: visualise in this Meshcat (or set ``station.meshcat``: a new one).
        before_finalize: hook called with the plant and handles before Finalize, to add
            constraints, frames or bodies.
        before_build: hook called with the builder, the finalized plant, the person's
            animator and the handles just before ``builder.Build()``, to add and connect
            more systems (e.g. the MCAP logger, :mod:`pact_drake.logs.mcap_system`).
    """
    config = scenario.station
    builder = DiagramBuilder()
    plant_config = MultibodyPlantConfig(
        time_step=config.time_step,
        contact_model=config.contact_model,
        discrete_contact_approximation=config.discrete_contact_approximation,
    )
    plant, scene_graph = AddMultibodyPlant(plant_config, builder)
    plant.SetUseSampledOutputPorts(False)
    catalog = load_scene(config.scene)
    kinds = load_object_kinds()
    fetch = add_fetch(plant)
    scene = add_scene(plant, catalog, kinds, friction=config.object_friction)
    _apply_gains(plant, fetch, config)
    if not config.fetch_gravity:
        plant.set_gravity_enabled(fetch, False)
    handles = StationHandles(fetch=fetch, scene=scene, catalog=catalog, kinds=kinds,
                             scene_graph=scene_graph)
    if before_finalize is not None:
        before_finalize(plant, handles)
    plant.Finalize()

    spec = load_fetch_spec()
    _, actuator_order = _fetch_joint_order(plant, fetch, spec)
    q0 = spec.configuration(FETCH_START_CONFIGURATION, base=catalog.robot_start)
    plant.SetDefaultPositions(fetch, q0)

    command = builder.AddNamedSystem("fetch_command", FetchCommandSource(q0, actuator_order))
    builder.Connect(command.get_output_port(0), plant.get_desired_state_input_port(fetch))
    sleep_support = builder.AddNamedSystem(
        "sleep_support", GravityCompensation(plant, list(scene.object_bodies.values()))
    )
    builder.Connect(sleep_support.GetOutputPort("spatial_forces"),
                    plant.get_applied_spatial_force_input_port())
    px, py, pyaw = catalog.person_start
    animator = builder.AddNamedSystem(
        "human_animator", HumanAnimator(scene_graph, standing_pose(px, py, pyaw))
    )
    builder.Connect(animator.GetOutputPort("geometry_pose"),
                    scene_graph.get_source_pose_port(animator.source_id))

    builder.ExportOutput(plant.get_state_output_port(fetch), "fetch_state")
    builder.ExportOutput(command.GetOutputPort("desired_state"), "fetch_desired_state")
    builder.ExportOutput(command.GetOutputPort("desired_positions"), "fetch_desired_positions")
    builder.ExportOutput(plant.get_body_poses_output_port(), "body_poses")
    builder.ExportOutput(plant.get_contact_results_output_port(), "contact_results")
    builder.ExportOutput(scene_graph.get_query_output_port(), "query_object")
    builder.ExportOutput(animator.GetOutputPort("person_pose"), "person_pose")

    if meshcat is None and config.meshcat:
        meshcat = Meshcat()
    if meshcat is not None:
        params = MeshcatVisualizerParams(role=Role.kIllustration,
                                         publish_period=config.publish_period)
        MeshcatVisualizer.AddToBuilder(builder, scene_graph, meshcat, params)
    if before_build is not None:
        before_build(builder, plant, animator, handles)
    diagram = builder.Build()
    diagram.set_name("pact_drake_station")
    return Station(scenario, diagram, plant, scene_graph, command, animator, handles, meshcat,
                   sleep_support)


def station_for_scene(scene: str, **kwargs) -> Station:
    """Convenience: the default scenario with ``station.scene = scene``."""
    from pact_drake.scenario import load_scenario

    return build_station(load_scenario("default", [f"station.scene={scene}"]), **kwargs)


__all__ = [
    "Station",
    "StationHandles",
    "build_station",
    "station_for_scene",
]
