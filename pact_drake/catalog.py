"""Load and validate the object catalog and the household scene catalogs.

No Drake import: this module turns ``models/objects.yaml`` and
``models/scenes/*.yaml`` into :mod:`pact_drake.world` dataclasses, checking
every field at load time. A bad file raises :class:`CatalogError`, whose
message names the file, the field path (``objects[3].receptacle``) and what
was expected.

Surface frame S of a receptacle: origin at ``center`` (top of the surface),
z up, rotated by ``yaw`` about world z. An object's ``xy`` is its offset in S.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable
from pathlib import Path
from typing import Any

import yaml

from pact_drake.models import MODELS_DIR, SAFE_LOADER, model_path
from pact_drake.world import (
    Box,
    Furniture,
    ObjectKind,
    Receptacle,
    Room,
    SceneCatalog,
    SceneObject,
    Vec2,
    Vec3,
    Wall,
)

SHAPES = ("box", "cylinder", "sphere")
# Receptacle kinds the robot deliberately cannot reach (failure tests only).
UNREACHABLE_KINDS = frozenset({"wardrobe_top", "display_case"})
_TOL = 1e-6


class CatalogError(ValueError):
    """A malformed catalog file: names the file, the field path and what was expected."""

    def __init__(self, file: Path | str, field: str, message: str) -> None:
        self.file = str(file)
        self.field = field
        super().__init__(f"{file}: {field}: {message}")


# --------------------------------------------------------------------------
# Field readers
# --------------------------------------------------------------------------


class _Reader:
    """Typed access to one YAML mapping, with errors naming file and field path."""

    def __init__(self, file: Path, path: str, data: Any) -> None:
        self.file = file
        self.path = path
        if not isinstance(data, dict):
            self.fail(path, f"expected a mapping, got {_type_name(data)}")
        self.data: dict[str, Any] = data

    def fail(self, field: str, message: str) -> None:
        raise CatalogError(self.file, field, message)

    def _field(self, key: str) -> str:
        return f"{self.path}.{key}" if self.path else key

    def check_keys(self, required: tuple[str, ...], optional: tuple[str, ...] = ()) -> None:
        for key in self.data:
            if key not in required and key not in optional:
                allowed = ", ".join(required + optional)
                self.fail(self._field(str(key)), f"unknown key (allowed: {allowed})")
        for key in required:
            if key not in self.data:
                self.fail(self._field(key), "missing required field")

    def has(self, key: str) -> bool:
        return key in self.data and self.data[key] is not None

    def str(self, key: str) -> str:
        value = self.data.get(key)
        if not isinstance(value, str) or not value.strip():
            self.fail(self._field(key), f"expected a non-empty string, got {_type_name(value)}")
        return value

    def number(self, key: str, default: float | None = None, positive: bool = False) -> float:
        if key not in self.data and default is not None:
            return default
        value = self.data.get(key)
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            self.fail(self._field(key), f"expected a number, got {_type_name(value)}")
        if not math.isfinite(value) or (positive and value <= 0.0):
            what = "a positive finite number" if positive else "a finite number"
            self.fail(self._field(key), f"expected {what}, got {value!r}")
        return float(value)

    def vector(
        self,
        key: str,
        n: int,
        default: tuple[float, ...] | None = None,
        positive: bool = False,
    ) -> tuple[float, ...]:
        if key not in self.data and default is not None:
            return default
        value = self.data.get(key)
        field = self._field(key)
        if not isinstance(value, (list, tuple)) or len(value) != n:
            self.fail(field, f"expected a list of {n} numbers, got {_describe(value)}")
        out = []
        for i, v in enumerate(value):
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
                self.fail(f"{field}[{i}]", f"expected a finite number, got {_type_name(v)}")
            if positive and v <= 0.0:
                self.fail(f"{field}[{i}]", f"expected a positive number, got {v!r}")
            out.append(float(v))
        return tuple(out)

    def color(self, key: str, default: tuple[float, ...] | None) -> tuple[float, ...] | None:
        if not self.has(key):
            return default
        rgba = self.vector(key, 4)
        for i, c in enumerate(rgba):
            if not 0.0 <= c <= 1.0:
                self.fail(f"{self._field(key)}[{i}]", f"expected a value in [0, 1], got {c!r}")
        return rgba

    def items(self, key: str, allow_empty: bool = False) -> list[_Reader]:
        value = self.data.get(key)
        field = self._field(key)
        if not isinstance(value, list):
            self.fail(field, f"expected a list, got {_type_name(value)}")
        if not value and not allow_empty:
            self.fail(field, "expected a non-empty list")
        return [_Reader(self.file, f"{field}[{i}]", item) for i, item in enumerate(value)]


def _type_name(value: Any) -> str:
    return "nothing" if value is None else type(value).__name__


def _describe(value: Any) -> str:
    if isinstance(value, (list, tuple)):
        return f"a list of {len(value)}"
    return _type_name(value)


def _read_yaml(path: Path) -> Any:
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise CatalogError(path, "<file>", f"cannot read: {exc}") from exc
    try:
        return yaml.load(text, Loader=SAFE_LOADER)
    except yaml.YAMLError as exc:
        raise CatalogError(path, "<file>", f"invalid YAML: {exc}") from exc


def _unique(reader: _Reader, items: list[_Reader], key: str, seen: dict[str, str]) -> None:
    """Record ``items[i].<key>`` in ``seen`` (value -> field path), failing on duplicates."""
    for item in items:
        value = item.str(key)
        if value in seen:
            reader.fail(item._field(key), f"duplicate {key} '{value}' (first at {seen[value]})")
        seen[value] = item._field(key)


# --------------------------------------------------------------------------
# Object kinds
# --------------------------------------------------------------------------


def load_object_kinds(path: Path | None = None) -> dict[str, ObjectKind]:
    """The object catalog: kind id -> :class:`ObjectKind` (default ``models/objects.yaml``)."""
    path = Path(path).resolve() if path is not None else model_path("objects.yaml")
    return dict(_load_kinds_cached(str(path), _mtime(path)))


def _mtime(path: Path) -> int:
    try:
        return path.stat().st_mtime_ns
    except OSError as exc:
        raise CatalogError(path, "<file>", f"cannot read: {exc}") from exc


@functools.lru_cache(maxsize=16)
def _load_kinds_cached(path_str: str, _mtime_ns: int) -> tuple[tuple[str, ObjectKind], ...]:
    path = Path(path_str)
    root = _Reader(path, "", _read_yaml(path))
    root.check_keys(("categories", "kinds"))
    categories_raw = root.data["categories"]
    if not isinstance(categories_raw, list) or not all(
        isinstance(c, str) and c for c in categories_raw
    ):
        root.fail("categories", "expected a non-empty list of category names")
    categories = set(categories_raw)
    kinds: dict[str, ObjectKind] = {}
    items = root.items("kinds")
    _unique(root, items, "kind", {})
    for item in items:
        item.check_keys(("kind", "name", "category", "shape", "size", "mass"), ("color",))
        category = item.str("category")
        if category not in categories:
            item.fail(
                item._field("category"),
                f"unknown category '{category}' (expected one of {sorted(categories)})",
            )
        shape = item.str("shape")
        if shape not in SHAPES:
            item.fail(item._field("shape"), f"expected one of {SHAPES}, got '{shape}'")
        size = item.vector("size", 3, positive=True)
        if shape == "cylinder" and abs(size[0] - size[1]) > _TOL:
            item.fail(item._field("size"), "a cylinder's size is [d, d, h]: x and y must match")
        if shape == "sphere" and (abs(size[0] - size[1]) > _TOL or abs(size[0] - size[2]) > _TOL):
            item.fail(item._field("size"), "a sphere's size is [d, d, d]: all three must match")
        kind = ObjectKind(
            kind=item.str("kind"),
            name=item.str("name"),
            category=category,
            shape=shape,
            size=size,  # type: ignore[arg-type]
            mass=item.number("mass", positive=True),
            color=item.color("color", (0.8, 0.2, 0.2, 1.0)),  # type: ignore[arg-type]
        )
        kinds[kind.kind] = kind
    return tuple(kinds.items())


# --------------------------------------------------------------------------
# Scenes
# --------------------------------------------------------------------------


def scenes_dir() -> Path:
    """The folder holding the scene YAML files."""
    return model_path("scenes")


def list_scenes() -> list[str]:
    """Names of the scenes shipped under ``models/scenes``, sorted."""
    return sorted(p.stem for p in scenes_dir().glob("*.yaml"))


def scene_path(name_or_path: str | Path) -> Path:
    """Resolve a scene name (``apartment``) or a YAML path to a file path."""
    if isinstance(name_or_path, Path) or str(name_or_path).endswith((".yaml", ".yml")) or (
        "/" in str(name_or_path)
    ):
        path = Path(name_or_path).resolve()
        if not path.exists():
            raise CatalogError(path, "<file>", "scene file not found")
        return path
    name = str(name_or_path)
    path = MODELS_DIR / "scenes" / f"{name}.yaml"
    if not path.exists():
        raise CatalogError(
            path, "<scene>", f"unknown scene '{name}' (available: {', '.join(list_scenes())})"
        )
    return path


def load_scene(name_or_path: str | Path, kinds_path: Path | None = None) -> SceneCatalog:
    """Load and validate a scene by name (``apartment``) or by YAML path.

    Objects are checked against the object catalog at ``kinds_path``
    (default ``models/objects.yaml``). Loads are cached per file version.
    """
    path = scene_path(name_or_path)
    kpath = Path(kinds_path).resolve() if kinds_path is not None else model_path("objects.yaml")
    return _load_scene_cached(str(path), _mtime(path), str(kpath), _mtime(kpath))


@functools.lru_cache(maxsize=32)
def _load_scene_cached(
    path_str: str, _mtime_ns: int, kinds_str: str, _kinds_mtime_ns: int
) -> SceneCatalog:
    path = Path(path_str)
    kinds = dict(_load_kinds_cached(kinds_str, _kinds_mtime_ns))
    return _parse_scene(path, _read_yaml(path), kinds)


def _parse_scene(path: Path, data: Any, kinds: dict[str, ObjectKind]) -> SceneCatalog:
    root = _Reader(path, "", data)
    root.check_keys(
        ("name", "robot_start", "person_start", "rooms", "walls", "furniture", "receptacles",
         "objects"),
        ("description",),
    )
    name = root.str("name")
    description = root.data.get("description", "") or ""
    if not isinstance(description, str):
        root.fail("description", f"expected a string, got {_type_name(description)}")

    # ids are unique per section; object and receptacle ids share one namespace
    rooms = _parse_list(root, "rooms", {}, _parse_room)
    room_ids = {r.id for r in rooms}
    walls = _parse_list(root, "walls", {}, _parse_wall)
    furniture = _parse_list(root, "furniture", {}, lambda r: _parse_furniture(r, room_ids))
    furniture_rooms = {f.id: f.room for f in furniture}
    placeable: dict[str, str] = {}
    receptacles = _parse_list(
        root, "receptacles", placeable, lambda r: _parse_receptacle(r, rooms, furniture_rooms)
    )
    by_id = {r.id: r for r in receptacles}
    objects = _parse_list(root, "objects", placeable, lambda r: _parse_object(r, by_id, kinds))
    for key in ("receptacles", "objects"):
        _unique(root, root.items(key), "name", {})

    robot_start = root.vector("robot_start", 3)
    person_start = root.vector("person_start", 3)
    for key, start in (("robot_start", robot_start), ("person_start", person_start)):
        if not any(r.contains(start[:2]) for r in rooms):
            root.fail(key, f"expected a point inside some room, got {list(start[:2])}")
    return SceneCatalog(
        name=name,
        description=description.strip(),
        rooms=rooms,
        walls=walls,
        furniture=furniture,
        receptacles=receptacles,
        objects=objects,
        robot_start=robot_start,  # type: ignore[arg-type]
        person_start=person_start,  # type: ignore[arg-type]
    )


def _parse_list(
    root: _Reader, key: str, ids: dict[str, str], parse: Callable[[_Reader], Any]
) -> tuple[Any, ...]:
    items = root.items(key, allow_empty=(key != "rooms"))
    _unique(root, items, "id", ids)
    return tuple(parse(item) for item in items)


def _parse_room(r: _Reader) -> Room:
    r.check_keys(("id", "name", "box_min", "box_max"))
    lo, hi = r.vector("box_min", 2), r.vector("box_max", 2)
    if not (lo[0] < hi[0] and lo[1] < hi[1]):
        r.fail(r._field("box_max"), f"expected box_max > box_min, got {list(lo)} .. {list(hi)}")
    return Room(id=r.str("id"), name=r.str("name"), box_min=lo, box_max=hi)  # type: ignore


def _parse_box(r: _Reader) -> Box:
    r.check_keys(("center", "size"), ("yaw",))
    return Box(
        center=r.vector("center", 3),  # type: ignore[arg-type]
        size=r.vector("size", 3, positive=True),  # type: ignore[arg-type]
        yaw=r.number("yaw", default=0.0),
    )


def _parse_wall(r: _Reader) -> Wall:
    r.check_keys(("id", "center", "size"), ("yaw",))
    box = Box(
        center=r.vector("center", 3),  # type: ignore[arg-type]
        size=r.vector("size", 3, positive=True),  # type: ignore[arg-type]
        yaw=r.number("yaw", default=0.0),
    )
    return Wall(id=r.str("id"), box=box)


def _check_ref(r: _Reader, key: str, known: Any, what: str) -> str:
    value = r.str(key)
    if value not in known:
        r.fail(r._field(key), f"unknown {what} '{value}' (expected one of {sorted(known)})")
    return value


def _parse_furniture(r: _Reader, room_ids: set[str]) -> Furniture:
    r.check_keys(("id", "name", "room", "boxes"), ("color",))
    boxes = tuple(_parse_box(b) for b in r.items("boxes"))
    return Furniture(
        id=r.str("id"),
        name=r.str("name"),
        room=_check_ref(r, "room", room_ids, "room"),
        boxes=boxes,
        color=r.color("color", (0.6, 0.45, 0.3, 1.0)),  # type: ignore[arg-type]
    )


def _parse_receptacle(
    r: _Reader, rooms: tuple[Room, ...], furniture_rooms: dict[str, str]
) -> Receptacle:
    r.check_keys(
        ("id", "name", "room", "furniture", "kind", "center", "extent"), ("yaw", "clearance")
    )
    room_id = _check_ref(r, "room", {x.id for x in rooms}, "room")
    furniture_id = _check_ref(r, "furniture", furniture_rooms, "furniture")
    if furniture_rooms[furniture_id] != room_id:
        r.fail(
            r._field("room"),
            f"expected the room of furniture '{furniture_id}' "
            f"('{furniture_rooms[furniture_id]}'), got '{room_id}'",
        )
    center = r.vector("center", 3)
    room = next(x for x in rooms if x.id == room_id)
    if not room.contains(center[:2]):
        r.fail(r._field("center"), f"expected a point inside room '{room_id}', got {list(center)}")
    clearance = r.number("clearance", positive=True) if r.has("clearance") else None
    return Receptacle(
        id=r.str("id"),
        name=r.str("name"),
        room=room_id,
        furniture=furniture_id,
        kind=r.str("kind"),
        center=center,  # type: ignore[arg-type]
        extent=r.vector("extent", 2, positive=True),  # type: ignore[arg-type]
        yaw=r.number("yaw", default=0.0),
        clearance=clearance,
    )


def _parse_object(
    r: _Reader, receptacles: dict[str, Receptacle], kinds: dict[str, ObjectKind]
) -> SceneObject:
    r.check_keys(("id", "name", "kind", "receptacle"), ("xy", "yaw", "color"))
    kind_id = r.str("kind")
    if kind_id not in kinds:
        r.fail(r._field("kind"), f"unknown object kind '{kind_id}' (valid kinds: "
               f"{', '.join(sorted(kinds))})")
    rec_id = _check_ref(r, "receptacle", receptacles, "receptacle")
    kind, rec = kinds[kind_id], receptacles[rec_id]
    xy = r.vector("xy", 2, default=(0.0, 0.0))
    yaw = r.number("yaw", default=0.0)
    hx, hy = footprint_half_extents(kind, yaw)
    if abs(xy[0]) + hx > rec.extent[0] / 2 + _TOL or abs(xy[1]) + hy > rec.extent[1] / 2 + _TOL:
        r.fail(
            r._field("xy"),
            f"expected the {kind_id} footprint (half {hx:.3f} x {hy:.3f}) inside receptacle "
            f"'{rec_id}' extent {list(rec.extent)}, got offset {list(xy)}",
        )
    if rec.clearance is not None and kind.size[2] > rec.clearance + _TOL:
        r.fail(
            r._field("kind"),
            f"expected an object at most {rec.clearance} m tall under receptacle '{rec_id}', "
            f"got a {kind_id} of height {kind.size[2]}",
        )
    return SceneObject(
        id=r.str("id"),
        name=r.str("name"),
        kind=kind_id,
        category=kind.category,
        receptacle=rec_id,
        xy=xy,  # type: ignore[arg-type]
        yaw=yaw,
        color=r.color("color", None),  # type: ignore[arg-type]
    )


# --------------------------------------------------------------------------
# Geometry helpers
# --------------------------------------------------------------------------


def footprint_half_extents(kind: ObjectKind, yaw: float = 0.0) -> Vec2:
    """Half size of the axis-aligned box around the object's footprint, turned by ``yaw``."""
    if kind.shape != "box":
        return (kind.size[0] / 2, kind.size[1] / 2)
    c, s = abs(math.cos(yaw)), abs(math.sin(yaw))
    sx, sy = kind.size[0], kind.size[1]
    return ((c * sx + s * sy) / 2, (s * sx + c * sy) / 2)


