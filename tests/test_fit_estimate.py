"""The estimation NLP on synthetic logs: exact recovery, interval coverage, identifiability.

Synthetic data come from the fit's own single shooting (same RK4 and smoothing as the NLP), so a
noise-free log has an exact zero-residual solution, or from launchopt.simulate (cvodes, exact
|v| v) to show the transcription does not bias the estimate. Case U of the paper (AX-9, 11 kn),
1-Hz samples from 1 to 45 s after release.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

import launchopt
from launchopt.errors import ParameterError
from launchopt.fit import Channel, FitSettings, Measurements, ShootingSettings, fit_measurements, fit_problem_for
from launchopt.fit.problem import FitProblem

ROOT = Path(__file__).resolve().parents[1]
TIMES = np.arange(1.0, 45.01, 1.0)
FREE = "lift_coefficient,drag_coefficient_lateral,drag_coefficient_vertical"
TRUE = {"lift_coefficient": 0.32, "drag_coefficient_lateral": 0.85, "drag_coefficient_vertical": 0.6}
NO_VERIFY = FitSettings(verify=False)


def _blank(times=TIMES) -> Measurements:
    return Measurements(time=times, distance=np.zeros(times.size), height=np.zeros(times.size))


@pytest.fixture(scope="module")
def problem(case_u) -> FitProblem:
    return fit_problem_for(case_u, _blank(), FREE)


@pytest.fixture(scope="module")
def truth(case_u, problem):
    states, _, _ = problem.shoot(case_u, TRUE)
    return states[problem.sample_nodes, 0], states[problem.sample_nodes, 2]


def _noisy(truth, seed, sigma_distance=1.5, sigma_height=1.0) -> Measurements:
    rng = np.random.default_rng(seed)
    x, z = truth
    return Measurements(time=TIMES, distance=x + sigma_distance * rng.standard_normal(x.size), height=z + sigma_height * rng.standard_normal(z.size))


def test_noise_free_recovery_is_exact(case_u, problem, truth):
    result = fit_measurements(case_u, Measurements(time=TIMES, distance=truth[0], height=truth[1]), FREE, problem=problem)
    assert result.success and result.status == "Solve_Succeeded"
    for name, value in TRUE.items():
        assert result.values[name] == pytest.approx(value, rel=1e-8)
    assert result.continuity_error < 1e-9
    assert max(result.residual_rms.values()) < 1e-9


def test_noise_free_cvodes_log_recovered_to_transcription_accuracy(case_u):
    """Data from launchopt.simulate (cvodes, exact |v| v): RK4 0.2 s + smooth |v| v (eps 0.01 m/s) biases by < 0.1 %."""
    scenario = dataclasses.replace(case_u, balloon=dataclasses.replace(case_u.balloon, **TRUE))
    trajectory = launchopt.simulate(scenario)
    data = Measurements(time=TIMES, distance=np.interp(TIMES, trajectory.t, trajectory.x), height=np.interp(TIMES, trajectory.t, trajectory.z))
    result = fit_measurements(case_u, data, FREE)
    assert result.success
    for name, value in TRUE.items():
        assert result.values[name] == pytest.approx(value, rel=1e-3)
    # the fitted scenario, re-simulated by cvodes, retraces the NLP's trajectory
    assert result.resimulation["done"] and result.resimulation["max_height_difference_m"] < 0.01
    assert result.fitted_scenario.balloon.lift_coefficient == pytest.approx(result.values["lift_coefficient"])


def test_true_values_inside_95_percent_intervals(case_u, problem, truth):
    """White noise (1.5 m distance, 1.0 m height, sigma given), 30 fixed seeds x 3 coefficients = 90 intervals.

    Expected coverage 95 % (85.5 of 90). Misses cluster within a seed (C_L and C_Dz are correlated,
    about 0.9), so the count varies more than a binomial; at least 80 is asserted
    (P[Binomial(90, 0.95) <= 79] = 1.5 %). These seeds cover 84 of 90. Over 200 seeds, with the
    channels re-weighted from their residuals (the default), the intervals covered 96.0, 94.5 and
    96.5 % (C_L, C_Dx, C_Dz), 95.0 % over 40 seeds x 3.
    """
    covered = 0
    z_scores = []
    settings = FitSettings(verify=False, reweight=False)
    for seed in range(30):
        result = fit_measurements(case_u, _noisy(truth, seed), FREE, sigma={"distance": 1.5, "height": 1.0}, problem=problem, settings=settings)
        assert result.success
        true = np.array([TRUE[n] for n in result.names])
        covered += int(np.sum((result.intervals[:, 0] <= true) & (true <= result.intervals[:, 1])))
        z_scores.append((result.estimates - true) / result.standard_errors)
        if seed == 0:  # the reported figures of one fit
            assert result.identifiable.all() and result.analysis.rank == 3 and result.analysis.dof == 2 * TIMES.size - 3
            assert result.residual_rms[Channel.DISTANCE] == pytest.approx(1.5, rel=0.3)
            assert result.residual_rms[Channel.HEIGHT] == pytest.approx(1.0, rel=0.3)
            assert result.analysis.residual_variance == pytest.approx(1.0, rel=0.4)  # sigma right: s^2 near 1
            assert result.analysis.t_quantile == pytest.approx(1.98761, abs=1e-5)  # t(0.975, 87), scipy.stats.t.ppf
    assert covered >= 80
    assert 0.7 < np.std(z_scores) < 1.3  # standard errors of the right size


def test_reweighting_finds_the_noise_level(case_u, problem, truth):
    """Wrong prior sigmas (10 m and 0.1 m): re-weighting recovers each channel's own noise level."""
    result = fit_measurements(case_u, _noisy(truth, 3), FREE, sigma={"distance": 10.0, "height": 0.1}, problem=problem, settings=NO_VERIFY)
    assert result.sigma[Channel.DISTANCE] == pytest.approx(1.5, rel=0.3)
    assert result.sigma[Channel.HEIGHT] == pytest.approx(1.0, rel=0.3)
    assert any(note.startswith("re-weighted the channels") for note in result.notes)


