"""Tests of :func:`launchopt.simulate` against the paper, closed forms and an independent reference.

Expected values come from three places, never from launchopt itself:

- the seed paper's case U (``/work/shared/REFERENCE.md``, paper section 2, Figs. 2-4);
- the paper's closed forms, Eqs. (5)-(7), evaluated with coefficients from the reference;
- ``tests/reference_model.py``: Eqs. (1)-(4) written again in numpy from the paper and
  integrated with SciPy DOP853 at rtol = atol = 1e-12 (its own error is below 1e-9 in
  every state over 60 s, far below every tolerance used here).

cvodes in launchopt runs at the scenario's rtol = atol = 1e-9, so "integrator tolerance"
below means about 1e-6 after 60 s of accumulated global error (measured: 8.7e-7 m in x,
1.4e-7 m in z).
"""

from __future__ import annotations

import json
import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from scipy.optimize import brentq

import launchopt
from launchopt.params import AfterContact
from launchopt import analysis
from launchopt.trajectory import SimulationStatus

import reference_model as ref_model

CASE_U = Path(__file__).parents[1] / "problems" / "daidzic_case_u.yaml"

# cvodes (rtol = atol = 1e-9) against the 1e-12 reference on the common grid, every state:
# global error accumulates to about 10^2-10^3 times the local tolerance over the 60 s
# (measured 8.7e-7 m in x, 3e-8 m/s in u, 1.4e-7 m in z, 9e-9 m/s in vz). 1e-6 absolute
# plus 1e-8 relative (x grows to 246 m) bounds that with margin, and is still 100x below
# any physically visible difference (RK2 at 0.1 s is already 1.5e-4 m off in z).
CVODES_ATOL = 1e-6
CVODES_RTOL = 1e-8


# -- helpers --------------------------------------------------------------------------
def reference_inputs(scenario: launchopt.Scenario) -> dict[str, float]:
    """The scenario's inputs as the plain floats of reference_model.solve. [SI]"""
    b, site, wind, launch = scenario.balloon, scenario.site, scenario.wind, scenario.launch
    return dict(
        V=b.envelope_volume, m_B=b.inert_mass, D=b.envelope_diameter, C_L=b.lift_coefficient,
        C_Dx=b.drag_coefficient_lateral, C_Dz=b.drag_coefficient_vertical, C_vm=b.virtual_mass_coefficient,
        p_a=site.pressure, T_a=site.temperature, w=wind.speed, T_g=launch.envelope_temperature,
        z0=launch.height, vz0=launch.vertical_speed, vx0=launch.ground_speed, x0=launch.distance,
        g=site.gravity, R=site.gas_constant,
    )


def reference(scenario: launchopt.Scenario, t_eval=None) -> ref_model.ReferenceSolution:
    return ref_model.solve(**reference_inputs(scenario), t_end=scenario.simulation.duration, t_eval=t_eval)


def with_launch(scenario, **changes):
    """Launch changed; the simulation stops at the first ground contact, as the reference does."""
    stop = replace(scenario.ground, after_contact=AfterContact.STOP)
    return replace(scenario, launch=replace(scenario.launch, **changes), ground=stop)


def with_simulation(scenario, **changes):
    return replace(scenario, simulation=replace(scenario.simulation, **changes))


def first_crossing_below(t: np.ndarray, y: np.ndarray, level: float) -> float:
    """First time y falls below ``level``, linearly interpolated between samples. [s]"""
    k = int(np.nonzero(y < level)[0][0])
    assert k > 0, "already below the level at the first sample"
    return float(t[k - 1] + (t[k] - t[k - 1]) * (y[k - 1] - level) / (y[k - 1] - y[k]))


def states(trajectory) -> np.ndarray:
    return np.column_stack([trajectory.x, trajectory.u, trajectory.z, trajectory.vz])


# -- fixtures -------------------------------------------------------------------------
@pytest.fixture(scope="module")
def case_u():
    return launchopt.load_scenario(CASE_U)


