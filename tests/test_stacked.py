"""Many launches in one cvodes run (launchopt/integrate/stacked.py) and their verification (launchopt/ocp/verify_many.py).

References: each launch integrated alone by cvodes at rtol = atol = 1e-10 sampled every 0.01 s
(launchopt.ocp.flight.free_flight, and verify_launch, the optimisation's own judge); polynomials,
which the cubic interpolation reproduces exactly.
"""

from __future__ import annotations

import dataclasses
import math
import pickle
from pathlib import Path

import numpy as np
import pytest

from launchopt.integrate.stacked import cubic_resample, stacked_flights
from launchopt.model import build_model, model_options
from launchopt.ocp.flight import free_flight
from launchopt.ocp.verify import verify_launch
from launchopt.ocp.verify_many import verify_launches
from launchopt.scenario import read_yaml, scenario_from_dict

PROBLEMS = Path(__file__).resolve().parents[1] / "problems"
#: [m] Heights of the stacked run against each launch alone. Both hold rtol = atol = 1e-10 per launch (the
#: stacked one at 1e-10 / sqrt(N), see the module notes); the samples between cvodes' reports are the cubic
#: through four reports 0.05 s apart, whose error h^4 |z''''| / 40 is ~1e-8 m for these flights. Measured:
#: 4e-8 m over 200 envelope points. 1e-6 m is 10,000 times below the verification's 1-cm tolerance.
HEIGHT_AGREEMENT = 1e-6


def launches(count: int, seed: int = 3, source: str = "study_launch_envelope.yaml", **simulation):
    """``count`` random envelope launches: wind 4-9 m/s, inert mass 650-900 kg, release 95-120 degC."""
    rng = np.random.default_rng(seed)
    data = {k: v for k, v in read_yaml(PROBLEMS / source).items() if k != "study"}
    scenarios = []
    for _ in range(count):
        point = dict(data)
        point["wind"] = {**data["wind"], "speed": float(rng.uniform(4.0, 9.0))}
        point["balloon"] = {**data["balloon"], "inert_mass": float(rng.uniform(650.0, 900.0))}
        point["launch"] = {**data["launch"], "envelope_temperature": float(rng.uniform(368.15, 393.15))}
        point["simulation"] = {**data.get("simulation", {}), **simulation}
        scenarios.append(scenario_from_dict(point, source=source))
    return scenarios


def test_cubic_resample_reproduces_cubics_and_keeps_the_reported_samples():
    t = np.linspace(0.0, 3.0, 13)  # 12 intervals
    coarse = np.column_stack([2.0 - t + 0.5 * t**2 - 0.3 * t**3, np.sin(t)])
    fine = cubic_resample(coarse, 5)
    tf = np.linspace(0.0, 3.0, 61)
    np.testing.assert_allclose(fine[:, 0], 2.0 - tf + 0.5 * tf**2 - 0.3 * tf**3, rtol=0, atol=1e-12)  # a cubic: exact
    np.testing.assert_array_equal(fine[::5], coarse)  # the reports themselves are kept
    # sin: error <= h^4 max|f''''| / 40 with h = 0.25 (the one-sided end stencils included)
    assert np.max(np.abs(fine[:, 1] - np.sin(tf))) <= 0.25**4 / 40 * 1.5
    with pytest.raises(ValueError, match="at least 3 intervals"):
        cubic_resample(coarse[:3], 5)


@pytest.mark.parametrize("duration", [30.0, 30.03])  # 3000 steps (a whole number of reports), 3003 (3 at the fine step)
def test_stacked_flights_match_each_launch_alone(duration):
    scenarios = launches(12, duration=f"{duration} s")
    options = model_options(scenarios[0])
    model = build_model(options)
    p = np.array([model.parameters(s) for s in scenarios])
    x0 = np.array([model.scenario_initial_state(s) for s in scenarios])
    n_steps = math.ceil(duration / 0.01 - 1e-9)
    samples, passed = stacked_flights(options, x0, p, duration / n_steps, n_steps, rtol=1e-10, atol=1e-10)
    assert passed.all()
    for j, scenario in enumerate(scenarios):
        t, alone = free_flight(options, p[j], x0[j], duration, 0.01)
        assert samples[j].shape == alone.shape
        np.testing.assert_allclose(samples[j][:, model.state_index("z")], alone[:, model.state_index("z")], rtol=0,
                                   atol=HEIGHT_AGREEMENT)
        np.testing.assert_allclose(samples[j], alone, rtol=1e-7, atol=HEIGHT_AGREEMENT)


