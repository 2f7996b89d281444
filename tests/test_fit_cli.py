"""``launchopt fit``: the example in problems/ through the CLI, output files, exit codes, bad input."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np
import pytest

import launchopt
from launchopt.cli import fit as cli_fit
from launchopt.fit import ErrorModel, FitSettings, fit_log
from launchopt.fit.synthetic import EXAMPLE_TRUTH

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE_LOG = ROOT / "problems" / "fit_windy_launch.csv"
EXAMPLE_SCENARIO = ROOT / "problems" / "fit_windy_launch.yaml"
EXAMPLE_FREE = "lift_coefficient,drag_coefficient_lateral,drag_coefficient_vertical,heat_loss_coefficient"
LOGS = ROOT / "tests" / "data" / "logs"


def _run(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(prog="launchopt")
    commands = parser.add_subparsers(dest="command")
    cli_fit.add_parser(commands)
    args = parser.parse_args(["fit", *argv])
    assert args.run is cli_fit.run
    return cli_fit.run(args)


def _written(folder: Path) -> list[str]:
    """The files of an output folder, without launchopt's marker (launchopt.output.MARKER_NAME)."""
    from launchopt.output import MARKER_NAME

    return sorted(p.name for p in folder.iterdir() if p.name != MARKER_NAME)


