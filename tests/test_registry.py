"""The parameter registry (launchopt/registry.py): each fact declared once, the rest derived.

The model's parameter vector, the estimable set, the wind's fields and the file keys are
compared with the tables they replaced (written out here, so a change to a declaration that
moves them is seen), and a new wind profile is shown to be one file: a copy of the package
with one module added has the profile everywhere (choices, file keys, model, JSON Schema).
"""

from __future__ import annotations

import dataclasses
import shutil
import subprocess
import sys
import textwrap
import typing
from pathlib import Path

import pytest

import launchopt
from launchopt import registry
from launchopt.errors import ParameterError
from launchopt.fit.parameters import DEFAULT_FREE, ESTIMABLE
from launchopt.model import BASE_PARAMETER_NAMES, build_model, model_options
from launchopt.params import Scenario, SimulationSettings
from launchopt.registry import Fit, quantity
from launchopt.schema import SCHEMA
from launchopt.wind import PROFILES, Wind, WindProfile, parameter_names

ROOT = Path(__file__).resolve().parents[1]
CASE_U = ROOT / "problems" / "daidzic_case_u.yaml"

#: The model's parameter vector before the registry (model.BASE_PARAMETER_NAMES, written by hand): the order stays.
BASE_BEFORE = (
    "envelope_volume", "inert_mass", "envelope_diameter", "lift_coefficient", "drag_coefficient_lateral",
    "drag_coefficient_vertical", "virtual_mass_coefficient", "ambient_pressure", "ambient_temperature", "gravity",
    "gas_constant", "heat_loss_coefficient", "envelope_area", "emissivity", "specific_heat", "burner_power",
    "burner_efficiency", "fuel_heating_value", "volume_loss_per_slip", "lateral_drag_per_slip", "vertical_drag_per_slip",
    "lift_per_slip", "heat_loss_per_slip", "ground_frequency", "ground_damping_ratio", "ground_friction",
)
#: wind._PARAMETERS before the registry.
WIND_BEFORE = {
    "uniform": ("wind_speed", "wind_height_offset"),
    "linear": ("wind_speed", "wind_height_offset", "wind_gradient"),
    "power_law": ("wind_speed", "wind_height_offset", "wind_reference_height", "wind_exponent", "wind_min_height"),
    "shelter": ("wind_speed", "wind_height_offset", "wind_shelter_height", "wind_sheltered_speed", "wind_transition_width"),
}
SECTIONS = {name: cls for name, cls in typing.get_type_hints(Scenario).items() if dataclasses.is_dataclass(cls) and registry.parameters(cls)}


@pytest.fixture(scope="module")
def case_u():
    return launchopt.load_scenario(CASE_U)


def test_every_field_of_every_section_is_declared():
    undeclared = {f"{s}.{f.name}" for s, cls in SECTIONS.items() for f in dataclasses.fields(cls) if registry.parameter(f) is None}
    assert undeclared == {"simulation.auto"}  # the file's "duration: auto", checked by SimulationSettings itself
    assert set(SECTIONS) == {"balloon", "site", "wind", "launch", "simulation", "thermal", "burners", "distortion", "ground"}


def test_the_model_parameter_vector_is_unchanged(case_u):
    assert BASE_PARAMETER_NAMES == BASE_BEFORE
    for profile, names in WIND_BEFORE.items():
        assert parameter_names(WindProfile(profile)) == names
    model = build_model(model_options(case_u))
    assert model.parameter_names == BASE_BEFORE + WIND_BEFORE["uniform"]
    p = dict(zip(model.parameter_names, model.parameters(case_u)))
    assert p["burner_power"] == case_u.burners.count * case_u.burners.power  # a declared rule, not the field
    assert p["ground_damping_ratio"] == case_u.ground.damping_ratio
    assert p["wind_speed"] == case_u.wind.speed and p["lift_coefficient"] == case_u.balloon.lift_coefficient


def test_the_estimable_set_is_derived_and_its_bounds_are_valid_values():
    assert tuple(ESTIMABLE)[:3] == DEFAULT_FREE
    assert {e.name for e in ESTIMABLE.values() if e.kind == "offset"} == {"distance_offset", "altitude_offset"}
    assert ESTIMABLE["burner_efficiency"].field == "efficiency" and ESTIMABLE["initial_height"].section == "launch"
    assert (ESTIMABLE["lift_coefficient"].lower, ESTIMABLE["lift_coefficient"].upper) == (0.0, 3.0)
    assert ESTIMABLE["heat_loss_coefficient"].unit == "W/(m^2 K)"
    for e in ESTIMABLE.values():
        if e.kind == "offset":
            continue
        spec = dict(registry.parameters(SECTIONS[e.section]))[e.field]
        for bound in (e.lower, e.upper):  # an estimate at a bound is a value its field takes
            spec.check(e.field, bound)


def test_fit_bounds_outside_the_range_fail_at_the_declaration():
    with pytest.raises(ValueError, match=r"fit bounds \[0, 6\] must be finite and inside the range \[0, 5\]"):
        quantity(unit="", low=0.0, high=5.0, fit=Fit(0.0, 6.0))
    with pytest.raises(ValueError, match=r"inside the range \(0, 1\]"):
        quantity(1.0, "", 0.0, 1.0, low_open=True, fit=Fit())  # the open end is not a valid bound


