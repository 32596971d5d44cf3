"""Hybrid fidelity: physics, with empty-handed base drives stepped kinematically."""

import numpy as np
import pytest

from pact_drake.scenario import load_scenario, validate_ranges
from pact_drake.sim.execution import AssistanceExecutor, build_assistance_station
from pact_drake.world import Goal

GOAL = Goal("pick_place", "red_mug", "dining_table")


def _run(fidelity: str):
    scenario = load_scenario("default", ["station.scene=apartment"])
    station = build_assistance_station(scenario)
    executor = AssistanceExecutor(station, scenario.planning, 11, fidelity)
    steps0 = station.simulator.get_num_steps_taken()
    outcome = executor.execute_goal(GOAL)
    return outcome, executor, station.simulator.get_num_steps_taken() - steps0


@pytest.fixture(scope="module")
def runs():
    return {f: _run(f) for f in ("physics", "hybrid")}


@pytest.mark.slow
def test_hybrid_succeeds_on_the_same_plan_with_fewer_physics_steps(runs):
    (phys, ex_p, steps_p), (hyb, ex_h, steps_h) = runs["physics"], runs["hybrid"]
    assert phys.success and hyb.success
    assert [s.name for s in ex_p.last_plan.segments] == [s.name for s in ex_h.last_plan.segments]
    drives = sum(s.duration for s in ex_h.last_plan.segments if s.name == "navigate")
    assert drives > 1.0
    # The empty-handed drive (navigate) was not simulated; transport (holding) was.
    assert steps_h < steps_p
    step = ex_h.station.config.time_step
    assert steps_p - steps_h >= 0.8 * drives / step
    np.testing.assert_allclose(hyb.final_position, phys.final_position, atol=0.03)


def test_hybrid_is_a_valid_scenario_fidelity_and_unknown_ones_are_refused():
    ok = validate_ranges(load_scenario("default", ["episode.fidelity=hybrid"]))
    assert ok.episode.fidelity == "hybrid"
    with pytest.raises(ValueError, match="episode.fidelity"):
        validate_ranges(load_scenario("default", ["episode.fidelity=semi"]))
