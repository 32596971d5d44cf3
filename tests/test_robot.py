"""The Robot: Algorithm 1, budget, Infer, pi_act, learning, checkpoints, methods."""

from __future__ import annotations

import math

import numpy as np
import pytest
import torch
from pact_drake.reasoning.ask_policy import Budget
from pact_drake.reasoning.checkpoint import CheckpointError
from pact_drake.reasoning.config import RobotConfig
from pact_drake.reasoning.robot import Robot, RobotStep
from pact_drake.reasoning.vocabulary import load_vocabulary

from pact_drake.world import (
    Answer,
    CollaborationType,
    Feedback,
    Intent,
    Need,
    Question,
    Stage,
    Task,
)
from tests.fixtures.robot_inputs import ScriptedPolicy, scene, type1_observation, type2_observation

CONFIG = RobotConfig(epochs=30, min_training_examples=4)


@pytest.fixture(scope="module")
def catalog():
    return scene()


@pytest.fixture(scope="module")
def vocabulary():
    return load_vocabulary()


def make(vocabulary, intent_ask=False, task_ask=False, seed=0, **kw) -> Robot:
    return Robot(CONFIG, ScriptedPolicy(intent_ask), ScriptedPolicy(task_ask), seed,
                 vocabulary=vocabulary, **kw)


def silent(question: Question) -> Answer:
    return Answer(stage=question.stage, text="")


def feedback_for(step: RobotStep, good_intent: str, good_objects: set[str]) -> Feedback:
    i_labels = tuple(s.candidate.id == good_intent for s in step.intent_stage.candidates)
    t_labels = tuple(s.candidate.object_id in good_objects for s in step.task_stage.candidates)
    return Feedback(intent_correct=any(i_labels), task_correct=t_labels, task_recall=(),
                    assistance_score=float(all(t_labels) and bool(t_labels)),
                    intent_ask_needed=not any(i_labels), task_ask_needed=not any(t_labels),
                    intent_candidate_labels=i_labels, task_candidate_labels=t_labels)


def test_act_fills_both_stages(catalog, vocabulary):
    robot = make(vocabulary)
    step = robot.act(type1_observation(), catalog, silent, Budget(3))
    for stage, record in ((Stage.INTENT, step.intent_stage), (Stage.TASK, step.task_stage)):
        assert record.stage == stage
        assert record.candidates and not record.asked and record.question is None
        assert record.final == tuple(s.candidate for s in sorted(
            (s for s in record.candidates if s.kept), key=lambda s: -s.score))
    # the task stage was conditioned on the final intents
    ctx = robot.task_policy.contexts[0]
    assert ctx.final_intents == step.intent_stage.final
    assert ctx.stage == Stage.TASK and ctx.budget_left == 3
    assert [g.kind for g in step.assistance.goals] == ["pick_place"] * len(step.task_stage.final)
    assert {g.object_id for g in step.assistance.goals} == {
        t.object_id for t in step.task_stage.final}


def test_budget_is_enforced_outside_the_policy(catalog, vocabulary):
    asked: list[Question] = []

    def ask(q):
        asked.append(q)
        return Answer(q.stage, "")

    robot = make(vocabulary, intent_ask=True, task_ask=True)
    budget = Budget(1)
    step = robot.act(type1_observation(), catalog, ask, budget)
    assert step.intent_stage.asked and step.intent_stage.policy_wanted_ask
    assert not step.task_stage.asked and step.task_stage.policy_wanted_ask
    assert len(asked) == 1 and asked[0].stage == Stage.INTENT and budget.left == 0
    assert robot.task_policy.contexts[0].budget_left == 0


def test_intent_answer_regenerates_tasks(catalog, vocabulary):
    clarified = vocabulary.get("make_coffee").as_intent()

    def ask(q):
        return Answer(q.stage, "coffee", intent=clarified if q.stage == Stage.INTENT else None)

    robot = make(vocabulary, intent_ask=True)
    obs = type1_observation()
    step = robot.act(obs, catalog, ask, Budget(5))
    assert step.intent_stage.final == (clarified,)
    # the generic prior (text similarity, not the person's slots) proposes coffee things
    coffee_objects = {"coffee_can", "mug", "tumbler", "pitcher", "water_bottle", "sugar_box"}
    kinds = [s.candidate.object_kind for s in step.task_stage.candidates]
    assert kinds and sum(k in coffee_objects for k in kinds) >= 0.5 * len(kinds)


