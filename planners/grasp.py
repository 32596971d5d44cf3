"""Grasp and place configurations: base standoffs, candidates and IK.

``GraspPlanner.plan_pick`` turns "pick object O" into a base standoff pose
and four Fetch configurations (pre-grasp, grasp, lift) whose grasp-frame
poses come from the object's primitive shape (planners.grasp_geometry), each
solved by Drake IK and accepted only if collision-free in the planning world.
``plan_place`` samples placements on the target receptacle's free surface
(away from other objects, under its clearance), with standoff poses on its
accessible sides, and solves pre-place, place and retreat.
"""

from __future__ import annotations

import contextlib
import math
from collections.abc import Iterator
from dataclasses import dataclass

import numpy as np
from pydrake.math import RigidTransform, RollPitchYaw, RotationMatrix

from pact_drake.catalog import receptacle_under, world_to_surface
from pact_drake.scene_rules import SceneRules, Side, accessible_sides, nav_grid
from pact_drake.world import ObjectKind, Receptacle, SceneCatalog
from planners.collision import _FAR_AWAY, PlanningWorld
from planners.config import PlanningConfig
from planners.grasp_geometry import GraspCandidate, grasp_candidates
from planners.ik import FetchIK

BASE_RADIUS = 0.28
SHOULDER_HEIGHT_RANGE = (0.78, 1.17)  # shoulder-lift joint height, torso down / up
ARM_REACH = 0.95  # shoulder-lift joint to grasp frame, arm straight
LEVEL_WRIST_BAND = 0.04  # wrist height band around the grasp frame under a board (m)
MAX_SHORT_MOTION_RAD = 1.0  # most any arm joint may turn in a 10 cm straight motion


_SIDES_CACHE: dict[tuple[int, str], list[Side]] = {}
_GRID_CACHE: dict[int, object] = {}


def free_sides(catalog: SceneCatalog, rec: Receptacle) -> list[Side]:
    """The receptacle's accessible sides (scene_rules), cached per catalog and receptacle."""
    key = (id(catalog), rec.id)
    if key not in _SIDES_CACHE:
        if id(catalog) not in _GRID_CACHE:
            _GRID_CACHE[id(catalog)] = (catalog, nav_grid(catalog, SceneRules()))
        grid = _GRID_CACHE[id(catalog)][1]
        _SIDES_CACHE[key] = accessible_sides(catalog, rec, SceneRules(), grid)
    return _SIDES_CACHE[key]


class GraspFailure(RuntimeError):
    """No collision-free grasp or place configuration; ``reason`` for the Outcome."""

    def __init__(self, reason: str, message: str) -> None:
        self.reason = reason
        super().__init__(message)


@dataclass
class PickPlan:
    object_id: str
    candidate: GraspCandidate
    base: np.ndarray  # x, y, yaw
    q_pregrasp: np.ndarray
    q_grasp: np.ndarray
    q_lift: np.ndarray
    X_WO: RigidTransform

    @property
    def X_GO(self) -> RigidTransform:
        return self.candidate.X_OG.inverse()


@dataclass
class PlacePlan:
    receptacle: str
    base: np.ndarray
    X_WO: RigidTransform  # where the object is released (slightly above the surface)
    q_preplace: np.ndarray
    q_place: np.ndarray
    q_retreat: np.ndarray


def _yaw_of(vec: np.ndarray) -> float:
    return math.atan2(vec[1], vec[0])