@pytest.fixture(scope="module")
def cvodes_u(case_u):
    return launchopt.simulate(case_u, method="cvodes", step=0.1)


@pytest.fixture(scope="module")
def summary_u(cvodes_u):
    return cvodes_u.summary()


@pytest.fixture(scope="module")
def ref_u(case_u, cvodes_u):
    # the reference sampled on the package's grid (0, 0.1, ..., 60 s)
    return reference(case_u, t_eval=np.asarray(cvodes_u.t))


# -- case U: the paper's figures (REFERENCE.md) --------------------------------------------
def test_case_u_completes_in_the_air(cvodes_u):
    # released from z = 0: the ground event must not fire at t = 0, and the peak is 16 m,
    # so the 60 s end in the air (paper Fig. 3)
    assert cvodes_u.status is SimulationStatus.COMPLETED
    assert cvodes_u.ground_contact is None
    assert cvodes_u.t[-1] == pytest.approx(60.0, abs=1e-12)
    assert np.all(cvodes_u.z[1:] > 0.0)


def test_case_u_slip_speed_at_60_s(summary_u, ref_u):
    # paper: 0.63 m/s; +-0.01 m/s because the paper prints two decimals (REFERENCE.md)
    assert summary_u["final"]["slip_speed_m_s"] == pytest.approx(0.63, abs=0.01)
    # and the equations: cvodes against the reference to integrator tolerance
    assert summary_u["final"]["slip_speed_m_s"] == pytest.approx(ref_u.u[-1], abs=CVODES_ATOL)


def test_case_u_aerodynamic_lift_below_200_N_at_about_10_s(case_u, cvodes_u, ref_u):
    # Paper: "decreases rapidly from 1,150 N to less than 200 N ... after about 10 seconds".
    # The model gives about 210 N at exactly t = 10 s (reference: 210.3 N), so asserting
    # "< 200 N at 10 s" would fail on a rounding of the paper's prose; the figure it
    # describes is the crossing of 200 N, which is at 10.45 s. We assert that crossing
    # time within 10 +- 1 s ("about 10 seconds", read off Fig. 4).
    aero = cvodes_u.output("aero_lift")
    crossing = first_crossing_below(cvodes_u.t, aero, 200.0)
    assert crossing == pytest.approx(10.0, abs=1.0)

    # the same quantity from the reference: aero lift = 1/2 rho_a u^2 C_L A (Eq. 1)
    c = ref_u.coefficients
    reference_aero = 0.5 * c.rho_a * case_u.balloon.lift_coefficient * c.area * ref_u.u**2
    # relative 1e-7: u agrees to 3e-8 m/s on u >= 0.6 m/s, so u^2 to about 1e-7 relative
    np.testing.assert_allclose(aero, reference_aero, rtol=1e-7)
    exact = brentq(lambda t: 0.5 * c.rho_a * case_u.balloon.lift_coefficient * c.area * ref_u.at(t)[1] ** 2 - 200.0, 1.0, 30.0)
    # 1e-3 s: linear interpolation between 0.1-s samples of this convex curve errs by at
    # most h^2/8 |f''/f'| = 0.01/8 * 3 K_x u = 1.4e-4 s; the integration error adds ~1e-8 s
    assert crossing == pytest.approx(exact, abs=1e-3)


def test_case_u_excess_lift_zero_at_about_12_s(case_u, summary_u, ref_u):
    # paper: "excess of lift becomes zero at about 12 seconds"; +-1 s (REFERENCE.md) for
    # "about" and a figure read by eye. Measured: 11.57 s.
    assert summary_u["excess_lift_zero_time_s"] == pytest.approx(12.0, abs=1.0)
    # reference: static lift + aero lift - inert weight = 0 (Eqs. 1, 12)
    c = ref_u.coefficients
    q = 0.5 * c.rho_a * case_u.balloon.lift_coefficient * c.area
    exact = brentq(lambda t: c.static_lift + q * ref_u.at(t)[1] ** 2 - c.inert_weight, 1.0, 30.0)
    # 1e-3 s: same linear-interpolation bound as the 200-N crossing (1.4e-4 s)
    assert summary_u["excess_lift_zero_time_s"] == pytest.approx(exact, abs=1e-3)


