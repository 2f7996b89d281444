"""Wind speed over height as symbolic functions w(z; parameters).

Each profile is a pair: the names of its parameters (entries of the model's
parameter vector) and a CasADi expression of the height. The wind is read at
z + height_offset, where z is the height of the basket floor above the ground
(the model state) and ``height_offset`` a parameter (0 by default; set it to
the envelope equator's height above the basket to read the wind there).

Profiles (``w`` is ``wind_speed``, h the reading height):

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

import functools
from typing import Mapping

import casadi as ca

from .params import Wind, WindProfile

__all__ = ["parameter_names", "parameter_value", "parameter_values", "speed_expression", "speed", "speed_samples", "speed_range"]

_PARAMETERS: dict[WindProfile, tuple[str, ...]] = {
    WindProfile.UNIFORM: ("wind_speed", "wind_height_offset"),
    WindProfile.LINEAR: ("wind_speed", "wind_height_offset", "wind_gradient"),
    WindProfile.POWER_LAW: ("wind_speed", "wind_height_offset", "wind_reference_height", "wind_exponent", "wind_min_height"),
    WindProfile.SHELTER: ("wind_speed", "wind_height_offset", "wind_shelter_height", "wind_sheltered_speed", "wind_transition_width"),
}


def parameter_names(profile: WindProfile) -> tuple[str, ...]:
    """Names of the model parameters the profile reads, in vector order."""
    return _PARAMETERS[profile]


#: Profile parameter -> the Wind field holding it.
_FIELDS = {
    "wind_speed": "speed",
    "wind_height_offset": "height_offset",
    "wind_gradient": "gradient",
    "wind_reference_height": "reference_height",
    "wind_exponent": "exponent",
    "wind_min_height": "min_height",
    "wind_shelter_height": "shelter_height",
    "wind_sheltered_speed": "sheltered_speed",
    "wind_transition_width": "transition_width",
}


def parameter_value(wind: Wind, name: str) -> float:
    """Numeric value of the profile parameter ``name`` of ``wind``, in SI."""
    return getattr(wind, _FIELDS[name])


def parameter_values(wind: Wind) -> dict[str, float]:
    """Numeric values of the profile parameters of ``wind``, in SI."""
    return {name: parameter_value(wind, name) for name in _PARAMETERS[wind.profile]}


def speed_expression(profile: WindProfile, height, parameters: Mapping[str, ca.SX]):
    """Wind speed w(z) as a CasADi expression. [m/s]

    Parameters
    ----------
    profile : WindProfile
        Shape of the profile.
    height : casadi.SX
        Height of the basket floor above the ground z. [m]
    parameters : mapping
        Symbols of the profile parameters, by name.
    """
    w = parameters["wind_speed"]
    h = height + parameters["wind_height_offset"]
    if profile is WindProfile.UNIFORM:
        return w + 0.0 * h
    if profile is WindProfile.LINEAR:
        return w + parameters["wind_gradient"] * h
    if profile is WindProfile.POWER_LAW:
        floor = parameters["wind_min_height"]
        smooth_max = 0.5 * (h + floor + ca.sqrt((h - floor) ** 2 + (0.05 * floor) ** 2))
        return w * (smooth_max / parameters["wind_reference_height"]) ** parameters["wind_exponent"]
    if profile is WindProfile.SHELTER:
        low = parameters["wind_sheltered_speed"]
        blend = 0.5 * (1.0 + ca.tanh((h - parameters["wind_shelter_height"]) / parameters["wind_transition_width"]))
        return low + (w - low) * blend
    raise NotImplementedError(f"wind profile {profile.value}")  # pragma: no cover - enum is closed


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
    return float(speed_expression(wind.profile, float(height), parameter_values(wind)))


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
    parameters = parameter_values(wind)
    heights = [low + (high - low) * k / (samples - 1) for k in range(samples)]
    return tuple((height, float(speed_expression(wind.profile, height, parameters))) for height in heights)


def speed_range(wind: Wind, low: float, high: float) -> tuple[tuple[float, float], tuple[float, float]]:
    """(height, speed) where the wind is least and where it is greatest over the basket heights [low, high]. [m], [m/s]"""
    values = speed_samples(wind, low, high)
    return min(values, key=lambda hw: hw[1]), max(values, key=lambda hw: hw[1])
