"""The plan of one pick-and-place goal, assembled from the planners.

For a goal (pick_place, or bring_to_person: both carry ``object_id`` to
``receptacle``) :func:`plan_goal` plans, in a planning world mirroring the
station's current state: the pick standoff and grasp IK, the place spot,
standoff and IK, then the motions: navigate (the torso rising on the way),
open, pre-grasp, approach, close, lift, carry posture, transport (navigate
holding), pre-place, lower, release, retreat, travel posture, each timed by
TOPP-RA and densely collision-checked. The carry posture is chosen before the
place standoff (the standoff must be free for the robot carrying the object in
it). Between the goals of an assistance the arm travels in that carry posture,
empty (out of the tuck, so the next pre-grasp is a short arm motion; where the
base cannot plan with it, the arm stows first); :func:`plan_stow` plans the
stow after the last goal, the torso left at (at least) the untuck height: the
torso moves at only 0.1 m/s. A planning failure raises :class:`GoalFailure`
with the outcome's reason (not_found, no_ik, unreachable, planning_timeout,
collision).

Where the motion to a pick standoff (navigate, pre-grasp) or to a place
standoff (transport, pre-place) is not found, the grasp planner is asked for
another standoff, skipping those tried (at most ``PICK_RETRIES`` /
``PLACE_RETRIES`` more); the notes say so. When the target receptacle has no
free placement, the robot sets the object
down on another receptacle of the same kind in the same room (nearest the
target first, at most ``MAX_SUBSTITUTES``): ``GoalPlan.substitute_receptacle``
names it and ``GoalPlan.notes`` says why, with whatever else the grasp
planner's second tiers did (another standoff, the whole-surface search).

Where no grasp of the object is free from any standoff and a close neighbour on
its receptacle is what blocks it (the grasp is found with that neighbour taken
away: a taller box a few centimetres beside it meets the palm), the robot first
moves the neighbour aside on its receptacle, clear of the object's grasp room,
then does the goal: both plans are found before anything moves, and the goal's
``GoalPlan.prelude`` holds the move (the executor runs it first). Where no neighbour
is the cause and the target is a shelf (side grasps, or a top grasp with room under
its board), the object is regrasped: set down again on its receptacle, turned so
that a side grasp faces the standoff (``GraspPlanner.side_grasp_facing``), then the
goal from there, the turn as the prelude. Where a top grasp finds no placement
under the target's board, the goal is planned once more in a tilted grasp, for a
flat object or a low one whose top edge the tilted palm clears. Where no carry
posture straight ahead of the pick standoff is free (the person stands in front),
the carry spots to either side are tried.

The planning world is left in whatever attach state planning reached: the
caller re-syncs it from the station afterwards.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field, replace

import numpy as np
from pact_drake.planners.arm_planner import UNTUCK_TORSO, ArmPlanner
from pact_drake.planners.base_planner import BasePlanner
from pact_drake.planners.carry import CARRY_ASIDE_M, CARRY_SPOTS, carry_posture, turned_to_heading
from pact_drake.planners.collision import PlanningWorld
from pact_drake.planners.config import PlanningConfig
from pact_drake.planners.finger_padding import fine_fingers
from pact_drake.planners.grasp import GraspFailure, GraspPlanner, PickPlan, PlacePlan
from pact_drake.planners.grasp_geometry import GraspCandidate, grasp_candidates
from pact_drake.planners.ompl_util import InvalidEndpoint, PlanningTimeout
from pact_drake.planners.preludes import (
    BLOCKER_GAP_M,
    GRASP_ROOM_M,
    MAX_BLOCKERS,
    NoGrasp,
    close_neighbours,
    move_neighbour_first,
    stable_hash,
    turn_first,
)
from pact_drake.planners.retime import RetimeError
from pydrake.math import RotationMatrix
from pydrake.trajectories import PiecewisePolynomial

from pact_drake.fetch import FetchSpec, load_fetch_spec
from pact_drake.world import Goal, SceneCatalog

GOAL_KINDS = ("pick_place", "bring_to_person")
PICK_RETRIES = 2  # other pick standoffs tried when the motion to one is not found
PLACE_RETRIES = 2  # other placements tried when the motion to one's standoff is not found
MAX_SUBSTITUTES = 2  # other receptacles of the target's kind and room tried for a placement


@dataclass
class Segment:
    """One timed motion of the Fetch (full q), with what happens after it."""

    name: str
    trajectory: PiecewisePolynomial
    event: str | None = None  # "grasp" | "release" | None

    @property
    def duration(self) -> float:
        return self.trajectory.end_time() - self.trajectory.start_time()


@dataclass
class GoalPlan:
    """A goal's complete plan: the pick and place solutions and the timed segments.

    ``substitute_receptacle``: where the object is set down instead of the goal's
    receptacle (same kind, same room; None: on the goal's own); ``notes``: what the
    planner chose and why, in words (another standoff, the whole-surface search, the
    substitute).
    """

    goal: Goal
    pick: PickPlan
    place: PlacePlan
    segments: list[Segment]
    timings: dict[str, float] = field(default_factory=dict)
    substitute_receptacle: str | None = None
    notes: list[str] = field(default_factory=list)
    # Run first: a neighbour that blocked every grasp of the object, moved aside on its
    # receptacle (its own plan; None: nothing to move).
    prelude: GoalPlan | None = None

    @property
    def duration(self) -> float:
        """The motions' duration, the prelude's included."""
        own = sum(s.duration for s in self.segments)
        return own + (self.prelude.duration if self.prelude is not None else 0.0)

    @property
    def substitute(self) -> str | None:
        """Alias of ``substitute_receptacle``."""
        return self.substitute_receptacle

    @property
    def note(self) -> str:
        """The notes in one line ("; "-joined; empty when there are none)."""
        return "; ".join(self.notes)

    @property
    def placed_goal(self) -> Goal:
        """The goal as planned: its receptacle replaced by the substitute, if any."""
        if self.substitute_receptacle is None:
            return self.goal
        return replace(self.goal, receptacle=self.substitute_receptacle)


class GoalFailure(RuntimeError):
    """A goal could not be planned; ``reason`` for the GoalOutcome."""

    def __init__(self, reason: str, message: str) -> None:
        self.reason = reason
        super().__init__(message)


def expand(
    sub: PiecewisePolynomial, indices: np.ndarray, q_template: np.ndarray
) -> PiecewisePolynomial:
    """A full-q trajectory moving ``indices`` along ``sub``, the rest fixed at the template.

    Cubic Hermite through the sub-trajectory's knots with its values and
    derivatives: exact for cubic pieces.
    """
    breaks = np.asarray(sub.get_segment_times())
    n = len(q_template)
    Q = np.tile(np.asarray(q_template, float).reshape(n, 1), (1, len(breaks)))
    V = np.zeros((n, len(breaks)))
    for k, t in enumerate(breaks):
        Q[indices, k] = sub.value(t).ravel()
        V[indices, k] = sub.EvalDerivative(t, 1).ravel()
    return PiecewisePolynomial.CubicHermite(breaks, Q, V)


def rest_to_rest(q0: np.ndarray, q1: np.ndarray, duration: float) -> PiecewisePolynomial:
    """A smooth rest-to-rest motion (cubic) from q0 to q1 (gripper motions)."""
    zero = np.zeros((len(q0), 1))
    return PiecewisePolynomial.CubicWithContinuousSecondDerivatives(
        [0.0, duration], np.column_stack([q0, q1]), zero, zero
    )


def check_goal(catalog: SceneCatalog, goal: Goal) -> None:
    """Raise GoalFailure("not_found") for an unknown goal kind, object or receptacle."""
    if goal.kind not in GOAL_KINDS:
        raise GoalFailure("not_found", f"unknown goal kind '{goal.kind}'")
    if goal.object_id not in {o.id for o in catalog.objects}:
        raise GoalFailure("not_found", f"scene '{catalog.name}' has no object '{goal.object_id}'")
    if goal.receptacle not in {r.id for r in catalog.receptacles}:
        raise GoalFailure(
            "not_found", f"scene '{catalog.name}' has no receptacle '{goal.receptacle}'"
        )


def stow_here(world: PlanningWorld, model: FetchSpec, q: np.ndarray) -> np.ndarray:
    """The stow posture at ``q``'s base, gripper closed, torso at least at the
    untuck height (the tuck chain raises it there anyway; the torso is slow),
    or fully down where that height collides."""
    m = model
    q_stow = m.with_gripper(m.with_base(m.stow, q[m.base]), 0.0)
    q_stow[m.torso] = np.maximum(q[m.torso], UNTUCK_TORSO)
    if not world.is_free(q_stow):
        q_stow[m.torso] = m.stow[m.torso]
    return q_stow


def substitutes(catalog: SceneCatalog, receptacle_id: str) -> list[str]:
    """Other receptacles of ``receptacle_id``'s kind in its room, nearest first."""
    target = catalog.receptacle(receptacle_id)
    others = [
        r for r in catalog.receptacles
        if r.id != target.id and r.kind == target.kind and r.room == target.room
    ]
    centre = np.array(target.center)
    others.sort(key=lambda r: (round(float(np.linalg.norm(np.array(r.center) - centre)), 6), r.id))
    return [r.id for r in others[:MAX_SUBSTITUTES]]


def place_somewhere(
    grasp: GraspPlanner, pick: PickPlan, receptacle_id: str, carry: np.ndarray,
    skip_bases: list[np.ndarray] = (),
) -> tuple[PlacePlan, str | None]:
    """A placement on ``receptacle_id``, else on a substitute (``substitutes``); returns
    the plan and the substitute's id (None on the target). Raises the target's failure.
    ``skip_bases``: standoffs the motion to which was not found."""
    try:
        return grasp.plan_place(pick, receptacle_id, carry=carry, skip_bases=skip_bases), None
    except GraspFailure as failure:
        for other in substitutes(grasp.world.catalog, receptacle_id):
            try:
                place = grasp.plan_place(pick, other, carry=carry, skip_bases=skip_bases)
            except GraspFailure:
                continue
            grasp.notes.append(
                f"placed on '{other}' instead of '{receptacle_id}' (same kind, same room): "
                f"{failure}"
            )
            return place, other
        raise


class _PlanBuilder:
    """Appends timed segments to a goal plan and keeps the planning timings."""

    def __init__(self, model: FetchSpec, config: PlanningConfig) -> None:
        self.model = model
        self.config = config
        self.segments: list[Segment] = []
        self.timings = {"ik_s": 0.0, "base_plan_s": 0.0, "arm_plan_s": 0.0, "retime_s": 0.0}

    def arm(self, plan, q_from: np.ndarray, name: str, event: str | None = None) -> np.ndarray:
        m = self.model
        self.timings["arm_plan_s"] += plan.plan_time_s - plan.timed.compute_time_s
        self.timings["retime_s"] += plan.timed.compute_time_s
        self.segments.append(
            Segment(name, expand(plan.timed.trajectory, m.arm_torso, q_from), event)
        )
        q_to = np.array(q_from, float)
        q_to[m.arm_torso] = plan.path[-1]
        return q_to

    def base(self, plan, q_from: np.ndarray, name: str) -> np.ndarray:
        self.timings["base_plan_s"] += plan.plan_time_s - plan.timed.compute_time_s
        self.timings["retime_s"] += plan.timed.compute_time_s
        self.segments.append(Segment(name, expand(plan.timed.trajectory, plan.indices, q_from)))
        q_to = np.array(q_from, float)
        q_to[plan.indices] = plan.path[-1]
        return q_to

    def gripper(self, q_from: np.ndarray, half_gap: float, name: str, event=None) -> np.ndarray:
        q_to = self.model.with_gripper(q_from, half_gap)
        self.segments.append(
            Segment(name, rest_to_rest(q_from, q_to, self.config.gripper_time_s), event)
        )
        return q_to


def _with_other_standoffs(out: _PlanBuilder, q: np.ndarray, plan, reach, replan,
                          retries: int, timings: dict[str, float], timing_key: str,
                          notes: list[str], label, another: str):
    """``reach(q, plan)`` (the motions to a plan's standoff); where a motion is not
    found, its segments are dropped and ``replan(tried)`` gives a plan from another
    standoff, at most ``retries`` more times, each noted. Returns (q, plan)."""
    tried: list[np.ndarray] = []
    while True:
        mark = len(out.segments)
        try:
            return reach(q, plan), plan
        except (PlanningTimeout, InvalidEndpoint, RetimeError) as exc:
            tried.append(plan.base)
            if len(tried) > retries:
                raise
            del out.segments[mark:]
            t0 = time.perf_counter()
            plan = replan(tried)
            timings[timing_key] += time.perf_counter() - t0
            notes.append(
                f"no motion to the standoff ({tried[-1][0]:.2f}, {tried[-1][1]:.2f}) by "
                f"'{label(plan)}' ({exc}): {another} ({plan.base[0]:.2f}, {plan.base[1]:.2f})"
            )


def plan_goal(
    world: PlanningWorld,
    config: PlanningConfig,
    q: np.ndarray,
    goal: Goal,
    seed: int,
    key: str,
    model: FetchSpec | None = None,
) -> GoalPlan:
    """The full plan of one goal from Fetch configuration ``q`` (raises GoalFailure).

    ``world`` mirrors the station now (objects, person); every random choice comes
    from ``seed`` and the goal's ``key`` (e.g. "goal3:mug->dining_table").
    """
    check_goal(world.catalog, goal)
    q, m = np.asarray(q, float), model or load_fetch_spec()
    try:
        try:
            return _plan_tilting(world, config, q, goal, int(seed), key, m)
        except NoGrasp as exc:
            # Every grasp met something: a neighbour standing close, moved aside first?
            plan = move_neighbour_first(world, config, q, goal, int(seed), key, m, _plan_tilting)
            if plan is None:  # or no grasp suits the shelf target: turn the object first?
                plan = turn_first(world, config, q, goal, int(seed), key, m, _plan_tilting)
            if plan is None:
                raise exc.failure from None
            return plan
    except GraspFailure as exc:
        raise GoalFailure(exc.reason, str(exc)) from exc
    except PlanningTimeout as exc:
        raise GoalFailure("planning_timeout", str(exc)) from exc
    except InvalidEndpoint as exc:
        pairs = world.colliding_pairs(np.asarray(q, float), config.padding_m)
        touching = "; touching: " + ", ".join(f"{a}-{b}" for a, b in pairs[:4]) if pairs else ""
        raise GoalFailure("collision", f"{exc}{touching}") from exc
    except RetimeError as exc:
        raise GoalFailure("collision", str(exc)) from exc


def _plan_tilting(w: PlanningWorld, cfg: PlanningConfig, q: np.ndarray, goal: Goal, seed: int,
                  key: str, m: FetchSpec, keep_away: tuple = (),
                  side_grasp_facing: bool = False) -> GoalPlan:
    """``_plan_goal``; where a top grasp found no placement under the target's board,
    the goal once more, picked in a tilted grasp (the wrist lower): a flat object's,
    or a low one's (``grasp_candidates`` gives it tilted grasps where the palm clears it;
    e.g. a toy car on a TV stand, no side grasp facing the robot, for a top shelf)."""
    X_WO = w.object_pose(goal.object_id)
    try:
        return _plan_goal(w, cfg, q, goal, seed, key, m, keep_away=keep_away,
                          side_grasp_facing=side_grasp_facing)
    except _TopFoundNoPlace as exc:
        w.detach(X_WO)
        try:
            plan = _plan_goal(w, cfg, q, goal, seed, f"{key}/tilted", m, only_tilted=True,
                              keep_away=keep_away, side_grasp_facing=side_grasp_facing)
        except (GraspFailure, NoGrasp):
            raise exc.failure from None
        plan.notes.insert(0, f"picked in a tilted grasp ({exc.failure} in a top grasp)")
        return plan


def _reach_pregrasp(out: _PlanBuilder, arm: ArmPlanner, base: BasePlanner, w: PlanningWorld,
                    m: FetchSpec, q: np.ndarray, pick: PickPlan, key: str) -> np.ndarray:
    """Navigate to the pick standoff in the arm's travel posture (the last goal's carry
    posture), or stowed when the base cannot plan with it, the torso rising on the way
    to the height it needs; then open the gripper and move to the pre-grasp."""
    torso_to = max(float(pick.q_pregrasp[m.torso[0]]), UNTUCK_TORSO)
    nav = None
    if not m.is_stowed(q):
        try:
            nav = base.plan(q, pick.base, f"{key}/navigate", torso_to)
        except (PlanningTimeout, InvalidEndpoint, RetimeError):
            stow = arm.plan(q, [stow_here(w, m, q)], f"{key}/stow first")
            q = out.arm(stow, q, "stow first")
    if nav is None:
        nav = base.plan(q, pick.base, f"{key}/navigate", torso_to)
    q = out.base(nav, q, "navigate")
    q = out.gripper(q, pick.candidate.open_half_gap, "open gripper")
    return out.arm(arm.plan(q, [pick.q_pregrasp], f"{key}/pre-grasp"), q, "pre-grasp")


def _reach_preplace(out: _PlanBuilder, arm: ArmPlanner, base: BasePlanner, m: FetchSpec,
                    q: np.ndarray, place: PlacePlan, key: str) -> np.ndarray:
    """Transport to the place standoff (the torso rising on the way) and move to the
    pre-place; under a board, to the front of the shelf and slide the object in."""
    torso_to = float(place.q_preplace[m.torso[0]])
    q = out.base(base.plan(q, place.base, f"{key}/transport", torso_to), q, "transport")
    if place.insertion is None:
        return out.arm(arm.plan(q, [place.q_preplace], f"{key}/pre-place"), q, "pre-place")
    q = out.arm(arm.plan(q, [place.insertion[0]], f"{key}/pre-insert"), q, "pre-insert")
    slide = [*place.insertion[1:], place.q_preplace]
    return out.arm(arm.follow(q, slide, f"{key}/insert"), q, "insert")


def _has_tilted(w: PlanningWorld, object_id: str) -> bool:
    """The object's kind has tilted grasps (flat, or low with the palm clear)."""
    kind = w.kinds[w.catalog.object(object_id).kind]
    return any(c.is_tilted for c in grasp_candidates(kind))


class _TopFoundNoPlace(Exception):
    """A top grasp found no placement under a board, the object has tilted grasps."""

    def __init__(self, failure: GraspFailure) -> None:
        self.failure = failure
        super().__init__(str(failure))


def _plan_goal(
    w: PlanningWorld, cfg: PlanningConfig, q: np.ndarray, goal: Goal, seed: int, key: str,
    m: FetchSpec, only_tilted: bool = False, keep_away: tuple = (),
    side_grasp_facing: bool = False,
) -> GoalPlan:
    rng = np.random.default_rng(np.random.SeedSequence([seed, stable_hash(key)]))
    grasp = GraspPlanner(w, cfg, rng)
    grasp.keep_away = tuple(keep_away)
    grasp.side_grasp_facing = side_grasp_facing
    arm = ArmPlanner(w, cfg, seed)
    base = BasePlanner(w, cfg, seed)
    out = _PlanBuilder(m, cfg)
    timings = out.timings
    # 0. close the hand if it is open.
    if np.max(np.abs(q[m.gripper])) > 1e-3:
        q = out.gripper(q, 0.0, "close gripper")
    t0 = time.perf_counter()
    ik0 = grasp.ik.solve_time_s
    target = w.catalog.receptacle(goal.receptacle)
    arriving = None if m.is_stowed(q) else q  # the stow is a poor IK seed
    try:
        pick = grasp.plan_pick(goal.object_id, target=target, arriving=arriving,
                               only_tilted=only_tilted)
    except GraspFailure as failure:
        if failure.reason == "no_ik" and not only_tilted:
            raise NoGrasp(failure) from failure
        raise
    timings["ik_s"] += grasp.ik.solve_time_s - ik0
    timings["pick_search_s"] = time.perf_counter() - t0
    # 1. navigate to the pick standoff and reach the pre-grasp; where either motion
    # is not found, another standoff (at most PICK_RETRIES more).
    def other_pick(tried: list[np.ndarray]) -> PickPlan:
        return grasp.plan_pick(goal.object_id, target=target, arriving=arriving,
                               skip_bases=tried, only_tilted=only_tilted)

    q, pick = _with_other_standoffs(
        out, q, pick, lambda q, plan: _reach_pregrasp(out, arm, base, w, m, q, plan, key),
        other_pick, PICK_RETRIES, timings, "pick_search_s", grasp.notes,
        lambda plan: goal.object_id, "another standoff")
    # 2. approach, close (grasp).
    cand: GraspCandidate = pick.candidate
    with w.without_object(goal.object_id), fine_fingers(w, cand.flat):
        q = out.arm(arm.follow(q, list(pick.approach), f"{key}/approach"), q, "approach")
    q = out.gripper(q, cand.closed_half_gap, "close gripper", event="grasp")
    # 3. lift (checked without the object: it only rises off its support).
    with w.without_object(goal.object_id), fine_fingers(w, cand.flat):
        lift = arm.straight(q, m.with_gripper(pick.q_lift, cand.closed_half_gap), f"{key}/lift")
    q = out.arm(lift, q, "lift")
    w.attach(goal.object_id, pick.X_GO)
    if pick.extraction is not None:  # out from under a shelf board
        slide = list(pick.extraction)
        q = out.arm(arm.follow(q, slide, f"{key}/extract"), q, "extract")
    # 4. carry posture, transport, place; where no motion to a placement is found, once
    # more with the gripper turned to the base's heading (the arm then held in close).
    def carry_to_place(q: np.ndarray, key: str, R_WG: RotationMatrix | None = None):
        """The carry posture, a placement, the carry motion and the transport to the
        placement's standoff (another placement where a motion to one is not found, at
        most PLACE_RETRIES more); (q at the pre-place, the carry posture, the placement,
        its substitute)."""
        t0 = time.perf_counter()
        ik0 = grasp.ik.solve_time_s
        q_carry = carry_posture(w, cfg, grasp, q, R_WG)
        try:
            place, substitute = place_somewhere(grasp, pick, goal.receptacle, q_carry)
        except GraspFailure as failure:
            if failure.reason == "no_ik" and pick.candidate.is_top \
                    and target.clearance is not None and _has_tilted(w, goal.object_id):
                raise _TopFoundNoPlace(failure) from failure
            raise
        timings["ik_s"] += grasp.ik.solve_time_s - ik0
        timings["place_search_s"] = timings.get("place_search_s", 0.0) + time.perf_counter() - t0
        q = out.arm(arm.plan(q, [q_carry], f"{key}/carry"), q, "carry")
        substitute_of = [substitute]

        def other_place(tried: list[np.ndarray]) -> PlacePlan:
            plan, substitute_of[0] = place_somewhere(grasp, pick, goal.receptacle, q_carry,
                                                     tried)
            return plan

        q, place = _with_other_standoffs(
            out, q, place, lambda q, plan: _reach_preplace(out, arm, base, m, q, plan, key),
            other_place, PLACE_RETRIES, timings, "place_search_s", grasp.notes,
            lambda plan: plan.receptacle, "another placement from")
        return q, q_carry, place, substitute_of[0]

    lifted, mark, noted = q, len(out.segments), len(grasp.notes)
    try:
        q, q_carry, place, substitute = carry_to_place(lifted, key)
    except (PlanningTimeout, InvalidEndpoint, RetimeError) as exc:
        R_WG = turned_to_heading(w.X_WG(lifted).rotation(), float(lifted[m.base][2]))
        if R_WG is None:
            raise
        del out.segments[mark:], grasp.notes[noted:]
        grasp.notes.append(f"carried with the gripper turned to the base's heading: no "
                           f"motion was found with it as lifted ({exc})")
        q, q_carry, place, substitute = carry_to_place(lifted, f"{key}/heading", R_WG)
    q = out.arm(arm.straight(q, place.q_place, f"{key}/lower"), q, "lower")
    # 5. release, retreat, stow.
    w.detach(place.X_WO)
    with w.without_object(goal.object_id):
        q = out.gripper(q, cand.open_half_gap, "open gripper", event="release")
        q = out.arm(arm.follow(q, list(place.retreat), f"{key}/retreat"), q, "retreat")
    # The arm travels on in the carry posture (the torso where it is: it is
    # slow, 0.1 m/s); it stows at the end of the assistance (plan_stow).
    q_travel = m.with_gripper(m.with_base(q_carry, place.base), cand.open_half_gap)
    q_travel[m.torso] = q[m.torso]
    try:
        q = out.arm(arm.plan(q, [q_travel], f"{key}/travel posture"), q, "travel")
    except (PlanningTimeout, InvalidEndpoint, RetimeError):
        q_stow = stow_here(w, m, q)
        q_stow[m.gripper] = q[m.gripper]
        q = out.arm(arm.plan(q, [q_stow], f"{key}/stow"), q, "stow")
    q = out.gripper(q, 0.0, "close gripper")
    return GoalPlan(goal, pick, place, out.segments, timings, substitute, list(grasp.notes))


def plan_stow(
    world: PlanningWorld,
    config: PlanningConfig,
    q: np.ndarray,
    seed: int,
    key: str,
    model: FetchSpec | None = None,
) -> list[PiecewisePolynomial]:
    """The motions (full q) into the stow posture at ``q``'s base, the gripper closed
    last; empty when already stowed with the gripper closed. Raises GoalFailure
    ("planning_timeout" or "collision") when no stow motion is found."""
    m = model or load_fetch_spec()
    if m.is_stowed(q) and np.max(np.abs(q[m.gripper])) <= 1e-3:
        return []
    try:
        plan = ArmPlanner(world, config, seed).plan(q, [stow_here(world, m, q)], key)
    except PlanningTimeout as exc:
        raise GoalFailure("planning_timeout", str(exc)) from exc
    except (InvalidEndpoint, RetimeError) as exc:
        raise GoalFailure("collision", str(exc)) from exc
    traj = expand(plan.timed.trajectory, m.arm_torso, q)
    q_end = traj.value(traj.end_time()).ravel()
    motions = [traj]
    if np.max(np.abs(q_end[m.gripper])) > 1e-3:
        motions.append(rest_to_rest(q_end, m.with_gripper(q_end, 0.0), config.gripper_time_s))
    return motions


__all__ = [
    "BLOCKER_GAP_M",
    "CARRY_ASIDE_M",
    "CARRY_SPOTS",
    "GoalFailure",
    "GoalPlan",
    "GRASP_ROOM_M",
    "MAX_BLOCKERS",
    "Segment",
    "carry_posture",
    "check_goal",
    "close_neighbours",
    "expand",
    "plan_goal",
    "place_somewhere",
    "plan_stow",
    "rest_to_rest",
    "stow_here",
    "substitutes",
]
