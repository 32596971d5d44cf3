"""What every ``pact-drake`` subcommand shares: help that shows defaults, the valid
choices and examples; one stance on existing output folders.

Help: :class:`HelpFormatter` appends ``(default: ...)`` to every option that has
one, and keeps the epilog's layout. The epilog (the choices of methods, scenes,
people, settings and scenarios, then examples) is built only when ``--help`` is
asked for (:func:`add_lazy_help`): listing the methods imports the reasoning
package, which ``pact-drake --version`` should not wait for.

Output folders (``run --out``, ``benchmark --out``): an empty or missing folder is
used; a non-empty one is refused unless ``--resume`` (continue what is there) or
``--overwrite`` (remove it, only if it holds pact-drake output) is given
(:func:`check_output_folder`).
"""

from __future__ import annotations

import argparse
import shutil
import sys
from collections.abc import Callable
from pathlib import Path

from pact_drake.cli.errors import UsageError
from pact_drake.scenario import LLM_CACHE_MODES

EXAMPLES: dict[str, str] = {
    "run": """examples:
  pact-drake run --steps-per-day 2                          # two physical steps, ASK-RL
  pact-drake run --method No-Ask --fidelity none --days 3 --out runs/noask
  pact-drake run --scenario quick --set planning.arm_time_limit_s=30
  pact-drake run --method ASK-ZeroShot --fidelity none       # an LLM method (PACT_LLM_BASE_URL)
  pact-drake run --method ASK-ZeroShot --fidelity none --llm-cache replay \\
      --llm-cache-dir runs/zs/llm_cache --out runs/zs-replay # no server
  pact-drake run --resume --out runs/noask                   # continue a killed run""",
    "benchmark": """examples:
  pact-drake benchmark --methods ASK-RL,No-Ask --fidelity none --workers 2 --out runs/sweep
  pact-drake benchmark --methods all --settings same_person_same_scene --seeds 0-2 --dry-run
  pact-drake benchmark --resume --out runs/sweep             # finish an interrupted sweep
  pact-drake benchmark --ray-address auto --fidelity kinematic --out /shared/sweep""",
}


class HelpFormatter(argparse.ArgumentDefaultsHelpFormatter, argparse.RawDescriptionHelpFormatter):
    """Defaults in every option's help (not where there is none to show); raw epilogs."""

    def _get_help_string(self, action: argparse.Action) -> str:
        text = action.help or ""
        if "default" in text.lower() or action.default in (None, False, argparse.SUPPRESS):
            return text
        if isinstance(action, (argparse._HelpAction, argparse._VersionAction)):
            return text
        return super()._get_help_string(action)


def choices_text() -> str:
    """The valid methods, scenes, people, settings and scenarios, one line each."""
    from pact_drake.catalog import list_scenes
    from pact_drake.run.protocol import SETTING_NAMES, valid_methods
    from pact_drake.run.validate import list_people
    from pact_drake.scenario import list_scenarios

    rows = (("methods", valid_methods()), ("scenes", list_scenes()), ("people", list_people()),
            ("settings", SETTING_NAMES), ("scenarios", list_scenarios()),
            ("fidelities", ("physics", "hybrid", "kinematic", "none")),
            ("types", ("1 (pick_place)", "2 (free_form)")))
    import textwrap

    out = ["choices:"]
    for name, values in rows:
        out += textwrap.wrap(", ".join(values), width=96, initial_indent=f"  {name + ':':<11} ",
                             subsequent_indent=" " * 14, break_on_hyphens=False)
    return "\n".join(out)


class _LazyHelp(argparse.Action):
    """``-h/--help`` that builds the epilog first (see the module docstring)."""

    def __init__(self, option_strings, dest=argparse.SUPPRESS, default=argparse.SUPPRESS,
                 help=None, epilog: Callable[[], str] | None = None) -> None:
        super().__init__(option_strings=option_strings, dest=dest, default=default, nargs=0,
                         help=help)
        self.epilog = epilog

    def __call__(self, parser, namespace, values, option_string=None) -> None:
        if self.epilog is not None:
            parser.epilog = self.epilog()
        parser.print_help()
        parser.exit()


