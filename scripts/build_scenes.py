"""Write models/scenes/*.yaml from compact Python layouts, then check the scene rules.

The YAML files are the source of truth at runtime and are committed; this
script only makes them easy to author. Run it after editing a layout:

    .venv/bin/python scripts/build_scenes.py            # all scenes
    .venv/bin/python scripts/build_scenes.py apartment  # one scene
    .venv/bin/python scripts/build_scenes.py --plot /tmp/plans  # and draw floor plans

Conventions: every piece of furniture is axis aligned; ``facing`` is the
direction (+x, -x, +y, -y) of its open, accessible front. Objects are placed
by ``u`` (offset along the front edge from its middle, along +x for a
+/-y front and +y for a +/-x front) and ``d`` (distance of the object centre
from the front edge).
"""

from __future__ import annotations

import math
import sys
from dataclasses import dataclass, field
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from pact_drake.catalog import load_object_kinds, load_scene  # noqa: E402
from pact_drake.scene_rules import check_scene  # noqa: E402

SCENES_DIR = ROOT / "models" / "scenes"
WALL_T = 0.1
WALL_H = 2.4
BOARD = 0.02  # shelf board / panel thickness

COLORS = {
    "red": (0.85, 0.12, 0.12, 1.0),
    "blue": (0.15, 0.3, 0.85, 1.0),
    "green": (0.15, 0.65, 0.25, 1.0),
    "yellow": (0.95, 0.85, 0.15, 1.0),
    "white": (0.96, 0.96, 0.96, 1.0),
    "black": (0.08, 0.08, 0.08, 1.0),
    "gray": (0.5, 0.5, 0.52, 1.0),
    "pink": (0.95, 0.55, 0.7, 1.0),
    "purple": (0.55, 0.25, 0.7, 1.0),
    "orange": (1.0, 0.55, 0.05, 1.0),
    "brown": (0.5, 0.32, 0.18, 1.0),
}
WOOD = (0.62, 0.45, 0.28, 1.0)
DARK_WOOD = (0.38, 0.26, 0.16, 1.0)
WHITE = (0.92, 0.92, 0.9, 1.0)
STEEL = (0.72, 0.74, 0.76, 1.0)
FABRIC = (0.35, 0.42, 0.55, 1.0)
GLASS = (0.75, 0.88, 0.95, 0.35)
LEVEL_NAMES = ("low", "middle", "top")


def _r(x: float) -> float:
    return round(float(x), 4)


@dataclass
class _Rec:
    id: str
    name: str
    room: str
    furniture: str
    kind: str
    x0: float
    y0: float
    x1: float
    y1: float
    z: float
    facing: str
    clearance: float | None = None


