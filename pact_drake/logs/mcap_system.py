"""The Drake side of MCAP logging: scene geometry and a streaming LeafSystem.

:class:`McapStreamSystem` has a periodic publish event that writes, at the
simulated time of each tick (``SimClock``):

* ``/tf`` (``foxglove.FrameTransforms``): every plant body that is not welded to the
  world (``fetch/<link>``, ``objects/<id>``): a free body's pose from its floating
  joint's q in the plant's state, the others' from the plant's ``body_poses`` output;
  plus the person's links (``humanoid/<link>``) from its ``person_pose``;
* ``/joint_states`` (``foxglove.JointStates``): the Fetch's q and v from its state;
* ``/person/joint_states``: the person's 18-vector pose (x, y, z, yaw, joints).

A forced publish (kinematic fidelity publishes every sample of a trajectory it steps
through, :mod:`pact_drake.sim.kinematic_playback`) writes the same topics at the same
simulated-time rate.

:func:`scene_entities` turns the SceneGraph's illustration geometry (boxes,
cylinders, spheres, capsules, ellipsoids) of every body and of the person into
frame-locked ``foxglove.SceneEntity`` messages for ``/scene``.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping

import numpy as np
from foxglove_schemas_protobuf.FrameTransforms_pb2 import FrameTransforms
from foxglove_schemas_protobuf.JointStates_pb2 import JointStates
from pydrake.common.value import AbstractValue
from pydrake.geometry import (
    Box,
    Capsule,
    Cylinder,
    Ellipsoid,
    FrameId,
    Role,
    SceneGraph,
    SceneGraphInspector,
    Sphere,
)
from pydrake.math import RigidTransform
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import Body, BodyIndex, ModelInstanceIndex
from pydrake.systems.framework import Context, DiagramBuilder, EventStatus, LeafSystem

from pact_drake.logs.joint_encoding import JointStatesEncoder
from pact_drake.logs.mcap_log import (
    WORLD_FRAME,
    McapConfig,
    McapLog,
    Pose,
    Primitive,
    SimClock,
    Topics,
    frame_transforms,
    scene_entity,
)
from pact_drake.logs.tf_encoding import FrameTransformsEncoder
from pact_drake.world import HUMANOID_JOINTS

PERSON_PREFIX = "humanoid"
PERSON_POSE_NAMES: tuple[str, ...] = ("x", "y", "z", "yaw") + HUMANOID_JOINTS
DEFAULT_RGBA = (0.7, 0.7, 0.7, 1.0)


def pose_of(X: RigidTransform) -> Pose:
    """(translation, quaternion wxyz) of a RigidTransform."""
    q = X.rotation().ToQuaternion()
    return tuple(X.translation()), (q.w(), q.x(), q.y(), q.z())


def poses_of(Xs) -> tuple[np.ndarray, np.ndarray]:
    """(n, 3) translations and (n, 4) unit wxyz quaternions (w >= 0) of RigidTransforms,
    vectorised."""
    if not len(Xs):
        return np.zeros((0, 3)), np.zeros((0, 4))
    A = np.array([X.GetAsMatrix34() for X in Xs])
    return A[:, :, 3], quaternions_of(A[:, :, :3])


def _shepperd_map() -> tuple[np.ndarray, np.ndarray]:
    """(W, b) with R.reshape(9) @ W + b = the 16 entries of K = 4 q q^T (wxyz order)."""
    terms = {  # (row, column of K): ([(sign, i, j) of the R entries summed], constant)
        (0, 0): ([(1, 0, 0), (1, 1, 1), (1, 2, 2)], 1),  # 4 w w
        (1, 1): ([(1, 0, 0), (-1, 1, 1), (-1, 2, 2)], 1),  # 4 x x
        (2, 2): ([(-1, 0, 0), (1, 1, 1), (-1, 2, 2)], 1),  # 4 y y
        (3, 3): ([(-1, 0, 0), (-1, 1, 1), (1, 2, 2)], 1),  # 4 z z
        (0, 1): ([(1, 2, 1), (-1, 1, 2)], 0),  # 4 w x
        (0, 2): ([(1, 0, 2), (-1, 2, 0)], 0),  # 4 w y
        (0, 3): ([(1, 1, 0), (-1, 0, 1)], 0),  # 4 w z
        (1, 2): ([(1, 0, 1), (1, 1, 0)], 0),  # 4 x y
        (1, 3): ([(1, 0, 2), (1, 2, 0)], 0),  # 4 x z
        (2, 3): ([(1, 1, 2), (1, 2, 1)], 0),  # 4 y z
    }
    W, b = np.zeros((9, 16)), np.zeros(16)
    for (a, c), (entries, constant) in terms.items():
        for row, col in {(a, c), (c, a)}:
            b[4 * row + col] = constant
            for sign, i, j in entries:
                W[3 * i + j, 4 * row + col] = sign
    return W, b


_SHEPPERD_W, _SHEPPERD_B = _shepperd_map()


def quaternions_of(R: np.ndarray) -> np.ndarray:
    """(n, 4) unit wxyz quaternions (w >= 0) of (n, 3, 3) rotation matrices.

    Shepperd's method: K = 4 q q^T is linear in R; the row of K through its largest
    diagonal entry is q scaled by 4|q_k|, normalised here. Every component is accurate
    to rounding (taking each from the diagonal alone loses half the digits of a small
    one)."""
    n = len(R)
    K = R.reshape(n, 9) @ _SHEPPERD_W + _SHEPPERD_B  # K's rows, one after the other
    k = np.argmax(K[:, ::5], axis=1)  # entries 0, 5, 10, 15: the diagonal
    return _unit_with_w_nonnegative(K.reshape(n, 4, 4)[np.arange(n), k])


def _unit_with_w_nonnegative(q: np.ndarray) -> np.ndarray:
    """(n, 4) wxyz quaternions scaled to unit length, the sign chosen so that w >= 0."""
    q = q / np.sqrt((q * q).sum(axis=1))[:, None]
    return q * np.where(q[:, :1] < 0, -1.0, 1.0)


def free_body_poses(q: np.ndarray, quaternion_at: np.ndarray, position_at: np.ndarray
                    ) -> tuple[np.ndarray, np.ndarray]:
    """(n, 3) translations and (n, 4) unit wxyz quaternions (w >= 0, as :func:`poses_of`
    gives them) of free bodies, read from the plant's positions ``q``: each body's
    quaternion floating joint holds (qw, qx, qy, qz, x, y, z); ``quaternion_at`` (n, 4)
    and ``position_at`` (n, 3) index them in ``q``."""
    return q[position_at], _unit_with_w_nonnegative(q[quaternion_at])


def body_frame_name(plant: MultibodyPlant, body: Body) -> str:
    """The tf frame of a plant body: ``<model instance>/<body>`` (``world`` for the world)."""
    if body.index() == plant.world_body().index():
        return WORLD_FRAME
    return f"{plant.GetModelInstanceName(body.model_instance())}/{body.name()}"


def person_frame_name(link: str) -> str:
    return f"{PERSON_PREFIX}/{link}"


def is_welded_to_world(plant: MultibodyPlant, body: Body) -> bool:
    world = plant.world_body()
    return body.index() == world.index() or any(
        b.index() == world.index() for b in plant.GetBodiesWeldedTo(body))


# --------------------------------------------------------------------------
# Geometry -> Foxglove primitives
# --------------------------------------------------------------------------


def _rgba(inspector: SceneGraphInspector, geometry_id) -> tuple[float, float, float, float]:
    props = inspector.GetIllustrationProperties(geometry_id)
    if props is not None and props.HasProperty("phong", "diffuse"):
        c = props.GetProperty("phong", "diffuse")
        return (c.r(), c.g(), c.b(), c.a())
    return DEFAULT_RGBA


def shape_primitives(inspector: SceneGraphInspector, geometry_id) -> list[Primitive]:
    """Primitives of one geometry in its frame (meshes and half-spaces are skipped)."""
    shape = inspector.GetShape(geometry_id)
    X_FG = inspector.GetPoseInFrame(geometry_id)
    rgba = _rgba(inspector, geometry_id)
    if isinstance(shape, Box):
        return [Primitive("box", (shape.width(), shape.depth(), shape.height()), pose_of(X_FG),
                          rgba)]
    if isinstance(shape, Cylinder):
        d = 2 * shape.radius()
        return [Primitive("cylinder", (d, d, shape.length()), pose_of(X_FG), rgba)]
    if isinstance(shape, Sphere):
        d = 2 * shape.radius()
        return [Primitive("sphere", (d, d, d), pose_of(X_FG), rgba)]
    if isinstance(shape, Ellipsoid):
        return [Primitive("sphere", (2 * shape.a(), 2 * shape.b(), 2 * shape.c()),
                          pose_of(X_FG), rgba)]
    if isinstance(shape, Capsule):
        d, half = 2 * shape.radius(), shape.length() / 2
        caps = [X_FG @ RigidTransform([0, 0, s * half]) for s in (-1, 1)]
        return [Primitive("cylinder", (d, d, shape.length()), pose_of(X_FG), rgba)] + [
            Primitive("sphere", (d, d, d), pose_of(X), rgba) for X in caps]
    return []


def _frame_primitives(inspector: SceneGraphInspector, frame_id: FrameId) -> list[Primitive]:
    out: list[Primitive] = []
    for gid in inspector.GetGeometries(frame_id, Role.kIllustration):
        out.extend(shape_primitives(inspector, gid))
    return out


def scene_entities(plant: MultibodyPlant, scene_graph: SceneGraph, log_time_ns: int,
                   person_frames: list | None = None) -> list:
    """``foxglove.SceneEntity`` per body with illustration geometry, and per person link.

    ``person_frames``: the animator's ``geometry_frames`` ((body, FrameId) pairs).
    """
    inspector = scene_graph.model_inspector()
    entities = []
    for index in _body_indices(plant):
        body = plant.get_body(index)
        frame_id = plant.GetBodyFrameIdIfExists(body.index())
        if frame_id is None:
            continue
        primitives = _frame_primitives(inspector, frame_id)
        if not primitives:
            continue
        frame = body_frame_name(plant, body)
        model = plant.GetModelInstanceName(body.model_instance())
        entities.append(scene_entity(f"body/{frame}", frame, primitives, log_time_ns,
                                     metadata={"model": model, "body": body.name()}))
    for body, frame_id in person_frames or []:
        primitives = _frame_primitives(inspector, frame_id)
        if primitives:
            frame = person_frame_name(body.name())
            entities.append(scene_entity(f"body/{frame}", frame, primitives, log_time_ns,
                                         metadata={"model": PERSON_PREFIX,
                                                   "body": body.name()}))
    return entities


# --------------------------------------------------------------------------
# The streaming system
# --------------------------------------------------------------------------


class McapStreamSystem(LeafSystem):
    """Streams body poses and joint states into an :class:`McapLog` (periodic publish).

    Input ports: ``body_poses`` (the plant's, a list of RigidTransform by BodyIndex),
    ``fetch_state`` ([q; v] of the Fetch), ``person_pose`` (18-vector, optional to
    connect), ``plant_state`` (the plant's [q; v]). Nothing is written while ``active``
    is False (the default, until the logger's first step anchors the clock) or no log is
    attached.
    """

    def __init__(self, plant: MultibodyPlant, fetch: ModelInstanceIndex,
                 fetch_joint_names: tuple[str, ...], clock: SimClock,
                 config: McapConfig | None = None,
                 person_links: Callable[[np.ndarray], Mapping[str, RigidTransform]] | None = None,
                 log: McapLog | None = None) -> None:
        super().__init__()
        self.config = config or McapConfig()
        self.clock = clock
        self.log = log
        self.active = False  # the episode logger switches it on at its first step
        self._person_links = person_links
        self._person_cache: tuple[bytes, tuple[str, ...], np.ndarray, np.ndarray] | None = None
        self._joint_names = tuple(fetch_joint_names)
        self._nq = plant.num_positions(fetch)
        self._nv = plant.num_velocities(fetch)
        moving = [plant.get_body(i) for i in _body_indices(plant)
                  if not is_welded_to_world(plant, plant.get_body(i))]
        self._moving = [(int(b.index()), body_frame_name(plant, b)) for b in moving]
        self._moving_names = tuple(name for _, name in self._moving)
        # Free bodies (the objects) are posed straight from the plant's positions; the
        # others (the Fetch's links) from the plant's body poses.
        free = [k for k, b in enumerate(moving) if _posed_by_its_q(plant, b)]
        self._free_rows = np.array(free, dtype=int)
        starts = np.array([moving[k].floating_positions_start() for k in free], dtype=int)
        self._free_quaternion_at = starts.reshape(-1, 1) + np.arange(4)
        self._free_position_at = starts.reshape(-1, 1) + np.arange(4, 7)
        self._linked_rows = np.setdiff1d(np.arange(len(moving)), self._free_rows)
        self._static = [(int(plant.get_body(i).index()), body_frame_name(plant, plant.get_body(i)))
                        for i in _body_indices(plant)
                        if is_welded_to_world(plant, plant.get_body(i))
                        and plant.get_body(i).index() != plant.world_body().index()]
        self.DeclareAbstractInputPort("body_poses",
                                      AbstractValue.Make([RigidTransform()] * plant.num_bodies()))
        self.DeclareVectorInputPort("fetch_state", self._nq + self._nv)
        self.DeclareVectorInputPort("person_pose", len(PERSON_POSE_NAMES))
        self.DeclareVectorInputPort("plant_state", plant.num_multibody_states())
        self._joint_encoders = {
            "fetch": JointStatesEncoder(self._joint_names, with_velocities=True),
            "person": JointStatesEncoder(PERSON_POSE_NAMES, with_velocities=False),
        }
        self._tf_ticks = max(1, int(round(self.config.tf_period_s / self._period())))
        self._joint_ticks = max(1, int(round(self.config.joint_period_s / self._period())))
        self._tick = 0
        self._last_write = {"tf": -np.inf, "joints": -np.inf}  # context times written
        self.busy_s = 0.0  # wall time spent writing (for the overhead benchmark)
        self._tf_encoders: dict[tuple[str, ...], FrameTransformsEncoder] = {}
        self.DeclarePeriodicPublishEvent(self._period(), 0.0, self._on_publish)
        self.DeclareForcedPublishEvent(self._on_forced_publish)

    def _period(self) -> float:
        return min(self.config.tf_period_s, self.config.joint_period_s)

    # --- what one tick writes ------------------------------------------------
    def _on_publish(self, context: Context) -> EventStatus:
        if self.active and self.log is not None and not self.log.closed:
            started = time.perf_counter()
            tick = self._tick
            self.write(context, tf=tick % self._tf_ticks == 0,
                       joints=tick % self._joint_ticks == 0)
            self._tick += 1
            self.busy_s += time.perf_counter() - started
        return EventStatus.Succeeded()

    def _on_forced_publish(self, context: Context) -> EventStatus:
        """A forced publish (kinematic fidelity steps the station through a trajectory
        and publishes each sample, sim.kinematic_playback): write what the periodic
        event would have written, ``/tf`` and ``/joint_states`` once per period of
        simulated time (on the first sample in each new period)."""
        if self.active and self.log is not None and not self.log.closed:
            started = time.perf_counter()
            t = context.get_time()
            tf = self._due("tf", t, self.config.tf_period_s)
            joints = self._due("joints", t, self.config.joint_period_s)
            if tf or joints:
                self.write(context, tf=tf, joints=joints)
            self.busy_s += time.perf_counter() - started
        return EventStatus.Succeeded()

    def _due(self, kind: str, t: float, period: float) -> bool:
        """Whether ``t`` is in a later period than the last write of ``kind`` (or the
        clock went back, as after a restore)."""
        last = self._last_write[kind]
        if t < last - 1e-9:
            return True
        return bool(np.floor(t / period + 1e-6) > np.floor(last / period + 1e-6))

    def write(self, context: Context, *, tf: bool = True, joints: bool = True,
              static: bool = False) -> None:
        """Write the current poses (and welded bodies' when ``static``) now."""
        t = context.get_time()
        t_ns = self.clock.ns(t)
        if tf or static:
            self._last_write["tf"] = t
        if joints:
            self._last_write["joints"] = t
        person = None
        if self.config.log_person and self.get_input_port(2).HasValue(context):
            person = self.get_input_port(2).Eval(context)
        if tf or static:
            X = self.get_input_port(0).Eval(context)
            frames = self._moving_names
            p, q = self._moving_poses(context, X)
            if person is not None and self._person_links is not None:
                person_names, p_person, q_person = self._person_poses(np.asarray(person))
                frames += person_names
                p, q = np.concatenate([p, p_person]), np.concatenate([q, q_person])
            encoder = self._tf_encoders.get(frames)
            if encoder is None:
                encoder = self._tf_encoders[frames] = FrameTransformsEncoder(frames, WORLD_FRAME)
            self.log.write_serialized(Topics.TF, FrameTransforms, encoder.encode(p, q, t_ns), t_ns)
            if static and self._static:
                fixed = {name: pose_of(X[i]) for i, name in self._static}
                self.log.write_proto(Topics.TF_STATIC, frame_transforms(fixed, t_ns), t_ns)
        if joints and self.get_input_port(1).HasValue(context):
            x = self.get_input_port(1).Eval(context)
            q, v = x[: self._nq], x[self._nq:]
            self.log.write_serialized(Topics.JOINT_STATES, JointStates,
                                      self._joint_encoders["fetch"].encode(q, v, t_ns), t_ns)
            if person is not None:
                self.log.write_serialized(
                    Topics.PERSON_JOINTS, JointStates,
                    self._joint_encoders["person"].encode(person, None, t_ns), t_ns)

    def _moving_poses(self, context: Context, X) -> tuple[np.ndarray, np.ndarray]:
        """Translations and wxyz quaternions of the moving bodies, in ``_moving``'s order:
        free bodies from the plant's positions, the others from their poses ``X``."""
        n = len(self._moving)
        p, q = np.empty((n, 3)), np.empty((n, 4))
        p[self._linked_rows], q[self._linked_rows] = poses_of(
            [X[self._moving[k][0]] for k in self._linked_rows])
        if len(self._free_rows):
            positions = np.asarray(self.get_input_port(3).Eval(context))
            p[self._free_rows], q[self._free_rows] = free_body_poses(
                positions, self._free_quaternion_at, self._free_position_at)
        return p, q

    def _person_poses(self, person: np.ndarray
                      ) -> tuple[tuple[str, ...], np.ndarray, np.ndarray]:
        """Frame names, translations and quaternions of the person's links (kept while the
        person's pose does not change: a standing person costs nothing per tick)."""
        key = person.tobytes()
        if self._person_cache is None or self._person_cache[0] != key:
            links = self._person_links(person)
            p, q = poses_of(list(links.values()))
            self._person_cache = (key, tuple(person_frame_name(link) for link in links), p, q)
        return self._person_cache[1:]


def _posed_by_its_q(plant: MultibodyPlant, body: Body) -> bool:
    """Whether ``body``'s world pose is its quaternion floating joint's q: a free body
    whose joint runs from the world frame to the body frame."""
    if not (body.is_floating_base_body() and body.has_quaternion_dofs()):
        return False
    joint = next((plant.get_joint(j) for j in plant.GetJointIndices()
                  if plant.get_joint(j).child_body().index() == body.index()), None)
    return (joint is not None and joint.parent_body().index() == plant.world_body().index()
            and joint.frame_on_parent().index() == plant.world_frame().index()
            and joint.frame_on_child().index() == body.body_frame().index())


def _body_indices(plant: MultibodyPlant) -> list[BodyIndex]:
    return [BodyIndex(i) for i in range(plant.num_bodies())]


def add_mcap_system(builder: DiagramBuilder, plant: MultibodyPlant, fetch: ModelInstanceIndex,
                    fetch_joint_names: tuple[str, ...], clock: SimClock,
                    config: McapConfig | None = None, *, animator=None,
                    log: McapLog | None = None) -> McapStreamSystem:
    """Add a :class:`McapStreamSystem` to ``builder`` and connect the plant (and the
    person's ``HumanAnimator`` when given)."""
    person_links = animator.kinematics.body_poses if animator is not None else None
    system = builder.AddNamedSystem(
        "mcap_logger", McapStreamSystem(plant, fetch, fetch_joint_names, clock, config,
                                        person_links, log))
    builder.Connect(plant.get_body_poses_output_port(), system.GetInputPort("body_poses"))
    builder.Connect(plant.get_state_output_port(fetch), system.GetInputPort("fetch_state"))
    builder.Connect(plant.get_state_output_port(), system.GetInputPort("plant_state"))
    if animator is not None:
        builder.Connect(animator.GetOutputPort("person_pose"), system.GetInputPort("person_pose"))
    return system


__all__ = [
    "McapStreamSystem",
    "add_mcap_system",
    "body_frame_name",
    "person_frame_name",
    "pose_of",
    "scene_entities",
    "shape_primitives",
]
