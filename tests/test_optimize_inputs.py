"""Optimize-time input errors name the file and the optimize: key (issue 18, item 7)."""

from __future__ import annotations

from pathlib import Path

import yaml

from launchopt.cli import main

ROOT = Path(__file__).resolve().parents[1]


def _file(tmp_path, change) -> Path:
    data = yaml.safe_load((ROOT / "problems" / "powerline_min_temperature.yaml").read_text())
    change(data)
    path = tmp_path / "scenario.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


def test_a_long_fixed_horizon_at_a_fine_step_names_optimize_horizon(tmp_path, capsys):
    def change(d):
        d["optimize"]["horizon"] = "3600 s"
        d["simulation"]["step"] = "0.001 s"

    path = _file(tmp_path, change)
    assert main(["optimize", str(path), "--out", str(tmp_path / "out"), "--quiet"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and str(path) in err[0] and "optimize.horizon" in err[0] and "1e6 steps" in err[0]
    assert not (tmp_path / "out").exists()


def test_terminal_requirement_without_burners_names_its_key(tmp_path, capsys):
    def change(d):
        d["optimize"]["final_height_min"] = "10 m"

    path = _file(tmp_path, change)
    assert main(["optimize", str(path), "--out", str(tmp_path / "out"), "--quiet"]) == 2
    err = capsys.readouterr().err.strip()
    assert str(path) in err and "optimize.final_height_min" in err
