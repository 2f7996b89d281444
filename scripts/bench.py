"""Benchmarks: launchopt against SciPy peers on the same problems, in one process and one run.

    python scripts/bench.py [--quick] [--json FILE]

Every figure is a ratio against a peer measured in the same run (medians over
repeats), never an absolute goal on seconds. ``--quick`` runs tiny sizes (the
test suite's smoke test uses it so the script cannot rot).
"""

from __future__ import annotations

import argparse
import json
import math
import platform
import statistics
import sys
import time
from pathlib import Path

import numpy as np

import launchopt
from launchopt.model import build_model, model_options
from launchopt.params import Method
from launchopt.simulate import integrate

ROOT = Path(__file__).resolve().parents[1]


def median_time(function, repeats: int) -> float:
    """Median wall time of ``function()`` over ``repeats`` calls (after one warm-up call). [s]"""
    function()
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        function()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def numpy_peer_rhs(scenario):
    """Paper Eqs. (1)-(4) in plain numpy (uniform wind, frozen T_g): the SciPy peer's equations."""
    b, site = scenario.balloon, scenario.site
    rho_a = site.pressure / (site.gas_constant * site.temperature)
    rho_g = site.pressure / (site.gas_constant * scenario.launch.envelope_temperature)
    mass = rho_g * b.envelope_volume + b.virtual_mass_coefficient * rho_a * b.envelope_volume + b.inert_mass
    half_rho_area = 0.5 * rho_a * math.pi * b.envelope_diameter**2 / 4.0
    kx, kz, n = (half_rho_area * c / mass for c in (b.drag_coefficient_lateral, b.drag_coefficient_vertical, b.lift_coefficient))
    static = site.gravity * (b.envelope_volume * (rho_a - rho_g) - b.inert_mass) / mass
    w = scenario.wind.speed

    def rhs(t, y):
        x, u, z, vz = y
        return [w - u, -kx * u * abs(u), vz, static + n * u * u - kz * abs(vz) * vz]

    return rhs


def bench_single_launch(scenario, repeats: int) -> dict:
    from scipy.integrate import solve_ivp

    model = build_model(model_options(scenario))
    p = model.parameters(scenario)
    x0 = model.scenario_initial_state(scenario)
    n = scenario.simulation.n_steps
    h = scenario.simulation.duration / n
    controls = np.zeros((1, n))
    t_eval = h * np.arange(n + 1)
    rhs = numpy_peer_rhs(scenario)
    peer = lambda: solve_ivp(rhs, (0.0, scenario.simulation.duration), x0[:4], method="RK45", rtol=1e-8, atol=1e-10, t_eval=t_eval)
    ours_cvodes = lambda: integrate(model.options, Method.CVODES, x0, controls, p, h, 1e-8, 1e-10)
    ours_rk4 = lambda: integrate(model.options, Method.RK4, x0, controls, p, h)
    ours_simulate = lambda: launchopt.simulate(scenario)
    t_peer, t_cvodes, t_rk4, t_sim = (median_time(f, repeats) for f in (peer, ours_cvodes, ours_rk4, ours_simulate))
    z_peer = peer().y[2]
    z_cvodes = np.concatenate([[x0[2]], ours_cvodes()[:, 2]])
    z_rk4 = np.concatenate([[x0[2]], ours_rk4()[:, 2]])
    return {
        "peer": "scipy solve_ivp RK45 rtol 1e-8 on numpy equations",
        "peer_s": t_peer,
        "cvodes_s": t_cvodes,
        "rk4_s": t_rk4,
        "simulate_s": t_sim,
        "speedup_cvodes": t_peer / t_cvodes,
        "speedup_rk4": t_peer / t_rk4,
        "speedup_simulate": t_peer / t_sim,
        "max_abs_z_difference_cvodes_vs_peer_m": float(np.max(np.abs(z_cvodes - z_peer))),
        "max_abs_z_difference_rk4_vs_peer_m": float(np.max(np.abs(z_rk4 - z_peer))),
        "goal": ">= 10x",
    }


