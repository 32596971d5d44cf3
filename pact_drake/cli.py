"""The ``pact-drake`` command line.

Subcommands are ``(name, add_arguments, handler)`` entries: this module defines
``scenes`` and ``show``; other modules contribute theirs through a ``COMMANDS`` list
(:data:`COMMAND_MODULES`). A handler takes the parsed namespace and returns the exit
code; bad input prints ``error: ...`` and exits with 2, without a traceback.
"""

from __future__ import annotations

import argparse
import importlib
import sys
from collections.abc import Callable
from pathlib import Path

Command = tuple[str, Callable[[argparse.ArgumentParser], None], Callable[[argparse.Namespace], int]]

# Modules holding further ``COMMANDS`` lists, in help order.
COMMAND_MODULES = ("pact_drake.commands", "pact_drake.recording")


class UsageError(Exception):
    """Bad input from the command line: printed as ``error: ...``, exit code 2."""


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
    p.add_argument("--scene", default=None, help="scene name (default: the scenario's)")
    p.add_argument("--scenario", default="default", help="named scenario or YAML file")
    p.add_argument("--set", action="append", metavar="KEY=VALUE", default=[],
                   help="scenario override, e.g. --set station.time_step=0.002 (repeatable)")
    p.add_argument("--out", type=Path, default=None,
                   help="standalone Meshcat HTML file to write (default: <scene>.html)")
    p.add_argument("--seconds", type=float, default=1.0,
                   help="physics to simulate and record (default 1.0 s)")


def handle_show(args: argparse.Namespace) -> int:
    """Build a scene's station, simulate a moment and write a standalone Meshcat HTML."""
    from pact_drake.catalog import CatalogError, list_scenes
    from pact_drake.scenario import ScenarioError, load_scenario

    overrides = list(args.set)
    if args.scene is not None:
        if args.scene not in list_scenes():
            raise UsageError(f"unknown scene '{args.scene}' (available: "
                             f"{', '.join(list_scenes())})")
        overrides.append(f"station.scene={args.scene}")
    if args.seconds < 0:
        raise UsageError(f"--seconds must be >= 0, got {args.seconds}")
    try:
        scenario = load_scenario(args.scenario, overrides)
    except ScenarioError as exc:
        raise UsageError(str(exc)) from exc
    out = args.out or Path(f"{scenario.station.scene}.html")
    if scenario.station.scene not in list_scenes():
        raise UsageError(f"unknown scene '{scenario.station.scene}' (available: "
                         f"{', '.join(list_scenes())})")
    try:
        html = record_scene_html(scenario, args.seconds)
    except CatalogError as exc:
        raise UsageError(str(exc)) from exc
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(html, encoding="utf-8")
    print(f"wrote {out} ({len(html) / 1e6:.1f} MB): scene '{scenario.station.scene}', "
          f"{args.seconds:g} s simulated")
    return 0


def record_scene_html(scenario, seconds: float) -> str:
    """Build the station with Meshcat, simulate ``seconds`` while recording, return the
    standalone HTML of the recording."""
    from pydrake.geometry import Meshcat

    from pact_drake.recording import frame_camera
    from pact_drake.station import build_station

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


# --------------------------------------------------------------------------
# The parser
# --------------------------------------------------------------------------

COMMANDS: list[Command] = [
    ("scenes", add_scenes_arguments, handle_scenes),
    ("show", add_show_arguments, handle_show),
]


def all_commands() -> list[Command]:
    """This module's commands, then those of :data:`COMMAND_MODULES` that exist."""
    commands = list(COMMANDS)
    for module_name in COMMAND_MODULES:
        try:
            module = importlib.import_module(module_name)
        except ModuleNotFoundError as exc:
            if exc.name == module_name:
                continue  # that part is not installed
            raise
        commands.extend(getattr(module, "COMMANDS", []))
    return commands


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="pact-drake",
        description="PACT (Proactive Asking for Continual Task assistance) on a simulated "
        "Fetch in Drake household scenes.",
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True
    for name, add_arguments, handler in all_commands():
        doc = (handler.__doc__ or "").strip().splitlines()
        p = sub.add_parser(name, help=doc[0] if doc else None,
                           description=(handler.__doc__ or "").strip() or None)
        add_arguments(p)
        p.set_defaults(handler=handler)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.handler(args) or 0)
    except UsageError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
