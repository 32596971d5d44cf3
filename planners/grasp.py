"""Grasp and place configurations: base standoffs, candidates and IK.

``GraspPlanner.plan_pick`` turns "pick object O" into a base standoff pose
and four Fetch configurations (pre-grasp, grasp, lift) whose grasp-frame
poses come from the object's primitive shape (planners.grasp_geometry), each
solved by Drake IK and accepted only if collision-free in the planning world.
``plan_place`` samples placements on the target receptacle's free surface
(away from other objects, under its clearance), with standoff poses on its
accessible sides, and solves pre-place, place and retreat.

Both searches go in two bounded tiers. The first is the cheap one that
usually works: standoffs lined up with the target (small lateral offsets) and,
for a place, spots near an accessible edge. When it fails, the second widens
it with its own IK budget: standoffs farther to the side (the person may stand
where the robot would), and for a place the whole free surface
(planners.surface.SurfaceMap: oriented footprints of the objects and the
person's body, several yaws). What the second tier did is said in
``GraspPlanner.notes``. Flat objects are grasped with the finger padding
lowered near their support (planners.finger_padding).

Under a shelf board the hand and the held object move in and out as chains of
short straight joint motions (``_slide_out``): the open hand comes in from in
front of the shelf, the lifted object slides out past the front edge, a placed
object slides in from outside and the open hand backs out, so the arm planner
plans only between open-space configurations. Each chain goes as far as the arm
reaches from the standoff; a placement whose chains clear the edge is preferred.
"""

from __future__ import annotations

import contextlib
import math
from collections.abc import Iterator

import numpy as np
from pact_drake.planners.collision import _FAR_AWAY, PlanningWorld
from pact_drake.planners.config import PlanningConfig
from pact_drake.planners.finger_padding import fine_fingers
from pact_drake.planners.grasp_geometry import (
    GraspCandidate,
    depth_inside,
    footprint_radius,
    free_sides,
    grasp_candidates,
    offset_pose,
    place_yaws,
    side_grasp_faces,
    standoff_poses,
    top_grasp_fits,
    untried,
    within_reach,
)
from pact_drake.planners.grasp_pitched import PitchedMixin
from pact_drake.planners.grasp_plans import GraspFailure, PickPlan, PlacePlan
from pact_drake.planners.grasp_release import FINGERTIP_REACH_M, UNDER_BOARD_LIFT_M, ReleaseMixin
from pact_drake.planners.grasp_slides import (
    INSERT_MARGIN_M,
    SLIDE_STEP_M,
    SlideMixin,
    out_direction,
)
from pact_drake.planners.ik import FetchIK
from pact_drake.planners.ompl_util import path_valid
from pact_drake.planners.person_check import best_standoffs, person_blocks
from pact_drake.planners.surface import SurfaceMap, edge_band_spots
from pydrake.math import RigidTransform, RollPitchYaw

from pact_drake.catalog import receptacle_under
from pact_drake.world import ObjectKind, Receptacle

LEVEL_WRIST_BAND = 0.04  # wrist height band around the grasp frame under a board (m)
MAX_SHORT_MOTION_RAD = 1.0  # most any arm joint may turn in a 10 cm straight motion
IK_SOLUTIONS_TRIED = 3  # grasp/place IK solutions tried before the next candidate
PLACE_TRIES_AFTER_FALLBACK = 6  # placements tried for full slides once a fallback is found
LATERALS_M = (0.0, -0.15, 0.15, -0.3, 0.3)  # standoff offsets along a side, first tier
WIDE_LATERALS_M = (-0.45, 0.45, -0.6, 0.6)  # second tier (the person may stand in front)
FREE_SPOTS = 10  # whole-surface spots tried by a placement's second tier


