"""The JSON Schema of scenario files (`launchopt schema`, launchopt/json_schema.py) against the reader.

Every problems/ file validates against it; a misspelt key, a missing required key, a key of
another wind profile, a wrong choice do not, as the reader refuses them (tests/bad_inputs
files that the reader refuses for their keys, too). The schema is derived from the same
declarations as the reader (the registry), so their ranges agree at every declared end: a
number at a closed end is valid, just past it (or at an open end) is not, for both.
"""

from __future__ import annotations

import copy
import json
import math
from pathlib import Path

import jsonschema
import pytest
import yaml

import launchopt
from launchopt import ScenarioError
from launchopt.cli import main
from launchopt.json_schema import json_schema
from launchopt.schema import SCHEMA, Key
from launchopt.scenario import read_yaml, scenario_from_dict

ROOT = Path(__file__).resolve().parents[1]
PROBLEMS = sorted((ROOT / "problems").glob("*.yaml"))
BAD_INPUTS = sorted((ROOT / "tests" / "bad_inputs").glob("*.yaml"))
CASE_U = ROOT / "problems" / "daidzic_case_u.yaml"


@pytest.fixture(scope="module")
def validator():
    schema = json_schema()
    jsonschema.Draft202012Validator.check_schema(schema)
    return jsonschema.Draft202012Validator(schema)


@pytest.fixture(scope="module")
def case_u_data():
    return yaml.safe_load(CASE_U.read_text())


def errors(validator, data) -> list[str]:
    return [f"{'.'.join(map(str, e.absolute_path))}: {e.message}" for e in validator.iter_errors(data)]


@pytest.mark.parametrize("path", PROBLEMS, ids=[p.stem for p in PROBLEMS])
def test_every_problem_file_validates(validator, path):
    assert errors(validator, yaml.safe_load(path.read_text())) == []


def test_it_is_draft_2020_12_and_closed_everywhere():
    schema = json_schema()
    assert schema["$schema"] == "https://json-schema.org/draft/2020-12/schema"
    assert schema["required"] == ["balloon", "site", "wind", "launch"]

    def objects(node):
        if isinstance(node, dict):
            if node.get("type") == "object" and "properties" in node:
                yield node
            for value in node.values():
                yield from objects(value)
        elif isinstance(node, list):
            for value in node:
                yield from objects(value)

    closed = list(objects(schema))
    assert len(closed) > 20 and all(node.get("additionalProperties") is False for node in closed)


def _edited(data, path, value):
    out = copy.deepcopy(data)
    *parents, last = path
    node = out
    for part in parents:
        node = node[part]
    if value is _DELETE:
        del node[last]
    else:
        node[last] = value
    return out


_DELETE = object()

REFUSED = {
    "misspelt section": (("balon",), {"envelope_volume": 1.0}),
    "misspelt key": (("balloon", "lift_coeficient"), 0.25),
    "misspelt wind key": (("wind", "sped"), 5.0),
    "another profile's key": (("wind", "gradient"), 0.01),
    "missing required key": (("balloon", "inert_mass"), _DELETE),
    "missing required section": (("launch",), _DELETE),
    "unknown choice": (("simulation", "method"), "rk45"),
    "unknown profile": (("wind", "profile"), "gusty"),
    "pressure and altitude": (("site", "pressure_altitude"), "540 m"),
    "number out of range": (("balloon", "lift_coefficient"), 7.0),
    "quantity without a number": (("wind", "speed"), "fast"),
    "hexadecimal quantity": (("balloon", "inert_mass"), "0x320 kg"),
    "max_duration without auto": (("simulation", "max_duration"), "600 s"),
    "misspelt obstacle key": (("obstacles",), [{"name": "line", "distance": "150 m", "hieght": "15 m"}]),
    "misspelt burn key": (("burners",), {"count": 1, "schedule": [{"start": "1 s", "ned": "2 s"}]}),
    "schedule without count": (("burners",), {"schedule": [{"start": "1 s", "end": "2 s"}]}),
    "misspelt optimize key": (("optimize",), {"taks": "min_fuel"}),
    "misspelt study key": (("study",), {"grid": {"wind.speed": [1.0]}, "output": ["max_height_m"]}),
    "misspelt grid key": (("study",), {"grid": {"wind.sped": [1.0]}}),
    "grid and monte carlo": (("study",), {"grid": {"wind.speed": [1.0]}, "monte_carlo": {"samples": 2, "seed": 1, "distributions": {"wind.speed": {"uniform": [1, 2]}}}}),
    "monte carlo without seed": (("study",), {"monte_carlo": {"samples": 2, "distributions": {"wind.speed": {"uniform": [1, 2]}}}}),
    "misspelt distribution": (("study",), {"monte_carlo": {"samples": 2, "seed": 1, "distributions": {"wind.speed": {"uniforn": [1, 2]}}}}),
    "option of another task": (("study",), {"task": "min_fuel", "options": {"method": "rk4"}, "grid": {"wind.speed": [1.0]}}),
}


