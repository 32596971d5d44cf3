"""Geometric rules every household scene must satisfy (no Drake import).

The Fetch robot (base radius ``robot_radius``) must drive between every pair
of rooms and up to every reachable receptacle, and a parallel gripper must
get at every object. :func:`check_scene` returns the list of violated rules
(empty when the scene is sound); ``scripts/build_scenes.py`` runs it before
writing a scene and ``tests/test_catalog.py`` runs it on every shipped scene.

Rules, for every receptacle not in ``UNREACHABLE_KINDS``:

- its surface lies between ``min_height`` and ``max_height``;
- along at least one long side, a floor strip ``strip_depth`` deep and as
  long as the side is inside the house and free of furniture and walls, and
  the robot can drive into that strip from its start (an *accessible side*);
- every object on it keeps ``edge_margin`` from the surface edges and
  ``object_gap`` from its neighbours, lies within ``edge_reach`` of an
  accessible edge, and leaves ``gripper_headroom`` under the clearance.

Scene-wide: robot and person start in free space, every room is reachable,
objects do not intersect furniture or walls. The deliberately unreachable
receptacles must really be so: a ``wardrobe_top`` above ``max_height`` and a
``display_case`` enclosing its object with less than ``enclosure_gap`` free.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import ndimage

from pact_drake.catalog import UNREACHABLE_KINDS, footprint_half_extents, resting_pose
from pact_drake.world import Box, ObjectKind, Receptacle, SceneCatalog, Vec2


@dataclass(frozen=True)
class SceneRules:
    """Thresholds of the scene rules (metres)."""

    robot_radius: float = 0.32  # Fetch base footprint radius
    strip_depth: float = 0.9  # free floor in front of an accessible side
    min_height: float = 0.30  # lowest reachable surface
    max_height: float = 1.20  # highest reachable surface
    edge_reach: float = 0.30  # max distance of an object centre from an accessible edge
    edge_margin: float = 0.05  # min distance of an object footprint from the surface edge
    object_gap: float = 0.05  # min gap between object footprints
    gripper_headroom: float = 0.12  # free height above an object under a shelf board
    enclosure_gap: float = 0.02  # a display case leaves less than this around its object
    open_headroom: float = 0.5  # free height kept above a surface without a clearance
    grid: float = 0.05  # navigation grid cell size


@dataclass(frozen=True)
class Side:
    """One side of a receptacle's surface: outward unit ``normal`` in W, edge midpoint, length."""

    name: str  # +x, -x, +y, -y in the surface frame
    normal: Vec2
    midpoint: Vec2
    length: float
    is_long: bool


# --------------------------------------------------------------------------
# Oriented rectangles
# --------------------------------------------------------------------------


def _rect_corners(center: Vec2, half: Vec2, yaw: float) -> np.ndarray:
    c, s = math.cos(yaw), math.sin(yaw)
    R = np.array([[c, -s], [s, c]])
    local = np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]]) * np.asarray(half)
    return local @ R.T + np.asarray(center)


def _overlap(a: np.ndarray, b: np.ndarray, tol: float = 1e-3) -> bool:
    """Separating-axis test for two convex quads; touching within ``tol`` is no overlap."""
    for poly in (a, b):
        for i in range(4):
            edge = poly[(i + 1) % 4] - poly[i]
            axis = np.array([-edge[1], edge[0]]) / (np.linalg.norm(edge) + 1e-12)
            pa, pb = a @ axis, b @ axis
            if pa.max() <= pb.min() + tol or pb.max() <= pa.min() + tol:
                return False
    return True


def _box_quad(box: Box) -> np.ndarray:
    return _rect_corners(box.center[:2], (box.size[0] / 2, box.size[1] / 2), box.yaw)


def obstacle_boxes(catalog: SceneCatalog) -> list[tuple[str, Box]]:
    """Every static box on the floor plan: walls and furniture, with the owner id."""
    out = [(w.id, w.box) for w in catalog.walls]
    for f in catalog.furniture:
        out.extend((f.id, b) for b in f.boxes)
    return out


