"""The multi-day episode loop (DESIGN.md, "One step, as data").

For each day of the protocol's schedule (who, where) and each hourly step:

1. the person's latent Need (``human.simulator.SimulatedHuman.need_at``);
2. the first task is performed by the fidelity's embodiment
   (:mod:`pact_drake.run.embodiment`): ``physics`` plays the person's motion
   clip in the station (the object carried, then settling under contact),
   ``kinematic`` steps through the clip without dynamics, ``none`` follows the
   clip's kinematics without rendering; the robot's perception
   (:mod:`pact_drake.run.perception`) watches it the same way in each;
3. the robot's ask-or-act (``Robot.act``); its ``ask`` callback routes each
   Question to ``SimulatedHuman.answer`` with the latent need, and only the
   Answer goes back to the robot;
4. the embodiment executes the assistance (``AssistanceExecutor`` in the
   station); in fidelity ``none`` nothing is executed and the Outcome has no
   goals (the paper's A_t is assistance correctness; physical success is
   reported beside it);
5. the judge's Feedback, the StepRecord, ``Robot.learn``;
6. at day end ``Robot.end_of_day`` and the ask budget's reset.

Scene state (:mod:`pact_drake.run.scene_state`). Within a day the scene
evolves: the person's first task and the robot's goals move objects, and the
current scene catalog (objects on the receptacles where they now rest) is what
the person and the robot see next. An object that ends up on no receptacle
(dropped) is put back where it last rested before the next step. At the start
of every day the scene is reset to its catalog (and the person and the robot
to their start poses).

Checkpoints. After every step the record is appended to ``records.jsonl``
and a checkpoint is written (robot.save, the simulated people's state, the
scene state, the budget, the next step): a killed run resumes where it
stopped and gives the same records as an uninterrupted one (every per-step
random stream is derived from ``random_seed`` and the step's day and index).

Failures. An exception in a component (planning, execution, robot, judge)
is caught, written to ``StepRecord.errors`` (``"phase: Type: message"``)
and the episode goes on with an empty result for that phase. A goal the executor
declines as infeasible (its feasibility check, :mod:`planners.feasibility`) is no
error: its GoalOutcome says ``declined`` with the check's reason, and it counts
against physical success. In the station fidelities the robot runs the same check
(``Embodiment.goal_check``, on its scene catalog) on its inferred goals before it
decides to ask.
"""

from __future__ import annotations

import dataclasses
import pickle
import sys
import time
import traceback
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from pact_drake.catalog import load_object_kinds
from pact_drake.run import metrics
from pact_drake.run.embodiment import FIDELITIES, make_embodiment
from pact_drake.run.perception import PerceptionConfig
from pact_drake.run.perception.unseen import unseen_first_task
from pact_drake.run.protocol import DayPlan, day_schedule, hours
from pact_drake.run.run_dir import RunDir, RunDirError, process_label
from pact_drake.run.scene_state import SceneState, move_object
from pact_drake.seeding import derive_seed
from pact_drake.world import (
    Answer,
    Assistance,
    CollaborationType,
    Feedback,
    GoalOutcome,
    Intent,
    Need,
    Observation,
    Outcome,
    Question,
    StageRecord,
    StepRecord,
    Task,
)

__all__ = ["FIDELITIES", "Episode", "EpisodeError", "EpisodeResult", "move_object",
           "run_episode", "scenario_yaml"]


class EpisodeError(RuntimeError):
    """An episode that cannot start (bad scenario, refused run directory)."""


@dataclass
class EpisodeResult:
    """What :func:`run_episode` returns."""

    run_dir: Path
    records: list[StepRecord]
    summary: dict[str, Any]
    wall_time_s: float
    resumed_from: int = 0  # steps already done when this call started
    complete: bool = True
    day_stats: list[dict[str, float]] = field(default_factory=list)


def _empty_stage(stage: str) -> StageRecord:
    return StageRecord(stage=stage, candidates=(), asked=False, policy_wanted_ask=False,
                       ask_probability=None, question=None, answer=None, final=())


def _error(phase: str, exc: BaseException) -> str:
    return f"{phase}: {type(exc).__name__}: {exc}"


# --------------------------------------------------------------------------
# The runner
# --------------------------------------------------------------------------


