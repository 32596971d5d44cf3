"""Collision checking for the Fetch in a household scene (Drake SceneGraph).

``PlanningWorld`` owns a planning-only ``RobotDiagram`` built from the same
URDFs and the same scene builder as the station: the Fetch, the humanoid (at
the person's current configuration) and the scene (welded walls and
furniture, free objects at their current poses). A
``SceneGraphCollisionChecker`` checks the Fetch against everything else, with
a configurable padding. An object the gripper holds is moved out of the
world and re-added as a collision shape on the gripper link (it then moves
with the gripper and is filtered against the hand's own links, which the
URDF already filters against the gripper link).

Configurations handed to ``is_free`` are the Fetch's own positions (the
order of ``models/fetch/fetch.yaml``); the rest of the plant's positions come
from the world's current state.
"""

from __future__ import annotations

import contextlib
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass

import numpy as np
from pydrake.geometry import (
    Box,
    CollisionFilterDeclaration,
    GeometrySet,
    HalfSpace,
    Role,
)
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.plant import CoulombFriction, MultibodyPlant
from pydrake.multibody.tree import (
    ModelInstanceIndex,
    PrismaticJoint,
    QuaternionFloatingJoint,
    SpatialInertia,
)
from pydrake.planning import RobotDiagramBuilder, SceneGraphCollisionChecker

from models import model_path
from pact_drake.scene_builder import object_shape
from pact_drake.world import ObjectKind, SceneCatalog
from planners.config import PlanningConfig

FETCH_INSTANCE = "fetch"
HUMAN_INSTANCE = "humanoid"
GRIPPER_BODY = "gripper_link"
HAND_BODIES = (
    "gripper_link",
    "l_gripper_finger_link",
    "r_gripper_finger_link",
    "wrist_roll_link",
    "wrist_flex_link",
)
GRASP_FRAME = "grasp_frame"
_FAR_AWAY = RigidTransform([1000.0, 1000.0, -1000.0])
PARKED = -1000.0  # proxy joint value that parks a held-object proxy out of the world

# scene builder signature: add_scene(plant, catalog, kinds) -> handles
SceneFn = Callable[[MultibodyPlant, SceneCatalog, dict[str, ObjectKind]], object]


@dataclass
class Held:
    """The object in the gripper: id, kind and its pose in the grasp frame."""

    object_id: str
    kind: ObjectKind
    X_GO: RigidTransform


def default_scene_fn() -> SceneFn:
    """The station's scene builder for the static scene, plus lean objects.

    Objects get one collision geometry each (their true shape, no flush contact
    spheres): the planning plant updates every geometry pose on every check.
    """
    from pact_drake.catalog import resting_pose
    from pact_drake.scene_builder import add_scene, object_inertia

    def build(plant, catalog, kinds):
        handles = add_scene(plant, catalog, kinds, with_objects=False)
        for obj in catalog.objects:
            kind = kinds[obj.kind]
            body = plant.AddRigidBody(obj.id, handles.objects_model, object_inertia(kind))
            plant.RegisterCollisionGeometry(
                body, RigidTransform(), object_shape(kind), f"{obj.id}_collision", CoulombFriction()
            )
            p_WO, yaw = resting_pose(catalog, kinds, obj.id)
            plant.SetDefaultFloatingBaseBodyPose(
                body, RigidTransform(RotationMatrix.MakeZRotation(yaw), p_WO)
            )
        return handles

    return build


def add_robot_and_person(plant: MultibodyPlant, *, with_human: bool) -> None:
    """Parse the Fetch (and the humanoid) into ``plant`` the way the station does."""
    from pydrake.multibody.parsing import Parser

    parser = Parser(plant)
    parser.SetAutoRenaming(True)
    parser.AddModels(str(model_path("fetch", "fetch.urdf")))
    if with_human:
        parser.AddModels(str(model_path("human", "humanoid.urdf")))


