"""1-cosine gusts (``wind.gusts``): the model's dw/dt against an independent integration, every path, the NLP.

Expected values never come from launchopt:

- the slip form of Eqs. (1)-(4) written again here with the gust and its dw/dt
  in closed form, A/2 (1 - cos(2 pi (t - t0) / d)) and A pi / d sin(2 pi (t - t0) / d),
  integrated with SciPy DOP853 at rtol = atol = 1e-12 (as tests/reference_model.py,
  whose coefficients, written from the paper, are used);
- the same flight in the ground-speed form (x, v_x, z, v_z), where dw/dt never
  appears: dv_x/dt = K_x |w - v_x| (w - v_x);
- the least release temperature found by bisection on the clearance of cvodes
  re-simulations, for the NLP.

Measured (case U, a 3-m/s lull from 4 s to 16 s): cvodes within 1.3e-7 of the
DOP853 reference relative to each state's range, RK4 at 0.1 s within 1e-8; the
reference without the dw/dt term is 5-42 % off, so the 1 % of issue 16 tells
the two apart by a wide margin.
"""

from __future__ import annotations

import copy
import dataclasses
import math

import numpy as np
import pytest
import yaml
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

import launchopt
import reference_model as ref
from launchopt.errors import ScenarioError
from launchopt.model import build_model, model_options
from launchopt.scenario import scenario_from_dict
from launchopt.studies.batch import simulate_many
from launchopt.studies.results import flatten
from launchopt.wind import Gust, gust_range, time_varying_range
from launchopt.wind.gusts import gust_values

from conftest import CASE_U, ROOT

LULL = Gust(start=4.0, duration=12.0, amplitude=-3.0)
STATES = ("x", "u", "z", "vz")


def with_gusts(scenario, *gusts):
    return dataclasses.replace(scenario, wind=dataclasses.replace(scenario.wind, gusts=tuple(gusts)))


def gust(t, gusts):
    return sum(0.5 * g.amplitude * (1.0 - math.cos(2.0 * math.pi * (t - g.start) / g.duration))
               for g in gusts if g.start <= t <= g.start + g.duration)


def gust_rate(t, gusts):
    return sum(g.amplitude * math.pi / g.duration * math.sin(2.0 * math.pi * (t - g.start) / g.duration)
               for g in gusts if g.start <= t <= g.start + g.duration)


def reference_coefficients(scenario):
    b, site = scenario.balloon, scenario.site
    return ref.coefficients(b.envelope_volume, b.inert_mass, b.envelope_diameter, b.lift_coefficient, b.drag_coefficient_lateral,
                            b.drag_coefficient_vertical, b.virtual_mass_coefficient, site.pressure, site.temperature,
                            scenario.launch.envelope_temperature, site.gravity, site.gas_constant)


def slip_reference(scenario, gusts, t_eval, rate=True):
    """Eqs. (2)-(3) in the slip u = w(t) - v_x: du/dt = dw/dt - K_x |u| u (uniform wind)."""
    c, w0 = reference_coefficients(scenario), scenario.wind.speed

    def f(t, y):
        x, u, z, vz = y
        return [w0 + gust(t, gusts) - u, (gust_rate(t, gusts) if rate else 0.0) - c.Kx * abs(u) * u, vz,
                c.static_acceleration + c.N * u * u - c.Kz * abs(vz) * vz]

    sol = solve_ivp(f, (0.0, t_eval[-1]), [0.0, w0, 0.0, 0.0], method="DOP853", rtol=1e-12, atol=1e-12, t_eval=t_eval, max_step=0.05)
    assert sol.success
    return sol.y


def ground_speed_reference(scenario, gusts, t_eval):
    """The same flight in (x, v_x, z, v_z): no dw/dt anywhere; the slip is w(t) - v_x afterwards."""
    c, w0 = reference_coefficients(scenario), scenario.wind.speed

    def f(t, y):
        x, vx, z, vz = y
        slip = w0 + gust(t, gusts) - vx
        return [vx, c.Kx * abs(slip) * slip, vz, c.static_acceleration + c.N * slip * slip - c.Kz * abs(vz) * vz]

    sol = solve_ivp(f, (0.0, t_eval[-1]), [0.0, 0.0, 0.0, 0.0], method="DOP853", rtol=1e-12, atol=1e-12, t_eval=t_eval, max_step=0.05)
    x, vx, z, vz = sol.y
    return np.vstack([x, w0 + np.array([gust(t, gusts) for t in t_eval]) - vx, z, vz])


def relative_errors(trajectory, expected):
    """Each state's largest difference over its largest magnitude."""
    return {name: float(np.max(np.abs(trajectory.state(name) - expected[i])) / np.max(np.abs(expected[i]))) for i, name in enumerate(STATES)}


@pytest.fixture(scope="module")
def lull_u(case_u):
    return with_gusts(case_u, LULL)


