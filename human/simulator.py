"""The simulated person: hourly needs, answers to questions, the performed task.

Deterministic and LLM-free. At each hourly step the intent is drawn from

    logit(c) = base(c, hour, profile)             hour window, traits, hobbies, meals,
                                                  work hours, tidiness, wake hour, dislikes
             + day_noise(c)                       per-day Gaussian (days vary)
             + w_next * sum_j decay_j [c in next(j)]  intents that follow retrieved ones
             - w_repeat * relu(best_j score - thr) / (1 - thr)  near-repeats of retrieved ones
             - w_planned [c is in the routine skeleton at a later hour]

over the intents allowed at that hour, not yet done today and groundable in
the scene; "retrieved" items are the top-13 earlier intents of the day for
candidate c (cosine x 0.95^(hours back - 1), :mod:`human.memory`). With
probability ``routine_strength`` an hour instead follows the person's routine
skeleton (their modal day: profile anchors plus the greedy best intent per
hour), when that intent is still available. The chosen intent is grounded in
the scene (:mod:`human.grounding`); the day's retrieved tasks make the person
avoid re-using objects they just handled.

``memory=False`` drops the retrieval terms (the person still never repeats an
intent within a day). Routine strengths (0.81..0.97 in models/people/) are
tuned so that benchmarks/human_validity.py lands near the paper's validation
figures (intent predictability from earlier intents ~0.79).

Every random draw comes from ``numpy.random.default_rng([seed, person, day, hour])``
(and ``[seed, person, day, 1000]`` for the day's noise and routine draws): the
same seed and the same scene states give the same days, bit for bit, and a
re-generated hour gives the same need.
"""

from __future__ import annotations

import zlib
from dataclasses import asdict, dataclass, field
from functools import lru_cache

import numpy as np