@dataclass
class Layout:
    """A scene under construction."""

    name: str
    description: str
    robot_start: tuple[float, float, float]
    person_start: tuple[float, float, float]
    rooms: list[dict] = field(default_factory=list)
    walls: list[dict] = field(default_factory=list)
    furniture: list[dict] = field(default_factory=list)
    recs: dict[str, _Rec] = field(default_factory=dict)
    objects: list[dict] = field(default_factory=list)

    # ---------------------------------------------------------------- rooms
    def room(self, id: str, name: str, x0: float, y0: float, x1: float, y1: float) -> None:
        self.rooms.append({"id": id, "name": name, "box_min": [x0, y0], "box_max": [x1, y1]})

    def _room_of(self, x: float, y: float) -> str:
        for r in self.rooms:
            (a, b), (c, d) = r["box_min"], r["box_max"]
            if a <= x <= c and b <= y <= d:
                return r["id"]
        raise ValueError(f"{self.name}: point ({x}, {y}) is in no room")

    def hwall(self, y: float, x0: float, x1: float, doors: tuple = ()) -> None:
        """A wall along x at ``y`` from x0 to x1, with door gaps (a, b)."""
        for a, b in _segments(x0 - WALL_T / 2, x1 + WALL_T / 2, doors):
            self._wall(((a + b) / 2, y), (b - a, WALL_T))

    def vwall(self, x: float, y0: float, y1: float, doors: tuple = ()) -> None:
        """A wall along y at ``x`` from y0 to y1, with door gaps (a, b)."""
        for a, b in _segments(y0, y1, doors):
            self._wall((x, (a + b) / 2), (WALL_T, b - a))

    def _wall(self, c: tuple[float, float], s: tuple[float, float]) -> None:
        self.walls.append({
            "id": f"wall_{len(self.walls):02d}",
            "center": [_r(c[0]), _r(c[1]), WALL_H / 2],
            "size": [_r(s[0]), _r(s[1]), WALL_H],
        })

    # ------------------------------------------------------------ furniture
    def _furniture(self, id: str, name: str, x: float, y: float, color, boxes) -> str:
        room = self._room_of(x, y)
        self.furniture.append({
            "id": id, "name": name, "room": room, "color": list(color),
            "boxes": [
                {"center": [_r(v) for v in c], "size": [_r(v) for v in s]} for c, s in boxes
            ],
        })
        return room

    def _rec(self, id, name, furniture, kind, x0, y0, x1, y1, z, facing, clearance=None):
        room = self._room_of((x0 + x1) / 2, (y0 + y1) / 2)
        self.recs[id] = _Rec(id, name, room, furniture, kind, x0, y0, x1, y1, z, facing, clearance)

    def block(self, id, name, x0, y0, x1, y1, z1, color=WHITE, z0=0.0) -> None:
        """Furniture without a receptacle (fridge, toilet, a TV on the wall...)."""
        box = _box(x0, y0, z0, x1, y1, z1)
        self._furniture(id, name, (x0 + x1) / 2, (y0 + y1) / 2, color, [box])

    def slab(self, id, name, kind, x0, y0, x1, y1, top, facing, color=WOOD,
             rec_name=None) -> None:
        """A solid block from the floor (counter, cabinet, dresser, nightstand...)."""
        self._furniture(id, name, (x0 + x1) / 2, (y0 + y1) / 2, color,
                        [_box(x0, y0, 0.0, x1, y1, top)])
        self._rec(id, rec_name or name, id, kind, x0, y0, x1, y1, top, facing)

    def table(self, id, name, kind, x0, y0, x1, y1, top, facing, color=WOOD) -> None:
        """A table top on four legs."""
        t, leg = 0.04, 0.05
        boxes = [_box(x0, y0, top - t, x1, y1, top)]
        for lx in (x0 + 0.03, x1 - 0.03 - leg):
            for ly in (y0 + 0.03, y1 - 0.03 - leg):
                boxes.append(_box(lx, ly, 0.0, lx + leg, ly + leg, top - t))
        self._furniture(id, name, (x0 + x1) / 2, (y0 + y1) / 2, color, boxes)
        self._rec(id, name, id, kind, x0, y0, x1, y1, top, facing)

    def sofa(self, id, name, x0, y0, x1, y1, facing, seat=0.45, color=FABRIC) -> None:
        """Seat between two arms with a back opposite ``facing``."""
        back, arm = 0.2, 0.18
        sx0, sy0, sx1, sy1 = x0, y0, x1, y1
        boxes = []
        if facing in ("+y", "-y"):
            boxes += [_box(x0, y0, 0, x0 + arm, y1, 0.62), _box(x1 - arm, y0, 0, x1, y1, 0.62)]
            sx0, sx1 = x0 + arm, x1 - arm
            if facing == "+y":
                boxes.append(_box(sx0, y0, 0, sx1, y0 + back, 0.85))
                sy0 = y0 + back
            else:
                boxes.append(_box(sx0, y1 - back, 0, sx1, y1, 0.85))
                sy1 = y1 - back
        else:
            boxes += [_box(x0, y0, 0, x1, y0 + arm, 0.62), _box(x0, y1 - arm, 0, x1, y1, 0.62)]
            sy0, sy1 = y0 + arm, y1 - arm
            if facing == "+x":
                boxes.append(_box(x0, sy0, 0, x0 + back, sy1, 0.85))
                sx0 = x0 + back
            else:
                boxes.append(_box(x1 - back, sy0, 0, x1, sy1, 0.85))
                sx1 = x1 - back
        boxes.append(_box(sx0, sy0, 0, sx1, sy1, seat))
        self._furniture(id, name, (x0 + x1) / 2, (y0 + y1) / 2, color, boxes)
        self._rec(id, name, id, "sofa", sx0, sy0, sx1, sy1, seat, facing)

    def bed(self, id, name, x0, y0, x1, y1, head, rec_box, facing, top=0.55) -> None:
        """Mattress block with a headboard on side ``head``; ``rec_box`` = receptacle region."""
        hb = 0.08
        mx0, my0, mx1, my1 = x0, y0, x1, y1
        if head == "+y":
            my1 = y1 - hb
            hbox = _box(x0, my1, 0, x1, y1, 1.0)
        elif head == "-y":
            my0 = y0 + hb
            hbox = _box(x0, y0, 0, x1, my0, 1.0)
        elif head == "+x":
            mx1 = x1 - hb
            hbox = _box(mx1, y0, 0, x1, y1, 1.0)
        else:
            mx0 = x0 + hb
            hbox = _box(x0, y0, 0, mx0, y1, 1.0)
        boxes = [_box(mx0, my0, 0, mx1, my1, top), hbox]
        self._furniture(id, name, (x0 + x1) / 2, (y0 + y1) / 2, (0.85, 0.85, 0.92, 1.0), boxes)
        self._rec(id, name, id, "bed", *rec_box, top, facing)

    def shelf_unit(self, id, name, x0, y0, x1, y1, facing, levels=(0.35, 0.75, 1.15),
                   top=1.57, color=DARK_WOOD, kind="shelf") -> None:
        """Open-front shelves: plinth up to the first level, boards, sides, back, top."""
        boxes = []
        along_x = facing in ("+y", "-y")
        # sides and back
        if along_x:
            boxes += [_box(x0, y0, 0, x0 + BOARD, y1, top), _box(x1 - BOARD, y0, 0, x1, y1, top)]
            ix0, ix1 = x0 + BOARD, x1 - BOARD
            if facing == "-y":
                boxes.append(_box(ix0, y1 - BOARD, 0, ix1, y1, top))
                iy0, iy1 = y0, y1 - BOARD
            else:
                boxes.append(_box(ix0, y0, 0, ix1, y0 + BOARD, top))
                iy0, iy1 = y0 + BOARD, y1
        else:
            boxes += [_box(x0, y0, 0, x1, y0 + BOARD, top), _box(x0, y1 - BOARD, 0, x1, y1, top)]
            iy0, iy1 = y0 + BOARD, y1 - BOARD
            if facing == "-x":
                boxes.append(_box(x1 - BOARD, iy0, 0, x1, iy1, top))
                ix0, ix1 = x0, x1 - BOARD
            else:
                boxes.append(_box(x0, iy0, 0, x0 + BOARD, iy1, top))
                ix0, ix1 = x0 + BOARD, x1
        boxes.append(_box(ix0, iy0, 0, ix1, iy1, levels[0]))  # plinth
        for z in levels[1:]:
            boxes.append(_box(ix0, iy0, z - BOARD, ix1, iy1, z))
        boxes.append(_box(ix0, iy0, top - BOARD, ix1, iy1, top))
        self._furniture(id, name, (x0 + x1) / 2, (y0 + y1) / 2, color, boxes)
        bounds = list(levels[1:]) + [top]
        for i, z in enumerate(levels):
            level = LEVEL_NAMES[i] if len(levels) == 3 else f"level {i + 1}"
            self._rec(f"{id}_{level.replace(' ', '')}", f"{level} shelf of the {name}", id, kind,
                      ix0, iy0, ix1, iy1, z, facing, clearance=_r(bounds[i] - BOARD - z))

    def sink(self, id, name, x0, y0, x1, y1, facing, basin=0.80, rim=0.90, color=STEEL) -> None:
        """A basin between two counter blocks: floor at ``basin``, backsplash up to ``rim``."""
        s = 0.07
        back = {"+y": (x0, y0, x1, y0 + s), "-y": (x0, y1 - s, x1, y1),
                "+x": (x0, y0, x0 + s, y1), "-x": (x1 - s, y0, x1, y1)}[facing]
        boxes = [_box(x0, y0, 0, x1, y1, basin), _box(*back[:2], basin, *back[2:], rim)]
        self._furniture(id, name, (x0 + x1) / 2, (y0 + y1) / 2, color, boxes)
        rx0, ry0, rx1, ry1 = x0, y0, x1, y1
        if facing == "+y":
            ry0 += s
        elif facing == "-y":
            ry1 -= s
        elif facing == "+x":
            rx0 += s
        else:
            rx1 -= s
        self._rec(id, name, id, "sink", rx0, ry0, rx1, ry1, basin, facing)

    def wardrobe(self, id, name, x0, y0, x1, y1, facing, height=2.0) -> None:
        """A tall wardrobe whose top (``wardrobe_top``) is out of the robot's reach."""
        self._furniture(id, name, (x0 + x1) / 2, (y0 + y1) / 2, DARK_WOOD,
                        [_box(x0, y0, 0, x1, y1, height)])
        self._rec(f"{id}_top", f"top of the {name}", id, "wardrobe_top", x0, y0, x1, y1,
                  height, facing)

    def display_case(self, id, name, x0, y0, x1, y1, facing, kind_size, base=0.9, gap=0.015,
                     glass=0.01) -> None:
        """A glass case on a cabinet enclosing one object with ``gap`` on every side."""
        cx, cy = (x0 + x1) / 2, (y0 + y1) / 2
        hx, hy = kind_size[0] / 2 + gap, kind_size[1] / 2 + gap
        h = kind_size[2] + gap
        boxes = [_box(x0, y0, 0, x1, y1, base)]
        g = glass
        boxes += [
            _box(cx - hx - g, cy - hy - g, base, cx - hx, cy + hy + g, base + h),
            _box(cx + hx, cy - hy - g, base, cx + hx + g, cy + hy + g, base + h),
            _box(cx - hx, cy - hy - g, base, cx + hx, cy - hy, base + h),
            _box(cx - hx, cy + hy, base, cx + hx, cy + hy + g, base + h),
            _box(cx - hx - g, cy - hy - g, base + h, cx + hx + g, cy + hy + g, base + h + g),
        ]
        self._furniture(id, name, cx, cy, GLASS, boxes)
        self._rec(id, name, id, "display_case", cx - hx, cy - hy, cx + hx, cy + hy, base, facing,
                  clearance=_r(h))

    # -------------------------------------------------------------- objects
    def put(self, id: str, kind: str, rec: str, u: float = 0.0, d: float = 0.15,
            yaw: float = 0.0, name: str | None = None) -> None:
        """Place object ``id`` of ``kind`` on ``rec``: ``u`` along its front, ``d`` from it."""
        r = self.recs[rec]
        sx, sy = r.x1 - r.x0, r.y1 - r.y0
        xy = {"+y": (u, sy / 2 - d), "-y": (u, -(sy / 2 - d)),
              "+x": (sx / 2 - d, u), "-x": (-(sx / 2 - d), u)}[r.facing]
        name = name or id.replace("_", " ")
        obj = {"id": id, "name": name, "kind": kind, "receptacle": rec,
               "xy": [_r(xy[0]), _r(xy[1])], "yaw": _r(yaw)}
        first = name.split()[0]
        if first in COLORS:
            obj["color"] = list(COLORS[first])
        self.objects.append(obj)

    # ----------------------------------------------------------------- dump
    def to_dict(self) -> dict:
        recs = []
        for r in self.recs.values():
            d = {"id": r.id, "name": r.name, "room": r.room, "furniture": r.furniture,
                 "kind": r.kind,
                 "center": [_r((r.x0 + r.x1) / 2), _r((r.y0 + r.y1) / 2), _r(r.z)],
                 "extent": [_r(r.x1 - r.x0), _r(r.y1 - r.y0)], "yaw": 0.0}
            if r.clearance is not None:
                d["clearance"] = r.clearance
            recs.append(d)
        return {
            "name": self.name, "description": self.description,
            "robot_start": [_r(v) for v in self.robot_start],
            "person_start": [_r(v) for v in self.person_start],
            "rooms": self.rooms, "walls": self.walls, "furniture": self.furniture,
            "receptacles": recs, "objects": self.objects,
        }


def _box(x0, y0, z0, x1, y1, z1):
    return ((x0 + x1) / 2, (y0 + y1) / 2, (z0 + z1) / 2), (x1 - x0, y1 - y0, z1 - z0)


