"""The person's deterministic judge: was the robot's assistance what they needed?

No LLM. The rules, exactly:

**Intent match.** A predicted intent matches the true intent iff it has the
same id, or the vocabulary (models/intents.yaml) lists one as ``equivalent``
to the other (the relation is read symmetrically, not transitively).
``intent_correct`` iff the final intent set is non-empty and *every* final
intent matches (several kept intents of which one is wrong are a conflict:
the robot would not know which to serve).

**Task match** (predicted task P against a true task T). P's object must exist
in the scene catalog; its kind and category are read from the catalog (not
from P's own fields).

* Type 1 (pick-and-place): the object matches iff it has T's kind, or it has
  T's category and that category is in the vocabulary's
  ``substitutable_categories`` (fruit, drinkware, toys: any fruit serves a
  fruit task, a tumbler serves for a mug). The receptacle matches iff it is
  T's receptacle, or it exists and has the same receptacle kind in the same
  room (another shelf of the same bookshelf, the other kitchen counter).
  P matches T iff both match.
* Type 2 (free-form): P matches T iff P's helpful object has T's kind or T's
  category (any category). The receptacle is not compared: the robot hands
  the object over where the person is.

**Task verdicts.** The *remaining* true tasks are ``need.tasks[1:]`` (the
person performed the first). ``task_correct[i]`` iff predicted task i matches
*some* true task (the performed first task included: re-proposing it is not
wrong, merely redundant). ``task_recall[j]`` iff remaining true task j is
covered in a maximum one-to-one matching between predictions and remaining
true tasks (one prediction covers at most one true task).

**Assistance score.** ``A_t = 1`` iff ``intent_correct``, the final task set is
non-empty, every final task is correct, and every remaining true task is
covered (all of ``task_recall``); else 0.

**Ask labels** (offline, for training and ask-policy quality):
``intent_ask_needed`` iff the intents kept *before* asking would not be
``intent_correct`` (no matching intent kept, or a conflicting one kept as
well). ``task_ask_needed`` iff the tasks kept before asking would fail the
task part of ``A_t`` (a wrong task, or a remaining true task uncovered).
``intent_candidate_labels[i]`` iff candidate i matches the true intent;
``task_candidate_labels[j]`` iff candidate j matches some true task.
"""

from __future__ import annotations

from collections.abc import Sequence

from human.vocabulary import Vocabulary, load_vocabulary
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
    if collaboration == CollaborationType.FREE_FORM:
        return kind == true.object_kind or category == true.object_category
    same_kind = kind == true.object_kind
    substitute = category == true.object_category and category in vocab.substitutable_categories
    if not (same_kind or substitute):
        return False
    if pred.receptacle == true.receptacle:
        return True
    got, want = _receptacle_of(catalog, pred.receptacle), _receptacle_of(catalog, true.receptacle)
    return got is not None and got == want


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


def task_verdicts(
    predicted: Sequence[Task], need: Need, catalog: SceneCatalog, vocab: Vocabulary | None = None
) -> tuple[tuple[bool, ...], tuple[bool, ...]]:
    """(task_correct per prediction, task_recall per remaining true task)."""
    vocab = vocab or load_vocabulary()
    ct = need.collaboration
    remaining = need.tasks[1:]
    correct = tuple(
        any(task_matches(p, t, ct, catalog, vocab) for t in need.tasks) for p in predicted
    )
    adjacency = [
        [j for j, t in enumerate(remaining) if task_matches(p, t, ct, catalog, vocab)]
        for p in predicted
    ]
    matched = _max_matching(adjacency, len(remaining))
    recall = tuple(m is not None for m in matched)
    return correct, recall


def _tasks_sufficient(
    predicted: Sequence[Task], need: Need, catalog: SceneCatalog, vocab: Vocabulary
) -> bool:
    correct, recall = task_verdicts(predicted, need, catalog, vocab)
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
    score = float(intent_correct and bool(final_tasks) and all(task_correct) and all(task_recall))
    intent_labels = tuple(
        isinstance(s.candidate, Intent) and intent_matches(s.candidate, need.intent, vocab)
        for s in intent_candidates
    )
    task_labels = tuple(
        isinstance(s.candidate, Task)
        and any(
            task_matches(s.candidate, t, need.collaboration, catalog, vocab) for t in need.tasks
        )
        for s in task_candidates
    )
    return Feedback(
        intent_correct=intent_correct,
        task_correct=task_correct,
        task_recall=task_recall,
        assistance_score=score,
        intent_ask_needed=not _intents_sufficient(kept_intents_before_ask, need.intent, vocab),
        task_ask_needed=not _tasks_sufficient(kept_tasks_before_ask, need, catalog, vocab),
        intent_candidate_labels=intent_labels,
        task_candidate_labels=task_labels,
    )
