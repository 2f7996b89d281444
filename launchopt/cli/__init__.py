"""Command line: ``launchopt simulate | optimize | study | fit FILE --out DIR``, ``launchopt bench``, ``launchopt schema``.

Exit codes (launchopt.status): 0 done; 1 done, but the answer is not a success
(not_reached, infeasible, verification_failed); 2 bad input (scenario file,
arguments, existing output directory); 3 solver or internal failure.
"""

from __future__ import annotations

import argparse
import gc
import os
import sys
from pathlib import Path
from typing import Sequence

from .. import __version__
from ..constants import FOOT, KNOT, ZERO_CELSIUS
from ..errors import LaunchoptError, ParameterError, ScenarioError, SolverError
from ..settings import Method, Task

EXIT_OK, EXIT_NOT_SUCCESSFUL, EXIT_BAD_INPUT, EXIT_FAILURE = 0, 1, 2, 3

_EPILOG = """\
exit codes:
  0  done, results written
  1  done, but the result is not a success: not_reached, infeasible or verification_failed
     (README, "Statuses and exit codes")
  2  bad input: scenario file, arguments, an existing non-empty --out without --force, or
     an --out that --force may not replace (not written by launchopt, or holding the input)
  3  solver or internal failure

Scenario files are YAML; a plain number is SI (temperatures in K), a string
carries its unit ("11 kn", "950 hPa", "108 degC"). See README.md.
"""


class _Parser(argparse.ArgumentParser):
    """A parser whose arguments may be added when it is used: ``arguments(parser)`` runs before its first parse.

    ``launchopt --help`` lists every command by its help line, so the arguments of ``fit`` and
    ``bench``, which need their packages (and so NumPy and CasADi), are added only when that command runs.
    """

    def __init__(self, *args, arguments=None, **kwargs):
        super().__init__(*args, **kwargs)
        self._pending_arguments = arguments

    def parse_known_args(self, args=None, namespace=None):
        if self._pending_arguments is not None:
            add, self._pending_arguments = self._pending_arguments, None
            add(self)
        return super().parse_known_args(args, namespace)


def _bench_arguments(parser: argparse.ArgumentParser) -> None:
    from .. import benchmarks

    benchmarks.add_arguments(parser)


def _output_arguments(command: argparse.ArgumentParser) -> None:
    """The output options simulate and optimize share: --force, --no-plots, --quiet."""
    command.add_argument("--force", action="store_true", help="replace an output directory that launchopt wrote, at the end, after success")
    command.add_argument("--no-plots", action="store_true", help="skip the PNG figures")
    command.add_argument("--quiet", action="store_true", help="print nothing on success")


