"""Moves planned before a goal, run first (``GoalPlan.prelude``; planners.pick_place).

Where no grasp of the goal's object is free from any standoff (:class:`NoGrasp`):
a close neighbour on its receptacle that blocks every grasp is moved aside on it
(:func:`move_neighbour_first`), or, for a shelf target, the object itself is set down
again turned so that a side grasp faces the robot, a regrasp (:func:`turn_first`).
Each takes ``plan_goal(w, cfg, q, goal, seed, key, m, **options)``, the planner of one
goal (``pick_place._plan_tilting``), and returns the goal's plan with the move as its
prelude, or None with the planning world as it was (a ``pick_place.GoalPlan``: not
imported here, pick_place imports this module).
"""

from __future__ import annotations

import hashlib

import numpy as np
from pact_drake.planners.collision import PlanningWorld
from pact_drake.planners.config import PlanningConfig
from pact_drake.planners.grasp import GraspFailure, GraspPlanner
from pact_drake.planners.grasp_geometry import footprint_radius, grasp_candidates
from pact_drake.planners.ompl_util import InvalidEndpoint, PlanningTimeout
from pact_drake.planners.retime import RetimeError
from pydrake.math import RigidTransform, RollPitchYaw

from pact_drake.catalog import receptacle_under
from pact_drake.fetch import FetchSpec
from pact_drake.world import Goal

# A neighbour standing this close (gap between the footprints' circles) may block every
# grasp of an object; at most MAX_BLOCKERS of them, nearest first, are tried as the
# one to move aside, and the moved one keeps GRASP_ROOM_M clear of the object's circle.
BLOCKER_GAP_M = 0.08
MAX_BLOCKERS = 2
GRASP_ROOM_M = 0.08


def stable_hash(text: str) -> int:
    """A process-independent 64-bit hash of ``text`` (seeds per goal key)."""
    return int.from_bytes(hashlib.sha256(text.encode()).digest()[:8], "little")


class NoGrasp(Exception):
    """No grasp of the goal's object from any standoff (``failure``, reason no_ik)."""

    def __init__(self, failure: GraspFailure) -> None:
        self.failure = failure
        super().__init__(str(failure))


def resting_on(world: PlanningWorld, object_id: str):
    """The receptacle ``object_id`` rests on in the planning world (None: none)."""
    kind = world.kinds[world.catalog.object(object_id).kind]
    p = world.object_pose(object_id).translation()
    return receptacle_under(world.catalog, tuple(p), kind.size[2] / 2, tol=0.05)


def close_neighbours(world: PlanningWorld, object_id: str) -> list[str]:
    """Objects on ``object_id``'s receptacle whose footprint circles come within
    ``BLOCKER_GAP_M`` of its own, nearest first (at most ``MAX_BLOCKERS``)."""
    rec = resting_on(world, object_id)
    if rec is None:
        return []
    kinds, catalog = world.kinds, world.catalog
    p = world.object_pose(object_id).translation()
    r = footprint_radius(kinds[catalog.object(object_id).kind])
    near = []
    for o in catalog.objects:
        if o.id == object_id:
            continue
        p_o = world.object_pose(o.id).translation()
        d = float(np.linalg.norm(p_o[:2] - p[:2]))
        if d - r - footprint_radius(kinds[o.kind]) >= BLOCKER_GAP_M:
            continue
        on = resting_on(world, o.id)
        if on is not None and on.id == rec.id:
            near.append((round(d, 6), o.id))
    return [i for _, i in sorted(near)[:MAX_BLOCKERS]]


