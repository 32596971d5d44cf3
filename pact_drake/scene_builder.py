"""Add a household scene (a :class:`SceneCatalog`) to a MultibodyPlant.

Walls, floor and furniture are anchored geometry on the world body; every catalog object becomes a
free body with its true shape, size and mass (inertia of the solid primitive). Used by
the station and by the planners for their own planning plants.

Contact: point contact resolves a flat face on a flat surface as a single point, which
lets objects rock. Each object therefore also carries small contact spheres at the
corners of its box (or around the rims of its cylinder), flush with its faces; they
are proximity-only and change no size, mass or pose.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from pydrake.geometry import (
    AddContactMaterial,
    Box,
    Cylinder,
    GeometryId,
    ProximityProperties,
    Sphere,
)
from pydrake.math import RigidTransform, RollPitchYaw, RotationMatrix
from pydrake.multibody.plant import CoulombFriction, MultibodyPlant
from pydrake.multibody.tree import (
    BodyIndex,
    ModelInstanceIndex,
    SpatialInertia,
    UnitInertia,
)

from pact_drake.catalog import resting_pose
from pact_drake.world import Box as CatalogBox
from pact_drake.world import ObjectKind, SceneCatalog

SCENE_MODEL = "scene"
OBJECTS_MODEL = "objects"
CONTACT_SPHERE_RADIUS = 0.002
FLOOR_COLOR = (0.82, 0.8, 0.76, 1.0)
WALL_COLOR = (0.93, 0.92, 0.88, 1.0)


@dataclass
class SceneHandles:
    """What :func:`add_scene` added.

    Attributes:
        scene_model: model instance reserved for scene bodies (the static scene itself
            is anchored geometry on the world body).
        objects_model: model instance of the movable objects.
        object_bodies: object id -> body index of its free body (body name = object id).
        furniture_geometries: furniture id -> its proximity geometry ids (anchored;
            geometry names ``furniture/<id>/box<i>``).
        wall_geometries: proximity geometry ids of the walls (``wall/<id>/box0``).
        floor_geometry: the floor slab (``floor``, top face at z = 0).
        X_WO_default: object id -> default pose of the object's centre in W.
    """

    scene_model: ModelInstanceIndex
    objects_model: ModelInstanceIndex
    object_bodies: dict[str, BodyIndex] = field(default_factory=dict)
    furniture_geometries: dict[str, list[GeometryId]] = field(default_factory=dict)
    wall_geometries: list[GeometryId] = field(default_factory=list)
    floor_geometry: GeometryId | None = None
    X_WO_default: dict[str, RigidTransform] = field(default_factory=dict)


def _proximity(friction: float) -> ProximityProperties:
    props = ProximityProperties()
    AddContactMaterial(friction=CoulombFriction(friction, friction), properties=props)
    return props


def _box_transform(box: CatalogBox) -> RigidTransform:
    return RigidTransform(RotationMatrix.MakeZRotation(box.yaw), np.array(box.center))


def _add_static_boxes(
    plant: MultibodyPlant,
    name: str,
    boxes: tuple[CatalogBox, ...],
    color: tuple[float, float, float, float],
    friction: float,
) -> list[GeometryId]:
    """Register ``boxes`` (given in W) as anchored geometry on the world body.

    Anchored geometry costs nothing per step (SceneGraph never moves it). Geometry
    names are ``<name>/box<i>``. Returns the proximity geometry ids.
    """
    world = plant.world_body()
    ids = []
    for i, box in enumerate(boxes):
        shape = Box(*box.size)
        X_WB = _box_transform(box)
        ids.append(plant.RegisterCollisionGeometry(world, X_WB, shape, f"{name}/box{i}",
                                                   _proximity(friction)))
        plant.RegisterVisualGeometry(world, X_WB, shape, f"{name}/box{i}", np.array(color))
    return ids


def object_inertia(kind: ObjectKind) -> SpatialInertia:
    """Spatial inertia about the centre of a solid box, cylinder (axis z) or sphere."""
    sx, sy, sz = kind.size
    if kind.shape == "box":
        return SpatialInertia.SolidBoxWithMass(kind.mass, sx, sy, sz)
    if kind.shape == "cylinder":
        return SpatialInertia.SolidCylinderWithMass(kind.mass, sx / 2, sz, [0, 0, 1])
    if kind.shape == "sphere":
        return SpatialInertia(kind.mass, np.zeros(3), UnitInertia.SolidSphere(sx / 2))
    raise ValueError(f"object kind '{kind.kind}': unknown shape '{kind.shape}'")


def object_shape(kind: ObjectKind) -> Box | Cylinder | Sphere:
    """The drake shape of an object kind, centred on the object's frame."""
    sx, sy, sz = kind.size
    if kind.shape == "box":
        return Box(sx, sy, sz)
    if kind.shape == "cylinder":
        return Cylinder(sx / 2, sz)
    if kind.shape == "sphere":
        return Sphere(sx / 2)
    raise ValueError(f"object kind '{kind.kind}': unknown shape '{kind.shape}'")


