"""The simulated person: hourly needs, answers to questions, the performed task.

Deterministic and LLM-free. At each hourly step the intent is drawn from

    logit(c) = base(c, hour, profile)             hour window, traits, hobbies, meals,
                                                  work hours, tidiness, wake hour, dislikes
             + day_noise(c)                       per-day Gaussian (days vary)
             + w_next * sum_j decay_j [c in next(j)]  intents that follow retrieved ones
             - w_repeat * relu(best_j score - thr) / (1 - thr)  near-repeats of retrieved ones
             - w_planned [c is in today's plan at a later hour]

over the intents allowed at that hour, not yet done today and groundable in
the scene; "retrieved" items are the top-13 earlier intents of the day for
candidate c (cosine x 0.95^(hours back - 1), :mod:`human.memory`). The trait
term is ``w_trait * sum_t affinity(c, t) * trait_drive(t)`` (see
:func:`trait_drive`). An hour follows today's *plan* (:mod:`human.routine`: the
weekday or weekend skeleton, the person's modal day of profile anchors plus the
greedy best intent per hour, varied by slides of +-1 h, swaps, skips and a
one-off intent) with probability ``1 - off_routine * (1 - routine_strength)``
when the planned intent is still available; free plan slots and off-routine
hours draw from the logits. The chosen intent is grounded in the scene
(:mod:`human.grounding`); the day's retrieved tasks make the person avoid
re-using objects they just handled.

``memory=False`` drops the retrieval terms (the person still never repeats an
intent within a day). ``w_trait``, ``trait_contrast`` and ``trait_partial`` are
calibrated against the paper's trait-coherence figures by
scripts/calibrate_person.py (with the profiles' trait population,
scripts/person_traits.py); ``off_routine`` and the routine variation
(:class:`human.routine.RoutineConfig`) keep the paper's temporal predictability
(~0.79) while days differ, and ``substitute_prob`` (same-category objects a slot
admits) sets person identification from the task objects (paper 0.83), calibrated
in step 5 of scripts/calibrate_person.py (benchmarks/human_validity.py;
docs/person_calibration.md). ``object_preference`` weighs the profile's
preferred objects and places in grounding. ``habit_strength`` is the chance that
a step's need is done the person's usual way for its intent
(:mod:`human.habits`: the same slots, substitutes and objects each habitual
time, where the scene still offers them); the other steps are drawn afresh.

Answers (:meth:`SimulatedHuman.answer`) follow the paper's model by default, or
:mod:`human.answers`' conversational model with patience (``answers=``).

Every random draw comes from ``numpy.random.default_rng([seed, person, day, hour])``
(``[seed, person, day, 1000]`` for the day's noise and routine-following draws,
``[.., 1001]`` for its plan, ``[.., day, hour, 2000]`` for whether the step is
habitual; the usual way hashes its own keys, :mod:`human.habits`): the same seed
and the same scene states give the same days, bit for bit, and a re-generated
hour gives the same need.
"""

from __future__ import annotations

import zlib
from dataclasses import asdict, dataclass, field
from functools import lru_cache

import numpy as np
from pact_drake.human.answers import (
    ANSWER_MODELS,
    PatienceConfig,
    conversational_answer,
    mood,
    paper_answer,
    patience_limit,
)
from pact_drake.human.grounding import (
    GroundingPrefs,
    SceneIndex,
    ground,
    is_feasible,
    memory_text,
    scene_memory_texts,
)
from pact_drake.human.habits import UsualWay
from pact_drake.human.memory import Memory, MemoryConfig
from pact_drake.human.profiles import Profile
from pact_drake.human.routine import (
    FREE_SOURCES,
    ONE_OFF,
    RoutineConfig,
    Slot,
    day_plan,
    is_weekend,
    weekend_profile,
)
from pact_drake.human.vocabulary import TRAITS, IntentSpec, Vocabulary, load_vocabulary

from pact_drake.embedding import embed
from pact_drake.serial_memo import SerialMemo
from pact_drake.world import (
    Answer,
    CollaborationType,
    Intent,
    Need,
    Question,
    SceneCatalog,
    Task,
    from_jsonable,
    to_jsonable,
)

HOURS: tuple[int, ...] = tuple(range(9, 21))  # 12 hourly steps, 9 am .. 8 pm


class GroundingFailure(RuntimeError):
    """No intent of the vocabulary can be grounded in the scene at this hour."""


