"""Base-only collision checks answered without Drake where the answer is certain.

While only the base moves (x, y, yaw; the arm, torso and held object fixed), the
robot's geometry is rigid in the base frame: measured once in the posture with the
base at the origin, every robot part lies inside a disc (its floor-plane shadow's
bound) at a fixed offset, and the whole robot inside a disc of radius ``R``. Every
other geometry's shadow lies inside a rounded rectangle (exact for upright boxes and
cylinders and for spheres; a bounding one otherwise). Two verdicts need no checker:

* **clear**: the whole robot's disc clears every shadow by more than the collision
  padding, or else each part's disc clears every shadow whose height range comes
  within the padding of the part's. Then no robot geometry is within the padding of
  any other geometry: the checker's answer is the posture's own self-collision
  status, which the first such query asks it.
* **hit**: an upright prism of the robot (the base cylinder; a disc inscribed in an
  upright box) comes closer than the padding to an upright prism of the scene (walls,
  furniture, upright objects) whose height range overlaps its own: the 3-D distance of
  two upright prisms whose heights overlap is the distance of their footprints, so the
  checker reports that pair in collision.

Elsewhere the checker answers. The answers are the checker's own, so plans, check
counts and records do not change; only fewer configurations reach Drake.
:func:`build_guard` reads the shapes from a SceneGraphCollisionChecker's context;
:func:`guarded_validity` puts a guard in front of the checker.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from pact_drake.planners.planar_tiles import Rows, TiledTests, rows_of
from pydrake.geometry import Box, Capsule, Cylinder, Ellipsoid, Role, Shape, Sphere
from pydrake.math import RigidTransform

SAFETY_M = 1e-4  # clearance beyond the padding before the checker is skipped


@dataclass(frozen=True)
class RoundedRects:
    """Rectangles in the floor plane (centre, half sizes, yaw) grown by a radius each."""

    center: np.ndarray  # (n, 2)
    half: np.ndarray  # (n, 2)
    cos: np.ndarray  # (n,)
    sin: np.ndarray  # (n,)
    radius: np.ndarray  # (n,)

    @classmethod
    def of(cls, rows: list[tuple[np.ndarray, np.ndarray, float, float]]) -> RoundedRects:
        center = np.array([r[0] for r in rows], float).reshape(-1, 2)
        half = np.array([r[1] for r in rows], float).reshape(-1, 2)
        yaw = np.array([r[2] for r in rows], float)
        return cls(center, half, np.cos(yaw), np.sin(yaw), np.array([r[3] for r in rows], float))

    def distance(self, points: np.ndarray) -> np.ndarray:
        """Distance (m) from each row of ``points`` (m, 2) to the nearest shape (negative
        inside one; +inf when there are none)."""
        p = np.asarray(points, float).reshape(-1, 2)
        if len(self.center) == 0:
            return np.full(len(p), np.inf)
        return np.min(self.distance_each(p[:, None, :]), axis=1)

    def distance_each(self, points: np.ndarray) -> np.ndarray:
        """Distance (m) from ``points[:, j]`` to shape ``j`` ((m, n, 2) -> (m, n); an
        (m, 1, 2) array measures each point to every shape)."""
        dx = points[..., 0] - self.center[:, 0]
        dy = points[..., 1] - self.center[:, 1]
        lx = np.abs(dx * self.cos + dy * self.sin) - self.half[:, 0]
        ly = np.abs(dy * self.cos - dx * self.sin) - self.half[:, 1]
        outside = np.hypot(np.maximum(lx, 0.0), np.maximum(ly, 0.0))
        return outside + np.minimum(np.maximum(lx, ly), 0.0) - self.radius

    def farthest_from_origin(self) -> float:
        """The largest distance of any point of the shapes from the origin (0 if none)."""
        if len(self.center) == 0:
            return 0.0
        out = 0.0
        hx, hy = self.half[:, 0], self.half[:, 1]
        for sx in (-1.0, 1.0):
            for sy in (-1.0, 1.0):
                x = self.center[:, 0] + sx * hx * self.cos - sy * hy * self.sin
                y = self.center[:, 1] + sx * hx * self.sin + sy * hy * self.cos
                out = max(out, float(np.max(np.hypot(x, y) + self.radius)))
        return out


@dataclass(frozen=True)
class Shadow:
    """A geometry's floor-plane bound (one rounded rectangle) and its height range;
    ``prism``: the shape is an upright prism over that footprint (every horizontal
    cross-section inside its height range is the footprint itself)."""

    rect: tuple[np.ndarray, np.ndarray, float, float]  # centre, half sizes, yaw, radius
    z_lo: float
    z_hi: float
    prism: bool = False


def shadow(shape: Shape, X_WG: RigidTransform) -> Shadow | None:
    """The floor-plane bound and height range of ``shape`` at ``X_WG``; None for a shape
    kind this module does not bound (a mesh: the caller then checks everything)."""
    R = X_WG.rotation().matrix()
    c = X_WG.translation()
    if isinstance(shape, Box):
        h = np.array([shape.width(), shape.depth(), shape.height()]) / 2
        if abs(abs(R[2, 2]) - 1.0) < 1e-9:  # upright: exact footprint
            yaw = math.atan2(R[1, 0], R[0, 0])
            return Shadow((c[:2].copy(), h[:2].copy(), yaw, 0.0), c[2] - h[2], c[2] + h[2],
                          prism=True)
        extent = np.abs(R) @ h  # the world-aligned bounding box
        return Shadow((c[:2].copy(), extent[:2], 0.0, 0.0), c[2] - extent[2], c[2] + extent[2])
    if isinstance(shape, Sphere):
        r = shape.radius()
        return Shadow((c[:2].copy(), np.zeros(2), 0.0, r), c[2] - r, c[2] + r)
    if isinstance(shape, Cylinder | Capsule):
        r, half_length = shape.radius(), shape.length() / 2
        axis = R[:, 2]
        if isinstance(shape, Capsule):
            z_half = half_length * abs(axis[2]) + r
        else:
            z_half = half_length * abs(axis[2]) + r * math.sqrt(max(0.0, 1.0 - axis[2] ** 2))
        # Inside the capsule of the axis segment and r: its shadow is the segment's
        # shadow grown by r.
        span = half_length * axis[:2]
        yaw = math.atan2(span[1], span[0]) if np.hypot(*span) > 1e-12 else 0.0
        half = np.array([float(np.hypot(*span)), 0.0])
        upright = isinstance(shape, Cylinder) and abs(abs(axis[2]) - 1.0) < 1e-9
        return Shadow((c[:2].copy(), half, yaw, r), c[2] - z_half, c[2] + z_half,
                      prism=upright)
    if isinstance(shape, Ellipsoid):
        r = max(shape.a(), shape.b(), shape.c())
        return Shadow((c[:2].copy(), np.zeros(2), 0.0, r), c[2] - r, c[2] + r)
    return None


def _part_pairs(robot: list[Shadow], others: list[Shadow], padding: float
                ) -> tuple[RoundedRects, np.ndarray]:
    """Each robot part's disc (about its shadow's centre, in the base frame) paired with
    the shadows whose heights come within the padding of its own: the shadow grown by
    the part's radius, and the part's centre, part after part (shadows in order)."""
    def arrays(shadows: list[Shadow]) -> tuple[np.ndarray, ...]:
        return (np.array([s.rect[0] for s in shadows], float).reshape(-1, 2),
                np.array([s.rect[1] for s in shadows], float).reshape(-1, 2),
                np.array([s.rect[2] for s in shadows], float),
                np.array([s.rect[3] for s in shadows], float),
                np.array([s.z_lo for s in shadows], float),
                np.array([s.z_hi for s in shadows], float))

    p_centre, p_half, _, p_radius, p_lo, p_hi = arrays(robot)
    o_centre, o_half, o_yaw, o_radius, o_lo, o_hi = arrays(others)
    reach = np.hypot(p_half[:, 0], p_half[:, 1]) + p_radius
    near = ((o_hi[None, :] >= (p_lo - padding - SAFETY_M)[:, None])
            & (o_lo[None, :] <= (p_hi + padding + SAFETY_M)[:, None]))
    part, other = np.nonzero(near)
    yaw = o_yaw[other]
    pairs = RoundedRects(o_centre[other], o_half[other], np.cos(yaw), np.sin(yaw),
                         o_radius[other] + reach[part])
    return pairs, p_centre[part]


class PlanarGuard:
    """The clear and hit verdicts of base-only queries (see the module docstring).

    ``robot``: shadows of the robot's geometries in the posture with the base at the
    origin; ``others``: every other geometry's shadow; ``padding``: the checker's
    largest padding. ``cores``: upright robot prisms that may prove a hit, each with
    the scene's shadows it is checked against (not filtered against it); ``hit_padding``:
    the checker's least padding between those.
    """

    def __init__(self, robot: list[Shadow], others: list[Shadow], padding: float,
                 cores: list[tuple[Shadow, list[Shadow]]] = (), hit_padding: float = 0.0
                 ) -> None:
        self.radius = RoundedRects.of([s.rect for s in robot]).farthest_from_origin()
        z_lo = min((s.z_lo for s in robot), default=0.0) - padding - SAFETY_M
        z_hi = max((s.z_hi for s in robot), default=0.0) + padding + SAFETY_M
        near = [s.rect for s in others if s.z_hi >= z_lo and s.z_lo <= z_hi]
        self.obstacles = RoundedRects.of(near)
        self.needed = self.radius + padding + SAFETY_M
        self.self_free: bool | None = None  # the posture's answer, once asked
        # Each core as a disc inscribed in its footprint (centre in the base frame,
        # radius), with the scene's prisms whose height range overlaps its own.
        self.cores: list[tuple[np.ndarray, float, RoundedRects]] = []
        for core, candidates in cores:
            if not core.prism:
                continue
            centre, half, _yaw, r = core.rect
            inner = float(np.min(half)) + r
            prisms = [s.rect for s in candidates if s.prism
                      and min(s.z_hi, core.z_hi) - max(s.z_lo, core.z_lo) > SAFETY_M]
            if prisms and inner > 0.0:
                self.cores.append((np.asarray(centre, float), inner, RoundedRects.of(prisms)))
        self.hit_below = hit_padding - SAFETY_M
        self.pairs, self.pair_centres = _part_pairs(robot, others, padding)
        self.part_needed = padding + SAFETY_M
        self.tiles = TiledTests(self._rows(), self._extent(), len(self.pair_centres) > 0)

    def _rows(self) -> Rows:
        """The three tests as rows (planners.planar_tiles)."""
        above = math.inf
        rows = [rows_of(self.obstacles, 0.0, 0.0, 0.0, np.nextafter(self.needed, above), 0)]
        rows += [rows_of(prisms, centre[0], centre[1], inner, self.hit_below, 1)
                 for centre, inner, prisms in self.cores]
        rows.append(rows_of(self.pairs, self.pair_centres[:, 0], self.pair_centres[:, 1], 0.0,
                            np.nextafter(self.part_needed, above), 2))
        return Rows.concat(rows)

    def _extent(self) -> tuple[np.ndarray, np.ndarray]:
        """The floor tiled for the verdicts: the scene's shadows and a margin."""
        o = self.obstacles
        if len(o.center) == 0:
            return np.zeros(2), np.zeros(2)
        reach = (np.hypot(o.half[:, 0], o.half[:, 1]) + o.radius)[:, None]
        margin = self.needed + 1.0
        return (np.min(o.center - reach, axis=0) - margin,
                np.max(o.center + reach, axis=0) + margin)

    def verdicts(self, xy: np.ndarray, yaw: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(clear, hit) for each base pose (rows of ``xy`` (m, 2), ``yaw`` (m,)).

        Clear: the whole robot's disc clears everything, or else each part's disc
        clears every shadow at its height. Hit: a core is within the padding of a
        scene prism at its height. Measured per floor tile against the rows that can
        decide it (planners.planar_tiles); the same as ``measure_all``."""
        xy = np.asarray(xy, float).reshape(-1, 2)
        return self.tiles.verdicts(xy, np.asarray(yaw, float).reshape(-1))

    def measure_all(self, xy: np.ndarray, yaw: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``verdicts`` with every shape measured, test after test."""
        xy = np.asarray(xy, float).reshape(-1, 2)
        yaw = np.asarray(yaw, float).reshape(-1)
        clear = self.obstacles.distance(xy) > self.needed
        hit = np.zeros(len(xy), bool)
        if clear.all():
            return clear, hit
        open_ = np.flatnonzero(~clear)
        c, s = np.cos(yaw[open_])[:, None], np.sin(yaw[open_])[:, None]
        found = np.zeros(len(open_), bool)
        for centre, inner, prisms in self.cores:
            at = xy[open_] + np.column_stack([c[:, 0] * centre[0] - s[:, 0] * centre[1],
                                              s[:, 0] * centre[0] + c[:, 0] * centre[1]])
            found |= prisms.distance(at) - inner < self.hit_below
        hit[open_] = found
        rest = open_[~found]
        if len(rest) and len(self.pair_centres):
            c, s = np.cos(yaw[rest])[:, None], np.sin(yaw[rest])[:, None]
            px, py = self.pair_centres[:, 0], self.pair_centres[:, 1]
            at = np.stack([xy[rest, 0:1] + c * px - s * py, xy[rest, 1:2] + s * px + c * py],
                          axis=-1)
            clear[rest] = np.min(self.pairs.distance_each(at), axis=1) > self.part_needed
        return clear, hit


@dataclass
class SceneShadows:
    """The scene's shadows at one geometry version, and per robot prism the scene
    prisms SceneGraph does not filter against it (filled as they are asked for)."""

    version: int = -1
    shadows: list[tuple[object, Shadow]] | None = None
    unfiltered: dict = field(default_factory=dict)


def build_guard(plant, checker, model_context, version: int, padding: float,
                cache: SceneShadows, far_m: float) -> PlanarGuard | None:
    """A PlanarGuard from a SceneGraphCollisionChecker's model context, whose robot
    positions put the base at the origin in the posture; None if a shape has no
    bound (then the checker answers everything). Shapes farther than ``far_m`` from
    the origin (parked placeholders) are left out; ``cache`` keeps the scene's
    shadows while ``version`` (the world's count of shape changes) stays."""
    if cache.version != version:
        cache.version, cache.shadows, cache.unfiltered = version, None, {}
    plant_context = model_context.plant_context()
    inspector = model_context.GetQueryObject().inspector()
    robot: list[tuple[object, object, Shadow]] = []  # (geometry, body, shadow)
    scene: list[tuple[object, Shadow]] = []
    want_scene = cache.shadows is None
    for gid in inspector.GetAllGeometryIds(Role.kProximity):
        body = plant.GetBodyFromFrameId(inspector.GetFrameId(gid))
        mine = checker.IsPartOfRobot(body)
        if not (mine or want_scene):
            continue
        # The body's pose times the geometry's pose on it, both from the context (for
        # anchored shapes QueryObject.GetPoseInWorld keeps the pose from before a
        # ChangeShape).
        X_WG = plant.EvalBodyPoseInWorld(plant_context, body).multiply(
            inspector.GetPoseInFrame(gid))
        if np.linalg.norm(X_WG.translation()) > far_m:
            # The planning world's placeholders: the empty held slot 1 km off the hand,
            # parked shapes 1.7 km from the scene; more than 0.7 km from each other
            # and from everything else.
            continue
        bound = shadow(inspector.GetShape(gid), X_WG)
        if bound is None:
            return None
        if mine:
            robot.append((gid, body, bound))
        else:
            scene.append((gid, bound))
    if want_scene:
        cache.shadows = scene
    scene = cache.shadows
    # Cores: upright robot prisms of bodies the checker does not filter against the
    # world body (where the scene is anchored), each against the scene prisms
    # SceneGraph does not filter against it.
    world = plant.world_body()
    pad = np.asarray(checker.GetPaddingMatrix())
    cores, hit_padding = [], np.inf
    for gid, body, bound in robot:
        if not bound.prism or checker.IsCollisionFilteredBetween(body, world):
            continue
        if gid not in cache.unfiltered:
            cache.unfiltered[gid] = [b for g, b in scene
                                     if b.prism and not inspector.CollisionFiltered(gid, g)]
        cores.append((bound, cache.unfiltered[gid]))
        hit_padding = min(hit_padding, float(pad[int(body.index()), int(world.index())]))
    return PlanarGuard([b for _, _, b in robot], [b for _, b in scene], padding, cores,
                       hit_padding if cores else 0.0)


class GuardCache:
    """The guards of the last few postures asked for (``size``), while the geometry and
    the padding stay: a base motion that raises the torso asks for two."""

    def __init__(self, size: int = 3) -> None:
        self.size = size
        self._guards: dict[tuple, PlanarGuard | None] = {}  # the most recent last

    def get(self, posture: np.ndarray, version: int, padding: bytes,
            build: Callable[[np.ndarray], PlanarGuard | None]) -> PlanarGuard | None:
        """The guard of ``posture`` at geometry ``version`` and padding (the padding
        matrix's bytes), built if it is not kept."""
        key = (posture.tobytes(), version, padding)
        if self._guards and key == next(reversed(self._guards)):
            return self._guards[key]
        if key in self._guards:
            self._guards[key] = self._guards.pop(key)
        else:
            self._guards = {k: g for k, g in self._guards.items()
                            if k[1:] == key[1:]}  # other geometry or padding: stale
            while len(self._guards) >= self.size:
                self._guards.pop(next(iter(self._guards)))
            self._guards[key] = build(posture)
        return self._guards[key]


def guarded_validity(posture: np.ndarray, indices: np.ndarray, base_q: np.ndarray,
                     guard: Callable[[], PlanarGuard | None],
                     ask: Callable[..., np.ndarray],
                     skipped: Callable[[int], None]) -> Callable[[np.ndarray], bool]:
    """A validity function of the base joints ``indices`` (``base_q``: the Fetch's
    x, y, yaw entries), the rest held at ``posture``: the guard's verdicts where it
    has one, ``ask(Q)`` (the checker, on full Fetch configurations) elsewhere. The
    first clear query is asked too: its answer is the posture's own. ``skipped(n)``
    counts the queries the checker did not see. It has a ``batch`` attribute, and an
    ``all_free`` one: ``np.all`` of a batch, False at once where the guard sees a
    collision, else ``ask(Q, True)`` (which may stop at its first collision)."""
    xy = [int(np.flatnonzero(indices == k)[0]) for k in base_q[:2]]
    yaw = int(np.flatnonzero(indices == base_q[2])[0])

    def ask_rows(rows: np.ndarray, first_collision_ends: bool = False) -> np.ndarray:
        Q = np.tile(posture, (len(rows), 1))
        Q[:, indices] = rows
        return ask(Q, first_collision_ends)

    def batch(X: np.ndarray) -> np.ndarray:
        X = np.atleast_2d(np.asarray(X, float))
        g = guard()
        out = np.zeros(len(X), bool)
        probe = None  # a clear query the checker answers: the posture's own answer
        if g is None:
            clear = hit = np.zeros(len(X), bool)
        else:
            clear, hit = g.verdicts(X[:, xy], X[:, yaw])
            if g.self_free is None and clear.any():
                probe = int(np.flatnonzero(clear)[0])
                clear[probe] = False
        asked = ~(clear | hit)
        if asked.any():
            out[asked] = ask_rows(X[asked])
        if probe is not None:
            g.self_free = bool(out[probe])
        if clear.any():
            out[clear] = g.self_free
        skipped(int(np.count_nonzero(~asked)))
        return out

    def all_free(X: np.ndarray) -> bool:
        X = np.atleast_2d(np.asarray(X, float))
        g = guard()
        if g is None or g.self_free is None:  # nothing known yet: the plain batch
            return bool(np.all(batch(X)))
        clear, hit = g.verdicts(X[:, xy], X[:, yaw])
        n_clear = int(np.count_nonzero(clear))
        if hit.any() or (n_clear and not g.self_free):
            skipped(len(X))
            return False
        skipped(n_clear)
        if n_clear == len(X):
            return True
        return bool(np.all(ask_rows(X[~clear], True)))

    def valid(x: np.ndarray) -> bool:
        return bool(batch(np.asarray(x, float)[None, :])[0])

    valid.batch = batch  # type: ignore[attr-defined]
    valid.all_free = all_free  # type: ignore[attr-defined]
    return valid
