"""The envelope heat balance, burners and fuel against the paper's thermal figures and closed forms.

Expected values come from the seed paper's thermal discussion after Fig. 7
(``/work/shared/REFERENCE.md``, "Thermal figures") and from closed-form solutions of the
open-envelope energy balance, never from launchopt itself:

    m_g c_p dT_g/dt = eta q P - U S (T_g - T_a) - eps sigma S (T_g^4 - T_a^4),  m_g = p V / (R T_g).

The thermal state does not depend on the height, the slip or the vertical speed (no
distortion here), so the balloon is released aloft (1,000 m, ground model kept with
``after_contact: continue``) and whatever it does in the air is irrelevant to T_g; the
site is held at SL ISA (101,325 Pa, 288.15 K) whatever the height, as in the paper.
"""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

import launchopt
from launchopt.model import OUTPUT_NAMES, STATE_NAMES, ModelOptions, build_model
from launchopt.params import Burn, Burners, Site, Thermal, ThermalModel

CASE_U = Path(__file__).parents[1] / "problems" / "daidzic_case_u.yaml"

SIGMA = 5.670374419e-8  # Stefan-Boltzmann constant, CODATA 2018 (exact in the 2019 SI) [W/(m^2 K^4)]
P_SL, T_SL = 101325.0, 288.15  # ISA sea level [Pa], [K]
T_120C = 393.15  # the paper's representative hot-air temperature, 120 degC [K]
VOLUME = 3000.0  # AX-9 envelope [m^3]
CP = 1005.0  # specific heat of the hot air (REFERENCE.md) [J/(kg K)]
BURNER_POWER = 3.0e6  # one burner [W]
HEATING_VALUE = 46.42e6  # propane net heating value (paper) [J/kg]
US_GALLON = 3.785411784e-3  # [m^3], exact by definition
LIQUID_PROPANE_DENSITY = 500.0  # paper [kg/m^3]


# -- helpers --------------------------------------------------------------------------
@pytest.fixture(scope="module")
def case_u():
    return launchopt.load_scenario(CASE_U)


@pytest.fixture(scope="module")
def open_model():
    return build_model(ModelOptions(thermal=ThermalModel.OPEN_ENVELOPE))


def sea_level(
    case_u,
    *,
    thermal: Thermal = Thermal(model=ThermalModel.OPEN_ENVELOPE),
    burners: Burners = Burners(),
    start_temperature: float = T_120C,
    duration: float = 4.0,
    step: float = 0.1,
    tolerance: float = 1e-9,
):
    """Case U's balloon at SL ISA, released aloft at rest in height, with this thermal model."""
    return replace(
        case_u,
        site=Site(pressure=P_SL, temperature=T_SL),
        thermal=thermal,
        burners=burners,
        launch=replace(case_u.launch, envelope_temperature=start_temperature, height=1000.0, vertical_speed=0.0),
        simulation=replace(case_u.simulation, duration=duration, step=step, rtol=tolerance, atol=tolerance),
    )


def state(model, **values) -> np.ndarray:
    x = np.zeros(model.n_states)
    x[model.state_index("z")] = 1000.0
    for name, value in values.items():
        x[model.state_index(name)] = value
    return x


def evaluate(model, scenario, x, q=0.0):
    """(outputs by name, dTg/dt) of the model at state x and burner fraction q."""
    p = model.parameters(scenario)
    y = dict(zip(OUTPUT_NAMES, np.asarray(model.outputs(x, q, p)).ravel()))
    xdot = np.asarray(model.rhs(x, q, p)).ravel()
    return y, float(xdot[STATE_NAMES.index("Tg")])


def scheduled_energy(burners: Burners, t: np.ndarray) -> np.ndarray:
    """Burner heat released into the air from 0 to each t, eta sum(n P overlap). [J]"""
    return np.array(
        [sum(b.burners * burners.power * burners.efficiency * max(0.0, min(b.end, tk) - b.start) for b in burners.schedule) for tk in t]
    )


