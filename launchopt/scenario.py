"""Scenario files: YAML -> :class:`~launchopt.params.Scenario`.

The one place a scenario file is read and units are parsed (through
:mod:`launchopt.units`). Every problem is a :class:`ScenarioError` naming the
file, the key path (``balloon.envelope_volume``), what was expected and what
was given. Only ``yaml.safe_load`` semantics are used; duplicate keys and
aliases are refused.
"""

from __future__ import annotations

import difflib
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Mapping

import yaml

from .atmosphere import isa_pressure, isa_temperature
from .errors import ParameterError, ScenarioError
from .params import (
    AfterContact,
    Balloon,
    Burn,
    Burners,
    Distortion,
    Ground,
    Launch,
    Method,
    Scenario,
    SimulationSettings,
    Site,
    Thermal,
    ThermalModel,
    Wind,
    WindProfile,
)
from .units import to_si

__all__ = ["load_scenario", "scenario_from_dict", "SCHEMA"]

_MAX_FILE_BYTES = 1_000_000


@dataclass(frozen=True)
class Key:
    """One scenario key: its SI unit ("" dimensionless), whether required, valid choices."""

    unit: str | None = ""
    required: bool = False
    choices: tuple[str, ...] = ()
    text: bool = False
    integer: bool = False
    profiles: tuple[str, ...] = ()  #: wind keys: the profiles that use the key


def _q(unit: str, required: bool = False, profiles: tuple[str, ...] = ()) -> Key:
    return Key(unit=unit, required=required, profiles=profiles)


_BURN_SCHEMA = {"start": _q("s", True), "end": _q("s", True), "burners": Key(integer=True)}


SCHEMA: dict[str, Any] = {
    "name": Key(text=True),
    "balloon": {
        "envelope_volume": _q("m^3", True),
        "inert_mass": _q("kg", True),
        "envelope_diameter": _q("m", True),
        "lift_coefficient": _q("", True),
        "drag_coefficient_lateral": _q("", True),
        "drag_coefficient_vertical": _q("", True),
        "virtual_mass_coefficient": _q("", True),
    },
    "site": {
        "pressure": _q("Pa"),
        "pressure_altitude": _q("m"),
        "temperature": _q("K"),
        "gravity": _q("m/s^2"),
    },
    "wind": {
        "profile": Key(choices=tuple(p.value for p in WindProfile)),
        "speed": _q("m/s", True),
        "height_offset": _q("m"),
        "gradient": _q("1/s", profiles=("linear",)),
        "reference_height": _q("m", profiles=("power_law",)),
        "exponent": _q("", profiles=("power_law",)),
        "min_height": _q("m", profiles=("power_law",)),
        "shelter_height": _q("m", profiles=("shelter",)),
        "sheltered_speed": _q("m/s", profiles=("shelter",)),
        "transition_width": _q("m", profiles=("shelter",)),
    },
    "thermal": {
        "model": Key(choices=tuple(m.value for m in ThermalModel)),
        "heat_loss_coefficient": _q("W/(m^2*K)"),
        "envelope_area": _q("m^2"),
        "emissivity": _q(""),
        "specific_heat": _q("J/(kg*K)"),
        "never_exceed_temperature": _q("K"),
    },
    "burners": {
        "count": Key(integer=True),
        "power": _q("W"),
        "efficiency": _q(""),
        "fuel_heating_value": _q("J/kg"),
        "schedule": Key(unit=None),
    },
    "distortion": {
        "volume_loss_per_slip": _q("s/m"),
        "lateral_drag_per_slip": _q("s/m"),
        "vertical_drag_per_slip": _q("s/m"),
        "lift_per_slip": _q("s/m"),
        "heat_loss_per_slip": _q("J/(m^3*K)"),
    },
    "ground": {
        "after_contact": Key(choices=tuple(a.value for a in AfterContact)),
        "natural_frequency": _q("Hz"),
        "damping_ratio": _q(""),
        "friction_coefficient": _q(""),
    },
    "launch": {
        "envelope_temperature": _q("K", True),
        "height": _q("m"),
        "vertical_speed": _q("m/s"),
        "ground_speed": _q("m/s"),
        "distance": _q("m"),
    },
    "simulation": {
        "duration": _q("s"),
        "method": Key(choices=tuple(m.value for m in Method)),
        "step": _q("s"),
        "rtol": _q(""),
        "atol": _q(""),
    },
}
_REQUIRED_SECTIONS = ("balloon", "site", "wind", "launch")


