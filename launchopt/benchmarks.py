"""Benchmarks: launchopt against SciPy peers on the same problems, in one process and one run.

    launchopt bench [--quick] [--json FILE] [--problems DIR]
    python scripts/bench.py [--quick] [--json FILE]

Every figure is a ratio against a peer measured in the same run, never an
absolute goal on seconds. Where both are short they are timed in alternation
(peer, ours, peer, ours, ...) and the medians compared, so a machine whose
speed drifts during the run (shared or virtual CPUs) slows both alike.
``--quick`` runs tiny sizes (the test suite's smoke test uses it so the
benchmark cannot rot). Needs SciPy for the peers (``pip install
"launchopt[bench]"``) and the problems/ folder of the source tree.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import math
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

import launchopt
from launchopt.errors import LaunchoptError
from launchopt.compiled import compiled, compiler_available, evaluate
from launchopt.model import build_model, model_options
from launchopt.output import atomic_write_text
from launchopt.params import Method
from launchopt.simulate import integrate, interpreted_grid

__all__ = ["main", "interleaved_medians", "numpy_peer_rhs", "lean_peer"]

ROOT = Path(__file__).resolve().parents[1]  # the source tree (problems/ beside launchopt/)
PROBLEMS = ROOT / "problems"


def interleaved_medians(functions: dict, rounds: int) -> dict[str, float]:
    """Median wall time of each function, the functions called in turn in every round. [s]

    One warm-up call each first. Alternating peer and ours within a round
    means a change of the machine's speed during the run (steal time on a
    virtual machine, another job) affects both alike.
    """
    return {name: statistics.median(values) for name, values in interleaved_times(functions, rounds).items()}


def median_time(function, repeats: int) -> float:
    """Median wall time of ``function()`` over ``repeats`` calls (after one warm-up call). [s]"""
    return interleaved_medians({"f": function}, repeats)["f"]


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
    medians = interleaved_medians({"peer": peer, "cvodes": ours_cvodes, "rk4": ours_rk4, "simulate": ours_simulate, "rk4_c": ours_rk4_c}, repeats)
    t_peer, t_cvodes, t_rk4, t_sim, t_rk4_c = (medians[k] for k in ("peer", "cvodes", "rk4", "simulate", "rk4_c"))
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
        "goal": "(the 10x goal is retired: issue 17)",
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


_PINNED: dict[str, bool] = {}


def _on_one_cpu(function):
    """``function()`` with this thread, and the threads it starts, pinned to one CPU where the OS allows.

    Threads already running (a BLAS pool) are not moved; simulate_many's
    threads start inside. Records in ``_PINNED["ok"]`` whether pinning worked.
    """
    try:
        saved = os.sched_getaffinity(0)
        os.sched_setaffinity(0, {min(saved)})
    except (AttributeError, OSError):  # not Linux, or not allowed
        _PINNED["ok"] = False
        return function()
    _PINNED["ok"] = True
    try:
        return function()
    finally:
        os.sched_setaffinity(0, saved)


def bench_monte_carlo(scenario, samples: int, peer_subset: int, rounds: int, seed: int = 1) -> dict:
    """simulate_many over C_L, C_Dx, C_vm +-20 % vs a solve_ivp loop on a subset (scaled to ``samples``).

    Timed in alternation over ``rounds``: the peer on ``peer_subset`` points,
    then each of our variants on all ``samples``. Our default is
    ``simulate_many(..., method="rk4")`` as a user calls it: compiled to C
    when a C compiler is present (from 1,000 points on, cached on disk; the
    compilation is done before timing), in packs of launches, the grid on one thread fewer than
    the CPUs while the calling thread prepares and summarises the batches.
    """
    import dataclasses

    from launchopt.studies.batch import _use_jit, default_threads
    from launchopt.studies.execute import available_cpus

    draws = _monte_carlo_draws(scenario.balloon, samples, seed)
    stop = dataclasses.replace(scenario, ground=dataclasses.replace(scenario.ground, after_contact=launchopt.params.AfterContact.STOP))
    peer, peer_finals = _monte_carlo_peer(stop, draws, peer_subset)
    out: dict = {}
    compiles = compiler_available()
    default_compiles = _use_jit(None, samples)
    compile_s = _first_compile_seconds(stop, draws) if default_compiles else None  # excluded below: the warm-up call pays it
    variants = {
        "default": lambda: out.__setitem__("default", launchopt.simulate_many(stop, draws, method="rk4")),
        "one_cpu": lambda: _on_one_cpu(lambda: out.__setitem__("one_cpu", launchopt.simulate_many(stop, draws, method="rk4", threads=1))),
        "interpreted": lambda: out.__setitem__("interpreted", launchopt.simulate_many(stop, draws, method="rk4", jit=False, threads=1)),
    }
    medians = interleaved_medians({"peer": peer, **variants}, rounds)
    peer_scaled = medians["peer"] * samples / peer_subset
    return {
        "samples": samples,
        "rounds": rounds,
        "compiled": default_compiles,
        "compile_s": compile_s,
        "compiler": compiles,
        "cpus": available_cpus(),
        "compiled_threads": default_threads() if default_compiles else 1,
        "peer_s_scaled": peer_scaled,
        "peer_subset": peer_subset,
        "ours_s": medians["default"],
        "speedup": peer_scaled / medians["default"],
        "ours_one_cpu_s": medians["one_cpu"],
        "speedup_one_cpu": peer_scaled / medians["one_cpu"],
        "one_cpu_pinned": _PINNED.get("ok", False),
        "ours_interpreted_s": medians["interpreted"],
        "speedup_interpreted": peer_scaled / medians["interpreted"],
        **_monte_carlo_agreement(out, np.array(peer_finals), peer_subset),
        "goal": ">= 50x, final states within 1e-4 relative",
        "note": (f"the solve_ivp loop (one CPU) was timed on {peer_subset} points and scaled to {samples}; medians of {rounds} "
                 "alternating rounds; the one-CPU row (simulate_many and the threads it starts pinned to one CPU) is the like-for-like one"
                 + (f"; compiling the grid once took {compile_s:.1f} s (not in the times: cached on disk)" if compile_s is not None else "")),
    }


def _monte_carlo_draws(balloon, samples: int, seed: int) -> dict[str, np.ndarray]:
    """C_L, C_Dx and C_vm, each its nominal value times a uniform factor in [0.8, 1.2]."""
    rng = np.random.default_rng(seed)
    return {
        "balloon.lift_coefficient": balloon.lift_coefficient * rng.uniform(0.8, 1.2, samples),
        "balloon.drag_coefficient_lateral": balloon.drag_coefficient_lateral * rng.uniform(0.8, 1.2, samples),
        "balloon.virtual_mass_coefficient": balloon.virtual_mass_coefficient * rng.uniform(0.8, 1.2, samples),
    }


def _monte_carlo_peer(stop, draws: dict, count: int):
    """The peer, a solve_ivp RK45 loop over the first ``count`` draws: ``(run, finals)``, ``run()`` refills ``finals``."""
    import dataclasses

    from scipy.integrate import solve_ivp

    b, duration = stop.balloon, stop.simulation.duration
    finals: list = []

    def run():
        finals.clear()
        for k in range(count):
            point = dataclasses.replace(stop, balloon=dataclasses.replace(
                b, lift_coefficient=draws["balloon.lift_coefficient"][k],
                drag_coefficient_lateral=draws["balloon.drag_coefficient_lateral"][k],
                virtual_mass_coefficient=draws["balloon.virtual_mass_coefficient"][k]))
            y0 = [0.0, stop.wind.speed, 0.0, 0.0]
            finals.append(solve_ivp(numpy_peer_rhs(point), (0.0, duration), y0, method="RK45", rtol=1e-8, atol=1e-10).y[:, -1])

    return run, finals


def _first_compile_seconds(stop, draws: dict, method: Method = Method.RK4) -> float:
    """The one-time cost a first run pays: compiling the grid simulate_many uses, into an empty cache. [s]"""
    from launchopt.studies.batch import PACK, _Plan, _sample_grid

    with tempfile.TemporaryDirectory() as cache, _environment("LAUNCHOPT_CACHE", cache):
        start = time.perf_counter()
        zeros = _Plan(stop, {key.split(".")[0] for key in draws}, method, True, 1).zeros  # the grid simulate_many compiles
        _sample_grid.__wrapped__(model_options(stop), method, stop.simulation.n_steps, True, zeros, PACK)
        return time.perf_counter() - start


@contextlib.contextmanager
def _environment(name: str, value: str):
    """The environment variable ``name`` set to ``value`` inside the block, restored (or removed) after it."""
    saved = os.environ.get(name)
    os.environ[name] = value
    try:
        yield
    finally:
        if saved is None:
            os.environ.pop(name)
        else:
            os.environ[name] = saved


def _monte_carlo_agreement(out: dict, peer_finals: np.ndarray, peer_subset: int) -> dict:
    """How far the variants' final states are from each other and ours from the peer's (points without ground contact)."""
    columns = out["default"]
    finals_of = {name: np.column_stack([out[name][k] for k in ("final_distance_m", "final_height_m", "final_vertical_speed_m_s")])
                 for name in ("default", "one_cpu", "interpreted")}
    ours_final = np.column_stack([columns["final_distance_m"][:peer_subset], columns["final_height_m"][:peer_subset]])
    contact = np.isfinite(columns["ground_contact_time_s"][:peer_subset])
    relative = np.abs(ours_final[~contact] - peer_finals[~contact][:, [0, 2]]) / np.maximum(1.0, np.abs(peer_finals[~contact][:, [0, 2]]))
    scale = np.maximum(1.0, np.abs(finals_of["interpreted"]))
    return {
        "max_relative_difference_compiled_vs_interpreted": float(np.max(np.abs(finals_of["default"] - finals_of["interpreted"]) / scale)),
        "max_relative_final_state_difference": float(relative.max()) if relative.size else float("nan"),
        "points_compared_with_peer": int((~contact).sum()),
    }


#: The lean peer's tolerances, those of issue 17's independent measurement (a user's script).
LEAN_RTOL = LEAN_ATOL = 1e-8
#: The wind x release-temperature batch: wind speeds [m/s] and the release temperature's offset from the base's [K].
LEAN_WINDS, LEAN_TEMPERATURE_OFFSETS = (4.0, 8.0), (-10.0, 10.0)


def lean_peer(scenario):
    """The lean SciPy peer: ``flight(wind, envelope_temperature, C_L, C_Dx, C_vm) -> (t_end, x_end, touched)``.

    A launch as a user's script flies it (issue 17): ``solve_ivp`` RK45 at
    rtol = atol = 1e-8 on the paper's Eqs. (1)-(4) with frozen T_g and a
    uniform wind (the equations of :func:`numpy_peer_rhs`), the constants
    computed with ``math`` from plain floats and the right-hand side on the
    state as Python floats, with a terminal event where the basket comes
    down to the ground: the end of a flight with ``after_contact: stop``, as
    ours; a balloon that cannot lift off ends at release. The rest of the
    scenario (site, volume, diameter, C_Dz, inert mass, release) is the
    base's. [SI]
    """
    from scipy.integrate import solve_ivp

    b, site, launch = scenario.balloon, scenario.site, scenario.launch
    pressure, gas, ambient, gravity = float(site.pressure), float(site.gas_constant), float(site.temperature), float(site.gravity)
    volume, inert, cdz = float(b.envelope_volume), float(b.inert_mass), float(b.drag_coefficient_vertical)
    area = math.pi * float(b.envelope_diameter) ** 2 / 4.0
    duration, z0, vz0, vx0 = float(scenario.simulation.duration), float(launch.height), float(launch.vertical_speed), float(launch.ground_speed)

    def ground(t, y):
        return y[2]

    ground.terminal, ground.direction = True, -1.0

    def flight(wind: float, envelope_temperature: float, lift: float, drag: float, virtual: float):
        rho_a = pressure / (gas * ambient)
        rho_g = pressure / (gas * envelope_temperature)
        mass = rho_g * volume + virtual * rho_a * volume + inert
        half = 0.5 * rho_a * area / mass
        kx, kz, n = half * drag, half * cdz, half * lift
        static = gravity * (volume * (rho_a - rho_g) - inert) / mass

        def rhs(t, y):
            _, u, _, vz = y.tolist()
            return [wind - u, -kx * u * abs(u), vz, static + n * u * u - kz * abs(vz) * vz]

        solution = solve_ivp(rhs, (0.0, duration), [0.0, wind - vx0, z0, vz0], method="RK45", rtol=LEAN_RTOL, atol=LEAN_ATOL, events=ground)
        return float(solution.t[-1]), float(solution.y[0, -1]), bool(solution.t_events[0].size)

    return flight


def _lean_draws(scenario, kind: str, samples: int, seed: int) -> dict[str, np.ndarray]:
    """``wind_temperature``: wind speed uniform in :data:`LEAN_WINDS`, release temperature the base's plus a
    uniform offset in :data:`LEAN_TEMPERATURE_OFFSETS`; ``coefficients``: :func:`_monte_carlo_draws`."""
    if kind == "coefficients":
        return _monte_carlo_draws(scenario.balloon, samples, seed)
    rng = np.random.default_rng(seed)
    return {"wind.speed": rng.uniform(*LEAN_WINDS, samples),
            "launch.envelope_temperature": scenario.launch.envelope_temperature + rng.uniform(*LEAN_TEMPERATURE_OFFSETS, samples)}


def _lean_inputs(scenario, draws: dict, count: int) -> list[tuple[float, ...]]:
    """The lean peer's arguments for the first ``count`` draws, as plain floats (a user's lists of numbers)."""
    b = scenario.balloon
    base = {"wind.speed": scenario.wind.speed, "launch.envelope_temperature": scenario.launch.envelope_temperature,
            "balloon.lift_coefficient": b.lift_coefficient, "balloon.drag_coefficient_lateral": b.drag_coefficient_lateral,
            "balloon.virtual_mass_coefficient": b.virtual_mass_coefficient}
    columns = [np.asarray(draws[key], dtype=float)[:count].tolist() if key in draws else [float(value)] * count for key, value in base.items()]
    return list(zip(*columns))


def interleaved_times(functions: dict, rounds: int) -> dict[str, list[float]]:
    """Every round's wall time of each function, called in turn (after one warm-up call each), as :func:`interleaved_medians`. [s]"""
    for function in functions.values():
        function()
    times: dict[str, list[float]] = {name: [] for name in functions}
    for _ in range(rounds):
        for name, function in functions.items():
            start = time.perf_counter()
            function()
            times[name].append(time.perf_counter() - start)
    return times


