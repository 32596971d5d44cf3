"""Ground an intent's task templates in one scene catalog.

Rules every grounded need satisfies (the tests check them):

* objects and receptacles exist in the catalog;
* no receptacle of an unreachable kind (wardrobe_top, display_case) is a
  target, an activity place or the source of an object the robot would move;
* the objects of one need are distinct, and none already rests on its
  target receptacle;
* Type 1 has exactly 3 pick-and-place tasks from 3 distinct template slots;
  Type 2 exactly 5 activities from at least 3 distinct slots (a slot may be
  used twice, with different objects, when the scene offers fewer than 5).

A slot's objects match a scene object by kind or category; when no object
of the listed kinds can serve the slot, objects of the same *category* as a
listed kind stand in (a thermos for a missing mug).

An intent that cannot be grounded in a scene is simply not proposed there.
"""

from __future__ import annotations

import itertools
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
from pact_drake.human.habits import UsualWay
from pact_drake.human.vocabulary import (
    UNREACHABLE_RECEPTACLE_KINDS,
    ActivitySlot,
    IntentSpec,
    PickPlaceSlot,
    kind_categories,
)

from pact_drake.world import CollaborationType, Receptacle, SceneCatalog, SceneObject, Task

TYPE1_TASKS = 3
TYPE2_TASKS = 5
TYPE2_MIN_SLOTS = 3  # distinct activity slots a Type 2 need uses (others repeat a slot)

MOTION_PHRASES: dict[str, str] = {
    "read": "read",
    "type": "type on a keyboard",
    "watch": "watch TV",
    "brush_teeth": "brush teeth",
    "cook": "cook",
    "stir": "stir a pot",
    "drink": "have a drink",
    "eat": "eat",
    "exercise": "exercise",
    "wipe": "wipe down the surface",
    "sit": "sit and relax",
    "write": "write",
    "play": "play",
    "stretch": "stretch",
    "wash": "wash up",
    "fold": "fold laundry",
    "water": "water the plants",
    "call": "make a phone call",
    "groom": "groom",
    "rest": "rest",
}


@dataclass(frozen=True)
class GroundingPrefs:
    """Person preferences that bias (never force) grounding choices."""

    objects: tuple[str, ...] = ()  # kinds or categories
    places: tuple[str, ...] = ()  # receptacle kinds or room names
    preference_weight: float = 0.25
    substitute_prob: float = 0.0  # chance a slot also admits same-category substitutes


def is_reachable(receptacle: Receptacle) -> bool:
    return receptacle.kind not in UNREACHABLE_RECEPTACLE_KINDS


class SceneIndex:
    """Lookups over one catalog (built once per call to need generation)."""

    def __init__(self, catalog: SceneCatalog) -> None:
        self.catalog = catalog
        self.receptacles = {r.id: r for r in catalog.receptacles}
        self.reachable = [r for r in catalog.receptacles if is_reachable(r)]
        # movable objects the robot could fetch: on an existing, reachable receptacle
        self.movable = [
            o
            for o in catalog.objects
            if o.receptacle in self.receptacles and is_reachable(self.receptacles[o.receptacle])
        ]

    def targets(self, kinds: tuple[str, ...], rooms: tuple[str, ...]) -> list[Receptacle]:
        return [
            r for r in self.reachable if r.kind in kinds and self.catalog.in_rooms(r, rooms)
        ]

    def objects(self, names: tuple[str, ...]) -> list[SceneObject]:
        return [o for o in self.movable if o.matches(names)]

    def fallback_objects(self, names: tuple[str, ...]) -> list[SceneObject]:
        """Objects of the categories of the listed kinds (the slot's substitutes)."""
        table = kind_categories()
        cats = tuple({table[n] for n in names if n in table})
        return [o for o in self.movable if o.category in cats and not o.matches(names)]

    def slot_objects(self, slot: PickPlaceSlot | ActivitySlot) -> list[SceneObject]:
        """The slot's objects; the category fallback if no listed object can serve."""
        kinds = slot.to if isinstance(slot, PickPlaceSlot) else slot.at
        targets = self.targets(kinds, slot.rooms)
        exact = self.objects(slot.objects)
        if self._servable(exact, targets):
            return exact
        return self.fallback_objects(slot.objects)

    @staticmethod
    def _servable(objs: list[SceneObject], targets: list[Receptacle]) -> bool:
        if not objs or not targets:
            return False
        return len(targets) > 1 or any(o.receptacle != targets[0].id for o in objs)

    def has_pair(self, slot: PickPlaceSlot | ActivitySlot) -> bool:
        """Whether ``slot`` has at least one (object, receptacle) option (fast)."""
        kinds = slot.to if isinstance(slot, PickPlaceSlot) else slot.at
        targets = self.targets(kinds, slot.rooms)
        return self._servable(self.slot_objects(slot), targets)

    def pairs(
        self, slot: PickPlaceSlot | ActivitySlot, widen: bool = False
    ) -> list[tuple[SceneObject, Receptacle]]:
        """(object, target) options of a slot; ``widen`` adds same-category substitutes."""
        kinds = slot.to if isinstance(slot, PickPlaceSlot) else slot.at
        targets = self.targets(kinds, slot.rooms)
        objs = self.slot_objects(slot)
        if widen:
            objs = objs + [o for o in self.fallback_objects(slot.objects) if o not in objs]
        return [(o, r) for r in targets for o in objs if o.receptacle != r.id]


