"""Dryden turbulence (``wind.turbulence``): the series' statistics, the spline input, the flights.

Expected values never come from launchopt:

- the Dryden longitudinal spectrum of MIL-HDBK-1797 in closed form,
  Phi_u(omega) = sigma^2 (2 L / (pi V)) / (1 + (L omega / V)^2), and the
  autocorrelation of its forming filter, sigma^2 exp(-|t| V / L);
- ``scipy.interpolate.CubicSpline(..., bc_type="natural")`` for the input
  between knots;
- case U written again with that input and its derivative in the slip equation,
  integrated with SciPy DOP853 at rtol = atol = 1e-12.

Statistical tolerances are a few standard errors of the estimators for the
series' length (stated at each test); the seeds are fixed, so the tests are
deterministic.
"""

from __future__ import annotations

import copy
import dataclasses
import math

import numpy as np
import pytest
import yaml
from scipy.integrate import solve_ivp
from scipy.interpolate import CubicSpline
from scipy.signal import welch

import launchopt
import reference_model as ref
from launchopt.errors import ScenarioError
from launchopt.model import build_model, model_options
from launchopt.scenario import scenario_from_dict
from launchopt.studies.batch import simulate_many
from launchopt.studies.results import flatten
from launchopt.wind import Turbulence, time_varying_range
from launchopt.wind.turbulence import knot_step, spline_coefficients, spline_values, turbulence_series

from conftest import CASE_U

STATES = ("x", "u", "z", "vz")
TURBULENCE = Turbulence(intensity=1.0, length_scale=45.0, seed=7)


def with_turbulence(scenario, turbulence=TURBULENCE):
    return dataclasses.replace(scenario, wind=dataclasses.replace(scenario.wind, turbulence=turbulence))


def test_the_series_has_the_dryden_variance_and_autocorrelation():
    """sigma^2 and exp(-lag / tau), tau = L / V: 400,000 knots = 11,000 time constants.

    Standard errors: about sqrt(2 tau / T) = 1.3 % for the variance, 1 % for the
    correlations; the tolerances are 4 %.
    """
    turbulence, speed, step = Turbulence(intensity=2.0, length_scale=45.0, seed=1), 5.0, 0.25
    x = turbulence_series(turbulence, speed, 400_000, step)
    tau = 45.0 / 5.0
    assert x.var() == pytest.approx(4.0, rel=0.04)
    assert abs(x.mean()) < 4 * 2.0 * math.sqrt(2 * tau / (400_000 * step))
    for lag in (1, 12, 36, 72):  # 0.25 s .. 2 tau
        rho = np.corrcoef(x[:-lag], x[lag:])[0, 1]
        assert rho == pytest.approx(math.exp(-lag * step / tau), abs=0.04), lag


def test_the_series_has_the_dryden_spectrum():
    """Welch's one-sided PSD against 2 pi Phi_u(2 pi f) in bands below the knots' Nyquist frequency / 8.

    64 segments of 2^14 samples averaged, and a further average over each band
    (at least 8 bins): the estimator's scatter is well under 10 %; tolerance 15 %.
    The discrete samples' spectrum is the continuous one aliased, within 2 % below 0.25 Hz.
    """
    sigma, length, speed, step = 1.5, 60.0, 6.0, 0.25
    x = turbulence_series(Turbulence(intensity=sigma, length_scale=length, seed=11), speed, 2**20, step)
    f, psd = welch(x, fs=1.0 / step, nperseg=2**14)
    omega = 2 * np.pi * f
    dryden = 2 * np.pi * sigma**2 * (2 * length / (np.pi * speed)) / (1.0 + (length * omega / speed) ** 2)
    edges = np.geomspace(0.003, 0.25, 9)
    for low, high in zip(edges[:-1], edges[1:]):
        band = (f >= low) & (f < high)
        assert band.sum() >= 8
        assert psd[band].mean() == pytest.approx(dryden[band].mean(), rel=0.15), (low, high)


