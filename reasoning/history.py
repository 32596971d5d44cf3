"""The robot's own cross-day history H_<t, with retrieval.

Each record is what the robot itself inferred, asked and was told at one
step, plus the judge's verdicts (offline labels) once they arrive: with the
``end_of_day`` feedback timing a record is written unjudged (``judged``
False: no approved intent or objects besides the answers, no verdict) and
replaced by its judged version at day end (:meth:`HistoryStore.replace`).
Retrieval ranks past records by cosine(context) x decay ** (awake hours back),
within and across days. Records persist as JSON lines so a run can resume.
"""

from __future__ import annotations

import json
from collections.abc import Iterable
from dataclasses import asdict, dataclass, field, fields
from pathlib import Path

import numpy as np

from pact_drake.embedding import EMBEDDING_DIM
from pact_drake.serial_memo import SerialMemo

from .ask_policy import HistoryItem
from .state import mean_embedding


@dataclass(frozen=True)
class HistoryRecord:
    """One step of the robot's own history (no latent need in here)."""

    day: int
    hour: int
    collaboration: int
    context_phrases: tuple[str, ...]
    context_text: str
    final_intents: tuple[str, ...]  # ids the robot acted on
    final_tasks: tuple[str, ...]  # task texts the robot acted on
    intent_id: str | None  # best known intent: answer > judge-approved candidate > None
    intent_text: str | None
    intent_confirmed: bool  # intent_id is known right (asked, or approved by the judge)
    approved_objects: tuple[str, ...] = ()  # object ids of judge-approved or answered tasks
    asked_intent: bool = False
    asked_task: bool = False
    answer_texts: tuple[str, ...] = ()
    assistance_score: float = 0.0
    intent_correct: bool = False
    person_label: str = ""
    person_room: str = ""
    judged: bool = True  # the judge's verdicts are in (False: the robot's own view only)

    def describe(self) -> str:
        intent = f"intent '{self.intent_text}'" if self.intent_text else "intent unknown"
        tasks = "; ".join(self.final_tasks) if self.final_tasks else "none"
        asked = [s for s, a in (("intent", self.asked_intent), ("task", self.asked_task)) if a]
        ask_text = f"; asked about {' and '.join(asked)}" if asked else ""
        verdict = (f"; assistance {'right' if self.assistance_score >= 0.5 else 'wrong'}"
                   if self.judged else "")
        return f"day {self.day} {self.hour:02d}:00: {intent}; tasks: {tasks}{ask_text}{verdict}"

    def to_json(self) -> str:
        return json.dumps(asdict(self), sort_keys=True)

    @classmethod
    def from_json(cls, line: str, where: str = "") -> HistoryRecord:
        try:
            data = json.loads(line)
        except json.JSONDecodeError as err:
            raise ValueError(f"history {where}: malformed JSON line: {err}") from err
        names = {f.name for f in fields(cls)}
        missing = [n for n in ("day", "hour", "context_phrases") if n not in data]
        if missing:
            raise ValueError(f"history {where}: record lacks {missing}")
        kwargs = {}
        for k, v in data.items():
            if k not in names:
                raise ValueError(f"history {where}: unknown field '{k}'")
            kwargs[k] = tuple(v) if isinstance(v, list) else v
        return cls(**kwargs)


