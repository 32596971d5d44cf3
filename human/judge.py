"""The person's deterministic judge: was the robot's assistance what they needed?

No LLM. The rules, exactly (the paper's Sec. "Clarification Utility" and its
appendix on offline labels; :mod:`pact_drake.run.metrics` counts from them):

**Intent match.** A predicted intent matches the true intent iff it has the
same id, or the vocabulary (models/intents.yaml) lists one as ``equivalent``
to the other (the relation is read symmetrically, not transitively).
``intent_correct`` iff the final intent set is non-empty and *every* final
intent matches (several kept intents of which one is wrong are a conflict).

**Task match** (predicted task P against a true task T). P's object must exist
in the scene catalog; its kind and category are read from the catalog (not
from P's own fields). The object matches iff it has T's kind, or it has T's
category and that category is in the vocabulary's ``substitutable_categories``
(fruit, drinkware, toys: any fruit serves a fruit task, a tumbler a mug task).

* Type 1 (pick-and-place): the receptacle matches iff it is T's receptacle, or
  it exists and has the same receptacle kind in the same room (another shelf
  of the same bookshelf, the other kitchen counter).
* Type 2 (free-form): the place matches iff P's receptacle exists and has the
  receptacle kind of T's (the kind of place the activity happens at: a sofa,
  a desk). The room is not compared: the robot hands the object over where
  the person is.

P matches T iff the object and the receptacle/place match.

**Task verdicts.** The *remaining* true tasks are ``need.tasks[1:]`` (the
person performed the first). A prediction that uses the performed task's
object re-does (or undoes) what the person did and matches nothing. The
verdicts come from one maximum one-to-one matching between predictions and
remaining true tasks: ``task_correct[i]`` iff prediction i is matched, and
``task_recall[j]`` iff remaining true task j is matched. So every extra
prediction (a second fruit for the one fruit task, a duplicate) is wrong.

**Assistance score** (the paper's A_t, binary assistance correctness):
``A_t = 1`` iff the final task set is non-empty, every final task is correct
and every remaining true task is covered (a perfect matching), whatever the
intent. The stricter score this judge used to give (``intent_correct`` as
well) is reported by the metrics as the extra "intent-and-task score" only.

**Ask labels** (offline, for training and ask-policy quality; the paper's
ASK-SFT/L2D labels): ``intent_ask_needed`` iff the intents kept *before*
asking contain no matching (judge-approved) intent. ``task_ask_needed`` iff
the tasks kept before asking are empty or one of them is not correct under
the verdicts above (predicate and object alignment; coverage is not needed).
``assistance_before_task_ask`` is the A_t of the tasks kept before asking
(coverage needed): ASK-RL's task label (``reasoning.ask_policy.question_needed``).
``intent_candidate_labels[i]`` iff candidate i matches the true intent;
``task_candidate_labels[j]`` iff candidate j matches some remaining true task
(each candidate on its own, not one-to-one).
"""

from __future__ import annotations

from collections.abc import Sequence

from pact_drake.human.vocabulary import Vocabulary, load_vocabulary

from pact_drake.world import (
    CollaborationType,
    Feedback,
    Intent,
    Need,
    SceneCatalog,
    Scored,
    Task,
)


def intent_matches(pred: Intent, true: Intent, vocab: Vocabulary | None = None) -> bool:
    vocab = vocab or load_vocabulary()
    return pred.id == true.id or vocab.equivalent(pred.id, true.id)


def _object_of(catalog: SceneCatalog, object_id: str) -> tuple[str, str] | None:
    for o in catalog.objects:
        if o.id == object_id:
            return o.kind, o.category
    return None


def _receptacle_of(catalog: SceneCatalog, receptacle_id: str) -> tuple[str, str] | None:
    for r in catalog.receptacles:
        if r.id == receptacle_id:
            return r.kind, r.room
    return None


def task_matches(
    pred: Task,
    true: Task,
    collaboration: CollaborationType,
    catalog: SceneCatalog,
    vocab: Vocabulary | None = None,
) -> bool:
    """Whether predicted task ``pred`` serves true task ``true`` (rules above)."""
    vocab = vocab or load_vocabulary()
    obj = _object_of(catalog, pred.object_id)
    if obj is None:
        return False
    kind, category = obj
    same_kind = kind == true.object_kind
    substitute = category == true.object_category and category in vocab.substitutable_categories
    if not (same_kind or substitute):
        return False
    got = _receptacle_of(catalog, pred.receptacle)
    if got is None:
        return False
    want = _receptacle_of(catalog, true.receptacle)
    if collaboration == CollaborationType.FREE_FORM:
        return want is not None and got[0] == want[0]
    return pred.receptacle == true.receptacle or (want is not None and got == want)


