"""A JSON Schema (draft 2020-12) of scenario and study files, for editors.

``launchopt schema`` prints :func:`json_schema`; an editor with
yaml-language-server (VS Code's YAML extension, Neovim, Emacs lsp-mode, ...)
then completes keys, shows each key's description, unit and range, and marks
misspelt keys, missing required keys, wrong choices and numbers out of range
as you type (README, "Scenario files in an editor").

Everything comes from the declarations the scenario reader uses:
:data:`launchopt.schema.SCHEMA` (derived from the parameter registry,
:mod:`launchopt.registry`: units, ranges, required keys, choices, the words
``auto``, the wind profiles' own keys), the obstacle types' keys (from
:mod:`launchopt.obstacles` where it declares its types, else
:data:`launchopt.schema.OBSTACLE_SCHEMA`), the burns, and the study tasks,
events and varied keys (:mod:`launchopt.studies`). A quantity is a plain
number (SI, within the range) or a string of a number and a unit
(``"11 kn"``); the unit's dimension is not checked here (the reader does).
Rules across keys that are not declarative (a diameter that fits the volume,
the physical bounds) are left to the reader: the schema is looser than it,
never stricter.
"""

from __future__ import annotations

import math
import re
from typing import Any, Mapping

from .schema import BURN_SCHEMA, GUST_SCHEMA, REQUIRED_SECTIONS, SCHEMA, TURBULENCE_SCHEMA, WIND_LISTS, Key
from .units import DIMENSION_NAMES

__all__ = ["json_schema", "DRAFT", "QUANTITY_PATTERN", "NUMBER_PATTERN"]

DRAFT = "https://json-schema.org/draft/2020-12/schema"
_NUMBER = r"[+-]?(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)(?:[eE][+-]?[0-9]+)?"
#: YAML 1.1 forms the reader refuses at the start of a string: hexadecimal, octal or binary, a leading zero.
_REFUSED = r"(?![+-]?0[xXoObB])(?![+-]?0[0-9]+(?![0-9.eE]))"
#: After the number: a unit, after a space (``"0.05 1/s"``) or at once (``"11kn"``, ``"25%"``).
_UNIT = r"(?:\s+\S.*|[A-Za-z%(/\u00b0].*)"
#: A string quantity: a decimal number and a unit, ``"11 kn"``, ``"3000 m^3"``, ``"108 degC"``.
QUANTITY_PATTERN = rf"^\s*{_REFUSED}{_NUMBER}{_UNIT}$"
#: A dimensionless number as a string: a decimal number, with a unit or without (``"0.25"``, ``"25 %"``).
NUMBER_PATTERN = rf"^\s*{_REFUSED}{_NUMBER}{_UNIT}?\s*$"
_MAX_NAME = 200


def _range(spec) -> dict[str, float]:
    """minimum / maximum (exclusive at an open end) of a plain number, from a declaration with low/high."""
    out: dict[str, float] = {}
    low, high = getattr(spec, "low", -math.inf), getattr(spec, "high", math.inf)
    if math.isfinite(low):
        out["exclusiveMinimum" if getattr(spec, "low_open", False) else "minimum"] = low
    if math.isfinite(high):
        out["exclusiveMaximum" if getattr(spec, "high_open", False) else "maximum"] = high
    return out


def _describe(doc: str, unit: str, spec=None) -> str:
    parts = [doc.strip()] if doc else []
    if unit:
        example = DIMENSION_NAMES.get(unit, (None, None))[1]
        parts.append(f"[{unit}] A plain number is SI; a string carries its unit" + (f", e.g. {example}." if example else "."))
    interval = getattr(spec, "interval", None)
    if interval:
        parts.append(f"Range {interval}.")
    return " ".join(parts)


#: Shared definitions (``$defs``) the quantities refer to.
DEFINITIONS = {
    "quantity_text": {"type": "string", "pattern": QUANTITY_PATTERN, "description": "A number and its unit, e.g. '11 kn'."},
    "number_text": {"type": "string", "pattern": NUMBER_PATTERN, "description": "A number, as text."},
}


