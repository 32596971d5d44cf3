"""Head_task: ground task candidates for the final intents, score, filter.

Type 1 candidates are pick-and-place predicates for the remaining tasks;
Type 2 candidates are helpful objects for the remaining activities. Scoring
and filtering work as in the intent head.
"""

from __future__ import annotations

import numpy as np

from pact_drake.world import CollaborationType, Intent, Observation, SceneCatalog, Scored, Task

from .candidates import (
    TASK_PRIOR_COLUMN,
    TASK_ROW_DIM,
    CandidateSet,
    IntentEncoder,
    TaskInputs,
    featurize_tasks,
    propose_tasks,
)
from .config import RobotConfig
from .head_model import HeadHyper, LearnedScorer
from .intent_head import filter_kept, to_scored
from .state import Context
from .vocabulary import IntentVocabulary


class TaskHead:
    """Propose / score / filter over grounded task predicates."""

    stage = "task"

    def __init__(self, config: RobotConfig, vocabulary: IntentVocabulary, seed: int,
                 encoder: IntentEncoder | None = None) -> None:
        self.config = config
        self.vocabulary = vocabulary
        self.encoder = encoder or IntentEncoder(vocabulary)
        hyper = HeadHyper(config.task_hidden, config.lr, config.weight_decay, config.epochs,
                          config.dropout, config.prior_pseudo_count, config.max_learned_weight,
                          config.min_training_examples, config.batch_size,
                          config.train_row_passes, config.min_epochs)
        self.scorer = LearnedScorer("task_head", TASK_ROW_DIM, hyper, seed + 7919,
                                    prior_column=TASK_PRIOR_COLUMN)

    def expected_remaining(self, observation: Observation) -> int:
        if observation.collaboration == CollaborationType.PICK_PLACE:
            return self.config.type1_remaining_tasks
        return self.config.type2_remaining_tasks

    def propose(self, intents: tuple[Intent, ...], ctx: Context, observation: Observation,
                catalog: SceneCatalog, inputs: TaskInputs) -> CandidateSet:
        return propose_tasks(intents, self.vocabulary, ctx, observation, catalog, self.encoder,
                             inputs, self.config.n_task_candidates,
                             self.config.task_prior_temperature,
                             self.expected_remaining(observation),
                             self.config.unreachable_receptacle_kinds)

    def score(self, cset: CandidateSet) -> np.ndarray:
        return self.scorer.mix(cset.prior, cset.rows) if len(cset) else np.zeros(0)

    def filter(self, scores: np.ndarray, observation: Observation | None = None) -> np.ndarray:
        max_kept = self.config.max_kept_tasks
        if observation is not None:
            max_kept = min(max_kept, max(self.expected_remaining(observation), 1))
        return filter_kept(scores, self.config.task_keep_threshold, max_kept)

    def __call__(self, intents: tuple[Intent, ...], ctx: Context, observation: Observation,
                 catalog: SceneCatalog, inputs: TaskInputs
                 ) -> tuple[CandidateSet, tuple[Scored, ...]]:
        """Head_task(C): candidates, and the Scored tuple with kept flags."""
        cset = self.propose(intents, ctx, observation, catalog, inputs)
        scores = self.score(cset)
        return cset, to_scored(cset.items, scores, self.filter(scores, observation))

    def rows_for(self, tasks: tuple[Task, ...], intents: tuple[Intent, ...], ctx: Context,
                 observation: Observation, catalog: SceneCatalog,
                 inputs: TaskInputs) -> np.ndarray:
        return featurize_tasks(tasks, intents, self.vocabulary, ctx, observation, catalog,
                               self.encoder, inputs, self.config.task_prior_temperature,
                               self.expected_remaining(observation),
                               self.config.unreachable_receptacle_kinds)

    def add_examples(self, rows: np.ndarray, labels: np.ndarray) -> None:
        self.scorer.add(rows, labels)

    def train(self, round_index: int) -> dict[str, float]:
        return self.scorer.train(round_index)
