"""Every ``pact-drake`` subcommand: ``scenes``, ``show``, ``run``, ``benchmark``,
``report``, ``view``, and the logging flags ``run`` takes.

``COMMANDS`` lists ``(name, add_arguments, handler)`` entries, in help order, for
:mod:`pact_drake.cli.main`; each handler takes the parsed ``argparse.Namespace``
and returns an exit code (bad input raises :class:`~pact_drake.cli.errors.UsageError`).

* ``scenes``: the household scenes with their counts.
* ``show``: build a scene's station, simulate a moment, write Meshcat HTML.

* ``run``: one episode. Default: the ``default`` scenario, i.e. a physical
  Type 1, same-person same-scene day with the embedded learned ask policy
  ASK-RL, headless. Writes a run directory (scenario, records, metrics,
  figures, logs); ``--resume`` continues a killed run.
* ``benchmark`` (:mod:`pact_drake.cli.benchmark`): methods x settings x types x seeds
  (any subset) through :mod:`pact_drake.run.sweep`, locally (``--workers N``) or on
  Ray (``--ray-address``), then the report over the sweep.
* ``report``: figures and tables of run or sweep directories.
* ``view``: a run directory's steps, recordings and MCAP logs; replays them.
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

from pact_drake.cli.benchmark import add_benchmark_arguments, handle_benchmark
from pact_drake.cli.conventions import (
    add_common_arguments,
    check_output_folder,
    clear_output_folder,
)
from pact_drake.cli.errors import Command, UsageError
from pact_drake.cli.view import add_view_arguments, view_command
from pact_drake.logs.episode_logger import RECORD_MODES, LoggingConfig, logging_config
from pact_drake.run.protocol import SETTING_NAMES
from pact_drake.run.quiet import quiet


def _overrides(args: argparse.Namespace) -> list[str]:
    out = list(args.set or [])
    for flag, key in (("days", "episode.days"), ("steps_per_day", "episode.steps_per_day"),
                      ("fidelity", "episode.fidelity"), ("method", "episode.method"),
                      ("seed", "random_seed"), ("collaboration", "episode.collaboration"),
                      ("setting", "episode.setting"), ("person", "episode.person"),
                      ("scene", "station.scene"), ("llm_cache", "episode.llm_cache")):
        value = getattr(args, flag, None)
        if value is not None:
            out.append(f"{key}={value}")
    if getattr(args, "llm_cache_dir", None) is not None:
        out.append(f"episode.llm_cache_dir={args.llm_cache_dir.resolve()}")
    return out


# --------------------------------------------------------------------------
# run
# --------------------------------------------------------------------------


def add_run_arguments(p: argparse.ArgumentParser) -> None:
    add_common_arguments(p)
    p.add_argument("--method", help="method (default: the scenario's, ASK-RL); listed below")
    p.add_argument("--seed", type=int, help="random_seed")
    p.add_argument("--collaboration", type=int, help="collaboration type: 1 or 2")
    p.add_argument("--setting", help=f"protocol setting ({', '.join(SETTING_NAMES)})")
    p.add_argument("--person", help="profile id (listed below) or a profile YAML "
                                    "file (its id may differ from its file name)")
    p.add_argument("--scene", help="scene name (listed below) or a scene "
                                   "YAML file (checked against the scene rules)")
    p.add_argument("--allow-scene-violations", action="store_true",
                   dest="allow_scene_violations",
                   help="run a scene file that breaks the scene rules (warn instead of refuse)")
    p.add_argument("--out", type=Path, help="run directory (default: runs/<name>); a "
                                            "non-empty one needs --resume or --overwrite")
    p.add_argument("--resume", action="store_true",
                   help="continue the run in --out from its last whole checkpoint")
    p.add_argument("--no-report", action="store_true", help="skip the figures")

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


def resume_command(out: Path) -> str:
    """This command line with ``--resume`` and ``--out`` (how to continue the run)."""
    import shlex

    argv = list(sys.argv[1:]) or ["run"]
    if "--resume" not in argv:
        argv.append("--resume")
    if "--out" not in argv:
        argv += ["--out", str(out)]
    return "pact-drake " + " ".join(shlex.quote(a) for a in argv)


def check_run(args: argparse.Namespace):
    """The validated scenario of ``run``'s arguments; UsageError before anything is written."""
    from pact_drake.run.validate import allow_scene_violations, validate_run
    from pact_drake.scenario import ScenarioError, load_scenario

    if getattr(args, "allow_scene_violations", False):
        allow_scene_violations()
    try:
        return validate_run(load_scenario(args.scenario, _overrides(args)))
    except ScenarioError as exc:
        raise UsageError(str(exc)) from None


