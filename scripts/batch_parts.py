"""Thread CPU of simulate_many's parts, per launch, for the issue-17 Monte Carlo batches.

    python scripts/batch_parts.py [--kind wind_temperature|coefficients] [--method rk4|rk2] [--step 0.1] [--calls 5]

Case U with ``after_contact: stop`` and the draws of ``launchopt.benchmarks.bench_monte_carlo_lean``
(2,000 launches). Each part is timed by a wrapper (``time.thread_time``, so the part's own thread's
CPU) over ``--calls`` calls after a first one (maps built, compiled grid loaded): the points built and
checked, the release, the compiled grid (the background thread), the contacts and summaries (and
within them the summary and the contact search), and the process's CPU and wall time. Compare two
trees by running this in alternating processes with ``PYTHONPATH`` set to each. [µs a launch]
"""

from __future__ import annotations

import argparse
import collections
import dataclasses
import time
from pathlib import Path

import launchopt
from launchopt import benchmarks
from launchopt.params import AfterContact
from launchopt.studies import batch

PARTS = (  # (module or class, function, label)
    (batch, "_views", "points built and checked"),
    (batch._Plan, "prepare", "release (parameters, states) and its outputs"),
    (batch, "_integrate", "compiled grid (background thread)"),
    (batch, "_finish_group", "contacts and summaries"),
    (batch, "flight_summary", "  of which flight_summary"),
    (batch, "_contacts", "  of which the contact search"),
)


def _timed(owner, name: str, label: str, totals: dict) -> None:
    function = getattr(owner, name)

    def wrapper(*args, **kwargs):
        start = time.thread_time()
        try:
            return function(*args, **kwargs)
        finally:
            totals[label] += time.thread_time() - start

    setattr(owner, name, wrapper)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--kind", default="wind_temperature", choices=["wind_temperature", "coefficients"])
    parser.add_argument("--method", default="rk4", choices=["rk4", "rk2"])
    parser.add_argument("--step", type=float, default=0.1, help="integration step [s]")
    parser.add_argument("--calls", type=int, default=5)
    parser.add_argument("--samples", type=int, default=2000)
    args = parser.parse_args()
    totals: dict = collections.defaultdict(float)
    for owner, name, label in PARTS:
        _timed(owner, name, label, totals)
    case_u = launchopt.load_scenario(Path(__file__).resolve().parents[1] / "problems" / "daidzic_case_u.yaml")
    scenario = dataclasses.replace(case_u, ground=dataclasses.replace(case_u.ground, after_contact=AfterContact.STOP),
                                   simulation=dataclasses.replace(case_u.simulation, step=args.step))
    draws = benchmarks._lean_draws(scenario, args.kind, args.samples, 1)
    launchopt.simulate_many(scenario, draws, method=args.method)
    totals.clear()
    cpu, wall = time.process_time(), time.perf_counter()
    for _ in range(args.calls):
        launchopt.simulate_many(scenario, draws, method=args.method)
    cpu, wall = time.process_time() - cpu, time.perf_counter() - wall
    per_launch = 1e6 / (args.calls * args.samples)
    print(f"{args.kind}, {args.method} at {args.step:g} s, {args.samples} launches, {args.calls} calls; launchopt from {launchopt.__file__}")
    for _, _, label in PARTS:
        print(f"{label:48s} {totals[label] * per_launch:6.1f}")
    print(f"{'whole call, process CPU':48s} {cpu * per_launch:6.1f}   wall {wall * per_launch:6.1f}")


if __name__ == "__main__":
    main()