MIN_DOOR = 1.1  # a 0.32 m radius robot drives through with margin


def _segments(a: float, b: float, doors) -> list[tuple[float, float]]:
    out, start = [], a
    for d0, d1 in sorted(doors):
        if d1 - d0 < MIN_DOOR - 1e-9:
            raise ValueError(f"door ({d0}, {d1}) is narrower than {MIN_DOOR} m")
        if d0 > start + 1e-9:
            out.append((start, d0))
        start = d1
    if b > start + 1e-9:
        out.append((start, b))
    return out


def _flow(value) -> str:
    return yaml.safe_dump(value, default_flow_style=True, width=10_000, sort_keys=False).strip()


def dump_yaml(data: dict) -> str:
    """Readable YAML: top-level keys in block style, one flow mapping per list item."""
    lines = [
        f"# Generated by scripts/build_scenes.py from its '{data['name']}' layout; edit there.",
        f"name: {data['name']}",
        f"description: {_flow(data['description'])}",
        f"robot_start: {_flow(data['robot_start'])}",
        f"person_start: {_flow(data['person_start'])}",
    ]
    for key in ("rooms", "walls", "furniture", "receptacles", "objects"):
        lines.append(f"{key}:")
        for item in data[key]:
            if key == "furniture":
                head = _flow({k: v for k, v in item.items() if k != "boxes"})
                boxes = ",\n".join(f"      {_flow(b)}" for b in item["boxes"])
                lines.append(f"  - {head[:-1]},\n    boxes: [\n{boxes}\n    ]}}")
            else:
                lines.append(f"  - {_flow(item)}")
    return "\n".join(lines) + "\n"


# ==========================================================================
# Layouts
# ==========================================================================


def apartment() -> Layout:
    """A compact city apartment: living room hub, kitchen, bedroom, bathroom, office."""
    s = Layout(
        "apartment",
        "A compact city apartment (10 x 7 m): a living room that opens onto the kitchen "
        "with a dining table, a bedroom, a bathroom and a small home office. Holds the two "
        "deliberately unreachable spots: the top of the bedroom wardrobe and a glass display "
        "case in the office.",
        robot_start=(4.6, 1.8, 0.0),
        person_start=(5.2, 3.0, math.pi),
    )
    s.room("living_room", "living room", 0, 0, 6, 4)
    s.room("kitchen", "kitchen", 6, 0, 10, 4)
    s.room("bedroom", "bedroom", 0, 4, 4.5, 7)
    s.room("bathroom", "bathroom", 4.5, 4, 7, 7)
    s.room("office", "home office", 7, 4, 10, 7)
    s.hwall(0, 0, 10)
    s.hwall(7, 0, 10)
    s.vwall(0, 0, 7)
    s.vwall(10, 0, 7)
    s.hwall(4, 0, 10, doors=((1.5, 2.7), (4.7, 5.9), (8.2, 9.4)))
    s.vwall(6, 0, 4, doors=((1.1, 2.4),))
    s.vwall(4.5, 4, 7)
    s.vwall(7, 4, 7)

    # kitchen
    s.block("fridge", "fridge", 6.1, 0.05, 6.8, 0.75, 1.8, color=WHITE)
    s.slab("kitchen_counter", "kitchen counter", "counter", 6.9, 0.05, 8.3, 0.65, 0.90, "+y",
           color=WHITE)
    s.sink("kitchen_sink", "kitchen sink", 8.3, 0.05, 8.9, 0.65, "+y")
    s.slab("coffee_counter", "coffee counter", "counter", 8.9, 0.05, 9.95, 0.65, 0.90, "+y",
           color=WHITE)
    s.table("dining_table", "dining table", "table", 7.6, 2.3, 8.8, 3.1, 0.75, "-y")
    s.shelf_unit("pantry", "pantry shelf", 6.05, 2.6, 6.45, 3.8, "+x", top=1.6, color=WOOD)
    # living room
    s.sofa("sofa", "sofa", 1.0, 0.05, 3.0, 0.95, "+y")
    s.slab("side_table", "side table", "side_table", 3.3, 0.1, 3.8, 0.6, 0.55, "+y")
    s.table("coffee_table", "coffee table", "coffee_table", 1.4, 1.9, 2.6, 2.45, 0.45, "+y")
    s.slab("tv_stand", "tv stand", "tv_stand", 0.05, 1.5, 0.5, 3.0, 0.50, "+x", color=DARK_WOOD)
    s.block("tv", "television", 0.05, 1.75, 0.11, 2.75, 1.6, color=(0.05, 0.05, 0.05, 1), z0=1.0)
    s.shelf_unit("bookshelf", "bookshelf", 3.0, 3.6, 4.2, 3.95, "-y")
    # bedroom
    s.bed("bed", "bed", 0.05, 4.95, 1.65, 6.95, "+y", (0.35, 4.95, 1.65, 6.35), "+x")
    s.slab("nightstand", "nightstand", "nightstand", 1.75, 6.45, 2.25, 6.95, 0.55, "-y")
    s.slab("dresser", "dresser", "dresser", 3.0, 4.05, 4.3, 4.55, 0.85, "+y")
    s.wardrobe("wardrobe", "wardrobe", 3.85, 5.8, 4.45, 6.95, "-x")
    # bathroom
    s.slab("bathroom_counter", "bathroom counter", "bathroom_counter", 4.9, 6.4, 6.3, 6.95,
           0.85, "-y", color=WHITE)
    s.slab("washing_machine", "washing machine", "washing_machine", 6.35, 4.6, 6.95, 5.2, 0.85,
           "-x", color=WHITE)
    s.block("toilet", "toilet", 4.55, 4.6, 5.0, 5.2, 0.42)
    # office
    s.table("desk", "desk", "desk", 7.6, 6.25, 9.0, 6.95, 0.75, "-y")
    s.slab("filing_cabinet", "filing cabinet", "cabinet", 7.05, 4.6, 7.5, 5.2, 0.75, "+x",
           color=STEEL)
    s.display_case("display_case", "glass display case", 9.5, 6.45, 9.95, 6.95, "-x",
                   kind_size=(0.05, 0.11, 0.045))

    # objects: kitchen
    s.put("red_mug", "mug", "kitchen_counter", -0.5)
    s.put("blue_mug", "mug", "kitchen_counter", -0.3)
    s.put("cracker_box", "cracker_box", "kitchen_counter", -0.05)
    s.put("coffee_can", "coffee_can", "kitchen_counter", 0.2)
    s.put("white_bowl", "bowl", "kitchen_counter", 0.45)
    s.put("yellow_sponge", "sponge", "kitchen_sink", -0.12)
    s.put("white_plate", "plate", "kitchen_sink", 0.12)
    s.put("tea_box", "tea_box", "coffee_counter", -0.3)
    s.put("sugar_box", "sugar_box", "coffee_counter", 0.0)
    s.put("tomato_soup_can", "tomato_soup_can", "coffee_counter", 0.3)
    s.put("water_bottle", "water_bottle", "dining_table", -0.35)
    s.put("wine_glass", "wine_glass", "dining_table", 0.0)
    s.put("red_apple", "apple", "dining_table", 0.3)
    s.put("banana", "banana", "dining_table", 0.15, d=0.28, yaw=math.pi / 2)
    s.put("chips_can", "chips_can", "pantry_low", -0.3)
    s.put("tuna_can", "tuna_can", "pantry_low", 0.2)
    s.put("mustard_bottle", "mustard_bottle", "pantry_middle", 0.0)
    s.put("cereal_box", "cereal_box", "pantry_top", -0.2)
    s.put("gelatin_box", "gelatin_box", "pantry_top", 0.25)
    # living room
    s.put("tv_remote", "tv_remote", "sofa", -0.4, d=0.2)
    s.put("game_controller", "game_controller", "sofa", 0.4, d=0.2)
    s.put("phone", "phone", "side_table", 0.0)
    s.put("orange", "orange", "coffee_table", -0.3)
    s.put("rubiks_cube", "rubiks_cube", "coffee_table", 0.2)
    s.put("red_toy_car", "toy_car", "tv_stand", -0.3)
    s.put("speaker", "speaker", "tv_stand", 0.4, name="bluetooth speaker")
    s.put("blue_book", "book", "bookshelf_low", -0.3)
    s.put("red_book", "book", "bookshelf_low", -0.15)
    s.put("black_stapler", "stapler", "bookshelf_middle", 0.1)
    s.put("green_book", "book", "bookshelf_top", 0.2)
    s.put("toy_block", "toy_block", "bookshelf_top", -0.2, name="blue toy block")
    # bedroom
    s.put("plush_bear", "plush_toy", "bed", 0.2, d=0.2)
    s.put("gray_socks", "socks", "bed", -0.3, d=0.2)
    s.put("tumbler", "tumbler", "nightstand", -0.1, name="glass tumbler")
    s.put("pill_bottle", "pill_bottle", "nightstand", 0.1)
    s.put("lotion", "lotion", "dresser", -0.3, name="lotion bottle")
    s.put("tissue_box", "tissue_box", "dresser", 0.2)
    s.put("old_teddy_bear", "plush_toy", "wardrobe_top", 0.0, d=0.3)
    # bathroom
    s.put("toothpaste", "toothpaste", "bathroom_counter", -0.45, yaw=math.pi / 2)
    s.put("toothbrush_cup", "toothbrush_cup", "bathroom_counter", -0.15)
    s.put("shampoo", "shampoo", "bathroom_counter", 0.1, name="shampoo bottle")
    s.put("soap_bar", "soap_bar", "bathroom_counter", 0.4)
    s.put("white_towel", "towel", "washing_machine", -0.12)
    s.put("bleach_cleanser", "bleach_cleanser", "washing_machine", 0.14)
    # office
    s.put("pen_cup", "pen_cup", "desk", -0.45)
    s.put("black_notebook", "notebook", "desk", -0.2)
    s.put("power_bank", "power_bank", "desk", 0.1)
    s.put("blue_marker", "marker", "desk", 0.35)
    s.put("spray_bottle", "spray_bottle", "filing_cabinet", 0.0)
    s.put("model_car", "toy_car", "display_case", 0.0, d=0.04, name="model car in the case")
    return s


