"""JSON schemas of the MCAP event topics (``/pact/*``, ``/plan/knots``).

Each JSON channel gets its own ``jsonschema`` schema listing the fields of its
messages, so Foxglove can complete message paths, plot numbers (``/pact/step.utility``)
and filter on values (``/pact/intent_stage.data.asked``). The ``data`` payloads are
the dataclasses of :mod:`pact_drake.world` as :func:`pact_drake.world.to_jsonable`
writes them; their schemas are derived from the dataclass fields and type hints, so
they follow the records as those change.
"""

from __future__ import annotations

import dataclasses
import functools
import json
import types
import typing
from enum import IntEnum
from typing import Any

from pact_drake import world
from pact_drake.logs.mcap_log import Topics

JsonSchema = dict[str, Any]

_NUMBER_OR_NULL: JsonSchema = {"type": ["number", "null"]}


def type_schema(hint: Any) -> JsonSchema:
    """The JSON schema of values of a Python type hint (as ``to_jsonable`` writes them)."""
    if hint is Any or hint is object:
        return {}
    if hint is type(None):
        return {"type": "null"}
    if isinstance(hint, type) and issubclass(hint, bool):
        return {"type": "boolean"}
    if isinstance(hint, type) and issubclass(hint, IntEnum):
        return {"type": "integer", "enum": [int(m) for m in hint]}
    if isinstance(hint, type) and issubclass(hint, int):
        return {"type": "integer"}
    if isinstance(hint, type) and issubclass(hint, float):
        return {"type": ["number", "null"]}  # NaN and infinities are written as null
    if isinstance(hint, type) and issubclass(hint, str):
        return {"type": "string"}
    if isinstance(hint, type) and dataclasses.is_dataclass(hint):
        return dataclass_schema(hint)
    origin, args = typing.get_origin(hint), typing.get_args(hint)
    if origin in (typing.Union, types.UnionType):
        options = [type_schema(a) for a in args]
        simple = [o.get("type") for o in options]
        if all(isinstance(t, (str, list)) and len(o) == 1 for t, o in zip(simple, options,
                                                                          strict=True)):
            merged: list[str] = []
            for t in simple:
                merged += [x for x in ([t] if isinstance(t, str) else t) if x not in merged]
            return {"type": merged[0] if len(merged) == 1 else merged}
        return {"anyOf": options}
    if origin in (tuple, list):
        items = [a for a in args if a is not Ellipsis]
        if not items:
            return {"type": "array"}
        schemas = [type_schema(a) for a in items]
        if len(args) == 2 and args[1] is Ellipsis or all(s == schemas[0] for s in schemas):
            out: JsonSchema = {"type": "array", "items": schemas[0]}
            if Ellipsis not in args:
                out["minItems"] = out["maxItems"] = len(items)
            return out
        return {"type": "array", "prefixItems": schemas, "minItems": len(items),
                "maxItems": len(items)}
    if origin is dict:
        value = args[1] if len(args) == 2 else Any
        return {"type": "object", "additionalProperties": type_schema(value)}
    return {}


@functools.cache
def dataclass_schema(cls: type) -> JsonSchema:
    """An object schema with one property per dataclass field (and ``__type__``)."""
    hints = typing.get_type_hints(cls, vars(world))
    props: dict[str, JsonSchema] = {"__type__": {"const": cls.__name__}}
    required = ["__type__"]
    for f in dataclasses.fields(cls):
        props[f.name] = type_schema(hints[f.name])
        required.append(f.name)
    return {"type": "object", "title": cls.__name__, "properties": props,
            "required": required}


_HEADER: dict[str, JsonSchema] = {
    "step": {"type": "integer", "description": "step index in the episode"},
    "day": {"type": "integer"},
    "hour": {"type": "integer", "description": "simulated hour of the step"},
}


def _event(title: str, data: JsonSchema, **extra: JsonSchema) -> JsonSchema:
    return {"$schema": "https://json-schema.org/draft/2020-12/schema", "title": title,
            "type": "object", "properties": {**_HEADER, "data": data, **extra},
            "required": ["step", "day", "hour", "data"]}


