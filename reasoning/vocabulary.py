"""Robot-side loading of the household intent list (public knowledge only).

The robot may know the LIST of intents the household uses: their ids and
texts, the names a person would use. It reads exactly those two fields of
``models/intents.yaml``; the person's task slots, their order, hours, trait
weights, routines, equivalences and everything under ``models/people/`` are
the simulated person's generator and stay behind an information barrier
(``tests/test_information_barrier.py`` enforces it). Which objects and places
go with an intent is the robot's own hypothesis, a :class:`TaskTemplate`
built by :mod:`reasoning.intent_knowledge` from a generic embedding prior and
what it learns from interaction.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml
from pact_drake.models import SAFE_LOADER

from pact_drake.world import CollaborationType, Intent

PUBLIC_FIELDS = ("id", "text")


@dataclass(frozen=True)
class TaskTemplate:
    """The robot's hypothesis of one task of an intent, before grounding in a scene.

    ``objects`` are object kinds or categories; ``receptacle_kinds`` the
    target kinds (Type 1: where the object goes; Type 2: where the activity
    happens); ``rooms`` optional lower-case room-name/id substrings;
    ``weight`` how much the robot believes in it (learned slots > prior).
    """

    kind: str  # pick_place | activity
    objects: tuple[str, ...]
    receptacle_kinds: tuple[str, ...]
    rooms: tuple[str, ...] = ()
    motion: str | None = None
    weight: float = 1.0
    learned: bool = False

    def describe(self) -> str:
        objs = " or ".join(o.replace("_", " ") for o in self.objects)
        recs = " or ".join(r.replace("_", " ") for r in self.receptacle_kinds)
        if self.kind == "activity":
            return f"{(self.motion or 'act').replace('_', ' ')} at the {recs} with a {objs}"
        return f"put a {objs} on the {recs}"


@dataclass(frozen=True)
class VocabIntent:
    """One intent of the household's list: its id and text, nothing else."""

    id: str
    text: str

    def as_intent(self) -> Intent:
        return Intent(id=self.id, text=self.text)


@dataclass(frozen=True)
class IntentVocabulary:
    """All intents the household uses (ids and texts), in file order."""

    intents: tuple[VocabIntent, ...]
    source: str = ""

    def __post_init__(self) -> None:
        if not self.intents:
            raise ValueError(f"intent vocabulary {self.source or '<memory>'} is empty")
        ids = [i.id for i in self.intents]
        dupes = sorted({i for i in ids if ids.count(i) > 1})
        if dupes:
            raise ValueError(f"intent vocabulary {self.source}: duplicate ids {dupes}")
        object.__setattr__(self, "_by_id", {i.id: i for i in self.intents})

    def get(self, intent_id: str) -> VocabIntent | None:
        return self._by_id.get(intent_id)  # type: ignore[attr-defined]

    def for_collaboration(self, collaboration: CollaborationType) -> tuple[VocabIntent, ...]:
        """The intents a step of ``collaboration`` may have: all of them (the robot is
        not told which intents a person pursues in which collaboration type)."""
        return self.intents

    @property
    def ids(self) -> tuple[str, ...]:
        return tuple(i.id for i in self.intents)


def parse_vocabulary(data: Any, source: str = "<memory>") -> IntentVocabulary:
    """Read the ids and texts of the intents YAML structure (no other field)."""
    if not isinstance(data, dict) or "intents" not in data:
        raise ValueError(f"{source}: expected a mapping with an 'intents' list")
    entries = data["intents"]
    if not isinstance(entries, list):
        raise ValueError(f"{source}: expected a mapping with an 'intents' list")
    intents = []
    for n, entry in enumerate(entries):
        where = f"{source}: intents[{n}]"
        if not isinstance(entry, dict):
            raise ValueError(f"{where}: expected a mapping, got {entry!r}")
        if "id" not in entry or "text" not in entry:
            raise ValueError(f"{where}: every intent needs 'id' and 'text'")
        intents.append(VocabIntent(id=str(entry["id"]), text=str(entry["text"])))
    return IntentVocabulary(intents=tuple(intents), source=source)


def read_yaml(path: Path) -> Any:
    """The parsed YAML of ``path`` (errors name the file)."""
    try:
        return yaml.load(path.read_text(), Loader=SAFE_LOADER)
    except yaml.YAMLError as err:
        raise ValueError(f"{path}: malformed YAML: {err}") from err


def load_vocabulary(path: Path | str | None = None) -> IntentVocabulary:
    """Load the ids and texts of ``models/intents.yaml`` (or ``path``)."""
    if path is None:
        from pact_drake.models import model_path

        path = model_path("intents.yaml")
    path = Path(path)
    return parse_vocabulary(read_yaml(path), source=str(path))
