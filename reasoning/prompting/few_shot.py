"""ASK-FewShot: the ZeroShot rule prompt plus one NoAsk and one Ask example, one call.

The two demonstrations are rendered with the same state renderer as the real
query (fixed, invented households), as earlier user/assistant turns.
"""

from __future__ import annotations

from functools import lru_cache

from pact_drake.world import CollaborationType, Intent, Observation, Scored, Stage, Task

from ..ask_policy import AskContext, HistoryItem, RobotState
from .base import PromptingPolicy
from .prompts import ASK_SENTENCE, NO_ASK_SENTENCE, PromptLimits, final_question, render_state


def _example_contexts(stage: str) -> tuple[AskContext, AskContext]:
    """(NoAsk example, Ask example) for one stage."""
    obs = Observation(
        day=3,
        hour=8,
        scene="example_flat",
        collaboration=CollaborationType.PICK_PLACE,
        person_room="kitchen",
        activity="pick_place",
        moved_object="mug_1",
        moved_from="shelf_1",
        moved_to="counter_1",
        interacted=None,
        held_object=None,
        task_text="put the mug on the counter",
    )
    state_clear = RobotState(
        observation=obs,
        day=3,
        hour=8,
        retrieved=(
            HistoryItem(2, 8, "day 2 08:00: intent 'make a cup of coffee'", 0.9, "make_coffee"),
        ),
        inferred_profile="early riser who drinks coffee every morning",
        inferred_traits={"conscientiousness": 0.8},
    )
    obs_unclear = Observation(
        day=3,
        hour=15,
        scene="example_flat",
        collaboration=CollaborationType.PICK_PLACE,
        person_room="living_room",
        activity="pick_place",
        moved_object="book_1",
        moved_from="shelf_2",
        moved_to="table_2",
        interacted=None,
        held_object=None,
        task_text="put the book on the table",
    )
    state_unclear = RobotState(
        observation=obs_unclear, day=3, hour=15, inferred_profile="not enough history yet"
    )
    if stage == Stage.INTENT:
        clear = (
            Scored(Intent("make_coffee", "make a cup of coffee"), 0.86, True),
            Scored(Intent("wash_dishes", "wash the dishes"), 0.08, False),
        )
        unclear = (
            Scored(Intent("read_book", "read a book"), 0.31, False),
            Scored(Intent("tidy_living_room", "tidy the living room"), 0.29, False),
            Scored(Intent("study", "study for an exam"), 0.27, False),
        )
        finals_clear: tuple = ()
        finals_unclear: tuple = ()
    else:
        clear = (
            Scored(
                Task(
                    "pick_place",
                    "put the coffee can on the counter",
                    "coffee_can_1",
                    "coffee_can",
                    "food",
                    "counter_1",
                    "shelf_1",
                ),
                0.81,
                True,
            ),
            Scored(
                Task(
                    "pick_place",
                    "put the sugar box on the counter",
                    "sugar_box_1",
                    "sugar_box",
                    "food",
                    "counter_1",
                    "shelf_1",
                ),
                0.74,
                True,
            ),
        )
        unclear = (
            Scored(
                Task(
                    "pick_place",
                    "put the pillow on the sofa",
                    "pillow_1",
                    "pillow",
                    "decor",
                    "sofa_1",
                    "bed_1",
                ),
                0.35,
                False,
            ),
            Scored(
                Task(
                    "pick_place",
                    "put the notebook on the desk",
                    "notebook_1",
                    "notebook",
                    "stationery",
                    "desk_1",
                    "table_2",
                ),
                0.33,
                False,
            ),
        )
        finals_clear = (Intent("make_coffee", "make a cup of coffee"),)
        finals_unclear = (Intent("read_book", "read a book"), Intent("study", "study for an exam"))
    return (
        AskContext(stage, state_clear, clear, 3, 4, finals_clear),
        AskContext(stage, state_unclear, unclear, 3, 4, finals_unclear),
    )


@lru_cache(maxsize=8)
def example_turns(stage: str, limits: PromptLimits | None = None) -> tuple[dict, ...]:
    limits = limits or PromptLimits()
    no_ask, ask = _example_contexts(stage)
    turns = []
    for ctx, answer in ((no_ask, NO_ASK_SENTENCE), (ask, ASK_SENTENCE[stage])):
        turns.append(
            {
                "role": "user",
                "content": f"Example state:\n{render_state(ctx, limits)}\n{final_question(stage)}",
            }
        )
        turns.append({"role": "assistant", "content": answer})
    return tuple(turns)


class FewShotPolicy(PromptingPolicy):
    name = "ASK-FewShot"
    max_calls = 1

    def _reason(self, ctx: AskContext) -> bool | None:
        examples = example_turns(ctx.stage, self.config.limits)
        user = f"Now the real state (shown above).\n{final_question(ctx.stage)}"
        return self._final_decision("decision", user, examples=examples, logprobs=True)
