"""The metrics measure what PACT measures, on real none-fidelity runs.

* U recomputed from ``records.jsonl`` by the paper's definition (A_t = the
  final task set is non-empty, all right, all remaining tasks covered;
  U = sum A_t / (T + K)) equals ``metrics/summary.json``'s, for every method.
* Intention-Agnostic and Random (p = 0.5) are scored on tasks; accept-all
  (the old Random) does not beat No-Ask's task accuracy (the judge cannot be gamed).
* Oracle-Ask is a ceiling: its U is at least every asking method's on the same
  seeds, and each of its days reaches the :func:`plan_day` optimum of the
  hindsight values it recorded; :func:`plan_day` is the exhaustive optimum.
* Question costs reach meta.json and U_w (U_w != U when they differ).
* Feedback timing: within a day (``end_of_day``) the history has no verdicts.
"""

from __future__ import annotations

import itertools
import json
from pathlib import Path

import numpy as np
import pytest
from pact_drake.reasoning.policies.oracle_ask import StepOptions, plan_day

from pact_drake.run.episode import run_episode
from pact_drake.run.protocol import plan_protocol
from pact_drake.scenario import load_scenario

ASKING = ("No-Ask", "ASK-RL", "ASK-SFT", "ASK-L2D", "ASK-Conformal")
METHODS = (*ASKING, "Oracle-Ask", "Random", "Intention-Agnostic")
DAYS, STEPS = 2, 6


def _records(run: Path) -> list[dict]:
    return [json.loads(line) for line in (run / "records.jsonl").read_text().splitlines()]


def _paper_u(records: list[dict]) -> float:
    score, questions = 0.0, 0
    for r in records:
        fb, final = r["feedback"], r["task_stage"]["final"]
        a = bool(final) and all(fb["task_correct"]) and all(fb["task_recall"])
        assert float(a) == fb["assistance_score"]
        score += a
        questions += int(r["intent_stage"]["asked"]) + int(r["task_stage"]["asked"])
    return score / (len(records) + questions)


@pytest.fixture(scope="module")
def sweep(tmp_path_factory) -> dict[tuple[int, str], Path]:
    """Both types, one setting, seed 0: every method of METHODS, DAYS x STEPS steps."""
    root = tmp_path_factory.mktemp("sweep")
    out = {}
    for spec in plan_protocol(list(METHODS), ["same_person_same_scene"], [1, 2], [0],
                              days=DAYS, steps_per_day=STEPS, fidelity="none"):
        run_episode(spec.load(), root / spec.run_name, progress=False, resume=False)
        out[(spec.collaboration, spec.method)] = root / spec.run_name
    return out


def _summary(run: Path) -> dict:
    return json.loads((run / "metrics" / "summary.json").read_text())


@pytest.mark.slow
def test_u_recomputed_from_records_equals_the_summary(sweep):
    for (t, method), run in sweep.items():
        records = _records(run)
        assert len(records) == DAYS * STEPS
        assert _paper_u(records) == pytest.approx(_summary(run)["utility"], abs=1e-9), (t, method)


@pytest.mark.slow
def test_random_and_intention_agnostic_are_baselines_as_the_paper_lists_them(sweep):
    """Intention-Agnostic has no intent stage and is scored on its tasks (its A_t is the
    task verdict: test above); Random keeps each candidate with probability 0.5, at least
    one per stage. An exactly right task set is rare for both (Random: about 1 Type 1
    step in 60), so their U > 0 shows over the whole protocol, not in these few steps."""
    for t in (1, 2):
        s = _summary(sweep[(t, "Intention-Agnostic")])
        assert s["intent_accuracy"] == 0.0 and s["label_intent_ask_needed"] != \
            s["label_intent_ask_needed"]  # NaN: no intent stage
        records = _records(sweep[(t, "Random")])
        for stage in ("intent_stage", "task_stage"):
            kept = [sum(c["kept"] for c in r[stage]["candidates"]) for r in records]
            total = [len(r[stage]["candidates"]) for r in records]
            assert all(k >= 1 for k, n in zip(kept, total, strict=True) if n), (t, stage)
            assert 0.3 < sum(kept) / sum(total) < 0.7, (t, stage)


