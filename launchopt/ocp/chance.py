"""chance: one decision whose probability of a strike is at most ``risk``, verified by a fresh Monte Carlo.

The verification flies ``samples`` fresh launches and passes only when the
Wilson upper bound of P(strike) is at most ``risk``. An answer whose exact
P(strike) were ``risk`` would fail about half the time, so every answer is
designed for a smaller probability, :func:`design_risk`: the largest p for
which a verification of that size passes with probability 0.99 (if it
fails all the same, the design's share is lowered by a fifth and the answer
found and verified afresh, at most twice). That is how
conservative the answer is, and the report says it (``design_risk``).

Two ways to the answer:

- **exact, by a quantile**: the release temperature alone is decided and one
  value is uncertain. A hotter release clears more (it lifts more and weighs
  less at every instant), so if the launches that strike at the answer are
  exactly one tail of that value, P(strike) is that tail's probability, and
  the least release temperature with P(strike) = p is the single-scenario
  answer at the p or the 1 - p quantile, whichever is hotter. Both are solved;
  a scan of the value at the hotter one checks that the strikes are one tail
  and the clearance monotone in the value (it is not assumed). Then the
  answer is exact (``exact: true``) and its P(strike) is the design's.
- **sampled scenarios with a back-off** otherwise (a burn plan, several
  values, or a scan that is not monotone): a design sample of ``samples``
  draws (independent of the verification's) is flown at the answer for the
  scenario of the values' medians; the draws whose clearance ranks at the
  design's quantile (the hardest kept ones) become the NLP's scenarios beside
  it, and a height ``back_off`` added to every requirement of theirs is
  tuned until the design sample's strikes are the design's share: its
  quantile of clearance is between 0 and :data:`CONSERVATIVE` metres. If the
  fresh verification still fails, the design's share is lowered and the
  tuning repeated, with another fresh verification.
"""

from __future__ import annotations

import math
from statistics import NormalDist

import numpy as np

from ..errors import ParameterError
from .montecarlo import Launches, wilson_interval
from .result import OptimizationResult
from .robust import RobustProblem, RobustReport, finish

__all__ = ["solve_chance", "design_risk", "CONSERVATIVE", "BOUNDARY_SCENARIOS"]

#: Sampled scenarios: the design sample's quantile of clearance may end this far above 0. [m]
CONSERVATIVE = 0.05
#: Sampled scenarios: the draws at the design's quantile that join the NLP.
BOUNDARY_SCENARIOS = 4
_POWER = 0.99  #: the probability that a verification of an answer at the design's risk passes
_ROUNDS = 8  #: back-off solves per design risk at most
_RETRIES = 2  #: lower design risks after a failed verification at most
_SCAN = 2001  #: values of the monotonicity scan
_PICKS = 1  #: solves that (re)pick the NLP's draws before the back-off is tuned


def _log_binomial(k: int, n: int, p: float) -> float:
    return math.lgamma(n + 1) - math.lgamma(k + 1) - math.lgamma(n - k + 1) + k * math.log(p) + (n - k) * math.log1p(-p)


def _binomial_cdf(k: int, n: int, p: float) -> float:
    return min(1.0, sum(math.exp(_log_binomial(i, n, p)) for i in range(k + 1)))


def design_risk(risk: float, samples: int, confidence: float, power: float = _POWER) -> float:
    """The largest exact P(strike) whose ``samples``-launch verification passes (Wilson upper bound <= ``risk``) with ``power``.

    Raises
    ------
    ParameterError
        Even no strike at all would not pass: too few samples for this risk.
    """
    if wilson_interval(0, samples, confidence)[1] > risk:
        z = NormalDist().inv_cdf(0.5 + confidence / 2.0)
        need = math.ceil(z * z * (1.0 - risk) / risk) + 1  # (0 strikes) upper bound z^2 / (n + z^2) <= risk
        raise ParameterError("samples", f"{samples} launches cannot show P(strike) <= {risk:g} at {confidence:g} "
                             f"(even none striking gives an upper bound above it): use at least {need}")
    low, high = 0, samples
    while low < high:  # the most strikes whose upper bound passes
        middle = (low + high + 1) // 2
        low, high = (middle, high) if wilson_interval(middle, samples, confidence)[1] <= risk else (low, middle - 1)
    most = low
    p_low, p_high = 1e-12, risk
    for _ in range(60):
        p = 0.5 * (p_low + p_high)
        p_low, p_high = (p, p_high) if _binomial_cdf(most, samples, p) >= power else (p_low, p)
    return p_low


