"""The robot's mind: PACT's Algorithm 1 (proactive ask-or-act), learning, checkpoints.

``Robot.act`` runs one step: x_t from the observation, the scene catalog and
the robot's own history; Head_intent -> pi_ask^intent (budget enforced here)
-> optional question -> Infer_intent; Head_task conditioned on the final
intents -> pi_ask^task -> optional question -> Infer_task; then pi_act
builds the assistance goals. ``Robot.learn`` takes the judge's offline
labels after the step; ``Robot.end_of_day`` retrains the heads on all data
since day 0 and lets the ask policies update.

Feedback timing (``feedback``, the scenario's ``episode.feedback``):
``end_of_day`` (default, the paper's appendix): within a day the history
holds only what the robot observed, inferred, asked and was answered; the
judge's labels of the day's steps are buffered and folded in (history
verdicts, head examples, ask-policy records, in step order) at day end,
before training. ``each_step`` folds them in right after each step
(COOPERA's hourly ground truth). Both give the same training data.

The robot never receives the latent need: ``act`` takes an Observation, a
SceneCatalog, an ``ask`` callback and a Budget. The only exception is the
Oracle baseline's selection (see :mod:`reasoning.baselines`), which is given
a privileged callable by the episode and is documented as the upper bound.
"""

from __future__ import annotations

import math
import pickle
import time
from collections import Counter
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import torch

from pact_drake.world import (
    Answer,
    Assistance,
    Feedback,
    Intent,
    Observation,
    Question,
    SceneCatalog,
    Scored,
    Stage,
    StageRecord,
    Task,
)

from .acting import pi_act
from .ask_policy import AskContext, AskDecision, AskPolicy, Budget, RobotState, question_needed
from .checkpoint import (
    HISTORY_FILE,
    CheckpointError,
    load_checkpoint,
    save_checkpoint,
)
from .config import RobotConfig
from .goal_feasibility import (
    FeasibilityCheck,
    FeasibilityProblem,
    feasibility_question,
    infeasible_goals,
)
from .history import HistoryRecord, HistoryStore
from .infer import infer_intent, infer_task, is_observed_task
from .intent_head import INTENT_ROW_DIM, IntentHead, IntentInputs, history_intent_votes
from .intent_knowledge import IntentKnowledge
from .state import Context, Persona, build_state, encode_context
from .task_head import TASK_ROW_DIM, TaskHead, TaskInputs
from .vocabulary import IntentVocabulary, load_vocabulary

FEEDBACK_TIMINGS = ("end_of_day", "each_step")
PENDING_FILE = "pending_labels.pkl"


@dataclass(frozen=True)
class RobotStep:
    """What the robot did at one step (the episode copies it into the StepRecord).

    ``internals`` holds the robot's own working data for :meth:`Robot.learn`
    (feature rows, ask contexts); it is robot-private and not logged.
    """

    intent_stage: StageRecord
    task_stage: StageRecord
    assistance: Assistance
    state: RobotState
    timings: dict[str, float] = field(default_factory=dict)
    internals: dict[str, Any] = field(default_factory=dict, repr=False, compare=False)


class Selection:
    """How the kept sets are formed: PACT's threshold filter (the default).

    Baselines (:mod:`reasoning.baselines`) override these hooks.
    """

    name = "threshold"
    learns = True  # whether the heads train on the judge's labels

    def intent_kept(self, head: IntentHead, scores: np.ndarray) -> np.ndarray:
        return head.filter(scores)

    def task_kept(self, head: TaskHead, scores: np.ndarray, observation: Observation,
                  items: tuple[Task, ...]) -> np.ndarray:
        return head.filter(scores, observation, items)

    def begin_step(self, state: RobotState, catalog: SceneCatalog) -> None:
        """Called once per step before the hooks below (x_t and the scene)."""

    def intent_override(self, observation: Observation) -> tuple[Scored, ...] | None:
        """Replace the intent head's output entirely (the Oracle does); None = no."""
        return None

    def task_override(self, observation: Observation) -> tuple[Scored, ...] | None:
        return None

    def stage_info(self, stage: str) -> dict[str, Any]:
        """Extra diagnostics for the stage's ``policy_info`` (e.g. backend errors)."""
        return {}