def contact_points(kind: ObjectKind, r: float = CONTACT_SPHERE_RADIUS) -> list[np.ndarray]:
    """Centres of the flush contact spheres of an object (empty for spheres)."""
    sx, sy, sz = kind.size
    hz = sz / 2 - r
    if kind.shape == "box":
        hx, hy = sx / 2 - r, sy / 2 - r
        return [np.array([x, y, z]) for x in (-hx, hx) for y in (-hy, hy) for z in (-hz, hz)]
    if kind.shape == "cylinder":
        rho = sx / 2 - r
        angles = [2 * math.pi * k / 8 for k in range(8)]
        return [
            np.array([rho * math.cos(a), rho * math.sin(a), z]) for z in (-hz, hz) for a in angles
        ]
    return []


def add_object(
    plant: MultibodyPlant,
    model: ModelInstanceIndex,
    object_id: str,
    kind: ObjectKind,
    color: tuple[float, float, float, float] | None = None,
    friction: float = 0.8,
) -> BodyIndex:
    """A free body named ``object_id`` with the true shape and mass of ``kind``."""
    body = plant.AddRigidBody(object_id, model, object_inertia(kind))
    shape = object_shape(kind)
    rgba = np.array(color if color is not None else kind.color)
    plant.RegisterVisualGeometry(body, RigidTransform(), shape, f"{object_id}_visual", rgba)
    plant.RegisterCollisionGeometry(
        body, RigidTransform(), shape, f"{object_id}_collision", _proximity(friction)
    )
    for i, p in enumerate(contact_points(kind)):
        plant.RegisterCollisionGeometry(
            body, RigidTransform(p), Sphere(CONTACT_SPHERE_RADIUS), f"{object_id}_contact{i}",
            _proximity(friction),
        )
    return body.index()


def _floor_boxes(catalog: SceneCatalog) -> CatalogBox:
    xs = [v for r in catalog.rooms for v in (r.box_min[0], r.box_max[0])]
    ys = [v for r in catalog.rooms for v in (r.box_min[1], r.box_max[1])]
    cx, cy = (min(xs) + max(xs)) / 2, (min(ys) + max(ys)) / 2
    sx, sy = max(xs) - min(xs) + 1.0, max(ys) - min(ys) + 1.0
    return CatalogBox(center=(cx, cy, -0.05), size=(sx, sy, 0.1))


def add_scene(
    plant: MultibodyPlant,
    catalog: SceneCatalog,
    kinds: dict[str, ObjectKind],
    *,
    friction: float = 0.8,
    with_objects: bool = True,
) -> SceneHandles:
    """Add ``catalog``'s floor, walls, furniture and (optionally) objects to ``plant``.

    Call before ``plant.Finalize()``. Objects get default free-body poses resting on
    their receptacles (``catalog.resting_pose``).
    """
    scene_model = plant.AddModelInstance(SCENE_MODEL)
    objects_model = plant.AddModelInstance(OBJECTS_MODEL)
    handles = SceneHandles(scene_model=scene_model, objects_model=objects_model)

    # The floor: a slab under all rooms, top face at z = 0 (anchored on the world body).
    # (Not a HalfSpace: an anchored half space intermittently crashed context creation
    # here, and signed-distance queries do not support it.)
    world = plant.world_body()
    fb = _floor_boxes(catalog)
    handles.floor_geometry = plant.RegisterCollisionGeometry(
        world, _box_transform(fb), Box(*fb.size), "floor", _proximity(friction)
    )
    plant.RegisterVisualGeometry(world, _box_transform(fb), Box(*fb.size), "floor",
                                 np.array(FLOOR_COLOR))
    for wall in catalog.walls:
        handles.wall_geometries.extend(
            _add_static_boxes(plant, f"wall/{wall.id}", (wall.box,), WALL_COLOR, friction)
        )
    for furniture in catalog.furniture:
        handles.furniture_geometries[furniture.id] = _add_static_boxes(
            plant, f"furniture/{furniture.id}", furniture.boxes, furniture.color, friction
        )
    if not with_objects:
        return handles
    for obj in catalog.objects:
        if obj.kind not in kinds:
            raise KeyError(f"scene '{catalog.name}': object '{obj.id}' has unknown kind "
                           f"'{obj.kind}'")
        color = getattr(obj, "color", None)
        index = add_object(plant, objects_model, obj.id, kinds[obj.kind], color, friction)
        handles.object_bodies[obj.id] = index
        p_WO, yaw = resting_pose(catalog, kinds, obj.id)
        X_WO = RigidTransform(RollPitchYaw(0, 0, yaw), np.array(p_WO))
        handles.X_WO_default[obj.id] = X_WO
        plant.SetDefaultFloatingBaseBodyPose(plant.get_body(index), X_WO)
    return handles