def bench_monte_carlo_lean(scenario, kind: str, samples: int, peer_subset: int, rounds: int, seed: int = 1, coarse_step: float = 0.2) -> dict:
    """simulate_many against the lean SciPy peer (:func:`lean_peer`) timed on a subset and scaled, in alternation.

    ``kind``: ``wind_temperature`` (issue 17's batch of wind speeds and
    release temperatures) or ``coefficients`` (C_L, C_Dx, C_vm +-20 %, the
    draws of :func:`bench_monte_carlo`). Ours, as a user calls it, on the
    base with ``after_contact: stop``: ``simulate_many(..., method="rk4")``
    at the scenario's step (case U: 0.1 s), and RK4 and RK2 at ``coarse_step``
    (the paper finds RK2 at 0.2 s "indistinguishable"; their errors against
    cvodes are tested in tests/test_batch_lean.py and measured here against
    the peer). Timed on
    the second and later calls (compiled and cached); the first call in this
    process and compiling into an empty cache are reported apart. Ratios:
    the peer's time scaled to ``samples`` over ours, round by round; the
    median and the range of the rounds.
    """
    import dataclasses

    from launchopt.studies.batch import _use_jit, default_threads
    from launchopt.studies.execute import available_cpus

    stop = dataclasses.replace(scenario, ground=dataclasses.replace(scenario.ground, after_contact=launchopt.params.AfterContact.STOP))
    coarse = dataclasses.replace(stop, simulation=dataclasses.replace(stop.simulation, step=coarse_step))
    draws = _lean_draws(stop, kind, samples, seed)
    flight, inputs = lean_peer(stop), _lean_inputs(stop, draws, peer_subset)
    finals: list = []
    compiles = _use_jit(None, samples)
    setups = {"rk4": (stop, Method.RK4), "rk4_coarse": (coarse, Method.RK4), "rk2_coarse": (coarse, Method.RK2)}
    compile_s = {name: _first_compile_seconds(s, draws, m) if compiles else None for name, (s, m) in setups.items()}
    out: dict = {}
    runs = {name: (lambda name=name, s=s, m=m: out.__setitem__(name, launchopt.simulate_many(s, draws, method=m.value)))
            for name, (s, m) in setups.items()}
    first_s = {}
    for name, run in runs.items():  # the first call in this process: maps built, the compiled grid loaded (cached on disk)
        start = time.perf_counter()
        run()
        first_s[name] = time.perf_counter() - start
    times = interleaved_times({"peer": lambda: finals.__setitem__(slice(None), [flight(*point) for point in inputs]), **runs}, rounds)
    peer_scaled = [t * samples / peer_subset for t in times["peer"]]
    result = {
        "kind": kind, "samples": samples, "peer_subset": peer_subset, "rounds": rounds, "seed": seed,
        "draws": ({"wind.speed_m_s": list(LEAN_WINDS), "launch.envelope_temperature_offset_K": list(LEAN_TEMPERATURE_OFFSETS)}
                  if kind == "wind_temperature" else "C_L, C_Dx, C_vm x U(0.8, 1.2)"),
        "peer": f"solve_ivp RK45 rtol {LEAN_RTOL:g} atol {LEAN_ATOL:g}, right-hand side on plain floats, terminal ground event",
        "peer_s_scaled": statistics.median(peer_scaled), "peer_us_per_launch": 1e6 * statistics.median(times["peer"]) / peer_subset,
        "compiled": compiles, "cpus": available_cpus(), "compiled_threads": default_threads() if compiles else 1,
        "coarse_step_s": coarse_step, "step_s": stop.simulation.step,
        "statuses": {str(k): int(v) for k, v in zip(*np.unique(out["rk4"]["status"], return_counts=True))},
    }
    for name in runs:
        ratios = [p / t for p, t in zip(peer_scaled, times[name])]
        result.update({
            f"{name}_s": statistics.median(times[name]), f"{name}_us_per_launch": 1e6 * statistics.median(times[name]) / samples,
            f"{name}_first_call_s": first_s[name], f"{name}_compile_s": compile_s[name],
            f"speedup_{name}": statistics.median(ratios), f"speedup_{name}_range": [min(ratios), max(ratios)],
            **{f"{name}_{key}": value for key, value in _lean_agreement(out[name], finals, peer_subset).items()},
        })
    result["goal"] = ">= 50x the lean peer (wind x release temperature, 2,000 launches; and 10,000 coefficient draws)"
    return result


