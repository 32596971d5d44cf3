"""The project's dependency rules, checked on the source by AST (docs/architecture.md).

Every ``import`` and ``from ... import`` in the packages counts, also those inside
functions (lazy imports). :func:`violations` returns one line per broken rule and
:func:`cycles` the import cycles between in-repo modules.
"""

from __future__ import annotations

import ast
from collections.abc import Iterator
from pathlib import Path

PACKAGES = ("pact_drake", "planners", "human", "reasoning", "models")
# Folders of the repository that install inside pact_drake (pyproject's package-dir).
MAPPED = ("planners", "human", "reasoning", "models")
ROOT_MODULES = ("world", "embedding", "embedding_store", "catalog", "scene_rules", "seeding",
                "scenario", "scene_builder", "clips", "fetch", "nav_grid", "serial_memo")
LAYERS = ("sim", "logs", "run", "cli")
# importlib uses that keep optional dependencies optional or read package metadata.
IMPORTLIB_ALLOWED = {"pact_drake.reasoning.backends.gguf", "pact_drake.logs.mcap_log",
                     "pact_drake.models", "pact_drake.embedding_store"}


def module_name(root: Path, path: Path) -> str:
    """The installed module name of a source file (``human/x.py`` is ``pact_drake.human.x``)."""
    parts = list(path.relative_to(root).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    if parts[0] in MAPPED:
        parts = ["pact_drake", *parts]
    return ".".join(parts)


def source_modules(root: Path) -> dict[str, Path]:
    """In-repo module name -> file, for every package."""
    out = {}
    for package in PACKAGES:
        for path in sorted((root / package).rglob("*.py")):
            out[module_name(root, path)] = path
    return out


def imports_of(name: str, path: Path) -> Iterator[str]:
    """Absolute names of everything ``path`` (module ``name``) imports, lazy ones too."""
    tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for alias in node.names:
                yield alias.name
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[: len(base) - node.level + 1]
                stem = ".".join(base + ([node.module] if node.module else []))
            else:
                stem = node.module or ""
            yield stem
            for alias in node.names:  # ``from pkg import module`` imports pkg.module
                yield f"{stem}.{alias.name}"


def layer(module: str) -> str | None:
    """The layer of an in-repo module name, None for a third-party one."""
    parts = module.split(".")
    if parts[0] in MAPPED:  # the old top-level names: a file importing them breaks installed
        return "unmapped"
    if parts[0] == "pact_drake" and len(parts) > 1 and parts[1] in MAPPED:
        return parts[1]
    if parts[0] == "pydrake":
        return "drake"
    if parts[0] != "pact_drake":
        return None
    if len(parts) == 1 or parts[1] in ROOT_MODULES or parts[1] == "__main__":
        return "root" if len(parts) == 1 or parts[1] != "__main__" else "main"
    if parts[1] in LAYERS:
        return parts[1]
    return "root"  # a name imported from the pact_drake package itself


ALLOWED = {
    "root": {"models", "root"},
    "planners": {"models", "root", "planners", "drake"},
    "sim": {"models", "root", "planners", "sim", "drake"},
    "logs": {"models", "root", "sim", "logs", "drake"},
    "run": {"models", "root", "planners", "sim", "logs", "run", "human", "reasoning", "drake"},
    "cli": {"models", "root", "planners", "sim", "logs", "run", "cli", "drake"},
    "human": {"human", "models"},
    "reasoning": {"reasoning", "models"},
    "models": {"models"},
    "main": {"cli"},
}
VOCABULARY = {"pact_drake.world", "pact_drake.embedding", "pact_drake.nav_grid",
              "pact_drake.serial_memo"}


def _existing(module: str, known: dict[str, Path]) -> str:
    """The in-repo module an import name refers to (``pkg.name`` may be an attribute)."""
    while module and module not in known:
        module = module.rpartition(".")[0]
    return module


def violations(root: Path) -> list[str]:
    """One line per import that breaks a dependency rule."""
    known = source_modules(root)
    out = []
    for name, path in known.items():
        own = layer(name)
        for target in imports_of(name, path):
            if target.split(".")[0] == "importlib" and name not in IMPORTLIB_ALLOWED:
                out.append(f"{name}: imports {target} (no in-repo importlib)")
            kind = layer(target)
            if kind is None:
                continue
            if kind == "unmapped":
                out.append(f"{name}: imports {target} (installed as pact_drake.{target})")
                continue
            if kind != "drake":
                target = _existing(target, known)
                if not target:
                    continue
            if own in ("human", "reasoning"):
                if kind == "root" and target in VOCABULARY or target == "pact_drake":
                    continue
                if kind == "drake":
                    out.append(f"{name}: imports {target} ({own}/ never imports Drake)")
                    continue
            if (own == "root" and name == "pact_drake.scenario"
                    and target == "pact_drake.planners.config"):
                continue
            if own == "root" and kind == "drake" and name == "pact_drake.scene_builder":
                continue  # the one Drake-using root module: it builds scenes into a plant
            if kind not in ALLOWED[own]:
                out.append(f"{name}: imports {target} (layer {own} may import "
                           f"{', '.join(sorted(ALLOWED[own]))})")
    return sorted(set(out))


def cycles(root: Path) -> list[list[str]]:
    """Import cycles between in-repo modules (lazy imports included)."""
    known = source_modules(root)
    graph: dict[str, set[str]] = {}
    for name, path in known.items():
        deps = set()
        for target in imports_of(name, path):
            hit = _existing(target, known)
            if hit and hit != name and not name.startswith(hit + "."):
                deps.add(hit)
        graph[name] = deps
    found, state, stack = [], {}, []

    def visit(node: str) -> None:
        state[node] = 1
        stack.append(node)
        for dep in sorted(graph.get(node, ())):
            if state.get(dep) == 1:
                found.append(stack[stack.index(dep):] + [dep])
            elif dep not in state:
                visit(dep)
        stack.pop()
        state[node] = 2

    for node in sorted(graph):
        if node not in state:
            visit(node)
    return found
