"""Burner fraction q(t) held piecewise constant, its re-simulation, and the hottest flight allowed.

A :class:`BurnerSchedule` is what the NLPs choose: q in [0, 1] of the
installed power ``burners.count * burners.power``, constant over each
collocation interval. It is not a schedule of whole burners (a
:class:`launchopt.params.Burn` list), so :func:`launchopt.simulate` cannot
run it; :func:`simulate_schedule` does, with one cvodes call per interval
through :func:`launchopt.integrate.integrate` (restarted at each interval
edge). Like the NLP, it has no ground model: a flight that goes below z = 0
shows how far.

:func:`hottest_schedule` is the flight that heats as hard as allowed: burners
off during the reaction delay, then full power until T_g reaches the
never-exceed temperature, then just the power that holds it there. A hotter
envelope lifts more and weighs less at every instant, so that flight is the
initial guess of the burner NLPs (it drifts furthest: every obstacle edge
another flight reaches, it reaches first) and their diagnosis when they fail
(if even it violates a constraint, no schedule can meet it).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, replace

import casadi as ca
import numpy as np

from ..analysis import closed_forms
from ..compiled import evaluate
from ..errors import SolverError, reraise_interrupt
from ..model import ModelOptions, build_model, model_options
from ..obstacles import ClearanceRequirement
from ..params import Burners, Method, Scenario
from ..integrate import integrate, passing_end, step_function
from ..trajectory import SimulationStatus, Trajectory
from .verify import HEIGHT_TOLERANCE, TEMPERATURE_TOLERANCE, Verification, check_flight, failed_verification

__all__ = ["BurnerSchedule", "simulate_schedule", "verify_schedule", "hottest_schedule"]

_HOLD_MARGIN = 0.01  # [K] the hottest flight holds T_g this far below the limit (RK4 step error is ~1e-5 K)
#: An auto flight's re-simulation flies on for this share of its length (at least _PASSING_EXTRA_MIN) to pass its last edge.
PASSING_EXTRA = 0.05
_PASSING_EXTRA_MIN = 1.0  # [s]
#: Samples a call of the cached outputs map takes (the last call padded): one built map for every length.
_OUTPUT_CHUNK = 1024
#: Steps of the hottest flight a call takes; an auto flight is checked for its end after each call.
_HOTTEST_CHUNK = 50


def _readonly(values) -> np.ndarray:
    array = np.array(values, dtype=float)
    array.setflags(write=False)
    return array


@dataclass(frozen=True)
class BurnerSchedule:
    """q(t) = ``fractions[k]`` on [``edges[k]``, ``edges[k + 1]``), k = 0..n - 1.

    Attributes
    ----------
    edges : numpy.ndarray
        n + 1 increasing times from release to the horizon. [s]
    fractions : numpy.ndarray
        n burner fractions in [0, 1] (values within 1e-6 outside, as Ipopt
        returns them, are clipped). [-]
    """

    edges: np.ndarray
    fractions: np.ndarray

    def __post_init__(self):
        edges = np.asarray(self.edges, dtype=float).ravel()
        fractions = np.asarray(self.fractions, dtype=float).ravel()
        if edges.size != fractions.size + 1 or fractions.size == 0:
            raise ValueError(f"expected n + 1 edges for n fractions, got {edges.size} edges and {fractions.size} fractions")
        if not (np.all(np.isfinite(edges)) and np.all(np.isfinite(fractions))):
            raise ValueError("expected finite edges and fractions")
        if np.any(np.diff(edges) < 0.0):
            raise ValueError("expected non-decreasing edges")
        if np.any(fractions < -1e-6) or np.any(fractions > 1.0 + 1e-6):
            raise ValueError(f"expected fractions in [0, 1], got {fractions.min():g} to {fractions.max():g}")
        object.__setattr__(self, "edges", _readonly(edges))
        object.__setattr__(self, "fractions", _readonly(np.clip(fractions, 0.0, 1.0)))

    @classmethod
    def off(cls, duration: float) -> "BurnerSchedule":
        """Burners off from 0 to ``duration``."""
        return cls(np.array([0.0, duration]), np.zeros(1))

    @property
    def lengths(self) -> np.ndarray:
        """Interval lengths. [s]"""
        return np.diff(self.edges)

    @property
    def full_power_seconds(self) -> float:
        """Integral of q over the schedule: seconds at the full installed power. [s]"""
        return float(np.sum(self.fractions * self.lengths))

    def fuel(self, burners: Burners) -> float:
        """Propane burnt: full-power seconds * installed power / heating value. [kg]"""
        return self.full_power_seconds * burners.installed_power / burners.fuel_heating_value

    def at(self, times) -> np.ndarray:
        """q at ``times`` (each interval holds its value from its start; the last one to the end). [-]"""
        k = np.clip(np.searchsorted(self.edges, np.asarray(times, dtype=float), side="right") - 1, 0, self.fractions.size - 1)
        return self.fractions[k]

    def cumulative(self) -> np.ndarray:
        """Full-power seconds burnt by each edge (n + 1 values, from 0). [s]"""
        return np.concatenate([[0.0], np.cumsum(self.fractions * self.lengths)])

    def describe(self, threshold: float = 1e-3) -> str:
        """Where it burns, in words: ``"q = 1 over 0.00-2.31 s; q 0.02-0.25 over 40.1-60.0 s"``."""
        on = self.fractions > threshold
        parts, k = [], 0
        while k < on.size:
            if not on[k]:
                k += 1
                continue
            j = k
            while j + 1 < on.size and on[j + 1]:
                j += 1
            low, high = self.fractions[k : j + 1].min(), self.fractions[k : j + 1].max()
            level = f"q = {high:.2f}" if high - low < 0.01 else f"q {low:.2f}-{high:.2f}"
            parts.append(f"{level} over {self.edges[k]:.2f}-{self.edges[j + 1]:.2f} s")
            k = j + 1
        return "; ".join(parts) if parts else "burners off"


@functools.lru_cache(maxsize=16)
def _outputs_map(options: ModelOptions) -> ca.Function:
    """The model's outputs at :data:`_OUTPUT_CHUNK` samples sharing one parameter vector (built once per model)."""
    return build_model(options).outputs.map("schedule_outputs", "serial", _OUTPUT_CHUNK, [2], [])