def add_lazy_help(parser: argparse.ArgumentParser, command: str) -> None:
    """``-h/--help`` for a parser made with ``add_help=False``: choices and examples
    for ``run`` and ``benchmark``, the plain help for the others."""
    epilog = None
    if command in EXAMPLES:
        def epilog() -> str:
            return f"{choices_text()}\n\n{EXAMPLES[command]}"
    parser.add_argument("-h", "--help", action=_LazyHelp, epilog=epilog,
                        help="show this help message and exit")


def add_common_arguments(p: argparse.ArgumentParser) -> None:
    """The options ``run`` and ``benchmark`` share: scenario, overrides, length, fidelity,
    quiet mode, the LLM cache and ``--overwrite``."""
    p.add_argument("--scenario", default="default",
                   help="named scenario (models/scenarios.yaml, listed below) or a YAML file")
    p.add_argument("--set", action="append", metavar="KEY=VALUE",
                   help="scenario override, e.g. --set planning.arm_time_limit_s=1 (repeatable)")
    p.add_argument("--days", type=int, help="simulated days (default: the scenario's)")
    p.add_argument("--steps-per-day", type=int, dest="steps_per_day",
                   help="hourly steps per day (default 12)")
    p.add_argument("--fidelity", choices=("physics", "hybrid", "kinematic", "none"),
                   help="execution fidelity (default: the scenario's, physics; hybrid: "
                        "physics with empty-handed base drives stepped kinematically)")
    p.add_argument("--no-progress", action="store_true",
                   help="quiet: no progress bars (also the embedding model's loading bar) "
                        "and no Drake INFO lines")
    p.add_argument("--llm-cache", choices=LLM_CACHE_MODES, dest="llm_cache",
                   help="LLM response cache of prompting methods: read_write (the default: "
                        "reuse and record), replay (answers only from the cache, no server), "
                        "off")
    p.add_argument("--llm-cache-dir", type=Path, dest="llm_cache_dir",
                   help="the cache's folder (default: PACT_LLM_CACHE, else llm_cache/ in the "
                        "run folder; for benchmark in the sweep folder)")
    p.add_argument("--overwrite", action="store_true",
                   help="replace a non-empty --out that holds pact-drake output")



# --------------------------------------------------------------------------
# Output folders
# --------------------------------------------------------------------------


def _is_run(path: Path) -> bool:
    """A run folder: meta.json, records or a checkpoint."""
    from pact_drake.run.run_dir import RunDir

    rd = RunDir(path)
    return rd.exists() or rd.holds_data()


def _is_sweep(path: Path) -> bool:
    """A sweep folder: sweep.json or run folders below it."""
    return (path / "sweep.json").exists() or any(
        (p / "meta.json").is_file() for p in path.rglob("*") if p.is_dir())


def check_output_folder(path: Path, *, resume: bool, overwrite: bool, what: str) -> None:
    """UsageError for an output folder the command may not use (module docstring).

    For ``run``, a run folder is left to :class:`~pact_drake.run.run_dir.RunDir`'s own
    checks (an existing run needs --resume; records without meta.json are never reused).
    """
    if resume and overwrite:
        raise UsageError("--resume and --overwrite contradict each other; pass one")
    if path.exists() and not path.is_dir():
        raise UsageError(f"--out {path} is a file, not a folder; choose another --out")
    if not path.is_dir() or not any(path.iterdir()) or resume:
        return
    is_run, is_sweep = _is_run(path), _is_sweep(path)
    if overwrite:
        if not (is_run or is_sweep):
            raise UsageError(f"--out {path} holds files that are not pact-drake output; "
                             "--overwrite removes only a run or sweep folder: choose another "
                             "--out")
        return
    if what == "run" and is_run:
        return  # RunDir.preflight refuses it, naming why
    kind = "a run" if is_run else ("a sweep" if is_sweep else "other files")
    raise UsageError(f"--out {path} is not empty (it holds {kind}); pass --resume to continue "
                     f"the {what} there, --overwrite to replace it, or choose a new --out")


def clear_output_folder(path: Path) -> None:
    """Remove an output folder that :func:`check_output_folder` let ``--overwrite``."""
    if path.is_dir() and any(path.iterdir()):
        shutil.rmtree(path)
        print(f"--overwrite: removed {path}", file=sys.stderr)
