"""The typed Scenario: one documented dataclass per component, loaded from YAML.

Named scenarios live in ``models/scenarios.yaml`` (a mapping name -> scenario; YAML
anchors and ``<<:`` merge keys let one scenario extend another). Merge keys merge
deeply here: ``<<: *default`` then ``episode: {days: 3}`` changes ``episode.days``
and keeps every other ``episode`` field of ``default`` (plain YAML would replace the
whole ``episode`` mapping). Any field can be overridden from the command line with
``section.field=value``::

    scenario = load_scenario("quick", ["episode.days=3", "station.scene=loft"])

Loading is strict: unknown keys, wrong types and malformed YAML raise
:class:`ScenarioError`, whose message names the file, the field path and what was
expected. (This is the ``yaml_load_typed`` pattern of Drake's hardware_sim, written
out here so that it also handles dataclasses declared with postponed annotations,
such as :class:`planners.config.PlanningConfig`, and reports errors by field.)

No Drake import: the scenario is plain data.
"""

from __future__ import annotations

import copy
import dataclasses
import types
import typing
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from pact_drake.models import SAFE_LOADER, model_path
from pact_drake.planners.config import PlanningConfig


class ScenarioError(ValueError):
    """A malformed scenario or override: names the source, the field and what was expected."""

    def __init__(self, source: str, field_path: str, message: str) -> None:
        self.source = source
        self.field = field_path
        super().__init__(f"{source}: {field_path or '<root>'}: {message}")


@dataclass
class StationConfig:
    """How the Drake station is built and simulated.

    Attributes:
        scene: scene name under ``models/scenes`` (``pact-drake scenes`` lists them) or a
            scene YAML file (checked against the scene rules on load).
        time_step: discrete MultibodyPlant step (s). 0.02 s: on the execution regression
            table (``benchmarks/physics_step.py``) it places every object where 0.01 s and
            0.005 s do (within 0.1 mm of their median offset from kinematic fidelity), with
            PD tracking errors about a third larger, in about half the wall time.
        contact_model: ``point`` (fast, the default) or ``hydroelastic_with_fallback``.
        discrete_contact_approximation: ``sap`` (default), ``tamsi``, ``similar`` or ``lagged``.
        object_friction: Coulomb friction of movable objects and surfaces.
        fetch_gravity: simulate gravity on the Fetch (False: PD tracking is exact, the
            real robot's controllers compensate gravity too).
        arm_kp, arm_kd: PD gains of the arm and head joint actuators.
        torso_kp, torso_kd: PD gains of the torso lift (prismatic, N/m and N s/m).
        base_kp, base_kd: PD gains of the planar base actuators (x, y, yaw); stiff, so
            that a swinging arm barely pushes the base sideways (a differential drive
            cannot move so; docs/base_motion.md).
        gripper_kp, gripper_kd: PD gains of the finger actuators.
        sleep_resting_objects: let resting objects far from the robot's hand and the
            person's hands sleep (contacts off, weight carried, exactly still); they wake
            when a hand comes within ``wake_radius``. Cuts resting physics cost several
            times; False simulates every object every step.
        wake_radius: distance (m) from a hand (robot grasp frame, wrist; person's hands)
            within which objects are awake.
        sleep_speed: an awake object slower than this (m/s) may fall asleep...
        sleep_angular_speed: ...if it also turns slower than this (rad/s; box objects
            rock in place at a few hundredths of a rad/s under point contact at 10 ms steps).
        sleep_check_period: how often (s of simulated time) sleep and wake are decided.
        settle_seconds: physics time simulated after the person sets an object down.
        clip_step: simulation increment while playing a motion clip (s).
        meshcat: start Meshcat and visualise the station.
        publish_period: Meshcat publish period (s).
    """

    scene: str = "apartment"
    time_step: float = 0.02
    contact_model: str = "point"
    discrete_contact_approximation: str = "sap"
    object_friction: float = 0.8
    fetch_gravity: bool = False
    arm_kp: float = 400.0
    arm_kd: float = 40.0
    torso_kp: float = 20000.0
    torso_kd: float = 1500.0
    base_kp: float = 16000.0
    base_kd: float = 1600.0
    gripper_kp: float = 300.0
    gripper_kd: float = 10.0
    sleep_resting_objects: bool = True
    wake_radius: float = 0.6
    sleep_speed: float = 0.005
    sleep_angular_speed: float = 0.05
    sleep_check_period: float = 0.1
    settle_seconds: float = 0.5
    clip_step: float = 0.05
    meshcat: bool = False
    publish_period: float = 0.04


