"""``launchopt.optimize(scenario)``: run the scenario's ``optimize:`` task.

A thin dispatcher from the scenario's :class:`~launchopt.settings.OptimizeSettings`
to the tasks of :mod:`launchopt.ocp`; every task returns an
:class:`~launchopt.ocp.OptimizationResult` (``success`` only when Ipopt
converged and the re-simulation clears every constraint).
"""

from __future__ import annotations

import dataclasses

from .errors import ScenarioError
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
    common = {"max_envelope_temperature": settings.max_envelope_temperature, "intervals": settings.intervals}
    if settings.task is OptimizeTask.MIN_LAUNCH_TEMPERATURE:
        if settings.burners_allowed and not hasattr(ocp, "min_fuel"):
            raise ScenarioError("burners after release are not available for min_launch_temperature in this version", scenario.source, "optimize.burners_allowed")
        return ocp.min_launch_temperature(flight, flight.clearance, **common)
    if not hasattr(ocp, "min_fuel"):
        raise ScenarioError("task 'min_fuel' is not available in this version", scenario.source, "optimize.task")
    return ocp.min_fuel(  # pragma: no cover - wired when the task lands
        flight,
        flight.clearance,
        reaction_delay=settings.reaction_delay,
        min_final_height=settings.final_height_min,
        min_final_climb_rate=settings.final_vertical_speed_min,
        **common,
    )
