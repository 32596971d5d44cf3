"""pitched_side_grasps: the side grasps keep their fingers (grasp point and closing
direction) and the approach dips by PITCH_RAD (analytic)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from pact_drake.planners.grasp_geometry import grasp_candidates
from pact_drake.planners.grasp_pitched import PITCH_RAD, pitched_side_grasps

from pact_drake.catalog import load_object_kinds


def test_pitched_side_grasps_keep_the_fingers_and_point_the_approach_down():
    towel = load_object_kinds()["towel"]
    sides = [c for c in grasp_candidates(towel, clearance_margin=0.016) if c.is_side]
    pitched = pitched_side_grasps(towel, 0.016)
    assert sides and len(pitched) == len(sides)
    for level, c in zip(sides, pitched, strict=True):
        assert c.is_side and c.is_pitched and not level.is_pitched
        np.testing.assert_array_equal(c.X_OG.translation(), level.X_OG.translation())
        # The closing direction (G's y) is kept; the approach dips by PITCH_RAD.
        np.testing.assert_allclose(c.X_OG.rotation().col(1), level.X_OG.rotation().col(1),
                                   atol=1e-12)
        assert c.approach_O[2] == pytest.approx(-math.sin(PITCH_RAD), abs=1e-12)
        np.testing.assert_allclose(c.approach_O, c.X_OG.rotation().col(0), atol=1e-12)
