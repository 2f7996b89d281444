"""Closed forms of the seed paper, Eqs. (5)-(13), as pure functions in SI.

Each function works on floats and numpy arrays (most also on CasADi symbols).
They assume what the paper assumes for them: constant coefficients (an
undistorted envelope), uniform wind and a frozen envelope temperature.
:func:`closed_forms` evaluates all of them for one set of parameters.
"""

from __future__ import annotations

import math

import numpy as np

from .atmosphere import air_density
from .params import Balloon, Launch, Site, Wind

__all__ = [
    "inertial_mass",
    "lateral_drag_factor",
    "vertical_drag_factor",
    "lift_factor",
    "static_lift",
    "launch_acceleration",
    "slip_speed",
    "ground_speed",
    "downwind_distance",
    "half_time",
    "half_time_distance",
    "no_drag_vertical_speed",
    "no_drag_height",
    "min_safe_envelope_temperature",
    "lift_sensitivities",
    "closed_forms",
]


def inertial_mass(volume, inert_mass, ambient_density, gas_density, virtual_mass_coefficient):
    """Inertial mass M_i = m_g + C_vm rho_a V_B + m_B (paper Eq. 1). [kg]"""
    return gas_density * volume + virtual_mass_coefficient * ambient_density * volume + inert_mass


def lateral_drag_factor(ambient_density, drag_coefficient_lateral, reference_area, mass):
    """K_x = rho_a C_Dx A_ref / (2 M_i) (paper Eq. 4). [1/m]"""
    return ambient_density * drag_coefficient_lateral * reference_area / (2.0 * mass)


def vertical_drag_factor(ambient_density, drag_coefficient_vertical, reference_area, mass):
    """K_z = rho_a C_Dz A_ref / (2 M_i) (paper Eq. 4). [1/m]"""
    return ambient_density * drag_coefficient_vertical * reference_area / (2.0 * mass)


def lift_factor(ambient_density, lift_coefficient, reference_area, mass):
    """N = rho_a C_L A_ref / (2 M_i) (paper Eq. 4). [1/m]"""
    return ambient_density * lift_coefficient * reference_area / (2.0 * mass)


def static_lift(volume, pressure, ambient_temperature, gas_temperature, gravity, gas_constant):
    """Net aerostatic lift L = g V_B p_a / (R T_a) (1 - T_a / T_g) (paper Eq. 12). [N]"""
    return gravity * volume * pressure / (gas_constant * ambient_temperature) * (1.0 - ambient_temperature / gas_temperature)


def launch_acceleration(static_lift_minus_weight, aero_lift, mass):
    """Vertical acceleration at release from rest on the ground (paper Eq. 5, left side). [m/s^2]

    Eq. (5): g ((rho_a - rho_g) - rho_B) / rho_i + N w^2 > 0, which is
    (L_static - W_B + L_aero) / M_i > 0.
    """
    return (static_lift_minus_weight + aero_lift) / mass


def slip_speed(t, initial_slip, lateral_factor):
    """u(t) = u0 / (1 + u0 K_x t) (paper Eq. 6, with u0 = w from rest). [m/s]"""
    return initial_slip / (1.0 + initial_slip * lateral_factor * t)


def ground_speed(t, wind_speed, initial_slip, lateral_factor):
    """v_x(t) = w - u(t) (paper Eq. 6). [m/s]"""
    return wind_speed - slip_speed(t, initial_slip, lateral_factor)


def downwind_distance(t, wind_speed, initial_slip, lateral_factor, x0=0.0):
    """x(t) = x0 + w t - ln(1 + u0 K_x t) / K_x (paper Eq. 7). [m]"""
    return x0 + wind_speed * t - np.log1p(initial_slip * lateral_factor * t) / lateral_factor


def half_time(wind_speed, lateral_factor):
    """Time to reach half the wind speed from rest, HT = 1 / (w K_x) (paper Eq. 8). [s]"""
    return 1.0 / (wind_speed * lateral_factor)


def half_time_distance(lateral_factor):
    """Distance flown in one half-time, x_50 = (1 - ln 2) / K_x (paper Eq. 8). [m]"""
    return (1.0 - math.log(2.0)) / lateral_factor


def no_drag_vertical_speed(t, vz0, static_acceleration, lift_to_drag, wind_speed, lateral_factor):
    """Vertical speed without vertical drag (paper Eq. 9). [m/s]

    ``static_acceleration`` is g ((rho_a - rho_g) - rho_B) / rho_i and
    ``lift_to_drag`` is N / K_x = C_L / C_Dx.
    """
    return vz0 + static_acceleration * t + lift_to_drag * (wind_speed - wind_speed / (1.0 + wind_speed * lateral_factor * t))


