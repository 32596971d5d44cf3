"""Prompting ask policies: parsers, prompt contents, and a day of decisions on a real LLM.

Each policy decides at the 24 points of one synthetic day (12 hours x intent
and task stage) through the OpenAI client against a llama.cpp server running
SmolLM2-135M. Once the day's budget is spent a policy answers NoAsk without
calling the model. ``PACT_LLM_TEST_DECISIONS`` and
``PACT_LLM_TEST_MULTI_DECISIONS`` shorten the day for local work.
"""

from __future__ import annotations

import os

import pytest
from pact_drake.reasoning.ask_policy import AskContext
from pact_drake.reasoning.backends import CachedBackend
from pact_drake.reasoning.backends.openai_backend import OpenAIBackend
from pact_drake.reasoning.prompting import PROMPTING_POLICIES, PromptingConfig, fallback_ask
from pact_drake.reasoning.prompting.parse import (
    parse_decision,
    parse_numbered,
    parse_prefixed,
    parse_remaining,
    parse_score,
)
from pact_drake.reasoning.prompting.prompts import system_message

from pact_drake.world import Stage
from tests.fixtures.llm_server import llm_server, run_day, synthetic_day  # noqa: F401

N_DECISIONS = int(os.environ.get("PACT_LLM_TEST_DECISIONS", "24"))
# Multi-step policies (5-19 calls a decision) run the first 8 decisions (4 hours, both
# stages) by default: a whole day of UoT takes ~2.5 min on idle cores. Set 24 for the day.
N_MULTI_DECISIONS = int(os.environ.get("PACT_LLM_TEST_MULTI_DECISIONS", "8"))
# Small answers keep a day of 19-call UoT decisions within a few minutes on 2 cores.
TEST_CONFIG = PromptingConfig(decision_max_tokens=16, step_max_tokens=24, score_max_tokens=3)


def _ctx(spec, budget_left=3, budget_total=4):
    return AskContext(
        spec.stage, spec.state, spec.candidates, budget_left, budget_total, spec.final_intents
    )


# ------------------------------------------------------------------- parsers


@pytest.mark.parametrize(
    ("text", "stage", "expected"),
    [
        ("I do not need to ask a question.", Stage.INTENT, False),
        ("  i DON'T need to ask a question", Stage.TASK, False),
        ('The robot should ask "What is your true intent?"', Stage.INTENT, True),
        ("Which tasks do you need?", Stage.TASK, True),
        ("Which tasks do you need?", Stage.INTENT, None),  # the other stage's question
        ("Ask.", Stage.INTENT, True),
        ("NoAsk", Stage.TASK, False),
        ("I do not need to ask a question. What is your true intent?", Stage.INTENT, None),
        ("The robot should not ask.", Stage.INTENT, None),
        ("", Stage.INTENT, None),
    ],
)
def test_parse_decision_is_strict(text, stage, expected):
    assert parse_decision(text, stage) is expected


def test_step_parsers():
    assert (
        parse_prefixed("Selected sub question: Is budget left?", "Selected sub question")
        == "Is budget left?"
    )
    assert parse_prefixed("**Focus**: x", "Focus") is None  # markup inside the label
    assert parse_prefixed("noise\nFocus - profile fit\n", "Focus") == "profile fit"
    assert parse_numbered("Q1: a\nQ3: c", "Q", 3) == ["a", None, "c"]
    assert [parse_score(t) for t in ("2", " 1 pts", "0.", "3", "score: 2")] == [2, 1, 0, None, None]
    assert parse_remaining("Remaining: Ask") == ("Ask",)
    assert parse_remaining("Remaining: NoAsk, Ask") == ("Ask", "NoAsk")
    assert parse_remaining("Remaining: maybe") is None
    assert parse_remaining("Ask") is None


def test_fallback_rule():
    spec = synthetic_day(1)[0]
    top = max(c.score for c in spec.candidates)
    assert fallback_ask(_ctx(spec), 0.5) is (top < 0.5)
    assert fallback_ask(_ctx(spec), top + 0.01) is True
    assert fallback_ask(_ctx(spec, budget_left=0), top + 0.01) is False


def test_prompt_holds_the_pre_ask_state():
    specs = synthetic_day(2)
    intent, task = specs[4], specs[5]
    text = system_message(_ctx(intent, budget_left=1))
    assert "day 2, 11:00" in text
    assert intent.state.inferred_profile in text and "conscientiousness 0.8" in text
    assert intent.state.retrieved[0].text in text
    for c in intent.candidates:
        assert c.candidate.text in text
    assert text.count(": Yes (") == sum(c.kept for c in intent.candidates)
    assert text.count(": No (") == sum(not c.kept for c in intent.candidates)
    assert "ASK count today: 3 of 4 (1 left)" in text
    assert "What is your true intent?" in text
    ttext = system_message(_ctx(task))
    assert "Selected intents" in ttext and "Which tasks do you need?" in ttext
    assert task.candidates[0].candidate.text.replace("_", " ") in ttext


