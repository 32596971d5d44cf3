"""Non-clarification baselines: how their kept sets are formed.

* Direct-Finetuning: the learned heads, no asking; keeps only the top intent
  and the top ``expected remaining`` tasks (a fixed-size generator output).
* Random: accepts every proposed candidate (nothing is sampled, as in
  COOPERA); its heads do not train.
* Oracle: the upper bound. It is given the episode's privileged ``oracle()``
  callable that returns the step's true Need, and acts on the true intent
  and the true remaining tasks. This, and the Oracle-Ask policy, are the
  ONLY paths by which ground truth reaches the robot; no other method gets
  the callable.
* Oracle-Ask (an ask method) consults :func:`oracle_ask_verdict`: the same
  privileged Need, compared with the kept set by a robot-side match rule
  (it may ask where the judge's substitution rules would not need it).
* Intention-Agnostic and Human-Context-Agnostic use the default threshold
  selection with the robot's ``use_intent_stage`` / ``use_history`` and
  ``use_persona`` switches (see :mod:`reasoning.methods`).
"""

from __future__ import annotations

from collections.abc import Callable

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

from .ask_policy import AskContext
from .infer import is_observed_task
from .intent_head import IntentHead
from .robot import Selection
from .task_head import TaskHead


class TopOnlySelection(Selection):
    """Direct-Finetuning: top-1 intent, top-k tasks (k = expected remaining tasks)."""

    name = "top_only"

    def intent_kept(self, head: IntentHead, scores: np.ndarray) -> np.ndarray:
        kept = np.zeros(len(scores), dtype=bool)
        if len(scores):
            kept[int(np.argmax(scores))] = True
        return kept

    def task_kept(self, head: TaskHead, scores: np.ndarray, observation: Observation
                  ) -> np.ndarray:
        kept = np.zeros(len(scores), dtype=bool)
        k = head.expected_remaining(observation)
        kept[np.argsort(-scores, kind="stable")[:k]] = True
        return kept


class AcceptAllSelection(Selection):
    """Random: every proposed candidate is kept; no learning."""

    name = "accept_all"
    learns = False

    def intent_kept(self, head: IntentHead, scores: np.ndarray) -> np.ndarray:
        return np.ones(len(scores), dtype=bool)

    def task_kept(self, head: TaskHead, scores: np.ndarray, observation: Observation
                  ) -> np.ndarray:
        return np.ones(len(scores), dtype=bool)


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
# Oracle-Ask: the privileged verdict "is the kept set wrong?"
# ---------------------------------------------------------------------------


def _task_matches(pred: Task, true: Task, collaboration: CollaborationType,
                  catalog: SceneCatalog) -> bool:
    """Robot-side match rule: Type 1 same object kind and the same receptacle
    (or one of the same kind in the same room); Type 2 same kind or category."""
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


def kept_set_wrong(ctx: AskContext, need: Need, catalog: SceneCatalog) -> bool:
    """Whether acting on the kept candidates of ``ctx`` would be wrong for ``need``."""
    kept = [s.candidate for s in ctx.candidates if s.kept]
    if ctx.stage == Stage.INTENT:
        return not kept or any(i.id != need.intent.id for i in kept)
    obs = ctx.state.observation
    remaining = [t for t in need.tasks if not is_observed_task(t, obs)]
    if not kept:
        return True
    if any(not any(_task_matches(p, t, need.collaboration, catalog) for t in need.tasks)
           for p in kept):
        return True
    return any(not any(_task_matches(p, t, need.collaboration, catalog) for p in kept)
               for t in remaining)


def oracle_ask_verdict(oracle: Callable[[], Need], catalog_of: Callable[[], SceneCatalog]
                       ) -> Callable[[AskContext], bool]:
    """The callable OracleAskPolicy consults: True iff the kept set is wrong."""
    if oracle is None or not callable(oracle):
        raise ValueError("Oracle-Ask needs the episode's oracle() callable")

    def verdict(ctx: AskContext) -> bool:
        need = oracle()
        if not isinstance(need, Need):
            raise TypeError(f"oracle() returned {type(need).__name__}, not Need")
        return kept_set_wrong(ctx, need, catalog_of())

    return verdict
