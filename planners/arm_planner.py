"""Arm motion: OMPL plans torso + 7 arm joints in joint space, TOPP-RA times it.

The base, head and fingers stay where the start configuration has them. The
planner is any OMPL geometric planner named by ``config.arm_planner``
(resolved by name from ``ompl.geometric``). A held object is part of every
check (PlanningWorld.attach). Each problem is seeded from the scenario seed
and the motion's name (see planners.ompl_util: OMPL's global seed generator
is reset before each problem, so the result does not depend on what was
planned before in the process). Failure raises PlanningTimeout naming the
motion.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from pact_drake.planners.collision import PlanningWorld
from pact_drake.planners.config import PlanningConfig
from pact_drake.planners.ompl_util import (
    PlanningTimeout,
    covered_validity,
    path_valid,
    plan_path,
    planner_class,
    problem_seed,
    shortcut,
)
from pact_drake.planners.retime import RetimeError, RetimeResult, retime_path

from pact_drake.fetch import FetchSpec, load_fetch_spec

UNTUCK_TORSO = 0.3  # torso height (m) before the arm leaves the tuck


def monotone_torso(path: np.ndarray, is_valid: Callable[[np.ndarray], bool], step: float
                   ) -> np.ndarray:
    """``path`` (torso first, then the arm) with its torso moving monotonically from its
    start to its end height, in proportion to the arm's progress, where that path is
    collision-free (checked every ``step``); else ``path`` itself.

    The torso is the slowest joint by far (0.1 m/s against 1.3-2.3 rad/s), but the
    planner's metric weighs a metre of torso like a radian of arm: a shortcut path may
    still take the torso up and down, and the timed motion then lasts several seconds
    longer than its arm motion needs.
    """
    torso = path[:, 0]
    if len(path) < 3 or np.abs(np.diff(torso)).sum() <= abs(torso[-1] - torso[0]) + 1e-9:
        return path
    progress = np.concatenate([[0.0], np.cumsum(np.abs(np.diff(path[:, 1:], axis=0)).max(axis=1))])
    if progress[-1] <= 0:
        return path
    out = path.copy()
    out[:, 0] = torso[0] + (torso[-1] - torso[0]) * progress / progress[-1]
    return out if path_valid(out, is_valid, step) else path


@dataclass
class ArmPlan:
    path: np.ndarray  # (n, 8): torso + arm
    timed: RetimeResult
    plan_time_s: float


def joint_limits(
    world: PlanningWorld, indices: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Position lower/upper and velocity limits (from the URDF) of Fetch joints."""
    plant = world.plant
    lo = plant.GetPositionLowerLimits()[world.fetch_slice][indices]
    hi = plant.GetPositionUpperLimits()[world.fetch_slice][indices]
    # Fetch velocities follow its positions (no quaternion joints).
    vel = plant.GetVelocityUpperLimits()[world.fetch_slice][indices]
    return lo, hi, vel