@dataclass
class EpisodeConfig:
    """What one run of the PACT protocol does.

    Attributes:
        days: simulated days.
        steps_per_day: hourly steps per day (12: 9 am to 8 pm).
        collaboration: 1 (pick-and-place) or 2 (free-form).
        setting: protocol setting: ``same_person_same_scene``, ``same_person_diff_scenes``,
            ``diff_people_same_scene`` or ``diff_people_diff_scenes``
            (:data:`pact_drake.run.protocol.SETTING_NAMES`).
        person: profile id of the simulated person (``person_01``) or a profile YAML file.
        method: a method of ``pact-drake benchmark --list`` (ASK-RL, No-Ask, ASK-L2D,
            ASK-ZeroShot, ...).
        fidelity: ``physics`` (simulate execution), ``hybrid`` (physics, but base
            drives with an empty, still arm stepped kinematically; opt-in, faster),
            ``kinematic`` (the same plans, no contact) or ``none`` (nothing
            executed, no Drake).
        ask_budget: questions allowed per day (20: the smallest of the swept budgets on
            which the best learned policy runs out on fewer than 20% of days in every
            cell, so the policy, not the budget, decides how often it asks;
            docs/metrics.md).
        c_ask: cost of asking one question.
        c_err: cost of an error.
        first_hour: clock hour of the first step.
        output_dir: where runs write their records.
        llm_timeout_s: seconds per LLM request of prompting methods (None:
            ``PACT_LLM_TIMEOUT_S``, else 60).
        llm_retries: LLM request retries after the first try (None: ``PACT_LLM_RETRIES``,
            else 2).
        llm_cache: LLM response cache of prompting methods: ``read_write`` (reuse and
            record), ``replay`` (answers only from the cache, no server) or ``off``
            (see :mod:`pact_drake.run.llm`).
        llm_cache_dir: the cache's folder (None: ``PACT_LLM_CACHE``, else
            ``<run dir>/llm_cache``).
        feedback: when the judge's labels reach the robot: ``end_of_day`` (the paper:
            within a day the robot has only its observations, actions and answers) or
            ``each_step`` (COOPERA's hourly ground truth).
        c_ask_intent: cost of one intent question in the cost-weighted utility U_w.
        c_ask_task: cost of one task question in U_w (1 and 1: U_w is the paper's U).
    """

    days: int = 1
    steps_per_day: int = 12
    collaboration: int = 1
    setting: str = "same_person_same_scene"
    person: str = "person_01"
    method: str = "ASK-RL"
    fidelity: str = "physics"
    ask_budget: int = 20
    c_ask: float = 0.3
    c_err: float = 1.0
    first_hour: int = 9
    output_dir: str = "runs"
    llm_timeout_s: float | None = None
    llm_retries: int | None = None
    llm_cache: str = "read_write"
    llm_cache_dir: str | None = None
    feedback: str = "end_of_day"
    c_ask_intent: float = 1.0
    c_ask_task: float = 1.0


ANSWER_MODELS: tuple[str, ...] = ("paper", "conversational")  # human.answers.ANSWER_MODELS
LLM_CACHE_MODES: tuple[str, ...] = ("read_write", "replay", "off")  # pact_drake.run.llm


