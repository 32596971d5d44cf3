"""What the intent and task heads share: candidate sets, template matching, texts.

The heads themselves (:mod:`reasoning.intent_head`, :mod:`reasoning.task_head`)
propose and featurize their candidates. Both use the template match of the
observed first task (:func:`template_match`), the intent-text embeddings
(:class:`IntentEncoder`), the prior softmax and the kept-set filter.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from pact_drake.embedding import embed
from pact_drake.world import (
    CollaborationType,
    Intent,
    Observation,
    Receptacle,
    SceneCatalog,
    SceneObject,
    Scored,
)

from .vocabulary import IntentVocabulary, TaskTemplate, VocabIntent


@dataclass
class CandidateSet:
    """Proposed candidates of one stage with their prior and feature rows."""

    stage: str
    items: tuple  # Intent or Task
    prior: np.ndarray  # (n,) in [0, 1]
    rows: np.ndarray  # (n, row_dim)
    info: dict = field(default_factory=dict)

    def __len__(self) -> int:
        return len(self.items)


def softmax(logits: np.ndarray, temperature: float) -> np.ndarray:
    """Softmax of ``logits / temperature`` (temperature floored at 1e-6)."""
    z = logits / max(temperature, 1e-6)
    z = z - z.max()
    p = np.exp(z)
    return p / p.sum()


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


def diverse_kept(scores: np.ndarray, items: tuple, threshold: float, max_kept: int,
                 same_kind: float, same_category: float) -> np.ndarray:
    """Kept mask of task candidates that do not repeat one another.

    In score order, the best is always kept. A later candidate whose object has
    the kind of one already kept has its score multiplied by ``same_kind``; one
    that shares only the category, by ``same_category`` (the robot's learned
    chance that the remaining tasks hold two such objects, see
    :meth:`reasoning.intent_knowledge.IntentKnowledge.repeat_factors`). It is
    kept if that discounted score still reaches ``threshold``; at most
    ``max_kept``. Two mugs for one "bring a mug" need are one right and one
    wrong prediction under the judge's one-to-one matching.
    """
    kept = np.zeros(len(scores), dtype=bool)
    if len(scores) == 0:
        return kept
    order = np.argsort(-scores, kind="stable")
    kept[order[0]] = True
    kinds = [items[order[0]].object_kind]
    cats = [items[order[0]].object_category]
    for i in order[1:]:
        if len(kinds) >= max_kept:
            break
        t = items[i]
        factor = same_kind if t.object_kind in kinds else (
            same_category if t.object_category in cats else 1.0)
        if scores[i] * factor >= threshold:
            kept[i] = True
            kinds.append(t.object_kind)
            cats.append(t.object_category)
    return kept


def to_scored(items: tuple, scores: np.ndarray, kept: np.ndarray) -> tuple[Scored, ...]:
    return tuple(Scored(candidate=c, score=float(s), kept=bool(k))
                 for c, s, k in zip(items, scores, kept, strict=True))


class IntentEncoder:
    """Cached embeddings of intent texts (the template structure enters through
    :func:`template_match`, not the embedding)."""

    def __init__(self, vocabulary: IntentVocabulary) -> None:
        self.vocabulary = vocabulary

    def embedding(self, intent: VocabIntent, collaboration: CollaborationType) -> np.ndarray:
        return embed([intent.text])[0]

    def embeddings(self, intents: list[VocabIntent]) -> np.ndarray:
        return embed([i.text for i in intents])

    def text_embedding(self, intent: Intent) -> np.ndarray:
        """Embedding of any Intent: the vocabulary's if known, else of its text."""
        return embed([intent.text])[0]


def template_match(observation: Observation, catalog: SceneCatalog,
                   templates: tuple[TaskTemplate, ...]) -> tuple[float, int | None]:
    """How well the best slot explains the observed first task, and that slot's index."""
    o = observation
    best, best_k = 0.0, None
    obj = None
    for oid in (o.moved_object, o.held_object):
        if oid:
            obj = catalog.object(oid)
            break
    place = o.moved_to or o.interacted
    rec = catalog.receptacle(place) if place else None
    for k, slot in enumerate(templates):
        m = 0.0
        if slot.kind == "pick_place":
            m += 0.5 * float(obj is not None and obj.matches(slot.objects))
            m += 0.35 * float(rec is not None and rec.kind in slot.receptacle_kinds)
            m += 0.15 * float(rec is not None and catalog.in_rooms(rec, slot.rooms))
        else:
            m += 0.35 * float(slot.motion == o.activity)
            m += 0.3 * float(rec is not None and rec.kind in slot.receptacle_kinds)
            m += 0.25 * float(obj is not None and obj.matches(slot.objects))
            m += 0.1 * float(rec is not None and catalog.in_rooms(rec, slot.rooms))
        if m > best + 1e-9:
            best, best_k = m, k
    return best, best_k


def pick_place_text(obj: SceneObject, target: Receptacle) -> str:
    """A Type 1 task's text (the task head's and the LLM task proposer's)."""
    return f"put the {obj.name} on the {target.name}"


def activity_text(obj: SceneObject, motion: str | None, place: Receptacle) -> str:
    """A Type 2 task's text (the task head's and the LLM task proposer's)."""
    return f"bring the {obj.name} to {(motion or 'act').replace('_', ' ')} at the {place.name}"
