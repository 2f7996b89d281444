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

Every profile is monotone in the height (a constant, a line, a power with a
non-negative exponent of a smooth max, a tanh step), so over a range of
heights its extremes are at the two ends; :func:`speed_range` evaluates the
profile's own expression there and at heights in between (:func:`speed_samples`,
a guard for a profile that is not monotone).
"""

from __future__ import annotations

import dataclasses
import enum
import functools
import importlib
import pkgutil
from typing import Mapping

from ..registry import check_fields, choice, parameters
from .profile import MAX_WIND_SPEED, PROFILES, Common, Profile

__all__ = [
    "Wind", "WindProfile", "Profile", "PROFILES", "DEFAULT_PROFILE", "MAX_WIND_SPEED", "profile_class",
    "parameter_names", "parameter_value", "parameter_values", "speed_expression", "speed", "speed_samples", "speed_range",
]

#: The profile of a file's ``wind:`` section without ``profile:``; listed first among the choices.
DEFAULT_PROFILE = "uniform"


def _import_profiles() -> None:
    """Import every module of this package: each declares (and so registers) its profile."""
    for module in pkgutil.iter_modules(__path__):
        if module.name != "profile" and not module.name.startswith("_"):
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
        check_fields(self)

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
    fields = [_copy(common["speed"]), profile, *own, _copy(common["height_offset"])]
    doc = (
        "Horizontal wind, taken at the height z + height_offset of the balloon.\n\n"
        "z is the height of the basket floor above the ground (the model state); ``height_offset`` moves the point\n"
        "where the wind is read, e.g. to the envelope's equator. Only the fields of the chosen profile are used;\n"
        "each profile module of :mod:`launchopt.wind` adds its own.\n"
    )
    return dataclasses.make_dataclass("Wind", fields, bases=(_WindMethods,), frozen=True, namespace={"__doc__": doc, "__module__": __name__})


#: The wind of a scenario: ``speed``, ``profile``, every profile's own fields, ``height_offset``; frozen, checked.
Wind = _wind_class()


#: Wind field -> its model parameter name (``gradient`` -> ``wind_gradient``), and back.
_SYMBOLS = {name: spec.symbol for name, spec in parameters(Wind) if spec.symbol}
_FIELD_OF = {symbol: name for name, symbol in _SYMBOLS.items()}


def parameter_names(profile: WindProfile) -> tuple[str, ...]:
    """Names of the model parameters the profile reads, in vector order: speed, height offset, its own."""
    own = tuple(spec.symbol for _, spec in parameters(profile_class(profile)))
    return (_SYMBOLS["speed"], _SYMBOLS["height_offset"], *own)


def parameter_value(wind: Wind, name: str) -> float:
    """Numeric value of the profile parameter ``name`` (``wind_gradient``) of ``wind``, in SI."""
    return getattr(wind, _FIELD_OF[name])


def parameter_values(wind: Wind) -> dict[str, float]:
    """Numeric values of the profile parameters of ``wind``, in SI."""
    return {name: parameter_value(wind, name) for name in parameter_names(wind.profile)}


def speed_expression(profile: WindProfile, height, symbols: Mapping[str, object]):
    """Wind speed w(z) as a CasADi expression (or a float, given floats). [m/s]

    Parameters
    ----------
    profile : WindProfile
        Shape of the profile.
    height : casadi.SX or float
        Height of the basket floor above the ground z. [m]
    symbols : mapping
        Symbols (or values) of the profile parameters, by model parameter name (``wind_gradient``).
    """
    cls = profile_class(profile)
    shape = cls(**{name: symbols[spec.symbol] for name, spec in parameters(cls)})
    return shape.speed(symbols[_SYMBOLS["speed"]], height + symbols[_SYMBOLS["height_offset"]])


def speed(wind: Wind, height: float) -> float:
    """Wind speed at the basket height ``height``, from the profile's own expression. [m/s]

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
    """The wind at evenly spaced basket heights from ``low`` to ``high``, both included.

    Parameters
    ----------
    wind : Wind
        The wind.
    low, high : float
        The range of basket heights z, e.g. from the release height to the
        ceiling of the flight. [m]
    samples : int
        Heights evaluated (exact extremes for the monotone profiles; see the
        module docstring).

    Returns
    -------
    tuple of (height, speed)
        In height order, the first at ``low``. [m], [m/s]

    Notes
    -----
    Cached per argument (a Wind is a frozen, hashable dataclass): the points of
    a batch that do not change the wind share the base's samples.
    """
    shape = wind.shape
    heights = [low + (high - low) * k / (samples - 1) for k in range(samples)]
    return tuple((height, float(shape.speed(wind.speed, height + wind.height_offset))) for height in heights)


def speed_range(wind: Wind, low: float, high: float) -> tuple[tuple[float, float], tuple[float, float]]:
    """(height, speed) where the wind is least and where it is greatest over the basket heights [low, high]. [m], [m/s]"""
    values = speed_samples(wind, low, high)
    return min(values, key=lambda hw: hw[1]), max(values, key=lambda hw: hw[1])
