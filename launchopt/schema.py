"""The keys a scenario file may hold: their SI units, which are required, valid choices.

:data:`SCHEMA` maps each section to its keys; the optimisation and study
layers use it to validate dotted keys such as ``wind.speed``. The sections of
parameters are derived from the registry (:mod:`launchopt.registry`): every
declared field of a :class:`~launchopt.params.Scenario` section that is a file
key, with its unit, whether it is required, its choices, the words it accepts,
and for the wind the profiles that use it (:mod:`launchopt.wind`). Keys that are
not fields (``site.pressure_altitude``, ``simulation.max_duration``) are
:data:`FILE_KEYS`; the ``optimize:`` block's keys are declared here.
:func:`launchopt.json_schema.json_schema` turns all of it into a JSON Schema.
"""

from __future__ import annotations

import dataclasses
import difflib
import typing
from dataclasses import dataclass
from enum import Enum
from typing import Any, Mapping

from . import registry
from .errors import ScenarioError
from .params import Burn, Scenario, SimulationSettings
from .registry import Parameter
from .settings import RobustMethod
from .settings import OptimizeTask
from .wind import PROFILES, Gust, Turbulence

__all__ = ["Key", "SCHEMA", "OBSTACLE_SCHEMA", "BURN_SCHEMA", "GUST_SCHEMA", "TURBULENCE_SCHEMA", "FILE_KEYS", "REQUIRED_SECTIONS", "check_keys", "section_classes"]


@dataclass(frozen=True)
class Key:
    """One scenario key: its SI unit ("" dimensionless), whether required, valid choices."""

    unit: str | None = ""
    required: bool = False
    choices: tuple[str, ...] = ()
    text: bool = False
    integer: bool = False
    boolean: bool = False
    profiles: tuple[str, ...] = ()  #: wind keys: the profiles that use the key
    words: tuple[str, ...] = ()  #: words a quantity key also accepts in place of a number (e.g. "auto")
    enum: type[Enum] | None = None  #: a choice: the Enum its value becomes
    spec: Parameter | None = None  #: the registry's declaration (range, description), when there is one


def _q(unit: str, required: bool = False, profiles: tuple[str, ...] = ()) -> Key:
    return Key(unit=unit, required=required, profiles=profiles)


def key_of(spec: Parameter, required: bool = False, profiles: tuple[str, ...] = ()) -> Key:
    """The file key of a declared field."""
    if spec.choices is not None:
        return Key(required=required, choices=tuple(c.value for c in spec.choices), enum=spec.choices, spec=spec)
    return Key(unit=spec.unit, required=required, integer=spec.whole, profiles=profiles, words=spec.words, spec=spec)


def section_classes() -> dict[str, type]:
    """File section -> the dataclass it builds: every Scenario field whose type declares registry fields."""
    hints = typing.get_type_hints(Scenario)
    return {name: cls for name, cls in hints.items() if isinstance(cls, type) and dataclasses.is_dataclass(cls) and registry.parameters(cls)}


def _profile_users() -> dict[str, tuple[str, ...]]:
    """Wind field -> the profiles that use it (only those of a profile's own fields)."""
    users: dict[str, tuple[str, ...]] = {}
    for name, cls in PROFILES.items():
        for field, _ in registry.parameters(cls):
            users[field] = (*users.get(field, ()), name)
    return users


def section_keys(cls: type, users: Mapping[str, tuple[str, ...]] | None = None) -> dict[str, Key]:
    """The file keys of the dataclass ``cls``: its declared fields that are keys."""
    required = set(registry.required(cls))
    return {
        name: key_of(spec, name in required, (users or {}).get(name, ()))
        for name, spec in registry.parameters(cls)
        if spec.key
    }


#: Keys of a file section that are not fields of its dataclass: the scenario reader turns them into fields.
FILE_KEYS: dict[str, dict[str, Key]] = {
    "site": {"pressure_altitude": key_of(Parameter(unit="m", low=-600.0, high=20000.0, doc="ISA pressure altitude of the site (or give pressure)."))},
    "simulation": {"max_duration": key_of(dataclasses.replace(
        dict(registry.parameters(SimulationSettings))["duration"], words=(), doc="duration auto: the longest flight (default 600 s)."))},
}


