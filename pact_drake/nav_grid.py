"""A 2-D navigation grid over a scene's floor plan, with A* and line-of-sight smoothing.

Pure numpy (no Drake). The obstacles are the footprints of the scene's walls and
furniture boxes (each a rectangle in the floor plane, yawed about z); a cell is free
when a disc of ``radius`` centred on it touches none of them. :meth:`NavGrid.plan`
finds a path between two points for that disc: A* over the 8-connected free cells
(octile heuristic, deterministic tie-breaking), then a greedy line-of-sight shortcut
whose every segment is checked against the exact box footprints.

Used by the simulated person's walk clips (:mod:`human.motion`); nothing in it is
specific to a person, so the robot's base could plan on it with its own radius.
"""

from __future__ import annotations

import heapq
import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import numpy as np

from pact_drake.world import Box, SceneCatalog

Point = tuple[float, float]
_SQRT2 = math.sqrt(2.0)
_STEPS = ((1, 0, 1.0), (-1, 0, 1.0), (0, 1, 1.0), (0, -1, 1.0),
          (1, 1, _SQRT2), (1, -1, _SQRT2), (-1, 1, _SQRT2), (-1, -1, _SQRT2))
_BLOCK = 24  # cells per side of the blocks a grid is rasterised in


def scene_boxes(catalog: SceneCatalog, max_height: float = 2.0,
                min_height: float = 0.02) -> list[Box]:
    """The walls' and furniture's boxes that a walking person can hit: those whose
    bottom is below ``max_height`` and whose top is above ``min_height`` (m)."""
    boxes = [w.box for w in catalog.walls]
    boxes += [b for f in catalog.furniture for b in f.boxes]
    return [b for b in boxes if b.center[2] - b.size[2] / 2 < max_height
            and b.center[2] + b.size[2] / 2 > min_height]


class Footprints:
    """Rectangles in the floor plane (box footprints) and exact distances to them."""

    def __init__(self, boxes: Iterable[Box]) -> None:
        boxes = list(boxes)
        self.center = np.array([b.center[:2] for b in boxes], float).reshape(-1, 2)
        self.half = np.array([(b.size[0] / 2, b.size[1] / 2) for b in boxes], float).reshape(-1, 2)
        yaw = np.array([b.yaw for b in boxes], float)
        self.cos, self.sin = np.cos(yaw), np.sin(yaw)

    def distance(self, points: np.ndarray, within: float | None = None) -> np.ndarray:
        """Distance (m) from each of ``points`` (N x 2) to the nearest rectangle (0 inside);
        +inf when there are none. With ``within``, only rectangles that may come that
        close to the points' bounding box count (farther ones read as +inf)."""
        p = np.asarray(points, float).reshape(-1, 2)
        center, half, cos, sin = self.center, self.half, self.cos, self.sin
        if within is not None and len(center) and len(p):
            lo, hi = p.min(axis=0) - within, p.max(axis=0) + within
            reach = np.hypot(half[:, 0], half[:, 1])
            near = np.all((center + reach[:, None] >= lo) & (center - reach[:, None] <= hi),
                          axis=1)
            center, half, cos, sin = center[near], half[near], cos[near], sin[near]
        if len(center) == 0:
            return np.full(len(p), np.inf)
        d = p[:, None, :] - center[None, :, :]
        u = cos * d[..., 0] + sin * d[..., 1]
        v = -sin * d[..., 0] + cos * d[..., 1]
        du = np.maximum(np.abs(u) - half[:, 0], 0.0)
        dv = np.maximum(np.abs(v) - half[:, 1], 0.0)
        return np.hypot(du, dv).min(axis=1)


