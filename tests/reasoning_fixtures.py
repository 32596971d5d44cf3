"""Shared helpers for the reasoning tests: a scene, observations, test policies."""

from __future__ import annotations

from pact_drake.catalog import load_scene
from pact_drake.world import CollaborationType, Observation
from reasoning.ask_policy import AskContext, AskDecision, AskPolicy


def scene():
    return load_scene("apartment")


def type1_observation(day: int = 0, hour: int = 9) -> Observation:
    return Observation(
        day=day, hour=hour, scene="apartment", collaboration=CollaborationType.PICK_PLACE,
        person_room="kitchen", activity="pick_place", moved_object="white_bowl",
        moved_from="kitchen_counter", moved_to="dining_table", interacted=None,
        held_object=None,
        task_text="pick up the bowl from the kitchen counter and put it on the dining table",
        person_xy=(1.0, 1.0))


def type2_observation(day: int = 0, hour: int = 14) -> Observation:
    return Observation(
        day=day, hour=hour, scene="apartment", collaboration=CollaborationType.FREE_FORM,
        person_room="living_room", activity="read", moved_object=None, moved_from=None,
        moved_to=None, interacted="sofa", held_object="blue_book", task_text=None,
        person_xy=(3.0, 1.0))


class ScriptedPolicy(AskPolicy):
    """Test double of the AskPolicy interface: a fixed answer, and it records calls."""

    name = "scripted"

    def __init__(self, ask: bool) -> None:
        self.ask = ask
        self.contexts: list[AskContext] = []
        self.records: list[tuple[bool, bool]] = []
        self.days: list[int] = []

    def decide(self, ctx: AskContext) -> AskDecision:
        self.contexts.append(ctx)
        return AskDecision(ask=self.ask, probability=1.0 if self.ask else 0.0)

    def record(self, ctx, decision, asked, needed) -> None:
        self.records.append((asked, needed))

    def end_of_day(self, day: int) -> dict[str, float]:
        self.days.append(day)
        return {"days": float(len(self.days))}