def test_no_wind_gives_no_lift_coefficient_information(case_u):
    """In calm air the slip stays zero: C_L and C_Dx do not act, and the fit says so (no number with a tight interval)."""
    calm = dataclasses.replace(case_u, wind=dataclasses.replace(case_u.wind, speed=0.0),
                               launch=dataclasses.replace(case_u.launch, envelope_temperature=388.15))  # hot enough to climb
    problem = fit_problem_for(calm, _blank(), FREE)
    states, _, _ = problem.shoot(calm, TRUE)
    rng = np.random.default_rng(5)
    data = Measurements(time=TIMES, distance=1.5 * rng.standard_normal(TIMES.size),
                        height=states[problem.sample_nodes, 2] + rng.standard_normal(TIMES.size))
    result = fit_measurements(calm, data, FREE, problem=problem)
    assert result.success and result.analysis.rank == 1
    verdict = dict(zip(result.names, result.identifiable))
    assert verdict == {"lift_coefficient": False, "drag_coefficient_lateral": False, "drag_coefficient_vertical": True}
    se = dict(zip(result.names, result.standard_errors))
    assert np.isinf(se["lift_coefficient"]) and np.isinf(se["drag_coefficient_lateral"])
    assert any(note.startswith("lift_coefficient: no information in this log") for note in result.notes)
    summary = result.summary()
    assert summary["parameters"]["lift_coefficient"]["standard_error"] is None  # inf -> null in fit.json
    assert summary["parameters"]["lift_coefficient"]["interval"] == [None, None]
    assert summary["identifiability"]["not_identifiable"] == ["lift_coefficient", "drag_coefficient_lateral"]
    assert result.values["drag_coefficient_vertical"] == pytest.approx(TRUE["drag_coefficient_vertical"], rel=0.1)


