"""Wind speed over height: the profiles, the :class:`Wind` built from them, w(z) as CasADi expressions.

Each profile is one module of this package declaring a subclass of
:class:`~launchopt.wind.profile.Profile`: its fields (with their registry
metadata: unit, range, model symbol, fit bounds) and its w(h) in CasADi math.
Everything else derives from the profiles found here: the :class:`WindProfile`
choices, the fields of :class:`Wind`, the keys of the file's ``wind:`` section
(each used only by its profile), the model's wind parameters and the
estimable ones. A new profile is a new module.

The wind is read at h = z + height_offset, where z is the height of the basket
floor above the ground (the model state) and ``height_offset`` a parameter (0 by
default; set it to the envelope equator's height above the basket to read the
wind there). The profiles (``w`` is ``wind.speed``):

- ``uniform``: w;
- ``linear``: w + gradient h (w at the ground);
- ``power_law``: w (max(h, min_height) / reference_height)^exponent, with a
  smooth max (so the NLPs see no kink) and constant wind below ``min_height``;
- ``shelter``: sheltered_speed + (w - sheltered_speed) (1 + tanh((h - shelter_height) / width)) / 2,
  a smooth step of width ``transition_width`` at the top of the sheltered layer.

- ``table``: a measured profile, the monotone cubic (PCHIP) through ``heights`` and
  ``speeds``, constant beyond its ends, shifted so that its lowest point has
  ``wind.speed`` (default: its first speed) (:mod:`launchopt.wind.table`).

Every profile is monotone in the height (a constant, a line, a power with a
non-negative exponent of a smooth max, a tanh step) or between its tabulated
points (the table), so over a range of heights its extremes are at the two
ends or at those points; :func:`speed_range` evaluates the profile's own
expression there and at heights in between (:func:`speed_samples`, a guard
for a profile that is not monotone).

Wind that varies in time is added at every height: 1-cosine gusts
(``wind.gusts``, :mod:`launchopt.wind.gusts`) and Dryden turbulence
(``wind.turbulence``, :mod:`launchopt.wind.turbulence`). Then the model has a
clock state and w(t, z) = profile(z) + gusts(t) + turbulence(t)
(:func:`wind_expression`); :class:`WindStructure` is what of a wind shapes the
model's Function (the profile, a table's number of points, the number of
gusts, the turbulence's knots), everything else is an entry of ``p``.
"""

from __future__ import annotations

import dataclasses
import enum
import functools
import importlib
import pkgutil
import re
from typing import Mapping

import numpy as np

from ..errors import ParameterError, ParameterTypeError, brief
from ..registry import check_fields, choice, fields_pass, parameters
from .gusts import GUST_FIELDS, Gust, gust_range, gust_speed, gust_symbol, gust_values
from .profile import MAX_WIND_SPEED, PROFILES, Common, Profile
from .turbulence import Turbulence, TurbulenceModel, knot_step, spline_values, turbulence_coefficients, turbulence_knots, turbulence_speed
from .turbulence import turbulence_symbol

__all__ = [
    "Wind", "WindProfile", "Profile", "PROFILES", "DEFAULT_PROFILE", "MAX_WIND_SPEED", "profile_class",
    "parameter_names", "parameter_value", "parameter_values", "speed_expression", "speed", "speed_samples", "speed_columns", "speed_range",
    "Gust", "Turbulence", "TurbulenceModel", "WindStructure", "wind_structure", "wind_expression", "time_varying_range",
    "time_varying_speed", "with_value",
]

#: Modules of this package that declare no profile.
_NOT_PROFILES = {"profile", "gusts", "turbulence"}

#: The profile of a file's ``wind:`` section without ``profile:``; listed first among the choices.
DEFAULT_PROFILE = "uniform"


def _import_profiles() -> None:
    """Import every module of this package: each declares (and so registers) its profile."""
    for module in pkgutil.iter_modules(__path__):
        if module.name not in _NOT_PROFILES and not module.name.startswith("_"):
            importlib.import_module(f"{__name__}.{module.name}")


_import_profiles()
_NAMES = (DEFAULT_PROFILE, *sorted(name for name in PROFILES if name != DEFAULT_PROFILE))