def _outputs(options: ModelOptions, states: np.ndarray, controls: np.ndarray, p: np.ndarray) -> np.ndarray:
    """The model's outputs at every sample (rows) of ``states`` and ``controls``, by the cached map."""
    mapped, n = _outputs_map(options), len(states)
    pieces = []
    for k0 in range(0, n, _OUTPUT_CHUNK):
        rows = slice(k0, min(n, k0 + _OUTPUT_CHUNK))
        pad = _OUTPUT_CHUNK - (rows.stop - rows.start)  # the last call repeats its last sample
        x = np.pad(states[rows], ((0, pad), (0, 0)), mode="edge")
        u = np.pad(controls[rows], ((0, pad), (0, 0)), mode="edge")
        (y,) = evaluate(mapped, x.T, u.T, p)
        pieces.append(y.T[: rows.stop - rows.start])
    return np.vstack(pieces)


def simulate_schedule(scenario: Scenario, schedule: BurnerSchedule, *, step: float = 0.01, rtol: float = 1e-10,
                      atol: float = 1e-10) -> Trajectory:
    """Integrate the scenario's model (no ground) under ``schedule``, one cvodes call per interval.

    Parameters
    ----------
    scenario : Scenario
        The launch; its release state (``launch``) is the initial state, its
        own burn schedule is ignored.
    schedule : BurnerSchedule
        q(t) from release (edges[0] = 0) to the horizon.
    step : float
        Longest output step: each interval is cut into the same number of
        equal steps, enough for its longest one. [s]
    rtol, atol : float
        cvodes tolerances. [-]

    Returns
    -------
    Trajectory
        Every interval edge is a sample. Status COMPLETED whatever the
        height: below z = 0 the flight goes on without a ground.

    Raises
    ------
    SolverError
        cvodes failed or produced non-finite values.
    """
    options = model_options(scenario)
    model = build_model(options)
    p = model.parameters(scenario)
    state = model.scenario_initial_state(scenario)
    lengths = schedule.lengths
    per_interval = max(1, math.ceil(float(lengths.max()) / step - 1e-9))
    times, states = [np.array([schedule.edges[0]])], [state[None, :]]
    for k, length in enumerate(lengths):
        if length <= 0.0:
            continue
        h = length / per_interval
        controls = np.full((model.n_controls, per_interval), schedule.fractions[k])
        try:
            piece = integrate(options, Method.CVODES, state, controls, p, h, rtol, atol)
        except RuntimeError as exc:
            reraise_interrupt(exc)
            raise SolverError(f"re-simulation of the burner schedule failed in {schedule.edges[k]:.3f}-{schedule.edges[k + 1]:.3f} s",
                              status="integrator_error") from exc
        if not np.all(np.isfinite(piece)):
            raise SolverError("re-simulation of the burner schedule: non-finite states", status="non_finite")
        segment_times = schedule.edges[k] + h * np.arange(1, per_interval + 1)
        segment_times[-1] = schedule.edges[k + 1]
        times.append(segment_times)
        states.append(piece)
        state = piece[-1]
    t, x = np.concatenate(times), np.vstack(states)
    q = schedule.at(t)[:, None]
    outputs = _outputs(options, x, q, p)
    if not np.all(np.isfinite(outputs)):
        raise SolverError("re-simulation of the burner schedule: non-finite outputs", status="non_finite")
    forms = closed_forms(scenario.balloon, scenario.site, scenario.wind, scenario.launch, model.wind_speed(scenario.launch.height, p))
    return Trajectory(
        t=t, states=x, controls=q, outputs=outputs, state_names=model.state_names, control_names=model.control_names,
        output_names=model.output_names, scenario=scenario, method=Method.CVODES, step=float(lengths.max() / per_interval),
        status=SimulationStatus.COMPLETED,
        message=f"burner schedule re-simulated by cvodes, {lengths.size} intervals restarted at each edge, no ground model",
        closed_form=forms,
    )


