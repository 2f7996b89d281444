"""Scenario files: YAML -> :class:`~launchopt.params.Scenario`.

The one place a scenario file is read and units are parsed (through
:mod:`launchopt.units`). Every problem is a :class:`ScenarioError` naming the
file, the key path (``balloon.envelope_volume``), what was expected and what
was given. Only ``yaml.safe_load`` semantics are used; duplicate keys and
aliases are refused.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import TYPE_CHECKING, Any, Callable, Mapping

from .atmosphere import isa_pressure, isa_temperature, pressure_altitude
from .errors import ParameterError, ScenarioError, brief, printable
from .obstacles import Obstacle
from .params import (
    MAX_NAME_LENGTH,
    Balloon,
    Burn,
    Burners,
    Distortion,
    Ground,
    Launch,
    Scenario,
    SimulationSettings,
    Site,
    Thermal,
    Wind,
    WindProfile,
    check_physical_bounds,
)
from .schema import BURN_SCHEMA, FILE_KEYS, GUST_SCHEMA, OBSTACLE_SCHEMA, REQUIRED_SECTIONS, SCHEMA, TURBULENCE_SCHEMA, WIND_LISTS, check_keys
from .settings import OptimizeSettings
from .wind import DEFAULT_PROFILE, Gust, Turbulence, profile_class
from .units import to_si
from .yamlio import read_yaml
from .schema import ROBUST_SCHEMA
from .settings import RobustSettings

if TYPE_CHECKING:  # the uncertainty: block is read by the functions that meet one
    from .uncertainty import Uncertainty

__all__ = ["load_scenario", "scenario_from_dict", "read_yaml", "SCHEMA"]


def load_scenario(path: str | Path) -> Scenario:
    """Read a scenario YAML file.

    Parameters
    ----------
    path : str or Path
        The file. See README.md, "Scenario files", for the format.

    Raises
    ------
    ScenarioError
        Anything wrong with the file, with the file and key path in the message.
    TypeError
        ``path`` is not a str or path-like.
    """
    if not isinstance(path, (str, os.PathLike)):
        raise TypeError(f"load_scenario: expected the path of a scenario file (str or pathlib.Path) as 'path', got {type(path).__name__} {brief(path)}")
    data = read_yaml(path)
    stem = printable(Path(path).stem)  # the default name: a file's name is text of any length the file system allows
    return scenario_from_dict(data, source=str(path), default_name=stem if len(stem) <= MAX_NAME_LENGTH else stem[: MAX_NAME_LENGTH - 1] + "…")


def _section(data: Mapping, name: str, source: str | None) -> dict[str, Any]:
    """Validated section: unknown/missing keys checked, values converted to SI."""
    raw = data.get(name, {})
    if name in data and not isinstance(raw, dict):
        raise ScenarioError(f"expected a mapping of keys, got {type(raw).__name__} {brief(raw)}", source, name)
    raw = raw or {}
    schema = SCHEMA[name]
    check_keys(raw, schema, f"{name}.", source)
    return {key: _convert(schema[key], value, source, f"{name}.{key}") for key, value in raw.items()}


def _convert(spec, value: Any, source: str | None, path: str) -> Any:
    """One value checked against its Key: text, whole number, boolean, choice or quantity (to SI)."""
    if spec.unit is None:  # structured value, handled by the caller
        return value
    if spec.text:
        return _text(value, source, path)
    if spec.integer:
        if isinstance(value, bool) or not isinstance(value, int):
            raise ScenarioError(f"expected a whole number, got {brief(value)}", source, path)
        return value
    if spec.boolean:
        if not isinstance(value, bool):
            raise ScenarioError(f"expected true or false, got {brief(value)}", source, path)
        return value
    if spec.words and isinstance(value, str) and value.strip().lower() in spec.words:
        return value.strip().lower()
    if spec.choices:
        if not isinstance(value, str) or value.lower() not in spec.choices:
            raise ScenarioError(f"expected one of {', '.join(spec.choices)}, got {brief(value)}", source, path)
        return spec.enum(value.lower()) if spec.enum is not None else value.lower()
    try:
        return to_si(value, spec.unit)
    except ValueError as exc:
        raise ScenarioError(str(exc), source, path) from None


def _text(value: Any, source: str | None, path: str) -> str:
    """A text key (a name): non-empty, control characters as escapes, at most MAX_NAME_LENGTH characters."""
    if not isinstance(value, str) or not value.strip():
        raise ScenarioError(f"expected a non-empty text, got {brief(value)}", source, path)
    shown = printable(value)
    if len(shown) > MAX_NAME_LENGTH:
        raise ScenarioError(
            f"expected a text of at most {MAX_NAME_LENGTH} characters (control characters count as their escapes), "
            f"got {len(shown)} starting {brief(shown[:40])}",
            source, path,
        )
    return shown


def _blocks(raw: Any, schema: Mapping, path: str, example: str, factory: Callable, source: str | None, defaults=None) -> tuple:
    """A list of mappings (burns, obstacles), each checked against ``schema`` and built by ``factory``."""
    if not isinstance(raw, list):
        raise ScenarioError(f"expected a list such as [{example}], got {brief(raw)}", source, path)
    items = []
    for index, item in enumerate(raw):
        where = f"{path}[{index}]"
        if not isinstance(item, dict):
            raise ScenarioError(f"expected a mapping such as {example}, got {brief(item)}", source, where)
        check_keys(item, schema, f"{where}.", source)
        values = {**(defaults or {}), **{key: _convert(schema[key], value, source, f"{where}.{key}") for key, value in item.items()}}
        try:
            items.append(factory(**values))
        except ParameterError as exc:
            raise ScenarioError(exc.message, source, f"{where}.{exc.field}") from None
    return tuple(items)


def _build(factory: Callable, values: Mapping[str, Any], section: str, raw: Mapping, source: str | None, rename=None):
    try:
        return factory(**values)
    except ParameterError as exc:
        key = (rename or {}).get(exc.field, exc.field)
        given = raw.get(section, {}).get(key) if isinstance(raw.get(section), dict) else None
        suffix = f" (given: {given!r})" if given is not None and not isinstance(given, (int, float)) else ""
        raise ScenarioError(exc.message + suffix, source, f"{section}.{key}") from None


def scenario_from_dict(data: Any, source: str | None = None, default_name: str = "unnamed scenario") -> Scenario:
    """Build a Scenario from the parsed YAML document ``data`` (see :func:`load_scenario`)."""
    if data is None:
        raise ScenarioError("the file is empty; expected a mapping with balloon, site, wind and launch", source)
    if not isinstance(data, dict):
        raise ScenarioError(f"expected a mapping at the top level, got {type(data).__name__}", source)
    check_keys(data, SCHEMA, "", source)
    for name in REQUIRED_SECTIONS:
        if name not in data:
            raise ScenarioError(f"missing required section {name!r}", source, name)
    name = _text(data.get("name", default_name), source, "name")

    balloon = _build(Balloon, _section(data, "balloon", source), "balloon", data, source)
    site = _site(_section(data, "site", source), data, source)
    wind = _wind(_section(data, "wind", source), data, source)
    launch = _build(Launch, _section(data, "launch", source), "launch", data, source)
    sim_values = _auto_duration(_section(data, "simulation", source), source)
    settings = _build(SimulationSettings, sim_values, "simulation", data, source, {"duration": "max_duration"} if sim_values.get("auto") else None)
    thermal = _build(Thermal, _section(data, "thermal", source), "thermal", data, source)
    burners = _burners(_section(data, "burners", source), data, source)
    distortion = Distortion()
    if "distortion" in data:  # a distortion block: omitted keys take the documented case-D defaults
        given = _section(data, "distortion", source)
        distortion = _build(Distortion, {**vars(Distortion.case_d_defaults()), **given}, "distortion", data, source)
    ground = _build(Ground, _section(data, "ground", source), "ground", data, source)
    obstacles = _obstacles(data.get("obstacles", []), source)
    optimize = _optimize(data, source)
    try:
        scenario = Scenario(
            balloon=balloon, site=site, wind=wind, launch=launch, simulation=settings, thermal=thermal,
            burners=burners, distortion=distortion, ground=ground, obstacles=obstacles, optimize=optimize,
            name=name.strip(), source=source,
        )
        check_physical_bounds(scenario)
    except ParameterError as exc:
        scenario_fields = {"obstacles": "obstacles", "margin": "optimize.clearance_margin", "envelope_temperature": "launch.envelope_temperature"}
        raise ScenarioError(exc.message, source, scenario_fields.get(exc.field, exc.field)) from None
    if optimize is not None and optimize.uncertainty is not None:
        _check_uncertain_values(scenario, optimize.uncertainty, source)
    return scenario


def _optimize(data: Mapping, source: str | None) -> OptimizeSettings | None:
    """The ``optimize:`` block, with ``optimize.robust`` and the top-level ``uncertainty:`` it reads."""
    if "optimize" not in data:
        if "uncertainty" in data:
            raise ScenarioError("the uncertain values are read by optimize.robust (method: worst_case | chance); add an optimize: "
                                "block with it (without it a task plans for the scenario's own values only)", source, "uncertainty")
        return None
    values = _section(data, "optimize", source)
    if "robust" in values:
        raw = values["robust"]
        if not isinstance(raw, dict):
            raise ScenarioError(f"expected a mapping such as {{method: worst_case}}, got {brief(raw)}", source, "optimize.robust")
        check_keys(raw, ROBUST_SCHEMA, "optimize.robust.", source)
        robust = {key: _convert(ROBUST_SCHEMA[key], value, source, f"optimize.robust.{key}") for key, value in raw.items()}
        try:
            values["robust"] = RobustSettings(**robust)
        except ParameterError as exc:
            raise ScenarioError(exc.message, source, f"optimize.robust.{exc.field}") from None
    elif "uncertainty" in data:
        raise ScenarioError("the uncertain values are read by optimize.robust (method: worst_case | chance); add it to the optimize: "
                            "block (without it a task plans for the scenario's own values only)", source, "uncertainty")
    if "uncertainty" in data:
        from .uncertainty import parse_uncertainty

        values["uncertainty"] = parse_uncertainty(data["uncertainty"], SCHEMA, source, lists={"wind.gusts": GUST_SCHEMA})
    return _build(OptimizeSettings, values, "optimize", data, source)


def _check_uncertain_values(scenario: Scenario, uncertainty: Uncertainty, source: str | None) -> None:
    """Every uncertain value the robust task may fly must make a valid scenario: each bound (a normal value: its
    1e-6 and 1 - 1e-6 quantiles), one key at a time."""
    from .uncertainty import scenario_at

    for value in uncertainty.values:
        low, high = value.distribution.bounds
        if not value.distribution.bounded:
            low, high = value.distribution.quantile(1e-6), value.distribution.quantile(1.0 - 1e-6)
        for end in (low, high):
            try:
                value.nominal(scenario)
            except IndexError:
                raise ScenarioError(f"{value.path} names a list entry the scenario does not have", source, f"uncertainty.{value.path}") from None
            try:
                check_physical_bounds(scenario_at(scenario, {value.path: value.shift(scenario) + end}))
            except ParameterError as exc:
                raise ScenarioError(f"the uncertain value {uncertainty.shown(value.path, value.shift(scenario) + end)} makes an invalid "
                                    f"scenario: {exc.message}", source, f"uncertainty.{value.path}") from None


#: Longest ``auto`` flight unless ``simulation.max_duration`` / ``optimize.max_horizon`` says otherwise. [s]
DEFAULT_MAX_DURATION = 600.0


def _auto_duration(values: dict[str, Any], source: str | None) -> dict[str, Any]:
    """``duration: auto`` with its ``max_duration`` cap and ``tail``, as SimulationSettings fields."""
    auto = values.get("duration") == "auto"
    for key in ("max_duration", "tail"):
        if key in values and not auto:
            raise ScenarioError(f"only used with duration: auto, got duration {values.get('duration', 60.0)!r}", source, f"simulation.{key}")
    if not auto:
        return values
    values = dict(values)
    values["duration"] = values.pop("max_duration", DEFAULT_MAX_DURATION)
    values["auto"] = True
    return values


def _obstacles(raw: Any, source: str | None) -> tuple[Obstacle, ...]:
    """Each entry checked against its type's keys (``type:``, default block) and built by its class.

    The types and their keys are declared in :mod:`launchopt.obstacles` (OBSTACLE_TYPES); a list
    of numbers (a terrain's ``distances``) is converted entry by entry in its declared unit.
    """
    from .obstacles import DEFAULT_TYPE, OBSTACLE_TYPES
    from .schema import Key

    example = "{name: powerline, distance: 150 m, width: 0 m, height: 12 m}"
    if not isinstance(raw, list):
        raise ScenarioError(f"expected a list such as [{example}], got {brief(raw)}", source, "obstacles")
    obstacles = []
    for index, item in enumerate(raw):
        where = f"obstacles[{index}]"
        if not isinstance(item, dict):
            raise ScenarioError(f"expected a mapping such as {example}, got {brief(item)}", source, where)
        kind = item.get("type", DEFAULT_TYPE)
        if not isinstance(kind, str) or kind not in OBSTACLE_TYPES:
            raise ScenarioError(f"expected one of {', '.join(OBSTACLE_TYPES)}, got {brief(kind)}", source, f"{where}.type")
        cls, schema = OBSTACLE_TYPES[kind], OBSTACLE_SCHEMA[kind]
        check_keys(item, schema, f"{where}.", source)
        values = {}
        for key, value in item.items():
            if key == "type":
                continue
            if not cls.KEYS[key].many:
                values[key] = _convert(schema[key], value, source, f"{where}.{key}")
                continue
            if not isinstance(value, list):
                raise ScenarioError(f"expected a list of numbers such as [0 m, 40 m, 120 m], got {brief(value)}", source, f"{where}.{key}")
            unit = Key(unit=cls.KEYS[key].unit)
            values[key] = tuple(_convert(unit, entry, source, f"{where}.{key}[{i}]") for i, entry in enumerate(value))
        try:
            obstacles.append(cls.from_values(values))
        except ParameterError as exc:
            raise ScenarioError(exc.message, source, f"{where}.{exc.field}") from None
    return tuple(obstacles)


def _wind(values: dict[str, Any], raw: Mapping, source: str | None) -> Wind:
    profile = values.setdefault("profile", WindProfile(DEFAULT_PROFILE))
    for key in values:
        users = SCHEMA["wind"][key].profiles
        if users and profile.value not in users:
            raise ScenarioError(f"only used by the {', '.join(users)} profile, not by {profile.value}", source, f"wind.{key}")
    for key, unit in WIND_LISTS.items():
        if key in values:
            values[key] = _numbers(values[key], unit, source, f"wind.{key}")
    if "gusts" in values:
        values["gusts"] = _blocks(values["gusts"], GUST_SCHEMA, "wind.gusts", "{start: 5 s, duration: 8 s, amplitude: -3 kn}", Gust, source)
    if "turbulence" in values:
        values["turbulence"] = _turbulence(values["turbulence"], source)
    if "speed" not in values:
        cls = profile_class(profile)
        if not cls.speed_optional:
            raise ScenarioError("missing required key 'speed'", source, "wind.speed")
        shape = cls(**{key: values[key] for key in WIND_LISTS if key in values})
        values["speed"] = shape.default_speed() if shape.default_speed() is not None else 0.0
    return _build(Wind, values, "wind", raw, source)


def _numbers(raw: Any, unit: str, source: str | None, path: str) -> tuple[float, ...]:
    """A list of quantities (``[0 m, 10 m, 30 m]``), each converted to SI."""
    from .schema import Key

    if not isinstance(raw, list):
        raise ScenarioError(f"expected a list of numbers such as [0 {unit}, 10 {unit}], got {brief(raw)}", source, path)
    return tuple(_convert(Key(unit=unit), entry, source, f"{path}[{i}]") for i, entry in enumerate(raw))


def _turbulence(raw: Any, source: str | None) -> Turbulence:
    example = "{model: dryden, intensity: 1 m/s, length_scale: 45 m, seed: 1}"
    if not isinstance(raw, dict):
        raise ScenarioError(f"expected a mapping such as {example}, got {brief(raw)}", source, "wind.turbulence")
    check_keys(raw, TURBULENCE_SCHEMA, "wind.turbulence.", source)
    values = {key: _convert(TURBULENCE_SCHEMA[key], value, source, f"wind.turbulence.{key}") for key, value in raw.items()}
    try:
        return Turbulence(**values)
    except ParameterError as exc:
        raise ScenarioError(exc.message, source, f"wind.turbulence.{exc.field}") from None


def _burners(values: dict[str, Any], raw: Mapping, source: str | None) -> Burners:
    schedule = values.pop("schedule", None) or []
    burns = _blocks(schedule, BURN_SCHEMA, "burners.schedule", "{start: 2 s, end: 6 s, burners: 1}", Burn, source)
    if burns and "count" not in values:
        raise ScenarioError("missing required key 'count' (a schedule needs burners)", source, "burners.count")
    return _build(Burners, {**values, "schedule": burns}, "burners", raw, source)


def _site(values: dict[str, float], raw: Mapping, source: str | None) -> Site:
    has_pressure, has_altitude = "pressure" in values, "pressure_altitude" in values
    if has_pressure == has_altitude:
        got = "both" if has_pressure else "neither"
        raise ScenarioError(f"expected exactly one of 'pressure' and 'pressure_altitude', got {got}", source, "site")
    rename = {}
    if has_altitude:
        altitude, spec = values.pop("pressure_altitude"), FILE_KEYS["site"]["pressure_altitude"].spec
        if not spec.contains(altitude):
            raise ScenarioError(f"expected a pressure altitude in {spec.interval} (ISA range), got {altitude:g} m", source, "site.pressure_altitude")
        values["pressure"] = isa_pressure(altitude)
        rename["pressure"] = "pressure_altitude"
        values.setdefault("temperature", isa_temperature(altitude))
    elif "temperature" not in values:
        values["temperature"] = isa_temperature(pressure_altitude(values["pressure"]))
    return _build(Site, values, "site", raw, source, rename)