def test_the_same_seed_draws_the_same_gusts():
    a = turbulence_series(TURBULENCE, 5.0, 500, 0.3)
    assert np.array_equal(a, turbulence_series(Turbulence(intensity=1.0, length_scale=45.0, seed=7), 5.0, 500, 0.3))
    assert not np.allclose(a, turbulence_series(dataclasses.replace(TURBULENCE, seed=8), 5.0, 500, 0.3))
    assert np.array_equal(turbulence_series(TURBULENCE, 5.0, 200, 0.3), a[:200])  # a longer flight extends the same series


def test_the_input_is_the_natural_cubic_spline_through_the_knots():
    values = turbulence_series(TURBULENCE, 5.0, 41, 0.3)
    knots = 0.3 * np.arange(values.size)
    spline = CubicSpline(knots, values, bc_type="natural")
    t = np.linspace(0.0, knots[-1], 4001)
    assert spline_values(spline_coefficients(values), 0.3, t) == pytest.approx(spline(t), abs=1e-12)
    assert spline_values(spline_coefficients(values), 0.3, [knots[-1] + 5.0]) == pytest.approx([values[-1]], abs=1e-12)  # held


def test_dw_dt_in_the_model_is_the_splines_derivative_and_continuous(case_u):
    """The slip equation's dw/dt at release state, zero slip: the spline's derivative, no jump at the knots."""
    scenario = with_turbulence(case_u)
    options = model_options(scenario)
    model, p = build_model(options), build_model(options).parameters(scenario)
    values = turbulence_series(TURBULENCE, case_u.wind.speed, options.turbulence_knots, options.turbulence_step)
    derivative = CubicSpline(options.turbulence_step * np.arange(values.size), values, bc_type="natural").derivative()
    times = np.concatenate([np.linspace(0.0, 20.0, 2001), options.turbulence_step * np.arange(1, 60)])  # knots included
    state = np.zeros(model.n_states)
    state[model.state_index("Tg")] = 373.15
    rates = []
    for t in times:
        state[model.state_index("clock")] = t
        rates.append(float(model.rhs(state, 0.0, p)[model.state_index("u")]))
    assert rates == pytest.approx(derivative(times), abs=1e-12)
    assert rates[0] == pytest.approx(derivative(0.0), abs=1e-12)  # not halved at t = 0 (an fmax there would be)


def reference_flight(scenario, t_eval):
    """Case U with w(t) = w0 + spline(t): du/dt = spline'(t) - K_x |u| u, DOP853 at 1e-12."""
    options = model_options(scenario)
    values = turbulence_series(scenario.wind.turbulence, scenario.wind.speed, options.turbulence_knots, options.turbulence_step)
    spline = CubicSpline(options.turbulence_step * np.arange(values.size), values, bc_type="natural")
    rate = spline.derivative()
    b, site, w0 = scenario.balloon, scenario.site, scenario.wind.speed
    c = ref.coefficients(b.envelope_volume, b.inert_mass, b.envelope_diameter, b.lift_coefficient, b.drag_coefficient_lateral,
                         b.drag_coefficient_vertical, b.virtual_mass_coefficient, site.pressure, site.temperature,
                         scenario.launch.envelope_temperature, site.gravity, site.gas_constant)

    def f(t, y):
        x, u, z, vz = y
        return [w0 + spline(t) - u, rate(t) - c.Kx * abs(u) * u, vz, c.static_acceleration + c.N * u * u - c.Kz * abs(vz) * vz]

    sol = solve_ivp(f, (0.0, t_eval[-1]), [0.0, w0 + values[0], 0.0, 0.0], method="DOP853", rtol=1e-12, atol=1e-12,
                    t_eval=t_eval, max_step=options.turbulence_step)
    return sol.y


