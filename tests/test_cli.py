"""The command line: outputs written, pilot summary printed, bad input one line and exit 2."""

from __future__ import annotations

import csv
import json
import subprocess
import sys

import pytest

from launchopt.cli import main
from launchopt.output import TRAJECTORY_COLUMNS
from launchopt.plots import FIGURE_NAMES


def test_simulate_writes_summary_csv_and_figures(case_u_path, tmp_path, capsys):
    out = tmp_path / "case_u"
    assert main(["simulate", str(case_u_path), "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "11.0 kn" in printed and "ft" in printed and "degC" in printed
    summary = json.loads((out / "summary.json").read_text())
    # Paper, Eq. (8): HT = 7.47 s; the CLI writes what simulate() computes, in SI.
    assert summary["half_time_s"] == pytest.approx(7.47, abs=0.02)
    assert summary["method"] == "cvodes"
    with open(out / "trajectory.csv", newline="") as handle:
        rows = list(csv.reader(handle))
    assert tuple(rows[0]) == TRAJECTORY_COLUMNS
    assert rows[0][:5] == ["t_s", "x_m", "u_m_s", "z_m", "vz_m_s"]
    assert len(rows) == 1 + 601  # header + samples at 0, 0.1, ..., 60 s
    assert float(rows[-1][0]) == pytest.approx(60.0)
    for name in FIGURE_NAMES:
        assert (out / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    # Besides the results, only launchopt's marker (.launchopt-output.json: what --force may replace).
    assert sorted(p.name for p in out.iterdir() if p.name != ".launchopt-output.json") == sorted(["summary.json", "trajectory.csv", *FIGURE_NAMES])
    assert (out / ".launchopt-output.json").exists()


def test_method_and_step_options(case_u_path, tmp_path):
    out = tmp_path / "rk2"
    assert main(["simulate", str(case_u_path), "--out", str(out), "--method", "rk2", "--step", "0.2", "--no-plots", "--quiet"]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["method"] == "rk2" and summary["step_s"] == pytest.approx(0.2)


def test_existing_output_directory_is_refused_then_replaced_with_force(case_u_path, tmp_path, capsys):
    # A folder launchopt did not write is never replaced, even with --force (issue 18: --force deleted
    # a user's files); a folder it wrote is replaced, with --force only.
    out = tmp_path / "busy"
    out.mkdir()
    (out / "old.txt").write_text("old")
    assert main(["simulate", str(case_u_path), "--out", str(out), "--no-plots", "--quiet"]) == 2
    assert "--force" in capsys.readouterr().err
    assert main(["simulate", str(case_u_path), "--out", str(out), "--no-plots", "--quiet", "--force"]) == 2
    assert (out / "old.txt").read_text() == "old" and not (out / "summary.json").exists()
    ours = tmp_path / "ours"
    assert main(["simulate", str(case_u_path), "--out", str(ours), "--no-plots", "--quiet"]) == 0
    assert main(["simulate", str(case_u_path), "--out", str(ours), "--no-plots", "--quiet", "--method", "rk4"]) == 2
    assert main(["simulate", str(case_u_path), "--out", str(ours), "--no-plots", "--quiet", "--method", "rk4", "--force"]) == 0
    assert json.loads((ours / "summary.json").read_text())["method"] == "rk4"


@pytest.mark.parametrize(
    "old, new",
    [("speed: 11 kn", "speed: 11 kg"), ("lift_coefficient: 0.25", "lift_coeficient: 0.25"), ("inert_mass: 800 kg", "inert_mass: [800")],
    ids=["wrong unit", "unknown key", "syntax"],
)
def test_bad_scenario_prints_one_line_and_exits_2(case_u_path, tmp_path, capsys, old, new):
    bad = tmp_path / "bad.yaml"
    bad.write_text(case_u_path.read_text().replace(old, new))
    assert main(["simulate", str(bad), "--out", str(tmp_path / "o")]) == 2
    captured = capsys.readouterr()
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1 and str(bad) in lines[0] and "Traceback" not in captured.err
    assert not (tmp_path / "o").exists()


def test_console_entry_point_has_no_traceback(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("balloon: {envelope_volume: -1 m^3}\n")
    result = subprocess.run([sys.executable, "-m", "launchopt", "simulate", str(bad), "--out", str(tmp_path / "o")], capture_output=True, text=True)
    assert result.returncode == 2
    assert "Traceback" not in result.stderr and len(result.stderr.strip().splitlines()) == 1


def test_help_explains_commands_and_exit_codes(capsys):
    with pytest.raises(SystemExit) as info:
        main(["--help"])
    assert info.value.code == 0
    text = capsys.readouterr().out
    assert "simulate" in text and "exit codes" in text
    with pytest.raises(SystemExit):
        main(["simulate", "--help"])
    text = capsys.readouterr().out
    assert "--method" in text and "summary.json" in text


@pytest.mark.parametrize("step", ["1e-6", "0", "-1", "100"])
def test_out_of_range_step_is_bad_input(case_u_path, tmp_path, capsys, step):
    # The scenario's own limits apply to --step: [1e-4, 10] s and no longer than the horizon.
    assert main(["simulate", str(case_u_path), "--out", str(tmp_path / "o"), f"--step={step}"]) == 2
    err = capsys.readouterr().err
    assert "--step" in err and len(err.strip().splitlines()) == 1
