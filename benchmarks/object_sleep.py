"""What object sleep costs: CPU per decision, per sleep-set change, and changes per second.

    python -m benchmarks.object_sleep [--scene apartment] [--repeats 20] [--stops 8]

On a settled station (most objects asleep) it times, in CPU seconds
(``time.process_time``):

* one ``ObjectSleep.update()`` that changes nothing (the decision itself);
* one physics step with all objects asleep;
* one change of the sleeping set (one object woken, then put back to sleep) through
  the station's filters (which park a sleeping object's geometries out of the
  proximity engine), and, as the reference, through one Drake transient declaration
  over the whole sleeping set, removed and declared again on each change (the
  mechanism before issue #20's change), on a second context with the person's
  transient filter below it as the station had.

Then the person walks past ``--stops`` receptacles (a kinematic clip through their
centres at 1 m/s; the person's hands wake what they pass), and it counts the
``update()`` calls and the sleeping-set changes per simulated second and the share of
the CPU time spent changing the set. Run it with ``PYTHONPATH`` at an older copy of
the code to time the walk there (the filter timings need this version's station).
"""

from __future__ import annotations

import argparse
import hashlib
import time

import numpy as np
from pydrake.geometry import CollisionFilterDeclaration, GeometrySet, Role

from pact_drake.clips import standing_pose
from pact_drake.scenario import load_scenario
from pact_drake.sim.station import Station, build_station
from pact_drake.world import MotionClip


def _cpu(fn, repeats: int) -> float:
    """CPU seconds per call of ``fn`` (mean of ``repeats``)."""
    start = time.process_time()
    for _ in range(repeats):
        fn()
    return (time.process_time() - start) / repeats


def time_changes(station: Station, repeats: int) -> tuple[float, float]:
    """(station filters, whole-set transient) CPU seconds per sleeping-set change."""
    sleep, bodies = station.sleep, station.handles.scene.object_bodies
    asleep = station.sleep_support.supported(station.context)
    index = bodies[sorted(station.sleeping_objects())[0]]

    def toggle() -> None:
        sleep._set_sleeping(asleep - {index})
        sleep._set_sleeping(asleep)

    new = _cpu(toggle, repeats) / 2
    context = station.diagram.CreateDefaultContext()
    manager = station.scene_graph.collision_filter_manager(
        station.scene_graph.GetMyMutableContextFromRoot(context))
    inspector = station.scene_graph.model_inspector()
    everything = GeometrySet(list(inspector.GetAllGeometryIds(Role.kProximity)))
    person = station.person_geometry_ids()
    others = [g for g in inspector.GetAllGeometryIds(Role.kProximity) if g not in person]
    manager.ApplyTransient(CollisionFilterDeclaration().ExcludeBetween(
        GeometrySet(person), GeometrySet(others)))
    geometries = {i: list(station.plant.GetCollisionGeometriesForBody(station.plant.get_body(i)))
                  for i in asleep}
    state = {"filter": None}

    def declare(bodies_asleep) -> None:
        if state["filter"] is not None:
            manager.RemoveDeclaration(state["filter"])
        mine = [g for i in bodies_asleep for g in geometries[i]]
        state["filter"] = manager.ApplyTransient(
            CollisionFilterDeclaration().ExcludeBetween(GeometrySet(mine), everything))

    declare(asleep)
    old = _cpu(lambda: (declare(asleep - {index}), declare(asleep)), max(repeats // 4, 2)) / 2
    return new, old


def walk_clip(station: Station, stops: int) -> MotionClip:
    """The person walks at 1 m/s from its start through ``stops`` receptacle centres."""
    start = standing_pose(*station.catalog.person_start)
    points = [np.asarray(start[:2])]
    points += [np.asarray(r.center[:2]) for r in station.catalog.receptacles[:stops]]
    times, t = [0.0], 0.0
    for a, b in zip(points[:-1], points[1:], strict=True):
        t += max(float(np.linalg.norm(b - a)), 0.1)
        times.append(t)
    pelvis = tuple((float(p[0]), float(p[1]), float(start[2]), float(start[3])) for p in points)
    joints = tuple(tuple(float(v) for v in start[4:]) for _ in points)
    return MotionClip(name="walk", times=tuple(times), pelvis=pelvis, joints=joints)


def time_walk(station: Station, stops: int) -> dict:
    """Play the walk, counting decisions and sleeping-set changes (CPU seconds)."""
    sleep = station.sleep
    counts = {"updates": 0, "changes": 0, "change_cpu": 0.0}
    update, set_sleeping = sleep.update, sleep._set_sleeping

    def counted_update() -> None:
        counts["updates"] += 1
        update()

    def counted_set(asleep) -> None:
        counts["changes"] += 1
        start = time.process_time()
        set_sleeping(asleep)
        counts["change_cpu"] += time.process_time() - start

    sleep.update, sleep._set_sleeping = counted_update, counted_set
    clip = walk_clip(station, stops)
    t0, cpu0 = station.time, time.process_time()
    try:
        station.play_clip(clip)
    finally:
        sleep.update, sleep._set_sleeping = update, set_sleeping
    counts["sim_s"] = station.time - t0
    counts["cpu_s"] = time.process_time() - cpu0
    return counts


def state_digest(station: Station) -> str:
    """SHA-256 (first 12 hex) of the plant's whole state: equal runs, equal digests."""
    x = station.plant.GetPositionsAndVelocities(station.plant_context())
    return hashlib.sha256(np.ascontiguousarray(x).tobytes()).hexdigest()[:12]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scene", default="apartment")
    parser.add_argument("--repeats", type=int, default=20)
    parser.add_argument("--stops", type=int, default=8)
    args = parser.parse_args()
    station = build_station(load_scenario("default", [f"station.scene={args.scene}"]))
    station.advance(0.3)
    n_geometries = len(station.scene_graph.model_inspector().GetAllGeometryIds(Role.kProximity))
    print(f"scene {args.scene}: {len(station.object_ids())} objects, {n_geometries} proximity "
          f"geometries, {len(station.sleeping_objects())} asleep after 0.3 s")
    print(f"update() with no change: {1e3 * _cpu(station.sleep.update, args.repeats):.3f} ms CPU")
    step = _cpu(lambda: station.simulator.AdvanceTo(station.time + station.config.time_step),
                args.repeats)
    print(f"one physics step ({station.config.time_step * 1e3:.0f} ms), all asleep: "
          f"{1e3 * step:.2f} ms CPU")
    if hasattr(station, "filters"):
        new, old = time_changes(station, args.repeats)
        print(f"sleeping-set change: {1e3 * new:.2f} ms CPU (station filters); "
              f"{1e3 * old:.1f} ms CPU (one transient over the set, the old way): "
              f"{old / new:.0f}x")
    walk = time_walk(station, args.stops)
    sim = walk["sim_s"]
    print(f"walk past {args.stops} receptacles: {sim:.1f} s simulated, {walk['cpu_s']:.1f} s CPU; "
          f"{walk['updates'] / sim:.1f} update() and {walk['changes'] / sim:.2f} set changes "
          f"per simulated s; changes cost {walk['change_cpu']:.2f} s CPU "
          f"({100 * walk['change_cpu'] / walk['cpu_s']:.0f}% of the walk); "
          f"state after it {state_digest(station)}")


if __name__ == "__main__":
    main()