@dataclass
class PersonConfig:
    """The simulated person (``human:`` in YAML).

    Attributes:
        answers: ``paper`` (an intent question reveals the intent, a task question the
            remaining tasks) or ``conversational`` (answers follow the question; an
            impatient person answers briefly or declines; see human/answers.py).
        habits: the chance (0..1) that a step's need is done the person's usual way for
            its intent: the same kinds of tasks, objects and places every habitual time,
            as far as the scene has them (``HumanConfig.habit_strength``, human/habits.py).
            None: the simulator's default (0, the person validated against the paper).
    """

    answers: str = "paper"
    habits: float | None = None


@dataclass
class Scenario:
    """Everything one run needs; every random stream derives from ``random_seed``."""

    name: str = "default"
    random_seed: int = 0
    station: StationConfig = field(default_factory=StationConfig)
    episode: EpisodeConfig = field(default_factory=EpisodeConfig)
    planning: PlanningConfig = field(default_factory=PlanningConfig)
    human: PersonConfig = field(default_factory=PersonConfig)


# --------------------------------------------------------------------------
# Typed conversion
# --------------------------------------------------------------------------


def _hints(cls: type) -> dict[str, Any]:
    return typing.get_type_hints(cls)


def _type_label(tp: Any) -> str:
    return getattr(tp, "__name__", None) or str(tp)


def _convert(value: Any, tp: Any, source: str, path: str) -> Any:
    """``value`` checked and converted to the annotated type ``tp``."""
    origin = typing.get_origin(tp)
    if origin in (typing.Union, types.UnionType):
        args = typing.get_args(tp)
        if value is None and type(None) in args:
            return None
        errors = []
        for arg in args:
            if arg is type(None):
                continue
            try:
                return _convert(value, arg, source, path)
            except ScenarioError as exc:
                errors.append(str(exc))
        raise ScenarioError(source, path, f"expected {tp}, got {value!r}")
    if origin in (list, tuple):
        if not isinstance(value, (list, tuple)):
            raise ScenarioError(source, path, f"expected a list, got {_describe(value)}")
        args = typing.get_args(tp)
        item_tp = args[0] if args else Any
        items = [_convert(v, item_tp, source, f"{path}[{i}]") for i, v in enumerate(value)]
        return tuple(items) if origin is tuple else items
    if dataclasses.is_dataclass(tp):
        return _build(tp, value, source, path)
    if tp is Any:
        return value
    if tp is bool:
        if isinstance(value, bool):
            return value
        raise ScenarioError(source, path, f"expected a bool (true/false), got {_describe(value)}")
    if tp is int:
        if isinstance(value, int) and not isinstance(value, bool):
            return value
        raise ScenarioError(source, path, f"expected an int, got {_describe(value)}")
    if tp is float:
        if isinstance(value, (int, float)) and not isinstance(value, bool):
            return float(value)
        raise ScenarioError(source, path, f"expected a float, got {_describe(value)}")
    if tp is str:
        if isinstance(value, str):
            return value
        raise ScenarioError(source, path, f"expected a string, got {_describe(value)}")
    raise ScenarioError(source, path, f"unsupported field type {_type_label(tp)}")


def _describe(value: Any) -> str:
    return "nothing" if value is None else f"{type(value).__name__} {value!r}"


def _build(cls: type, data: Any, source: str, path: str, defaults: Any = None) -> Any:
    """A ``cls`` instance from the mapping ``data`` (missing fields keep ``defaults``)."""
    if data is None:
        data = {}
    if not isinstance(data, dict):
        raise ScenarioError(source, path, f"expected a mapping for {cls.__name__}, got "
                            f"{_describe(data)}")
    hints = _hints(cls)
    names = [f.name for f in dataclasses.fields(cls)]
    base = defaults if defaults is not None else cls()
    kwargs = {}
    for key, value in data.items():
        sub = f"{path}.{key}" if path else str(key)
        if key not in hints or key not in names:
            raise ScenarioError(source, sub, f"unknown field of {cls.__name__} (expected one "
                                f"of: {', '.join(names)})")
        tp = hints[key]
        if dataclasses.is_dataclass(tp):
            kwargs[key] = _build(tp, value, source, sub, getattr(base, key))
        else:
            kwargs[key] = _convert(value, tp, source, sub)
    return dataclasses.replace(base, **kwargs)


