"""The intent vocabulary (models/intents.yaml): intents and their task templates.

An intent has an id, a text, a group (meal, hygiene, exercise, leisure, work,
chores, social, rest), a scope (personal or room), the hours it may happen
at, trait affinities (Big-Five trait -> weight), hobby tags, equivalent
intents, the intents that typically follow it (``next``) and two template
lists:

* ``type1``: pick-and-place slots ``{objects: [...], to: [...], rooms: [...]}``:
  ``objects`` names object kinds or categories, ``to`` receptacle kinds,
  ``rooms`` (optional) room names or ids the target receptacle must be in
  (matched as a lower-case substring of the room's id or name);
* ``type2``: activity slots ``{motion: read, at: [...], objects: [...], rooms}``:
  a motion at a static receptacle of one of the ``at`` kinds, wanting an
  object of one of the ``objects`` kinds or categories.

``substitutable_categories`` (top level) lists the object categories whose
members stand in for each other (any fruit serves a fruit task): the judge
uses it (see :mod:`human.judge`).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path
from typing import Any

import yaml
from pact_drake.models import SAFE_LOADER, model_path

TRAITS: tuple[str, ...] = (
    "openness",
    "conscientiousness",
    "extroversion",
    "agreeableness",
    "neuroticism",
)
GROUPS: tuple[str, ...] = (
    "meal",
    "hygiene",
    "exercise",
    "leisure",
    "work",
    "chores",
    "social",
    "rest",
)
MOTIONS: tuple[str, ...] = (
    "read",
    "type",
    "watch",
    "brush_teeth",
    "cook",
    "stir",
    "drink",
    "eat",
    "exercise",
    "wipe",
    "sit",
    "write",
    "play",
    "stretch",
    "wash",
    "fold",
    "water",
    "call",
    "groom",
    "rest",
)
# Receptacle kinds the robot can never reach: no task is grounded there.
UNREACHABLE_RECEPTACLE_KINDS: frozenset[str] = frozenset({"wardrobe_top", "display_case"})


class VocabularyError(ValueError):
    """A malformed intent vocabulary; the message names file, intent and field."""


@dataclass(frozen=True)
class PickPlaceSlot:
    objects: tuple[str, ...]
    to: tuple[str, ...]
    rooms: tuple[str, ...] = ()


@dataclass(frozen=True)
class ActivitySlot:
    motion: str
    at: tuple[str, ...]
    objects: tuple[str, ...]
    rooms: tuple[str, ...] = ()


@dataclass(frozen=True)
class IntentSpec:
    id: str
    text: str
    group: str
    scope: str
    hours: tuple[int, int]  # inclusive range of allowed hours
    traits: dict[str, float] = field(default_factory=dict)
    tags: tuple[str, ...] = ()
    meal: str | None = None  # breakfast | lunch | dinner | snack
    equivalent: tuple[str, ...] = ()
    next: tuple[str, ...] = ()
    type1: tuple[PickPlaceSlot, ...] = ()
    type2: tuple[ActivitySlot, ...] = ()

    def allowed_at(self, hour: int) -> bool:
        return self.hours[0] <= hour <= self.hours[1]


@dataclass(frozen=True)
class Vocabulary:
    intents: tuple[IntentSpec, ...]
    substitutable_categories: frozenset[str]
    source: str = ""

    def __post_init__(self) -> None:
        object.__setattr__(self, "_by_id", {i.id: i for i in self.intents})

    def get(self, intent_id: str) -> IntentSpec:
        try:
            return self._by_id[intent_id]  # type: ignore[attr-defined]
        except KeyError:
            raise KeyError(f"{self.source}: unknown intent '{intent_id}'") from None

    def has(self, intent_id: str) -> bool:
        return intent_id in self._by_id  # type: ignore[attr-defined]

    @property
    def ids(self) -> tuple[str, ...]:
        return tuple(i.id for i in self.intents)

    def equivalent(self, a: str, b: str) -> bool:
        """Same id, or either lists the other as equivalent (symmetric)."""
        if a == b:
            return True
        if not (self.has(a) and self.has(b)):
            return False
        return b in self.get(a).equivalent or a in self.get(b).equivalent


_INTENT_FIELDS = {
    "id", "text", "group", "scope", "hours", "traits", "tags", "meal",
    "equivalent", "next", "type1", "type2",
}  # fmt: skip


def _strs(value: Any, where: str) -> tuple[str, ...]:
    if value is None:
        return ()
    if isinstance(value, str):
        return (value,)
    if not isinstance(value, list) or not all(isinstance(v, str) for v in value):
        raise VocabularyError(f"{where}: expected a list of strings, got {value!r}")
    return tuple(value)


def _parse_intent(raw: dict[str, Any], source: str, index: int) -> IntentSpec:
    where = f"{source}: intents[{index}]"
    if not isinstance(raw, dict):
        raise VocabularyError(f"{where}: expected a mapping")
    unknown = set(raw) - _INTENT_FIELDS
    if unknown:
        raise VocabularyError(f"{where}: unknown field(s) {sorted(unknown)}")
    for key in ("id", "text", "group", "scope", "hours"):
        if key not in raw:
            raise VocabularyError(f"{where}: missing field '{key}'")
    where = f"{source}: intent '{raw['id']}'"
    if raw["group"] not in GROUPS:
        raise VocabularyError(f"{where}: field 'group' must be one of {GROUPS}")
    if raw["scope"] not in ("personal", "room"):
        raise VocabularyError(f"{where}: field 'scope' must be personal or room")
    hours = raw["hours"]
    if not (isinstance(hours, list) and len(hours) == 2 and hours[0] <= hours[1]):
        raise VocabularyError(f"{where}: field 'hours' must be [first, last]")
    traits = dict(raw.get("traits") or {})
    for t in traits:
        if t not in TRAITS:
            raise VocabularyError(f"{where}: field 'traits' has unknown trait '{t}'")
    type1 = []
    for k, slot in enumerate(raw.get("type1") or ()):
        sw = f"{where}: field 'type1[{k}]'"
        if not isinstance(slot, dict) or "objects" not in slot or "to" not in slot:
            raise VocabularyError(f"{sw}: needs 'objects' and 'to'")
        type1.append(
            PickPlaceSlot(
                _strs(slot["objects"], sw), _strs(slot["to"], sw), _strs(slot.get("rooms"), sw)
            )
        )
    type2 = []
    for k, slot in enumerate(raw.get("type2") or ()):
        sw = f"{where}: field 'type2[{k}]'"
        if not isinstance(slot, dict) or not {"motion", "at", "objects"} <= set(slot):
            raise VocabularyError(f"{sw}: needs 'motion', 'at' and 'objects'")
        if slot["motion"] not in MOTIONS:
            raise VocabularyError(f"{sw}: unknown motion '{slot['motion']}'")
        type2.append(
            ActivitySlot(
                slot["motion"],
                _strs(slot["at"], sw),
                _strs(slot["objects"], sw),
                _strs(slot.get("rooms"), sw),
            )
        )
    if type1 and len(type1) < 3:
        raise VocabularyError(f"{where}: field 'type1' needs at least 3 slots")
    if type2 and len(type2) < 5:
        raise VocabularyError(f"{where}: field 'type2' needs at least 5 slots")
    return IntentSpec(
        id=str(raw["id"]),
        text=str(raw["text"]),
        group=raw["group"],
        scope=raw["scope"],
        hours=(int(hours[0]), int(hours[1])),
        traits={k: float(v) for k, v in traits.items()},
        tags=_strs(raw.get("tags"), where),
        meal=raw.get("meal"),
        equivalent=_strs(raw.get("equivalent"), where),
        next=_strs(raw.get("next"), where),
        type1=tuple(type1),
        type2=tuple(type2),
    )


def parse_vocabulary(data: Any, source: str) -> Vocabulary:
    """Validate a loaded YAML document into a :class:`Vocabulary`."""
    if not isinstance(data, dict) or "intents" not in data:
        raise VocabularyError(f"{source}: expected a mapping with 'intents'")
    intents = tuple(_parse_intent(raw, source, k) for k, raw in enumerate(data["intents"]))
    ids = [i.id for i in intents]
    dupes = sorted({i for i in ids if ids.count(i) > 1})
    if dupes:
        raise VocabularyError(f"{source}: duplicate intent id(s) {dupes}")
    for spec in intents:
        for ref_field in ("equivalent", "next"):
            for ref in getattr(spec, ref_field):
                if ref not in ids:
                    raise VocabularyError(
                        f"{source}: intent '{spec.id}' field '{ref_field}' names unknown "
                        f"intent '{ref}'"
                    )
    subs = frozenset(_strs(data.get("substitutable_categories"), source))
    return Vocabulary(intents=intents, substitutable_categories=subs, source=source)


def load_vocabulary_file(path: str | Path) -> Vocabulary:
    path = Path(path)
    with path.open() as f:
        data = yaml.load(f, Loader=SAFE_LOADER)
    return parse_vocabulary(data, str(path))


@lru_cache(maxsize=1)
def kind_categories() -> dict[str, str]:
    """Object kind -> category, read from the object catalog data (models/objects.yaml)."""
    path = model_path("objects.yaml")
    with path.open() as f:
        data = yaml.load(f, Loader=SAFE_LOADER)
    try:
        return {str(k["kind"]): str(k["category"]) for k in data["kinds"]}
    except (KeyError, TypeError) as exc:
        raise VocabularyError(f"{path}: field 'kinds' needs kind and category ({exc})") from exc


@lru_cache(maxsize=1)
def load_vocabulary() -> Vocabulary:
    """The shipped vocabulary, models/intents.yaml (cached)."""
    return load_vocabulary_file(model_path("intents.yaml"))
