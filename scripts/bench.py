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
from launchopt.compiled import compiled, evaluate
from launchopt.simulate import integrate, interpreted_grid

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
    grid_c = compiled(interpreted_grid(model.options, Method.RK4, n), enable=True)  # C, cached on disk; interpreted without a compiler
    ours_rk4_c = lambda: evaluate(grid_c, x0, controls, p, h)[0]
    t_peer, t_cvodes, t_rk4, t_sim, t_rk4_c = (median_time(f, repeats) for f in (peer, ours_cvodes, ours_rk4, ours_simulate, ours_rk4_c))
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
        "rk4_compiled_s": t_rk4_c,
        "speedup_rk4_compiled": t_peer / t_rk4_c,
        "max_abs_difference_rk4_compiled_vs_interpreted": float(np.max(np.abs(ours_rk4_c().T - ours_rk4()))),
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


def bench_monte_carlo(scenario, samples: int, peer_subset: int, seed: int = 1) -> dict:
    """simulate_many over C_L, C_Dx, C_vm +-20 % vs a solve_ivp loop on a subset (scaled)."""
    import dataclasses

    from scipy.integrate import solve_ivp

    rng = np.random.default_rng(seed)
    b = scenario.balloon
    draws = {
        "balloon.lift_coefficient": b.lift_coefficient * rng.uniform(0.8, 1.2, samples),
        "balloon.drag_coefficient_lateral": b.drag_coefficient_lateral * rng.uniform(0.8, 1.2, samples),
        "balloon.virtual_mass_coefficient": b.virtual_mass_coefficient * rng.uniform(0.8, 1.2, samples),
    }
    stop = dataclasses.replace(scenario, ground=dataclasses.replace(scenario.ground, after_contact=launchopt.params.AfterContact.STOP))
    start = time.perf_counter()
    columns = launchopt.simulate_many(stop, draws, method="rk4", jit=False)
    ours = time.perf_counter() - start
    # Compiled map: compile (about 1 s, cached on disk) on a first batch, then time the whole run.
    launchopt.simulate_many(stop, {k: v[: min(256, samples)] for k, v in draws.items()}, method="rk4", jit=True)
    start = time.perf_counter()
    columns_c = launchopt.simulate_many(stop, draws, method="rk4", jit=True)
    ours_c = time.perf_counter() - start
    finals_i = np.column_stack([columns[k] for k in ("final_distance_m", "final_height_m", "final_vertical_speed_m_s")])
    finals_c = np.column_stack([columns_c[k] for k in ("final_distance_m", "final_height_m", "final_vertical_speed_m_s")])
    duration = scenario.simulation.duration
    finals, start = [], time.perf_counter()
    for k in range(peer_subset):
        point = dataclasses.replace(stop, balloon=dataclasses.replace(
            b, lift_coefficient=draws["balloon.lift_coefficient"][k],
            drag_coefficient_lateral=draws["balloon.drag_coefficient_lateral"][k],
            virtual_mass_coefficient=draws["balloon.virtual_mass_coefficient"][k]))
        y0 = [0.0, scenario.wind.speed, 0.0, 0.0]
        finals.append(solve_ivp(numpy_peer_rhs(point), (0.0, duration), y0, method="RK45", rtol=1e-8, atol=1e-10).y[:, -1])
    peer_subset_time = time.perf_counter() - start
    peer = peer_subset_time * samples / peer_subset
    finals = np.array(finals)
    ours_final = np.column_stack([columns["final_distance_m"][:peer_subset], columns["final_height_m"][:peer_subset]])
    contact = np.isfinite(columns["ground_contact_time_s"][:peer_subset])
    relative = np.abs(ours_final[~contact] - finals[~contact][:, [0, 2]]) / np.maximum(1.0, np.abs(finals[~contact][:, [0, 2]]))
    return {
        "samples": samples,
        "ours_s": ours,
        "peer_s_scaled": peer,
        "peer_subset": peer_subset,
        "speedup": peer / ours,
        "ours_compiled_s": ours_c,
        "speedup_compiled": peer / ours_c,
        "max_relative_difference_compiled_vs_interpreted": float(np.max(np.abs(finals_c - finals_i) / np.maximum(1.0, np.abs(finals_i)))),
        "max_relative_final_state_difference": float(relative.max()) if relative.size else float("nan"),
        "goal": ">= 50x, final states within 1e-4 relative",
        "note": f"the solve_ivp loop was timed on {peer_subset} points and scaled to {samples}",
    }


def _fuel_problem():
    scenario = launchopt.load_scenario(ROOT / "problems" / "powerline_min_fuel.yaml")
    return scenario


