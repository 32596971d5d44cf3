"""Base navigation for a differential drive: OMPL finds a route, turns and drives follow it.

OMPL plans (x, y, yaw) over the scene's floor plan and a yaw window around the
start and goal (the base_theta joint is unbounded, so yaw needs no wrapping;
the goal yaw is unwrapped to within pi of the start), with the arm in a fixed
posture (stowed, or the carry posture with the held object) in every check.
That path's planar waypoints are the route; the Fetch, a differential drive,
follows it turn-drive-turn (planners/diff_drive.py): it turns in place to face
each leg, drives it straight (backwards for short legs where that is quicker),
and turns to the goal heading at the end. Every turn and drive is checked at the
density of the timed trajectory's dense check at top speed (``check_step_s``
times the speed or yaw-rate limit); a turn blocked one way may go the long way
round. When no choice along the route passes, the base backs straight out of
its start pose and drives straight into its goal pose (``ANCHOR_M``), with a
route planned between those two poses. The motion is timed rest to rest piece
by piece under the wheel limits (``DriveLimits``), so the trajectory is exactly
the checked polyline and never moves sideways. The torso may move to a new
height during the drive (``torso_to``), at its own pace (0.1 m/s): that
trajectory gets its own dense check, and without it the torso stays put.
See docs/base_motion.md.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np
import ompl.base as ob
from pact_drake.planners.collision import PlanningWorld
from pact_drake.planners.config import PlanningConfig
from pact_drake.planners.diff_drive import DriveLimits, add_torso, time_profile, turn_drive_turn
from pact_drake.planners.ompl_util import (
    CheckBudget,
    InvalidEndpoint,
    PlanningTimeout,
    _edge_valid,
    all_valid,
    plan_path,
    problem_seed,
    seed_ompl,
    simplify_cheaply,
    solve_states,
)
from pact_drake.planners.retime import RetimeError, RetimeResult, sample_trajectory

from pact_drake.fetch import FetchSpec, load_fetch_spec

ANCHOR_M = 0.4  # straight back out of the start pose / straight into the goal pose


@dataclass
class BasePlan:
    """A timed base motion; ``indices`` are the Fetch joints its path and trajectory move
    (the base's x, y, yaw, and the torso when it moved during the drive). ``path`` is
    the turn-drive-turn polyline (one row per pose reached at rest)."""

    path: np.ndarray  # (n, len(indices))
    timed: RetimeResult
    plan_time_s: float
    indices: np.ndarray


def unwrap_goal_yaw(start_yaw: float, goal_yaw: float) -> float:
    return start_yaw + (goal_yaw - start_yaw + math.pi) % (2 * math.pi) - math.pi


def drive_limits(config: PlanningConfig, model: FetchSpec | None = None) -> DriveLimits:
    """The planning config's base limits, tightened to the Fetch's wheel limits."""
    m = model or load_fetch_spec()
    return DriveLimits.of(m.drive, config.max_base_speed, config.max_base_accel,
                          config.max_base_yaw_rate,
                          config.max_base_yaw_rate * config.accel_scale)


def base_limits(config: PlanningConfig) -> tuple[np.ndarray, np.ndarray]:
    """Per-axis (x, y, yaw) velocity and acceleration limits (x and y as a 2-D norm)."""
    limits = drive_limits(config)
    return limits.vel(), limits.acc()


def _samples_valid(a: np.ndarray, b: np.ndarray, valid, step: float) -> bool:
    """Poses from ``a`` (excluded) to ``b`` at most ``step`` apart, a spread few first."""
    return _edge_valid(a, b, valid, step, euclidean=True)


class BasePlanner:
    def __init__(self, world: PlanningWorld, config: PlanningConfig, seed: int) -> None:
        self.world = world
        self.config = config
        self.seed = seed
        self.model: FetchSpec = load_fetch_spec()
        self.limits = drive_limits(config, self.model)
        torso = int(self.model.torso[0])
        plant = world.plant
        self.torso_velocity = float(plant.GetVelocityUpperLimits()[world.fetch_slice][torso])
        self.torso_bounds = (
            float(plant.GetPositionLowerLimits()[world.fetch_slice][torso]),
            float(plant.GetPositionUpperLimits()[world.fetch_slice][torso]),
        )

    def _bounds(self, start: np.ndarray, goal: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        rooms = self.world.catalog.rooms
        lo = [min(r.box_min[0] for r in rooms), min(r.box_min[1] for r in rooms)]
        hi = [max(r.box_max[0] for r in rooms), max(r.box_max[1] for r in rooms)]
        yaw_lo = min(start[2], goal[2]) - math.pi
        yaw_hi = max(start[2], goal[2]) + math.pi
        return np.array(lo + [yaw_lo]), np.array(hi + [yaw_hi])

    def plan(
        self,
        q_fetch: np.ndarray,
        goal_base: np.ndarray,
        name: str,
        torso_to: float | None = None,
    ) -> BasePlan:
        """Move the base from ``q_fetch``'s base to ``goal_base``, posture held.

        ``torso_to``: raise or lower the torso to this height during the drive
        where that stays collision-free (else the torso stays where it is).
        A motion that fails (no route in time, or no collision-free turn-drive-turn
        motion along it) is planned once more with a fresh seed and edges
        checked twice as finely.
        """
        try:
            return self._plan_once(q_fetch, goal_base, name, self.config.base_edge_step_m,
                                   torso_to)
        except (PlanningTimeout, RetimeError):
            step = self.config.base_edge_step_m / 2
            return self._plan_once(q_fetch, goal_base, f"{name}/retry", step, torso_to)

    def _plan_once(
        self,
        q_fetch: np.ndarray,
        goal_base: np.ndarray,
        name: str,
        edge_step: float,
        torso_to: float | None,
    ) -> BasePlan:
        started = time.perf_counter()
        m = self.model
        start = np.array(q_fetch[m.base], float)
        goal = np.array(goal_base, float)
        goal[2] = unwrap_goal_yaw(start[2], goal[2])
        posture = np.array(q_fetch, float)
        base_only = np.asarray(m.base)
        valid_base = self.world.validity(posture, base_only)

        route = self._route(start, goal, valid_base, edge_step, name)
        poses = self._follow(route, start, goal, valid_base)
        if poses is None:
            poses = self._anchored(start, goal, valid_base, edge_step, name)
        if poses is None:
            poses = self._heading_route(start, goal, valid_base, name)
        if poses is None:
            raise RetimeError(name, "no turn-drive-turn motion along the planned route is "
                              "collision-free (turns in place sweep the arm)")
        timing_started = time.perf_counter()
        traj = time_profile(poses, self.limits)
        path, indices = poses, base_only
        torso_now = float(q_fetch[m.torso[0]])
        if torso_to is not None:
            target = float(np.clip(torso_to, *self.torso_bounds))
            if abs(target - torso_now) > 1e-4:
                with_torso = add_torso(traj, torso_now, target, self.torso_velocity,
                                       self.torso_velocity * self.config.accel_scale)
                samples = sample_trajectory(with_torso, self.config.check_step_s)
                if self._torso_samples_free(posture, samples, target):
                    traj, indices = with_torso, np.append(base_only, m.torso[0])
                    path = _with_torso_column(poses, traj)
        timed = RetimeResult(traj, traj.end_time() - traj.start_time(), "turn-drive-turn",
                             time.perf_counter() - timing_started)
        return BasePlan(path, timed, time.perf_counter() - started, indices)

    def _torso_samples_free(self, posture: np.ndarray, samples: np.ndarray, target: float
                            ) -> bool:
        """Whether every (x, y, yaw, torso) sample is free, ``posture`` giving the other
        joints. The samples whose torso is at ``target`` already are asked of the base's
        validity in the posture with the torso there (the same configurations, through
        the planar guard); the others, with the torso on its way, of the checker."""
        m = self.model
        settled = samples[:, 3] == target
        moving = samples[~settled]
        if len(moving) and not all_valid(moving, self.world.validity(
                posture, np.append(np.asarray(m.base), m.torso[0]))):
            return False
        at_target = np.array(posture, float)
        at_target[m.torso[0]] = target
        return all_valid(samples[settled, :3], self.world.validity(at_target, np.asarray(m.base)))

    def _route(self, start: np.ndarray, goal: np.ndarray, valid, edge_step: float,
               name: str) -> np.ndarray:
        """OMPL's (x, y, yaw) path from ``start`` to ``goal``: its waypoints are the route."""
        lo, hi = self._bounds(start, goal)
        return plan_path(
            lower=lo,
            upper=hi,
            is_valid=valid,
            start=start,
            goals=[goal],
            planner=self.config.base_planner,
            time_limit_s=self.config.base_time_limit_s,
            check_budget=self.config.base_check_budget,
            edge_step=edge_step,
            seed=problem_seed(self.seed, name),
            name=name,
        )

    def _follow(self, route: np.ndarray, start: np.ndarray, goal: np.ndarray, valid
                ) -> np.ndarray | None:
        """Collision-free turn-drive-turn poses along ``route``'s waypoints (None if none)."""
        lim = self.limits
        turn_step = self.config.check_step_s * lim.yaw_rate
        drive_ok = self._drive_check(valid)

        def turn_ok(xy: np.ndarray, yaw: float, turn: float) -> bool:
            return _samples_valid(np.array([xy[0], xy[1], yaw]),
                                  np.array([xy[0], xy[1], yaw + turn]), valid, turn_step)

        return turn_drive_turn(route[:, :2], float(start[2]), float(goal[2]), lim,
                               self.model.drive.max_reverse, drive_ok, turn_ok)

    def _anchored(self, start: np.ndarray, goal: np.ndarray, valid, edge_step: float,
                  name: str) -> np.ndarray | None:
        """Back straight out of ``start`` and drive straight into ``goal`` (``ANCHOR_M``),
        on a route planned between those two poses; None when that fails too."""
        back = np.array([math.cos(start[2]), math.sin(start[2]), 0.0]) * ANCHOR_M
        ahead = np.array([math.cos(goal[2]), math.sin(goal[2]), 0.0]) * ANCHOR_M
        inner_start, inner_goal = start - back, goal - ahead
        if not (valid(inner_start) and valid(inner_goal)):
            return None
        try:
            middle = self._route(inner_start, inner_goal, valid, edge_step, f"{name}/anchored")
        except (PlanningTimeout, InvalidEndpoint):
            return None
        route = np.vstack([start, middle, goal])
        return self._follow(route, start, goal, valid)

    def _heading_route(self, start: np.ndarray, goal: np.ndarray, valid, name: str
                       ) -> np.ndarray | None:
        """A planar route whose every leg is checked as driven along it (forwards, or
        backwards up to ``max_reverse``), planned by OMPL in (x, y); the turns at its
        waypoints are checked when it is followed. None when either step fails."""
        lo, hi = self._bounds(start, goal)
        counter = CheckBudget(valid, self.config.base_check_budget, self.config.base_time_limit_s)
        drive_ok = self._drive_check(counter)
        max_reverse = self.model.drive.max_reverse

        def leg_ok(a: np.ndarray, b: np.ndarray) -> bool:
            yaw = math.atan2(b[1] - a[1], b[0] - a[0])
            if drive_ok(a, b, yaw):
                return True
            return float(np.hypot(*(b - a))) <= max_reverse and drive_ok(a, b, yaw + math.pi)

        try:
            route = plan_planar_route(lo[:2], hi[:2], start[:2], goal[:2], leg_ok,
                                      self.config.base_planner, counter,
                                      problem_seed(self.seed, f"{name}/heading"), name)
        except PlanningTimeout:
            return None
        return self._follow(route, start, goal, valid)

    def _drive_check(self, valid):
        step = self.config.check_step_s * self.limits.speed

        def drive_ok(a: np.ndarray, b: np.ndarray, yaw: float) -> bool:
            return _samples_valid(np.array([a[0], a[1], yaw]), np.array([b[0], b[1], yaw]),
                                  valid, step)

        return drive_ok


def _with_torso_column(poses: np.ndarray, traj) -> np.ndarray:
    """``poses`` with the torso height at the moment each is reached (the last: the end)."""
    knots = np.asarray(traj.get_segment_times())
    at_rest = [t for t in knots
               if np.max(np.abs(traj.EvalDerivative(t, 1).ravel()[:3])) < 1e-12]
    torso = [float(traj.value(t).ravel()[3]) for t in at_rest[: len(poses)]]
    torso += [torso[-1]] * (len(poses) - len(torso))
    torso[-1] = float(traj.value(traj.end_time()).ravel()[3])
    return np.column_stack([poses, torso])


class _LegValidator(ob.MotionValidator):
    """OMPL motion checks of a planar route: the leg as the base drives it."""

    def __init__(self, si, leg_ok) -> None:
        super().__init__(si)
        self.leg_ok = leg_ok

    def checkMotion(self, s1, s2, *last_valid) -> bool:  # noqa: N802 (OMPL's name)
        return bool(self.leg_ok(np.array([s1[0], s1[1]]), np.array([s2[0], s2[1]])))


def plan_planar_route(lower: np.ndarray, upper: np.ndarray, start: np.ndarray,
                      goal: np.ndarray, leg_ok, planner: str, budget: CheckBudget, seed: int,
                      name: str) -> np.ndarray:
    """OMPL route (n, 2) from ``start`` to ``goal`` in the box whose every edge passes
    ``leg_ok(a, b)`` (seeded as planners.ompl_util does; simplified by vertex reduction
    and shortcuts, which check their new edges the same way). The solve ends on
    ``budget`` (the checks ``leg_ok`` makes through it, or its wall-clock cap).
    Raises PlanningTimeout."""
    seed_ompl(seed)
    space = ob.RealVectorStateSpace(2)
    bounds = ob.RealVectorBounds(2)
    for i in range(2):
        bounds.setLow(i, float(lower[i]))
        bounds.setHigh(i, float(upper[i]))
    space.setBounds(bounds)
    si = ob.SpaceInformation(space)
    si.setStateValidityChecker(lambda state: True)  # every check is on an edge
    validator = _LegValidator(si, leg_ok)
    si.setMotionValidator(validator)
    si.setup()
    path = solve_states(si, 2, np.asarray(start, float), [np.asarray(goal, float)], planner,
                        budget, f"{name}/heading")
    simplify_cheaply(si, path)
    out = np.array([[path.getState(k)[i] for i in range(2)] for k in range(path.getStateCount())])
    out[0], out[-1] = start, goal
    return out