def test_robot_learns_what_goes_with_an_intent(catalog, vocabulary):
    """An answered task becomes a learned slot of the confirmed intent: the next
    proposal for that intent ranks it first (the prior alone did not know it)."""
    coffee = vocabulary.get("make_coffee").as_intent()
    counter = next(r for r in catalog.receptacles if r.kind == "counter")
    mug = next(o for o in catalog.objects if o.kind in ("mug", "tumbler"))
    told = Task("pick_place", f"put the {mug.name} on the {counter.name}", mug.id, mug.kind,
                mug.category, counter.id, mug.receptacle)

    def ask(q):
        if q.stage == Stage.INTENT:
            return Answer(q.stage, "coffee", intent=coffee)
        return Answer(q.stage, "the mug to the counter", tasks=(told,))

    robot = make(vocabulary, intent_ask=True, task_ask=True)
    assert not robot.knowledge.learned("make_coffee", CollaborationType.PICK_PLACE)
    obs = type1_observation()
    step = robot.act(obs, catalog, ask, Budget(5))
    robot.learn(step, feedback_for(step, "make_coffee", {mug.id}))
    robot.end_of_day(0)
    learned = robot.knowledge.learned("make_coffee", CollaborationType.PICK_PLACE)
    assert any(t.objects == (mug.kind,) and t.receptacle_kinds == ("counter",) for t in learned)


def test_task_answer_replaces_tasks(catalog, vocabulary):
    tasks = (
        Task("pick_place", "put the white bowl on the dining table", "white_bowl", "bowl",
             "kitchenware", "dining_table", "kitchen_counter"),  # observed: dropped
        Task("pick_place", "put the banana on the dining table", "banana", "banana", "fruit",
             "kitchen_counter", "dining_table"),
        Task("pick_place", "put the cereal box on the table", "cereal_box", "cereal_box", "food",
             "dining_table", "pantry_top"),
    )

    def ask(q):
        return Answer(q.stage, "these", tasks=tasks if q.stage == Stage.TASK else ())

    robot = make(vocabulary, task_ask=True)
    step = robot.act(type1_observation(), catalog, ask, Budget(5))
    assert step.task_stage.asked and step.task_stage.final == tasks[1:]
    assert [(g.object_id, g.receptacle) for g in step.assistance.goals] == [
        ("banana", "kitchen_counter"), ("cereal_box", "dining_table")]


def test_ask_rl_learns_whether_a_question_could_change_a_t(catalog, vocabulary):
    from pact_drake.reasoning.ask_policy import question_needed
    from pact_drake.reasoning.methods import make_robot

    def ask(q):
        return Answer(q.stage, "these", tasks=() if q.stage == Stage.INTENT else (
            Task("pick_place", "put the banana on the dining table", "banana", "banana",
                 "fruit", "kitchen_counter", "dining_table"),))

    def records(rule: str, task_ask: bool, score: float, before: float = 0.0,
                task_label: bool = True) -> tuple[tuple[bool, bool], tuple[bool, bool]]:
        robot = make(vocabulary, intent_ask=True, task_ask=task_ask, feedback="each_step")
        robot.intent_policy.ask_labels = robot.task_policy.ask_labels = rule
        step = robot.act(type1_observation(), catalog, ask, Budget(5))
        assert step.intent_stage.asked and step.task_stage.asked == task_ask
        robot.learn(step, Feedback(False, (), (), score, intent_ask_needed=True,
                                   task_ask_needed=task_label,
                                   assistance_before_task_ask=before))
        return robot.intent_policy.records[-1], robot.task_policy.records[-1]

    # the intents were wrong, but the task answer set A_t to 1: no intent question could
    # have changed it, so the assistance rule prices it as unneeded
    assert records("assistance", task_ask=True, score=1.0)[0] == (True, False)
    # controls: the judge's label; no task question; A_t still 0 after the task answer
    assert records("judge", task_ask=True, score=1.0)[0] == (True, True)
    assert records("assistance", task_ask=False, score=1.0)[0] == (True, True)
    assert records("assistance", task_ask=True, score=0.0)[0] == (True, True)
    # task stage: a right but incomplete kept set (the judge: not needed) would have
    # scored A_t = 0, so the question was needed; a set that scored 1 did not need it
    assert records("assistance", task_ask=True, score=1.0, task_label=False)[1] == (True, True)
    assert records("judge", task_ask=True, score=1.0, task_label=False)[1] == (True, False)
    assert records("assistance", task_ask=False, score=1.0, before=1.0,
                   task_label=False)[1] == (False, False)
    with pytest.raises(ValueError, match="unknown ask_labels rule 'x'"):
        question_needed("x", Stage.TASK, Feedback(False, (), (), 0.0, False, False), False)
    # ASK-RL prices questions by A_t; the classifiers learn from the judge's labels
    robots = {m: make_robot(m, CONFIG, 0, vocabulary=vocabulary)
              for m in ("ASK-RL", "ASK-SFT", "ASK-L2D", "ASK-Conformal")}
    rules = {m: {r.intent_policy.ask_labels, r.task_policy.ask_labels}
             for m, r in robots.items()}
    assert rules == {"ASK-RL": {"assistance"}, "ASK-SFT": {"judge"}, "ASK-L2D": {"judge"},
                     "ASK-Conformal": {"judge"}}