def family_house() -> Layout:
    """A family house: three rooms on the garden side, a hallway, four rooms upstairs-style."""
    s = Layout(
        "family_house",
        "A family house (14 x 9 m): living room, dining room and kitchen along the garden "
        "side, a hallway, and a master bedroom, a kids' room, a bathroom and an office "
        "off the hallway.",
        robot_start=(3.0, 4.75, 0.0),
        person_start=(8.0, 2.9, -math.pi / 2),
    )
    s.room("living_room", "living room", 0, 0, 5.5, 4)
    s.room("dining_room", "dining room", 5.5, 0, 9.5, 4)
    s.room("kitchen", "kitchen", 9.5, 0, 14, 4)
    s.room("hallway", "hallway", 0, 4, 14, 5.5)
    s.room("bedroom", "master bedroom", 0, 5.5, 4, 9)
    s.room("kids_room", "kids' bedroom", 4, 5.5, 7.5, 9)
    s.room("bathroom", "bathroom", 7.5, 5.5, 10, 9)
    s.room("office", "office", 10, 5.5, 14, 9)
    s.hwall(0, 0, 14)
    s.hwall(9, 0, 14)
    s.vwall(0, 0, 9)
    s.vwall(14, 0, 9)
    s.hwall(4, 0, 14, doors=((2.0, 3.2), (6.5, 7.7), (11.0, 12.2)))
    s.hwall(5.5, 0, 14, doors=((2.5, 3.7), (5.0, 6.2), (8.0, 9.2), (11.5, 12.7)))
    s.vwall(5.5, 0, 4, doors=((1.0, 2.4),))
    s.vwall(9.5, 0, 4, doors=((1.0, 2.4),))
    s.vwall(4, 5.5, 9)
    s.vwall(7.5, 5.5, 9)
    s.vwall(10, 5.5, 9)

    # living room
    s.sofa("sofa", "sofa", 0.05, 1.0, 0.95, 3.2, "+x")
    s.table("coffee_table", "coffee table", "coffee_table", 1.85, 1.5, 2.4, 2.7, 0.45, "+x")
    s.slab("tv_stand", "tv stand", "tv_stand", 2.2, 0.05, 3.7, 0.5, 0.50, "+y", color=DARK_WOOD)
    s.block("tv", "television", 2.45, 0.05, 3.45, 0.11, 1.6, color=(0.05, 0.05, 0.05, 1), z0=1.0)
    s.shelf_unit("bookshelf", "bookshelf", 3.6, 3.6, 4.8, 3.95, "-y")
    s.slab("side_table", "side table", "side_table", 0.1, 3.35, 0.55, 3.9, 0.55, "+x")
    # dining room
    s.table("dining_table", "dining table", "table", 6.7, 1.4, 8.3, 2.4, 0.75, "-y")
    s.slab("sideboard", "sideboard", "cabinet", 6.5, 0.05, 8.5, 0.5, 0.90, "+y",
           color=DARK_WOOD)
    s.shelf_unit("china_cabinet", "china cabinet", 8.0, 3.6, 9.2, 3.95, "-y", color=WOOD)
    # kitchen
    s.slab("kitchen_counter", "kitchen counter", "counter", 10.0, 0.05, 11.6, 0.65, 0.90, "+y",
           color=WHITE)
    s.sink("kitchen_sink", "kitchen sink", 11.6, 0.05, 12.2, 0.65, "+y")
    s.slab("stove_counter", "counter by the stove", "counter", 12.2, 0.05, 13.95, 0.65, 0.90,
           "+y", color=WHITE)
    s.slab("kitchen_island", "kitchen island", "counter", 11.0, 1.9, 12.6, 2.6, 0.90, "-y",
           color=WOOD)
    s.shelf_unit("pantry", "pantry shelf", 9.55, 2.7, 9.95, 3.9, "+x", top=1.6, color=WOOD)
    s.block("fridge", "fridge", 13.25, 3.2, 13.95, 3.95, 1.8)
    # hallway
    s.slab("hall_console", "hall console", "console", 6.4, 5.1, 7.4, 5.45, 0.80, "-y",
           color=DARK_WOOD)
    # master bedroom
    s.bed("bed", "double bed", 0.05, 6.6, 2.05, 8.2, "-x", (0.55, 6.6, 2.05, 7.9), "-y")
    s.slab("nightstand", "nightstand", "nightstand", 0.05, 6.0, 0.5, 6.5, 0.55, "+x")
    s.slab("dresser", "dresser", "dresser", 2.2, 8.5, 3.2, 8.95, 0.85, "-y")
    s.block("wardrobe", "wardrobe", 3.3, 7.6, 3.95, 8.95, 2.0, color=DARK_WOOD)
    # kids' room
    s.bed("kids_bed", "kids' bed", 4.05, 7.0, 5.05, 8.95, "+y", (4.05, 7.0, 5.05, 8.4), "+x")
    s.shelf_unit("toy_shelf", "toy shelf", 7.05, 6.0, 7.45, 7.2, "-x",
                 color=(0.85, 0.55, 0.3, 1.0))
    s.table("kids_desk", "kids' desk", "desk", 6.05, 8.3, 7.25, 8.95, 0.65, "-y")
    s.slab("toy_chest", "toy chest", "chest", 4.1, 5.6, 4.9, 6.05, 0.50, "+y",
           color=(0.85, 0.3, 0.3, 1.0))
    # bathroom
    s.slab("bathroom_counter", "bathroom counter", "bathroom_counter", 8.0, 8.4, 9.4, 8.95,
           0.85, "-y", color=WHITE)
    s.block("bathtub", "bathtub", 7.55, 5.9, 8.2, 7.4, 0.55)
    s.slab("washing_machine", "washing machine", "washing_machine", 9.35, 6.2, 9.95, 6.8, 0.85,
           "-x", color=WHITE)
    # office
    s.table("desk", "desk", "desk", 12.3, 8.25, 13.9, 8.95, 0.75, "-y")
    s.shelf_unit("office_shelf", "office bookshelf", 10.05, 6.8, 10.45, 8.0, "+x")
    s.slab("filing_cabinet", "filing cabinet", "cabinet", 13.45, 6.0, 13.95, 6.6, 0.75, "-x",
           color=STEEL)

    # kitchen objects
    s.put("red_mug", "mug", "kitchen_counter", -0.6)
    s.put("green_mug", "mug", "kitchen_counter", -0.4)
    s.put("coffee_can", "coffee_can", "kitchen_counter", -0.1)
    s.put("cracker_box", "cracker_box", "kitchen_counter", 0.2)
    s.put("dish_soap", "dish_soap", "kitchen_counter", 0.5)
    s.put("yellow_sponge", "sponge", "kitchen_sink", -0.1)
    s.put("white_bowl", "bowl", "kitchen_sink", 0.13)
    s.put("spatula", "spatula", "stove_counter", -0.5, yaw=math.pi / 2)
    s.put("salt_shaker", "salt_shaker", "stove_counter", -0.2)
    s.put("cereal_box", "cereal_box", "kitchen_island", -0.5)
    s.put("banana", "banana", "kitchen_island", -0.15, yaw=math.pi / 2)
    s.put("red_apple", "apple", "kitchen_island", 0.2)
    s.put("green_pear", "pear", "kitchen_island", 0.4)
    s.put("tuna_can", "tuna_can", "pantry_low", -0.3)
    s.put("chips_can", "chips_can", "pantry_low", 0.1)
    s.put("tomato_soup_can", "tomato_soup_can", "pantry_middle", 0.0)
    s.put("sugar_box", "sugar_box", "pantry_top", -0.25)
    s.put("tea_box", "tea_box", "pantry_top", 0.2)
    # dining room
    s.put("water_bottle", "water_bottle", "dining_table", -0.5)
    s.put("wine_glass", "wine_glass", "dining_table", -0.2)
    s.put("white_plate", "plate", "dining_table", 0.2)
    s.put("folded_napkin", "napkin", "dining_table", 0.5)
    s.put("pitcher", "pitcher", "sideboard", -0.5)
    s.put("lemon", "lemon", "sideboard", 0.3)
    s.put("blue_bowl", "bowl", "china_cabinet_low", -0.2)
    s.put("tumbler", "tumbler", "china_cabinet_middle", 0.0, name="glass tumbler")
    s.put("thermos", "thermos", "china_cabinet_top", 0.25)
    # living room
    s.put("tv_remote", "tv_remote", "sofa", -0.4, d=0.2)
    s.put("game_controller", "game_controller", "sofa", 0.4, d=0.2)
    s.put("orange", "orange", "coffee_table", -0.3)
    s.put("pocket_notebook", "notebook", "coffee_table", 0.25)
    s.put("speaker", "speaker", "tv_stand", -0.6, name="bluetooth speaker")
    s.put("red_book", "book", "bookshelf_low", -0.3)
    s.put("blue_book", "book", "bookshelf_low", -0.1)
    s.put("green_book", "book", "bookshelf_top", 0.2)
    s.put("phone", "phone", "side_table", 0.0)
    # hallway
    s.put("power_bank", "power_bank", "hall_console", -0.2)
    # master bedroom
    s.put("gray_socks", "socks", "bed", 0.5, d=0.2)
    s.put("pill_bottle", "pill_bottle", "nightstand", 0.0)
    s.put("lotion", "lotion", "dresser", -0.3, name="lotion bottle")
    s.put("tissue_box", "tissue_box", "dresser", 0.2)
    # kids' room
    s.put("plush_bear", "plush_toy", "kids_bed", 0.3, d=0.2)
    s.put("red_toy_block", "toy_block", "toy_shelf_low", -0.3)
    s.put("blue_toy_block", "toy_block", "toy_shelf_low", -0.1)
    s.put("rubiks_cube", "rubiks_cube", "toy_shelf_middle", 0.1)
    s.put("yellow_toy_car", "toy_car", "toy_shelf_top", 0.2)
    s.put("tennis_ball", "tennis_ball", "toy_chest", -0.2)
    s.put("green_marker", "marker", "kids_desk", -0.3)
    s.put("pink_pen_cup", "pen_cup", "kids_desk", 0.2)
    # bathroom
    s.put("toothpaste", "toothpaste", "bathroom_counter", -0.45, yaw=math.pi / 2)
    s.put("toothbrush_cup", "toothbrush_cup", "bathroom_counter", -0.15)
    s.put("shampoo", "shampoo", "bathroom_counter", 0.15, name="shampoo bottle")
    s.put("soap_bar", "soap_bar", "bathroom_counter", 0.45)
    s.put("white_towel", "towel", "washing_machine", -0.12)
    s.put("bleach_cleanser", "bleach_cleanser", "washing_machine", 0.14)
    # office
    s.put("black_stapler", "stapler", "desk", -0.5)
    s.put("black_notebook", "notebook", "desk", -0.2)
    s.put("coffee_mug", "mug", "desk", 0.2, name="white coffee mug")
    s.put("yellow_book", "book", "office_shelf_low", 0.2)
    s.put("purple_book", "book", "office_shelf_top", -0.2)
    s.put("spray_bottle", "spray_bottle", "filing_cabinet", 0.0)
    return s