#: Shape of the wind speed over height: one member per profile module (``WindProfile.POWER_LAW.value == "power_law"``).
WindProfile = enum.Enum("WindProfile", [(name.upper(), name) for name in _NAMES], type=str, module=__name__)
WindProfile.__doc__ = "Shape of the wind speed over height: " + "; ".join(f"{name}: {PROFILES[name].__doc__.splitlines()[0].rstrip('.')}" for name in _NAMES)


def profile_class(profile: WindProfile) -> type[Profile]:
    """The Profile class of ``profile``."""
    return PROFILES[profile.value]


class _WindMethods:
    """What :class:`Wind` adds to its fields."""

    def __post_init__(self):
        if isinstance(self.profile, WindProfile):  # the profile's own checks first: a table's readings before the speed they give
            for name in ("gusts", *(name for name, spec in parameters(profile_class(self.profile)) if spec.unit is None)):
                if isinstance(getattr(self, name), list):
                    object.__setattr__(self, name, tuple(getattr(self, name)))  # frozen: a list given is kept as a tuple
            self.shape.check()
        check_fields(self)
        _check_gusts(self.gusts)
        if self.turbulence is not None and not isinstance(self.turbulence, Turbulence):
            raise ParameterTypeError("turbulence", f"expected a launchopt.wind.Turbulence or None, got {type(self.turbulence).__name__} "
                                     f"{brief(self.turbulence)}")

    @classmethod
    def passing(cls, changed: Mapping[str, np.ndarray]) -> np.ndarray | None:
        """``__post_init__``'s checks on many winds at once: True where a wind, the base's with ``changed``, passes them.

        ``changed``: field name -> values (an entry a wind). Only winds that
        change ``speed`` or ``height_offset``, which no check but their own
        range reads (the profile's, the gusts' and the turbulence's checks
        give the base's answer): their ranges (:func:`launchopt.registry.fields_pass`).
        False is no verdict (build that wind, whose checks give the message); None:
        other fields changed (build every wind).
        """
        if not set(changed) <= {"speed", "height_offset"}:
            return None
        return fields_pass(cls, changed)

    @property
    def shape(self) -> Profile:
        """The profile with this wind's values of its fields (numbers)."""
        cls = profile_class(self.profile)
        return cls(**{name: getattr(self, name) for name, _ in parameters(cls)})


def _copy(field: dataclasses.Field) -> tuple:
    """``(name, type, field)`` of a new Field like ``field`` (a Field object belongs to one class)."""
    return field.name, field.type, dataclasses.field(default=field.default, default_factory=field.default_factory, metadata=field.metadata)


def _wind_class() -> type:
    common = {f.name: f for f in dataclasses.fields(Common)}
    own = [_copy(f) for name in _NAMES for f in dataclasses.fields(PROFILES[name])]
    names = [entry[0] for entry in own]
    if len(set(names)) != len(names) or set(names) & set(common):
        raise TypeError(f"wind profiles declare the same field twice: {sorted(names)}")
    profile = ("profile", "WindProfile", choice(WindProfile, WindProfile(DEFAULT_PROFILE), doc="Shape of w(z): " + ", ".join(_NAMES) + "."))
    fields = [_copy(common["speed"]), profile, *own, *(_copy(common[name]) for name in ("height_offset", "gusts", "turbulence"))]
    doc = (
        "Horizontal wind, taken at the height z + height_offset of the balloon.\n\n"
        "z is the height of the basket floor above the ground (the model state); ``height_offset`` moves the point\n"
        "where the wind is read, e.g. to the envelope's equator. Only the fields of the chosen profile are used;\n"
        "each profile module of :mod:`launchopt.wind` adds its own. ``gusts`` (a tuple of :class:`Gust`) and\n"
        "``turbulence`` (a :class:`Turbulence` or None) add wind that varies in time, at every height.\n"
    )
    return dataclasses.make_dataclass("Wind", fields, bases=(_WindMethods,), frozen=True, namespace={"__doc__": doc, "__module__": __name__})


#: The wind of a scenario: ``speed``, ``profile``, every profile's own fields, ``height_offset``; frozen, checked.
Wind = _wind_class()


_GUST_KEY = re.compile(r"^gusts\[(\d+)\]\.(start|duration|amplitude)$")


