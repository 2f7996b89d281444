"""Large and long logs (issue 18): fits bounded in size whatever the log, via the window and the O(N) whitening.

Reproducers, generated here in tmp_path (not committed):

- a 20,000-fix GPX (10 Hz, 2000 s): segfaulted in numpy's Cholesky of a dense 20,000 x 20,000 matrix;
- a one-hour 1-Hz GPX: ran past 240 s at 2.4 GB;
- a 1,000,000-row CSV (100 Hz): asked for 7.28 TiB;
- a CSV with one 9e6-s gap (tests/bad_logs/huge_gap.csv): never ended (a shooting node every second).

Each now fits at most 601 samples (600 s after the release, one per 1-s shooting node); the tests
assert those counts and the notes, not wall time. The logs are a launch simulated with burns every
25 s (launchopt.simulate, cvodes), so the fits converge on the scenario's values.
"""

from __future__ import annotations

import dataclasses
import datetime as dt
from pathlib import Path

import numpy as np
import pytest

import launchopt
from launchopt.cli import main
from launchopt.fit import FitSettings, LogError, Measurements, fit_log, fit_measurements, fit_problem_for, measurements_from_log, read_log
from launchopt.fit.geo import lat_lon_from_east_north
from launchopt.fit.problem import MAX_NODES, FitProblem
from launchopt.params import Burn

ROOT = Path(__file__).resolve().parents[1]
FAST = FitSettings(verify=False, reweight=False)
FREE = "drag_coefficient_lateral,lift_coefficient"
BOUNDED = 601  # samples a fit keeps: 600 s after the release at one per 1-s node


@pytest.fixture(scope="module")
def aloft():
    """The example scenario flying 600 s (2 burners 4 s every 25 s) and its simulated track."""
    scenario = launchopt.load_scenario(ROOT / "problems" / "fit_windy_launch.yaml")
    burns = tuple(Burn(start=float(s), end=float(s) + 4.0, burners=2) for s in range(0, 600, 25))
    scenario = dataclasses.replace(scenario, simulation=dataclasses.replace(scenario.simulation, duration=600.0, step=0.5),
                                   burners=dataclasses.replace(scenario.burners, schedule=burns))
    trajectory = launchopt.simulate(scenario)
    assert trajectory.z[1:].min() > 0.0
    return scenario, trajectory


def _track(trajectory, t):
    """Distance and height at t (after 600 s: drifting on at 5 m/s, the part a fit drops)."""
    return np.interp(t, trajectory.t, trajectory.x) + np.where(t > 600.0, 5.0 * (t - 600.0), 0.0), np.interp(t, trajectory.t, trajectory.z)


def _write_gpx(path: Path, trajectory, rate: float, duration: float) -> Path:
    t = np.arange(0.0, duration, 1.0 / rate)
    x, z = _track(trajectory, t)
    rng = np.random.default_rng(18)
    lat, lon = lat_lon_from_east_north(x * np.sin(1.2) + 0.5 * rng.standard_normal(t.size), x * np.cos(1.2) + 0.5 * rng.standard_normal(t.size),
                                       46.95, 7.45)
    start = dt.datetime(2024, 5, 1, 7, 0, 0)
    points = "".join(f'<trkpt lat="{a:.7f}" lon="{b:.7f}"><ele>{540.0 + c:.1f}</ele><time>{(start + dt.timedelta(seconds=float(s))).isoformat(timespec="milliseconds")}Z</time></trkpt>\n'
                     for a, b, c, s in zip(lat, lon, z + 0.8 * rng.standard_normal(t.size), t))
    path.write_text(f'<?xml version="1.0"?>\n<gpx version="1.1" xmlns="http://www.topografix.com/GPX/1/1"><trk><trkseg>\n{points}</trkseg></trk></gpx>\n')
    return path


def _assert_bounded(result, source: Path, dropped_from_line: int, decimated: bool):
    assert result.success, result.status
    assert result.time.size == BOUNDED and result.time[-1] == pytest.approx(600.0)
    assert result.node_times.size <= 2 * BOUNDED
    assert any(note.startswith(f"{source}: fitted the first 600 s after the release") and f"from line {dropped_from_line} on" in note
               for note in result.notes)
    assert any(note.startswith(f"{source}: decimated") and "shooting-node spacing" in note for note in result.notes) == decimated


def test_20000_fix_gpx(tmp_path, aloft):
    """10 Hz for 2000 s (2 MB): the first 600 s, decimated 6001 -> 601 fixes; the coefficients recovered."""
    scenario, trajectory = aloft
    path = _write_gpx(tmp_path / "dense.gpx", trajectory, 10.0, 2000.0)
    assert read_log(path).n_fixes == 20000
    result = fit_log(path, scenario, FREE, launch_elevation=540.0, settings=FAST)
    _assert_bounded(result, path, 6004, decimated=True)  # line 6004: the fix at 600.1 s (the points start on line 3)
    assert result.values["drag_coefficient_lateral"] == pytest.approx(0.7, rel=0.01)
    assert result.values["lift_coefficient"] == pytest.approx(0.25, rel=0.05)


