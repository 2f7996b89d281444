"""The compiled (C) fast path against the interpreted CasADi Functions, and the benchmark smoke test."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from launchopt.compiled import compiled
from launchopt.model import build_model, model_options
from launchopt.params import Method
from launchopt.simulate import _fixed_step

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.skipif(shutil.which("cc") is None and shutil.which("gcc") is None, reason="no C compiler on this machine")
def test_compiled_step_equals_interpreted(case_u, tmp_path, monkeypatch):
    monkeypatch.setenv("LAUNCHOPT_CACHE", str(tmp_path))
    model = build_model(model_options(case_u))
    step = _fixed_step(model, Method.RK4)
    fast = compiled(step, enable=True)
    assert fast is not step and list(tmp_path.glob("*.so")), "expected a compiled library in the cache"
    p, x0 = model.parameters(case_u), model.scenario_initial_state(case_u)
    for h in (0.05, 0.1, 0.4):
        # Same operations in the same order; C and the CasADi VM may differ in the last bits only.
        np.testing.assert_allclose(np.asarray(fast(x0, 0.0, p, h)), np.asarray(step(x0, 0.0, p, h)), rtol=1e-14, atol=1e-15)
    assert compiled(step, enable=True).name() == step.name()  # second call: loaded from the cache


def test_compiling_without_a_compiler_falls_back(case_u, monkeypatch, capsys):
    import launchopt.compiled as module

    monkeypatch.setattr(module, "_compiler", lambda: None)
    step = _fixed_step(build_model(model_options(case_u)), Method.RK2)
    assert compiled(step, enable=True) is step
    assert "no C compiler" in capsys.readouterr().err


def test_benchmark_smoke(tmp_path):
    # The benchmark at tiny sizes, so it cannot rot; no timing is asserted.
    out = tmp_path / "bench.json"
    result = subprocess.run([sys.executable, str(ROOT / "scripts" / "bench.py"), "--quick", "--json", str(out)],
                            capture_output=True, text=True, timeout=600)
    assert result.returncode == 0, result.stderr
    assert out.exists() and "one case-U launch" in result.stdout