def test_case_u_maximum_height(summary_u, ref_u):
    t_peak, z_peak, x_peak = ref_u.max_height()
    # Paper prints "about 15.3 m (50 ft)". We do NOT assert 15.3 m: the paper's own
    # equations (2)-(4) with its printed inputs, integrated to 1e-12, give 15.96 m, and
    # REFERENCE.md says to match the equations, not the printed number (the paper's RK2
    # step or an unprinted input is the likely cause; 0.66 m is 4 %, far beyond any
    # integration error here: RK2 at 0.2 s moves it by 0.5 mm).
    #
    # 1) the equations: the independent reference, to 1e-6 m. The summary takes the vertex
    #    of a parabola through the three samples at the peak; the cubic term of z over
    #    0.1 s and the cvodes error (1e-7 m) are both below 1e-6 m (measured 1e-7 m).
    assert summary_u["max_height_m"] == pytest.approx(z_peak, abs=1e-6)
    # 2) REFERENCE.md's note: an independent high-accuracy integration gives about 16.0 m;
    #    +-0.1 m since the note prints one decimal.
    assert summary_u["max_height_m"] == pytest.approx(16.0, abs=0.1)


def test_case_u_time_of_maximum_height(summary_u, ref_u):
    # paper: about 37 s; +-1 s (REFERENCE.md)
    assert summary_u["time_of_max_height_s"] == pytest.approx(37.0, abs=1.0)
    # reference (v_z = 0 located on the dense output): 1e-3 s, since the peak is flat and
    # its time follows from fitting a parabola to 0.1-s samples (measured 2e-5 s)
    assert summary_u["time_of_max_height_s"] == pytest.approx(ref_u.max_height()[0], abs=1e-3)


def test_case_u_distance_at_maximum_height(summary_u, ref_u):
    # paper: about 133 m; +-3 m (REFERENCE.md). Measured 133.48 m.
    assert summary_u["distance_at_max_height_m"] == pytest.approx(133.0, abs=3.0)
    # reference: 1e-2 m = ground speed (5 m/s) x the 1e-3 s allowed on the peak time
    assert summary_u["distance_at_max_height_m"] == pytest.approx(ref_u.max_height()[2], abs=1e-2)


def test_case_u_initial_climb_angle(case_u, summary_u, ref_u):
    # paper: "initially highest reaching about 17 angular degrees"; +-1 deg (REFERENCE.md)
    assert summary_u["initial_climb_angle_deg"] == pytest.approx(17.0, abs=1.0)
    assert summary_u["max_climb_angle_deg"] == pytest.approx(17.0, abs=1.0)
    # From rest both speeds start at 0, so the angle at t = 0+ is the ratio of the
    # accelerations: atan2(dv_z/dt, dv_x/dt) = atan2(Eq. 5 left side, K_x w^2).
    c = ref_u.coefficients
    w = case_u.wind.speed
    limit = math.degrees(math.atan2(ref_model.launch_acceleration(c, w), c.Kx * w * w))
    # 1e-9 deg: both are closed expressions in the same inputs (round-off only)
    assert summary_u["initial_climb_angle_deg"] == pytest.approx(limit, abs=1e-9)
    # the maximum over t > 0 of atan2(v_z, w - u) on the dense reference: the angle only
    # decreases, so its supremum is the t = 0+ limit; 1e-6 deg covers the first sample at
    # 1e-6 s (measured 4e-7 deg below the limit)
    t = np.linspace(1e-6, 60.0, 60001)
    y = ref_u.at(t)
    sup = np.degrees(np.arctan2(y[3], w - y[1])).max()
    assert summary_u["max_climb_angle_deg"] == pytest.approx(sup, abs=1e-6)