# -- hot-air mass and heat content ------------------------------------------------------
def test_hot_air_mass_and_heat_content_at_120_degC(case_u, open_model):
    scenario = sea_level(case_u)
    y, _ = evaluate(open_model, scenario, state(open_model, Tg=T_120C))
    # closed form m_g = p V / (R T_g): only rounding between the two
    assert y["gas_mass"] == pytest.approx(P_SL * VOLUME / (scenario.site.gas_constant * T_120C), rel=1e-12)
    # paper: "about 2,695 kg"; +-5 kg covers the paper's rounding and its unstated R (the
    # model gives 2,693.5 kg with R = 287.053 J/(kg K))
    assert y["gas_mass"] == pytest.approx(2695.0, abs=5.0)
    # paper: "about 1.0697 GJ" (REFERENCE.md: about 1.07 GJ); m c_p T with c_p = 1005 gives
    # 1.0642 GJ, 0.5 % below the paper's 1.0697 (the paper's figure needs c_p about 1010 or
    # m about 2,707 kg); +-0.01 GJ is the two-digit REFERENCE.md figure's rounding
    heat_content = y["gas_mass"] * scenario.thermal.specific_heat * T_120C
    assert scenario.thermal.specific_heat == CP
    assert heat_content == pytest.approx(1.07e9, abs=0.01e9)


# -- burners and fuel ------------------------------------------------------------------
def test_propane_flow_of_one_3_mw_burner(case_u):
    duration = 10.0
    burners = Burners(count=2, power=BURNER_POWER, efficiency=1.0, schedule=(Burn(0.0, duration, 1),))
    trajectory = launchopt.simulate(sea_level(case_u, burners=burners, duration=duration))
    flow = trajectory.fuel_mass[-1] / duration
    # closed form P / H = 3 MW / 46.42 MJ/kg = 0.06463 kg/s; the fuel ODE is linear in t, so
    # the integrator reproduces it to its tolerance (1e-9)
    assert flow == pytest.approx(BURNER_POWER / HEATING_VALUE, rel=1e-8)
    # paper: "about 0.065 kg/s"; +-0.001 kg/s is the printed precision (two significant digits)
    assert flow == pytest.approx(0.065, abs=0.001)


def test_twin_burners_empty_an_85_percent_10_gallon_tank_in_124_s(case_u):
    duration = 10.0
    burners = Burners(count=2, power=BURNER_POWER, efficiency=1.0, schedule=(Burn(0.0, duration, 2),))
    trajectory = launchopt.simulate(sea_level(case_u, burners=burners, duration=duration))
    rate = trajectory.fuel_mass[-1] / duration  # 6 MW of propane [kg/s]
    tank = 0.85 * 10.0 * US_GALLON * LIQUID_PROPANE_DENSITY  # 16.09 kg
    # closed form: 124.47 s; paper "about 124 seconds"; +-2 s covers the paper's rounding of
    # 0.065 kg/s and of the tank mass
    assert tank / rate == pytest.approx(tank * HEATING_VALUE / (2 * BURNER_POWER), rel=1e-8)
    assert tank / rate == pytest.approx(124.0, abs=2.0)


# -- a 4-s single-burner burn, no loss -------------------------------------------------
@pytest.fixture(scope="module")
def four_second_burn(case_u):
    burners = Burners(count=2, power=BURNER_POWER, efficiency=1.0, schedule=(Burn(0.0, 4.0, 1),))
    thermal = Thermal(model=ThermalModel.OPEN_ENVELOPE, heat_loss_coefficient=0.0, emissivity=0.0)
    scenario = sea_level(case_u, thermal=thermal, burners=burners, duration=4.0, step=0.1, tolerance=1e-12)
    return scenario, launchopt.simulate(scenario, method="cvodes")


