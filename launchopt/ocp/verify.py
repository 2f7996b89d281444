"""Verification: re-simulate a launch and check every constraint on a fine grid.

The collocation NLP enforces its constraints only at its nodes and
collocation points, on polynomials. The judge is the integrator:
:func:`verify_launch` re-simulates with :func:`launchopt.simulate` (cvodes,
rtol = atol = 1e-10 and a 0.01 s output step by default) and checks, on every
sample,

- the ground: z >= 0 over the whole horizon after release;
- each obstacle: its requirement (height + margin for a block) wherever x is
  over its span (a line at the instant x crosses it, interpolated between
  samples), measured by the obstacle itself
  (:meth:`~launchopt.obstacles.ClearanceObstacle.clearance`, its tightest point);
- the envelope: T_g <= the never-exceed temperature;
- optional terminal requirements: z(T) >= a least final height and
  v_z(T) >= a least final climb rate.

:func:`check_flight` does the checking on any sampled flight; the
re-simulation of a burner fraction q(t) that is not a schedule of whole
burners is :func:`launchopt.ocp.schedule.verify_schedule`.

The re-simulation stops at the first ground contact (``ground.after_contact``
is set to ``stop``: the penalty ground model would make the balloon bounce).
The flight the NLP describes does not stop (its ODE has no ground), so after
a contact the check goes on with the same model integrated past the ground
(:func:`launchopt.ocp.flight.free_flight`): the depth below ground is then
the violation, in metres, and obstacles further on are still checked.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from enum import Enum

import numpy as np

from ..errors import SolverError
from ..integrate import passing_end, step_controls
from ..integrate.span import crossing_time
from ..model import model_options, build_model
from ..obstacles import ClearanceRequirement
from ..params import AfterContact, Scenario
from ..simulate import simulate
from ..trajectory import SimulationStatus, Trajectory
from .flight import free_flight

__all__ = [
    "CheckKind",
    "ConstraintCheck",
    "Verification",
    "check_flight",
    "check_columns",
    "verify_launch",
    "HEIGHT_TOLERANCE",
    "TEMPERATURE_TOLERANCE",
    "CLIMB_RATE_TOLERANCE",
]

#: Default tolerance on every height constraint in the re-simulation: 1 cm, two orders of magnitude
#: below what a pilot can judge and far above the collocation error of a converged optimum. [m]
HEIGHT_TOLERANCE = 0.01
#: Default tolerance on the never-exceed temperature (Ipopt may relax bounds by ~1e-8 relative). [K]
TEMPERATURE_TOLERANCE = 1e-3
#: Default tolerance on the final climb rate (1 mm/s: invisible on a variometer). [m/s]
CLIMB_RATE_TOLERANCE = 1e-3


class CheckKind(str, Enum):
    """Which constraint a check is."""

    GROUND = "ground"
    OBSTACLE = "obstacle"
    TEMPERATURE = "temperature"
    FINAL_HEIGHT = "final_height"  #: z at the horizon (a height check)
    FINAL_CLIMB_RATE = "final_climb_rate"  #: v_z at the horizon, in m/s (not a height check)


_HEIGHT_KINDS = (CheckKind.GROUND, CheckKind.OBSTACLE, CheckKind.FINAL_HEIGHT)


@dataclass(frozen=True)
class ConstraintCheck:
    """One constraint measured on the re-simulated flight.

    Attributes
    ----------
    name : str
        ``"ground"``, the obstacle's name, or ``"envelope temperature"``.
    kind : CheckKind
        What it is.
    required : float
        Least height [m] (ground, final height; for an obstacle, its
        requirement at the flight's tightest point over it, or its highest
        when not reached), highest temperature [K] or least final climb rate [m/s].
    achieved : float or None
        The flight's height at its tightest point over the obstacle (for a
        block, the least height over the span) [m] (for the ground: the least
        while descending, or the lowest point if below ground), or the highest temperature [K];
        None when the flight never reaches the obstacle within the horizon
        (for the ground: never descends).
    violation : float
        How far ``achieved`` is on the wrong side of ``required`` (0 if on
        the right side; inf if the flight is not finite). [m] or [K]
    passed : bool
        ``violation`` within the tolerance.
    where : str
        Where it applies, in words (e.g. ``"at 150 m"``).
    """

    name: str
    kind: CheckKind
    required: float
    achieved: float | None
    violation: float
    passed: bool
    where: str = ""

    @property
    def slack(self) -> float:
        """achieved - required for heights, required - achieved for temperature (inf if not reached)."""
        if self.achieved is None:
            return math.inf
        return self.required - self.achieved if self.kind is CheckKind.TEMPERATURE else self.achieved - self.required

    def describe(self) -> str:
        """The check in plain words, with its numbers."""
        if self.kind is CheckKind.TEMPERATURE:
            return f"envelope temperature reaches {self.achieved:.2f} K for at most {self.required:.2f} K"
        if self.kind is CheckKind.FINAL_HEIGHT:
            return f"final height {self.achieved:.2f} m for at least {self.required:.2f} m"
        if self.kind is CheckKind.FINAL_CLIMB_RATE:
            return f"final climb rate {self.achieved:.3f} m/s for at least {self.required:.3f} m/s"
        if self.kind is CheckKind.GROUND and self.achieved is None:
            return "ground: the balloon never descends after release"
        if self.achieved is None:
            return f"{self.name} {self.where}: not reached within the horizon (lengthen optimize.horizon to check it)"
        if self.kind is CheckKind.GROUND:
            if self.achieved < 0.0:
                return f"ground: the flight goes {-self.achieved:.2g} m below the ground"
            return f"ground: lowest height while descending {self.achieved:.3f} m (slack {self.slack:+.1e} m)"
        return (
            f"{self.name} {self.where} needs {self.required:.2f} m; the flight is at {self.achieved:.2f} m there "
            f"(slack {self.slack:+.1e} m)"
        )


@dataclass(frozen=True)
class Verification:
    """Result of re-simulating a launch against its constraints.

    Attributes
    ----------
    clears : bool
        Every check passed within its tolerance.
    max_violation : float
        Worst height violation over the ground, the obstacles and the final
        height, 0 when none. [m]
    temperature_violation : float
        Excess of the envelope temperature over the never-exceed value, 0 when none. [K]
    tolerance : float
        Height tolerance applied. [m]
    temperature_tolerance : float
        Temperature tolerance applied. [K]
    checks : tuple of ConstraintCheck
        Ground, then obstacles in order, then temperature.
    trajectory : Trajectory or None
        The re-simulation by :func:`launchopt.simulate` (None if it failed).
    t, x, z : numpy.ndarray
        The judged samples over the whole horizon (the simulation, continued
        past a ground contact). [s], [m], [m]
    continued_from : float or None
        Time the simulation stopped at a ground contact and the ground-free
        continuation began. [s]
    message : str
        Plain-words verdict.
    climb_rate_violation : float
        Shortfall of the final climb rate, 0 when none or not required. [m/s]
    """

    clears: bool
    max_violation: float
    temperature_violation: float
    tolerance: float
    temperature_tolerance: float
    checks: tuple[ConstraintCheck, ...]
    trajectory: Trajectory | None
    t: np.ndarray
    x: np.ndarray
    z: np.ndarray
    continued_from: float | None
    message: str
    climb_rate_violation: float = 0.0

    def check(self, name: str) -> ConstraintCheck | None:
        """The check named ``name`` (an obstacle's name, ``"ground"``), or None."""
        return next((c for c in self.checks if c.name == name), None)

    @property
    def failures(self) -> tuple[ConstraintCheck, ...]:
        return tuple(c for c in self.checks if not c.passed)

    @property
    def tightest(self) -> ConstraintCheck | None:
        """The height check with the least slack (the active one at an optimum)."""
        heights = [c for c in self.checks if c.kind in _HEIGHT_KINDS and c.achieved is not None]
        return min(heights, key=lambda c: c.slack) if heights else None


def _judge_flight(scenario: Scenario, step: float, rtol: float, atol: float):
    """Simulate with launchopt.simulate, stopping at ground contact; continue from there without the ground."""
    settings = scenario.simulation
    judged = replace(
        scenario,
        simulation=replace(settings, step=min(step, settings.duration), rtol=rtol, atol=atol),
        ground=replace(scenario.ground, after_contact=AfterContact.STOP),
    )
    trajectory = simulate(judged)
    t, states = trajectory.t, trajectory.states
    continued_from = None
    remaining = settings.duration - float(t[-1])
    # Touched down, or never lifted: the flight goes on without the ground (the NLP's ODE), so the
    # ground check measures how far below it the balloon would be.
    if trajectory.status in (SimulationStatus.GROUND_CONTACT, SimulationStatus.NO_LIFTOFF) and remaining > 1e-9:
        options = model_options(scenario)  # no ground model: the NLP's ODE
        p = build_model(options).parameters(scenario)
        n_steps = max(1, math.ceil(remaining / step - 1e-9))
        edges = float(t[-1]) + remaining * np.arange(n_steps + 1) / n_steps
        burner = step_controls(scenario.burners, edges)[None, :]
        t_more, states_more = free_flight(options, p, states[-1], remaining, step, controls=burner, rtol=rtol, atol=atol)
        continued_from = float(t[-1])
        t = np.concatenate([t, t[-1] + t_more[1:]])
        states = np.vstack([states, states_more[1:]])
        if settings.auto:  # the same flight as the NLP's: until the last obstacle is passed (plus the tail)
            end = passing_end(t, states[:, trajectory.state_names.index("x")], scenario.end_distance, settings.tail)
            if end is not None:
                t, states = t[: end + 1], states[: end + 1]
    return trajectory, t, states, continued_from


def _until(t: np.ndarray, z: np.ndarray, vz: np.ndarray, end_time: float | None) -> tuple[np.ndarray, np.ndarray, float]:
    """z and vz of the samples up to ``end_time``, and at it (linear between the samples around: ~1e-5 m at
    0.01 s), and the time of the last; the samples as they are without an end time inside them."""
    if end_time is None or not t[0] < end_time < t[-1]:
        return z, vz, float(t[-1])
    keep = int(np.searchsorted(t, end_time, side="right"))
    return (np.append(z[:keep], np.interp(end_time, t, z)), np.append(vz[:keep], np.interp(end_time, t, vz)), float(end_time))


def flight_end_time(t: np.ndarray, x: np.ndarray, scenario: Scenario) -> float | None:
    """The end of a flight of ``simulation.duration: auto`` between its samples (the crossing of the last obstacle's
    far edge plus the tail); None for a fixed horizon, or a flight that has not passed it.

    The crossing linear between the judged samples (:func:`~launchopt.integrate.span.crossing_time`: past a ground
    contact they are not evenly spaced; ~1e-5 s at 0.01 s). The batch flights' evenly spaced samples take the
    cubic one, :func:`launchopt.studies.flights.end_times`."""
    settings = scenario.simulation
    if not settings.auto or scenario.end_distance is None:
        return None
    crossed = crossing_time(t, x, scenario.end_distance)
    return None if crossed is None else crossed + settings.tail


def _ground_check(z: np.ndarray, vz: np.ndarray, tolerance: float, finite: bool) -> ConstraintCheck:
    """z >= 0 after release. The violation counts every sample after release; the reported
    height (the constraint's slack) is the lowest point while descending, because right after a
    release from the ground z is ~0 by definition and that says nothing about coming back down."""
    after = slice(1, None) if len(z) > 1 else slice(0, None)
    lowest = float(np.min(z[after]))
    descending = vz[after] < 0.0
    # the least height over the descending samples, without copying them out (the same minimum)
    achieved = lowest if lowest < 0.0 else (float(np.min(z[after], where=descending, initial=np.inf)) if np.any(descending) else None)
    violation = max(0.0, -lowest) if finite else math.inf
    return ConstraintCheck("ground", CheckKind.GROUND, 0.0, achieved, violation, violation <= tolerance, "after release")


def check_flight(
    t: np.ndarray,
    states: np.ndarray,
    state_names: tuple[str, ...],
    clearance: ClearanceRequirement,
    max_envelope_temperature: float,
    *,
    tolerance: float = HEIGHT_TOLERANCE,
    temperature_tolerance: float = TEMPERATURE_TOLERANCE,
    min_final_height: float | None = None,
    min_final_climb_rate: float | None = None,
    climb_rate_tolerance: float = CLIMB_RATE_TOLERANCE,
    trajectory: Trajectory | None = None,
    continued_from: float | None = None,
    end_time: float | None = None,
) -> Verification:
    """Check a sampled flight (release to horizon) against every constraint.

    Parameters
    ----------
    t, states : numpy.ndarray
        Samples (len(t) x n_states) over the whole horizon, ground-free past
        any contact. [s], [SI]
    state_names : tuple of str
        Names of the state columns.
    clearance : ClearanceRequirement
        Obstacles and margin.
    max_envelope_temperature : float
        Never-exceed envelope temperature. [K]
    tolerance, temperature_tolerance, climb_rate_tolerance : float
        Allowed violations. [m], [K], [m/s]
    min_final_height, min_final_climb_rate : float, optional
        Terminal requirements, checked on the last sample. [m], [m/s]
    trajectory, continued_from
        Stored in the result as they are (see :class:`Verification`).
    end_time : float, optional
        The flight's end between samples (``horizon: auto``: the crossing of the last obstacle's far
        edge plus the tail; the samples run to the first one at or after it). The ground and the
        terminal requirements are judged up to it, at its interpolated state, not at the sample
        after it: a flight coming down there would otherwise be judged up to 0.01 s lower than
        the flight planned (a few centimetres at a few metres a second). [s]
    """
    names = tuple(state_names)
    x, z, tg, vz = (states[:, names.index(n)] for n in ("x", "z", "Tg", "vz"))
    return check_columns(t, x, z, tg, vz, bool(np.all(np.isfinite(states))), clearance, max_envelope_temperature,
                         tolerance=tolerance, temperature_tolerance=temperature_tolerance, min_final_height=min_final_height,
                         min_final_climb_rate=min_final_climb_rate, climb_rate_tolerance=climb_rate_tolerance,
                         trajectory=trajectory, continued_from=continued_from, end_time=end_time)


def check_columns(
    t: np.ndarray,
    x: np.ndarray,
    z: np.ndarray,
    tg: np.ndarray,
    vz: np.ndarray,
    finite: bool,
    clearance: ClearanceRequirement,
    max_envelope_temperature: float,
    *,
    tolerance: float = HEIGHT_TOLERANCE,
    temperature_tolerance: float = TEMPERATURE_TOLERANCE,
    min_final_height: float | None = None,
    min_final_climb_rate: float | None = None,
    climb_rate_tolerance: float = CLIMB_RATE_TOLERANCE,
    trajectory: Trajectory | None = None,
    continued_from: float | None = None,
    end_time: float | None = None,
) -> Verification:
    """:func:`check_flight` on the four states it reads, ``finite`` telling whether every state is finite.

    For a caller that has these columns without the whole state matrix (a stacked verification
    resamples the other states only if they are read).
    """
    def bounded_check(name, kind, required, achieved, where, allowed=tolerance):
        if not finite:
            return ConstraintCheck(name, kind, required, achieved, math.inf, False, where)
        if achieved is None:  # an obstacle the flight does not reach within the horizon: not shown to be cleared
            return ConstraintCheck(name, kind, required, achieved, math.inf, False, where)
        violation = max(0.0, required - achieved)
        return ConstraintCheck(name, kind, required, achieved, violation, violation <= allowed, where)

    z_judged, vz_judged, t_end = _until(t, z, vz, end_time)
    checks = [_ground_check(z_judged, vz_judged, tolerance, finite)]
    for obstacle in clearance.obstacles:  # every sample: the far edge's crossing stays bracketed
        tightest = obstacle.clearance(x, z, clearance.margin)
        required = obstacle.required_height(clearance.margin) if tightest is None else tightest.required
        achieved = None if tightest is None else tightest.achieved
        checks.append(bounded_check(obstacle.name, CheckKind.OBSTACLE, required, achieved, obstacle.where(tightest)))
    if min_final_height is not None:
        checks.append(bounded_check("final height", CheckKind.FINAL_HEIGHT, float(min_final_height), float(z_judged[-1]),
                                    f"at {t_end:g} s"))
    climb_rate_violation = 0.0
    if min_final_climb_rate is not None:
        check = bounded_check("final climb rate", CheckKind.FINAL_CLIMB_RATE, float(min_final_climb_rate), float(vz_judged[-1]),
                              f"at {t_end:g} s", climb_rate_tolerance)
        climb_rate_violation = check.violation
        checks.append(check)
    hottest = float(np.max(tg))
    temperature_violation = max(0.0, hottest - max_envelope_temperature) if finite else math.inf
    checks.append(ConstraintCheck("envelope temperature", CheckKind.TEMPERATURE, max_envelope_temperature, hottest,
                                  temperature_violation, temperature_violation <= temperature_tolerance))
    max_violation = max(c.violation for c in checks if c.kind in _HEIGHT_KINDS)
    clears = all(c.passed for c in checks)
    if clears:
        approached = [c for c in checks if c.kind in _HEIGHT_KINDS and c.achieved is not None]
        tight = min(approached, key=lambda c: c.slack).describe() if approached else "none approached"
        message = f"re-simulation clears every constraint (worst violation {max_violation:.1e} m); tightest: {tight}"
    else:
        message = "re-simulation violates: " + "; ".join(c.describe() for c in checks if not c.passed)
    if continued_from is not None:
        message += f" (ground contact at {continued_from:.2f} s, checked on past the ground)"
    return Verification(clears, max_violation, temperature_violation, tolerance, temperature_tolerance, tuple(checks),
                        trajectory, t, x, z, continued_from, message, climb_rate_violation)


def failed_verification(message: str, tolerance: float = HEIGHT_TOLERANCE,
                        temperature_tolerance: float = TEMPERATURE_TOLERANCE) -> Verification:
    """The verdict on a flight that could not be re-simulated."""
    empty = np.zeros(0)
    return Verification(False, math.inf, math.inf, tolerance, temperature_tolerance, (), None, empty, empty, empty, None,
                        f"re-simulation failed: {message}", math.inf)


def verify_launch(
    scenario: Scenario,
    clearance: ClearanceRequirement,
    max_envelope_temperature: float,
    *,
    tolerance: float = HEIGHT_TOLERANCE,
    temperature_tolerance: float = TEMPERATURE_TOLERANCE,
    step: float = 0.01,
    rtol: float = 1e-10,
    atol: float = 1e-10,
    min_final_height: float | None = None,
    min_final_climb_rate: float | None = None,
) -> Verification:
    """Re-simulate ``scenario`` and check the ground, the obstacles and the envelope temperature.

    Parameters
    ----------
    scenario : Scenario
        The launch to check (e.g. with the optimal release temperature, or a
        pilot burn plan as its ``burners.schedule``). Its
        ``simulation.duration`` is the horizon.
    clearance : ClearanceRequirement
        Obstacles and margin.
    max_envelope_temperature : float
        Never-exceed envelope temperature. [K]
    tolerance : float
        Allowed height violation. [m]
    temperature_tolerance : float
        Allowed temperature violation. [K]
    step : float
        Output step of the re-simulation; constraints are checked on it. [s]
    rtol, atol : float
        cvodes tolerances of the re-simulation. [-]
    min_final_height, min_final_climb_rate : float, optional
        Terminal requirements. [m], [m/s]

    Returns
    -------
    Verification
        Never raises for a failed integration: that is a failed verification.
    """
    try:
        trajectory, t, states, continued_from = _judge_flight(scenario, step, rtol, atol)
    except SolverError as exc:
        return failed_verification(str(exc), tolerance, temperature_tolerance)
    return check_flight(
        t, states, trajectory.state_names, clearance, max_envelope_temperature, tolerance=tolerance,
        temperature_tolerance=temperature_tolerance, min_final_height=min_final_height,
        min_final_climb_rate=min_final_climb_rate, trajectory=trajectory, continued_from=continued_from,
        end_time=flight_end_time(t, states[:, trajectory.state_names.index("x")], scenario),
    )