def test_the_wind_is_built_from_its_profiles():
    assert [p.value for p in WindProfile] == ["uniform", "linear", "power_law", "shelter", "table"]
    assert set(PROFILES) == {p.value for p in WindProfile}
    own = [f.name for name in ("uniform", "linear", "power_law", "shelter", "table") for f in dataclasses.fields(PROFILES[name])]
    assert [f.name for f in dataclasses.fields(Wind)] == ["speed", "profile", *own, "height_offset", "gusts", "turbulence"]
    for key in own:
        assert SCHEMA["wind"][key].profiles == (next(n for n, c in PROFILES.items() if key in c.__dataclass_fields__),)
    assert Wind(speed=3.0, profile=WindProfile.LINEAR, gradient=0.1).shape.gradient == 0.1


def test_checks_come_from_the_declarations():
    with pytest.raises(ParameterError, match=r"^step: expected a value in \[0.0001, 10\] s, got 20 s$"):
        SimulationSettings(step=20.0)
    with pytest.raises(ParameterError, match=r"^method: expected one of cvodes, rk4, rk2, euler, got 'rk45'$"):
        SimulationSettings(method="rk45")
    with pytest.raises(ParameterError, match=r"^reference_height: expected a value in \(0, 1000\] m, got 0 m$"):
        Wind(speed=3.0, reference_height=0.0)


LOG_LAW = '''
"""``log_law``: the logarithmic wind profile over a roughness length (a test profile)."""

from dataclasses import dataclass

import casadi as ca

from ..registry import Fit, quantity
from .profile import Profile


@dataclass(frozen=True)
class LogLaw(Profile, name="log_law"):
    """w = speed ln(max(h, z0) / z0) / ln(reference / z0)."""

    roughness_length: float = quantity(0.03, "m", 0.0, 2.0, low_open=True, symbol="wind_roughness_length",
                                       fit=Fit(0.001, 2.0, typical=0.03), doc="log_law: roughness length z0.")
    log_reference_height: float = quantity(10.0, "m", 0.0, 1000.0, low_open=True, symbol="wind_log_reference_height",
                                           doc="log_law: height of speed.")

    def speed(self, w, h):
        z0 = self.roughness_length
        return w * ca.log(ca.fmax(h, z0) / z0) / ca.log(self.log_reference_height / z0)
'''

CHECK = '''
import json
import launchopt
from launchopt.fit.parameters import ESTIMABLE
from launchopt.json_schema import json_schema
from launchopt.model import build_model, model_options
from launchopt.params import WindProfile
from launchopt.schema import SCHEMA
from launchopt.scenario import scenario_from_dict
import yaml

data = yaml.safe_load(open(CASE_U))
data["wind"] = {"profile": "log_law", "speed": "11 kn", "roughness_length": "0.1 m", "log_reference_height": "10 m"}
data["launch"]["envelope_temperature"] = "115 degC"  # calm at the ground: static lift alone (Eq. 11: 110.66 degC)
scenario = scenario_from_dict(data)
model = build_model(model_options(scenario))
trajectory = launchopt.simulate(scenario, method="rk4")
wind = json_schema()["properties"]["wind"]
print(json.dumps({
    "choice": WindProfile.LOG_LAW.value,
    "keys": SCHEMA["wind"]["roughness_length"].profiles,
    "model": model.parameter_names[-2:],
    "estimable": "wind_roughness_length" in ESTIMABLE,
    "schema": "log_law" in wind["properties"]["profile"]["anyOf"][0]["enum"] and "roughness_length" in wind["properties"],
    "wind_at_10m": float(model.wind_speed(10.0, model.parameters(scenario))),
    "flew": trajectory.summary()["max_height_m"] > 10.0,
}))
'''


def test_a_new_wind_profile_is_one_file(tmp_path):
    package = tmp_path / "launchopt"
    shutil.copytree(ROOT / "launchopt", package, ignore=shutil.ignore_patterns("__pycache__"))
    (package / "wind" / "log_law.py").write_text(textwrap.dedent(LOG_LAW))
    script = CHECK.replace("CASE_U", repr(str(CASE_U)))
    run = subprocess.run([sys.executable, "-c", script], cwd=tmp_path, capture_output=True, text=True, timeout=300,
                         env={"PYTHONPATH": str(tmp_path), "PATH": "/usr/bin:/bin", "HOME": str(tmp_path)})
    assert run.returncode == 0, run.stderr
    import json

    result = json.loads(run.stdout.strip().splitlines()[-1])
    assert result["choice"] == "log_law" and result["keys"] == ["log_law"]
    assert result["model"] == ["wind_roughness_length", "wind_log_reference_height"]
    assert result["estimable"] and result["schema"] and result["flew"]
    assert result["wind_at_10m"] == pytest.approx(11 * 1852 / 3600, rel=1e-12)  # speed is the wind at the reference height
