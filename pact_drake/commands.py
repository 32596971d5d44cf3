"""Command-line handlers: ``run``, ``benchmark``, ``report``.

``COMMANDS`` lists ``(name, add_arguments, handler)`` entries for
:mod:`pact_drake.cli`; each handler takes the parsed ``argparse.Namespace``
and returns an exit code.

* ``run``: one episode. Default: the ``default`` scenario, i.e. a physical
  Type 1, same-person same-scene day with the embedded learned ask policy
  ASK-RL, headless. Writes a run directory (scenario, records, metrics,
  figures, logs); ``--resume`` continues a killed run.
* ``benchmark``: methods x settings x types x seeds (any subset) through
  :mod:`pact_drake.sweep`, locally (``--workers N``) or on Ray
  (``--ray-address``), then the report over the sweep.
* ``report``: figures and tables of run or sweep directories.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from pact_drake.protocol import SETTING_NAMES, ProtocolError


def _overrides(args: argparse.Namespace) -> list[str]:
    out = list(args.set or [])
    for flag, key in (("days", "episode.days"), ("steps_per_day", "episode.steps_per_day"),
                      ("fidelity", "episode.fidelity"), ("method", "episode.method"),
                      ("seed", "random_seed"), ("collaboration", "episode.collaboration"),
                      ("setting", "episode.setting"), ("person", "episode.person"),
                      ("scene", "station.scene")):
        value = getattr(args, flag, None)
        if value is not None:
            out.append(f"{key}={value}")
    return out


def _common(p: argparse.ArgumentParser) -> None:
    p.add_argument("--scenario", default="default",
                   help="named scenario (models/scenarios.yaml) or a YAML file (default: default)")
    p.add_argument("--set", action="append", metavar="KEY=VALUE",
                   help="scenario override, e.g. --set planning.arm_time_limit_s=1 (repeatable)")
    p.add_argument("--days", type=int, help="simulated days (default: the scenario's)")
    p.add_argument("--steps-per-day", type=int, dest="steps_per_day",
                   help="hourly steps per day (default 12)")
    p.add_argument("--fidelity", choices=("physics", "kinematic", "none"),
                   help="execution fidelity (default: the scenario's, physics)")
    p.add_argument("--no-progress", action="store_true", help="no progress bars")


# --------------------------------------------------------------------------
# run
# --------------------------------------------------------------------------


def add_run_arguments(p: argparse.ArgumentParser) -> None:
    _common(p)
    p.add_argument("--method", help="method (default ASK-RL); see 'benchmark --list'")
    p.add_argument("--seed", type=int, help="random_seed")
    p.add_argument("--collaboration", type=int, choices=(1, 2), help="collaboration type")
    p.add_argument("--setting", choices=SETTING_NAMES, help="protocol setting")
    p.add_argument("--person", help="profile id, e.g. person_01")
    p.add_argument("--scene", help="scene name")
    p.add_argument("--out", type=Path, help="run directory (default: runs/<name>)")
    p.add_argument("--resume", action="store_true",
                   help="continue the run in --out from its last checkpoint")
    p.add_argument("--no-report", action="store_true", help="skip the figures")
    from pact_drake.episode_logger import add_logging_arguments

    add_logging_arguments(p)


# The default `run` is the `default` scenario: one physical Type 1 day of 12 steps
# with ASK-RL. Measured on the 2-core development machine: ~38 s per physical step
# (person's clip + planning + simulated execution), ~1 min start-up: about 9 min.
# Under heavy load it took ~80 s per step; --steps-per-day N shortens it.


def default_run_dir(scenario) -> Path:
    ep = scenario.episode
    name = (f"{scenario.name}_{ep.method}_type{ep.collaboration}_{ep.setting}_"
            f"{ep.fidelity}_seed{scenario.random_seed}")
    return Path(ep.output_dir) / name


def handle_run(args: argparse.Namespace) -> int:
    """Run one PACT episode (default: one physical Type 1 day with ASK-RL) into a run dir."""
    from pact_drake.episode import run_episode
    from pact_drake.report import make_report
    from pact_drake.run_dir import RunDir, RunDirError
    from pact_drake.scenario import ScenarioError, load_scenario

    try:
        scenario = load_scenario(args.scenario, _overrides(args))
        from pact_drake.protocol import check_methods, get_setting

        check_methods([scenario.episode.method])
        get_setting(scenario.episode.setting)
    except (ScenarioError, ProtocolError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    out = args.out or default_run_dir(scenario)
    rd = RunDir(out)
    if rd.exists() and not args.resume:
        print(f"error: {out} already holds a run; pass --resume to continue it or a new --out",
              file=sys.stderr)
        return 2
    from pact_drake.episode_logger import logging_from_args

    try:
        result = run_episode(scenario, rd, progress=not args.no_progress, resume=args.resume,
                             logger=logging_from_args(args))
    except RunDirError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    if not args.no_report:
        make_report(rd.path, rd.figures_dir)
    s = result.summary
    ps = s["physical_success"]
    physical = "n/a (no goals executed)" if ps != ps else f"{ps:.3f}"
    print(f"run directory: {rd.path}")
    print(f"steps {s['steps']}  intent F1 {s['intent_f1']:.3f}  task F1 {s['task_f1']:.3f}  "
          f"task acc {s['task_accuracy']:.3f}  ASK rate {s['ask_rate']:.3f}  "
          f"U {s['utility']:.3f}  physical success {physical}  "
          f"steps with errors {s['steps_with_errors']}  wall {result.wall_time_s:.1f} s")
    return 0


# --------------------------------------------------------------------------
# benchmark
# --------------------------------------------------------------------------


def _csv(value: str | None) -> list[str] | None:
    if value is None:
        return None
    return [v.strip() for v in value.split(",") if v.strip()]


def parse_seeds(value: str) -> list[int]:
    """'0,1,2' or '0-4' or '3'."""
    seeds: list[int] = []
    for part in _csv(value) or []:
        if "-" in part:
            lo, hi = part.split("-", 1)
            seeds.extend(range(int(lo), int(hi) + 1))
        else:
            seeds.append(int(part))
    return seeds


def add_benchmark_arguments(p: argparse.ArgumentParser) -> None:
    _common(p)
    p.add_argument("--methods", default="ASK-RL,No-Ask",
                   help="comma-separated methods or 'all' (default ASK-RL,No-Ask)")
    p.add_argument("--settings", default="all",
                   help=f"comma-separated settings or 'all' ({', '.join(SETTING_NAMES)})")
    p.add_argument("--types", default="1,2", help="collaboration types (default 1,2)")
    p.add_argument("--seeds", default="0", help="seeds: '0,1,2' or '0-4' (default 0)")
    p.add_argument("--workers", type=int, default=1, help="local worker processes (spawn)")
    p.add_argument("--ray-address", dest="ray_address",
                   help="run on a Ray cluster ('auto' or host:port)")
    p.add_argument("--out", type=Path, default=Path("runs/benchmark"), help="sweep directory")
    p.add_argument("--no-resume", action="store_true",
                   help="refuse existing run directories instead of resuming them")
    p.add_argument("--no-report", action="store_true", help="skip the report")
    p.add_argument("--list", action="store_true", help="list methods and settings, then exit")


def handle_benchmark(args: argparse.Namespace) -> int:
    """Run the protocol (methods x settings x types x seeds) in parallel, then report."""
    from pact_drake.protocol import plan_protocol, protocol_steps, valid_methods
    from pact_drake.report import make_report
    from pact_drake.sweep import run_specs

    if args.list:
        print("methods:  " + ", ".join(valid_methods()))
        print("settings: " + ", ".join(SETTING_NAMES))
        print("types:    1 (pick_place), 2 (free_form)")
        return 0
    methods = valid_methods() if args.methods == "all" else _csv(args.methods)
    settings = list(SETTING_NAMES) if args.settings == "all" else _csv(args.settings)
    try:
        specs = plan_protocol(
            methods, settings, _csv(args.types), parse_seeds(args.seeds),
            scenario=args.scenario, days=args.days, steps_per_day=args.steps_per_day,
            fidelity=args.fidelity, overrides=args.set or [],
        )
    except (ProtocolError, ValueError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    print(f"{len(specs)} episodes, {protocol_steps(specs)} steps -> {args.out}")
    outcomes = run_specs(specs, args.out, workers=args.workers, ray_address=args.ray_address,
                         resume=not args.no_resume, progress=not args.no_progress)
    failed = [o for o in outcomes if o.error]
    index = [{"run_dir": o.run_dir, "wall_time_s": o.wall_time_s, "steps": o.steps,
              "error": o.error, **o.spec.to_dict()} for o in outcomes]
    (Path(args.out) / "sweep.json").write_text(json.dumps(index, indent=1))
    for o in failed:
        print(f"FAILED {o.run_dir}: {o.error.splitlines()[0]}", file=sys.stderr)
    if not args.no_report and len(failed) < len(outcomes):
        files = make_report(args.out, Path(args.out) / "report")
        print(f"report: {len(files)} files in {Path(args.out) / 'report'}")
    return 1 if failed else 0


# --------------------------------------------------------------------------
# report
# --------------------------------------------------------------------------


def add_report_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("run_dirs", nargs="+", type=Path, help="run or sweep directories")
    p.add_argument("--out", type=Path, help="output directory (default: <first>/report)")


def handle_report(args: argparse.Namespace) -> int:
    """Write the paper's figures and summary tables for run or sweep directories."""
    from pact_drake.report import make_report
    from pact_drake.run_dir import RunDirError

    try:
        files = make_report(args.run_dirs, args.out, progress=True)
    except (RunDirError, FileNotFoundError, ValueError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    for f in files:
        print(f)
    return 0


COMMANDS = [
    ("run", add_run_arguments, handle_run),
    ("benchmark", add_benchmark_arguments, handle_benchmark),
    ("report", add_report_arguments, handle_report),
]