def _max_matching(adjacency: list[list[int]], n_right: int) -> list[int | None]:
    """Kuhn's augmenting paths: for each right node, the matched left node or None."""
    match_right: list[int | None] = [None] * n_right

    def augment(left: int, seen: set[int]) -> bool:
        for right in adjacency[left]:
            if right in seen:
                continue
            seen.add(right)
            if match_right[right] is None or augment(match_right[right], seen):
                match_right[right] = left
                return True
        return False

    for left in range(len(adjacency)):
        augment(left, set())
    return match_right


def _redoes_first(pred: Task, need: Need) -> bool:
    """The prediction uses the object of the task the person already performed."""
    return bool(need.tasks) and pred.object_id == need.tasks[0].object_id


def serves_remaining(
    pred: Task, need: Need, catalog: SceneCatalog, vocab: Vocabulary | None = None
) -> bool:
    """Whether ``pred`` on its own matches some remaining true task (candidate label)."""
    vocab = vocab or load_vocabulary()
    if _redoes_first(pred, need):
        return False
    return any(task_matches(pred, t, need.collaboration, catalog, vocab) for t in need.tasks[1:])


def task_verdicts(
    predicted: Sequence[Task], need: Need, catalog: SceneCatalog, vocab: Vocabulary | None = None
) -> tuple[tuple[bool, ...], tuple[bool, ...]]:
    """(task_correct per prediction, task_recall per remaining true task), one-to-one."""
    vocab = vocab or load_vocabulary()
    ct = need.collaboration
    remaining = need.tasks[1:]
    adjacency = [
        []
        if _redoes_first(p, need)
        else [j for j, t in enumerate(remaining) if task_matches(p, t, ct, catalog, vocab)]
        for p in predicted
    ]
    matched = _max_matching(adjacency, len(remaining))
    left = {m for m in matched if m is not None}
    correct = tuple(i in left for i in range(len(predicted)))
    recall = tuple(m is not None for m in matched)
    return correct, recall


def assistance_correct(
    predicted: Sequence[Task], need: Need, catalog: SceneCatalog, vocab: Vocabulary | None = None
) -> bool:
    """The paper's A_t: non-empty final tasks in a perfect matching with the remaining ones."""
    return _perfect(predicted, *task_verdicts(predicted, need, catalog, vocab))


def _perfect(predicted: Sequence[Task], correct: Sequence[bool], recall: Sequence[bool]) -> bool:
    """A_t from a task set's verdicts: non-empty, every task right, every remaining one covered."""
    return bool(predicted) and all(correct) and all(recall)


def _intents_sufficient(intents: Sequence[Intent], true: Intent, vocab: Vocabulary) -> bool:
    return bool(intents) and all(intent_matches(i, true, vocab) for i in intents)


def judge(
    need: Need,
    final_intents: tuple[Intent, ...],
    final_tasks: tuple[Task, ...],
    intent_candidates: tuple[Scored, ...],
    task_candidates: tuple[Scored, ...],
    kept_intents_before_ask: tuple[Intent, ...],
    kept_tasks_before_ask: tuple[Task, ...],
    catalog: SceneCatalog,
    vocabulary: Vocabulary | None = None,
) -> Feedback:
    """Judge one step (see the module docstring for every rule)."""
    vocab = vocabulary or load_vocabulary()
    intent_correct = _intents_sufficient(final_intents, need.intent, vocab)
    task_correct, task_recall = task_verdicts(final_tasks, need, catalog, vocab)
    score = float(_perfect(final_tasks, task_correct, task_recall))
    intent_labels = tuple(
        isinstance(s.candidate, Intent) and intent_matches(s.candidate, need.intent, vocab)
        for s in intent_candidates
    )
    task_labels = tuple(
        isinstance(s.candidate, Task) and serves_remaining(s.candidate, need, catalog, vocab)
        for s in task_candidates
    )
    kept_correct, kept_recall = task_verdicts(kept_tasks_before_ask, need, catalog, vocab)
    return Feedback(
        intent_correct=intent_correct,
        task_correct=task_correct,
        task_recall=task_recall,
        assistance_score=score,
        intent_ask_needed=not any(
            intent_matches(i, need.intent, vocab) for i in kept_intents_before_ask
        ),
        task_ask_needed=not (kept_tasks_before_ask and all(kept_correct)),
        intent_candidate_labels=intent_labels,
        task_candidate_labels=task_labels,
        assistance_before_task_ask=float(_perfect(kept_tasks_before_ask, kept_correct,
                                                  kept_recall)),
    )