def standoff_poses(
    rec: Receptacle,
    p_target: np.ndarray,
    distances: tuple[float, ...],
    laterals: tuple[float, ...],
    sides: tuple[str, ...] | None = None,
) -> list[np.ndarray]:
    """Base poses (x, y, yaw) facing the receptacle's sides, best first.

    Sides nearer the target come first; along each side the base lines up
    with the target (plus lateral offsets), ``distance`` out from the edge.
    ``sides`` (names "+x", "-x", "+y", "-y" in the surface frame) restricts
    the sides used; None means all four.
    """
    c, s = math.cos(rec.yaw), math.sin(rec.yaw)
    ex, ey = np.array([c, s]), np.array([-s, c])
    centre = np.array(rec.center[:2])
    rel = np.asarray(p_target[:2]) - centre
    all_sides = {
        "+x": (ex, rec.extent[0] / 2, ey, rec.extent[1] / 2),
        "-x": (-ex, rec.extent[0] / 2, ey, rec.extent[1] / 2),
        "+y": (ey, rec.extent[1] / 2, ex, rec.extent[0] / 2),
        "-y": (-ey, rec.extent[1] / 2, ex, rec.extent[0] / 2),
    }
    names = list(all_sides) if sides is None else [n for n in all_sides if n in sides]
    scored = []
    for normal, half, along, along_half in (all_sides[n] for n in names):
        depth = half - float(rel @ normal)  # target's distance in from this edge
        u = float(np.clip(rel @ along, -along_half, along_half))
        for k, d in enumerate(distances):
            for m, lat in enumerate(laterals):
                xy = centre + normal * (half + d) + along * (u + lat)
                yaw = _yaw_of(-normal)
                # Turn slightly towards the target when offset laterally.
                to_target = np.asarray(p_target[:2]) - xy
                yaw = _yaw_of(to_target) if np.linalg.norm(to_target) > 1e-6 else yaw
                scored.append((depth, k + m * 0.5, np.array([xy[0], xy[1], yaw])))
    scored.sort(key=lambda t: (round(t[0], 3), t[1]))
    return [p for _, _, p in scored]


def _shoulder_xy(base: np.ndarray) -> np.ndarray:
    c, s = math.cos(base[2]), math.sin(base[2])
    return base[:2] + 0.03 * np.array([c, s])


def within_reach(base: np.ndarray, p_WG: np.ndarray) -> bool:
    """A cheap necessary condition before IK: the point is inside the arm's shell."""
    horizontal = float(np.linalg.norm(p_WG[:2] - _shoulder_xy(base)))
    lo, hi = SHOULDER_HEIGHT_RANGE
    dz = 0.0 if lo <= p_WG[2] <= hi else min(abs(p_WG[2] - lo), abs(p_WG[2] - hi))
    return math.hypot(horizontal, dz) <= ARM_REACH


