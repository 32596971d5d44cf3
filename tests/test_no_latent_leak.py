"""The robot cannot read the person's latent need.

1. ``Robot.act`` takes no Need (signature and annotations).
2. A Need carrying unique marker strings drives an observation the way the
   episode builds it (from the first task only); the robot acts with an ask
   callback that returns NOTHING, learns from feedback, saves a checkpoint;
   no marker appears in anything the robot received, produced or stored.
3. Through the real path (``Episode.step``: the person's need, the embodiment's
   perception, the robot with a recording fake LLM backend), for both types and
   fidelities ``none`` and ``kinematic``: two runs with the same seed and first
   task but different latent needs (another intent id and marked text, other
   remaining tasks) give the robot identical inputs before it acts (observation,
   catalog, retrieved history and persona, every prompt) and no marker reaches
   it before day end; a deliberately leaky perception stub makes the check fail.
4. No module under reasoning/ imports human/ (or Drake); none under human/
   imports reasoning/.
"""

from __future__ import annotations

import ast
import inspect
import json
import typing
from pathlib import Path

import pytest
from pact_drake.reasoning.ask_policy import Budget
from pact_drake.reasoning.config import RobotConfig
from pact_drake.reasoning.robot import Robot
from pact_drake.reasoning.vocabulary import load_vocabulary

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
from tests.fixtures.robot_inputs import ScriptedPolicy, scene

# serial_memo: a cache of serial forms, with no data of its own (it imports nothing of
# the project).
ALLOWED_PACT_DRAKE = {"pact_drake", "pact_drake.world", "pact_drake.embedding",
                      "pact_drake.serial_memo"}
MAPPED = ("human", "reasoning", "planners", "models")  # installed as pact_drake.<name>
REASONING = Path(__file__).resolve().parents[1] / "reasoning"
HUMAN = Path(__file__).resolve().parents[1] / "human"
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
    # feasibility: the embodiment's check of a goal against the catalog (Goal, SceneCatalog).
    assert list(sig.parameters) == ["self", "observation", "catalog", "ask", "budget",
                                    "person_label", "feasibility"]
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


def _package(name: str) -> str:
    """The repository package an import names: ``pact_drake.human.x`` (installed name) and
    ``human.x`` (the old top-level one) are both ``human``."""
    parts = name.split(".")
    if parts[0] == "pact_drake" and len(parts) > 1 and parts[1] in MAPPED:
        return parts[1]
    return parts[0]


def _reasoning_violations(path: Path) -> list[str]:
    out = []
    for name in sorted(_imports(path)):
        package = _package(name)
        if package in ("human", "pydrake", "planners") or (
                package == "pact_drake" and name not in ALLOWED_PACT_DRAKE):
            out.append(f"{path.name} imports {name}")
    return out


def _human_violations(path: Path) -> list[str]:
    return [f"{path.name} imports {name}" for name in sorted(_imports(path))
            if _package(name) == "reasoning"]


def test_reasoning_never_imports_human_or_drake():
    files = sorted(REASONING.rglob("*.py"))
    assert len(files) > 5
    bad = [line for path in files for line in _reasoning_violations(path)]
    assert not bad, bad


def test_the_import_scans_catch_a_forbidden_import(tmp_path):  # positive controls
    robot, person = tmp_path / "robot.py", tmp_path / "person.py"
    robot.write_text("from pact_drake.reasoning import state\n"
                     "from pact_drake.human.judge import judge\nimport pydrake.math\n")
    person.write_text("from pact_drake.world import Need\n"
                      "def f():\n    from pact_drake.reasoning.robot import Robot\n")
    assert [line.split()[-1] for line in _reasoning_violations(robot)] == [
        "pact_drake.human.judge", "pydrake.math"]
    assert _human_violations(person) == ["person.py imports pact_drake.reasoning.robot"]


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


def test_human_never_imports_reasoning():
    files = sorted(HUMAN.rglob("*.py"))
    assert len(files) > 5
    bad = [line for path in files for line in _human_violations(path)]
    assert not bad, bad


# --------------------------------------------------------------------------
# The differential test through the real episode path
# --------------------------------------------------------------------------

PATH_MARKERS = ("ZQ9_LATENT_A", "ZQ9_LATENT_B", "zq9_other_intent")


class RecordingBackend:
    """A fake OpenAI-style backend: records every prompt, always says NoAsk."""

    model_id = "recording-fake"
    supports_vision = False

    def __init__(self) -> None:
        self.prompts: list[str] = []

    def complete(self, request):
        from pact_drake.reasoning.backends.base import ChatResponse

        self.prompts.append(json.dumps(request.to_json()["messages"], sort_keys=True))
        return ChatResponse(text="I do not need to ask a question.", prompt_tokens=1,
                            completion_tokens=1, latency_s=0.0)


