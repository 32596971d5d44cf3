"""Parking a geometry (its proximity role out of the station's context) takes it out of
contact exactly as excluding it against every geometry does. Sleeping objects and the
kinematic person are parked; the physics must be the same, bit for bit, as when they
were exclusions (the way before parking, rebuilt here as the reference)."""

from __future__ import annotations

import numpy as np
import pytest
from pydrake.geometry import Role
from pydrake.math import RigidTransform

from pact_drake.scenario import load_scenario
from pact_drake.sim.station import build_station
from pact_drake.world import HUMANOID_JOINTS


def _with_exclusions(station):
    """Make ``station`` filter the person and sleeping objects with exclusions against
    every proximity geometry instead of parking them (call before any object sleeps)."""
    filters, sleep = station.filters, station.sleep
    assert not sleep.support.supported(station.context)
    filters.unpark("person")
    person = frozenset(g.get_value() for g in station.person_geometry_ids())
    filters.exclude_ids("person", person, filters.all_ids - person)

    def set_sleeping(asleep: frozenset) -> None:
        before = sleep.support.supported(sleep.context)
        sleep.support.set_supported(sleep.context, asleep)
        for index in sorted(before - asleep, key=int):
            filters.remove(("sleep", index))
        for index in sorted(asleep - before, key=int):
            filters.exclude_ids(("sleep", index), sleep._geometries(index), filters.all_ids)

    sleep._set_sleeping = set_sleeping
    return station


def _episode(station) -> dict:
    """Objects fall asleep; one is lifted (it wakes and falls), the person's hand wakes
    another, and one is carried for a while; the state and contacts at the end."""
    station.hold_fetch()
    station.advance(0.5)
    asleep = sorted(station.sleeping_objects())
    lifted, touched, carried = asleep[0], asleep[1], asleep[2]
    X = station.object_pose(lifted)
    station.set_object_pose(lifted, RigidTransform(X.rotation(), X.translation() + [0, 0, 0.05]))
    p = station.object_pose(touched).translation()
    pose = np.zeros(4 + len(HUMANOID_JOINTS))
    pose[:4] = (p[0] - 0.3, p[1] + 0.2, 0.93, 0.0)
    station.set_person_pose(pose)
    station.set_object_collisions(carried, False)
    station.advance(0.4)
    awake_midway = set(station.object_ids()) - set(station.sleeping_objects())
    station.set_object_collisions(carried, True)
    station.advance(0.6)
    pc = station.plant_context()
    contacts = station.plant.get_contact_results_output_port().Eval(pc)
    return {
        "q": station.plant.GetPositions(pc).copy(),
        "v": station.plant.GetVelocities(pc).copy(),
        "asleep": sorted(station.sleeping_objects()),
        "awake_midway": awake_midway,
        "contacts": contacts.num_point_pair_contacts(),
        "lifted": (lifted, X.translation(), station.object_pose(lifted).translation()),
        "touched": touched,
        "in_context": len(station.query_object().inspector().GetAllGeometryIds(
            Role.kProximity)),
    }


@pytest.fixture(scope="module")
def both():
    scenario = load_scenario("default", [])
    parked = _episode(build_station(scenario))
    excluded = _episode(_with_exclusions(build_station(scenario)))
    return parked, excluded


def test_parking_simulates_exactly_as_exclusions(both):
    parked, excluded = both
    np.testing.assert_array_equal(parked["q"], excluded["q"])
    np.testing.assert_array_equal(parked["v"], excluded["v"])
    assert parked["asleep"] == excluded["asleep"]
    assert parked["contacts"] == excluded["contacts"]


def test_the_episode_exercises_waking_contact_and_parking(both):
    """Controls: the comparison above is between runs where things happened."""
    parked, excluded = both
    lifted, before, after = parked["lifted"]
    assert after[2] < before[2] + 0.04  # it fell back from 5 cm up
    assert {lifted, parked["touched"]} <= parked["awake_midway"]
    assert parked["contacts"] > 0  # awake objects rest on their surfaces
    assert parked["asleep"]  # and others sleep
    # Parked geometries are out of the context's proximity engine; excluded ones are not.
    assert parked["in_context"] < excluded["in_context"]
