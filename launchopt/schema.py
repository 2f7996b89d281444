"""The keys a scenario file may hold: their SI units, which are required, valid choices.

:data:`SCHEMA` maps each section to its keys; the optimisation and study
layers use it to validate dotted keys such as ``wind.speed``.
"""

from __future__ import annotations

import difflib
from dataclasses import dataclass
from typing import Any, Mapping

from .errors import ScenarioError
from .params import AfterContact, Method, ThermalModel, WindProfile
from .settings import OptimizeTask

__all__ = ["Key", "SCHEMA", "OBSTACLE_SCHEMA", "BURN_SCHEMA", "check_keys"]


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


def _q(unit: str, required: bool = False, profiles: tuple[str, ...] = ()) -> Key:
    return Key(unit=unit, required=required, profiles=profiles)


BURN_SCHEMA = {"start": _q("s", True), "end": _q("s", True), "burners": Key(integer=True)}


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
        "restitution": _q(""),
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
        "duration": Key(unit="s", words=("auto",)),
        "max_duration": _q("s"),
        "tail": _q("s"),
        "method": Key(choices=tuple(m.value for m in Method)),
        "step": _q("s"),
        "rtol": _q(""),
        "atol": _q(""),
        "max_height": _q("m"),
    },
}
OBSTACLE_SCHEMA = {"name": Key(text=True, required=True), "distance": _q("m", True), "width": _q("m"), "height": _q("m", True)}
SCHEMA["obstacles"] = Key(unit=None)
SCHEMA["optimize"] = {
    "task": Key(choices=tuple(t.value for t in OptimizeTask)),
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
}
REQUIRED_SECTIONS = ("balloon", "site", "wind", "launch")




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