@pytest.mark.slow
def test_oracle_ask_is_a_ceiling_and_reaches_its_day_optimum(sweep):
    for t in (1, 2):
        top = _summary(sweep[(t, "Oracle-Ask")])["utility"]
        for method in ASKING:
            assert top >= _summary(sweep[(t, method)])["utility"] - 1e-9, (t, method)
        records = _records(sweep[(t, "Oracle-Ask")])
        budget = load_scenario(sweep[(t, "Oracle-Ask")] / "scenario.yaml").episode.ask_budget
        for day in range(DAYS):
            recs = [r for r in records if r["day"] == day]
            options = [StepOptions(r["intent_stage"]["policy_info"]["hindsight_none"],
                                   r["intent_stage"]["policy_info"]["hindsight_intent"])
                       for r in recs]
            plan = plan_day(options, budget=budget)
            assert _paper_u(recs) == pytest.approx(plan.utility, abs=1e-9), (t, day)


def test_plan_day_is_the_exhaustive_optimum():
    rng = np.random.default_rng(0)
    for _ in range(60):
        n, budget = int(rng.integers(1, 6)), int(rng.integers(0, 4))
        steps = [StepOptions(float(rng.integers(2)), float(rng.integers(2))) for _ in range(n)]
        best = 0.0
        for choice in itertools.product(((0, 0), (1, 0), (0, 1), (1, 1)), repeat=n):
            k = sum(a + b for a, b in choice)
            if k > budget:
                continue
            score = sum({(0, 0): s.none, (1, 0): s.intent, (0, 1): s.task,
                         (1, 1): s.both}[c] for s, c in zip(steps, choice, strict=True))
            best = max(best, score / (n + k))
        plan = plan_day(steps, budget)
        assert plan.utility == pytest.approx(best)
        assert plan.questions <= budget
    # ties: an intent question that suffices is preferred at equal cost; a dearer one is not
    assert plan_day([StepOptions(0.0, 1.0)], 1).asks == ((True, False),)
    assert plan_day([StepOptions(0.0, 1.0)], 1, costs=(2.0, 1.0)).asks == ((False, True),)
    assert plan_day([StepOptions(1.0, 0.0)], 2).asks == ((False, False),)


@pytest.mark.slow
def test_accept_all_does_not_beat_no_ask(tmp_path):
    """Keeping every candidate (the old Random) cannot game the judge."""
    from pact_drake.reasoning.baselines import AcceptAllSelection
    from pact_drake.reasoning.config import RobotConfig
    from pact_drake.reasoning.methods import _policies, _robot

    def accept_all(episode):
        config = RobotConfig()
        return _robot(config, 0, _policies("no_ask", config, 0), "Accept-All",
                      selection=AcceptAllSelection())

    for t in (1, 2):
        (spec,) = plan_protocol(["No-Ask"], ["same_person_same_scene"], [t], [0], days=DAYS,
                                steps_per_day=STEPS, fidelity="none")
        base = run_episode(spec.load(), tmp_path / f"no_ask{t}", progress=False,
                           resume=False).summary
        res = run_episode(spec.load(), tmp_path / f"all{t}", progress=False, resume=False,
                          robot_factory=accept_all).summary
        # the claim: no higher task accuracy; every extra prediction counts as
        # wrong, so its precision is no higher either. The robot starts from a generic
        # prior, so No-Ask can score 0 on a short run; keeping every candidate may then
        # hit one need by chance: at most one step's worth (1 / steps) is allowed.
        one_step = 1.0 / (DAYS * STEPS) + 1e-12
        assert res["task_accuracy"] <= base["task_accuracy"] + one_step, t
        assert res["task_precision"] <= base["task_precision"] + one_step, t


