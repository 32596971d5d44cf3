"""Collision checking for the Fetch in a household scene (Drake SceneGraph).

``PlanningWorld`` owns a planning-only ``RobotDiagram``: the Fetch (the only
moving model) and the scene's floor, walls and furniture, anchored on the
world body. Everything else is anchored or Fetch geometry registered once and
moved by ``SceneGraph.ChangeShape`` in every checker context (about 1 ms; a
checker-added shape costs 17 ms to add):

* one geometry per free object, on the world body, at the object's current
  pose (far away while hidden: held, or removed for an approach);
* the person's collision shapes, on the world body, at the person's current
  configuration, grown by ``person_clearance_m`` less the padding, so every
  plan keeps that clearance from the person's body;
* one geometry on the gripper link that takes the held object's shape and
  pose while something is held (a tiny sphere far from the hand otherwise);
  it is filtered against the hand's own links.

A check therefore moves only the Fetch's own ~15 geometries and the held one;
nothing parked is posed, and anchored geometry far away costs nothing in the
broadphase. A ``SceneGraphCollisionChecker`` checks the Fetch against the
rest with ``padding_m``; its answers come faster from penetration-first checks
(planners.penetration_first) where most configurations collide, and from padded twins
(planners.padded_twins) elsewhere.

Configurations handed to ``is_free`` are the Fetch's own positions (the
order of ``models/fetch/fetch.yaml``), which are the planning plant's
positions.
"""

from __future__ import annotations

import contextlib
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass

import numpy as np
from pact_drake.models import model_path
from pact_drake.planners.config import PlanningConfig
from pact_drake.planners.padded_twins import RATE_LIMIT, PaddedTwins
from pact_drake.planners.penetration_first import PenetrationFirst
from pact_drake.planners.person_shapes import PersonShapes, grown, signature
from pact_drake.planners.planar_clearance import (
    GuardCache,
    PlanarGuard,
    SceneShadows,
    build_guard,
    guarded_validity,
)
from pydrake.common import Parallelism
from pydrake.geometry import CollisionFilterDeclaration, Ellipsoid, GeometrySet, Shape, Sphere
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import CoulombFriction, MultibodyPlant
from pydrake.multibody.tree import ModelInstanceIndex
from pydrake.planning import RobotDiagramBuilder, SceneGraphCollisionChecker

from pact_drake.catalog import resting_pose
from pact_drake.fetch import BASE_JOINTS
from pact_drake.scene_builder import add_scene, object_shape
from pact_drake.world import ObjectKind, SceneCatalog

FETCH_INSTANCE = "fetch"
GRIPPER_BODY = "gripper_link"
GRASP_FRAME = "grasp_frame"
_FAR_AWAY = RigidTransform([1000.0, 1000.0, -1000.0])
_OUT_OF_WORLD_M = 100.0  # an object posed farther than this from the origin has no shape
HAND_BODIES = ("gripper_link", "l_gripper_finger_link", "r_gripper_finger_link",
               "wrist_roll_link", "wrist_flex_link")
OBJECT_PREFIX = "planning/object/"
PERSON_PREFIX = "planning/person/"
HELD_NAME = "planning/held"
_EMPTY_HAND = (Sphere(0.001), RigidTransform([0.0, 0.0, 1000.0]))  # the held slot, unused


@dataclass
class Held:
    """The object in the gripper: id, kind and its pose in the grasp frame."""

    object_id: str
    kind: ObjectKind
    X_GO: RigidTransform


def _parked(k: int) -> RigidTransform:
    """A spot far outside every scene for unused anchored geometry ``k``."""
    return RigidTransform([1000.0 + 2.0 * k, 1000.0, -1000.0])


