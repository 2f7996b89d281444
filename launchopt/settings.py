"""Settings of the optimisation tasks (the ``optimize:`` block of a scenario), in SI, and the integration methods.

:class:`Method` lives here, not in :mod:`launchopt.params`, so that the command line's parser
(the choices of ``--method``) needs neither CasADi nor NumPy; ``launchopt.params.Method`` is this class.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import Enum
from typing import TYPE_CHECKING

from .checks import check_range
from .errors import ParameterError, ParameterTypeError, brief

if TYPE_CHECKING:  # the type only: launchopt.uncertainty is a leaf module, imported by the reader
    from .uncertainty import Uncertainty

__all__ = ["Method", "Task", "OptimizeTask", "OptimizeSettings", "RobustMethod", "RobustSettings", "AUTO", "MIN_VERIFICATION_SAMPLES"]

#: ``optimize.horizon: auto``: the flight lasts until the last obstacle is passed (plus ``tail``).
AUTO = "auto"


class Method(str, Enum):
    """Integration method of a simulation."""

    CVODES = "cvodes"  #: SUNDIALS CVODES (BDF/Adams, adaptive), through CasADi
    RK4 = "rk4"  #: classical fourth-order Runge-Kutta, fixed step
    RK2 = "rk2"  #: second-order midpoint Runge-Kutta, fixed step (the paper's)
    EULER = "euler"  #: forward Euler, fixed step

    @classmethod
    def parse(cls, value: "str | Method") -> "Method":
        """Return the Method named ``value``; ValueError lists the valid names."""
        if isinstance(value, Method):
            return value
        if not isinstance(value, str):
            raise ParameterTypeError("method", f"expected one of {', '.join(m.value for m in cls)}, got {type(value).__name__} {brief(value)}")
        try:
            return cls(str(value).lower())
        except ValueError:
            valid = ", ".join(m.value for m in cls)
            raise ParameterError("method", f"expected one of {valid}, got {value!r}") from None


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


class RobustMethod(str, Enum):
    """How ``optimize.robust`` treats the ``uncertainty:`` block (README, "Plans that hold under uncertainty")."""

    WORST_CASE = "worst_case"  #: clear every value in the bounds of the uncertain values
    CHANCE = "chance"  #: P(strike) <= risk over their distributions


#: The fewest launches of the Monte Carlo that verifies a robust answer.
MIN_VERIFICATION_SAMPLES = 10_000


@dataclass(frozen=True)
class RobustSettings:
    """The ``optimize.robust`` block: one decision that holds for every uncertain value (or all but ``risk``).

    Attributes
    ----------
    method : RobustMethod
        worst_case or chance.
    risk : float or None
        chance: the largest P(strike) allowed (required); worst_case: not used. [-]
    confidence : float
        Of the Wilson interval of the verification's P(strike). [-]
    samples : int
        Launches of the verification Monte Carlo (and of the chance design sample). [-]
    seed : int
        Of every random draw (design and verification streams are independent children of it).
    """

    method: RobustMethod = RobustMethod.WORST_CASE
    risk: float | None = None
    confidence: float = 0.95
    samples: int = MIN_VERIFICATION_SAMPLES
    seed: int = 0

    def __post_init__(self):
        if not isinstance(self.method, RobustMethod):
            raise ParameterError("method", f"expected one of {', '.join(m.value for m in RobustMethod)}, got {self.method!r}")
        if self.method is RobustMethod.CHANCE and self.risk is None:
            raise ParameterError("risk", "the chance method needs the largest P(strike) allowed, such as risk: 0.01")
        if self.risk is not None:
            if self.method is RobustMethod.WORST_CASE:
                raise ParameterError("risk", "worst_case clears every value in the bounds; risk is the chance method's")
            _number("risk", self.risk, 1e-4, 0.5, "")
        if isinstance(self.confidence, bool) or not isinstance(self.confidence, (int, float)) or not 0.5 <= self.confidence < 1.0:
            raise ParameterError("confidence", f"expected a confidence level in [0.5, 1) such as 0.95, got {self.confidence!r}")
        if isinstance(self.samples, bool) or not isinstance(self.samples, int) or not MIN_VERIFICATION_SAMPLES <= self.samples <= 1_000_000:
            raise ParameterError("samples", f"expected a whole number in [{MIN_VERIFICATION_SAMPLES}, 1000000], got {self.samples!r}")
        if isinstance(self.seed, bool) or not isinstance(self.seed, int) or not 0 <= self.seed < 2**63:
            raise ParameterError("seed", f"expected a whole number >= 0, got {self.seed!r}")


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
    robust: RobustSettings | None = None  #: one decision for every uncertain value (``optimize.robust``), or None
    uncertainty: "Uncertainty | None" = None  #: the scenario's ``uncertainty:`` block, which ``robust`` reads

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
        if self.robust is not None and not isinstance(self.robust, RobustSettings):
            raise ParameterError("robust", f"expected RobustSettings, got {self.robust!r}")
        if self.robust is not None and self.uncertainty is None:
            raise ParameterError("robust", "a robust task needs the uncertain values: add an uncertainty: block such as "
                                 "{wind.speed: {interval: [9 kn, 13 kn]}}")

    def auto_horizon(self, has_obstacles: bool) -> bool:
        """Whether the flight's end is the passing of the last obstacle (explicit auto, or the default with obstacles)."""
        return self.horizon == AUTO or (self.horizon is None and has_obstacles)
