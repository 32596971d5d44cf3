"""Planning and execution benchmark over pick-and-place goals: feasible ones, or the
goals the simulated people really need.

    python -m benchmarks.planning [--goals feasible|needs] [--count N]
        [--fidelity both|physics|kinematic] [--seed 0] [--verify-declined K]
        [--set planning.arm_time_limit_s=30 ...]

(Run it as a module: benchmarks/logging.py would shadow the standard library
if the script were run by path.)

``--goals feasible`` (the default; ``--count`` 100): goals drawn (from the seed)
across all scenes that are FEASIBLE by this rule (:func:`feasible_pair`): the
source and target receptacles are reachable kinds
(not wardrobe tops or display cases) with surfaces between 0.3 and 1.2 m; an
object under a shelf board (a receptacle with a clearance) must have a side grasp
(the gripper cannot reach down under a board) that approaches from an accessible
side (scene_rules.accessible_sides) and holds the object at least 7 cm above the
surface (the wrist, about 6 cm in radius, passes over the shelf's front edge at
that height); a shelf target needs such a side grasp too, and clearance >= object
height + 0.12 m gripper headroom (SceneRules); the target surface must be wider
than the object's footprint circle plus the edge margins.

``--goals needs`` (``--count`` 0: all of them): the simulated people's own Type 1
tasks, as episodes produce them: every person (10) in every scene (5) at the
protocol's hours 9-20 of day 0, the tasks of each need after the first (the one
the person does and the robot watches), each from the scene's catalog state. The
benchmark is the judge's side, so it reads the person generator; the robot's
feasibility check (planners.feasibility) sees only the catalog. The executor
checks every goal before planning and declines the infeasible ones; the
benchmark reports the outcome of every goal by failure class, the declines with
their reasons, the check's time per goal (median, p95; the per-scene reach maps
are built first and timed apart), and runs the planner with the check off on up
to ``--verify-declined`` declined goals: how many of them it would in fact do.

Each fidelity runs the same goals. Prints success rate and the median / p95 of
base and arm planning, IK, TOPP-RA, trajectory duration, the physics real-time
factor and wall time per goal, and the planning world's collision checks per second.
OMPL time limits are wall-clock: on a loaded machine pass generous ones
(``--set planning.arm_time_limit_s=30 --set planning.base_time_limit_s=30``).
"""

from __future__ import annotations

import argparse
import time
from collections import defaultdict

import numpy as np
from pact_drake.planners.feasibility import check_goal_feasible, reach_map
from pact_drake.planners.grasp_geometry import footprint_radius, free_sides, grasp_candidates
from tqdm import tqdm

from pact_drake.catalog import is_reachable_receptacle, list_scenes, load_object_kinds, load_scene
from pact_drake.scenario import load_scenario
from pact_drake.seeding import derive_seed
from pact_drake.sim.execution import AssistanceExecutor, build_assistance_station
from pact_drake.world import CollaborationType, Goal

PLACE_MARGIN = 0.05  # PlanningConfig.place_edge_margin_m
HEADROOM = 0.12  # SceneRules.gripper_headroom
WRIST_CLEARANCE = 0.07  # side-grasp height above a shelf surface the wrist needs


def _side_grasp_from(cat, rec, kind, yaw: float) -> bool:
    """A side grasp of the object (at ``yaw`` on ``rec``) from an accessible side, high enough."""
    normals = [np.array(sd.normal) for sd in free_sides(cat, rec)]
    c, s = np.cos(yaw), np.sin(yaw)
    for cand in grasp_candidates(kind):
        if not cand.is_side:  # top and tilted grasps do not count (the rule predates them)
            continue
        if kind.size[2] / 2 + cand.X_OG.translation()[2] < WRIST_CLEARANCE:
            continue
        a = cand.approach_O
        a_W = np.array([c * a[0] - s * a[1], s * a[0] + c * a[1]])
        if any(float(a_W @ -n) >= 0.5 for n in normals):
            return True
    return False


def _is_table_height(rec) -> bool:
    return is_reachable_receptacle(rec) and 0.3 <= rec.center[2] <= 1.2


def feasible_source(cat, rec, obj, kind) -> bool:
    """The object can be picked from ``rec`` (see the module docstring)."""
    if not _is_table_height(rec) or not grasp_candidates(kind):
        return False
    return rec.clearance is None or _side_grasp_from(cat, rec, kind, rec.yaw + obj.yaw)


