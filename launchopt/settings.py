"""Settings of the optimisation tasks (the ``optimize:`` block of a scenario), in SI."""

from __future__ import annotations

from dataclasses import dataclass
from enum import Enum

from .checks import check_range
from .errors import ParameterError

__all__ = ["Task", "OptimizeTask", "OptimizeSettings", "AUTO"]

#: ``optimize.horizon: auto``: the flight lasts until the last obstacle is passed (plus ``tail``).
AUTO = "auto"


class Task(str, Enum):
    """What :func:`launchopt.optimize` answers: the one list of optimisation tasks.

    The ``optimize.task`` setting, the results' ``task``, the study tasks
    beside ``simulate`` and the choices of ``launchopt optimize --task`` are
    these members. Each one's specification is in :data:`launchopt.ocp.tasks.TASKS`:
    a new task is a member here and its entry there.
    """

    MIN_LAUNCH_TEMPERATURE = "min_launch_temperature"
    MIN_FUEL = "min_fuel"

    @property
    def description(self) -> str:
        """What it answers, in one line (help texts)."""
        return _DESCRIPTIONS[self]


_DESCRIPTIONS = {
    Task.MIN_LAUNCH_TEMPERATURE: "least release temperature that clears the ground and obstacles",
    Task.MIN_FUEL: "least propane burnt by a burner schedule that clears everything",
}

#: The name :mod:`launchopt.schema` and :mod:`launchopt.scenario` import (the same enum).
OptimizeTask = Task


def _number(name: str, value, low: float, high: float, unit: str) -> None:
    check_range(name, value, low, high, unit)


@dataclass(frozen=True)
class OptimizeSettings:
    """The ``optimize:`` block: task, horizon, discretisation and requirements."""

    task: Task = Task.MIN_LAUNCH_TEMPERATURE
    #: A number: a fixed horizon [s]. ``"auto"``: until the last obstacle is passed, plus ``tail``, at most
    #: ``max_horizon``. None (not given): auto when there are obstacles, else the simulation duration.
    horizon: float | str | None = None
    #: Collocation intervals over a fixed horizon; with an auto horizon, per 60 s of flight (at least this many).
    intervals: int = 60
    clearance_margin: float = 0.0  #: height kept above every obstacle. [m]
    max_envelope_temperature: float | None = None  #: None: thermal.never_exceed_temperature. [K]
    reaction_delay: float = 0.0  #: burners unavailable before this time after release. [s]
    min_burn: float = 1.0  #: shortest burn of the pilot burn plan. [s]
    burners_allowed: bool = False  #: min_launch_temperature: may the burners be used after release?
    final_height_min: float | None = None  #: optional terminal requirement. [m]
    final_vertical_speed_min: float | None = None  #: optional terminal requirement. [m/s]
    tail: float = 0.0  #: auto horizon: time flown after passing the last obstacle (ground checked over it). [s]
    max_horizon: float = 600.0  #: auto horizon: the longest flight; an obstacle not passed by then is not reached. [s]

    def __post_init__(self):
        if not isinstance(self.task, Task):
            raise ParameterError("task", f"expected one of {', '.join(t.value for t in Task)}, got {self.task!r}")
        if isinstance(self.horizon, str):
            if self.horizon != AUTO:
                raise ParameterError("horizon", f"expected a time or auto, got {self.horizon!r}")
        elif self.horizon is not None:
            _number("horizon", self.horizon, 1.0, 3600.0, "s")
        _number("tail", self.tail, 0.0, 3600.0, "s")
        _number("max_horizon", self.max_horizon, 1.0, 3600.0, "s")
        if isinstance(self.intervals, bool) or not isinstance(self.intervals, int) or not 4 <= self.intervals <= 2000:
            raise ParameterError("intervals", f"expected a whole number in [4, 2000], got {self.intervals!r}")
        _number("clearance_margin", self.clearance_margin, 0.0, 1000.0, "m")
        if self.max_envelope_temperature is not None:
            _number("max_envelope_temperature", self.max_envelope_temperature, 250.0, 600.0, "K")
        _number("reaction_delay", self.reaction_delay, 0.0, 600.0, "s")
        _number("min_burn", self.min_burn, 0.0, 600.0, "s")
        if not isinstance(self.burners_allowed, bool):
            raise ParameterError("burners_allowed", f"expected true or false, got {self.burners_allowed!r}")
        if self.final_height_min is not None:
            _number("final_height_min", self.final_height_min, 0.0, 10000.0, "m")
        if self.final_vertical_speed_min is not None:
            _number("final_vertical_speed_min", self.final_vertical_speed_min, -20.0, 20.0, "m/s")

    def auto_horizon(self, has_obstacles: bool) -> bool:
        """Whether the flight's end is the passing of the last obstacle (explicit auto, or the default with obstacles)."""
        return self.horizon == AUTO or (self.horizon is None and has_obstacles)
