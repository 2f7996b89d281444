"""Every example in problems/ loads and runs (whole horizon: a launch takes milliseconds), so examples never go stale."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

import launchopt

# study_*.yaml files add a study: block and are run (at reduced size) by tests/test_studies_*.py.
PROBLEMS = sorted(p for p in (Path(__file__).resolve().parents[1] / "problems").glob("*.yaml") if not p.name.startswith("study_"))


def test_there_are_examples():
    assert PROBLEMS, "problems/ holds no scenario"


@pytest.mark.parametrize("path", PROBLEMS, ids=[p.stem for p in PROBLEMS])
def test_example_runs(path):
    scenario = launchopt.load_scenario(path)
    trajectory = launchopt.simulate(scenario)
    summary = trajectory.summary()
    assert summary["scenario"] == scenario.name
    assert all(math.isfinite(v) for v in trajectory.states.ravel())


OPTIMIZED = [p for p in PROBLEMS if "\noptimize:" in p.read_text()]  # files with an optimize: block


@pytest.mark.parametrize("path", OPTIMIZED, ids=[p.stem for p in OPTIMIZED])
def test_example_optimisation_runs(path):
    # Coarse grid: this checks the example still poses a solvable, verified problem.
    import dataclasses

    scenario = launchopt.load_scenario(path)
    coarse = dataclasses.replace(scenario, optimize=dataclasses.replace(scenario.optimize, intervals=20))
    result = launchopt.optimize(coarse)
    assert result.success, result.message
