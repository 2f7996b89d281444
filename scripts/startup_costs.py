"""What a one-point ``launchopt simulate`` and ``launchopt study`` cost from a fresh process, part by part.

    python scripts/startup_costs.py [--rounds 9] [--study FILE]

Two measurements, every command a fresh interpreter started in turn (round robin, after one
warm-up round), medians and ranges over the rounds:

1. **Stages**: the interpreter alone (``python -c pass``), then NumPy, CasADi, launchopt's modules
   the command imports, the scenario or study file read (YAML, units, checks), and the whole
   command (``python -m launchopt ... --no-plots --quiet``). The cost of a part is the difference
   of two medians of the same run.
2. **Inside** the command, in a fresh process each round: the same calls as the command, timed by
   wrappers around the model build, the solve, the verification and the writing.

Wall seconds (time.perf_counter around the child) and CPU seconds (the child's user + system,
from resource.getrusage). Needs a study file with one point (default: the launch envelope of
problems/study_launch_envelope.yaml at 11 kn and 800 kg, written to a temporary folder).
"""

from __future__ import annotations

import argparse
import json
import resource
import statistics
import subprocess
import sys
import tempfile
import textwrap
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PY = sys.executable

_STUDY_MODULES = "import launchopt.cli, launchopt.cli.study, launchopt.studies, launchopt.studies.runner, launchopt.studies.shooting"
_SIMULATE_MODULES = "import launchopt.cli, launchopt.scenario, launchopt.simulate, launchopt.output"

_INSIDE = textwrap.dedent('''
    import json, sys, time, functools
    spent = {}
    def timed(module, name, label):
        function = getattr(module, name, None)
        if function is None:
            return
        @functools.wraps(function)
        def wrapper(*args, **kwargs):
            start = time.perf_counter()
            try:
                return function(*args, **kwargs)
            finally:
                spent[label] = spent.get(label, 0.0) + time.perf_counter() - start
        setattr(module, name, wrapper)
    start = time.perf_counter()
    COMMAND, FILE, OUT = sys.argv[1], sys.argv[2], sys.argv[3]
    if COMMAND == "study":
        import launchopt.studies.runner as runner, launchopt.studies.shooting as shooting, launchopt.studies.results as results
        from launchopt.studies import load_study, run_study
        spent["imports"] = time.perf_counter() - start
        timed(shooting, "build_model", "model build")
        timed(shooting, "_solve_points", "solve (bracketing; includes the grid)")
        timed(shooting, "verify_launch", "verification")
        for name in ("write_results", "write_study_json", "package_versions"):
            timed(runner, name, "writing (results, study.json, versions)")
        t = time.perf_counter(); study = load_study(FILE); spent["study file"] = time.perf_counter() - t
        t = time.perf_counter(); run_study(study, OUT, workers=1, progress=False, figures=False)
        spent["run_study"] = time.perf_counter() - t
    else:
        import launchopt.simulate, launchopt.output as output
        simulate_module = sys.modules["launchopt.simulate"]  # the attribute launchopt.simulate is the function
        from launchopt.scenario import load_scenario
        spent["imports"] = time.perf_counter() - start
        timed(simulate_module, "build_model", "model build")
        t = time.perf_counter(); scenario = load_scenario(FILE); spent["scenario file"] = time.perf_counter() - t
        t = time.perf_counter(); trajectory = simulate_module.simulate(scenario); spent["simulate"] = time.perf_counter() - t
        t = time.perf_counter(); summary = trajectory.summary(); spent["summary"] = time.perf_counter() - t
        t = time.perf_counter()
        folder = __import__("pathlib").Path(OUT)
        folder.mkdir()
        output.write_summary(summary, folder / "summary.json"); output.write_trajectory_csv(trajectory, folder / "trajectory.csv")
        spent["writing (summary.json, trajectory.csv)"] = time.perf_counter() - t
    print(json.dumps(spent))
''')


def _one_point_study(folder: Path) -> Path:
    text = (ROOT / "problems" / "study_launch_envelope.yaml").read_text()
    text = text.replace("wind.speed: {start: 0 kn, stop: 16 kn, num: 9}", "wind.speed: [11 kn]")
    text = text.replace("balloon.inert_mass: [700 kg, 750 kg, 800 kg, 850 kg, 900 kg]", "balloon.inert_mass: [800 kg]")
    if "[11 kn]" not in text or "[800 kg]" not in text:
        raise SystemExit("problems/study_launch_envelope.yaml changed: pass a one-point study with --study")
    path = folder / "one_point.yaml"
    path.write_text(text)
    return path


