"""The deterministic judge: analytic cases for every match rule."""

from __future__ import annotations

from human_fixtures import small_catalog

from human.judge import judge, task_matches, task_verdicts
from pact_drake.world import CollaborationType, Intent, Need, Scored, Task

CAT = small_catalog()
TIDY = Intent("tidy_living_room", "tidy up the living room")
DECLUTTER = Intent("declutter_living_room", "put away the clutter in the living room")
BREAKFAST = Intent("prepare_breakfast", "prepare breakfast")


def pp(obj_id: str, receptacle: str) -> Task:
    o = CAT.object(obj_id)
    return Task("pick_place", f"{obj_id}->{receptacle}", o.id, o.kind, o.category, receptacle,
                source=o.receptacle)  # fmt: skip


def act(obj_id: str, receptacle: str, motion: str = "eat") -> Task:
    o = CAT.object(obj_id)
    return Task("activity", motion, o.id, o.kind, o.category, receptacle, o.receptacle, motion)


NEED1 = Need(
    BREAKFAST,
    (pp("cereal_1", "table"), pp("banana_1", "table"), pp("mug_1", "table")),
    CollaborationType.PICK_PLACE,
)
REMAINING = NEED1.tasks[1:]


def run(intents, tasks, kept_intents=None, kept_tasks=None, need=NEED1):
    return judge(
        need,
        tuple(intents),
        tuple(tasks),
        tuple(Scored(i, 1.0, True) for i in intents),
        tuple(Scored(t, 1.0, True) for t in tasks),
        tuple(intents if kept_intents is None else kept_intents),
        tuple(tasks if kept_tasks is None else kept_tasks),
        CAT,
    )


def test_perfect_assistance_scores_one():
    fb = run([BREAKFAST], REMAINING)
    assert fb.intent_correct and fb.assistance_score == 1.0
    assert fb.task_correct == (True, True) and fb.task_recall == (True, True)
    assert not fb.intent_ask_needed and not fb.task_ask_needed
    assert fb.intent_candidate_labels == (True,) and fb.task_candidate_labels == (True, True)


def test_right_intent_wrong_task():
    fb = run([BREAKFAST], [pp("banana_1", "table"), pp("book_1", "table")])
    assert fb.intent_correct and fb.task_correct == (True, False)
    assert fb.task_recall == (True, False) and fb.assistance_score == 0.0
    assert fb.task_ask_needed and not fb.intent_ask_needed


def test_equivalent_intent_matches_and_conflicts_need_asking():
    need = Need(DECLUTTER, NEED1.tasks, CollaborationType.PICK_PLACE)
    fb = run([TIDY], REMAINING, need=need)
    assert fb.intent_correct and fb.assistance_score == 1.0
    # kept before asking: the right one plus a conflicting one -> asking was needed
    fb = run([TIDY], REMAINING, kept_intents=[TIDY, BREAKFAST], need=need)
    assert fb.intent_correct and fb.intent_ask_needed
    fb = run([TIDY, BREAKFAST], REMAINING, need=need)
    assert not fb.intent_correct and fb.assistance_score == 0.0
    fb = run([BREAKFAST], REMAINING, kept_intents=[], need=need)
    assert not fb.intent_correct and fb.intent_ask_needed


def test_receptacle_rule_same_kind_same_room():
    true = pp("mug_1", "counter_b")
    ct = CollaborationType.PICK_PLACE
    assert task_matches(pp("mug_1", "counter_b"), true, ct, CAT)
    assert task_matches(pp("mug_1", "table"), pp("mug_1", "table"), ct, CAT)
    # the other counter of the same kitchen: same kind, same room
    assert task_matches(pp("mug_1", "counter_a"), true, ct, CAT)
    # a shelf in another room is not the kitchen shelf; a table is not a counter
    assert not task_matches(pp("tumbler_1", "living_shelf"), pp("tumbler_1", "kitchen_shelf"),
                            ct, CAT)  # fmt: skip
    assert not task_matches(pp("mug_1", "table"), true, ct, CAT)
    assert not task_matches(pp("mug_1", "no_such_receptacle"), true, ct, CAT)


def test_substitution_only_for_substitutable_categories():
    ct = CollaborationType.PICK_PLACE
    # fruit and drinkware are substitutable: apple for banana, tumbler for mug
    assert task_matches(pp("apple_1", "counter_a"), pp("banana_1", "counter_a"), ct, CAT)
    assert task_matches(pp("tumbler_1", "table"), pp("mug_1", "table"), ct, CAT)
    # food is not: a cracker box does not serve a cereal-box task
    assert not task_matches(pp("cracker_1", "table"), pp("cereal_1", "table"), ct, CAT)
    # the object must exist in the scene
    ghost = Task("pick_place", "", "ghost_9", "banana", "fruit", "counter_a")
    assert not task_matches(ghost, pp("banana_1", "counter_a"), ct, CAT)


def test_one_prediction_covers_one_true_task():
    need = Need(
        BREAKFAST,
        (pp("cereal_1", "table"), pp("banana_1", "table"), pp("apple_1", "counter_a")),
        CollaborationType.PICK_PLACE,
    )
    # apple->counter_a could serve the banana task only on the table; a single fruit
    # prediction on the table covers one of the two fruit tasks, not both
    correct, recall = task_verdicts([pp("apple_1", "table")], need, CAT)
    assert correct == (True,) and recall == (True, False)
    correct, recall = task_verdicts(
        [pp("apple_1", "counter_a"), pp("banana_1", "table")], need, CAT
    )
    assert recall == (True, True)


def test_performed_first_task_is_not_wrong_but_does_not_cover():
    fb = run([BREAKFAST], [NEED1.tasks[0], *REMAINING])
    assert fb.task_correct == (True, True, True) and fb.assistance_score == 1.0
    fb = run([BREAKFAST], [NEED1.tasks[0]])
    assert fb.task_recall == (False, False) and fb.assistance_score == 0.0


def test_type2_matches_helpful_object_by_kind_or_category():
    need = Need(
        Intent("read_book", "read a book"),
        (act("book_1", "sofa", "read"), act("mug_1", "sofa", "drink"),
         act("cracker_1", "coffee_table"), act("apple_1", "sofa"), act("remote_1", "sofa")),
        CollaborationType.FREE_FORM,
    )  # fmt: skip
    preds = [act("tumbler_1", "table"), act("cereal_1", "sofa"), act("banana_1", "sofa"),
             act("remote_1", "sofa")]  # fmt: skip
    fb = judge(need, (need.intent,), tuple(preds), (), (), (need.intent,), tuple(preds), CAT)
    # tumbler~mug (drinkware), cereal~crackers (food: any category counts in Type 2)
    assert fb.task_correct == (True, True, True, True)
    assert fb.task_recall == (True, True, True, True) and fb.assistance_score == 1.0
    fb = judge(need, (need.intent,), tuple(preds[:3]), (), (), (), (), CAT)
    assert fb.task_recall == (True, True, True, False) and fb.assistance_score == 0.0
    assert fb.intent_ask_needed and fb.task_ask_needed


def test_candidate_labels_per_candidate():
    cands_i = (Scored(BREAKFAST, 0.9, True), Scored(TIDY, 0.4, False))
    cands_t = (Scored(REMAINING[0], 0.8, True), Scored(pp("book_1", "sofa"), 0.3, False))
    fb = judge(NEED1, (BREAKFAST,), REMAINING, cands_i, cands_t, (BREAKFAST,), REMAINING, CAT)
    assert fb.intent_candidate_labels == (True, False)
    assert fb.task_candidate_labels == (True, False)