def test_type2_brings_objects_to_the_person(catalog, vocabulary):
    robot = make(vocabulary)
    obs = type2_observation()
    step = robot.act(obs, catalog, silent, Budget(0))
    assert step.assistance.goals
    handover = {g.receptacle for g in step.assistance.goals}
    assert len(handover) == 1
    rec = catalog.receptacle(handover.pop())
    assert rec.room == obs.person_room
    best = min((r for r in catalog.receptacles if r.room == obs.person_room
                and r.kind not in CONFIG.handover_excluded_kinds),
               key=lambda r: math.hypot(r.center[0] - obs.person_xy[0],
                                        r.center[1] - obs.person_xy[1]))
    assert rec.id == best.id
    assert all(g.kind == "bring_to_person" for g in step.assistance.goals)


def _run_days(robot: Robot, catalog, days: int = 2):
    decisions = []
    for day in range(days):
        budget = Budget(2)
        for hour, obs_fn in ((9, type1_observation), (14, type2_observation),
                             (17, type1_observation)):
            step = robot.act(obs_fn(day=day, hour=hour), catalog, silent, budget)
            good = step.intent_stage.candidates[0].candidate.id  # the top proposal is right
            robot.learn(step, feedback_for(step, good, {"banana", "red_book", "cereal_box"}))
            decisions.append([(type(s.candidate).__name__, s.score, s.kept)
                              for s in step.intent_stage.candidates + step.task_stage.candidates])
        stats = robot.end_of_day(day)
    return decisions, stats


def test_learning_same_seed_same_decisions(catalog, vocabulary):
    a, stats = _run_days(make(vocabulary, seed=5), catalog)
    b, _ = _run_days(make(vocabulary, seed=5), catalog)
    assert a == b
    assert stats["intent_head/trained"] == 1.0 and stats["task_head/trained"] == 1.0
    assert stats["history_records"] == 6.0 and stats["seconds"] < 10.0
    assert stats["intent_policy/days"] == 2.0


def test_learn_records_policies_and_history(catalog, vocabulary):
    robot = make(vocabulary, feedback="each_step")
    step = robot.act(type1_observation(), catalog, silent, Budget(1))
    fb = feedback_for(step, step.intent_stage.candidates[0].candidate.id, set())
    robot.learn(step, fb)
    assert robot.intent_policy.records == [(False, fb.intent_ask_needed)]
    assert robot.task_policy.records == [(False, fb.task_ask_needed)]
    rec = robot.history.records[-1]
    assert rec.intent_id == step.intent_stage.candidates[0].candidate.id and rec.intent_confirmed
    bad = Feedback(True, (), (), 1.0, False, False, intent_candidate_labels=(True,))
    with pytest.raises(ValueError, match="intent_candidate_labels has 1 labels"):
        robot.learn(step, bad)