def choices(words, description: str = "") -> dict[str, Any]:
    """One of ``words``, in any case (the reader lowers a choice): the enum for completion, a pattern for the rest."""
    caseless = "|".join("".join(f"[{c.lower()}{c.upper()}]" if c.isalpha() else re.escape(c) for c in word) for word in words)
    out: dict[str, Any] = {"anyOf": [{"enum": list(words)}, {"type": "string", "pattern": rf"^\s*(?:{caseless})\s*$"}]}
    if description:
        out["description"] = description
    return out


def quantity(unit: str, spec=None, words: tuple[str, ...] = (), doc: str = "") -> dict[str, Any]:
    """A number in ``unit``: a plain SI number (within the declared range, if any), a string with a unit, or one of ``words``."""
    text = "quantity_text" if unit else "number_text"
    alternatives: list[dict[str, Any]] = [{"type": "number", **_range(spec)}, {"$ref": f"#/$defs/{text}"}]
    if words:
        alternatives.append(choices(words))
    out: dict[str, Any] = {"anyOf": alternatives}
    description = _describe(doc, unit, spec)
    if description:
        out["description"] = description
    return out


def key_schema(key: Key) -> dict[str, Any]:
    """The JSON Schema of one scenario key (a structured key: any value, its caller refines it)."""
    spec = key.spec
    doc = spec.doc if spec is not None else ""
    if key.unit is None:
        return {"description": doc} if doc else {}
    if key.text:
        return {"type": "string", "minLength": 1, "maxLength": _MAX_NAME}
    if key.boolean:
        return {"type": "boolean", **({"description": doc} if doc else {})}
    if key.choices:
        return choices(key.choices, doc or f"One of {', '.join(key.choices)}.")
    if key.integer:
        return {"type": "integer", **_range(spec), "description": doc + (f" Range {spec.interval}." if spec is not None else "")}
    return quantity(key.unit, spec, key.words, doc)


def mapping(properties: Mapping[str, dict], required=(), **extra) -> dict[str, Any]:
    """A closed object: these properties, these required, nothing else."""
    out: dict[str, Any] = {"type": "object", "properties": dict(properties), "additionalProperties": False}
    if required:
        out["required"] = list(required)
    out.update(extra)
    return out


def section(keys: Mapping[str, Key]) -> dict[str, Any]:
    """A section of single keys: their schemas, its required keys, closed."""
    return mapping({name: key_schema(key) for name, key in keys.items()}, [name for name, key in keys.items() if key.required])


def _wind(keys: Mapping[str, Key]) -> dict[str, Any]:
    """The wind section: a profile's own keys only with that profile (the default when none is given).

    ``speed`` is required but by a profile that gives it (the table's first
    speed); the table's lists, the gusts and the turbulence are refined here.
    """
    from .wind import DEFAULT_PROFILE, PROFILES

    out = section(keys)
    properties = out["properties"]
    for name, unit in WIND_LISTS.items():
        one = quantity(unit, None)
        properties[name] = {"type": "array", "items": one, "minItems": 2, "description": key_schema(keys[name]).get("description", "")}
    properties["gusts"] = {"type": "array", "items": section(GUST_SCHEMA), "description": key_schema(keys["gusts"]).get("description", "")}
    properties["turbulence"] = {**section(TURBULENCE_SCHEMA), "description": key_schema(keys["turbulence"]).get("description", "")}
    users = {name: key.profiles for name, key in keys.items() if key.profiles}
    rules = []
    for profile in keys["profile"].choices:
        others = {name: False for name, profiles in users.items() if profile not in profiles}
        condition: dict[str, Any] = {"properties": {"profile": choices((profile,))}}
        if profile != DEFAULT_PROFILE:  # without ``profile:`` the condition holds vacuously: the default's rule
            condition["required"] = ["profile"]
        then: dict[str, Any] = {}
        if others:
            then["properties"] = others
        if not PROFILES[profile].speed_optional:
            then["required"] = ["speed"]
        if then:
            rules.append({"if": condition, "then": then})
    out["allOf"] = rules
    return out


