"""The deterministic judge: analytic cases for every match rule."""

from __future__ import annotations

from pact_drake.human.judge import judge, task_matches, task_verdicts

from pact_drake.world import CollaborationType, Intent, Need, Scored, Task
from tests.fixtures.person import small_catalog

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


def test_equivalent_intent_matches_and_labels_follow_the_paper():
    need = Need(DECLUTTER, NEED1.tasks, CollaborationType.PICK_PLACE)
    fb = run([TIDY], REMAINING, need=need)
    assert fb.intent_correct and fb.assistance_score == 1.0
    # kept before asking: the right one plus a conflicting one. The kept set contains a
    # judge-approved intent, so (the paper's label) asking was not needed
    fb = run([TIDY], REMAINING, kept_intents=[TIDY, BREAKFAST], need=need)
    assert fb.intent_correct and not fb.intent_ask_needed
    # a conflicting final intent set is not intent-correct, but A_t is about the tasks
    fb = run([TIDY, BREAKFAST], REMAINING, need=need)
    assert not fb.intent_correct and fb.assistance_score == 1.0
    fb = run([BREAKFAST], REMAINING, kept_intents=[], need=need)
    assert not fb.intent_correct and fb.intent_ask_needed
    fb = run([BREAKFAST], REMAINING, kept_intents=[BREAKFAST], need=need)
    assert fb.intent_ask_needed


def test_assistance_is_right_whatever_the_intent():
    fb = run([TIDY], REMAINING)
    assert not fb.intent_correct and fb.assistance_score == 1.0
    fb = run([], REMAINING)
    assert not fb.intent_correct and fb.assistance_score == 1.0
    assert fb.intent_ask_needed


def test_task_label_wants_correct_kept_tasks_not_coverage():
    # one of two remaining tasks, right: no wrong prediction -> no task question needed,
    # although A_t is 0 (coverage is missing)
    fb = run([BREAKFAST], [REMAINING[0]])
    assert fb.assistance_score == 0.0 and not fb.task_ask_needed
    fb = run([BREAKFAST], [REMAINING[0], pp("book_1", "table")])
    assert fb.task_ask_needed
    fb = run([BREAKFAST], [])
    assert fb.task_ask_needed and fb.assistance_score == 0.0


def test_assistance_before_the_task_question_is_the_kept_sets_a_t():
    # the right but incomplete kept set: the judge's label passes it, its A_t is 0
    fb = run([BREAKFAST], REMAINING, kept_tasks=[REMAINING[0]])
    assert fb.assistance_score == 1.0 and not fb.task_ask_needed
    assert fb.assistance_before_task_ask == 0.0
    fb = run([BREAKFAST], REMAINING)  # kept = final, all right and covering
    assert fb.assistance_before_task_ask == 1.0 == fb.assistance_score
    fb = run([BREAKFAST], REMAINING, kept_tasks=[*REMAINING, pp("book_1", "table")])
    assert fb.assistance_before_task_ask == 0.0 and fb.task_ask_needed
    assert run([BREAKFAST], REMAINING, kept_tasks=[]).assistance_before_task_ask == 0.0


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


def test_re_predicting_the_performed_task_is_wrong():
    fb = run([BREAKFAST], [NEED1.tasks[0], *REMAINING])
    assert fb.task_correct == (False, True, True) and fb.assistance_score == 0.0
    fb = run([BREAKFAST], [NEED1.tasks[0]])
    assert fb.task_correct == (False,) and fb.task_recall == (False, False)
    # the performed task's object cannot serve a remaining task by substitution either
    need = Need(BREAKFAST, (pp("apple_1", "counter_a"), pp("banana_1", "table")),
                CollaborationType.PICK_PLACE)  # fmt: skip
    correct, recall = task_verdicts([pp("apple_1", "table")], need, CAT)
    assert correct == (False,) and recall == (False,)


def test_extra_predictions_are_wrong():
    # two fruits for the one fruit task: one of them is an extra
    fb = run([BREAKFAST], [pp("banana_1", "table"), pp("apple_1", "table"), pp("mug_1", "table")])
    assert sorted(fb.task_correct) == [False, True, True]
    assert fb.task_recall == (True, True) and fb.assistance_score == 0.0
    assert fb.task_ask_needed
    # a duplicate of a right task is an extra too
    fb = run([BREAKFAST], [*REMAINING, REMAINING[0]])
    assert fb.task_correct == (True, True, False) and fb.assistance_score == 0.0


def test_accept_all_scores_no_higher_than_the_right_subset():
    """Predicting every object everywhere never makes A_t 1 and lowers precision."""
    everything = [pp(o.id, r.id) for o in CAT.objects for r in CAT.receptacles
                  if o.receptacle != r.id]  # fmt: skip
    fb = run([BREAKFAST], everything)
    assert fb.assistance_score == 0.0 and all(fb.task_recall)
    assert sum(fb.task_correct) == len(REMAINING)


def test_type2_matches_object_and_place_kind():
    need = Need(
        Intent("read_book", "read a book"),
        (act("book_1", "sofa", "read"), act("mug_1", "sofa", "drink"),
         act("cracker_1", "coffee_table"), act("apple_1", "sofa"), act("remote_1", "sofa")),
        CollaborationType.FREE_FORM,
    )  # fmt: skip
    ct = CollaborationType.FREE_FORM
    # drinkware is substitutable: a tumbler at the sofa serves the mug task
    assert task_matches(act("tumbler_1", "sofa"), need.tasks[1], ct, CAT)
    # ... but not at a table: the activity happens at a sofa
    assert not task_matches(act("tumbler_1", "table"), need.tasks[1], ct, CAT)
    # food is not substitutable: cereal does not serve the cracker task
    assert not task_matches(act("cereal_1", "coffee_table"), need.tasks[2], ct, CAT)
    preds = [act("tumbler_1", "sofa"), act("cracker_1", "coffee_table"),
             act("banana_1", "sofa"), act("remote_1", "sofa")]  # fmt: skip
    fb = judge(need, (need.intent,), tuple(preds), (), (), (need.intent,), tuple(preds), CAT)
    assert fb.task_correct == (True, True, True, True)
    assert fb.task_recall == (True, True, True, True) and fb.assistance_score == 1.0
    fb = judge(need, (need.intent,), tuple(preds[:3]), (), (), (), (), CAT)
    assert fb.task_recall == (True, True, True, False) and fb.assistance_score == 0.0
    assert fb.intent_ask_needed and fb.task_ask_needed
    # the book the person is reading is not a prediction that helps
    fb = judge(need, (need.intent,), (act("book_1", "sofa", "read"),), (), (), (), (), CAT)
    assert fb.task_correct == (False,)


def test_candidate_labels_per_candidate():
    cands_i = (Scored(BREAKFAST, 0.9, True), Scored(TIDY, 0.4, False))
    cands_t = (Scored(REMAINING[0], 0.8, True), Scored(pp("book_1", "sofa"), 0.3, False),
               Scored(NEED1.tasks[0], 0.5, False), Scored(pp("apple_1", "table"), 0.2, False))
    fb = judge(NEED1, (BREAKFAST,), REMAINING, cands_i, cands_t, (BREAKFAST,), REMAINING, CAT)
    assert fb.intent_candidate_labels == (True, False)
    # each candidate on its own: the performed task is not a right candidate, a substitute is
    assert fb.task_candidate_labels == (True, False, False, True)