class GraspPlanner(ReleaseMixin, SlideMixin, PitchedMixin):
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
        self.seed_postures: list[np.ndarray] = []  # first IK seeds of the current pick/place
        self.notes: list[str] = []  # what the second tiers did, for the GoalPlan
        self.skip_bases: list[np.ndarray] = []  # place standoffs not to use again
        # Circles (world xy, radius) a placement keeps clear (another object's grasp room).
        self.keep_away: tuple[tuple[np.ndarray, float], ...] = ()
        # Placements only at yaws where one of the object's side grasps faces the place
        # standoff (the object turned so it can be picked again in a side grasp).
        self.side_grasp_facing = False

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

    def _solve(
        self, X_WG, q_fixed, seeds, accept, level: bool = False, nominal=None,
        hold_torso: bool = False,
    ) -> np.ndarray | None:
        """IK within the budget; ``level`` first tries a level wrist (under shelf boards).
        ``nominal``: the posture the solution stays near (default: Fetch's ready pose);
        ``hold_torso``: the torso stays at ``q_fixed``'s height."""
        if self.ik_budget <= 0:
            return None
        self.ik_budget -= len(seeds)
        options = {"accept": accept, "nominal": nominal, "hold_torso": hold_torso}
        if level:
            band = (-LEVEL_WRIST_BAND, LEVEL_WRIST_BAND)
            sol = self.ik.solve(X_WG, q_fixed, seeds, level_band=band, **options)
            if sol is not None:
                return sol
        return self.ik.solve(X_WG, q_fixed, seeds, **options)

    def _solve_near(self, X_WG, q_fixed, q_ref, level: bool) -> np.ndarray | None:
        """IK for the end of a short straight motion from ``q_ref``: seeded at and
        pulled towards ``q_ref``, accepted only near it (``_close_to``). The torso
        (slow: 0.1 m/s) is held where ``q_fixed`` has it, else moves too."""
        accept = self._close_to(q_ref)
        for hold in (True, False):
            q = self._solve(X_WG, q_fixed, [q_ref], accept, level, nominal=q_ref, hold_torso=hold)
            if q is not None:
                return q
        return None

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
        self, rec: Receptacle, p_target: np.ndarray, posture: np.ndarray | None = None,
        laterals: tuple[float, ...] = LATERALS_M,
    ) -> list[np.ndarray]:
        """Free standoffs, on the accessible sides first, then (fallback) the others."""
        names = tuple(sd.name for sd in free_sides(self.world.catalog, rec))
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
        """The straight joint-space motion ``qa`` -> ``qb`` is free (batched checks)."""
        valid = self.world.validity(qa, np.arange(len(qa)))
        return path_valid(np.vstack([qa, qb]), valid, self.config.edge_step_rad)

    def _ordered_candidates(
        self, kind: ObjectKind, rec: Receptacle | None, tilted: bool = False
    ) -> list[GraspCandidate]:
        """Usable grasps, best first; tilted ones (last) only under a board or with
        ``tilted`` (a shelf target)."""
        cands = grasp_candidates(kind, clearance_margin=self.config.padding_m + 0.006)
        if not top_grasp_fits(kind, rec):
            cands = [c for c in cands if not c.is_top]
        board = rec is not None and rec.clearance is not None
        if not (board or tilted):
            cands = [c for c in cands if not c.is_tilted]
        if board:
            # Under a board the forearm cannot come down from above: side grasps first.
            return sorted(cands, key=lambda c: 2 if c.is_tilted else 1 if c.is_top else 0)
        return sorted(cands, key=lambda c: 2 if c.is_tilted else 0 if c.is_top else 1)

    def lift_height(self, kind: ObjectKind, rec: Receptacle | None) -> float:
        if rec is None or rec.clearance is None:
            return self.config.lift_height_m
        room = rec.clearance - kind.size[2] - self.config.padding_m - 0.01
        return float(np.clip(room, 0.01, self.config.lift_height_m))

    # ---------------------------------------------------------------- pick

    def plan_pick(
        self,
        object_id: str,
        target: Receptacle | None = None,
        arriving: np.ndarray | None = None,
        skip_bases: list[np.ndarray] = (),
        only_tilted: bool = False,
    ) -> PickPlan:
        """Standoff and configurations to pick ``object_id`` from where it is now.

        With a ``target`` under a clearance (a shelf) side grasps come first:
        a top grasp cannot set the object down under a board. ``arriving`` (a
        Fetch q) is the arm posture the robot comes in with: the first IK seed,
        so the grasp tends to lie on its branch (a shorter arm motion).
        ``skip_bases``: standoffs already tried (the motion to them failed): none
        within 5 cm of them is used. ``only_tilted``: tilted grasps only (the goal is
        planned again that way when a top grasp found no placement under a board).
        """
        self.seed_postures = [] if arriving is None else [np.asarray(arriving, float)]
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
        lift = self.lift_height(kind, rec)
        shelf_target = target is not None and target.clearance is not None
        candidates = self._ordered_candidates(kind, rec, tilted=shelf_target)
        groups = [[c for c in candidates if not c.is_tilted]]
        if shelf_target:
            # A shelf target takes the object in a side grasp: every standoff is tried
            # with side grasps first, and a top grasp only if it fits under the board.
            groups = [
                [c for c in candidates if c.is_side],
                [c for c in candidates if c.is_top and top_grasp_fits(kind, target)],
            ]
        # Last, with their own IK budget: tilted grasps (a flat object under a board or
        # for one) and, under a board, side grasps coming in sideways inside the shelf.
        last = [c for c in candidates if c.is_tilted
                or (c.is_side and rec.clearance is not None)]
        any_standoff = False
        for laterals in (LATERALS_M, WIDE_LATERALS_M):  # the second tier: farther aside
            standoffs = untried(self._standoffs(rec, p_WO, laterals=laterals),
                                skip_bases)[: self.config.max_standoffs]
            any_standoff = any_standoff or bool(standoffs)
            self.ik_budget = self.config.ik_budget
            passes = [(group, False) for group in groups] + [(last, True)] * bool(last)
            if only_tilted:
                passes = [([c for c in last if c.is_tilted], True)]
            for group, sideways in passes:
                if sideways:
                    self.ik_budget = self.config.ik_budget
                for base in standoffs:
                    plan = self._pick_from(object_id, group, base, X_WO, lift, rec, sideways)
                    if plan is not None:
                        if laterals is WIDE_LATERALS_M:
                            self._note_wide("pick", object_id, rec, p_WO, base)
                        return plan
                    if self.ik_budget <= 0:
                        break
        if not only_tilted and (plan := self._pick_pitched(object_id, rec, X_WO, lift, skip_bases)):
            return plan
        self._raise_if_person_blocks(rec, p_WO, f"picking '{object_id}'")
        if not any_standoff:
            raise GraspFailure("unreachable", f"no free standoff pose next to '{rec.id}'")
        raise GraspFailure(
            "no_ik", f"no collision-free grasp of '{object_id}' on '{rec.id}' from any standoff"
        )

    def _raise_if_person_blocks(self, rec: Receptacle, p: np.ndarray, doing: str) -> None:
        """GraspFailure("person_in_the_way") when the person stands at the best standoffs."""
        if person_blocks(self.world, self.config, rec, p, self.stowed_at):
            spots = [b[:2] for b in best_standoffs(self.world, self.config, rec, p)] + [p[:2]]
            raise GraspFailure(
                "person_in_the_way",
                f"the person stands where the robot must work at '{rec.id}' ({doing}) and "
                "no other standoff works",
                tuple((float(x), float(y)) for x, y in spots),
            )

    def _note_wide(self, what: str, object_id: str, rec: Receptacle, p: np.ndarray, base) -> None:
        """Say that a second-tier standoff was used, and whether the person was the cause."""
        why = (
            "the person stands at the usual standoffs"
            if person_blocks(self.world, self.config, rec, p, self.stowed_at)
            else "no usual standoff worked"
        )
        self.notes.append(
            f"{what} '{object_id}' at '{rec.id}' from another standoff "
            f"({base[0]:.2f}, {base[1]:.2f}): {why}"
        )

    def _pick_from(
        self, object_id, candidates, base, X_WO, lift, rec, sideways: bool = False
    ) -> PickPlan | None:
        """The first of ``candidates`` that picks the object from standoff ``base``.

        A side or tilted grasp must come in facing the robot (its horizontal approach
        within 60 degrees of the base's heading); ``sideways``: only the tilted ones
        that do, and those coming in from the side (up to 100 degrees off), which slide
        out of the shelf towards the robot (``_out_from_under``)."""
        forward = np.array([math.cos(base[2]), math.sin(base[2]), 0.0])
        for cand in candidates:
            X_WG = X_WO.multiply(cand.X_OG)
            approach_W = np.array(X_WG.rotation().col(0))
            if not cand.is_top:
                h = approach_W * np.array([1.0, 1.0, 0.0])
                facing = float(h @ forward) / max(float(np.linalg.norm(h)), 1e-9)
                if facing < (-0.2 if sideways else 0.5):
                    continue
                if sideways and cand.is_side and not cand.is_pitched and facing >= 0.5:
                    continue  # tried in the earlier pass
            if not within_reach(base, X_WG.translation()):
                continue
            with fine_fingers(self.world, cand.flat):
                plan = self._try_pick(object_id, cand, base, X_WO, X_WG, approach_W, lift, rec)
            if plan is not None or self.ik_budget <= 0:
                return plan
        return None

    def _solutions(self, X_WG, q_fixed, seeds, accept, level: bool) -> Iterator[np.ndarray]:
        """Distinct IK solutions, one seed at a time (at most ``IK_SOLUTIONS_TRIED``).

        The first solution may sit at joint limits where the short straight motions
        from it have no nearby solution; the caller then goes on to the next.
        """
        found: list[np.ndarray] = []
        for seed in seeds:
            q = self._solve(X_WG, q_fixed, [seed], accept, level)
            if q is None:
                if self.ik_budget <= 0:
                    return
                continue
            if any(np.max(np.abs(q - other)) < 0.05 for other in found):
                continue
            found.append(q)
            yield q
            if len(found) >= IK_SOLUTIONS_TRIED:
                return

    def _try_pick(
        self, object_id, cand, base, X_WO, X_WG, approach_W, lift, rec: Receptacle
    ) -> PickPlan | None:
        """Grasp, approach and lift configurations from standoff ``base``.

        Under a shelf board a level side grasp facing the robot has the open hand come
        in from in front of the shelf (the pre-grasp has the fingertips clear of the
        front edge) and the lifted object slide out past the edge
        (``PickPlan.extraction``). Other grasps under a board (top, tilted, sideways)
        back off the object a little, then slide out towards the robot
        (``_out_from_under``), and lift only ``UNDER_BOARD_LIFT_M``.
        """
        w, m = self.world, self.model
        q_open = m.with_gripper(m.with_base(m.ready, base), cand.open_half_gap)
        level = cand.is_side and rec.clearance is not None
        back = -np.asarray(approach_W, float)
        forward = np.array([math.cos(base[2]), math.sin(base[2]), 0.0])
        facing = level and float(approach_W @ forward) >= 0.5
        modes = [mode for mode, use in (
            ("straight", rec.clearance is None or cand.is_top or facing),
            ("under", rec.clearance is not None and not facing)) if use]
        approach = self.config.approach_distance_m
        if level:
            out = depth_inside(rec, X_WG.translation(), back) + FINGERTIP_REACH_M
            approach = max(approach, out + INSERT_MARGIN_M)
        seeds = self._seeds([*self.seed_postures, m.ready, m.stow])
        grasps = self._solutions(X_WG, q_open, seeds, w.is_free, level)
        while True:
            with w.without_object(object_id):
                q_grasp = next(grasps, None)
            if q_grasp is None:
                return None
            for mode in modes:
                with w.without_object(object_id):
                    if mode == "straight":
                        slid = self._slide_out(X_WG, q_grasp, back, approach, level,
                                               minimum=self.config.approach_distance_m)
                    else:
                        kind = w.kinds[w.catalog.object(object_id).kind]
                        slid = self._out_from_under(rec, base, X_WG, q_grasp, cand, kind, level)
                    if slid is None or not w.is_free(slid[0][-1]):
                        continue
                rise = lift if mode == "straight" or level else min(lift, UNDER_BOARD_LIFT_M)
                plan = self._lift_from(object_id, cand, base, X_WO, X_WG, q_grasp, slid[0],
                                       rise, rec, back if mode == "straight" else None, level)
                if plan is not None:
                    return plan

    def _lift_from(self, object_id, cand, base, X_WO, X_WG, q_grasp, chain, rise, rec,
                   back, level) -> PickPlan | None:
        """Close, lift by ``rise`` and (under a board) slide the object out: along
        ``back``, or (None) towards the robot (``out_direction``)."""
        w, m = self.world, self.model
        approach_path = np.vstack([chain[-2::-1], q_grasp[None]])
        q_closed = m.with_gripper(q_grasp, cand.closed_half_gap)
        X_lift = offset_pose(X_WG, np.array([0.0, 0.0, rise]))
        with w.holding(object_id, cand.X_OG.inverse()):
            q_lift = self._solve_near(X_lift, q_closed, q_closed, level)
        if q_lift is None:
            return None
        with w.without_object(object_id):
            if not self._edge_free(q_closed, q_lift):
                return None
        extraction = None
        if rec.clearance is not None and (level or back is None):
            kind = w.kinds[w.catalog.object(object_id).kind]
            out = back if back is not None else out_direction(
                w.catalog, rec, base, X_WO.translation())
            dist = depth_inside(rec, X_WO.translation(), out) + footprint_radius(kind)
            with w.holding(object_id, cand.X_OG.inverse()):
                slide, _ = self._slide_out(X_lift, q_lift, out, dist + INSERT_MARGIN_M, level, 0.0)
            extraction = slide if len(slide) else None
        return PickPlan(object_id, cand, base, chain[-1], approach_path, q_lift, X_WO, extraction)

    # ---------------------------------------------------------------- place

    def sample_placements(
        self, rec: Receptacle, kind: ObjectKind, exclude: str, count: int
    ) -> list[np.ndarray]:
        """Object centre positions near an accessible edge of ``rec`` (surface.edge_band_spots),
        clear of ``keep_away``."""
        return edge_band_spots(self.world, self.config, rec, kind, exclude, count, self.rng,
                               self.keep_away)

    def plan_place(
        self, pick: PickPlan, receptacle_id: str, carry: np.ndarray | None = None,
        skip_bases: list[np.ndarray] = (),
    ) -> PlacePlan:
        """Standoff and configurations to set the held object down on ``receptacle_id``.

        The planning world must hold the object (``PlanningWorld.attach``).
        ``carry`` (a Fetch q) is the posture the robot arrives in: standoffs
        where it (with the object) collides are skipped. Without it the
        stowed robot alone is checked. ``carry`` is also the first IK seed.
        ``skip_bases``: standoffs already tried (the motion to them failed).
        """
        self.skip_bases = [np.asarray(b, float) for b in skip_bases]
        w = self.world
        self.seed_postures = [] if carry is None else [np.asarray(carry, float)]
        rec = w.catalog.receptacle(receptacle_id)
        kind = w.kinds[w.catalog.object(pick.object_id).kind]
        if rec.center[2] > self.config.max_reach_height_m:
            raise GraspFailure(
                "unreachable",
                f"receptacle '{rec.id}' at {rec.center[2]:.2f} m is above the arm's reach",
            )
        first = self.sample_placements(rec, kind, pick.object_id, self.config.place_samples)
        plan = self._place_tier(pick, rec, [(p, []) for p in first], carry, None, (LATERALS_M,))
        if plan is not None:
            return plan
        # Second tier: the whole free surface, several yaws, standoffs farther aside too.
        smap = SurfaceMap(w, self.config, rec, kind, pick.object_id, self.keep_away)
        spots = smap.free_spots(self.rng, FREE_SPOTS)
        plan = self._place_tier(
            pick, rec, spots, carry, smap.fits, (LATERALS_M, WIDE_LATERALS_M)
        )
        if plan is not None:
            p = plan.X_WO.translation()
            why = (
                "the person stands at the usual standoffs"
                if person_blocks(w, self.config, rec, plan.X_WO.translation(), self.stowed_at)
                else "no spot near its edge worked"
            )
            self.notes.append(
                f"place '{pick.object_id}' on '{rec.id}' at ({p[0]:.2f}, {p[1]:.2f}) found by "
                f"the whole-surface search ({why})"
            )
            return plan
        if not first and not spots:
            raise GraspFailure("unreachable", f"no free spot for '{pick.object_id}' on '{rec.id}'")
        centre = np.array([*rec.center[:2], rec.center[2]])
        self._raise_if_person_blocks(rec, centre, f"placing '{pick.object_id}'")
        raise GraspFailure(
            "no_ik", f"no collision-free placement of '{pick.object_id}' on '{rec.id}'"
        )

    def _place_tier(
        self, pick: PickPlan, rec: Receptacle, spots: list[tuple[np.ndarray, list[float]]],
        carry: np.ndarray | None, fits, lateral_sets: tuple[tuple[float, ...], ...],
    ) -> PlacePlan | None:
        """The first placement over ``spots`` (p_WO, extra yaws) with its own IK budget.

        Standoffs per spot come from ``lateral_sets`` in turn (computed when the spot is
        reached); ``fits(p_WO, yaw)`` (None: any yaw) filters the object's yaws. Under a
        board, a placement whose slides in and out stop short of the shelf's edge (the
        arm planner must then thread the object in) is kept as a fallback while a few
        more tries look for one that clears the edge.
        """
        kind = self.world.kinds[self.world.catalog.object(pick.object_id).kind]
        lift = self.lift_height(kind, rec)
        self.ik_budget = self.config.ik_budget
        fallback, tries_left = None, PLACE_TRIES_AFTER_FALLBACK
        for p_WO, yaws in spots:
            standoffs = []
            for laterals in lateral_sets:
                if carry is not None:
                    standoffs += self._standoffs(rec, p_WO, carry, laterals)
                else:
                    with self.robot_only():
                        standoffs += self._standoffs(rec, p_WO, laterals=laterals)
            for base in untried(standoffs, self.skip_bases)[: self.config.max_standoffs]:
                plan = self._try_place(pick, rec, pick.candidate, base, p_WO, lift, fits, yaws)
                if plan is not None and plan.slides_complete:
                    return plan
                fallback = fallback or plan
                tries_left -= fallback is not None
                if self.ik_budget <= 0 or tries_left <= 0:
                    return fallback
        return fallback

    def _try_place(
        self, pick, rec, cand, base, p_WO, lift, fits=None, extra_yaws=()
    ) -> PlacePlan | None:
        """Place configurations; the planning world holds the object throughout."""
        w, m = self.world, self.model
        level = cand.is_side and rec.clearance is not None
        modes = [mode for mode, use in (
            ("straight", rec.clearance is None or cand.is_side or cand.is_top),
            ("under", rec.clearance is not None and not cand.is_side)) if use]
        sides = [c for c in grasp_candidates(self.world.kinds[
            self.world.catalog.object(pick.object_id).kind]) if c.is_side] \
            if self.side_grasp_facing else []
        for yaw in place_yaws(cand, base[2], list(extra_yaws)):
            if fits is not None and not fits(p_WO, yaw):
                continue
            if self.side_grasp_facing and not side_grasp_faces(sides, yaw, base[2]):
                continue
            X_WO = RigidTransform(RollPitchYaw(0, 0, yaw), p_WO)
            X_WG = X_WO.multiply(cand.X_OG)
            if not within_reach(base, X_WG.translation()):
                continue
            approach_W = np.array(X_WG.rotation().col(0))
            q_closed = m.with_gripper(m.with_base(m.ready, base), cand.closed_half_gap)
            seeds = self._seeds([*self.seed_postures, m.ready])
            for q_place in self._solutions(X_WG, q_closed, seeds, w.is_free, level):
                for mode in modes:
                    release = self._release_from if mode == "straight" else self._release_under
                    plan = release(pick, rec, cand, base, X_WO, X_WG, approach_W, q_place,
                                   lift, level)
                    if plan is not None:
                        return plan
        return None

    def _release_under(
        self, pick, rec, cand, base, X_WO, X_WG, approach_W, q_place, lift, level
    ) -> PlacePlan | None:
        """A top or tilted grasp's place under a board: the object slides in towards the
        spot ``UNDER_BOARD_LIFT_M`` above it and is lowered; the open hand backs off
        and slides out towards the robot (``_out_from_under``)."""
        w, m = self.world, self.model
        X_pre = offset_pose(X_WG, np.array([0.0, 0.0, min(lift, UNDER_BOARD_LIFT_M)]))
        q_pre = self._solve_near(X_pre, q_place, q_place, level)
        if q_pre is None or not self._edge_free(q_pre, q_place):
            return None
        q_open = m.with_gripper(q_place, cand.open_half_gap)
        with w.released(X_WO), w.without_object(pick.object_id):
            if not w.is_free(q_open):
                return None
            kind = w.kinds[w.catalog.object(pick.object_id).kind]
            slid = self._out_from_under(rec, base, X_WG, q_open, cand, kind, level)
        if slid is None:
            return None
        out = out_direction(w.catalog, rec, base, X_WO.translation())
        dist = depth_inside(rec, X_WO.translation(), out) + footprint_radius(kind)
        chain, inserted = self._slide_out(X_pre, q_pre, out, dist + INSERT_MARGIN_M, level, 0.0)
        return PlacePlan(rec.id, base, X_WO, q_pre, q_place, slid[0],
                         chain[::-1] if len(chain) else None,
                         slides_complete=slid[1] and inserted)


__all__ = ["FINGERTIP_REACH_M", "SLIDE_STEP_M", "GraspFailure", "GraspPlanner", "PickPlan",
           "PlacePlan"]