def test_four_second_burn_adds_12_MJ_and_4_4_degC(four_second_burn, open_model):
    scenario, trajectory = four_second_burn
    # 12 MJ: the heat input of one of two burners (q = 1/2) for 4 s; exact by construction
    assert trajectory.output("heat_input")[0] * 4.0 == pytest.approx(12.0e6, rel=1e-12)
    rise = trajectory.Tg[-1] - T_120C
    # paper: +4.4 degC "absent envelope cooling"; the open envelope gives +4.458 degC (the
    # paper's linear estimate Q t / (m c_p) is 4.43); +-0.1 is the printed precision
    assert rise == pytest.approx(4.4, abs=0.1)
    # paper: 1.1 degC per second of burn; +-0.05 is the printed precision (two digits).
    # Measured: 1.1145 mean over the burn, 1.108 at its start.
    assert rise / 4.0 == pytest.approx(1.1, abs=0.05)
    _, rate = evaluate(open_model, scenario, state(open_model, Tg=T_120C), q=0.5)
    assert rate == pytest.approx(1.1, abs=0.05)


def test_four_second_burn_follows_the_exact_exponential(four_second_burn):
    # Burner on, no loss: m_g c_p dT/dt = Q with m_g = p V / (R T) gives
    # (p V c_p / R) dT / T = Q dt, so T(t) = T0 exp(Q R t / (p V c_p)): exact, not linear.
    scenario, trajectory = four_second_burn
    q_heat = BURNER_POWER  # one burner, efficiency 1
    exact = T_120C * np.exp(q_heat * scenario.site.gas_constant * trajectory.t / (P_SL * VOLUME * CP))
    # cvodes at rtol = atol = 1e-12 on a scalar linear-in-log ODE: measured 6e-16 relative;
    # 1e-8 leaves room for the accumulated error of any reasonable tolerance
    np.testing.assert_allclose(trajectory.Tg, exact, rtol=1e-8, atol=0.0)
    # the thermal state does not depend on the flight: the balloon went wherever it went
    assert np.all(trajectory.z > 0.0)


# -- convective loss -------------------------------------------------------------------
def test_loss_at_10_W_per_m2K_and_100_K_is_1_4_MW_and_half_a_degree_per_second(case_u, open_model):
    thermal = Thermal(model=ThermalModel.OPEN_ENVELOPE, heat_loss_coefficient=10.0, envelope_area=1400.0)
    scenario = sea_level(case_u, thermal=thermal)
    y, rate = evaluate(open_model, scenario, state(open_model, Tg=T_SL + 100.0))
    # closed form U S dT = 10 * 1400 * 100 = 1.4 MW, exact
    assert y["heat_loss"] == pytest.approx(1.4e6, rel=1e-12)
    # paper: "about 0.5 degC/second"; measured -0.5106 (m_g = 2,728 kg at 388.15 K; the paper
    # likely divided by its 2,695 kg at 120 degC, -0.517); +-0.03 covers both readings
    assert rate == pytest.approx(-0.5, abs=0.03)
    assert rate == pytest.approx(-1.4e6 / (y["gas_mass"] * CP), rel=1e-12)


def test_burner_off_cooling_follows_the_closed_form(case_u):
    # Burner off, constant U: m_g c_p dT/dt = -U S (T - Ta), m_g = p V / (R T). Then
    #   (p V c_p / R) dT / (T (T - Ta)) = -U S dt,  and 1 / (T (T - Ta)) = (1/Ta) (1/(T - Ta) - 1/T),
    # so (p V c_p / (R Ta)) d ln((T - Ta) / T) = -U S dt, i.e.
    #   (T - Ta) / T = ((T0 - Ta) / T0) exp(-t / tau),  tau = p V c_p / (R Ta U S) = rho_a V c_p / (U S).
    U, S = 10.0, 1400.0
    thermal = Thermal(model=ThermalModel.OPEN_ENVELOPE, heat_loss_coefficient=U, envelope_area=S)
    scenario = sea_level(case_u, thermal=thermal, duration=120.0, step=1.0, tolerance=1e-12)
    trajectory = launchopt.simulate(scenario, method="cvodes")
    rho_a = P_SL / (scenario.site.gas_constant * T_SL)
    tau = rho_a * VOLUME * CP / (U * S)
    # tau is not printed in the paper; 264 s is its value rounded to the second
    assert tau == pytest.approx(264.0, abs=0.5)
    expected = (T_120C - T_SL) / T_120C * np.exp(-trajectory.t / tau)
    simulated = (trajectory.Tg - T_SL) / trajectory.Tg
    # cvodes at 1e-12 over 120 s: measured 6e-15 relative; 1e-7 leaves room for any tolerance
    np.testing.assert_allclose(simulated, expected, rtol=1e-7, atol=0.0)
    assert trajectory.ground_contact is None  # stayed aloft (irrelevant to T_g, but checked)