def test_checkpoint_round_trip_and_refusal(tmp_path, catalog, vocabulary):
    robot = make(vocabulary, seed=2)
    _run_days(robot, catalog, days=1)
    robot.save(tmp_path / "ckpt")
    fresh = make(vocabulary, seed=99)
    fresh.load(tmp_path / "ckpt")
    obs = type1_observation(day=1, hour=10)
    s1 = robot.act(obs, catalog, silent, Budget(0))
    s2 = fresh.act(obs, catalog, silent, Budget(0))
    assert [c.score for c in s1.intent_stage.candidates] == [
        c.score for c in s2.intent_stage.candidates]
    assert s1.task_stage.final == s2.task_stage.final
    assert len(fresh.history) == len(robot.history) == 3

    other = Robot(RobotConfig(intent_hidden=16), ScriptedPolicy(False), ScriptedPolicy(False),
                  0, vocabulary=vocabulary)
    with pytest.raises(CheckpointError, match="intent_hidden"):
        other.load(tmp_path / "ckpt")
    path = tmp_path / "ckpt" / "robot.pt"
    data = torch.load(path, weights_only=True)
    data["intent_head"]["model"]["net.0.weight"] = torch.zeros(3, 3)
    torch.save(data, path)
    with pytest.raises(CheckpointError, match="intent_head"):
        make(vocabulary).load(tmp_path / "ckpt")
    data["version"] = 0
    torch.save(data, path)
    with pytest.raises(CheckpointError, match="version"):
        make(vocabulary).load(tmp_path / "ckpt")


def test_history_file_resumes(tmp_path, catalog, vocabulary):
    path = tmp_path / "run" / "history.jsonl"
    robot = make(vocabulary, history_path=path)
    _run_days(robot, catalog, days=1)
    assert len(path.read_text().splitlines()) == 3
    resumed = make(vocabulary)
    resumed.history.load(path)
    assert resumed.history.records == robot.history.records


def test_intention_agnostic_and_context_agnostic(catalog, vocabulary):
    robot = make(vocabulary, use_intent_stage=False)
    step = robot.act(type1_observation(), catalog, silent, Budget(1))
    assert step.intent_stage.candidates == () and step.intent_stage.final == ()
    assert step.task_stage.candidates and step.assistance.goals
    assert robot.intent_policy.contexts == []
    robot.learn(step, feedback_for(step, "", {"banana"}))

    blind = make(vocabulary, use_history=False, use_persona=False)
    _run_days(blind, catalog, days=1)
    step = blind.act(type1_observation(day=1), catalog, silent, Budget(1))
    assert step.state.retrieved == () and step.state.inferred_profile == ""

    seeing = make(vocabulary)
    _run_days(seeing, catalog, days=1)
    step = seeing.act(type1_observation(day=1), catalog, silent, Budget(1))
    assert step.state.retrieved and step.state.inferred_profile


def test_methods_registry(catalog, vocabulary):
    methods = pytest.importorskip("pact_drake.reasoning.methods")
    names = set(methods.list_methods())
    assert {"No-Ask", "ASK-RL", "ASK-SFT", "ASK-L2D", "ASK-Conformal", "Oracle-Ask",
            "Direct-Finetuning", "Random", "Oracle", "Intention-Agnostic",
            "Human-Context-Agnostic"} <= names
    with pytest.raises(ValueError, match="valid methods: .*ASK-RL"):
        methods.make_robot("Nope", CONFIG, 0)
    pytest.importorskip("pact_drake.reasoning.policies.no_ask")
    need = Need(Intent("prepare_breakfast", "prepare breakfast"), (
        Task("pick_place", "bowl", "white_bowl", "bowl", "kitchenware", "dining_table",
             "kitchen_counter"),
        Task("pick_place", "banana", "banana", "banana", "fruit", "kitchen_counter",
             "dining_table"),
    ), CollaborationType.PICK_PLACE)
    with pytest.raises(ValueError, match="must not receive the oracle"):
        methods.make_robot("No-Ask", CONFIG, 0, oracle=lambda: need)
    oracle = methods.make_robot("Oracle", CONFIG, 0, oracle=lambda: need,
                                vocabulary=vocabulary)
    step = oracle.act(type1_observation(), catalog, silent, Budget(1))
    assert step.intent_stage.final == (need.intent,)
    assert step.task_stage.final == need.tasks[1:]
    rand = methods.make_robot("Random", CONFIG, 0, vocabulary=vocabulary)
    step = rand.act(type1_observation(), catalog, silent, Budget(1))
    for stage in (step.intent_stage, step.task_stage):  # p = 0.5 each, at least one kept
        assert 1 <= sum(s.kept for s in stage.candidates) < len(stage.candidates)
    direct = methods.make_robot("Direct-Finetuning", CONFIG, 0, vocabulary=vocabulary)
    step = direct.act(type1_observation(), catalog, silent, Budget(1))
    assert sum(s.kept for s in step.intent_stage.candidates) == 1
    assert sum(s.kept for s in step.task_stage.candidates) == CONFIG.type1_remaining_tasks
    assert not step.intent_stage.asked and not step.task_stage.asked
    assert np.isfinite([s.score for s in step.task_stage.candidates]).all()