def receptacle_sides(rec: Receptacle) -> list[Side]:
    """The four sides of a receptacle's surface, in W."""
    c, s = math.cos(rec.yaw), math.sin(rec.yaw)
    sx, sy = rec.extent
    sides = []
    for name, (nx, ny), length, other in (
        ("+x", (1.0, 0.0), sy, sx),
        ("-x", (-1.0, 0.0), sy, sx),
        ("+y", (0.0, 1.0), sx, sy),
        ("-y", (0.0, -1.0), sx, sy),
    ):
        wx, wy = c * nx - s * ny, s * nx + c * ny
        d = other / 2
        mid = (rec.center[0] + wx * d, rec.center[1] + wy * d)
        sides.append(Side(name, (wx, wy), mid, length, length >= other - 1e-9))
    return sides


def side_strip(side: Side, depth: float) -> np.ndarray:
    """Corners of the floor strip ``depth`` deep in front of ``side``."""
    yaw = math.atan2(side.normal[1], side.normal[0])
    center = (
        side.midpoint[0] + side.normal[0] * depth / 2,
        side.midpoint[1] + side.normal[1] * depth / 2,
    )
    return _rect_corners(center, (depth / 2, side.length / 2), yaw)


# --------------------------------------------------------------------------
# Navigation grid
# --------------------------------------------------------------------------


@dataclass(frozen=True)
class NavGrid:
    """Cells where the robot's centre may be, and the component reachable from its start."""

    origin: Vec2
    cell: float
    free: np.ndarray  # bool (nx, ny): inside the house and clear of obstacles
    reachable: np.ndarray  # bool (nx, ny): free and connected to the robot start

    def index(self, xy: Vec2) -> tuple[int, int]:
        return (
            int(round((xy[0] - self.origin[0]) / self.cell)),
            int(round((xy[1] - self.origin[1]) / self.cell)),
        )

    def points(self) -> tuple[np.ndarray, np.ndarray]:
        nx, ny = self.free.shape
        xs = self.origin[0] + self.cell * np.arange(nx)
        ys = self.origin[1] + self.cell * np.arange(ny)
        return np.meshgrid(xs, ys, indexing="ij")

    def is_reachable(self, xy: Vec2) -> bool:
        i, j = self.index(xy)
        nx, ny = self.free.shape
        return 0 <= i < nx and 0 <= j < ny and bool(self.reachable[i, j])


def _inside_rooms(catalog: SceneCatalog, X: np.ndarray, Y: np.ndarray) -> np.ndarray:
    inside = np.zeros(X.shape, dtype=bool)
    for r in catalog.rooms:
        inside |= (
            (X >= r.box_min[0]) & (X <= r.box_max[0]) & (Y >= r.box_min[1]) & (Y <= r.box_max[1])
        )
    return inside


def _distance_to_box(box: Box, X: np.ndarray, Y: np.ndarray) -> np.ndarray:
    c, s = math.cos(box.yaw), math.sin(box.yaw)
    dx, dy = X - box.center[0], Y - box.center[1]
    u, v = c * dx + s * dy, -s * dx + c * dy
    qu = np.maximum(np.abs(u) - box.size[0] / 2, 0.0)
    qv = np.maximum(np.abs(v) - box.size[1] / 2, 0.0)
    return np.hypot(qu, qv)


