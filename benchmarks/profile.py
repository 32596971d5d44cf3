"""Where the wall time of a day goes: the README's main job, profiled.

    python -m benchmarks.profile [--fidelity physics kinematic] [--days 1] [--top 15]
                                 [--set KEY=VALUE ...] [--profiled-only]

For each fidelity it runs the default scenario's day through the CLI
(``pact-drake run``, exactly the README's main job, MCAP log included) into a
temporary folder, twice: once plain, for the true wall time and the step
phases the records time themselves (``StepRecord.timings``, with the median
step: the issue target "kinematic step, median"), and once under
``cProfile``, for the breakdown into station build, person clip playback,
perception, reasoning, each planning stage, simulation, logging and
checkpointing (each stage is the cumulative time of the functions that do
it; the profiler's overhead inflates Python-heavy stages somewhat). It prints
the collision checks per second of every planning world, and the top
functions by own time.
"""

from __future__ import annotations

import argparse
import cProfile
import json
import pstats
import tempfile
import time
from pathlib import Path

import numpy as np
from pact_drake.planners.collision import PlanningWorld

# stage -> (path fragment, function name) pairs whose cumulative times add up;
# indented names are parts of the stage above them.
STAGES: list[tuple[str, list[tuple[str, str]]]] = [
    ("station build", [("run/embodiment.py", "_ensure_station")]),
    ("first task: person clip + perception", [("run/embodiment.py", "perform")]),
    # _label: every label image, drawn for the station's state (label) or for a
    # FrameState (label_of, the frames the label worker did not take).
    ("  head-camera rendering, this process", [("sim/head_camera.py", "_label"),
                                 ("sim/head_camera.py", "depth"),
                                 ("sim/head_camera.py", "color")]),
    ("  pose tracking + activity model", [("run/perception/pose_tracker.py", "track"),
                                          ("run/perception/__init__.py", "observe")]),
    ("  keyframes to disk and MCAP", [("run/embodiment.py", "_save_frames")]),
    ("reasoning (robot.act)", [("reasoning/robot.py", "act")]),
    ("  feasibility checks", [("run/embodiment.py", "goal_check")]),
    ("judge + learn", [("run/episode.py", "_judge"), ("reasoning/robot.py", "learn")]),
    ("execution (plan + simulate)", [("sim/execution.py", "execute")]),
    ("  planning", [("planners/pick_place.py", "plan_goal"),
                    ("planners/pick_place.py", "plan_stow")]),
    ("    pick + place search (IK)", [("planners/grasp.py", "plan_pick"),
                                      ("planners/grasp.py", "plan_place")]),
    ("    base planning (OMPL + timing)", [("planners/base_planner.py", "plan")]),
    ("    arm planning (OMPL + timing)", [("planners/arm_planner.py", "plan"),
                                          ("planners/arm_planner.py", "follow")]),
    ("    of which TOPP-RA + dense check", [("planners/retime.py", "retime_path")]),
    ("  running the plan (simulation)", [("sim/execution.py", "_run")]),
    ("object sleep, in the person's clips and the plans", [("sim/object_sleep.py", "update"),
                                                           ("sim/object_sleep.py", "wake_object"),
                                                           ("sim/object_sleep.py", "wake_all")]),
    ("  of which sleeping-set changes (filters)", [("sim/object_sleep.py", "_set_sleeping")]),
    ("logging (episode logger)", [("logs/episode_logger.py", "on_event"),
                                  ("logs/episode_logger.py", "on_step_start"),
                                  ("logs/episode_logger.py", "on_step_end"),
                                  ("logs/episode_logger.py", "on_plan"),
                                  ("logs/episode_logger.py", "close")]),
    ("  of which MCAP during simulation", [("logs/mcap_system.py", "_on_publish"),
                                           ("logs/mcap_system.py", "_on_forced_publish")]),
    ("checkpointing", [("run/episode.py", "checkpoint")]),
    ("report figures", [("run/report.py", "make_report")]),
]


def cumulative(stats: pstats.Stats, fragment: str, function: str) -> float:
    """Cumulative seconds of every function ``function`` in a file matching ``fragment``."""
    total = 0.0
    for (filename, _line, name), (_cc, _nc, _tt, ct, _callers) in stats.stats.items():
        if name == function and filename.replace("\\", "/").endswith(fragment):
            total += ct
    return total