@pytest.mark.parametrize("method, step, tolerance", [("cvodes", 0.1, 5e-5), ("rk4", 0.1, 2e-3), ("rk4", 0.05, 1e-4)])
def test_a_turbulent_flight_agrees_with_an_independent_integration(case_u, method, step, tolerance):
    """Before the first touchdown (53 s). Largest differences measured over 50 s: cvodes 1e-5 m in x,
    6e-7 m/s in u; RK4 at 0.1 s 6e-4 m, 2.4e-5 m/s; at 0.05 s 3.5e-5 m (fourth order: 18x)."""
    scenario = with_turbulence(case_u)
    run = launchopt.simulate(scenario, method=method, step=step)
    keep = run.t <= 50.0 + 1e-9
    expected = reference_flight(scenario, run.t[keep])
    for i, name in enumerate(STATES):
        assert np.max(np.abs(run.state(name)[keep] - expected[i])) < tolerance, name
    assert np.ptp(run.output("wind_speed")[keep]) > 2.0  # the gusts are there (sigma 1 m/s)


def test_simulate_many_with_turbulence_equals_simulate_rk4(case_u):
    scenario = with_turbulence(case_u)
    coefficients = [0.2, 0.25, 0.3]
    columns = simulate_many(scenario, {"balloon.lift_coefficient": coefficients}, jit=False)
    for i, value in enumerate(coefficients):
        point = dataclasses.replace(scenario, balloon=dataclasses.replace(scenario.balloon, lift_coefficient=value))
        one = flatten(launchopt.simulate(point, method="rk4").summary())
        for key in ("max_height_m", "final_distance_m", "final_height_m", "ground_contact_time_s"):
            if one.get(key) is not None:
                assert columns[key][i] == pytest.approx(one[key], rel=1e-12, abs=1e-12), key


def test_the_knots_fall_on_the_integration_grid_and_cover_the_flight(case_u):
    scenario = with_turbulence(case_u)
    options = model_options(scenario)
    assert knot_step(TURBULENCE, 0.1) == pytest.approx(0.3) and options.turbulence_step == pytest.approx(0.3)
    assert options.turbulence_step * (options.turbulence_knots - 1) > scenario.simulation.duration
    assert knot_step(dataclasses.replace(TURBULENCE, step=0.5), 0.1) == 0.5
    assert build_model(options).state_names[-1] == "clock"


def test_turbulence_from_the_file_and_its_bounds():
    data = yaml.safe_load(CASE_U.read_text())
    data["wind"]["turbulence"] = {"model": "Dryden", "intensity": "2 kn", "length_scale": "150 ft", "seed": 3}
    scenario = scenario_from_dict(copy.deepcopy(data))
    turbulence = scenario.wind.turbulence
    assert (turbulence.model.value, turbulence.seed, turbulence.step) == ("dryden", 3, None)
    assert turbulence.intensity == pytest.approx(2 * 1852 / 3600) and turbulence.length_scale == pytest.approx(45.72)
    least, greatest = time_varying_range(scenario.wind, 60.0, 0.1)
    (_, low), (_, high) = scenario.wind_extremes
    assert low == pytest.approx(scenario.wind.speed + least) and high == pytest.approx(scenario.wind.speed + greatest)
    assert least < -1.0 and greatest > 1.0
    data["wind"]["speed"] = "50 m/s"
    data["wind"]["turbulence"]["intensity"] = "12 m/s"
    with pytest.raises(ScenarioError, match=r"wind: expected a wind of at most 60 m/s .*with its gusts"):
        scenario_from_dict(copy.deepcopy(data), source="gusty.yaml")
    for key, value, words in (("model", "von_karman", "expected one of dryden"), ("seed", 1.5, "expected a whole number"),
                              ("length_scale", "0.5 m", "expected a value in [1, 5000] m")):
        bad = copy.deepcopy(data)
        bad["wind"]["speed"] = "11 kn"
        bad["wind"]["turbulence"][key] = value
        with pytest.raises(ScenarioError) as caught:
            scenario_from_dict(bad, source="gusty.yaml")
        assert f"gusty.yaml: wind.turbulence.{key}: " in str(caught.value) and words in str(caught.value)