@pytest.mark.slow
def test_question_costs_reach_meta_and_the_weighted_utility(tmp_path):
    (spec,) = plan_protocol(["Oracle-Ask"], ["same_person_same_scene"], [1], [0], days=1,
                            steps_per_day=STEPS, fidelity="none",
                            overrides=["episode.c_ask_intent=0.5", "episode.c_ask_task=2"])
    result = run_episode(spec.load(), tmp_path / "run", progress=False, resume=False)
    meta = json.loads((tmp_path / "run" / "meta.json").read_text())
    assert meta["question_costs"] == {"intent": 0.5, "task": 2.0}
    assert meta["feedback"] == "end_of_day"
    s = result.summary
    assert s["questions"] > 0
    expected = s["assistance"] * s["steps"] / (
        s["steps"] + 0.5 * s["questions_intent"] + 2.0 * s["questions_task"])
    assert s["utility_weighted"] == pytest.approx(expected)
    assert s["utility_weighted"] != pytest.approx(s["utility"])


def test_end_of_day_history_has_no_verdicts_within_the_day():
    from pact_drake.reasoning.ask_policy import Budget
    from pact_drake.reasoning.config import RobotConfig
    from pact_drake.reasoning.robot import Robot

    from pact_drake.world import Answer, Feedback
    from tests.fixtures.robot_inputs import ScriptedPolicy, scene, type1_observation

    def robot(feedback: str) -> Robot:
        return Robot(RobotConfig(), ScriptedPolicy(False), ScriptedPolicy(False), 0,
                     feedback=feedback)

    catalog = scene()
    late, early = robot("end_of_day"), robot("each_step")
    for r in (late, early):
        step = r.act(type1_observation(hour=9), catalog, lambda q: Answer(q.stage, ""),
                     Budget(1))
        labels_i = tuple(True for _ in step.intent_stage.candidates)
        labels_t = tuple(True for _ in step.task_stage.candidates)
        r.learn(step, Feedback(True, labels_t, (), 1.0, False, False, labels_i, labels_t))
    assert not late.history.records[0].judged and early.history.records[0].judged
    assert "assistance" not in late.history.records[0].describe()
    assert late.history.records[0].intent_id is None  # the judge's approval waits
    assert early.history.records[0].intent_id is not None
    assert late.intent_head.scorer.rows == [] and early.intent_head.scorer.rows != []
    late.end_of_day(0)
    assert late.history.records[0] == early.history.records[0]
    with pytest.raises(ValueError, match="feedback must be one of"):
        robot("hourly")


def test_direct_prompting_sees_history_and_records_its_fallbacks():
    from pact_drake.reasoning.ask_policy import Budget
    from pact_drake.reasoning.backends.base import BackendError, ChatResponse
    from pact_drake.reasoning.config import RobotConfig
    from pact_drake.reasoning.methods import make_robot

    from pact_drake.world import Answer, Feedback
    from tests.fixtures.robot_inputs import scene, type1_observation

    class Backend:
        model_id, supports_vision = "fake", False

        def __init__(self) -> None:
            self.prompts: list[str] = []
            self.fail = False

        def complete(self, request):
            if self.fail:
                raise BackendError("server down")
            self.prompts.append(request.messages[-1]["content"])
            return ChatResponse(text="nothing useful", prompt_tokens=1, completion_tokens=1,
                                latency_s=0.0)

    backend, catalog = Backend(), scene()
    robot = make_robot("Direct-Prompting", RobotConfig(), 0, backend=backend)
    silent = lambda q: Answer(q.stage, "")  # noqa: E731
    step = robot.act(type1_observation(day=0, hour=9), catalog, silent, Budget(1), "Ann")
    info = step.intent_stage.policy_info
    assert info["fallback"] == "parse_failure"
    assert info["llm_model"] == "fake" and info["calls"] == len(backend.prompts) >= 1
    robot.learn(step, Feedback(False, (), (), 0.0, True, True))
    robot.end_of_day(0)
    step = robot.act(type1_observation(day=1, hour=9), catalog, silent, Budget(1), "Ann")
    assert step.state.retrieved and any("Earlier:" in p for p in backend.prompts[-2:])
    backend.fail = True
    step = robot.act(type1_observation(day=1, hour=10), catalog, silent, Budget(1), "Ann")
    info = step.intent_stage.policy_info
    assert info["fallback"] == "backend_error" and "server down" in info["backend_error"]
    assert info["calls"] == 1 and "llm_model" not in info  # counted per step; none answered
