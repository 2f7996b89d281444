"""A study of a robust task (issue 16 item 4): the robust minimum temperature over mean wind x inert mass.

The uncertainty is an offset about each point's own wind (``offset: true``), so the grid's
wind.speed moves it. Over 6-14 kn the single-wind minimum falls with the wind (tests/test_robust.py
checks it), so each point's worst case over [w - 1 kn, w + 1 kn] is the single-wind answer at
w - 1 kn: the independent reference.
"""

from __future__ import annotations

import csv
import dataclasses
from pathlib import Path

import pytest
import yaml

import launchopt
from launchopt.cli import main
from launchopt.ocp import min_launch_temperature
from launchopt.optimize import _with_horizon

ROOT = Path(__file__).resolve().parents[1]
KNOT = 1852.0 / 3600.0


def test_a_study_of_the_robust_minimum_temperature(tmp_path):
    data = yaml.safe_load((ROOT / "problems" / "powerline_min_temperature.yaml").read_text())
    data["uncertainty"] = {"wind.speed": {"interval": ["-1 kn", "1 kn"], "offset": True}}
    data["optimize"]["robust"] = {"method": "worst_case"}
    data["study"] = {"task": "min_launch_temperature", "grid": {"wind.speed": ["9 kn", "12 kn"], "balloon.inert_mass": ["780 kg", "800 kg"]},
                     "outputs": ["min_launch_temperature_K", "robust_worst_scenario_wind.speed"]}
    path = tmp_path / "robust_study.yaml"
    path.write_text(yaml.safe_dump(data))
    out = tmp_path / "out"
    assert main(["study", str(path), "--out", str(out), "--workers", "1", "--quiet"]) == 0
    with (out / "results.csv").open() as handle:
        rows = list(csv.DictReader(handle))
    assert len(rows) == 4 and (out / "contour_min_launch_temperature_K.png").exists()
    base = launchopt.load_scenario(ROOT / "problems" / "powerline_min_temperature.yaml")
    for row in rows:
        wind, mass = float(row["wind.speed"]), float(row["balloon.inert_mass"])
        assert row["status"] == "success" and row["robust_method"] == "worst_case" and row["robust_scan_strikes"] == "0", row["message"]
        one = dataclasses.replace(base, wind=dataclasses.replace(base.wind, speed=wind - KNOT),
                                  balloon=dataclasses.replace(base.balloon, inert_mass=mass))
        one = _with_horizon(one, one.optimize)
        reference = min_launch_temperature(one, one.clearance).launch_temperature
        # Measured: equal to 1e-9 K (the binding value is the offset's lower end).
        assert float(row["min_launch_temperature_K"]) == pytest.approx(reference, abs=0.1)
        assert float(row["robust_worst_scenario_wind.speed"]) == pytest.approx(wind - KNOT, abs=1e-3)