def _answer_launches():
    """Envelope flights as the optimisation plans them (until the line is passed) at their shooting answers
    (flights that touch a requirement), and at random release temperatures."""
    from launchopt.studies import shooting

    scenarios = launches(16, seed=5)
    flights = [shooting._prepare(s).flight.scenario for s in scenarios]
    results = shooting.solve(scenarios[:8])
    answered = [dataclasses.replace(f, launch=dataclasses.replace(f.launch, envelope_temperature=r.launch_temperature))
                for f, r in zip(flights[:8], results) if r.success]
    assert len(answered) >= 4
    return answered + flights[8:]


def test_verify_launches_gives_verify_launchs_verdicts():
    scenarios = _answer_launches()
    # a launch that does not lift (ambient air): it sinks through the ground, verified alone
    scenarios.append(dataclasses.replace(scenarios[0], launch=dataclasses.replace(scenarios[0].launch, envelope_temperature=300.0)))
    clearances = [s.clearance for s in scenarios]
    limits = [s.thermal.never_exceed_temperature for s in scenarios]
    together = verify_launches(scenarios, clearances, limits)
    assert any(v.clears for v in together) and not all(v.clears for v in together)
    for scenario, clearance, limit, batch in zip(scenarios, clearances, limits, together):
        alone = verify_launch(scenario, clearance, limit)
        assert batch.clears == alone.clears
        assert batch.continued_from == alone.continued_from
        assert [c.name for c in batch.checks] == [c.name for c in alone.checks]
        for b, a in zip(batch.checks, alone.checks):
            assert b.passed == a.passed
            if a.achieved is None or not math.isfinite(a.achieved):
                assert b.achieved == a.achieved
            else:
                assert b.achieved == pytest.approx(a.achieved, abs=HEIGHT_AGREEMENT)
        np.testing.assert_allclose(batch.z, alone.z, rtol=0, atol=HEIGHT_AGREEMENT)
        assert batch.trajectory.t[-1] == alone.trajectory.t[-1]
        assert batch.trajectory.status is alone.trajectory.status
        assert batch.trajectory.message == alone.trajectory.message


def test_verify_launches_outputs_are_the_simulations():
    """The derived outputs, computed when first read, are simulate's at the same samples."""
    scenario = _answer_launches()[0]
    batch = verify_launches([scenario], [scenario.clearance], [scenario.thermal.never_exceed_temperature])[0]
    alone = verify_launch(scenario, scenario.clearance, scenario.thermal.never_exceed_temperature)
    assert batch.clears and batch.trajectory is not alone.trajectory
    np.testing.assert_allclose(batch.trajectory.outputs, alone.trajectory.outputs, rtol=1e-7, atol=1e-6)
    assert not batch.trajectory.outputs.flags.writeable
    assert batch.trajectory.summary()["max_height_m"] == pytest.approx(alone.trajectory.summary()["max_height_m"], abs=HEIGHT_AGREEMENT)
    copy = pickle.loads(pickle.dumps(batch.trajectory))  # a lazy trajectory still travels between processes
    np.testing.assert_array_equal(copy.outputs, batch.trajectory.outputs)


def test_verify_launches_with_burns_or_other_models_verifies_them_alone():
    """A launch with a burn schedule, and launches of two models in one call: input order kept."""
    base = launches(2, seed=8)
    data = read_yaml(PROBLEMS / "powerline_min_fuel.yaml")
    data["burners"] = {**data["burners"], "schedule": [{"start": "0 s", "end": "4 s", "burners": 1}]}
    data["optimize"] = {k: v for k, v in data["optimize"].items() if k != "burners_allowed"}
    burning = scenario_from_dict(data, source="burning")
    scenarios = [base[0], burning, base[1]]
    clearances = [s.clearance for s in scenarios]
    limits = [393.15] * 3
    together = verify_launches(scenarios, clearances, limits)
    for scenario, clearance, batch in zip(scenarios, clearances, together):
        alone = verify_launch(scenario, clearance, 393.15)
        assert batch.clears == alone.clears and batch.message.split("(")[0][:40] == alone.message.split("(")[0][:40]
    with pytest.raises(ValueError, match="one clearance"):
        verify_launches(scenarios, clearances[:2], limits)


