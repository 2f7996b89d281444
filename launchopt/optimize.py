"""``launchopt.optimize(scenario)``: run the scenario's ``optimize:`` task.

A thin dispatcher from the scenario's :class:`~launchopt.settings.OptimizeSettings`
to the task registry :data:`launchopt.ocp.TASKS`; every task returns an
:class:`~launchopt.ocp.OptimizationResult` (``success`` only when Ipopt
converged and the re-simulation clears every constraint).
"""

from __future__ import annotations

import dataclasses

from .errors import ParameterError, ScenarioError
from .params import Scenario
from .params import require_scenario
from .settings import AUTO, OptimizeSettings, Task

__all__ = ["optimize"]


#: Task arguments named by their ``optimize:`` keys in error messages.
_KEYS = {
    "min_final_height": "optimize.final_height_min",
    "min_final_climb_rate": "optimize.final_vertical_speed_min",
    "max_envelope_temperature": "optimize.max_envelope_temperature",
    "reaction_delay": "optimize.reaction_delay",
    "min_burn": "optimize.min_burn",
    "intervals": "optimize.intervals",
    "burners_allowed": "optimize.burners_allowed",
    "fixed_times": "optimize.reaction_delay",
    "samples": "optimize.robust.samples",
}


def _with_horizon(scenario: Scenario, settings: OptimizeSettings) -> Scenario:
    """The scenario over the optimisation's flight (its simulation burn schedule is not used).

    ``horizon: auto`` (the default with obstacles): until the last obstacle is passed plus
    ``tail``, at most ``max_horizon``. A number: that fixed horizon. Not given and no
    obstacles: the simulation's duration.
    """
    if settings.horizon == AUTO and not scenario.obstacles:
        raise ScenarioError("horizon: auto runs until the last obstacle is passed, but there are no obstacles; give a time",
                            scenario.source, "optimize.horizon")
    burners = dataclasses.replace(scenario.burners, schedule=())
    if settings.auto_horizon(bool(scenario.obstacles)):
        duration, auto, tail = settings.max_horizon, True, settings.tail
    elif settings.horizon is not None:
        duration, auto, tail = float(settings.horizon), False, 0.0
    elif scenario.simulation.auto:  # simulation.duration: auto, optimize.horizon not given: the same rule
        return dataclasses.replace(scenario, burners=burners)
    else:
        return scenario
    try:
        simulation = dataclasses.replace(scenario.simulation, duration=duration, step=min(scenario.simulation.step, duration), auto=auto,
                                         tail=tail)
    except ParameterError as exc:  # e.g. a long horizon at a fine step: too many steps
        key = "optimize.max_horizon" if auto else "optimize.horizon"
        raise ScenarioError(f"{exc.message} (the flight of {key} {duration:g} s at simulation.step)", scenario.source, key) from None
    return dataclasses.replace(scenario, simulation=simulation, burners=burners)


def optimize(scenario: Scenario, task: Task | str | None = None):
    """Solve the scenario's optimisation task and verify it by re-simulation.

    Parameters
    ----------
    scenario : Scenario
        With ``obstacles:`` and an ``optimize:`` block (defaults apply without one).
    task : Task or str, optional
        Overrides ``optimize.task`` (a :class:`~launchopt.settings.Task` or its value).

    Returns
    -------
    launchopt.ocp.OptimizationResult

    Raises
    ------
    TypeError
        ``scenario`` is not a Scenario.
    """
    require_scenario(scenario, "optimize")
    from . import ocp

    settings = scenario.optimize or OptimizeSettings()
    if task is not None:
        try:
            task = Task(task)
        except ValueError:
            raise ScenarioError(f"expected one of {', '.join(t.value for t in Task)}, got {task!r}", scenario.source, "optimize.task") from None
        settings = dataclasses.replace(settings, task=task)
    try:
        return ocp.run_task(_with_horizon(scenario, settings), settings)
    except ParameterError as exc:  # a task-specific requirement on the scenario (e.g. burners for min_fuel)
        raise ScenarioError(exc.message, scenario.source, _KEYS.get(exc.field, exc.field)) from None