def no_drag_height(t, z0, vz0, static_acceleration, lift_to_drag, wind_speed, lateral_factor):
    """Height without vertical drag (paper Eq. 10; the paper's form has v_z0 = 0). [m]"""
    slip_distance = wind_speed * t - np.log1p(wind_speed * lateral_factor * t) / lateral_factor
    return z0 + vz0 * t + 0.5 * static_acceleration * t**2 + lift_to_drag * slip_distance


def min_safe_envelope_temperature(pressure, ambient_temperature, volume, inert_mass, gas_constant):
    """Envelope temperature at which static lift equals inert weight (paper Eq. 11). [K]

    T_g > p_a T_a V_B / (p_a V_B - m_B R T_a). Infinite when the envelope
    cannot lift its inert mass at any temperature (p_a V_B <= m_B R T_a).
    """
    denominator = np.asarray(pressure * volume - inert_mass * gas_constant * ambient_temperature, dtype=float)
    can_lift = denominator > 0.0
    value = np.where(can_lift, pressure * ambient_temperature * volume / np.where(can_lift, denominator, 1.0), np.inf)
    return float(value) if value.ndim == 0 else value


def lift_sensitivities(ambient_temperature, gas_temperature) -> dict[str, float]:
    """Relative change of net static lift per relative change of each input (paper Eq. 13).

    dL/L = dV/V + dp/p - (dT_a/T_a) / theta_g + (dT_g/T_g) / theta_a, with the
    superheat functions theta_g = (T_g - T_a) / T_g and theta_a = (T_g - T_a) / T_a.

    Returns
    -------
    dict with keys ``volume``, ``pressure``, ``ambient_temperature`` and
    ``envelope_temperature``: the coefficients of the relative changes. [-]
    """
    superheat = gas_temperature - ambient_temperature
    return {
        "volume": 1.0,
        "pressure": 1.0,
        "ambient_temperature": -gas_temperature / superheat,
        "envelope_temperature": ambient_temperature / superheat,
    }


def closed_forms(balloon: Balloon, site: Site, wind: Wind, launch: Launch, wind_speed: float | None = None) -> dict[str, float]:
    """All closed-form figures for a launch, in SI (uniform wind at release).

    ``wind_speed`` is the wind at the release height (default ``wind.speed``,
    which is that of a uniform profile); the closed forms treat it as uniform.

    Keys: ``ambient_density``, ``gas_density``, ``inertial_mass``, ``Kx``, ``Kz``,
    ``N``, ``static_lift``, ``inert_weight``, ``initial_aero_lift``,
    ``launch_acceleration``, ``launch_condition_met``, ``half_time``,
    ``half_time_distance``, ``min_safe_envelope_temperature``,
    ``static_acceleration``.
    """
    rho_a = site.density
    rho_g = air_density(site.pressure, launch.envelope_temperature, site.gas_constant)
    mass = inertial_mass(balloon.envelope_volume, balloon.inert_mass, rho_a, rho_g, balloon.virtual_mass_coefficient)
    area = balloon.reference_area
    kx = lateral_drag_factor(rho_a, balloon.drag_coefficient_lateral, area, mass)
    wind_speed = wind.speed if wind_speed is None else wind_speed
    slip0 = wind_speed - launch.ground_speed
    lift = static_lift(balloon.envelope_volume, site.pressure, site.temperature, launch.envelope_temperature, site.gravity, site.gas_constant)
    weight = balloon.inert_mass * site.gravity
    aero = 0.5 * rho_a * slip0**2 * balloon.lift_coefficient * area
    acceleration = launch_acceleration(lift - weight, aero, mass)
    return {
        "ambient_density": rho_a,
        "gas_density": rho_g,
        "inertial_mass": mass,
        "Kx": kx,
        "Kz": vertical_drag_factor(rho_a, balloon.drag_coefficient_vertical, area, mass),
        "N": lift_factor(rho_a, balloon.lift_coefficient, area, mass),
        "static_lift": lift,
        "inert_weight": weight,
        "initial_aero_lift": aero,
        "static_acceleration": (lift - weight) / mass,
        "launch_acceleration": acceleration,
        "launch_condition_met": bool(acceleration > 0.0),
        "wind_speed": wind_speed,
        # No wind or no lateral drag: the balloon never reaches half the wind speed.
        "half_time": half_time(wind_speed, kx) if wind_speed * kx > 0 else math.inf,
        "half_time_distance": half_time_distance(kx) if kx > 0 else math.inf,
        "min_safe_envelope_temperature": min_safe_envelope_temperature(
            site.pressure, site.temperature, balloon.envelope_volume, balloon.inert_mass, site.gas_constant
        ),
    }