def _parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="launchopt",
        description="Hot-air balloon launch in surface wind: simulate the liftoff (Daidzic's model) "
        "and report the safety figures.",
        epilog=_EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("--version", action="version", version=f"launchopt {__version__}")
    commands = parser.add_subparsers(dest="command", metavar="COMMAND")
    sim = commands.add_parser(
        "simulate",
        help="simulate one launch and write summary.json, trajectory.csv and figures",
        description="Simulate the launch described by a scenario file. Writes DIR/summary.json (SI), "
        "DIR/trajectory.csv (one row per sample), DIR/fig2_speeds.png, DIR/fig3_trajectory.png and "
        "DIR/fig4_forces.png, and prints a short summary in the units a pilot uses.",
        epilog=_EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    sim.add_argument("file", metavar="FILE", help="scenario YAML file")
    sim.add_argument("--out", metavar="DIR", required=True, help="output directory (created; must be new or empty unless --force)")
    sim.add_argument("--method", choices=[m.value for m in Method], help="integration method (default: the scenario's, else cvodes)")
    sim.add_argument("--step", type=float, metavar="S", help="fixed step and output sampling in seconds (default: the scenario's, else 0.1)")
    _output_arguments(sim)
    opt = commands.add_parser(
        "optimize",
        help="minimum launch temperature or minimum-fuel burns that clear the obstacles, verified by re-simulation",
        description="Solve the scenario's optimize: task (min_launch_temperature | min_fuel) by direct collocation "
        "and Ipopt, then re-simulate the optimum and check every constraint. Writes DIR/summary.json, "
        "DIR/trajectory.csv (the verified re-simulation), DIR/plan_trajectory.png (obstacles to scale) and "
        "DIR/plan_thermal.png and, with burners, DIR/plan_burns.png (the optimum beside the pilot's whole-burner plan). Exit 0 when feasible and verified, 1 when solved but infeasible or unverified.",
        epilog=_EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    opt.add_argument("file", metavar="FILE", help="scenario YAML file with obstacles: and optimize:")
    opt.add_argument("--out", metavar="DIR", required=True, help="output directory (created; must be new or empty unless --force)")
    opt.add_argument("--task", choices=[t.value for t in Task], help="override optimize.task")
    _output_arguments(opt)
    from . import fit as cli_fit, study as cli_study

    cli_study.add_parser(commands)
    cli_fit.add_parser(commands)
    commands.add_parser(
        "bench",
        help="benchmarks against SciPy peers (ratios measured in one run; needs scipy)",
        description="Time launchopt against SciPy peers on the same problems in one run and print the ratios "
        "(one launch vs solve_ivp, a 10,000-launch Monte Carlo, min_fuel vs SLSQP, a study with 2 workers vs 1). "
        "Full sizes take several minutes; see BENCHMARKS.md.",
        arguments=_bench_arguments,
    )
    commands.add_parser(
        "schema",
        help="print the JSON Schema of scenario and study files (for editors: yaml-language-server)",
        description="Print a JSON Schema (draft 2020-12) of scenario and study files, derived from the parameter "
        "registry: keys, units, ranges, choices, required keys. Save it and point your editor at it, e.g. "
        "'launchopt schema > launchopt.schema.json' and '# yaml-language-server: $schema=launchopt.schema.json' "
        "as the first line of a scenario file (README, \"Scenario files in an editor\").",
    )
    return parser


def run() -> None:
    """The ``launchopt`` command (console script and ``python -m launchopt``): :func:`main`, then exit with its code.

    Before exiting, the objects left are frozen out of the cyclic garbage collector
    (``gc.freeze``): the interpreter's final collections need not walk them, and they
    go with the process. A 200-point study exited in ~35 ms, ~15 ms frozen. Files
    are closed where written (atomically), and the standard streams are flushed
    at exit regardless. Only here, not in :func:`main`, which tests and scripts
    call many times in one process.

    OpenBLAS (NumPy's, and CasADi's for Ipopt's linear solver) runs in one thread
    unless ``OPENBLAS_NUM_THREADS`` says otherwise: its thread pool, started when
    NumPy is imported, cost ~50 ms of every command on a 2-CPU machine (``import
    numpy`` 0.16-0.18 s against 0.09-0.14 s), and launchopt's arithmetic is not
    BLAS's (element-wise arrays, compiled grids, small sparse NLPs).
    """
    os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # before NumPy's import: the command has imported none yet
    code = main()
    gc.freeze()
    sys.exit(code)


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``launchopt`` command; returns the exit code."""
    parser = _parser()
    args = parser.parse_args(argv)
    if args.command is None:
        parser.print_help()
        return EXIT_BAD_INPUT
    try:
        if args.command == "study":
            from . import study as cli_study

            return cli_study.run(args)  # handles its own errors and exit codes
        if args.command == "fit":
            from . import fit as cli_fit

            return cli_fit.run(args)  # handles its own errors and exit codes
        if args.command == "bench":
            from .. import benchmarks

            return benchmarks.run(args)
        return {"simulate": _simulate, "optimize": _optimize, "schema": _schema}[args.command](args)
    except ScenarioError as exc:
        print(f"launchopt: error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except SolverError as exc:
        print(f"launchopt: solver failure: {exc}", file=sys.stderr)
        return EXIT_FAILURE
    except (LaunchoptError, ValueError) as exc:
        print(f"launchopt: error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except OSError as exc:
        print(f"launchopt: error: cannot write output: {exc}", file=sys.stderr)
        return EXIT_FAILURE
    except Exception as exc:  # noqa: BLE001 - last resort: a bug of ours, reported in one line
        if os.environ.get("LAUNCHOPT_DEBUG"):
            raise
        print(f"launchopt: internal error: {exc.__class__.__name__}: {exc} (a bug: please report it; "
              "set LAUNCHOPT_DEBUG=1 for the traceback)", file=sys.stderr)
        return EXIT_FAILURE


def _schema(args: argparse.Namespace) -> int:
    """``launchopt schema``: the JSON Schema of scenario files on stdout."""
    import json

    from ..json_schema import json_schema

    print(json.dumps(json_schema(), indent=2, ensure_ascii=False))
    return EXIT_OK


def _simulate(args: argparse.Namespace) -> int:
    from ..output import check_output_directory, output_directory, write_summary, write_trajectory_csv
    from ..scenario import load_scenario
    from ..simulate import simulate

    check_output_directory(args.out, args.force, (args.file,))  # refused before any work
    scenario = load_scenario(args.file)
    try:
        trajectory = simulate(scenario, method=args.method, step=args.step)
    except ParameterError as exc:
        raise ScenarioError(exc.message, None, f"--{exc.field}") from None
    summary = trajectory.summary()
    with output_directory(args.out, force=args.force, inputs=(args.file,)) as staging:
        write_summary(summary, staging / "summary.json")
        write_trajectory_csv(trajectory, staging / "trajectory.csv")
        if not args.no_plots:
            from ..plots import write_figures

            write_figures(trajectory, staging)
        written = sorted(p.name for p in staging.iterdir())
    if not args.quiet:
        print(format_summary(summary))
        print(f"  wrote {Path(args.out)}/: {', '.join(written)}")
    from ..status import exit_code

    return exit_code(summary["status"])


def _optimize(args: argparse.Namespace) -> int:
    from ..optimize import optimize
    from ..output import check_output_directory, output_directory, write_summary, write_trajectory_csv
    from ..scenario import load_scenario

    check_output_directory(args.out, args.force, (args.file,))  # refused before any work
    scenario = load_scenario(args.file)
    result = optimize(scenario, task=args.task)
    summary = result.summary()
    with output_directory(args.out, force=args.force, inputs=(args.file,)) as staging:
        write_summary(summary, staging / "summary.json")
        trajectory = result.trajectory
        if trajectory is not None:
            write_trajectory_csv(trajectory, staging / "trajectory.csv")
            if not args.no_plots:
                from ..plots import write_plan_figures

                plan = getattr(result, "pilot_plan", None)
                plan_flight = None if plan is None or plan.verification is None else plan.verification.trajectory
                write_plan_figures(
                    trajectory, staging, scenario.obstacles, scenario.clearance.margin, result.max_envelope_temperature,
                    plan=plan_flight, burns=() if plan is None else plan.burns,
                    fan=() if result.robust is None else tuple(result.robust.trajectories),
                )
        if not args.no_plots:  # the pilot's one page, for every outcome (infeasible and not reached say so)
            from ..card import write_launch_card

            write_launch_card(result, scenario, staging)
        written = sorted(p.name for p in staging.iterdir())
    if not args.quiet:
        print(format_optimization(summary))
        print(f"  wrote {Path(args.out)}/: {', '.join(written)}")
    from ..status import exit_code

    return exit_code(summary["status"])


#: Human names of the optimisation tasks (the machine keys stay in summary.json and on the command line).
_TASK_NAMES = {"min_launch_temperature": "minimum launch temperature", "min_fuel": "least propane"}


def format_optimization(s: dict) -> str:
    """A short human summary of an optimisation result (every field may be null).

    The verdict, the message (in the human names: "launch temperature"), each
    obstacle, the pilot plan in one line when there is one, and the re-simulation
    only when it violates a constraint.
    """
    from ..labels import human_text

    verdict = "FEASIBLE, verified" if s.get("success") else f"NOT SUCCESSFUL ({s.get('status')})"
    iterations = s.get("iterations")
    task = s.get("task")
    lines = [f"{_TASK_NAMES.get(task, task)}: {verdict}  [Ipopt: {s.get('solver_status')}, {iterations if iterations is not None else '?'} iterations]",
             f"  {human_text(str(s.get('message')))}"]
    lines.extend(_obstacle_line(obstacle) for obstacle in s.get("obstacles") or [])
    burns = [burn or {} for burn in s.get("burn_plan") or []]
    if burns:
        lines.append(_plan_line(burns, s.get("burn_plan_fuel_kg"), (s.get("burn_plan_verification") or {}).get("clears")))
    verification = s.get("verification")
    if verification is not None and not verification.get("clears"):
        worst = verification.get("max_violation_m")
        lines.append(f"  re-simulation VIOLATES a constraint, worst violation {'unbounded' if worst is None else f'{worst:.3g} m'}")
    return "\n".join(lines)


def _obstacle_line(obstacle: dict) -> str:
    """One obstacle of an optimisation summary: where it stands, the height it needs and the height flown there."""
    achieved = obstacle.get("achieved_m")
    if achieved is None:
        reached = "not reached"
    elif achieved <= 0.0:
        reached = "none (on the ground before it)"
    else:
        reached = f"{achieved:.1f} m ({achieved / FOOT:.0f} ft)"
    required = obstacle.get("required_m")
    needs = "?" if required is None else f"{required:.1f} m"
    distance = obstacle.get("distance_m")
    where = "" if distance is None else f" at {distance:.0f} m"
    return f"  {obstacle.get('name')}{where}: needs {needs}, flies {reached}"


def _plan_line(burns: list[dict], fuel: float | None, clears: bool | None) -> str:
    """The pilot plan in one line: each burn, the propane, and whether its re-simulation clears every constraint."""
    plan = ", then ".join(f"{b.get('burners')} burner{'' if b.get('burners') == 1 else 's'} {_n(b.get('start_s'), 'g')}-{_n(b.get('end_s'), 'g')} s"
                          for b in burns)
    return (f"  pilot plan: {plan}" + (f", propane {fuel:.2f} kg" if fuel is not None else "")
            + ("; clears every constraint" if clears else "; FAILS a constraint (see the message)"))


def _c(kelvin: float | None) -> str:
    return "n/a" if kelvin is None else f"{kelvin - ZERO_CELSIUS:.2f} degC"


def _n(value, spec: str, scale: float = 1.0) -> str:
    """``value / scale`` formatted, or "n/a" for a missing (null) number."""
    if value is None or isinstance(value, bool) or not isinstance(value, (int, float)):
        return "n/a"
    return format(value / scale, spec)


def format_summary(s: dict) -> str:
    """A short human summary (SI with the pilot's units beside: kn, ft, degC, ft/min); every field may be null."""
    g = s.get
    wind, altitude, density = g("wind_speed_m_s"), g("pressure_altitude_m"), g("density_altitude_m")
    envelope, safe = g("envelope_temperature_K"), g("min_safe_envelope_temperature_K")
    lines = [
        f"{g('scenario')}  [{g('method')}, step {_n(g('step_s'), 'g')} s]",
        f"  site: pressure altitude {_n(altitude, '.0f')} m ({_n(altitude, '.0f', FOOT)} ft), "
        f"density altitude {_n(density, '.0f')} m ({_n(density, '.0f', FOOT)} ft)",
        f"  wind {_n(wind, '.2f')} m/s ({_n(wind, '.1f', KNOT)} kn); half-time {_n(g('half_time_s'), '.2f')} s over "
        f"{_n(g('half_time_distance_m'), '.1f')} m",
        f"  lift: static {_n(g('static_lift_N'), '.0f')} N, inert weight {_n(g('inert_weight_N'), '.0f')} N, "
        f"initial aerodynamic {_n(g('initial_aero_lift_N'), '.0f')} N",
        f"  envelope {_c(envelope)}; minimum safe (Eq. 11) {_c(safe)}"
        + (": static lift alone cannot carry the inert weight" if envelope is not None and safe is not None and envelope <= safe else ""),
        f"  launch condition (Eq. 5): {'met' if g('launch_condition_met') else 'NOT met'}",
    ]
    if not g("lifted_off"):
        lines.append(f"  {g('message')}")
        return "\n".join(lines)
    height = g("max_height_m")
    lines.append(
        f"  max height {_n(height, '.1f')} m ({_n(height, '.0f', FOOT)} ft) at {_n(g('time_of_max_height_s'), '.1f')} s, "
        f"{_n(g('distance_at_max_height_m'), '.0f')} m ({_n(g('distance_at_max_height_m'), '.0f', FOOT)} ft) downwind; "
        f"max climb angle {_n(g('max_climb_angle_deg'), '.1f')} deg"
    )
    zero = g("excess_lift_zero_time_s")
    lines.append(f"  total excess lift changes sign at {zero:.1f} s" if zero is not None else "  total excess lift keeps its sign")
    contacts = g("ground_contacts") or []
    if not contacts:
        lines.append("  ground contact: none within the horizon")
    for number, contact in enumerate(contacts, start=1):
        contact = contact or {}
        vz, distance = contact.get("vertical_speed_m_s"), contact.get("distance_m")
        lines.append(
            f"  GROUND CONTACT {number} at {_n(contact.get('time_s'), '.1f')} s, {_n(distance, '.0f')} m ({_n(distance, '.0f', FOOT)} ft) "
            f"downwind, {_n(vz, '.2f')} m/s ({_n(vz, '.0f', FOOT / 60.0)} ft/min)"
        )
    fuel, hottest = g("fuel_kg"), g("max_envelope_temperature_K")
    if (fuel or 0.0) > 0.0 or (hottest is not None and hottest != envelope):
        lines.append(
            f"  envelope max {_c(hottest)} (never exceed {_c(g('never_exceed_temperature_K'))}"
            f"{': EXCEEDED' if g('never_exceed_exceeded') else ''}); propane burnt {_n(fuel, '.2f')} kg"
        )
    if g("status") == "not_reached":
        lines.append(f"  NOT REACHED: {g('message')}")
    f = g("final") or {}
    lines.append(
        f"  at {_n(f.get('time_s'), '.1f')} s: {_n(f.get('distance_m'), '.0f')} m downwind, {_n(f.get('height_m'), '.1f')} m "
        f"({_n(f.get('height_m'), '.0f', FOOT)} ft) high, slip {_n(f.get('slip_speed_m_s'), '.2f')} m/s ({_n(f.get('slip_speed_m_s'), '.1f', KNOT)} kn)"
    )
    return "\n".join(lines)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
