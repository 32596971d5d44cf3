"""Base navigation: OMPL plans (x, y, yaw) around furniture, walls and the person.

The state space is RealVector(3) over the scene's floor plan and a yaw window
around the start and goal (the base_theta joint is unbounded, so yaw needs no
wrapping; the goal yaw is unwrapped to within pi of the start). The arm keeps
a fixed posture (stowed, or the carry posture with the held object) and is
part of every check. Paths are simplified by OMPL's PathSimplifier and timed
by TOPP-RA with x and y each limited to max_base_speed, then slowed uniformly
(planar_ratios / limit_planar_speed) so the planar speed never exceeds it.
"""

from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass

import numpy as np

from planners.collision import PlanningWorld
from planners.config import PlanningConfig
from planners.fetch_model import FetchModel, load_fetch_model
from planners.ompl_util import PlanningTimeout, plan_path, problem_seed
from planners.retime import RetimeError, RetimeResult, retime_path


@dataclass
class BasePlan:
    path: np.ndarray  # (n, 3) x, y, yaw
    timed: RetimeResult
    plan_time_s: float


def unwrap_goal_yaw(start_yaw: float, goal_yaw: float) -> float:
    return start_yaw + (goal_yaw - start_yaw + math.pi) % (2 * math.pi) - math.pi


def base_limits(config: PlanningConfig) -> tuple[np.ndarray, np.ndarray]:
    """Per-axis (x, y, yaw) limits for TOPP-RA; the planar norm is enforced after."""
    v = np.array([config.max_base_speed] * 2 + [config.max_base_yaw_rate])
    return v, v * config.accel_scale


def planar_ratios(traj, config: PlanningConfig) -> tuple[float, float]:
    """Largest planar speed / max_base_speed and planar acceleration / its limit."""
    breaks = np.asarray(traj.get_segment_times())
    ts = np.unique(
        np.concatenate([np.linspace(a, b, 9) for a, b in zip(breaks[:-1], breaks[1:], strict=True)])
    )
    v_max = config.max_base_speed
    a_max = config.max_base_speed * config.accel_scale
    v = max(float(np.linalg.norm(traj.EvalDerivative(t, 1).ravel()[:2])) for t in ts)
    a = 0.0
    for k in range(traj.get_number_of_segments()):
        for t in (breaks[k] + 1e-9, breaks[k + 1] - 1e-9):
            a = max(a, float(np.linalg.norm(traj.EvalDerivative(t, 2).ravel()[:2])))
    return v / v_max, a / a_max


def limit_planar_speed(traj, config: PlanningConfig):
    """Slow ``traj`` uniformly in time so its planar speed and acceleration keep the limits.

    TOPP-RA bounds x and y separately; a diagonal move can then reach sqrt(2)
    times the speed limit. Scaling time by k (the same path) divides speed by
    k and acceleration by k^2.
    """
    v_ratio, a_ratio = planar_ratios(traj, config)
    k = max(1.0, v_ratio / 0.995, math.sqrt(a_ratio / 0.995))
    if k > 1.0:
        traj.ScaleTime(k)
    return traj


class BasePlanner:
    def __init__(self, world: PlanningWorld, config: PlanningConfig, seed: int) -> None:
        self.world = world
        self.config = config
        self.seed = seed
        self.model: FetchModel = load_fetch_model()

    def _bounds(self, start: np.ndarray, goal: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        rooms = self.world.catalog.rooms
        lo = [min(r.box_min[0] for r in rooms), min(r.box_min[1] for r in rooms)]
        hi = [max(r.box_max[0] for r in rooms), max(r.box_max[1] for r in rooms)]
        yaw_lo = min(start[2], goal[2]) - math.pi
        yaw_hi = max(start[2], goal[2]) + math.pi
        return np.array(lo + [yaw_lo]), np.array(hi + [yaw_hi])

    def plan(self, q_fetch: np.ndarray, goal_base: np.ndarray, name: str) -> BasePlan:
        """Move the base from ``q_fetch``'s base to ``goal_base``, posture held.

        A path that grazes an obstacle between edge checks (no path in time, or
        the timed trajectory fails the dense check) is planned once more with
        a fresh seed and edges checked twice as finely.
        """
        try:
            return self._plan_once(q_fetch, goal_base, name, self.config.base_edge_step_m)
        except (PlanningTimeout, RetimeError):
            step = self.config.base_edge_step_m / 2
            return self._plan_once(q_fetch, goal_base, f"{name}/retry", step)

    def _plan_once(
        self, q_fetch: np.ndarray, goal_base: np.ndarray, name: str, edge_step: float
    ) -> BasePlan:
        started = time.perf_counter()
        m = self.model
        start = np.array(q_fetch[m.base], float)
        goal = np.array(goal_base, float)
        goal[2] = unwrap_goal_yaw(start[2], goal[2])
        posture = np.array(q_fetch, float)

        def valid(xyt: np.ndarray) -> bool:
            q = posture.copy()
            q[m.base] = xyt
            return self.world.is_free(q)

        lo, hi = self._bounds(start, goal)
        path = plan_path(
            lower=lo,
            upper=hi,
            is_valid=valid,
            start=start,
            goals=[goal],
            planner=self.config.base_planner,
            time_limit_s=self.config.base_time_limit_s,
            edge_step=edge_step,
            seed=problem_seed(self.seed, name),
            name=name,
        )
        vel, acc = base_limits(self.config)
        timed = retime_path(
            path,
            vel_limits=vel,
            acc_limits=acc,
            is_valid=valid,
            check_step_s=self.config.check_step_s,
            name=name,
            densify_step=0.15,
        )
        limit_planar_speed(timed.trajectory, self.config)
        timed = dataclasses.replace(
            timed, duration_s=timed.trajectory.end_time() - timed.trajectory.start_time()
        )
        return BasePlan(path, timed, time.perf_counter() - started)