@pytest.mark.parametrize(
    ("key", "paper", "tolerance"),
    [
        # REFERENCE.md case U, closed-form rows, with its tolerances (printed precision)
        ("half_time_s", 7.47, 0.02),  # Eq. (8)
        ("half_time_distance_m", 13.0, 0.5),  # Eq. (8)
        ("static_lift_N", 7668.0, 5.0),  # Eq. (12)
        ("inert_weight_N", 7845.0, 1.0),
        ("initial_aero_lift_N", 1150.0, 5.0),
        ("min_safe_envelope_temperature_K", 110.66 + 273.15, 0.02),  # Eq. (11)
    ],
)
def test_case_u_summary_closed_form_figures(summary_u, key, paper, tolerance):
    assert summary_u[key] == pytest.approx(paper, abs=tolerance)


# -- cvodes against the independent reference --------------------------------------------
def test_cvodes_matches_reference_on_common_grid(cvodes_u, ref_u):
    np.testing.assert_array_equal(ref_u.t, cvodes_u.t)  # same grid by construction
    np.testing.assert_allclose(states(cvodes_u), ref_u.y, rtol=CVODES_RTOL, atol=CVODES_ATOL)


def test_cvodes_difference_is_integration_error(case_u, cvodes_u, ref_u):
    # If the 1e-7..1e-6 differences above were a modelling difference they would not move
    # with the tolerance; a 100x tighter cvodes must shrink them at least 10x
    # (measured 47x in x, 37x in z).
    tight = launchopt.simulate(with_simulation(case_u, rtol=1e-11, atol=1e-11), method="cvodes", step=0.1)
    loose_error = np.abs(states(cvodes_u) - ref_u.y).max(axis=0)
    tight_error = np.abs(states(tight) - ref_u.y).max(axis=0)
    assert np.all(tight_error < loose_error / 10.0)


# -- closed forms, Eqs. (6)-(7) -------------------------------------------------------------
def test_closed_form_slip_speed_and_distance(case_u, cvodes_u, ref_u):
    # Eqs. (6)-(7) are the exact solution of Eq. (2) for constant K_x and uniform wind, with
    # u0 = w from rest; K_x from the reference's Eq. (4)
    kx = ref_u.coefficients.Kx
    w = case_u.wind.speed
    t = np.asarray(cvodes_u.t)
    u_exact = analysis.slip_speed(t, w, kx)
    x_exact = analysis.downwind_distance(t, w, w, kx)
    # the closed forms against the 1e-12 reference: 1e-9 (measured 3e-12 m/s, 9e-11 m)
    np.testing.assert_allclose(u_exact, ref_u.u, rtol=0.0, atol=1e-9)
    np.testing.assert_allclose(x_exact, ref_u.x, rtol=0.0, atol=1e-9)
    # and the package's integrated u and x against them, to cvodes tolerance (see top)
    np.testing.assert_allclose(cvodes_u.u, u_exact, rtol=CVODES_RTOL, atol=CVODES_ATOL)
    np.testing.assert_allclose(cvodes_u.x, x_exact, rtol=CVODES_RTOL, atol=CVODES_ATOL)


# -- the paper's fixed-step methods -----------------------------------------------------------
@pytest.fixture(scope="module")
def fixed_step_runs(case_u):
    runs = {(m, h): launchopt.simulate(case_u, method=m, step=h) for m in ("rk2", "rk4", "euler") for h in (0.1, 0.2)}
    for (_, h), run in runs.items():
        assert run.step == pytest.approx(h, abs=1e-12) and run.status is SimulationStatus.COMPLETED
    return runs