def feasible_target(cat, rec, kind) -> bool:
    """The object can be set down on ``rec`` (see the module docstring)."""
    if not _is_table_height(rec):
        return False
    if min(rec.extent) < 2 * (footprint_radius(kind) + PLACE_MARGIN):
        return False
    if rec.clearance is None:
        return True
    if rec.clearance < kind.size[2] + HEADROOM:
        return False
    # The object is set down at a yaw that lines a side grasp up with the base.
    return any(
        _side_grasp_from(cat, rec, kind, yaw) for yaw in (0.0, np.pi / 2, np.pi, -np.pi / 2)
    )


def feasible_goals(n: int, seed: int) -> list[tuple[str, Goal]]:
    rng = np.random.default_rng(seed)
    kinds = load_object_kinds()
    pools = {}
    for scene in list_scenes():
        cat = load_scene(scene)
        recs = {r.id: r for r in cat.receptacles}
        pairs = []
        for o in cat.objects:
            kind = kinds[o.kind]
            if not feasible_source(cat, recs[o.receptacle], o, kind):
                continue
            targets = [
                r for r in cat.receptacles if r.id != o.receptacle and feasible_target(cat, r, kind)
            ]
            if targets:
                pairs.append((o, targets))
        pools[scene] = pairs
    scenes = sorted(pools)
    goals = []
    for k in range(n):
        scene = scenes[k % len(scenes)]
        obj, targets = pools[scene][rng.integers(len(pools[scene]))]
        target = targets[rng.integers(len(targets))]
        goals.append((scene, Goal("pick_place", obj.id, target.id)))
    return goals


HOURS = tuple(range(9, 21))  # the protocol's decision hours


def needs_goals(seed: int) -> list[tuple[str, Goal]]:
    """Every Type 1 task after the first of every person's need, in every scene, at
    hours 9-20 of day 0 (the person generator: human.simulator.SimulatedHuman)."""
    from pact_drake.human.profiles import load_profiles
    from pact_drake.human.simulator import SimulatedHuman

    goals = []
    for profile in load_profiles():
        for scene in list_scenes():
            catalog = load_scene(scene)
            person = SimulatedHuman(profile, derive_seed(seed, "human", profile.id))
            for hour in HOURS:
                need = person.need_at(0, hour, catalog, CollaborationType.PICK_PLACE)
                goals.extend((scene, Goal("pick_place", t.object_id, t.receptacle))
                             for t in need.tasks[1:])
    return goals


def random_goals(n: int, seed: int) -> list[tuple[str, Goal]]:
    """``n`` uniformly random (object, other receptacle) pairs across the scenes, feasible
    or not: the feasibility check's declines among them are what the planner is tried on."""
    rng = np.random.default_rng([seed, 23])
    catalogs = {scene: load_scene(scene) for scene in list_scenes()}
    scenes = sorted(catalogs)
    goals = []
    for k in range(n):
        cat = catalogs[scenes[k % len(scenes)]]
        obj = cat.objects[int(rng.integers(len(cat.objects)))]
        targets = [r for r in cat.receptacles if r.id != obj.receptacle]
        target = targets[int(rng.integers(len(targets)))]
        goals.append((cat.name, Goal("pick_place", obj.id, target.id)))
    return goals


def sample(goals: list, count: int, seed: int) -> list:
    """``count`` of ``goals`` drawn without replacement from the seed (all if 0 or more)."""
    if count <= 0 or count >= len(goals):
        return list(goals)
    keep = np.random.default_rng([seed, 17]).choice(len(goals), size=count, replace=False)
    return [goals[i] for i in sorted(keep)]


def pct(values, q):
    return float(np.percentile(values, q)) if values else float("nan")


def _reset_objects(station) -> None:
    """Objects that moved go back to the catalog's poses (a teleport wakes an object,
    so the others are left asleep); the robot goes on from where it is."""
    for oid, X in station.handles.scene.X_WO_default.items():
        if np.linalg.norm(station.object_pose(oid).translation() - X.translation()) > 1e-3:
            station.set_object_pose(oid, X)


def check_all(goals) -> dict[str, list]:
    """The feasibility check of every goal on its scene's catalog (the reach maps built
    first and timed apart): time per goal, the declined goals with their reasons."""
    kinds = load_object_kinds()
    out: dict[str, list] = defaultdict(list)
    catalogs = {}
    for scene, goal in tqdm(goals, desc="feasibility check"):
        if scene not in catalogs:
            catalogs[scene] = load_scene(scene)
            t0 = time.perf_counter()
            reach_map(catalogs[scene]).build()
            out["reach_map_s"].append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        verdict = check_goal_feasible(catalogs[scene], kinds, goal)
        out["check_s"].append(time.perf_counter() - t0)
        if not verdict.feasible:
            label = f"{scene}:{goal.object_id}->{goal.receptacle}: {verdict.reason}"
            out["declined"].append((verdict.code, label))
            out["declined_goals"].append((scene, goal))
    return out


