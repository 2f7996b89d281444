"""What a study computes at each point: a registry of tasks and of events.

A task is a plain function ``task(scenario, options) -> result`` where
``result`` is a dict with ``success`` (bool), ``status`` (str), ``message``
(str) and ``summary`` (a JSON-ready dict of figures, nested dicts allowed).
Tasks are named in the registry by ``"module:function"`` (or
``"module:function:argument"``, the function then called with the argument
first) so a worker process or a Dask worker imports the function itself;
nothing is registered at run time. ``simulate`` runs :func:`launchopt.simulate`;
every optimisation task (each member of :class:`launchopt.settings.Task`) runs
:func:`launchopt.optimize` with the scenario's ``optimize:`` block (one built
solver per process serves every point).

An event is a yes/no question about one point's flat summary (the columns of
``results.csv``): ``ground_contact``, and ``obstacle_struck`` (the flight passes
an obstacle of the scenario below its height). A Monte Carlo study estimates
the probability of one.
"""

from __future__ import annotations

import difflib
import functools
import importlib
from dataclasses import dataclass, field
from typing import Any, Callable, Mapping

from ..errors import ScenarioError
from ..params import Method
from ..settings import Task

__all__ = ["OptionKey", "TaskSpec", "Event", "TASKS", "EVENTS", "task_spec", "load_task", "parse_options", "simulate_task", "optimize_task"]

TaskFunction = Callable[[Any, Mapping[str, Any]], dict]


@dataclass(frozen=True)
class OptionKey:
    """A task option: its SI unit ("" dimensionless), or its valid choices."""

    unit: str = ""
    choices: tuple[str, ...] = ()


@dataclass(frozen=True)
class TaskSpec:
    """A study task.

    Attributes
    ----------
    name : str
        Name used in ``study.task``.
    target : str or None
        ``"module:function"`` (or ``"module:function:argument"``) of the task function; None while not available.
    options : mapping of str to OptionKey
        The keys ``study.options`` may hold, with their SI units or choices.
    events : tuple of str
        Events (:data:`EVENTS`) its results can answer.
    description : str
        One line for help texts.
    """

    name: str
    target: str | None
    options: Mapping[str, OptionKey] = field(default_factory=dict)
    events: tuple[str, ...] = ()
    description: str = ""

    @property
    def available(self) -> bool:
        return self.target is not None


@dataclass(frozen=True)
class Event:
    """A yes/no question on a flat summary; ``test`` returns None when it cannot tell."""

    name: str
    description: str
    test: Callable[[Mapping[str, Any]], bool | None]


def _ground_contact(flat: Mapping[str, Any]) -> bool | None:
    if "max_height_m" not in flat:  # not a simulation summary
        return None
    return flat.get("ground_contact_time_s") is not None


def _obstacle_struck(flat: Mapping[str, Any]) -> bool | None:
    value = flat.get("obstacle_struck")
    return None if value is None else bool(value)


EVENTS: dict[str, Event] = {
    "ground_contact": Event("ground_contact", "the basket touches the ground after lift-off within the horizon", _ground_contact),
    "obstacle_struck": Event("obstacle_struck", "the flight passes an obstacle below its height", _obstacle_struck),
}

TASKS: dict[str, TaskSpec] = {
    "simulate": TaskSpec(
        "simulate",
        "launchopt.studies.tasks:simulate_task",
        options={"method": OptionKey(choices=tuple(m.value for m in Method)), "step": OptionKey(unit="s")},
        events=("ground_contact", "obstacle_struck"),
        description="simulate the launch; the summary of launchopt simulate",
    ),
    **{task.value: TaskSpec(task.value, f"launchopt.studies.tasks:optimize_task:{task.value}",
                            description=f"{task.description} (launchopt optimize)") for task in Task},
}