class _StrictLoader(yaml.SafeLoader):
    """SafeLoader that refuses duplicate keys and aliases (no alias bombs)."""

    def compose_node(self, parent, index):
        if self.check_event(yaml.AliasEvent):
            event = self.peek_event()
            raise yaml.composer.ComposerError(None, None, "aliases (*name) are not allowed in scenario files", event.start_mark)
        return super().compose_node(parent, index)

    def construct_mapping(self, node, deep=False):
        seen: dict[Any, int] = {}
        for key_node, _ in node.value:
            key = self.construct_object(key_node, deep=deep)
            if key in seen:
                raise yaml.constructor.ConstructorError(
                    None, None, f"duplicate key {key!r} (first at line {seen[key] + 1})", key_node.start_mark
                )
            seen[key] = key_node.start_mark.line
        return super().construct_mapping(node, deep=deep)


def read_yaml(path: str | Path) -> Any:
    """Read a YAML file safely; every failure is a ScenarioError naming the file."""
    path = Path(path)
    try:
        data = path.read_bytes()
    except FileNotFoundError:
        raise ScenarioError("file not found", path) from None
    except IsADirectoryError:
        raise ScenarioError("expected a YAML file, got a directory", path) from None
    except OSError as exc:
        raise ScenarioError(f"cannot read the file: {exc.strerror}", path) from exc
    if len(data) > _MAX_FILE_BYTES:
        raise ScenarioError(f"expected a scenario file under {_MAX_FILE_BYTES} bytes, got {len(data)} bytes", path)
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise ScenarioError(f"expected UTF-8 text, got byte 0x{data[exc.start]:02x} at offset {exc.start}", path) from None
    try:
        return yaml.load(text, Loader=_StrictLoader)  # noqa: S506 - _StrictLoader is a SafeLoader
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark is not None else ""
        problem = exc.problem or exc.context or "invalid YAML"
        raise ScenarioError(f"YAML syntax error{where}: {problem}", path) from None
    except yaml.YAMLError as exc:
        raise ScenarioError(f"YAML error: {exc}", path) from None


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
    """
    data = read_yaml(path)
    return scenario_from_dict(data, source=str(path), default_name=Path(path).stem)


def _check_keys(section: Mapping, schema: Mapping, prefix: str, source: str | None) -> None:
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


def _section(data: Mapping, name: str, source: str | None) -> dict[str, Any]:
    """Validated section: unknown/missing keys checked, values converted to SI."""
    raw = data.get(name, {})
    if name in data and not isinstance(raw, dict):
        raise ScenarioError(f"expected a mapping of keys, got {type(raw).__name__} {raw!r}", source, name)
    raw = raw or {}
    schema = SCHEMA[name]
    _check_keys(raw, schema, f"{name}.", source)
    values: dict[str, Any] = {}
    for key, value in raw.items():
        spec = schema[key]
        path = f"{name}.{key}"
        if spec.unit is None:  # structured value, handled by the caller
            values[key] = value
            continue
        if spec.integer:
            if isinstance(value, bool) or not isinstance(value, int):
                raise ScenarioError(f"expected a whole number, got {value!r}", source, path)
            values[key] = value
            continue
        if spec.choices:
            if not isinstance(value, str) or value.lower() not in spec.choices:
                raise ScenarioError(f"expected one of {', '.join(spec.choices)}, got {value!r}", source, path)
            values[key] = value.lower()
            continue
        try:
            values[key] = to_si(value, spec.unit)
        except ValueError as exc:
            raise ScenarioError(str(exc), source, path) from None
    return values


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
    _check_keys(data, SCHEMA, "", source)
    for name in _REQUIRED_SECTIONS:
        if name not in data:
            raise ScenarioError(f"missing required section {name!r}", source, name)
    name = data.get("name", default_name)
    if not isinstance(name, str) or not name.strip():
        raise ScenarioError(f"expected a non-empty text, got {name!r}", source, "name")

    balloon = _build(Balloon, _section(data, "balloon", source), "balloon", data, source)
    site = _site(_section(data, "site", source), data, source)
    wind = _wind(_section(data, "wind", source), data, source)
    launch = _build(Launch, _section(data, "launch", source), "launch", data, source)
    sim_values = _section(data, "simulation", source)
    if "method" in sim_values:
        sim_values["method"] = Method(sim_values["method"])
    settings = _build(SimulationSettings, sim_values, "simulation", data, source)
    thermal_values = _section(data, "thermal", source)
    if "model" in thermal_values:
        thermal_values["model"] = ThermalModel(thermal_values["model"])
    thermal = _build(Thermal, thermal_values, "thermal", data, source)
    burners = _burners(_section(data, "burners", source), data, source)
    distortion = Distortion()
    if "distortion" in data:  # a distortion block: omitted keys take the documented case-D defaults
        given = _section(data, "distortion", source)
        distortion = _build(Distortion, {**vars(Distortion.case_d_defaults()), **given}, "distortion", data, source)
    ground_values = _section(data, "ground", source)
    if "after_contact" in ground_values:
        ground_values["after_contact"] = AfterContact(ground_values["after_contact"])
    ground = _build(Ground, ground_values, "ground", data, source)
    try:
        return Scenario(
            balloon=balloon, site=site, wind=wind, launch=launch, simulation=settings, thermal=thermal,
            burners=burners, distortion=distortion, ground=ground, name=name.strip(), source=source,
        )
    except ParameterError as exc:
        key_path = exc.field if "." in exc.field else f"launch.{exc.field}"
        raise ScenarioError(exc.message, source, key_path) from None


def _wind(values: dict[str, Any], raw: Mapping, source: str | None) -> Wind:
    profile = WindProfile(values.get("profile", "uniform"))
    values["profile"] = profile
    for key in values:
        users = SCHEMA["wind"][key].profiles
        if users and profile.value not in users:
            raise ScenarioError(f"only used by the {', '.join(users)} profile, not by {profile.value}", source, f"wind.{key}")
    return _build(Wind, values, "wind", raw, source)


def _burners(values: dict[str, Any], raw: Mapping, source: str | None) -> Burners:
    schedule = values.pop("schedule", None) or []
    if not isinstance(schedule, list):
        raise ScenarioError(f"expected a list of burns such as [{{start: 2 s, end: 6 s, burners: 1}}], got {schedule!r}", source, "burners.schedule")
    burns = []
    for index, item in enumerate(schedule):
        path = f"burners.schedule[{index}]"
        if not isinstance(item, dict):
            raise ScenarioError(f"expected a burn {{start, end, burners}}, got {item!r}", source, path)
        _check_keys(item, _BURN_SCHEMA, f"{path}.", source)
        burn_values: dict[str, Any] = {}
        for key, value in item.items():
            if key == "burners":
                if isinstance(value, bool) or not isinstance(value, int):
                    raise ScenarioError(f"expected a whole number, got {value!r}", source, f"{path}.burners")
                burn_values[key] = value
                continue
            try:
                burn_values[key] = to_si(value, "s")
            except ValueError as exc:
                raise ScenarioError(str(exc), source, f"{path}.{key}") from None
        try:
            burns.append(Burn(**burn_values))
        except ParameterError as exc:
            raise ScenarioError(exc.message, source, f"{path}.{exc.field}") from None
    if burns and "count" not in values:
        raise ScenarioError("missing required key 'count' (a schedule needs burners)", source, "burners.count")
    return _build(Burners, {**values, "schedule": tuple(burns)}, "burners", raw, source)


def _site(values: dict[str, float], raw: Mapping, source: str | None) -> Site:
    has_pressure, has_altitude = "pressure" in values, "pressure_altitude" in values
    if has_pressure == has_altitude:
        got = "both" if has_pressure else "neither"
        raise ScenarioError(f"expected exactly one of 'pressure' and 'pressure_altitude', got {got}", source, "site")
    rename = {}
    if has_altitude:
        altitude = values.pop("pressure_altitude")
        if not -600.0 <= altitude <= 20000.0:
            raise ScenarioError(f"expected a pressure altitude in [-600, 20000] m (ISA range), got {altitude:g} m", source, "site.pressure_altitude")
        values["pressure"] = isa_pressure(altitude)
        rename["pressure"] = "pressure_altitude"
        values.setdefault("temperature", isa_temperature(altitude))
    elif "temperature" not in values:
        from .atmosphere import pressure_altitude

        values["temperature"] = isa_temperature(pressure_altitude(values["pressure"]))
    return _build(Site, values, "site", raw, source, rename)
