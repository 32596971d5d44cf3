"""A PlanarGuard's tests as one pass over the rows that can decide a pose's floor tile.

A guard's three tests (the robot's disc against the scene, the cores against the
scene's prisms, each part's disc against the shadows at its height) are rows of one
table: a rounded rectangle, the offset in the base frame of the point measured to it,
a subtrahend and a threshold. A row is *bad* for a pose when the distance from the
pose's point to the rectangle, less the subtrahend, is below the threshold.

The floor is cut into square tiles. A pose of a tile lies within ``r`` (the tile's
half diagonal) of its centre, so a row's point lies within ``r`` plus the offset's
length of the centre, and a signed distance changes by no more than the point moves:
a row that is not bad by that margin at the centre is bad for no pose of the tile.
Each tile keeps the other rows, found the first time a pose falls in it, and a
query measures only those. The verdicts are those of measuring every row (up to
rounding in the last bit, far inside the guard's safety margin).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

MARGIN_M = 1e-9  # beyond the bound, for rounding
TILE_M = 0.25  # side of a floor tile
BLOCK = 4  # tiles a side of a block, whose rows are found first


@dataclass(frozen=True)
class Rows:
    """Rounded rectangles, each measured from the pose moved by an offset in the base
    frame, less a subtrahend, against a threshold. ``data`` (12, K), one row per field:
    centre x, y, cos and sin of the yaw, half sizes x, y, radius, offset x, y,
    subtrahend, threshold, and ``slack`` (the offset's length plus the subtrahend: what
    a tile's bound adds). ``kind`` (K, 3) one-hot: the test a row is part of (0: the
    robot's disc, 1: a core, 2: a part's disc)."""

    data: np.ndarray
    kind: np.ndarray

    @classmethod
    def concat(cls, parts: list[Rows]) -> Rows:
        return cls(np.concatenate([p.data for p in parts], axis=1),
                   np.concatenate([p.kind for p in parts]))

    def take(self, index: np.ndarray) -> Rows:
        return Rows(self.data[:, index], self.kind[index])

    def __len__(self) -> int:
        return self.data.shape[1]

    def distance(self, px: np.ndarray, py: np.ndarray) -> np.ndarray:
        """Signed distance from points (px, py), broadcast against the rows, to each
        row's rectangle (RoundedRects.distance_each's formula)."""
        cx, cy, cos, sin, hx, hy, radius = self.data[:7]
        dx = px - cx
        dy = py - cy
        lx = np.abs(dx * cos + dy * sin) - hx
        ly = np.abs(dy * cos - dx * sin) - hy
        outside = np.hypot(np.maximum(lx, 0.0), np.maximum(ly, 0.0))
        return outside + np.minimum(np.maximum(lx, ly), 0.0) - radius

    def bad(self, x: np.ndarray, y: np.ndarray, c: np.ndarray, s: np.ndarray) -> np.ndarray:
        """(m, K): row k is bad for the pose (x, y, yaw) with cos, sin ``c``, ``s``."""
        ox, oy, inner, threshold = self.data[7:11]
        x, y, c, s = x[:, None], y[:, None], c[:, None], s[:, None]
        px = x + (c * ox - s * oy)
        py = y + (s * ox + c * oy)
        return self.distance(px, py) - inner < threshold

    def may_be_bad_within(self, centre: np.ndarray, r: float) -> np.ndarray:
        """Indices of the rows that may be bad for a pose within ``r`` of ``centre``."""
        threshold, slack = self.data[10:12]
        d = self.distance(float(centre[0]), float(centre[1]))
        return np.flatnonzero(d - slack < threshold + (r + MARGIN_M))


def rows_of(rects, ox: np.ndarray | float, oy: np.ndarray | float, inner: np.ndarray | float,
            threshold: float, kind: int) -> Rows:
    """Rows of a RoundedRects (every row with the same kind and threshold)."""
    k = len(rects.center)
    one_hot = np.zeros((k, 3), bool)
    one_hot[:, kind] = True
    columns = [rects.center[:, 0], rects.center[:, 1], rects.cos, rects.sin, rects.half[:, 0],
               rects.half[:, 1], rects.radius, ox, oy, inner, threshold]
    data = np.array([np.broadcast_to(np.asarray(v, float), (k,)) for v in columns],
                    float).reshape(len(columns), k)
    slack = np.hypot(data[7], data[8]) + data[9]
    return Rows(np.vstack([data, slack[None, :]]), one_hot)


class TiledTests:
    """The guard's rows and, per floor tile, the rows that may be bad there.

    ``extent``: (lower, upper) corners of the tiled floor; a pose outside it is
    measured against every row. ``pairs``: whether the guard has a part test at all
    (without one a pose the first two tests leave open is not clear)."""

    def __init__(self, rows: Rows, extent: tuple[np.ndarray, np.ndarray], pairs: bool,
                 tile_m: float = TILE_M) -> None:
        self.rows = rows
        self.pairs = pairs
        self.tile = float(tile_m)
        self.lo = np.asarray(extent[0], float)
        self.n = np.maximum(1, np.ceil((np.asarray(extent[1], float) - self.lo) / self.tile)
                            ).astype(np.int64)
        self.outside = int(self.n[0] * self.n[1])
        # 0: not looked at yet, 1: no row of the first test (every pose there clear),
        # 2: rows to measure (``subsets``).
        self.state = np.zeros(self.outside + 1, np.int8)
        self.state[self.outside] = 2
        self.subsets: dict[int, Rows] = {self.outside: rows}
        self.half_diagonal = self.tile * math.sqrt(0.5)
        # Blocks of BLOCK x BLOCK tiles: the rows that may be bad in one (None: no row
        # of the first test), which hold every row that may be bad in its tiles.
        self.blocks: dict[tuple[int, int], Rows | None] = {}

    def _look(self, t: int) -> None:
        """Find tile ``t``'s rows among its block's (found first, among all rows)."""
        ix, iy = divmod(t, int(self.n[1]))
        block = (ix // BLOCK, iy // BLOCK)
        if block not in self.blocks:
            self.blocks[block] = _near(self.rows, self.lo + (np.array(block) + 0.5)
                                       * self.tile * BLOCK, self.half_diagonal * BLOCK)
        near = self.blocks[block]
        if near is not None:
            near = _near(near, self.lo + (np.array([ix, iy]) + 0.5) * self.tile,
                         self.half_diagonal)
        if near is None:
            self.state[t] = 1
        else:
            self.subsets[t] = near
            self.state[t] = 2

    def verdicts(self, xy: np.ndarray, yaw: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """PlanarGuard.verdicts: (clear, hit) per pose."""
        cell = np.floor((xy - self.lo) / self.tile).astype(np.int64)
        inside = np.all((cell >= 0) & (cell < self.n), axis=1)
        t = np.where(inside, cell[:, 0] * self.n[1] + cell[:, 1], self.outside)
        state = self.state[t]
        if not state.all():
            for u in np.unique(t[state == 0]).tolist():
                self._look(u)
            state = self.state[t]
        clear = state == 1
        hit = np.zeros(len(xy), bool)
        if clear.all():
            return clear, hit
        todo = np.flatnonzero(~clear)
        tiles = t[todo]
        if np.all(tiles == tiles[0]):
            rows = self.subsets[int(tiles[0])]
        else:
            rows = Rows.concat([self.subsets[u] for u in np.unique(tiles).tolist()])
        a = yaw[todo]
        bad = rows.bad(xy[todo, 0], xy[todo, 1], np.cos(a), np.sin(a)) @ rows.kind
        first_clear = ~bad[:, 0]
        core_hit = bad[:, 1]
        parts_clear = ~bad[:, 2] if self.pairs else np.zeros(len(todo), bool)
        clear[todo] = first_clear | (~core_hit & parts_clear)
        hit[todo] = ~first_clear & core_hit
        return clear, hit


def _near(rows: Rows, centre: np.ndarray, r: float) -> Rows | None:
    """The rows that may be bad within ``r`` of ``centre``; None when none of the
    first test is (every pose there is clear)."""
    keep = rows.may_be_bad_within(centre, r)
    if not np.any(rows.kind[keep, 0]):
        return None
    return rows.take(keep)
