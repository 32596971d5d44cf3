"""Non-clarification baselines (how their kept sets are formed) and Oracle-Ask's hindsight.

* Direct-Finetuning: the learned heads, no asking; keeps only the top intent
  and the top ``expected remaining`` tasks (a fixed-size generator output).
* Random (:class:`RandomSelection`): the paper's "randomly accepts candidate
  intents and tasks": each proposed candidate is kept with probability 0.5,
  independently, from a stream seeded by the robot's seed and the step's day
  and hour (resumable); at least one intent and one task are kept (one drawn
  uniformly when the coin flips keep none). Its heads do not train.
  :class:`AcceptAllSelection` (keep everything, the old Random) stays as a
  diagnostic: the judge must not reward it (tests/test_metrics_faithfulness.py).
* Oracle: the upper bound. It is given the episode's privileged ``oracle()``
  callable that returns the step's true Need, and acts on the true intent
  and the true remaining tasks. This, and Oracle-Ask, are the ONLY paths by
  which ground truth reaches the robot; no other method gets the callable.
* Oracle-Ask (an ask method): :class:`OracleAskHindsight` knows, with the
  privileged Need and the judge's own A_t (``judge``, injected by the episode:
  reasoning/ never imports human/), what each question would do to this
  step's A_t, and asks by :func:`reasoning.policies.oracle_ask.plan_day`.
  The old detector ("is the kept set wrong?" by a robot-side match rule) is
  kept as :func:`kept_set_mismatch` for comparisons only.
* Intention-Agnostic and Human-Context-Agnostic use the default threshold
  selection with the robot's ``use_intent_stage`` / ``use_history`` and
  ``use_persona`` switches (see :mod:`reasoning.methods`).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from pact_drake.world import (
    CollaborationType,
    Need,
    Observation,
    SceneCatalog,
    Scored,
    Stage,
    Task,
)

from .ask_policy import AskContext, RobotState
from .infer import is_observed_task, kept_items
from .intent_head import IntentHead
from .policies.oracle_ask import StepOptions, plan_day
from .robot import Robot, Selection
from .task_head import TaskHead

# the judge's A_t: (final tasks, true need, scene catalog) -> correct
AssistanceJudge = Callable[[Sequence[Task], Need, SceneCatalog], bool]


class TopOnlySelection(Selection):
    """Direct-Finetuning: top-1 intent, top-k tasks (k = expected remaining tasks)."""

    name = "top_only"

    def intent_kept(self, head: IntentHead, scores: np.ndarray) -> np.ndarray:
        kept = np.zeros(len(scores), dtype=bool)
        if len(scores):
            kept[int(np.argmax(scores))] = True
        return kept

    def task_kept(self, head: TaskHead, scores: np.ndarray, observation: Observation,
                  items: tuple[Task, ...]) -> np.ndarray:
        kept = np.zeros(len(scores), dtype=bool)
        k = head.expected_remaining(observation)
        kept[np.argsort(-scores, kind="stable")[:k]] = True
        return kept


class AcceptAllSelection(Selection):
    """Every proposed candidate is kept; no learning (a diagnostic, not a paper baseline)."""

    name = "accept_all"
    learns = False

    def intent_kept(self, head: IntentHead, scores: np.ndarray) -> np.ndarray:
        return np.ones(len(scores), dtype=bool)

    def task_kept(self, head: TaskHead, scores: np.ndarray, observation: Observation,
                  items: tuple[Task, ...]) -> np.ndarray:
        return np.ones(len(scores), dtype=bool)


class RandomSelection(Selection):
    """Random: each candidate kept with probability ``p``; at least one kept; no learning."""

    name = "random"
    learns = False

    def __init__(self, seed: int, p: float = 0.5) -> None:
        if not 0.0 < p <= 1.0:
            raise ValueError(f"Random's acceptance probability must be in (0, 1], got {p}")
        self.seed, self.p = int(seed), float(p)
        self.rng = np.random.default_rng([self.seed, 0, 0])

    def begin_step(self, state: RobotState, catalog: SceneCatalog) -> None:
        self.rng = np.random.default_rng([self.seed, int(state.day), int(state.hour)])

    def _draw(self, n: int) -> np.ndarray:
        kept = self.rng.random(n) < self.p
        if n and not kept.any():
            kept[int(self.rng.integers(n))] = True
        return kept

    def intent_kept(self, head: IntentHead, scores: np.ndarray) -> np.ndarray:
        return self._draw(len(scores))

    def task_kept(self, head: TaskHead, scores: np.ndarray, observation: Observation,
                  items: tuple[Task, ...]) -> np.ndarray:
        return self._draw(len(scores))


class OracleSelection(Selection):
    """The true need, from the episode's privileged callable (upper bound only)."""

    name = "oracle"
    learns = False

    def __init__(self, oracle: Callable[[], Need]) -> None:
        if oracle is None or not callable(oracle):
            raise ValueError("the Oracle baseline needs the episode's oracle() callable")
        self.oracle = oracle

    def _need(self, observation: Observation) -> Need:
        need = self.oracle()
        if not isinstance(need, Need):
            raise TypeError(f"oracle() returned {type(need).__name__}, not Need")
        return need

    def intent_override(self, observation: Observation) -> tuple[Scored, ...]:
        return (Scored(candidate=self._need(observation).intent, score=1.0, kept=True),)

    def task_override(self, observation: Observation) -> tuple[Scored, ...]:
        tasks = [t for t in self._need(observation).tasks
                 if not is_observed_task(t, observation)]
        return tuple(Scored(candidate=t, score=1.0, kept=True) for t in tasks)