def test_the_lull_in_case_u_agrees_with_an_independent_integration_with_dw_dt(lull_u):
    run = launchopt.simulate(lull_u, method="cvodes")
    assert run.status.value == "completed" and len(run.t) == 601
    expected = slip_reference(lull_u, (LULL,), run.t)
    errors = relative_errors(run, expected)
    assert max(errors.values()) < 0.01  # issue 16's requirement
    assert max(errors.values()) < 1e-6, errors  # measured 1.3e-7 (cvodes at 1e-9 over 60 s)
    # the ground-speed form never writes dw/dt: the same flight
    assert max(relative_errors(run, ground_speed_reference(lull_u, (LULL,), run.t)).values()) < 1e-6


def test_without_dw_dt_the_flight_is_far_off(lull_u):
    """The term matters: dropping it from the reference misses the model by far more than 1 %."""
    run = launchopt.simulate(lull_u, method="cvodes")
    errors = relative_errors(run, slip_reference(lull_u, (LULL,), run.t, rate=False))
    assert min(errors.values()) > 0.05, errors  # measured 5.5 % in x, 42 % in u


@pytest.mark.parametrize("method, tolerance", [("rk4", 1e-7), ("rk2", 2e-4), ("euler", 0.03)])
def test_every_fixed_step_method_flies_the_gust(lull_u, method, tolerance):
    """RK4 measured 1e-8, RK2 6e-5, Euler 1.4 % (its own first-order error at 0.1 s)."""
    run = launchopt.simulate(lull_u, method=method)
    assert max(relative_errors(run, slip_reference(lull_u, (LULL,), run.t)).values()) < tolerance


def test_the_model_has_a_clock_only_with_gusts(case_u, lull_u):
    steady, gusty = model_options(case_u), model_options(lull_u)
    assert steady == type(steady)(wind_profile=steady.wind_profile, thermal=steady.thermal)  # the options of before
    assert not steady.clock and build_model(steady).state_names == ("x", "u", "z", "vz", "Tg", "fuel_mass")
    model = build_model(gusty)
    assert model.state_names[-1] == "clock" and gusty.gusts == 1
    assert model.parameter_names[-3:] == ("wind_gust_0_start", "wind_gust_0_duration", "wind_gust_0_amplitude")
    run = launchopt.simulate(lull_u, method="rk4")
    assert run.state("clock") == pytest.approx(run.t, abs=1e-12)


def test_the_wind_output_is_the_profile_plus_the_gusts(lull_u):
    run = launchopt.simulate(lull_u, method="rk4")
    expected = lull_u.wind.speed + np.array([gust(t, (LULL,)) for t in run.t])
    assert run.output("wind_speed") == pytest.approx(expected, abs=1e-12)
    assert np.min(run.output("wind_speed")) == pytest.approx(lull_u.wind.speed - 3.0, abs=1e-9)  # the peak at 10 s is a sample


def test_one_built_model_serves_every_amplitude_and_start(case_u):
    """Starts, durations and amplitudes are entries of p: the same Function, other numbers."""
    first, second = with_gusts(case_u, LULL), with_gusts(case_u, Gust(20.0, 5.0, 4.0))
    model = build_model(model_options(first))
    assert build_model(model_options(second)) is model
    p = dict(zip(model.parameter_names, model.parameters(second)))
    assert (p["wind_gust_0_start"], p["wind_gust_0_duration"], p["wind_gust_0_amplitude"]) == (20.0, 5.0, 4.0)
    run = launchopt.simulate(second, method="cvodes")
    assert max(relative_errors(run, slip_reference(second, (Gust(20.0, 5.0, 4.0),), run.t)).values()) < 1e-6


def test_overlapping_gusts_add(case_u):
    gusts = (Gust(2.0, 10.0, 2.0), Gust(6.0, 4.0, -3.0))
    scenario = with_gusts(case_u, *gusts)
    run = launchopt.simulate(scenario, method="cvodes")
    assert max(relative_errors(run, slip_reference(scenario, gusts, run.t)).values()) < 1e-6
    t = np.linspace(0.0, 20.0, 20001)
    dense = np.array([gust(s, gusts) for s in t])
    least, greatest = gust_range(gusts)
    bound = 3.0 * (math.pi / 512) ** 2 / 4  # gust_range's sampling error for overlapping gusts (its docstring)
    assert least == pytest.approx(dense.min(), abs=bound) and greatest == pytest.approx(dense.max(), abs=bound)
    assert gust_values(gusts, t) == pytest.approx(dense, abs=1e-12)


