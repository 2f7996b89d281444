"""scripts/envelope_peer.py, the standalone SciPy peer of the issue-17 envelope benchmark, against launchopt's shooting.

Reference: the peer itself (solve_ivp RK45 at rtol 1e-8, bisection to 1e-4 K, written without launchopt);
the issue asks every envelope point within 0.05 K of it.
"""

from __future__ import annotations

import csv
import io
import subprocess
import sys
from pathlib import Path

import pytest

from launchopt.scenario import read_yaml, scenario_from_dict
from launchopt.studies import shooting

ROOT = Path(__file__).resolve().parents[1]


def test_the_standalone_peer_agrees_with_the_shooting():
    pytest.importorskip("scipy")
    result = subprocess.run([sys.executable, str(ROOT / "scripts" / "envelope_peer.py"), "--points", "3"],
                            capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stderr
    rows = list(csv.DictReader(io.StringIO(result.stdout)))
    assert len(rows) == 3
    data = {k: v for k, v in read_yaml(ROOT / "problems" / "study_launch_envelope.yaml").items() if k != "study"}
    scenarios = []
    for row in rows:
        point = {**data, "wind": {"speed": float(row["wind_m_s"])}, "balloon": {**data["balloon"], "inert_mass": float(row["inert_mass_kg"])}}
        scenarios.append(scenario_from_dict(point, source="peer point"))
    for row, result in zip(rows, shooting.solve(scenarios)):
        assert result.success
        # both bracket the root to 1e-4 K (the peer by bisection on RK45 at rtol 1e-8, ours by ITP on RK4 at 0.1 s
        # checked at half the step): within 0.05 K is the bound, 1e-3 K what the two methods allow
        assert result.launch_temperature == pytest.approx(float(row["min_launch_temperature_K"]), abs=1e-3)
