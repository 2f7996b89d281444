"""Property tests (hypothesis): physical scenarios simulate to physical results; mutated ones are refused.

Bounds used below, each from the model's own physics, not from its output:
- with ``ground.after_contact: stop`` the trajectory ends at the first touchdown, so z >= 0
  (unless held on the ground at release with a burn scheduled: then it sits on the ground model);
- with the penalty ground (a damped spring of natural frequency f), a basket arriving at
  v_z sinks at most |v_z| / omega + g / omega^2 (omega = 2 pi f; undamped spring, full weight);
- the envelope never cools below ambient (losses vanish at T_g = T_a) and never heats above
  the no-loss, full-burner closed form T_0 exp(eta P R t / (p V c_p)) (tests/test_thermal.py);
- burnt fuel never decreases.
"""

from __future__ import annotations

import copy
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import launchopt
from launchopt import ScenarioError
from launchopt.scenario import scenario_from_dict

finite = dict(allow_nan=False, allow_infinity=False)


@st.composite
def physical_scenarios(draw):
    volume = draw(st.floats(1000.0, 10000.0, **finite))
    pressure = draw(st.floats(70000.0, 105000.0, **finite))
    ambient = draw(st.floats(250.0, 310.0, **finite))
    diameter = (6.0 * volume / math.pi) ** (1.0 / 3.0) * draw(st.floats(0.9, 1.15, **finite))
    duration = draw(st.sampled_from([20.0, 40.0, 60.0]))
    count = draw(st.integers(0, 2))
    burns = []
    if count:
        start = draw(st.floats(0.0, duration / 2, **finite))
        length = draw(st.floats(0.5, duration / 2 - 0.1, **finite))
        burns = [{"start": round(start, 1), "end": round(start + length, 1), "burners": draw(st.integers(1, count))}]
    return {
        "name": "property",
        "balloon": {
            "envelope_volume": volume,
            "inert_mass": draw(st.floats(0.05, 0.35, **finite)) * volume,
            "envelope_diameter": diameter,
            "lift_coefficient": draw(st.floats(0.0, 0.5, **finite)),
            "drag_coefficient_lateral": draw(st.floats(0.3, 1.2, **finite)),
            "drag_coefficient_vertical": draw(st.floats(0.2, 1.0, **finite)),
            "virtual_mass_coefficient": draw(st.floats(0.0, 0.6, **finite)),
        },
        "site": {"pressure": pressure, "temperature": ambient},
        "wind": {"profile": "uniform", "speed": draw(st.floats(0.0, 12.0, **finite))},
        "launch": {
            "envelope_temperature": ambient + draw(st.floats(10.0, 120.0, **finite)),
            "height": draw(st.sampled_from([0.0, 2.0, 10.0])),
            "vertical_speed": draw(st.floats(-1.0, 1.0, **finite)),
        },
        "thermal": {"model": "open_envelope", "heat_loss_coefficient": draw(st.floats(0.0, 10.0, **finite))},
        "burners": {"count": count, "power": 3.0e6, "schedule": burns},
        "ground": {"after_contact": draw(st.sampled_from(["stop", "continue"]))},
        "simulation": {"duration": duration, "step": 0.1},
    }


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(physical_scenarios())
def test_physical_scenarios_simulate_to_physical_results(data):
    scenario = scenario_from_dict(data)
    run = launchopt.simulate(scenario)
    assert np.all(np.isfinite(run.states)) and np.all(np.isfinite(run.outputs))
    s = scenario
    # Held on the ground at release but burning: it sits on the penalty ground until it lifts.
    held = s.launch.height == 0.0 and s.launch.vertical_speed <= 0.0 and run.output("accel_z")[0] <= 0.0
    if s.ground.after_contact.value == "stop" and not held:
        assert np.all(run.z >= -1e-9)
    else:
        omega = 2.0 * math.pi * s.ground.natural_frequency
        fastest = max([abs(c.vertical_speed) for c in run.ground_contacts] + [abs(s.launch.vertical_speed)])
        assert np.all(run.z >= -(fastest / omega + s.site.gravity / omega**2) - 1e-6)
    assert np.all(run.Tg >= s.site.temperature - 1e-6)
    heating = s.burners.efficiency * s.burners.installed_power * s.site.gas_constant / (
        s.site.pressure * s.balloon.envelope_volume * s.thermal.specific_heat
    )
    # Distortion is off here (no block), so V is constant and the closed form bounds T_g; 1e-6
    # relative allows for the integration error of cvodes at rtol 1e-9 over the horizon.
    assert np.all(run.Tg <= s.launch.envelope_temperature * np.exp(heating * run.t) * (1 + 1e-6))
    assert np.all(np.diff(run.fuel_mass) >= -1e-12)
    summary = run.summary()
    assert summary["status"] in {"completed", "ground_contact", "no_liftoff"}


VALID = {
    "balloon": {
        "envelope_volume": "3000 m^3", "inert_mass": "800 kg", "envelope_diameter": "18 m", "lift_coefficient": 0.25,
        "drag_coefficient_lateral": 0.7, "drag_coefficient_vertical": 0.5, "virtual_mass_coefficient": 0.25,
    },
    "site": {"pressure": "950 hPa", "temperature": "20 degC"},
    "wind": {"speed": "11 kn"},
    "launch": {"envelope_temperature": "108 degC"},
}
KEYS = [(section, key) for section, keys in VALID.items() for key in keys]
BAD_VALUES = [-1.0, 0.0, float("nan"), float("inf"), -float("inf"), 1e30, -1e30, "", "garbage", "12 parsecs", "1 kg*m",
              [1, 2], {"a": 1}, None, True, "nan m"]


@settings(max_examples=150, deadline=None)
@given(
    st.sampled_from(KEYS),
    st.sampled_from(BAD_VALUES),
    st.sampled_from(["set", "delete", "rename"]),
)
def test_mutated_scenarios_raise_scenario_error_and_nothing_else(target, value, how):
    data = copy.deepcopy(VALID)
    section, key = target
    if how == "set":
        data[section][key] = value
    elif how == "delete":
        del data[section][key]
    else:
        data[section][key + "_x"] = data[section].pop(key)
    try:
        scenario_from_dict(data, source="mutated.yaml")
    except ScenarioError as exc:
        assert "mutated.yaml" in str(exc) and "\n" not in str(exc)
        return
    # The only mutations a scenario may survive: a coefficient or wind of exactly 0 (still physical), and
    # dropping the ambient temperature (optional: ISA at the pressure altitude).
    zero_is_physical = "coefficient" in key or target == ("wind", "speed")  # no lift/drag/virtual mass, calm
    survivable = (how == "set" and zero_is_physical and value == 0.0 and value is not False) or (
        how == "delete" and target == ("site", "temperature")
    )
    assert survivable, (target, value, how)


def test_a_valid_base_is_valid():
    assert scenario_from_dict(copy.deepcopy(VALID)).wind.speed == pytest.approx(11 * 1852 / 3600)


def test_no_lateral_drag_or_no_wind_gives_an_infinite_half_time(case_u):
    # Eq. (8): HT = 1 / (w K_x) is infinite for K_x = 0 (C_Dx = 0) or w = 0; found by the property test.
    import dataclasses

    no_drag = dataclasses.replace(case_u, balloon=dataclasses.replace(case_u.balloon, drag_coefficient_lateral=0.0))
    summary = launchopt.simulate(no_drag).summary()
    assert summary["half_time_s"] == math.inf and summary["half_time_distance_m"] == math.inf
    from launchopt.output import json_ready

    assert json_ready(summary)["half_time_s"] is None
