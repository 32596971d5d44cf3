"""The free part of a receptacle's surface: where an object may be set down.

:class:`SurfaceMap` holds, in the receptacle's surface frame S, the footprints
of the objects resting on it (oriented rectangles for boxes, circles for round
shapes). The person's body is not a footprint: the planning world holds it
(grown by the person clearance), so spots the person's hands or body cover fail
their IK or standoff checks, and the spread-out order goes on to others.
``fits`` tells whether an object of a kind, centred at a world point at a yaw,
keeps ``object_clearance_m`` from all footprints and the edge margin from the
surface's edges. ``edge_band_spots`` are the first spots tried: within
``place_edge_reach_m`` of an accessible edge (cheap, usually enough);
``free_spots`` is the whole-surface search used when those fail: a regular grid
over the surface (several yaws each), kept if the object fits there at one of
them and lies within ``FREE_REACH_M`` of an accessible edge, then a spread-out
subset chosen deterministically (seeded farthest-point order).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from pact_drake.planners.collision import PlanningWorld
from pact_drake.planners.config import PlanningConfig
from pact_drake.planners.grasp_geometry import footprint_radius, free_sides

from pact_drake.catalog import world_to_surface
from pact_drake.world import ObjectKind, Receptacle

FREE_REACH_M = 0.55  # whole-surface spots lie at most this far in from an accessible edge
GRID_STEP_M = 0.05  # spacing of the whole-surface grid


@dataclass(frozen=True)
class Footprint:
    """An obstacle on the surface, in S: a rectangle (half sizes, yaw) or a circle."""

    centre: np.ndarray  # (u, v)
    half: tuple[float, float] | None  # rectangle half sizes, None for a circle
    yaw: float
    radius: float  # circle radius (rectangles: circumscribed)


def _half_sizes(kind: ObjectKind) -> tuple[float, float] | None:
    return (kind.size[0] / 2, kind.size[1] / 2) if kind.shape == "box" else None


def _rect_axes(yaw: float) -> np.ndarray:
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([[c, s], [-s, c]])


def _separated(a: Footprint, b: Footprint, gap: float) -> bool:
    """True if ``a`` and ``b`` are at least ``gap`` apart (separating axes for rectangles)."""
    d = b.centre - a.centre
    dist = float(np.hypot(*d))
    if dist >= a.radius + b.radius + gap:
        return True
    if a.half is None and b.half is None:
        return dist >= a.radius + b.radius + gap
    if a.half is None or b.half is None:
        rect, circ = (a, b) if a.half is not None else (b, a)
        local = _rect_axes(rect.yaw) @ (circ.centre - rect.centre)
        outside = np.maximum(np.abs(local) - np.asarray(rect.half), 0.0)
        return float(np.hypot(*outside)) >= circ.radius + gap
    axes = np.vstack([_rect_axes(a.yaw), _rect_axes(b.yaw)])
    for axis in axes:
        ra = sum(h * abs(float(axis @ ax)) for h, ax in zip(a.half, _rect_axes(a.yaw), strict=True))
        rb = sum(h * abs(float(axis @ ax)) for h, ax in zip(b.half, _rect_axes(b.yaw), strict=True))
        if abs(float(axis @ d)) >= ra + rb + gap:
            return True
    return False


class SurfaceMap:
    """Obstacles on ``rec``'s surface for placing an object of ``kind`` (``exclude``: its id)."""

    def __init__(
        self,
        world: PlanningWorld,
        config: PlanningConfig,
        rec: Receptacle,
        kind: ObjectKind,
        exclude: str,
        keep_away: tuple[tuple[np.ndarray, float], ...] = (),
    ) -> None:
        self.world, self.config, self.rec, self.kind = world, config, rec, kind
        self.radius = footprint_radius(kind)
        # ``keep_away``: circles (world xy, radius) kept clear as if objects stood there.
        self.obstacles: list[Footprint] = [
            Footprint(np.array(world_to_surface(rec, (float(xy[0]), float(xy[1])))), None, 0.0,
                      float(r))
            for xy, r in keep_away
        ]
        for o in world.catalog.objects:
            if o.id == exclude:
                continue
            X = world.object_pose(o.id)
            p = X.translation()
            u, v = world_to_surface(rec, (p[0], p[1]))
            other = world.kinds[o.kind]
            near = abs(p[2] - rec.center[2]) < 0.5
            if not (near and abs(u) < rec.extent[0] and abs(v) < rec.extent[1]):
                continue
            R = X.rotation().matrix()
            yaw = math.atan2(R[1, 0], R[0, 0]) - rec.yaw
            self.obstacles.append(
                Footprint(np.array([u, v]), _half_sizes(other), yaw, footprint_radius(other))
            )

    def to_surface(self, p_W: np.ndarray) -> np.ndarray:
        return np.array(world_to_surface(self.rec, (float(p_W[0]), float(p_W[1]))))

    def to_world(self, uv: np.ndarray) -> np.ndarray:
        c, s = math.cos(self.rec.yaw), math.sin(self.rec.yaw)
        d = np.array([c * uv[0] - s * uv[1], s * uv[0] + c * uv[1]])
        xy = np.array(self.rec.center[:2]) + d
        z = self.rec.center[2] + self.kind.size[2] / 2 + self.config.place_drop_m
        return np.array([xy[0], xy[1], z])

    def fits(self, p_W: np.ndarray, yaw_W: float) -> bool:
        """The object centred at ``p_W`` (xy) with yaw ``yaw_W`` lies on the surface,
        ``place_edge_margin_m`` in from its edges, clear of every obstacle."""
        uv = self.to_surface(p_W)
        me = Footprint(uv, _half_sizes(self.kind), yaw_W - self.rec.yaw, self.radius)
        margin = self.config.place_edge_margin_m
        if me.half is None:
            reach = np.array([me.radius, me.radius])
        else:
            reach = np.abs(_rect_axes(me.yaw).T) @ np.asarray(me.half)
        if np.any(np.abs(uv) + reach + margin > np.asarray(self.rec.extent) / 2):
            return False
        gap = self.config.object_clearance_m
        return all(_separated(me, ob, gap) for ob in self.obstacles)

    def _edge_depth(self, uv: np.ndarray) -> float:
        """Distance in from the nearest accessible edge (all four without any)."""
        sides = free_sides(self.world.catalog, self.rec)
        names = [sd.name for sd in sides] if sides else ["+x", "-x", "+y", "-y"]
        half = np.asarray(self.rec.extent) / 2
        depths = []
        for name in names:
            axis = 0 if name[1] == "x" else 1
            sign = 1.0 if name[0] == "+" else -1.0
            depths.append(float(half[axis] - sign * uv[axis]))
        return min(depths)

    def free_spots(
        self, rng: np.random.Generator, count: int
    ) -> list[tuple[np.ndarray, list[float]]]:
        """Up to ``count`` spread-out free spots over the whole surface: (p_W, fitting yaws).

        Yaws tried: the receptacle's axes (0, 90, 180, 270 degrees) and 45-degree turns;
        round objects fit at any yaw. The first spot is drawn from ``rng`` among the
        free spots nearest an accessible edge, then each next one is the free spot
        farthest from those already chosen (deterministic given the rng).
        """
        if self.rec.clearance is not None and self.rec.clearance < self.kind.size[2] + 0.03:
            return []
        half = np.asarray(self.rec.extent) / 2
        us = np.arange(-half[0], half[0] + 1e-9, GRID_STEP_M)
        vs = np.arange(-half[1], half[1] + 1e-9, GRID_STEP_M)
        yaws = [self.rec.yaw + k * math.pi / 4 for k in range(8)]
        if self.kind.shape != "box":
            yaws = yaws[:1]
        free: list[tuple[np.ndarray, list[float], float]] = []
        for u in us:
            for v in vs:
                uv = np.array([u, v])
                depth = self._edge_depth(uv)
                if depth > FREE_REACH_M:
                    continue
                p = self.to_world(uv)
                ok = [y for y in yaws if self.fits(p, y)]
                if ok:
                    free.append((p, ok if self.kind.shape == "box" else [], depth))
        if not free:
            return []
        pts = np.array([p[:2] for p, _, _ in free])
        depths = np.array([d for _, _, d in free])
        near = np.flatnonzero(depths <= depths.min() + 0.1)
        chosen = [int(near[int(rng.integers(len(near)))])]
        dist = np.linalg.norm(pts - pts[chosen[0]], axis=1)
        while len(chosen) < min(count, len(free)):
            k = int(np.argmax(dist))
            if dist[k] <= 1e-9:
                break
            chosen.append(k)
            dist = np.minimum(dist, np.linalg.norm(pts - pts[k], axis=1))
        return [(free[k][0], free[k][1]) for k in chosen]