def test_oracle_ask_asks_exactly_when_a_question_puts_a_t_right(catalog, vocabulary):
    methods = pytest.importorskip("pact_drake.reasoning.methods")
    from pact_drake.human.judge import assistance_correct
    from pact_drake.reasoning.baselines import kept_set_mismatch

    obs = type1_observation()
    probe = make(vocabulary).act(obs, catalog, silent, Budget(0))
    kept = [s.candidate for s in probe.intent_stage.candidates if s.kept]
    kept_tasks = tuple(s.candidate for s in probe.task_stage.candidates if s.kept)
    first = Task("pick_place", "bowl", "white_bowl", "bowl", "kitchenware", "dining_table",
                 "kitchen_counter")
    right = Need(kept[0], (first, *kept_tasks), CollaborationType.PICK_PLACE)
    with pytest.raises(ValueError, match="judge"):
        methods.make_robot("Oracle-Ask", CONFIG, 0, oracle=lambda: right)
    robot = methods.make_robot("Oracle-Ask", CONFIG, 0, oracle=lambda: right,
                               judge=assistance_correct, vocabulary=vocabulary)
    step = robot.act(obs, catalog, silent, Budget(2))
    assert not step.intent_stage.asked and not step.task_stage.asked
    # a wrong intent with the right tasks: A_t is 1 without a question, none is asked
    wrong_intent = Need(vocabulary.get("make_coffee").as_intent(), right.tasks,
                        CollaborationType.PICK_PLACE)
    robot = methods.make_robot("Oracle-Ask", CONFIG, 0, oracle=lambda: wrong_intent,
                               judge=assistance_correct, vocabulary=vocabulary)
    step = robot.act(obs, catalog, silent, Budget(2))
    assert not step.intent_stage.asked and not step.task_stage.asked
    # other remaining tasks: one question, after which A_t is 1
    others = tuple(s.candidate for s in probe.task_stage.candidates if not s.kept)[:2]
    wrong = Need(wrong_intent.intent, (first, *others), CollaborationType.PICK_PLACE)
    robot = methods.make_robot("Oracle-Ask", CONFIG, 0, oracle=lambda: wrong,
                               judge=assistance_correct, vocabulary=vocabulary)

    def answer(q):
        if q.stage == Stage.INTENT:
            return Answer(q.stage, "", intent=wrong.intent)
        return Answer(q.stage, "", tasks=wrong.tasks[1:])

    step = robot.act(obs, catalog, answer, Budget(2))
    assert step.intent_stage.asked + step.task_stage.asked == 1
    assert assistance_correct(step.task_stage.final, wrong, catalog)
    assert robot.intent_policy.name == "oracle_ask"
    assert {"hindsight_none", "hindsight_intent"} <= set(step.intent_stage.policy_info)
    assert kept_set_mismatch(probe_ctx(probe, Stage.INTENT), right, catalog) is False
    assert kept_set_mismatch(probe_ctx(probe, Stage.INTENT), wrong, catalog) is True


def probe_ctx(step: RobotStep, stage: str):
    from pact_drake.reasoning.ask_policy import AskContext

    record = step.intent_stage if stage == Stage.INTENT else step.task_stage
    return AskContext(stage=stage, state=step.state, candidates=record.candidates,
                      budget_left=0, budget_total=0)


def test_unknown_answered_intent_grounds_the_nearest_vocabulary_intent(catalog, vocabulary):
    free_text = Intent("not_in_vocabulary", "make a cup of coffee")

    def ask(q):
        return Answer(q.stage, "coffee", intent=free_text if q.stage == Stage.INTENT else None)

    step = make(vocabulary, intent_ask=True).act(type1_observation(), catalog, ask, Budget(2))
    assert step.intent_stage.final == (free_text,)
    kinds = [s.candidate.object_kind for s in step.task_stage.candidates]
    coffee = {"coffee_can", "mug", "tumbler", "pitcher", "water_bottle", "sugar_box"}
    assert kinds and sum(k in coffee for k in kinds) >= 0.5 * len(kinds)
