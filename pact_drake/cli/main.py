"""The ``pact-drake`` command line.

Subcommands are the static ``(name, add_arguments, handler)`` list of
:mod:`pact_drake.cli.commands`. A handler takes the parsed namespace and returns the
exit code; bad input prints ``error: ...`` and exits with 2, without a traceback.
"""

from __future__ import annotations

import argparse
import os
import sys

from pact_drake import __version__
from pact_drake.cli.commands import COMMANDS, print_usage_error
from pact_drake.cli.conventions import HelpFormatter, add_lazy_help
from pact_drake.cli.errors import UsageError


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="pact-drake",
        description="PACT (Proactive Asking for Continual Task assistance) on a simulated "
        "Fetch in Drake household scenes.",
        epilog="'pact-drake COMMAND --help' shows a command's options, their defaults, the "
        "valid methods, scenes, people and settings, and examples.",
    )
    parser.add_argument("--version", action="version", version=f"pact-drake {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True
    for name, add_arguments, handler in COMMANDS:
        doc = (handler.__doc__ or "").strip().splitlines()
        p = sub.add_parser(name, help=doc[0] if doc else None,
                           description=(handler.__doc__ or "").strip() or None,
                           formatter_class=HelpFormatter, add_help=False)
        add_lazy_help(p, name)
        add_arguments(p)
        p.set_defaults(handler=handler)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.handler(args) or 0)
    except UsageError as exc:
        return print_usage_error(exc)
    except KeyboardInterrupt:
        print("interrupted (a 'run' interrupted this way resumes with --resume --out DIR)",
              file=sys.stderr)
        return 130
    except OSError as exc:  # disk full, permissions, a file where a folder should be
        if os.environ.get("PACT_DEBUG"):
            raise
        print(f"error: {exc} (set PACT_DEBUG=1 for the traceback)", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