def test_simulate_many_with_gusts_equals_simulate_rk4(case_u):
    gusty = with_gusts(case_u, LULL, Gust(30.0, 6.0, 2.0))
    speeds = [4.0, 5.0, 5.66, 7.0]
    for jit in (False, True):
        columns = simulate_many(gusty, {"wind.speed": speeds}, jit=jit)
        for i, speed in enumerate(speeds):
            one = flatten(launchopt.simulate(dataclasses.replace(gusty, wind=dataclasses.replace(gusty.wind, speed=speed)), method="rk4").summary())
            assert columns["status"][i] == one["status"]
            for key in ("max_height_m", "final_distance_m", "final_height_m", "final_slip_speed_m_s", "final_time_s"):
                assert columns[key][i] == pytest.approx(one[key], rel=1e-12, abs=1e-12), key
    assert set(columns["status"]) == {"ground_contact", "completed"}  # the light winds touch down: the contact search runs too


def test_gusts_are_bounded_with_the_wind(case_u):
    """|w| <= 60 m/s over the reachable heights holds for the profile plus the gusts' extremes."""
    data = yaml.safe_load(CASE_U.read_text())
    data["wind"]["gusts"] = [{"start": "0 s", "duration": "3 s", "amplitude": "55 m/s"}]
    with pytest.raises(ScenarioError, match=r"wind: expected a wind of at most 60 m/s .* got 60.7 m/s .*with its gusts"):
        scenario_from_dict(copy.deepcopy(data), source="gusty.yaml")
    data["wind"]["gusts"] = [{"start": "2 s", "duration": "6 s", "amplitude": "-3 kn"}]
    scenario = scenario_from_dict(data)
    knots = 3 * 1852.0 / 3600.0  # 3 kn [m/s]
    (read,) = scenario.wind.gusts
    assert (read.start, read.duration) == (2.0, 6.0) and read.amplitude == pytest.approx(-knots, rel=1e-15)
    (_, least), (_, greatest) = scenario.wind_extremes
    assert least == pytest.approx(scenario.wind.speed - knots) and greatest == scenario.wind.speed
    assert time_varying_range(scenario.wind) == pytest.approx((-knots, 0.0))


@pytest.mark.parametrize("gusts, path, words", [
    ([{"start": 0, "duration": 0, "amplitude": 1}], "wind.gusts[0].duration", "expected a value in (0, 3600] s, got 0 s"),
    ([{"start": -1, "duration": 2, "amplitude": 1}], "wind.gusts[0].start", "expected a value in [0, 3600] s"),
    ([{"start": 1, "duration": 2}], "wind.gusts[0].amplitude", "missing required key 'amplitude'"),
    ([{"start": 1, "duration": 2, "amplitude": 1, "peak": 3}], "wind.gusts[0].peak", "unknown key 'peak'"),
    ({"start": 1}, "wind.gusts", "expected a list such as"),
])
def test_bad_gusts_name_their_key(gusts, path, words):
    data = yaml.safe_load(CASE_U.read_text())
    data["wind"]["gusts"] = gusts
    with pytest.raises(ScenarioError) as caught:
        scenario_from_dict(data, source="gusty.yaml")
    assert f"gusty.yaml: {path}: " in str(caught.value) and words in str(caught.value)


def _least_temperature_by_bisection(scenario):
    """The release temperature at which the cvodes flight passes the powerline exactly at height + margin."""
    required = scenario.obstacles[0].height + scenario.optimize.clearance_margin

    def flight(temperature):
        launch = dataclasses.replace(scenario.launch, envelope_temperature=temperature)
        return launchopt.simulate(dataclasses.replace(scenario, launch=launch, optimize=None), method="cvodes", step=0.02)

    def clearance(temperature):  # a flight down before the powerline ends at z = 0 there: below, as it should
        run = flight(temperature)
        return float(np.interp(scenario.obstacles[0].distance, run.state("x"), run.state("z"))) - required

    least = brentq(clearance, 375.0, 395.0, xtol=1e-6)
    assert flight(least).status.value == "completed"  # aloft all the way: the powerline is what binds
    return least


@pytest.mark.parametrize("amplitude", [-2.0, 2.0])
def test_min_launch_temperature_with_a_gust_runs_verifies_and_is_the_least(amplitude):
    """The collocation NLP with the clock state: verified by re-simulation, and within 0.01 K of a bisection.

    Measured: 0.0016 K above the bisection for the lull, 0.0005 K below it for the gust
    (the NLP's collocation error against cvodes at 0.02 s, inside the verification's
    1-cm tolerance). A lull needs a hotter envelope than the steady wind, a gust a cooler one.
    """
    base = launchopt.load_scenario(ROOT / "problems" / "powerline_min_temperature.yaml")
    scenario = with_gusts(base, Gust(5.0, 10.0, amplitude))
    result = launchopt.optimize(scenario)
    summary = result.summary()
    assert summary["success"] and summary["status"] == "success", summary.get("message")
    assert summary["verification"]["clears"]
    found = summary["min_launch_temperature_K"]
    assert found == pytest.approx(_least_temperature_by_bisection(scenario), abs=0.01)
    steady = launchopt.optimize(base).summary()["min_launch_temperature_K"]
    assert (found > steady + 0.1) if amplitude < 0 else (found < steady - 0.1)
