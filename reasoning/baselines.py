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
* Intention-Agnostic and Human-Context-Agnostic use the default threshold
  selection with the robot's ``use_intent_stage`` / ``use_history`` and
  ``use_persona`` switches (see :mod:`reasoning.methods`).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from pact_drake.world import Need, Observation, Scored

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