# -- envelope area and radiation ---------------------------------------------------------
def test_natural_shape_area(open_model, case_u):
    # paper (Morris 1975): a 3,000 m^3 natural-shape envelope has about 1,400 m^2 wetted area;
    # the package calibrates its coefficient on exactly this figure, so 1e-9 is rounding
    assert Thermal().area(3000.0) == pytest.approx(1400.0, rel=1e-9)
    # a shape held fixed scales its area as V^(2/3)
    for volume in (1000.0, 2500.0, 6000.0, 24000.0):
        assert Thermal().area(volume) == pytest.approx(1400.0 * (volume / 3000.0) ** (2.0 / 3.0), rel=1e-12)
    assert Thermal().area(24000.0) == pytest.approx(4.0 * 1400.0, rel=1e-12)  # 8^(2/3) = 4
    # an explicit area wins, and the model's parameter vector carries it
    assert Thermal(envelope_area=1234.0).area(3000.0) == 1234.0
    p = open_model.parameters(sea_level(case_u))
    assert p[open_model.parameter_index("envelope_area")] == pytest.approx(1400.0, rel=1e-9)


def test_radiation_loss_is_eps_sigma_S_dT4(case_u, open_model):
    emissivity, S = 0.8, 1400.0
    thermal = Thermal(model=ThermalModel.OPEN_ENVELOPE, heat_loss_coefficient=0.0, emissivity=emissivity, envelope_area=S)
    scenario = sea_level(case_u, thermal=thermal)
    for tg in (T_SL, 350.0, T_120C):
        y, rate = evaluate(open_model, scenario, state(open_model, Tg=tg))
        expected = emissivity * SIGMA * S * (tg**4 - T_SL**4)
        assert y["heat_loss"] == pytest.approx(expected, rel=1e-12, abs=1e-9)
        assert rate == pytest.approx(-expected / (y["gas_mass"] * CP), rel=1e-12, abs=1e-15)
    # Jackson & Dichtl (1977), quoted by the paper: radiation alone cools about 0.21 degC/s
    # (measured in still air: 0.11). At 120 degC, SL ISA, S = 1,400 m^2 and eps = 1 the model
    # cools 0.4985 degC/s (1.349 MW over m_g c_p = 2.707 MJ/K), so their 0.21 degC/s corresponds
    # to an effective emissivity of 0.21 / 0.4985 = 0.42 (and the measured 0.11 to 0.22).
    # Not asserted as a figure: the emissivity is a fit, not a published property.
    black = replace(scenario, thermal=replace(thermal, emissivity=1.0))
    _, black_rate = evaluate(open_model, black, state(open_model, Tg=T_120C))
    assert 0.0 < 0.21 / -black_rate < 1.0  # a physical emissivity reproduces their figure


# -- the frozen model (the paper's case U) is untouched by burners ------------------------
CASE_U_SCHEDULE = Burners(count=2, power=BURNER_POWER, schedule=(Burn(0.0, 10.0, 2), Burn(20.0, 30.0, 1)))