class ArmPlanner:
    def __init__(self, world: PlanningWorld, config: PlanningConfig, seed: int) -> None:
        planner_class(config.arm_planner)  # fail early on a bad name
        self.world = world
        self.config = config
        self.seed = seed
        self.model: FetchSpec = load_fetch_spec()
        self.lower, self.upper, self.vel = joint_limits(world, self.model.arm_torso)

    def validity(self, q_fetch: np.ndarray):
        """Validity of torso + arm values, the rest of the Fetch held at ``q_fetch``."""
        return self.world.validity(q_fetch, self.model.arm_torso)

    def untuck_chain(self, q_stow: np.ndarray) -> np.ndarray:
        """Waypoints (torso + arm) out of Fetch's tuck: torso up, then the shoulder
        lift and the elbow one at a time (the tuck sits in a narrow pocket)."""
        m = self.model
        idx = m.arm_torso
        q = np.array(q_stow, float)[idx]
        rows = [q.copy()]
        q[0] = max(q[0], UNTUCK_TORSO)
        rows.append(q.copy())
        for joint in ("shoulder_lift_joint", "elbow_flex_joint"):
            k = list(idx).index(m.index(joint))
            q[k] = m.ready[m.index(joint)]
            rows.append(q.copy())
        return np.array(rows)

    def plan(self, q_start: np.ndarray, q_goals: list[np.ndarray], name: str) -> ArmPlan:
        """Arm path from ``q_start`` to one of ``q_goals`` (full Fetch q's).

        Motions out of (into) the stow posture go through the untuck chain first
        (last), when that chain is collision-free here. A path whose timed
        trajectory grazes an obstacle between edge checks is planned once more
        with a fresh seed and edges checked twice as finely.
        """
        try:
            return self._plan_once(q_start, q_goals, name, self.config.edge_step_rad)
        except RetimeError:
            return self._plan_once(q_start, q_goals, f"{name}/retry",
                                   self.config.edge_step_rad / 2)

    def _plan_once(
        self, q_start: np.ndarray, q_goals: list[np.ndarray], name: str, step: float
    ) -> ArmPlan:
        started = time.perf_counter()
        idx = self.model.arm_torso
        valid = self.validity(q_start)
        prefix = suffix = None
        if self.model.is_stowed(q_start):
            chain = self.untuck_chain(q_start)
            if path_valid(chain, valid, step / 4):
                prefix = chain
        if len(q_goals) == 1 and self.model.is_stowed(q_goals[0]):
            chain = self.untuck_chain(q_goals[0])[::-1]
            if path_valid(chain, valid, step / 4):
                suffix = chain
        start = prefix[-1] if prefix is not None else np.asarray(q_start)[idx]
        goals = [suffix[0]] if suffix is not None else [np.asarray(g)[idx] for g in q_goals]
        core = plan_path(
            lower=self.lower,
            upper=self.upper,
            is_valid=valid,
            start=start,
            goals=goals,
            planner=self.config.arm_planner,
            time_limit_s=self.config.arm_time_limit_s,
            check_budget=self.config.arm_check_budget,
            edge_step=step,
            seed=problem_seed(self.seed, name),
            name=name,
        )
        parts = [
            p
            for p in (
                prefix[:-1] if prefix is not None else None,
                core,
                suffix[1:] if suffix is not None else None,
            )
            if p is not None
        ]
        path = monotone_torso(shortcut(np.vstack(parts), valid, step / 2), valid, step / 2)
        timed = self.retime(path, covered_validity(path, valid, step / 4), name)
        return ArmPlan(path, timed, time.perf_counter() - started)

    def plan_direct(self, q_start: np.ndarray, q_goals: list[np.ndarray], name: str) -> ArmPlan:
        """Arm path from ``q_start`` to one of ``q_goals``, OMPL only."""
        started = time.perf_counter()
        idx = self.model.arm_torso
        valid = self.validity(q_start)
        path = plan_path(
            lower=self.lower,
            upper=self.upper,
            is_valid=valid,
            start=np.asarray(q_start)[idx],
            goals=[np.asarray(g)[idx] for g in q_goals],
            planner=self.config.arm_planner,
            time_limit_s=self.config.arm_time_limit_s,
            check_budget=self.config.arm_check_budget,
            edge_step=self.config.edge_step_rad,
            seed=problem_seed(self.seed, name),
            name=name,
        )
        timed = self.retime(path, covered_validity(path, valid, self.config.edge_step_rad / 4),
                            name)
        return ArmPlan(path, timed, time.perf_counter() - started)

    def straight(
        self, q_start: np.ndarray, q_goal: np.ndarray, name: str, check: bool = True
    ) -> ArmPlan:
        """A straight joint-space motion (approach, lift, retreat)."""
        return self.follow(q_start, [q_goal], name, check)

    def follow(
        self, q_start: np.ndarray, waypoints: list[np.ndarray], name: str, check: bool = True
    ) -> ArmPlan:
        """Straight joint-space motions through ``waypoints`` (full Fetch q's) in turn."""
        started = time.perf_counter()
        idx = self.model.arm_torso
        valid = self.validity(q_start)
        path = np.vstack([np.asarray(q)[idx] for q in [q_start, *waypoints]])
        if check and not path_valid(path, valid, self.config.edge_step_rad):
            raise PlanningTimeout(name, 0.0, "straight motion collides")
        covered = covered_validity(path, valid, self.config.edge_step_rad / 4)
        timed = self.retime(path, covered if check else None, name)
        return ArmPlan(path, timed, time.perf_counter() - started)

    def retime(self, path: np.ndarray, valid, name: str) -> RetimeResult:
        return retime_path(
            path,
            vel_limits=self.vel,
            acc_limits=self.vel * self.config.accel_scale,
            is_valid=valid,
            check_step_s=self.config.check_step_s,
            name=name,
            lower=self.lower,
            upper=self.upper,
        )
