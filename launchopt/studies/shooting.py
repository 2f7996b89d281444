"""The shooting solver: a study's one-decision points solved together by bracketing on batch flights.

``min_launch_temperature`` without burners (a frozen envelope, or an open one
that only cools) has one decision, the release temperature T, and its answer
is the least T whose flight clears everything: the root of the flight's
clearance g(T), the worst margin over the ground and the obstacles
(:func:`~launchopt.studies.flights.clearance_margins`), over the flight the
optimisation plans (``horizon: auto``: until the last obstacle is passed plus
the tail; or the fixed horizon). Every point of a study is solved at once:

1. **ends**: each point's flights released at ambient and at the never-exceed
   temperature, in one batch call. The hot flight not passing the last
   obstacle within the longest flight is ``not_reached`` (answered over the
   ground alone, as :func:`launchopt.ocp.driver.solve` does); failing even hot
   is the diagnosis (``infeasible``, the balloon not lifting off included);
   holding at ambient is the answer itself;
2. **bracket**: every open bracket takes one trial per iteration
   (:class:`~launchopt.studies.bracket.Brackets`, ITP), all the trials of the
   batch in one batch call, until each is at most :data:`TOLERANCE` wide; the
   answer is its end that holds;
3. **verification**: every answer is re-simulated by the optimisation's own
   verification (:func:`launchopt.ocp.verify.verify_launch`, cvodes at tight
   tolerance) before it is called a success; many answers together
   (:func:`launchopt.ocp.verify_many.verify_launches`: stacked cvodes runs,
   each launch at verify_launch's tolerance; a failure verified again alone);
4. **error check**: g of the re-simulated flight (the same
   :func:`~launchopt.studies.flights.clearance_margins`, on its samples every
   :data:`_CHECK_SPACING`, to its end exactly) against g of the batch flight at
   the answer, over the bracket's slope, is the answer's error from the batch
   step in kelvin. Where g jumps at the answer (its slope not finite) the
   bracket's failing end is re-simulated too, and failing there as well the
   error is the bracket's width. An error above :data:`TOLERANCE`, or an answer
   the re-simulation fails, is solved again at half the step and verified again
   (at most :data:`_HALVINGS` times); an answer verified but not shown within
   :data:`TOLERANCE` is ``acceptable``, its error in the message.

The results are :class:`~launchopt.ocp.OptimizationResult` summaries with the
NLP path's statuses and messages, and ``solver: shooting``; a study's rows
are :func:`launchopt.studies.shooting_rows.shooting_results`.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, replace
from functools import partial
from typing import Any

import numpy as np

from ..compiled import compiler_available, jit_setting
from ..errors import ParameterError, ScenarioError
from ..model import build_model, model_options
from ..obstacles import ClearanceRequirement
from ..ocp.verdicts import diagnose, not_reached_result
from ..ocp.horizon import flight_end_words, flight_span, ground_only, not_reached_message
from ..ocp.result import CollocationTrajectory, OptimizationResult, OptimizationStatus
from ..ocp.solution import celsius
from ..ocp.tasks import release_temperature_task
from ..ocp.verify import Verification, verify_launch
from ..ocp.verify_many import verify_launches
from ..settings import OptimizeSettings
from .bracket import Brackets
from .execute import available_cpus
from ..integrate import PACK
from .flights import Flights, Grid, clearance_margins, end_times, fly

__all__ = ["TOLERANCE", "STEP", "solve"]

#: Each answer is within this of the root of the clearance (the bracket's width). [K]
TOLERANCE = 1e-4
#: RK4 step of the batch flights (RK4 at 0.2 s is within 1.4e-5 m of cvodes on the issue-17 launches, tests/test_batch_lean.py;
#: the error check measures every answer against its cvodes re-simulation). [s]
STEP = 0.2
_BATCH = 256  #: points solved together (bounds the memory: points x states x samples)
_MAX_ITERATIONS = 60
_HALVINGS = 2  #: at most this many step halvings for a point whose error check fails
#: Without LAUNCHOPT_JIT, the grid is compiled from this many launches on (as simulate_many's AUTO_JIT_POINTS).
_JIT_LAUNCHES = 1000
_TRIALS_PER_POINT = 9  #: about the launches a point takes (its two ends and ~7 trials of the bracket)
#: Spacing of the re-simulated samples the error check measures g on (cvodes' reports in a batch verification). [s]
_CHECK_SPACING = 0.05
_ANSWERS = ("root", "ambient")  #: the roots whose answer is verified (a failing end has its own diagnosis)


@dataclass(frozen=True)
class _Point:
    """One prepared point: its task, flight and the batch inputs."""

    index: int
    spec: Any  #: the task's Specification (one flight)
    model: Any
    p: np.ndarray
    low: float  #: ambient [K]
    span: Any

    @property
    def flight(self):
        return self.spec.flights[0]

    @property
    def limit(self) -> float:
        return self.spec.constraints.max_temperature

    def key(self) -> tuple:
        """What a batch shares: the model, the flight's length and end, the obstacles' edge counts."""
        clearance = self.flight.clearance
        return (self.model.options, self.span.auto, self.span.duration, self.span.end_distance, self.span.tail,
                tuple(len(o.edges()) for o in clearance.obstacles))


@dataclass
class _Root:
    """What the bracketing found for a point."""

    status: str  #: "root", "ambient", "infeasible", "not_reached", "iteration_limit"
    temperature: float = math.nan
    iterations: int = 0
    error: float = math.nan  #: the answer's error from the batch step (the error check) [K]
    step: float = STEP
    margin: float = math.nan  #: g of the batch flight at the answer [m]
    slope: float = math.nan  #: g's slope over the last bracket [m/K]
    fails: float = math.nan  #: the bracket's failing end [K]
    end: tuple[float, float] = (math.nan, math.nan)  #: the hot flight's last distance and height [m]
    seconds: float = 0.0


def _prepare(scenario) -> _Point:
    """The point of ``scenario`` (a study point's, or a ground-only flight): the task's specification as the NLP path builds it."""
    from ..optimize import _KEYS, _with_horizon  # the optimisation's own horizon rule and key names

    settings = scenario.optimize or OptimizeSettings()
    if settings.burners_allowed or settings.robust is not None:
        key = "optimize.burners_allowed" if settings.burners_allowed else "optimize.robust"
        raise ScenarioError("the shooting solver takes one decision, the release temperature: no burners, not robust",
                            scenario.source, key)
    try:
        flown = _with_horizon(scenario, settings)
        spec = release_temperature_task(
            flown, flown.clearance, max_envelope_temperature=settings.max_envelope_temperature, intervals=settings.intervals,
            reaction_delay=settings.reaction_delay, min_burn=settings.min_burn,
        )
    except ParameterError as exc:
        raise ScenarioError(exc.message, scenario.source, _KEYS.get(exc.field, exc.field)) from None
    return _point(spec, -1)


def _point(spec, index: int) -> _Point:
    flight = spec.flights[0]
    model = build_model(model_options(flight.scenario))
    p = model.parameters(flight.scenario)
    return _Point(index, spec, model, p, flight.scenario.site.temperature,
                  flight_span(flight.scenario, flight.clearance))


def _ground_only_point(point: _Point) -> _Point:
    """The same task over the longest flight with no obstacle (what a not-reached point answers)."""
    clearance = point.flight.clearance
    flight = replace(point.flight, scenario=ground_only(point.flight.scenario, point.span), clearance=ClearanceRequirement(margin=clearance.margin))
    return _point(replace(point.spec, flights=(flight,)), point.index)


def _grid(points: list[_Point], jit: bool, step: float) -> Grid:
    first = points[0]
    steps = max(1, math.ceil(first.span.duration / step - 1e-9))
    p = np.array([point.p for point in points])
    zeros = tuple(int(j) for j in np.nonzero(np.all(p == 0.0, axis=0))[0]) if jit else ()
    end = first.span.end_distance if first.span.end_distance is not None else math.nan
    return Grid(first.model.options, first.span.duration / steps, steps, first.span.auto, end, first.span.tail, jit,
                max(1, available_cpus()), zeros, packs=-(-len(points) // PACK))


class _Batch:
    """Points of one structure, flown together at chosen release temperatures."""

    def __init__(self, points: list[_Point], grid: Grid):
        self.points, self.grid = points, grid
        model = points[0].model
        self.ix, self.iz, self.ivz, self.itg = (model.state_index(n) for n in ("x", "z", "vz", "Tg"))
        self.n_controls = model.n_controls
        self.p = np.array([point.p for point in points])
        # the release states (their T_g is the decision), the winds at release in one mapped call
        launches = [point.flight.scenario.launch for point in points]
        winds = model.release_wind_speeds(np.array([launch.height for launch in launches]), self.p)
        self.x0 = np.array([model.initial_state(launch, wind) for launch, wind in zip(launches, winds)])
        self.profiles = _profiles(points)

    def margins(self, rows: np.ndarray, temperatures: np.ndarray, grid: Grid | None = None):
        """g at ``temperatures`` for the points ``rows`` (one batch of flights), and the flights."""
        x0 = self.x0[rows].copy()
        x0[:, self.itg] = temperatures
        flights = fly(grid or self.grid, x0, self.p[rows], self.ix, self.n_controls)
        profiles = [(d[rows], h[rows]) for d, h in self.profiles]
        return clearance_margins(flights, self.ix, self.iz, self.ivz, profiles), flights


def _profiles(points: list[_Point]) -> list[tuple[np.ndarray, np.ndarray]]:
    """Each obstacle's (distances, required heights) over ``points`` (of one structure), as clearance_margins takes them."""
    profiles = []
    for j in range(len(points[0].flight.clearance.obstacles)):
        obstacles = [point.flight.clearance.obstacles[j] for point in points]
        distances = np.array([o.profile()[0] for o in obstacles], dtype=float)
        heights = np.array([o.edge_heights(point.flight.clearance.margin) for o, point in zip(obstacles, points)], dtype=float)
        profiles.append((distances, heights))
    return profiles


def _solve_batch(batch: _Batch) -> list[_Root]:
    """Bracket every point of ``batch`` (see the module notes); one _Root per point."""
    count = len(batch.points)
    low = np.array([point.low for point in batch.points])
    high = np.array([point.limit for point in batch.points])
    both = np.concatenate([np.arange(count), np.arange(count)])
    g, flights = batch.margins(both, np.concatenate([low, high]))
    g_low, g_high = g[:count], g[count:]
    passed = flights.passed[count:]
    ends = np.column_stack([flights.last(batch.ix)[count:], flights.last(batch.iz)[count:]])
    roots = [_Root("root") for _ in range(count)]
    for i in range(count):
        if not passed[i]:
            roots[i] = _Root("not_reached", high[i], 1, step=batch.grid.step, end=(float(ends[i, 0]), float(ends[i, 1])))
        elif not g_high[i] >= 0.0:
            roots[i] = _Root("infeasible", high[i], 1, step=batch.grid.step)
        elif g_low[i] >= 0.0:
            roots[i] = _Root("ambient", low[i], 1, 0.0, batch.grid.step)
    rows = np.array([i for i in range(count) if roots[i].status == "root"], dtype=int)
    if rows.size:
        _bracket(batch, rows, low[rows], high[rows], g_low[rows], g_high[rows], roots)
    return roots


def _bracket(batch: _Batch, rows, low, high, g_low, g_high, roots: list[_Root]) -> None:
    """Narrow the brackets of the points ``rows`` to :data:`TOLERANCE` and store their roots (the error check comes later)."""
    brackets = Brackets(low, high, g_low, g_high, TOLERANCE)
    for _ in range(_MAX_ITERATIONS):
        if not brackets.open.any():
            break
        open_ = np.nonzero(brackets.open)[0]
        trial = brackets.trials()
        value = np.full(rows.size, np.nan)
        value[open_] = batch.margins(rows[open_], trial[open_])[0]
        brackets.update(trial, value)
    slope = brackets.slope()
    for k, i in enumerate(rows):
        status = "iteration_limit" if brackets.open[k] else "root"
        roots[i] = _Root(status, float(brackets.holds[k]), int(brackets.iterations[k]), step=batch.grid.step,
                         margin=float(brackets.f_holds[k]), slope=float(slope[k]), fails=float(brackets.fails[k]))


def _use_jit(points: int) -> bool:
    setting = jit_setting()
    if setting is not None:
        return setting
    return points * _TRIALS_PER_POINT >= _JIT_LAUNCHES and compiler_available()


def _solve_points(points: list[_Point], jit: bool | None = None, step: float | None = None) -> list[_Root]:
    """The roots of prepared points, solved in batches of one structure at the batch ``step`` (:data:`STEP`; input order kept)."""
    step = STEP if step is None else step
    jit = _use_jit(len(points)) if jit is None else jit
    roots: list[_Root | None] = [None] * len(points)
    groups: dict[tuple, list[int]] = {}
    for k, point in enumerate(points):
        groups.setdefault(point.key(), []).append(k)
    for members in groups.values():
        for start in range(0, len(members), _BATCH):
            chunk = members[start : start + _BATCH]
            started = time.perf_counter()
            batch = _Batch([points[k] for k in chunk], _grid([points[k] for k in chunk], jit, step))
            found = _solve_batch(batch)
            share = (time.perf_counter() - started) / len(chunk)
            for k, root in zip(chunk, found):
                root.seconds = share
                roots[k] = root
    return roots  # type: ignore[return-value]


def _released(point: _Point, temperature: float):
    scenario = point.flight.scenario
    return replace(scenario, launch=replace(scenario.launch, envelope_temperature=min(temperature, point.limit)))


def _flown(verification) -> CollocationTrajectory | None:
    """The re-simulated flight at the answer in the result's trajectory slot (the shooting has no collocation)."""
    trajectory = verification.trajectory
    if trajectory is None:
        return None
    # its states when first read (a study reads none: a batch verification's are resampled only then)
    return CollocationTrajectory(trajectory.t, partial(getattr, trajectory, "states"), np.zeros((trajectory.t.size, 1)),
                                 np.ones(trajectory.t.size, bool), trajectory.state_names, ("burner_fraction",))


def _verifications(points: list[_Point], roots: list[_Root]) -> list[Verification | None]:
    """The re-simulation of every answer (a root, or ambient), all verified together; None for the other points.

    Each root's ``error`` is set from its re-simulated flight (the error check of the module notes).
    """
    answered = [k for k, root in enumerate(roots) if root.status in _ANSWERS]
    found = verify_launches([_released(points[k], roots[k].temperature) for k in answered],
                            [points[k].flight.clearance for k in answered], [points[k].limit for k in answered])
    verifications: list[Verification | None] = [None] * len(points)
    for k, verification in zip(answered, found):
        verifications[k] = verification
    checked = [k for k in answered if roots[k].status == "root"]
    for k, margin in zip(checked, _verified_margins([points[k] for k in checked], [verifications[k] for k in checked])):
        with np.errstate(invalid="ignore", divide="ignore"):
            roots[k].error = float(abs(margin - roots[k].margin) / roots[k].slope)
    # Where g jumps at the answer (its slope not finite: a flight that never comes down, or one short of an obstacle,
    # on one side) no slope measures the step's error; the failing end re-simulated too does: failing there as
    # well, the re-simulation's own answer lies within the bracket, its width the error.
    jumps = [k for k in checked if not math.isfinite(roots[k].slope) and verifications[k].clears]
    if jumps:
        failing = verify_launches([_released(points[k], roots[k].fails) for k in jumps],
                                  [points[k].flight.clearance for k in jumps], [points[k].limit for k in jumps])
        for k, verdict in zip(jumps, failing):
            roots[k].error = abs(roots[k].temperature - roots[k].fails) if not verdict.clears else math.nan
    return verifications


def _verified_margins(points: list[_Point], verifications: list[Verification]) -> np.ndarray:
    """g of each verification's re-simulated flight (NaN where it has none to measure), as the batch flights' g.

    On its samples every :data:`_CHECK_SPACING` counted back from its last, its end exactly (as the batch
    flights'). A flight cut at a ground contact is measured on the verification's judged samples, continued
    past the ground: on its output step, their heights and distances interpolated linearly (~1e-5 m at
    0.01 s), the climb rate their slope.
    """
    margins = np.full(len(points), np.nan)
    columns: dict[int, tuple] = {}
    groups: dict[tuple, list[int]] = {}
    for j, (point, verification) in enumerate(zip(points, verifications)):
        flight = verification.trajectory
        if flight is None or flight.t.size < 2:
            continue
        if verification.continued_from is None:
            columns[j] = (flight.state("x"), flight.state("z"), flight.state("vz"))  # by column: the others stay unresampled
        else:
            t = flight.step * np.arange(int(verification.t[-1] / flight.step + 1e-9) + 1)
            z = np.interp(t, verification.t, verification.z)
            columns[j] = (np.interp(t, verification.t, verification.x), z, np.gradient(z, flight.step))
        groups.setdefault((flight.step, point.span.auto, point.key()[-1]), []).append(j)  # the same sampling, end and edges
    for (step, auto, _), members in groups.items():
        stride = max(1, int(_CHECK_SPACING / step + 1e-9))
        sizes = [columns[j][0].size for j in members]
        firsts = [(size - 1) % stride for size in sizes]
        lengths = np.array([-(-(size - first) // stride) for size, first in zip(sizes, firsts)])
        states = np.full((len(members), 3, int(lengths.max())), np.nan)
        for row, (j, first, length) in enumerate(zip(members, firsts, lengths)):
            for column, values in enumerate(columns[j]):
                states[row, column, :length] = values[first::stride]
        end_time = None
        if auto:  # its end exactly, as the batch flights' (times from its first sample taken)
            spans = [points[j].span for j in members]
            end_time = end_times(states[:, 0, :], stride * step, [sp.end_distance for sp in spans], [sp.tail for sp in spans])
            end_time = np.minimum(end_time, stride * step * (lengths - 1))
        sampled = Flights(states, stride * step, lengths - 1, np.ones(len(members), bool), end_time)
        margins[members] = clearance_margins(sampled, 0, 1, 2, _profiles([points[j] for j in members]))
    return margins


def _verified(points: list[_Point], roots: list[_Root], jit: bool | None
              ) -> tuple[list[_Root], list[Verification | None], dict[int, OptimizationResult]]:
    """The roots after the error check, their verifications, and the ground-only answers of points the check found not
    reached (by position; see the module notes): a root whose error exceeds :data:`TOLERANCE` is solved again at half
    the step, and verified again, at most :data:`_HALVINGS` times.

    A re-solve that changes the point's status (the finer flights find it not reached, say) replaces the first
    answer only where that answer's verification failed: a verified answer stays, its error stated.
    """
    roots = list(roots)
    verifications = _verifications(points, roots)
    unreached: list[int] = []
    for halvings in range(1, _HALVINGS + 1):
        # an error too large where the slope is finite (where it is not, the clearance jumps at the answer: a flight
        # just short of an obstacle on the failing side, which no step measures), or an answer the re-simulation fails
        again = [k for k, root in enumerate(roots) if root.status == "root" and (
                 (not root.error <= TOLERANCE and math.isfinite(root.slope)) or not _cleared(verifications[k]))]
        if not again:
            break
        redone = _solve_points([points[k] for k in again], jit, STEP * 0.5**halvings)
        for k, root, verification in zip(again, redone, _verifications([points[k] for k in again], redone)):
            root.seconds += roots[k].seconds
            if root.status in _ANSWERS or not _cleared(verifications[k]):
                roots[k], verifications[k] = root, verification
                if root.status == "not_reached":
                    unreached.append(k)
            else:
                roots[k].seconds = root.seconds
    return roots, verifications, _grounds(points, roots, unreached, jit)


def _cleared(verification: Verification | None) -> bool:
    return verification is not None and verification.clears


def _grounds(points: list[_Point], roots: list[_Root], unreached: list[int], jit: bool | None) -> dict[int, OptimizationResult]:
    """The verified ground-only answers of the points ``unreached`` (positions), as the NLP path gives a point not reached."""
    if not unreached:
        return {}
    ground_points = [_ground_only_point(points[k]) for k in unreached]
    ground_roots, ground_verifications, _ = _verified(ground_points, _solve_points(ground_points, jit), jit)
    grounds = {}
    for k, ground_point, ground_root, verification in zip(unreached, ground_points, ground_roots, ground_verifications):
        grounds[k] = _result(ground_point, ground_root, verification=verification)
        roots[k].seconds += ground_root.seconds
    return grounds


def _result(point: _Point, root: _Root, ground: OptimizationResult | None = None,
            verification: Verification | None = None) -> OptimizationResult:
    """The OptimizationResult of a solved point, verified by re-simulation (statuses and messages as the NLP path's).

    ``verification``: the answer's re-simulation, if already done (:func:`_verifications`).
    """
    spec, flight, limit = point.spec, point.flight, point.limit
    common = dict(task=spec.task, max_envelope_temperature=limit, clearance=flight.clearance, iterations=root.iterations,
                  solve_time=root.seconds, minimised=spec.objective.state,
                  extras={"solver": "shooting", "step_s": root.step, "temperature_error_K": root.error})
    if root.status == "not_reached":
        why = not_reached_message(point.span, flight.clearance, root.end[0], root.end[1], spec.flight_words())
        return not_reached_result(why, ground, flight.clearance)
    if root.status == "iteration_limit":
        return OptimizationResult(success=False, status=OptimizationStatus.ITERATION_LIMIT, solver_status="iteration_limit",
                                  message=f"the bracket on the release temperature did not close within {_MAX_ITERATIONS} iterations",
                                  objective=math.nan, launch_temperature=root.temperature, collocation=None, **common)
    if root.status == "infeasible":
        diagnosis = verify_launch(spec.diagnosis.scenario(flight.scenario), flight.clearance, limit)
        if not diagnosis.clears:
            message = diagnose(diagnosis, spec.effort_words(), flight_end_words(flight.scenario),
                               spec.words.nothing.format(limit=celsius(limit)))
            return OptimizationResult(success=False, status=OptimizationStatus.INFEASIBLE, solver_status="fails_at_limit",
                                      message=message, objective=math.nan, launch_temperature=limit, collocation=None,
                                      diagnosis=diagnosis, **common)
    temperature = root.temperature
    if verification is None:
        verification = verify_launch(_released(point, temperature), flight.clearance, limit)
    if verification.clears and (root.status != "root" or root.error <= TOLERANCE):
        status, message = OptimizationStatus.SUCCESS, f"{spec.words.of(spec.words.answer, temperature)}; {verification.message}"
    elif verification.clears:  # verified, but not shown to be the least within TOLERANCE
        accuracy = (f"its error from the {root.step:g}-s batch step is {root.error:.1e} K, above the {TOLERANCE:g} K asked"
                    if math.isfinite(root.error) else "its error from the batch step is not measured (the clearance jumps there)")
        status, message = OptimizationStatus.ACCEPTABLE, f"{spec.words.of(spec.words.answer, temperature)}; {accuracy}; {verification.message}"
    else:
        status = OptimizationStatus.VERIFICATION_FAILED
        message = f"the shooting converged to {spec.words.of(spec.words.value, temperature)} but the {verification.message}"
    solver_status = {"root": "bracket_converged", "ambient": "holds_at_ambient"}.get(root.status, "holds_at_limit")
    return OptimizationResult(success=status.is_success, status=status, solver_status=solver_status, message=message,
                              objective=temperature, launch_temperature=temperature, collocation=_flown(verification),
                              verification=verification, **common)


def solve(scenarios: list, jit: bool | None = None) -> list[OptimizationResult]:
    """``min_launch_temperature`` of each scenario (its ``optimize:`` block; no burners) by shooting, verified.

    The Python entry point of the study path (tests, benchmarks): each
    scenario as ``launchopt.optimize(scenario)`` would plan it.

    Raises
    ------
    ScenarioError
        A scenario's optimize settings do not fit its flight.
    """
    return _solved([_prepare(scenario) for scenario in scenarios], jit)


def _solved(points: list[_Point], jit: bool | None) -> list[OptimizationResult]:
    roots, grounds = _roots(points, jit)
    roots, verifications, more = _verified(points, roots, jit)
    grounds.update(more)
    return [_result(point, root, grounds.get(k), verifications[k]) for k, (point, root) in enumerate(zip(points, roots))]


def _roots(points: list[_Point], jit: bool | None) -> tuple[list[_Root], dict[int, OptimizationResult]]:
    """The points' roots, and the verified ground-only answers of those not reached (by position)."""
    roots = _solve_points(points, jit)
    return roots, _grounds(points, roots, [k for k, root in enumerate(roots) if root.status == "not_reached"], jit)
