"""The integration layer: one entry per method, cvodes restarted at control changes, the batch event
locator and the batch summary (a launch is a batch of one), and the layer's imports."""

from __future__ import annotations

import ast
import dataclasses
from pathlib import Path

import numpy as np
import pytest

import launchopt
from launchopt.errors import ParameterError
from launchopt.integrate import (METHODS, RK4, FixedStep, Tableau, flight, flight_summary, integrate, integrator,
                                 locate_contacts, rk_step, step_function)
from launchopt.model import build_model, model_options
from launchopt.params import AfterContact, Burn, Method, ThermalModel

LAYER = Path(__file__).resolve().parents[1] / "launchopt" / "integrate"
#: Heun's method (explicit trapezoid): a second-order tableau no entry uses.
HEUN = Tableau(A=((), (1.0,)), b=(0.5, 0.5), c=(0.0, 1.0))


def test_every_method_is_one_entry_and_an_unknown_one_lists_them():
    assert set(METHODS) == set(Method)
    assert integrator("rk4") is METHODS[Method.RK4] and integrator(Method.CVODES).adaptive
    with pytest.raises(ParameterError, match="cvodes, rk4, rk2, euler"):
        integrator("dopri5")


def test_a_new_tableau_is_a_working_method(case_u):
    # What one new entry of METHODS would run: Heun's tableau, integrated by the same builder, is second
    # order (halving the step quarters the error, against a 1 ms RK4 flight) and close to RK4 at 0.1 s.
    model = build_model(model_options(case_u))
    p, x0 = model.parameters(case_u), model.scenario_initial_state(case_u)

    def final(entry, h):
        n = int(round(30.0 / h))
        return np.asarray(entry.grid(model, "probe", n)(x0, np.zeros((1, n)), p, h))[:, -1]

    reference = final(FixedStep(RK4), 0.001)
    errors = [np.max(np.abs(final(FixedStep(HEUN), h) - reference)) for h in (0.2, 0.1, 0.05)]
    assert errors[0] / errors[1] == pytest.approx(4.0, rel=0.15) and errors[1] / errors[2] == pytest.approx(4.0, rel=0.15)
    assert errors[1] < 1e-3  # [m, m/s, K]: 0.1 s of a second-order method over 30 s


def test_rk_step_is_the_classical_rk4():
    def rhs(x, u, p):
        return np.array([x[1], -p * x[0] + u])

    x, h = np.array([1.0, 0.5]), 0.3
    k1 = rhs(x, 0.2, 2.0)
    k2 = rhs(x + 0.5 * h * k1, 0.2, 2.0)
    k3 = rhs(x + 0.5 * h * k2, 0.2, 2.0)
    k4 = rhs(x + h * k3, 0.2, 2.0)
    np.testing.assert_allclose(rk_step(rhs, RK4, x, 0.2, 2.0, h), x + h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4), rtol=1e-14, atol=1e-15)  # rounding of the order of sums


@pytest.fixture(scope="module")
def burning(case_u):
    """Case U with an open envelope and two burns: the control jumps four times within the flight."""
    return dataclasses.replace(
        case_u, thermal=dataclasses.replace(case_u.thermal, model=ThermalModel.OPEN_ENVELOPE),
        burners=dataclasses.replace(case_u.burners, count=2, schedule=(Burn(2.05, 5.0, 2), Burn(12.0, 14.33, 1))))


def test_cvodes_restarts_at_every_control_change(burning):
    # A flight over piecewise-constant controls against RK4 at 1 ms (100 RK4 steps a 0.1-s step,
    # each holding its step's control exactly): cvodes at 1e-10 agrees to 1e-6 in every state.
    model = build_model(model_options(burning))
    p, x0 = model.parameters(burning), model.scenario_initial_state(burning)
    t = 0.1 * np.arange(301)
    controls = launchopt.integrate.step_controls(burning.burners, t)[None, :]
    assert np.count_nonzero(np.diff(controls[0])) >= 4  # jumps, two of them inside a step (2.05 s, 14.33 s)
    states, passed = flight(model.options, Method.CVODES, x0, controls, p, 0.1, rtol=1e-10, atol=1e-10)
    fine = integrate(model.options, Method.RK4, x0, np.repeat(controls, 100, axis=1), p, 0.001)[99::100]
    assert passed and states.shape == (301, model.n_states)
    np.testing.assert_allclose(states[1:], fine, rtol=0, atol=1e-6)