def _variant(need: Need, catalog, which: str) -> Need:
    """The same first task; A: the real need with a marked intent text; B: another
    intent id and text and other remaining tasks (objects the real need does not use)."""
    import dataclasses

    if which == "A":
        return dataclasses.replace(need, intent=Intent(need.intent.id,
                                                       f"{need.intent.text} {PATH_MARKERS[0]}"))
    used = {t.object_id for t in need.tasks}
    others = [o for o in catalog.objects if o.id not in used]
    tasks = tuple(
        dataclasses.replace(t, object_id=o.id, object_kind=o.kind, object_category=o.category,
                            source=o.receptacle, text=f"{PATH_MARKERS[1]} {o.name}")
        for t, o in zip(need.tasks[1:], others, strict=False))
    return Need(Intent(PATH_MARKERS[2], f"{PATH_MARKERS[1]} secret intent"),
                (need.tasks[0], *tasks), need.collaboration)


def _run_path(tmp_path, collaboration: int, fidelity: str, which: str, steps: int,
              leaky: bool = False) -> dict:
    """``steps`` real steps of day 0; everything the robot receives before it acts."""
    import dataclasses

    from pact_drake.reasoning.methods import make_robot

    from pact_drake.run.episode import Episode
    from pact_drake.run.run_dir import RunDir
    from pact_drake.scenario import load_scenario
    from pact_drake.seeding import derive_seed

    scenario = load_scenario("default", [
        "random_seed=3", "episode.method=ASK-ZeroShot", f"episode.fidelity={fidelity}",
        f"episode.collaboration={collaboration}", "episode.days=1"])
    backend = RecordingBackend()

    def factory(ep):
        return make_robot("ASK-ZeroShot", RobotConfig(), derive_seed(ep.seed, "robot"),
                          backend=backend, feedback="end_of_day")

    episode = Episode(scenario, RunDir(tmp_path / f"{which}{int(leaky)}"), robot_factory=factory)
    person = episode.schedule[0].person
    human = episode.human(person)
    real_need_at = human.need_at
    human.need_at = lambda day, hour, catalog, ct: _variant(
        real_need_at(day, hour, catalog, ct), catalog, which)
    if leaky:  # a perception that reads the latent need: the check must catch it
        real_perform = episode.embodiment.perform

        def perform(scene, first, **kw):
            try:
                obs = real_perform(scene, first, **kw)
            except Exception:  # perception unavailable here: the episode's own fallback
                from pact_drake.run.perception import observe_task

                obs = observe_task(day=kw["day"], hour=kw["hour"], catalog=scene.catalog,
                                   collaboration=episode.collaboration, task=first)
                scene.apply_first_task(first)
            return dataclasses.replace(obs, task_text=f"{obs.task_text} "
                                                      f"{episode._current_need.intent.text}")

        episode.embodiment.perform = perform
    seen: dict[str, list] = {"inputs": [], "states": [], "prompts": backend.prompts}
    real_act = episode.robot.act

    def act(observation, catalog, ask, budget, person_label="", **kwargs):
        # kwargs: the embodiment's feasibility check (a Goal and the robot's own catalog in,
        # a verdict out; its inputs are recorded through the goals the robot infers).
        seen["inputs"].append(json.dumps(to_jsonable([observation, catalog, person_label]),
                                         sort_keys=True, default=repr))
        step = real_act(observation, catalog, ask, budget, person_label, **kwargs)
        seen["states"].append(json.dumps(to_jsonable(step.state), sort_keys=True, default=repr))
        return step

    episode.robot.act = act
    for index in range(steps):
        record = episode.step(index)
        assert not record.intent_stage.asked and not record.task_stage.asked
    seen["history"] = [r.to_json() for r in episode.robot.history.records]
    seen["need_text"] = episode._current_need.intent.text
    return seen


def _leaks(a: dict, b: dict) -> list[str]:
    found = [f"{key} differ" for key in ("inputs", "states", "prompts", "history")
             if a[key] != b[key]]
    for run in (a, b):
        blob = json.dumps({k: run[k] for k in ("inputs", "states", "prompts", "history")})
        found += [f"{m} reached the robot" for m in PATH_MARKERS if m in blob]
    return found


PATH_CASES = [(1, "none"), (2, "none"),
              pytest.param(1, "kinematic", marks=pytest.mark.slow),
              pytest.param(2, "kinematic", marks=pytest.mark.slow)]


@pytest.mark.parametrize(("collaboration", "fidelity"), PATH_CASES)
def test_the_robot_sees_the_same_whatever_the_latent_need(tmp_path, collaboration, fidelity):
    steps = 3 if fidelity == "none" else 2
    a = _run_path(tmp_path, collaboration, fidelity, "A", steps)
    b = _run_path(tmp_path, collaboration, fidelity, "B", steps)
    assert PATH_MARKERS[0] in a["need_text"] and PATH_MARKERS[1] in b["need_text"]
    assert len(a["inputs"]) == steps and a["prompts"]
    assert not _leaks(a, b), _leaks(a, b)


def test_a_leaky_perception_is_caught(tmp_path):
    a = _run_path(tmp_path, 1, "none", "A", 1, leaky=True)
    b = _run_path(tmp_path, 1, "none", "B", 1, leaky=True)
    found = _leaks(a, b)
    assert "inputs differ" in found and any("reached the robot" in f for f in found)