def feasible_slots(index: SceneIndex, spec: IntentSpec, collaboration: CollaborationType) -> int:
    slots = spec.type1 if collaboration == CollaborationType.PICK_PLACE else spec.type2
    return sum(1 for s in slots if index.has_pair(s))


def is_feasible(index: SceneIndex, spec: IntentSpec, collaboration: CollaborationType) -> bool:
    """Enough slots have some (object, receptacle) option (necessary, not sufficient)."""
    need = TYPE1_TASKS if collaboration == CollaborationType.PICK_PLACE else TYPE2_MIN_SLOTS
    return feasible_slots(index, spec, collaboration) >= need


def _place_preferred(catalog: SceneCatalog, r: Receptacle, places: tuple[str, ...]) -> bool:
    return r.kind in places or (bool(places) and catalog.in_rooms(r, places))


def task_text(task_kind: str, obj: SceneObject, source: Receptacle, target: Receptacle,
              motion: str | None = None) -> str:  # fmt: skip
    if task_kind == "pick_place":
        return f"pick up the {obj.name} from the {source.name} and put it on the {target.name}"
    phrase = MOTION_PHRASES.get(motion or "", motion or "act")
    return f"{phrase} at the {target.name}, using the {obj.name}"


def memory_text_for(task_kind: str, object_kind: str) -> str:
    verb = "move" if task_kind == "pick_place" else "use"
    return f"{verb} the {object_kind.replace('_', ' ')}"


def memory_text(task: Task) -> str:
    """The compact text a task is remembered (embedded) by: verb and object kind.

    Kept coarse on purpose, so the set of texts per scene is small and embedded
    once in one batch (:func:`scene_memory_texts`).
    """
    return memory_text_for(task.kind, task.object_kind)


def scene_memory_texts(catalog: SceneCatalog) -> list[str]:
    kinds = sorted({o.kind for o in catalog.objects})
    return [memory_text_for(k, kind) for k in ("pick_place", "activity") for kind in kinds]


def _slot_sequences(
    n_options: int, n_tasks: int, min_slots: int, rng: np.random.Generator, limit: int = 24,
    habit: UsualWay | None = None, slot_ids: list[int] | None = None,
) -> list[list[int]]:
    """Candidate slot sequences (template order kept), the preferred first.

    First the subsets of ``n_tasks`` distinct slots in random order; for Type 2
    then smaller subsets (down to ``min_slots``) padded with repeated slots.
    With ``habit`` the order and padding are the usual way's, keyed by the
    template indices ``slot_ids`` of the options.
    """
    ids = slot_ids if slot_ids is not None else list(range(n_options))
    seqs: list[list[int]] = []
    for size in range(min(n_tasks, n_options), min_slots - 1, -1):
        combos = [list(c) for c in itertools.combinations(range(n_options), size)]
        if habit is None:
            order = rng.permutation(len(combos)).tolist()
        else:
            keys = [habit.uniform("slots", *(ids[i] for i in c)) for c in combos]
            order = np.argsort(keys, kind="stable").tolist()
        for k in order:
            seq = combos[k]
            if size < n_tasks:
                pad = rng if habit is None else habit.generator("pad", *(ids[i] for i in seq))
                seq = sorted(seq + pad.choice(seq, size=n_tasks - size).tolist())
            seqs.append(seq)
            if len(seqs) >= limit:
                return seqs
    return seqs