def loft() -> Layout:
    """An open-plan loft: kitchen and living space in one, an office nook, bedroom and bath."""
    s = Layout(
        "loft",
        "An open-plan loft (12 x 8 m): the kitchen, the living room with its dining table "
        "and an office nook share one open space; a bedroom and a bathroom are walled off.",
        robot_start=(8.4, 2.2, math.pi),
        person_start=(4.0, 3.6, 0.0),
    )
    s.room("kitchen", "kitchen", 0, 0, 5, 5)
    s.room("living_room", "living room", 5, 0, 12, 5)
    s.room("bedroom", "bedroom", 0, 5, 5, 8)
    s.room("bathroom", "bathroom", 5, 5, 7.5, 8)
    s.room("office", "office nook", 7.5, 5, 12, 8)
    s.hwall(0, 0, 12)
    s.hwall(8, 0, 12)
    s.vwall(0, 0, 8)
    s.vwall(12, 0, 8)
    s.hwall(5, 0, 7.5, doors=((2.0, 3.2), (5.6, 6.8)))
    s.vwall(5, 5, 8)
    s.vwall(7.5, 5, 8)

    # kitchen
    s.block("fridge", "fridge", 0.05, 0.05, 0.75, 0.75, 1.8)
    s.slab("kitchen_counter", "kitchen counter", "counter", 0.05, 0.8, 0.65, 2.2, 0.90, "+x",
           color=WHITE)
    s.sink("kitchen_sink", "kitchen sink", 0.05, 2.2, 0.65, 2.8, "+x")
    s.slab("prep_counter", "prep counter", "counter", 0.05, 2.8, 0.65, 4.0, 0.90, "+x",
           color=WHITE)
    s.slab("breakfast_bar", "breakfast bar", "counter", 2.3, 1.6, 3.9, 2.4, 0.90, "-y",
           color=WOOD)
    s.shelf_unit("pantry", "pantry shelf", 1.8, 0.05, 3.0, 0.45, "+y", top=1.6, color=WOOD)
    # living room
    s.sofa("sofa", "sectional sofa", 6.0, 0.05, 8.4, 0.95, "+y")
    s.table("coffee_table", "coffee table", "coffee_table", 6.6, 1.85, 7.8, 2.4, 0.45, "+y")
    s.slab("tv_stand", "tv stand", "tv_stand", 11.5, 1.0, 11.95, 2.5, 0.50, "-x",
           color=DARK_WOOD)
    s.block("tv", "television", 11.89, 1.25, 11.95, 2.25, 1.6, color=(0.05, 0.05, 0.05, 1),
            z0=1.0)
    s.shelf_unit("bookshelf", "tall bookshelf", 9.2, 0.05, 10.4, 0.4, "+y")
    s.table("dining_table", "dining table", "table", 9.0, 2.8, 10.2, 3.6, 0.75, "-y")
    # office nook
    s.table("desk", "desk", "desk", 9.0, 7.25, 10.4, 7.95, 0.75, "-y")
    s.shelf_unit("office_shelf", "office shelf", 11.55, 5.6, 11.95, 6.8, "-x")
    # bedroom
    s.bed("bed", "bed", 1.2, 5.95, 2.8, 7.95, "+y", (1.4, 5.95, 2.8, 7.45), "+x")
    s.slab("nightstand", "nightstand", "nightstand", 2.9, 7.45, 3.4, 7.95, 0.55, "-y")
    s.slab("dresser", "dresser", "dresser", 4.45, 6.0, 4.95, 7.2, 0.85, "-x")
    # bathroom
    s.slab("bathroom_counter", "bathroom counter", "bathroom_counter", 5.6, 7.4, 7.0, 7.95,
           0.85, "-y", color=WHITE)
    s.slab("washing_machine", "washing machine", "washing_machine", 6.85, 5.6, 7.45, 6.2, 0.85,
           "-x", color=WHITE)

    # kitchen objects
    s.put("red_mug", "mug", "kitchen_counter", -0.5)
    s.put("black_mug", "mug", "kitchen_counter", -0.3)
    s.put("coffee_can", "coffee_can", "kitchen_counter", 0.0)
    s.put("cracker_box", "cracker_box", "kitchen_counter", 0.35)
    s.put("yellow_sponge", "sponge", "kitchen_sink", -0.12)
    s.put("white_plate", "plate", "kitchen_sink", 0.12)
    s.put("spatula", "spatula", "prep_counter", -0.3)
    s.put("mustard_bottle", "mustard_bottle", "prep_counter", 0.2)
    s.put("cereal_box", "cereal_box", "breakfast_bar", -0.5)
    s.put("white_bowl", "bowl", "breakfast_bar", -0.2)
    s.put("orange", "orange", "breakfast_bar", 0.1)
    s.put("banana", "banana", "breakfast_bar", 0.4, yaw=math.pi / 2)
    s.put("tuna_can", "tuna_can", "pantry_low", -0.3)
    s.put("tomato_soup_can", "tomato_soup_can", "pantry_low", 0.0)
    s.put("gelatin_box", "gelatin_box", "pantry_middle", 0.2)
    s.put("tea_box", "tea_box", "pantry_top", -0.2)
    s.put("chips_can", "chips_can", "pantry_top", 0.2)
    # living room
    s.put("tv_remote", "tv_remote", "sofa", -0.6, d=0.2)
    s.put("game_controller", "game_controller", "sofa", 0.5, d=0.2)
    s.put("rubiks_cube", "rubiks_cube", "coffee_table", -0.3)
    s.put("red_apple", "apple", "coffee_table", 0.2)
    s.put("speaker", "speaker", "tv_stand", -0.4, name="bluetooth speaker")
    s.put("phone", "phone", "tv_stand", 0.3)
    s.put("blue_book", "book", "bookshelf_low", -0.3)
    s.put("red_book", "book", "bookshelf_middle", 0.0)
    s.put("green_book", "book", "bookshelf_top", 0.3)
    s.put("toy_block", "toy_block", "bookshelf_top", -0.1, name="wooden toy block")
    s.put("water_bottle", "water_bottle", "dining_table", -0.3)
    s.put("wine_glass", "wine_glass", "dining_table", 0.0)
    s.put("folded_napkin", "napkin", "dining_table", 0.3)
    # office nook
    s.put("pen_cup", "pen_cup", "desk", -0.4)
    s.put("black_notebook", "notebook", "desk", -0.1)
    s.put("power_bank", "power_bank", "desk", 0.2)
    s.put("black_stapler", "stapler", "desk", 0.45)
    s.put("yellow_book", "book", "office_shelf_low", 0.0)
    s.put("thermos", "thermos", "office_shelf_middle", 0.2)
    # bedroom
    s.put("plush_bear", "plush_toy", "bed", 0.3, d=0.2)
    s.put("glass_tumbler", "tumbler", "nightstand", -0.1)
    s.put("pill_bottle", "pill_bottle", "nightstand", 0.12)
    s.put("lotion", "lotion", "dresser", -0.3, name="lotion bottle")
    s.put("tissue_box", "tissue_box", "dresser", 0.2)
    # bathroom
    s.put("toothpaste", "toothpaste", "bathroom_counter", -0.45, yaw=math.pi / 2)
    s.put("toothbrush_cup", "toothbrush_cup", "bathroom_counter", -0.15)
    s.put("shampoo", "shampoo", "bathroom_counter", 0.15, name="shampoo bottle")
    s.put("soap_bar", "soap_bar", "bathroom_counter", 0.45)
    s.put("white_towel", "towel", "washing_machine", -0.12)
    s.put("spray_bottle", "spray_bottle", "washing_machine", 0.14)
    return s


