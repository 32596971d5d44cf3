"""Configurations at the apartment's kitchen counter, shared by the collision-check tests."""

from __future__ import annotations

import numpy as np
from pact_drake.planners.collision import PlanningWorld

from pact_drake.fetch import load_fetch_spec

M = load_fetch_spec()


def counter_configurations(world: PlanningWorld, n: int, seed: int) -> np.ndarray:
    """Full plant q's: the base beside the kitchen counter, the torso and arm anywhere."""
    rng = np.random.default_rng(seed)
    counter = world.catalog.receptacle("kitchen_counter").center
    lo = world.plant.GetPositionLowerLimits()[world.fetch_slice]
    hi = world.plant.GetPositionUpperLimits()[world.fetch_slice]
    idx = np.asarray(M.arm_torso)
    Q = np.tile(world.full_q(M.ready), (n, 1))
    fetch = Q[:, world.fetch_slice]
    fetch[:, M.base] = np.column_stack([counter[0] + rng.uniform(-0.6, 0.6, n),
                                        counter[1] + 0.75 + rng.uniform(-0.1, 0.2, n),
                                        -np.pi / 2 + rng.uniform(-0.5, 0.5, n)])
    fetch[:, idx] = rng.uniform(np.maximum(lo[idx], -3.0), np.minimum(hi[idx], 3.0),
                                (n, len(idx)))
    Q[:, world.fetch_slice] = fetch
    return Q


def checker_verdicts(world: PlanningWorld, Q: np.ndarray) -> np.ndarray:
    """The checker's own answers for full plant q's."""
    return np.asarray(world.checker.CheckConfigsCollisionFree(list(Q)), bool)