# "Indistinguishable" on the paper's Fig. 3 (height 0-16 m over 60 s): 1 cm is 0.06 % of
# the axis, far below a printed line width. Measured max |z - z_cvodes| over 60 s:
# RK2 0.1 s: 1.5e-4 m, RK2 0.2 s: 6.1e-4 m, RK4 0.1 s: 1.3e-7 m, RK4 0.2 s: 9e-8 m, while
# Euler 0.1 s: 0.10 m and 0.2 s: 0.20 m, so the bound separates the classes 16x each way.
INDISTINGUISHABLE_Z = 1e-2  # [m]


@pytest.mark.parametrize(("method", "step"), [("rk2", 0.1), ("rk2", 0.2), ("rk4", 0.1), ("rk4", 0.2)])
def test_rk2_and_rk4_indistinguishable_from_cvodes(fixed_step_runs, cvodes_u, method, step):
    run = fixed_step_runs[(method, step)]
    z_cvodes = np.interp(run.t, cvodes_u.t, cvodes_u.z)  # 0.2 s grid is every other 0.1 s sample
    assert np.abs(run.z - z_cvodes).max() < INDISTINGUISHABLE_Z


def test_rk2_steps_indistinguishable_from_each_other(fixed_step_runs):
    fine, coarse = fixed_step_runs[("rk2", 0.1)], fixed_step_runs[("rk2", 0.2)]
    assert np.abs(fine.z[::2] - coarse.z).max() < INDISTINGUISHABLE_Z


@pytest.mark.parametrize("step", [0.1, 0.2])
def test_euler_visibly_worse_than_rk2(fixed_step_runs, ref_u, step):
    # paper: "the RK2 solver returns more accurate results than ... Euler's method".
    # Euler is first order and RK2 second: at 0.1-0.2 s the max-height errors differ by
    # ~ 1 / (C h), measured 620x at 0.1 s and 300x at 0.2 s; we ask for 10x.
    z_peak = ref_u.max_height()[1]
    euler_error = abs(fixed_step_runs[("euler", step)].summary()["max_height_m"] - z_peak)
    rk2_error = abs(fixed_step_runs[("rk2", step)].summary()["max_height_m"] - z_peak)
    assert euler_error >= 10.0 * rk2_error
    # and visible: Euler's height departs from the reference by more than the 1 cm bound
    euler = fixed_step_runs[("euler", step)]
    assert np.abs(euler.z - ref_u.at(euler.t)[2]).max() > INDISTINGUISHABLE_Z


@pytest.mark.parametrize(
    ("method", "steps", "order"),
    [
        # steps divide 20 s exactly, so simulate does not shorten them
        ("euler", (0.4, 0.2, 0.1), 1.0),
        ("rk2", (0.4, 0.2, 0.1), 2.0),
        # RK4 at larger steps so its error (4.6e-6 .. 2.7e-7 in x) stays far above the
        # reference's error (< 1e-10) and round-off
        ("rk4", (0.8, 0.4, 0.2), 4.0),
    ],
)
def test_observed_order_of_convergence(case_u, method, steps, order):
    # Error of the whole state (x, u, z, v_z) at t = 20 s, before any ground contact
    # (the peak is at 37 s), against the reference; order = log2(e(h) / e(h/2)).
    # +-0.3: the ratio of successive errors approaches 2^p as h -> 0; measured
    # Euler 1.01, 1.01; RK2 2.04, 2.02; RK4 4.13, 4.07.
    scenario = with_simulation(case_u, duration=20.0)
    exact = reference(scenario).at(20.0)
    errors = []
    for h in steps:
        run = launchopt.simulate(scenario, method=method, step=h)
        assert run.step == pytest.approx(h, abs=1e-12) and run.status is SimulationStatus.COMPLETED
        final = states(run)[-1]
        errors.append(np.linalg.norm(final - exact))
    observed = np.log(np.array(errors[:-1]) / np.array(errors[1:])) / np.log(2.0)
    np.testing.assert_allclose(observed, order, atol=0.3)


# -- ground contact ---------------------------------------------------------------------------
@pytest.fixture(scope="module")
def sinking(case_u):
    # released at 10 m with an envelope below the minimum safe temperature (Eq. 11:
    # 383.8 K): the aerodynamic lift decays and the balloon comes down at about 22 s
    return with_launch(case_u, height=10.0, envelope_temperature=375.0)