def cottage() -> Layout:
    """A cottage with a central hallway: living room and bedroom west, kitchen and bath east."""
    s = Layout(
        "cottage",
        "A country cottage (9.4 x 9 m) with a central hallway: a living room with a "
        "fireplace mantel and a bedroom on the west side, a kitchen and a bathroom on the "
        "east side.",
        robot_start=(4.7, 1.0, math.pi / 2),
        person_start=(3.0, 3.4, math.pi),
    )
    s.room("living_room", "living room", 0, 0, 4, 5)
    s.room("bedroom", "bedroom", 0, 5, 4, 9)
    s.room("hallway", "hallway", 4, 0, 5.4, 9)
    s.room("kitchen", "kitchen", 5.4, 0, 9.4, 5)
    s.room("bathroom", "bathroom", 5.4, 5, 9.4, 9)
    s.hwall(0, 0, 9.4)
    s.hwall(9, 0, 9.4)
    s.vwall(0, 0, 9)
    s.vwall(9.4, 0, 9)
    s.vwall(4, 0, 9, doors=((2.0, 3.2), (6.0, 7.2)))
    s.vwall(5.4, 0, 9, doors=((2.0, 3.2), (6.0, 7.2)))
    s.hwall(5, 0, 4)
    s.hwall(5, 5.4, 9.4)

    # living room
    s.sofa("sofa", "sofa", 0.05, 1.4, 0.95, 3.4, "+x", color=(0.55, 0.35, 0.3, 1.0))
    s.table("coffee_table", "coffee table", "coffee_table", 1.85, 1.8, 2.4, 3.0, 0.45, "+x")
    s.slab("mantel", "fireplace mantel", "mantel", 1.2, 4.55, 2.6, 4.95, 1.15, "-y",
           color=(0.6, 0.58, 0.55, 1.0))
    s.shelf_unit("bookshelf", "bookshelf", 2.3, 0.05, 3.5, 0.4, "+y")
    s.slab("side_table", "side table", "side_table", 0.1, 0.3, 0.55, 0.8, 0.55, "+x")
    # bedroom
    s.bed("bed", "bed", 0.05, 6.2, 2.05, 7.8, "-x", (0.45, 6.2, 2.05, 7.5), "-y")
    s.slab("nightstand", "nightstand", "nightstand", 0.05, 7.9, 0.5, 8.4, 0.55, "+x")
    s.block("wardrobe", "wardrobe", 2.6, 8.35, 3.95, 8.95, 2.0, color=DARK_WOOD)
    s.slab("dresser", "dresser", "dresser", 3.45, 5.2, 3.95, 5.8, 0.85, "-x")
    # hallway
    s.slab("hall_console", "hall console", "console", 5.0, 3.6, 5.35, 4.8, 0.80, "-x",
           color=DARK_WOOD)
    # kitchen
    s.slab("kitchen_counter", "kitchen counter", "counter", 8.75, 0.6, 9.35, 2.2, 0.90, "-x",
           color=(0.8, 0.75, 0.6, 1.0))
    s.sink("kitchen_sink", "kitchen sink", 8.75, 2.2, 9.35, 2.8, "-x")
    s.slab("bread_counter", "bread counter", "counter", 8.75, 2.8, 9.35, 3.8, 0.90, "-x",
           color=(0.8, 0.75, 0.6, 1.0))
    s.block("fridge", "fridge", 8.65, 4.2, 9.35, 4.9, 1.8)
    s.table("kitchen_table", "kitchen table", "table", 6.4, 1.4, 7.6, 2.2, 0.75, "-y")
    s.shelf_unit("pantry", "pantry shelf", 5.6, 0.05, 6.8, 0.45, "+y", top=1.6, color=WOOD)
    # bathroom
    s.slab("bathroom_counter", "bathroom counter", "bathroom_counter", 7.6, 8.4, 9.0, 8.95,
           0.85, "-y", color=WHITE)
    s.block("bathtub", "bathtub", 8.6, 5.1, 9.35, 6.8, 0.55)
    s.slab("washing_machine", "washing machine", "washing_machine", 5.45, 5.1, 6.05, 5.7, 0.85,
           "+x", color=WHITE)
    s.shelf_unit("towel_shelf", "towel shelf", 6.4, 8.55, 7.4, 8.95, "-y", color=WHITE)

    # living room
    s.put("tv_remote", "tv_remote", "sofa", -0.5, d=0.2)
    s.put("blue_book", "book", "sofa", 0.4, d=0.2, name="blue novel")
    s.put("white_mug", "mug", "coffee_table", -0.3)
    s.put("pocket_notebook", "notebook", "coffee_table", 0.2)
    s.put("green_book", "book", "bookshelf_low", -0.3)
    s.put("red_book", "book", "bookshelf_low", -0.15)
    s.put("rubiks_cube", "rubiks_cube", "bookshelf_middle", 0.1)
    s.put("yellow_book", "book", "bookshelf_top", 0.3)
    s.put("brown_toy_car", "toy_car", "mantel", -0.4)
    s.put("thermos", "thermos", "mantel", 0.3)
    s.put("phone", "phone", "side_table", 0.0)
    # bedroom
    s.put("plush_bear", "plush_toy", "bed", -0.3, d=0.2)
    s.put("gray_socks", "socks", "bed", 0.2, d=0.2)
    s.put("glass_tumbler", "tumbler", "nightstand", -0.1)
    s.put("pill_bottle", "pill_bottle", "nightstand", 0.12)
    s.put("lotion", "lotion", "dresser", -0.15, name="lotion bottle")
    s.put("tissue_box", "tissue_box", "dresser", 0.12)
    # hallway
    s.put("power_bank", "power_bank", "hall_console", -0.3)
    s.put("tennis_ball", "tennis_ball", "hall_console", 0.3)
    # kitchen
    s.put("red_mug", "mug", "kitchen_counter", -0.5)
    s.put("blue_mug", "mug", "kitchen_counter", -0.3)
    s.put("coffee_can", "coffee_can", "kitchen_counter", 0.0)
    s.put("dish_soap", "dish_soap", "kitchen_counter", 0.4)
    s.put("yellow_sponge", "sponge", "kitchen_sink", -0.12)
    s.put("white_bowl", "bowl", "kitchen_sink", 0.12)
    s.put("cracker_box", "cracker_box", "bread_counter", -0.2)
    s.put("pitcher", "pitcher", "bread_counter", 0.2)
    s.put("red_apple", "apple", "kitchen_table", -0.4)
    s.put("lemon", "lemon", "kitchen_table", -0.15)
    s.put("water_bottle", "water_bottle", "kitchen_table", 0.15)
    s.put("salt_shaker", "salt_shaker", "kitchen_table", 0.4)
    s.put("tuna_can", "tuna_can", "pantry_low", -0.3)
    s.put("chips_can", "chips_can", "pantry_low", 0.1)
    s.put("sugar_box", "sugar_box", "pantry_middle", 0.0)
    s.put("tea_box", "tea_box", "pantry_top", -0.25)
    s.put("cereal_box", "cereal_box", "pantry_top", 0.15)
    # bathroom
    s.put("toothpaste", "toothpaste", "bathroom_counter", -0.45, yaw=math.pi / 2)
    s.put("toothbrush_cup", "toothbrush_cup", "bathroom_counter", -0.15)
    s.put("shampoo", "shampoo", "bathroom_counter", 0.15, name="shampoo bottle")
    s.put("soap_bar", "soap_bar", "bathroom_counter", 0.45)
    s.put("bleach_cleanser", "bleach_cleanser", "washing_machine", 0.0)
    s.put("white_towel", "towel", "towel_shelf_low", -0.2)
    s.put("blue_towel", "towel", "towel_shelf_top", 0.2)
    s.put("scrub_brush", "scrub_brush", "towel_shelf_middle", 0.0, yaw=math.pi / 2)
    return s


