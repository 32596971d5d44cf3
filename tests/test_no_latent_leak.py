"""The robot cannot read the person's latent need.

1. ``Robot.act`` takes no Need (signature and annotations).
2. A Need carrying unique marker strings drives an observation the way the
   episode builds it (from the first task only); the robot acts with an ask
   callback that returns NOTHING, learns from feedback, saves a checkpoint;
   no marker appears in anything the robot received, produced or stored.
3. No module under reasoning/ imports human/ (or Drake).
"""

from __future__ import annotations

import ast
import inspect
import json
import typing
from pathlib import Path

from pact_drake.world import (
    Answer,
    CollaborationType,
    Feedback,
    Intent,
    Need,
    Observation,
    Question,
    Task,
    to_jsonable,
)
from reasoning.ask_policy import Budget
from reasoning.config import RobotConfig
from reasoning.robot import Robot
from reasoning.vocabulary import load_vocabulary
from tests.reasoning_fixtures import ScriptedPolicy, scene

ALLOWED_PACT_DRAKE = {"pact_drake", "pact_drake.world", "pact_drake.embedding"}
REASONING = Path(__file__).resolve().parents[1] / "reasoning"
MARKERS = ("QX7_INTENT_ID", "QX7 secret intent text", "QX7_TASK_TWO", "QX7_TASK_THREE",
           "QX7_MOTION")


def marked_need() -> Need:
    first = Task("pick_place", "pick up the bowl from the kitchen counter and put it on the "
                 "dining table", "white_bowl", "bowl", "kitchenware", "dining_table",
                 "kitchen_counter")
    return Need(
        intent=Intent(MARKERS[0], MARKERS[1]),
        tasks=(
            first,
            Task("pick_place", f"{MARKERS[2]} banana", "banana", "banana", "fruit",
                 "kitchen_counter", "dining_table", motion=MARKERS[4]),
            Task("pick_place", f"{MARKERS[3]} cereal", "cereal_box", "cereal_box", "food",
                 "dining_table", "pantry_top", motion=MARKERS[4]),
        ),
        collaboration=CollaborationType.PICK_PLACE,
    )


def observe(need: Need, day: int, hour: int) -> Observation:
    """What the episode shows the robot: the first task only."""
    first = need.tasks[0]
    return Observation(day=day, hour=hour, scene="apartment", collaboration=need.collaboration,
                       person_room="kitchen", activity="pick_place",
                       moved_object=first.object_id, moved_from=first.source,
                       moved_to=first.receptacle, interacted=None, held_object=None,
                       task_text=first.text, person_xy=(1.0, 1.0))


def test_act_signature_takes_no_need():
    sig = inspect.signature(Robot.act)
    assert list(sig.parameters) == ["self", "observation", "catalog", "ask", "budget",
                                    "person_label"]
    hints = typing.get_type_hints(Robot.act)
    for name, hint in hints.items():
        assert "Need" not in repr(hint), name
    for method in ("learn", "end_of_day", "save", "load"):
        for hint in typing.get_type_hints(getattr(Robot, method)).values():
            assert "Need" not in repr(hint), method


def _scan(obj, where: str, found: list[str]) -> None:
    text = json.dumps(to_jsonable(obj), default=repr)
    for m in MARKERS:
        if m in text:
            found.append(f"{m} in {where}")


def test_no_marker_reaches_the_robot(tmp_path):
    need = marked_need()
    questions: list[Question] = []

    def ask_nothing(q: Question) -> Answer:
        questions.append(q)
        return Answer(stage=q.stage, text="")

    intent_policy, task_policy = ScriptedPolicy(True), ScriptedPolicy(True)
    robot = Robot(RobotConfig(epochs=10, min_training_examples=2), intent_policy, task_policy,
                  seed=0, vocabulary=load_vocabulary(), history_path=tmp_path / "h.jsonl")
    catalog = scene()
    found: list[str] = []
    for day in range(2):
        budget = Budget(4)
        for hour in (9, 12):
            step = robot.act(observe(need, day, hour), catalog, ask_nothing, budget)
            assert step.intent_stage.asked and step.intent_stage.answer == Answer("intent", "")
            _scan([step.intent_stage, step.task_stage, step.assistance, step.state],
                  f"RobotStep day {day} {hour}", found)
            _scan({k: v for k, v in step.internals.items() if k != "catalog"},
                  "RobotStep.internals", found)
            labels_i = tuple(False for _ in step.intent_stage.candidates)
            labels_t = tuple(s.candidate.object_id == "banana" for s in step.task_stage.candidates)
            robot.learn(step, Feedback(False, labels_t, (), 0.0, True, True, labels_i, labels_t))
        robot.end_of_day(day)
    _scan([c for c in intent_policy.contexts + task_policy.contexts], "AskContexts", found)
    _scan(questions, "questions", found)
    _scan(robot.history.records, "history", found)
    robot.save(tmp_path / "ckpt")
    for path in [tmp_path / "h.jsonl", *sorted((tmp_path / "ckpt").iterdir())]:
        blob = path.read_bytes()
        for m in MARKERS:
            if m.encode() in blob:
                found.append(f"{m} in {path.name}")
    assert len(intent_policy.contexts) == 4 and len(task_policy.contexts) == 4
    assert not found, found


def _imports(path: Path) -> set[str]:
    tree = ast.parse(path.read_text(), filename=str(path))
    names: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names.add(node.module)
        elif isinstance(node, ast.Call) and getattr(node.func, "attr", "") == "import_module":
            if node.args and isinstance(node.args[0], ast.Constant):
                names.add(str(node.args[0].value))
    return names


def test_reasoning_never_imports_human_or_drake():
    files = sorted(REASONING.rglob("*.py"))
    assert len(files) > 5
    bad = []
    for path in files:
        for name in _imports(path):
            root = name.split(".")[0]
            if root in ("human", "pydrake", "planners") or (
                    root == "pact_drake" and name not in ALLOWED_PACT_DRAKE):
                bad.append(f"{path.relative_to(REASONING.parent)} imports {name}")
    assert not bad, bad


def test_scan_detects_a_marker_when_the_person_answers():
    """Positive control: the same scan does see the need once the person tells it."""
    need = marked_need()

    def ask_truth(q: Question) -> Answer:
        return Answer(stage=q.stage, text="", intent=need.intent if q.stage == "intent" else None)

    robot = Robot(RobotConfig(), ScriptedPolicy(True), ScriptedPolicy(False), seed=0,
                  vocabulary=load_vocabulary())
    step = robot.act(observe(need, 0, 9), scene(), ask_truth, Budget(1))
    found: list[str] = []
    _scan([step.intent_stage, step.task_stage], "RobotStep", found)
    assert any(MARKERS[0] in f for f in found)
