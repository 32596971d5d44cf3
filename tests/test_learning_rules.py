"""What the robot learns across days: kept sets that do not repeat themselves, slot
frequencies, routine retrieval and the budget pacer (issue 15). Analytic checks."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from pact_drake.reasoning.ask_policy import AskContext, AskDecision
from pact_drake.reasoning.candidates import diverse_kept
from pact_drake.reasoning.config import RobotConfig
from pact_drake.reasoning.history import HistoryRecord, HistoryStore
from pact_drake.reasoning.intent_knowledge import IntentKnowledge
from pact_drake.reasoning.policies._pacing import BudgetPacer, hours_left
from pact_drake.reasoning.state import build_state, encode_context

from pact_drake.world import CollaborationType, Stage, Task
from tests.fixtures.robot_inputs import scene, type1_observation

PICK = CollaborationType.PICK_PLACE
FREE = CollaborationType.FREE_FORM


@pytest.fixture(scope="module")
def catalog():
    return scene()


def _task(kind: str, category: str, receptacle: str = "dining_table",
          object_id: str | None = None) -> Task:
    return Task(kind="pick_place", text=f"put the {kind} on the {receptacle}",
                object_id=object_id or kind, object_kind=kind, object_category=category,
                receptacle=receptacle)


# --- kept sets -------------------------------------------------------------------
def test_a_second_object_of_a_kept_kind_is_discounted():
    items = (_task("mug", "drinkware", object_id="red_mug"),
             _task("mug", "drinkware", object_id="blue_mug"),
             _task("plate", "kitchenware"))
    scores = np.array([0.9, 0.85, 0.5])
    # two mugs are rarely both needed: the second mug drops below the threshold
    assert diverse_kept(scores, items, 0.3, 2, same_kind=0.1, same_category=1.0).tolist() == \
        [True, False, True]
    # without the discount the two mugs fill the kept set (the old behaviour)
    assert diverse_kept(scores, items, 0.3, 2, same_kind=1.0, same_category=1.0).tolist() == \
        [True, True, False]


def test_same_category_is_kept_when_the_person_often_needs_two():
    items = (_task("tumbler", "drinkware"), _task("water_bottle", "drinkware"),
             _task("sugar_box", "food"))
    scores = np.array([0.9, 0.8, 0.2])
    assert diverse_kept(scores, items, 0.3, 3, 0.1, same_category=0.2).tolist() == \
        [True, False, False]
    assert diverse_kept(scores, items, 0.3, 3, 0.1, same_category=0.5).tolist() == \
        [True, True, False]
    assert diverse_kept(np.zeros(0), (), 0.3, 3, 0.1, 0.1).tolist() == []


def test_repeat_factors_follow_the_answered_pairs():
    cfg = RobotConfig()
    k = IntentKnowledge(cfg)
    kind0, cat0 = k.repeat_factors(PICK, expected=2)
    assert kind0 == pytest.approx(cfg.repeat_prior_kind)  # one other task: the pair rate
    assert cat0 == pytest.approx(cfg.repeat_prior_category)
    # four remaining tasks: three others may repeat, 1 - (1 - r)^3
    assert k.repeat_factors(FREE, 4)[1] == pytest.approx(1 - (1 - cfg.repeat_prior_category) ** 3)
    for _ in range(6):  # the person keeps needing two drinkware
        k.observe_answer_set((_task("tumbler", "drinkware"), _task("mug", "drinkware")), PICK)
    kind1, cat1 = k.repeat_factors(PICK, 2)
    n0 = cfg.repeat_prior_pairs
    assert cat1 == pytest.approx((6 + n0 * cfg.repeat_prior_category) / (6 + n0))
    assert kind1 < kind0 and cat1 > 0.6
    assert k.repeat_factors(FREE, 2) == (kind0, cat0)  # per collaboration type
    restored = IntentKnowledge(cfg)
    restored.load_state_dict(k.state_dict())
    assert restored.repeat_factors(PICK, 2) == (kind1, cat1)


# --- slot frequencies --------------------------------------------------------------
def test_learned_slot_weight_is_its_frequency_in_the_intent(catalog):
    k = IntentKnowledge(RobotConfig())
    obs = type1_observation()  # white bowl onto the dining table
    plate = _task("plate", "kitchenware", "dining_table")
    mug = _task("mug", "drinkware", "dining_table")
    for day in range(4):
        tasks = (plate, plate) if day < 3 else (mug,)  # a duplicate counts once per step
        k.observe_step(("set_table",), dataclasses.replace(obs, day=day), tasks, catalog)
    weights = {t.objects[0]: t.weight for t in k.learned("set_table", PICK)}
    assert weights["bowl"] == pytest.approx(4 / 5)  # the observed first task, every step
    assert weights["plate"] == pytest.approx(3 / 5)
    assert weights["mug"] == pytest.approx(1 / 5)
    restored = IntentKnowledge(RobotConfig())
    restored.load_state_dict(k.state_dict())
    assert restored.learned("set_table", PICK) == k.learned("set_table", PICK)


# --- routine retrieval ---------------------------------------------------------------
def test_routine_kernel_prefers_this_time_of_day(catalog):
    ctx = encode_context(type1_observation(), catalog)
    base = HistoryRecord(day=0, hour=12, collaboration=1, context_phrases=ctx.phrases,
                         context_text=ctx.text, final_intents=("a",), final_tasks=(),
                         intent_id="lunch", intent_text="A", intent_confirmed=True)
    records = (base, dataclasses.replace(base, day=1, hour=9, intent_id="coffee"))

    def top(hour_weight: float) -> str:
        store = HistoryStore(decay=0.95, hours_per_day=12, hour_weight=hour_weight)
        for r in records:
            store.append(r)
        return store.retrieve(ctx.embedding, day=1, hour=12, top_k=1)[0].intent_id

    assert top(0.0) == "coffee"  # recency alone: three hours ago beats yesterday
    assert top(0.8) == "lunch"  # the routine kernel: yesterday at this hour wins
    with pytest.raises(ValueError, match="history_hour_weight"):
        RobotConfig(history_hour_weight=1.5)


# --- pacing ----------------------------------------------------------------------------
def _ctx(hour: int, budget_left: int, catalog) -> AskContext:
    obs = type1_observation(hour=hour)
    state = build_state(obs, (), None, "")
    return AskContext(stage=Stage.TASK, state=state, candidates=(), budget_left=budget_left,
                      budget_total=4, final_intents=())


def test_pacer_spreads_the_budget_by_rank(catalog):
    pacer = BudgetPacer(min_values=12)
    want = AskDecision(ask=True, probability=0.5, info={"fallback": False})
    assert hours_left(17) == 4 and hours_left(20) == 1
    # too few values yet: every wanted question passes
    assert pacer.gate(_ctx(17, 1, catalog), want).ask
    for v in np.linspace(0.0, 1.0, 13):
        pacer.observe(AskDecision(ask=False, probability=float(v), info={"fallback": False}))
    # one question for four hours: only a value in the top quarter (>= 0.75) asks
    assert not pacer.gate(_ctx(17, 1, catalog), want).ask
    assert pacer.gate(_ctx(17, 1, catalog), dataclasses.replace(want, probability=0.8)).ask
    # as many questions as hours left: no gate; no wanted ask: nothing to gate
    assert pacer.gate(_ctx(17, 4, catalog), want).ask
    assert not pacer.gate(_ctx(17, 1, catalog), dataclasses.replace(want, ask=False)).ask
    # values of the uncalibrated default are ranked only among themselves
    default = AskDecision(ask=True, probability=0.5, info={"fallback": True})
    assert pacer.gate(_ctx(17, 1, catalog), default).ask
    restored = BudgetPacer()
    restored.load_state_dict(pacer.state_dict())
    assert restored.values == pacer.values
    restored.load_state_dict(None)  # a checkpoint from before pacing
    assert restored.values == {}


# --- the predictability diagnostic ------------------------------------------------------
def test_predictability_ceilings_of_a_repeating_and_a_varying_person():
    from types import SimpleNamespace

    from benchmarks.task_predictability import ceilings

    def rec(person: str, day: int, hour: int, intent: str, receptacles: list[str]):
        tasks = [_task(k, "kitchenware", r) for k, r in zip(("bowl", "plate", "pan"),
                                                            receptacles, strict=True)]
        need = SimpleNamespace(intent=SimpleNamespace(id=intent), tasks=tasks)
        return SimpleNamespace(person=person, day=day, hour=hour, collaboration=1,
                               scene="apartment", need=need)

    same = ["dining_table", "dining_table", "dining_table"]
    steady = [rec("p", d, 9, "lunch", same) for d in range(4)]
    assert ceilings(steady, frozenset()) == {"routine": 1.0, "history": 1.0, "hindsight": 1.0}
    # the person's remaining tasks go somewhere new every day: history cannot predict them
    places = ["dining_table", "kitchen_counter", "coffee_table", "desk"]
    varying = [rec("p", d, 9, "lunch", ["dining_table", places[d], places[(d + 1) % 4]])
               for d in range(4)]
    got = ceilings(varying, frozenset())
    assert got["routine"] == 1.0 and got["history"] == 0.0
