"""Tasks as specifications (issue 14 item 3): one Task enum everywhere, one driver, several flights.

The robust check: one release temperature for two winds must clear the powerline in both. A
hotter release lifts more and weighs less at every instant, so the feasible releases of each wind
are an interval up to the never-exceed temperature, and the least release that clears both is the
larger of the two single-wind optima. That is the reference; the two-flight NLP never sees it.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import pytest

import launchopt
from launchopt.ocp import TASKS, OptimizationStatus, Specification, min_launch_temperature, release_temperature_task, solve
from launchopt.settings import OptimizeSettings, Task

ROOT = Path(__file__).resolve().parents[1]
KNOT = 1852.0 / 3600.0


def _powerline(wind_kn: float):
    base = launchopt.load_scenario(ROOT / "problems" / "powerline_min_temperature.yaml")
    scenario = dataclasses.replace(base, wind=dataclasses.replace(base.wind, speed=wind_kn * KNOT))
    simulation = dataclasses.replace(scenario.simulation, duration=600.0, auto=True, tail=0.0)  # horizon: auto
    return dataclasses.replace(scenario, simulation=simulation)


def test_one_release_for_two_winds_is_the_hotter_single_optimum():
    calm, windy = _powerline(6.0), _powerline(13.0)
    singles = [min_launch_temperature(s, s.clearance) for s in (calm, windy)]
    assert all(r.success for r in singles)
    first, second = (release_temperature_task(s, s.clearance) for s in (calm, windy))
    robust = solve(dataclasses.replace(first, flights=first.flights + second.flights))
    assert robust.success, robust.message
    # Measured: 1e-12 K from the hotter single optimum (the same NLP for that wind, with the other beside it).
    assert robust.launch_temperature == pytest.approx(max(r.launch_temperature for r in singles), abs=1e-3)
    (plan_calm, judged_calm), (plan_windy, judged_windy) = robust.extras["flights"]
    assert judged_calm.clears and judged_windy.clears
    # The binding wind's line is active; the other one is cleared with room to spare.
    binding = max(range(2), key=lambda k: singles[k].launch_temperature)
    slack = [j.check("powerline").slack for j in (judged_calm, judged_windy)]
    assert abs(slack[binding]) < 0.01 and slack[1 - binding] > 0.05


def test_a_robust_specification_that_one_wind_cannot_meet_is_infeasible():
    first = release_temperature_task(_powerline(11.0), _powerline(11.0).clearance)
    tower = dataclasses.replace(_powerline(11.0), obstacles=(dataclasses.replace(_powerline(11.0).obstacles[0], name="tower", height=120.0),))
    second = release_temperature_task(tower, tower.clearance)
    result = solve(dataclasses.replace(first, flights=first.flights + second.flights))
    assert result.status is OptimizationStatus.INFEASIBLE and "tower at 150 m needs 122.00 m" in result.message


def test_one_task_enum_serves_settings_results_studies_and_the_cli():
    from launchopt.cli import _parser
    from launchopt.studies.tasks import TASKS as STUDY_TASKS, load_task

    assert set(TASKS) == set(Task)  # every task has its specification's run
    assert set(STUDY_TASKS) == {"simulate", *(t.value for t in Task)}
    assert all(load_task(STUDY_TASKS[t.value].target).args == (t.value,) for t in Task)
    optimize = next(a for a in _parser()._subparsers._group_actions[0].choices["optimize"]._actions if a.dest == "task")
    assert optimize.choices == [t.value for t in Task]
    assert OptimizeSettings(task=Task.MIN_FUEL).task is Task.MIN_FUEL
    with pytest.raises(launchopt.ParameterError, match="min_launch_temperature, min_fuel"):
        OptimizeSettings(task="min_fun")


def test_specifications_say_what_each_task_is():
    scenario = _powerline(11.0)
    spec = release_temperature_task(scenario, scenario.clearance)
    assert isinstance(spec, Specification) and spec.task is Task.MIN_LAUNCH_TEMPERATURE
    assert spec.objective.state == "Tg" and not spec.objective.at_end and spec.free_initial == ("Tg",)
    assert spec.controls is None and spec.diagnosis.release_temperature == spec.constraints.max_temperature
    from launchopt.ocp import fuel_task
    from launchopt.params import Burners, Thermal, ThermalModel

    burning = dataclasses.replace(scenario, thermal=Thermal(model=ThermalModel.OPEN_ENVELOPE), burners=Burners(count=2, power=3e6))
    fuel = fuel_task(burning, burning.clearance, reaction_delay=1.0, min_final_height=20.0)
    assert fuel.task is Task.MIN_FUEL and fuel.objective.state == "fuel_mass" and fuel.objective.at_end
    assert fuel.free_initial == () and fuel.controls.available_from == 1.0 and fuel.diagnosis.release_temperature is None
    assert fuel.constraints.final_bounds == {"z": (20.0, float("inf"))}
