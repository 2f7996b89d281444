"""Physical bounds at load time over the heights the flight can reach (issue 18), names, study outputs.

The reproducers of issue 18 that must be refused are files of tests/bad_inputs/ (run by
tests/test_bad_inputs.py through the API and the CLI); here: the bounds' own arithmetic
against the model (the accelerations are the model's Eqs. 1-4, the wind its own
expression), the claims they rest on (the profiles are monotone, so five samples find the
extremes; the slip bound holds over simulated flights), their edges, and the reproducers
whose right outcome is exit 0 (an escaped name) or an error outside a scenario file
(a study's outputs).
"""

from __future__ import annotations

import copy
import dataclasses
import math
import time
from pathlib import Path

import numpy as np
import pytest

import launchopt
from launchopt import ScenarioError
from launchopt.cli import main
from launchopt.errors import ParameterError, printable
from launchopt.model import OUTPUT_NAMES, STATE_NAMES, ModelOptions, build_model
from launchopt.params import (
    DIAMETER_TO_SPHERE,
    MAX_ACCELERATION_G,
    MAX_INERT_MASS_PER_VOLUME,
    MAX_NAME_LENGTH,
    MAX_WIND_SPEED,
    MIN_FABRIC_AREAL_MASS,
    Balloon,
    Distortion,
    Wind,
    WindProfile,
    acceleration_at_slip,
    sphere_diameter,
)
from launchopt.scenario import read_yaml, scenario_from_dict
from launchopt.studies.spec import SUMMARY_FIELDS, study_from_dict
from launchopt.wind import speed_range, speed_samples

ROOT = Path(__file__).resolve().parents[1]
PROBLEMS = ROOT / "problems"


def _with(scenario, **sections):
    """The scenario with sections replaced, each given as a dict of its changed fields."""
    return dataclasses.replace(scenario, **{name: dataclasses.replace(getattr(scenario, name), **fields) for name, fields in sections.items()})


# -- the wind over the reachable heights --------------------------------------------------
WINDS = [
    Wind(speed=5.0),
    Wind(speed=3.0, profile=WindProfile.LINEAR, gradient=0.2, height_offset=2.0),
    Wind(speed=3.0, profile=WindProfile.LINEAR, gradient=-0.01, height_offset=20.0),
    Wind(speed=5.0, profile=WindProfile.POWER_LAW, reference_height=10.0, exponent=1 / 7, min_height=1.0, height_offset=12.0),
    Wind(speed=6.0, profile=WindProfile.SHELTER, shelter_height=8.0, sheltered_speed=0.5, transition_width=0.5, height_offset=3.0),
]
WIND_IDS = ["uniform", "linear_offset", "linear_negative", "power_law_offset", "shelter_offset"]


@pytest.mark.parametrize("wind", WINDS, ids=WIND_IDS)
def test_wind_samples_are_the_models_wind(case_u, wind):
    # The bound reads the profile's own expression: equal to the model's wind_speed output
    # (the same CasADi expression, here through the built Function) to rounding.
    model = build_model(ModelOptions(wind_profile=wind.profile))
    scenario = _with(case_u, simulation={"max_height": 150.0})
    scenario = dataclasses.replace(scenario, wind=wind)
    p = model.parameters(scenario)
    for height, speed in speed_samples(wind, 0.0, 150.0):
        assert speed == pytest.approx(model.wind_speed(height, p), rel=1e-14, abs=1e-14)


@pytest.mark.parametrize("wind", WINDS, ids=WIND_IDS)
def test_five_samples_find_the_extremes_of_every_profile(wind):
    # Every profile is monotone in height, so the ends of the range are its extremes; a dense
    # grid of 4001 heights finds nothing beyond the five samples.
    low, high = 0.0, 150.0
    (_, least), (_, greatest) = speed_range(wind, low, high)
    dense = [speed_samples(wind, h, h, samples=2)[0][1] for h in np.linspace(low, high, 4001)]
    assert least <= min(dense) + 1e-12 and greatest >= max(dense) - 1e-12


