"""The robot-observable state x_t = (o_t, c_t, H_<t) and its encodings.

The observation is described as short phrases (what moved, from where to
where, the person's room and activity, the Type 1 task text). The context
embedding z_t is the normalised mean of the phrases' MiniLM embeddings: the
phrases repeat across steps, so the embedding cache makes this cheap.
Nothing here can see the latent need: the inputs are an Observation, the
scene catalog and the robot's own history.
"""

from __future__ import annotations

import math
from collections import Counter
from dataclasses import dataclass

import numpy as np

from pact_drake.embedding import EMBEDDING_DIM, embed
from pact_drake.world import CollaborationType, Observation, SceneCatalog

from .ask_policy import HistoryItem, RobotState

N_TIME_FEATURES = 4


@dataclass(frozen=True)
class Context:
    """The encoded context of one step: phrases, text and embedding."""

    phrases: tuple[str, ...]  # the embedded phrases
    text: str  # everything seen, as one line (history, prompts)
    embedding: np.ndarray  # (384,), unit norm
    time_features: np.ndarray  # (N_TIME_FEATURES,)


def _room_name(catalog: SceneCatalog, room_id: str | None) -> str:
    if not room_id:
        return "an unknown room"
    try:
        return catalog.room(room_id).name
    except KeyError:
        return room_id


def _receptacle_phrase(catalog: SceneCatalog, receptacle_id: str, field: str) -> str:
    try:
        rec = catalog.receptacle(receptacle_id)
    except KeyError as err:
        raise ValueError(f"Observation.{field}: {err.args[0]}") from err
    return f"the {rec.name} ({rec.kind}) in the {_room_name(catalog, rec.room)}"


def _object_phrase(catalog: SceneCatalog, object_id: str, field: str) -> str:
    try:
        obj = catalog.object(object_id)
    except KeyError as err:
        raise ValueError(f"Observation.{field}: {err.args[0]}") from err
    return f"the {obj.name}, a {obj.category} item"


def describe_observation(observation: Observation, catalog: SceneCatalog) -> tuple[str, ...]:
    """Short phrases describing what the robot saw; unknown ids raise ValueError."""
    o = observation
    phrases = [f"the person is in the {_room_name(catalog, o.person_room)}",
               f"the person is doing: {o.activity.replace('_', ' ')}"]
    if o.moved_object:
        phrases.append("the person moved " + _object_phrase(catalog, o.moved_object,
                                                            "moved_object"))
    if o.moved_from:
        phrases.append("taken from " + _receptacle_phrase(catalog, o.moved_from, "moved_from"))
    if o.moved_to:
        phrases.append("put on " + _receptacle_phrase(catalog, o.moved_to, "moved_to"))
    if o.interacted:
        phrases.append("the person used " + _receptacle_phrase(catalog, o.interacted,
                                                              "interacted"))
    if o.held_object:
        phrases.append("holding " + _object_phrase(catalog, o.held_object, "held_object"))
    if o.task_text:
        phrases.append(o.task_text)
    return tuple(phrases)


def time_features(hour: int, collaboration: CollaborationType) -> np.ndarray:
    """Hour of day (scaled and on the 24 h circle) and the collaboration type."""
    angle = 2.0 * math.pi * hour / 24.0
    return np.array(
        [(hour - 9) / 11.0, math.sin(angle), math.cos(angle),
         1.0 if collaboration == CollaborationType.FREE_FORM else 0.0],
        dtype=np.float32,
    )


def mean_embedding(texts: tuple[str, ...] | list[str]) -> np.ndarray:
    """Normalised mean of the texts' embeddings (zeros for no texts)."""
    if not texts:
        return np.zeros(EMBEDDING_DIM, dtype=np.float32)
    v = embed(list(texts)).mean(axis=0)
    n = float(np.linalg.norm(v))
    return (v / n).astype(np.float32) if n > 0 else v.astype(np.float32)


def encode_context(observation: Observation, catalog: SceneCatalog) -> Context:
    """Phrases, text and z_t. The Type 1 task text is in the text but not in z_t:
    it restates the moved-object phrases, and leaving it out keeps every
    embedded phrase a cached one (decision latency stays in milliseconds)."""
    phrases = describe_observation(observation, catalog)
    embedded = tuple(p for p in phrases if p != observation.task_text)
    return Context(
        phrases=embedded,
        text=f"{observation.hour:02d}:00; " + "; ".join(phrases),
        embedding=mean_embedding(embedded),
        time_features=time_features(observation.hour, observation.collaboration),
    )


@dataclass
class Persona:
    """The robot's own running summary of the person: intent and room frequencies."""

    intent_counts: Counter
    intent_texts: dict[str, str]
    room_counts: Counter

    @classmethod
    def empty(cls) -> Persona:
        return cls(Counter(), {}, Counter())

    def frequencies(self) -> dict[str, float]:
        total = sum(self.intent_counts.values())
        return {k: v / total for k, v in self.intent_counts.items()} if total else {}

    def traits(self) -> dict[str, float]:
        return {f"intent:{k}": round(v, 4) for k, v in sorted(self.frequencies().items())}

    def summary(self) -> str:
        if not self.intent_counts:
            return ""
        top = ", ".join(f"{self.intent_texts.get(k, k)} ({n}x)"
                        for k, n in self.intent_counts.most_common(5))
        rooms = ", ".join(r for r, _ in self.room_counts.most_common(3))
        return f"Frequent intents so far: {top}. Usually in: {rooms}."


def build_state(
    observation: Observation,
    retrieved: tuple[HistoryItem, ...],
    persona: Persona | None,
    person_label: str = "",
) -> RobotState:
    return RobotState(
        observation=observation,
        day=observation.day,
        hour=observation.hour,
        retrieved=retrieved,
        inferred_profile=persona.summary() if persona else "",
        inferred_traits=persona.traits() if persona else {},
        person_label=person_label,
    )
