"""Every printer and summary writer takes every status with any optional field null (issue 13, item 3).

Property tests (hypothesis): a real summary of each kind (simulate, optimize)
is given every status of launchopt.status.STATUSES and a random subset of its
fields (nested ones too) set to null; the console printers must return text and
the JSON writer must write a file that reads back, never raise.
"""

from __future__ import annotations

import copy
import json
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import launchopt
from launchopt.cli import format_optimization, format_summary
from launchopt.output import write_summary
from launchopt.status import STATUSES

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def summaries():
    case_u = launchopt.load_scenario(ROOT / "problems" / "daidzic_case_d.yaml")
    simulated = launchopt.simulate(case_u).summary()
    powerline = launchopt.load_scenario(ROOT / "problems" / "powerline_min_fuel.yaml")
    optimized = launchopt.optimize(powerline).summary()
    return {"simulate": simulated, "optimize": optimized}


def _paths(value, prefix=()):
    """Every key path of a nested summary (dicts and lists of dicts)."""
    if isinstance(value, dict):
        for key, item in value.items():
            yield prefix + (key,)
            yield from _paths(item, prefix + (key,))
    elif isinstance(value, list):
        for index, item in enumerate(value):
            yield from _paths(item, prefix + (index,))


def _nulled(summary: dict, chosen: list[tuple]) -> dict:
    result = copy.deepcopy(summary)
    for path in chosen:
        target = result
        try:
            for key in path[:-1]:
                target = target[key]
            target[path[-1]] = None
        except (KeyError, IndexError, TypeError):
            continue  # a parent was nulled already
    return result


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(kind=st.sampled_from(["simulate", "optimize"]), status=st.sampled_from(sorted(STATUSES)), data=st.data())
def test_printers_and_writer_take_every_status_and_nulls(summaries, kind, status, data, tmp_path_factory):
    summary = copy.deepcopy(summaries[kind])
    summary["status"] = status
    paths = sorted(set(_paths(summary)), key=repr)
    chosen = data.draw(st.lists(st.sampled_from(paths), max_size=len(paths), unique=True))
    nulled = _nulled(summary, chosen)
    for printer in (format_summary, format_optimization) if kind == "simulate" else (format_optimization,):
        text = printer(nulled)
        assert isinstance(text, str) and text
    path = tmp_path_factory.mktemp("w") / "summary.json"
    write_summary(nulled, path)
    assert json.loads(path.read_text())["status"] == (None if ("status",) in chosen else status)


def test_everything_null_prints(summaries):
    for kind, summary in summaries.items():
        nulled = {key: None for key in summary}
        assert format_optimization(nulled)
        if kind == "simulate":
            assert format_summary(nulled)
