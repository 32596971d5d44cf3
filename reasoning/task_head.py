"""Head_task: ground task candidates for the final intents, score, filter.

The final intents' slots (the robot's own hypotheses, generic prior plus
learned: :mod:`reasoning.intent_knowledge`) are grounded in the scene catalog. Type 1
candidates are pick-and-place predicates (object -> receptacle) for the
REMAINING tasks (the observed first task is done and its object is
excluded); Type 2 candidates are helpful objects to bring for the remaining
activities. The top N_T by prior become candidates.

Each candidate's feature row for the learned scorer holds the task text's
embedding (object identity, for the person's preferences), structured
features (similarities, slot structure, placement, history vote, prior) and
the time features (checked for NaN at the source). Scoring works as in the
intent head; the kept set does not repeat a kept object's kind or category
more than the person's answered tasks show they repeat (:func:`diverse_kept`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from pact_drake.embedding import EMBEDDING_DIM, embed
from pact_drake.world import (
    CollaborationType,
    Intent,
    Observation,
    Receptacle,
    SceneCatalog,
    Scored,
    Task,
)

from .candidates import (
    CandidateSet,
    IntentEncoder,
    activity_text,
    diverse_kept,
    filter_kept,
    pick_place_text,
    softmax,
    template_match,
    to_scored,
)
from .config import RobotConfig
from .head_model import HeadHyper, LearnedScorer, check_finite
from .intent_knowledge import IntentKnowledge
from .state import N_TIME_FEATURES, Context
from .vocabulary import IntentVocabulary, TaskTemplate, VocabIntent

TASK_STRUCT = (
    "cos_intent", "cos_context", "slot_observed", "slot_weight", "target_room_match",
    "same_target", "near_person", "in_person_room", "specificity", "intent_weight",
    "history_vote", "same_category", "prior", "rank",
)  # fmt: skip
TASK_ROW_DIM = EMBEDDING_DIM + len(TASK_STRUCT) + N_TIME_FEATURES
TASK_PRIOR_COLUMN = EMBEDDING_DIM + TASK_STRUCT.index("prior")


@dataclass(frozen=True)
class TaskOption:
    """A grounded slot: the task plus where it came from."""

    task: Task
    intent_index: int
    slot_index: int
    slot_options: int  # groundings of this slot (specificity = 1 / this)
    slot_weight: float = 1.0  # the robot's belief in the slot (learned > prior)


@dataclass
class TaskInputs:
    """What the task head may use besides the observation."""

    intent_weights: tuple[float, ...]  # one per final intent (head score or 1 if answered)
    history_object_votes: dict[str, float]


def _xy(catalog: SceneCatalog, receptacle_id: str) -> tuple[float, float] | None:
    try:
        c = catalog.receptacle(receptacle_id).center
    except KeyError:
        return None
    return (c[0], c[1])


def _reachable(receptacle: Receptacle, excluded: tuple[str, ...]) -> bool:
    return receptacle.kind not in excluded


def _task_key(task: Task) -> tuple[str, str]:
    if task.kind == "activity":
        return (task.object_id, "")
    return (task.object_id, task.receptacle)


def task_phrases(task: Task, catalog: SceneCatalog) -> tuple[str, str]:
    """(what, where) phrases a task's embedding is composed of (cached per phrase)."""
    try:
        name = catalog.object(task.object_id).name
    except KeyError:
        name = task.object_kind.replace("_", " ")
    try:
        place = catalog.receptacle(task.receptacle).name
    except KeyError:
        place = task.receptacle.replace("_", " ")
    if task.kind == "activity":
        return (f"bring the {name}", f"to {(task.motion or 'act').replace('_', ' ')} at the "
                                     f"{place}")
    return (f"move the {name}", f"put it on the {place}")


def task_embeddings(tasks: list[Task], catalog: SceneCatalog) -> np.ndarray:
    """Unit embeddings of tasks as the normalised sum of their two phrase embeddings.

    Objects, receptacles and motions repeat, so after a scene's first steps
    every phrase is cached and no sentence is encoded at decision time.
    """
    if not tasks:
        return np.zeros((0, EMBEDDING_DIM), dtype=np.float32)
    parts = [task_phrases(t, catalog) for t in tasks]
    what = embed([p[0] for p in parts])
    where = embed([p[1] for p in parts])
    v = what + where
    return (v / np.linalg.norm(v, axis=1, keepdims=True)).astype(np.float32)