class PlanningWorld:
    """A planning plant mirroring the station, with a collision checker.

    ``num_checks`` / ``check_time_s`` count this world's configuration checks;
    the class attributes ``all_checks`` / ``all_check_time_s`` count every
    world's in the process (benchmarks/profile.py reads them).

    Args:
        catalog, kinds: the scene and the object catalog.
        config: planning settings (padding, person clearance, edge step).
        with_human: put the person's shapes in the world (``set_person_positions``).
    """

    all_checks = 0
    all_check_time_s = 0.0
    all_skipped = 0

    def __init__(
        self,
        catalog: SceneCatalog,
        kinds: dict[str, ObjectKind],
        config: PlanningConfig,
        *,
        with_human: bool = True,
    ) -> None:
        self.catalog = catalog
        self.kinds = kinds
        self.config = config
        builder = RobotDiagramBuilder(time_step=0.0)
        plant = builder.plant()
        parser = Parser(plant)
        parser.SetAutoRenaming(True)
        parser.AddModels(str(model_path("fetch", "fetch.urdf")))
        add_scene(plant, catalog, kinds, with_objects=False)
        world = plant.world_body()
        # Every object starts where the catalog rests it.
        self._poses: dict[str, RigidTransform] = {}
        self._object_geometry: dict[str, tuple[object, Shape]] = {}
        for obj in catalog.objects:
            p_WO, yaw = resting_pose(catalog, kinds, obj.id)
            X_WO = RigidTransform(RotationMatrix.MakeZRotation(yaw), p_WO)
            shape = object_shape(kinds[obj.kind])
            gid = plant.RegisterCollisionGeometry(world, X_WO, shape, OBJECT_PREFIX + obj.id,
                                                  CoulombFriction())
            self._poses[obj.id] = X_WO
            self._object_geometry[obj.id] = (gid, shape)
        self._person = PersonShapes() if with_human else None
        self._person_margin = max(0.0, config.person_clearance_m - config.padding_m)
        self.person_margin_m = self._person_margin  # the margin in force now
        self.person_left_out: list[str] = []  # person links touching the Fetch, left out
        self._person_geometry: list[tuple[object, Shape]] = []
        for k, (link, _body, _X, shape) in enumerate(self._person.shapes if self._person else []):
            gid = plant.RegisterCollisionGeometry(world, _parked(k),
                                                  grown(shape, self._person_margin),
                                                  f"{PERSON_PREFIX}{link}/{k}", CoulombFriction())
            self._person_geometry.append((gid, shape))
        self._person_q: tuple[bytes, bytes] | None = None
        fetch = plant.GetModelInstanceByName(FETCH_INSTANCE)
        gripper = plant.GetBodyByName(GRIPPER_BODY, fetch)
        self._held_geometry = plant.RegisterCollisionGeometry(
            gripper, _EMPTY_HAND[1], _EMPTY_HAND[0], HELD_NAME, CoulombFriction())
        plant.Finalize()
        # The held slot is filtered against the hand, and against everything the
        # gripper's own geometry is filtered against (the checker needs a body's
        # geometries filtered alike).
        inspector = builder.scene_graph().model_inspector()
        own = [g for g in plant.GetCollisionGeometriesForBody(gripper) if g != self._held_geometry]
        hand = [g for name in HAND_BODIES
                for g in plant.GetCollisionGeometriesForBody(plant.GetBodyByName(name, fetch))]
        robot = [g for b in plant.GetBodyIndices(fetch)
                 for g in plant.GetCollisionGeometriesForBody(plant.get_body(b))]
        alike = [g for g in robot if own and inspector.CollisionFiltered(own[0], g)]
        self._held_filtered = sorted(set(hand + alike))
        builder.scene_graph().collision_filter_manager().Apply(self._held_filter())
        self.diagram = builder.Build()
        self.plant: MultibodyPlant = self.diagram.plant()
        self.fetch: ModelInstanceIndex = fetch
        joints = [self.plant.get_joint(j) for j in self.plant.GetJointIndices(self.fetch)]
        self._fetch_joints = [j for j in joints if j.num_positions() == 1]
        self.checker = SceneGraphCollisionChecker(
            model=self.diagram,
            robot_model_instances=[self.fetch],
            edge_step_size=config.edge_step_rad,
            env_collision_padding=config.padding_m,
            self_collision_padding=0.0,
        )
        self.gripper_body = self.plant.GetBodyByName(GRIPPER_BODY, self.fetch)
        self.grasp_frame = self.plant.GetFrameByName(GRASP_FRAME, self.fetch)
        self._source_id = self.plant.get_source_id()
        self._parallelism = Parallelism(max(1, int(config.collision_threads)))
        self._model_context = self.checker.MakeStandaloneModelContext()
        self._penetration_first = self._make_penetration_first(gripper)
        self._twins = self._make_twins()
        self._plant_context = self._model_context.plant_context()
        self.q_full = self.plant.GetPositions(self._plant_context).copy()
        self.fetch_slice = np.array([j.position_start() for j in self._fetch_joints], dtype=int)
        self._hidden: set[str] = set()
        self.held: Held | None = None
        self.num_checks = 0
        self.check_time_s = 0.0
        self.num_skipped = 0  # base-only queries answered by a PlanarGuard
        names = [j.name() for j in self._fetch_joints]
        self._base_q = np.array([names.index(n) for n in BASE_JOINTS], int)
        self._geometry_version = 0  # bumped by every ChangeShape
        self._set_shapes: dict[int, tuple] = {}  # geometry -> (signature, pose bytes) set last
        self._scene_cache = SceneShadows()
        self._guards = GuardCache()

    def _make_penetration_first(self, gripper) -> PenetrationFirst | None:
        """The penetration-first checks (``config.collision_precheck``), with the checker's
        filtered pairs declared in SceneGraph, the held slot's among them; None when off
        or unsupported (several collision threads: the checker's own batches use them)."""
        if not self.config.collision_precheck or self._parallelism.num_threads() > 1:
            return None
        fast = PenetrationFirst(self.checker, self.plant)
        if not fast.supported:
            return None
        self._held_filtered = sorted(set(self._held_filtered)
                                     | set(fast.partners(int(gripper.index()))))
        declarations = [fast.declaration(), self._held_filter()]

        def declare(model, context) -> None:
            manager = model.scene_graph().collision_filter_manager(context.scene_graph_context())
            for declaration in declarations:
                manager.Apply(declaration)

        self.checker.PerformOperationAgainstAllModelContexts(declare)
        return fast

    def _make_twins(self) -> PaddedTwins | None:
        """The padded twins (``config.padded_twins``); None when off, on several collision
        threads (the checker's batches use them) or where a shape has no twin."""
        if not self.config.padded_twins or self._parallelism.num_threads() > 1:
            return None
        try:
            return PaddedTwins(self.plant, self.diagram.scene_graph().model_inspector(),
                               self.checker, model_path("fetch", "fetch.urdf"),
                               self._held_geometry, self._held_filtered,
                               float(np.max(self.checker.GetPaddingMatrix())))
        except (TypeError, ValueError):
            return None

    # ---------------------------------------------------------------- shapes

    def _change(self, geometry_id, shape: Shape, X_FG: RigidTransform) -> bool:
        """Give a registered geometry a shape and pose (in its frame) in every context;
        False (nothing done) where this world set it to that very shape and pose last.

        An anchored sphere goes in as the equal-axis ellipsoid: Drake (1.51) measures
        signed distances to a sphere anchored by ``ChangeShape`` at its pose from before
        the change (a fruit at its catalog spot, the person's head sphere parked), while
        ``HasCollisions`` sees it where it is (tests/test_planning_world.py).
        """
        key, kind = geometry_id.get_value(), signature(shape)
        wanted = (kind, X_FG.GetAsMatrix34().tobytes())
        if kind is not None and self._set_shapes.get(key) == wanted:
            return False
        self._set_shapes[key] = wanted
        if isinstance(shape, Sphere) and geometry_id != self._held_geometry:
            shape = Ellipsoid(shape.radius(), shape.radius(), shape.radius())
        source = self._source_id

        def change(model, context) -> None:
            model.scene_graph().ChangeShape(context.scene_graph_context(), source, geometry_id,
                                            shape, X_FG)

        self.checker.PerformOperationAgainstAllModelContexts(change)
        self._geometry_version += 1
        if self._twins is not None:
            self._twins.mirror(geometry_id, shape, X_FG)
        return True

    def _held_filter(self) -> CollisionFilterDeclaration:
        return CollisionFilterDeclaration().ExcludeBetween(
            GeometrySet([self._held_geometry]), GeometrySet(self._held_filtered))

    def _change_held(self, shape: Shape, X_GripperO: RigidTransform) -> None:
        """Reshape the held slot; ChangeShape drops a geometry's filters, so they are
        declared again in every context (where it changed)."""
        if not self._change(self._held_geometry, shape, X_GripperO):
            return
        declaration = self._held_filter()

        def refilter(model, context) -> None:
            model.scene_graph().collision_filter_manager(
                context.scene_graph_context()).Apply(declaration)

        self.checker.PerformOperationAgainstAllModelContexts(refilter)

    def _place(self, object_id: str) -> None:
        """Put ``object_id``'s geometry at its pose (far away while hidden)."""
        gid, shape = self._object_geometry[object_id]
        X_WO = self._poses[object_id]
        if object_id in self._hidden or np.linalg.norm(X_WO.translation()) > _OUT_OF_WORLD_M:
            X_WO = _parked(len(self._person_geometry) + list(self._poses).index(object_id))
        self._change(gid, shape, X_WO)

    # ---------------------------------------------------------------- state

    def fetch_joint_names(self) -> list[str]:
        """Names of the Fetch's single-dof joints in position order."""
        return [j.name() for j in self._fetch_joints]

    def sync_from(self, plant: MultibodyPlant, plant_context) -> None:
        """Copy the Fetch's positions and every object's pose from the station's plant."""
        fetch = plant.GetModelInstanceByName(FETCH_INSTANCE)
        self.q_full[self.fetch_slice] = plant.GetPositions(plant_context, fetch)
        for obj in self.catalog.objects:
            if not plant.HasBodyNamed(obj.id):
                continue
            X_WO = plant.EvalBodyPoseInWorld(plant_context, plant.GetBodyByName(obj.id))
            if X_WO.IsExactlyEqualTo(self._poses[obj.id]):
                continue
            self._poses[obj.id] = X_WO
            self._place(obj.id)

    def set_object_pose(self, object_id: str, X_WO: RigidTransform) -> None:
        self._poses[object_id] = X_WO
        self._place(object_id)

    def object_pose(self, object_id: str) -> RigidTransform:
        return self._poses[object_id]

    @contextlib.contextmanager
    def without_object(self, object_id: str) -> Iterator[None]:
        """Temporarily remove an object from the world (approach and release)."""
        was_hidden = object_id in self._hidden
        self._hidden.add(object_id)
        self._place(object_id)
        try:
            yield
        finally:
            if not was_hidden:
                self._hidden.discard(object_id)
                self._place(object_id)

    def attach(self, object_id: str, X_GO: RigidTransform) -> None:
        """The gripper holds ``object_id`` at ``X_GO``: it moves with the gripper.

        The object's shape leaves the world; a shape of its kind is added to the
        gripper link at ``X_GO`` (filtered against the hand's own bodies).
        """
        if self.held is not None:
            raise RuntimeError(f"already holding '{self.held.object_id}'")
        kind = self.kinds[self.catalog.object(object_id).kind]
        X_GripperO = self.plant.CalcRelativeTransform(
            self._plant_context, self.gripper_body.body_frame(), self.grasp_frame
        ).multiply(X_GO)
        self._hidden.add(object_id)
        self._place(object_id)
        self._change_held(object_shape(kind), X_GripperO)
        self.held = Held(object_id, kind, X_GO)

    def detach(self, X_WO: RigidTransform) -> None:
        """Release the held object at ``X_WO``."""
        if self.held is None:
            return
        self._change_held(*_EMPTY_HAND)
        object_id = self.held.object_id
        self.held = None
        self._hidden.discard(object_id)
        self.set_object_pose(object_id, X_WO)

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
        """Put the person's shapes, grown by the clearance, at ``q_person``.

        Where the person already stands closer than the clearance to the Fetch as
        it is now (the person walked up to it), the margin shrinks (halving, down
        to none) until the Fetch's current configuration is free of the person,
        so that the robot can still move away; ``person_margin_m`` says which
        margin is in force. Links that touch the Fetch even then (the person
        walked up against it) are left out until the next sync
        (``person_left_out``). Call after ``sync_from`` (it reads the Fetch's q).
        """
        if self._person is None:
            return
        q_person = np.asarray(q_person, float)
        key = (q_person.tobytes(), self.q_full.tobytes())
        if self._person_q == key:
            return
        self._person_q = key
        poses = self._person.poses(q_person)
        margin = self._person_margin
        self.person_left_out = []
        while True:
            for (gid, shape), (_link, X_WG, _) in zip(self._person_geometry, poses, strict=True):
                self._change(gid, grown(shape, margin), X_WG)
            self.person_margin_m = margin
            if not self._touches_person(self.q_full[self.fetch_slice]):
                return
            if margin <= 0.0:
                break
            margin = 0.0 if margin < 0.01 else margin / 2
        # The person touches the Fetch where it stands (they walked up against it):
        # the touching links are left out until the next sync, so it can move away.
        q_now = self.q_full[self.fetch_slice]
        for _ in range(len(self._person_geometry)):
            touching = {name.split(":", 1)[1] for pair in self.colliding_pairs(q_now,
                                                                              self.config.padding_m)
                        for name in pair if name.startswith("person:")}
            if not touching:
                return
            for k, ((gid, shape), (link, _X, _)) in enumerate(zip(self._person_geometry, poses,
                                                                   strict=True)):
                if link in touching:
                    self._change(gid, shape, _parked(k))
                    self.person_left_out.append(link)

    # ---------------------------------------------------------------- queries

    def full_q(self, q_fetch: np.ndarray) -> np.ndarray:
        q = self.q_full.copy()
        q[self.fetch_slice] = q_fetch
        return q

    def is_free(self, q_fetch: np.ndarray) -> bool:
        """True if the Fetch at ``q_fetch`` (holding what it holds) touches nothing."""
        started = time.perf_counter()
        q = self.full_q(q_fetch)
        fast = self._penetration_first
        if self._twins_first():
            ok = self._twins.surely_free(q) or self._exact(q)
        elif fast is not None and fast.worth_it():
            ok = fast.is_free(q)
        else:
            ok = bool(self.checker.CheckConfigCollisionFree(q))
        if fast is not None:
            fast.record_one(ok)
        self._count(1, time.perf_counter() - started)
        return ok

    def _twins_first(self) -> bool:
        """Padded twins answer first (planners.padded_twins): sound now, and recent
        configurations not mostly colliding."""
        fast = self._penetration_first
        rate = fast.colliding_rate if fast is not None else 0.0
        return self._twins is not None and rate <= RATE_LIMIT and self._twins.usable()

    def _exact(self, q: np.ndarray) -> bool:
        """The checker's verdict on a full q, penetration first where that is sound."""
        fast = self._penetration_first
        if fast is not None and fast.usable():
            return fast.is_free(q)
        return bool(self.checker.CheckConfigCollisionFree(q))

    def _count(self, n: int, seconds: float) -> None:
        self.num_checks += n
        self.check_time_s += seconds
        PlanningWorld.all_checks += n
        PlanningWorld.all_check_time_s += seconds

    def are_free(self, Q_fetch: np.ndarray, first_collision_ends: bool = False) -> np.ndarray:
        """``is_free`` for each row of ``Q_fetch``: the checker's answers.

        In one call into the checker, on ``config.collision_threads`` threads (default
        1: with two episode workers on two cores, or any other load, OpenMP threads that
        wait for a busy core cost five times more than they save); or row by row, padded
        twins first (planners.padded_twins) unless most recent configurations collided,
        penetration first (planners.penetration_first) where they did. Those two stop at
        a collision with ``first_collision_ends``: the rows after it read colliding.
        """
        Q_fetch = np.atleast_2d(np.asarray(Q_fetch, float))
        if len(Q_fetch) == 0:
            return np.zeros(0, bool)
        started = time.perf_counter()
        full = np.tile(self.q_full, (len(Q_fetch), 1))
        full[:, self.fetch_slice] = Q_fetch
        fast = self._penetration_first
        if self._twins_first():
            ok = self._twins.are_free(full, self._exact, first_collision_ends)
        elif fast is not None and fast.worth_it():
            ok = fast.are_free(full, first_collision_ends)
        else:
            ok = np.asarray(self.checker.CheckConfigsCollisionFree(
                list(full), parallelize=self._parallelism), bool)
        self._count(len(ok), time.perf_counter() - started)
        if len(ok) < len(full):  # stopped early: the rest read (and count in the rate) colliding
            ok = np.append(ok, np.zeros(len(full) - len(ok), bool))
        if fast is not None:
            fast.record(ok)
        return ok

    def validity(self, posture: np.ndarray, indices: np.ndarray) -> Callable[[np.ndarray], bool]:
        """A validity function of the ``indices`` joints, the rest held at ``posture``.

        It has a ``batch`` attribute: the same check for the rows of an array, in
        parallel, and ``all_free``: whether all rows are free (see :func:`all_valid`).
        """
        posture = np.array(posture, float)
        indices = np.asarray(indices)
        if self.config.planar_guard and sorted(indices.tolist()) == sorted(self._base_q.tolist()):
            return self._base_validity(posture, indices)

        def valid(x: np.ndarray) -> bool:
            q = posture.copy()
            q[indices] = x
            return self.is_free(q)

        def batch(X: np.ndarray, first_collision_ends: bool = False) -> np.ndarray:
            Q = np.tile(posture, (len(X), 1))
            Q[:, indices] = X
            return self.are_free(Q, first_collision_ends)

        valid.batch = batch  # type: ignore[attr-defined]
        valid.all_free = lambda X: bool(np.all(batch(X, True)))  # type: ignore[attr-defined]
        return valid

    def _base_validity(self, posture: np.ndarray, indices: np.ndarray
                       ) -> Callable[[np.ndarray], bool]:
        """``validity`` of the base alone, through a PlanarGuard: the same answers,
        fewer of them from Drake. The guard is built at the first query, and again
        after any shape change (or a change of padding)."""

        def guard() -> PlanarGuard | None:
            padding = self.checker.GetPaddingMatrix().tobytes()  # (18 x 18 here: 2 us)
            return self._guards.get(posture, self._geometry_version, padding, self._build_guard)

        def skipped(n: int) -> None:
            self.num_skipped += n
            PlanningWorld.all_skipped += n

        return guarded_validity(posture, indices, self._base_q, guard, self.are_free, skipped)

    def _build_guard(self, posture: np.ndarray) -> PlanarGuard | None:
        padding = float(np.max(self.checker.GetPaddingMatrix()))
        at_origin = np.array(posture, float)
        at_origin[self._base_q] = 0.0
        self.checker.UpdateContextPositions(self._model_context, self.full_q(at_origin))
        return build_guard(self.plant, self.checker, self._model_context,
                           self._geometry_version, padding, self._scene_cache, _OUT_OF_WORLD_M)

    def _label(self, inspector, geometry_id) -> str:
        """A body name ("world" for furniture), an object id, "held:<id>" or "person:<link>"."""
        name = inspector.GetName(geometry_id)  # the plant may scope it ("<model>::<name>")
        if OBJECT_PREFIX in name:
            return name.split(OBJECT_PREFIX, 1)[1]
        if PERSON_PREFIX in name:
            return "person:" + name.split(PERSON_PREFIX, 1)[1].split("/")[0]
        if name.endswith(HELD_NAME) and self.held is not None:
            return f"held:{self.held.object_id}"
        return self.plant.GetBodyFromFrameId(inspector.GetFrameId(geometry_id)).name()

    def _touches_person(self, q_fetch: np.ndarray) -> bool:
        """True if the Fetch at ``q_fetch`` is within the padding of the person's shapes."""
        pairs = self.colliding_pairs(q_fetch, self.config.padding_m)
        return any(name.startswith("person:") for pair in pairs for name in pair)

    def colliding_pairs(self, q_fetch: np.ndarray, margin: float = 0.0) -> list[tuple[str, str]]:
        """Names of the pairs closer than ``margin`` (for error messages and tests): a
        Fetch link and a body name ("world" for furniture), an object id, "held:<id>"
        or "person:<link>"."""
        self.checker.UpdateContextPositions(self._model_context, self.full_q(q_fetch))
        query = self._model_context.GetQueryObject()
        inspector = query.inspector()
        out = []
        for pair in query.ComputeSignedDistancePairwiseClosestPoints(max_distance=margin):
            if pair.distance > margin:
                continue
            a = self.plant.GetBodyFromFrameId(inspector.GetFrameId(pair.id_A))
            b = self.plant.GetBodyFromFrameId(inspector.GetFrameId(pair.id_B))
            if not (self.checker.IsPartOfRobot(a) or self.checker.IsPartOfRobot(b)):
                continue
            if self.checker.IsCollisionFilteredBetween(a, b):
                continue
            out.append((self._label(inspector, pair.id_A), self._label(inspector, pair.id_B)))
        return out

    def X_WG(self, q_fetch: np.ndarray) -> RigidTransform:
        """Grasp frame pose at ``q_fetch``."""
        self.checker.UpdateContextPositions(self._model_context, self.full_q(q_fetch))
        return self.plant.CalcRelativeTransform(
            self._plant_context, self.plant.world_frame(), self.grasp_frame
        )

    def checks_per_second(self) -> float:
        return self.num_checks / self.check_time_s if self.check_time_s > 0 else 0.0
