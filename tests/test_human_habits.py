"""The person's habits (human.habits, HumanConfig.habit_strength, scenario human.habits)."""

from __future__ import annotations

import dataclasses
from collections import defaultdict

import numpy as np
import pytest
from pact_drake.human.grounding import GroundingPrefs, SceneIndex, ground
from pact_drake.human.habits import UsualWay
from pact_drake.human.profiles import load_profile
from pact_drake.human.simulator import HOURS, HumanConfig, SimulatedHuman
from pact_drake.human.vocabulary import load_vocabulary

from pact_drake.catalog import load_scene
from pact_drake.world import CollaborationType, Need

PP, FF = CollaborationType.PICK_PLACE, CollaborationType.FREE_FORM


def signature(need: Need) -> tuple:
    """The need by object kind: an object handled earlier today gives way to one of its
    kind (the person avoids re-using it), which the judge counts as the same task."""
    return tuple((t.object_kind, t.receptacle, t.motion) for t in need.tasks)


def needs_by_intent(habit: float, collaboration, days: int = 6) -> dict[str, list[tuple]]:
    """Every need of ``days`` days in the apartment as it is in its catalog."""
    scene = load_scene("apartment")
    human = SimulatedHuman(load_profile("person_01"), 3, config=HumanConfig(habit_strength=habit))
    out: dict[str, list[tuple]] = defaultdict(list)
    for day in range(days):
        for hour in HOURS:
            need = human.need_at(day, hour, scene, collaboration)
            out[need.intent.id].append(signature(need))
    return out


def test_usual_way_draws_repeat_by_key_and_differ_between_keys():
    way = UsualWay(0, "person_01", "make_coffee", 1)
    draws = [way.uniform("pair", k) for k in range(200)]
    assert draws == [UsualWay(0, "person_01", "make_coffee", 1).uniform("pair", k)
                     for k in range(200)]  # fmt: skip
    assert all(0.0 < u < 1.0 for u in draws)
    assert len(set(draws)) == 200 and 0.4 < np.mean(draws) < 0.6
    assert way.uniform("pair", 0) != UsualWay(1, "person_01", "make_coffee", 1).uniform("pair", 0)
    assert abs(np.mean([way.gumbel("g", k) for k in range(2000)]) - np.euler_gamma) < 0.1


@pytest.mark.parametrize("collaboration", [PP, FF])
def test_a_fully_habitual_person_does_each_intent_the_same_way(collaboration):
    habitual = needs_by_intent(1.0, collaboration)
    fresh = needs_by_intent(0.0, collaboration)
    repeated = [ways for ways in habitual.values() if len(ways) > 1]
    assert repeated and all(len(set(ways)) == 1 for ways in repeated)
    # positive control: drawn afresh, some intent is done in more than one way
    assert any(len(set(ways)) > 1 for ways in fresh.values() if len(ways) > 1)


def test_habit_strength_is_the_share_of_usual_steps():
    usual = needs_by_intent(1.0, PP, days=10)
    half = needs_by_intent(0.5, PP, days=10)
    same = [w == usual[i][0] for i, ways in half.items() if i in usual for w in ways]
    # the usual way's share: 0.5 habitual steps, plus fresh draws that happen to match
    assert 0.35 < np.mean(same) < 0.85, np.mean(same)
    assert np.mean(same) > np.mean(
        [w == usual[i][0] for i, ways in needs_by_intent(0.0, PP, 10).items() if i in usual
         for w in ways])  # fmt: skip


def test_the_usual_way_survives_changes_to_what_the_scene_offers():
    """Removing an object the need does not use leaves the usual need as it is; with
    the favourite object gone, the next favourite takes its place and the rest stay."""
    scene = load_scene("apartment")
    spec = load_vocabulary().get("make_coffee")
    way = UsualWay(0, "person_04", spec.id, int(PP))
    rng = np.random.default_rng(0)
    prefs = GroundingPrefs(substitute_prob=0.3)
    need = ground(spec, PP, SceneIndex(scene), rng, prefs, habit=way)
    assert need is not None
    used = {t.object_id for t in need}
    unused = [o for o in scene.objects if o.id not in used]
    drawn = ground(spec, PP, SceneIndex(scene), np.random.default_rng(5), prefs)
    shifted = 0
    for drop in unused[:: max(1, len(unused) // 6)]:
        fewer = dataclasses.replace(scene, objects=tuple(o for o in scene.objects if o is not drop))
        again = ground(spec, PP, SceneIndex(fewer), np.random.default_rng(9), prefs, habit=way)
        assert again == need, drop.id
        # control: a generator's draws shift with the pairs on offer
        shifted += ground(spec, PP, SceneIndex(fewer), np.random.default_rng(5), prefs) != drawn
    assert shifted > 0
    gone = need[1].object_id
    fewer = dataclasses.replace(scene, objects=tuple(o for o in scene.objects if o.id != gone))
    other = ground(spec, PP, SceneIndex(fewer), rng, prefs, habit=way)
    assert other is not None and gone not in {t.object_id for t in other}
    assert sum(a == b for a, b in zip(other, need, strict=True)) >= 2


def test_scenario_human_habits_reaches_the_episodes_person(tmp_path):
    from pact_drake.run.episode import Episode
    from pact_drake.run.run_dir import RunDir
    from pact_drake.scenario import ScenarioError, apply_overrides, load_scenario, validate_ranges

    assert load_scenario("default").human.habits is None
    scenario = load_scenario("default", ["human.habits=0.75", "episode.fidelity=none"])
    episode = Episode(scenario, RunDir(tmp_path / "run"))
    assert episode.human(scenario.episode.person).config.habit_strength == 0.75
    plain = Episode(load_scenario("default", ["episode.fidelity=none"]), RunDir(tmp_path / "p"))
    assert plain.human("person_01").config.habit_strength == HumanConfig().habit_strength
    with pytest.raises(ScenarioError, match=r"human\.habits"):
        validate_ranges(load_scenario("default", ["human.habits=-0.1"]))
    assert apply_overrides(load_scenario("default"), ["human.habits=0"]).human.habits == 0.0