def run(fidelity: str, goals, seed: int, overrides: list[str],
        verify: list | None = None) -> dict[str, list]:
    """Every goal through the executor (which checks it first); then the ``verify``
    goals (declined ones) with the check off: would the planner have done them?"""
    stats: dict[str, list] = defaultdict(list)
    by_scene = defaultdict(list)
    for scene, goal in goals:
        by_scene[scene].append(goal)
    to_verify = defaultdict(list)
    for scene, goal in verify or ():
        to_verify[scene].append(goal)
    bar = tqdm(total=len(goals) + len(verify or ()), desc=fidelity)
    for scene in sorted(set(by_scene) | set(to_verify)):
        scene_goals = by_scene[scene]
        scenario = load_scenario("default", [f"station.scene={scene}", *overrides])
        station = build_assistance_station(scenario)
        t0 = time.perf_counter()
        reach_map(station.catalog, scenario.planning).build()
        stats["reach_map_s"].append(time.perf_counter() - t0)
        executor = AssistanceExecutor(station, scenario.planning, seed, fidelity)
        for goal in scene_goals:
            _reset_objects(station)
            t0 = time.perf_counter()
            out = executor.execute_goal(goal)
            stats["wall_s"].append(time.perf_counter() - t0)
            t = executor.last_timings
            stats["check_s"].append(t["feasibility_s"])
            stats["reason"].append(out.reason)
            label = f"{scene}:{goal.object_id}->{goal.receptacle}"
            if out.reason == "declined":
                stats["declined"].append((out.feasibility, f"{label}: {out.feasibility_reason}"))
                bar.update(1)
                continue
            stats["success"].append(float(out.success))
            if out.note:
                stats["notes"].append(f"{label}: {out.note}")
            if not out.success:
                stats["failures"].append(f"{label}:{out.reason} ({executor.last_failure})")
            if out.success or "plan_s" in t:
                for key in ("base_plan_s", "arm_plan_s", "ik_s", "retime_s", "plan_s"):
                    if key in t:
                        stats[key].append(t[key])
                stats["trajectory_s"].append(out.trajectory_duration_s)
                if fidelity == "physics" and t.get("execute_s"):
                    stats["rtf"].append(out.trajectory_duration_s / t["execute_s"])
            bar.update(1)
        stats["collision_checks"].append(executor.world.num_checks)
        stats["collision_check_s"].append(executor.world.check_time_s)
        stats["guard_answered"].append(executor.world.num_skipped)
        # Would the planner have done the declined goals? (the check off)
        executor.check_feasibility = False
        for goal in to_verify[scene]:
            _reset_objects(station)
            out = executor.execute_goal(goal)
            stats["verified"].append(
                (out.success, f"{scene}:{goal.object_id}->{goal.receptacle}: {out.reason}"))
            bar.update(1)
    bar.close()
    return stats


def _table(results: dict[str, dict], fidelities: list[str]) -> None:
    rows = [
        ("base plan (s)", "base_plan_s"),
        ("arm plan (s, all arm motions of a goal)", "arm_plan_s"),
        ("IK (s)", "ik_s"),
        ("TOPP-RA + dense check (s)", "retime_s"),
        ("planning total (s)", "plan_s"),
        ("trajectory duration (s)", "trajectory_s"),
        ("physics real-time factor", "rtf"),
        ("wall time per pick-and-place (s)", "wall_s"),
        ("executor's feasibility check per goal (ms)", "check_ms"),
    ]
    print(f"{'metric':44s}" + "".join(f"{f + ' median':>18s}{f + ' p95':>16s}"
                                     for f in fidelities))
    line = f"{'success rate (goals not declined)':44s}"
    for f in fidelities:
        vals = results[f].get("success", [])
        line += f"{100 * np.mean(vals) if vals else float('nan'):17.1f}%{'':>16s}"
    print(line)
    for label, key in rows:
        line = f"{label:44s}"
        for f in fidelities:
            if key == "check_ms":
                vals = [1000 * v for v in results[f].get("check_s", [])]
            else:
                vals = results[f].get(key, [])
            line += f"{pct(vals, 50):18.3f}{pct(vals, 95):16.3f}"
        print(line)