def bench_horizon_growth(scenario, horizons) -> list[dict]:
    import dataclasses

    rows = []
    for horizon in horizons:
        longer = dataclasses.replace(scenario, simulation=dataclasses.replace(scenario.simulation, duration=float(horizon)))
        rows.append({"horizon_s": horizon, "simulate_s": median_time(lambda: launchopt.simulate(longer), 3)})
    return rows


def bench_ocp_growth(scenario, interval_counts) -> list[dict]:
    from launchopt.obstacles import ClearanceRequirement, Obstacle
    from launchopt.ocp import min_launch_temperature

    clearance = ClearanceRequirement((Obstacle("powerline", 150.0, 0.0, 15.0),), margin=2.0)
    rows = []
    for intervals in interval_counts:
        result = min_launch_temperature(scenario, clearance, intervals=intervals)  # builds and caches
        start = time.perf_counter()
        result = min_launch_temperature(scenario, clearance, intervals=intervals)
        rows.append({
            "intervals": intervals,
            "total_s": time.perf_counter() - start,
            "solve_s": result.solve_time,
            "iterations": result.iterations,
            "success": result.success,
            "objective_K": result.objective,
        })
    return rows


def machine() -> dict:
    import casadi
    import scipy

    return {
        "python": sys.version.split()[0],
        "platform": platform.platform(),
        "processor": platform.processor() or platform.machine(),
        "cpus": __import__("os").cpu_count(),
        "numpy": np.__version__,
        "scipy": scipy.__version__,
        "casadi": casadi.__version__,
        "launchopt": launchopt.__version__,
    }


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="tiny sizes (smoke test)")
    parser.add_argument("--json", metavar="FILE", help="also write the results as JSON")
    args = parser.parse_args(argv)
    scenario = launchopt.load_scenario(ROOT / "problems" / "daidzic_case_u.yaml")
    repeats = 3 if args.quick else 21
    results = {"machine": machine(), "quick": args.quick}
    results["single_launch"] = bench_single_launch(scenario, repeats)
    results["horizon_growth"] = bench_horizon_growth(scenario, [15, 30] if args.quick else [15, 30, 60, 120, 240])
    results["ocp_growth"] = bench_ocp_growth(scenario, [20] if args.quick else [50, 100, 200, 400])

    single = results["single_launch"]
    print(f"{'benchmark':52s} {'ours':>10s} {'peer':>10s} {'ratio':>8s}  goal")
    print(f"{'one case-U launch, cvodes (built, reused)':52s} {single['cvodes_s'] * 1e3:8.2f}ms {single['peer_s'] * 1e3:8.2f}ms {single['speedup_cvodes']:7.1f}x  {single['goal']}")
    print(f"{'one case-U launch, RK4 0.1 s (built, reused)':52s} {single['rk4_s'] * 1e3:8.2f}ms {single['peer_s'] * 1e3:8.2f}ms {single['speedup_rk4']:7.1f}x")
    print(f"{'one case-U launch, launchopt.simulate() whole':52s} {single['simulate_s'] * 1e3:8.2f}ms {single['peer_s'] * 1e3:8.2f}ms {single['speedup_simulate']:7.1f}x")
    print(f"  agreement with the peer: max |dz| cvodes {single['max_abs_z_difference_cvodes_vs_peer_m']:.1e} m, rk4 {single['max_abs_z_difference_rk4_vs_peer_m']:.1e} m")
    print("simulation time vs horizon: " + ", ".join(f"{r['horizon_s']} s: {r['simulate_s'] * 1e3:.1f} ms" for r in results["horizon_growth"]))
    print("min_launch_temperature (powerline) vs intervals: " + ", ".join(
        f"{r['intervals']}: {r['total_s'] * 1e3:.0f} ms, {r['iterations']} it" for r in results["ocp_growth"]))
    if args.json:
        Path(args.json).write_text(json.dumps(results, indent=2, default=float) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