def _run(argv: list[str]) -> tuple[float, float, str]:
    """(wall s, CPU s, stdout) of one fresh process."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    done = subprocess.run(argv, cwd=ROOT, capture_output=True, text=True)
    wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if done.returncode not in ((0, 1) if "launchopt" in argv[1:3] else (0,)):  # 1: the command's "not a success"
        raise SystemExit(f"{' '.join(argv)} failed ({done.returncode}): {done.stderr[-500:]}")
    return wall, (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime), done.stdout


def _spread(values: list[float]) -> str:
    return f"{1e3 * statistics.median(values):7.0f} ms [{1e3 * min(values):.0f}-{1e3 * max(values):.0f}]"


def _stages(command: str, file: Path, out: Path) -> dict[str, list[str]]:
    modules = _STUDY_MODULES if command == "study" else _SIMULATE_MODULES
    read = ("from launchopt.studies import load_study; load_study(%r)" if command == "study"
            else "from launchopt.scenario import load_scenario; load_scenario(%r)") % str(file)
    whole = [PY, "-m", "launchopt", command, str(file), "--out", "{out}", "--no-plots", "--quiet"]
    if command == "study":
        whole[7:7] = ["--workers", "1"]
    return {
        "interpreter (python -c pass)": [PY, "-c", "pass"],
        "+ numpy": [PY, "-c", "import numpy"],
        "+ casadi": [PY, "-c", "import numpy, casadi"],
        "+ launchopt modules": [PY, "-c", f"import numpy, casadi; {modules}"],
        f"+ {command} file read": [PY, "-c", f"import numpy, casadi; {modules}; {read}"],
        "whole command": whole,
    }


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=9, help="rounds counted after one warm-up round (default 9)")
    parser.add_argument("--study", type=Path, help="a one-point study file (default: the launch envelope at 11 kn, 800 kg)")
    args = parser.parse_args(argv)
    with tempfile.TemporaryDirectory() as folder:
        folder = Path(folder)
        files = {"study": args.study or _one_point_study(folder), "simulate": ROOT / "problems" / "daidzic_case_u.yaml"}
        commands = {}
        for command, file in files.items():
            for stage, line in _stages(command, file, folder).items():
                commands[(command, stage)] = line
            commands[(command, "inside")] = [PY, "-c", _INSIDE, command, str(file), "{out}"]
        walls = {key: [] for key in commands}
        cpus = {key: [] for key in commands}
        inside = {command: [] for command in files}
        runs = 0
        for round_ in range(args.rounds + 1):
            for key, line in commands.items():
                runs += 1
                line = [part.replace("{out}", str(folder / f"out{runs}")) for part in line]
                wall, cpu, stdout = _run(line)
                if round_ == 0:
                    continue  # warm-up
                walls[key].append(wall)
                cpus[key].append(cpu)
                if key[1] == "inside":
                    inside[key[0]].append(json.loads(stdout.strip().splitlines()[-1]))
    print(f"{args.rounds} rounds, every command a fresh process in turn; medians [min-max]")
    for command in files:
        print(f"\n{command} (one point, whole command: python -m launchopt {command} ... --no-plots --quiet)")
        print(f"  {'stage':36s} {'wall':>24s} {'CPU':>24s}   wall of the part (difference of medians)")
        previous = None
        for (name, stage) in commands:
            if name != command or stage == "inside":
                continue
            key = (name, stage)
            part = "" if previous is None else f"{1e3 * (statistics.median(walls[key]) - statistics.median(walls[previous])):+.0f} ms"
            print(f"  {stage:36s} {_spread(walls[key]):>24s} {_spread(cpus[key]):>24s}   {part}")
            previous = key
        print("  inside the command (fresh process each round, wall):")
        labels = sorted({label for record in inside[command] for label in record}, key=lambda s: list(inside[command][0]).index(s) if s in inside[command][0] else 99)
        for label in labels:
            values = [record.get(label, 0.0) for record in inside[command]]
            print(f"    {label:42s} {_spread(values)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
