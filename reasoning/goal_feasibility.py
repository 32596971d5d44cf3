"""The robot's use of a physical feasibility check before it decides to ask.

The episode hands ``Robot.act`` a :data:`FeasibilityCheck` (the embodiment's check
of a goal against the scene catalog: reach, free placement area, closed cases; it
reads only the robot's own scene knowledge, never the person's need). The kept task
candidates' goals it rejects are :class:`FeasibilityProblem` s: the task stage's
policy sees them (``AskContext.infeasible``), the robot asks about them when it has
budget, and the question offers a feasible alternative receptacle.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

from pact_drake.world import Goal, SceneCatalog


@dataclass(frozen=True)
class FeasibilityProblem:
    """A kept candidate's goal the robot judged infeasible, and a feasible alternative
    receptacle (same furniture, else same kind in the room, else the room) if any."""

    goal: Goal
    reason: str
    alternative: str | None = None

    @property
    def text(self) -> str:
        return f"{self.goal.object_id} -> {self.goal.receptacle}: {self.reason}"


# The robot's own physical check of a goal: (feasible, reason), from its scene knowledge.
FeasibilityCheck = Callable[[Goal, SceneCatalog], tuple[bool, str]]


def infeasible_goals(catalog: SceneCatalog, goals: tuple[Goal, ...], check: FeasibilityCheck
                     ) -> tuple[FeasibilityProblem, ...]:
    """The ``goals`` that ``check`` rejects, each with a feasible alternative if any."""
    out = []
    for goal in goals:
        ok, reason = check(goal, catalog)
        if not ok:
            out.append(FeasibilityProblem(goal, reason, _alternative(catalog, goal, check)))
    return tuple(out)


def _alternative(catalog: SceneCatalog, goal: Goal, check: FeasibilityCheck) -> str | None:
    try:
        target = catalog.receptacle(goal.receptacle)
    except KeyError:
        return None
    others = [r for r in catalog.receptacles if r.id != target.id and r.room == target.room]
    ranked = sorted(others, key=lambda r: (r.furniture != target.furniture, r.kind != target.kind,
                                           math.dist(r.center, target.center), r.id))
    for r in ranked[:6]:
        if check(Goal(goal.kind, goal.object_id, r.id), catalog)[0]:
            return r.id
    return None


def feasibility_question(catalog: SceneCatalog, problems: tuple[FeasibilityProblem, ...]
                         ) -> str:
    """A task question about goals the robot judged infeasible, offering a feasible
    alternative where it found one ("... is out of my reach; shall I put it on ...?")."""
    parts = []
    for p in problems:
        name = catalog.object(p.goal.object_id).name
        ask = f"I cannot put the {name} on the {catalog.receptacle(p.goal.receptacle).name}: " \
              f"{p.reason}"
        if p.alternative is not None:
            ask += f"; shall I put it on the {catalog.receptacle(p.alternative).name}?"
        else:
            ask += "; where else would you like it?"
        parts.append(ask)
    return " ".join(parts) + " Which objects and places do you need?"