def _lean_agreement(columns: dict, finals: list, count: int) -> dict:
    """Ours against the lean peer on its points: same touchdowns, largest differences of the flight's end (touchdown or horizon)."""
    t_end, x_end, touched = (np.array(v) for v in zip(*finals))
    ours_touched = columns["event_ground_contact"][:count] | (columns["status"][:count] == "no_liftoff")
    return {
        "same_touchdowns": int((ours_touched == touched).sum()), "compared": count,
        "max_end_time_difference_s": float(np.max(np.abs(columns["final_time_s"][:count] - t_end))),
        "max_end_distance_difference_m": float(np.max(np.abs(columns["final_distance_m"][:count] - x_end))),
    }


def _fuel_problem(problems: Path):
    return launchopt.load_scenario(problems / "powerline_min_fuel.yaml")


def slsqp_min_fuel_peer(scenario, levels: int = 20) -> dict:
    """Single shooting: 20 piecewise-constant burner levels after the delay, SLSQP, solve_ivp RK45."""
    from scipy.integrate import solve_ivp
    from scipy.optimize import minimize

    b, site, th, bu = scenario.balloon, scenario.site, scenario.thermal, scenario.burners
    opt = scenario.optimize
    horizon = opt.horizon if isinstance(opt.horizon, (int, float)) else scenario.simulation.duration
    delay = opt.reaction_delay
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