def print_usage_error(exc: BaseException) -> int:
    """``error: ...`` on one line (YAML errors span several) on stderr; returns 2."""
    print("error: " + " ".join(ln.strip() for ln in str(exc).splitlines() if ln.strip()),
          file=sys.stderr)
    return 2


def handle_run(args: argparse.Namespace) -> int:
    """Run one PACT episode (default: one physical Type 1 day with ASK-RL) into a run dir."""
    try:
        return _run(args)
    except UsageError as exc:
        return print_usage_error(exc)


def _run(args: argparse.Namespace) -> int:
    from pact_drake.run.episode import run_episode, scenario_yaml
    from pact_drake.run.faults import all_decisions_failed
    from pact_drake.run.llm import check_replay
    from pact_drake.run.run_dir import RunDir, RunDirError

    if args.no_progress:
        quiet()
    scenario = check_run(args)
    out = args.out or default_run_dir(scenario)
    rd = RunDir(out)
    check_output_folder(Path(out), resume=args.resume, overwrite=args.overwrite, what="run")
    try:
        logging = logging_from_args(args)
        check_replay(scenario, rd.path)
        if args.overwrite:
            clear_output_folder(Path(out))
        note = rd.preflight(scenario_yaml(scenario), resume=args.resume)
    except (RunDirError, ValueError) as exc:
        raise UsageError(str(exc)) from None
    if note:
        print(note, file=sys.stderr)
    try:
        result = run_episode(scenario, rd, progress=not args.no_progress, resume=args.resume,
                             logger=logging)
    except RunDirError as exc:
        raise UsageError(str(exc)) from None
    except KeyboardInterrupt:
        rd.mark("interrupted")
        done = len(rd.read_record_dicts()) if rd.exists() else 0
        print(f"interrupted after {done} recorded steps; {rd.path} holds a whole checkpoint "
              f"(status 'interrupted'). Resume with:\n  {resume_command(rd.path)}",
              file=sys.stderr)
        return 130
    except Exception:
        rd.mark("failed")
        raise
    if not args.no_report:
        from pact_drake.run.report import make_report

        make_report(rd.path, rd.figures_dir)
    s = result.summary
    ps = s["physical_success"]
    physical = "n/a (no goals executed)" if ps != ps else f"{ps:.3f}"
    print(f"run directory: {rd.path}")
    print(f"steps {s['steps']}  intent F1 {s['intent_f1']:.3f}  task F1 {s['task_f1']:.3f}  "
          f"task acc {s['task_accuracy']:.3f}  ASK rate {s['ask_rate']:.3f}  "
          f"U {s['utility']:.3f}  physical success {physical}  "
          f"steps with errors {s['steps_with_errors']}  wall {result.wall_time_s:.1f} s")
    if s.get("llm_failed_steps"):
        print(f"LLM backend failures in {s['llm_failed_steps']} of {s.get('llm_steps', 0)} "
              f"steps (see {rd.log_path})", file=sys.stderr)
    if scenario.episode.llm_cache == "replay" and s.get("llm_failed_steps"):
        print(f"error: the replay missed the LLM cache in {s['llm_failed_steps']} steps (the "
              f"records differ from the recording's). First: {_first_llm_error(result.records)}",
              file=sys.stderr)
        return 1
    if all_decisions_failed(s):
        print(f"error: every LLM decision of this run failed (the backend never answered); "
              f"the metrics mean nothing. First error: {_first_llm_error(result.records)}",
              file=sys.stderr)
        return 1
    return 0


def _first_llm_error(records) -> str:
    for r in records:
        for e in r.errors:
            if e.startswith("llm: "):
                return e
    return "?"


# --------------------------------------------------------------------------
# report
# --------------------------------------------------------------------------