class Episode:
    """One episode's live state; :func:`run_episode` drives it."""

    def __init__(self, scenario, run_dir: RunDir, *, perception: PerceptionConfig | None = None,
                 robot_factory: Callable[..., Any] | None = None, logger: Any = None) -> None:
        ep = scenario.episode
        if ep.fidelity not in FIDELITIES:
            raise EpisodeError(f"episode.fidelity '{ep.fidelity}' is not one of {FIDELITIES}")
        self.scenario = scenario
        self.run_dir = run_dir
        self.seed = int(scenario.random_seed)
        self.fidelity = ep.fidelity
        self.collaboration = CollaborationType(int(ep.collaboration))
        self.hours = [ep.first_hour + k for k in range(len(hours(ep.steps_per_day)))]
        self.schedule: list[DayPlan] = day_schedule(ep.setting, ep.days, ep.person,
                                                    scenario.station.scene)
        self.perception = perception or PerceptionConfig()
        self.kinds = load_object_kinds()
        self.run_id = (f"{scenario.name}-{ep.method}-type{int(ep.collaboration)}-{ep.setting}-"
                       f"seed{self.seed}")
        self._robot_factory = robot_factory
        self.logger = logger  # pact_drake.logs.episode_logger.EpisodeLogger or None
        self.llm_backend: Any = None  # a prompting method's backend (set by _make_robot)
        self._current_need: Need | None = None
        self.humans: dict[str, Any] = {}
        self.labels: dict[str, str] = {}
        self.robot = self._make_robot()
        from pact_drake.reasoning.ask_policy import Budget

        self.budget = Budget(int(ep.ask_budget))
        self.scene: SceneState | None = None
        self.embodiment = make_embodiment(scenario, self.fidelity, seed=self.seed,
                                          collaboration=self.collaboration, kinds=self.kinds,
                                          perception=self.perception, logger=logger)
        self.next_step = 0
        self.day_stats: list[dict[str, float]] = []

    # --- components ----------------------------------------------------------
    def _make_robot(self):
        ep = self.scenario.episode
        if self._robot_factory is not None:
            return self._robot_factory(self)
        from pact_drake.reasoning.config import RobotConfig
        from pact_drake.reasoning.methods import get_method, make_robot

        spec = get_method(ep.method)
        config = RobotConfig(c_ask=ep.c_ask, c_err=ep.c_err)
        oracle = (lambda: self._current_need) if spec.needs_oracle else None
        backend = self._backend() if spec.needs_backend else None
        judge = None
        if spec.needs_judge:  # Oracle-Ask's hindsight uses the judge's own A_t
            from pact_drake.human.judge import assistance_correct as judge
        return make_robot(ep.method, config, derive_seed(self.seed, "robot"), oracle=oracle,
                          backend=backend, judge=judge, feedback=ep.feedback,
                          question_costs=(ep.c_ask_intent, ep.c_ask_task))

    def _backend(self):
        """The LLM backend of prompting methods, in its response cache (:mod:`.llm`)."""
        from pact_drake.run.llm import backend_kind, episode_backend

        try:
            self.llm_backend = episode_backend(self.scenario, self.run_dir.path)
        except Exception as exc:
            raise EpisodeError(
                f"method '{self.scenario.episode.method}' needs an LLM backend; "
                f"{backend_kind()} failed: {exc} (set PACT_LLM_BASE_URL to an "
                "OpenAI-compatible server, or install the llm extra for llama_cpp)") from exc
        return self.llm_backend

    def human(self, person: str):
        if person not in self.humans:
            from pact_drake.human.simulator import HumanConfig, SimulatedHuman
            from pact_drake.run.validate import load_person

            profile = load_person(person)  # a profile id or a profile file
            habits = self.scenario.human.habits
            config = None if habits is None else HumanConfig(habit_strength=float(habits))
            self.humans[person] = SimulatedHuman(profile, derive_seed(self.seed, "human", person),
                                                 config=config,
                                                 answers=self.scenario.human.answers)
            self.labels[person] = str(getattr(profile, "name", person))
        return self.humans[person]

    @property
    def catalog(self):
        """The scene catalog as it is now (None before the first step)."""
        return self.scene.catalog if self.scene is not None else None

    def _start_day(self, plan: DayPlan) -> None:
        """Reset the scene to its catalog, the person to the start pose."""
        self.scene = SceneState.fresh(plan.scene)
        self.budget.reset()
        self.embodiment.start_day(self.scene)

    # --- one step -----------------------------------------------------------------
    def step(self, index: int) -> StepRecord:
        n_hours = len(self.hours)
        day, k = divmod(index, n_hours)
        plan = self.schedule[day]
        hour = self.hours[k]
        if k == 0:
            self._start_day(plan)
        if self.logger is not None:
            self.logger.on_step_start(index, day, hour)
        human = self.human(plan.person)
        errors: list[str] = []
        timings: dict[str, float] = {}
        t = time.perf_counter()

        # 1. the latent need
        try:
            need = human.need_at(day, hour, self.catalog, self.collaboration)
            first: Task = human.first_task(need)
        except Exception as exc:
            return self._failed_need_record(index, day, hour, plan, _error("need", exc))
        self._current_need = need
        self._log("need", need)
        timings["need_s"] = time.perf_counter() - t

        # 2. the first task, performed and perceived
        t = time.perf_counter()
        try:
            observation = self.embodiment.perform(self.scene, first, day=day, k=k,
                                                  hour=hour)
        except Exception as exc:  # a failing clip: the robot saw nothing of it
            errors.append(_error("first_task", exc))
            observation = unseen_first_task(day=day, hour=hour, catalog=self.catalog,
                                            collaboration=self.collaboration,
                                            task_text=first.text)
            self.scene.apply_first_task(first)
        self._log("observation", observation)
        timings["first_task_s"] = time.perf_counter() - t

        # 3. ask-or-act
        t = time.perf_counter()

        def ask(question: Question) -> Answer:
            self._log("question", question)
            answer = human.answer(question, need)
            self._log("answer", answer)
            return answer

        step = None
        try:
            check = self.embodiment.goal_check
            step = self.robot.act(observation, self.catalog, ask, self.budget,
                                  self.labels[plan.person],
                                  **({"feasibility": check} if check is not None else {}))
            intent_stage, task_stage, assistance = step.intent_stage, step.task_stage, \
                step.assistance
        except Exception as exc:
            errors.append(_error("robot", exc))
            intent_stage, task_stage = _empty_stage("intent"), _empty_stage("task")
            assistance = Assistance(goals=())
        timings["robot_s"] = time.perf_counter() - t
        for topic, payload in (("intent_stage", intent_stage), ("task_stage", task_stage),
                               ("assistance", assistance)):
            self._log(topic, payload)

        # 4. execution
        t = time.perf_counter()
        outcome = self._execute(assistance, errors)
        self._log("outcome", outcome)
        timings["execution_s"] = time.perf_counter() - t

        # 5. judge, record, learn
        t = time.perf_counter()
        feedback_before = None
        try:
            feedback, feedback_before = self._judge(need, intent_stage, task_stage)
        except Exception as exc:
            errors.append(_error("judge", exc))
            feedback = Feedback(intent_correct=False, task_correct=(False,) * len(task_stage.final),
                                task_recall=(False,) * max(len(need.tasks) - 1, 0),
                                assistance_score=0.0, intent_ask_needed=False,
                                task_ask_needed=False)
        self._log("feedback", feedback)
        timings["judge_s"] = time.perf_counter() - t
        t = time.perf_counter()
        if step is not None:
            try:
                self.robot.learn(step, feedback)
            except Exception as exc:
                errors.append(_error("learn", exc))
        timings["learn_s"] = time.perf_counter() - t
        record = StepRecord(
            run_id=self.run_id, method=self.scenario.episode.method, day=day, hour=hour,
            step=index, person=plan.person, scene=plan.scene, collaboration=self.collaboration,
            need=need, observation=observation, intent_stage=intent_stage,
            task_stage=task_stage, assistance=assistance, outcome=outcome, feedback=feedback,
            budget_left=self.budget.left, timings=timings, errors=tuple(errors),
            feedback_before_ask=feedback_before,
        )
        # 6. day end
        if k == n_hours - 1:
            t = time.perf_counter()
            stats = self._end_day(day)
            if "error" in stats:
                record = dataclasses.replace(record, errors=record.errors + (stats["error"],))
            record = dataclasses.replace(
                record, timings={**record.timings, "end_of_day_s": time.perf_counter() - t})
        for e in record.errors:
            self.run_dir.log(f"step {index} (day {day} {hour}:00): {e}")
        return record

    def _log(self, topic: str, payload: Any) -> None:
        """Hand one of the step's events to the logger (when there is one)."""
        if self.logger is not None:
            self.logger.on_event(topic, payload)

    def _failed_need_record(self, index: int, day: int, hour: int, plan: DayPlan,
                            error: str) -> StepRecord:
        """A step whose need could not be generated: recorded, nothing else happens."""
        self.run_dir.log(f"step {index} (day {day} {hour}:00): {error}")
        need = Need(intent=Intent(id="", text=""), tasks=(), collaboration=self.collaboration)
        observation = Observation(
            day=day, hour=hour, scene=plan.scene, collaboration=self.collaboration,
            person_room="", activity="", moved_object=None, moved_from=None, moved_to=None,
            interacted=None, held_object=None, task_text=None)
        feedback = Feedback(intent_correct=False, task_correct=(), task_recall=(),
                            assistance_score=0.0, intent_ask_needed=False,
                            task_ask_needed=False)
        record = StepRecord(
            run_id=self.run_id, method=self.scenario.episode.method, day=day, hour=hour,
            step=index, person=plan.person, scene=plan.scene, collaboration=self.collaboration,
            need=need, observation=observation, intent_stage=_empty_stage("intent"),
            task_stage=_empty_stage("task"), assistance=Assistance(goals=()),
            outcome=Outcome(fidelity=self.fidelity, goals=()), feedback=feedback,
            budget_left=self.budget.left, errors=(error,))
        if index % len(self.hours) == len(self.hours) - 1:
            self._end_day(day)
        return record

    def _end_day(self, day: int) -> dict[str, Any]:
        try:
            stats: dict[str, Any] = dict(self.robot.end_of_day(day) or {})
        except Exception as exc:
            stats = {"error": _error("end_of_day", exc)}
        stats["day"] = day
        self.day_stats.append(stats)
        self.run_dir.log(f"day {day} end: {stats}")
        return stats

    def _execute(self, assistance: Assistance, errors: list[str]) -> Outcome:
        if not assistance.goals:
            return Outcome(fidelity=self.fidelity, goals=())
        try:
            outcome = self.embodiment.execute(self.scene, assistance)
        except Exception as exc:
            errors.append(_error("execution", exc))
            return Outcome(fidelity=self.fidelity, goals=tuple(
                GoalOutcome(goal=g, success=False, reason="exception") for g in assistance.goals))
        for g in outcome.goals:
            if not g.success and g.reason != "declined":  # a declined goal is no error
                detail = f" ({g.message})" if g.message else ""
                errors.append(f"goal {g.goal.kind} {g.goal.object_id} -> {g.goal.receptacle}: "
                              f"{g.reason}{detail}")
        return outcome

    def _judge(self, need: Need, intent_stage: StageRecord, task_stage: StageRecord
               ) -> tuple[Feedback, Feedback | None]:
        """The judge's Feedback on the final sets, and on the kept-before-ask sets if asked."""
        from pact_drake.human.judge import judge

        kept_i = tuple(s.candidate for s in intent_stage.candidates if s.kept)
        kept_t = tuple(s.candidate for s in task_stage.candidates if s.kept)
        args = (tuple(intent_stage.candidates), tuple(task_stage.candidates), kept_i, kept_t,
                self.catalog)
        feedback = judge(need, tuple(intent_stage.final), tuple(task_stage.final), *args)
        before = None
        if intent_stage.asked or task_stage.asked:
            before_i = kept_i if intent_stage.asked else tuple(intent_stage.final)
            before_t = kept_t if task_stage.asked else tuple(task_stage.final)
            before = judge(need, before_i, before_t, *args)
        return feedback, before

    # --- checkpoints ------------------------------------------------------------
    def checkpoint(self, n_records: int) -> None:
        tmp = self.run_dir.checkpoint_tmp()
        self.robot.save(tmp / "robot")
        humans = {p: h.state_dict() for p, h in self.humans.items()}
        with open(tmp / "humans.pkl", "wb") as f:
            pickle.dump(humans, f)
        scene = (self.scene.to_state() if self.scene is not None
                 else {"scene": None, "objects": None, "person_pose": None})
        state = {"next_step": self.next_step, "records": n_records, "run_id": self.run_id,
                 **scene,
                 "budget_used": self.budget.used, "day_stats": self.day_stats,
                 **self.embodiment.state()}
        self.run_dir.commit_checkpoint(tmp, state)

    def restore(self, ckpt: Path) -> int:
        """Load a checkpoint; a damaged or foreign file raises RunDirError naming it."""
        state = self.run_dir.read_checkpoint_state(ckpt)
        if state.get("run_id", self.run_id) != self.run_id:
            raise RunDirError(f"{ckpt / 'state.json'}: a checkpoint of run '{state['run_id']}', "
                              f"not of '{self.run_id}'")
        try:
            self.robot.load(ckpt / "robot")
        except Exception as exc:
            raise RunDirError(f"{ckpt / 'robot'}: cannot load the {self.scenario.episode.method} "
                              f"robot ({type(exc).__name__}: {exc})") from None
        humans = self.run_dir.load_pickle(ckpt / "humans.pkl")
        if not isinstance(humans, dict):
            raise RunDirError(f"{ckpt / 'humans.pkl'}: not a mapping of people's states")
        for person, hstate in humans.items():
            self.human(person).load_state_dict(hstate)
        self.next_step = int(state["next_step"])
        self.day_stats = list(state.get("day_stats", []))
        if state.get("scene") is not None:
            self.scene = SceneState.from_state(state)
            self.budget.used = int(state["budget_used"])
            self.embodiment.restore(self.scene, state)
        return int(state["records"])

    @property
    def total_steps(self) -> int:
        return len(self.schedule) * len(self.hours)


