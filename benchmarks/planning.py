"""Planning and execution benchmark over random feasible pick-and-place goals.

    python -m benchmarks.planning --goals 100 [--fidelity both|physics|kinematic] [--seed 0]

(Run it as a module: benchmarks/logging.py would shadow the standard library
if the script were run by path.)

Goals are drawn (from the seed) across all scenes: an object on an open surface or
a shelf, carried to an open surface at a reachable height in another place (the
deliberately unreachable receptacles are excluded). Each fidelity runs the same
goals. Prints success rate and the median / p95 of base and arm planning, IK,
TOPP-RA, trajectory duration, the physics real-time factor and wall time per goal.
"""

from __future__ import annotations

import argparse
import time
from collections import defaultdict

import numpy as np
from tqdm import tqdm

from pact_drake.catalog import is_reachable_receptacle, list_scenes, load_object_kinds, load_scene
from pact_drake.execution import AssistanceExecutor, build_assistance_station
from pact_drake.scenario import load_scenario
from pact_drake.world import Goal
from planners.grasp_geometry import grasp_candidates


def feasible_goals(n: int, seed: int) -> list[tuple[str, Goal]]:
    rng = np.random.default_rng(seed)
    kinds = load_object_kinds()
    pools = {}
    for scene in list_scenes():
        cat = load_scene(scene)
        recs = {r.id: r for r in cat.receptacles}
        targets = [
            r
            for r in cat.receptacles
            if is_reachable_receptacle(r)
            and r.clearance is None
            and 0.4 <= r.center[2] <= 1.2
            and min(r.extent) >= 0.4
        ]
        objects = [
            o
            for o in cat.objects
            if is_reachable_receptacle(recs[o.receptacle]) and grasp_candidates(kinds[o.kind])
        ]
        pools[scene] = (objects, targets)
    scenes = sorted(pools)
    goals = []
    for k in range(n):
        scene = scenes[k % len(scenes)]
        objects, targets = pools[scene]
        obj = objects[rng.integers(len(objects))]
        choices = [t for t in targets if t.id != obj.receptacle]
        target = choices[rng.integers(len(choices))]
        goals.append((scene, Goal("pick_place", obj.id, target.id)))
    return goals


def pct(values, q):
    return float(np.percentile(values, q)) if values else float("nan")


def run(fidelity: str, goals, seed: int) -> dict[str, list[float]]:
    stats: dict[str, list[float]] = defaultdict(list)
    by_scene = defaultdict(list)
    for scene, goal in goals:
        by_scene[scene].append(goal)
    bar = tqdm(total=len(goals), desc=fidelity)
    for scene, scene_goals in by_scene.items():
        scenario = load_scenario("default", [f"station.scene={scene}"])
        station = build_assistance_station(scenario)
        executor = AssistanceExecutor(station, scenario.planning, seed, fidelity)
        for goal in scene_goals:
            # Each goal starts from the catalog's scene (objects reset, robot stowed).
            for oid, X in station.handles.scene.X_WO_default.items():
                station.set_object_pose(oid, X)
            t0 = time.perf_counter()
            out = executor.execute_goal(goal)
            stats["wall_s"].append(time.perf_counter() - t0)
            stats["success"].append(float(out.success))
            if not out.success:
                stats["failures"].append(
                    f"{scene}:{goal.object_id}->{goal.receptacle}:{out.reason}"
                )
            t = executor.last_timings
            if out.success or t:
                for key in ("base_plan_s", "arm_plan_s", "ik_s", "retime_s", "plan_s"):
                    if key in t:
                        stats[key].append(t[key])
                stats["trajectory_s"].append(out.trajectory_duration_s)
                if fidelity == "physics" and t.get("execute_s"):
                    stats["rtf"].append(out.trajectory_duration_s / t["execute_s"])
            bar.update(1)
    bar.close()
    return stats


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--goals", type=int, default=100)
    parser.add_argument("--fidelity", default="both", choices=["both", "physics", "kinematic"])
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    goals = feasible_goals(args.goals, args.seed)
    fidelities = ["kinematic", "physics"] if args.fidelity == "both" else [args.fidelity]
    results = {f: run(f, goals, args.seed) for f in fidelities}
    rows = [
        ("success rate", "success", None),
        ("base plan (s)", "base_plan_s", 1),
        ("arm plan (s, all arm motions of a goal)", "arm_plan_s", 1),
        ("IK (s)", "ik_s", 1),
        ("TOPP-RA + dense check (s)", "retime_s", 1),
        ("planning total (s)", "plan_s", 1),
        ("trajectory duration (s)", "trajectory_s", 1),
        ("physics real-time factor", "rtf", 1),
        ("wall time per pick-and-place (s)", "wall_s", 1),
    ]
    print(f"\n{len(goals)} goals across {len({s for s, _ in goals})} scenes, seed {args.seed}")
    header = f"{'metric':44s}" + "".join(
        f"{f + ' median':>18s}{f + ' p95':>16s}" for f in fidelities
    )
    print(header)
    for label, key, _ in rows:
        line = f"{label:44s}"
        for f in fidelities:
            vals = results[f].get(key, [])
            if key == "success":
                line += f"{100 * np.mean(vals) if vals else float('nan'):17.1f}%{'':>16s}"
            else:
                line += f"{pct(vals, 50):18.3f}{pct(vals, 95):16.3f}"
        print(line)
    for f in fidelities:
        for failure in results[f].get("failures", []):
            print(f"  {f} failure: {failure}")


if __name__ == "__main__":
    main()