def bench_min_fuel(problems: Path, intervals: int, levels: int = 20, rounds: int = 3) -> dict:
    """min_fuel against the SLSQP peer: the first call (NLP build included) and medians of alternating rounds."""
    import dataclasses

    scenario = _fuel_problem(problems)
    # A fixed 45-s horizon (the problem file's is auto): the peer shoots over a fixed horizon, so both solve one problem.
    scenario = dataclasses.replace(scenario, optimize=dataclasses.replace(scenario.optimize, intervals=intervals, horizon=45.0))
    start = time.perf_counter()
    launchopt.optimize(scenario)  # builds the NLP (cached per structure)
    first = time.perf_counter() - start
    ours_times, peer_times = [], []
    for _ in range(rounds):
        start = time.perf_counter()
        result = launchopt.optimize(scenario)
        ours_times.append(time.perf_counter() - start)
        peer = slsqp_min_fuel_peer(scenario, levels)
        peer_times.append(peer["time_s"])
    ours, peer_s = statistics.median(ours_times), statistics.median(peer_times)
    return {
        "intervals": intervals,
        "rounds": rounds,
        "ours_s": ours,
        "ours_first_call_s": first,
        "ours_solve_s": result.solve_time,
        "ours_fuel_kg": result.fuel,
        "ours_iterations": result.iterations,
        "ours_success": result.success,
        "peer": f"scipy SLSQP single shooting, {levels} levels, solve_ivp RK45 rtol 1e-8",
        "peer_s": peer_s,
        "peer_fuel_kg": peer["fuel_kg"],
        "peer_success": peer["success"],
        "peer_line_margin_m": peer["line_margin_m"],
        "speedup": peer_s / ours,
        "speedup_first_call": peer_s / first,
        "goal": ">= 10x at an objective no worse; <= 50 Ipopt iterations",
    }


def _fuel_study_file(problems: Path, directory: Path, winds: int, masses: int, warm_start: bool) -> Path:
    """A min_fuel study of problems/powerline_min_fuel.yaml: winds 9-13 kn x inert masses 760-840 kg (mass fastest)."""
    import yaml

    from launchopt.scenario import read_yaml

    data = read_yaml(problems / "powerline_min_fuel.yaml")
    data["study"] = {"task": "min_fuel", "warm_start": warm_start,
                     "grid": {"wind.speed": {"start": "9 kn", "stop": "13 kn", "num": winds},
                              "balloon.inert_mass": {"start": "760 kg", "stop": "840 kg", "num": masses}}}
    path = directory / f"fuel_{'warm' if warm_start else 'cold'}.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


def bench_fuel_study(problems: Path, winds: int, masses: int, rounds: int) -> dict:
    """A min_fuel study with and without warm starts (``study.warm_start``): whole ``launchopt study --workers 1`` commands.

    The same points; cold and warm alternate, in turns (cold first in even
    rounds, warm first in odd ones), a fresh process each (import, NLP build,
    every point solved and verified, results written). Medians of the whole
    command and of the points alone (study.json's ``points_s``); Ipopt
    iterations a point from results.csv (with a warm solve that failed and was
    solved again cold, the result's are the cold solve's: the retries are
    counted); the largest fuel difference between the two at any point.
    """
    from launchopt.studies.results import read_results

    times: dict[str, list[float]] = {"cold": [], "warm": []}
    points_s: dict[str, list[float]] = {"cold": [], "warm": []}
    last: dict[str, Path] = {}
    with tempfile.TemporaryDirectory() as work:
        work = Path(work)
        specs = {name: _fuel_study_file(problems, work, winds, masses, name == "warm") for name in ("cold", "warm")}
        for k in range(rounds):
            for name in (("cold", "warm") if k % 2 == 0 else ("warm", "cold")):
                out = work / f"{name}{k}"
                command = _study_command(specs[name], out, 1)
                start = time.perf_counter()
                _finish(subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True), command)
                times[name].append(time.perf_counter() - start)
                points_s[name].append(json.loads((out / "study.json").read_text())["runs"][-1]["points_s"])
                last[name] = out
        rows = {name: read_results(last[name] / "results.csv") for name in last}
    count = len(rows["cold"])
    iterations = {name: [int(r["iterations"]) for _, r in sorted(rows[name].items())] for name in rows}
    fuel = {name: [parse_number(r.get("fuel_kg")) for _, r in sorted(rows[name].items())] for name in rows}
    differences = [abs(a - b) for a, b in zip(fuel["cold"], fuel["warm"]) if a is not None and b is not None]
    warm_rows = [r for _, r in sorted(rows["warm"].items())]
    medians = {name: statistics.median(values) for name, values in times.items()}
    point_medians = {name: statistics.median(values) for name, values in points_s.items()}
    return {
        "points": count,
        "rounds": rounds,
        "cold_s": times["cold"],
        "warm_s": times["warm"],
        "cold_ms_per_point": 1e3 * medians["cold"] / count,
        "warm_ms_per_point": 1e3 * medians["warm"] / count,
        "cold_points_ms_per_point": 1e3 * point_medians["cold"] / count,
        "warm_points_ms_per_point": 1e3 * point_medians["warm"] / count,
        "speedup": medians["cold"] / medians["warm"],
        "speedup_pairs": [c / w for c, w in zip(times["cold"], times["warm"])],
        "speedup_points": point_medians["cold"] / point_medians["warm"],
        "cold_iterations_per_point": statistics.fmean(iterations["cold"]),
        "warm_iterations_per_point": statistics.fmean(iterations["warm"]),
        "warm_started_points": sum(r.get("warm_start_from", "") != "" for r in warm_rows),
        "warm_retried_points": sum(r.get("warm_start_retried") == "True" for r in warm_rows),
        "same_statuses": [r["status"] for _, r in sorted(rows["cold"].items())] == [r["status"] for r in warm_rows],
        "max_fuel_difference_kg": max(differences, default=math.nan),
        "goal": "none (issue 17 item 2: measured and reported)",
    }


