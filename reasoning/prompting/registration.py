"""Adds the prompting methods and Direct Prompting to :mod:`reasoning.methods`.

ASK-ZeroShot .. ASK-UoT: PACT's pipeline (threshold-filtered heads) with a
prompting ask policy per stage over the given backend.

Direct-Prompting: the LLM names one intent and its tasks, everything named
is accepted, and the robot never asks. It plugs into the Robot through the
:class:`~reasoning.robot.Selection` override hooks; since those receive only
the observation, :class:`DirectPromptingRobot` hands the selection the
step's catalog and person label first (see ``act``).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from pact_drake.world import CollaborationType, Intent, Observation, Scored

from ..ask_policy import RobotState
from ..llm_heads import accepted, direct_prompting
from ..robot import Robot, Selection
from . import PROMPTING_POLICIES


class DirectPromptingSelection(Selection):
    """Kept sets straight from the LLM (one intent, its tasks); no learning."""

    name = "direct_prompting"
    learns = False

    def __init__(self, backend: Any, vocabulary: Any, config: Any) -> None:
        self.backend = backend
        self.vocabulary = vocabulary
        self.config = config
        self.catalog = None
        self.person_label = ""
        self._tasks: tuple[Scored, ...] = ()
        self.last_info: dict[str, Any] = {}

    def _state(self, observation: Observation) -> RobotState:
        return RobotState(
            observation=observation,
            day=observation.day,
            hour=observation.hour,
            person_label=self.person_label,
        )

    def intent_override(self, observation: Observation) -> tuple[Scored, ...]:
        if self.catalog is None:
            raise RuntimeError("DirectPromptingSelection used outside DirectPromptingRobot.act")
        cfg = self.config
        n_tasks = (
            getattr(cfg, "type1_remaining_tasks", 2)
            if observation.collaboration == CollaborationType.PICK_PLACE
            else getattr(cfg, "type2_remaining_tasks", 4)
        )
        intent, tasks, info = direct_prompting(
            self.backend,
            self._state(observation),
            self.vocabulary,
            self.catalog,
            n_tasks,
            excluded_kinds=tuple(getattr(cfg, "unreachable_receptacle_kinds", ())),
        )
        self.last_info = info
        self._tasks = accepted(tasks)
        return accepted([intent]) if isinstance(intent, Intent) else ()

    def task_override(self, observation: Observation) -> tuple[Scored, ...]:
        return self._tasks


class DirectPromptingRobot(Robot):
    def act(self, observation, catalog, ask, budget, person_label: str = ""):
        sel = self.selection
        if isinstance(sel, DirectPromptingSelection):
            sel.catalog = catalog
            sel.person_label = person_label
        return super().act(observation, catalog, ask, budget, person_label)


def _prompting_factory(name: str) -> Callable[..., Robot]:
    cls = PROMPTING_POLICIES[name]

    def factory(config, seed: int, *, oracle=None, backend=None, **kw: Any) -> Robot:
        from pact_drake.world import Stage

        from ..methods import _robot

        policies = (
            cls(Stage.INTENT, seed, config, backend),
            cls(Stage.TASK, seed, config, backend),
        )
        return _robot(config, seed, policies, name, **kw)

    return factory


def _direct_factory(config, seed: int, *, oracle=None, backend=None, **kw: Any) -> Robot:
    from pact_drake.world import Stage

    from ..methods import policy_class
    from ..vocabulary import load_vocabulary

    if backend is None:
        raise ValueError("Direct-Prompting needs an LLM backend")
    vocabulary = kw.pop("vocabulary", None) or load_vocabulary()
    no_ask = policy_class("no_ask")
    selection = DirectPromptingSelection(backend, vocabulary, config)
    return DirectPromptingRobot(
        config,
        no_ask(Stage.INTENT, seed, config),
        no_ask(Stage.TASK, seed, config),
        seed,
        selection=selection,
        vocabulary=vocabulary,
        method="Direct-Prompting",
        **kw,
    )


DESCRIPTIONS = {
    "ASK-ZeroShot": "Prompt-only ask policy: the rule prompt over the pre-ask state, 1 LLM call.",
    "ASK-FewShot": "ZeroShot prompt plus one NoAsk and one Ask example, 1 LLM call.",
    "ASK-ToT": "Tree of thoughts (D=2, B=2, branch scores 0/1/2), 13 LLM calls.",
    "ASK-ProactiveCoT": "Proactive sub-question reasoning (T=2), 5 LLM calls.",
    "ASK-UoT": "Uncertainty of thoughts over {Ask, NoAsk} (T=2, 3 checks), at most 19 LLM calls.",
}


def register_prompting_methods() -> None:
    """Register (idempotently) the five prompting methods and Direct-Prompting."""
    from .. import methods

    for name in PROMPTING_POLICIES:
        if name not in methods.METHODS:
            methods.register(
                methods.MethodSpec(
                    name,
                    "prompting",
                    DESCRIPTIONS[name],
                    _prompting_factory(name),
                    needs_backend=True,
                )
            )
    if "Direct-Prompting" not in methods.METHODS:
        methods.register(
            methods.MethodSpec(
                "Direct-Prompting",
                "prompting",
                "The LLM names one intent and its tasks; all accepted, never asks.",
                _direct_factory,
                needs_backend=True,
            )
        )
