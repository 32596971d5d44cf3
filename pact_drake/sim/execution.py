"""Physical assistance execution: plan a goal completely, then run it in the station.

For each goal the executor first checks that the robot could ever do it
(:func:`planners.feasibility.check_goal_feasible`: closed or out-of-reach
receptacles, objects no grasp fits, no free placement area; the station's
object poses and the catalog's geometry, cached reach maps): a goal judged
infeasible is declined (reason ``declined``, the check's class and reason in
``GoalOutcome.feasibility`` / ``feasibility_reason``), nothing moves. Otherwise it
syncs the planning world (planners.collision) from
the station's current state and asks :func:`planners.pick_place.plan_goal` for
the goal's complete plan (pick, carry posture, place, each motion timed and
collision-checked); ``execute`` stows the arm after the last goal
(:func:`planners.pick_place.plan_stow`). Only a complete plan is executed, so a
planning failure (no_ik, planning_timeout, unreachable, not_found) leaves the
robot where it was, collision-free. Where the person stands where the robot must
work and no other standoff does (``person_in_the_way``), the robot waits: the person
steps aside (:mod:`pact_drake.sim.person_yield`) while simulated time passes, and the
goal is planned again (bounded: ``MAX_WAIT_S``, ``MAX_ASKS``; the outcome's note says
how long it waited).

Fidelity ``physics``: the station's PD actuators track each trajectory under
contact dynamics; at grasp the fingers close on the object and a SAP weld
constraint (one per object and grasp candidate, added before Finalize by
:func:`add_grasp_welds` and held by the station as ``station.grasp_welds``) is
activated, and deactivated at release, after which the object settles
physically. Fidelity ``hybrid`` (opt-in, recorded in meta.json): physics,
except that a base drive with nothing in the hand and the arm still is stepped
through kinematically (the resting objects sleep through it anyway, and it is
most of a goal's simulated time); every arm, gripper and held-object motion is
simulated. Fidelity ``kinematic``: the robot's configuration is set along the
same trajectories and the object moves with the gripper, no dynamics. Either
way the outcome is judged from the final state: the object rests on the target
surface (catalog.receptacle_under), upright within a tolerance, not moving.
"""

from __future__ import annotations

import logging
import time

import numpy as np
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.multibody.plant import MultibodyPlant

from pact_drake.catalog import receptacle_under
from pact_drake.fetch import load_fetch_spec
from pact_drake.planners.collision import PlanningWorld
from pact_drake.planners.config import PlanningConfig
from pact_drake.planners.feasibility import Verdict, check_goal_feasible
from pact_drake.planners.grasp_geometry import grasp_candidates, upright_error
from pact_drake.planners.pick_place import GoalFailure, GoalPlan, plan_goal, plan_stow
from pact_drake.sim.kinematic_playback import play_kinematically
from pact_drake.sim.person_yield import step_aside_clip
from pact_drake.world import Assistance, Goal, GoalOutcome, Outcome

log = logging.getLogger(__name__)

FIDELITIES = ("physics", "hybrid", "kinematic")
# Fidelities that simulate the arm, the gripper and what it holds under physics.
PHYSICAL = ("physics", "hybrid")
# Waiting for a person who stands where the robot must work (simulated seconds).
MAX_WAIT_S = 30.0  # the most the robot waits for one goal
WAIT_STEP_S = 1.0  # the wait's steps of simulated time
MAX_ASKS = 2  # steps aside the robot waits for (the second to a spot farther away)
STEP_ASIDE_CLEAR_M = 1.2  # the person steps this far from the standoffs and the work spot: the
# robot turning in place with an object in hand sweeps ~0.6 m, the person is 0.27 m wide


# --------------------------------------------------------------------------
# Station hook: one SAP weld per object and grasp candidate
# --------------------------------------------------------------------------