def _study_file(problems: Path, points: int, directory: Path, name: str) -> tuple[Path, int]:
    """The launch-envelope study of problems/ on a grid of about ``points`` points, written to ``directory``."""
    import yaml

    from launchopt.scenario import read_yaml

    data = read_yaml(problems / "study_launch_envelope.yaml")
    data["study"]["solver"] = "nlp"  # the workers' scaling of per-point solves (shooting solves every point in one process)
    side = max(2, int(round(math.sqrt(points))))
    rows = max(1, points // side)
    data["study"]["grid"] = {"wind.speed": {"start": "2 kn", "stop": "16 kn", "num": side},
                             "balloon.inert_mass": {"start": "700 kg", "stop": "850 kg", "num": rows}}
    path = directory / f"{name}.yaml"
    path.write_text(yaml.safe_dump(data))
    return path, side * rows


def _study_command(spec: Path, out: Path, workers: int) -> list[str]:
    return [sys.executable, "-m", "launchopt", "study", str(spec), "--out", str(out), "--workers", str(workers), "--no-plots", "--quiet"]


def _finish(process: subprocess.Popen, command: list[str]) -> None:
    _, stderr = process.communicate()
    if process.returncode not in (0, 1):  # 1: some points infeasible, as expected of a launch envelope
        raise RuntimeError(f"{' '.join(command)} failed ({process.returncode}): {stderr.strip()[-500:]}")


def bench_study(problems: Path, points: int, workers: int) -> dict:
    """A min_launch_temperature study by the NLP solver as a user runs it: ``launchopt study --workers 1`` against ``--workers N``.

    Each is a fresh ``launchopt`` process (import, NLP builds and all), so
    neither side inherits the other's built solvers; they run serial,
    parallel, parallel, serial and the totals are compared. The machine's own
    ceiling is measured too: a quarter of the study run by one process
    alone, then by ``workers`` independent processes at once; N processes
    that each slow down by a factor s cannot give more than N / s.
    """
    timings: dict[str, list[float]] = {"serial": [], "parallel": []}
    with tempfile.TemporaryDirectory() as work:
        work = Path(work)
        spec, count = _study_file(problems, points, work, "study")
        warm, _ = _study_file(problems, 4, work, "warm")  # untimed: the first run would pay for cold disk caches
        command = _study_command(warm, work / "warm", 1)
        _finish(subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True), command)
        # serial, parallel, parallel, serial: a drift of the machine's speed during the run that is
        # about linear in time slows both sides alike (this machine drifted by up to 2x in minutes).
        for k, (label, n) in enumerate((("serial", 1), ("parallel", workers), ("parallel", workers), ("serial", 1))):
            command = _study_command(spec, work / f"{label}{k}", n)
            start = time.perf_counter()
            _finish(subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True), command)
            timings[label].append(time.perf_counter() - start)
        part, part_count = _study_file(problems, max(4, points // 4), work, "part")
        command = _study_command(part, work / "solo", 1)
        start = time.perf_counter()
        _finish(subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True), command)
        solo = time.perf_counter() - start
        commands = [_study_command(part, work / f"copy{k}", 1) for k in range(workers)]
        start = time.perf_counter()
        processes = [subprocess.Popen(c, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True) for c in commands]
        for process, command in zip(processes, commands):
            _finish(process, command)
        together = time.perf_counter() - start
    ceiling = workers * solo / together
    serial, parallel = sum(timings["serial"]), sum(timings["parallel"])
    return {
        "points": count,
        "serial_ms_per_point": 1e3 * serial / len(timings["serial"]) / count,
        "parallel_ms_per_point": 1e3 * parallel / len(timings["parallel"]) / count,
        "workers": workers,
        "speedup": serial / parallel,
        "serial_s": timings["serial"],
        "parallel_s": timings["parallel"],
        "machine_ceiling": ceiling,
        "ceiling_points": part_count,
        "goal": "beside the machine's ceiling (the 1.7x goal is retired: issue 17)",
        "note": (f"each a fresh `launchopt study` process, import and solver builds included, run "
                 "serial, parallel, parallel, serial (total against total): "
                 + ", ".join(f"{a:.1f}/{b:.1f} s" for a, b in zip(timings["serial"], timings["parallel"])) + f"; machine ceiling {ceiling:.2f}x: "
                 f"{workers} independent serial runs of {part_count} points at once took {together:.1f} s, one alone {solo:.1f} s"),
    }


def scipy_envelope_peer(scenario, obstacle, margin: float, limit: float, tolerance: float = 1e-4) -> float | None:
    """The least release temperature clearing ``obstacle`` (a line) by ``margin``: bisection over ``solve_ivp``.

    The SciPy peer of the launch-envelope study, as a plain script would do it:
    bisection on [ambient, ``limit``] to ``tolerance`` K, each trial one
    ``solve_ivp`` RK45 flight (rtol 1e-8, atol 1e-10) of the paper's equations
    (:func:`numpy_peer_rhs`, frozen T_g, uniform wind) until it passes the line
    (a terminal event), failing if it comes down to the ground first (another);
    the line is cleared if the height there is at least its height + margin.
    None: not even ``limit`` clears. [K]
    """
    import dataclasses

    from scipy.integrate import solve_ivp

    required = obstacle.height + margin

    def passed(t, y):
        return y[0] - obstacle.distance

    def ground(t, y):
        return y[2]

    passed.terminal = ground.terminal = True
    ground.direction = -1.0

    def clears(temperature: float) -> bool:
        hot = dataclasses.replace(scenario, launch=dataclasses.replace(scenario.launch, envelope_temperature=temperature))
        y0 = [0.0, scenario.wind.speed, scenario.launch.height, 0.0]
        flight = solve_ivp(numpy_peer_rhs(hot), (0.0, scenario.optimize.max_horizon), y0, method="RK45", rtol=1e-8, atol=1e-10,
                           events=(passed, ground))
        return flight.t_events[0].size > 0 and flight.y_events[0][0][2] >= required

    low, high = scenario.site.temperature, limit
    if not clears(high):
        return None
    while high - low > tolerance:
        middle = 0.5 * (low + high)
        low, high = (low, middle) if clears(middle) else (middle, high)
    return high


def _envelope_file(problems: Path, directory: Path, winds: int, masses: int, name: str) -> Path:
    """Issue 17's envelope study: winds 9-16 kn x inert masses 700-850 kg, problems/study_launch_envelope.yaml otherwise."""
    import yaml

    from launchopt.scenario import read_yaml

    data = read_yaml(problems / "study_launch_envelope.yaml")
    data["study"]["grid"] = {"wind.speed": {"start": "9 kn", "stop": "16 kn", "num": winds},
                             "balloon.inert_mass": {"start": "700 kg", "stop": "850 kg", "num": masses}}
    path = directory / f"{name}.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))  # the grid's order: wind outer, mass fastest
    return path


def _one_cpu():
    """A ``preexec_fn`` pinning a child process to this process's first CPU (a no-op where not allowed)."""
    with contextlib.suppress(AttributeError, OSError):
        first = min(os.sched_getaffinity(0))
        return lambda: os.sched_setaffinity(0, {first})
    return None


def _installed_environment() -> dict[str, str]:
    """This environment as an installed package runs in: Python's bytecode cache on.

    This workplace sets PYTHONDONTWRITEBYTECODE, so every process would
    compile launchopt's ~100 modules from source (~0.2 s); an install from
    pip, or any run after the first, reads them from ``__pycache__``.
    """
    env = dict(os.environ)
    env.pop("PYTHONDONTWRITEBYTECODE", None)
    return env


def bench_envelope_study(problems: Path, winds: int, masses: int, peer_subset: int, rounds: int, agree_all: bool = True) -> dict:
    """The launch-envelope study as a user runs it (``launchopt study --workers 1``, the whole command) against the SciPy peer.

    Ours: a fresh process each time (import, study file, shooting, every
    point verified by cvodes, results written; ``--no-plots``), by default and
    pinned to one CPU, with Python's bytecode cache on (:func:`_installed_environment`;
    one untimed run first). The peer (:func:`scipy_envelope_peer`) runs in this
    process (its imports not timed) on ``peer_subset`` points spread over the grid, scaled to the
    study. Timed in alternation, ``rounds`` rounds, medians compared. Then the
    peer answers every point once (untimed; ``agree_all`` False: the timed
    subset only) to check the agreement.
    """
    from launchopt.studies import load_study
    from launchopt.studies.keys import apply_inputs
    from launchopt.studies.results import read_results
    from launchopt.scenario import scenario_from_dict

    with tempfile.TemporaryDirectory() as work:
        work = Path(work)
        spec = _envelope_file(problems, work, winds, masses, "envelope")
        study = load_study(spec)
        base = study.point_base()
        scenarios = [scenario_from_dict(apply_inputs(base, point)) for point in study.points]
        count = len(scenarios)
        chosen = np.linspace(0, count - 1, min(peer_subset, count)).round().astype(int)
        subset = [scenarios[k] for k in chosen]
        line, margin = scenarios[0].obstacles[0], scenarios[0].optimize.clearance_margin
        limit = scenarios[0].optimize.max_envelope_temperature

        def peer():
            for scenario in subset:
                scipy_envelope_peer(scenario, line, margin, limit)

        runs = iter(range(10**6))

        def ours(pinned: bool):
            def run():
                out = work / f"out{next(runs)}"
                command = _study_command(spec, out, 1)
                _finish(subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True, env=_installed_environment(),
                                         preexec_fn=_one_cpu() if pinned else None), command)
                ours.last = out
            return run

        ours(False)()  # untimed: writes the bytecode cache, compiles the grid into the disk cache
        medians = interleaved_medians({"peer": peer, "ours": ours(False), "ours_one_cpu": ours(True)}, rounds)
        rows = read_results(ours.last / "results.csv")
        record = json.loads((ours.last / "study.json").read_text())
        compared = range(count) if agree_all else chosen
        answers = [parse_number(rows[int(k)].get("min_launch_temperature_K")) for k in compared]
        peer_answers = [scipy_envelope_peer(scenarios[int(k)], line, margin, limit) for k in compared]
    peer_s = medians["peer"] * count / len(subset)
    differences = [abs(a - b) for a, b in zip(answers, peer_answers) if a is not None and b is not None]
    return {
        "points": count,
        "peer": "bisection to 1e-4 K over solve_ivp RK45 rtol 1e-8 atol 1e-10 (numpy equations), "
                f"{len(subset)} points timed and scaled",
        "peer_s_scaled": peer_s,
        "peer_ms_per_point": 1e3 * peer_s / count,
        "ours_s": medians["ours"],
        "ours_ms_per_point": 1e3 * medians["ours"] / count,
        "ours_one_cpu_s": medians["ours_one_cpu"],
        "speedup": peer_s / medians["ours"],
        "speedup_one_cpu": peer_s / medians["ours_one_cpu"],
        "solver": record["study"]["solver"],
        "statuses": record["counts"]["by_status"],
        "compute_s": record["runs"][-1]["wall_s"],
        "answered_by_both": len(differences),
        "compared": "every point" if agree_all else f"the {len(chosen)} timed points",
        "max_difference_from_peer_K": max(differences, default=math.nan),
        "rounds": rounds,
        "goal": ">= 20x (50x beyond issue 17); every point within 0.05 K of the peer",
    }