def with_value(wind: Wind, key: str, value) -> Wind:
    """``wind`` with one value replaced, checked as any Wind: a field (``speed``), a gust's or the turbulence's.

    ``key`` is written as the file's key path below ``wind.``: ``speed``,
    ``gusts[0].amplitude``, ``turbulence.intensity``. [SI]

    Raises
    ------
    KeyError
        A key that names no value of this wind (a gust it does not have).
    ParameterError
        The value is out of its range, or makes the wind invalid.
    """
    match = _GUST_KEY.match(key)
    if match:
        index, name = int(match.group(1)), match.group(2)
        if index >= len(wind.gusts):
            raise KeyError(f"wind.{key}: the wind has {len(wind.gusts)} gust(s)")
        gusts = list(wind.gusts)
        gusts[index] = dataclasses.replace(gusts[index], **{name: value})
        return dataclasses.replace(wind, gusts=tuple(gusts))
    if key.startswith("turbulence."):
        if wind.turbulence is None:
            raise KeyError(f"wind.{key}: the wind has no turbulence")
        return dataclasses.replace(wind, turbulence=dataclasses.replace(wind.turbulence, **{key.split(".", 1)[1]: value}))
    if key not in wind.__dataclass_fields__:
        raise KeyError(f"wind.{key}: not a value of the wind")
    return dataclasses.replace(wind, **{key: value})


def _check_gusts(gusts) -> None:
    if not isinstance(gusts, tuple):
        raise ParameterTypeError("gusts", f"expected a tuple of launchopt.wind.Gust, got {type(gusts).__name__} {brief(gusts)}")
    for index, gust in enumerate(gusts):
        if not isinstance(gust, Gust):
            raise ParameterTypeError(f"gusts[{index}]", f"expected a launchopt.wind.Gust(start, duration, amplitude), got "
                                     f"{type(gust).__name__} {brief(gust)}")


#: Wind field -> its model parameter name (``gradient`` -> ``wind_gradient``), and back.
_SYMBOLS = {name: spec.symbol for name, spec in parameters(Wind) if spec.symbol}
_FIELD_OF = {symbol: name for name, symbol in _SYMBOLS.items()}


@dataclasses.dataclass(frozen=True)
class WindStructure:
    """What of a wind shapes the model's Function; everything else is an entry of ``p``.

    Attributes
    ----------
    profile : WindProfile
        The profile.
    points : int
        Points of a table profile (0 for the others).
    gusts : int
        Number of 1-cosine gusts.
    turbulence_knots : int
        Knots of the turbulence series (0: no turbulence).
    turbulence_step : float
        Time between the knots. [s]
    """

    profile: WindProfile = WindProfile(DEFAULT_PROFILE)
    points: int = 0
    gusts: int = 0
    turbulence_knots: int = 0
    turbulence_step: float = 0.0

    @property
    def time_varying(self) -> bool:
        """The wind changes in time (gusts or turbulence): the model needs a clock."""
        return self.gusts > 0 or self.turbulence_knots > 0


def wind_structure(wind: Wind, horizon: float = 0.0, integration_step: float = 0.1) -> WindStructure:
    """The structure of ``wind``; turbulence knots cover [0, ``horizon``] (the longest flight, [s]).

    The knots are ``turbulence.step`` apart, by default a multiple of ``integration_step``
    (:func:`launchopt.wind.turbulence.knot_step`). [s]
    """
    turbulence = wind.turbulence
    if turbulence is None:
        return WindStructure(wind.profile, wind.shape.points, len(wind.gusts))
    step = knot_step(turbulence, integration_step)
    return WindStructure(wind.profile, wind.shape.points, len(wind.gusts), turbulence_knots(turbulence, horizon, step), step)


def _structure(structure: WindStructure | WindProfile) -> WindStructure:
    return structure if isinstance(structure, WindStructure) else WindStructure(structure)