def add_grasp_welds(plant: MultibodyPlant, handles) -> dict[tuple[str, str], object]:
    """``before_finalize`` hook: weld constraints gripper <-> object, one per grasp.

    A SAP weld's relative pose is fixed when it is created (Drake 1.51 has no
    setter), so the grasp candidates are discrete (planners.grasp_geometry) and
    each gets its own constraint, pinning the object at X_GO in the grasp frame.
    All start active (Drake's default); :func:`deactivate_welds` switches them off
    in the station's context before anything is simulated. Returns the constraint
    ids keyed by (object id, candidate name).
    """
    fetch = handles.fetch
    gripper = plant.GetBodyByName("gripper_link", fetch)
    X_gripper_G = plant.GetFrameByName("grasp_frame", fetch).GetFixedPoseInBodyFrame()
    welds: dict[tuple[str, str], object] = {}
    for obj in handles.catalog.objects:
        kind = handles.kinds[obj.kind]
        body = plant.get_body(handles.scene.object_bodies[obj.id])
        for cand in grasp_candidates(kind):
            X_AP = X_gripper_G.multiply(cand.X_OG.inverse())
            welds[(obj.id, cand.name)] = plant.AddWeldConstraint(
                gripper, X_AP, body, RigidTransform()
            )
    return welds


def build_assistance_station(scenario, **kwargs):
    """``build_station`` with the grasp welds added (held as ``station.grasp_welds``)
    and switched off."""
    from pact_drake.sim.station import build_station

    welds: dict[tuple[str, str], object] = {}

    def hook(plant: MultibodyPlant, handles) -> None:
        welds.update(add_grasp_welds(plant, handles))

    station = build_station(scenario, before_finalize=hook, **kwargs)
    station.grasp_welds = welds
    deactivate_welds(station)
    return station


def deactivate_welds(station) -> dict[tuple[str, str], object]:
    """Switch every grasp weld of ``station`` off in its context; returns the welds."""
    welds = station.grasp_welds
    ctx = station.plant_context()
    for cid in welds.values():
        station.plant.SetConstraintActiveStatus(ctx, cid, False)
    return welds


# --------------------------------------------------------------------------
# The executor
# --------------------------------------------------------------------------


