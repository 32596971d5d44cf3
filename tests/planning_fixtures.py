"""A tiny self-made scene for planner unit tests (one table, one mug, one wall)."""

from __future__ import annotations

from pydrake.geometry import Box as DrakeBox
from pydrake.math import RigidTransform
from pydrake.multibody.plant import CoulombFriction, MultibodyPlant
from pydrake.multibody.tree import SpatialInertia

from pact_drake.world import Box, Furniture, ObjectKind, Receptacle, Room, SceneCatalog, SceneObject
from planners.collision import object_shape

MUG = ObjectKind("mug", "mug", "drinkware", "cylinder", (0.08, 0.08, 0.10), 0.3)
KINDS = {"mug": MUG}
TABLE_TOP = 0.75

CATALOG = SceneCatalog(
    name="tiny",
    description="a table and a mug",
    rooms=(Room("room", "room", (-3.0, -3.0), (3.0, 3.0)),),
    walls=(),
    furniture=(Furniture("table", "table", "room", (Box((1.0, 0.0, TABLE_TOP / 2), (0.6, 1.0, TABLE_TOP)),)),),
    receptacles=(
        Receptacle("table_top", "table", "room", "table", "table", (1.0, 0.0, TABLE_TOP), (0.6, 1.0)),
    ),
    objects=(SceneObject("mug_1", "red mug", "mug", "drinkware", "table_top", (-0.15, 0.1)),),
)


def tiny_scene(plant: MultibodyPlant, catalog: SceneCatalog, kinds) -> dict:
    friction = CoulombFriction(0.8, 0.6)
    for f in catalog.furniture:
        for k, b in enumerate(f.boxes):
            X = RigidTransform(list(b.center))
            plant.RegisterCollisionGeometry(plant.world_body(), X, DrakeBox(*b.size), f"{f.id}_{k}", friction)
    bodies = {}
    for o in catalog.objects:
        kind = kinds[o.kind]
        inst = plant.AddModelInstance(o.id)
        body = plant.AddRigidBody(o.id, inst, SpatialInertia.SolidCylinderWithMass(kind.mass, kind.size[0] / 2, kind.size[2], [0, 0, 1]))
        plant.RegisterCollisionGeometry(body, RigidTransform(), object_shape(kind), o.id, friction)
        bodies[o.id] = body
    return bodies