def verify_schedule(
    scenario: Scenario,
    schedule: BurnerSchedule,
    clearance: ClearanceRequirement,
    max_envelope_temperature: float,
    *,
    tolerance: float = HEIGHT_TOLERANCE,
    temperature_tolerance: float = TEMPERATURE_TOLERANCE,
    min_final_height: float | None = None,
    min_final_climb_rate: float | None = None,
    step: float = 0.01,
    rtol: float = 1e-10,
    atol: float = 1e-10,
    until: tuple[float, float] | None = None,
) -> Verification:
    """Re-simulate ``schedule`` (:func:`simulate_schedule`) and check every constraint on its samples.

    The same checks as :func:`launchopt.ocp.verify.verify_launch`; never
    raises for a failed integration (that is a failed verification).
    ``until`` = (distance, tail): an auto flight, flown on with the last
    fraction held for up to :data:`PASSING_EXTRA` of its length more and
    checked until it passes ``distance`` plus ``tail`` (the NLP's flight ends
    at the crossing: a re-simulation a centimetre slower still gets there).
    """
    if until is not None:
        extra = max(_PASSING_EXTRA_MIN, PASSING_EXTRA * float(schedule.edges[-1]))
        schedule = BurnerSchedule(np.append(schedule.edges, schedule.edges[-1] + extra), np.append(schedule.fractions, schedule.fractions[-1]))
    try:
        trajectory = simulate_schedule(scenario, schedule, step=step, rtol=rtol, atol=atol)
    except SolverError as exc:
        return failed_verification(str(exc), tolerance, temperature_tolerance)
    t, states = trajectory.t, trajectory.states
    if until is not None:
        end = passing_end(t, states[:, trajectory.state_names.index("x")], *until)
        if end is not None:
            cut = slice(0, end + 1)
            trajectory = replace(trajectory, t=t[cut], states=states[cut], controls=trajectory.controls[cut], outputs=trajectory.outputs[cut])
            t, states = trajectory.t, trajectory.states
    return check_flight(
        t, states, trajectory.state_names, clearance, max_envelope_temperature,
        tolerance=tolerance, temperature_tolerance=temperature_tolerance, min_final_height=min_final_height,
        min_final_climb_rate=min_final_climb_rate, trajectory=trajectory,
    )