def _site(keys: Mapping[str, Key]) -> dict[str, Any]:
    return {**section(keys), "oneOf": [{"required": ["pressure"]}, {"required": ["pressure_altitude"]}]}


def _simulation(keys: Mapping[str, Key]) -> dict[str, Any]:
    """max_duration and tail only with ``duration: auto``."""
    auto = {"properties": {"duration": choices(("auto",))}, "required": ["duration"]}
    return {**section(keys), "if": auto, "else": {"properties": {"max_duration": False, "tail": False}}}


def _burners(keys: Mapping[str, Key]) -> dict[str, Any]:
    out = section(keys)
    out["properties"]["schedule"] = {"type": "array", "items": section(BURN_SCHEMA), "description": "Burns in time order, no overlap, within the horizon."}
    out["if"] = {"properties": {"schedule": {"minItems": 1}}, "required": ["schedule"]}
    out["then"] = {"required": ["count"]}
    return out


_SECTIONS = {"wind": _wind, "site": _site, "simulation": _simulation, "burners": _burners}


def _optimize(keys: Mapping[str, Key]) -> dict[str, Any]:
    """The optimize section, with ``robust`` (method, risk, confidence, samples, seed)."""
    from .schema import ROBUST_SCHEMA

    out = section(keys)
    out["properties"]["robust"] = {**section(ROBUST_SCHEMA), "description": "One decision for every uncertain value of the "
                                   "uncertainty: block: worst_case (every value in its bounds) or chance (P(strike) <= risk)."}
    return out


_SECTIONS["optimize"] = _optimize


def uncertainty_schema() -> dict[str, Any]:
    """The ``uncertainty:`` block: each quantity key (or a gust's value) to one distribution, optionally an offset."""
    from .uncertainty import PARAMETER_NAMES

    kinds = {kind.value: {"type": "array", "items": {"$ref": "#/$defs/study_value"}, "minItems": len(names), "maxItems": len(names),
                          "description": f"[{', '.join(names)}]"} for kind, names in PARAMETER_NAMES.items()}
    entry = {"type": "object", "properties": {**kinds, "offset": {"type": "boolean", "description": "The values are offsets from "
             "the scenario's own value of the key."}}, "additionalProperties": False, "oneOf": [{"required": [k]} for k in kinds]}
    keys = [k.path for k in _varied_keys() if k.kind.value == "number" and k.section not in ("simulation", "optimize")]
    fields = "|".join(GUST_SCHEMA)
    return {"type": "object", "properties": {path: entry for path in keys}, "patternProperties": {rf"^wind\.gusts\[[0-9]+\]\.({fields})$": entry},
            "additionalProperties": False, "minProperties": 1,
            "description": "Uncertain values for optimize.robust: dotted keys to uniform, triangular, normal or interval."}


def _obstacle_key(key) -> dict[str, Any]:
    """One key of an obstacle type: a scenario Key, or an obstacle type's own key declaration."""
    if isinstance(key, Key):
        return key_schema(key)
    unit, doc = getattr(key, "unit", None), getattr(key, "doc", "")
    if unit is None:
        return {"type": "string", "minLength": 1, "maxLength": _MAX_NAME, **({"description": doc} if doc else {})}
    one = quantity(unit, key, doc=doc)
    if getattr(key, "many", False):
        return {"type": "array", "items": one, "minItems": 2, "description": one["description"]}
    return one