def ground(
    spec: IntentSpec,
    collaboration: CollaborationType,
    index: SceneIndex,
    rng: np.random.Generator,
    prefs: GroundingPrefs = GroundingPrefs(),
    avoid: Mapping[str, float] | None = None,
    habit: UsualWay | None = None,
) -> tuple[Task, ...] | None:
    """Ground ``spec`` as a Type 1 (3 tasks) or Type 2 (5 tasks) need, or None.

    Slots are chosen at random among those the scene can serve (template order
    kept: the first is the one the person performs); each slot's (object,
    receptacle) pair is drawn by preference weight, with backtracking so that
    the objects stay distinct. ``avoid`` maps object ids to a penalty in 0..1
    (objects the person just handled): an object's weight is multiplied by
    ``1 - penalty``. ``habit`` (:class:`human.habits.UsualWay`), when given,
    makes every choice the person's usual one instead of a draw from ``rng``.
    """
    type1 = collaboration == CollaborationType.PICK_PLACE
    slots = spec.type1 if type1 else spec.type2
    n_tasks = TYPE1_TASKS if type1 else TYPE2_TASKS
    avoid = avoid or {}
    if habit is None:
        draws = rng.random(len(slots))
    else:
        draws = np.array([habit.uniform("widen", k) for k in range(len(slots))])
    widen = draws < prefs.substitute_prob
    offered = [index.pairs(s, bool(w)) for s, w in zip(slots, widen, strict=True)]
    slot_ids = [k for k, pairs in enumerate(offered) if pairs]  # template index of each option
    options = [(slots[k], offered[k]) for k in slot_ids]
    min_slots = n_tasks if type1 else TYPE2_MIN_SLOTS
    if len(options) < min_slots:
        return None

    def weight(o: SceneObject, r: Receptacle) -> float:
        return (
            (1.0 + prefs.preference_weight * o.matches(prefs.objects))
            * (1.0 + prefs.preference_weight * _place_preferred(index.catalog, r, prefs.places))
            * max(1e-3, 1.0 - avoid.get(o.id, 0.0))
        )

    # a random preference order of every slot's pairs (Gumbel-top-k = weighted sampling)
    orders = []
    for k, (_slot, pairs) in zip(slot_ids, options, strict=True):
        if habit is None:
            noise = rng.gumbel(size=len(pairs))
        else:
            noise = np.array([habit.pair_noise(k, o, r) for o, r in pairs])
        keys = np.log([weight(o, r) for o, r in pairs]) + noise
        orders.append([pairs[k] for k in np.argsort(-keys, kind="stable")])

    def search(seq: list[int], used: set[str]) -> list[tuple[SceneObject, Receptacle]] | None:
        if not seq:
            return []
        for o, r in orders[seq[0]]:
            if o.id in used:
                continue
            rest = search(seq[1:], used | {o.id})
            if rest is not None:
                return [(o, r), *rest]
        return None

    for seq in _slot_sequences(len(options), n_tasks, min_slots, rng, habit=habit,
                               slot_ids=slot_ids):
        chosen = search(seq, set())
        if chosen is not None:
            return tuple(
                _make_task(options[k][0], o, index.receptacles[o.receptacle], r)
                for k, (o, r) in zip(seq, chosen, strict=True)
            )
    return None


def _make_task(
    slot: PickPlaceSlot | ActivitySlot, obj: SceneObject, source: Receptacle, target: Receptacle
) -> Task:
    if isinstance(slot, PickPlaceSlot):
        return Task(
            kind="pick_place",
            text=task_text("pick_place", obj, source, target),
            object_id=obj.id,
            object_kind=obj.kind,
            object_category=obj.category,
            receptacle=target.id,
            source=source.id,
        )
    return Task(
        kind="activity",
        text=task_text("activity", obj, source, target, slot.motion),
        object_id=obj.id,
        object_kind=obj.kind,
        object_category=obj.category,
        receptacle=target.id,
        source=source.id,
        motion=slot.motion,
    )