from human.grounding import (
    GroundingPrefs,
    SceneIndex,
    ground,
    is_feasible,
    memory_text,
    scene_memory_texts,
)
from human.memory import Memory, MemoryConfig
from human.profiles import Profile
from human.vocabulary import TRAITS, IntentSpec, Vocabulary, load_vocabulary
from pact_drake.embedding import embed
from pact_drake.world import (
    Answer,
    CollaborationType,
    Intent,
    Need,
    Question,
    SceneCatalog,
    Stage,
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

    w_trait: float = 1.0  # per unit affinity x (trait - 3) / 2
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
    substitute_prob: float = 0.1  # a slot admits same-category substitutes (day-to-day variety)
    memory: MemoryConfig = field(default_factory=MemoryConfig)


def _person_key(profile_id: str) -> int:
    return zlib.crc32(profile_id.encode())


@lru_cache(maxsize=4)
def _intent_vectors(texts: tuple[str, ...]) -> np.ndarray:
    return embed(list(texts))


def base_logit(spec: IntentSpec, hour: int, profile: Profile, cfg: HumanConfig) -> float:
    """Profile- and hour-conditioned preference for an intent (no day noise)."""
    if not spec.allowed_at(hour):
        return -np.inf
    s = cfg.w_trait * sum(w * (profile.traits[t] - 3.0) / 2.0 for t, w in spec.traits.items())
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
                score = base_logit(spec, hour, profile, cfg)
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
    ) -> None:
        self.profile = profile
        self.seed = int(seed) % 2**64  # SeedSequence entries must be non-negative
        self.use_memory = memory
        self.config = config or HumanConfig()
        self.vocab = vocabulary or load_vocabulary()
        self.memory = Memory(self.config.memory)
        self.needs: dict[tuple[int, int], Need] = {}
        self.skeleton = routine_skeleton(profile, self.vocab, self.config)
        self._ids = self.vocab.ids
        self._index = {i: k for k, i in enumerate(self._ids)}
        self._vectors = _intent_vectors(tuple(s.text for s in self.vocab.intents))
        self._base = {
            h: np.array([base_logit(s, h, profile, self.config) for s in self.vocab.intents])
            for h in HOURS
        }
        self._embedded_scenes: set[str] = set()
        self._prefs = GroundingPrefs(
            profile.preferred_objects,
            profile.preferred_places,
            substitute_prob=self.config.substitute_prob,
        )

    # ------------------------------------------------------------------ rng
    def _rng(self, *parts: int) -> np.random.Generator:
        return np.random.default_rng([self.seed, _person_key(self.profile.id), *parts])

    def _day_draws(self, day: int) -> tuple[np.ndarray, np.ndarray]:
        rng = self._rng(day, 1000)
        noise = rng.normal(0.0, self.config.day_noise, size=len(self._ids))
        follow = rng.random(len(HOURS)) < self.profile.routine_strength
        return noise, follow

    # ---------------------------------------------------------------- needs
    def intent_logits(self, day: int, hour: int) -> np.ndarray:
        """Logits over the vocabulary at (day, hour) given today's memory."""
        cfg = self.config
        base = self._base.get(hour)
        if base is None:
            base = np.array([base_logit(s, hour, self.profile, cfg) for s in self.vocab.intents])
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

    def done_today(self, day: int, hour: int) -> set[str]:
        return {n.intent.id for (d, h), n in self.needs.items() if d == day and h < hour}

    def need_at(
        self, day: int, hour: int, catalog: SceneCatalog, collaboration: CollaborationType
    ) -> Need:
        """The latent need at (day, hour) in ``catalog`` (re-generating an hour is allowed)."""
        collaboration = CollaborationType(collaboration)
        self.memory.forget_from(day, hour)
        for key in [k for k in self.needs if k[0] == day and k[1] >= hour]:
            del self.needs[key]
        if catalog.name not in self._embedded_scenes:  # one batch per scene
            embed(scene_memory_texts(catalog))
            self._embedded_scenes.add(catalog.name)
        index = SceneIndex(catalog)
        rng = self._rng(day, hour)
        done = self.done_today(day, hour)
        _, follow = self._day_draws(day)
        logits = self.intent_logits(day, hour)
        planned = {self.skeleton[h] for h in HOURS if h > hour}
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
        routine = self.skeleton.get(hour)
        slot = HOURS.index(hour) if hour in HOURS else None
        first_choice: int | None = None
        if routine is not None and slot is not None and follow[slot]:
            k = self._index[routine]
            if available[k]:
                first_choice = k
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
            tasks = ground(spec, collaboration, index, rng, self._prefs, avoid)
            if tasks is not None:
                need = Need(Intent(spec.id, spec.text), tasks, collaboration)
                self._remember(day, hour, need)
                return need
            available[k] = False
        raise GroundingFailure(
            f"scene '{catalog.name}': no intent of the vocabulary can be grounded for "
            f"{collaboration.name} at day {day} hour {hour}"
        )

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
        """Truthful answer: the intent, or the remaining required tasks / objects."""
        if question.stage == Stage.INTENT:
            return Answer(
                stage=Stage.INTENT, text=f"I want to {need.intent.text}.", intent=need.intent
            )
        if question.stage != Stage.TASK:
            raise ValueError(f"unknown question stage '{question.stage}'")
        remaining = need.tasks[1:]
        if need.collaboration == CollaborationType.PICK_PLACE:
            parts = [t.text for t in remaining]
            text = "Please " + "; then ".join(parts) + "."
        else:
            names = [t.object_kind.replace("_", " ") for t in remaining]
            text = "Could you bring me the " + ", the ".join(names) + "?"
        return Answer(stage=Stage.TASK, text=text, intent=None, tasks=remaining)

    # --------------------------------------------------------- checkpoint
    def state_dict(self) -> dict:
        return {
            "profile": self.profile.id,
            "seed": self.seed,
            "memory_enabled": self.use_memory,
            "config": asdict(self.config),
            "memory": self.memory.state_dict(),
            "needs": [[d, h, to_jsonable(n)] for (d, h), n in sorted(self.needs.items())],
        }

    def load_state_dict(self, state: dict) -> None:
        if state["profile"] != self.profile.id or state["seed"] != self.seed:
            raise ValueError(
                f"state is for {state['profile']} seed {state['seed']}, "
                f"not {self.profile.id} seed {self.seed}"
            )
        self.use_memory = bool(state["memory_enabled"])
        self.memory.load_state_dict(state["memory"])
        self.needs = {(int(d), int(h)): from_jsonable(n) for d, h, n in state["needs"]}


def traits_vector(profile: Profile) -> np.ndarray:
    return np.array([profile.traits[t] for t in TRAITS])