def _obstacle_types() -> tuple[dict[str, Mapping[str, Any]], str | None]:
    """Each obstacle type's keys by its ``type:`` name, and the type of an obstacle without ``type:``.

    From :mod:`launchopt.obstacles` where it declares its types (``OBSTACLE_TYPES``, each
    with its ``KEYS``), else the one type of :data:`launchopt.schema.OBSTACLE_SCHEMA`.
    """
    from . import obstacles

    types = getattr(obstacles, "OBSTACLE_TYPES", None)
    if types:
        return {name: cls.KEYS for name, cls in types.items()}, getattr(obstacles, "DEFAULT_TYPE", None)
    from .schema import OBSTACLE_SCHEMA

    return {"": OBSTACLE_SCHEMA}, ""


def _obstacle(name: str, keys: Mapping[str, Any], default: str | None) -> dict[str, Any]:
    properties = {key: _obstacle_key(spec) for key, spec in keys.items() if key != "type"}
    required = [key for key, spec in keys.items() if key != "type" and getattr(spec, "required", False)]
    if name:
        properties["type"] = {"const": name}
        if name != default:
            required.append("type")
    return mapping(properties, required)


def obstacles_schema() -> dict[str, Any]:
    """The ``obstacles:`` list: each item one of the obstacle types (sorted downwind, not overlapping: the reader checks)."""
    types, default = _obstacle_types()
    kinds = [_obstacle(name, keys, default) for name, keys in types.items()]
    items = kinds[0] if len(kinds) == 1 else {"anyOf": kinds}
    return {"type": "array", "items": items, "description": "Obstacles downwind, sorted, not overlapping."}


def scenario_sections() -> dict[str, dict[str, Any]]:
    """The schema of every top-level key of a scenario file except ``study``."""
    out: dict[str, dict[str, Any]] = {}
    for name, keys in SCHEMA.items():
        if isinstance(keys, Key):
            out[name] = obstacles_schema() if name == "obstacles" else uncertainty_schema() if name == "uncertainty" else key_schema(keys)
        else:
            out[name] = _SECTIONS.get(name, section)(keys)
    return out


def json_schema() -> dict[str, Any]:
    """The JSON Schema (draft 2020-12) of a launchopt scenario or study file."""
    study, definitions = study_schema()
    properties = {**scenario_sections(), "study": study}
    return {
        "$schema": DRAFT,
        "$defs": {**DEFINITIONS, **definitions},
        "title": "launchopt scenario or study file",
        "description": "A hot-air balloon launch (launchopt simulate / optimize), with a study: block for launchopt study. "
        "Generated by `launchopt schema` from the declarations the reader uses.",
        **mapping(properties, REQUIRED_SECTIONS),
    }


def _study_definitions(distributions: Mapping[str, tuple[str, ...]], max_points: int) -> dict[str, Any]:
    """``$defs`` of the study block: a value of a varied quantity, a grid of them, a distribution."""
    value = {"anyOf": [{"type": "number"}, {"$ref": "#/$defs/number_text"}], "description": "A value: SI, or with its unit."}
    values = {"type": "array", "items": {"$ref": "#/$defs/study_value"}, "minItems": 1}
    span = mapping({"start": {"$ref": "#/$defs/study_value"}, "stop": {"$ref": "#/$defs/study_value"},
                    "num": {"type": "integer", "minimum": 1, "maximum": max_points}}, ["start", "stop", "num"])
    kinds = {
        kind: {"type": "array", "items": {"$ref": "#/$defs/study_value"}, "minItems": len(names), "maxItems": len(names),
               "description": f"[{', '.join(names)}]"}
        for kind, names in distributions.items()
    }
    return {
        "study_value": value,
        "study_quantity_grid": {"anyOf": [values, span], "description": "A list of values, or {start, stop, num}."},
        "study_distribution": {"type": "object", "properties": kinds, "additionalProperties": False, "minProperties": 1, "maxProperties": 1},
    }