def edge_band_spots(
    world: PlanningWorld,
    config: PlanningConfig,
    rec: Receptacle,
    kind: ObjectKind,
    exclude: str,
    count: int,
    rng: np.random.Generator,
    keep_away: tuple[tuple[np.ndarray, float], ...] = (),
) -> list[np.ndarray]:
    """Up to ``count`` object centre positions (W) on the free part of ``rec``'s surface
    within ``place_edge_reach_m`` of an accessible edge, clear of the other objects'
    circumscribed circles (any yaw fits) and of the ``keep_away`` circles (world xy,
    radius): the first, cheap spots a placement tries."""
    radius = footprint_radius(kind)
    margin = radius + config.place_edge_margin_m
    hx, hy = rec.extent[0] / 2 - margin, rec.extent[1] / 2 - margin
    if hx < 0 or hy < 0:
        return []
    if rec.clearance is not None and rec.clearance < kind.size[2] + 0.03:
        return []
    others = [(np.asarray(xy, float)[:2], float(r)) for xy, r in keep_away]
    for o in world.catalog.objects:
        if o.id == exclude:
            continue
        p = world.object_pose(o.id).translation()
        ok = world.kinds[o.kind]
        r_other = 0.5 * math.hypot(ok.size[0], ok.size[1])
        u, v = world_to_surface(rec, (p[0], p[1]))
        if abs(p[2] - rec.center[2]) < 0.5 and abs(u) < rec.extent[0] and abs(v) < rec.extent[1]:
            others.append((np.array(p[:2]), r_other))
    c, s = math.cos(rec.yaw), math.sin(rec.yaw)
    z = rec.center[2] + kind.size[2] / 2 + config.place_drop_m
    out = []
    for u, v in _band_candidates(world, config, rec, hx, hy, margin, count * 4, rng):
        xy = np.array(rec.center[:2]) + np.array([c * u - s * v, s * u + c * v])
        if all(
            np.linalg.norm(xy - p) > r + radius + config.object_clearance_m for p, r in others
        ):
            out.append(np.array([xy[0], xy[1], z]))
        if len(out) >= count:
            break
    return out