def parse_number(text: str | None) -> float | None:
    """A results.csv cell as a float, or None when empty."""
    return float(text) if text else None


def machine() -> dict:
    import casadi
    import scipy

    return {
        "python": sys.version.split()[0],
        "platform": platform.platform(),
        "processor": platform.processor() or platform.machine(),
        "cpus": os.cpu_count(),
        "numpy": np.__version__,
        "scipy": scipy.__version__,
        "casadi": casadi.__version__,
        "launchopt": launchopt.__version__,
    }


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--quick", action="store_true", help="tiny sizes, about half a minute (the test suite's smoke test); ratios not meaningful")
    parser.add_argument("--json", metavar="FILE", help="also write the results as JSON (for machines)")
    parser.add_argument("--problems", metavar="DIR", type=Path, default=PROBLEMS,
                        help="the problems/ folder of the source tree (default: %(default)s)")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="launchopt bench", description=__doc__.splitlines()[0],
                                     epilog="Full sizes take several minutes and use every CPU; see BENCHMARKS.md.")
    add_arguments(parser)
    args = parser.parse_args(argv)
    try:
        return run(args)
    except (LaunchoptError, OSError, RuntimeError) as exc:  # one line, as the launchopt command
        print(f"launchopt bench: error: {exc}", file=sys.stderr)
        return 3


