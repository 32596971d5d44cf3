""""Surely free" without distances: a copy of the planning world with padded twins.

The checker (``SceneGraphCollisionChecker``) and the penetration-first checks measure
every robot-scene pair within the padding (``ComputeSignedDistancePairwiseClosestPoints``).
Where the robot works close to furniture, many pairs are near enough to be measured
(GJK each) though few are within the padding: in a kinematic day that query cost about
80 us a configuration, and most of those configurations were free.

:class:`PaddedTwins` keeps a copy of the planning diagram (the same Fetch, scene,
objects, person and held slot, the checker's filters among the robot's bodies) in which
every robot geometry also has a *twin*: the same shape grown by the largest robot-scene
padding, a superset of the shape's padded volume (a box grows its sides and keeps square
corners, a cylinder its radius and both ends). Twins are filtered against the robot.
One boolean query (``HasCollisions``) then says "surely free": no robot pair the checker
measures penetrates (self padding is 0) and no twin touches the scene, so nothing is
within the padding. "Not surely free" is no verdict: the caller asks the checker's way.
So the answers are the checker's and plans do not change (tests/test_padded_twins.py).

It is sound only while every padding is at least 0, 0 within the robot and within the
twins' growth against the scene, while the checker filters no robot-scene pair, and
while the checker's filters are the ones copied (``usable``). Every shape change in the
planning world is mirrored here (``mirror``).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from pact_drake.planners.penetration_first import body_pair_filters
from pact_drake.planners.person_shapes import grown
from pydrake.geometry import (
    Box,
    Capsule,
    CollisionFilterDeclaration,
    Cylinder,
    GeometrySet,
    Role,
    Shape,
    Sphere,
)
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import CoulombFriction
from pydrake.multibody.tree import BodyIndex
from pydrake.planning import RobotDiagramBuilder

TWIN_SUFFIX = "/padded"
# Twins first while at most this share of recent configurations collided: a free
# configuration then costs one query instead of two (penetration, then distances), a
# colliding one one kinematics pass more (estimated from single checks in the apartment
# and a kinematic day's narrow passages: about 40 against 117 us free, 75 against 35 us
# colliding, even at about 0.65). The choice never changes an answer.
RATE_LIMIT = 0.6


def padded(shape: Shape, margin: float) -> Shape:
    """A shape containing every point within ``margin`` of ``shape``: ``grown`` (a box
    keeps square corners, a cylinder grows both ends); TypeError for a kind whose grown
    form is no such superset here (an ellipsoid's is not)."""
    if not isinstance(shape, Box | Sphere | Capsule | Cylinder):
        raise TypeError(f"no padded twin for a {type(shape).__name__} collision shape")
    return grown(shape, margin)


def _local(name: str) -> str:
    """A geometry's name without its model instance's scope ("fetch::palm" -> "palm")."""
    return name.rsplit("::", 1)[-1]


class PaddedTwins:
    """The planning world's copy with padded robot twins (see the module docstring).

    Args:
        plant, inspector: the planning plant (finalized) and its SceneGraph's model
            inspector.
        checker: the planning world's checker (its filters and padding are the ones
            this copy answers for).
        fetch_urdf: the Fetch model, the only model with positions in the planning plant.
        held: the held slot's geometry id (on the gripper); ``held_filtered`` the
            geometries it is filtered against.
        margin: the twins' growth (at least every robot-scene padding).

    Raises:
        TypeError: a robot shape with no padded twin; ValueError: a scene geometry
            not anchored on the world body, or a plant with positions beyond the Fetch's.
    """

    def __init__(self, plant, inspector, checker, fetch_urdf, held, held_filtered,
                 margin: float) -> None:
        self.margin = float(margin)
        self.checker = checker
        builder = RobotDiagramBuilder(time_step=0.0)
        copy = builder.plant()
        parser = Parser(copy)
        parser.SetAutoRenaming(True)
        parser.AddModels(str(fetch_urdf))
        n = plant.num_bodies()
        self._robot_bodies = [b for b in range(n)
                              if checker.IsPartOfRobot(plant.get_body(BodyIndex(b)))]
        robot_frames = {plant.GetBodyFrameIdOrThrow(BodyIndex(b)) for b in self._robot_bodies}
        scene, robot = [], []
        for gid in inspector.GetAllGeometryIds(Role.kProximity):
            frame = inspector.GetFrameId(gid)
            if frame in robot_frames:
                robot.append(gid)
            elif frame == inspector.world_frame_id():
                scene.append(gid)
            else:
                raise ValueError(f"scene geometry '{inspector.GetName(gid)}' is not anchored")
        friction = CoulombFriction()
        names = {gid: _local(inspector.GetName(gid)) for gid in scene + robot}
        for gid in scene:
            copy.RegisterCollisionGeometry(copy.world_body(), inspector.GetPoseInFrame(gid),
                                           inspector.GetShape(gid), names[gid], friction)
        body_of: dict = {}
        for gid in robot:
            main_body = plant.GetBodyFromFrameId(inspector.GetFrameId(gid))
            body_of[gid] = int(main_body.index())
            body = copy.GetBodyByName(main_body.name())
            X_BG, shape = inspector.GetPoseInFrame(gid), inspector.GetShape(gid)
            if gid == held:  # (the parser made the others)
                copy.RegisterCollisionGeometry(body, X_BG, shape, names[gid], friction)
            copy.RegisterCollisionGeometry(body, X_BG, padded(shape, self.margin),
                                           names[gid] + TWIN_SUFFIX, friction)
        copy.Finalize()
        if copy.num_positions() != plant.num_positions():
            raise ValueError("the planning plant has positions beyond the Fetch's")
        self._scene_graph = builder.scene_graph()
        self.diagram = builder.Build()
        self.plant = copy
        context = self.diagram.CreateDefaultContext()
        self._context = context  # (the two below point into it)
        self._plant_context = copy.GetMyMutableContextFromRoot(context)
        self._sg_context = self._scene_graph.GetMyMutableContextFromRoot(context)
        self._query_port = self._scene_graph.get_query_output_port()
        mine = self._scene_graph.model_inspector()
        by_name = {_local(mine.GetName(g)): g for g in mine.GetAllGeometryIds(Role.kProximity)}
        self._copy = {g.get_value(): by_name[names[g]] for g in scene + robot}
        self._twin = {g.get_value(): by_name[names[g] + TWIN_SUFFIX] for g in robot}
        self._held = held.get_value()
        self._held_partners = GeometrySet([self._copy[g.get_value()] for g in held_filtered])
        self._twin_set = GeometrySet(list(self._twin.values()))
        self._robot_set = GeometrySet([self._copy[g.get_value()] for g in robot]
                                      + list(self._twin.values()))
        filtered = np.asarray(checker.GetFilteredCollisionMatrix(), int)
        scene_bodies = [b for b in range(n) if b not in self._robot_bodies]
        self.supported = not filtered[np.ix_(self._robot_bodies, scene_bodies)].any()
        self._filtered_key = checker.GetFilteredCollisionMatrix().tobytes()
        self._padding_key = b""
        self._sound = False
        self._filter_robot(filtered, body_of)

    def _filter_robot(self, filtered: np.ndarray, body_of: dict) -> None:
        """The checker's filtered robot pairs among the copies; twins against the robot."""
        per_body: dict[int, list] = {}
        for gid, b in body_of.items():
            per_body.setdefault(b, []).append(self._copy[gid.get_value()])
        self._apply(body_pair_filters(filtered, per_body))
        self._refilter_held()

    def _refilter_held(self) -> None:
        """The held copy against the hand; every twin against the whole robot."""
        twins = self._twin_set
        self._apply(CollisionFilterDeclaration()
                    .ExcludeBetween(GeometrySet([self._copy[self._held]]), self._held_partners)
                    .ExcludeWithin(twins)
                    .ExcludeBetween(twins, self._robot_set))

    def _apply(self, declaration: CollisionFilterDeclaration) -> None:
        self._scene_graph.collision_filter_manager(self._sg_context).Apply(declaration)

    def mirror(self, geometry_id, shape: Shape, X_FG) -> None:
        """The planning world gave ``geometry_id`` this shape and pose: so does the copy
        (and its twin, for the held slot, whose filters are then declared again:
        ``ChangeShape`` drops a geometry's filters)."""
        key = geometry_id.get_value()
        source = self.plant.get_source_id()
        change = self._scene_graph.ChangeShape
        change(self._sg_context, source, self._copy[key], shape, X_FG)
        if key in self._twin:
            change(self._sg_context, source, self._twin[key], padded(shape, self.margin), X_FG)
            self._refilter_held()

    def usable(self) -> bool:
        """Sound now: every padding at least 0, none within the robot, the robot-scene ones
        within the twins' growth; the checker's filters the ones copied."""
        padding = self.checker.GetPaddingMatrix()
        key = padding.tobytes()
        if key != self._padding_key:
            self._padding_key = key
            P = np.asarray(padding, float)
            robot = np.zeros(len(P), bool)
            robot[self._robot_bodies] = True
            self._sound = bool(np.min(P) >= 0.0 and np.max(P[np.ix_(robot, robot)]) <= 0.0
                               and np.max(P[np.ix_(robot, ~robot)]) <= self.margin)
        return self._sound and self.supported and (
            self.checker.GetFilteredCollisionMatrix().tobytes() == self._filtered_key)

    def surely_free(self, q_full: np.ndarray) -> bool:
        """True when nothing the checker measures is within its padding at ``q_full`` (the
        planning plant's q); False is no verdict. Call ``usable`` first."""
        self.plant.SetPositions(self._plant_context, q_full)
        return not self._query_port.Eval(self._sg_context).HasCollisions()

    def are_free(self, Q_full: np.ndarray, exact: Callable[[np.ndarray], bool],
                 first_collision_ends: bool = False) -> np.ndarray:
        """The checker's verdict for each row of ``Q_full``: ``surely_free``, else ``exact``;
        with ``first_collision_ends``, only up to the first colliding row."""
        out = []
        for q in Q_full:
            out.append(self.surely_free(q) or exact(q))
            if first_collision_ends and not out[-1]:
                break
        return np.array(out, bool)