def _question_text(stage: str, kept: tuple[Any, ...]) -> str:
    if stage == Stage.INTENT:
        if not kept:
            return "What are you trying to do right now?"
        guesses = "; or ".join(f"'{i.text}'" for i in kept)
        return f"Are you trying to {guesses}? What is your goal right now?"
    if not kept:
        return "What would you like me to help with next?"
    guesses = "; ".join(t.text for t in kept)
    return f"Should I {guesses}? Which objects and places do you need?"


class Robot:
    """PACT's robot: heads, history, two ask policies, and the Algorithm 1 loop."""

    def __init__(
        self,
        config: RobotConfig,
        intent_policy: AskPolicy,
        task_policy: AskPolicy,
        seed: int,
        *,
        use_history: bool = True,
        use_intent_stage: bool = True,
        use_persona: bool = True,
        selection: Selection | None = None,
        vocabulary: IntentVocabulary | None = None,
        history_path: Path | None = None,
        method: str = "",
        feedback: str = "end_of_day",
    ) -> None:
        if feedback not in FEEDBACK_TIMINGS:
            raise ValueError(f"feedback must be one of {FEEDBACK_TIMINGS}, got {feedback!r}")
        self.feedback = feedback
        self._pending: list[tuple[int, RobotStep, Feedback]] = []  # end_of_day labels
        self._live: dict[str, Any] = {}  # the step in progress (see kept_tasks_for)
        self.config = config
        self.intent_policy = intent_policy
        self.task_policy = task_policy
        self.seed = int(seed)
        self.use_history = use_history
        self.use_intent_stage = use_intent_stage
        self.use_persona = use_persona
        self.selection = selection or Selection()
        self.vocabulary = vocabulary or load_vocabulary()
        self.method = method
        self.knowledge = IntentKnowledge(config)  # what goes with each intent: learned
        self.intent_head = IntentHead(config, self.vocabulary, self.seed, self.knowledge)
        self.task_head = TaskHead(config, self.vocabulary, self.seed, self.intent_head.encoder,
                                  self.knowledge)
        self.history = HistoryStore(decay=config.history_decay,
                                    hours_per_day=config.hours_per_day,
                                    hour_weight=config.history_hour_weight,
                                    hour_sigma=config.history_hour_sigma, path=history_path)
        self.personas: dict[str, Persona] = {}
        self.days_trained = 0
        self.current_catalog: SceneCatalog | None = None  # the scene of the step in progress

    # ------------------------------------------------------------------ act
    def _persona(self, label: str) -> Persona | None:
        if not self.use_persona:
            return None
        return self.personas.get(label)

    def act(
        self,
        observation: Observation,
        catalog: SceneCatalog,
        ask: Callable[[Question], Answer],
        budget: Budget,
        person_label: str = "",
        feasibility: FeasibilityCheck | None = None,
    ) -> RobotStep:
        """One step of Algorithm 1; returns what was inferred, asked and will be done.

        ``feasibility`` (the embodiment's physical check of a goal from the scene catalog):
        before the task stage's ask decision the kept candidates' goals are checked; an
        infeasible one is an uncertainty the policy sees (``AskContext.infeasible``) and the
        robot asks about it when it has budget (the question offers an alternative).
        """
        t0 = time.perf_counter()
        self.current_catalog = catalog
        ctx = encode_context(observation, catalog)
        if self.use_history and len(self.history):
            retrieved = self.history.retrieve(ctx.embedding, observation.day, observation.hour,
                                              self.config.history_top_k)
            object_votes = self.history.object_votes(ctx.embedding, observation.day,
                                                     observation.hour, self.config.history_top_k)
        else:
            retrieved, object_votes = (), {}
        persona = self._persona(person_label)
        state = build_state(observation, retrieved, persona, person_label)
        self.selection.begin_step(state, catalog)
        self._live = {"ctx": ctx, "observation": observation, "catalog": catalog,
                      "object_votes": object_votes}
        intent_inputs = IntentInputs(history_votes=history_intent_votes(state),
                                     persona_freq=persona.frequencies() if persona else {})
        t_state = time.perf_counter()

        # --- m = intent ------------------------------------------------------
        internals: dict[str, Any] = {"ctx": ctx, "catalog": catalog,
                                     "intent_inputs": intent_inputs}
        if self.use_intent_stage:
            override = self.selection.intent_override(observation)
            if override is not None:
                scored, rows = override, None
            else:
                cset = self.intent_head.propose(ctx, observation, catalog, intent_inputs)
                scores = self.intent_head.score(cset)
                kept = self.selection.intent_kept(self.intent_head, scores)
                scored = tuple(Scored(c, float(s), bool(k))
                               for c, s, k in zip(cset.items, scores, kept, strict=True))
                rows = cset.rows
            intent_stage, intent_ctx, intent_dec = self._stage(
                Stage.INTENT, scored, state, budget, ask, self.intent_policy, (),
                lambda a: infer_intent(scored, a))
            internals.update(intent_rows=rows, intent_ctx=intent_ctx, intent_dec=intent_dec)
            final_intents: tuple[Intent, ...] = tuple(intent_stage.final)
        else:
            intent_stage = StageRecord(Stage.INTENT, (), False, False, None, None, None, (),
                                       {"skipped": True})
            final_intents = ()
        t_intent = time.perf_counter()

        # --- m = task ----------------------------------------------------------
        weights = self._intent_weights(intent_stage, final_intents)
        tscored, trows, task_inputs = self._task_candidates(final_intents, weights)
        internals["task_inputs"] = task_inputs
        problems = self._infeasible(observation, catalog, tscored, feasibility)
        task_stage, task_ctx, task_dec = self._stage(
            Stage.TASK, tscored, state, budget, ask, self.task_policy, final_intents,
            lambda a: infer_task(tscored, a, observation), problems)
        internals.update(task_rows=trows, task_ctx=task_ctx, task_dec=task_dec,
                         final_intents=final_intents)
        t_task = time.perf_counter()
        self._live = {}
        assistance = pi_act(observation, catalog, tuple(task_stage.final), self.config)
        t_end = time.perf_counter()
        timings = {"state_s": t_state - t0, "intent_s": t_intent - t_state,
                   "task_s": t_task - t_intent, "act_s": t_end - t_task, "total_s": t_end - t0}
        return RobotStep(intent_stage, task_stage, assistance, state, timings, internals)

    def _infeasible(self, observation: Observation, catalog: SceneCatalog,
                    scored: tuple[Scored, ...], check: FeasibilityCheck | None
                    ) -> tuple[FeasibilityProblem, ...]:
        """The kept candidates' goals (``pi_act``) that the robot's check rejects."""
        kept = tuple(s.candidate for s in scored if s.kept)
        if check is None or not kept:
            return ()
        try:
            goals = pi_act(observation, catalog, kept, self.config).goals
        except ValueError:
            return ()
        return infeasible_goals(catalog, goals, check)

    def _task_candidates(self, final_intents: tuple[Intent, ...], weights: tuple[float, ...]
                         ) -> tuple[tuple[Scored, ...], np.ndarray | None, TaskInputs]:
        """Head_task for the step in progress: scored candidates with kept flags."""
        live = self._live
        observation = live["observation"]
        task_inputs = TaskInputs(intent_weights=weights,
                                 history_object_votes=live["object_votes"])
        override = self.selection.task_override(observation)
        if override is not None:
            return override, None, task_inputs
        tset = self.task_head.propose(final_intents, live["ctx"], observation, live["catalog"],
                                      task_inputs)
        tscores = self.task_head.score(tset)
        tkept = self.selection.task_kept(self.task_head, tscores, observation, tset.items)
        tscored = tuple(Scored(c, float(s), bool(k))
                        for c, s, k in zip(tset.items, tscores, tkept, strict=True))
        return tscored, tset.rows, task_inputs

    def kept_tasks_for(self, final_intents: tuple[Intent, ...], weights: tuple[float, ...]
                       ) -> tuple[Task, ...]:
        """The tasks the step in progress would act on, without a task question, had the
        intent stage ended with ``final_intents`` (Oracle-Ask's hindsight; only valid
        while ``act`` runs the intent stage)."""
        if not self._live:
            raise RuntimeError("kept_tasks_for is only valid during Robot.act")
        tscored, _, _ = self._task_candidates(final_intents, weights)
        return infer_task(tscored, None, self._live["observation"])

    def _intent_weights(self, stage: StageRecord, finals: tuple[Intent, ...]
                        ) -> tuple[float, ...]:
        if stage.answer is not None and stage.answer.intent is not None:
            return (1.0,) * len(finals)
        by_id = {s.candidate.id: s.score for s in stage.candidates}
        return tuple(float(by_id.get(i.id, 1.0)) for i in finals)

    def _stage(
        self, stage: str, scored: tuple[Scored, ...], state: RobotState, budget: Budget,
        ask: Callable[[Question], Answer], policy: AskPolicy, final_intents: tuple[Intent, ...],
        infer: Callable[[Answer | None], tuple],
        problems: tuple[FeasibilityProblem, ...] = (),
    ) -> tuple[StageRecord, AskContext, AskDecision]:
        """Ask-or-act at one stage: pi_ask, the hard budget, the question, Infer_m.

        ``problems`` (infeasible goals of the kept candidates) make the robot ask
        about those goals, budget permitting, whatever a policy that heeds them
        (``AskPolicy.heeds_feasibility``; No-Ask does not) says."""
        ctx = AskContext(stage=stage, state=state, candidates=scored, budget_left=budget.left,
                         budget_total=budget.per_day, final_intents=final_intents,
                         infeasible=tuple(p.text for p in problems))
        decision = policy.decide(ctx)
        if decision.probability is not None and not math.isfinite(decision.probability):
            raise ValueError(f"{stage} ask policy {policy.name!r} returned probability "
                             f"{decision.probability}")
        forced = bool(problems) and not decision.ask and policy.heeds_feasibility
        asked = (bool(decision.ask) or forced) and budget.try_spend()
        question = answer = None
        if asked:
            kept = tuple(s.candidate for s in scored if s.kept)
            text = (feasibility_question(self.current_catalog, problems) if problems
                    else _question_text(stage, kept))
            question = Question(stage=stage, text=text)
            answer = ask(question)
            if answer is not None and not isinstance(answer, Answer):
                raise TypeError(f"ask callback returned {type(answer).__name__}, not Answer")
            if answer is not None and answer.stage != stage:
                raise ValueError(f"ask callback answered stage '{answer.stage}' to a "
                                 f"'{stage}' question")
        final = infer(answer)
        info = {**dict(decision.info), **self.selection.stage_info(stage)}
        if forced:
            info["feasibility_ask"] = True
        record = StageRecord(stage=stage, candidates=scored, asked=asked,
                             policy_wanted_ask=bool(decision.ask),
                             ask_probability=decision.probability, question=question,
                             answer=answer, final=tuple(final), policy_info=info,
                             infeasible=ctx.infeasible)
        return record, ctx, decision

    # ---------------------------------------------------------------- learn
    @staticmethod
    def _labels(stage: StageRecord, labels: tuple[bool, ...], what: str) -> np.ndarray | None:
        if not stage.candidates or not labels:
            return None
        if len(labels) != len(stage.candidates):
            raise ValueError(f"Feedback.{what} has {len(labels)} labels for "
                             f"{len(stage.candidates)} {stage.stage} candidates")
        return np.array(labels, dtype=np.float32)

    def learn(self, step: RobotStep, feedback: Feedback) -> None:
        """Take the judge's labels of one step: now (``each_step``) or at day end.

        ``end_of_day``: the history gets the step as the robot itself knows it
        (no verdicts) and the labels wait for :meth:`end_of_day`.
        """
        for stage, labels, what in (
                (step.intent_stage, feedback.intent_candidate_labels, "intent_candidate_labels"),
                (step.task_stage, feedback.task_candidate_labels, "task_candidate_labels")):
            self._labels(stage, labels, what)  # refuse mismatching labels now, not at day end
        if self.feedback == "each_step":
            self.history.append(self._fold(step, feedback))
            return
        self.history.append(self._history_record(step, None, None, None))
        self._pending.append((len(self.history) - 1, step, feedback))

    def _release_labels(self) -> None:
        """Fold the buffered labels in, in step order (``end_of_day`` feedback)."""
        pending, self._pending = self._pending, []
        for index, step, feedback in pending:
            self.history.replace(index, self._fold(step, feedback))

    def _fold(self, step: RobotStep, feedback: Feedback) -> HistoryRecord:
        """Head examples and ask-policy records from one step's labels; its judged record."""
        w = step.internals
        obs = step.state.observation
        ctx: Context = w["ctx"]
        catalog: SceneCatalog = w["catalog"]
        i_stage, t_stage = step.intent_stage, step.task_stage
        i_labels = self._labels(i_stage, feedback.intent_candidate_labels,
                                "intent_candidate_labels")
        t_labels = self._labels(t_stage, feedback.task_candidate_labels, "task_candidate_labels")
        if self.selection.learns:
            if i_labels is not None and w.get("intent_rows") is not None:
                self.intent_head.add_examples(w["intent_rows"], i_labels)
            if i_stage.answer is not None and i_stage.answer.intent is not None:
                rows = self.intent_head.rows_for((i_stage.answer.intent,), ctx, obs, catalog,
                                                 w["intent_inputs"])
                if len(rows):
                    self.intent_head.add_examples(rows, np.ones(len(rows), dtype=np.float32))
            # the task head scores P(task | final intents): rows whose intents were
            # wrong say nothing about that, so only steps with right intents train it
            intents_right = feedback.intent_correct or not self.use_intent_stage
            if t_labels is not None and w.get("task_rows") is not None and intents_right:
                self.task_head.add_examples(w["task_rows"], t_labels)
            if t_stage.answer is not None and t_stage.answer.tasks:
                tasks = tuple(t for t in t_stage.answer.tasks if not is_observed_task(t, obs))
                rows = self.task_head.rows_for(tasks, w["final_intents"], ctx, obs, catalog,
                                               w["task_inputs"])
                if len(rows):
                    self.task_head.add_examples(rows, np.ones(len(rows), dtype=np.float32))
        judged = self._history_record(step, feedback, i_labels, t_labels)
        self._learn_knowledge(step, feedback, judged, t_labels)
        if "intent_ctx" in w:
            self.intent_policy.record(w["intent_ctx"], w["intent_dec"], i_stage.asked,
                                      question_needed(self.intent_policy.ask_labels,
                                                      Stage.INTENT, feedback, t_stage.asked))
        self.task_policy.record(w["task_ctx"], w["task_dec"], t_stage.asked,
                                question_needed(self.task_policy.ask_labels, Stage.TASK,
                                                feedback, t_stage.asked))
        # calibration labels for policies that use them (ASK-Conformal)
        for key, policy, labels in (
            ("intent_ctx", self.intent_policy, feedback.intent_candidate_labels),
            ("task_ctx", self.task_policy, feedback.task_candidate_labels),
        ):
            record_labels = getattr(policy, "record_labels", None)
            ctx_m = w.get(key)
            if record_labels is not None and ctx_m is not None \
                    and len(labels) == len(ctx_m.candidates):
                record_labels(ctx_m, tuple(bool(x) for x in labels))
        return judged

    def _learn_knowledge(self, step: RobotStep, feedback: Feedback, judged: HistoryRecord,
                         t_labels: np.ndarray | None) -> None:
        """What goes with the confirmed intent: the observed first task, answered tasks
        and approved task candidates (the robot's only source besides its prior)."""
        if not self.selection.learns:
            return
        obs = step.state.observation
        catalog: SceneCatalog = step.internals["catalog"]
        i_stage, t_stage = step.intent_stage, step.task_stage
        if i_stage.answer is not None and i_stage.answer.intent is not None:
            intents = (i_stage.answer.intent.id,)
        elif judged.intent_id:
            intents = (judged.intent_id,)
        elif feedback.intent_correct and i_stage.final:
            intents = tuple(i.id for i in i_stage.final)
        else:
            return
        intents = tuple(self.task_head.resolve(Intent(id=i, text=i)).id
                        if self.vocabulary.get(i) is None else i for i in intents)
        tasks: list[Task] = []
        if t_stage.answer is not None:
            answered = tuple(t for t in t_stage.answer.tasks if not is_observed_task(t, obs))
            tasks += answered
            self.knowledge.observe_answer_set(answered, obs.collaboration)
        if t_labels is not None:
            tasks += [s.candidate for s, y in zip(t_stage.candidates, t_labels, strict=True)
                      if y]
        self.knowledge.observe_step(intents, obs, tuple(tasks), catalog)

    def _history_record(self, step: RobotStep, feedback: Feedback | None,
                        i_labels: np.ndarray | None, t_labels: np.ndarray | None
                        ) -> HistoryRecord:
        """The step as history; without ``feedback``, only what the robot knows online."""
        obs = step.state.observation
        ctx: Context = step.internals["ctx"]
        i_stage, t_stage = step.intent_stage, step.task_stage
        known: Intent | None = None
        if i_stage.answer is not None and i_stage.answer.intent is not None:
            known = i_stage.answer.intent
        elif i_labels is not None and i_labels.any():
            positives = [s for s, y in zip(i_stage.candidates, i_labels, strict=True) if y]
            known = max(positives, key=lambda s: s.score).candidate
        approved: list[str] = []
        if t_labels is not None:
            approved += [s.candidate.object_id
                         for s, y in zip(t_stage.candidates, t_labels, strict=True) if y]
        if t_stage.answer is not None:
            approved += [t.object_id for t in t_stage.answer.tasks]
        answers = tuple(a.text for a in (i_stage.answer, t_stage.answer) if a is not None)
        return HistoryRecord(
            day=obs.day, hour=obs.hour, collaboration=int(obs.collaboration),
            context_phrases=ctx.phrases, context_text=ctx.text,
            final_intents=tuple(i.id for i in i_stage.final),
            final_tasks=tuple(t.text for t in t_stage.final),
            intent_id=known.id if known else None, intent_text=known.text if known else None,
            intent_confirmed=known is not None,
            approved_objects=tuple(dict.fromkeys(approved)),
            asked_intent=i_stage.asked, asked_task=t_stage.asked, answer_texts=answers,
            assistance_score=float(feedback.assistance_score) if feedback else 0.0,
            intent_correct=bool(feedback.intent_correct) if feedback else False,
            person_label=step.state.person_label, person_room=obs.person_room,
            judged=feedback is not None,
        )

    # ------------------------------------------------------------ day end
    def _refresh_personas(self) -> None:
        """Rebuild the personas from the days already closed (as end_of_day saw them)."""
        personas: dict[str, Persona] = {}
        for r in self.history.records:
            if r.day >= self.days_trained:
                continue
            p = personas.setdefault(r.person_label, Persona(Counter(), {}, Counter()))
            if r.intent_id:
                p.intent_counts[r.intent_id] += 1
                p.intent_texts[r.intent_id] = r.intent_text or r.intent_id
            if r.person_room:
                p.room_counts[r.person_room] += 1
        self.personas = personas

    def end_of_day(self, day: int) -> dict[str, float]:
        """Retrain both heads on all data since day 0; update the ask policies."""
        t0 = time.perf_counter()
        self._release_labels()
        stats: dict[str, float] = {}
        threads = torch.get_num_threads()
        torch.set_num_threads(1)  # small models: one thread is fastest on a shared CPU
        try:
            if self.selection.learns:
                stats.update(self.intent_head.train(day))
                stats.update(self.task_head.train(day))
            for stage, policy in ((Stage.INTENT, self.intent_policy),
                                  (Stage.TASK, self.task_policy)):
                t1 = time.perf_counter()
                for k, v in (policy.end_of_day(day) or {}).items():
                    stats[f"{stage}_policy/{k}"] = float(v)
                stats[f"{stage}_policy/seconds"] = time.perf_counter() - t1
        finally:
            torch.set_num_threads(threads)
        self.days_trained = day + 1
        self._refresh_personas()
        stats["history_records"] = float(len(self.history))
        stats["seconds"] = time.perf_counter() - t0
        return stats

    # ---------------------------------------------------------- checkpoint
    def _fingerprint(self) -> dict[str, Any]:
        return {"intent_row_dim": INTENT_ROW_DIM, "task_row_dim": TASK_ROW_DIM,
                "intent_hidden": self.config.intent_hidden,
                "task_hidden": self.config.task_hidden,
                "vocabulary": list(self.vocabulary.ids),
                "intent_policy": type(self.intent_policy).__name__,
                "task_policy": type(self.task_policy).__name__}

    def save(self, directory: Path) -> None:
        """Heads, policies, training buffers and the history (JSON lines)."""
        directory = Path(directory)
        payload = {
            "intent_head": self.intent_head.scorer.state_dict(),
            "task_head": self.task_head.scorer.state_dict(),
            "knowledge": self.knowledge.state_dict(),
            "intent_policy": self.intent_policy.state_dict(),
            "task_policy": self.task_policy.state_dict(),
            "days_trained": self.days_trained,
        }
        save_checkpoint(directory, payload, self._fingerprint())
        self.history.save(directory / HISTORY_FILE)
        if self._pending:  # the day's labels not yet released (end_of_day feedback)
            with open(directory / PENDING_FILE, "wb") as f:
                pickle.dump(self._pending, f)

    def load(self, directory: Path) -> None:
        """Restore a :meth:`save`; a mismatching checkpoint raises CheckpointError."""
        directory = Path(directory)
        data = load_checkpoint(directory, self._fingerprint())
        for key in ("intent_head", "task_head", "intent_policy", "task_policy"):
            if key not in data:
                raise CheckpointError(f"{directory}: checkpoint lacks '{key}'")
        self.intent_head.scorer.load_state_dict(data["intent_head"])
        self.task_head.scorer.load_state_dict(data["task_head"])
        self.knowledge.load_state_dict(data.get("knowledge", {}))
        try:
            self.intent_policy.load_state_dict(data["intent_policy"])
            self.task_policy.load_state_dict(data["task_policy"])
        except (ValueError, KeyError, RuntimeError) as err:
            raise CheckpointError(f"{directory}: ask policy state does not match: {err}") from err
        self.days_trained = int(data.get("days_trained", 0))
        history_file = directory / HISTORY_FILE
        if history_file.exists():
            self.history.load(history_file)
        pending_file = directory / PENDING_FILE
        self._pending = []
        if pending_file.exists():  # written by save() of this robot only
            with open(pending_file, "rb") as f:
                self._pending = pickle.load(f)
        self._refresh_personas()