def test_one_hour_1hz_gpx(tmp_path, aloft):
    """One hour at 1 Hz: the 600 s after the release are fitted (601 fixes, already one per node), the rest dropped."""
    scenario, trajectory = aloft
    path = _write_gpx(tmp_path / "hour.gpx", trajectory, 1.0, 3600.0)
    result = fit_log(path, scenario, FREE, launch_elevation=540.0, settings=FAST)
    _assert_bounded(result, path, 604, decimated=False)
    assert result.values["drag_coefficient_lateral"] == pytest.approx(0.7, rel=0.01)


def test_million_row_csv(tmp_path, aloft):
    """1,000,000 rows at 100 Hz (24 MB, under the 50 MB limit): read column-wise, 60,001 in the span, decimated to 601."""
    scenario, trajectory = aloft
    t = np.arange(1_000_000) * 0.01
    x, z = _track(trajectory, t)
    path = tmp_path / "million.csv"
    with open(path, "w") as stream:
        stream.write("time_s,distance_m,altitude_m\n")
        np.savetxt(stream, np.column_stack([t, x, z]), fmt="%.2f", delimiter=",")
    log = read_log(path)
    assert log.n_fixes == 1_000_000 and log.line_numbers[-1] == 1_000_001
    measurements = measurements_from_log(log)
    assert measurements.time.size == 60_001  # the span cut comes first, on the log
    result = fit_measurements(scenario, measurements, FREE, settings=FAST)
    _assert_bounded(result, path, 60_003, decimated=True)
    assert result.values["drag_coefficient_lateral"] == pytest.approx(0.7, rel=1e-3)


def test_huge_gap_is_cut_naming_the_line(tmp_path, capsys, case_u_path):
    """One 9e6-s gap after 4 s: the fixes after it dropped, the note naming the line; the fit ends (exit 0)."""
    log = ROOT / "tests" / "bad_logs" / "huge_gap.csv"
    code = main(["fit", str(log), "--scenario", str(case_u_path), "--out", str(tmp_path / "out"), "--no-plots"])
    printed = capsys.readouterr().out
    assert code == 0, printed
    assert "(5 samples over 4 s)" in printed
    assert (f"{log}: fitted the first 600 s after the release, the span a fit covers (FitSettings.max_span; the NLP grows with the span): "
            "dropped the 2 fix(es) from line 8 on (9e+06 s after the release, after a gap of 9e+06 s from line 7)") in printed


def test_huge_gap_after_the_first_fix_is_refused(tmp_path, capsys, case_u_path):
    path = tmp_path / "gap.csv"
    path.write_text("time_s,distance_m,altitude_m\n0,0,0\n9000000,5,5\n9000001,6,6\n")
    code = main(["fit", str(path), "--scenario", str(case_u_path), "--out", str(tmp_path / "out")])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1
    assert (f"{path}: line 3, field 'time': expected at least 2 fixes within the 600 s after the release that a fit covers, got 1: "
            "the next fix, line 3, is 9e+06 s after the release, after a gap of 9e+06 s from line 2") in err


def test_gap_in_measurements_built_directly(case_u):
    """The API path without a log: the same window (samples named by number), then a normal fit."""
    t = np.concatenate([np.arange(1.0, 41.0), [9.0e6]])
    problem = fit_problem_for(case_u, Measurements(time=t, distance=np.zeros(t.size), height=np.zeros(t.size)), "lift_coefficient")
    assert problem.times.size == 40
    states, _, _ = problem.shoot(case_u, {"lift_coefficient": 0.3})
    x, z = states[problem.sample_nodes, 0], states[problem.sample_nodes, 2]
    data = Measurements(time=t, distance=np.append(x, 0.0), height=np.append(z, 0.0))
    result = fit_measurements(case_u, data, "lift_coefficient", settings=FAST)
    assert result.values["lift_coefficient"] == pytest.approx(0.3, rel=1e-7)
    assert any("dropped the 1 fix(es) from sample 41 on (9e+06 s after the release" in note for note in result.notes)


def test_fit_problem_refuses_a_grid_too_large_before_building(case_u):
    with pytest.raises(ValueError, match=f"expected at most {MAX_NODES} shooting nodes, but 9e\\+06 s at a node every 1 s need 9000001"):
        FitProblem(case_u, np.array([1.0, 9.0e6]), ["distance"], ["lift_coefficient"])


def test_span_limit_is_a_setting(tmp_path, aloft):
    scenario, trajectory = aloft
    path = _write_gpx(tmp_path / "short.gpx", trajectory, 1.0, 200.0)
    m = measurements_from_log(read_log(path), launch_elevation=540.0, max_span=100.0)
    assert m.time[-1] == 100.0 and "dropped the 99 fix(es) from line 104 on" in m.notes[0]
    with pytest.raises(LogError, match="line 4, field 'time': expected at least 2 fixes within the 0.5 s"):
        measurements_from_log(read_log(path), max_span=0.5)
    with pytest.raises(ValueError, match="max_span: expected a time > 0 s"):
        FitSettings(max_span=float("inf"))