@pytest.mark.parametrize("method", ["cvodes", "rk4"])
def test_ground_contact_matches_scipy_event(sinking, method):
    run = launchopt.simulate(sinking, method=method, step=0.1)
    exact = reference(sinking)
    assert exact.contact is not None
    t_c, x_c, vz_c = exact.contact

    assert run.status is SimulationStatus.GROUND_CONTACT
    contact = run.ground_contact
    # Tolerances: the event is located to 1e-9 s on a step of the integrator itself, so the
    # error is that integrator's height error divided by the sink rate: cvodes 1e-7 m /
    # 1.43 m/s ~ 1e-7 s (measured 8.5e-8 s), RK4 at 0.1 s ~ 2e-9 s. 1e-6 s covers both.
    # Distance: the x error (<= 1e-6 m, as on the common grid) plus v_x dt: 5e-6 m
    # (measured 6.2e-7 m). Vertical speed: its error (1e-8 m/s) plus dv_z/dt dt: 1e-6 m/s.
    assert contact.time == pytest.approx(t_c, abs=1e-6)
    assert contact.distance == pytest.approx(x_c, abs=5e-6)
    assert contact.vertical_speed == pytest.approx(vz_c, abs=1e-6)
    assert contact.vertical_speed < 0.0

    # the trajectory stops at the contact, on the ground, and was in the air before it
    assert run.t[-1] == contact.time
    assert run.z[-1] == 0.0
    assert np.all(run.z[:-1] > 0.0)
    assert np.all(np.diff(run.t) > 0.0)

    summary = run.summary()
    assert summary["ground_contact"] == pytest.approx(
        {"time_s": t_c, "distance_m": x_c, "vertical_speed_m_s": vz_c}, abs=5e-6
    )
    assert summary["final"]["height_m"] == 0.0


# -- no lift-off ----------------------------------------------------------------------------
def launch_threshold_temperature(case_u) -> float:
    """Envelope temperature at which Eq. (5) holds with equality, from the reference. [K]"""
    inputs = reference_inputs(case_u)

    def acceleration(t_g):
        inputs_t = {k: inputs[k] for k in ("V", "m_B", "D", "C_L", "C_Dx", "C_Dz", "C_vm", "p_a", "T_a", "g", "R")}
        c = ref_model.coefficients(**inputs_t, T_g=t_g)
        return ref_model.launch_acceleration(c, inputs["w"] - inputs["vx0"])

    return brentq(acceleration, case_u.site.temperature + 1.0, 600.0, xtol=1e-10)


@pytest.mark.parametrize("envelope_temperature", [360.0, "threshold - 0.01 K"])
def test_no_liftoff_when_launch_condition_fails(case_u, envelope_temperature):
    # Eq. (5) computed by the reference: with the case-U wind the threshold is about 367.2 K
    # (static lift 6,695 N + aero lift 1,150 N = weight 7,845 N).
    t_g = launch_threshold_temperature(case_u) - 0.01 if isinstance(envelope_temperature, str) else envelope_temperature
    scenario = with_launch(case_u, height=0.0, vertical_speed=0.0, envelope_temperature=t_g)
    expected = reference(scenario)
    assert not expected.lifted_off  # Eq. (5) fails in the reference

    run = launchopt.simulate(scenario)
    summary = run.summary()
    assert run.status is SimulationStatus.NO_LIFTOFF
    assert summary["status"] == "no_liftoff"
    assert summary["launch_condition_met"] is False
    assert summary["lifted_off"] is False
    assert run.lifted_off is False
    assert run.ground_contact is None
    assert run.z.max() == 0.0 and run.x.max() == 0.0
    json.dumps(summary)  # still a valid summary


