"""Obstacles, clearance requirements and the clearance measured on a sampled flight."""

from __future__ import annotations

import math

import numpy as np
import pytest

from launchopt.errors import ParameterError
from launchopt.obstacles import ClearanceRequirement, Obstacle, achieved_clearance

POWERLINE = Obstacle("powerline", 150.0, 0.0, 15.0)
TREES = Obstacle("trees", 200.0, 30.0, 12.0)


def test_obstacle_properties():
    assert POWERLINE.is_line and POWERLINE.far_edge == 150.0
    assert not TREES.is_line and TREES.far_edge == 230.0
    assert POWERLINE.required_height(2.0) == 17.0
    requirement = ClearanceRequirement([POWERLINE, TREES], margin=2.0)  # a list is accepted, kept as a tuple
    assert requirement.obstacles == (POWERLINE, TREES)
    assert requirement.required_heights() == (17.0, 14.0)
    assert len(requirement) == 2 and len(ClearanceRequirement()) == 0


@pytest.mark.parametrize(
    "fields, field, words",
    [
        (dict(name="", distance=1.0, width=0.0, height=1.0), "name", "non-empty"),
        (dict(name=3, distance=1.0, width=0.0, height=1.0), "name", "non-empty"),
        (dict(name="a", distance=-1.0, width=0.0, height=1.0), "distance", "-1 m"),
        (dict(name="a", distance=math.nan, width=0.0, height=1.0), "distance", "finite"),
        (dict(name="a", distance="150 m", width=0.0, height=1.0), "distance", "number"),
        (dict(name="a", distance=1.0, width=-0.5, height=1.0), "width", "-0.5 m"),
        (dict(name="a", distance=1.0, width=0.0, height=-2.0), "height", "-2 m"),
        (dict(name="a", distance=1.0, width=0.0, height=math.inf), "height", "finite"),
        (dict(name="a", distance=1.0, width=True, height=1.0), "width", "number"),
    ],
)
def test_obstacle_validation(fields, field, words):
    with pytest.raises(ParameterError, match=words) as caught:
        Obstacle(**fields)
    assert caught.value.field == field
    assert isinstance(caught.value, ValueError)  # ParameterError is a ValueError


@pytest.mark.parametrize(
    "obstacles, margin, words",
    [
        ((TREES, POWERLINE), 0.0, "sorted by distance"),
        ((POWERLINE, Obstacle("line2", 150.0, 0.0, 5.0)), 0.0, "disjoint"),
        ((TREES, Obstacle("fence", 230.0, 0.0, 2.0)), 0.0, "disjoint"),  # touching the far edge
        ((TREES, Obstacle("shed", 210.0, 5.0, 3.0)), 0.0, "merge"),
        ((POWERLINE, Obstacle("powerline", 300.0, 0.0, 5.0)), 0.0, "distinct names"),
        ((POWERLINE,), -1.0, "margin"),
        ((POWERLINE,), math.nan, "finite"),
        ((POWERLINE, "tree"), 0.0, "entry 1"),
        (POWERLINE, 0.0, "sequence"),
    ],
)
def test_clearance_validation(obstacles, margin, words):
    with pytest.raises(ParameterError, match=words) as caught:
        ClearanceRequirement(obstacles, margin)
    assert caught.value.field in ("obstacles", "margin")


def test_achieved_clearance_on_a_straight_climb():
    # z = x / 10 sampled every 7 m: the least height over a span is at its near edge, d / 10,
    # found by interpolation between samples (exact on a straight line).
    x = np.arange(0.0, 400.0, 7.0)
    z = x / 10.0
    assert achieved_clearance(POWERLINE, x, z) == pytest.approx(15.0, abs=1e-12)
    assert achieved_clearance(TREES, x, z) == pytest.approx(20.0, abs=1e-12)
    assert achieved_clearance(Obstacle("far", 500.0, 0.0, 1.0), x, z) is None  # never reached


def test_achieved_clearance_sees_a_dip_inside_the_span():
    x = np.linspace(190.0, 240.0, 501)
    z = 20.0 - 5.0 * np.exp(-((x - 215.0) ** 2))  # dips to 15 m at 215 m, inside the trees' span
    assert achieved_clearance(TREES, x, z) == pytest.approx(15.0, abs=1e-9)
