"""What the robot believes goes with each intent: a generic prior plus what it learned.

The robot knows only the household's intent ids and texts and the scene
catalog (see :mod:`reasoning.vocabulary`). For each intent and collaboration
type it keeps hypotheses of the intent's tasks as :class:`TaskTemplate` slots:

* **Generic prior** (before any interaction): the ``prior_object_kinds``
  object kinds of the scene whose names (kind and category) are most similar
  to the intent's text under MiniLM (:mod:`pact_drake.embedding`), each with
  the ``prior_receptacle_kinds`` receptacle kinds most similar to the text
  (the kind's name and the names of the rooms it stands in). Weight
  ``prior_slot_weight`` times a softmax of the similarity.
* **Learned slots**: (object kind, receptacle kind, room, motion) seen with a
  confirmed intent: the observed first task, answered tasks and day-end
  labels of approved task candidates, each slot counted once per step.
  Weight ``n / (N + 1)`` after n sightings in N confirmed steps of the
  intent: an estimate of how often the intent's tasks include the slot.

The order in which a person does an intent's tasks is not known and not
assumed.

**Repeats** (:meth:`IntentKnowledge.repeat_factors`): how often a person's
remaining tasks hold two objects of one kind, or of one category, learned
from the answered task sets (pairs counted per collaboration type) over a
weak generic prior. The task head's kept set uses them so that it does not
predict two mugs where one is needed.
"""

from __future__ import annotations

from collections import Counter
from itertools import combinations
from typing import Any

import numpy as np

from pact_drake.embedding import embed
from pact_drake.world import CollaborationType, Intent, Observation, SceneCatalog, Task

from .config import RobotConfig
from .vocabulary import TaskTemplate

SlotKey = tuple[str, str, str, str]  # object kind, receptacle kind, room, motion


def _phrase(name: str) -> str:
    return name.replace("_", " ")