def _schema() -> dict[str, Any]:
    schema: dict[str, Any] = {"name": Key(text=True)}
    for section, cls in section_classes().items():
        schema[section] = {**section_keys(cls, _profile_users() if section == "wind" else None), **FILE_KEYS.get(section, {})}
    return schema


BURN_SCHEMA = section_keys(Burn)
#: Keys of one entry of ``wind.gusts`` and of the ``wind.turbulence`` mapping.
GUST_SCHEMA = section_keys(Gust)
TURBULENCE_SCHEMA = section_keys(Turbulence)
#: Wind keys that are lists of numbers, each entry in this unit (a table profile's readings).
WIND_LISTS = {"heights": "m", "speeds": "m/s"}
SCHEMA: dict[str, Any] = _schema()


def _obstacle_keys() -> dict[str, dict[str, Key]]:
    """Each obstacle type's keys, from its declaration (:data:`launchopt.obstacles.OBSTACLE_TYPES`); a list is structured."""
    from .obstacles import OBSTACLE_TYPES

    def key(spec) -> Key:
        if spec.unit is None:
            return Key(text=True, required=spec.required)
        return Key(unit=None if spec.many else spec.unit, required=spec.required)

    return {name: {"type": Key(choices=tuple(OBSTACLE_TYPES)), **{k: key(spec) for k, spec in cls.KEYS.items()}}
            for name, cls in OBSTACLE_TYPES.items()}


#: Obstacle type -> its keys (``type`` chooses the type; without it, block).
OBSTACLE_SCHEMA = _obstacle_keys()
SCHEMA["obstacles"] = Key(unit=None)
SCHEMA["optimize"] = {
    "task": Key(choices=tuple(t.value for t in OptimizeTask), enum=OptimizeTask),
    "horizon": Key(unit="s", words=("auto",)),
    "tail": _q("s"),
    "max_horizon": _q("s"),
    "intervals": Key(integer=True),
    "clearance_margin": _q("m"),
    "max_envelope_temperature": _q("K"),
    "reaction_delay": _q("s"),
    "min_burn": _q("s"),
    "burners_allowed": Key(boolean=True),
    "final_height_min": _q("m"),
    "final_vertical_speed_min": _q("m/s"),
    "robust": Key(unit=None),  # ROBUST_SCHEMA
}
#: ``optimize.robust``: how one decision holds for the uncertain values (:class:`launchopt.settings.RobustSettings`).
ROBUST_SCHEMA = {
    "method": Key(choices=tuple(m.value for m in RobustMethod), enum=RobustMethod, required=True),
    "risk": _q(""),
    "confidence": _q(""),
    "samples": Key(integer=True),
    "seed": Key(integer=True),
}
#: The top-level ``uncertainty:`` block: dotted keys of the sections above, each to a distribution
#: (:func:`launchopt.uncertainty.parse_uncertainty`).
SCHEMA["uncertainty"] = Key(unit=None)
#: Sections a scenario file must have: the Scenario fields without a default.
REQUIRED_SECTIONS = tuple(f.name for f in dataclasses.fields(Scenario) if f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING)




def check_keys(section: Mapping, schema: Mapping, prefix: str, source: str | None) -> None:
    for key in section:
        if not isinstance(key, str):
            raise ScenarioError(f"expected text keys, got {key!r}", source, prefix.rstrip(".") or None)
        if key not in schema:
            valid = sorted(schema)
            close = difflib.get_close_matches(key, valid, n=1, cutoff=0.6)
            hint = f"did you mean {close[0]!r}? " if close else ""
            raise ScenarioError(f"unknown key {key!r}; {hint}valid keys: {', '.join(valid)}", source, prefix + key)
    for key, spec in schema.items():
        if isinstance(spec, Key) and spec.required and key not in section:
            raise ScenarioError(f"missing required key {key!r}", source, prefix + key)