@functools.lru_cache(maxsize=16)
def _hottest_steps(options: ModelOptions) -> ca.Function:
    """:data:`_HOTTEST_CHUNK` steps of the hottest flight: ``(x0, allowed, p, h, target) -> (X, q)``, built once per model.

    Each step: q from the heat balance at its start (0 where ``allowed`` is 0),
    then one RK4 step under it; ``X`` holds the states after each step
    (n_states x steps) and ``q`` the fractions (1 x steps).
    """
    model = build_model(options)
    advance = step_function(options, Method.RK4)
    it = model.state_index("Tg")
    x, p = ca.SX.sym("x", model.n_states), ca.SX.sym("p", model.n_parameters)
    allowed, h, target = ca.SX.sym("allowed"), ca.SX.sym("h"), ca.SX.sym("target")
    a = model.rhs(x, 0.0, p)[it]
    b = model.rhs(x, 1.0, p)[it] - a  # dT_g/dt = a + b q
    held = ca.fmin(ca.fmax(((target - x[it]) / h - a) / b, 0.0), 1.0)  # q for T_g = target at the step's end (Euler predictor)
    q = ca.if_else(ca.logic_and(allowed > 0.0, b > 0.0), held, 0.0)
    one = ca.Function("hottest_step", [x, allowed, p, h, target], [advance(x, q, p, h), q])
    steps = one.mapaccum("hottest_steps", _HOTTEST_CHUNK)
    X0, flags = ca.MX.sym("x0", model.n_states), ca.MX.sym("allowed", 1, _HOTTEST_CHUNK)
    P, H, T = ca.MX.sym("p", model.n_parameters), ca.MX.sym("h"), ca.MX.sym("target")
    X, Q = steps(X0, flags, ca.repmat(P, 1, _HOTTEST_CHUNK), ca.repmat(H, 1, _HOTTEST_CHUNK), ca.repmat(T, 1, _HOTTEST_CHUNK))
    return ca.Function(f"hottest_{_HOTTEST_CHUNK}", [X0, flags, P, H, T], [X, Q], ["x0", "allowed", "p", "h", "target"], ["X", "q"])


def hottest_schedule(scenario: Scenario, max_envelope_temperature: float, burners_from: float = 0.0,
                     step: float = 0.1, until: tuple[float, float] | None = None) -> tuple[BurnerSchedule, np.ndarray, np.ndarray]:
    """Burners off until ``burners_from``, then as much heat as T_g <= the limit allows.

    Each step of length ``step`` gets the q (clipped to [0, 1]) whose
    predicted T_g at the step's end is the limit less 0.01 K: the heat
    balance is affine in q, dT_g/dt = a + b q. The flight is integrated by
    RK4 on the same steps (:func:`launchopt.integrate.step_function`, no ground model).

    Returns
    -------
    schedule : BurnerSchedule
        q per step. [-]
    t, states : numpy.ndarray
        The RK4 flight at the step edges (len(t) x n_states). [s], [SI]
    """
    options = model_options(scenario)
    model = build_model(options)
    p = model.parameters(scenario)
    duration = scenario.simulation.duration
    n_steps = max(1, math.ceil(duration / step - 1e-9))
    h = duration / n_steps
    t = h * np.arange(n_steps + 1)
    allowed = (t[:-1] >= burners_from - 1e-9).astype(float)
    chunk = _hottest_steps(options)
    states, fractions = [model.scenario_initial_state(scenario)[None, :]], []
    for k0 in range(0, n_steps, _HOTTEST_CHUNK):  # the last call runs past the end (padded): those steps are dropped
        k1 = min(n_steps, k0 + _HOTTEST_CHUNK)
        flags = np.pad(allowed[k0:k1], (0, _HOTTEST_CHUNK - (k1 - k0)))
        x, q = evaluate(chunk, states[-1][-1], flags, p, h, max_envelope_temperature - _HOLD_MARGIN)
        states.append(x.T[: k1 - k0])
        fractions.append(q.ravel()[: k1 - k0])
        if until is not None:
            end = passing_end(t[: k1 + 1], np.concatenate([s[:, model.state_index("x")] for s in states]), *until)
            if end is not None:
                t = t[: end + 1]
                break
    states, fractions = np.vstack(states)[: len(t)], np.concatenate(fractions)[: len(t) - 1]
    if not np.all(np.isfinite(states)):
        raise SolverError("hottest flight: non-finite states", status="non_finite")
    return BurnerSchedule(t, fractions), t, states
