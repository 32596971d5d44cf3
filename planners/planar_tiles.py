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
Each tile keeps the other rows, found the first time a pose falls in it (among the
rows its 1 m block keeps, found with the other tiles of the block among the rows its
4 m region keeps), and a query measures each pose against its own tile's rows only,
the poses of several tiles in one flat pass. The arithmetic is in complex numbers and
squared distances (no square roots): the verdicts are those of measuring every row
(up to rounding in the last bits, far inside the guard's safety margin).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

MARGIN_M = 1e-9  # beyond the bound, for rounding
TILE_M = 0.25  # side of a floor tile
BLOCK = 4  # tiles a side of a block, and blocks a side of a region, whose rows are found first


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

    def __len__(self) -> int:
        return self.data.shape[1]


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


class Packed:
    """Rows ready to measure, in complex numbers (x + iy): ``z`` (4, K) the centres, the
    rotations into each rectangle's frame (cos - i sin of its yaw), the half sizes and
    the offsets; ``limit2`` (K,) the square of each row's threshold plus radius plus
    subtrahend (each positive); ``bound`` (K,) that sum plus the offset's length (None
    for rows gathered only to be measured);
    ``bits`` (K,) 1, 2 or 4: the test a row is part of."""

    __slots__ = ("z", "limit2", "bound", "bits")

    def __init__(self, z: np.ndarray, limit2: np.ndarray, bound: np.ndarray | None,
                 bits: np.ndarray) -> None:
        self.z, self.limit2, self.bound, self.bits = z, limit2, bound, bits

    @classmethod
    def of(cls, rows: Rows) -> Packed:
        d = rows.data
        z = np.empty((4, len(rows)), complex)
        z.real, z.imag = d[[0, 2, 4, 7]], d[[1, 3, 5, 8]]
        z.imag[1] = -d[3]
        limit = d[10] + d[6] + d[9]
        if np.any(limit <= 0.0):
            raise ValueError("a guard row's threshold plus radius plus subtrahend is not "
                             "positive")
        bits = (rows.kind.astype(np.int8) * np.array([1, 2, 4], np.int8)).sum(axis=1)
        return cls(z, limit * limit, d[10] + d[6] + d[11], bits.astype(np.int8))

    def take(self, mask: np.ndarray) -> Packed:
        return Packed(self.z.compress(mask, axis=1), self.limit2[mask], self.bound[mask],
                      self.bits[mask])

    def __len__(self) -> int:
        return len(self.bits)

    def near(self, centre: np.ndarray, r: float) -> Packed | None:
        """The rows that may be bad within ``r`` of ``centre`` (x, y); None where none of
        the first test may be (every pose there is clear)."""
        rows = self.take(self.may_be_bad(np.array([[complex(*centre)]]), r)[0])
        return rows if np.any(rows.bits & 1) else None

    def _outside2(self, point: np.ndarray) -> np.ndarray:
        """The squared distance from ``point`` (complex, broadcast against the rows) to
        each rectangle, zero inside it."""
        centre, turn, half, _offset = self.z
        beyond = np.maximum(np.abs(((point - centre) * turn).view(float))
                            - half.view(float), 0.0)
        beyond *= beyond
        return beyond[..., 0::2] + beyond[..., 1::2]

    def flags(self, point: np.ndarray, turned: np.ndarray) -> np.ndarray:
        """Per row, its bit where it is bad (else 0) for the pose at ``point`` (complex)
        turned by ``turned`` (e^{i yaw}), each broadcast against the rows. Every limit
        being positive, a row is bad exactly where its point is inside the rectangle or
        nearer than the limit: the squared distance outside (zero inside) below the
        squared limit."""
        bad = self._outside2(point + turned * self.z[3]) < self.limit2
        return np.where(bad, self.bits, np.int8(0))

    def may_be_bad(self, centres: np.ndarray, r: float) -> np.ndarray:
        """(n, K): row k may be bad for a pose within ``r`` of ``centres[i]`` (complex,
        (n, 1)): the squared distance from the centre below the square of the bound
        plus ``r`` (and MARGIN_M), as the point a row measures lies within ``r`` plus
        the offset's length of the centre and a distance changes by no more than that."""
        reach = self.bound + (r + MARGIN_M)
        return self._outside2(centres) < reach * reach


# The verdicts from a pose's bits (1: the first test, 2: a core, 4: a part test bad).
_HIT = np.array([(b & 3) == 3 for b in range(8)])
_CLEAR = np.array([not (b & 1 and b & 6) for b in range(8)])
_CLEAR_WITHOUT_PARTS = np.array([not b & 1 for b in range(8)])


class _Kept:
    """The rows of every tile looked at, packed one tile after another in arrays that
    grow; a tile's number indexes ``start`` and ``size`` (number 0: no rows)."""

    def __init__(self) -> None:
        self.z = np.empty((4, 4096), complex)
        self.limit2 = np.empty(4096)
        self.bits = np.empty(4096, np.int8)
        self.start = np.zeros(1024, np.int64)
        self.size = np.zeros(1024, np.int64)
        self.rows = 0
        self.count = 1

    def add(self, packed: Packed) -> int:
        """Keep ``packed``; its number."""
        k, end = len(packed), self.rows + len(packed)
        if end > len(self.bits):
            grown = max(end, 2 * len(self.bits))
            self.z = np.concatenate([self.z, np.empty((4, grown - len(self.bits)), complex)],
                                    axis=1)
            self.limit2 = np.resize(self.limit2, grown)
            self.bits = np.resize(self.bits, grown)
        if self.count == len(self.start):
            self.start = np.resize(self.start, 2 * self.count)
            self.size = np.resize(self.size, 2 * self.count)
        self.z[:, self.rows:end] = packed.z
        self.limit2[self.rows:end] = packed.limit2
        self.bits[self.rows:end] = packed.bits
        self.start[self.count], self.size[self.count] = self.rows, k
        self.rows = end
        self.count += 1
        return self.count - 1

    def gather(self, numbers: np.ndarray) -> tuple[Packed, np.ndarray, np.ndarray]:
        """The rows of tiles ``numbers`` (each nonzero) one after another, with each
        one's count and its first row's place."""
        sizes = self.size[numbers]
        ends = np.cumsum(sizes)
        starts = ends - sizes
        at = np.arange(int(ends[-1])) + np.repeat(self.start[numbers] - starts, sizes)
        rows = Packed(np.take(self.z, at, axis=1), self.limit2[at], None, self.bits[at])
        return rows, sizes, starts

    def tile(self, number: int) -> Packed:
        """The rows of tile ``number`` (views into the arrays)."""
        start, end = self.start[number], self.start[number] + self.size[number]
        return Packed(self.z[:, start:end], self.limit2[start:end], None, self.bits[start:end])


class TiledTests:
    """The guard's rows and, per floor tile, the rows that may be bad there.

    ``extent``: (lower, upper) corners of the tiled floor; a pose outside it is
    measured against every row. ``pairs``: whether the guard has a part test at all
    (without one a pose the first two tests leave open is not clear)."""

    def __init__(self, rows: Rows, extent: tuple[np.ndarray, np.ndarray], pairs: bool,
                 tile_m: float = TILE_M) -> None:
        self.rows = rows
        self.clear_of = _CLEAR if pairs else _CLEAR_WITHOUT_PARTS
        self.tile = float(tile_m)
        self.lo = np.asarray(extent[0], float)
        self.n = np.maximum(1, np.ceil((np.asarray(extent[1], float) - self.lo) / self.tile)
                            ).astype(np.int64)
        self.outside = int(self.n[0] * self.n[1])
        self._strides = np.array([self.n[1], 1], np.int64)
        self._n_unsigned = self.n.astype(np.uint64)
        # Per tile: -1 not looked at yet, 0 no row of the first test (every pose there
        # is clear), else the number of its rows in ``kept``.
        self.number = np.full(self.outside + 1, -1, np.int64)
        self.kept = _Kept()
        self.every = Packed.of(rows)
        self.number[self.outside] = self.kept.add(self.every)
        self.half_diagonal = self.tile * math.sqrt(0.5)
        # Blocks of BLOCK x BLOCK tiles: the rows that may be bad in one (found among its
        # region's), and per tile of it which of those may be bad there and whether one
        # of the first test is (None: no row of the first test in the block).
        self.blocks: dict[tuple[int, int], tuple[Packed, np.ndarray, np.ndarray] | None] = {}
        self.regions: dict[tuple[int, int], Packed | None] = {}

    def tile_sizes(self) -> list[int]:
        """The number of rows each tile looked at keeps (tiles without any left out)."""
        return self.kept.size[2:self.kept.count].tolist()

    def _block(self, bx: int, by: int) -> tuple[Packed, np.ndarray, np.ndarray] | None:
        key = (bx, by)
        if key not in self.blocks:
            region = self._region(bx // BLOCK, by // BLOCK)
            near = None if region is None else region.near(
                self.lo + (np.array(key) + 0.5) * self.tile * BLOCK, self.half_diagonal * BLOCK)
            if near is None:
                self.blocks[key] = None
            else:
                ix = bx * BLOCK + np.arange(BLOCK).repeat(BLOCK)
                iy = by * BLOCK + np.tile(np.arange(BLOCK), BLOCK)
                centres = np.empty((BLOCK * BLOCK, 1), complex)
                centres.real[:, 0] = self.lo[0] + (ix + 0.5) * self.tile
                centres.imag[:, 0] = self.lo[1] + (iy + 0.5) * self.tile
                masks = near.may_be_bad(centres, self.half_diagonal)
                first_test = (near.bits & 1).astype(bool)
                self.blocks[key] = (near, masks, np.any(masks & first_test, axis=1))
        return self.blocks[key]

    def _region(self, rx: int, ry: int) -> Packed | None:
        """The rows that may be bad in region (rx, ry) of BLOCK x BLOCK blocks, found
        among all rows (None: none of the first test), whose blocks' rows are found
        among them."""
        key = (rx, ry)
        if key not in self.regions:
            side = self.tile * BLOCK * BLOCK
            self.regions[key] = self.every.near(self.lo + (np.array(key) + 0.5) * side,
                                                self.half_diagonal * BLOCK * BLOCK)
        return self.regions[key]

    def _look(self, t: int) -> None:
        """Find tile ``t``'s rows, among its block's."""
        ix, iy = divmod(t, int(self.n[1]))
        block = self._block(ix // BLOCK, iy // BLOCK)
        k = (ix % BLOCK) * BLOCK + iy % BLOCK
        if block is None or not block[2][k]:
            self.number[t] = 0
        else:
            self.number[t] = self.kept.add(block[0].take(block[1][k]))

    def verdicts(self, xy: np.ndarray, yaw: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """PlanarGuard.verdicts: (clear, hit) per pose. Each pose is measured against
        its tile's rows; the poses of several tiles in one flat pass."""
        xy = np.ascontiguousarray(xy, float)
        cell = np.floor((xy - self.lo) / self.tile).astype(np.int64)
        t = cell @ self._strides
        beyond = cell.view(np.uint64) >= self._n_unsigned  # negative ones too
        if beyond.any():
            t[np.any(beyond, axis=1)] = self.outside
        numbers = self.number[t]
        if numbers.min() < 0:
            for u in np.unique(t[numbers < 0]).tolist():
                self._look(u)
            numbers = self.number[t]
        m = len(xy)
        poses = np.flatnonzero(numbers)
        if len(poses) == 0:
            return np.ones(m, bool), np.zeros(m, bool)
        point = xy.view(complex)[:, 0]
        turned = np.exp(1j * np.asarray(yaw, float))
        if len(poses) < m:
            numbers, point, turned = numbers[poses], point[poses], turned[poses]
        first = int(numbers[0])
        if len(numbers) == 1 or (numbers == first).all():  # one tile: against its rows
            bits = np.bitwise_or.reduce(
                self.kept.tile(first).flags(point[:, None], turned[:, None]), axis=1)
        else:
            rows, sizes, starts = self.kept.gather(numbers)
            bits = np.bitwise_or.reduceat(
                rows.flags(np.repeat(point, sizes), np.repeat(turned, sizes)), starts)
        if len(poses) == m:
            return self.clear_of[bits], _HIT[bits]
        clear, hit = np.ones(m, bool), np.zeros(m, bool)
        clear[poses], hit[poses] = self.clear_of[bits], _HIT[bits]
        return clear, hit