_STEP: JsonSchema = {
    "$schema": "https://json-schema.org/draft/2020-12/schema", "title": "pact.Step",
    "type": "object",
    "properties": {
        **_HEADER,
        "event": {"type": "string", "enum": ["start", "end"]},
        "budget_left": {"type": "integer", "description": "questions left today"},
        "timings": {"type": "object", "additionalProperties": {"type": "number"}},
        "errors": {"type": "array", "items": {"type": "string"}},
        "assistance_score": {**_NUMBER_OR_NULL, "description": "A_t of the step (0 or 1)"},
        "physical_success": {**_NUMBER_OR_NULL,
                             "description": "fraction of executed goals that succeeded "
                                            "(null: none executed)"},
        "questions_asked": {"type": "integer"},
        "intent_asked": {"type": "integer", "description": "1 if the intent stage asked"},
        "task_asked": {"type": "integer", "description": "1 if the task stage asked"},
        "ask": {"type": "integer", "description": "1 if the step asked any question"},
        "logged_steps": {"type": "integer",
                         "description": "steps ended in this file so far (T)"},
        "utility": {**_NUMBER_OR_NULL,
                    "description": "Clarification Utility U = sum A_t / (T + K) over the "
                                   "steps of this file so far"},
        "ask_rate": {**_NUMBER_OR_NULL,
                     "description": "fraction of this file's steps so far with a question"},
    },
    "required": ["step", "day", "hour", "event"],
}

_KNOTS: JsonSchema = {
    "$schema": "https://json-schema.org/draft/2020-12/schema", "title": "pact.PlanKnots",
    "type": "object",
    "properties": {
        **_HEADER,
        "plan": {"type": "string"}, "kind": {"type": "string"},
        "start_time_s": _NUMBER_OR_NULL, "duration_s": {"type": "number"},
        "joint_names": {"type": "array", "items": {"type": "string"}},
        "knots": {"type": "object", "properties": {
            "times": {"type": "array", "items": {"type": "number"}},
            "q": {"type": "array", "items": {"type": "array", "items": {"type": "number"}}}}},
        "path": {"type": ["array", "null"],
                 "items": {"type": "array", "items": {"type": "number"}}},
        "ee_start": {"type": "array", "items": {"type": "number"}},
        "ee_end": {"type": "array", "items": {"type": "number"}},
    },
    "required": ["plan", "knots", "duration_s"],
}


def _topic_schemas() -> dict[str, JsonSchema]:
    d = dataclass_schema
    return {
        Topics.STEP: _STEP,
        Topics.NEED: _event("pact.Need", d(world.Need),
                            ground_truth={"type": "boolean", "const": True}),
        Topics.OBSERVATION: _event("pact.Observation", d(world.Observation)),
        Topics.INTENT_STAGE: _event("pact.IntentStage", d(world.StageRecord)),
        Topics.TASK_STAGE: _event("pact.TaskStage", d(world.StageRecord)),
        Topics.QUESTION: _event("pact.Question", d(world.Question)),
        Topics.ANSWER: _event("pact.Answer", d(world.Answer)),
        Topics.ASSISTANCE: _event("pact.Assistance", d(world.Assistance)),
        Topics.OUTCOME: _event("pact.Outcome", d(world.Outcome)),
        Topics.FEEDBACK: _event("pact.Feedback", d(world.Feedback)),
        Topics.ERROR: _event("pact.Error", {"type": "object", "properties": {
            "error": {"type": "string"}}, "required": ["error"]}),
        Topics.PLAN_KNOTS: _KNOTS,
    }


@functools.cache
def topic_schemas() -> dict[str, JsonSchema]:
    """The schema of every JSON topic pact-drake writes, by topic."""
    return _topic_schemas()


def schema_for(topic: str) -> tuple[str, bytes]:
    """(schema name, encoded JSON schema) of a JSON topic; an unknown topic gets an
    open object schema named after it."""
    schema = topic_schemas().get(topic)
    if schema is None:
        return f"pact.Event{topic}", json.dumps({"type": "object"}).encode()
    return schema["title"], json.dumps(schema, sort_keys=True).encode()


__all__ = ["dataclass_schema", "schema_for", "topic_schemas", "type_schema"]
