"""A task as a specification: what is minimised, what is decided, what must hold, and the flight that diagnoses it.

A :class:`Specification` says *what* a task is; :func:`launchopt.ocp.driver.solve`
runs every one the same way (guess -> phases -> build -> solve -> verify ->
diagnose -> result) with the :class:`SolveOptions` saying *how*. The tasks of
:mod:`launchopt.ocp.tasks` are each a function that checks its arguments and
returns a specification.

- the **objective**: a state at the release or at the end (:class:`~launchopt.ocp.launch.Objective`);
- the **free initial states**: release values the NLP chooses (``("Tg",)``: the
  release temperature), within the constraints' temperature range;
- the **controls**: the burner fraction q(t) as a decision (:class:`Controls`), or none;
- the **constraints**: the ground, every flight's obstacles and margin, the
  never-exceed temperature and terminal requirements (:class:`Constraints`);
- the **diagnosis flight**: the flight that does the most the decisions allow
  (:class:`Diagnosis`). It is the initial guess (it drifts furthest, so it
  crosses first every obstacle edge any other flight reaches) and, when Ipopt
  fails, the judge: if even it violates a constraint, the problem is infeasible.

A specification holds one :class:`Flight` or several: several flights (the
scenarios of a robust task, e.g. one release for three winds) share the free
initial states, each with its own scenario, obstacles, phases and verification;
the objective reads the first flight.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any, Mapping

from ..obstacles import ClearanceRequirement
from ..params import Scenario
from ..settings import Task
from .collocation import CollocationMethod, CollocationScheme, collocation_scheme
from .objective import DEFAULT_IPOPT_OPTIONS, Objective
from .plan import DEFAULT_MIN_BURN, DEFAULT_PLAN_RESOLUTION
from .solution import celsius
from .verify import HEIGHT_TOLERANCE

__all__ = ["DEFAULT_SMOOTH_ABS", "Flight", "Controls", "Constraints", "Diagnosis", "Words", "Specification", "SolveOptions"]

#: Smoothing of |v| v in the NLP, v sqrt(v^2 + eps^2): its error is below eps^2 / 2 = 5e-7 (m/s)^2,
#: a vertical acceleration of ~5e-9 m/s^2 for case U, about 1e-5 m of height over 60 s. [m/s]
DEFAULT_SMOOTH_ABS = 1e-3


@dataclass(frozen=True)
class Flight:
    """One flight of a task: the scenario flown and the obstacles it must clear.

    The scenario gives the release state, the model's parameters and the
    planned flight (``simulation.duration``, with ``simulation.auto`` the
    longest one, ending once the last obstacle of ``clearance`` is passed);
    its own burn schedule is not used.
    """

    scenario: Scenario
    clearance: ClearanceRequirement


@dataclass(frozen=True)
class Controls:
    """The burner fraction q in [0, 1] of the installed power as a decision, held over each interval.

    ``available_from`` is the reaction delay: q = 0 before it (a fixed-time phase boundary). [s]
    """

    available_from: float = 0.0


@dataclass(frozen=True)
class Constraints:
    """What every flight must meet besides the ground (z >= 0 after release) and its obstacles."""

    max_temperature: float  #: never-exceed envelope temperature; ambient <= T_g <= it all along [K]
    final: tuple[tuple[str, float, float], ...] = ()  #: terminal requirements (state, lower, upper) [SI]

    @property
    def final_bounds(self) -> dict[str, tuple[float, float]]:
        """The terminal requirements as ``{state: (lower, upper)}``."""
        return {name: (low, high) for name, low, high in self.final}

    def final_minimum(self, state: str) -> float | None:
        """The least final value of ``state`` required, if any. [SI]"""
        return next((low for name, low, _ in self.final if name == state), None)


@dataclass(frozen=True)
class Diagnosis:
    """The flight that does the most the decisions allow.

    Released at ``release_temperature`` (None: each flight's own release) and,
    with controls, with the burners heating as hard as the never-exceed
    temperature allows from their availability on
    (:func:`~launchopt.ocp.schedule.hottest_schedule`).
    """

    release_temperature: float | None = None

    def scenario(self, scenario: Scenario) -> Scenario:
        """``scenario`` released as this flight is."""
        if self.release_temperature is None:
            return scenario
        return replace(scenario, launch=replace(scenario.launch, envelope_temperature=self.release_temperature))


@dataclass(frozen=True)
class Words:
    """How a task's answer is worded in messages (``str.format`` templates).

    ``answer`` and ``value`` get ``value`` (the optimum in SI) and ``celsius``
    (it in degC, for a temperature); ``nothing`` gets ``limit`` (the
    never-exceed temperature in degC).
    """

    answer: str  #: "minimum release temperature {value:.3f} K ({celsius})"
    value: str  #: "{value:.3f} K": what Ipopt converged to
    nothing: str  #: "no release temperature up to {limit} clears": the diagnosis failed

    def of(self, template: str, value: float) -> str:
        return template.format(value=value, celsius=celsius(value))


@dataclass(frozen=True)
class Specification:
    """A task: see the module notes.

    Attributes
    ----------
    task : Task
        Which task this is (the results' ``task``).
    objective : Objective
        What is minimised (on the first flight).
    flights : tuple of Flight
        The flights (one, or several sharing the free initial states).
    constraints : Constraints
        The never-exceed temperature and terminal requirements.
    words : Words
        How the answer is worded.
    free_initial : tuple of str
        States whose release value is a decision (in the temperature range for T_g).
    controls : Controls or None
        The burners as decisions, or off.
    diagnosis : Diagnosis
        The flight that does the most the decisions allow.
    fuel_weight : float
        Weight of the objective's tie-break (:attr:`Objective.tie_break`). [objective unit/kg]
    """

    task: Task
    objective: Objective
    flights: tuple[Flight, ...]
    constraints: Constraints
    words: Words
    free_initial: tuple[str, ...] = ()
    controls: Controls | None = None
    diagnosis: Diagnosis = Diagnosis()
    fuel_weight: float = 0.0

    def __post_init__(self):
        if not self.flights:
            raise ValueError("a specification needs at least one flight")

    @property
    def reaction_delay(self) -> float:
        """Burners off before this time (0 without controls). [s]"""
        return 0.0 if self.controls is None else self.controls.available_from

    def flight_words(self) -> str:
        """The diagnosis flight in words: ``"the flight released at 120.00 degC with full burners from 1 s"``."""
        words = "the flight"
        if self.diagnosis.release_temperature is not None:
            words += f" released at {celsius(self.diagnosis.release_temperature)}"
        if self.controls is not None:
            words += f" with full burners from {self.reaction_delay:g} s"
        return words

    def effort_words(self) -> str:
        """What the diagnosis flight does, after "even": ``"at 120.00 degC"`` or ``"with full burners from 1 s and ..."``."""
        limit = celsius(self.constraints.max_temperature)
        if self.controls is None:
            return f"at {celsius(self.diagnosis.release_temperature or self.constraints.max_temperature)}"
        return f"with full burners from {self.reaction_delay:g} s and T_g held at {limit}"


@dataclass(frozen=True)
class SolveOptions:
    """How every task is transcribed, solved and verified.

    Attributes
    ----------
    intervals : int
        Collocation intervals over a fixed horizon; with an auto horizon, per 60 s of flight.
    method, degree
        Collocation roots and points per interval.
    smooth_abs : float
        Smoothing of |v| v in the NLP (:class:`launchopt.model.ModelOptions`). [m/s]
    tolerance : float
        Height tolerance of the verification. [m]
    ipopt_options : mapping
        Extra Ipopt options, each overriding :data:`~launchopt.ocp.launch.DEFAULT_IPOPT_OPTIONS`.
    min_burn, plan_resolution : float
        Shortest burn and time grid of the pilot plan (with controls). [s]
    """

    intervals: int = 60
    method: CollocationMethod | str = CollocationMethod.LEGENDRE
    degree: int = 3
    smooth_abs: float = DEFAULT_SMOOTH_ABS
    tolerance: float = HEIGHT_TOLERANCE
    ipopt_options: Mapping[str, Any] | None = None
    min_burn: float = DEFAULT_MIN_BURN
    plan_resolution: float = DEFAULT_PLAN_RESOLUTION

    @property
    def scheme(self) -> CollocationScheme:
        return collocation_scheme(self.method, self.degree)

    @property
    def solver_options(self) -> tuple[tuple[str, Any], ...]:
        """Ipopt options, the defaults overridden by ``ipopt_options``, in hashable form (part of the solver cache key)."""
        return tuple(sorted({**DEFAULT_IPOPT_OPTIONS, **dict(self.ipopt_options or {})}.items()))