def move_neighbour_first(w: PlanningWorld, cfg: PlanningConfig, q: np.ndarray, goal: Goal,
                         seed: int, key: str, m: FetchSpec, plan_goal):
    """Every grasp of the goal's object met the scene: where a close neighbour on its
    receptacle is what blocks it (the object's grasp found with that neighbour taken
    away), plan moving the neighbour aside on its receptacle (clear of the object's
    grasp room), then the goal from there. The goal's plan carries the move as its
    ``prelude`` and says so in its notes. None when no neighbour blocks or either plan
    is not found (the planning world is then as it was)."""
    target = w.catalog.receptacle(goal.receptacle)
    poses = {o.id: w.object_pose(o.id) for o in w.catalog.objects}
    p = poses[goal.object_id].translation()
    room = footprint_radius(w.kinds[w.catalog.object(goal.object_id).kind]) + GRASP_ROOM_M
    rng = np.random.default_rng(np.random.SeedSequence([seed, stable_hash(f"{key}/blockers")]))
    for other in close_neighbours(w, goal.object_id):
        with w.without_object(other):
            try:
                GraspPlanner(w, cfg, rng).plan_pick(goal.object_id, target=target)
            except GraspFailure:
                continue  # it is not (alone) what blocks the grasp
        aside = Goal("pick_place", other, resting_on(w, other).id)
        found = _prelude_then_goal(w, cfg, q, goal, seed, key, m, plan_goal, poses, aside,
                                   f"{key}/aside:{other}", keep_away=((p[:2], room),))
        if found is None:
            continue
        prelude, plan = found
        moved = prelude.place.X_WO.translation()
        where = prelude.placed_goal.receptacle
        plan.prelude = prelude
        how = f" ({prelude.note})" if prelude.notes else ""
        plan.notes.insert(0, (
            f"moved '{other}' aside on '{where}' first, to ({moved[0]:.2f}, {moved[1]:.2f}){how}: "
            f"every grasp of '{goal.object_id}' met it"))
        return plan
    return None


def turn_first(w: PlanningWorld, cfg: PlanningConfig, q: np.ndarray, goal: Goal, seed: int,
               key: str, m: FetchSpec, plan_goal):
    """No grasp of the goal's object suits its shelf target (a side grasp, or a top one
    with room under the board) from any standoff, e.g. a tall box whose side grasps
    come in along the counter: a regrasp. Plan setting it down again on its receptacle
    (picked in any grasp) turned so that a side grasp faces the standoff, then the goal
    from there; the turn is the goal plan's ``prelude``, said in its notes. None when
    the kind has no side grasp, the target no board, the object rests under a board or
    either plan is not found (the planning world is then as it was)."""
    target = w.catalog.receptacle(goal.receptacle)
    rec = resting_on(w, goal.object_id)
    kind = w.kinds[w.catalog.object(goal.object_id).kind]
    if target.clearance is None or rec is None or rec.clearance is not None \
            or not any(c.is_side for c in grasp_candidates(kind)):
        return None
    poses = {o.id: w.object_pose(o.id) for o in w.catalog.objects}
    turn = Goal("pick_place", goal.object_id, rec.id)
    found = _prelude_then_goal(w, cfg, q, goal, seed, key, m, plan_goal, poses, turn,
                               f"{key}/turn", side_grasp_facing=True)
    if found is None:
        return None
    prelude, plan = found
    p = prelude.place.X_WO.translation()
    yaw = RollPitchYaw(prelude.place.X_WO.rotation()).yaw_angle()
    plan.prelude = prelude
    where = prelude.placed_goal.receptacle
    plan.notes.insert(0, (
        f"set '{goal.object_id}' down on '{where}' first, turned to {np.degrees(yaw):.0f} deg "
        f"at ({p[0]:.2f}, {p[1]:.2f}), picked in '{prelude.pick.candidate.name}': no grasp of "
        f"it for '{goal.receptacle}' faced the robot"))
    return plan


def _prelude_then_goal(w: PlanningWorld, cfg: PlanningConfig, q: np.ndarray, goal: Goal,
                       seed: int, key: str, m: FetchSpec, plan_goal,
                       poses: dict[str, RigidTransform], first: Goal, first_key: str,
                       **options):
    """(prelude, goal plan): ``first`` planned with ``options``, then ``goal`` from where
    its motion ends; None, with every object back at ``poses``, where either fails."""
    try:
        prelude = plan_goal(w, cfg, q, first, seed, first_key, m, **options)
        traj = prelude.segments[-1].trajectory
        q_after = traj.value(traj.end_time()).ravel()
        return prelude, plan_goal(w, cfg, q_after, goal, seed, key, m)
    except (GraspFailure, NoGrasp, PlanningTimeout, InvalidEndpoint, RetimeError):
        restore(w, poses)
        return None


def restore(w: PlanningWorld, poses: dict[str, RigidTransform]) -> None:
    """Put every object back at ``poses``, the hand empty."""
    if w.held is not None:
        w.detach(poses[w.held.object_id])
    for object_id, X in poses.items():
        w.set_object_pose(object_id, X)
