"""Start-up loads only what a command uses (issue 17, item 3; timing is the benchmark's job, not a test's).

Each check runs in a fresh interpreter and reads ``sys.modules``: ``launchopt --help`` and the
help of the commands that need no model loads neither CasADi nor NumPy, pint, SciPy, matplotlib
or Dask; a one-point simulation and study with the usual units never build pint's registry.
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