def townhouse() -> Layout:
    """A narrow, deep townhouse: rooms one behind the other along a 7 m frontage."""
    s = Layout(
        "townhouse",
        "A narrow townhouse (7 x 14 m): kitchen with dining table at the front, the living "
        "room behind it, then an office and a laundry room, and a bedroom and a bathroom "
        "at the back.",
        robot_start=(3.0, 2.6, math.pi / 2),
        person_start=(2.5, 5.2, 0.0),
    )
    s.room("kitchen", "kitchen", 0, 0, 7, 3.5)
    s.room("living_room", "living room", 0, 3.5, 7, 7)
    s.room("office", "office", 0, 7, 4, 10)
    s.room("laundry", "laundry room", 4, 7, 7, 10)
    s.room("bedroom", "bedroom", 0, 10, 4.2, 14)
    s.room("bathroom", "bathroom", 4.2, 10, 7, 14)
    s.hwall(0, 0, 7)
    s.hwall(14, 0, 7)
    s.vwall(0, 0, 14)
    s.vwall(7, 0, 14)
    s.hwall(3.5, 0, 7, doors=((2.7, 4.3),))
    s.hwall(7, 0, 7, doors=((1.2, 2.4), (5.0, 6.2)))
    s.hwall(10, 0, 7, doors=((1.2, 2.4), (5.0, 6.2)))
    s.vwall(4, 7, 10, doors=((8.0, 9.2),))
    s.vwall(4.2, 10, 14)

    # kitchen
    s.block("fridge", "fridge", 0.05, 0.05, 0.75, 0.75, 1.8)
    s.slab("kitchen_counter", "kitchen counter", "counter", 0.8, 0.05, 2.6, 0.65, 0.90, "+y",
           color=(0.3, 0.3, 0.32, 1.0))
    s.sink("kitchen_sink", "kitchen sink", 2.6, 0.05, 3.2, 0.65, "+y")
    s.slab("coffee_counter", "coffee counter", "counter", 3.2, 0.05, 4.4, 0.65, 0.90, "+y",
           color=(0.3, 0.3, 0.32, 1.0))
    s.table("dining_table", "dining table", "table", 4.9, 1.6, 6.3, 2.4, 0.75, "-y")
    s.shelf_unit("pantry", "pantry shelf", 0.05, 1.8, 0.45, 3.0, "+x", top=1.6, color=WOOD)
    # living room
    s.sofa("sofa", "sofa", 6.05, 4.0, 6.95, 6.0, "-x")
    s.table("coffee_table", "coffee table", "coffee_table", 4.6, 4.4, 5.15, 5.6, 0.45, "+x")
    s.slab("tv_stand", "tv stand", "tv_stand", 0.05, 4.2, 0.5, 5.7, 0.50, "+x",
           color=DARK_WOOD)
    s.block("tv", "television", 0.05, 4.45, 0.11, 5.45, 1.6, color=(0.05, 0.05, 0.05, 1),
            z0=1.0)
    s.shelf_unit("bookshelf", "bookshelf", 0.9, 3.55, 2.1, 3.9, "+y")
    s.slab("side_table", "side table", "side_table", 6.3, 6.3, 6.9, 6.9, 0.55, "-x")
    # office
    s.table("desk", "desk", "desk", 0.05, 7.8, 0.75, 9.2, 0.75, "+x")
    s.shelf_unit("office_shelf", "office shelf", 3.55, 7.1, 3.95, 7.9, "-x")
    # laundry
    s.slab("washing_machine", "washing machine", "washing_machine", 6.35, 7.6, 6.95, 8.2, 0.85,
           "-x", color=WHITE)
    s.slab("dryer", "dryer", "dryer", 6.35, 8.3, 6.95, 8.9, 0.85, "-x", color=WHITE)
    s.shelf_unit("utility_shelf", "utility shelf", 4.05, 7.1, 4.45, 7.9, "+x", color=STEEL)
    # bedroom
    s.bed("bed", "bed", 1.8, 11.95, 3.4, 13.95, "+y", (1.8, 11.95, 3.4, 13.35), "-y")
    s.slab("nightstand", "nightstand", "nightstand", 3.5, 13.4, 4.0, 13.9, 0.55, "-y")
    s.slab("dresser", "dresser", "dresser", 0.05, 11.0, 0.55, 12.3, 0.85, "+x")
    s.block("wardrobe", "wardrobe", 0.05, 13.0, 0.65, 13.95, 2.0, color=DARK_WOOD)
    # bathroom
    s.slab("bathroom_counter", "bathroom counter", "bathroom_counter", 5.0, 13.4, 6.4, 13.95,
           0.85, "-y", color=WHITE)
    s.block("bathtub", "bathtub", 6.25, 10.6, 6.95, 12.2, 0.55)
    s.shelf_unit("towel_shelf", "towel shelf", 4.25, 11.0, 4.65, 12.2, "+x", color=WHITE)

    # kitchen
    s.put("red_mug", "mug", "kitchen_counter", -0.7)
    s.put("blue_mug", "mug", "kitchen_counter", -0.5)
    s.put("cracker_box", "cracker_box", "kitchen_counter", -0.2)
    s.put("mustard_bottle", "mustard_bottle", "kitchen_counter", 0.1)
    s.put("white_bowl", "bowl", "kitchen_counter", 0.4)
    s.put("yellow_sponge", "sponge", "kitchen_sink", -0.12)
    s.put("dish_soap", "dish_soap", "kitchen_sink", 0.12)
    s.put("coffee_can", "coffee_can", "coffee_counter", -0.3)
    s.put("tea_box", "tea_box", "coffee_counter", 0.0)
    s.put("sugar_box", "sugar_box", "coffee_counter", 0.3)
    s.put("water_bottle", "water_bottle", "dining_table", -0.45)
    s.put("wine_glass", "wine_glass", "dining_table", -0.15)
    s.put("white_plate", "plate", "dining_table", 0.15)
    s.put("orange", "orange", "dining_table", 0.45)
    s.put("tuna_can", "tuna_can", "pantry_low", -0.3)
    s.put("chips_can", "chips_can", "pantry_low", 0.1)
    s.put("tomato_soup_can", "tomato_soup_can", "pantry_middle", 0.0)
    s.put("cereal_box", "cereal_box", "pantry_top", -0.2)
    s.put("gelatin_box", "gelatin_box", "pantry_top", 0.25)
    # living room
    s.put("tv_remote", "tv_remote", "sofa", -0.4, d=0.2)
    s.put("game_controller", "game_controller", "sofa", 0.4, d=0.2)
    s.put("rubiks_cube", "rubiks_cube", "coffee_table", -0.3)
    s.put("red_apple", "apple", "coffee_table", 0.2)
    s.put("speaker", "speaker", "tv_stand", -0.4, name="bluetooth speaker")
    s.put("red_book", "book", "bookshelf_low", -0.3)
    s.put("blue_book", "book", "bookshelf_low", -0.15)
    s.put("green_book", "book", "bookshelf_top", 0.2)
    s.put("phone", "phone", "side_table", 0.0)
    # office
    s.put("pen_cup", "pen_cup", "desk", -0.45)
    s.put("black_notebook", "notebook", "desk", -0.15)
    s.put("black_stapler", "stapler", "desk", 0.15)
    s.put("power_bank", "power_bank", "desk", 0.45)
    s.put("yellow_book", "book", "office_shelf_low", 0.1)
    s.put("blue_marker", "marker", "office_shelf_middle", 0.0)
    # laundry
    s.put("bleach_cleanser", "bleach_cleanser", "washing_machine", 0.0)
    s.put("gray_socks", "socks", "dryer", 0.0)
    s.put("spray_bottle", "spray_bottle", "utility_shelf_low", -0.15)
    s.put("scrub_brush", "scrub_brush", "utility_shelf_middle", 0.1)
    s.put("sponge", "sponge", "utility_shelf_top", 0.0, name="green sponge")
    # bedroom
    s.put("plush_bear", "plush_toy", "bed", -0.4, d=0.2)
    s.put("glass_tumbler", "tumbler", "nightstand", -0.1)
    s.put("pill_bottle", "pill_bottle", "nightstand", 0.12)
    s.put("lotion", "lotion", "dresser", -0.3, name="lotion bottle")
    s.put("tissue_box", "tissue_box", "dresser", 0.2)
    # bathroom
    s.put("toothpaste", "toothpaste", "bathroom_counter", -0.45, yaw=math.pi / 2)
    s.put("toothbrush_cup", "toothbrush_cup", "bathroom_counter", -0.15)
    s.put("shampoo", "shampoo", "bathroom_counter", 0.15, name="shampoo bottle")
    s.put("soap_bar", "soap_bar", "bathroom_counter", 0.45)
    s.put("white_towel", "towel", "towel_shelf_low", -0.2)
    s.put("blue_towel", "towel", "towel_shelf_top", 0.2)
    return s