def object_kind(kinds: dict[str, ObjectKind], catalog: SceneCatalog, object_id: str) -> ObjectKind:
    """The :class:`ObjectKind` of a scene object (KeyError if either is unknown)."""
    kind_id = catalog.object(object_id).kind
    if kind_id not in kinds:
        raise KeyError(f"object '{object_id}' has kind '{kind_id}', not in the object catalog")
    return kinds[kind_id]


def surface_to_world(rec: Receptacle, xy: Vec2) -> Vec2:
    """World xy of a point given in the receptacle's surface frame S."""
    c, s = math.cos(rec.yaw), math.sin(rec.yaw)
    return (rec.center[0] + c * xy[0] - s * xy[1], rec.center[1] + s * xy[0] + c * xy[1])


def world_to_surface(rec: Receptacle, xy: Vec2) -> Vec2:
    """Offset in S of a world xy point."""
    dx, dy = xy[0] - rec.center[0], xy[1] - rec.center[1]
    c, s = math.cos(rec.yaw), math.sin(rec.yaw)
    return (c * dx + s * dy, -s * dx + c * dy)


def wrap_angle(angle: float) -> float:
    """Angle wrapped to [-pi, pi)."""
    return (angle + math.pi) % (2 * math.pi) - math.pi


def resting_pose(
    catalog: SceneCatalog, kinds: dict[str, ObjectKind], object_id: str
) -> tuple[Vec3, float]:
    """``(p_WO, yaw)``: the object's geometric centre and yaw resting on its receptacle."""
    obj = catalog.object(object_id)
    rec = catalog.receptacle(obj.receptacle)
    kind = object_kind(kinds, catalog, object_id)
    x, y = surface_to_world(rec, obj.xy)
    return (x, y, rec.center[2] + kind.size[2] / 2), wrap_angle(rec.yaw + obj.yaw)


def receptacle_under(
    catalog: SceneCatalog, p_WO: Vec3, half_height: float, tol: float = 0.03
) -> Receptacle | None:
    """The receptacle an object with centre ``p_WO`` rests on, or None.

    The point's xy must lie in the receptacle's surface region and the
    object's bottom (``p_WO.z - half_height``) within ``tol`` of the surface.
    When several match, the one whose surface is closest in height wins.
    """
    bottom = p_WO[2] - half_height
    best: tuple[float, Receptacle] | None = None
    for rec in catalog.receptacles:
        dz = abs(bottom - rec.center[2])
        if dz > tol:
            continue
        u, v = world_to_surface(rec, (p_WO[0], p_WO[1]))
        if abs(u) > rec.extent[0] / 2 + _TOL or abs(v) > rec.extent[1] / 2 + _TOL:
            continue
        if best is None or dz < best[0]:
            best = (dz, rec)
    return best[1] if best else None


def is_reachable_receptacle(rec: Receptacle) -> bool:
    """False for the receptacles placed out of the robot's reach on purpose."""
    return rec.kind not in UNREACHABLE_KINDS
