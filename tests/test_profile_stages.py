"""benchmarks/profile.py's stage table names functions that exist.

A stage adds up the cumulative time of the functions it names; a name that no
longer exists adds 0 without a word. Every (file fragment, function) pair must
match exactly one source file that defines that function.
"""

from __future__ import annotations

import ast
from pathlib import Path

from benchmarks.profile import STAGES

ROOT = Path(__file__).resolve().parents[1]
SOURCE_DIRS = ("pact_drake", "planners", "reasoning", "human")


def defined_functions(fragment: str) -> tuple[list[Path], set[str]]:
    """The source files whose path ends with ``fragment``, and the functions they define."""
    files = [  # pact_drake/run/x.py is "run/x.py"; planners/x.py is "planners/x.py"
        path for folder in SOURCE_DIRS for path in (ROOT / folder).rglob("*.py")
        if path.relative_to(ROOT).as_posix().removeprefix("pact_drake/") == fragment
    ]
    names: set[str] = set()
    for path in files:
        tree = ast.parse(path.read_text())
        names |= {node.name for node in ast.walk(tree)
                  if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef)}
    return files, names


def missing(stages) -> list[str]:
    out = []
    for label, functions in stages:
        for fragment, function in functions:
            files, names = defined_functions(fragment)
            if len(files) != 1 or function not in names:
                out.append(f"{label.strip()}: {fragment}:{function} ({len(files)} files)")
    return out


def test_every_stage_function_exists() -> None:
    assert missing(STAGES) == []


def test_a_renamed_function_is_caught() -> None:
    """Control: a stage naming a function that is gone, or a file that is gone."""
    stale = [("rendering", [("sim/head_camera.py", "render_label_old")]),
             ("planning", [("planners/no_such_module.py", "plan")])]
    assert len(missing(stale)) == 2
