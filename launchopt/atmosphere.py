"""International Standard Atmosphere (ICAO Doc 7488/3), 0-20 km geopotential.

The troposphere (constant lapse rate, 0-11 km) and the isothermal lower
stratosphere (11-20 km) for dry air. Every function is written once in CasADi
math, so the same code gives a symbolic expression for a CasADi symbol and a
float (or numpy array) for numbers.

Heights are geopotential and pressure altitude in the aviation sense: the ISA
height at which the standard pressure equals the given pressure.
"""

from __future__ import annotations

import functools
from typing import Callable

import casadi as ca
import numpy as np

from .constants import (
    GAS_CONSTANT_AIR,
    ISA_LAPSE_RATE,
    ISA_SEA_LEVEL_PRESSURE,
    ISA_SEA_LEVEL_TEMPERATURE,
    ISA_TROPOPAUSE_HEIGHT,
    STANDARD_GRAVITY,
)

__all__ = [
    "air_density",
    "isa_temperature",
    "isa_pressure",
    "isa_density",
    "pressure_altitude",
    "density_altitude",
]

_T0 = ISA_SEA_LEVEL_TEMPERATURE
_P0 = ISA_SEA_LEVEL_PRESSURE
_L = ISA_LAPSE_RATE
_R = GAS_CONSTANT_AIR
_G = STANDARD_GRAVITY
_H11 = ISA_TROPOPAUSE_HEIGHT
_T11 = _T0 - _L * _H11
_EXP = _G / (_L * _R)  # pressure exponent of the troposphere, about 5.2559
_P11 = _P0 * (_T11 / _T0) ** _EXP
_RHO0 = _P0 / (_R * _T0)
_RHO11 = _P11 / (_R * _T11)

_SYMBOLIC = (ca.SX, ca.MX)


def _symbolic_or_numeric(func: Callable) -> Callable:
    """Evaluate ``func`` (CasADi math) on symbols as is, on numbers as floats/arrays."""

    @functools.wraps(func)
    def wrapper(value):
        if isinstance(value, _SYMBOLIC):
            return func(value)
        array = np.asarray(value, dtype=float)
        result = func(ca.DM(array.ravel()))
        out = np.asarray(ca.DM(result).full(), dtype=float).reshape(array.shape)
        return float(out) if array.ndim == 0 else out

    return wrapper


def air_density(pressure, temperature, gas_constant: float = _R):
    """Density of dry air from the ideal-gas law.

    Parameters
    ----------
    pressure : float, array or CasADi symbol
        Static pressure. [Pa]
    temperature : float, array or CasADi symbol
        Absolute temperature. [K]
    gas_constant : float
        Specific gas constant. [J/(kg K)]

    Returns
    -------
    Density. [kg/m^3]
    """
    return pressure / (gas_constant * temperature)


@_symbolic_or_numeric
def isa_temperature(height):
    """ISA temperature at a geopotential height (0-20 km). [K]"""
    return ca.if_else(height < _H11, _T0 - _L * height, _T11)


@_symbolic_or_numeric
def isa_pressure(height):
    """ISA pressure at a geopotential height (0-20 km). [Pa]"""
    troposphere = _P0 * ((_T0 - _L * ca.fmin(height, _H11)) / _T0) ** _EXP
    stratosphere = _P11 * ca.exp(-_G * (height - _H11) / (_R * _T11))
    return ca.if_else(height < _H11, troposphere, stratosphere)


@_symbolic_or_numeric
def isa_density(height):
    """ISA density at a geopotential height (0-20 km). [kg/m^3]"""
    troposphere = _RHO0 * ((_T0 - _L * ca.fmin(height, _H11)) / _T0) ** (_EXP - 1.0)
    stratosphere = _RHO11 * ca.exp(-_G * (height - _H11) / (_R * _T11))
    return ca.if_else(height < _H11, troposphere, stratosphere)


@_symbolic_or_numeric
def pressure_altitude(pressure):
    """Pressure altitude: the ISA height whose standard pressure is ``pressure``. [m]

    Parameters
    ----------
    pressure : float, array or CasADi symbol
        Static pressure, between about 5.5 kPa (20 km) and 108 kPa (-600 m). [Pa]
    """
    ratio = ca.fmax(pressure, _P11) / _P0
    troposphere = (_T0 / _L) * (1.0 - ratio ** (1.0 / _EXP))
    stratosphere = _H11 + (_R * _T11 / _G) * ca.log(_P11 / pressure)
    return ca.if_else(pressure > _P11, troposphere, stratosphere)


@_symbolic_or_numeric
def density_altitude(density):
    """Density altitude: the ISA height whose standard density is ``density``. [m]

    Parameters
    ----------
    density : float, array or CasADi symbol
        Air density. [kg/m^3]
    """
    ratio = ca.fmax(density, _RHO11) / _RHO0
    troposphere = (_T0 / _L) * (1.0 - ratio ** (1.0 / (_EXP - 1.0)))
    stratosphere = _H11 + (_R * _T11 / _G) * ca.log(_RHO11 / density)
    return ca.if_else(density > _RHO11, troposphere, stratosphere)
