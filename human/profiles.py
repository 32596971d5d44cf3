"""Person profiles (models/people/person_XX.yaml): persona, Big Five, routine.

A profile is data only; :class:`human.simulator.SimulatedHuman` turns it into
hourly needs. Validation is strict: an unknown field, a trait outside 1..5 or
an hour outside the day raises :class:`ProfileError` naming the file and field.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml
from pact_drake.human.vocabulary import TRAITS, load_vocabulary
from pact_drake.models import SAFE_LOADER, model_path

MEALS: tuple[str, ...] = ("breakfast", "lunch", "dinner")


class ProfileError(ValueError):
    """A malformed profile; the message names the file and the field."""


@dataclass(frozen=True)
class Profile:
    """One simulated person.

    ``traits`` are Big-Five scores on 1..5, the ones the need model uses;
    ``written_traits`` are those written with the persona (default ``traits``),
    from which scripts/person_traits.py derives ``traits``. ``routine_strength``
    (0..1) is the chance that an hour follows the person's routine skeleton; ``anchors``
    pins skeleton hours to intents (hour -> intent id). ``hobbies`` are intent
    tags the person favours; ``tidiness`` (0..1) scales chores;
    ``preferred_objects`` (kinds or categories) and ``preferred_places``
    (receptacle kinds or room names) bias grounding.
    """

    id: str
    name: str
    persona: str
    traits: dict[str, float]
    wake_hour: int
    meal_hours: dict[str, int]
    hobbies: tuple[str, ...] = ()
    tidiness: float = 0.5
    work_hours: tuple[int, int] | None = None
    preferred_objects: tuple[str, ...] = ()
    preferred_places: tuple[str, ...] = ()
    disliked: tuple[str, ...] = ()  # intent ids the person avoids
    anchors: dict[int, str] = field(default_factory=dict)
    routine_strength: float = 0.75
    source: str = ""
    written_traits: dict[str, float] = field(default_factory=dict)

    def trait(self, name: str) -> float:
        return self.traits[name]

    def summary(self) -> str:
        traits = ", ".join(f"{t} {self.traits[t]:.1f}" for t in TRAITS)
        return f"{self.name}: {self.persona} (Big Five: {traits})"


_FIELDS = {
    "id", "name", "persona", "traits", "wake_hour", "meal_hours", "hobbies", "tidiness",
    "work_hours", "preferred_objects", "preferred_places", "disliked", "anchors",
    "routine_strength", "written_traits",
}  # fmt: skip
_REQUIRED = ("id", "name", "persona", "traits", "wake_hour", "meal_hours")


def _str_list(value: Any, source: str, name: str) -> tuple[str, ...]:
    if value is None:
        return ()
    if not isinstance(value, list) or not all(isinstance(v, str) for v in value):
        raise ProfileError(f"{source}: field '{name}' must be a list of strings")
    return tuple(value)


def _hour(value: Any, source: str, name: str, lo: int = 0, hi: int = 23) -> int:
    if not isinstance(value, int) or isinstance(value, bool) or not lo <= value <= hi:
        raise ProfileError(f"{source}: field '{name}' must be an hour {lo}..{hi}, got {value!r}")
    return value


def _unit(value: Any, source: str, name: str) -> float:
    if not isinstance(value, (int, float)) or not 0.0 <= float(value) <= 1.0:
        raise ProfileError(f"{source}: field '{name}' must be in 0..1, got {value!r}")
    return float(value)


def _traits(raw: Any, source: str, name: str) -> dict[str, float]:
    if not isinstance(raw, dict):
        raise ProfileError(f"{source}: field '{name}' must be a mapping")
    for t in raw:
        if t not in TRAITS:
            raise ProfileError(f"{source}: field '{name}.{t}' is not a Big-Five trait")
    traits: dict[str, float] = {}
    for t in TRAITS:
        if t not in raw:
            raise ProfileError(f"{source}: missing field '{name}.{t}'")
        v = raw[t]
        if not isinstance(v, (int, float)) or isinstance(v, bool) or not 1.0 <= v <= 5.0:
            raise ProfileError(f"{source}: field '{name}.{t}' must be in 1..5, got {v!r}")
        traits[t] = float(v)
    return traits


def parse_profile(data: Any, source: str) -> Profile:
    """Validate one profile document."""
    if not isinstance(data, dict):
        raise ProfileError(f"{source}: expected a mapping")
    unknown = sorted(set(data) - _FIELDS)
    if unknown:
        raise ProfileError(f"{source}: unknown field '{unknown[0]}'")
    for key in _REQUIRED:
        if key not in data:
            raise ProfileError(f"{source}: missing field '{key}'")
    traits = _traits(data["traits"], source, "traits")
    written = data.get("written_traits")
    written_traits = traits if written is None else _traits(written, source, "written_traits")
    meals_raw = data["meal_hours"]
    if not isinstance(meals_raw, dict) or set(meals_raw) != set(MEALS):
        raise ProfileError(f"{source}: field 'meal_hours' needs exactly {MEALS}")
    meals = {m: _hour(meals_raw[m], source, f"meal_hours.{m}") for m in MEALS}
    work = data.get("work_hours")
    if work is not None:
        if not (isinstance(work, list) and len(work) == 2):
            raise ProfileError(f"{source}: field 'work_hours' must be [first, last]")
        work = (_hour(work[0], source, "work_hours[0]"), _hour(work[1], source, "work_hours[1]"))
    vocab = load_vocabulary()
    anchors: dict[int, str] = {}
    for h, intent_id in (data.get("anchors") or {}).items():
        hour = _hour(h, source, f"anchors.{h}", 9, 20)
        if not vocab.has(str(intent_id)):
            raise ProfileError(f"{source}: field 'anchors.{h}' names unknown intent '{intent_id}'")
        anchors[hour] = str(intent_id)
    disliked = _str_list(data.get("disliked"), source, "disliked")
    for d in disliked:
        if not vocab.has(d):
            raise ProfileError(f"{source}: field 'disliked' names unknown intent '{d}'")
    return Profile(
        id=str(data["id"]),
        name=str(data["name"]),
        persona=" ".join(str(data["persona"]).split()),
        traits=traits,
        written_traits=written_traits,
        wake_hour=_hour(data["wake_hour"], source, "wake_hour", 4, 12),
        meal_hours=meals,
        hobbies=_str_list(data.get("hobbies"), source, "hobbies"),
        tidiness=_unit(data.get("tidiness", 0.5), source, "tidiness"),
        work_hours=work,
        preferred_objects=_str_list(data.get("preferred_objects"), source, "preferred_objects"),
        preferred_places=_str_list(data.get("preferred_places"), source, "preferred_places"),
        disliked=disliked,
        anchors=anchors,
        routine_strength=_unit(data.get("routine_strength", 0.75), source, "routine_strength"),
        source=source,
    )


def load_profile_file(path: str | Path) -> Profile:
    path = Path(path)
    try:
        with path.open() as f:
            data = yaml.load(f, Loader=SAFE_LOADER)
    except yaml.YAMLError as exc:
        raise ProfileError(f"{path}: malformed YAML: {exc}") from exc
    return parse_profile(data, str(path))


def people_dir() -> Path:
    return model_path("people")


def load_profile(person_id: str) -> Profile:
    """Load models/people/<person_id>.yaml."""
    path = people_dir() / f"{person_id}.yaml"
    if not path.exists():
        raise ProfileError(f"{path}: no such profile '{person_id}'")
    profile = load_profile_file(path)
    if profile.id != person_id:
        raise ProfileError(f"{path}: field 'id' is '{profile.id}', expected '{person_id}'")
    return profile


def load_profiles() -> list[Profile]:
    """All shipped profiles, person_01..person_10, in id order."""
    return [load_profile_file(p) for p in sorted(people_dir().glob("person_*.yaml"))]