def _classes(results: dict[str, dict], fidelities: list[str]) -> None:
    """Every goal's outcome by class (ok, declined, each failure reason)."""
    print(f"\n{'outcome class':44s}" + "".join(f"{f:>18s}" for f in fidelities))
    classes = sorted({r for f in fidelities for r in results[f]["reason"]},
                     key=lambda r: (r != "ok", r != "declined", r))
    for cls in classes:
        line = f"{cls:44s}"
        for f in fidelities:
            reasons = results[f]["reason"]
            n = reasons.count(cls)
            line += f"{n:>9d} {100 * n / len(reasons):6.1f}%  "
        print(line)
    for f in fidelities:
        declined = results[f].get("declined", [])
        n = len(results[f]["reason"])
        print(f"{f}: {len(declined)} of these {n} goals declined by the executor's check")
        verified = results[f].get("verified", [])
        if verified:
            done = sum(ok for ok, _ in verified)
            print(f"  the planner with the check off, on {len(verified)} declined goals: "
                  f"{done} succeeded")
            for ok, r in verified:
                print(f"    {'SUCCESS' if ok else 'failed '} {r}")


def _declines(checked: dict[str, list], total: int) -> None:
    """The feasibility check over all goals: time per goal, declines by class and reason."""
    declined = checked["declined"]
    times = [1000 * t for t in checked["check_s"]]
    maps = checked["reach_map_s"]
    print(f"\nfeasibility check of all {total} goals: {pct(times, 50):.2f} ms median, "
          f"{pct(times, 95):.2f} ms p95, {max(times):.1f} ms max per goal (reach maps: "
          f"{len(maps)} scenes, {np.median(maps):.2f} s median to build, once per scene)")
    share = 100 * len(declined) / total
    print(f"declined as infeasible: {len(declined)} of {total} ({share:.1f}%)")
    for code in sorted({c for c, _ in declined}):
        items = [r for c, r in declined if c == code]
        print(f"  {code}: {len(items)}")
        for r in sorted(set(items)):
            print(f"    {items.count(r)} x {r}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--goals", default="feasible", choices=["feasible", "needs", "random"],
                        help="feasible: goals passing the feasibility rule; needs: the "
                             "people's own Type 1 tasks; random: 1000 random pairs, "
                             "feasible or not (to test the check's declines)")
    parser.add_argument("--count", type=int, default=None,
                        help="goals run (feasible: default 100; needs: default 0 = all; "
                             "random: default 0 = none, only the declined ones verified)")
    parser.add_argument("--fidelity", default="both", choices=["both", "physics", "kinematic"])
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--verify-declined", type=int, default=20,
                        help="run the planner (check off) on up to this many declined goals "
                             "(of all goals, drawn from the seed)")
    parser.add_argument("--set", action="append", default=[], metavar="SECTION.FIELD=VALUE",
                        help="scenario override, e.g. planning.arm_time_limit_s=30")
    args = parser.parse_args()
    if args.goals == "feasible":
        goals = feasible_goals(100 if args.count is None else args.count, args.seed)
        total = len(goals)
    else:
        everything = needs_goals(args.seed) if args.goals == "needs" \
            else random_goals(1000, args.seed)
        total = len(everything)
        count = args.count or 0
        goals = sample(everything, count, args.seed) \
            if args.goals == "needs" or count > 0 else []
    checked = check_all(goals if args.goals == "feasible" else everything)
    verify = sample(checked["declined_goals"], args.verify_declined, args.seed) \
        if args.verify_declined > 0 else []
    fidelities = ["kinematic", "physics"] if args.fidelity == "both" else [args.fidelity]
    results = {f: run(f, goals, args.seed, args.set, verify) for f in fidelities}
    print(f"\n{len(goals)} {args.goals} goals run (of {total}) across "
          f"{len({s for s, _ in goals})} scenes, seed {args.seed}"
          + (f", overrides {' '.join(args.set)}" if args.set else ""))
    _table(results, fidelities)
    _classes(results, fidelities)
    _declines(checked, len(checked["check_s"]))
    for f in fidelities:
        checks = sum(results[f]["collision_checks"])
        seconds = sum(results[f]["collision_check_s"])
        guarded = sum(results[f].get("guard_answered", []))
        print(f"{f}: {checks} collision checks in {seconds:.1f} s, "
              f"{checks / max(seconds, 1e-9):.0f} per second (batched ones in parallel); "
              f"{guarded} base checks answered by the planar guard")
    for f in fidelities:
        for failure in results[f].get("failures", []):
            print(f"  {f} failure: {failure}")
        for note in results[f].get("notes", []):
            print(f"  {f} note: {note}")


if __name__ == "__main__":
    main()
