"""The compiled (C) fast path against the interpreted CasADi Functions, and the benchmark smoke test."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from launchopt.compiled import compiled
from launchopt.model import build_model, model_options
from launchopt.params import Method
from launchopt.integrate import step_function

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.skipif(shutil.which("cc") is None and shutil.which("gcc") is None, reason="no C compiler on this machine")
def test_compiled_step_equals_interpreted(case_u, tmp_path, monkeypatch):
    monkeypatch.setenv("LAUNCHOPT_CACHE", str(tmp_path))
    model = build_model(model_options(case_u))
    step = step_function(model.options, Method.RK4)
    fast = compiled(step, enable=True)
    assert fast is not step and list(tmp_path.glob("*.so")), "expected a compiled library in the cache"
    p, x0 = model.parameters(case_u), model.scenario_initial_state(case_u)
    for h in (0.05, 0.1, 0.4):
        # Same operations in the same order; C and the CasADi VM may differ in the last bits only.
        np.testing.assert_allclose(np.asarray(fast(x0, 0.0, p, h)), np.asarray(step(x0, 0.0, p, h)), rtol=1e-14, atol=1e-15)
    assert compiled(step, enable=True).name() == step.name()  # second call: loaded from the cache


@pytest.mark.parametrize("method", [Method.EULER, Method.RK2, Method.RK4])
def test_step_with_zero_parameters_folded_equals_the_general_step(case_u, method):
    # simulate_many folds the parameters that are 0 at every point (case U: the distortion
    # coefficients, unused heat-loss and burner entries, the wind offset) into the step as constants. For those values it must be the same step: the
    # terms they multiply are exact zeros, so equal bit for bit; and it must be shorter.
    model = build_model(model_options(case_u))
    p = model.parameters(case_u)
    zeros = tuple(int(j) for j in np.nonzero(p == 0.0)[0])
    assert {model.parameter_names[j] for j in zeros} >= {"lift_per_slip", "volume_loss_per_slip", "heat_loss_per_slip"}
    general, folded = step_function(model.options, method), step_function(model.options, method, zeros=zeros)
    assert folded.n_instructions() < general.n_instructions()
    rng = np.random.default_rng(3)
    x0 = model.scenario_initial_state(case_u)
    for _ in range(20):
        state = x0 + rng.normal(0.0, [5.0, 2.0, 3.0, 1.0, 4.0, 0.01])
        np.testing.assert_array_equal(np.asarray(folded(state, 0.3, p, 0.1)), np.asarray(general(state, 0.3, p, 0.1)))


def test_compiling_without_a_compiler_falls_back(case_u, monkeypatch, capsys):
    import launchopt.compiled as module

    monkeypatch.setattr(module, "_compiler", lambda: None)
    step = step_function(model_options(case_u), Method.RK2)
    assert compiled(step, enable=True) is step
    assert "no C compiler" in capsys.readouterr().err


def test_benchmark_smoke(tmp_path):
    # The benchmark at tiny sizes, so it cannot rot; no timing is asserted.
    out = tmp_path / "bench.json"
    result = subprocess.run([sys.executable, str(ROOT / "scripts" / "bench.py"), "--quick", "--json", str(out)],
                            capture_output=True, text=True, timeout=600)
    assert result.returncode == 0, result.stderr
    assert out.exists() and "one case-U launch" in result.stdout


def test_evaluate_equals_the_function_call(case_u):
    # The numpy buffer path is the same call: bit for bit, and it refuses a wrong shape.
    from launchopt.compiled import evaluate
    from launchopt.integrate import interpreted_grid

    model = build_model(model_options(case_u))
    grid = interpreted_grid(model.options, Method.RK4, 50)
    p, x0, controls = model.parameters(case_u), model.scenario_initial_state(case_u), np.zeros((1, 50))
    (fast,) = evaluate(grid, x0, controls, p, 0.1)
    np.testing.assert_array_equal(fast, grid(x0, controls, p, 0.1).full())
    with pytest.raises(ValueError, match="expected 1 x 50"):
        evaluate(grid, x0, np.zeros((1, 49)), p, 0.1)


@pytest.mark.skipif(shutil.which("cc") is None and shutil.which("gcc") is None, reason="no C compiler on this machine")
def test_compiled_grid_and_batch_equal_interpreted(case_u, tmp_path, monkeypatch):
    # The compiled grid (LAUNCHOPT_JIT) and simulate_many(jit=True): same arithmetic, to 1e-12 relative.
    from launchopt.compiled import evaluate
    from launchopt.integrate import interpreted_grid
    from launchopt.studies import simulate_many

    monkeypatch.setenv("LAUNCHOPT_CACHE", str(tmp_path))
    model = build_model(model_options(case_u))
    grid = interpreted_grid(model.options, Method.RK4, 100)
    fast = compiled(grid, enable=True)
    assert fast is not grid
    p, x0, controls = model.parameters(case_u), model.scenario_initial_state(case_u), np.zeros((1, 100))
    np.testing.assert_allclose(evaluate(fast, x0, controls, p, 0.1)[0], evaluate(grid, x0, controls, p, 0.1)[0], rtol=1e-12, atol=1e-12)
    overrides = {"wind.speed": [0.0, 3.0, 5.66, 8.0], "balloon.inert_mass": [760.0, 820.0, 880.0, 800.0]}
    slow, quick = simulate_many(case_u, overrides, jit=False), simulate_many(case_u, overrides, jit=True)
    for name in ("max_height_m", "final_distance_m", "final_height_m", "final_vertical_speed_m_s", "ground_contact_time_s"):
        np.testing.assert_allclose(quick[name], slow[name], rtol=1e-12, atol=1e-12, equal_nan=True)


@pytest.mark.skipif(shutil.which("cc") is None and shutil.which("gcc") is None, reason="no C compiler on this machine")
def test_a_grid_compiled_with_its_map_equals_the_map_of_the_interpreted_grid(case_u, tmp_path, monkeypatch):
    # compiled_mapped_grid (the shooting's flights): the same arithmetic as the interpreted grid mapped over the
    # packs, to 1e-12 relative (C and the CasADi VM: the same operations in the same order). Its library is
    # named by the step's serialisation: found again on disk without building the grid (a fresh cache of
    # the process), and another model (other parameters folded to zero) gets another library.
    from launchopt.compiled import evaluate
    from launchopt.integrate import packed

    monkeypatch.setenv("LAUNCHOPT_CACHE", str(tmp_path))
    model = build_model(model_options(case_u))
    packs, pack, steps = 3, packed.PACK, 50
    fast = packed.compiled_mapped_grid.__wrapped__(model.options, Method.RK4, steps, packs, (), pack)
    slow = packed.sample_grid(model.options, Method.RK4, steps, False, (), pack).map(packs)
    rng = np.random.default_rng(5)
    x0 = model.scenario_initial_state(case_u)[:, None] + rng.normal(0.0, 1.0, (model.n_states, packs * pack)) * [[5.0], [2.0], [3.0], [1.0], [4.0], [0.0]]
    p = np.tile(model.parameters(case_u)[:, None], (1, packs * pack))
    args = (x0, np.zeros((model.n_controls, steps * packs)), p, np.full((1, packs), 0.1))
    np.testing.assert_allclose(evaluate(fast, *args)[0], evaluate(slow, *args)[0], rtol=1e-12, atol=1e-12)
    assert len(list(tmp_path.glob("*.so"))) == 1

    def not_built(*args, **kwargs):
        raise AssertionError("the grid was built although its library is on disk")

    monkeypatch.setattr(packed, "sample_grid", not_built)
    again = packed.compiled_mapped_grid.__wrapped__(model.options, Method.RK4, steps, packs, (), pack)
    np.testing.assert_array_equal(evaluate(again, *args)[0], evaluate(fast, *args)[0])
    monkeypatch.undo()
    monkeypatch.setenv("LAUNCHOPT_CACHE", str(tmp_path))
    zeros = tuple(int(j) for j in np.nonzero(model.parameters(case_u) == 0.0)[0])
    packed.compiled_mapped_grid.__wrapped__(model.options, Method.RK4, steps, packs, zeros, pack)
    assert len(list(tmp_path.glob("*.so"))) == 2


@pytest.mark.skipif(shutil.which("cc") is None and shutil.which("gcc") is None, reason="no C compiler on this machine")
@pytest.mark.parametrize("threads", [1, 2])
@pytest.mark.parametrize("after_contact", ["continue", "stop"])
def test_threaded_compiled_batch_equals_one_interpreted_launch_at_a_time(case_u, tmp_path, monkeypatch, threads, after_contact):
    # The fast path as users get it (compiled grid in packs of 4, mapped over the packs in 1 or 2
    # threads; 11 points in batches of 9, so a batch of 3 packs, the last one padded, then a partial
    # batch of one pack) against the interpreted map and against separate simulate(rk4) calls: the
    # same operations on the same numbers, so equal to the last bit (1e-12 allows for a compiler's
    # rounding).
    import launchopt
    from launchopt.studies import batch, simulate_many

    import dataclasses

    from launchopt.params import AfterContact

    monkeypatch.setenv("LAUNCHOPT_CACHE", str(tmp_path))
    case_u = dataclasses.replace(case_u, ground=dataclasses.replace(case_u.ground, after_contact=AfterContact(after_contact)))
    overrides = {"wind.speed": [0.0, 3.0, 5.66, 8.0, 5.66, 4.0, 6.0, 7.0, 2.0, 9.0, 5.0],
                 "balloon.inert_mass": [780.0, 800.0, 840.0, 860.0, 820.0, 790.0, 830.0, 850.0, 770.0, 870.0, 810.0]}
    calls = []
    original = batch._mapped_grid

    def spy(*args):
        calls.append(args)
        return original(*args)

    monkeypatch.setattr(batch, "_mapped_grid", spy)
    fast = simulate_many(case_u, overrides, jit=True, threads=threads, batch_size=9)
    assert {(packs, used) for _, _, _, packs, jit, used, *_ in calls if jit} == {(3, threads), (1, 1)}  # the threaded map is run
    slow = simulate_many(case_u, overrides, jit=False, threads=1)
    assert np.isfinite(slow["ground_contact_time_s"]).sum() >= 2  # touchdowns, so the contact sample is exercised
    for name in ("max_height_m", "time_of_max_height_s", "final_time_s", "final_distance_m", "final_height_m", "ground_contact_time_s"):
        np.testing.assert_allclose(fast[name], slow[name], rtol=1e-12, atol=1e-12, equal_nan=True)

    for i in range(len(overrides["wind.speed"])):
        point = dataclasses.replace(case_u, wind=dataclasses.replace(case_u.wind, speed=overrides["wind.speed"][i]),
                                    balloon=dataclasses.replace(case_u.balloon, inert_mass=overrides["balloon.inert_mass"][i]))
        summary = launchopt.simulate(point, method="rk4").summary()
        assert fast["max_height_m"][i] == pytest.approx(summary["max_height_m"], rel=1e-12, abs=1e-12)
        assert fast["final_distance_m"][i] == pytest.approx(summary["final"]["distance_m"], rel=1e-12, abs=1e-12)


def test_jit_default_follows_the_environment_then_the_batch_size(monkeypatch, capsys):
    import launchopt.compiled as module
    from launchopt.studies.batch import AUTO_JIT_POINTS, _use_jit

    monkeypatch.setattr(module, "_compiler", lambda: "cc")
    monkeypatch.delenv("LAUNCHOPT_JIT", raising=False)
    assert _use_jit(None, AUTO_JIT_POINTS) and not _use_jit(None, AUTO_JIT_POINTS - 1)
    assert _use_jit(True, 1) and not _use_jit(False, 10**6)  # an explicit argument wins
    monkeypatch.setenv("LAUNCHOPT_JIT", "0")
    assert not _use_jit(None, 10**6)
    monkeypatch.setenv("LAUNCHOPT_JIT", "1")
    assert _use_jit(None, 1)
    monkeypatch.setenv("LAUNCHOPT_JIT", "sometimes")
    assert _use_jit(None, AUTO_JIT_POINTS) and "not one of" in capsys.readouterr().err
    monkeypatch.delenv("LAUNCHOPT_JIT")
    monkeypatch.setattr(module, "_compiler", lambda: None)
    assert not _use_jit(None, 10**6)  # no compiler: interpreted, whatever the size


@pytest.mark.parametrize("argument", [{"threads": 0}, {"threads": 1.5}, {"batch_size": 0}, {"batch_size": True}])
def test_bad_threads_or_batch_size_are_refused(case_u, argument):
    from launchopt.studies import simulate_many

    with pytest.raises(ValueError, match="expected a whole number >= 1"):
        simulate_many(case_u, {"wind.speed": [1.0, 2.0]}, **argument)


def test_bench_command_refuses_a_folder_without_the_problems(tmp_path):
    result = subprocess.run([sys.executable, "-m", "launchopt", "bench", "--quick", "--problems", str(tmp_path)],
                            capture_output=True, text=True, timeout=120)
    assert result.returncode == 2 and "Traceback" not in result.stderr
    assert str(tmp_path) in result.stderr and "daidzic_case_u.yaml" in result.stderr and "--problems" in result.stderr


def test_bench_command_refuses_a_json_path_in_a_missing_folder(tmp_path):
    # Checked before minutes of benchmarking, not after.
    result = subprocess.run([sys.executable, "-m", "launchopt", "bench", "--quick", "--json", str(tmp_path / "no" / "such.json")],
                            capture_output=True, text=True, timeout=120)
    assert result.returncode == 2 and "Traceback" not in result.stderr and "does not exist" in result.stderr


def test_bench_command_without_scipy_says_how_to_get_it():
    code = "import sys; sys.modules['scipy'] = None; from launchopt.cli import main; sys.exit(main(['bench', '--quick']))"
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert result.returncode == 2 and "Traceback" not in result.stderr and "launchopt[bench]" in result.stderr


def test_bench_command_refuses_a_json_path_that_is_a_folder(tmp_path):
    result = subprocess.run([sys.executable, "-m", "launchopt", "bench", "--quick", "--json", str(tmp_path)],
                            capture_output=True, text=True, timeout=120)
    assert result.returncode == 2 and "Traceback" not in result.stderr and "is a folder" in result.stderr


def test_an_interrupt_inside_casadi_comes_back_as_an_interrupt():
    """CasADi turns an exception raised during its evaluation into a RuntimeError naming it; a Ctrl-C or SIGTERM
    must come out as itself (a study then stops and says so), any other error stays a RuntimeError."""
    import casadi as ca

    from launchopt.compiled import evaluate
    from launchopt.errors import Terminated, clear_interrupts, note_interrupt, reraise_interrupt
    from launchopt.studies.execute import exception_outcome

    class Raising(ca.Callback):
        def __init__(self, kind):
            ca.Callback.__init__(self)
            self.kind = kind
            self.construct(f"raising_{kind.__name__}", {})

        def get_n_in(self):
            return 1

        def get_n_out(self):
            return 1

        def eval(self, arg):
            raise self.kind()

    with pytest.raises(KeyboardInterrupt):
        evaluate(Raising(KeyboardInterrupt), 1.0)
    with pytest.raises(RuntimeError, match="ValueError"):
        evaluate(Raising(ValueError), 1.0)
    with pytest.raises(KeyboardInterrupt):  # a study point's failure classification does not swallow it either
        exception_outcome(RuntimeError("rhs failed: KeyboardInterrupt"))
    assert exception_outcome(RuntimeError("CV_CONV_FAILURE"))[0]["status"] == "internal_error"
    note_interrupt(Terminated)  # what the study command's SIGTERM handler does
    try:
        with pytest.raises(Terminated):
            reraise_interrupt(RuntimeError("rhs failed"))
    finally:
        clear_interrupts()
    reraise_interrupt(RuntimeError("rhs failed"))  # no interrupt noted, none named: returns