def test_power_law_reproducer_of_issue_18():
    # reference_height 0.001 m, exponent 1, launched at 5000 m: w = 5.66 (z / 0.001) m/s,
    # 2.8e7 m/s at the release and 3.96e7 at the 7000-m ceiling (was: exit 0).
    path = ROOT / "tests" / "bad_inputs" / "power_law_tiny_reference_height.yaml"
    with pytest.raises(ScenarioError, match=r"got 3\.96e\+07 m/s at 7000 m") as info:
        launchopt.load_scenario(path)
    assert info.value.key_path == "wind"


def test_a_shear_is_fine_below_a_stated_ceiling(case_u):
    # 0.05 1/s from 5.66 m/s: 105.7 m/s at the default 2-km ceiling (refused), 55.7 m/s at a
    # stated 1000 m (accepted), and the ceiling is what the scenario says.
    linear = Wind(speed=case_u.wind.speed, profile=WindProfile.LINEAR, gradient=0.05)
    with pytest.raises(ParameterError, match="at most 60 m/s") as info:
        dataclasses.replace(case_u, wind=linear)
    assert info.value.field == "wind"
    bounded = dataclasses.replace(_with(case_u, simulation={"max_height": 1000.0}), wind=linear)
    assert bounded.ceiling == 1000.0
    assert bounded.wind_extremes[1] == pytest.approx((1000.0, case_u.wind.speed + 50.0))
    assert case_u.ceiling == 2000.0  # released on the ground: 2 km above it


def test_max_height_in_a_scenario_file(case_u_path, tmp_path):
    text = case_u_path.read_text().replace("  profile: uniform\n", "  profile: linear\n  gradient: 0.05 1/s\n")
    text = text.replace("  step: 0.1 s\n", "  step: 0.1 s\n  max_height: 300 m\n")
    path = tmp_path / "shear.yaml"
    path.write_text(text)
    scenario = launchopt.load_scenario(path)
    assert scenario.simulation.max_height == 300.0 and scenario.ceiling == 300.0
    assert scenario.wind_extremes[1][1] == pytest.approx(5.6589 + 15.0, rel=1e-4)


def test_the_wind_bound_is_that_of_the_wind_field():
    assert MAX_WIND_SPEED == 60.0
    with pytest.raises(ParameterError, match=r"\[0, 60\]"):
        Wind(speed=60.1)


# -- the slip bound -----------------------------------------------------------------------
@pytest.mark.parametrize("name", ["daidzic_case_d", "sheltered_field_burn", "powerline_min_fuel"])
def test_largest_slip_bounds_the_simulated_slip(name):
    # |u| never exceeds the span of the reachable winds, 0 and the release ground speed
    # (drag pulls v_x toward the wind, friction toward 0); 1e-9 m/s for cvodes' tolerance.
    scenario = launchopt.load_scenario(PROBLEMS / f"{name}.yaml")
    run = launchopt.simulate(scenario)
    assert np.max(np.abs(run.u)) <= scenario.largest_slip + 1e-9
    assert np.max(run.z) <= scenario.ceiling


def test_largest_slip_counts_a_ground_speed_against_the_wind(case_u):
    against = _with(case_u, launch={"ground_speed": -3.0})
    assert against.largest_slip == pytest.approx(case_u.wind.speed + 3.0)
    behind = _with(case_u, launch={"ground_speed": 2.0})  # between 0 and the wind: slips at most the wind
    assert behind.largest_slip == pytest.approx(case_u.wind.speed)


def test_volume_loss_is_bounded_at_the_wind_aloft(case_u):
    # 0.05 s/m of volume loss: 28 % at the 5.66-m/s ground wind, but the 0.02 1/s shear makes
    # 11.66 m/s at the 300-m ceiling, 58 %: refused (the old check read the ground wind only).
    sheared = dataclasses.replace(_with(case_u, simulation={"max_height": 300.0}),
                                  wind=Wind(speed=case_u.wind.speed, profile=WindProfile.LINEAR, gradient=0.02))
    with pytest.raises(ParameterError, match="volume loss below 50 % at the largest slip speed 11.66"):
        dataclasses.replace(sheared, distortion=Distortion(volume_loss_per_slip=0.05))


