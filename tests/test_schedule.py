"""ocp/schedule.py's batched paths against the plain per-step and per-sample calls they replace.

:func:`hottest_schedule` runs its steps in one cached ``mapaccum`` call per 50 steps, and
:func:`simulate_schedule` computes the derived outputs by one cached map per 1,024 samples.
The references here are the straightforward loops: per step, the heat balance's a and b
from two calls of ``model.rhs`` and one RK4 step (:func:`launchopt.integrate.step_function`);
per sample, one call of ``model.outputs``. The arithmetic is the same operations, so they
agree to rounding (measured: bit for bit); we assert 1e-12 relative.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from launchopt.integrate import passing_end, step_function
from launchopt.model import build_model, model_options
from launchopt.ocp.schedule import BurnerSchedule, hottest_schedule, simulate_schedule
from launchopt.params import Method

LIMIT = 391.15  # [K] 118 degC
DELAY = 1.0  # [s]


def reference_hottest(scenario, limit, burners_from, step=0.1, until=None):
    """The hottest flight by a Python loop: q from the affine heat balance, then one RK4 step."""
    options = model_options(scenario)
    model = build_model(options)
    p = model.parameters(scenario)
    n_steps = max(1, math.ceil(scenario.simulation.duration / step - 1e-9))
    h = scenario.simulation.duration / n_steps
    advance = step_function(options, Method.RK4)
    it = model.state_index("Tg")
    t = h * np.arange(n_steps + 1)
    states = np.zeros((n_steps + 1, model.n_states))
    states[0] = model.scenario_initial_state(scenario)
    q = np.zeros(n_steps)
    for k in range(n_steps):
        x = states[k]
        if t[k] >= burners_from - 1e-9:
            a = float(model.rhs(x, 0.0, p)[it])
            b = float(model.rhs(x, 1.0, p)[it]) - a
            q[k] = 0.0 if b <= 0.0 else float(np.clip(((limit - 0.01 - x[it]) / h - a) / b, 0.0, 1.0))
        states[k + 1] = np.asarray(advance(x, q[k], p, h)).ravel()
    if until is not None:
        end = passing_end(t, states[:, model.state_index("x")], *until)
        t, states, q = t[: end + 1], states[: end + 1], q[:end]
    return t, states, q


@pytest.mark.parametrize("until", [None, (150.0, 0.0), (150.0, 3.0)])
def test_hottest_schedule_is_the_per_step_loop(burning, until):
    schedule, t, states = hottest_schedule(burning, LIMIT, DELAY, until=until)
    t_ref, states_ref, q_ref = reference_hottest(burning, LIMIT, DELAY, until=until)
    assert t.shape == t_ref.shape  # the same end of an auto flight (checked every 50 steps, cut exactly)
    np.testing.assert_allclose(t, t_ref, rtol=1e-12, atol=0.0)
    np.testing.assert_allclose(states, states_ref, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(schedule.fractions, q_ref, rtol=1e-12, atol=1e-12)
    assert schedule.fractions[: int(DELAY / 0.1)].max() == 0.0  # off during the reaction delay
    assert 0.99 < schedule.fractions.max() <= 1.0  # full power once allowed


def test_hottest_schedule_of_a_horizon_not_a_multiple_of_the_call(burning):
    # 12.34 s = 124 steps of 0.0995 s: the last call of 50 steps runs past the end, those steps dropped.
    short = replace(burning, simulation=replace(burning.simulation, duration=12.34))
    schedule, t, states = hottest_schedule(short, LIMIT, DELAY)
    t_ref, states_ref, q_ref = reference_hottest(short, LIMIT, DELAY)
    assert len(t) == len(t_ref) == 125 and t[-1] == pytest.approx(12.34)
    np.testing.assert_allclose(states, states_ref, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(schedule.fractions, q_ref, rtol=1e-12, atol=1e-12)


def test_simulate_schedule_outputs_are_the_models_at_each_sample(burning):
    # 4,501 samples: four full calls of the map and a padded fifth.
    schedule = BurnerSchedule([0.0, 1.0, 3.0, 10.0, 12.5, 45.0], [0.0, 1.0, 0.0, 0.5, 0.0])
    trajectory = simulate_schedule(burning, schedule, step=0.01)
    model = build_model(model_options(burning))
    p = model.parameters(burning)
    assert len(trajectory.t) > 4 * 1024
    for k in [0, 1, 1023, 1024, 2047, 3000, len(trajectory.t) - 2, len(trajectory.t) - 1]:
        expected = np.asarray(model.outputs(trajectory.states[k], trajectory.controls[k], p)).ravel()
        np.testing.assert_allclose(trajectory.outputs[k], expected, rtol=1e-12, atol=1e-12)
    assert trajectory.outputs.shape == (len(trajectory.t), len(model.output_names))
