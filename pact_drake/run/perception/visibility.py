"""What the head camera can see, from geometry alone (fidelity ``none``; no rendering).

A point is visible when it projects inside the image, lies within the depth sensor's
range, and the segment from the camera to it crosses no furniture or wall box of the
scene (a point inside a box is hidden too, as a renderer would hide it). The rendered
fidelities decide the same question from the label image
(:mod:`pact_drake.sim.head_camera`).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

from pact_drake.world import SceneCatalog


@dataclass(frozen=True)
class CameraModel:
    """The head camera's pinhole model and depth range (Fetch's Primesense: ~58 x 45 deg).

    Attributes:
        width, height: image size in pixels.
        fov_y: vertical field of view (rad).
        depth_min, depth_max: the depth sensor's valid range (m).
    """

    width: int = 320
    height: int = 240
    fov_y: float = 0.785
    depth_min: float = 0.35
    depth_max: float = 8.0

    @property
    def focal(self) -> float:
        return self.height / 2 / math.tan(self.fov_y / 2)

    def project(self, R_WC: np.ndarray, p_WC: np.ndarray, points: np.ndarray
                ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(u, v, depth) of W points (..., 3) in pixels (u right, v down) and metres."""
        d = np.asarray(points, float) - p_WC
        p_C = np.einsum("...ji,...j->...i", np.broadcast_to(R_WC, d.shape + (3,)), d)
        z = p_C[..., 2]
        safe = np.where(z > 1e-6, z, 1e-6)
        u = self.width / 2 + self.focal * p_C[..., 0] / safe
        v = self.height / 2 + self.focal * p_C[..., 1] / safe
        return u, v, z

    def in_view(self, R_WC: np.ndarray, p_WC: np.ndarray, points: np.ndarray,
                margin_px: float = 0.0) -> np.ndarray:
        """True where a point lies in the frustum (image and depth range)."""
        u, v, z = self.project(R_WC, p_WC, points)
        return ((z >= self.depth_min) & (z <= self.depth_max)
                & (u >= margin_px) & (u < self.width - margin_px)
                & (v >= margin_px) & (v < self.height - margin_px))


@dataclass(frozen=True)
class Occluders:
    """Oriented boxes (furniture and walls) as arrays: centres, half sizes, yaws."""

    centers: np.ndarray  # (B, 3)
    halves: np.ndarray  # (B, 3)
    yaws: np.ndarray  # (B,)

    @classmethod
    def of_scene(cls, catalog: SceneCatalog) -> Occluders:
        boxes = [b for f in catalog.furniture for b in f.boxes] + [w.box for w in catalog.walls]
        if not boxes:
            return cls(np.zeros((0, 3)), np.zeros((0, 3)), np.zeros(0))
        return cls(np.array([b.center for b in boxes], float),
                   np.array([b.size for b in boxes], float) / 2,
                   np.array([b.yaw for b in boxes], float))

    def blocked(self, origin: np.ndarray, points: np.ndarray, shrink: float = 0.005
                ) -> np.ndarray:
        """True where the segment ``origin`` (3,) -> point (points (N, 3)) meets a box
        (slab test in each box's frame; boxes shrunk by ``shrink`` so grazing rays pass)."""
        pts = np.asarray(points, float).reshape(-1, 3)
        if len(self.yaws) == 0 or len(pts) == 0:
            return np.zeros(len(pts), dtype=bool)
        o = np.asarray(origin, float)
        reach = np.linalg.norm(pts - o, axis=1).max()
        near = np.linalg.norm(self.centers - o, axis=1) <= reach + self._radius
        if not near.any():
            return np.zeros(len(pts), dtype=bool)
        c, s = self._cos[near], self._sin[near]
        centers, h = self.centers[near], np.maximum(self.halves[near] - shrink, 1e-4)
        do = o - centers  # (B, 3)
        d = pts - o  # (N, 3): the same direction in every box frame but rotated
        dx, dy = d[:, None, 0], d[:, None, 1]
        # The slab test one axis at a time on (N, B) arrays (z, the same in every box
        # frame, with the direction on (N, 1)): each element's arithmetic is that of all
        # three axes at once on (N, B, 3), without building the stacked arrays.
        slabs = ((c * do[:, 0] + s * do[:, 1], c * dx + s * dy, h[:, 0]),
                 (-s * do[:, 0] + c * do[:, 1], -s * dx + c * dy, h[:, 1]),
                 (do[:, 2], d[:, None, 2], h[:, 2]))
        t_in = t_out = None
        for a, dl, half in slabs:
            inv = 1.0 / np.where(np.abs(dl) < 1e-12, 1e-12, dl)
            t1, t2 = (-half - a) * inv, (half - a) * inv
            lo, hi = np.minimum(t1, t2), np.maximum(t1, t2)
            t_in = lo if t_in is None else np.maximum(t_in, lo)
            t_out = hi if t_out is None else np.minimum(t_out, hi)
        t_in = np.maximum(t_in, 0.0)
        t_out = np.minimum(t_out, 1.0)
        return (t_in <= t_out).any(axis=-1)

    @functools.cached_property
    def _cos(self) -> np.ndarray:
        return np.cos(self.yaws)

    @functools.cached_property
    def _sin(self) -> np.ndarray:
        return np.sin(self.yaws)

    @functools.cached_property
    def _radius(self) -> np.ndarray:
        return np.linalg.norm(self.halves, axis=1)


def visible_points(camera: CameraModel, occluders: Occluders, R_WC: np.ndarray,
                   p_WC: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Visibility of W points from the camera: one pose (R_WC (3, 3), p_WC (3,), points
    (N, 3)) -> (N,), or per frame (R_WC (T, 3, 3), p_WC (T, 3), points (T, N, 3)) -> (T, N)."""
    R, p = np.asarray(R_WC, float), np.asarray(p_WC, float)
    pts = np.asarray(points, float)
    if R.ndim == 2:
        return visible_points(camera, occluders, R[None], p[None], pts.reshape(1, -1, 3))[0]
    seen = camera.in_view(R[:, None], p[:, None], pts)
    # One frame at a time: the boxes near one camera position are few, those near a
    # whole clip's are not (all frames in one pass was twice as slow).
    for t in np.flatnonzero(seen.any(axis=1)):
        idx = np.flatnonzero(seen[t])
        seen[t, idx] = ~occluders.blocked(p[t], pts[t, idx])
    return seen