# --- a property: any wind, obstacle, horizon and release ------------------------------------------

from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402
from strategies import obstacles  # noqa: E402


@st.composite
def flights_to_verify(draw):
    """Random launches as the optimisation flies them: profiles, gusts, turbulence, obstacles, horizons, releases."""
    from launchopt.studies import shooting

    data = read_yaml(PROBLEMS / "powerline_min_temperature.yaml")
    speed = draw(st.floats(3.0, 8.5))
    profile = draw(st.sampled_from(["uniform", "power_law", "linear", "table"]))
    data["wind"] = {"speed": speed, "profile": profile}
    if profile == "power_law":
        data["wind"]["exponent"] = draw(st.floats(0.05, 0.3))
    elif profile == "linear":
        data["wind"]["gradient"] = draw(st.floats(0.0, 0.02))  # at most ~50 m/s at the 2-km ceiling
    elif profile == "table":
        data["wind"] = {"profile": "table", "heights": [0.0, 10.0, 40.0], "speeds": [speed, speed + draw(st.floats(0.0, 3.0)), speed + 3.0]}
    if draw(st.booleans()):
        data["wind"]["gusts"] = [{"start": draw(st.floats(0.0, 10.0)), "duration": draw(st.floats(2.0, 15.0)),
                                  "amplitude": draw(st.floats(-2.0, 2.0))}]
    if draw(st.booleans()):
        data["wind"]["turbulence"] = {"intensity": draw(st.floats(0.1, 1.0)), "length_scale": 100.0, "seed": draw(st.integers(0, 9))}
    data["balloon"]["inert_mass"] = draw(st.floats(680.0, 860.0))
    data["obstacles"] = draw(obstacles())
    data["optimize"]["horizon"] = draw(st.sampled_from(["auto", 60.0, 45.03]))
    data["optimize"]["tail"] = draw(st.sampled_from([0.0, 3.0]))
    if draw(st.booleans()):
        data["thermal"] = {"model": "open_envelope", "heat_loss_coefficient": draw(st.floats(0.0, 8.0))}
    data["launch"]["height"] = draw(st.sampled_from([0.0, 0.0, 2.0]))
    data["launch"]["envelope_temperature"] = draw(st.floats(360.0, 393.0))
    return shooting._prepare(scenario_from_dict(data)).flight.scenario