@dataclass(frozen=True)
class HumanConfig:
    """Weights of the intent model (see the module docstring)."""

    w_trait: float = 8.0  # per unit affinity x trait drive (see trait_drive)
    off_routine: float = 0.1  # scales each profile's off-routine chance, 1 - routine_strength
    trait_contrast: float = 6.0  # how much a trait is judged against the person's other traits
    trait_partial: float = 1.5  # 0: raw affinities; 1: affinities net of the other traits'
    w_hobby: float = 1.2  # an intent tag among the hobbies
    w_meal: float = 3.0  # meal intent at the meal hour, decaying e^-|dh|
    w_work: float = 1.5  # work intents inside work hours (penalty outside)
    w_tidy: float = 1.5  # chores x (2 tidiness - 1)
    w_morning: float = 1.0  # morning intents within 2 h of waking
    w_asleep: float = 2.5  # rest intents before the wake hour
    w_dislike: float = 3.0
    w_planned: float = 2.0  # off-routine hours avoid what the routine plans for later
    w_next: float = 1.5
    w_repeat: float = 3.0
    repeat_threshold: float = 0.55
    day_noise: float = 0.6  # std of the per-day intent noise
    temperature: float = 1.0
    object_avoid: float = 0.8  # avoid weight for objects in retrieved tasks
    substitute_prob: float = 0.3  # a slot admits same-category substitutes (calibration step 5)
    object_preference: float = 0.25  # weight of the profile's preferred objects and places
    habit_strength: float = 0.0  # chance a need is grounded the person's usual way (habits)
    memory: MemoryConfig = field(default_factory=MemoryConfig)
    routine: RoutineConfig = field(default_factory=RoutineConfig)


def _person_key(profile_id: str) -> int:
    return zlib.crc32(profile_id.encode())


@lru_cache(maxsize=4)
def _intent_vectors(texts: tuple[str, ...]) -> np.ndarray:
    return embed(list(texts))


def trait_drive(profile: Profile, trait: str, contrast: float) -> float:
    """How strongly a trait pushes behaviour: (trait - 3) / 2, less ``contrast`` times
    the same for the mean of the person's other four traits (what stands out drives)."""
    others = [profile.traits[t] for t in TRAITS if t != trait]
    return (profile.traits[trait] - 3.0) / 2.0 - contrast * (float(np.mean(others)) - 3.0) / 2.0


def effective_affinities(vocab: Vocabulary, partial: float) -> dict[str, dict[str, float]]:
    """Per intent, the trait affinities the choice weighs: A (raw) blended with A C^-1 D.

    C is the covariance of the vocabulary's affinities across intents and D its
    diagonal: A C^-1 D keeps each trait's own share of an intent's affinity and
    removes what it shares with the other traits (extroverted and agreeable
    intents overlap, for one), so that a trait drives the behaviour measured on
    its own affinity and not on the traits it co-occurs with. ``partial`` blends
    (0: raw A, 1: fully partialled).
    """
    a = np.array([[s.traits.get(t, 0.0) for t in TRAITS] for s in vocab.intents])
    cov = np.cov(a.T)
    mix = (1.0 - partial) * np.eye(len(TRAITS)) + partial * np.linalg.solve(
        cov, np.diag(np.diag(cov))
    )
    eff = a @ mix
    return {
        s.id: dict(zip(TRAITS, map(float, eff[k]), strict=True))
        for k, s in enumerate(vocab.intents)
    }


def base_logit(
    spec: IntentSpec,
    hour: int,
    profile: Profile,
    cfg: HumanConfig,
    affinity: dict[str, float] | None = None,
) -> float:
    """Profile- and hour-conditioned preference for an intent (no day noise).

    ``affinity``: the trait affinities to weigh (:func:`effective_affinities`);
    default the intent's own.
    """
    if not spec.allowed_at(hour):
        return -np.inf
    affinity = spec.traits if affinity is None else affinity
    s = cfg.w_trait * sum(
        w * trait_drive(profile, t, cfg.trait_contrast) for t, w in affinity.items()
    )
    if set(spec.tags) & set(profile.hobbies):
        s += cfg.w_hobby
    if spec.meal in profile.meal_hours:
        s += cfg.w_meal * float(np.exp(-abs(hour - profile.meal_hours[spec.meal])))
        if abs(hour - profile.meal_hours[spec.meal]) > 2:
            s -= cfg.w_meal
    if spec.group == "work" and "study" not in spec.tags:
        if profile.work_hours and profile.work_hours[0] <= hour <= profile.work_hours[1]:
            s += cfg.w_work
        else:
            s -= cfg.w_work
    if spec.group == "chores":
        s += cfg.w_tidy * (2.0 * profile.tidiness - 1.0)
    if "morning" in spec.tags and hour <= profile.wake_hour + 2:
        s += cfg.w_morning
    if hour < profile.wake_hour and spec.group == "rest":
        s += cfg.w_asleep
    if spec.id in profile.disliked:
        s -= cfg.w_dislike
    return float(s)