def slsqp_min_fuel_peer(scenario, levels: int = 20) -> dict:
    """Single shooting: 20 piecewise-constant burner levels after the delay, SLSQP, solve_ivp RK45."""
    from scipy.integrate import solve_ivp
    from scipy.optimize import minimize

    b, site, th, bu = scenario.balloon, scenario.site, scenario.thermal, scenario.burners
    opt = scenario.optimize
    horizon, delay = opt.horizon or scenario.simulation.duration, opt.reaction_delay
    limit = opt.max_envelope_temperature or th.never_exceed_temperature
    (line,) = scenario.obstacles
    need = line.height + opt.clearance_margin
    rho_a = site.pressure / (site.gas_constant * site.temperature)
    area = math.pi * b.envelope_diameter**2 / 4.0
    surface = th.area(b.envelope_volume)
    power = bu.installed_power
    edges = np.linspace(delay, horizon, levels + 1)

    def rhs(t, y, q):
        x, u, z, vz, tg, fuel = y
        k = min(max(int(np.searchsorted(edges, t, side="right")) - 1, 0), levels - 1)
        qk = q[k] if t >= delay else 0.0
        rho_g = site.pressure / (site.gas_constant * tg)
        mass = rho_g * b.envelope_volume + b.virtual_mass_coefficient * rho_a * b.envelope_volume + b.inert_mass
        half = 0.5 * rho_a * area
        dvz = (site.gravity * b.envelope_volume * (rho_a - rho_g) - b.inert_mass * site.gravity
               + half * b.lift_coefficient * u * u - half * b.drag_coefficient_vertical * abs(vz) * vz) / mass
        dtg = (bu.efficiency * qk * power - th.heat_loss_coefficient * surface * (tg - site.temperature)) / (rho_g * b.envelope_volume * th.specific_heat)
        return [scenario.wind.speed - u, -half * b.drag_coefficient_lateral * abs(u) * u / mass, vz, dvz, dtg, qk * power / bu.fuel_heating_value]

    def flight(q):
        y0 = [0.0, scenario.wind.speed, 0.0, 0.0, scenario.launch.envelope_temperature, 0.0]
        return solve_ivp(rhs, (0.0, horizon), y0, args=(q,), method="RK45", rtol=1e-8, atol=1e-10, dense_output=True, max_step=0.5)

    cache = {}

    def run(q):
        key = tuple(np.round(q, 12))
        if key not in cache:
            cache[key] = flight(q)
        return cache[key]

    def height_at_line(q):
        sol = run(q)
        t = np.linspace(0.0, horizon, 2001)
        x, z = sol.sol(t)[0], sol.sol(t)[2]
        return float(np.interp(line.distance, x, z)) - need if x[-1] >= line.distance else -need

    constraints = [
        {"type": "ineq", "fun": height_at_line},
        {"type": "ineq", "fun": lambda q: limit - float(np.max(run(q).sol(np.linspace(0.0, horizon, 901))[4]))},
        {"type": "ineq", "fun": lambda q: float(np.min(run(q).sol(np.linspace(0.0, horizon, 901))[2]))},
    ]
    start = time.perf_counter()
    result = minimize(lambda q: float(run(q).y[5, -1]), np.full(levels, 0.2), method="SLSQP", bounds=[(0.0, 1.0)] * levels,
                      constraints=constraints, options={"maxiter": 200, "ftol": 1e-9})
    elapsed = time.perf_counter() - start
    return {"fuel_kg": float(run(result.x).y[5, -1]), "time_s": elapsed, "success": bool(result.success), "iterations": int(result.nit),
            "line_margin_m": height_at_line(result.x)}


def bench_min_fuel(intervals: int) -> dict:
    scenario = _fuel_problem()
    import dataclasses

    scenario = dataclasses.replace(scenario, optimize=dataclasses.replace(scenario.optimize, intervals=intervals))
    launchopt.optimize(scenario)  # build once
    start = time.perf_counter()
    result = launchopt.optimize(scenario)
    ours = time.perf_counter() - start
    peer = slsqp_min_fuel_peer(scenario)
    return {
        "intervals": intervals,
        "ours_s": ours,
        "ours_solve_s": result.solve_time,
        "ours_fuel_kg": result.fuel,
        "ours_iterations": result.iterations,
        "ours_success": result.success,
        "peer": "scipy SLSQP single shooting, 20 levels, solve_ivp RK45 rtol 1e-8",
        "peer_s": peer["time_s"],
        "peer_fuel_kg": peer["fuel_kg"],
        "peer_success": peer["success"],
        "peer_line_margin_m": peer["line_margin_m"],
        "speedup": peer["time_s"] / ours,
        "goal": ">= 10x at an objective no worse; <= 50 Ipopt iterations",
    }