# --------------------------------------------------------------------------
# Entry point
# --------------------------------------------------------------------------


def scenario_yaml(scenario) -> str:
    from pact_drake.scenario import scenario_to_dict

    return yaml.safe_dump(scenario_to_dict(scenario), sort_keys=False)


def _meta(scenario) -> dict[str, Any]:
    ep = scenario.episode
    return {"method": ep.method, "setting": ep.setting, "collaboration": int(ep.collaboration),
            "seed": int(scenario.random_seed), "fidelity": ep.fidelity, "days": ep.days,
            "steps_per_day": ep.steps_per_day, "scenario": scenario.name,
            "person": ep.person, "scene": scenario.station.scene, "feedback": ep.feedback,
            "question_costs": {"intent": ep.c_ask_intent, "task": ep.c_ask_task}}


def run_episode(
    scenario,
    run_dir: str | Path | RunDir,
    *,
    progress: bool = True,
    resume: bool = True,
    after_step: Callable[[int], None] | None = None,
    robot_factory: Callable[..., Any] | None = None,
    logger: Any = None,
) -> EpisodeResult:
    """Run (or resume) one episode into ``run_dir``; see the module docstring.

    The whole input is validated first (:func:`pact_drake.run.validate.validate_run`),
    before the directory is created. ``resume``: continue an existing run directory
    from its newest whole checkpoint, falling back to the previous one when the newest
    is damaged (refused, naming the first differing fields, if its scenario differs;
    refused, changing nothing, when records exist but no checkpoint loads); without
    it an existing run is an error. A directory with records or a checkpoint but no
    meta.json is never reused. Ctrl-C marks the run ``interrupted``, an exception
    ``failed``; LLM backend failures become step errors (``llm: ...``).
    ``after_step(index)`` is called after each step's checkpoint (a
    test hook: raising there stops the run like a kill). ``logger``: an
    :class:`~pact_drake.logs.episode_logger.EpisodeLogger` (the caller closes it) or a
    :class:`~pact_drake.logs.episode_logger.LoggingConfig` (a logger is made in the run
    directory and closed at the end): MCAP, Meshcat live and recordings.
    """
    from pact_drake.run.determinism import fixed_torch_threads

    with fixed_torch_threads():  # a resumed run must compute what an uninterrupted one did
        return _run_episode(scenario, run_dir, progress=progress, resume=resume,
                            after_step=after_step, robot_factory=robot_factory, logger=logger)


