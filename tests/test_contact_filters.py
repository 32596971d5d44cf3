"""The station's contact filters (persistent, incremental) filter exactly the pairs that
the same exclusions declared as Drake transient declarations filter; a parked geometry
(a sleeping object's, out of the proximity engine) counts as excluded against all."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from pydrake.geometry import CollisionFilterDeclaration, GeometrySet, Role

from pact_drake.scenario import load_scenario
from pact_drake.sim.station import build_station


@pytest.fixture(scope="module")
def station():
    return build_station(load_scenario("default", []))


def _filtered_rows(inspector, rows, columns) -> np.ndarray:
    """Pair filtered, or either geometry without its proximity role (parked)."""
    present = {g: inspector.GetProximityProperties(g) is not None for g in rows + columns}
    return np.array([[not (present[a] and present[b]) or inspector.CollisionFiltered(a, b)
                      for b in columns] for a in rows])


def _reference(station, rows, columns) -> np.ndarray:
    """The same exclusions as transient declarations in a fresh context (the old way)."""
    context = station.diagram.CreateDefaultContext()
    sg_context = station.scene_graph.GetMyMutableContextFromRoot(context)
    manager = station.scene_graph.collision_filter_manager(sg_context)
    ids = {g.get_value(): g for g in
           station.scene_graph.model_inspector().GetAllGeometryIds(Role.kProximity)}
    exclusions = list(station.filters._exclusions.values())
    exclusions += [(parked, frozenset(ids)) for _, parked in station.filters._parked.values()]
    for A, B in exclusions:
        manager.ApplyTransient(CollisionFilterDeclaration().ExcludeBetween(
            GeometrySet([ids[i] for i in A]), GeometrySet([ids[i] for i in B])))
    inspector = station.scene_graph.get_query_output_port().Eval(sg_context).inspector()
    return _filtered_rows(inspector, rows, columns)


def _check(station, rows, columns) -> None:
    inspector = station.query_object().inspector()
    np.testing.assert_array_equal(_filtered_rows(inspector, rows, columns),
                                  _reference(station, rows, columns))


def test_filters_match_transient_declarations_after_random_changes(station):
    rng = np.random.default_rng(20)
    everything = list(station.scene_graph.model_inspector().GetAllGeometryIds(Role.kProximity))
    objects = station.object_ids()
    bodies = station.handles.scene.object_bodies
    person = station.person_geometry_ids()
    station.advance(0.3)  # most objects fall asleep
    assert len(station.sleeping_objects()) > len(objects) // 2
    touched: set[str] = set()
    for step in range(40):
        kind = rng.integers(4)
        oid = objects[rng.integers(len(objects))]
        touched.add(oid)
        if kind == 0:
            station.wake_object(oid)
        elif kind == 1:  # put one to sleep, as update() does
            asleep = station.sleep_support.supported(station.context)
            station.sleep._set_sleeping(asleep | {bodies[oid]})
        elif kind == 2:
            station.set_object_collisions(oid, bool(rng.integers(2)))
        else:
            station._filter_person_from_physics(bool(rng.integers(2)))
        if step % 10 == 9:
            rows = person + [g for o in sorted(touched)
                             for g in station.plant.GetCollisionGeometriesForBody(
                                 station.object_body(o))]
            _check(station, rows, everything)
    # Back to the plain state: only the person filtered, nothing carried or asleep.
    for oid in objects:
        station.set_object_collisions(oid, True)
    station.wake_all()
    station._filter_person_from_physics(True)
    assert station.filters.keys() == ["person"]
    rows = [g for o in objects
            for g in station.plant.GetCollisionGeometriesForBody(station.object_body(o))]
    _check(station, rows + person, everything)


def test_person_distance_leaves_the_filters_as_they_were(station):
    before = sorted(map(str, station.filters.keys()))
    station.person_fetch_distance()
    assert sorted(map(str, station.filters.keys())) == before
    assert station.filters.active("person")


def test_sleep_wakes_exactly_the_objects_near_a_wake_point(station):
    """update()'s vectorised distances decide as the per-object formula does (the wake
    radius set between the objects' distances, so that a wrong distance shows)."""
    rng = np.random.default_rng(7)
    sleep, objects = station.sleep, station.object_ids()
    config = sleep.config
    try:
        for _ in range(6):
            sleep._set_sleeping(frozenset(station.handles.scene.object_bodies.values()))
            target = station.object_pose(objects[rng.integers(len(objects))]).translation()
            pose = np.zeros(18)
            pose[:4] = (target[0] + rng.uniform(-1, 1), target[1] + rng.uniform(-1, 1), 0.93,
                        rng.uniform(-np.pi, np.pi))
            station.set_person_pose(pose)
            points = sleep._wake_points()
            distance = {oid: np.min(np.linalg.norm(
                points - station.object_pose(oid).translation(), axis=1)) for oid in objects}
            radius = float(np.quantile(list(distance.values()), rng.uniform(0.1, 0.6)))
            sleep.config = replace(config, wake_radius=radius)
            sleep.update()
            awake = set(objects) - set(station.sleeping_objects())
            assert awake == {oid for oid, d in distance.items() if d < radius}
            assert 0 < len(awake) < len(objects)
    finally:
        sleep.config = config
