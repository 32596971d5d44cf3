"""The last tier of a pick under a shelf board: side grasps pitched down.

A level side grasp holds the wrist at the grasp's height. For an object that stands
low on a shelf (a folded towel: its grasp 4.6 cm above the surface) the wrist then
meets the shelf's surface within its own radius, and a top or tilted grasp meets the
board above. Pitched down by ``PITCH_RAD`` about the closing direction, the same grasp
keeps the fingers where they were and lifts the wrist (5 cm at the Fetch's 0.305 m
from wrist to grasp). A mixin of :class:`planners.grasp.GraspPlanner`, run only after
every other grasp has failed, so that the goals other grasps serve plan as before.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
from pact_drake.planners.grasp_geometry import GraspCandidate, grasp_candidates, untried
from pact_drake.planners.grasp_plans import PickPlan
from pydrake.math import RigidTransform, RotationMatrix

from pact_drake.world import ObjectKind, Receptacle

PITCH_RAD = math.radians(10)


def pitched_side_grasps(kind: ObjectKind, clearance_margin: float) -> list[GraspCandidate]:
    """The object's side grasps pitched down by ``PITCH_RAD`` about G's y axis (the
    closing direction), the grasp point kept; named ``<side name>_pitched``."""
    tilt = RotationMatrix.MakeYRotation(PITCH_RAD)
    out = []
    for c in grasp_candidates(kind, clearance_margin=clearance_margin):
        if c.is_side:
            R = c.X_OG.rotation().multiply(tilt)
            approach = np.array(R.col(0))
            approach.setflags(write=False)
            out.append(replace(c, name=f"{c.name}_pitched",
                               X_OG=RigidTransform(R, c.X_OG.translation()), approach_O=approach))
    return out


class PitchedMixin:
    """The pitched side grasps' tier of ``plan_pick`` (see the module docstring)."""

    def _pick_pitched(self, object_id: str, rec: Receptacle, X_WO, lift: float,
                      skip_bases) -> PickPlan | None:
        """A pick in a pitched side grasp from the first tier's standoffs, with its own
        IK budget; None where none works or ``rec`` has no board above it."""
        if rec.clearance is None:
            return None
        kind = self.world.kinds[self.world.catalog.object(object_id).kind]
        cands = pitched_side_grasps(kind, self.config.padding_m + 0.006)
        p_WO = X_WO.translation()
        self.ik_budget = self.config.ik_budget
        for base in untried(self._standoffs(rec, p_WO), skip_bases)[: self.config.max_standoffs]:
            plan = self._pick_from(object_id, cands, base, X_WO, lift, rec, sideways=True)
            if plan is not None:
                self.notes.append(
                    f"picked '{object_id}' in a side grasp pitched {math.degrees(PITCH_RAD):.0f}"
                    f" degrees down (no other grasp under '{rec.id}' was collision-free)")
                return plan
            if self.ik_budget <= 0:
                break
        return None