@pytest.mark.parametrize("path, value", REFUSED.values(), ids=list(REFUSED))
def test_refused_by_the_schema_and_by_the_reader(validator, case_u_data, path, value):
    data = _edited(case_u_data, path, value)
    assert errors(validator, data), "the schema takes it"
    if path[0] != "study":  # the study block is read by load_study; the scenario reader refuses an unknown top-level key
        with pytest.raises(ScenarioError):
            scenario_from_dict(data, source="edited.yaml")


ACCEPTED = {
    "words": (("simulation",), {"duration": "auto", "max_duration": "300 s", "tail": "5 s"}),
    "dimensionless as text": (("balloon", "lift_coefficient"), "0.25"),
    "unit without a space": (("wind", "speed"), "11kn"),
    "a choice in capitals": (("simulation", "method"), "RK4"),
    "auto in capitals": (("simulation",), {"duration": "Auto", "max_duration": "300 s"}),
    "a shelter's keys": (("wind",), {"profile": "shelter", "speed": "12 kn", "shelter_height": "8 m", "sheltered_speed": "1 kn"}),
    "altitude instead of pressure": (("site",), {"pressure_altitude": "540 m"}),
    "a study's options": (("study",), {"task": "simulate", "options": {"method": "rk4", "step": "0.05 s"},
                                       "grid": {"wind.profile": ["uniform", "linear"], "burners.count": [0, 1]}}),
}


@pytest.mark.parametrize("path, value", ACCEPTED.values(), ids=list(ACCEPTED))
def test_accepted_by_the_schema(validator, case_u_data, path, value):
    assert errors(validator, _edited(case_u_data, path, value)) == []


# The reader's words for a problem with the keys themselves (not their values): the schema sees those.
KEY_WORDS = ("unknown key", "did you mean", "missing required", "only used by", "expected one of", "exactly one of", "got neither")


def _about_keys(path: Path) -> bool:
    expect = path.read_bytes().split(b"\n")[2].decode("ascii")
    return any(words in expect for words in KEY_WORDS)


ABOUT_KEYS = [path for path in BAD_INPUTS if _about_keys(path)]


def test_the_corpus_has_files_about_keys():
    assert len(ABOUT_KEYS) >= 8


@pytest.mark.parametrize("path", ABOUT_KEYS, ids=[p.stem for p in ABOUT_KEYS])
def test_bad_inputs_about_keys_are_refused_by_the_schema(validator, path):
    assert errors(validator, read_yaml(path)), path.read_text().splitlines()[2]


def _declared_keys():
    for section, keys in SCHEMA.items():
        if isinstance(keys, dict):
            for name, key in keys.items():
                if key.spec is not None and key.unit is not None and not key.integer and (math.isfinite(key.spec.low) or math.isfinite(key.spec.high)):
                    yield section, name, key


DECLARED = list(_declared_keys())


@pytest.mark.parametrize("section, name, key", DECLARED, ids=[f"{s}.{n}" for s, n, _ in DECLARED])
def test_schema_ranges_are_the_readers(section, name, key: Key):
    spec, full = key.spec, json_schema()
    one = jsonschema.Draft202012Validator({"$defs": full["$defs"], **full["properties"][section]["properties"][name]})
    for end, is_open, outward in ((spec.low, spec.low_open, -1.0), (spec.high, spec.high_open, 1.0)):
        if not math.isfinite(end):
            continue
        beyond = end + outward * max(1.0, abs(end)) * 1e-3
        assert not one.is_valid(beyond)
        assert one.is_valid(end) is (not is_open)
        assert spec.contains(end) is (not is_open) and not spec.contains(beyond)


def test_launchopt_schema_prints_it(capsys):
    assert main(["schema"]) == 0
    printed = json.loads(capsys.readouterr().out)
    assert printed == json.loads(json.dumps(json_schema()))


def test_every_scenario_key_is_in_the_schema():
    properties = json_schema()["properties"]
    for section, keys in SCHEMA.items():
        assert section in properties
        if isinstance(keys, dict):
            assert set(properties[section]["properties"]) == set(keys), section
    # the wind's keys come from its profiles: each profile's own keys, the speed, the offset and the profile
    from launchopt.wind import PROFILES

    wind = set(properties["wind"]["properties"])
    assert {"speed", "profile", "height_offset"} <= wind
    for cls in PROFILES.values():
        assert {f for f in cls.__dataclass_fields__} <= wind


def test_the_scenario_loader_still_reads_case_u(case_u_data):
    assert scenario_from_dict(case_u_data).wind.speed == pytest.approx(launchopt.load_scenario(CASE_U).wind.speed)
