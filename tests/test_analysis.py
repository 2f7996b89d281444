"""Tests of the paper's closed forms (launchopt.analysis, seed paper Eqs. 5-13).

Expected numbers are the paper's printed figures (case U, REFERENCE.md, with the
tolerance REFERENCE.md states), the closed forms written out here, or numerical
integration with SciPy; never a value read back from the package.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import quad
from scipy.optimize import brentq

import launchopt
from launchopt import analysis
from launchopt.params import Balloon, Launch, Site, Wind

CASE_U_FILE = Path(__file__).parents[1] / "problems" / "daidzic_case_u.yaml"

KNOT = 1852.0 / 3600.0  # [m/s]
G = 9.80665  # [m/s^2]
R_PAPER = 287.05  # the paper's gas constant [J/(kg K)]

# Paper's thermal point for the sensitivity discussion (hot air 120 degC, ambient 20 degC).
T_AMBIENT = 293.15  # [K]
T_GAS = 393.15  # [K]


def _case_u_from_dataclasses():
    """Case U inputs exactly as REFERENCE.md lists them (including R = 287.05)."""
    balloon = Balloon(
        envelope_volume=3000.0,
        inert_mass=800.0,
        envelope_diameter=18.0,
        lift_coefficient=0.25,
        drag_coefficient_lateral=0.7,
        drag_coefficient_vertical=0.5,
        virtual_mass_coefficient=0.25,
    )
    site = Site(pressure=95000.0, temperature=293.15, gravity=G, gas_constant=R_PAPER)
    wind = Wind(speed=11.0 * KNOT)
    launch = Launch(envelope_temperature=381.15)
    return balloon, site, wind, launch


def _case_u_from_yaml():
    scenario = launchopt.load_scenario(CASE_U_FILE)
    return scenario.balloon, scenario.site, scenario.wind, scenario.launch


@pytest.fixture(params=["dataclasses", "yaml"])
def case_u(request):
    """(balloon, site, wind, launch) of case U, built both ways."""
    return _case_u_from_dataclasses() if request.param == "dataclasses" else _case_u_from_yaml()


@pytest.fixture
def forms(case_u):
    return analysis.closed_forms(*case_u)


def _aero_lift(t, case):
    """Aerodynamic lift 0.5 rho_a u(t)^2 C_L A_ref with u(t) from Eq. (6). [N]"""
    balloon, site, wind, launch = case
    forms = analysis.closed_forms(*case)
    u = analysis.slip_speed(t, wind.speed, forms["Kx"])
    return 0.5 * site.density * u**2 * balloon.lift_coefficient * balloon.reference_area


# --- the scenario file holds the REFERENCE.md inputs --------------------------------


def test_case_u_yaml_holds_reference_inputs():
    balloon, site, wind, launch = _case_u_from_yaml()
    ref_balloon, ref_site, ref_wind, ref_launch = _case_u_from_dataclasses()
    assert balloon == ref_balloon
    assert launch == ref_launch
    assert wind.speed == pytest.approx(ref_wind.speed, rel=1e-12)
    assert site.pressure == pytest.approx(95000.0, rel=1e-12)
    assert site.temperature == pytest.approx(293.15, rel=1e-12)
    assert site.gravity == G
    # The package uses ICAO's R = 287.05287 instead of the paper's 287.05 (1e-5 relative).
    assert site.gas_constant == pytest.approx(R_PAPER, rel=2e-5)


# --- case U rows of REFERENCE.md ----------------------------------------------------


def test_case_u_half_time_is_7_47_s(forms):
    # Paper: "The computed HT is 7.47 seconds"; printed to 0.01 s, REFERENCE.md allows +-0.02 s.
    assert forms["half_time"] == pytest.approx(7.47, abs=0.02)


def test_case_u_half_time_distance_is_13_m(forms):
    # Paper: "the half-time distance is about 13 m"; printed to the metre -> +-0.5 m.
    assert forms["half_time_distance"] == pytest.approx(13.0, abs=0.5)


def test_case_u_net_aerostatic_lift_is_7668_n(forms):
    # Paper: "net aerostatic lift of 7,668 N"; +-5 N covers the paper's rounding of its inputs
    # (R 287.05 vs 287.05287, 108 degC) as REFERENCE.md states.
    assert forms["static_lift"] == pytest.approx(7668.0, abs=5.0)


def test_case_u_inert_weight_is_7845_n(forms):
    # Paper: "LBH inert weight is 7,845 N" = 800 kg x g; printed to the newton -> +-1 N.
    assert forms["inert_weight"] == pytest.approx(7845.0, abs=1.0)


def test_case_u_initial_aerodynamic_lift_is_1150_n(forms):
    # Paper: "initial aerodynamic lift with the 11-knot surface wind is 1,150 N"; +-5 N for the
    # rounding of rho_a and the wind speed (REFERENCE.md).
    assert forms["initial_aero_lift"] == pytest.approx(1150.0, abs=5.0)


def test_case_u_initial_total_lift_is_8818_n(forms):
    # Paper: "The initial total lift of 8,818 N"; the sum of two +-5 N figures -> +-5 N.
    assert forms["static_lift"] + forms["initial_aero_lift"] == pytest.approx(8818.0, abs=5.0)


def test_case_u_limiting_negative_excess_lift_is_177_n(forms):
    # Paper: "negative excess of lift occurring (maximum 177 N)": W - L_static once the
    # aerodynamic lift has gone; printed to the newton -> +-1 N.
    assert forms["inert_weight"] - forms["static_lift"] == pytest.approx(177.0, abs=1.0)


def test_case_u_min_safe_envelope_temperature_is_110_66_degc(forms):
    # Paper: "The minimum safe hot-air temperature is 110.66 degC"; printed to 0.01 K ->
    # REFERENCE.md allows +-0.02 K (R 287.05 vs 287.05287 moves it by under 1 mK).
    assert forms["min_safe_envelope_temperature"] - 273.15 == pytest.approx(110.66, abs=0.02)


def test_case_u_slip_speed_at_60_s_is_0_63_m_per_s(case_u, forms):
    # Paper: "60 seconds since the launch there is still some light slip-flow left (0.63 m/s)";
    # Eq. (6) from rest (u0 = w); printed to 0.01 m/s -> +-0.01 m/s.
    wind = case_u[2]
    assert analysis.slip_speed(60.0, wind.speed, forms["Kx"]) == pytest.approx(0.63, abs=0.01)


def test_case_u_excess_lift_reaches_zero_at_about_12_s(case_u, forms):
    # Paper: "excess of lift becomes zero at about 12 seconds since launch". Closed form: the
    # time when the Eq. (6) aerodynamic lift has fallen to W - L_static; "about" -> +-1 s.
    deficit = forms["inert_weight"] - forms["static_lift"]
    t_zero = brentq(lambda t: _aero_lift(t, case_u) - deficit, 0.0, 60.0, xtol=1e-10)
    assert t_zero == pytest.approx(12.0, abs=1.0)


def test_case_u_aero_lift_falls_below_200_n_at_about_10_s(case_u):
    # Paper (qualitative): "aerodynamic lift decreases rapidly from 1,150 N to less than 200 N
    # remaining after about 10 seconds". "About" read as +-1 s, like the 12-s row. (At exactly
    # 10 s, Eq. 6 gives about 210 N; it crosses 200 N near 10.4 s.)
    t_200 = brentq(lambda t: _aero_lift(t, case_u) - 200.0, 0.0, 60.0, xtol=1e-10)
    assert t_200 == pytest.approx(10.0, abs=1.0)


def test_case_u_launch_condition_met_with_negative_static_excess(forms):
    # Paper: "excess of aerostatic lift is thus negative", yet the balloon lifts off: Eq. (5)
    # holds only thanks to the aerodynamic lift.
    assert forms["static_acceleration"] < 0.0
    assert forms["launch_acceleration"] > 0.0
    assert forms["launch_condition_met"] is True


def test_case_u_launch_acceleration_is_eq5_in_density_form(case_u, forms):
    # Eq. (5) left side written with densities: g ((rho_a - rho_g) - rho_B) / rho_i + N w^2,
    # rho_i = M_i / V_B, M_i = m_g + C_vm rho_a V_B + m_B (Eq. 1), N from Eq. (4).
    balloon, site, wind, launch = case_u
    volume = balloon.envelope_volume
    rho_a = site.pressure / (site.gas_constant * site.temperature)
    rho_g = site.pressure / (site.gas_constant * launch.envelope_temperature)
    rho_b = balloon.inert_mass / volume
    mass = rho_g * volume + balloon.virtual_mass_coefficient * rho_a * volume + balloon.inert_mass
    rho_i = mass / volume
    n = rho_a * balloon.lift_coefficient * (math.pi * 18.0**2 / 4.0) / (2.0 * mass)
    expected = site.gravity * ((rho_a - rho_g) - rho_b) / rho_i + n * wind.speed**2
    assert forms["launch_acceleration"] == pytest.approx(expected, rel=1e-12)


def test_lift_to_drag_ratio_is_cl_over_cdx(forms):
    # Eq. (9): N / K_x = C_L / C_Dx.
    assert forms["N"] / forms["Kx"] == pytest.approx(0.25 / 0.7, rel=1e-12)


# --- Eqs. (6)-(8): horizontal motion ------------------------------------------------

W = 11.0 * KNOT  # wind [m/s]
KX = 0.02365  # lateral drag factor near case U [1/m]
TIMES = [0.5, 7.47, 20.0, 60.0]


def test_slip_speed_solves_eq2():
    # Eq. (2): du/dt = -K_x u^2, u(0) = u0 (central difference, step 1e-4 s).
    u0, h = 4.0, 1e-4
    assert analysis.slip_speed(0.0, u0, KX) == u0
    for t in TIMES:
        dudt = (analysis.slip_speed(t + h, u0, KX) - analysis.slip_speed(t - h, u0, KX)) / (2 * h)
        assert dudt == pytest.approx(-KX * analysis.slip_speed(t, u0, KX) ** 2, rel=1e-7)


@pytest.mark.parametrize("initial_slip", [W, 0.6 * W], ids=["from_rest", "moving"])
@pytest.mark.parametrize("t", TIMES)
def test_downwind_distance_is_integral_of_ground_speed(t, initial_slip):
    # Eq. (7) = x0 + integral_0^t (w - u) dt, integrated by quadrature.
    x0 = 3.0
    integral, _ = quad(analysis.ground_speed, 0.0, t, args=(W, initial_slip, KX), epsabs=1e-13, epsrel=1e-13)
    assert analysis.downwind_distance(t, W, initial_slip, KX, x0=x0) == pytest.approx(x0 + integral, rel=1e-10)


def test_half_time_is_one_over_w_kx():
    # Eq. (8): HT = 1 / (w K_x).
    assert analysis.half_time(W, KX) == pytest.approx(1.0 / (W * KX), rel=1e-14)


def test_half_time_distance_is_0_307_over_kx():
    # Eq. (8): x50 = (1 - ln 2) / K_x, about 0.307 / K_x as the paper prints.
    assert analysis.half_time_distance(KX) * KX == pytest.approx(0.307, abs=5e-4)


def test_distance_at_half_time_is_half_time_distance():
    # Eq. (8) from Eq. (7): x(HT) = x50 when released from rest (u0 = w).
    ht = analysis.half_time(W, KX)
    assert analysis.downwind_distance(ht, W, W, KX) == pytest.approx(analysis.half_time_distance(KX), rel=1e-12)


def test_slip_speed_at_half_time_is_half_the_wind():
    # Eq. (8): v_x = w / 2 at t = HT, i.e. u = w / 2.
    ht = analysis.half_time(W, KX)
    assert analysis.slip_speed(ht, W, KX) == pytest.approx(W / 2.0, rel=1e-14)
    assert analysis.ground_speed(ht, W, W, KX) == pytest.approx(W / 2.0, rel=1e-14)


def test_ten_half_times_reach_91_percent_of_wind():
    # Paper: "a free balloon will reach about 91 % of the wind speed after ten half-times"
    # (10/11 = 90.9 %, as the conclusions print).
    ht = analysis.half_time(W, KX)
    assert analysis.ground_speed(10.0 * ht, W, W, KX) / W == pytest.approx(10.0 / 11.0, rel=1e-12)


def test_horizontal_closed_forms_accept_arrays():
    t = np.array([[0.0, 1.0], [10.0, 60.0]])
    assert analysis.slip_speed(t, W, KX).shape == t.shape
    assert analysis.downwind_distance(t, W, W, KX).shape == t.shape


# --- Eqs. (9)-(10): vertical motion without drag ------------------------------------

A_STATIC = -0.0416  # static acceleration near case U [m/s^2]
LIFT_TO_DRAG = 0.25 / 0.7


@pytest.mark.parametrize("t", TIMES)
def test_no_drag_height_is_integral_of_no_drag_vertical_speed(t):
    # Eq. (10) = z0 + integral_0^t Eq. (9) dt, by quadrature; with z0, vz0 nonzero.
    z0, vz0 = 4.0, 0.5
    args = (vz0, A_STATIC, LIFT_TO_DRAG, W, KX)
    integral, _ = quad(analysis.no_drag_vertical_speed, 0.0, t, args=args, epsabs=1e-13, epsrel=1e-13)
    assert analysis.no_drag_height(t, z0, *args) == pytest.approx(z0 + integral, rel=1e-10, abs=1e-12)


@pytest.mark.parametrize("t", TIMES)
def test_no_drag_vertical_speed_solves_eq3_without_drag(t):
    # Eq. (3) with K_z = 0: dv_z/dt = a_static + N u^2, u from Eq. (6), N = (C_L/C_Dx) K_x.
    h = 1e-4
    speed = analysis.no_drag_vertical_speed
    dvdt = (speed(t + h, 0.0, A_STATIC, LIFT_TO_DRAG, W, KX) - speed(t - h, 0.0, A_STATIC, LIFT_TO_DRAG, W, KX)) / (2 * h)
    u = W / (1.0 + W * KX * t)
    assert dvdt == pytest.approx(A_STATIC + LIFT_TO_DRAG * KX * u**2, rel=1e-7)


def test_no_drag_motion_starts_from_initial_conditions():
    assert analysis.no_drag_vertical_speed(0.0, 0.5, A_STATIC, LIFT_TO_DRAG, W, KX) == pytest.approx(0.5, abs=1e-15)
    assert analysis.no_drag_height(0.0, 4.0, 0.5, A_STATIC, LIFT_TO_DRAG, W, KX) == pytest.approx(4.0, abs=1e-15)


# --- Eq. (11): minimum safe envelope temperature ------------------------------------


def test_static_lift_at_min_safe_temperature_equals_inert_weight():
    # Eq. (11) is Eq. (12) = m_B g solved for T_g.
    p, t_a, volume, mass = 95000.0, 293.15, 3000.0, 800.0
    t_min = analysis.min_safe_envelope_temperature(p, t_a, volume, mass, R_PAPER)
    assert analysis.static_lift(volume, p, t_a, t_min, G, R_PAPER) == pytest.approx(mass * G, rel=1e-9)


def test_min_safe_temperature_is_eq11_density_form():
    # Eq. (11), right-hand form: T_a rho_a / (rho_a - rho_B).
    p, t_a, volume, mass = 95000.0, 293.15, 3000.0, 800.0
    rho_a, rho_b = p / (R_PAPER * t_a), mass / volume
    expected = rho_a / (rho_a - rho_b) * t_a
    assert analysis.min_safe_envelope_temperature(p, t_a, volume, mass, R_PAPER) == pytest.approx(expected, rel=1e-12)


# "just_above_limit": 1e-9 above p V / (R T_a), so the test does not hang on an exact 0.0 in floating point.
@pytest.mark.parametrize("inert_mass", [4000.0, 95000.0 * 3000.0 / (R_PAPER * 293.15) * (1 + 1e-9)], ids=["too_heavy", "just_above_limit"])
def test_min_safe_temperature_is_inf_when_envelope_cannot_lift_mass(inert_mass):
    # p V <= m R T_a: even an infinitely hot (empty) envelope lifts at most rho_a V g.
    assert analysis.min_safe_envelope_temperature(95000.0, 293.15, 3000.0, inert_mass, R_PAPER) == math.inf


def test_min_safe_temperature_is_inf_for_array_elements_that_cannot_lift():
    # The module promises floats and numpy arrays; an infeasible element must be inf too,
    # not a negative "temperature" that any T_g would exceed.
    masses = np.array([800.0, 4000.0])
    result = analysis.min_safe_envelope_temperature(95000.0, 293.15, 3000.0, masses, R_PAPER)
    expected_first = 95000.0 * 293.15 * 3000.0 / (95000.0 * 3000.0 - 800.0 * R_PAPER * 293.15)
    assert result[0] == pytest.approx(expected_first, rel=1e-12)
    assert result[1] == math.inf


# --- Eqs. (12)-(13): static lift and its sensitivities ------------------------------


def test_static_lift_is_eq12():
    # Eq. (12) by hand: g V p / (R T_a) (1 - T_a / T_g).
    expected = G * 3000.0 * 95000.0 / (R_PAPER * 293.15) * (1.0 - 293.15 / 381.15)
    assert analysis.static_lift(3000.0, 95000.0, 293.15, 381.15, G, R_PAPER) == pytest.approx(expected, rel=1e-14)


def _lift(volume=3000.0, pressure=95000.0, ambient=T_AMBIENT, gas=T_GAS):
    return analysis.static_lift(volume, pressure, ambient, gas, G, R_PAPER)


_ARGUMENT = {"volume": 3000.0, "pressure": 95000.0, "ambient": T_AMBIENT, "gas": T_GAS}
_KEYS = {"volume": "volume", "pressure": "pressure", "ambient": "ambient_temperature", "gas": "envelope_temperature"}


@pytest.mark.parametrize("gas_temperature", [381.15, 393.15, 420.0])
@pytest.mark.parametrize("argument", list(_ARGUMENT))
def test_lift_sensitivity_matches_finite_difference_of_eq12(argument, gas_temperature):
    # Eq. (13) coefficient = d ln L / d ln x; central difference of Eq. (12), step 1e-5 relative.
    point = dict(_ARGUMENT, gas=gas_temperature)
    h = 1e-5
    up = _lift(**dict(point, **{argument: point[argument] * (1 + h)}))
    down = _lift(**dict(point, **{argument: point[argument] * (1 - h)}))
    finite_difference = (up - down) / (2 * h * _lift(**point))
    coefficient = analysis.lift_sensitivities(T_AMBIENT, gas_temperature)[_KEYS[argument]]
    assert coefficient == pytest.approx(finite_difference, rel=1e-6)


def test_five_percent_warmer_ambient_costs_15_to_20_percent_lift():
    # Paper: "+5 % of the ambient air (absolute) temperature will cause about 15-20 % decrease"
    # (linear Eq. 13 estimate at T_g 393.15 K, T_a 293.15 K).
    change = analysis.lift_sensitivities(T_AMBIENT, T_GAS)["ambient_temperature"] * 0.05
    assert -0.20 <= change <= -0.15


def test_five_percent_cooler_hot_air_costs_10_to_15_percent_lift():
    # Paper: "A 5 % decrease of the hot air temperature will cause about 10-15 % decrease"
    # (linear Eq. 13 estimate; the exact Eq. 12 ratio is 15.4 %, just outside the range).
    change = analysis.lift_sensitivities(T_AMBIENT, T_GAS)["envelope_temperature"] * -0.05
    assert -0.15 <= change <= -0.10


@pytest.mark.parametrize("argument", ["volume", "pressure"])
def test_ten_percent_less_volume_or_pressure_is_ten_percent_less_lift(argument):
    # Paper: 10 % volume (or pressure) decrease -> 10 % less lift; exact, Eq. (12) is linear in both.
    assert analysis.lift_sensitivities(T_AMBIENT, T_GAS)[_KEYS[argument]] == 1.0
    reduced = _lift(**{argument: _ARGUMENT[argument] * 0.9})
    assert reduced / _lift() == pytest.approx(0.9, rel=1e-14)


def test_four_second_burn_adds_about_1_8_percent_lift():
    # Paper: a 4-s burn "+2.4 degC ... (about 0.6 % at 393 K) and increase the net aerostatic
    # lift by about 1.8 % (see Eq. 13)": asserted in 1.7-1.9 %, both linear and exact.
    linear = analysis.lift_sensitivities(T_AMBIENT, T_GAS)["envelope_temperature"] * 2.4 / T_GAS
    exact = _lift(gas=T_GAS + 2.4) / _lift() - 1.0
    assert 0.017 <= linear <= 0.019
    assert 0.017 <= exact <= 0.019