# ---------------------------------------------------------------------------
# Oracle-Ask: hindsight on what a question does to A_t
# ---------------------------------------------------------------------------


class OracleAskHindsight:
    """What each question would do to the step's A_t, with the true need and the judge.

    At the intent stage it evaluates, with the robot's own task head
    (:meth:`Robot.kept_tasks_for`), the tasks the robot would act on with its
    kept intents and with the intent the person would answer; a task question
    always yields the person's remaining tasks (A_t = 1). The decision is
    :func:`plan_day` over this step and the budget left; ``options`` records the
    values in ``policy_info`` so a day's plan can be re-checked from the records.
    """

    def __init__(self, oracle: Callable[[], Need], judge: AssistanceJudge,
                 robot: Callable[[], Robot], costs: tuple[float, float] = (1.0, 1.0)) -> None:
        if oracle is None or not callable(oracle):
            raise ValueError("Oracle-Ask needs the episode's oracle() callable")
        if judge is None or not callable(judge):
            raise ValueError("Oracle-Ask needs the judge's A_t callable (judge=...)")
        self.oracle, self.judge, self.robot, self.costs = oracle, judge, robot, costs
        self.options: StepOptions | None = None

    def _need(self) -> Need:
        need = self.oracle()
        if not isinstance(need, Need):
            raise TypeError(f"oracle() returned {type(need).__name__}, not Need")
        return need

    def _correct(self, tasks: Sequence[Task], need: Need, catalog: SceneCatalog) -> float:
        return float(bool(self.judge(tuple(tasks), need, catalog)))

    def __call__(self, ctx: AskContext) -> bool:
        need, robot = self._need(), self.robot()
        catalog = robot.current_catalog
        if ctx.stage == Stage.INTENT:
            kept = [s for s in ctx.candidates if s.kept]
            kept.sort(key=lambda s: -s.score)
            as_is = robot.kept_tasks_for(tuple(s.candidate for s in kept),
                                         tuple(float(s.score) for s in kept))
            answered = robot.kept_tasks_for((need.intent,), (1.0,))
            self.options = StepOptions(none=self._correct(as_is, need, catalog),
                                       intent=self._correct(answered, need, catalog))
            plan = plan_day([self.options], ctx.budget_left, self.costs)
            return plan.asks[0][0]
        a = self._correct(kept_items(ctx.candidates), need, catalog)
        plan = plan_day([StepOptions(none=a, intent=a)], ctx.budget_left, self.costs)
        self.options = None
        return plan.asks[0][1]

    def info(self, stage: str) -> dict[str, Any]:
        o = self.options
        if stage != Stage.INTENT or o is None:
            return {}
        return {"hindsight_none": o.none, "hindsight_intent": o.intent,
                "hindsight_task": o.task}


def _robot_task_matches(pred: Task, true: Task, collaboration: CollaborationType,
                        catalog: SceneCatalog) -> bool:
    """The old robot-side rule: Type 1 same kind and receptacle (or same kind and room);
    Type 2 same kind or category."""
    try:
        obj = catalog.object(pred.object_id)
    except KeyError:
        return False
    if collaboration == CollaborationType.FREE_FORM:
        return obj.kind == true.object_kind or obj.category == true.object_category
    if obj.kind != true.object_kind:
        return False
    if pred.receptacle == true.receptacle:
        return True
    try:
        a, b = catalog.receptacle(pred.receptacle), catalog.receptacle(true.receptacle)
    except KeyError:
        return False
    return a.kind == b.kind and a.room == b.room


def kept_set_mismatch(ctx: AskContext, need: Need, catalog: SceneCatalog) -> bool:
    """The old Oracle-Ask detector: the kept set differs from the need (stricter than the
    judge: no equivalent intents, no substitutes). For comparisons only."""
    kept = [s.candidate for s in ctx.candidates if s.kept]
    if ctx.stage == Stage.INTENT:
        return not kept or any(i.id != need.intent.id for i in kept)
    obs = ctx.state.observation
    remaining = [t for t in need.tasks if not is_observed_task(t, obs)]
    if not kept:
        return True
    if any(not any(_robot_task_matches(p, t, need.collaboration, catalog) for t in need.tasks)
           for p in kept):
        return True
    return any(not any(_robot_task_matches(p, t, need.collaboration, catalog) for p in kept)
               for t in remaining)