LAYOUTS = {
    "apartment": apartment,
    "family_house": family_house,
    "loft": loft,
    "cottage": cottage,
    "townhouse": townhouse,
}


def build(name: str, write: bool = True) -> list[str]:
    """Generate one scene, write its YAML and return the rule violations."""
    layout = LAYOUTS[name]()
    text = dump_yaml(layout.to_dict())
    path = SCENES_DIR / f"{name}.yaml"
    if write:
        SCENES_DIR.mkdir(parents=True, exist_ok=True)
        path.write_text(text)
    catalog = load_scene(path)
    return check_scene(catalog, load_object_kinds())


def plot(name: str, out_dir: Path) -> Path:
    """Draw the floor plan of a scene: walls, furniture, receptacles, accessible strips,
    objects, the robot's reachable floor and the two start poses."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Rectangle

    from pact_drake.catalog import footprint_half_extents, resting_pose
    from pact_drake.scene_rules import accessible_sides, nav_grid, side_strip

    kinds = load_object_kinds()
    c = load_scene(SCENES_DIR / f"{name}.yaml")
    grid = nav_grid(c)
    X, Y = grid.points()
    fig, ax = plt.subplots(figsize=(12, 9))
    ax.scatter(X[grid.reachable], Y[grid.reachable], s=0.5, c="#d5efe0")

    def rect(center, size, **kw):
        ax.add_patch(Rectangle((center[0] - size[0] / 2, center[1] - size[1] / 2),
                               size[0], size[1], **kw))

    for r in c.rooms:
        ax.text((r.box_min[0] + r.box_max[0]) / 2, r.box_max[1] - 0.35, r.name, ha="center",
                color="gray")
    for w in c.walls:
        rect(w.box.center, w.box.size, color="k")
    for f in c.furniture:
        for b in f.boxes:
            rect(b.center, b.size, fc=f.color[:3], ec="k", lw=0.3, alpha=0.6)
    for rec in c.receptacles:
        rect(rec.center, rec.extent, fill=False, ec="b", ls="--")
        ax.text(rec.center[0], rec.center[1], rec.id, fontsize=5, color="b", ha="center")
        for side in accessible_sides(c, rec, grid=grid):
            q = side_strip(side, 0.9)
            ax.fill(q[:, 0], q[:, 1], alpha=0.07, color="g")
    for o in c.objects:
        p, yaw = resting_pose(c, kinds, o.id)
        hx, hy = footprint_half_extents(kinds[o.kind], yaw)
        rect(p, (2 * hx, 2 * hy), color="r")
    ax.plot(*c.robot_start[:2], "b^", ms=10, label="robot start")
    ax.plot(*c.person_start[:2], "mo", ms=10, label="person start")
    ax.legend(loc="upper right", fontsize=7)
    ax.set_title(f"{name}: {len(c.rooms)} rooms, {len(c.receptacles)} receptacles, "
                 f"{len(c.objects)} objects")
    ax.set_aspect("equal")
    ax.autoscale()
    out_dir.mkdir(parents=True, exist_ok=True)
    path = out_dir / f"{name}.png"
    fig.savefig(path, dpi=90, bbox_inches="tight")
    plt.close(fig)
    return path


def main(argv: list[str]) -> int:
    plot_dir = None
    if "--plot" in argv:
        i = argv.index("--plot")
        plot_dir = Path(argv[i + 1])
        argv = argv[:i] + argv[i + 2:]
    names = argv or list(LAYOUTS)
    bad = 0
    for name in names:
        problems = build(name)
        catalog = load_scene(SCENES_DIR / f"{name}.yaml")
        print(f"{name}: {len(catalog.rooms)} rooms, {len(catalog.receptacles)} receptacles, "
              f"{len(catalog.objects)} objects, {len(problems)} rule violations")
        for p in problems:
            print(f"  - {p}")
        bad += bool(problems)
        if plot_dir is not None:
            print(f"  floor plan: {plot(name, plot_dir)}")
    return 1 if bad else 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
