"""Many launches of one decision on the compiled batch grid: which ones strike, and by how much.

A robust answer is judged by flying it in many sets of uncertain values at
once: the decided release temperature and burn plan (:class:`Decision`) in
every scenario, on the compiled fixed-step grid that
:func:`launchopt.simulate_many` runs (:func:`launchopt.integrate.mapped_grid`:
RK4 at the scenario's step, launches in packs, compiled to C when a compiler
is present), without a ground model (the NLP's ODE; the verification of one
launch also flies on past a touchdown). The states of every launch come back,
so each obstacle measures its own clearance on them
(:meth:`~launchopt.obstacles.ClearanceObstacle.clearance`).

A launch **strikes** (:attr:`Launches.struck`) when, by more than the
verification's tolerance (1 cm),

- it passes an obstacle below its required height (height + margin), or
- it is below the ground (z < 0) at any sample after release before it has
  passed the last obstacle (plus the tail): ground contact before it, or no
  lift-off at all;

(its clearance, :attr:`Launches.slack`, is the least of both, so that launches
rank by how far they miss, ground contact or not);

and also when it has not passed the last obstacle by the end of the flown
horizon, or its values make no valid scenario (neither is shown to clear).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Mapping

import numpy as np

from ..compiled import compiler_available, evaluate, jit_setting
from ..errors import ParameterError
from ..integrate import PACK, integrate_packs, mapped_grid, step_controls, thread_budget
from ..model import build_model, model_options
from ..params import Burn, Method, Scenario
from ..uncertainty import scenario_at
from .schedule import BurnerSchedule
from .verify import HEIGHT_TOLERANCE

__all__ = ["Decision", "Launches", "fly_many", "wilson_interval", "HORIZON_ROUNDING"]

HORIZON_ROUNDING = 10.0  #: [s] flown horizons are rounded up to this, so one compiled grid serves nearby ones
_CHUNK = 2048  #: launches integrated at once (bounds the memory: chunk x states x samples floats)


def wilson_interval(successes: int, trials: int, confidence: float = 0.95) -> tuple[float, float]:
    """Wilson score interval of a binomial proportion (the formula of :func:`launchopt.studies.wilson_interval`).

    Notes
    -----
    (p + z^2/2n +- z sqrt(p (1 - p)/n + z^2/4n^2)) / (1 + z^2/n), z the (1 + confidence)/2
    normal quantile (Wilson 1927).
    """
    from statistics import NormalDist

    z = NormalDist().inv_cdf(0.5 + confidence / 2.0)
    n, p = float(trials), successes / trials
    denominator = 1.0 + z * z / n
    centre = (p + z * z / (2.0 * n)) / denominator
    half = z * math.sqrt(p * (1.0 - p) / n + z * z / (4.0 * n * n)) / denominator
    return (0.0 if successes == 0 else max(0.0, centre - half)), (1.0 if successes == trials else min(1.0, centre + half))


@dataclass(frozen=True)
class Decision:
    """What a robust answer decides, flown the same in every scenario.

    Attributes
    ----------
    release_temperature : float
        Envelope temperature at release. [K]
    schedule : BurnerSchedule or None
        The continuous burner fraction q(t), held to the end of any flight after its last edge.
    burns : tuple of Burn or None
        Or a pilot plan of whole burners (used when ``schedule`` is None).
    """

    release_temperature: float
    schedule: BurnerSchedule | None = None
    burns: tuple[Burn, ...] | None = None

    def controls(self, scenario: Scenario, t: np.ndarray) -> np.ndarray:
        """The burner fraction of each step of the grid ``t`` (its mean over the step), 1 x steps. [-]"""
        if self.schedule is not None:
            edges, burnt = self.schedule.edges, self.schedule.cumulative()
            after = np.maximum(t - edges[-1], 0.0) * self.schedule.fractions[-1]  # the last value held beyond the schedule
            cumulative = np.interp(t, edges, burnt) + after
            return (np.diff(cumulative) / np.diff(t))[None, :]
        if self.burns:
            return step_controls(replace(scenario.burners, schedule=tuple(self.burns)), t)[None, :]
        return np.zeros((1, t.size - 1))


@dataclass(frozen=True)
class Launches:
    """Many launches of one decision: each one's uncertain values and how it fared.

    Attributes
    ----------
    values : dict of str to numpy.ndarray
        The uncertain values of each launch, by dotted key. [SI]
    slack : numpy.ndarray
        The least clearance: (achieved - required) height over every obstacle
        it reaches, and the ground's (its lowest height after release if below
        it, else the lowest while descending), up to passing the last obstacle
        (flying on below the ground, as the NLP's ODE does); -inf for a
        non-finite flight or values that make no valid scenario. [m]
    grounded, not_reached, invalid : numpy.ndarray of bool
        Below the ground before passing the last obstacle; short of it at the
        end of the horizon; values that make no valid scenario.
    tolerance : float
        Heights within it count as cleared. [m]
    horizon : float
        The flown horizon. [s]
    """

    values: dict[str, np.ndarray]
    slack: np.ndarray
    grounded: np.ndarray
    not_reached: np.ndarray
    invalid: np.ndarray
    tolerance: float
    horizon: float

    def __len__(self) -> int:
        return int(self.slack.size)

    @property
    def struck(self) -> np.ndarray:
        """The launches that strike (see the module notes)."""
        return (self.slack < -self.tolerance) | self.not_reached | self.invalid

    @property
    def strikes(self) -> int:
        return int(np.count_nonzero(self.struck))

    @property
    def probability(self) -> float:
        """The share of launches that strike. [-]"""
        return self.strikes / len(self)

    def interval(self, confidence: float) -> tuple[float, float]:
        """The Wilson interval of P(strike) at ``confidence``. [-]"""
        return wilson_interval(self.strikes, len(self), confidence)

    def at(self, index: int) -> dict[str, float]:
        """The uncertain values of launch ``index``. [SI]"""
        return {path: float(v[index]) for path, v in self.values.items()}

    @property
    def worst(self) -> int:
        """The index of the launch with the least clearance (a launch short of the last obstacle first)."""
        return int(np.argmin(np.where(self.not_reached, -np.inf, self.slack)))


def _threads() -> int:
    """One fewer than this process's CPUs (at least 1), and 1 in a study's worker process."""
    return thread_budget(1)


def _use_jit(jit: bool | None) -> bool:
    if jit is not None:
        return bool(jit)
    setting = jit_setting()
    return compiler_available() if setting is None else setting


def _exact(base: Scenario, values: Mapping[str, np.ndarray], rows, model):
    """Parameter vectors and release states of the launches ``rows``, each from its own Scenario; and which are invalid."""
    rows = list(rows)
    p, x0 = np.zeros((len(rows), model.n_parameters)), np.zeros((len(rows), model.n_states))
    invalid = np.zeros(len(rows), bool)
    for k, i in enumerate(rows):
        try:
            scenario = scenario_at(base, {path: values[path][i] for path in values})
        except (ParameterError, IndexError):
            invalid[k] = True
            scenario = base
        p[k], x0[k] = model.parameters(scenario), model.scenario_initial_state(scenario)
    return p, x0, invalid


def _affine(base: Scenario, values: Mapping[str, np.ndarray], count: int, model):
    """Every launch's parameter vector as p0 + sum of slope * (value - nominal), when the model's parameters are affine
    and additive in the uncertain values and each value's extremes make valid scenarios (checked on the extremes and on a
    few launches against their own Scenarios); else None."""
    if any(path.startswith("launch.") for path in values):
        return None
    nominal = {path: float(values[path][0]) for path in values}
    slopes = {}
    for path, column in values.items():
        low, high = float(np.min(column)), float(np.max(column))
        try:
            p_low, p_high = (model.parameters(scenario_at(base, {**nominal, path: v})) for v in (low, high))
        except (ParameterError, IndexError):
            return None
        slopes[path] = np.zeros(model.n_parameters) if high == low else (p_high - p_low) / (high - low)
    p_nominal = model.parameters(scenario_at(base, nominal))
    p = np.tile(p_nominal, (count, 1))
    for path, column in values.items():
        p += np.outer(column - nominal[path], slopes[path])
    probes = np.unique(np.linspace(0, count - 1, min(count, 5)).astype(int))
    exact, _, invalid = _exact(base, values, probes, model)
    if np.any(invalid) or not np.allclose(exact, p[probes], rtol=1e-10, atol=1e-12):
        return None
    return p


def _release(base: Scenario, values: Mapping[str, np.ndarray], count: int, model):
    """Parameter vectors and release states of every launch (rows), and which values make no valid scenario."""
    p = _affine(base, values, count, model) if values else None
    if p is None:
        return _exact(base, values, range(count), model) if values else (
            np.tile(model.parameters(base), (count, 1)), np.tile(model.scenario_initial_state(base), (count, 1)), np.zeros(count, bool))
    probe = np.tile(model.scenario_initial_state(base), (count, 1))  # the wind at release from one mapped call
    (outputs,) = evaluate(model.outputs.map(count), probe.T, np.zeros((model.n_controls, count)), p.T)
    x0 = model.initial_state(base.launch, np.asarray(outputs[model.output_names.index("wind_speed")]).ravel())
    return p, np.atleast_2d(x0), np.zeros(count, bool)


def fly_many(scenario: Scenario, values: Mapping[str, np.ndarray], decision: Decision, horizon: float, *,
             tolerance: float = HEIGHT_TOLERANCE, jit: bool | None = None, threads: int | None = None) -> Launches:
    """Fly ``decision`` at every set of ``values`` and judge each launch against ``scenario``'s obstacles.

    Parameters
    ----------
    scenario : Scenario
        The base launch: its obstacles, margin (``scenario.clearance``), step and everything not in ``values``.
    values : mapping of str to array-like
        Dotted key -> SI values, one per launch (all of one length).
    decision : Decision
        The release temperature and burn plan flown.
    horizon : float
        How long each launch is flown (rounded up to :data:`HORIZON_ROUNDING`). [s]
    tolerance : float
        Height violations within it count as cleared. [m]
    jit, threads
        Compile the grid (default: when a C compiler is present, or ``LAUNCHOPT_JIT``) and its
        threads (default one fewer than this process's CPUs, at least 1).
    """
    values = {path: np.atleast_1d(np.asarray(v, dtype=float)) for path, v in values.items()}
    count = max((v.size for v in values.values()), default=1)
    base = replace(scenario, launch=replace(scenario.launch, envelope_temperature=decision.release_temperature),
                   burners=replace(scenario.burners, schedule=()))
    options = model_options(base)  # no ground model
    model = build_model(options)
    horizon = HORIZON_ROUNDING * math.ceil(horizon / HORIZON_ROUNDING - 1e-9)
    n_steps = max(1, math.ceil(horizon / base.simulation.step - 1e-9))
    h = horizon / n_steps
    t = h * np.arange(n_steps + 1)
    controls = decision.controls(base, t)
    p, x0, invalid = _release(base, values, count, model)
    zeros = tuple(j for j in range(model.n_parameters) if not np.any(p[:, j]))
    jit, threads = _use_jit(jit), _threads() if threads is None else threads
    slack = np.full(count, -np.inf)
    grounded, not_reached = np.zeros(count, bool), np.zeros(count, bool)
    for start in range(0, count, _CHUNK):
        rows = np.arange(start, min(count, start + _CHUNK))
        packs = -(-rows.size // PACK)
        grid = mapped_grid(options, Method.RK4, n_steps, packs, jit, min(threads, packs), zeros, PACK, 1)
        states = integrate_packs(grid, packs, x0[rows], controls, p[rows], h, PACK)
        _judge(base, model, t, states, rows, slack, grounded, not_reached, tolerance)
    slack[invalid] = -np.inf
    return Launches(values, slack, grounded & ~invalid, not_reached & ~invalid, invalid, float(tolerance), float(horizon))


def _ground_slack(z: np.ndarray, vz: np.ndarray, ends: np.ndarray) -> np.ndarray:
    """Each launch's ground clearance up to its end: its lowest height after release if below the ground, else the
    lowest while descending (+inf if it never descends), as :func:`launchopt.ocp.verify.check_flight` measures it."""
    k = np.arange(z.shape[1])[None, :]
    within = (k >= 1) & (k <= ends[:, None])
    lowest = np.where(within, z, np.inf).min(axis=1)
    descending = np.where(within & (vz < 0.0), z, np.inf).min(axis=1)
    return np.where(lowest < 0.0, lowest, descending)


def _judge(scenario: Scenario, model, t: np.ndarray, states: np.ndarray, rows: np.ndarray, slack: np.ndarray,
           grounded: np.ndarray, not_reached: np.ndarray, tolerance: float) -> None:
    """Each launch's clearance (the least of the obstacles' and the ground's), and whether it gets past the last obstacle."""
    clearance = scenario.clearance
    ix, iz, ivz = model.state_index("x"), model.state_index("z"), model.state_index("vz")
    x, z = states[:, ix, :], states[:, iz, :]
    finite = np.all(np.isfinite(states), axis=(1, 2))
    end_distance = scenario.end_distance
    tail = scenario.simulation.tail if scenario.simulation.auto else 0.0
    if end_distance is None:  # no obstacle: the ground over the whole horizon
        ends, passed = np.full(rows.size, t.size - 1), np.ones(rows.size, bool)
    else:
        beyond = x > end_distance
        first = np.argmax(beyond, axis=1)
        passed = beyond.any(axis=1) & (t[first] + tail <= t[-1] + 1e-9)
        ends = np.where(passed, np.minimum(np.searchsorted(t, t[first] + tail - 1e-9), t.size - 1), t.size - 1)
    ground = _ground_slack(z, states[:, ivz, :], ends)
    for k, row in enumerate(rows):
        if not finite[k]:
            continue  # slack stays -inf: a strike
        least = float(ground[k])
        for obstacle in clearance.obstacles:  # the flight goes on below the ground, as the NLP's: its clearance still ranks it
            tightest = obstacle.clearance(x[k, : ends[k] + 1], z[k, : ends[k] + 1], clearance.margin)
            if tightest is not None:
                least = min(least, tightest.slack)
        slack[row] = least
        grounded[row] = ground[k] < -tolerance
        not_reached[row] = not passed[k]
