"""The Python API refuses wrong types with a TypeError naming the argument (issue 18); a bool is not a number.

Before: ``simulate(None | "path" | dict)``, ``optimize(None | "path")``, ``simulate_many(None, ...)``
and ``Burners(schedule=[dict])`` raised AttributeError from deep inside; ``simulate(sc, step=True)``
ran with a 1-s step and ``simulate_many(sc, {"wind.speed": [True]})`` at 1 m/s.
"""

from __future__ import annotations

import copy
import dataclasses

import numpy as np
import pytest

import launchopt
from launchopt import ScenarioError
from launchopt.errors import ParameterError
from launchopt.obstacles import Obstacle
from launchopt.params import Balloon, Burn, Burners, Launch, Method
from launchopt.settings import OptimizeSettings


@pytest.mark.parametrize("function", [launchopt.simulate, launchopt.optimize], ids=["simulate", "optimize"])
@pytest.mark.parametrize("value, hint", [(None, "load_scenario"), ("problems/daidzic_case_u.yaml", "load_scenario(path)"), ({}, "scenario_from_dict")],
                         ids=["none", "path", "dict"])
def test_not_a_scenario_is_a_type_error(function, value, hint):
    with pytest.raises(TypeError) as info:
        function(value)
    message = str(info.value)
    assert message.startswith(f"{function.__name__}: expected a launchopt.Scenario as 'scenario'") and hint in message


def test_simulate_many_without_a_scenario_or_a_mapping(case_u):
    with pytest.raises(TypeError, match="simulate_many: expected a launchopt.Scenario as 'scenario'"):
        launchopt.simulate_many(None, {"wind.speed": [1.0]})
    with pytest.raises(TypeError, match="as 'overrides'"):
        launchopt.simulate_many(case_u, [("wind.speed", 1.0)])


@pytest.mark.parametrize(
    "values, shown",
    [([True], "True"), (True, "True"), (np.array([True, False]), "True"), ([1.0, True], "True"), (["5"], "'5'"), ([None], "None"),
     ([1 + 2j], "(1+2j)")],
    ids=["bool_list", "bool_scalar", "bool_array", "bool_among_floats", "text", "none", "complex"],
)
def test_simulate_many_values_must_be_numbers(case_u, values, shown):
    with pytest.raises(TypeError, match=r"simulate_many: expected numbers \(SI\) for 'wind.speed', got") as info:
        launchopt.simulate_many(case_u, {"wind.speed": values})
    assert shown in str(info.value)


def test_simulate_many_takes_numpy_and_python_numbers(case_u):
    columns = launchopt.simulate_many(case_u, {"wind.speed": [np.float32(4.0), 5, np.int64(6)]}, jit=False)
    assert list(columns["wind.speed"]) == [4.0, 5.0, 6.0] and columns["success"].all()


@pytest.mark.parametrize("step", [True, False, "0.1", [0.1]])
def test_simulate_step_must_be_a_number(case_u, step):
    with pytest.raises(TypeError, match="simulate: expected a number \\[s\\] or None as 'step'"):
        launchopt.simulate(case_u, step=step)


def test_simulate_step_takes_a_numpy_number(case_u):
    assert launchopt.simulate(dataclasses.replace(case_u, simulation=dataclasses.replace(case_u.simulation, duration=2.0)),
                              method="rk4", step=np.float64(0.5)).step == 0.5


@pytest.mark.parametrize("method", [True, 4, 1.5])
def test_a_method_that_is_not_text_is_a_type_error(case_u, method):
    with pytest.raises(TypeError, match="method: expected one of cvodes, rk4, rk2, euler"):
        Method.parse(method)
    with pytest.raises(ParameterError):  # the scenario reader maps it to a key path
        Method.parse(method)


@pytest.mark.parametrize("schedule, where", [([{"start": 1.0, "end": 2.0}], "schedule[0]"), ({"start": 1.0}, "schedule"), (None, "schedule")])
def test_a_burn_schedule_must_hold_burns(schedule, where):
    with pytest.raises(TypeError) as info:
        Burners(count=1, schedule=schedule)
    assert isinstance(info.value, ParameterError) and info.value.field == where and "launchopt.params.Burn" in str(info.value)


def test_a_burn_schedule_given_as_a_list_is_kept_as_a_tuple():
    burners = Burners(count=1, schedule=[Burn(1.0, 2.0)])
    assert burners.schedule == (Burn(1.0, 2.0),) and hash(burners)


@pytest.mark.parametrize("value", [True, "3000", None, [3000.0]])
def test_a_dataclass_number_that_is_not_one_is_a_type_error(value):
    fields = dict(envelope_volume=3000.0, inert_mass=800.0, envelope_diameter=18.0, lift_coefficient=0.25,
                  drag_coefficient_lateral=0.7, drag_coefficient_vertical=0.5, virtual_mass_coefficient=0.25)
    with pytest.raises(TypeError) as info:
        Balloon(**{**fields, "envelope_volume": value})
    assert isinstance(info.value, ParameterError) and info.value.field == "envelope_volume"
    with pytest.raises(TypeError):
        Launch(envelope_temperature=True)


def test_bools_are_not_numbers_in_obstacles_and_settings():
    # obstacles._check and settings._number already refused bools: kept so.
    with pytest.raises(ParameterError):
        Obstacle("line", 150.0, 0.0, True)
    with pytest.raises(ParameterError):
        OptimizeSettings(horizon=True)
    with pytest.raises(ParameterError):
        OptimizeSettings(clearance_margin=False)


def test_load_scenario_needs_a_path():
    with pytest.raises(TypeError, match="load_scenario: expected the path of a scenario file"):
        launchopt.load_scenario(None)


def test_bools_are_not_numbers_in_a_study(case_u_path):
    from launchopt.scenario import read_yaml
    from launchopt.studies.spec import study_from_dict

    base = read_yaml(case_u_path)
    with pytest.raises(ScenarioError, match="boolean") as info:
        study_from_dict({**copy.deepcopy(base), "study": {"grid": {"wind.speed": [True]}}}, source="s.yaml")
    assert info.value.key_path == "study.grid.wind.speed[0]"
    with pytest.raises(ScenarioError, match="boolean"):
        study_from_dict({**copy.deepcopy(base), "study": {"grid": {"wind.speed": {"start": 0, "stop": True, "num": 2}}}}, source="s.yaml")
    monte_carlo = {"samples": 4, "seed": 1, "distributions": {"balloon.lift_coefficient": {"uniform": [False, 0.3]}}}
    with pytest.raises(ScenarioError, match="boolean"):
        study_from_dict({**copy.deepcopy(base), "study": {"monte_carlo": monte_carlo}}, source="s.yaml")