def run(args: argparse.Namespace) -> int:
    """Run the benchmarks of ``args`` (quick, json, problems); print the table. Exit code 0, or 2 for bad input."""
    problem = _input_problem(args)
    if problem is not None:  # checked before minutes of benchmarking, not after
        print(f"launchopt bench: error: {problem}", file=sys.stderr)
        return 2
    results = _run_benchmarks(Path(args.problems), args.quick)
    print_table(results)
    if args.json:
        atomic_write_text(args.json, json.dumps(results, indent=2, default=float) + "\n")
    return 0


_NEEDED_PROBLEMS = ("daidzic_case_u.yaml", "powerline_min_fuel.yaml", "study_launch_envelope.yaml")


def _input_problem(args: argparse.Namespace) -> str | None:
    """Why the benchmarks cannot run: SciPy missing, the problems/ folder incomplete, a --json FILE that cannot be written; or None."""
    try:
        import scipy  # noqa: F401 - the peers
    except ImportError:
        return 'the peers need SciPy: pip install "launchopt[bench]"'
    problems = Path(args.problems)
    missing = [name for name in _NEEDED_PROBLEMS if not (problems / name).is_file()]
    if missing:
        return f"{problems}: expected the problems/ folder of the source tree with {', '.join(missing)} (give it with --problems DIR)"
    if args.json:
        problem = _unwritable(Path(args.json).resolve())
        if problem:
            return f"--json {args.json}: {problem}"
    return None


def _unwritable(target: Path) -> str | None:
    """Why a file cannot be written at ``target``, or None."""
    if target.is_dir():
        return "is a folder"
    if not target.parent.is_dir():
        return f"the folder {target.parent} does not exist"
    if not os.access(target.parent, os.W_OK):
        return f"the folder {target.parent} is not writable"
    return None


def _run_benchmarks(problems: Path, quick: bool) -> dict:
    """Every benchmark, at full size or ``quick`` (tiny sizes: ratios not meaningful); the results by benchmark."""
    scenario = launchopt.load_scenario(problems / "daidzic_case_u.yaml")
    results = {"machine": machine(), "quick": quick}
    results["single_launch"] = bench_single_launch(scenario, 3 if quick else 41)
    results["horizon_growth"] = bench_horizon_growth(scenario, [15, 30] if quick else [15, 30, 60, 120, 240])
    results["ocp_growth"] = bench_ocp_growth(scenario, [20] if quick else [50, 100, 200, 400])
    results["monte_carlo"] = bench_monte_carlo(scenario, 200 if quick else 10000, 20 if quick else 200, 1 if quick else 3)
    results["monte_carlo_lean"] = bench_monte_carlo_lean(scenario, "wind_temperature", *((200, 10, 1) if quick else (2000, 200, 5)))
    results["monte_carlo_lean_coefficients"] = bench_monte_carlo_lean(scenario, "coefficients", *((200, 10, 1) if quick else (10000, 200, 3)))
    results["min_fuel"] = bench_min_fuel(problems, 20 if quick else 100, 4 if quick else 20, 1 if quick else 3)
    results["fuel_study"] = bench_fuel_study(problems, *((2, 2, 1) if quick else (6, 5, 5)))
    results["study"] = bench_study(problems, 4 if quick else 1000, 2)
    results["envelope_study"] = bench_envelope_study(problems, *((2, 2, 2, 1) if quick else (20, 10, 20, 3)))
    results["envelope_study_1000"] = bench_envelope_study(problems, *((3, 2, 2, 1) if quick else (40, 25, 20, 3)), agree_all=False)
    return results


def print_table(results: dict) -> None:
    single = results["single_launch"]
    row = "{:58s} {:>11s} {:>11s} {:>8s}  {}"
    print(row.format("benchmark", "ours", "peer", "ratio", "goal"))
    ms = lambda seconds: f"{seconds * 1e3:.2f} ms"  # noqa: E731
    s = lambda seconds: f"{seconds:.2f} s"  # noqa: E731
    peer = ms(single["peer_s"])
    print(row.format("one case-U launch, cvodes (built, reused)", ms(single["cvodes_s"]), peer, f"{single['speedup_cvodes']:.1f}x", single["goal"]))
    print(row.format("one case-U launch, RK4 0.1 s (built, reused)", ms(single["rk4_s"]), peer, f"{single['speedup_rk4']:.1f}x", ""))
    print(row.format("one case-U launch, RK4 0.1 s compiled to C (LAUNCHOPT_JIT=1)", ms(single["rk4_compiled_s"]), peer, f"{single['speedup_rk4_compiled']:.1f}x", ""))
    print(row.format("one case-U launch, launchopt.simulate() whole", ms(single["simulate_s"]), peer, f"{single['speedup_simulate']:.1f}x", ""))
    print(f"  agreement with the peer: max |dz| cvodes {single['max_abs_z_difference_cvodes_vs_peer_m']:.1e} m, rk4 {single['max_abs_z_difference_rk4_vs_peer_m']:.1e} m")
    print("simulation time vs horizon: " + ", ".join(f"{r['horizon_s']} s: {r['simulate_s'] * 1e3:.1f} ms" for r in results["horizon_growth"]))
    print("min_launch_temperature (powerline) vs intervals: " + ", ".join(
        f"{r['intervals']}: {r['total_s'] * 1e3:.0f} ms, {r['iterations']} it" for r in results["ocp_growth"]))
    mc = results["monte_carlo"]
    peer = s(mc["peer_s_scaled"])
    how = (f"compiled, {mc['compiled_threads']} grid thread(s) beside the summaries, {mc['cpus']} CPUs" if mc["compiled"] else "interpreted")
    print(row.format(f"Monte Carlo, {mc['samples']} launches, simulate_many RK4 ({how})", s(mc["ours_s"]), peer, f"{mc['speedup']:.1f}x", mc["goal"]))
    one = "same, pinned to one CPU (like for like)" if mc["one_cpu_pinned"] else "same, threads=1 (could not pin to one CPU here)"
    print(row.format(f"  {one}", s(mc["ours_one_cpu_s"]), peer, f"{mc['speedup_one_cpu']:.1f}x", ""))
    print(row.format("  same, interpreted (jit=False), grid on one thread", s(mc["ours_interpreted_s"]), peer, f"{mc['speedup_interpreted']:.1f}x",
                     f"compiled vs interpreted {mc['max_relative_difference_compiled_vs_interpreted']:.0e} rel."))
    print(f"  {mc['note']}; max relative final-state difference from the peer {mc['max_relative_final_state_difference']:.1e}")
    _print_lean(results["monte_carlo_lean"], row)
    _print_lean(results["monte_carlo_lean_coefficients"], row)
    mf = results["min_fuel"]
    print(row.format(f"min_fuel, {mf['intervals']} intervals (built solver reused)", s(mf["ours_s"]), s(mf["peer_s"]), f"{mf['speedup']:.1f}x", mf["goal"]))
    print(row.format("  same, first call (NLP build included)", s(mf["ours_first_call_s"]), s(mf["peer_s"]), f"{mf['speedup_first_call']:.1f}x", ""))
    print(f"  fuel: ours {mf['ours_fuel_kg']:.4f} kg in {mf['ours_iterations']} Ipopt iterations; SLSQP peer {mf['peer_fuel_kg']:.4f} kg "
          f"(success {mf['peer_success']}, line margin {mf['peer_line_margin_m']:+.3f} m); medians of {mf['rounds']} alternating rounds")
    _print_fuel_study(results["fuel_study"], row)
    st = results["study"]
    print(row.format(f"min_launch_temperature study, {st['points']} points, --workers {st['workers']} vs 1",
                     f"{st['parallel_ms_per_point']:.0f} ms/pt", f"{st['serial_ms_per_point']:.0f} ms/pt", f"{st['speedup']:.2f}x", st["goal"]))
    print(f"  {st['note']}")
    _print_envelope(results["envelope_study"], row)
    _print_envelope(results["envelope_study_1000"], row)