def test_example_through_the_cli(tmp_path, capsys):
    """The synthetic example (realistic, drifting GPS noise): the true values fall inside the 95 % intervals."""
    out = tmp_path / "fit"
    code = _run([str(EXAMPLE_LOG), "--scenario", str(EXAMPLE_SCENARIO), "--out", str(out), "--release-time", "5",
                 "--launch-elevation", "540", "--free", EXAMPLE_FREE])
    printed = capsys.readouterr().out
    assert code == 0, printed
    assert _written(out) == ["fit.json", "fit_correlation.png", "fit_residuals.png", "fit_samples.csv", "fit_trajectory.png"]
    summary = json.loads((out / "fit.json").read_text())
    assert summary["status"]["success"] and summary["status"]["ipopt_status"] == "Solve_Succeeded"
    assert summary["error_model"] == {"distance": "gauss_markov", "height": "gauss_markov", "envelope_temperature": "white"}
    assert set(summary["parameters"]) == set(EXAMPLE_FREE.split(",")) | {"distance_offset", "altitude_offset"}
    for name, true in EXAMPLE_TRUTH.items():
        entry = summary["parameters"][name]
        assert entry["interval"][0] <= true <= entry["interval"][1], (name, entry)
        assert entry["identifiable"], (name, entry)
    assert summary["parameters"]["heat_loss_coefficient"]["relative_standard_error"] < 0.05  # the thermistor pins it down
    assert len(summary["correlation"]["matrix"]) == 6 and summary["correlation"]["names"][0] == "lift_coefficient"
    for channel in ("distance", "height", "envelope_temperature"):
        assert summary["residuals"][channel]["rms"] > 0.0 and summary["residuals"][channel]["samples"] == 61
    assert summary["residuals"]["envelope_temperature"]["rms"] == pytest.approx(1.0, rel=0.2)  # the thermistor's noise
    assert summary["log"]["track_bearing_deg"] == pytest.approx(70.0, abs=1.0)
    assert summary["verification"]["continuity_error"] < 1e-8
    samples = (out / "fit_samples.csv").read_text().splitlines()
    assert samples[0].startswith("time_s,distance_measured_m,distance_fitted_m,distance_residual_m") and len(samples) == 62
    assert "lift_coefficient" in printed and "also estimated: distance_offset, altitude_offset" in printed
    assert (out / "fit_trajectory.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_white_errors_are_too_confident_for_drifting_gps_noise():
    """The same log under the white error model: intervals several times too narrow, a true value falls outside.

    Over 60 logs made like the example (other seeds), white intervals covered C_L, C_Dx, C_Dz in
    37, 22 and 43 % of the cases; the default gauss_markov model (drift correlation time 60 s,
    the noise's is 40 s) covered 97, 93 and 87 %.
    """
    scenario = launchopt.load_scenario(EXAMPLE_SCENARIO)
    white = fit_log(EXAMPLE_LOG, scenario, EXAMPLE_FREE, release_time=5.0, launch_elevation=540.0,
                    settings=FitSettings(error_model=ErrorModel.WHITE, verify=False))
    true = np.array([EXAMPLE_TRUTH[n] for n in white.names[:3]])
    inside = (white.intervals[:3, 0] <= true) & (true <= white.intervals[:3, 1])
    assert not inside.all()


def _small_log(tmp_path) -> Path:
    """A CSV distance log of case U with white noise (fast to fit)."""
    scenario = launchopt.load_scenario(ROOT / "problems" / "daidzic_case_u.yaml")
    trajectory = launchopt.simulate(scenario)
    rng = np.random.default_rng(0)
    t = np.arange(0.0, 40.01, 1.0)
    x = np.interp(t, trajectory.t, trajectory.x) + rng.normal(0.0, 1.0, t.size)
    z = np.interp(t, trajectory.t, trajectory.z) + rng.normal(0.0, 0.5, t.size)
    x[0] = z[0] = 0.0
    path = tmp_path / "small.csv"
    path.write_text("# made by tests/test_fit_cli.py: simulated case U plus white noise\ntime_s,distance_m,altitude_m\n"
                    + "".join(f"{a:.1f},{b:.3f},{c:.3f}\n" for a, b, c in zip(t, x, z)))
    return path


def test_small_log_quiet_no_plots_and_exit_codes(tmp_path, capsys):
    log = _small_log(tmp_path)
    scenario = str(ROOT / "problems" / "daidzic_case_u.yaml")
    out = tmp_path / "out"
    assert _run([str(log), "--scenario", scenario, "--out", str(out), "--quiet", "--no-plots"]) == 0
    assert capsys.readouterr().out == ""
    summary = json.loads((out / "fit.json").read_text())
    assert summary["error_model"] == {"distance": "white", "height": "white"}  # a CSV distance log states its zeros
    assert set(summary["parameters"]) == {"lift_coefficient", "drag_coefficient_lateral", "drag_coefficient_vertical"}
    assert summary["parameters"]["lift_coefficient"]["interval"][0] <= 0.25 <= summary["parameters"]["lift_coefficient"]["interval"][1]
    assert _written(out) == ["fit.json", "fit_samples.csv"]
    # an existing, non-empty --out is refused without --force, replaced with it
    assert _run([str(log), "--scenario", scenario, "--out", str(out), "--quiet"]) == 2
    assert "output directory exists" in capsys.readouterr().err
    assert _run([str(log), "--scenario", scenario, "--out", str(out), "--quiet", "--force", "--free", "wind_speed"]) == 0
    assert list(json.loads((out / "fit.json").read_text())["parameters"]) == ["wind_speed"]


@pytest.mark.parametrize(
    "argv, message",
    [
        ([str(LOGS / "bad_number.csv")], "bad_number.csv: line 4, field 'altitude_m': expected a number, got 'abc'"),
        ([str(LOGS / "flight.csv"), "--free", "lift"], "unknown parameter 'lift'"),
        ([str(LOGS / "flight.csv"), "--sigma-altitude", "-1"], "--sigma-altitude: expected a positive number"),
        ([str(LOGS / "flight.csv"), "--drift-share", "1"], "--drift-share: expected a share in [0, 1)"),
        ([str(LOGS / "missing.igc")], "missing.igc: file not found"),
    ],
)
def test_bad_input_exit_code_2(tmp_path, capsys, argv, message):
    code = _run([*argv, "--scenario", str(ROOT / "problems" / "daidzic_case_u.yaml"), "--out", str(tmp_path / "out")])
    assert code == 2
    assert message in capsys.readouterr().err
    assert not (tmp_path / "out").exists()


def test_bad_scenario_exit_code_2(tmp_path, capsys):
    code = _run([str(LOGS / "flight.csv"), "--scenario", str(tmp_path / "none.yaml"), "--out", str(tmp_path / "out")])
    assert code == 2 and "none.yaml: file not found" in capsys.readouterr().err
