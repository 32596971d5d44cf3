"""Infer_m: update the kept set with the person's answer, when there is one.

No answer (not asked, or an answer with nothing usable in it): the kept set
is the final result. An intent answer replaces the kept intents with the
clarified intent. A task answer replaces the kept tasks with the answered
tasks (minus the observed first task, which is already done).
"""

from __future__ import annotations

from pact_drake.world import Answer, Intent, Observation, Scored, Stage, Task


def kept_items(candidates: tuple[Scored, ...]) -> tuple:
    """The kept candidates, best score first."""
    kept = [s for s in candidates if s.kept]
    kept.sort(key=lambda s: -s.score)
    return tuple(s.candidate for s in kept)


def infer_intent(candidates: tuple[Scored, ...], answer: Answer | None) -> tuple[Intent, ...]:
    if answer is not None and answer.stage != Stage.INTENT:
        raise ValueError(f"infer_intent got an answer for stage '{answer.stage}'")
    if answer is not None and answer.intent is not None:
        return (answer.intent,)
    return kept_items(candidates)


def is_observed_task(task: Task, observation: Observation) -> bool:
    """The first task the robot watched (done already, never re-executed)."""
    if task.kind == "pick_place":
        return task.object_id == observation.moved_object and (
            observation.moved_to is None or task.receptacle == observation.moved_to)
    return (task.object_id == observation.held_object
            and task.receptacle == observation.interacted
            and (task.motion is None or task.motion == observation.activity))


def infer_task(candidates: tuple[Scored, ...], answer: Answer | None,
               observation: Observation) -> tuple[Task, ...]:
    if answer is not None and answer.stage != Stage.TASK:
        raise ValueError(f"infer_task got an answer for stage '{answer.stage}'")
    if answer is not None and answer.tasks:
        out: list[Task] = []
        seen: set[tuple[str, str]] = set()
        for t in answer.tasks:
            key = (t.object_id, t.receptacle)
            if key in seen or is_observed_task(t, observation):
                continue
            seen.add(key)
            out.append(t)
        if out:
            return tuple(out)
    return kept_items(candidates)