class TaskHead:
    """Propose / score / filter over grounded task predicates."""

    stage = "task"

    def __init__(self, config: RobotConfig, vocabulary: IntentVocabulary, seed: int,
                 encoder: IntentEncoder | None = None,
                 knowledge: IntentKnowledge | None = None) -> None:
        self.config = config
        self.vocabulary = vocabulary
        self.knowledge = knowledge or IntentKnowledge(config)
        self._warmed: set[tuple] = set()
        self.encoder = encoder or IntentEncoder(vocabulary)
        hyper = HeadHyper(config.task_hidden, config.lr, config.weight_decay, config.epochs,
                          config.dropout, config.prior_pseudo_count, config.max_learned_weight,
                          config.min_training_examples, config.batch_size,
                          config.train_row_passes, config.min_epochs)
        self.scorer = LearnedScorer("task_head", TASK_ROW_DIM, hyper, seed + 7919,
                                    prior_column=TASK_PRIOR_COLUMN)

    def expected_remaining(self, observation: Observation) -> int:
        if observation.collaboration == CollaborationType.PICK_PLACE:
            return self.config.type1_remaining_tasks
        return self.config.type2_remaining_tasks

    # --- grounding ---------------------------------------------------------------

    def resolve(self, intent: Intent) -> VocabIntent:
        """The vocabulary entry of ``intent``: by id, else the nearest text by embedding."""
        known = self.vocabulary.get(intent.id)
        if known is not None:
            return known
        texts = [v.text for v in self.vocabulary.intents]
        sims = embed(texts) @ embed([intent.text])[0]
        return self.vocabulary.intents[int(np.argmax(sims))]

    def templates(self, intent: Intent, observation: Observation,
                  catalog: SceneCatalog) -> tuple[TaskTemplate, ...]:
        """The robot's slots for ``intent`` in this collaboration type and scene."""
        vi = self.resolve(intent)
        return self.knowledge.templates(vi.as_intent(), observation.collaboration, catalog)

    def ground(self, intents: tuple[Intent, ...], observation: Observation,
               catalog: SceneCatalog) -> list[TaskOption]:
        """All groundings of the intents' slots for the remaining tasks."""
        collab = observation.collaboration
        type1 = collab == CollaborationType.PICK_PLACE
        done = {observation.moved_object, observation.held_object} - {None}
        unreachable = self.config.unreachable_receptacle_kinds
        receptacles = [r for r in catalog.receptacles if _reachable(r, unreachable)]
        reachable_ids = {r.id for r in receptacles}
        movable = [o for o in catalog.objects
                   if o.id not in done and o.receptacle in reachable_ids]
        person = observation.person_xy
        options: list[TaskOption] = []
        for ii, intent in enumerate(intents):
            for k, slot in enumerate(self.templates(intent, observation, catalog)):
                targets = [r for r in receptacles if r.kind in slot.receptacle_kinds
                           and catalog.in_rooms(r, slot.rooms)]
                objs = [o for o in movable if o.matches(slot.objects)]
                if not targets or not objs:
                    continue
                if type1:
                    pairs = [(o, r) for r in targets for o in objs if o.receptacle != r.id]
                    for o, r in pairs:
                        task = Task(kind="pick_place", text=pick_place_text(o, r),
                                    object_id=o.id, object_kind=o.kind,
                                    object_category=o.category, receptacle=r.id,
                                    source=o.receptacle)
                        options.append(TaskOption(task, ii, k, len(pairs), slot.weight))
                else:
                    # the activity happens at the slot's place nearest the person
                    place = min(targets, key=lambda r: math.dist((r.center[0], r.center[1]),
                                                                 person))
                    motion = slot.motion or observation.activity
                    for o in objs:
                        task = Task(kind="activity", text=activity_text(o, motion, place),
                                    object_id=o.id, object_kind=o.kind,
                                    object_category=o.category, receptacle=place.id,
                                    source=o.receptacle, motion=motion)
                        options.append(TaskOption(task, ii, k, len(objs), slot.weight))
        return options

    def observed_slot(self, intent: Intent, observation: Observation,
                      catalog: SceneCatalog) -> int | None:
        """The slot of ``intent`` the observed first task fills (match >= 0.5), or None."""
        m, k = template_match(observation, catalog, self.templates(intent, observation, catalog))
        return k if m >= 0.5 else None

    def agnostic_weights(self, pool: tuple[Intent, ...], observation: Observation,
                         catalog: SceneCatalog) -> tuple[float, ...]:
        """Intention-agnostic grounding weights: how well each intent's templates fit
        the observed first task (no intent is inferred, scored or kept)."""
        out = []
        for intent in pool:
            m = template_match(observation, catalog,
                               self.templates(intent, observation, catalog))[0]
            out.append(m ** 4)
        return tuple(out)

    def pool(self, intents: tuple[Intent, ...], observation: Observation,
             catalog: SceneCatalog, inputs: TaskInputs
             ) -> tuple[tuple[Intent, ...], TaskInputs]:
        """The intents whose slots are grounded, and their weights.

        With final intents: those. Intention-agnostic (none): every vocabulary
        intent whose templates fit the observation about as well as the best
        fit (within a factor 2 of the best weight), weighted by that fit.
        """
        if intents:
            return intents, inputs
        pool = tuple(v.as_intent()
                     for v in self.vocabulary.for_collaboration(observation.collaboration))
        weights = self.agnostic_weights(pool, observation, catalog)
        best = max(weights, default=0.0)
        keep = [k for k, w in enumerate(weights) if w > 0 and w >= 0.5 * best] or \
            list(range(len(pool)))
        return (tuple(pool[k] for k in keep),
                TaskInputs(tuple(weights[k] for k in keep), inputs.history_object_votes))

    # --- features and prior ------------------------------------------------------

    def features(self, options: list[TaskOption], intents: tuple[Intent, ...], ctx: Context,
                 observation: Observation, catalog: SceneCatalog, inputs: TaskInputs,
                 agnostic: bool = False) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(prior logits, prior probabilities, rows) for the options in order.

        ``agnostic``: no intent stage; the context embedding stands in for the
        intent in the similarity features (the slots still come from ``intents``).
        """
        n = len(options)
        if n == 0:
            return np.zeros(0), np.zeros(0), np.zeros((0, TASK_ROW_DIM), dtype=np.float32)
        if intents and not agnostic:
            intent_embs = np.stack([self.encoder.text_embedding(i) for i in intents])
        else:  # intention-agnostic: the context stands in for the intent
            intent_embs = np.tile(ctx.embedding, (max(len(intents), 1), 1))
        observed = [self.observed_slot(i, observation, catalog) for i in intents] or [None]
        task_embs = task_embeddings([opt.task for opt in options], catalog)
        person = observation.person_xy
        seen_place = observation.moved_to or observation.interacted
        seen_rec = catalog.receptacle(seen_place) if seen_place else None
        seen_obj_id = observation.moved_object or observation.held_object
        seen_cat = catalog.object(seen_obj_id).category if seen_obj_id else None
        struct = np.zeros((n, len(TASK_STRUCT)))
        for j, opt in enumerate(options):
            t = opt.task
            ii = min(opt.intent_index, len(intent_embs) - 1)
            ie = intent_embs[ii]
            target = catalog.receptacle(t.receptacle)
            obj_xy = _xy(catalog, t.source) if t.source else None
            d = math.dist(obj_xy, person) if obj_xy else 10.0
            obs_k = observed[ii] if ii < len(observed) else None
            struct[j, 0] = float(task_embs[j] @ ie)
            struct[j, 1] = float(task_embs[j] @ ctx.embedding)
            struct[j, 2] = float(obs_k is not None and opt.slot_index == obs_k)
            struct[j, 3] = opt.slot_weight
            if t.kind == "pick_place":
                struct[j, 4] = float(seen_rec is not None and target.room == seen_rec.room)
                struct[j, 5] = float(seen_rec is not None and target.id == seen_rec.id)
            else:
                struct[j, 4] = float(target.room == observation.person_room)
                struct[j, 5] = float(seen_rec is not None and target.id == seen_rec.id)
            struct[j, 6] = math.exp(-d / 3.0)
            src_room = catalog.receptacle(t.source).room if t.source else ""
            struct[j, 7] = float(src_room == observation.person_room)
            struct[j, 8] = 1.0 / max(opt.slot_options, 1)
            struct[j, 9] = inputs.intent_weights[ii] if ii < len(inputs.intent_weights) else 1.0
            struct[j, 10] = inputs.history_object_votes.get(t.object_id, 0.0)
            struct[j, 11] = float(seen_cat is not None and t.object_category == seen_cat)
        prob = self.prior(options, struct, observed, inputs.intent_weights,
                          self.expected_remaining(observation))
        logits = prob.copy()
        order = np.argsort(-prob, kind="stable")
        rank = np.empty(n)
        rank[order] = np.arange(n) / max(n - 1, 1)
        struct[:, 12] = prob
        struct[:, 13] = rank
        rows = np.concatenate(
            [task_embs, struct, np.tile(ctx.time_features, (n, 1))], axis=1).astype(np.float32)
        check_finite(rows, "task features")
        return logits, prob, rows

    def prior(self, options: list[TaskOption], struct: np.ndarray, observed: list[int | None],
              intent_weights: tuple[float, ...], expected: int) -> np.ndarray:
        """P(option is one of the remaining tasks) from the robot's slots.

        For intent i (weight w_i, normalised over the final intents), the
        remaining tasks come from its groundable slots other than the observed
        one: slot k gets ``min(1, expected * b_k / sum b)`` of them, b the slot
        weights (learned slots count more than generic-prior ones); the
        observed slot a floor of 0.05. No order of the tasks is assumed. Within
        a slot, options share the slot's probability by a softmax of their
        context similarity, history vote and placement cues.
        """
        temperature = self.config.task_prior_temperature
        n = len(options)
        prob = np.zeros(n)
        w = np.array([max(x, 0.0) for x in intent_weights] or [1.0])
        w = w / w.sum() if w.sum() > 0 else np.full(len(w), 1.0 / len(w))
        within = (struct[:, 1] + 0.3 * struct[:, 10] + 0.05 * struct[:, 4]
                  + 0.05 * struct[:, 5] + 0.05 * struct[:, 6] + 0.05 * struct[:, 11])
        groups: dict[tuple[int, int], list[int]] = {}
        for j, opt in enumerate(options):
            if opt.slot_index >= 0:
                groups.setdefault((opt.intent_index, opt.slot_index), []).append(j)
        belief: dict[int, float] = {}
        for (ii, k), members in groups.items():
            obs_k = observed[ii] if ii < len(observed) else None
            if k != obs_k:
                belief[ii] = belief.get(ii, 0.0) + options[members[0]].slot_weight
        for (ii, k), members in groups.items():
            obs_k = observed[ii] if ii < len(observed) else None
            if k == obs_k:
                p_slot = 0.05
            else:
                b = options[members[0]].slot_weight
                p_slot = min(1.0, expected * b / max(belief.get(ii, 0.0), 1e-9))
            idx = np.array(members)
            p_within = softmax(within[idx], temperature)
            wi = w[ii] if ii < len(w) else w[-1]
            prob[idx] = wi * p_slot * p_within
        return np.clip(prob, 0.0, 1.0)

    # --- the head ------------------------------------------------------------------

    def warm(self, catalog: SceneCatalog) -> None:
        """Encode every object and place phrase of a scene once (learned slots ground new
        pairs over the days; their phrases are then cached, not encoded at decision time)."""
        key = (catalog.name, len(catalog.objects), len(catalog.receptacles))
        if key in self._warmed:
            return
        self._warmed.add(key)
        embed([f"move the {o.name}" for o in catalog.objects]
              + [f"bring the {o.name}" for o in catalog.objects]
              + [f"put it on the {r.name}" for r in catalog.receptacles])

    def propose(self, intents: tuple[Intent, ...], ctx: Context, observation: Observation,
                catalog: SceneCatalog, inputs: TaskInputs) -> CandidateSet:
        """Top-N_T remaining-task candidates for the final intents (all intents if none)."""
        self.warm(catalog)
        agnostic = not intents
        pool, inputs = self.pool(intents, observation, catalog, inputs)
        options = self.ground(pool, observation, catalog)
        _, prob, rows = self.features(options, pool, ctx, observation, catalog, inputs,
                                      agnostic=agnostic)
        # the same predicate from several intents or slots: probabilities add up
        total: dict[tuple[str, str], float] = {}
        first: dict[tuple[str, str], int] = {}
        for j, opt in enumerate(options):
            key = _task_key(opt.task)
            total[key] = total.get(key, 0.0) + float(prob[j])
            if key not in first or prob[j] > prob[first[key]]:
                first[key] = j
        ranked = sorted(first, key=lambda key: (-total[key], first[key]))
        ranked = ranked[:self.config.n_task_candidates]
        chosen = [first[key] for key in ranked]
        summed = np.array([min(1.0, total[key]) for key in ranked])
        rows = rows[chosen] if chosen else np.zeros((0, TASK_ROW_DIM), dtype=np.float32)
        rows[:, TASK_PRIOR_COLUMN] = summed
        return CandidateSet(
            stage="task",
            items=tuple(options[j].task for j in chosen),
            prior=summed if chosen else np.zeros(0),
            rows=rows,
            info={"groundings": len(options)},
        )

    def score(self, cset: CandidateSet) -> np.ndarray:
        return self.scorer.mix(cset.prior, cset.rows) if len(cset) else np.zeros(0)

    def filter(self, scores: np.ndarray, observation: Observation | None = None,
               items: tuple[Task, ...] | None = None, threshold: float | None = None
               ) -> np.ndarray:
        """Kept mask: score >= threshold, at most the expected remaining tasks; with
        ``items``, candidates that repeat a kept one's object kind or category are
        discounted by the learned repeat factors (:func:`diverse_kept`)."""
        max_kept = self.config.max_kept_tasks
        thr = self.config.task_keep_threshold if threshold is None else threshold
        if observation is not None:
            max_kept = min(max_kept, max(self.expected_remaining(observation), 1))
        if items is None or observation is None:
            return filter_kept(scores, thr, max_kept)
        same_kind, same_cat = self.knowledge.repeat_factors(
            observation.collaboration, self.expected_remaining(observation))
        return diverse_kept(scores, items, thr, max_kept, same_kind, same_cat)

    def __call__(self, intents: tuple[Intent, ...], ctx: Context, observation: Observation,
                 catalog: SceneCatalog, inputs: TaskInputs
                 ) -> tuple[CandidateSet, tuple[Scored, ...]]:
        """Head_task(C): candidates, and the Scored tuple with kept flags."""
        cset = self.propose(intents, ctx, observation, catalog, inputs)
        scores = self.score(cset)
        return cset, to_scored(cset.items, scores, self.filter(scores, observation, cset.items))

    def rows_for(self, tasks: tuple[Task, ...], intents: tuple[Intent, ...], ctx: Context,
                 observation: Observation, catalog: SceneCatalog,
                 inputs: TaskInputs) -> np.ndarray:
        """Rows for given tasks (e.g. answered ones), computed within the grounded pool."""
        pool, inputs = self.pool(intents, observation, catalog, inputs)
        options = self.ground(pool, observation, catalog)
        keys = {_task_key(o.task) for o in options}
        extra = []
        for t in tasks:
            if _task_key(t) not in keys and t.receptacle and t.object_id:
                try:
                    catalog.receptacle(t.receptacle)
                    if t.source:
                        catalog.receptacle(t.source)
                except KeyError:
                    continue
                extra.append(TaskOption(t, 0, -1, 1))
        options = options + extra
        _, _, rows = self.features(options, pool, ctx, observation, catalog, inputs,
                                   agnostic=not intents)
        index: dict[tuple[str, str], int] = {}
        for j, o in enumerate(options):
            index.setdefault(_task_key(o.task), j)
        out = [rows[index[_task_key(t)]] for t in tasks if _task_key(t) in index]
        return np.stack(out) if out else np.zeros((0, TASK_ROW_DIM), dtype=np.float32)

    def add_examples(self, rows: np.ndarray, labels: np.ndarray) -> None:
        self.scorer.add(rows, labels)

    def train(self, round_index: int) -> dict[str, float]:
        return self.scorer.train(round_index)
