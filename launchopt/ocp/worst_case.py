"""worst_case: one decision that clears every value in the bounds of the uncertain values.

The decision is solved over a finite set of scenarios and checked on a fine
scan of the whole box, on the compiled batch grid:

1. the scenarios: every vertex of the box of the values' bounds (2^d; with
   burners also the centre, whose propane is the objective);
2. solve the multi-flight NLP over them (:meth:`RobustProblem.solve`): the
   least release temperature (or propane) that clears every one;
3. scan: fly that decision at every point of a grid over the box (at least
   ``samples`` points, :meth:`~launchopt.uncertainty.Uncertainty.scan`); a
   point that strikes is added to the scenarios (the worst one: least
   clearance) and the NLP solved again, until the scan finds none.

So the answer clears every scanned value, within the verification's 1 cm;
between scan points it holds as far as the grid resolves the clearance (for
the release temperature, the scan's maximum of single-value minima).
The worst scenario reported is the scan point of least clearance at the
answer: the binding one. A fresh Monte Carlo (intervals drawn uniformly, as
any bounded distribution) gives the P(strike) the summary reports; success
needs a scan without a strike.
"""

from __future__ import annotations


from ..errors import ParameterError
from .result import OptimizationResult
from .robust import RobustProblem, RobustReport, finish

__all__ = ["solve_worst_case", "MAX_ROUNDS"]

MAX_ROUNDS = 8  #: solves of the NLP at most (each after a scan found a striking value)


def _same(a: dict[str, float], b: dict[str, float]) -> bool:
    return all(abs(a[k] - b[k]) <= 1e-9 * max(1.0, abs(a[k])) for k in a)


def solve_worst_case(problem: RobustProblem) -> OptimizationResult:
    """The worst-case answer of ``problem`` (see the module notes).

    Raises
    ------
    ParameterError
        A value without bounds (a normal distribution).
    """
    uncertainty, scenario = problem.uncertainty, problem.scenario
    unbounded = [v.path for v in uncertainty.values if not v.distribution.bounded]
    if unbounded:
        raise ParameterError("uncertainty", f"worst_case clears every value within bounds; {', '.join(unbounded)} is normal "
                             "(no bounds): give an interval, uniform or triangular, or use method: chance")
    designs = ([problem.centre()] if problem.burns else []) + uncertainty.vertices(scenario)
    scan = uncertainty.scan(scenario, problem.settings.samples)
    result, launches, rounds = None, None, 0
    for rounds in range(1, MAX_ROUNDS + 1):
        result = problem.solve(designs)
        if not result.success:
            break
        decision, horizon = problem.decision(result), problem.horizon(result)
        launches = problem.fly(decision, scan, horizon)
        if launches.strikes == 0:
            break
        worst = launches.at(launches.worst)
        if any(_same(worst, d) for d in designs):  # the NLP's own scenario strikes in the batch: nothing to add
            break
        designs.append(worst)
    return _report(problem, result, launches, designs, rounds)


def _report(problem: RobustProblem, result: OptimizationResult, launches, designs: list[dict[str, float]],
            rounds: int) -> OptimizationResult:
    settings, what = problem.settings, f"worst case over {problem.uncertainty.describe()}"
    count = f"{len(designs)} scenario{'s' if len(designs) > 1 else ''}"
    if launches is None or not result.success:
        report = RobustReport("worst_case", tuple(designs), {}, None, None, 0, settings.confidence, iterations=rounds,
                              note="no answer: no decision clears every scenario of the NLP", trajectories=())
        return finish(problem, result, report, False, f"{what}: no answer over {count}")
    decision, horizon = problem.decision(result), problem.horizon(result)
    verification = problem.verify(decision, horizon, problem.streams(1)[0])
    worst = launches.at(launches.worst)
    strikes, points = launches.strikes, len(launches)
    low, high = verification.interval(settings.confidence)
    plan = problem.plan_decision(result)
    plan_mc = None if plan is None else problem.fly(plan, verification.values, horizon)
    note = ("every value of the box (the scan's grid) clears, in open loop (one plan for every value, flown without "
            "correction); between grid points as far as the grid resolves the clearance")
    report = RobustReport(
        "worst_case", tuple(designs), worst, verification.probability, (low, high), len(verification), settings.confidence,
        scan_points=points, scan_strikes=strikes, iterations=rounds,
        plan_risk_estimate=None if plan_mc is None else plan_mc.probability,
        plan_risk_interval=None if plan_mc is None else plan_mc.interval(settings.confidence),
        note=note, trajectories=problem.trajectories(result),
    )
    slack = round(float(launches.slack[launches.worst]), 3) + 0.0  # no "-0.000"
    scanned = (f"{what}: {'every one' if strikes == 0 else f'{strikes}'} of the {points} values of the verification scan "
               f"{'clears' if strikes == 0 else 'STRIKE'} after {rounds} solve{'s' if rounds > 1 else ''} over {count}; "
               f"tightest {problem.describe(worst)} ({slack:+.3f} m); Monte Carlo of {len(verification)} launches: "
               f"P(strike) {verification.probability:.4g}, {100 * settings.confidence:g} % interval [{low:.4g}, {high:.4g}]")
    return finish(problem, result, report, strikes == 0, scanned)