# --------------------------------------------------------------------------
# Loading
# --------------------------------------------------------------------------


def scenarios_file() -> Path:
    """``models/scenarios.yaml``: the named scenarios."""
    return model_path("scenarios.yaml")


def deep_merge(base: Any, over: Any) -> Any:
    """``over`` laid onto ``base``: mappings merge key by key, anything else replaces."""
    if not (isinstance(base, dict) and isinstance(over, dict)):
        return copy.deepcopy(over)
    out = copy.deepcopy(base)
    for key, value in over.items():
        out[key] = deep_merge(out[key], value) if key in out else copy.deepcopy(value)
    return out


class _DeepMergeLoader(SAFE_LOADER):
    """A safe YAML loader whose ``<<:`` merge keys merge nested mappings too."""


def _deep_merge_mapping(loader: _DeepMergeLoader, node: yaml.MappingNode) -> dict:
    merged: dict = {}
    own: dict = {}
    for key_node, value_node in node.value:
        if key_node.tag == "tag:yaml.org,2002:merge":
            bases = value_node.value if isinstance(value_node, yaml.SequenceNode) else [
                value_node]
            # YAML: of several bases the first wins, so lay them on in reverse order
            for base_node in reversed(bases):
                if not isinstance(base_node, yaml.MappingNode):
                    raise yaml.constructor.ConstructorError(
                        "while constructing a mapping", node.start_mark,
                        "a '<<' merge key needs a mapping (or a list of them)",
                        base_node.start_mark)
                merged = deep_merge(merged, loader.construct_object(base_node, deep=True))
            continue
        key = loader.construct_object(key_node, deep=True)
        own[key] = loader.construct_object(value_node, deep=True)
    return deep_merge(merged, own)


_DeepMergeLoader.add_constructor("tag:yaml.org,2002:map", _deep_merge_mapping)


def load_yaml_text(text: str) -> Any:
    """YAML text as data, ``<<:`` merging nested mappings (see the module docstring)."""
    return yaml.load(text, Loader=_DeepMergeLoader)  # a (C)SafeLoader subclass


def _read_yaml(path: Path) -> Any:
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise ScenarioError(str(path), "", f"cannot read the file: {exc}") from exc
    try:
        return load_yaml_text(text)
    except yaml.YAMLError as exc:
        raise ScenarioError(str(path), "", f"malformed YAML: {exc}") from exc


def list_scenarios() -> list[str]:
    """Names of the scenarios in ``models/scenarios.yaml``."""
    data = _read_yaml(scenarios_file())
    return [k for k in data if not str(k).startswith("_")] if isinstance(data, dict) else []


def scenario_from_dict(data: Any, source: str = "<dict>", name: str | None = None) -> Scenario:
    """A Scenario from a plain mapping (checked like a file)."""
    scenario = _build(Scenario, data, source, "")
    if name is not None and not (isinstance(data, dict) and "name" in data):
        scenario = dataclasses.replace(scenario, name=name)
    return scenario


def load_scenario(name_or_path: str | Path = "default", overrides: list[str] | None = None
                  ) -> Scenario:
    """Load a named scenario (``quick``) or a YAML file holding one, then apply overrides.

    A file may hold a single scenario, or a mapping of named scenarios when given as
    ``path.yaml:name``. Overrides are ``section.field=value`` strings, converted to the
    field's type (``episode.days=3``, ``station.scene=loft``, ``random_seed=7``).
    """
    text = str(name_or_path)
    file_part, child = text, ""
    for ext in (".yaml:", ".yml:"):
        if ext in text:
            head, _, child = text.partition(ext)
            file_part = head + ext[:-1]
    if file_part.endswith((".yaml", ".yml")):
        path = Path(file_part)
        data = _read_yaml(path)
        if child:
            data = _named(data, child, str(path))
        scenario = scenario_from_dict(data, str(path), name=child or path.stem)
    else:
        path = scenarios_file()
        data = _named(_read_yaml(path), text, str(path))
        scenario = scenario_from_dict(data, str(path), name=text)
    return apply_overrides(scenario, overrides or [])


