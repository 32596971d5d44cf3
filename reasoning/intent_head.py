"""Head_intent: propose candidate intents, score them, filter the kept set.

Score = (1 - w) prior + w P_learned(yes | row), with the learned weight w
growing with the labelled data (see :mod:`reasoning.head_model`). Kept set:
score >= threshold, at least the top one, at most ``max_kept``.
"""

from __future__ import annotations

import numpy as np

from pact_drake.world import Intent, Observation, SceneCatalog, Scored

from .candidates import (
    INTENT_PRIOR_COLUMN,
    INTENT_ROW_DIM,
    CandidateSet,
    IntentEncoder,
    IntentInputs,
    featurize_intents,
    propose_intents,
)
from .config import RobotConfig
from .head_model import HeadHyper, LearnedScorer
from .state import Context
from .vocabulary import IntentVocabulary


def filter_kept(scores: np.ndarray, threshold: float, max_kept: int,
                ratio: float = 0.0) -> np.ndarray:
    """Boolean kept mask: the best always; others if score >= threshold and
    >= ratio x the best score; at most max_kept."""
    kept = np.zeros(len(scores), dtype=bool)
    if len(scores) == 0:
        return kept
    order = np.argsort(-scores, kind="stable")
    kept[order[0]] = True
    floor = max(threshold, ratio * float(scores[order[0]]))
    for i in order[1:max_kept]:
        kept[i] = scores[i] >= floor
    return kept


def to_scored(items: tuple, scores: np.ndarray, kept: np.ndarray) -> tuple[Scored, ...]:
    return tuple(Scored(candidate=c, score=float(s), kept=bool(k))
                 for c, s, k in zip(items, scores, kept, strict=True))


class IntentHead:
    """Propose / score / filter over the intent vocabulary."""

    stage = "intent"

    def __init__(self, config: RobotConfig, vocabulary: IntentVocabulary, seed: int) -> None:
        self.config = config
        self.vocabulary = vocabulary
        self.encoder = IntentEncoder(vocabulary)
        hyper = HeadHyper(config.intent_hidden, config.lr, config.weight_decay, config.epochs,
                          config.dropout, config.prior_pseudo_count, config.max_learned_weight,
                          config.min_training_examples, config.batch_size,
                          config.train_row_passes, config.min_epochs)
        self.scorer = LearnedScorer("intent_head", INTENT_ROW_DIM, hyper, seed,
                                    prior_column=INTENT_PRIOR_COLUMN)

    @property
    def _weights(self) -> tuple[float, float, float]:
        c = self.config
        return (c.template_weight, c.history_weight, c.persona_weight)

    def propose(self, ctx: Context, observation: Observation, catalog: SceneCatalog,
                inputs: IntentInputs) -> CandidateSet:
        return propose_intents(self.vocabulary, ctx, observation, catalog, self.encoder, inputs,
                               self.config.n_intent_candidates, self._weights,
                               self.config.intent_prior_temperature)

    def score(self, cset: CandidateSet) -> np.ndarray:
        return self.scorer.mix(cset.prior, cset.rows) if len(cset) else np.zeros(0)

    def filter(self, scores: np.ndarray) -> np.ndarray:
        return filter_kept(scores, self.config.intent_keep_threshold,
                           self.config.max_kept_intents, self.config.intent_keep_ratio)

    def __call__(self, ctx: Context, observation: Observation, catalog: SceneCatalog,
                 inputs: IntentInputs) -> tuple[CandidateSet, tuple[Scored, ...]]:
        """Head_intent(C): candidates, and the Scored tuple with kept flags."""
        cset = self.propose(ctx, observation, catalog, inputs)
        scores = self.score(cset)
        return cset, to_scored(cset.items, scores, self.filter(scores))

    def rows_for(self, intents: tuple[Intent, ...], ctx: Context, observation: Observation,
                 catalog: SceneCatalog, inputs: IntentInputs) -> np.ndarray:
        return featurize_intents(intents, self.vocabulary, ctx, observation, catalog,
                                 self.encoder, inputs, self._weights,
                                 self.config.intent_prior_temperature)

    def add_examples(self, rows: np.ndarray, labels: np.ndarray) -> None:
        self.scorer.add(rows, labels)

    def train(self, round_index: int) -> dict[str, float]:
        return self.scorer.train(round_index)