def nav_grid(catalog: SceneCatalog, rules: SceneRules = SceneRules()) -> NavGrid:
    """The robot-centre occupancy grid: rooms minus obstacles grown by the robot radius."""
    lo = np.min([r.box_min for r in catalog.rooms], axis=0)
    hi = np.max([r.box_max for r in catalog.rooms], axis=0)
    nx = int(math.ceil((hi[0] - lo[0]) / rules.grid)) + 1
    ny = int(math.ceil((hi[1] - lo[1]) / rules.grid)) + 1
    X, Y = np.meshgrid(
        lo[0] + rules.grid * np.arange(nx), lo[1] + rules.grid * np.arange(ny), indexing="ij"
    )
    free = _inside_rooms(catalog, X, Y)
    for _, box in obstacle_boxes(catalog):
        free &= _distance_to_box(box, X, Y) > rules.robot_radius
    labels, _ = ndimage.label(free)
    grid = NavGrid((float(lo[0]), float(lo[1])), rules.grid, free, np.zeros_like(free))
    i, j = grid.index(catalog.robot_start[:2])
    reachable = np.zeros_like(free)
    if 0 <= i < nx and 0 <= j < ny and labels[i, j] > 0:
        reachable = labels == labels[i, j]
    return NavGrid(grid.origin, grid.cell, free, reachable)


# --------------------------------------------------------------------------
# Accessible sides
# --------------------------------------------------------------------------


def accessible_sides(
    catalog: SceneCatalog,
    rec: Receptacle,
    rules: SceneRules = SceneRules(),
    grid: NavGrid | None = None,
) -> list[Side]:
    """Sides of ``rec`` with a free floor strip in front that the robot can drive into."""
    grid = grid if grid is not None else nav_grid(catalog, rules)
    X, Y = grid.points()
    obstacles = [_box_quad(b) for _, b in obstacle_boxes(catalog)]
    out = []
    for side in receptacle_sides(rec):
        strip = side_strip(side, rules.strip_depth)
        if any(_overlap(strip, q) for q in obstacles):
            continue
        if not _strip_inside_house(catalog, strip, rules.grid):
            continue
        # robot-centre cells inside the strip, at least a radius away from the edge
        in_strip = _points_in_quad(strip, X, Y)
        dist = (X - side.midpoint[0]) * side.normal[0] + (Y - side.midpoint[1]) * side.normal[1]
        if np.any(grid.reachable & in_strip & (dist >= rules.robot_radius)):
            out.append(side)
    return out


def _points_in_quad(quad: np.ndarray, X: np.ndarray, Y: np.ndarray) -> np.ndarray:
    inside = np.ones(X.shape, dtype=bool)
    for i in range(4):
        a, b = quad[i], quad[(i + 1) % 4]
        inside &= (b[0] - a[0]) * (Y - a[1]) - (b[1] - a[1]) * (X - a[0]) >= -1e-9
    return inside


def _strip_inside_house(catalog: SceneCatalog, strip: np.ndarray, step: float) -> bool:
    u = np.linspace(0, 1, max(2, int(np.linalg.norm(strip[1] - strip[0]) / step) + 1))
    v = np.linspace(0, 1, max(2, int(np.linalg.norm(strip[3] - strip[0]) / step) + 1))
    U, V = np.meshgrid(u, v, indexing="ij")
    P = strip[0] + U[..., None] * (strip[1] - strip[0]) + V[..., None] * (strip[3] - strip[0])
    return bool(np.all(_inside_rooms(catalog, P[..., 0], P[..., 1])))


# --------------------------------------------------------------------------
# The whole check
# --------------------------------------------------------------------------


def _aabb_of_object(catalog: SceneCatalog, kinds: dict[str, ObjectKind], oid: str):
    (x, y, z), yaw = resting_pose(catalog, kinds, oid)
    kind = kinds[catalog.object(oid).kind]
    hx, hy = footprint_half_extents(kind, yaw)
    hz = kind.size[2] / 2
    return np.array([x - hx, y - hy, z - hz]), np.array([x + hx, y + hy, z + hz])


def _box_aabb(box: Box):
    hx, hy = footprint_half_extents(
        ObjectKind("b", "b", "b", "box", box.size, 1.0), box.yaw
    )
    c = np.asarray(box.center)
    h = np.array([hx, hy, box.size[2] / 2])
    return c - h, c + h