def _named(data: Any, name: str, source: str) -> Any:
    if not isinstance(data, dict):
        raise ScenarioError(source, "", f"expected a mapping of named scenarios, got "
                            f"{_describe(data)}")
    if name not in data:
        known = ", ".join(k for k in data if not str(k).startswith("_"))
        raise ScenarioError(source, name, f"unknown scenario (available: {known})")
    return data[name]


def apply_overrides(scenario: Scenario, overrides: list[str]) -> Scenario:
    """``scenario`` with ``section.field=value`` overrides applied, each type-checked."""
    for item in overrides:
        source = f"override '{item}'"
        key, sep, raw = item.partition("=")
        key = key.strip()
        if not sep or not key:
            raise ScenarioError(source, key, "expected the form section.field=value")
        parts = key.split(".")
        tp: Any = Scenario
        for i, part in enumerate(parts):
            hints = _hints(tp) if dataclasses.is_dataclass(tp) else {}
            if part not in hints:
                where = ".".join(parts[:i]) or "the scenario"
                known = ", ".join(f.name for f in dataclasses.fields(tp)) if hints else ""
                raise ScenarioError(source, key, f"'{part}' is not a field of {where}"
                                    + (f" (expected one of: {known})" if known else ""))
            tp = hints[part]
        value = raw if tp is str else _parse_scalar(raw, source, key)
        nested: Any = value
        for part in reversed(parts):
            nested = {part: nested}
        scenario = _build(Scenario, nested, source, "", scenario)
    return scenario


def _parse_scalar(raw: str, source: str, key: str) -> Any:
    try:
        return yaml.load(raw, Loader=SAFE_LOADER) if raw.strip() else None
    except yaml.YAMLError as exc:
        raise ScenarioError(source, key, f"malformed value: {exc}") from exc


def scenario_to_dict(scenario: Scenario) -> dict[str, Any]:
    """The scenario as plain data (for logs and run records)."""
    return dataclasses.asdict(scenario)


# --------------------------------------------------------------------------
# Range validation
# --------------------------------------------------------------------------

FIDELITIES: tuple[str, ...] = ("physics", "hybrid", "kinematic", "none")
CONTACT_MODELS: tuple[str, ...] = ("point", "hydroelastic", "hydroelastic_with_fallback")
CONTACT_APPROXIMATIONS: tuple[str, ...] = ("sap", "tamsi", "similar", "lagged")
FEEDBACK_TIMINGS: tuple[str, ...] = ("end_of_day", "each_step")  # reasoning.robot's
MAX_DAYS = 1000
MAX_STEPS_PER_DAY = 15  # pact_drake.run.protocol.hours


def _check_range(source: str, path: str, value: float, lo: float | None = None,
                 hi: float | None = None, *, strict_lo: bool = False) -> None:
    bad_lo = lo is not None and (value <= lo if strict_lo else value < lo)
    bad_hi = hi is not None and value > hi
    if value != value or bad_lo or bad_hi:  # NaN fails every comparison
        if lo is not None and hi is not None:
            want = f"> {lo} and <= {hi}" if strict_lo else f"in {lo}..{hi}"
        elif lo is not None:
            want = f"> {lo}" if strict_lo else f">= {lo}"
        else:
            want = f"<= {hi}"
        raise ScenarioError(source, path, f"must be {want}, got {value!r}")


def _check_choice(source: str, path: str, value: Any, valid: tuple) -> None:
    if value not in valid:
        raise ScenarioError(source, path, f"'{value}' is not valid (valid values: "
                            f"{', '.join(str(v) for v in valid)})")


