"""The one ask-policy interface every ask-or-act policy implements.

A policy sees the stage, the robot-observable state, the head's scored
candidates and the remaining budget, and says ask or not. The budget is
enforced outside the policy (see :class:`Budget`): a policy may want to ask
with no budget left; it is simply not asked.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass, field
from typing import Any

from pact_drake.world import Feedback, Observation, Scored, Stage


@dataclass(frozen=True)
class HistoryItem:
    """One retrieved record of the robot's own cross-day history."""

    day: int
    hour: int
    text: str  # e.g. "day 2 09:00: intent 'prepare breakfast'; tasks: ..."
    score: float  # retrieval score (cosine x decay)
    intent_id: str | None = None
    asked_intent: bool = False
    asked_task: bool = False


@dataclass(frozen=True)
class RobotState:
    """x_t = (o_t, c_t, H_<t): all the robot may use. Never the latent need."""

    observation: Observation
    day: int
    hour: int
    retrieved: tuple[HistoryItem, ...] = ()
    inferred_profile: str = ""  # the robot's own summary of the person so far
    inferred_traits: dict[str, float] = field(default_factory=dict)
    person_label: str = ""  # who the robot is told it is with (a name, not the profile)


@dataclass(frozen=True)
class AskContext:
    stage: str  # Stage.INTENT or Stage.TASK
    state: RobotState
    candidates: tuple[Scored, ...]  # the head's scored candidates, kept flags set
    budget_left: int
    budget_total: int
    final_intents: tuple[Any, ...] = ()  # task stage: the final inferred intents
    # Task stage: why goals of the kept candidates are physically infeasible (the robot's
    # own check of its scene knowledge); non-empty raises the value of asking (the robot
    # asks whenever it has budget, see reasoning.robot).
    infeasible: tuple[str, ...] = ()


@dataclass(frozen=True)
class AskDecision:
    ask: bool
    probability: float | None = None  # P(ask) where the policy has one
    info: dict[str, Any] = field(default_factory=dict)  # calls, tokens, parse failures, ...


class AskPolicy(ABC):
    """Base class. Learned policies override the learning hooks."""

    name: str = "base"
    # Whether the robot asks, budget permitting, when its feasibility check finds an
    # inferred goal it cannot do (``AskContext.infeasible``) and the policy would not.
    heeds_feasibility: bool = True
    # Which ``needed`` labels the policy learns from (:func:`question_needed`): ``"judge"``,
    # the judge's ask labels (the paper's ASK-SFT/L2D labels), or ``"assistance"``,
    # whether a question could change A_t.
    ask_labels: str = "judge"

    @abstractmethod
    def decide(self, ctx: AskContext) -> AskDecision:
        """Ask or not at this stage. Must not mutate ``ctx``."""

    def record(  # noqa: B027 - optional hook, a no-op for policies that do not learn
        self, ctx: AskContext, decision: AskDecision, asked: bool, needed: bool
    ) -> None:
        """Called after the step is judged: ``needed`` is the offline ask label."""

    def end_of_day(self, day: int) -> dict[str, float]:
        """Day-end update on the day's records; returns logged statistics."""
        return {}

    def state_dict(self) -> dict[str, Any]:
        return {}

    def load_state_dict(self, state: dict[str, Any]) -> None:  # noqa: B027 - optional hook
        """Restore :meth:`state_dict`; stateless policies have nothing to restore."""


ASK_LABEL_RULES = ("judge", "assistance")


def question_needed(rule: str, stage: str, feedback: Feedback, task_asked: bool) -> bool:
    """The ``needed`` label of one stage's ask decision under an :attr:`AskPolicy.ask_labels`
    rule. ``judge``: ``feedback.intent_ask_needed`` / ``task_ask_needed``. ``assistance``:
    whether a question could change A_t. Intent: the kept intents were wrong, unless a task
    question followed (``task_asked``) and its answer set A_t to 1. Task: the tasks kept
    before asking would not have scored A_t = 1 (``assistance_before_task_ask``), so a
    right but incomplete set needs the question too."""
    if rule not in ASK_LABEL_RULES:
        raise ValueError(f"unknown ask_labels rule {rule!r} (one of {', '.join(ASK_LABEL_RULES)})")
    if stage == Stage.INTENT:
        if rule == "assistance" and task_asked and feedback.assistance_score >= 1.0:
            return False
        return bool(feedback.intent_ask_needed)
    if rule == "assistance":
        return feedback.assistance_before_task_ask < 1.0
    return bool(feedback.task_ask_needed)


class Budget:
    """The daily ask budget, enforced outside the policies."""

    def __init__(self, per_day: int) -> None:
        if per_day < 0:
            raise ValueError(f"ask budget must be >= 0, got {per_day}")
        self.per_day = per_day
        self.used = 0

    @property
    def left(self) -> int:
        return self.per_day - self.used

    def try_spend(self) -> bool:
        """Spend one question if any is left; False means b_t = 0."""
        if self.used >= self.per_day:
            return False
        self.used += 1
        return True

    def reset(self) -> None:
        self.used = 0