# -- accelerations ------------------------------------------------------------------------
def _model_acceleration(scenario, slip: float) -> float:
    """|(accel_x, accel_z)| of the model itself at the release state with slip ``slip``, off the ground."""
    model = build_model(ModelOptions(wind_profile=scenario.wind.profile, thermal=scenario.thermal.model, ground=False))
    x = np.zeros(model.n_states)
    x[STATE_NAMES.index("u")] = slip
    x[STATE_NAMES.index("z")] = scenario.launch.height
    x[STATE_NAMES.index("vz")] = scenario.launch.vertical_speed
    x[STATE_NAMES.index("Tg")] = scenario.launch.envelope_temperature
    y = dict(zip(OUTPUT_NAMES, np.asarray(model.outputs(x, 0.0, model.parameters(scenario))).ravel()))
    return math.hypot(y["accel_x"], y["accel_z"])


@pytest.mark.parametrize("slip", [0.0, 5.66, 12.0, 30.0])
@pytest.mark.parametrize("name", ["daidzic_case_u", "daidzic_case_d"])
def test_acceleration_bound_is_the_models_acceleration(name, slip):
    # The bound's closed form is the model's Eqs. (1)-(4) with the distortion laws (case D),
    # and the release vertical speed's drag (case D climbs at 0.5 m/s): equal to 1e-12.
    scenario = launchopt.load_scenario(PROBLEMS / f"{name}.yaml")
    acceleration, _ = acceleration_at_slip(scenario.balloon, scenario.site, scenario.launch, scenario.distortion, slip)
    assert acceleration == pytest.approx(_model_acceleration(scenario, slip), rel=1e-12)


def test_case_u_in_the_strongest_wind_allowed_is_accepted(case_u):
    # 60 m/s on the AX-9: 8.0 g of drag and lift, under the 10-g bound (a certified envelope's
    # ultimate load is 1.4 x 5 = 7 g; the bound is generous so that only nonsense is refused).
    gale = dataclasses.replace(case_u, wind=Wind(speed=60.0))
    acceleration, _ = acceleration_at_slip(gale.balloon, gale.site, gale.launch, gale.distortion, 60.0)
    assert 7.5 < acceleration / gale.site.gravity < MAX_ACCELERATION_G
    launchopt.params.check_physical_bounds(gale)


def test_a_linear_gradient_read_100_m_up_is_refused(case_u):
    # Issue 18: 1 1/s with height_offset 100 m gave 148 m/s and 212 g; the wind bound refuses it
    # already at release (105.66 m/s), before the acceleration.
    wind = Wind(speed=case_u.wind.speed, profile=WindProfile.LINEAR, gradient=1.0, height_offset=100.0)
    with pytest.raises(ParameterError, match="got 106 m/s at"):
        dataclasses.replace(_with(case_u, simulation={"max_height": 0.001}), wind=wind)


# -- the envelope's proportions -------------------------------------------------------------
def _balloon(volume: float, diameter: float, mass: float) -> Balloon:
    return Balloon(envelope_volume=volume, inert_mass=mass, envelope_diameter=diameter, lift_coefficient=0.25,
                   drag_coefficient_lateral=0.7, drag_coefficient_vertical=0.5, virtual_mass_coefficient=0.25)


def test_natural_shape_envelopes_fit_the_diameter_bound():
    # Case U: 18 m for 3000 m^3, 1.005 times the 17.9-m sphere; a natural shape, V = 0.5-0.8 D^3,
    # is 0.87-1.02 times it, well inside [0.5, 2].
    assert 18.0 / sphere_diameter(3000.0) == pytest.approx(1.005, abs=1e-3)
    for ratio in (0.5, 0.8):
        diameter = (3000.0 / ratio) ** (1 / 3)
        assert 0.86 < diameter / sphere_diameter(3000.0) < 1.02
        _balloon(3000.0, diameter, 800.0)


@pytest.mark.parametrize("factor, accepted", [(0.5, True), (0.499, False), (2.0, True), (2.001, False)])
def test_diameter_bound_edges(factor, accepted):
    diameter = factor * sphere_diameter(3000.0)
    if accepted:
        _balloon(3000.0, diameter, 800.0)
    else:
        with pytest.raises(ParameterError) as info:
            _balloon(3000.0, diameter, 800.0)
        assert info.value.field == "envelope_diameter"
    assert DIAMETER_TO_SPHERE == (0.5, 2.0)