@dataclass
class NavGrid:
    """Free cells for a disc of ``radius`` (m) among ``footprints``.

    Cell (i, j) has its centre at ``origin + (i, j) * resolution``; ``free[i, j]`` says
    whether the disc centred there is clear of every footprint.
    """

    origin: Point
    resolution: float
    radius: float
    free: np.ndarray
    footprints: Footprints

    def __post_init__(self) -> None:
        # ``free`` for A*: in a ring of occupied cells, flattened to a list (a Python
        # lookup, not a numpy scalar; ``free`` is not changed after construction).
        self._free_padded: list[bool] = np.pad(self.free, 1).ravel().tolist()

    @classmethod
    def from_boxes(cls, boxes: Iterable[Box], bounds: tuple[Point, Point], radius: float,
                   resolution: float = 0.05) -> NavGrid:
        """Rasterise the footprints of ``boxes`` inside ``bounds`` ((x_min, y_min),
        (x_max, y_max)); cells outside the bounds count as occupied."""
        if radius < 0 or resolution <= 0:
            raise ValueError(f"nav grid: radius must be >= 0 and resolution > 0, got "
                             f"{radius} and {resolution}")
        (x0, y0), (x1, y1) = bounds
        if not (x1 > x0 and y1 > y0):
            raise ValueError(f"nav grid: empty bounds {bounds}")
        nx = int(math.floor((x1 - x0) / resolution)) + 1
        ny = int(math.floor((y1 - y0) / resolution)) + 1
        footprints = Footprints(boxes)
        xs = x0 + resolution * np.arange(nx)
        ys = y0 + resolution * np.arange(ny)
        gx, gy = np.meshgrid(xs, ys, indexing="ij")
        free = np.empty((nx, ny), bool)
        # Block by block, each against only the footprints that may come within
        # ``radius`` of it: a farther one leaves every cell's verdict as it is.
        for i in range(0, nx, _BLOCK):
            for j in range(0, ny, _BLOCK):
                points = np.stack([gx[i:i + _BLOCK, j:j + _BLOCK].ravel(),
                                   gy[i:i + _BLOCK, j:j + _BLOCK].ravel()], axis=1)
                dist = footprints.distance(points, within=radius)
                free[i:i + _BLOCK, j:j + _BLOCK] = (dist >= radius).reshape(
                    min(_BLOCK, nx - i), min(_BLOCK, ny - j))
        return cls((float(x0), float(y0)), float(resolution), float(radius), free, footprints)

    @classmethod
    def for_scene(cls, catalog: SceneCatalog, radius: float, resolution: float = 0.05,
                  max_height: float = 2.0) -> NavGrid:
        """The grid of ``catalog``'s walls and furniture over the union of its rooms."""
        if not catalog.rooms:
            raise ValueError(f"scene '{catalog.name}': a nav grid needs rooms")
        lo = (min(r.box_min[0] for r in catalog.rooms), min(r.box_min[1] for r in catalog.rooms))
        hi = (max(r.box_max[0] for r in catalog.rooms), max(r.box_max[1] for r in catalog.rooms))
        return cls.from_boxes(scene_boxes(catalog, max_height), (lo, hi), radius, resolution)

    # ---- cells and points ---------------------------------------------------------
    def cell(self, xy: Point) -> tuple[int, int]:
        """The cell whose centre is nearest ``xy`` (may lie outside the grid)."""
        return (int(round((xy[0] - self.origin[0]) / self.resolution)),
                int(round((xy[1] - self.origin[1]) / self.resolution)))

    def point(self, cell: tuple[int, int]) -> Point:
        return (self.origin[0] + cell[0] * self.resolution,
                self.origin[1] + cell[1] * self.resolution)

    def _inside(self, cell: tuple[int, int]) -> bool:
        return 0 <= cell[0] < self.free.shape[0] and 0 <= cell[1] < self.free.shape[1]

    def is_free(self, xy: Point) -> bool:
        """Whether the disc at ``xy`` is clear (exact) and ``xy`` lies on the grid."""
        return self._inside(self.cell(xy)) and self.clearance([xy])[0] >= self.radius

    def clearance(self, points: Sequence[Point] | np.ndarray) -> np.ndarray:
        """Exact distance from each point to the nearest footprint (m)."""
        return self.footprints.distance(np.asarray(points, float))

    def segment_free(self, a: Point, b: Point, slack: float = 0.0) -> bool:
        """Whether the disc swept from ``a`` to ``b`` stays clear (checked every quarter
        cell against the exact footprints), allowing ``slack`` (m) less than the radius."""
        n = max(2, int(math.ceil(math.dist(a, b) / (self.resolution / 4))) + 1)
        s = np.linspace(0.0, 1.0, n)[:, None]
        pts = (1 - s) * np.asarray(a, float) + s * np.asarray(b, float)
        dist = self.footprints.distance(pts, within=self.radius + self.resolution)
        return bool(np.all(dist >= self.radius - slack))

    def _cells_free_to(self, a: Point, ends: Sequence[Point]) -> np.ndarray:
        """Whether every grid cell along ``a``-``b`` is free, for every ``b`` in ``ends`` (a
        cheap first check): samples every half cell, ``np.linspace``'s own arithmetic
        segment by segment, in one pass."""
        if len(ends) == 0:
            return np.zeros(0, bool)
        half = self.resolution / 2
        n = np.array([max(2, int(math.ceil(math.dist(a, b) / half)) + 1) for b in ends])
        first = np.concatenate([[0], np.cumsum(n)[:-1]])
        k = np.arange(int(n.sum()), dtype=float) - np.repeat(first, n)
        s = k * np.repeat(1.0 / (n - 1), n)
        s[first + n - 1] = 1.0
        s = s[:, None]
        b = np.repeat(np.asarray(ends, float), n, axis=0)
        pts = (1 - s) * np.asarray(a, float) + s * b
        cells = np.rint((pts - np.asarray(self.origin)) / self.resolution).astype(int)
        nx, ny = self.free.shape
        inside = ((cells[:, 0] >= 0) & (cells[:, 1] >= 0) & (cells[:, 0] < nx)
                  & (cells[:, 1] < ny))
        ok = np.zeros(len(cells), bool)
        ok[inside] = self.free[cells[inside, 0], cells[inside, 1]]
        return np.logical_and.reduceat(ok, first)

    def nearest_free(self, xy: Point, max_distance: float = 1.0) -> Point | None:
        """The centre of the free cell nearest ``xy`` within ``max_distance``, or None."""
        ci, cj = self.cell(xy)
        r = int(math.ceil(max_distance / self.resolution))
        i0, i1 = max(0, ci - r), min(self.free.shape[0], ci + r + 1)
        j0, j1 = max(0, cj - r), min(self.free.shape[1], cj + r + 1)
        if i0 >= i1 or j0 >= j1:
            return None
        ii, jj = np.nonzero(self.free[i0:i1, j0:j1])
        if len(ii) == 0:
            return None
        px = self.origin[0] + (ii + i0) * self.resolution
        py = self.origin[1] + (jj + j0) * self.resolution
        d = np.hypot(px - xy[0], py - xy[1])
        k = int(np.argmin(d))  # argmin takes the first: deterministic
        return (float(px[k]), float(py[k])) if d[k] <= max_distance else None

    # ---- search -------------------------------------------------------------------
    def astar(self, start: tuple[int, int], goal: tuple[int, int]) -> list[tuple[int, int]] | None:
        """Cells of a shortest 8-connected free path from ``start`` to ``goal`` (both
        must be free cells), or None. Diagonal steps may not cut an occupied corner."""
        if not (self._inside(start) and self._inside(goal) and self.free[start]
                and self.free[goal]):
            return None
        nx, ny = self.free.shape
        width = ny + 2
        free = self._free_padded
        # Cells by flat index into the grid padded with a ring of occupied cells (no
        # bounds checks); the heap's unique counter settles every tie, so cells are
        # expanded in the order of (f, insertion).
        rows_off = np.abs(np.arange(-1, nx + 1) - goal[0])[:, None].astype(float)
        cols_off = np.abs(np.arange(-1, ny + 1) - goal[1])[None, :].astype(float)
        h = (np.maximum(rows_off, cols_off)
             + (_SQRT2 - 1.0) * np.minimum(rows_off, cols_off)).ravel().tolist()
        cost = [math.inf] * len(free)
        parent: dict[int, int] = {}
        closed = bytearray(len(free))
        steps = [(di * width + dj, di * width, dj, step) for di, dj, step in _STEPS]
        s0 = (start[0] + 1) * width + start[1] + 1
        g1 = (goal[0] + 1) * width + goal[1] + 1
        cost[s0] = 0.0
        heap = [(h[s0], 0, s0)]
        count = 0
        push, pop = heapq.heappush, heapq.heappop
        while heap:
            c = pop(heap)[2]
            if closed[c]:
                continue
            if c == g1:
                path = [c]
                while path[-1] in parent:
                    path.append(parent[path[-1]])
                return [(k // width - 1, k % width - 1) for k in reversed(path)]
            closed[c] = 1
            g0 = cost[c]
            for offset, row, col, step in steps:
                n = c + offset
                if not free[n] or closed[n] or (row and col and not (free[c + row]
                                                                       and free[c + col])):
                    continue
                g = g0 + step
                if g < cost[n]:
                    cost[n] = g
                    parent[n] = c
                    count += 1
                    push(heap, (g + h[n], count, n))
        return None

    def shortcut(self, path: Sequence[Point]) -> list[Point]:
        """Greedy line-of-sight smoothing: from each kept point jump to the farthest
        later point the disc reaches in a straight line (a neighbour always counts)."""
        path = list(path)
        if len(path) <= 2:
            return path
        out = [path[0]]
        i = 0
        slack = 0.5 * self.resolution  # a cell-centre step may graze by up to this much
        while i < len(path) - 1:
            # The cheap grid check of every later point at once, then the exact one
            # from the farthest down (the same order as one pair at a time).
            cells = self._cells_free_to(path[i], path[i + 2:])
            j = len(path) - 1
            while j > i + 1 and not (cells[j - i - 2]
                                     and self.segment_free(path[i], path[j], slack)):
                j -= 1
            out.append(path[j])
            i = j
        return out

    def plan(self, start: Point, goal: Point, snap: float = 0.6) -> list[Point] | None:
        """A smoothed free path from ``start`` to ``goal`` (both included), or None.

        A start or goal that is not free is joined by a straight step to the nearest
        free cell within ``snap`` (m): the person stepping out from a seat or into a
        tight standoff. A direct line of sight needs no search.
        """
        if self.segment_free(start, goal):
            return [tuple(map(float, start)), tuple(map(float, goal))]
        a = self.cell(start) if self._free_cell(self.cell(start)) else None
        b = self.cell(goal) if self._free_cell(self.cell(goal)) else None
        a_xy = self.point(a) if a else self.nearest_free(start, snap)
        b_xy = self.point(b) if b else self.nearest_free(goal, snap)
        if a_xy is None or b_xy is None:
            return None
        cells = self.astar(self.cell(a_xy), self.cell(b_xy))
        if cells is None:
            return None
        raw = [tuple(map(float, start))] + [self.point(c) for c in cells]
        raw.append(tuple(map(float, goal)))
        return _dedupe(self.shortcut(raw))

    def _free_cell(self, cell: tuple[int, int]) -> bool:
        return self._inside(cell) and bool(self.free[cell])


def _dedupe(path: list[Point], eps: float = 1e-6) -> list[Point]:
    out = [path[0]]
    for p in path[1:]:
        if math.dist(p, out[-1]) > eps:
            out.append(p)
    if len(out) == 1:
        out.append(path[-1])
    return out


def path_length(path: Sequence[Point]) -> float:
    """Total length (m) of a polyline."""
    return float(sum(math.dist(a, b) for a, b in zip(path, path[1:], strict=False)))
