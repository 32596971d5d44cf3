"""The person's own memory: retrieval of relevant earlier intents and tasks.

COOPERA-style: every item is embedded with all-MiniLM-L6-v2
(:mod:`pact_drake.embedding`); a query retrieves items of the *current day*
from *earlier hours* only, scored

    score = cosine(query, item) * decay ** (hours_back - 1),  hours_back = hour - item.hour

so the previous hour is not discounted, two hours back by 0.95, and so on.
The top ``top_intents`` (13) intents and ``top_tasks`` (10) tasks are kept,
best first (ties: the more recent first).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from pact_drake.embedding import EMBEDDING_DIM, embed
from pact_drake.serial_memo import SerialMemo


@dataclass(frozen=True)
class MemoryConfig:
    """Retrieval settings (COOPERA's values by default)."""

    decay: float = 0.95
    top_intents: int = 13
    top_tasks: int = 10


@dataclass(frozen=True)
class MemoryItem:
    day: int
    hour: int
    kind: str  # "intent" | "task"
    key: str  # intent id, or the task's object id
    text: str


@dataclass(frozen=True)
class Retrieved:
    item: MemoryItem
    score: float  # cosine x decay
    decay: float  # the decay factor alone


class Memory:
    """Day-scoped memory of intents and tasks with decayed cosine retrieval."""

    def __init__(self, config: MemoryConfig | None = None) -> None:
        self.config = config or MemoryConfig()
        self.items: list[MemoryItem] = []
        self._item_states = SerialMemo()  # each (frozen) item's checkpoint form, made once

    def add(self, day: int, hour: int, kind: str, key: str, text: str) -> None:
        self.items.append(MemoryItem(day, hour, kind, key, text))

    def forget_from(self, day: int, hour: int) -> None:
        """Drop items of ``day`` at or after ``hour`` (re-generating an hour)."""
        self.items = [i for i in self.items if not (i.day == day and i.hour >= hour)]

    def visible(self, day: int, hour: int, kind: str) -> list[MemoryItem]:
        """Items retrieval may see at (day, hour): same day, earlier hours."""
        return [i for i in self.items if i.kind == kind and i.day == day and i.hour < hour]

    def decay_factor(self, hour: int, item_hour: int) -> float:
        return float(self.config.decay ** (hour - item_hour - 1))

    def score_matrix(
        self, query_vectors: np.ndarray, day: int, hour: int, kind: str
    ) -> tuple[list[MemoryItem], np.ndarray, np.ndarray]:
        """(items, scores (n_queries, n_items), decays (n_items,)) for visible items."""
        items = self.visible(day, hour, kind)
        if not items:
            return items, np.zeros((len(query_vectors), 0)), np.zeros(0)
        vectors = embed([i.text for i in items])
        decays = np.array([self.decay_factor(hour, i.hour) for i in items])
        scores = (np.atleast_2d(query_vectors) @ vectors.T) * decays[None, :]
        return items, scores, decays

    def retrieve(self, query: str | np.ndarray, day: int, hour: int, kind: str) -> list[Retrieved]:
        """Top-k items for one query, best first."""
        q = embed([query])[0] if isinstance(query, str) else np.asarray(query)
        q = q.reshape(1, EMBEDDING_DIM)
        items, scores, decays = self.score_matrix(q, day, hour, kind)
        k = self.config.top_intents if kind == "intent" else self.config.top_tasks
        order = sorted(range(len(items)), key=lambda j: (-scores[0, j], -items[j].hour))
        return [Retrieved(items[j], float(scores[0, j]), float(decays[j])) for j in order[:k]]

    def top_k(self, kind: str) -> int:
        return self.config.top_intents if kind == "intent" else self.config.top_tasks

    def state_dict(self) -> dict:
        return {"config": asdict(self.config), "items": self._item_states(self.items, asdict)}

    def load_state_dict(self, state: dict) -> None:
        self.config = MemoryConfig(**state["config"])
        self.items = [MemoryItem(**i) for i in state["items"]]
