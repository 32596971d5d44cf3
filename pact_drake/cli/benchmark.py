"""``pact-drake benchmark``: the protocol (methods x settings x types x seeds) through
:mod:`pact_drake.run.sweep`, locally (``--workers N``) or on Ray (``--ray-address``),
then the report over the sweep; ``--dry-run`` lists the episodes and writes nothing.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path

from pact_drake.cli.conventions import (
    add_common_arguments,
    check_output_folder,
    clear_output_folder,
)
from pact_drake.cli.errors import UsageError
from pact_drake.run.protocol import SETTING_NAMES, ProtocolError
from pact_drake.run.quiet import quiet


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
    add_common_arguments(p)
    p.add_argument("--methods", default="ASK-RL,No-Ask",
                   help="comma-separated methods (listed below) or 'all'")
    p.add_argument("--settings", default="all",
                   help="comma-separated settings (listed below) or 'all'")
    p.add_argument("--types", default="1,2", help="collaboration types")
    p.add_argument("--seeds", default="0", help="seeds: '0,1,2' or '0-4'")
    p.add_argument("--workers", type=int, default=1, help="local worker processes (spawn)")
    p.add_argument("--ray-address", dest="ray_address",
                   help="run on a Ray cluster ('auto' or host:port)")
    p.add_argument("--out", type=Path, default=Path("runs/benchmark"),
                   help="sweep directory; a non-empty one needs --resume or --overwrite")
    p.add_argument("--resume", action="store_true",
                   help="continue the sweep in --out: finished episodes are kept, the others "
                        "resume from their checkpoints")
    p.add_argument("--no-resume", action="store_true", help=argparse.SUPPRESS)  # the default
    p.add_argument("--dry-run", action="store_true", dest="dry_run",
                   help="print the episodes and steps the sweep would run, write nothing")
    p.add_argument("--no-report", action="store_true", help="skip the report")
    p.add_argument("--log", choices=("none", "mcap"), default="none",
                   help="'mcap': write episode.mcap into every run directory, for 'view' "
                        "(default none)")
    p.add_argument("--list", action="store_true", help="list methods and settings, then exit")


def _sweep_overrides(args: argparse.Namespace) -> list[str]:
    """``--set`` and the LLM cache flags, as every episode's scenario overrides."""
    out = list(args.set or [])
    if args.llm_cache is not None:
        out.append(f"episode.llm_cache={args.llm_cache}")
    if args.llm_cache_dir is not None:
        out.append(f"episode.llm_cache_dir={args.llm_cache_dir.resolve()}")
    return out


def handle_benchmark(args: argparse.Namespace) -> int:
    """Run the protocol (methods x settings x types x seeds) in parallel, then report."""
    from pact_drake.run.llm import check_replay
    from pact_drake.run.protocol import plan_protocol, protocol_steps, valid_methods
    from pact_drake.run.report import make_report
    from pact_drake.run.sweep import describe_sweep, run_specs

    if args.no_progress:
        quiet()
    if args.list:
        print("methods:  " + ", ".join(valid_methods()))
        print("settings: " + ", ".join(SETTING_NAMES))
        print("types:    1 (pick_place), 2 (free_form)")
        return 0
    methods = valid_methods() if args.methods == "all" else _csv(args.methods)
    settings = list(SETTING_NAMES) if args.settings == "all" else _csv(args.settings)
    if args.no_resume and args.resume:
        raise UsageError("--no-resume and --resume contradict each other")
    check_output_folder(Path(args.out), resume=args.resume, overwrite=args.overwrite,
                        what="sweep")
    try:
        specs = plan_protocol(
            methods, settings, _csv(args.types), parse_seeds(args.seeds),
            scenario=args.scenario, days=args.days, steps_per_day=args.steps_per_day,
            fidelity=args.fidelity, overrides=_sweep_overrides(args),
        )
        from pact_drake.run.validate import validate_run

        if getattr(args, "allow_scene_violations", False):
            from pact_drake.run.validate import allow_scene_violations

            allow_scene_violations()
        scenarios = [validate_run(spec.load()) for spec in specs]  # before any folder exists
        for scenario in scenarios:
            check_replay(scenario, Path(args.out))
    except (ProtocolError, ValueError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    if args.dry_run:
        print("\n".join(describe_sweep(specs, scenarios, args.out)))
        return 0
    if args.overwrite:
        clear_output_folder(Path(args.out))
    print(f"{len(specs)} episodes, {protocol_steps(specs)} steps -> {args.out}")
    # The folder was empty, --overwrite cleared it or --resume asked to continue it:
    # each episode resumes what it finds (a crashed worker's retry continues its run).
    # The sweep's LLM cache (unless one was named) is <out>/llm_cache, for its workers.
    default_cache = None if "PACT_LLM_CACHE" in os.environ or args.llm_cache_dir else str(
        (Path(args.out) / "llm_cache").resolve())
    try:
        if default_cache:
            os.environ["PACT_LLM_CACHE"] = default_cache
        outcomes = run_specs(specs, args.out, workers=args.workers,
                             ray_address=args.ray_address, resume=True,
                             progress=not args.no_progress, log=args.log)
    finally:
        if default_cache:
            os.environ.pop("PACT_LLM_CACHE", None)
    failed = [o for o in outcomes if o.error]
    index = [{"run_dir": o.run_dir, "wall_time_s": o.wall_time_s, "steps": o.steps,
              "error": o.error, **({"node": o.node} if o.node else {}), **o.spec.to_dict()}
             for o in outcomes]
    (Path(args.out) / "sweep.json").write_text(json.dumps(index, indent=1))
    for o in failed:
        print(f"FAILED {o.run_dir}: {o.error.splitlines()[0]}", file=sys.stderr)
    if not args.no_report and len(failed) < len(outcomes):
        files = make_report(args.out, Path(args.out) / "report")
        print(f"report: {len(files)} files in {Path(args.out) / 'report'}")
    return 1 if failed else 0