def parameter_names(structure: WindStructure | WindProfile) -> tuple[str, ...]:
    """Names of the model parameters of the wind, in vector order: speed, height offset, the profile's, the gusts', the turbulence's.

    Given a WindProfile: a profile of scalar fields, without gusts or turbulence.
    """
    structure = _structure(structure)
    own = profile_class(structure.profile).symbol_names(structure.points)
    gusts = tuple(gust_symbol(k, name) for k in range(structure.gusts) for name in GUST_FIELDS)
    turbulence = tuple(turbulence_symbol(k) for k in range(structure.turbulence_knots + 2 if structure.turbulence_knots else 0))
    return (_SYMBOLS["speed"], _SYMBOLS["height_offset"], *own, *gusts, *turbulence)


def parameter_value(wind: Wind, name: str, structure: WindStructure | None = None) -> float:
    """Numeric value of the wind parameter ``name`` (``wind_gradient``, ``wind_gust_0_amplitude``) of ``wind``, in SI.

    A turbulence knot needs the ``structure`` (its number of knots).
    """
    field = _FIELD_OF.get(name)
    if field is not None:
        return getattr(wind, field)
    if name.startswith("wind_gust_"):
        index, field = name[len("wind_gust_"):].split("_", 1)
        return getattr(wind.gusts[int(index)], field)
    if name.startswith("wind_turbulence_"):
        if structure is None or wind.turbulence is None:
            raise ValueError(f"{name}: a turbulence knot needs a wind with turbulence and its structure")
        coefficients = turbulence_coefficients(wind.turbulence, float(wind.speed), structure.turbulence_knots, structure.turbulence_step)
        return float(coefficients[int(name[len("wind_turbulence_"):])])
    return wind.shape.symbol_values()[name]


def parameter_values(wind: Wind, structure: WindStructure | None = None) -> dict[str, float]:
    """Numeric values of the wind parameters of ``wind``, in SI (default structure: no turbulence knots)."""
    structure = structure or wind_structure(wind)
    return {name: parameter_value(wind, name, structure) for name in parameter_names(structure)}


def speed_expression(profile: WindProfile | WindStructure, height, symbols: Mapping[str, object]):
    """Wind speed of the profile w(z) as a CasADi expression (or a float, given floats), without gusts. [m/s]

    Parameters
    ----------
    profile : WindProfile or WindStructure
        Shape of the profile (a table's: the structure, with its points).
    height : casadi.SX or float
        Height of the basket floor above the ground z. [m]
    symbols : mapping
        Symbols (or values) of the profile parameters, by model parameter name (``wind_gradient``).
    """
    structure = _structure(profile)
    shape = profile_class(structure.profile).from_symbols(symbols, structure.points)
    return shape.speed(symbols[_SYMBOLS["speed"]], height + symbols[_SYMBOLS["height_offset"]])


def time_varying_speed(structure: WindStructure, time, symbols: Mapping[str, object]):
    """The gusts and turbulence at ``time`` as a CasADi expression (0 without them). [m/s]"""
    gusts = [tuple(symbols[gust_symbol(k, name)] for name in GUST_FIELDS) for k in range(structure.gusts)]
    total = gust_speed(time, gusts)
    if structure.turbulence_knots:
        values = [symbols[turbulence_symbol(k)] for k in range(structure.turbulence_knots + 2)]
        total = total + turbulence_speed(time, values, structure.turbulence_step)
    return total


def wind_expression(structure: WindStructure, height, time, symbols: Mapping[str, object]):
    """w(t, z) = profile(z) + gusts(t) + turbulence(t), a CasADi expression. [m/s]

    Without gusts or turbulence (``time`` may be None) exactly :func:`speed_expression`.
    """
    steady = speed_expression(structure, height, symbols)
    if not structure.time_varying:
        return steady
    return steady + time_varying_speed(structure, time, symbols)


def speed(wind: Wind, height: float) -> float:
    """Wind speed of the profile at the basket height ``height``, from the profile's own expression (gusts aside). [m/s]

    Parameters
    ----------
    wind : Wind
        The wind (its profile and parameters).
    height : float
        Height of the basket floor above the ground z (the wind is read at
        z + ``wind.height_offset``). [m]
    """
    return float(wind.shape.speed(wind.speed, float(height) + wind.height_offset))