class _BoxFloorPlant:
    """Proxy handed to the scene builder: a half space (the floor) is registered as a
    thin box instead. Padded checks need signed distances, which Drake lacks for half
    spaces against cylinders; everything else is passed to the real plant."""

    def __init__(self, plant: MultibodyPlant, catalog: SceneCatalog) -> None:
        self._plant = plant
        rooms = catalog.rooms
        lo = np.array([min(r.box_min[0] for r in rooms), min(r.box_min[1] for r in rooms)])
        hi = np.array([max(r.box_max[0] for r in rooms), max(r.box_max[1] for r in rooms)])
        self._size = hi - lo + 2.0
        self._centre = (lo + hi) / 2

    def RegisterCollisionGeometry(self, body, X_BG, shape, name, *args):  # noqa: N802
        if isinstance(shape, HalfSpace):
            X_BG = RigidTransform([self._centre[0], self._centre[1], -0.05])
            shape = Box(self._size[0], self._size[1], 0.1)
        return self._plant.RegisterCollisionGeometry(body, X_BG, shape, name, *args)

    def __getattr__(self, name):
        return getattr(self._plant, name)


def _single_dof_joint_names(plant: MultibodyPlant, fetch: ModelInstanceIndex) -> list[str]:
    joints = [plant.get_joint(j) for j in plant.GetJointIndices(fetch)]
    return [j.name() for j in joints if j.num_positions() == 1]


def _add_held_carrier(plant: MultibodyPlant, fetch: ModelInstanceIndex):
    """A massless carrier on a floating joint from the gripper link (the grasp X_GO)."""
    body = plant.AddRigidBody("held_carrier", fetch, SpatialInertia.SolidSphereWithMass(0.01, 0.01))
    gripper = plant.GetBodyByName(GRIPPER_BODY, fetch)
    return plant.AddJoint(
        QuaternionFloatingJoint("held_carrier_joint", gripper.body_frame(), body.body_frame())
    )


def _add_held_proxy(plant: MultibodyPlant, fetch: ModelInstanceIndex, kind: ObjectKind):
    """A robot body with ``kind``'s shape on a prismatic joint from the carrier: at 0 it
    sits at the carrier (held), far along z it is parked out of the world."""
    body = plant.AddRigidBody(
        f"held_{kind.kind}", fetch, SpatialInertia.SolidSphereWithMass(0.1, 0.01)
    )
    plant.RegisterCollisionGeometry(
        body, RigidTransform(), object_shape(kind), f"held_{kind.kind}", CoulombFriction()
    )
    carrier = plant.GetBodyByName("held_carrier", fetch)
    joint = PrismaticJoint(
        f"held_{kind.kind}_joint", carrier.body_frame(), body.body_frame(), [0.0, 0.0, 1.0]
    )
    joint.set_position_limits([-1e6], [1e6])
    return plant.AddJoint(joint)


def _exclude_environment_pairs(
    scene_graph, plant: MultibodyPlant, fetch: ModelInstanceIndex
) -> None:
    """Environment-environment pairs (objects resting on furniture) are never robot
    collisions; filtering them in SceneGraph keeps padded distance queries cheap."""
    inspector = scene_graph.model_inspector()
    robot_frames = {plant.GetBodyFrameIdOrThrow(b) for b in plant.GetBodyIndices(fetch)}
    env = [
        g
        for g in inspector.GetAllGeometryIds(Role.kProximity)
        if inspector.GetFrameId(g) not in robot_frames
    ]
    # Held-object proxies never collide with the hand holding them or each other.
    proxies, hand = [], []
    for b in plant.GetBodyIndices(fetch):
        body = plant.get_body(b)
        geoms = plant.GetCollisionGeometriesForBody(body)
        if body.name().startswith("held_"):
            proxies += geoms
        elif body.name() in HAND_BODIES:
            hand += geoms
    scene_graph.collision_filter_manager().Apply(
        CollisionFilterDeclaration()
        .ExcludeWithin(GeometrySet(env))
        .ExcludeWithin(GeometrySet(proxies))
        .ExcludeBetween(GeometrySet(proxies), GeometrySet(hand))
    )