class GraspPlanner:
    """Standoff, grasp and place configurations in a PlanningWorld."""

    def __init__(
        self, world: PlanningWorld, config: PlanningConfig, rng: np.random.Generator
    ) -> None:
        self.world = world
        self.config = config
        self.rng = rng
        self.ik = FetchIK()
        self.model = self.ik.model
        self.ik_budget = 0

    # -------------------------------------------------------------- helpers

    def _seeds(self, first: list[np.ndarray]) -> list[np.ndarray]:
        m = self.model
        seeds = list(first)
        for _ in range(max(0, self.config.ik_attempts - len(first))):
            q = m.ready.copy()
            lo, hi = m.lower[m.arm_torso], m.upper[m.arm_torso]
            lo, hi = np.maximum(lo, -2.5), np.minimum(hi, 2.5)
            q[m.arm_torso] = self.rng.uniform(lo, hi)
            seeds.append(q)
        return seeds

    def _solve(self, X_WG, q_fixed, seeds, accept, level: bool = False) -> np.ndarray | None:
        """IK within the budget; ``level`` first tries a level wrist (under shelf boards)."""
        if self.ik_budget <= 0:
            return None
        self.ik_budget -= len(seeds)
        if level:
            band = (-LEVEL_WRIST_BAND, LEVEL_WRIST_BAND)
            sol = self.ik.solve(X_WG, q_fixed, seeds, accept=accept, level_band=band)
            if sol is not None:
                return sol
        return self.ik.solve(X_WG, q_fixed, seeds, accept=accept)

    def stowed_at(self, base: np.ndarray, half_gap: float = 0.0) -> np.ndarray:
        return self.model.with_gripper(self.model.with_base(self.model.stow, base), half_gap)

    def base_free(self, base: np.ndarray, posture: np.ndarray | None = None) -> bool:
        """The robot at ``base`` is inside a room and collision-free, stowed or in ``posture``."""
        if self.world.catalog.room_at((float(base[0]), float(base[1]))) is None:
            return False
        q = self.stowed_at(base) if posture is None else self.model.with_base(posture, base)
        return self.world.is_free(q)

    @contextlib.contextmanager
    def robot_only(self) -> Iterator[None]:
        """Temporarily hide a held object (standoff checks are for the stowed robot alone)."""
        w = self.world
        if w.held is None:
            yield
            return
        with w.released(_FAR_AWAY):
            yield

    def _standoffs(
        self, rec: Receptacle, p_target: np.ndarray, posture: np.ndarray | None = None
    ) -> list[np.ndarray]:
        """Free standoffs, on the accessible sides first, then (fallback) the others."""
        names = tuple(sd.name for sd in free_sides(self.world.catalog, rec))
        laterals = (0.0, -0.15, 0.15, -0.3, 0.3)
        dist = self.config.standoff_distances
        cands = standoff_poses(rec, p_target, dist, laterals, names) if names else []
        others = tuple(n for n in ("+x", "-x", "+y", "-y") if n not in names)
        if others:
            cands += standoff_poses(rec, p_target, dist, laterals, others)
        return [b for b in cands if self.base_free(b, posture)]

    def _close_to(self, q_ref: np.ndarray):
        """IK acceptance for the short straight motions (approach, lift, lower, retreat):
        collision-free and within MAX_SHORT_MOTION_RAD of ``q_ref`` in every arm joint, so
        the joint-space line stays near the Cartesian one (another IK branch would sweep
        the hand sideways, through the object it just let go)."""
        idx = self.model.arm

        def accept(q: np.ndarray) -> bool:
            near = float(np.max(np.abs(np.asarray(q)[idx] - q_ref[idx]))) <= MAX_SHORT_MOTION_RAD
            return near and self.world.is_free(q)

        return accept

    def _edge_free(self, qa: np.ndarray, qb: np.ndarray) -> bool:
        step = self.config.edge_step_rad
        n = max(1, int(np.ceil(np.max(np.abs(qb - qa)) / step)))
        return all(self.world.is_free(qa + (qb - qa) * (k / n)) for k in range(n + 1))

    def _offset(self, X: RigidTransform, d_W: np.ndarray) -> RigidTransform:
        return RigidTransform(X.rotation(), X.translation() + d_W)

    def _ordered_candidates(self, kind: ObjectKind, rec: Receptacle | None) -> list[GraspCandidate]:
        cands = grasp_candidates(kind, clearance_margin=self.config.padding_m + 0.006)
        room_above = None if rec is None or rec.clearance is None else rec.clearance - kind.size[2]
        top_ok = room_above is None or room_above > 0.25
        if not top_ok:
            cands = [c for c in cands if not c.is_top]
        if rec is not None and rec.clearance is not None:
            # Under a board the forearm cannot come down from above: side grasps first.
            return sorted(cands, key=lambda c: 1 if c.is_top else 0)
        return sorted(cands, key=lambda c: 0 if c.is_top else 1)

    def lift_height(self, kind: ObjectKind, rec: Receptacle | None) -> float:
        if rec is None or rec.clearance is None:
            return self.config.lift_height_m
        room = rec.clearance - kind.size[2] - self.config.padding_m - 0.01
        return float(np.clip(room, 0.01, self.config.lift_height_m))

    # ---------------------------------------------------------------- pick

    def plan_pick(self, object_id: str, target: Receptacle | None = None) -> PickPlan:
        """Standoff and configurations to pick ``object_id`` from where it is now.

        With a ``target`` under a clearance (a shelf) side grasps come first:
        a top grasp cannot set the object down under a board.
        """
        w = self.world
        kind = w.kinds[w.catalog.object(object_id).kind]
        X_WO = w.object_pose(object_id)
        p_WO = X_WO.translation()
        rec = receptacle_under(w.catalog, tuple(p_WO), kind.size[2] / 2, tol=0.05)
        if rec is None:
            raise GraspFailure("unreachable", f"object '{object_id}' rests on no known receptacle")
        if p_WO[2] - kind.size[2] / 2 > self.config.max_reach_height_m:
            raise GraspFailure(
                "unreachable",
                f"object '{object_id}' on '{rec.id}' at {p_WO[2]:.2f} m is above the arm's reach",
            )
        standoffs = self._standoffs(rec, p_WO)
        if not standoffs:
            raise GraspFailure("unreachable", f"no free standoff pose next to '{rec.id}'")
        lift = self.lift_height(kind, rec)
        self.ik_budget = self.config.ik_budget
        candidates = self._ordered_candidates(kind, rec)
        if target is not None and target.clearance is not None:
            candidates = [c for c in candidates if not c.is_top] + [
                c for c in candidates if c.is_top
            ]
        for base in standoffs[: self.config.max_standoffs]:
            forward = np.array([math.cos(base[2]), math.sin(base[2]), 0.0])
            for cand in candidates:
                X_WG = X_WO.multiply(cand.X_OG)
                approach_W = X_WG.rotation().col(0)
                if not cand.is_top and float(approach_W @ forward) < 0.5:
                    continue
                if not within_reach(base, X_WG.translation()):
                    continue
                plan = self._try_pick(
                    object_id, cand, base, X_WO, X_WG, approach_W, lift, rec.clearance is not None
                )
                if plan is not None:
                    return plan
                if self.ik_budget <= 0:
                    break
        raise GraspFailure(
            "no_ik", f"no collision-free grasp of '{object_id}' on '{rec.id}' from any standoff"
        )

    def _try_pick(
        self, object_id, cand, base, X_WO, X_WG, approach_W, lift, under_board: bool = False
    ) -> PickPlan | None:
        w, m = self.world, self.model
        q_open = m.with_gripper(m.with_base(m.ready, base), cand.open_half_gap)
        level = not cand.is_top and under_board
        with w.without_object(object_id):
            q_grasp = self._solve(
                X_WG, q_open, self._seeds([m.ready, m.stow]), w.is_free, level=level
            )
        if q_grasp is None:
            return None
        X_pre = self._offset(X_WG, -approach_W * self.config.approach_distance_m)
        q_pre = self._solve(
            X_pre, q_open, [q_grasp] + self._seeds([])[:2], self._close_to(q_grasp), level
        )
        if q_pre is None:
            return None
        with w.without_object(object_id):
            if not self._edge_free(q_pre, q_grasp):
                return None
        q_closed = m.with_gripper(q_grasp, cand.closed_half_gap)
        X_lift = self._offset(X_WG, np.array([0.0, 0.0, lift]))
        with w.holding(object_id, cand.X_OG.inverse()):
            q_lift = self._solve(X_lift, q_closed, [q_closed], self._close_to(q_closed), level)
        if q_lift is None:
            return None
        with w.without_object(object_id):
            if not self._edge_free(q_closed, q_lift):
                return None
        return PickPlan(object_id, cand, base, q_pre, q_grasp, q_lift, X_WO)

    # ---------------------------------------------------------------- place

    def sample_placements(
        self, rec: Receptacle, kind: ObjectKind, exclude: str, count: int
    ) -> list[np.ndarray]:
        """Object centre positions on the free part of ``rec``'s surface (S-frame xy -> W)."""
        w = self.world
        radius = (
            0.5 * math.hypot(kind.size[0], kind.size[1])
            if kind.shape == "box"
            else kind.size[0] / 2
        )
        margin = radius + self.config.place_edge_margin_m
        hx, hy = rec.extent[0] / 2 - margin, rec.extent[1] / 2 - margin
        if hx < 0 or hy < 0:
            return []
        if rec.clearance is not None and rec.clearance < kind.size[2] + 0.03:
            return []
        others = []
        for o in w.catalog.objects:
            if o.id == exclude:
                continue
            p = w.object_pose(o.id).translation()
            ok = w.kinds[o.kind]
            r_other = 0.5 * math.hypot(ok.size[0], ok.size[1])
            u, v = world_to_surface(rec, (p[0], p[1]))
            if (
                abs(p[2] - rec.center[2]) < 0.5
                and abs(u) < rec.extent[0]
                and abs(v) < rec.extent[1]
            ):
                others.append((np.array(p[:2]), r_other))
        c, s = math.cos(rec.yaw), math.sin(rec.yaw)
        z = rec.center[2] + kind.size[2] / 2 + self.config.place_drop_m
        out = []
        for u, v in self._spot_candidates(rec, hx, hy, margin, count * 4):
            xy = np.array(rec.center[:2]) + np.array([c * u - s * v, s * u + c * v])
            if all(
                np.linalg.norm(xy - p) > r + radius + self.config.object_clearance_m
                for p, r in others
            ):
                out.append(np.array([xy[0], xy[1], z]))
            if len(out) >= count:
                break
        return out

    def _spot_candidates(
        self, rec: Receptacle, hx: float, hy: float, margin: float, count: int
    ) -> list[tuple[float, float]]:
        """Surface-frame (u, v) spots within ``place_edge_reach_m`` of an accessible edge.

        For each accessible side (scene_rules.accessible_sides; all four when
        the receptacle has none) the spots lie in the band between the edge
        margin and the reach depth: first the band's middle in line with the
        side's centre, then random spots in the bands (from the planner's rng),
        then a regular grid over the bands.
        """
        half = (rec.extent[0] / 2, rec.extent[1] / 2)
        lim = (hx, hy)
        sides = free_sides(self.world.catalog, rec) or None
        names = [sd.name for sd in sides] if sides else ["+x", "-x", "+y", "-y"]
        bands = []
        for name in names:
            axis = 0 if name[1] == "x" else 1
            sign = 1.0 if name[0] == "+" else -1.0
            inner = half[axis] - margin  # nearest the edge the object may be
            outer = max(-lim[axis], half[axis] - self.config.place_edge_reach_m)
            lo, hi = min(outer, inner), inner
            other = 1 - axis
            bands.append((axis, sign, lo, hi, lim[other]))
        spots: list[tuple[float, float]] = []

        def spot(axis: int, sign: float, depth: float, along: float) -> tuple[float, float]:
            uv = [0.0, 0.0]
            uv[axis] = sign * depth
            uv[1 - axis] = along
            return float(uv[0]), float(uv[1])

        for axis, sign, lo, hi, _ in bands:
            spots.append(spot(axis, sign, 0.5 * (lo + hi), 0.0))
        for _ in range(count):
            axis, sign, lo, hi, along_lim = bands[int(self.rng.integers(len(bands)))]
            spots.append(
                spot(axis, sign, self.rng.uniform(lo, hi), self.rng.uniform(-along_lim, along_lim))
            )
        # A regular grid over the bands last: finds the gaps on a crowded surface.
        for axis, sign, lo, hi, along_lim in bands:
            for depth in np.linspace(hi, lo, 5):
                for along in np.linspace(-along_lim, along_lim, 9):
                    spots.append(spot(axis, sign, float(depth), float(along)))
        return spots

    def plan_place(
        self, pick: PickPlan, receptacle_id: str, carry: np.ndarray | None = None
    ) -> PlacePlan:
        """Standoff and configurations to set the held object down on ``receptacle_id``.

        The planning world must hold the object (``PlanningWorld.attach``).
        ``carry`` (a Fetch q) is the posture the robot arrives in: standoffs
        where it (with the object) collides are skipped. Without it the
        stowed robot alone is checked.
        """
        w = self.world
        rec = w.catalog.receptacle(receptacle_id)
        kind = w.kinds[w.catalog.object(pick.object_id).kind]
        if rec.center[2] > self.config.max_reach_height_m:
            raise GraspFailure(
                "unreachable",
                f"receptacle '{rec.id}' at {rec.center[2]:.2f} m is above the arm's reach",
            )
        spots = self.sample_placements(rec, kind, pick.object_id, self.config.place_samples)
        if not spots:
            raise GraspFailure("unreachable", f"no free spot for '{pick.object_id}' on '{rec.id}'")
        cand = pick.candidate
        lift = self.lift_height(kind, rec)
        self.ik_budget = self.config.ik_budget
        # Standoffs per spot, best spot-standoff pairs first.
        if carry is not None:
            per_spot = [self._standoffs(rec, p, carry)[: self.config.max_standoffs] for p in spots]
        else:
            with self.robot_only():
                per_spot = [self._standoffs(rec, p)[: self.config.max_standoffs] for p in spots]
        for p_WO, standoffs in zip(spots, per_spot, strict=True):
            for base in standoffs:
                plan = self._try_place(pick, rec, cand, base, p_WO, lift)
                if plan is not None:
                    return plan
                if self.ik_budget <= 0:
                    break
            if self.ik_budget <= 0:
                break
        raise GraspFailure(
            "no_ik", f"no collision-free placement of '{pick.object_id}' on '{rec.id}'"
        )

    def _place_yaws(self, cand: GraspCandidate, base: np.ndarray) -> list[float]:
        forward_yaw = base[2]
        if cand.is_top:
            return [forward_yaw + k * math.pi / 2 for k in range(4)]
        approach_yaw = _yaw_of(cand.approach_O)
        return [forward_yaw - approach_yaw]

    def _try_place(self, pick, rec, cand, base, p_WO, lift) -> PlacePlan | None:
        """Place configurations; the planning world holds the object throughout."""
        w, m = self.world, self.model
        for yaw in self._place_yaws(cand, base):
            X_WO = RigidTransform(RollPitchYaw(0, 0, yaw), p_WO)
            X_WG = X_WO.multiply(cand.X_OG)
            if not within_reach(base, X_WG.translation()):
                continue
            approach_W = X_WG.rotation().col(0)
            q_closed = m.with_gripper(m.with_base(m.ready, base), cand.closed_half_gap)
            level = not cand.is_top and rec.clearance is not None
            q_place = self._solve(X_WG, q_closed, self._seeds([m.ready]), w.is_free, level)
            if q_place is None:
                continue
            X_pre = self._offset(X_WG, np.array([0.0, 0.0, lift]))
            q_pre = self._solve(X_pre, q_closed, [q_place], self._close_to(q_place), level)
            if q_pre is None or not self._edge_free(q_pre, q_place):
                continue
            # Release: fingers open, then back off along the approach axis.
            q_open = m.with_gripper(q_place, cand.open_half_gap)
            with w.released(X_WO), w.without_object(pick.object_id):
                if not w.is_free(q_open):
                    continue
                X_back = self._offset(X_WG, -approach_W * self.config.approach_distance_m)
                q_back = self._solve(X_back, q_open, [q_open], self._close_to(q_open), level)
                if q_back is None or not self._edge_free(q_open, q_back):
                    continue
            return PlacePlan(rec.id, base, X_WO, q_pre, q_place, q_back)
        return None


def upright_error(X_WO: RigidTransform) -> float:
    """Angle (rad) between the object's z axis and the world's z axis."""
    z = X_WO.rotation().col(2)
    return float(math.acos(np.clip(z[2], -1.0, 1.0)))


def yaw_rotation(yaw: float) -> RotationMatrix:
    return RotationMatrix.MakeZRotation(yaw)
