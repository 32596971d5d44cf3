"""The person's collision shapes for the planning world; shapes grown by a margin, and
shapes' signatures (kind and dimensions)."""

from __future__ import annotations

import numpy as np
from pact_drake.models import model_path
from pydrake.geometry import Box, Capsule, Cylinder, Ellipsoid, Shape, Sphere
from pydrake.math import RigidTransform
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import AddMultibodyPlantSceneGraph
from pydrake.systems.framework import DiagramBuilder

HUMAN_INSTANCE = "humanoid"


def grown(shape: Shape, margin: float) -> Shape:
    """``shape`` grown by ``margin`` on every side (a box keeps its corners)."""
    if margin <= 0.0:
        return shape
    if isinstance(shape, Box):
        return Box(shape.width() + 2 * margin, shape.depth() + 2 * margin,
                   shape.height() + 2 * margin)
    if isinstance(shape, Sphere):
        return Sphere(shape.radius() + margin)
    if isinstance(shape, Capsule):
        return Capsule(shape.radius() + margin, shape.length())
    if isinstance(shape, Cylinder):
        return Cylinder(shape.radius() + margin, shape.length() + 2 * margin)
    if isinstance(shape, Ellipsoid):
        return Ellipsoid(shape.a() + margin, shape.b() + margin, shape.c() + margin)
    raise TypeError(f"cannot grow a {type(shape).__name__} collision shape")


def signature(shape: Shape) -> tuple | None:
    """A shape's kind and dimensions (equal signatures: the same geometry); None for a
    kind without one here (a mesh)."""
    if isinstance(shape, Box):
        return ("box", shape.width(), shape.depth(), shape.height())
    if isinstance(shape, Sphere):
        return ("sphere", shape.radius())
    if isinstance(shape, Capsule):
        return ("capsule", shape.radius(), shape.length())
    if isinstance(shape, Cylinder):
        return ("cylinder", shape.radius(), shape.length())
    if isinstance(shape, Ellipsoid):
        return ("ellipsoid", shape.a(), shape.b(), shape.c())
    return None


class PersonShapes:
    """The humanoid's collision shapes and their world poses at a configuration.

    A small plant of its own (humanoid.urdf) does the kinematics; the
    configuration is the station's ``person_positions()`` vector.
    """

    def __init__(self) -> None:
        builder = DiagramBuilder()
        plant, scene_graph = AddMultibodyPlantSceneGraph(builder, 0.0)
        Parser(plant).AddModels(str(model_path("human", "humanoid.urdf")))
        plant.Finalize()
        self._diagram = builder.Build()
        self._plant = plant
        self._context = plant.GetMyMutableContextFromRoot(self._diagram.CreateDefaultContext())
        inspector = scene_graph.model_inspector()
        self._human = plant.GetModelInstanceByName(HUMAN_INSTANCE)
        self.shapes: list[tuple[str, object, RigidTransform, Shape]] = []
        for index in plant.GetBodyIndices(self._human):
            body = plant.get_body(index)
            for gid in plant.GetCollisionGeometriesForBody(body):
                self.shapes.append(
                    (body.name(), body, inspector.GetPoseInFrame(gid), inspector.GetShape(gid))
                )

    def default_positions(self) -> np.ndarray:
        """The humanoid's default q (standing at the origin, pelvis at z = 0)."""
        return self._plant.GetPositions(self._context, self._human).copy()

    def poses(self, q_person: np.ndarray) -> list[tuple[str, RigidTransform, Shape]]:
        """(link name, X_WG, shape) of every collision shape at ``q_person``."""
        self._plant.SetPositions(self._context, self._human, np.asarray(q_person, float))
        return [
            (name, self._plant.EvalBodyPoseInWorld(self._context, body).multiply(X_BG), shape)
            for name, body, X_BG, shape in self.shapes
        ]