def _inside_some_box(point: np.ndarray, boxes: list[Box]) -> bool:
    for b in boxes:
        c, s = math.cos(b.yaw), math.sin(b.yaw)
        d = point - np.asarray(b.center)
        u, v = c * d[0] + s * d[1], -s * d[0] + c * d[1]
        if abs(u) <= b.size[0] / 2 and abs(v) <= b.size[1] / 2 and abs(d[2]) <= b.size[2] / 2:
            return True
    return False


def check_scene(
    catalog: SceneCatalog, kinds: dict[str, ObjectKind], rules: SceneRules = SceneRules()
) -> list[str]:
    """Every violated scene rule, as a readable sentence naming the part (empty: all hold)."""
    problems: list[str] = []
    grid = nav_grid(catalog, rules)
    starts = (("robot_start", catalog.robot_start), ("person_start", catalog.person_start))
    for key, start in starts:
        if not grid.is_reachable(start[:2]):
            problems.append(f"{key} {start[:2]} is not in free space reachable by the robot")
    X, Y = grid.points()
    for room in catalog.rooms:
        in_room = (
            (X >= room.box_min[0]) & (X <= room.box_max[0])
            & (Y >= room.box_min[1]) & (Y <= room.box_max[1])
        )
        if not np.any(grid.reachable & in_room):
            problems.append(f"room '{room.id}' cannot be reached by the robot")

    static = obstacle_boxes(catalog)
    furniture_boxes = {f.id: list(f.boxes) for f in catalog.furniture}
    for owner, box in static:
        if owner in furniture_boxes:
            for wall in catalog.walls:
                if _overlap(_box_quad(box), _box_quad(wall.box)):
                    problems.append(f"furniture '{owner}' intersects wall '{wall.id}'")
    for oid in (o.id for o in catalog.objects):
        lo, hi = _aabb_of_object(catalog, kinds, oid)
        for owner, box in static:
            blo, bhi = _box_aabb(box)
            if np.all(lo < bhi - 1e-3) and np.all(blo < hi - 1e-3):
                problems.append(f"object '{oid}' intersects a box of '{owner}'")
                break

    for rec in catalog.receptacles:
        problems += _check_surface(rec, furniture_boxes[rec.furniture], static, rules)

    on: dict[str, list] = {r.id: [] for r in catalog.receptacles}
    for o in catalog.objects:
        on[o.receptacle].append(o)
    for rec in catalog.receptacles:
        if rec.kind in UNREACHABLE_KINDS:
            problems += _check_unreachable(catalog, kinds, rec, on[rec.id], furniture_boxes, rules)
            continue
        z = rec.center[2]
        if not rules.min_height <= z <= rules.max_height:
            problems.append(
                f"receptacle '{rec.id}' surface z={z:.2f} outside "
                f"[{rules.min_height}, {rules.max_height}]"
            )
        sides = accessible_sides(catalog, rec, rules, grid)
        if not any(s.is_long for s in sides):
            problems.append(
                f"receptacle '{rec.id}' has no long side with a free, reachable "
                f"{rules.strip_depth} m floor strip"
            )
        problems += _check_objects_on(kinds, rec, on[rec.id], sides, rules)
    return problems


def _check_surface(
    rec: Receptacle, own: list[Box], static: list[tuple[str, Box]], rules: SceneRules
) -> list[str]:
    """A box of its furniture carries the surface, and nothing intrudes into the space above."""
    problems = []
    u, v = rec.center[:2]
    supported = False
    for b in own:
        top = b.center[2] + b.size[2] / 2
        lo, hi = _box_aabb(b)
        if abs(top - rec.center[2]) < 1e-4 and lo[0] <= u <= hi[0] and lo[1] <= v <= hi[1]:
            supported = True
    if not supported:
        problems.append(f"receptacle '{rec.id}' is not the top of any box of '{rec.furniture}'")
    height = rec.clearance if rec.clearance is not None else rules.open_headroom
    hx, hy = footprint_half_extents(ObjectKind("s", "s", "s", "box", (*rec.extent, 1.0), 1.0),
                                    rec.yaw)
    lo = np.array([u - hx, v - hy, rec.center[2]])
    hi = np.array([u + hx, v + hy, rec.center[2] + height])
    for owner, b in static:
        blo, bhi = _box_aabb(b)
        if np.all(lo < bhi - 1e-3) and np.all(blo < hi - 1e-3):
            problems.append(
                f"a box of '{owner}' intrudes into the free space above receptacle '{rec.id}'"
            )
    return problems