def bench_study(points: int, workers: int) -> dict:
    """ms per point of a min_launch_temperature study, and --workers N against 1."""
    import tempfile

    from launchopt.scenario import read_yaml
    from launchopt.studies import ProcessExecutor, SerialExecutor, run_study, study_from_dict

    data = read_yaml(ROOT / "problems" / "study_launch_envelope.yaml")
    side = max(2, int(round(math.sqrt(points))))
    data["study"]["grid"] = {"wind.speed": {"start": "2 kn", "stop": "16 kn", "num": side},
                             "balloon.inert_mass": {"start": "700 kg", "stop": "850 kg", "num": max(1, points // side)}}
    study = study_from_dict(data, source="bench")
    timings = {}
    for label, executor in (("serial", SerialExecutor()), (f"{workers}_workers", ProcessExecutor(workers))):
        with tempfile.TemporaryDirectory() as work:
            start = time.perf_counter()
            run_study(study, Path(work) / "out", executor=executor, progress=False, figures=False)
            timings[label] = time.perf_counter() - start
    return {
        "points": len(study),
        "serial_ms_per_point": 1e3 * timings["serial"] / len(study),
        "parallel_ms_per_point": 1e3 * timings[f"{workers}_workers"] / len(study),
        "workers": workers,
        "speedup": timings["serial"] / timings[f"{workers}_workers"],
        "goal": ">= 1.7x with 2 workers",
    }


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
    results["monte_carlo"] = bench_monte_carlo(scenario, 200 if args.quick else 10000, 20 if args.quick else 200)
    results["min_fuel"] = bench_min_fuel(20 if args.quick else 100)
    results["study"] = bench_study(4 if args.quick else 1000, 2)

    single = results["single_launch"]
    print(f"{'benchmark':52s} {'ours':>10s} {'peer':>10s} {'ratio':>8s}  goal")
    print(f"{'one case-U launch, cvodes (built, reused)':52s} {single['cvodes_s'] * 1e3:8.2f}ms {single['peer_s'] * 1e3:8.2f}ms {single['speedup_cvodes']:7.1f}x  {single['goal']}")
    print(f"{'one case-U launch, RK4 0.1 s (built, reused)':52s} {single['rk4_s'] * 1e3:8.2f}ms {single['peer_s'] * 1e3:8.2f}ms {single['speedup_rk4']:7.1f}x")
    print(f"{'one case-U launch, RK4 0.1 s compiled to C (opt-in)':52s} {single['rk4_compiled_s'] * 1e3:8.2f}ms {single['peer_s'] * 1e3:8.2f}ms {single['speedup_rk4_compiled']:7.1f}x")
    print(f"{'one case-U launch, launchopt.simulate() whole':52s} {single['simulate_s'] * 1e3:8.2f}ms {single['peer_s'] * 1e3:8.2f}ms {single['speedup_simulate']:7.1f}x")
    print(f"  agreement with the peer: max |dz| cvodes {single['max_abs_z_difference_cvodes_vs_peer_m']:.1e} m, rk4 {single['max_abs_z_difference_rk4_vs_peer_m']:.1e} m")
    print("simulation time vs horizon: " + ", ".join(f"{r['horizon_s']} s: {r['simulate_s'] * 1e3:.1f} ms" for r in results["horizon_growth"]))
    print("min_launch_temperature (powerline) vs intervals: " + ", ".join(
        f"{r['intervals']}: {r['total_s'] * 1e3:.0f} ms, {r['iterations']} it" for r in results["ocp_growth"]))
    mc = results["monte_carlo"]
    print(f"{'Monte Carlo, ' + str(mc['samples']) + ' launches, simulate_many RK4':52s} {mc['ours_s']:8.2f}s  {mc['peer_s_scaled']:8.2f}s {mc['speedup']:7.1f}x  {mc['goal']}")
    print(f"{'Monte Carlo, same, compiled map (jit=True, opt-in)':52s} {mc['ours_compiled_s']:8.2f}s  {mc['peer_s_scaled']:8.2f}s {mc['speedup_compiled']:7.1f}x  (compiled vs interpreted {mc['max_relative_difference_compiled_vs_interpreted']:.0e} rel.)")
    print(f"  {mc['note']}; max relative final-state difference {mc['max_relative_final_state_difference']:.1e}")
    mf = results["min_fuel"]
    print(f"{'min_fuel, ' + str(mf['intervals']) + ' intervals (built solver reused)':52s} {mf['ours_s']:8.2f}s  {mf['peer_s']:8.2f}s {mf['speedup']:7.1f}x  {mf['goal']}")
    print(f"  fuel: ours {mf['ours_fuel_kg']:.4f} kg in {mf['ours_iterations']} Ipopt iterations; SLSQP peer {mf['peer_fuel_kg']:.4f} kg (success {mf['peer_success']}, line margin {mf['peer_line_margin_m']:+.3f} m)")
    st = results["study"]
    print(f"{'min_launch_temperature study, ' + str(st['points']) + ' points':52s} {st['serial_ms_per_point']:6.0f}ms/pt {st['parallel_ms_per_point']:6.0f}ms/pt {st['speedup']:7.2f}x  {st['goal']}")
    if args.json:
        Path(args.json).write_text(json.dumps(results, indent=2, default=float) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