def test_light_wind_lift_coefficient_weak_and_correlated(case_u):
    """0.3 m/s of wind: C_L acts, but the log cannot separate it from C_Dz (both slow the climb's end)."""
    light = dataclasses.replace(case_u, wind=dataclasses.replace(case_u.wind, speed=0.3),
                                launch=dataclasses.replace(case_u.launch, envelope_temperature=388.15))
    problem = fit_problem_for(light, _blank(), FREE)
    states, _, _ = problem.shoot(light, TRUE)
    rng = np.random.default_rng(5)
    data = Measurements(time=TIMES, distance=states[problem.sample_nodes, 0] + 1.5 * rng.standard_normal(TIMES.size),
                        height=states[problem.sample_nodes, 2] + rng.standard_normal(TIMES.size))
    result = fit_measurements(light, data, FREE, problem=problem, settings=NO_VERIFY)
    i = result.names.index("lift_coefficient")
    assert result.analysis.rank == 3 and not result.identifiable[i]
    assert result.analysis.relative_standard_errors[i] > 0.5
    assert result.analysis.reasons[i].startswith("relative standard error")
    assert result.analysis.correlation[i, result.names.index("drag_coefficient_vertical")] > 0.9


def test_collinear_pair_is_rank_deficient(case_u):
    """With uniform wind the release height only shifts z: it cannot be told from an altitude offset of the log."""
    raised = dataclasses.replace(case_u, launch=dataclasses.replace(case_u.launch, height=2.0))
    free = "lift_coefficient,initial_height,altitude_offset"
    problem = fit_problem_for(raised, _blank(), free)
    states, _, _ = problem.shoot(raised, {"lift_coefficient": 0.3})
    rng = np.random.default_rng(1)
    data = Measurements(time=TIMES, distance=states[problem.sample_nodes, 0] + rng.standard_normal(TIMES.size),
                        height=states[problem.sample_nodes, 2] + rng.standard_normal(TIMES.size))
    result = fit_measurements(raised, data, free, problem=problem, settings=NO_VERIFY)
    assert result.analysis.rank == 2
    assert list(result.identifiable) == [True, False, False]
    assert any("only a combination of" in n and "initial_height" in n and "altitude_offset" in n for n in result.notes)
    assert result.values["lift_coefficient"] == pytest.approx(0.3, rel=0.05)


def test_wind_free_and_missing_samples(case_u):
    """Wind speed estimated with the coefficients; NaN samples are left out of the fit, not treated as zero."""
    free = "drag_coefficient_lateral,wind_speed"
    problem_full = fit_problem_for(case_u, _blank(), free)
    states, _, _ = problem_full.shoot(case_u, {"drag_coefficient_lateral": 0.8, "wind_speed": 6.5})
    x, z = states[problem_full.sample_nodes, 0], states[problem_full.sample_nodes, 2]
    x[10:20] = np.nan  # a GPS outage
    result = fit_measurements(case_u, Measurements(time=TIMES, distance=x, height=z), free, settings=NO_VERIFY)
    assert result.values["wind_speed"] == pytest.approx(6.5, rel=1e-7)
    assert result.values["drag_coefficient_lateral"] == pytest.approx(0.8, rel=1e-7)
    assert np.isnan(result.measured[Channel.DISTANCE][12]) and np.isfinite(result.fitted[Channel.DISTANCE][12])


def test_rk4_transcription_matches_launchopt_simulate():
    """The NLP's RK4 on model.rhs, with the scenario's burns, retraces launchopt.simulate(method='rk4') (open envelope, burns)."""
    from launchopt.fit.synthetic import EXAMPLE_BURNS

    scenario = launchopt.load_scenario(ROOT / "problems" / "fit_windy_launch.yaml")
    scenario = dataclasses.replace(scenario, burners=dataclasses.replace(scenario.burners, schedule=EXAMPLE_BURNS))
    times = np.arange(1.0, 40.01, 1.0)
    problem = FitProblem(scenario, times, [Channel.DISTANCE, Channel.HEIGHT], ["lift_coefficient"], ShootingSettings(smooth_abs=1e-9))
    states, _, _ = problem.shoot(scenario, {})
    trajectory = launchopt.simulate(scenario, method="rk4", step=0.2)
    assert trajectory.z[1:].min() > 0.0  # airborne: the simulation's ground model never acts
    for name in ("x", "z", "Tg", "fuel_mass"):
        index = problem.model.state_index(name)
        np.testing.assert_allclose(states[:, index], np.interp(problem.node_times, trajectory.t, trajectory.state(name)), rtol=1e-9, atol=1e-9)