def _check_objects_on(
    kinds: dict[str, ObjectKind],
    rec: Receptacle,
    objects: list,
    sides: list[Side],
    rules: SceneRules,
) -> list[str]:
    problems = []
    boxes = []
    for o in objects:
        kind = kinds[o.kind]
        hx, hy = footprint_half_extents(kind, o.yaw)
        x, y = o.xy
        boxes.append((o.id, x - hx, x + hx, y - hy, y + hy))
        if (
            abs(x) + hx > rec.extent[0] / 2 - rules.edge_margin + 1e-9
            or abs(y) + hy > rec.extent[1] / 2 - rules.edge_margin + 1e-9
        ):
            problems.append(
                f"object '{o.id}' is closer than {rules.edge_margin} m to an edge of '{rec.id}'"
            )
        headroom = None if rec.clearance is None else rec.clearance - kind.size[2]
        if headroom is not None and headroom < rules.gripper_headroom - 1e-9:
            problems.append(
                f"object '{o.id}' ({kind.size[2]} m tall) leaves less than "
                f"{rules.gripper_headroom} m under the clearance {rec.clearance} of '{rec.id}'"
            )
        dists = []
        for side in sides:
            # distance from the object centre to the edge, measured in the surface frame
            local = {"+x": rec.extent[0] / 2 - x, "-x": rec.extent[0] / 2 + x,
                     "+y": rec.extent[1] / 2 - y, "-y": rec.extent[1] / 2 + y}
            dists.append(local[side.name])
        if not dists or min(dists) > rules.edge_reach + 1e-9:
            problems.append(
                f"object '{o.id}' is more than {rules.edge_reach} m from an accessible edge "
                f"of '{rec.id}'"
            )
    for i in range(len(boxes)):
        for j in range(i + 1, len(boxes)):
            a, b = boxes[i], boxes[j]
            gap = max(b[1] - a[2], a[1] - b[2], b[3] - a[4], a[3] - b[4])
            if gap < rules.object_gap - 1e-9:
                problems.append(
                    f"objects '{a[0]}' and '{b[0]}' on '{rec.id}' are closer than "
                    f"{rules.object_gap} m"
                )
    return problems


def _check_unreachable(
    catalog: SceneCatalog,
    kinds: dict[str, ObjectKind],
    rec: Receptacle,
    objects: list,
    furniture_boxes: dict[str, list[Box]],
    rules: SceneRules,
) -> list[str]:
    problems = []
    if not objects:
        problems.append(f"unreachable receptacle '{rec.id}' holds no object")
    if rec.kind == "wardrobe_top" and rec.center[2] < rules.max_height + 0.5:
        problems.append(f"wardrobe_top '{rec.id}' at z={rec.center[2]:.2f} is not out of reach")
    if rec.kind == "display_case":
        boxes = furniture_boxes[rec.furniture]
        for o in objects:
            lo, hi = _aabb_of_object(catalog, kinds, o.id)
            mid = (lo + hi) / 2
            g = rules.enclosure_gap
            probes = {
                "+x": [hi[0] + g, mid[1], mid[2]], "-x": [lo[0] - g, mid[1], mid[2]],
                "+y": [mid[0], hi[1] + g, mid[2]], "-y": [mid[0], lo[1] - g, mid[2]],
                "+z": [mid[0], mid[1], hi[2] + g],
            }
            for name, p in probes.items():
                if not _inside_some_box(np.array(p), boxes):
                    problems.append(
                        f"display case '{rec.id}' leaves object '{o.id}' open on side {name}"
                    )
    return problems
