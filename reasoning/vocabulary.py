"""Robot-side loading of the household intent vocabulary (public knowledge).

The robot may know the LIST of intents the household uses, with their texts
and task templates (which kinds of objects go to which kinds of surfaces, and
which activities want which objects). It reads only ``id``, ``text`` and the
``type1`` / ``type2`` template slots of ``models/intents.yaml``; every other
field in the file (when and how the simulated person picks intents) is
ignored here. Nothing of a person's profile or latent need is read.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from pact_drake.world import CollaborationType, Intent


@dataclass(frozen=True)
class TaskTemplate:
    """A task slot of an intent, before grounding in a scene.

    ``objects`` are object kinds or categories; ``receptacle_kinds`` the
    target kinds (Type 1: where the object goes; Type 2: where the activity
    happens); ``rooms`` optional lower-case room-name/id substrings.
    """

    kind: str  # pick_place | activity
    objects: tuple[str, ...]
    receptacle_kinds: tuple[str, ...]
    rooms: tuple[str, ...] = ()
    motion: str | None = None

    def describe(self) -> str:
        objs = " or ".join(o.replace("_", " ") for o in self.objects)
        recs = " or ".join(r.replace("_", " ") for r in self.receptacle_kinds)
        if self.kind == "activity":
            return f"{(self.motion or 'act').replace('_', ' ')} at the {recs} with a {objs}"
        return f"put a {objs} on the {recs}"


@dataclass(frozen=True)
class VocabIntent:
    """One intent of the vocabulary with its task templates."""

    id: str
    text: str
    type1: tuple[TaskTemplate, ...]
    type2: tuple[TaskTemplate, ...]

    def as_intent(self) -> Intent:
        return Intent(id=self.id, text=self.text)

    def templates(self, collaboration: CollaborationType) -> tuple[TaskTemplate, ...]:
        return self.type1 if collaboration == CollaborationType.PICK_PLACE else self.type2

    def supports(self, collaboration: CollaborationType) -> bool:
        return bool(self.templates(collaboration))


@dataclass(frozen=True)
class IntentVocabulary:
    """All intents the household uses, in file order."""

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
        """Intents with templates for this collaboration type (all if none have any)."""
        out = tuple(i for i in self.intents if i.supports(collaboration))
        return out or self.intents

    @property
    def ids(self) -> tuple[str, ...]:
        return tuple(i.id for i in self.intents)


def _strings(value: Any, where: str) -> tuple[str, ...]:
    if value is None:
        return ()
    if isinstance(value, str):
        return (value,)
    if isinstance(value, list) and all(isinstance(v, str) for v in value):
        return tuple(value)
    raise ValueError(f"{where}: expected a string or a list of strings, got {value!r}")


def _slots(entry: dict, key: str, where: str) -> tuple[TaskTemplate, ...]:
    raw = entry.get(key) or []
    if not isinstance(raw, list):
        raise ValueError(f"{where}: field '{key}' must be a list of slots")
    out = []
    for k, slot in enumerate(raw):
        sw = f"{where}: field '{key}[{k}]'"
        if not isinstance(slot, dict):
            raise ValueError(f"{sw}: expected a mapping, got {slot!r}")
        if key == "type1":
            if "objects" not in slot or "to" not in slot:
                raise ValueError(f"{sw}: needs 'objects' and 'to'")
            out.append(TaskTemplate("pick_place", _strings(slot["objects"], sw),
                                    _strings(slot["to"], sw), _strings(slot.get("rooms"), sw)))
        else:
            if not {"motion", "at", "objects"} <= set(slot):
                raise ValueError(f"{sw}: needs 'motion', 'at' and 'objects'")
            out.append(TaskTemplate("activity", _strings(slot["objects"], sw),
                                    _strings(slot["at"], sw), _strings(slot.get("rooms"), sw),
                                    motion=str(slot["motion"])))
    return tuple(out)


def parse_vocabulary(data: Any, source: str = "<memory>") -> IntentVocabulary:
    """Read ids, texts and template slots from the intents YAML structure."""
    if not isinstance(data, dict) or not isinstance(data.get("intents"), list):
        raise ValueError(f"{source}: expected a mapping with an 'intents' list")
    intents = []
    for n, entry in enumerate(data["intents"]):
        where = f"{source}: intents[{n}]"
        if not isinstance(entry, dict):
            raise ValueError(f"{where}: expected a mapping, got {entry!r}")
        if "id" not in entry or "text" not in entry:
            raise ValueError(f"{where}: every intent needs 'id' and 'text'")
        where = f"{source}: intent '{entry['id']}'"
        intents.append(VocabIntent(id=str(entry["id"]), text=str(entry["text"]),
                                   type1=_slots(entry, "type1", where),
                                   type2=_slots(entry, "type2", where)))
    return IntentVocabulary(intents=tuple(intents), source=source)


def load_vocabulary(path: Path | str | None = None) -> IntentVocabulary:
    """Load ``models/intents.yaml`` (or ``path``); errors name the file."""
    if path is None:
        from models import model_path

        path = model_path("intents.yaml")
    path = Path(path)
    try:
        data = yaml.safe_load(path.read_text())
    except yaml.YAMLError as err:
        raise ValueError(f"{path}: malformed YAML: {err}") from err
    return parse_vocabulary(data, source=str(path))