@settings(max_examples=10, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
@given(st.lists(flights_to_verify(), min_size=1, max_size=3))
def test_verify_launches_agrees_with_verify_launch_on_random_flights(scenarios):
    clearances = [s.clearance for s in scenarios]
    limits = [393.15] * len(scenarios)
    for scenario, clearance, batch in zip(scenarios, clearances, verify_launches(scenarios, clearances, limits)):
        alone = verify_launch(scenario, clearance, 393.15)
        assert batch.clears == alone.clears, (batch.message, alone.message)
        assert batch.continued_from == alone.continued_from
        for b, a in zip(batch.checks, alone.checks):
            assert (b.name, b.passed) == (a.name, a.passed)
            if a.achieved is not None and math.isfinite(a.achieved):
                # two cvodes runs at rtol 1e-10 (Adams in stacks, BDF restarted every 6 s alone): their global
                # errors over a minute reach ~3e-8 relative (2.1e-6 m at 65 m measured), hence rel 1e-7
                assert b.achieved == pytest.approx(a.achieved, rel=1e-7, abs=HEIGHT_AGREEMENT)
        assert len(batch.t) == len(alone.t)


@pytest.mark.parametrize("duration", ["auto", "30.03 s"])  # flights cut where they pass the line; a fixed horizon's last 3 steps
def test_lazy_states_are_the_eager_ones_bit_for_bit(duration):
    """States resampled when first read (stacked_samples with some columns) are those of resampling every
    state at once, and the cubic of the launch's own reports (cubic_resample): the same numbers exactly."""
    from launchopt.integrate.stacked import stacked_samples

    scenarios = launches(7, seed=11, duration=duration)
    options = model_options(scenarios[0])
    model = build_model(options)
    p = np.array([model.parameters(s) for s in scenarios])
    x0 = np.array([model.scenario_initial_state(s) for s in scenarios])
    settings = scenarios[0].simulation
    n_steps = math.ceil(settings.duration / 0.01 - 1e-9)
    until = (np.array([s.end_distance for s in scenarios]), settings.tail) if settings.auto else None
    names = model.state_names
    read = tuple(names.index(n) for n in ("x", "z", "vz", "Tg"))
    common = dict(rtol=1e-10, atol=1e-10, until=until, ix=names.index("x"))
    eager, passed = stacked_samples(options, x0, p, settings.duration / n_steps, n_steps, **common)
    lazy, lazy_passed = stacked_samples(options, x0, p, settings.duration / n_steps, n_steps, columns=read, **common)
    np.testing.assert_array_equal(passed, lazy_passed)
    assert not lazy[0].stack.done.all()  # some states not resampled yet
    fuel = names.index("fuel_mass")
    for e, z in zip(eager, lazy):
        assert z.count == e.count and z.finite() and e.finite()
        np.testing.assert_array_equal(z.column(fuel), e.states()[:, fuel])  # one lazy state, read alone
    for j, (e, z) in enumerate(zip(eager, lazy)):
        states = z.states()
        assert not states.flags.writeable
        np.testing.assert_array_equal(states, e.states())
        reports = e.stack.coarse[j]  # the launch's own reports, resampled whole
        own = cubic_resample(reports, 5)[: min(z.count, e.stack.reported)]
        np.testing.assert_array_equal(states[: len(own)], own)
        np.testing.assert_array_equal(pickle.loads(pickle.dumps(z)), states)  # pickled as its samples alone


def test_verify_launches_trajectory_states_read_lazily():
    """A verdict's trajectory reads one state without resampling the others; its states are then the eager ones."""
    from launchopt.integrate.stacked import stacked_flights as eager_flights

    scenario = _answer_launches()[0]
    batch = verify_launches([scenario], [scenario.clearance], [scenario.thermal.never_exceed_temperature])[0]
    trajectory = batch.trajectory
    pending = trajectory.__dict__["_states"]
    assert callable(pending) and not pending.stack.done.all()
    np.testing.assert_array_equal(trajectory.z, batch.z)
    assert not pending.stack.done[trajectory.state_names.index("u")]  # reading z resampled nothing else
    options = model_options(scenario)
    model = build_model(options)
    n_steps = math.ceil(scenario.simulation.duration / 0.01 - 1e-9)
    samples, _ = eager_flights(options, model.scenario_initial_state(scenario)[None], model.parameters(scenario)[None],
                               scenario.simulation.duration / n_steps, n_steps, rtol=1e-10, atol=1e-10,
                               until=(np.array([scenario.end_distance]), scenario.simulation.tail), ix=model.state_index("x"))
    np.testing.assert_array_equal(trajectory.states, samples[0])
    copy = pickle.loads(pickle.dumps(trajectory))
    np.testing.assert_array_equal(copy.states, trajectory.states)
    np.testing.assert_array_equal(copy.outputs, trajectory.outputs)


def test_finiteness_judged_per_stack_is_that_of_the_samples():
    """_finite judges the states not resampled by their reports; against the samples themselves, resampled."""
    from launchopt.integrate.stacked import LaunchSamples, _finite, _Stack

    rng = np.random.default_rng(4)
    for case in range(40):
        coarse = rng.normal(size=(3, 21, 3))  # 3 launches, 20 intervals of 5 samples, 3 states (only 0 resampled now)
        j, i, k = rng.integers(3), rng.integers(3), rng.integers(21)
        coarse[j, k, i] = [np.inf, np.nan, 1e308][case % 3]  # 1e308: its cubics may overflow
        with np.errstate(all="ignore"):  # the samples of inf and nan reports
            stack = _Stack(coarse, 5, 20, None, (0,))
        reported = np.full(3, 101)
        kept = rng.integers(2, 102, size=3)
        judged = _finite(stack, kept, reported)
        for row in range(3):
            flight = LaunchSamples(stack, row, int(kept[row]), judged[row])
            with np.errstate(all="ignore"):
                truth = bool(np.all(np.isfinite(cubic_resample(coarse[row], 5)[: kept[row]])))
                assert flight.finite() == truth, (case, row, judged[row])