def _print_lean(lean: dict, row: str) -> None:
    what = "wind x release temperature" if lean["kind"] == "wind_temperature" else "C_L, C_Dx, C_vm"
    how = f"compiled, {lean['compiled_threads']} grid thread(s), {lean['cpus']} CPUs" if lean["compiled"] else "interpreted"
    peer = f"{lean['peer_s_scaled']:.2f} s"
    span = lambda name: "{:.1f}-{:.1f}x".format(*lean[f"speedup_{name}_range"])  # noqa: E731
    print(row.format(f"Monte Carlo vs lean peer, {lean['samples']} launches, {what}, RK4 {lean['step_s']:g} s ({how})",
                     f"{lean['rk4_s']:.3f} s", peer, f"{lean['speedup_rk4']:.1f}x", lean["goal"]))
    coarse = f"{lean['coarse_step_s']:g} s"
    for name, label in (("rk4_coarse", f"RK4 at {coarse}"), ("rk2_coarse", f"RK2 at {coarse}")):
        print(row.format(f"  same, {label}", f"{lean[f'{name}_s']:.3f} s", peer, f"{lean[f'speedup_{name}']:.1f}x", ""))
    print(f"  per launch: ours {lean['rk4_us_per_launch']:.1f} us (RK4 {lean['step_s']:g} s), {lean['rk4_coarse_us_per_launch']:.1f} us "
          f"(RK4 {coarse}), {lean['rk2_coarse_us_per_launch']:.1f} us (RK2 {coarse}); peer {lean['peer_us_per_launch']:.0f} us "
          f"({lean['peer']}; {lean['peer_subset']} points timed, scaled); ratio ranges over {lean['rounds']} alternating rounds: "
          f"{span('rk4')}, {span('rk4_coarse')}, {span('rk2_coarse')}")
    first = lambda name: f"{lean[f'{name}_first_call_s']:.2f} s" + (f" (compiling into an empty cache {lean[f'{name}_compile_s']:.2f} s)"  # noqa: E731
                                                                    if lean[f"{name}_compile_s"] is not None else "")
    print(f"  first call in this process: {first('rk4')}, {first('rk4_coarse')}, {first('rk2_coarse')}; statuses {lean['statuses']}")
    for name in ("rk4", "rk4_coarse", "rk2_coarse"):
        print(f"  {name} vs peer on its {lean[f'{name}_compared']} points: same touchdown {lean[f'{name}_same_touchdowns']}, "
              f"flight end max |dt| {lean[f'{name}_max_end_time_difference_s']:.1e} s, |dx| {lean[f'{name}_max_end_distance_difference_m']:.1e} m")


def _print_fuel_study(fs: dict, row: str) -> None:
    ms = lambda value: f"{value:.0f} ms/pt"  # noqa: E731
    print(row.format(f"min_fuel study, {fs['points']} points, --workers 1, warm starts vs cold", ms(fs["warm_ms_per_point"]),
                     ms(fs["cold_ms_per_point"]), f"{fs['speedup']:.2f}x", fs["goal"]))
    print(row.format("  same, the points alone (no start-up)", ms(fs["warm_points_ms_per_point"]), ms(fs["cold_points_ms_per_point"]),
                     f"{fs['speedup_points']:.2f}x", ""))
    print(f"  Ipopt iterations a point: warm {fs['warm_iterations_per_point']:.1f}, cold {fs['cold_iterations_per_point']:.1f}; "
          f"{fs['warm_started_points']} points warm-started, {fs['warm_retried_points']} solved again cold; max fuel difference "
          f"{fs['max_fuel_difference_kg']:.1e} kg; same statuses {fs['same_statuses']}; medians of {fs['rounds']} alternating rounds "
          f"(whole-command pairs {min(fs['speedup_pairs']):.2f}-{max(fs['speedup_pairs']):.2f}x)")


def _print_envelope(env: dict, row: str) -> None:
    ms = lambda value: f"{value:.1f} ms/pt"  # noqa: E731
    print(row.format(f"envelope study, {env['points']} points, launchopt study --workers 1 ({env['solver']})", ms(env["ours_ms_per_point"]),
                     ms(env["peer_ms_per_point"]), f"{env['speedup']:.1f}x", env["goal"]))
    print(row.format("  same, pinned to one CPU", ms(1e3 * env["ours_one_cpu_s"] / env["points"]), ms(env["peer_ms_per_point"]),
                     f"{env['speedup_one_cpu']:.1f}x", ""))
    print(f"  whole command {env['ours_s']:.2f} s (its points {env['compute_s']:.2f} s); peer: {env['peer']}; "
          f"max |ours - peer| {env['max_difference_from_peer_K']:.1e} K over {env['answered_by_both']} points "
          f"({env.get('compared', 'every point')}); statuses {env['statuses']}")


if __name__ == "__main__":
    sys.exit(main())