class AssistanceExecutor:
    """Plans and executes assistance goals in a station.

    Args:
        station: a built station (``build_assistance_station`` adds the grasp
            welds physics fidelity needs; without them physics fidelity carries
            the object kinematically and says so in the log).
        config: planning settings.
        seed: every random choice (IK restarts, place spots, OMPL) derives from it.
        fidelity: "physics", "hybrid" or "kinematic". ``hybrid`` is physics
            except that a base drive with nothing in the hand (the arm and the
            gripper still) is stepped through kinematically in simulated time, and
            the physics controller then holds the Fetch where the drive ends.
        check_feasibility: decline goals the feasibility check rejects (False: plan
            them anyway; the verdict is still recorded; benchmarks use it to test
            the check against the planner).
    """

    def __init__(
        self, station, config: PlanningConfig, seed: int, fidelity: str = "physics",
        *, check_feasibility: bool = True,
    ) -> None:
        if fidelity not in FIDELITIES:
            raise ValueError(f"unknown fidelity '{fidelity}' (expected one of {FIDELITIES})")
        self.station = station
        self.config = config
        self.seed = int(seed)
        self.fidelity = fidelity
        self.physical = fidelity in PHYSICAL
        self.check_feasibility = bool(check_feasibility)
        self.model = load_fetch_spec()
        self.world = PlanningWorld(station.catalog, station.kinds, config)
        self.welds = deactivate_welds(station)
        if self.physical and not self.welds:
            log.warning(
                "station has no grasp welds (build it with build_assistance_station); "
                "physics fidelity will carry objects kinematically"
            )
        self.goal_count = 0
        self.last_plan: GoalPlan | None = None
        self.last_timings: dict[str, float] = {}
        self.last_failure = ""
        self.last_verdict: Verdict | None = None
        self.last_wait = ""  # the last goal's wait for the person, in words ("" if none)

    # ------------------------------------------------------------ public

    def execute(self, assistance: Assistance) -> Outcome:
        """Execute every goal in turn (a failed goal never stops the others), then stow."""
        outcomes = [self.execute_goal(g) for g in assistance.goals]
        self.stow()
        return Outcome(fidelity=self.fidelity, goals=tuple(outcomes))

    def execute_goal(self, goal: Goal) -> GoalOutcome:
        """Plan and execute one goal; failures become a GoalOutcome with a reason."""
        started = time.perf_counter()
        self.goal_count += 1
        key = f"goal{self.goal_count}:{goal.object_id}->{goal.receptacle}"
        self.last_failure = ""
        verdict = self.feasibility(goal)
        self.last_verdict = verdict
        self.last_timings = {"feasibility_s": time.perf_counter() - started}
        checked = {"feasibility": verdict.code, "feasibility_reason": verdict.reason}
        if not verdict.feasible and self.check_feasibility:
            return self._failed(goal, "declined", started, verdict.reason, **checked)
        waited = 0.0
        try:
            plan, waited = self._plan_waiting(goal, key)
        except GoalFailure as exc:
            return self._failed(goal, exc.reason, started, str(exc), **checked)
        self.last_plan = plan
        plan_time = time.perf_counter() - started
        reason = self._run(plan)
        ok, judged, p, rpy = self._judge(plan.placed_goal)  # a substitute, if planned
        if reason == "ok":
            reason = judged
        wall = time.perf_counter() - started
        self.last_timings.update(plan.timings, plan_s=plan_time, execute_s=wall - plan_time)
        note = getattr(plan, "note", "") or ""
        substitute = getattr(plan, "substitute", None)
        if substitute and not note:
            note = f"placed on '{substitute}' instead of '{goal.receptacle}'"
        if waited > 0:
            note = "; ".join(n for n in (self.last_wait, note) if n)
        return GoalOutcome(
            goal=goal,
            success=ok and reason == "ok",
            reason=reason,
            final_position=p,
            final_rpy=rpy,
            plan_time_s=plan_time,
            trajectory_duration_s=plan.duration,
            wall_time_s=wall,
            note=note,
            **checked,
        )

    def feasibility(self, goal: Goal) -> Verdict:
        """The feasibility check of ``goal`` against the station's objects as they are now."""
        st = self.station
        positions = {o.id: tuple(float(x) for x in st.object_pose(o.id).translation())
                     for o in st.catalog.objects}
        return check_goal_feasible(st.catalog, st.kinds, goal, self.config, positions)

    # ------------------------------------------------------------ planning

    def _sync_world(self) -> None:
        w = self.world
        if w.held is not None:
            w.detach(w.object_pose(w.held.object_id))
        w.sync_from(self.station.plant, self.station.plant_context())
        w.set_person_positions(self.station.person_positions())

    def _plan_waiting(self, goal: Goal, key: str) -> tuple[GoalPlan, float]:
        """The goal's plan, waiting for the person where they stand in the way.

        On ``person_in_the_way`` the robot stops and waits: the person steps aside
        (:mod:`pact_drake.sim.person_yield`) while simulated time passes in steps of
        ``WAIT_STEP_S``; once they stand still again the goal is planned anew. At most
        ``MAX_WAIT_S`` of waiting and ``MAX_ASKS`` steps aside, then the failure stands
        (its message says how long the robot waited). Returns (plan, seconds waited);
        ``last_wait`` says what happened in words."""
        waited, asks = 0.0, 0
        self.last_wait = ""
        while True:
            self._sync_world()
            try:
                return self.plan_goal(goal, key), waited
            except GoalFailure as exc:
                cause = exc.__cause__
                keep = getattr(cause, "keep_clear", ())
                if exc.reason != "person_in_the_way" or asks >= MAX_ASKS or not keep:
                    if waited > 0:
                        raise GoalFailure(exc.reason, f"{exc} (after waiting {waited:.1f} s "
                                          "for the person)") from exc
                    raise
                asks += 1
                moved = self._wait_for_person(keep, MAX_WAIT_S - waited, asks)
                if moved is None:
                    raise GoalFailure(exc.reason, f"{exc}; the person has nowhere to step "
                                      f"aside (waited {waited:.1f} s)") from exc
                waited += moved
                self.last_wait = (f"waited {waited:.1f} s (simulated) for the person to step "
                                  f"aside ({exc})")

    def _wait_for_person(self, keep: tuple, budget_s: float, ask: int) -> float | None:
        """The person walks out of the robot's way (their clip starts now) while
        simulated time passes in ``WAIT_STEP_S`` steps, up to ``budget_s``; returns the
        seconds waited, or None when the person has no spot to step aside to."""
        st = self.station
        q = st.fetch_positions()
        robot_xy = (float(q[self.model.base[0]]), float(q[self.model.base[1]]))
        clear = STEP_ASIDE_CLEAR_M + 0.25 * (ask - 1)
        clip = step_aside_clip(st.catalog, st.person_pose(), keep, clear, robot_xy, keep[-1])
        if clip is None:
            return None
        start = st.time
        st.animator.play(st.animator_context(), clip, start)
        end = start + min(clip.duration, budget_s)
        while st.time < end - 1e-9:
            self._let_time_pass(min(WAIT_STEP_S, end - st.time))
        st.set_person_pose(st.person_pose())  # stands where the clip (or the wait) ended
        return st.time - start

    def _let_time_pass(self, seconds: float) -> None:
        """The robot stands still for ``seconds`` of simulated time: physics holds it
        and simulates; kinematic fidelity advances the clock frame by frame."""
        st = self.station
        if self.physical:
            st.hold_fetch()
            st.advance(seconds)
            return
        t_end = st.time + seconds
        period = float(st.config.publish_period)
        while st.time < t_end - 1e-9:
            st.context.SetTime(min(st.time + period, t_end))
            st.publish()

    def plan_goal(self, goal: Goal, key: str) -> GoalPlan:
        """The full plan of one goal from the station's state now (raises GoalFailure);
        the planning world is re-synced from the station afterwards."""
        try:
            return plan_goal(self.world, self.config, self.station.fetch_positions(), goal,
                             self.seed, key, self.model)
        finally:
            self._sync_world()

    def stow(self) -> float:
        """Plan and run the arm into its stow posture (end of an assistance); returns the
        motion's duration (0 when already stowed or when no stow motion is found)."""
        st = self.station
        self._sync_world()
        q = st.fetch_positions()
        try:
            motions = plan_stow(self.world, self.config, q, self.seed,
                                f"goal{self.goal_count}/stow", self.model)
        except GoalFailure as exc:
            log.warning("could not stow the arm: %s", exc)
            return 0.0
        if not motions:
            return 0.0
        for motion in motions:
            q_end = self._move(motion)
        if self.physical:
            st.hold_fetch(q_end)
        return float(sum(m.end_time() - m.start_time() for m in motions))

    # ------------------------------------------------------------ execution

    def _run(self, plan: GoalPlan) -> str:
        """Run ``plan``'s segments (its prelude first: a neighbour moved aside, which must
        then stand on its receptacle); returns "ok" or the failure's reason."""
        prelude = getattr(plan, "prelude", None)
        if prelude is not None:
            reason = self._run(prelude)
            if reason == "ok":
                reason = self._judge(prelude.placed_goal)[1]
            if reason != "ok":
                return reason
        st = self.station
        held_weld = None
        held_X_GO = None
        for seg in plan.segments:
            carry = None if held_X_GO is None else (plan.goal.object_id, held_X_GO)
            q_end = self._move(seg.trajectory, carry)
            if self.physical:
                if held_X_GO is not None and held_weld is None:
                    self._carry_kinematically(held_X_GO, plan.goal.object_id)
                err = np.abs(st.fetch_positions() - q_end)
                if (
                    np.max(err[self.model.arm_torso]) > 0.05
                    or np.max(err[self.model.base[:2]]) > 0.05
                ):
                    st.hold_fetch()
                    return "collision"
            elif held_X_GO is not None:
                st.set_object_pose(plan.goal.object_id, st.X_WG().multiply(held_X_GO))
            if seg.event == "grasp":
                held_X_GO = plan.pick.X_GO
                X_WO = st.X_WG().multiply(held_X_GO)
                if self.physical:
                    # Put the object exactly at the weld's pose, then switch the weld on.
                    st.set_object_pose(plan.goal.object_id, X_WO)
                    held_weld = self.welds.get((plan.goal.object_id, plan.pick.candidate.name))
                    if held_weld is not None:
                        st.plant.SetConstraintActiveStatus(st.plant_context(), held_weld, True)
                else:
                    st.set_object_pose(plan.goal.object_id, X_WO)
            elif seg.event == "release":
                if self.physical:
                    expected = st.X_WG().multiply(held_X_GO).translation()
                    actual = st.object_pose(plan.goal.object_id).translation()
                    if held_weld is not None:
                        st.plant.SetConstraintActiveStatus(st.plant_context(), held_weld, False)
                    if np.linalg.norm(expected - actual) > 0.03:
                        return "slipped"
                else:
                    X = plan.place.X_WO
                    p = X.translation() - np.array([0.0, 0.0, self.config.place_drop_m])
                    st.set_object_pose(plan.goal.object_id, RigidTransform(X.rotation(), p))
                held_X_GO = None
                held_weld = None
        if self.physical:
            st.hold_fetch(q_end)
            st.advance(self.config.settle_time_s)
        return "ok"

    def _move(self, trajectory, carry=None) -> np.ndarray:
        """Track ``trajectory`` under physics (plus 50 ms to settle), or step through it
        kinematically in simulated time, carrying ``carry`` = (object id, X_GO)
        (sim.kinematic_playback); returns its end configuration."""
        st = self.station
        q_end = trajectory.value(trajectory.end_time()).ravel()
        if self.fidelity == "hybrid" and carry is None and self._drives_only(trajectory):
            play_kinematically(st, trajectory, None)
            st.set_fetch_positions(q_end)
            st.simulator.Initialize()  # physics goes on from the drive's end time
        elif self.physical:
            st.command_trajectory(trajectory)
            st.advance(trajectory.end_time() - trajectory.start_time() + 0.05)
        else:
            play_kinematically(st, trajectory, carry)
        return q_end

    def _drives_only(self, trajectory) -> bool:
        """True if ``trajectory`` moves only the base (and the torso): arm and gripper still."""
        m = self.model
        still = np.concatenate([np.setdiff1d(m.arm_torso, m.torso), m.gripper]).astype(int)
        knots = np.asarray(trajectory.vector_values(trajectory.get_segment_times()), float)
        return bool(np.all(np.ptp(knots[still], axis=1) < 1e-9))

    def _carry_kinematically(self, X_GO: RigidTransform, object_id: str) -> None:
        self.station.set_object_pose(object_id, self.station.X_WG().multiply(X_GO))

    def _judge(self, goal: Goal) -> tuple[bool, str, tuple, tuple]:
        st = self.station
        X_WO = st.object_pose(goal.object_id)
        p = X_WO.translation()
        rpy = RollPitchYaw(X_WO.rotation()).vector()
        half = st.object_half_height(goal.object_id)
        rec = receptacle_under(st.catalog, tuple(p), half)
        tilt = upright_error(X_WO)
        body = st.object_body(goal.object_id)
        v = st.plant.EvalBodySpatialVelocityInWorld(st.plant_context(), body).translational()
        moving = self.physical and float(np.linalg.norm(v)) > 0.05
        final = (tuple(float(x) for x in p), tuple(float(x) for x in rpy))
        if (
            rec is None
            or rec.id != goal.receptacle
            or tilt > self.config.upright_tolerance_rad
            or moving
        ):
            return False, "fell", *final
        return True, "ok", *final

    def _failed(self, goal: Goal, reason: str, started: float, message: str,
                **checked: str) -> GoalOutcome:
        log.info(
            "goal %s %s -> %s failed: %s (%s)",
            goal.kind,
            goal.object_id,
            goal.receptacle,
            reason,
            message,
        )
        p = rpy = None
        try:
            X = self.station.object_pose(goal.object_id)
            p = tuple(float(x) for x in X.translation())
            rpy = tuple(float(x) for x in RollPitchYaw(X.rotation()).vector())
        except (KeyError, RuntimeError):
            pass
        self.last_failure = message
        return GoalOutcome(
            goal, False, reason, p, rpy, wall_time_s=time.perf_counter() - started,
            message=message, **checked,
        )


__all__ = [
    "FIDELITIES",
    "AssistanceExecutor",
    "add_grasp_welds",
    "build_assistance_station",
    "deactivate_welds",
]