def run_day(fidelity: str, days: int, overrides: list[str], profile: bool):
    """Run the main job once; returns (wall seconds, records, Stats or None)."""
    from pact_drake.cli.main import main

    with tempfile.TemporaryDirectory(prefix="pact-profile-") as tmp:
        out = Path(tmp) / "run"
        argv = ["run", "--out", str(out), "--fidelity", fidelity, "--days", str(days),
                "--no-progress"]
        for item in overrides:
            argv += ["--set", item]
        profiler = cProfile.Profile() if profile else None
        started = time.perf_counter()
        if profiler is not None:
            profiler.enable()
        code = main(argv)
        if profiler is not None:
            profiler.disable()
        wall = time.perf_counter() - started
        if code != 0:
            raise SystemExit(f"pact-drake run exited with {code}")
        records = [json.loads(line) for line in (out / "records.jsonl").read_text().splitlines()
                   if line.strip()]
        stats = pstats.Stats(profiler) if profiler is not None else None
    return wall, records, stats


def phase_table(records: list[dict]) -> list[tuple[str, float]]:
    """Total seconds of each phase the step records time."""
    totals: dict[str, float] = {}
    for rec in records:
        for key, value in (rec.get("timings") or {}).items():
            totals[key] = totals.get(key, 0.0) + float(value)
    return sorted(totals.items(), key=lambda kv: -kv[1])


def step_seconds(records: list[dict]) -> list[float]:
    """Each step's timed phases summed (its wall time less checkpointing and logging)."""
    return [sum(float(v) for v in (rec.get("timings") or {}).values()) for rec in records]


def report(fidelity: str, days: int, overrides: list[str], top: int, plain: bool) -> None:
    print(f"\n=== fidelity {fidelity}: {days} day(s) of the default scenario ===")
    if plain:
        wall, records, _ = run_day(fidelity, days, overrides, profile=False)
        success = [g["success"] for r in records for g in (r.get("outcome") or {}).get("goals", [])]
        print(f"plain run: {wall:.1f} s wall for {len(records)} steps "
              f"({wall / max(len(records), 1):.2f} s per step); "
              f"physical success {sum(success)}/{len(success)}")
        steps = np.array(step_seconds(records))
        if steps.size:
            print(f"one step (its timed phases): median {np.median(steps):.2f} s, "
                  f"p90 {np.percentile(steps, 90):.2f} s, max {steps.max():.2f} s")
        print(f"{'step phase (StepRecord.timings)':44s}{'total s':>10s}{'per step':>10s}")
        for key, total in phase_table(records):
            print(f"{key:44s}{total:10.1f}{total / max(len(records), 1):10.2f}")
    checks0 = getattr(PlanningWorld, "all_checks", 0)
    seconds0 = getattr(PlanningWorld, "all_check_time_s", 0.0)
    guarded0 = getattr(PlanningWorld, "all_skipped", 0)
    wall, records, stats = run_day(fidelity, days, overrides, profile=True)
    checks = getattr(PlanningWorld, "all_checks", 0) - checks0
    seconds = getattr(PlanningWorld, "all_check_time_s", 0.0) - seconds0
    guarded = getattr(PlanningWorld, "all_skipped", 0) - guarded0
    print(f"\nprofiled run: {wall:.1f} s wall (cProfile on)")
    print(f"{'stage':44s}{'seconds':>10s}{'share':>8s}")
    for label, functions in STAGES:
        total = sum(cumulative(stats, frag, fn) for frag, fn in functions)
        print(f"{label:44s}{total:10.1f}{100 * total / wall:7.1f}%")
    rate = checks / seconds if seconds > 0 else 0.0
    print(f"collision checks: {checks} in {seconds:.1f} s: {rate:.0f} per second "
          f"({1e6 / rate if rate else float('nan'):.1f} us each, profiled); {guarded} base "
          "checks answered by the planar guard")
    print(f"\ntop {top} functions by own time (cProfile):")
    stats.sort_stats("tottime").print_stats(top)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--fidelity", nargs="+", default=["physics", "kinematic"],
                        choices=["physics", "kinematic", "none"])
    parser.add_argument("--days", type=int, default=1)
    parser.add_argument("--top", type=int, default=15)
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                        help="scenario override, as for pact-drake run")
    parser.add_argument("--profiled-only", action="store_true",
                        help="skip the plain run (half the time; no true wall figures)")
    args = parser.parse_args()
    for fidelity in args.fidelity:
        report(fidelity, args.days, args.set, args.top, plain=not args.profiled_only)


if __name__ == "__main__":
    main()