def add_report_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("run_dirs", nargs="+", type=Path, help="run or sweep directories")
    p.add_argument("--out", type=Path, help="output directory (default: <first>/report)")
    p.add_argument("--include-incomplete", action="store_true", dest="include_incomplete",
                   help="keep incomplete (killed, interrupted) runs in the aggregates "
                        "(damaged runs are always left out)")


def handle_report(args: argparse.Namespace) -> int:
    """Write the paper's figures and summary tables for run or sweep directories."""
    from pact_drake.run.report import make_report
    from pact_drake.run.run_dir import RunDirError

    notes: list[str] = []
    try:
        files = make_report(args.run_dirs, args.out, progress=True, notes=notes,
                            include_incomplete=args.include_incomplete)
    except (RunDirError, FileNotFoundError, ValueError) as exc:
        for note in notes:
            print(note, file=sys.stderr)
        print(f"error: {exc}", file=sys.stderr)
        return 2
    for note in notes:
        print(note, file=sys.stderr)
    left_out = sum(n.startswith("LEFT OUT") for n in notes)
    if left_out:
        print(f"report: {left_out} incomplete or damaged run(s) left out of the aggregates "
              "(--include-incomplete keeps the incomplete ones)", file=sys.stderr)
    for f in files:
        print(f)
    return 0



# --------------------------------------------------------------------------
# logging flags (run)
# --------------------------------------------------------------------------


def add_logging_arguments(p) -> None:
    """``run`` flags for logging: --no-mcap, --meshcat, --record step|day, --tf-rate."""
    p.add_argument("--no-mcap", action="store_true", help="do not write episode.mcap")
    p.add_argument("--meshcat", action="store_true",
                   help="show the episode live in Meshcat (prints its URL)")
    p.add_argument("--record", choices=RECORD_MODES, default="none",
                   help="standalone Meshcat HTML recordings per step or per day "
                        "(<run dir>/meshcat)")
    p.add_argument("--tf-rate", type=float, default=10.0, dest="tf_rate",
                   help="simulated-time rate (Hz) of /tf and /joint_states (default 10)")


def logging_from_args(args) -> LoggingConfig:
    """The LoggingConfig of the flags added by :func:`add_logging_arguments`."""
    rate = float(getattr(args, "tf_rate", 10.0))
    if rate <= 0:
        raise ValueError(f"--tf-rate must be > 0, got {rate}")
    return logging_config(mcap=not getattr(args, "no_mcap", False),
                          meshcat=bool(getattr(args, "meshcat", False)),
                          record=getattr(args, "record", "none") or "none",
                          tf_period_s=1.0 / rate, joint_period_s=1.0 / rate)


# --------------------------------------------------------------------------
# scenes
# --------------------------------------------------------------------------


def add_scenes_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--verbose", "-v", action="store_true", help="also list rooms and receptacles")


def _first_sentence(text: str, limit: int = 72) -> str:
    sentence = text.split(": ")[0].split(". ")[0].strip()
    return sentence if len(sentence) <= limit else sentence[: limit - 3] + "..."


def handle_scenes(args: argparse.Namespace) -> int:
    """List the household scenes with their room, receptacle and object counts."""
    from pact_drake.catalog import list_scenes, load_scene

    rows = []
    for name in list_scenes():
        c = load_scene(name)
        rows.append((name, len(c.rooms), len(c.furniture), len(c.receptacles), len(c.objects),
                     _first_sentence(c.description)))
    header = ("scene", "rooms", "furniture", "receptacles", "objects", "description")
    widths = [max(len(str(r[i])) for r in rows + [header]) for i in range(5)]
    line = "  ".join(f"{h:<{w}}" if i == 0 else f"{h:>{w}}" for i, (h, w) in
                     enumerate(zip(header[:5], widths, strict=True)))
    print(f"{line}  {header[5]}")
    for r in rows:
        cells = "  ".join(f"{r[i]:<{widths[i]}}" if i == 0 else f"{r[i]:>{widths[i]}}"
                          for i in range(5))
        print(f"{cells}  {r[5]}")
        if args.verbose:
            c = load_scene(r[0])
            for room in c.rooms:
                recs = [x.id for x in c.receptacles if x.room == room.id]
                print(f"    {room.id}: {', '.join(recs)}")
    return 0


# --------------------------------------------------------------------------
# show
# --------------------------------------------------------------------------