@dataclass
class HistoryStore:
    """All records so far, their context embeddings, and retrieval."""

    decay: float = 0.95
    hours_per_day: int = 12
    hour_weight: float = 0.0  # routine: how much a record at another hour of day counts less
    hour_sigma: float = 1.0  # hours: the width of that time-of-day kernel
    records: list[HistoryRecord] = field(default_factory=list)
    _embeddings: list[np.ndarray] = field(default_factory=list, repr=False)
    path: Path | None = None  # if set, each appended record is written at once
    _json: SerialMemo = field(default_factory=SerialMemo, repr=False, compare=False)

    def __len__(self) -> int:
        return len(self.records)

    def append(self, record: HistoryRecord) -> None:
        self.records.append(record)
        self._embeddings.append(mean_embedding(record.context_phrases))
        if self.path is not None:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            with self.path.open("a") as f:
                f.write(record.to_json() + "\n")

    def replace(self, index: int, record: HistoryRecord) -> None:
        """Swap record ``index`` for ``record`` (same step, e.g. now judged)."""
        old = self.records[index]
        if (old.day, old.hour, old.context_phrases) != (
                record.day, record.hour, record.context_phrases):
            raise ValueError(f"history record {index} is day {old.day} {old.hour}:00, not "
                             f"the replacement's day {record.day} {record.hour}:00")
        self.records[index] = record
        if self.path is not None:
            self.save(self.path)

    def extend(self, records: Iterable[HistoryRecord]) -> None:
        for r in records:
            self.append(r)

    def hours_back(self, day: int, hour: int) -> np.ndarray:
        days = np.array([r.day for r in self.records], dtype=np.float64)
        hours = np.array([r.hour for r in self.records], dtype=np.float64)
        return (day - days) * self.hours_per_day + (hour - hours)

    def retrieval_scores(self, query: np.ndarray, day: int, hour: int) -> np.ndarray:
        """cosine x decay ** hours_back x routine kernel for every record; records not
        before now get -inf. The routine kernel, (1 - w) + w exp(-dh^2 / 2 sigma^2) with
        dh the difference in hour of day, favours what happened at this time of day."""
        if not self.records:
            return np.zeros(0)
        cos = np.stack(self._embeddings) @ query.astype(np.float32)
        back = self.hours_back(day, hour)
        scores = cos.astype(np.float64) * self.decay ** np.maximum(back, 0.0)
        if self.hour_weight > 0.0:
            dh = np.array([r.hour for r in self.records], dtype=np.float64) - hour
            scores *= (1.0 - self.hour_weight) + self.hour_weight * np.exp(
                -0.5 * (dh / self.hour_sigma) ** 2)
        scores[back <= 0] = -np.inf
        return scores

    def retrieve_indices(self, query: np.ndarray, day: int, hour: int, top_k: int
                         ) -> list[tuple[int, float]]:
        scores = self.retrieval_scores(query, day, hour)
        if scores.size == 0:
            return []
        order = np.argsort(-scores, kind="stable")[:top_k]
        return [(int(i), float(scores[i])) for i in order if np.isfinite(scores[i])]

    def retrieve(self, query: np.ndarray, day: int, hour: int, top_k: int
                 ) -> tuple[HistoryItem, ...]:
        """The top_k past records as :class:`HistoryItem` (best first)."""
        if query.shape != (EMBEDDING_DIM,):
            raise ValueError(f"history query must have shape ({EMBEDDING_DIM},), got {query.shape}")
        return tuple(
            HistoryItem(
                day=self.records[i].day, hour=self.records[i].hour,
                text=self.records[i].describe(), score=s,
                intent_id=self.records[i].intent_id if self.records[i].intent_confirmed else None,
                asked_intent=self.records[i].asked_intent, asked_task=self.records[i].asked_task,
            )
            for i, s in self.retrieve_indices(query, day, hour, top_k)
        )

    def object_votes(self, query: np.ndarray, day: int, hour: int, top_k: int
                     ) -> dict[str, float]:
        """Retrieval-weighted votes for objects of approved past tasks, in [0, 1]."""
        votes: dict[str, float] = {}
        hits = self.retrieve_indices(query, day, hour, top_k)
        total = sum(max(s, 0.0) for _, s in hits)
        if total <= 0:
            return votes
        for i, s in hits:
            for obj in set(self.records[i].approved_objects):
                votes[obj] = votes.get(obj, 0.0) + max(s, 0.0) / total
        return votes

    # --- persistence -------------------------------------------------------------
    def save(self, path: Path) -> None:
        path.parent.mkdir(parents=True, exist_ok=True)
        lines = self._json(self.records, HistoryRecord.to_json)
        with path.open("w") as f:
            f.write("".join(line + "\n" for line in lines))

    @staticmethod
    def read(path: Path) -> list[HistoryRecord]:
        records = []
        for n, line in enumerate(path.read_text().splitlines()):
            if line.strip():
                records.append(HistoryRecord.from_json(line, where=f"{path}:{n + 1}"))
        return records

    def load(self, path: Path) -> None:
        """Replace the records with those in ``path`` (JSON lines)."""
        records = self.read(path)
        keep_path, self.path = self.path, None
        self.records, self._embeddings = [], []
        self.extend(records)
        self.path = keep_path
