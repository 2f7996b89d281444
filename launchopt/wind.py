"""Wind speed over height as symbolic functions w(z; parameters).

Each profile is a pair: the names of its parameters (entries of the model's
parameter vector) and a CasADi expression of the height. Wind is taken at the
height of the balloon's reference point z (the basket floor; z = 0 on the
ground), which is the state the model integrates.
"""

from __future__ import annotations

from typing import Mapping

import casadi as ca

from .params import Wind, WindProfile

__all__ = ["parameter_names", "parameter_values", "speed_expression"]

_PARAMETERS: dict[WindProfile, tuple[str, ...]] = {
    WindProfile.UNIFORM: ("wind_speed",),
}


def parameter_names(profile: WindProfile) -> tuple[str, ...]:
    """Names of the model parameters the profile reads, in vector order."""
    return _PARAMETERS[profile]


def parameter_values(wind: Wind) -> dict[str, float]:
    """Numeric values of the profile parameters of ``wind``, in SI."""
    if wind.profile is WindProfile.UNIFORM:
        return {"wind_speed": wind.speed}
    raise NotImplementedError(f"wind profile {wind.profile.value}")  # pragma: no cover - enum is closed


def speed_expression(profile: WindProfile, height, parameters: Mapping[str, ca.SX]):
    """Wind speed w(z) as a CasADi expression. [m/s]

    Parameters
    ----------
    profile : WindProfile
        Shape of the profile.
    height : casadi.SX
        Height above the ground z. [m]
    parameters : mapping
        Symbols of the profile parameters, by name.
    """
    if profile is WindProfile.UNIFORM:
        return parameters["wind_speed"] + 0.0 * height
    raise NotImplementedError(f"wind profile {profile.value}")  # pragma: no cover - enum is closed