@pytest.mark.parametrize(
    "free, message",
    [
        ("lift_coeficient", "unknown parameter 'lift_coeficient'; valid names: lift_coefficient"),
        ("wind_gradient", "wind_gradient is not a parameter of the uniform wind profile"),
        ("lift_coefficient=0.5:1", "the scenario's value 0.25 is outside the bounds [0.5, 1]"),
        ("lift_coefficient=1", "expected bounds lower:upper"),
        ("lift_coefficient,lift_coefficient", "named twice"),
        ("", "expected at least one parameter name"),
    ],
)
def test_bad_free_parameters(case_u, free, message):
    with pytest.raises(ParameterError, match=None) as info:
        fit_measurements(case_u, _blank(), free)
    assert message in str(info.value)


def test_too_few_samples(case_u):
    data = Measurements(time=np.array([1.0, 2.0]), distance=np.array([1.0, np.nan]), height=np.array([np.nan, 0.5]))
    with pytest.raises(ParameterError, match="expected more measured values"):
        fit_measurements(case_u, data, "lift_coefficient,drag_coefficient_lateral")


def test_solver_failure_is_reported_not_raised(case_u, truth):
    settings = FitSettings(shooting=ShootingSettings(max_iterations=1))
    result = fit_measurements(case_u, _noisy(truth, 0), FREE, settings=settings)
    assert not result.success and result.status == "Maximum_Iterations_Exceeded"
    assert result.message == "Ipopt did not converge: Maximum_Iterations_Exceeded"
    assert result.summary()["status"] == {"success": False, "ipopt_status": "Maximum_Iterations_Exceeded", "message": result.message,
                                          "iterations": 1, "objective": pytest.approx(result.objective)}
    assert not result.resimulation["done"]


def test_gpx_log_end_to_end(tmp_path, case_u):
    """Simulated case U written as a GPX track (lat/lon, altitude above sea level) and fitted from the file."""
    from launchopt.fit import fit_log
    from launchopt.fit.geo import lat_lon_from_east_north

    truth = dataclasses.replace(case_u, balloon=dataclasses.replace(case_u.balloon, **TRUE))
    trajectory = launchopt.simulate(truth)
    t = np.arange(0.0, 45.01, 1.0)
    x, z = np.interp(t, trajectory.t, trajectory.x), np.interp(t, trajectory.t, trajectory.z)
    rng = np.random.default_rng(8)
    bearing = np.radians(35.0)
    lat, lon = lat_lon_from_east_north(x * np.sin(bearing) + 0.3 * rng.standard_normal(t.size),
                                       x * np.cos(bearing) + 0.3 * rng.standard_normal(t.size), 47.0, 8.0)
    points = "".join(
        f'<trkpt lat="{a:.8f}" lon="{b:.8f}"><ele>{612.0 + c + 0.5 * rng.standard_normal():.2f}</ele>'
        f"<time>2024-05-01T07:12:{int(s):02d}Z</time></trkpt>\n"
        for a, b, c, s in zip(lat, lon, z, t)
    )
    path = tmp_path / "launch.gpx"
    path.write_text(f'<?xml version="1.0"?>\n<gpx version="1.1" xmlns="http://www.topografix.com/GPX/1/1"><trk><trkseg>\n{points}</trkseg></trk></gpx>\n')
    result = fit_log(path, case_u, FREE, launch_elevation=612.0, settings=NO_VERIFY)
    assert result.success
    assert result.measurements.track_bearing == pytest.approx(35.0, abs=0.5)
    assert set(result.names) == set(TRUE) | {"distance_offset", "altitude_offset"}
    assert result.error_models[Channel.DISTANCE].value == "gauss_markov"
    for i, name in enumerate(result.names[:3]):
        assert result.intervals[i, 0] <= TRUE[name] <= result.intervals[i, 1], name
    assert result.values["drag_coefficient_lateral"] == pytest.approx(0.85, rel=0.05)
