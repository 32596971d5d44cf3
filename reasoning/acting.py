"""pi_act: the assistance goals for the robot's final tasks."""

from __future__ import annotations

import math

from pact_drake.world import (
    Assistance,
    CollaborationType,
    Goal,
    Observation,
    SceneCatalog,
    Task,
)

from .config import RobotConfig
from .infer import is_observed_task


def handover_receptacle(catalog: SceneCatalog, observation: Observation,
                        excluded: tuple[str, ...]) -> str:
    """The surface in the person's room nearest the person (any room if none there)."""
    usable = [r for r in catalog.receptacles if r.kind not in excluded]
    if not usable:
        raise ValueError(f"scene '{catalog.name}' has no receptacle usable for a hand-over")
    in_room = [r for r in usable if r.room == observation.person_room]
    pool = in_room or usable
    px, py = observation.person_xy
    return min(pool, key=lambda r: (math.hypot(r.center[0] - px, r.center[1] - py), r.id)).id


def pi_act(observation: Observation, catalog: SceneCatalog, tasks: tuple[Task, ...],
           config: RobotConfig) -> Assistance:
    """Goals for the final tasks: Type 1 pick_place, Type 2 bring_to_person."""
    goals: list[Goal] = []
    seen: set[str] = set()
    handover: str | None = None
    for t in tasks:
        if t.object_id in seen or is_observed_task(t, observation):
            continue
        try:
            catalog.object(t.object_id)
        except KeyError as err:
            raise ValueError(f"pi_act: task '{t.text}': {err.args[0]}") from err
        seen.add(t.object_id)
        if observation.collaboration == CollaborationType.PICK_PLACE:
            try:
                catalog.receptacle(t.receptacle)
            except KeyError as err:
                raise ValueError(f"pi_act: task '{t.text}': {err.args[0]}") from err
            goals.append(Goal("pick_place", t.object_id, t.receptacle))
        else:
            if handover is None:
                handover = handover_receptacle(catalog, observation,
                                               config.handover_excluded_kinds)
            goals.append(Goal("bring_to_person", t.object_id, handover))
    return Assistance(goals=tuple(goals))


__all__ = ["handover_receptacle", "pi_act"]