class IntentKnowledge:
    """Per-intent task hypotheses: generic prior slots and learned slots."""

    def __init__(self, config: RobotConfig) -> None:
        self.config = config
        self.counts: dict[tuple[int, str], Counter[SlotKey]] = {}
        self.occurrences: Counter[tuple[int, str]] = Counter()  # confirmed steps per intent
        self._prior: dict[tuple, tuple[TaskTemplate, ...]] = {}
        # per collaboration type: [pairs of answered tasks, same kind, same category]
        self.repeats: dict[int, list[int]] = {}

    # --- the hypotheses ----------------------------------------------------
    def templates(self, intent: Intent, collaboration: CollaborationType,
                  catalog: SceneCatalog) -> tuple[TaskTemplate, ...]:
        """Learned slots (most seen first), then prior slots of other object kinds."""
        learned = self.learned(intent.id, collaboration)
        seen = {o for t in learned for o in t.objects}
        prior = tuple(t for t in self.prior(intent, collaboration, catalog)
                      if t.objects[0] not in seen)
        return learned + prior

    def learned(self, intent_id: str, collaboration: CollaborationType
                ) -> tuple[TaskTemplate, ...]:
        counts = self.counts.get((int(collaboration), intent_id))
        if not counts:
            return ()
        kind = "pick_place" if collaboration == CollaborationType.PICK_PLACE else "activity"
        ranked = sorted(counts.items(), key=lambda kv: (-kv[1], kv[0]))
        ranked = ranked[:self.config.learned_slots]
        steps = self.occurrences.get((int(collaboration), intent_id), 0)
        return tuple(TaskTemplate(kind, (obj,), (rec,), (room,) if room else (),
                                  motion or None, weight=min(1.0, n / (max(steps, n) + 1.0)),
                                  learned=True)
                     for (obj, rec, room, motion), n in ranked)

    def prior(self, intent: Intent, collaboration: CollaborationType,
              catalog: SceneCatalog) -> tuple[TaskTemplate, ...]:
        """Generic prior slots from text similarity (cached per intent text and scene)."""
        key = (intent.text, int(collaboration), catalog.name, len(catalog.objects),
               len(catalog.receptacles))
        cached = self._prior.get(key)
        if cached is not None:
            return cached
        unreachable = set(self.config.unreachable_receptacle_kinds)
        objects = sorted({(o.kind, o.category) for o in catalog.objects})
        rec_rooms: dict[str, set[str]] = {}
        for r in catalog.receptacles:
            if r.kind not in unreachable:
                rec_rooms.setdefault(r.kind, set()).add(r.room)
        if not objects or not rec_rooms:
            self._prior[key] = ()
            return ()
        q = embed([intent.text])[0]
        obj_sim = (0.7 * (embed([_phrase(k) for k, _ in objects]) @ q)
                   + 0.3 * (embed([_phrase(c) for _, c in objects]) @ q))
        rec_kinds = sorted(rec_rooms)
        room_names = {r: _phrase(catalog.room_text(r))
                      for k in rec_kinds for r in rec_rooms[k]}
        room_sim = {r: float(embed([t])[0] @ q) for r, t in room_names.items()}
        rec_sim = 0.7 * (embed([_phrase(k) for k in rec_kinds]) @ q) + 0.3 * np.array(
            [max(room_sim[r] for r in rec_rooms[k]) for k in rec_kinds])
        top_recs = tuple(rec_kinds[i] for i in np.argsort(-rec_sim, kind="stable")
                         [:max(self.config.prior_receptacle_kinds, 1)])
        order = np.argsort(-obj_sim, kind="stable")[:max(self.config.prior_object_kinds, 1)]
        best = float(obj_sim[order[0]])
        kind = "pick_place" if collaboration == CollaborationType.PICK_PLACE else "activity"
        out = tuple(
            TaskTemplate(kind, (objects[i][0],), top_recs, (), None,
                         weight=self.config.prior_slot_weight
                         * float(np.exp((obj_sim[i] - best) / 0.05)))
            for i in order)
        self._prior[key] = out
        return out

    # --- learning from interaction ----------------------------------------
    def observe_step(self, intent_ids: tuple[str, ...], observation: Observation,
                     tasks: tuple[Task, ...], catalog: SceneCatalog) -> None:
        """One confirmed step of the intents: the observed first task and the confirmed
        (answered or label-approved) remaining tasks; each slot counts once."""
        collab = observation.collaboration
        type1 = collab == CollaborationType.PICK_PLACE
        slots: set[SlotKey] = set()
        oid = observation.moved_object or observation.held_object
        place = observation.moved_to or observation.interacted
        if oid and place:
            try:
                obj, rec = catalog.object(oid), catalog.receptacle(place)
                slots.add((obj.kind, rec.kind, rec.room if type1 else "",
                           "" if type1 else (observation.activity or "")))
            except KeyError:
                pass
        for t in tasks:
            try:
                rec = catalog.receptacle(t.receptacle)
            except KeyError:
                continue
            slots.add((t.object_kind, rec.kind, rec.room if type1 else "",
                       "" if type1 else (t.motion or "")))
        for i in intent_ids:
            key = (int(collab), i)
            self.occurrences[key] += 1
            counter = self.counts.setdefault(key, Counter())
            for slot in slots:
                counter[slot] += 1

    def observe_answer_set(self, tasks: tuple[Task, ...],
                           collaboration: CollaborationType) -> None:
        """The remaining tasks one answer named: count their same-kind and
        same-category pairs."""
        stats = self.repeats.setdefault(int(collaboration), [0, 0, 0])
        for a, b in combinations(tasks, 2):
            stats[0] += 1
            stats[1] += int(a.object_kind == b.object_kind)
            stats[2] += int(a.object_kind != b.object_kind
                            and a.object_category == b.object_category)

    def repeat_factors(self, collaboration: CollaborationType, expected: int
                       ) -> tuple[float, float]:
        """(same kind, same category): the chance that, besides one remaining task
        with an object of some kind (category), another of the ``expected``
        remaining tasks has one of the same kind (only the same category).

        With r the pair rate (answered pairs over the prior's pseudo-pairs),
        the chance is 1 - (1 - r)^(expected - 1)."""
        pairs, kind, cat = self.repeats.get(int(collaboration), [0, 0, 0])
        n0 = self.config.repeat_prior_pairs
        r_kind = (kind + n0 * self.config.repeat_prior_kind) / (pairs + n0)
        r_cat = (cat + n0 * self.config.repeat_prior_category) / (pairs + n0)
        others = max(expected - 1, 1)
        return 1.0 - (1.0 - r_kind) ** others, 1.0 - (1.0 - r_cat) ** others

    # --- checkpoint ----------------------------------------------------------
    def state_dict(self) -> dict[str, Any]:
        return {"counts": [[c, i, [[list(k), n] for k, n in sorted(cnt.items())]]
                           for (c, i), cnt in sorted(self.counts.items())],
                "repeats": [[c, list(v)] for c, v in sorted(self.repeats.items())],
                "occurrences": [[c, i, n] for (c, i), n in sorted(self.occurrences.items())]}

    def load_state_dict(self, state: dict[str, Any]) -> None:
        self.counts = {(int(c), str(i)): Counter({tuple(k): int(n) for k, n in items})
                       for c, i, items in state.get("counts", [])}
        self.repeats = {int(c): [int(x) for x in v] for c, v in state.get("repeats", [])}
        self.occurrences = Counter({(int(c), str(i)): int(n)
                                    for c, i, n in state.get("occurrences", [])})