def task_spec(name: Any, source: str | None = None, where: str = "study.task") -> TaskSpec:
    """The registered, available task ``name``.

    Raises
    ------
    ScenarioError
        Unknown task (valid ones listed) or a task not available yet.
    """
    available = ", ".join(n for n, t in TASKS.items() if t.available)
    spec = TASKS.get(name) if isinstance(name, str) else None
    if spec is None:
        close = difflib.get_close_matches(str(name), list(TASKS), n=1, cutoff=0.6)
        hint = f"did you mean {close[0]!r}? " if close else ""
        raise ScenarioError(f"unknown task {name!r}; {hint}valid tasks: {', '.join(TASKS)}", source, where)
    if not spec.available:
        raise ScenarioError(
            f"task {name!r} is not available yet (it comes with the optimal-control module); available: {available}", source, where
        )
    return spec


def load_task(target: str) -> TaskFunction:
    """Import the task function named ``"module:function"``; ``"module:function:argument"`` binds its first argument."""
    module_name, _, rest = target.partition(":")
    attribute, _, argument = rest.partition(":")
    function = getattr(importlib.import_module(module_name), attribute)
    return functools.partial(function, argument) if argument else function


def parse_options(spec: TaskSpec, raw: Any, source: str | None, where: str = "study.options") -> dict[str, Any]:
    """Validate ``study.options`` for ``spec``; quantities become SI floats."""
    from ..units import to_si

    if raw is None:
        return {}
    if not isinstance(raw, Mapping):
        raise ScenarioError(f"expected a mapping of task options, got {raw!r}", source, where)
    options: dict[str, Any] = {}
    for key, value in raw.items():
        if key not in spec.options:
            valid = ", ".join(spec.options) or "none"
            raise ScenarioError(f"unknown option {key!r} of task {spec.name!r}; valid options: {valid}", source, f"{where}.{key}")
        option = spec.options[key]
        if option.choices:
            if not isinstance(value, str) or value.lower() not in option.choices:
                raise ScenarioError(f"expected one of {', '.join(option.choices)}, got {value!r}", source, f"{where}.{key}")
            options[key] = value.lower()
            continue
        try:
            options[key] = to_si(value, option.unit or "")
        except ValueError as exc:
            raise ScenarioError(str(exc), source, f"{where}.{key}") from None
    return options


def simulate_task(scenario, options: Mapping[str, Any]) -> dict:
    """Task ``simulate``: :func:`launchopt.simulate` and its summary.

    Parameters
    ----------
    scenario : Scenario
        The point's scenario.
    options : mapping
        ``method`` (default the scenario's) and ``step`` [s].

    Returns
    -------
    dict
        ``success`` True (the integration ran; a launch that does not lift off
        is a successful answer with status ``no_liftoff``), the trajectory's
        ``status`` and ``message``, and its ``summary``.
    """
    from ..simulate import simulate

    trajectory = simulate(scenario, method=options.get("method"), step=options.get("step"))
    summary = trajectory.summary()
    if scenario.obstacles:
        struck, unreached = [], []
        for obstacle in scenario.obstacles:
            tightest = obstacle.clearance(trajectory.x, trajectory.z)  # no margin: the obstacle itself
            if tightest is None:
                unreached.append(obstacle.name)
            elif tightest.slack < 0.0:
                struck.append(obstacle.name)
        # Struck: yes if any obstacle was passed below its top; unknown (None, an unanswered
        # trial) if none was struck but some lie beyond the flight's reach within the horizon.
        summary["obstacle_struck"] = True if struck else (None if unreached else False)
        summary["obstacles_struck"] = ", ".join(struck)
        summary["obstacles_not_reached"] = ", ".join(unreached)
    return {"success": True, "status": summary["status"], "message": summary["message"], "summary": summary}


def optimize_task(task: str, scenario, options: Mapping[str, Any]) -> dict:
    """An optimisation task (``task``, a :class:`~launchopt.settings.Task` value): :func:`launchopt.optimize`
    with the scenario's optimize block.

    ``success`` is the result's: Ipopt converged and the re-simulation clears
    everything; an infeasible point is a record with success False. The
    summary's ``solver`` is ``nlp``.
    """
    from ..optimize import optimize

    result = optimize(scenario, task=task)
    summary = {**result.summary(), "solver": "nlp"}  # the column that tells it from launchopt.studies.shooting's rows
    return {"success": bool(result.success), "status": summary["status"], "message": summary["message"], "summary": summary}