def validate_ranges(scenario: Scenario, source: str = "scenario") -> Scenario:
    """Check every value's range and choice (days, steps, hours, seeds, gains...).

    Raises :class:`ScenarioError` naming the field and its valid values. The scene,
    person, method and setting are checked against their catalogs by
    :func:`pact_drake.run.validate.validate_run`.
    """
    ep, st = scenario.episode, scenario.station
    _check_range(source, "random_seed", scenario.random_seed, 0, 2**63 - 1)
    _check_range(source, "episode.days", ep.days, 1, MAX_DAYS)
    _check_range(source, "episode.steps_per_day", ep.steps_per_day, 1, MAX_STEPS_PER_DAY)
    _check_range(source, "episode.first_hour", ep.first_hour, 0, 23)
    if ep.first_hour + ep.steps_per_day - 1 > 23:
        raise ScenarioError(source, "episode.first_hour", (
            f"{ep.first_hour} with {ep.steps_per_day} steps per day runs past 23:00 "
            f"(valid: 0..{24 - ep.steps_per_day} for {ep.steps_per_day} steps)"))
    _check_choice(source, "episode.collaboration", ep.collaboration, (1, 2))
    _check_choice(source, "episode.fidelity", ep.fidelity, FIDELITIES)
    _check_choice(source, "human.answers", scenario.human.answers, ANSWER_MODELS)
    if scenario.human.habits is not None:
        _check_range(source, "human.habits", scenario.human.habits, 0, 1)
    _check_range(source, "episode.ask_budget", ep.ask_budget, 0)
    _check_range(source, "episode.c_ask", ep.c_ask, 0)
    _check_range(source, "episode.c_err", ep.c_err, 0)
    _check_choice(source, "episode.feedback", ep.feedback, FEEDBACK_TIMINGS)
    _check_range(source, "episode.c_ask_intent", ep.c_ask_intent, 0)
    _check_range(source, "episode.c_ask_task", ep.c_ask_task, 0)
    if ep.llm_timeout_s is not None:
        _check_range(source, "episode.llm_timeout_s", ep.llm_timeout_s, 0, strict_lo=True)
    if ep.llm_retries is not None:
        _check_range(source, "episode.llm_retries", ep.llm_retries, 0, 20)
    _check_choice(source, "episode.llm_cache", ep.llm_cache, LLM_CACHE_MODES)
    if not ep.output_dir.strip():
        raise ScenarioError(source, "episode.output_dir", "must be a folder path, got ''")
    _check_range(source, "station.time_step", st.time_step, 0, 0.1, strict_lo=True)
    _check_choice(source, "station.contact_model", st.contact_model, CONTACT_MODELS)
    _check_choice(source, "station.discrete_contact_approximation",
                  st.discrete_contact_approximation, CONTACT_APPROXIMATIONS)
    for name in ("object_friction", "arm_kp", "arm_kd", "torso_kp", "torso_kd", "base_kp",
                 "base_kd", "gripper_kp", "gripper_kd", "wake_radius", "settle_seconds"):
        _check_range(source, f"station.{name}", getattr(st, name), 0)
    for name in ("sleep_speed", "sleep_angular_speed", "sleep_check_period", "clip_step",
                 "publish_period"):
        _check_range(source, f"station.{name}", getattr(st, name), 0, strict_lo=True)
    for f in dataclasses.fields(scenario.planning):
        value = getattr(scenario.planning, f.name)
        items = value if isinstance(value, tuple) else (value,)
        for i, v in enumerate(items):
            if isinstance(v, (int, float)) and not isinstance(v, bool):
                sub = f"planning.{f.name}" + (f"[{i}]" if isinstance(value, tuple) else "")
                _check_range(source, sub, v, 0, strict_lo=f.name.endswith(
                    ("_s", "_rad", "speed", "accel", "_budget", "_threads")))
    return scenario