class PlanningWorld:
    """A planning plant mirroring the station, with a collision checker.

    Args:
        catalog, kinds: the scene and the object catalog.
        config: planning settings (padding, edge step).
        with_human: include the humanoid.
        scene_fn: the scene builder (default ``pact_drake.scene_builder.add_scene``).
    """

    def __init__(
        self,
        catalog: SceneCatalog,
        kinds: dict[str, ObjectKind],
        config: PlanningConfig,
        *,
        with_human: bool = True,
        scene_fn: SceneFn | None = None,
    ) -> None:
        self.catalog = catalog
        self.kinds = kinds
        self.config = config
        builder = RobotDiagramBuilder(time_step=0.0)
        plant = builder.plant()
        add_robot_and_person(plant, with_human=with_human)
        (scene_fn or default_scene_fn())(_BoxFloorPlant(plant, catalog), catalog, kinds)
        fetch = plant.GetModelInstanceByName(FETCH_INSTANCE)
        self._fetch_joints = [
            plant.GetJointByName(name, fetch) for name in _single_dof_joint_names(plant, fetch)
        ]
        used_kinds = sorted({o.kind for o in catalog.objects if o.kind in kinds})
        _add_held_carrier(plant, fetch)
        self._proxies = {k: _add_held_proxy(plant, fetch, kinds[k]) for k in used_kinds}
        plant.Finalize()
        _exclude_environment_pairs(builder.scene_graph(), plant, fetch)
        self.diagram = builder.Build()
        self.plant: MultibodyPlant = self.diagram.plant()
        self.fetch: ModelInstanceIndex = fetch
        # Re-fetch joints from the built plant (the pre-Finalize handles go stale).
        self._fetch_joints = [
            self.plant.GetJointByName(j.name(), fetch) for j in self._fetch_joints
        ]
        self._proxies = {
            k: self.plant.GetJointByName(j.name(), fetch) for k, j in self._proxies.items()
        }
        self.human: ModelInstanceIndex | None = (
            self.plant.GetModelInstanceByName(HUMAN_INSTANCE)
            if self.plant.HasModelInstanceNamed(HUMAN_INSTANCE)
            else None
        )
        self.checker = SceneGraphCollisionChecker(
            model=self.diagram,
            robot_model_instances=[self.fetch],
            edge_step_size=config.edge_step_rad,
            env_collision_padding=config.padding_m,
            self_collision_padding=0.0,
        )
        self.gripper_body = self.plant.GetBodyByName(GRIPPER_BODY, self.fetch)
        self.grasp_frame = self.plant.GetFrameByName(GRASP_FRAME, self.fetch)
        self._context = self.diagram.CreateDefaultContext()
        self._plant_context = self.plant.GetMyMutableContextFromRoot(self._context)
        self._carrier = self.plant.GetJointByName("held_carrier_joint", fetch)
        self._parked = {k: PARKED - 10.0 * i for i, k in enumerate(self._proxies)}
        for k, joint in self._proxies.items():
            joint.set_translation(self._plant_context, self._parked[k])
        self.q_full = self.plant.GetPositions(self._plant_context).copy()
        self.fetch_slice = np.array([j.position_start() for j in self._fetch_joints], dtype=int)
        self.held: Held | None = None
        self._hidden: dict[str, RigidTransform] = {}
        self.num_checks = 0
        self.check_time_s = 0.0

    # ---------------------------------------------------------------- state

    def fetch_joint_names(self) -> list[str]:
        """Names of the Fetch's single-dof joints in position order."""
        return [j.name() for j in self._fetch_joints]

    def object_body(self, object_id: str):
        return self.plant.GetBodyByName(object_id)

    def sync_from(self, plant: MultibodyPlant, plant_context) -> None:
        """Copy the Fetch's positions and every object's pose from the station's plant."""
        fetch = plant.GetModelInstanceByName(FETCH_INSTANCE)
        self.q_full[self.fetch_slice] = plant.GetPositions(plant_context, fetch)
        self.plant.SetPositions(self._plant_context, self.q_full)
        for obj in self.catalog.objects:
            if not plant.HasBodyNamed(obj.id):
                continue
            X_WO = plant.EvalBodyPoseInWorld(plant_context, plant.GetBodyByName(obj.id))
            if obj.id in self._hidden:
                self._hidden[obj.id] = X_WO
                continue
            self.plant.SetFreeBodyPose(self._plant_context, self.object_body(obj.id), X_WO)
        self.q_full = self.plant.GetPositions(self._plant_context).copy()

    def set_object_pose(self, object_id: str, X_WO: RigidTransform) -> None:
        body = self.object_body(object_id)
        self.plant.SetPositions(self._plant_context, self.q_full)
        self.plant.SetFreeBodyPose(self._plant_context, body, X_WO)
        self.q_full = self.plant.GetPositions(self._plant_context).copy()

    def object_pose(self, object_id: str) -> RigidTransform:
        if object_id in self._hidden:
            return self._hidden[object_id]
        self.plant.SetPositions(self._plant_context, self.q_full)
        return self.plant.EvalBodyPoseInWorld(self._plant_context, self.object_body(object_id))

    @contextlib.contextmanager
    def without_object(self, object_id: str) -> Iterator[None]:
        """Temporarily remove an object from the world (approach and release)."""
        X_WO = self.object_pose(object_id)
        self._hidden[object_id] = X_WO
        self.set_object_pose(object_id, _FAR_AWAY)
        try:
            yield
        finally:
            del self._hidden[object_id]
            self.set_object_pose(object_id, X_WO)

    def attach(self, object_id: str, X_GO: RigidTransform) -> None:
        """The gripper holds ``object_id`` at ``X_GO``: it moves with the gripper.

        The object's free body leaves the world; a proxy body of its kind (part of
        the robot, on a floating joint from the gripper link, parked far away until
        now) takes its place at ``X_GO``.
        """
        if self.held is not None:
            raise RuntimeError(f"already holding '{self.held.object_id}'")
        kind = self.kinds[self.catalog.object(object_id).kind]
        X_GripperO = self.plant.CalcRelativeTransform(
            self._plant_context, self.gripper_body.body_frame(), self.grasp_frame
        ).multiply(X_GO)
        self._hidden[object_id] = RigidTransform()
        self.set_object_pose(object_id, _FAR_AWAY)
        self._set_proxy(kind.kind, X_GripperO)
        self.held = Held(object_id, kind, X_GO)

    def _set_proxy(self, kind: str, X_GripperO: RigidTransform | None) -> None:
        self.plant.SetPositions(self._plant_context, self.q_full)
        if X_GripperO is None:
            self._proxies[kind].set_translation(self._plant_context, self._parked[kind])
        else:
            self._carrier.SetPose(self._plant_context, X_GripperO)
            self._proxies[kind].set_translation(self._plant_context, 0.0)
        self.q_full = self.plant.GetPositions(self._plant_context).copy()

    @contextlib.contextmanager
    def holding(self, object_id: str, X_GO: RigidTransform) -> Iterator[None]:
        """Temporarily attach an object (restored to its pose afterwards)."""
        X_WO = self.object_pose(object_id)
        self.attach(object_id, X_GO)
        try:
            yield
        finally:
            self.detach(X_WO)

    @contextlib.contextmanager
    def released(self, X_WO: RigidTransform) -> Iterator[None]:
        """Temporarily put the held object down at ``X_WO`` (re-attached afterwards)."""
        held = self.held
        if held is None:
            yield
            return
        self.detach(X_WO)
        try:
            yield
        finally:
            self.attach(held.object_id, held.X_GO)

    def set_person_positions(self, q_person: np.ndarray) -> None:
        """Put the humanoid at the person's current configuration."""
        if self.human is None:
            return
        self.plant.SetPositions(self._plant_context, self.q_full)
        self.plant.SetPositions(self._plant_context, self.human, np.asarray(q_person, float))
        self.q_full = self.plant.GetPositions(self._plant_context).copy()

    def detach(self, X_WO: RigidTransform) -> None:
        """Release the held object at ``X_WO``."""
        if self.held is None:
            return
        self._set_proxy(self.held.kind.kind, None)
        self._hidden.pop(self.held.object_id, None)
        self.set_object_pose(self.held.object_id, X_WO)
        self.held = None

    # ---------------------------------------------------------------- queries

    def full_q(self, q_fetch: np.ndarray) -> np.ndarray:
        q = self.q_full.copy()
        q[self.fetch_slice] = q_fetch
        return q

    def is_free(self, q_fetch: np.ndarray) -> bool:
        """True if the Fetch at ``q_fetch`` (holding what it holds) touches nothing."""
        started = time.perf_counter()
        ok = bool(self.checker.CheckConfigCollisionFree(self.full_q(q_fetch)))
        self.check_time_s += time.perf_counter() - started
        self.num_checks += 1
        return ok

    def are_free(self, Q_fetch: np.ndarray) -> np.ndarray:
        """``is_free`` for each row of ``Q_fetch``, checked in parallel (Drake's own threads)."""
        Q_fetch = np.atleast_2d(np.asarray(Q_fetch, float))
        if len(Q_fetch) == 0:
            return np.zeros(0, bool)
        started = time.perf_counter()
        full = np.tile(self.q_full, (len(Q_fetch), 1))
        full[:, self.fetch_slice] = Q_fetch
        ok = self.checker.CheckConfigsCollisionFree(list(full), parallelize=True)
        self.check_time_s += time.perf_counter() - started
        self.num_checks += len(Q_fetch)
        return np.asarray(ok, bool)

    def validity(self, posture: np.ndarray, indices: np.ndarray) -> Callable[[np.ndarray], bool]:
        """A validity function of the ``indices`` joints, the rest held at ``posture``.

        It has a ``batch`` attribute: the same check for the rows of an array, in
        parallel (see :func:`all_valid`).
        """
        posture = np.array(posture, float)
        indices = np.asarray(indices)

        def valid(x: np.ndarray) -> bool:
            q = posture.copy()
            q[indices] = x
            return self.is_free(q)

        def batch(X: np.ndarray) -> np.ndarray:
            Q = np.tile(posture, (len(X), 1))
            Q[:, indices] = X
            return self.are_free(Q)

        valid.batch = batch  # type: ignore[attr-defined]
        return valid

    def colliding_pairs(self, q_fetch: np.ndarray, margin: float = 0.0) -> list[tuple[str, str]]:
        """Names of body pairs closer than ``margin`` (for error messages and tests)."""
        self.plant.SetPositions(self._plant_context, self.full_q(q_fetch))
        query = self.plant.get_geometry_query_input_port().Eval(self._plant_context)
        inspector = query.inspector()
        out = []
        for pair in query.ComputeSignedDistancePairwiseClosestPoints(max_distance=margin):
            if pair.distance > margin:
                continue
            a = self.plant.GetBodyFromFrameId(inspector.GetFrameId(pair.id_A))
            b = self.plant.GetBodyFromFrameId(inspector.GetFrameId(pair.id_B))
            if a.model_instance() != self.fetch and b.model_instance() != self.fetch:
                continue
            out.append((a.name(), b.name()))
        self.plant.SetPositions(self._plant_context, self.q_full)
        return out

    def X_WG(self, q_fetch: np.ndarray) -> RigidTransform:
        """Grasp frame pose at ``q_fetch``."""
        self.plant.SetPositions(self._plant_context, self.full_q(q_fetch))
        X = self.plant.CalcRelativeTransform(
            self._plant_context, self.plant.world_frame(), self.grasp_frame
        )
        self.plant.SetPositions(self._plant_context, self.q_full)
        return X

    def checks_per_second(self) -> float:
        return self.num_checks / self.check_time_s if self.check_time_s > 0 else 0.0
