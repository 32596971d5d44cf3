"""Inverse kinematics of the Fetch's grasp frame (Drake InverseKinematics).

The IK plant holds the Fetch alone; collision avoidance is by rejection with
the planning world's checker (the scene has hundreds of geometries and a
collision-free solution is rarely the first local optimum anyway). The base,
head and fingers are fixed; the torso and the seven arm joints are solved for,
within their joint limits, staying close to a nominal posture. A target beyond the
arm's reach (planners.arm_reach) fails without running the solver.
"""

from __future__ import annotations

import time
from collections.abc import Callable

import numpy as np
from pact_drake.models import model_path
from pact_drake.planners.arm_reach import ArmReach
from pact_drake.planners.collision import GRASP_FRAME
from pydrake.math import RigidTransform
from pydrake.multibody.inverse_kinematics import InverseKinematics
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import MultibodyPlant
from pydrake.solvers import Solve

from pact_drake.fetch import FetchSpec, load_fetch_spec


class FetchIK:
    """Solves q for a grasp-frame pose at a fixed base pose."""

    def __init__(
        self,
        *,
        position_tolerance: float = 0.001,
        angle_tolerance: float = 0.01,
    ) -> None:
        self.model: FetchSpec = load_fetch_spec()
        self.plant = MultibodyPlant(0.0)
        Parser(self.plant).AddModels(str(model_path("fetch", "fetch.urdf")))
        self.plant.Finalize()
        self.context = self.plant.CreateDefaultContext()
        self.grasp_frame = self.plant.GetFrameByName(GRASP_FRAME)
        self.position_tolerance = position_tolerance
        self.angle_tolerance = angle_tolerance
        self.reach = ArmReach(self.plant, self.model, GRASP_FRAME,
                              position_tolerance=position_tolerance,
                              angle_tolerance=angle_tolerance)
        self.num_solves = 0
        self.num_out_of_reach = 0
        self.solve_time_s = 0.0
        self._last_program = None  # (key, program, q, its InverseKinematics)

    def X_WG(self, q: np.ndarray) -> RigidTransform:
        self.plant.SetPositions(self.context, q)
        return self.plant.CalcRelativeTransform(
            self.context, self.plant.world_frame(), self.grasp_frame
        )

    def solve(
        self,
        X_WG: RigidTransform,
        q_fixed: np.ndarray,
        seeds: list[np.ndarray],
        *,
        accept: Callable[[np.ndarray], bool] | None = None,
        nominal: np.ndarray | None = None,
        level_band: tuple[float, float] | None = None,
        hold_torso: bool = False,
    ) -> np.ndarray | None:
        """A Fetch q placing the grasp frame at ``X_WG``, or None.

        ``q_fixed`` supplies the base, head and fingers; each seed (a full q)
        is tried in turn and the first solution that ``accept`` takes is
        returned. ``level_band`` (dz_low, dz_high) keeps the wrist-flex joint
        within that band of the grasp frame's height: a level wrist reaching
        in under a shelf board. ``hold_torso`` keeps the torso at ``q_fixed``'s
        height (it moves at only 0.1 m/s).
        """
        m = self.model
        free = m.arm if hold_torso else m.arm_torso
        fixed = np.setdiff1d(np.arange(m.n), free)
        nominal = m.ready if nominal is None else nominal
        # The fixed joints where q_fixed has them, inside their limits (a physics state
        # may hold one a hair outside: the program would then be infeasible).
        pinned = np.clip(q_fixed[fixed], m.lower[fixed], m.upper[fixed])
        started = time.perf_counter()
        if self.reach.out_of_reach(X_WG, q_fixed, hold_torso):
            self.num_out_of_reach += 1
            self.solve_time_s += time.perf_counter() - started
            return None
        prog, q = self._program(X_WG, free, fixed, pinned, nominal, level_band)
        self.solve_time_s += time.perf_counter() - started
        for seed in seeds:
            started = time.perf_counter()
            guess = np.array(q_fixed, float)
            guess[free] = np.clip(seed[free], m.lower[free], m.upper[free])
            prog.SetInitialGuess(q, guess)
            result = Solve(prog)
            self.num_solves += 1
            self.solve_time_s += time.perf_counter() - started
            if not result.is_success():
                continue
            sol = np.array(result.GetSolution(q))
            sol[fixed] = q_fixed[fixed]
            sol = np.clip(sol, m.lower, m.upper)
            if accept is None or accept(sol):
                return sol
        return None

    def _program(self, X_WG: RigidTransform, free: np.ndarray, fixed: np.ndarray,
                 pinned: np.ndarray, nominal: np.ndarray,
                 level_band: tuple[float, float] | None):
        """The IK program (and its q) for this target: the last one again when the target,
        the pinned joints, the nominal posture and the band are the same (a search tries
        seed after seed on one target; only the initial guess changes)."""
        key = (np.asarray(X_WG.GetAsMatrix34()).tobytes(), free.tobytes(), pinned.tobytes(),
               np.asarray(nominal, float).tobytes(), level_band)
        if self._last_program is not None and self._last_program[0] == key:
            return self._last_program[1], self._last_program[2]
        ik = InverseKinematics(self.plant, self.context, with_joint_limits=True)
        q = ik.q()
        prog = ik.get_mutable_prog()
        prog.AddBoundingBoxConstraint(pinned, pinned, q[fixed])
        p = X_WG.translation()
        tol = self.position_tolerance
        ik.AddPositionConstraint(
            self.grasp_frame, np.zeros(3), self.plant.world_frame(), p - tol, p + tol
        )
        ik.AddOrientationConstraint(
            self.plant.world_frame(),
            X_WG.rotation(),
            self.grasp_frame,
            RigidTransform().rotation(),
            self.angle_tolerance,
        )
        if level_band is not None:
            wrist = self.plant.GetFrameByName("wrist_flex_link")
            lo = np.array([-np.inf, -np.inf, p[2] + level_band[0]])
            hi = np.array([np.inf, np.inf, p[2] + level_band[1]])
            ik.AddPositionConstraint(wrist, np.zeros(3), self.plant.world_frame(), lo, hi)
        prog.AddQuadraticErrorCost(np.eye(len(free)) * 0.1, nominal[free], q[free])
        # The program holds pointers into ik (its constraints): keep ik alive with it.
        self._last_program = (key, prog, q, ik)
        return prog, q