def solve_chance(problem: RobustProblem) -> OptimizationResult:
    """The chance-constrained answer of ``problem`` (see the module notes)."""
    settings = problem.settings
    intervals = [v.path for v in problem.uncertainty.values if not v.distribution.probabilistic]
    if intervals:
        raise ParameterError("uncertainty", f"chance needs probabilities; {', '.join(intervals)} is an interval: give uniform, "
                             "triangular or normal, or use method: worst_case")
    target = design_risk(settings.risk, settings.samples, settings.confidence)
    if not problem.burns and len(problem.uncertainty.values) == 1:
        streams = problem.streams(2 + _RETRIES)[1:]
        for retry in range(_RETRIES + 1):
            answer = _by_quantile(problem, target * 0.8 ** retry, streams[retry])
            if answer is None or answer.success or answer.robust.risk_estimate is None:
                break
        if answer is not None:
            return answer
    return _by_sampled_scenarios(problem, target)


def _tail(problem: RobustProblem, probability: float) -> dict[str, float]:
    value = problem.uncertainty.values[0]
    return {value.path: problem.uncertainty.quantile(problem.scenario, value.path, probability)}


def _by_quantile(problem: RobustProblem, target: float, rng: np.random.Generator) -> OptimizationResult | None:
    """The single-scenario answer at the binding quantile, if the scan shows the strikes one tail; else None."""
    path = problem.uncertainty.values[0].path
    low, high = _tail(problem, target), _tail(problem, 1.0 - target)
    results = [problem.solve([low]), problem.solve([high])]
    if not all(r.success for r in results):
        failed = next(r for r in results if not r.success)
        report = RobustReport("chance", (low, high), {}, None, None, 0, problem.settings.confidence, risk=problem.settings.risk,
                              design_risk=target, iterations=2, note="no answer at a tail quantile")
        return finish(problem, failed, report, False, f"chance over {problem.uncertainty.describe()}: no answer at the "
                      f"{100 * target:.3g} % or {100 * (1 - target):.4g} % quantile")
    side = int(np.argmax([r.launch_temperature for r in results]))  # the hotter one binds
    result, binding = results[side], (low, high)[side]
    decision, horizon = problem.decision(result), problem.horizon(result)
    value = problem.uncertainty.values[0]
    scan = value.shift(problem.scenario) + value.distribution.quantile(np.linspace(1e-5, 1.0 - 1e-5, _SCAN))
    launches = problem.fly(decision, {path: scan}, horizon)
    if not _one_tail(launches, scan, binding[path], side):
        return None
    verification = problem.verify(decision, horizon, rng)
    lo, hi = verification.interval(problem.settings.confidence)
    quantile = 100 * (target if side == 0 else 1.0 - target)
    note = (f"exact: the least release temperature with P(strike) = {target:.4g}, the single-scenario answer at the {quantile:.4g} % "
            f"quantile ({problem.describe(binding)}); the strikes are the values beyond it (scan of {_SCAN})")
    report = RobustReport("chance", (binding,), binding, verification.probability, (lo, hi), len(verification),
                          problem.settings.confidence, risk=problem.settings.risk, design_risk=target, exact=True, monotone=True,
                          scan_points=_SCAN, scan_strikes=launches.strikes, iterations=2, note=note,
                          trajectories=problem.trajectories(result))
    return finish(problem, result, report, hi <= problem.settings.risk, _verdict(problem, verification, target, note))


def _one_tail(launches: Launches, scan: np.ndarray, boundary: float, side: int) -> bool:
    """The launches that strike are exactly the scan's values beyond ``boundary`` on the binding side (``side`` 0: below
    it), give or take two scan points around it (one short of the last obstacle counts as struck)."""
    struck = launches.struck
    split = int(np.searchsorted(scan, boundary))
    tail, rest = (struck[: max(0, split - 2)], struck[split + 2 :]) if side == 0 else (struck[split + 2 :], struck[: max(0, split - 2)])
    return bool(np.all(tail) and not np.any(rest))


def _quantile_slack(launches: Launches, index: int) -> float:
    return float(np.sort(launches.slack)[index])


def _boundary(flown: Launches, index: int) -> list[dict[str, float]]:
    """The draws whose clearance ranks ``index`` to ``index + BOUNDARY_SCENARIOS - 1`` (the hardest that must clear)."""
    order = np.argsort(flown.slack, kind="stable")
    return [flown.at(int(i)) for i in order[index : index + BOUNDARY_SCENARIOS]]


