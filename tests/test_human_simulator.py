"""The simulated person: determinism, need structure, grounding, answers, checkpoints."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from pact_drake.human.grounding import (
    TYPE1_TASKS,
    TYPE2_TASKS,
    GroundingPrefs,
    SceneIndex,
    ground,
    is_reachable,
)
from pact_drake.human.profiles import load_profile, load_profiles
from pact_drake.human.simulator import HOURS, GroundingFailure, HumanConfig, SimulatedHuman
from pact_drake.human.vocabulary import load_vocabulary

from pact_drake.catalog import list_scenes, load_scene
from pact_drake.embedding import embed
from pact_drake.world import CollaborationType, Need, Question, SceneCatalog, Stage
from tests.fixtures.person import small_catalog

PP, FF = CollaborationType.PICK_PLACE, CollaborationType.FREE_FORM


def after(catalog: SceneCatalog, need: Need) -> SceneCatalog:
    """The scene once the need's objects sit on their targets."""
    moved = {t.object_id: t.receptacle for t in need.tasks}
    objects = tuple(
        dataclasses.replace(o, receptacle=moved[o.id]) if o.id in moved else o
        for o in catalog.objects
    )
    return dataclasses.replace(catalog, objects=objects)


def run_day(human: SimulatedHuman, day: int, catalog: SceneCatalog, ct) -> list[tuple]:
    out = []
    for hour in HOURS:
        need = human.need_at(day, hour, catalog, ct)
        out.append((catalog, need))
        catalog = after(catalog, need)
    return out


@pytest.fixture(scope="module")
def scenes() -> list[SceneCatalog]:
    return [load_scene(s) for s in list_scenes()]


def test_same_seed_same_days_different_seed_differs(scenes):
    profile = load_profile("person_02")
    a, b, c = (SimulatedHuman(profile, s) for s in (7, 7, 8))
    days_a = [n for d in range(3) for _, n in run_day(a, d, scenes[d % len(scenes)], PP)]
    days_b = [n for d in range(3) for _, n in run_day(b, d, scenes[d % len(scenes)], PP)]
    days_c = [n for d in range(3) for _, n in run_day(c, d, scenes[d % len(scenes)], PP)]
    assert days_a == days_b
    assert days_a != days_c


def test_need_structure_and_grounding_in_every_scene(scenes):
    vocab = load_vocabulary()
    for k, profile in enumerate(load_profiles()):
        human = SimulatedHuman(profile, 3)
        for d, scene in enumerate(scenes):
            ct = PP if (k + d) % 2 == 0 else FF
            intents = []
            for catalog, need in run_day(human, d, scene, ct):
                assert need.collaboration == ct and vocab.has(need.intent.id)
                assert len(need.tasks) == (TYPE1_TASKS if ct == PP else TYPE2_TASKS)
                assert human.first_task(need) == need.tasks[0]
                ids = [t.object_id for t in need.tasks]
                assert len(set(ids)) == len(ids), "objects of a need are distinct"
                for task in need.tasks:
                    obj = catalog.object(task.object_id)  # exists
                    target = catalog.receptacle(task.receptacle)  # exists
                    source = catalog.receptacle(obj.receptacle)
                    assert is_reachable(target) and is_reachable(source)
                    assert obj.receptacle != target.id, "not already on its target"
                    assert (task.object_kind, task.object_category) == (obj.kind, obj.category)
                    assert task.source == obj.receptacle
                    assert task.kind == ("pick_place" if ct == PP else "activity")
                    assert ct == PP or task.motion
                intents.append(need.intent.id)
            assert len(set(intents)) == len(intents), "no intent repeats within a day"


def test_intents_missing_objects_are_not_proposed():
    full = small_catalog()
    # only fruit and drinkware left: no book, no remote
    keep = {"apple_1", "banana_1", "mug_1", "tumbler_1", "cracker_1", "cereal_1"}
    scene = dataclasses.replace(full, objects=tuple(o for o in full.objects if o.id in keep))
    human = SimulatedHuman(load_profile("person_03"), 0)  # a reader
    seen = set()
    for hour in HOURS:
        try:
            need = human.need_at(0, hour, scene, PP)
        except GroundingFailure:
            continue
        seen.add(need.intent.id)
        assert {t.object_id for t in need.tasks} <= keep
    assert "read_book" not in seen and "watch_tv" not in seen
    empty = dataclasses.replace(full, objects=())
    with pytest.raises(GroundingFailure, match="small_test_scene"):
        human.need_at(1, 9, empty, PP)


def test_answers_are_truthful(scenes):
    human = SimulatedHuman(load_profile("person_05"), 1)
    need = human.need_at(0, 9, scenes[0], PP)
    a = human.answer(Question(Stage.INTENT, "What are you doing?"), need)
    assert a.stage == Stage.INTENT and a.intent == need.intent and need.intent.text in a.text
    a = human.answer(Question(Stage.TASK, "What should I do?"), need)
    assert a.tasks == need.tasks[1:] and a.intent is None
    assert all(t.text in a.text for t in need.tasks[1:])
    need2 = human.need_at(0, 10, scenes[0], FF)
    a = human.answer(Question(Stage.TASK, "What do you need?"), need2)
    assert a.tasks == need2.tasks[1:]
    assert all(t.object_kind.replace("_", " ") in a.text for t in need2.tasks[1:])