def test_mass_bounds_edges():
    # 5 g/m^2 over the 1006-m^2 sphere of 3000 m^3: 5.03 kg; 2 kg/m^3: 6000 kg.
    fabric = MIN_FABRIC_AREAL_MASS * math.pi * sphere_diameter(3000.0) ** 2
    assert fabric == pytest.approx(5.03, abs=0.01)
    _balloon(3000.0, 18.0, fabric * 1.0001)
    _balloon(3000.0, 18.0, MAX_INERT_MASS_PER_VOLUME * 3000.0)
    for mass in (fabric * 0.999, 6000.1):
        with pytest.raises(ParameterError) as info:
            _balloon(3000.0, 18.0, mass)
        assert info.value.field == "inert_mass"


# -- names: capped, control characters escaped -----------------------------------------------
def test_a_100_kb_name_is_refused_at_once(case_u_path, tmp_path, capsys):
    # Issue 18: a 100-KB name made simulate with plots take 62 s. Now: exit 2, one line, no plots.
    text = case_u_path.read_text().replace("name: Daidzic AX-9, 11 kn, undistorted envelope", "name: " + "x" * 100_000)
    path = tmp_path / "long_name.yaml"
    path.write_text(text)
    start = time.perf_counter()
    assert main(["simulate", str(path), "--out", str(tmp_path / "out")]) == 2
    assert time.perf_counter() - start < 5.0
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "name: expected a text of at most 200 characters" in err[0] and len(err[0]) < 400


def test_ansi_escapes_in_a_name_are_shown_escaped(case_u_path, tmp_path, capsys):
    # YAML's "\e" puts a raw ESC in the name (the file itself holds none): it loads (exit 0)
    # and every place that shows the name shows the escape as text, not a colour.
    text = case_u_path.read_text().replace("name: Daidzic AX-9, 11 kn, undistorted envelope", 'name: "\\e[31mred\\e[0m \\u202eevil\\tname"')
    path = tmp_path / "ansi.yaml"
    path.write_text(text)
    scenario = launchopt.load_scenario(path)
    assert scenario.name == "\\x1b[31mred\\x1b[0m \\u202eevil\\tname"
    assert main(["simulate", str(path), "--out", str(tmp_path / "out"), "--no-plots"]) == 0
    printed = capsys.readouterr().out
    assert "\\x1b[31mred" in printed and "\x1b" not in printed and "\u202e" not in printed


def test_names_from_python_are_escaped_and_capped(case_u):
    renamed = dataclasses.replace(case_u, name="a\x1bb\nc")
    assert renamed.name == "a\\x1bb\\nc"
    assert dataclasses.replace(renamed, name=renamed.name).name == renamed.name  # idempotent
    with pytest.raises(ParameterError, match="at most 200 characters"):
        dataclasses.replace(case_u, name="x" * (MAX_NAME_LENGTH + 1))
    with pytest.raises(ParameterError, match="at most 200 characters"):  # the escapes count
        dataclasses.replace(case_u, name="\x1b" * 60)
    assert printable("ü ñ 日本 ok") == "ü ñ 日本 ok"


def test_a_long_file_name_is_a_truncated_default_name(case_u_path, tmp_path):
    text = "\n".join(line for line in case_u_path.read_text().splitlines() if not line.startswith("name:"))
    path = tmp_path / ("n" * 240 + ".yaml")
    path.write_text(text)
    name = launchopt.load_scenario(path).name
    assert len(name) == MAX_NAME_LENGTH and name.endswith("…")


def test_scenario_errors_are_one_line_whatever_they_quote():
    error = ScenarioError("got 'a\nb'\x1b[2J", "dir\n/file.yaml", "wind.\x07speed")
    assert "\n" not in str(error) and "\x1b" not in str(error) and "\x07" not in str(error)


# -- study outputs --------------------------------------------------------------------------
@pytest.fixture(scope="module")
def study_base():
    data = read_yaml(PROBLEMS / "study_wind_sweep.yaml")
    return {k: v for k, v in data.items() if k != "study"}