def _by_sampled_scenarios(problem: RobustProblem, target: float) -> OptimizationResult:
    """Sampled scenarios with a back-off tuned on a design sample, verified on fresh ones (see the module notes).

    The first solves pick the NLP's scenarios: the medians, then the draws at the design's quantile of clearance
    at the previous answer (for the release temperature alone, the answer is then the design sample's order
    statistic); the later ones keep them and tune the back-off, by the design quantile's clearance (a
    secant step of slope 1: a metre more required is about a metre more flown).
    """
    settings = problem.settings
    streams = problem.streams(2 + _RETRIES)
    design = problem.uncertainty.sample(problem.scenario, streams[0], settings.samples)
    centre = problem.centre()
    designs, back_off, verification, rounds = [centre], 0.0, None, 0
    flown = result = None
    for retry in range(_RETRIES + 1):
        share = target * 0.8 ** retry
        share = max(share - 1.645 * math.sqrt(share * (1.0 - share) / settings.samples), 0.5 * share)  # the design sample's own error
        index = max(0, min(settings.samples - 1, math.floor(share * settings.samples)))
        for attempt in range(_ROUNDS):
            result = problem.solve(designs, back_off)
            rounds += 1
            if not result.success:
                break
            flown = problem.fly(problem.decision(result), design, problem.horizon(result))
            quantile = _quantile_slack(flown, index)
            if len(designs) > 1 and -problem.options.tolerance <= quantile <= CONSERVATIVE:
                break
            if attempt < _PICKS:
                designs = [centre] + _boundary(flown, index)
            else:
                step = -quantile if math.isfinite(quantile) else max(1.0, 2.0 * abs(back_off))
                tuned = max(back_off + step + (1e-3 if step > 0 else 0.0), -problem.clearance.margin)
                if tuned == back_off:  # no margin left to give back: as little conservatism as the requirements allow
                    break
                back_off = tuned
        if not result.success or flown is None:
            break
        verification = problem.verify(problem.decision(result), problem.horizon(result), streams[1 + retry])
        if verification.interval(settings.confidence)[1] <= settings.risk:
            break
    return _sampled_report(problem, result, designs, back_off, target, rounds, flown, verification)


def _sampled_report(problem: RobustProblem, result: OptimizationResult, designs, back_off: float, target: float, rounds: int,
                    flown: Launches, verification: Launches | None) -> OptimizationResult:
    settings, what = problem.settings, f"chance over {problem.uncertainty.describe()}"
    if not result.success or verification is None:
        report = RobustReport("chance", tuple(designs), {}, None, None, 0, settings.confidence, risk=settings.risk, design_risk=target,
                              back_off=back_off, iterations=rounds, note="no answer over the sampled scenarios")
        return finish(problem, result, report, False, f"{what}: no answer over {len(designs)} sampled scenarios (back-off {back_off:+.2f} m)")
    low, high = verification.interval(settings.confidence)
    plan = problem.plan_decision(result)
    plan_mc = None if plan is None else problem.fly(plan, verification.values, verification.horizon)
    note = (f"sampled scenarios: {len(designs)} in the NLP ({len(designs) - 1} at the design quantile of {len(flown)} design draws, "
            f"and the medians), every requirement raised by a back-off of {back_off:+.3f} m, tuned until "
            f"{100 * np.mean(flown.struck):.3g} % of the design draws strike")
    report = RobustReport(
        "chance", tuple(designs), verification.at(verification.worst), verification.probability, (low, high), len(verification),
        settings.confidence, risk=settings.risk, design_risk=target, exact=False, back_off=back_off, iterations=rounds,
        plan_risk_estimate=None if plan_mc is None else plan_mc.probability,
        plan_risk_interval=None if plan_mc is None else plan_mc.interval(settings.confidence), note=note,
        trajectories=problem.trajectories(result),
    )
    return finish(problem, result, report, high <= settings.risk, _verdict(problem, verification, target, note))


def _verdict(problem: RobustProblem, verification: Launches, target: float, how: str) -> str:
    settings = problem.settings
    low, high = verification.interval(settings.confidence)
    passed = "passes" if high <= settings.risk else "FAILS"
    return (f"chance P(strike) <= {settings.risk:g} over {problem.uncertainty.describe()}: {how}; designed for P(strike) {target:.4g} "
            f"so that a {settings.samples}-launch verification passes; a fresh Monte Carlo of {len(verification)} launches {passed}: "
            f"P(strike) {verification.probability:.4g}, {100 * settings.confidence:g} % interval [{low:.4g}, {high:.4g}]")