@pytest.mark.parametrize("method", ["cvodes", "rk4"])
def test_frozen_case_u_is_unchanged_by_burners_except_fuel(case_u, method):
    assert case_u.thermal.model is ThermalModel.FROZEN  # the default
    without = launchopt.simulate(case_u, method=method)
    with_burners = launchopt.simulate(replace(case_u, burners=CASE_U_SCHEDULE), method=method)
    # The fuel state does not feed back, so the motion is identical: bit for bit with rk4
    # (same arithmetic); with cvodes up to its global error, because the schedule makes cvodes
    # restart at every burn switch and so take other steps (measured 2.0e-7 m in x, 2.6e-7 m
    # in z; 1e-6 m is the cvodes tolerance of tests/test_simulate.py, 8.7e-7 m measured there).
    tolerance = 0.0 if method == "rk4" else 1e-6
    np.testing.assert_allclose(with_burners.x, without.x, rtol=0.0, atol=tolerance)
    np.testing.assert_allclose(with_burners.z, without.z, rtol=0.0, atol=tolerance)
    np.testing.assert_allclose(with_burners.u, without.u, rtol=0.0, atol=tolerance)
    assert np.all(with_burners.Tg == case_u.launch.envelope_temperature)
    # 2 x 3 MW for 10 s plus 3 MW for 10 s, over 46.42 MJ/kg: 1.9388 kg (exact, linear in t)
    assert with_burners.fuel_mass[-1] == pytest.approx(9.0e7 / HEATING_VALUE, rel=1e-8)
    summary = with_burners.summary()
    # the case-U figures of tests/test_simulate.py: Eq. (8) half-time 7.47 s +-0.02 (printed
    # precision), peak 15.96 m (reference DOP853 solution, +-0.01 m for rk4's 0.1-s step)
    assert summary["half_time_s"] == pytest.approx(7.47, abs=0.02)
    assert summary["max_height_m"] == pytest.approx(15.96, abs=0.01)
    assert summary["max_height_m"] == pytest.approx(without.summary()["max_height_m"], abs=max(tolerance, 1e-12))


# -- sanity with a schedule -------------------------------------------------------------
SCHEDULE = Burners(count=2, power=BURNER_POWER, schedule=(Burn(0.0, 4.0, 1), Burn(10.0, 14.0, 2), Burn(20.0, 30.0, 1)))


@pytest.mark.parametrize("method", ["cvodes", "rk4"])
def test_fuel_grows_and_the_burner_bounds_the_temperature(case_u, method):
    thermal = Thermal(model=ThermalModel.OPEN_ENVELOPE, heat_loss_coefficient=10.0, emissivity=0.3)
    scenario = sea_level(case_u, thermal=thermal, burners=SCHEDULE, duration=40.0, step=0.1)
    trajectory = launchopt.simulate(scenario, method=method)
    energy = scheduled_energy(SCHEDULE, trajectory.t)
    assert np.all(np.diff(trajectory.fuel_mass) >= 0.0)
    # every burn starts and ends on the 0.1-s grid: the fuel is exact (the ODE is linear in t)
    np.testing.assert_allclose(trajectory.fuel_mass, energy / HEATING_VALUE, rtol=1e-8, atol=1e-12)
    # the loss only ever removes heat (T_g >= T_a): the lossless exponential with the same
    # energy, T0 exp(R E(t) / (p V c_p)), is an upper bound; rounding allowance 1e-12
    bound = T_120C * np.exp(scenario.site.gas_constant * energy / (P_SL * VOLUME * CP))
    assert np.all(trajectory.Tg <= bound * (1.0 + 1e-12))
    assert np.all(trajectory.Tg >= T_SL)
    assert trajectory.Tg[-1] < bound[-1] - 1.0  # and the loss is visible: 40 s at U = 10


def test_summary_reports_fuel_and_envelope_temperature(case_u):
    thermal = Thermal(model=ThermalModel.OPEN_ENVELOPE, heat_loss_coefficient=10.0)
    scenario = sea_level(case_u, thermal=thermal, burners=SCHEDULE, duration=40.0, step=0.1)
    trajectory = launchopt.simulate(scenario, method="rk4")  # any method: the summary only reads the arrays
    summary = trajectory.summary()
    assert summary["fuel_kg"] == trajectory.fuel_mass[-1]
    assert summary["max_envelope_temperature_K"] == np.max(trajectory.Tg)
    assert summary["final"]["envelope_temperature_K"] == trajectory.Tg[-1]
    assert summary["final"]["fuel_kg"] == trajectory.fuel_mass[-1]
    # the schedule heats then lets it cool: the maximum is inside the horizon, not at its end
    assert summary["max_envelope_temperature_K"] > summary["final"]["envelope_temperature_K"]
    assert math.isfinite(summary["fuel_kg"]) and summary["fuel_kg"] > 0.0