def test_liftoff_just_above_launch_threshold(case_u):
    # 0.01 K above the Eq. (5) threshold the balloon must leave the ground (it then comes
    # back down within a second, as its lift is mostly aerodynamic)
    t_g = launch_threshold_temperature(case_u) + 0.01
    scenario = with_launch(case_u, height=0.0, vertical_speed=0.0, envelope_temperature=t_g)
    assert reference(scenario).lifted_off
    run = launchopt.simulate(scenario)
    assert run.summary()["launch_condition_met"] is True
    assert run.lifted_off and run.status is not SimulationStatus.NO_LIFTOFF


def test_short_hop_after_ground_release_ends_at_ground_contact(case_u):
    # 0.1 K above the Eq. (5) threshold the balloon hops (reference: peak 2.4e-7 m) and,
    # its lift being mostly aerodynamic and decaying, touches down again at 0.0725 s,
    # inside the first 0.1-s output step. The simulation must stop there (terminal event,
    # as in the reference) and never report the balloon below the ground.
    t_g = launch_threshold_temperature(case_u) + 0.1
    scenario = with_launch(case_u, height=0.0, vertical_speed=0.0, envelope_temperature=t_g)
    expected = reference(scenario)
    assert expected.lifted_off and expected.contact is not None
    run = launchopt.simulate(scenario, method="cvodes", step=0.1)
    assert run.z.min() >= 0.0, f"balloon {-run.z.min():.1f} m below the ground at {run.t[np.argmin(run.z)]:.1f} s"
    assert run.status is SimulationStatus.GROUND_CONTACT
    # 1e-3 s: the hop is only 0.24 um high, so cvodes' atol of 1e-9 m is 0.4 % of it and
    # the contact time is far less well conditioned than in the 10-m drop above
    assert run.ground_contact.time == pytest.approx(expected.contact[0], abs=1e-3)


# -- summary contract ----------------------------------------------------------------------------
SUMMARY_KEYS = {
    "scenario", "method", "half_time_s", "half_time_distance_m", "static_lift_N", "inert_weight_N",
    "initial_aero_lift_N", "launch_condition_met", "min_safe_envelope_temperature_K", "max_height_m",
    "time_of_max_height_s", "distance_at_max_height_m", "max_climb_angle_deg", "excess_lift_zero_time_s",
    "ground_contact", "final",
}
FINAL_KEYS = {"time_s", "distance_m", "height_m", "slip_speed_m_s"}


def test_summary_has_contract_keys_and_is_json(case_u, summary_u):
    assert SUMMARY_KEYS <= summary_u.keys(), sorted(SUMMARY_KEYS - summary_u.keys())
    assert FINAL_KEYS <= summary_u["final"].keys(), sorted(FINAL_KEYS - summary_u["final"].keys())
    assert summary_u["scenario"] == case_u.name
    assert summary_u["method"] == "cvodes"
    assert summary_u["ground_contact"] is None
    # strict JSON (no NaN/inf) for case U, and it round-trips
    text = json.dumps(summary_u, allow_nan=False)
    assert json.loads(text) == summary_u


def test_summary_with_ground_contact_is_json(sinking):
    summary = launchopt.simulate(sinking).summary()
    assert SUMMARY_KEYS <= summary.keys()
    assert set(summary["ground_contact"]) >= {"time_s", "distance_m", "vertical_speed_m_s"}
    assert json.loads(json.dumps(summary, allow_nan=False)) == summary


def test_step_controls_equal_the_schedule_fraction():
    # The vectorised control grid is Burners.fraction step by step, bit for bit.
    from launchopt.params import Burn, Burners
    from launchopt.integrate import step_controls

    burners = Burners(count=2, schedule=(Burn(start=0.25, end=3.0, burners=1), Burn(start=3.0, end=7.3, burners=2)))
    t = 0.1 * np.arange(101)
    expected = [burners.fraction(t[k], t[k + 1]) for k in range(100)]
    assert list(step_controls(burners, t)) == expected
    assert not step_controls(Burners(), t).any()