def test_checkpoint_resume_matches_uninterrupted_run(scenes):
    profile = load_profile("person_09")
    scene = scenes[1]
    whole = SimulatedHuman(profile, 11)
    ref = [n for _, n in run_day(whole, 0, scene, FF)]
    first = SimulatedHuman(profile, 11)
    catalog = scene
    for hour in HOURS[:6]:
        catalog = after(catalog, first.need_at(0, hour, catalog, FF))
    state = first.state_dict()
    resumed = SimulatedHuman(profile, 11)
    resumed.load_state_dict(state)
    rest = []
    for hour in HOURS[6:]:
        need = resumed.need_at(0, hour, catalog, FF)
        rest.append(need)
        catalog = after(catalog, need)
    assert rest == ref[6:]
    # re-generating an hour gives the same need
    assert resumed.need_at(0, HOURS[-1], catalog_before_last(scene, ref), FF) == ref[-1]


def catalog_before_last(scene, needs):
    catalog = scene
    for need in needs[:-1]:
        catalog = after(catalog, need)
    return catalog


def test_memory_terms_are_analytic(scenes):
    """After one intent, the next hour's logits change by exactly the documented terms."""
    profile = load_profile("person_07")
    with_mem = SimulatedHuman(profile, 5)
    without = SimulatedHuman(profile, 5, memory=False)
    need = with_mem.need_at(0, 9, scenes[0], PP)
    without.need_at(0, 9, scenes[0], PP)
    with np.errstate(invalid="ignore"):  # -inf - -inf outside the hour window
        delta = with_mem.intent_logits(0, 10) - without.intent_logits(0, 10)
    cfg, vocab = with_mem.config, with_mem.vocab
    done = need.intent.id
    k = vocab.ids.index(done)
    # the same intent: cosine 1, previous hour (decay 1) -> the full repeat penalty
    assert delta[k] == pytest.approx(-cfg.w_repeat + cfg.w_next * (done in vocab.get(done).next))
    vectors = embed([s.text for s in vocab.intents])
    cos = vectors @ vectors[k]
    for j, spec in enumerate(vocab.intents):
        if j == k or not np.isfinite(without.intent_logits(0, 10)[j]):
            continue
        penalty = cfg.w_repeat * max(0.0, (cos[j] - cfg.repeat_threshold)
                                     / (1 - cfg.repeat_threshold))  # fmt: skip
        boost = cfg.w_next * (spec.id in vocab.get(done).next)
        assert delta[j] == pytest.approx(boost - penalty, abs=1e-5), spec.id


def test_memory_changes_behaviour_and_routine_shows(scenes):
    profile = load_profile("person_07")
    with_mem = SimulatedHuman(profile, 5)
    without = SimulatedHuman(profile, 5, memory=False)
    a = [n for d in range(4) for _, n in run_day(with_mem, d, scenes[d], PP)]
    b = [n for d in range(4) for _, n in run_day(without, d, scenes[d], PP)]
    assert a != b
    # the routine skeleton recurs on most hours
    ids = [n.intent.id for n in a]
    hits = sum(x == with_mem.skeleton[h] for x, h in zip(ids, HOURS * 4, strict=True))
    assert hits > 0.5 * len(a)


def test_same_intent_grounds_differently_in_different_scenes(scenes):
    vocab = load_vocabulary()
    spec = vocab.get("prepare_breakfast")
    groundings = set()
    for scene in scenes:
        tasks = ground(spec, PP, SceneIndex(scene), np.random.default_rng(0))
        assert tasks is not None
        groundings.add(tuple((t.object_kind, scene.receptacle(t.receptacle).name) for t in tasks))
    assert len(groundings) > 1


def test_object_choice_parameters_reach_grounding(scenes):
    """substitute_prob (task identifiability, calibrate_person step 5) and
    object_preference are the person's; substitutes widen the kinds a slot draws."""
    config = HumanConfig(substitute_prob=0.4, object_preference=0.1)
    human = SimulatedHuman(load_profile("person_01"), 0, config=config)
    assert (human._prefs.substitute_prob, human._prefs.preference_weight) == (0.4, 0.1)
    spec = load_vocabulary().get("prepare_breakfast")
    index = SceneIndex(scenes[0])

    def kinds(p: float) -> set[str]:
        prefs = GroundingPrefs(substitute_prob=p)
        return {t.object_kind for s in range(40)
                for t in ground(spec, PP, index, np.random.default_rng(s), prefs)}  # fmt: skip

    narrow, wide = kinds(0.0), kinds(1.0)
    assert narrow < wide