def test_free_flight_restarts_at_control_changes(burning):
    # ocp.flight.free_flight (the verification's flight past a contact, the guesses) is the same layer.
    from launchopt.ocp.flight import free_flight

    model = build_model(model_options(burning))
    p, x0 = model.parameters(burning), model.scenario_initial_state(burning)
    t = 0.1 * np.arange(301)
    controls = launchopt.integrate.step_controls(burning.burners, t)[None, :]
    times, states = free_flight(model.options, p, x0, 30.0, 0.1, controls=controls)
    expected, _ = flight(model.options, Method.CVODES, x0, controls, p, 0.1, rtol=1e-10, atol=1e-10)
    np.testing.assert_array_equal(states, expected)
    np.testing.assert_allclose(times, t, rtol=1e-15)


@pytest.fixture(scope="module")
def sinking(case_u):
    """Three heavier case-U balloons that lift off and touch down again, stopping there."""
    stop = dataclasses.replace(case_u, ground=dataclasses.replace(case_u.ground, after_contact=AfterContact.STOP))
    return [dataclasses.replace(stop, balloon=dataclasses.replace(stop.balloon, inert_mass=m)) for m in (820.0, 840.0, 860.0)]


def test_contacts_of_a_batch_equal_each_located_alone(sinking):
    model = build_model(model_options(sinking[0]))
    step = step_function(model.options, Method.RK4)
    iz = model.state_index("z")
    before, p = [], []
    for scenario in sinking:
        pv, x0 = model.parameters(scenario), model.scenario_initial_state(scenario)
        states, _ = flight(model.options, Method.RK4, x0, np.zeros((1, 600)), pv, 0.1)
        k = int(np.nonzero((states[1:, iz] <= 0.0) & (states[:-1, iz] > 0.0))[0][0])
        before.append(states[k])
        p.append(pv)
    before, p = np.array(before), np.array(p)
    tau, located = locate_contacts(step, before, np.zeros((3, 1)), p, 0.1, iz)
    assert np.all((tau > 0.0) & (tau <= 0.1)) and np.all(located[:, iz] == 0.0)
    for j in range(3):
        one_tau, one = locate_contacts(step, before[j : j + 1], np.zeros((1, 1)), p[j : j + 1], 0.1, iz)
        assert one_tau[0] == tau[j]
        np.testing.assert_array_equal(one[0], located[j])


def test_summary_of_a_batch_equals_each_trajectorys(sinking, case_u):
    # Flights of different lengths (three stopped at their touchdowns, one complete) in one batch, the
    # shorter ones padded: each row is its own Trajectory.summary.
    runs = [launchopt.simulate(s, method="rk4") for s in sinking] + [launchopt.simulate(case_u, method="rk4")]
    samples = max(len(r.t) for r in runs)
    n_states = runs[0].states.shape[1]
    times, states = np.zeros((len(runs), samples)), np.full((len(runs), n_states, samples), 1e9)  # padding far off
    for j, r in enumerate(runs):
        times[j, : len(r.t)], states[j, :, : len(r.t)] = r.t, r.states.T
    last = np.array([len(r.t) - 1 for r in runs])
    limits = np.array([r.scenario.thermal.never_exceed_temperature for r in runs])
    batch = flight_summary(times, states, runs[0].state_names, limits, last)
    for j, r in enumerate(runs):
        summary = r.summary()
        for name in ("max_height_m", "time_of_max_height_s", "distance_at_max_height_m", "max_ground_penetration_m",
                     "fuel_kg", "max_envelope_temperature_K", "never_exceed_exceeded"):
            assert batch[name][j] == summary[name], (j, name)
        assert batch["final_time_s"][j] == summary["final"]["time_s"] and batch["final_height_m"][j] == summary["final"]["height_m"]
        t_peak = summary["time_of_max_height_s"]
        assert summary["distance_at_max_height_m"] == float(np.interp(t_peak, r.t, r.x))  # numpy.interp's arithmetic


def _imports(path: Path) -> set[str]:
    names = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom) and node.level:
            names.add("." * node.level + (node.module or ""))
        elif isinstance(node, ast.ImportFrom) and node.module and node.module.startswith("launchopt"):
            names.add(node.module)
    return names


def test_the_layer_imports_only_the_model_and_below():
    allowed = {"..compiled", "..model", "..params", "..errors"}
    for path in sorted(LAYER.glob("*.py")):
        outside = {name for name in _imports(path) if name.startswith("..") or name.startswith("launchopt")}
        assert outside <= allowed, (path.name, outside - allowed)
