"""Start-up loads only what a command uses (issue 17, item 3; timing is the benchmark's job, not a test's).

Each check runs in a fresh interpreter and reads ``sys.modules``: ``launchopt --help`` and the
help of the commands that need no model loads neither CasADi nor NumPy, pint, SciPy, matplotlib
or Dask; a one-point simulation and study with the usual units never build pint's registry; a
one-decision study (the shooting solver) with one worker loads neither the NLP machinery nor the
process pools nor ``simulate_many``'s batch code.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

HEAVY = ("casadi", "numpy", "pint", "scipy", "matplotlib", "dask")
ROOT = Path(__file__).resolve().parents[1]


def _loaded_after(code: str) -> list[str]:
    """The heavy libraries in ``sys.modules`` after ``code`` ran in a fresh interpreter."""
    probe = code + f"\nimport sys\nprint(','.join(m for m in {HEAVY!r} if m in sys.modules))\n"
    result = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, check=True, cwd=ROOT)
    loaded = result.stdout.strip().splitlines()[-1] if result.stdout.strip() else ""
    return [m for m in loaded.split(",") if m]


def _main(argv: list[str]) -> str:
    return ("import contextlib, io\n"
            "from launchopt.cli import main\n"
            "with contextlib.redirect_stdout(io.StringIO()):\n"
            f"    try:\n        main({argv!r})\n    except SystemExit:\n        pass\n")


@pytest.mark.parametrize("argv", [["--help"], ["--version"], ["simulate", "--help"], ["optimize", "--help"], ["study", "--help"], ["schema", "--help"]])
def test_help_loads_no_heavy_library(argv):
    assert _loaded_after(_main(argv)) == [], f"loaded for {' '.join(argv)}"


def test_fit_and_bench_help_still_list_their_arguments():
    # their arguments are added when the command is parsed (defaults from launchopt.fit, launchopt.benchmarks)
    for command, option in (("fit", "--free NAMES"), ("bench", "--problems DIR")):
        out = subprocess.run([sys.executable, "-m", "launchopt", command, "--help"], capture_output=True, text=True, check=True, cwd=ROOT).stdout
        assert option in out


def test_importing_the_package_loads_nothing_heavy():
    assert _loaded_after("import launchopt, launchopt.errors, launchopt.settings, launchopt.units") == []


def test_a_simulation_with_the_usual_units_does_not_load_pint():
    code = ("import launchopt\n"
            "scenario = launchopt.load_scenario('problems/daidzic_case_u.yaml')\n"
            "launchopt.simulate(scenario, method='rk4')\n")
    loaded = _loaded_after(code)
    assert "casadi" in loaded and "numpy" in loaded
    assert not {"pint", "scipy", "matplotlib", "dask"} & set(loaded), loaded


def test_every_example_file_reads_without_pint():
    # every unit string in problems/*.yaml is one the table of launchopt.units knows
    code = ("from pathlib import Path\n"
            "from launchopt.scenario import read_yaml\n"
            "from launchopt.studies import study_from_dict\n"
            "from launchopt.scenario import scenario_from_dict\n"
            "for path in sorted(Path('problems').glob('*.yaml')):\n"
            "    data = read_yaml(path)\n"
            "    study_from_dict(data, source=str(path)) if 'study' in data else scenario_from_dict(data, source=str(path))\n")
    assert "pint" not in _loaded_after(code)


def test_an_unusual_unit_still_builds_pint_on_demand():
    code = "from launchopt.units import to_si\nassert abs(to_si('1 furlong', 'm') - 201.168) < 1e-3  # pint: the survey furlong, 201.1684 m\n"
    assert "pint" in _loaded_after(code)


def test_the_public_api_is_still_there():
    import launchopt

    for name in launchopt.__all__:
        assert getattr(launchopt, name) is not None
    assert callable(launchopt.simulate) and callable(launchopt.optimize)  # the functions, not their modules


def test_simulate_and_optimize_stay_functions_whatever_is_imported_first():
    code = ("import launchopt.simulate, launchopt.optimize, launchopt.studies\n"
            "import launchopt\n"
            "assert callable(launchopt.simulate) and callable(launchopt.optimize)\n"
            "from launchopt import simulate, optimize\n"
            "assert simulate.__module__ == 'launchopt.simulate' and optimize.__module__ == 'launchopt.optimize'\n")
    _loaded_after(code)  # check=True: an assertion error fails the run


@pytest.mark.parametrize("given", [None, "3"])
def test_the_command_runs_openblas_in_one_thread_unless_told(given, tmp_path):
    # The command (cli.run) sets OPENBLAS_NUM_THREADS=1 before NumPy is imported, where the environment sets
    # nothing; a value given is kept. Read in the child as NumPy's OpenBLAS sees it (its environment at exit),
    # after a one-point simulation has imported NumPy.
    scenario = ROOT / "problems" / "daidzic_case_u.yaml"
    probe = ("import atexit, os, sys\n"
             "atexit.register(lambda: print('threads', os.environ.get('OPENBLAS_NUM_THREADS'), 'numpy' in sys.modules))\n"
             f"sys.argv = ['launchopt', 'simulate', {str(scenario)!r}, '--out', {str(tmp_path / 'out')!r}, '--no-plots', '--quiet']\n"
             "from launchopt.cli import run\n"
             "run()\n")
    env = {k: v for k, v in os.environ.items() if k != "OPENBLAS_NUM_THREADS"}
    if given is not None:
        env["OPENBLAS_NUM_THREADS"] = given
    result = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, cwd=ROOT, env=env)
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip().splitlines()[-1] == f"threads {given or '1'} True"


#: What the shooting solver of a one-decision study never runs, with one worker: the collocation NLP and
#: its driver, the robust tasks, simulate_many's batch code, the Monte Carlo pieces, the process pools,
#: statistics' NormalDist.
SHOOTING_LAZY = (
    "launchopt.ocp.nlp", "launchopt.ocp.launch", "launchopt.ocp.phases", "launchopt.ocp.driver", "launchopt.ocp.warm",
    "launchopt.ocp.values", "launchopt.ocp.shared", "launchopt.ocp.robust", "launchopt.ocp.chance",
    "launchopt.ocp.montecarlo", "launchopt.ocp.worst_case", "launchopt.studies.batch", "launchopt.studies.quantity",
    "launchopt.uncertainty.reader", "launchopt.uncertainty.values", "multiprocessing", "concurrent.futures", "statistics",
)


def test_a_one_decision_study_with_one_worker_stays_light(tmp_path):
    text = (ROOT / "problems" / "study_launch_envelope.yaml").read_text()
    grid = "    wind.speed: {start: 0 kn, stop: 16 kn, num: 9}\n    balloon.inert_mass: [700 kg, 750 kg, 800 kg, 850 kg, 900 kg]\n"
    assert grid in text  # the example's grid, made one point below
    study = tmp_path / "one.yaml"
    study.write_text(text.replace(grid, "    wind.speed: [8 kn]\n"))
    out = tmp_path / "out"
    argv = ["study", str(study), "--out", str(out), "--workers", "1", "--no-plots", "--quiet"]
    # sys.modules read in the child at the end of the run (main returns the exit code: 0, the point solved)
    code = ("import sys\n"
            "from launchopt.cli import main\n"
            f"code = main({argv!r})\n"
            f"print(code, ','.join(m for m in {SHOOTING_LAZY!r} if m in sys.modules))\n")
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, cwd=ROOT)
    status, _, loaded = result.stdout.strip().splitlines()[-1].partition(" ")
    assert status == "0", result.stdout + result.stderr
    assert "shooting" in (out / "results.csv").read_text()  # the one-decision path: solved by shooting
    assert loaded == "", f"loaded by a one-worker shooting study: {loaded}"
    # and the public API still reaches them on demand
    _loaded_after("from launchopt.ocp import solve, NlpBuilder, Objective, min_fuel\n"
                  "from launchopt.studies import simulate_many, ProcessExecutor, wilson_interval\n"
                  "from launchopt.uncertainty import parse_uncertainty, scenario_at, Distribution\n"
                  "import launchopt.ocp.driver as driver, launchopt.ocp.launch as launch\n"
                  "assert driver.diagnose.__module__ == 'launchopt.ocp.verdicts' and launch.Objective is Objective\n")