def _study(base, block):
    return study_from_dict({**copy.deepcopy(base), "study": block}, source="study.yaml")


def test_a_typo_in_study_outputs_is_refused_with_a_suggestion(study_base):
    # Issue 18: a typo in study.outputs exited 0 (the figure was silently skipped).
    with pytest.raises(ScenarioError, match="unknown output 'max_heigth_m' of task 'simulate'; did you mean 'max_height_m'") as info:
        _study(study_base, {"grid": {"wind.speed": [1.0, 2.0]}, "outputs": ["max_height_m", "max_heigth_m"]})
    assert info.value.key_path == "study.outputs[1]" and "\n" not in str(info.value)


def test_a_text_output_is_refused(study_base):
    with pytest.raises(ScenarioError, match="'status' is not a number"):
        _study(study_base, {"grid": {"wind.speed": [1.0, 2.0]}, "outputs": "status"})


def test_outputs_may_name_numbers_and_varied_keys(study_base):
    study = _study(study_base, {"grid": {"wind.speed": [1.0, 2.0]}, "outputs": ["final_height_m", "wind.speed"]})
    assert study.outputs == ("final_height_m", "wind.speed")
    assert _study(study_base, {"task": "min_launch_temperature", "grid": {"wind.speed": [1.0]}}).outputs == ("min_launch_temperature_K",)


def test_the_study_command_exits_2_on_a_misspelt_output(tmp_path, capsys):
    text = (PROBLEMS / "study_wind_sweep.yaml").read_text()
    assert "outputs: [max_height_m, final_height_m]" in text
    path = tmp_path / "typo.yaml"
    path.write_text(text.replace("outputs: [max_height_m, final_height_m]", "outputs: [max_height_m, final_hieght_m]"))
    assert main(["study", str(path), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "did you mean 'final_height_m'" in err[0]
    assert not (tmp_path / "out").exists()


def _flat_fields(task: str, scenario) -> dict:
    from launchopt.studies.results import flatten
    from launchopt.studies.tasks import TASKS, load_task

    return flatten(load_task(TASKS[task].target)(scenario, {})["summary"])


@pytest.mark.parametrize(
    "task, name",
    [("simulate", "daidzic_case_u"), ("simulate", "daidzic_case_d"), ("simulate", "powerline_min_temperature"),
     ("min_launch_temperature", "powerline_min_temperature"), ("min_fuel", "powerline_min_fuel")],
)
def test_summary_fields_are_the_tasks_own(task, name):
    # The outputs a study may name are the task's flat summary fields: every field a task
    # writes is listed, as a number when it is one (a new summary field must be added there).
    numbers, others = SUMMARY_FIELDS[task]
    for field, value in _flat_fields(task, launchopt.load_scenario(PROBLEMS / f"{name}.yaml")).items():
        assert field in numbers or field in others, field
        is_number = isinstance(value, (int, float)) and not isinstance(value, bool)
        assert (field in numbers) == is_number, (field, value)


def test_a_point_of_a_study_is_bounded_like_a_file(study_base):
    # Every study point is read by scenario_from_dict, so the bounds apply to each: a point
    # with a 0.5-cm diameter is a failed row, not a flight.
    data = copy.deepcopy(study_base)
    data["balloon"]["envelope_diameter"] = 0.005
    with pytest.raises(ScenarioError, match="envelope_diameter"):
        scenario_from_dict(data, source="point")


def test_simulate_many_points_that_change_the_wind_are_bounded(case_u):
    # Scenario's own checks run on every point that changes the wind: a gradient of 1 1/s under a
    # 100-m ceiling is 106 m/s up there, an invalid point beside a valid one.
    base = dataclasses.replace(_with(case_u, simulation={"max_height": 100.0, "duration": 5.0}),
                               wind=Wind(speed=case_u.wind.speed, profile=WindProfile.LINEAR, gradient=0.01))
    columns = launchopt.simulate_many(base, {"wind.gradient": [0.02, 1.0]}, jit=False)
    assert list(columns["success"]) == [True, False]
    assert columns["status"][1] == "invalid_scenario" and columns["message"][1].startswith("wind: expected a wind of at most 60 m/s")
