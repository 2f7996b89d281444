"""``launchopt.optimize(scenario)``: run the scenario's ``optimize:`` task.

A thin dispatcher from the scenario's :class:`~launchopt.settings.OptimizeSettings`
to the tasks of :mod:`launchopt.ocp`; every task returns an
:class:`~launchopt.ocp.OptimizationResult` (``success`` only when Ipopt
converged and the re-simulation clears every constraint).
"""

from __future__ import annotations

import dataclasses

from .errors import ParameterError, ScenarioError
from .params import Scenario
from .settings import OptimizeSettings, OptimizeTask

__all__ = ["optimize"]


def _with_horizon(scenario: Scenario, settings: OptimizeSettings) -> Scenario:
    """The scenario over the optimisation horizon (its simulation burn schedule is not used)."""
    if settings.horizon is None:
        return scenario
    simulation = dataclasses.replace(scenario.simulation, duration=settings.horizon, step=min(scenario.simulation.step, settings.horizon))
    burners = dataclasses.replace(scenario.burners, schedule=())
    return dataclasses.replace(scenario, simulation=simulation, burners=burners)


def optimize(scenario: Scenario, task: OptimizeTask | str | None = None):
    """Solve the scenario's optimisation task and verify it by re-simulation.

    Parameters
    ----------
    scenario : Scenario
        With ``obstacles:`` and an ``optimize:`` block (defaults apply without one).
    task : {"min_launch_temperature", "min_fuel"}, optional
        Overrides ``optimize.task``.

    Returns
    -------
    launchopt.ocp.OptimizationResult
    """
    from . import ocp

    settings = scenario.optimize or OptimizeSettings()
    if task is not None:
        try:
            task = OptimizeTask(task)
        except ValueError:
            raise ScenarioError(f"expected one of {', '.join(t.value for t in OptimizeTask)}, got {task!r}", scenario.source, "optimize.task") from None
        settings = dataclasses.replace(settings, task=task)
    flight = _with_horizon(scenario, settings)
    common = {
        "max_envelope_temperature": settings.max_envelope_temperature,
        "intervals": settings.intervals,
        "reaction_delay": settings.reaction_delay,
        "min_final_height": settings.final_height_min,
        "min_final_climb_rate": settings.final_vertical_speed_min,
        "min_burn": settings.min_burn,
    }
    try:
        if settings.task is OptimizeTask.MIN_LAUNCH_TEMPERATURE:
            return ocp.min_launch_temperature(flight, flight.clearance, burners_allowed=settings.burners_allowed, **common)
        return ocp.min_fuel(flight, flight.clearance, **common)
    except ParameterError as exc:  # a task-specific requirement on the scenario (e.g. burners for min_fuel)
        raise ScenarioError(exc.message, scenario.source, exc.field) from None
