"""Names and units for people: what figures and the launch card call a key or a summary field.

Machine names stay as they are (``balloon.inert_mass``, ``min_launch_temperature_K`` in
JSON and CSV); this module only says how to show them: :func:`key_name` and
:func:`field_name` give the display name ("inert mass", "minimum launch
temperature"), :func:`pretty_unit` the unit text ("m³", "°C"), and
:func:`from_kelvin` converts a temperature for display.
"""

from __future__ import annotations

import numpy as np

from .constants import ZERO_CELSIUS

__all__ = ["key_name", "field_name", "field_unit", "pretty_unit", "from_kelvin", "human_text", "TEMPERATURE_UNITS"]

#: Display names of the scenario keys a study may vary (others: the key's name in words).
KEY_NAMES = {
    "balloon.envelope_volume": "envelope volume",
    "balloon.inert_mass": "inert mass",
    "balloon.envelope_diameter": "envelope diameter",
    "balloon.lift_coefficient": "lift coefficient C_L",
    "balloon.drag_coefficient_lateral": "lateral drag coefficient C_Dx",
    "balloon.drag_coefficient_vertical": "vertical drag coefficient C_Dz",
    "balloon.virtual_mass_coefficient": "virtual-mass coefficient C_vm",
    "site.pressure": "ambient pressure",
    "site.pressure_altitude": "pressure altitude",
    "site.temperature": "ambient temperature",
    "wind.speed": "wind speed",
    "wind.sheltered_speed": "sheltered wind speed",
    "thermal.heat_loss_coefficient": "heat-loss coefficient U",
    "thermal.never_exceed_temperature": "never-exceed temperature",
    "burners.count": "burners",
    "burners.power": "power per burner",
    "burners.efficiency": "burner efficiency",
    "launch.envelope_temperature": "launch temperature",
    "launch.height": "release height",
    "launch.vertical_speed": "vertical speed at release",
    "launch.ground_speed": "ground speed at release",
    "launch.distance": "release distance",
    "optimize.clearance_margin": "clearance margin",
    "optimize.max_envelope_temperature": "never-exceed temperature",
    "optimize.reaction_delay": "reaction delay",
    "optimize.min_burn": "shortest burn",
}

#: Display names of summary fields (others: the field's name in words, without its unit suffix).
FIELD_NAMES = {
    "min_launch_temperature_K": "minimum launch temperature",
    "release_temperature_K": "launch temperature",
    "min_safe_envelope_temperature_K": "minimum safe temperature (Eq. 11)",
    "max_envelope_temperature_K": "maximum envelope temperature",
    "fuel_kg": "propane",
    "burn_plan_fuel_kg": "propane of the pilot plan",
    "final_height_m": "height at the end",
    "flight_time_s": "flight time",
}

#: Unit suffixes of summary fields, longest first, and the unit they mean.
_SUFFIXES = (("_m_s2", "m/s^2"), ("_m_s", "m/s"), ("_kg_m3", "kg/m^3"), ("_deg", "deg"), ("_kg", "kg"), ("_K", "K"),
             ("_N", "N"), ("_s", "s"), ("_m", "m"))

#: The absolute temperature units a scenario may use (README, "Scenario files").
TEMPERATURE_UNITS = ("K", "degC", "degF")

#: Words of the solvers' messages that have another human name: one name for each quantity (issue 15, item 6).
_HUMAN_WORDS = (("release temperature", "launch temperature"), ("minimum fuel", "least propane"))

_PRETTY = (("degC", "°C"), ("degF", "°F"), ("deg", "°"), ("^2", "²"), ("^3", "³"), ("*", "·"))


def pretty_unit(unit: str) -> str:
    """``"m^3"`` -> ``"m³"``, ``"degC"`` -> ``"°C"``, ``"W/(m^2*K)"`` -> ``"W/(m²·K)"``."""
    for text, shown in _PRETTY:
        unit = unit.replace(text, shown)
    return unit


def _words(name: str) -> str:
    words = name.replace("_", " ")
    for short, long in (("max ", "maximum "), ("min ", "minimum ")):
        if words.startswith(short):
            words = long + words[len(short):]
    return words


def key_name(path: str) -> str:
    """Display name of a dotted scenario key: ``"wind.speed"`` -> ``"wind speed"``."""
    if path in KEY_NAMES:
        return KEY_NAMES[path]
    section, _, name = path.partition(".")
    words = _words(name)
    return words if " " in words else f"{section} {words}"  # "wind gradient", not "gradient"


def field_unit(field: str) -> str:
    """SI unit of a summary field from its suffix (``"max_height_m"`` -> ``"m"``); ``""`` if none."""
    for suffix, unit in _SUFFIXES:
        if field.endswith(suffix):
            return unit
    return ""


def field_name(field: str) -> str:
    """Display name of a summary field: ``"max_height_m"`` -> ``"maximum height"``."""
    if field in FIELD_NAMES:
        return FIELD_NAMES[field]
    for suffix, _ in _SUFFIXES:
        if field.endswith(suffix):
            return _words(field[: -len(suffix)])
    return _words(field)


def from_kelvin(values, unit: str):
    """Temperatures in kelvin shown in ``unit`` (``"K"``, ``"degC"`` or ``"degF"``).

    Raises
    ------
    ValueError
        Another unit.
    """
    values = np.asarray(values, dtype=float)
    if unit == "K":
        return values
    if unit == "degC":
        return values - ZERO_CELSIUS
    if unit == "degF":
        return (values - ZERO_CELSIUS) * 1.8 + 32.0
    raise ValueError(f"expected a temperature unit, one of {', '.join(TEMPERATURE_UNITS)}, got {unit!r}")


def human_text(text: str, symbols: bool = False) -> str:
    """A message in the human names ("release temperature" -> "launch temperature"); ``symbols``: "degC" -> "°C".

    The solvers' messages (summary.json's ``message``) are kept as written; the
    console, the figures and the launch card show them through this.
    """
    for word, name in _HUMAN_WORDS:
        text = text.replace(word, name)
    if symbols:
        text = text.replace("degC", "°C").replace("degF", "°F")
    return text