def routine_skeleton(profile: Profile, vocab: Vocabulary, cfg: HumanConfig) -> dict[int, str]:
    """The person's modal day: anchors, else the best not-yet-used intent per hour."""
    used: set[str] = set(profile.anchors.values())
    eff = effective_affinities(vocab, cfg.trait_partial)
    skeleton: dict[int, str] = {}
    prev: str | None = None
    for hour in HOURS:
        if hour in profile.anchors:
            choice = profile.anchors[hour]
        else:
            best, choice = -np.inf, None
            for spec in vocab.intents:
                if spec.id in used:
                    continue
                score = base_logit(spec, hour, profile, cfg, eff[spec.id])
                if prev is not None and spec.id in vocab.get(prev).next:
                    score += cfg.w_next
                if score > best:
                    best, choice = score, spec.id
            assert choice is not None
            used.add(choice)
        skeleton[hour] = choice
        prev = choice
    return skeleton


class SimulatedHuman:
    """One profile-conditioned person with routines, memory and answers."""

    def __init__(
        self,
        profile: Profile,
        seed: int,
        *,
        memory: bool = True,
        config: HumanConfig | None = None,
        vocabulary: Vocabulary | None = None,
        answers: str = "paper",
        patience: PatienceConfig | None = None,
    ) -> None:
        if answers not in ANSWER_MODELS:
            raise ValueError(f"answers must be one of {ANSWER_MODELS}, got {answers!r}")
        self.answers = answers
        self.patience = patience or PatienceConfig()
        self.asked: list[tuple[int, int]] = []  # (day, hour) of every question answered
        self._now: tuple[int, int] | None = None
        self.profile = profile
        self.seed = int(seed) % 2**64  # SeedSequence entries must be non-negative
        self.use_memory = memory
        self.config = config or HumanConfig()
        self.vocab = vocabulary or load_vocabulary()
        self.memory = Memory(self.config.memory)
        self.needs: dict[tuple[int, int], Need] = {}
        self._needs_json = SerialMemo()  # each need's checkpoint form, made once
        routine = self.config.routine
        self._day_profiles = {False: profile, True: weekend_profile(profile, self.vocab)}
        if not routine.weekend:
            self._day_profiles[True] = profile
        self.skeletons = {
            w: routine_skeleton(p, self.vocab, self.config) for w, p in self._day_profiles.items()
        }
        self.skeleton = self.skeletons[False]  # the weekday skeleton
        self._routine_intents = set(self.skeletons[False].values()) | set(
            self.skeletons[True].values()
        )
        self._plans: dict[int, dict[int, Slot]] = {}
        self._ids = self.vocab.ids
        self._index = {i: k for k, i in enumerate(self._ids)}
        self._vectors = _intent_vectors(tuple(s.text for s in self.vocab.intents))
        self._eff = effective_affinities(self.vocab, self.config.trait_partial)
        self._base = {
            (w, h): self._base_row(h, p) for w, p in self._day_profiles.items() for h in HOURS
        }
        self._embedded_scenes: set[str] = set()
        self._prefs = GroundingPrefs(
            profile.preferred_objects,
            profile.preferred_places,
            preference_weight=self.config.object_preference,
            substitute_prob=self.config.substitute_prob,
        )

    def _base_row(self, hour: int, profile: Profile) -> np.ndarray:
        return np.array(
            [base_logit(s, hour, profile, self.config, self._eff[s.id]) for s in self.vocab.intents]
        )

    # ------------------------------------------------------------------ rng
    def _rng(self, *parts: int) -> np.random.Generator:
        return np.random.default_rng([self.seed, _person_key(self.profile.id), *parts])

    def _day_draws(self, day: int) -> tuple[np.ndarray, np.ndarray]:
        rng = self._rng(day, 1000)
        noise = rng.normal(0.0, self.config.day_noise, size=len(self._ids))
        off = min(1.0, self.config.off_routine * (1.0 - self.profile.routine_strength))
        follow = rng.random(len(HOURS)) < 1.0 - off
        return noise, follow

    def plan(self, day: int) -> dict[int, Slot]:
        """The day's plan: its skeleton (weekday or weekend) with the day's variations."""
        if day not in self._plans:
            weekend = self.config.routine.weekend and is_weekend(day)
            self._plans[day] = day_plan(
                self.skeletons[weekend], HOURS, self.config.routine, self._rng(day, 1001)
            )
        return self._plans[day]

    def _weekend(self, day: int) -> bool:
        return self.config.routine.weekend and is_weekend(day)

    # ---------------------------------------------------------------- needs
    def intent_logits(self, day: int, hour: int) -> np.ndarray:
        """Logits over the vocabulary at (day, hour) given today's memory."""
        cfg = self.config
        weekend = self._weekend(day)
        base = self._base.get((weekend, hour))
        if base is None:
            base = self._base_row(hour, self._day_profiles[weekend])
        noise, _ = self._day_draws(day)
        logits = base + noise
        if self.use_memory:
            items, scores, decays = self.memory.score_matrix(self._vectors, day, hour, "intent")
            if items:
                k = self.memory.top_k("intent")
                top = np.argsort(-scores, axis=1, kind="stable")[:, :k]
                best = np.take_along_axis(scores, top[:, :1], axis=1)[:, 0]
                logits = logits - cfg.w_repeat * np.clip(
                    (best - cfg.repeat_threshold) / (1.0 - cfg.repeat_threshold), 0.0, None
                )
                follows = np.zeros((len(items), len(self._ids)))
                for j, item in enumerate(items):
                    for nxt in self.vocab.get(item.key).next:
                        follows[j, self._index[nxt]] = 1.0
                # boost c by the decay of every retrieved item (top-k for c) it follows
                mask = np.zeros_like(scores)
                np.put_along_axis(mask, top, 1.0, axis=1)
                logits = logits + cfg.w_next * np.einsum("cj,j,jc->c", mask, decays, follows)
        return logits

    def _set_clock(self, day: int, hour: int) -> None:
        """The hour answers count questions at; questions from it on are forgotten."""
        self.asked = [(d, h) for d, h in self.asked if not (d == day and h >= hour)]
        self._now = (day, hour)

    def done_today(self, day: int, hour: int) -> set[str]:
        return {n.intent.id for (d, h), n in self.needs.items() if d == day and h < hour}

    def need_at(
        self, day: int, hour: int, catalog: SceneCatalog, collaboration: CollaborationType
    ) -> Need:
        """The latent need at (day, hour) in ``catalog`` (re-generating an hour is allowed)."""
        collaboration = CollaborationType(collaboration)
        self.memory.forget_from(day, hour)
        self._set_clock(day, hour)
        for key in [k for k in self.needs if k[0] == day and k[1] >= hour]:
            del self.needs[key]
        if catalog.name not in self._embedded_scenes:  # one batch per scene
            embed(scene_memory_texts(catalog))
            self._embedded_scenes.add(catalog.name)
        index = SceneIndex(catalog)
        rng = self._rng(day, hour)
        usual = self.config.habit_strength > 0 and (
            self._rng(day, hour, 2000).random() < self.config.habit_strength
        )
        done = self.done_today(day, hour)
        _, follow = self._day_draws(day)
        logits = self.intent_logits(day, hour)
        plan = self.plan(day)
        planned = {s.intent for h, s in plan.items() if h > hour and s.intent is not None}
        logits = logits - self.config.w_planned * np.array([i in planned for i in self._ids])
        available = np.array(
            [
                np.isfinite(logits[k])
                and spec.id not in done
                and is_feasible(index, spec, collaboration)
                for k, spec in enumerate(self.vocab.intents)
            ]
        )
        if not available.any():  # relax the hour window, then repeats
            available = np.array(
                [
                    spec.id not in done and is_feasible(index, spec, collaboration)
                    for spec in self.vocab.intents
                ]
            )
            logits = np.where(np.isfinite(logits), logits, -5.0)
        first_choice = self._planned_choice(plan.get(hour), hour, follow, available, rng)
        while available.any():
            if first_choice is not None:
                k, first_choice = first_choice, None
            else:
                z = np.where(available, logits / self.config.temperature, -np.inf)
                p = np.exp(z - z[available].max())
                p /= p.sum()
                k = int(rng.choice(len(p), p=p))
            spec = self.vocab.intents[k]
            avoid = self._avoid(spec, day, hour)
            habit = self._usual_way(spec, collaboration) if usual else None
            tasks = ground(spec, collaboration, index, rng, self._prefs, avoid, habit)
            if tasks is not None:
                need = Need(Intent(spec.id, spec.text), tasks, collaboration)
                self._remember(day, hour, need)
                return need
            available[k] = False
        raise GroundingFailure(
            f"scene '{catalog.name}': no intent of the vocabulary can be grounded for "
            f"{collaboration.name} at day {day} hour {hour}"
        )

    def _usual_way(self, spec: IntentSpec, collaboration: CollaborationType) -> UsualWay:
        """The person's usual way of doing ``spec`` (human.habits; kinds carry across scenes)."""
        return UsualWay(self.seed, self.profile.id, spec.id, int(collaboration))

    def _planned_choice(
        self,
        slot: Slot | None,
        hour: int,
        follow: np.ndarray,
        available: np.ndarray,
        rng: np.random.Generator,
    ) -> int | None:
        """The plan's intent for the hour when the person follows it and it is available."""
        if slot is None or slot.source in FREE_SOURCES or not follow[HOURS.index(hour)]:
            return None
        if slot.source == ONE_OFF:  # something the person does not usually do
            pool = [
                k for k, i in enumerate(self._ids)
                if available[k] and i not in self._routine_intents
                and i not in self.profile.disliked
            ]  # fmt: skip
            return int(pool[rng.integers(len(pool))]) if pool else None
        k = self._index[slot.intent]
        return k if available[k] else None

    def _avoid(self, spec: IntentSpec, day: int, hour: int) -> dict[str, float]:
        if not self.use_memory:
            return {}
        avoid: dict[str, float] = {}
        query = self._vectors[self._index[spec.id]]
        for r in self.memory.retrieve(query, day, hour, "task"):
            penalty = float(np.clip(self.config.object_avoid * r.score, 0.0, 1.0))
            avoid[r.item.key] = max(avoid.get(r.item.key, 0.0), penalty)
        return avoid

    def _remember(self, day: int, hour: int, need: Need) -> None:
        self.needs[(day, hour)] = need
        self.memory.add(day, hour, "intent", need.intent.id, need.intent.text)
        for task in need.tasks:
            self.memory.add(day, hour, "task", task.object_id, memory_text(task))

    # -------------------------------------------------------- interactions
    def first_task(self, need: Need) -> Task:
        """The task the person performs (the robot watches it)."""
        return need.tasks[0]

    def answer(self, question: Question, need: Need) -> Answer:
        """The answer under this person's answer model (:mod:`human.answers`).

        ``paper``: the intent, or the remaining required tasks. ``conversational``:
        what the question asks about, shortened or declined past the person's
        patience; questions are counted at the hour of the latest :meth:`need_at`.
        """
        if self.answers == "paper":
            return paper_answer(question, need)
        if self._now is None:
            raise RuntimeError("answer() before need_at(): the person has no current hour")
        day, hour = self._now
        self.asked.append((day, hour))
        span = self.patience.span_hours
        recent = sum(1 for d, h in self.asked if d == day and hour - span < h <= hour)
        how = mood(recent, patience_limit(self.profile, self.patience))
        return conversational_answer(question, need, self.vocab, how)

    # --------------------------------------------------------- checkpoint
    def state_dict(self) -> dict:
        keys = sorted(self.needs)
        return {
            "profile": self.profile.id,
            "seed": self.seed,
            "memory_enabled": self.use_memory,
            "config": asdict(self.config),
            "memory": self.memory.state_dict(),
            "answers": self.answers,
            "asked": [list(a) for a in self.asked],
            "now": list(self._now) if self._now is not None else None,
            "needs": [[d, h, n] for (d, h), n in zip(
                keys, self._needs_json([self.needs[k] for k in keys], to_jsonable), strict=True)],
        }

    def load_state_dict(self, state: dict) -> None:
        if state["profile"] != self.profile.id or state["seed"] != self.seed:
            raise ValueError(
                f"state is for {state['profile']} seed {state['seed']}, "
                f"not {self.profile.id} seed {self.seed}"
            )
        self.use_memory = bool(state["memory_enabled"])
        self.memory.load_state_dict(state["memory"])
        self.asked = [(int(d), int(h)) for d, h in state.get("asked", [])]
        now = state.get("now")
        self._now = (int(now[0]), int(now[1])) if now is not None else None
        self.needs = {(int(d), int(h)): from_jsonable(n) for d, h, n in state["needs"]}


def traits_vector(profile: Profile) -> np.ndarray:
    return np.array([profile.traits[t] for t in TRAITS])