def test_policies_need_a_backend_and_a_known_stage():
    for cls in PROMPTING_POLICIES.values():
        with pytest.raises(ValueError, match="backend"):
            cls(Stage.INTENT, 0, None, None)
    with pytest.raises(ValueError, match="stage"):
        PROMPTING_POLICIES["ASK-ZeroShot"]("both", 0, None, object())
    with pytest.raises(ValueError, match="unknown fields"):
        PROMPTING_POLICIES["ASK-ZeroShot"](Stage.INTENT, 0, {"depht": 3}, object())


# ------------------------------------------------------ a day on the real model


def _expected_calls(name: str, info: dict) -> set[int]:
    if name in ("ASK-ZeroShot", "ASK-FewShot"):
        return {1}
    if name == "ASK-ProactiveCoT":
        return {5}
    if name == "ASK-ToT":
        return {13}
    # UoT: 9 calls per turn; early stop after turn 1 (9) or 2 (18), else + resolve (19).
    return (
        {9}
        if info.get("early_stop") and len(info["reductions"]) == 1
        else ({18} if info.get("early_stop") else {19})
    )


def _run_policy_day(name: str, base_url: str, tmp_path=None, n: int = N_DECISIONS):
    backend = OpenAIBackend(base_url=base_url, timeout_s=300.0)
    if tmp_path is not None:
        backend = CachedBackend(backend, tmp_path, "read_write")
    cls = PROMPTING_POLICIES[name]
    policies = {st: cls(st, 5, TEST_CONFIG, backend) for st in Stage.ALL}
    return run_day(policies, synthetic_day(3)[:n]), backend


def _check_day(name: str, results, n: int = N_DECISIONS) -> None:
    assert len(results) == n
    spent = 0
    for ctx, decision, asked in results:
        info = decision.info
        assert isinstance(decision.ask, bool)
        assert info["method"] == name and info["stage"] == ctx.stage
        if ctx.budget_left == 0:  # b_t = 0: NoAsk without calling the model
            assert info["skipped"] == "no_budget" and info["calls"] == 0 and not decision.ask
            continue
        assert "skipped" not in info
        assert info["calls"] in _expected_calls(name, info), info
        assert info["calls"] <= PROMPTING_POLICIES[name].max_calls
        assert info["prompt_tokens"] > 50 * info["calls"]
        assert info["completion_tokens"] >= info["calls"]
        assert info["wall_s"] > 0
        assert info["parse_failures"] == len(info["raw"])
        assert len(info["trace"]) == info["calls"]
        assert info.get("backend_error") is None
        if info["fallback"] == "parse_failure":
            assert decision.ask == fallback_ask(ctx, TEST_CONFIG.fallback_threshold)
            assert info["raw"][-1]["step"] in ("decision", "summary", "resolve")
        else:
            assert info["fallback"] is None
        spent += asked
        assert ctx.budget_left == 4 - spent + asked
    assert spent <= 4


@pytest.mark.llm
@pytest.mark.parametrize("name", ["ASK-ZeroShot", "ASK-FewShot"])
def test_single_step_policy_day(name, llm_server, tmp_path):  # noqa: F811
    results, cached = _run_policy_day(name, llm_server.base_url, tmp_path)
    _check_day(name, results)
    # The whole day replays from the cache, call for call, with the same decisions.
    replay = CachedBackend(None, tmp_path, "replay_only", model_id=cached.model_id)
    cls = PROMPTING_POLICIES[name]
    again = {st: cls(st, 5, TEST_CONFIG, replay) for st in Stage.ALL}
    for ctx, decision, _ in results:
        d2 = again[ctx.stage].decide(ctx)
        assert d2.ask == decision.ask and d2.info["trace"] == decision.info["trace"]
        assert d2.info["cached_calls"] == d2.info["calls"]


@pytest.mark.llm
@pytest.mark.slow
@pytest.mark.parametrize("name", ["ASK-ProactiveCoT", "ASK-ToT", "ASK-UoT"])
def test_multi_step_policy_day(name, llm_server):  # noqa: F811
    results, _ = _run_policy_day(name, llm_server.base_url, n=N_MULTI_DECISIONS)
    _check_day(name, results, N_MULTI_DECISIONS)
    results = [r for r in results if "skipped" not in r[1].info]  # the model was called
    if name == "ASK-ToT":
        for _, d, _ in results:
            assert len(d.info["branch_scores"]) == TEST_CONFIG.depth
            assert all(s in (0, 1, 2) for row in d.info["branch_scores"] for s in row)
    if name == "ASK-UoT":
        for _, d, _ in results:
            assert all(len(r) == TEST_CONFIG.uot_checks for r in d.info["reductions"])


@pytest.mark.llm
def test_same_seed_same_decisions(llm_server):  # noqa: F811
    backend = OpenAIBackend(base_url=llm_server.base_url, timeout_s=300.0)
    specs = synthetic_day(4)[:4]
    cls = PROMPTING_POLICIES["ASK-ZeroShot"]
    runs = [
        run_day({st: cls(st, 9, TEST_CONFIG, backend) for st in Stage.ALL}, specs) for _ in range(2)
    ]
    for (_, a, _), (_, b, _) in zip(*runs, strict=True):
        assert a.ask == b.ask and a.info["trace"] == b.info["trace"]