def _grid_values(key) -> dict[str, Any]:
    """The values of one grid key: a list (of quantities, choices, whole numbers or booleans), or a range of a quantity."""
    kind = key.kind.value
    if kind == "number":
        return {"$ref": "#/$defs/study_quantity_grid"}
    one = {"choice": choices(key.choices), "integer": {"type": "integer"}, "boolean": {"type": "boolean"}}[kind]
    return {"type": "array", "items": one, "minItems": 1}


def _varied_keys() -> list:
    """The dotted keys a study may vary (:func:`launchopt.studies.keys.resolve_key` accepts them)."""
    from .errors import ScenarioError
    from .studies.keys import all_dotted_keys, resolve_key

    keys = []
    for path in all_dotted_keys():
        try:
            keys.append(resolve_key(path))
        except ScenarioError:
            continue  # a text or a structured value: not varied
    return keys


def _task_options(tasks) -> list[dict[str, Any]]:
    """``study.options`` by task: each task's own options only."""
    rules = []
    for name, spec in tasks.items():
        options = {
            key: choices(option.choices) if option.choices else quantity(option.unit)
            for key, option in spec.options.items()
        }
        task = {"properties": {"task": {"const": name}}}
        if name != "simulate":
            task["required"] = ["task"]
        rules.append({"if": task, "then": {"properties": {"options": mapping(options)}}})
    return rules


def _monte_carlo(numbers: list, events, max_points: int) -> dict[str, Any]:
    properties = {
        "samples": {"type": "integer", "minimum": 1, "maximum": max_points},
        "seed": {"type": "integer", "minimum": 0, "description": "Required: the same seed draws the same samples (and --resume)."},
        "event": {"enum": list(events), "description": "The yes/no question whose probability is estimated."},
        "confidence": {"type": "number", "exclusiveMinimum": 0, "exclusiveMaximum": 1},
        "distributions": mapping({key.path: {"$ref": "#/$defs/study_distribution"} for key in numbers}, minProperties=1),
    }
    return mapping(properties, ["samples", "seed", "distributions"])


def study_schema() -> tuple[dict[str, Any], dict[str, Any]]:
    """The ``study:`` block (task, options, grid or monte_carlo, outputs) and the ``$defs`` it refers to.

    The grid's and the distributions' keys are the dotted keys a study may
    vary, each with its values' schema; ``outputs`` are summary fields, which
    depend on the task (only their shape is checked).
    """
    from .studies import spec as study_spec
    from .studies.tasks import EVENTS, TASKS

    tasks = {name: task for name, task in TASKS.items() if getattr(task, "available", True)}
    max_points = study_spec.MAX_POINTS
    distributions = getattr(study_spec, "_DISTRIBUTIONS", {"normal": ("mean", "standard deviation"), "uniform": ("low", "high"),
                                                            "triangular": ("low", "mode", "high")})
    keys = _varied_keys()
    numbers = [key for key in keys if key.kind.value == "number"]
    properties = {
        "task": {"enum": list(tasks), "description": "What each point computes (default simulate)."},
        "options": {"type": "object", "description": "Options of the task."},
        "grid": mapping({key.path: _grid_values(key) for key in keys}, minProperties=1,
                        description="Cartesian product of the keys' values, the last key fastest."),
        "monte_carlo": _monte_carlo(numbers, EVENTS, max_points),
        "outputs": {"anyOf": [{"type": "string"}, {"type": "array", "items": {"type": "string", "minLength": 1}, "minItems": 1}],
                    "description": "Summary fields the figures show (numbers of the task's summary)."},
        "solver": {"enum": [solver.value for solver in study_spec.StudySolver],
                   "description": "How optimisation points are solved: auto (default: shooting for one decision, else nlp), nlp, shooting."},
        "warm_start": {"type": "boolean",
                       "description": "Points solved by the NLP start from their nearest solved neighbour (default: true for min_fuel, else false; not with optimize.robust)."},
    }
    block = mapping(properties, oneOf=[{"required": ["grid"]}, {"required": ["monte_carlo"]}], allOf=_task_options(tasks))
    return block, _study_definitions(distributions, max_points)