@functools.lru_cache(maxsize=256)
def speed_samples(wind: Wind, low: float, high: float, samples: int = 5) -> tuple[tuple[float, float], ...]:
    """The profile's wind at evenly spaced basket heights from ``low`` to ``high``, both included, and at its breakpoints.

    Parameters
    ----------
    wind : Wind
        The wind.
    low, high : float
        The range of basket heights z, e.g. from the release height to the
        ceiling of the flight. [m]
    samples : int
        Heights evaluated (exact extremes for the monotone profiles; see the
        module docstring). A table's points inside the range are added.

    Returns
    -------
    tuple of (height, speed)
        In height order, the first at ``low``. [m], [m/s]

    Notes
    -----
    Cached per argument (a Wind is a frozen, hashable dataclass): the points of
    a batch that do not change the wind share the base's samples. The gusts
    and turbulence are not included: :func:`time_varying_range` bounds them.
    """
    shape = wind.shape
    heights = [low + (high - low) * k / (samples - 1) for k in range(samples)]
    inside = [point - wind.height_offset for point in shape.breakpoints() if low < point - wind.height_offset < high]
    heights = sorted(set(heights) | set(inside))
    return tuple((height, float(shape.speed(wind.speed, height + wind.height_offset))) for height in heights)


def speed_columns(wind, low: float, high: float, samples: int = 5) -> np.ndarray | None:
    """:func:`speed_samples` of many winds at once: (heights, winds), the winds' ``speed`` an array.

    ``wind``: a Wind whose ``speed`` is an array (an entry a wind), its other
    fields numbers. The same heights and the profile's own expression on the
    array (numpy's IEEE arithmetic; a profile's function of numpy, e.g.
    ``tanh``, may differ from the scalar's in the last bit). None where the
    profile does not take an array (CasADi math) or another field is an array.
    """
    cls = profile_class(wind.profile)
    fields = {name: getattr(wind, name) for name, _ in parameters(cls)}
    if any(np.ndim(value) for value in (*fields.values(), wind.height_offset, low, high)):
        return None
    shape = cls(**fields)
    heights = [low + (high - low) * k / (samples - 1) for k in range(samples)]
    inside = [point - wind.height_offset for point in shape.breakpoints() if low < point - wind.height_offset < high]
    speeds = np.asarray(wind.speed, dtype=float)
    try:
        with np.errstate(all="ignore"):
            rows = [np.asarray(shape.speed(speeds, height + wind.height_offset)) for height in sorted(set(heights) | set(inside))]
    except Exception:  # noqa: BLE001 - a profile that needs numbers (CasADi's functions): the winds are sampled one by one
        return None
    if any(row.dtype.kind != "f" or row.shape != speeds.shape for row in rows):
        return None
    return np.array(rows)


def speed_range(wind: Wind, low: float, high: float) -> tuple[tuple[float, float], tuple[float, float]]:
    """(height, speed) where the profile's wind is least and where it is greatest over the basket heights [low, high]. [m], [m/s]"""
    values = speed_samples(wind, low, high)
    return min(values, key=lambda hw: hw[1]), max(values, key=lambda hw: hw[1])


@functools.lru_cache(maxsize=256)
def time_varying_range(wind: Wind, horizon: float = 0.0, integration_step: float = 0.1) -> tuple[float, float]:
    """(least, greatest) of the gusts plus the turbulence over [0, ``horizon``]; (0, 0) for a steady wind. [m/s]

    The gusts' over all time (:func:`launchopt.wind.gusts.gust_range`, exact
    for gusts that do not overlap); with turbulence, the sum sampled at the
    gusts' samples and 16 times per turbulence knot interval (the spline may
    overshoot its knots slightly between them).
    """
    least, greatest = gust_range(wind.gusts)
    turbulence = wind.turbulence
    if turbulence is None:
        return least, greatest
    structure = wind_structure(wind, horizon, integration_step)
    step = structure.turbulence_step
    coefficients = turbulence_coefficients(turbulence, float(wind.speed), structure.turbulence_knots, step)
    times = np.concatenate([np.linspace(0.0, step * (structure.turbulence_knots - 1), 16 * structure.turbulence_knots),
                            *(np.linspace(g.start, g.start + g.duration, 513) for g in wind.gusts)])
    total = gust_values(wind.gusts, times) + spline_values(coefficients, step, times)
    return min(least, float(total.min())), max(greatest, float(total.max()))