def _run_episode(scenario, run_dir: str | Path | RunDir, *, progress: bool, resume: bool,
                 after_step: Callable[[int], None] | None,
                 robot_factory: Callable[..., Any] | None, logger: Any) -> EpisodeResult:
    """:func:`run_episode`'s body (the torch thread count already fixed)."""
    from pact_drake.run.faults import llm_summary, with_backend_errors
    from pact_drake.run.validate import validate_run

    t_start = time.perf_counter()
    rd = run_dir if isinstance(run_dir, RunDir) else RunDir(run_dir)
    validate_run(scenario)  # ScenarioError before anything is written
    text = scenario_yaml(scenario)
    resumed_from = 0
    mode = rd.prepare(_meta(scenario), text, resume=resume)
    own_logger = None
    if logger is not None and not hasattr(logger, "on_step_end"):
        from pact_drake.logs.episode_logger import EpisodeLogger

        logger = own_logger = EpisodeLogger(rd.path, logger, scenario=scenario)

    def restored(ckpt: Path) -> tuple[Episode, int]:
        ep = Episode(scenario, rd, robot_factory=robot_factory, logger=logger)
        return ep, ep.restore(ckpt)

    found, ckpt, notes = rd.restore_latest(restored) if mode == "resume" else (None, None, [])
    for note in notes:
        rd.log(f"checkpoint not usable: {note}")
    if found is not None:
        episode, n = found
        rd.truncate_records(n)  # lines past the checkpoint go to records.past-checkpoint
        resumed_from = episode.next_step
        rd.update_meta(status="running")
        message = f"resumed at step {resumed_from} from {ckpt.name}"
        if notes:
            message += " (newer checkpoint damaged: " + "; ".join(notes) + ")"
            print(f"warning: {rd.path}: {message}", file=sys.stderr)
        rd.log(f"{message} ({process_label()})")
    else:
        rd.refuse_records_without_checkpoint(notes)  # never truncates a record
        episode = Episode(scenario, rd, robot_factory=robot_factory, logger=logger)
        rd.log(f"started ({process_label()})")
    if episode.llm_backend is not None:
        from pact_drake.run.llm import llm_meta

        rd.update_meta(llm=llm_meta(scenario, rd.path, episode.llm_backend))
    n_records = resumed_from
    total = episode.total_steps
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=total, initial=resumed_from, unit="step",
                   desc=f"{scenario.episode.method} {scenario.episode.setting}")
    try:
        for index in range(resumed_from, total):
            try:
                record = episode.step(index)
            except Exception as exc:  # a bug in the loop itself: log it and stop
                rd.log(f"step {index} failed: {_error('step', exc)}\n{traceback.format_exc()}")
                raise
            new = with_backend_errors(record)  # LLM failures are step errors too
            for e in new.errors[len(record.errors):]:
                rd.log(f"step {index}: {e}")
            record = new
            if logger is not None:
                logger.on_step_end(record)
            rd.append_record(record)
            n_records += 1
            episode.next_step = index + 1
            episode.checkpoint(n_records)
            if bar is not None:
                bar.update(1)
            if after_step is not None:
                after_step(index)
    except KeyboardInterrupt:
        rd.mark("interrupted", steps=n_records)
        rd.log(f"interrupted after {n_records} recorded steps (checkpoint whole)")
        raise
    except Exception:
        rd.mark("failed", steps=n_records)
        raise
    finally:
        episode.embodiment.close()  # its label worker
        if bar is not None:
            bar.close()
        if own_logger is not None:
            own_logger.close()
    records = rd.read_records()
    costs = metrics.CostWeights(scenario.episode.c_ask_intent, scenario.episode.c_ask_task)
    summary = metrics.summarize(records, costs)
    summary.update(metrics.post_ask_gains(records))
    summary.update(llm_summary(records))
    rd.write_metrics(summary, metrics.per_day(records, costs), metrics.per_step(records))
    wall = time.perf_counter() - t_start
    done: dict[str, Any] = {"status": "complete", "steps": len(records), "wall_time_s": wall}
    if episode.llm_backend is not None:  # the model id, now that the server named it
        from pact_drake.run.llm import llm_meta

        done["llm"] = llm_meta(scenario, rd.path, episode.llm_backend)
    rd.update_meta(**done)
    return EpisodeResult(run_dir=rd.path, records=records, summary=summary, wall_time_s=wall,
                         resumed_from=resumed_from, complete=True,
                         day_stats=list(episode.day_stats))