def add_show_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--scene", default=None,
                   help="scene name or scene YAML file (default: the scenario's)")
    p.add_argument("--scenario", default="default", help="named scenario or YAML file")
    p.add_argument("--set", action="append", metavar="KEY=VALUE", default=[],
                   help="scenario override, e.g. --set station.time_step=0.002 (repeatable)")
    p.add_argument("--allow-scene-violations", action="store_true",
                   dest="allow_scene_violations",
                   help="show a scene file that breaks the scene rules (warn instead of refuse)")
    p.add_argument("--out", type=Path, default=None,
                   help="standalone Meshcat HTML file to write (default: <scene>.html)")
    p.add_argument("--seconds", type=float, default=1.0,
                   help="physics to simulate and record (default 1.0 s)")


def _check_output_file(out: Path) -> None:
    """UsageError unless ``out`` can be written as a file (checked before any work)."""

    if out.exists() and out.is_dir():
        raise UsageError(f"--out {out} is a folder; give a file name such as scene.html")
    probe = out.parent if str(out.parent) else Path(".")
    while not probe.exists() and probe.parent != probe:
        probe = probe.parent
    if not probe.is_dir():
        raise UsageError(f"--out {out}: {probe} is a file, not a folder")
    if not os.access(probe, os.W_OK | os.X_OK) or (out.exists() and not os.access(out, os.W_OK)):
        raise UsageError(f"--out {out}: not writable")


def handle_show(args: argparse.Namespace) -> int:
    """Build a scene's station, simulate a moment and write a standalone Meshcat HTML."""
    from pact_drake.catalog import CatalogError, list_scenes, load_scene
    from pact_drake.run.validate import allow_scene_violations, check_scene_rules, is_file_ref
    from pact_drake.scenario import ScenarioError, load_scenario, validate_ranges

    if args.allow_scene_violations:
        allow_scene_violations()
    overrides = list(args.set)
    if args.scene is not None:
        if args.scene not in list_scenes() and not is_file_ref(args.scene):
            raise UsageError(f"unknown scene '{args.scene}' (available: "
                             f"{', '.join(list_scenes())}, or a scene YAML file)")
        overrides.append(f"station.scene={args.scene}")
    if args.seconds < 0:
        raise UsageError(f"--seconds must be >= 0, got {args.seconds}")
    try:
        scenario = validate_ranges(load_scenario(args.scenario, overrides))
    except ScenarioError as exc:
        raise UsageError(str(exc)) from exc
    scene = scenario.station.scene
    out = args.out or Path(f"{Path(scene).stem}.html")
    if scene not in list_scenes() and not is_file_ref(scene):
        raise UsageError(f"unknown scene '{scene}' (available: "
                         f"{', '.join(list_scenes())}, or a scene YAML file)")
    _check_output_file(out)
    try:
        load_scene(scene)  # the whole file and the scene rules, before building anything
        check_scene_rules(scene)
        html = record_scene_html(scenario, args.seconds)
    except CatalogError as exc:
        raise UsageError(str(exc)) from exc
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(html, encoding="utf-8")
    print(f"wrote {out} ({len(html) / 1e6:.1f} MB): scene '{scene}', "
          f"{args.seconds:g} s simulated")
    return 0


def record_scene_html(scenario, seconds: float) -> str:
    """Build the station with Meshcat, simulate ``seconds`` while recording, return the
    standalone HTML of the recording."""
    from pydrake.geometry import Meshcat

    from pact_drake.logs.recording import frame_camera
    from pact_drake.sim.station import build_station

    meshcat = Meshcat()
    station = build_station(scenario, meshcat=meshcat)
    frame_camera(meshcat, station.catalog)  # an overview of the floor plan
    meshcat.StartRecording(set_visualizations_while_recording=False)
    station.publish()
    station.advance(seconds)
    station.publish()
    meshcat.StopRecording()
    meshcat.PublishRecording()
    return meshcat.StaticHtml()


COMMANDS: list[Command] = [
    ("scenes", add_scenes_arguments, handle_scenes),
    ("show", add_show_arguments, handle_show),
    ("run", add_run_arguments, handle_run),
    ("benchmark", add_benchmark_arguments, handle_benchmark),
    ("report", add_report_arguments, handle_report),
    ("view", add_view_arguments, view_command),
]