def _band_candidates(
    world: PlanningWorld, config: PlanningConfig, rec: Receptacle, hx: float, hy: float,
    margin: float, count: int, rng: np.random.Generator,
) -> list[tuple[float, float]]:
    """Surface-frame (u, v) spots within ``place_edge_reach_m`` of an accessible edge.

    For each accessible side (scene_rules.accessible_sides; all four when
    the receptacle has none) the spots lie in the band between the edge
    margin and the reach depth: first the band's middle in line with the
    side's centre, then random spots in the bands (from ``rng``), then a
    regular grid over the bands.
    """
    half = (rec.extent[0] / 2, rec.extent[1] / 2)
    lim = (hx, hy)
    sides = free_sides(world.catalog, rec) or None
    names = [sd.name for sd in sides] if sides else ["+x", "-x", "+y", "-y"]
    bands = []
    for name in names:
        axis = 0 if name[1] == "x" else 1
        sign = 1.0 if name[0] == "+" else -1.0
        inner = half[axis] - margin  # nearest the edge the object may be
        outer = max(-lim[axis], half[axis] - config.place_edge_reach_m)
        bands.append((axis, sign, min(outer, inner), inner, lim[1 - axis]))

    def spot(axis: int, sign: float, depth: float, along: float) -> tuple[float, float]:
        uv = [0.0, 0.0]
        uv[axis] = sign * depth
        uv[1 - axis] = along
        return float(uv[0]), float(uv[1])

    spots = [spot(axis, sign, 0.5 * (lo + hi), 0.0) for axis, sign, lo, hi, _ in bands]
    for _ in range(count):
        axis, sign, lo, hi, along_lim = bands[int(rng.integers(len(bands)))]
        spots.append(spot(axis, sign, rng.uniform(lo, hi), rng.uniform(-along_lim, along_lim)))
    # A regular grid over the bands last: finds the gaps on a crowded surface.
    for axis, sign, lo, hi, along_lim in bands:
        for depth in np.linspace(hi, lo, 5):
            for along in np.linspace(-along_lim, along_lim, 9):
                spots.append(spot(axis, sign, float(depth), float(along)))
    return spots
