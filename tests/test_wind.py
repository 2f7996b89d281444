"""Wind profiles w(z) and their use in the slip dynamics, against hand-computed values.

Expected values are the profile formulas of :mod:`launchopt.wind` (the documented shapes)
written again here in plain Python, evaluated by hand at a few heights; dw/dz is the
derivative of those formulas, compared with the CasADi Jacobian of the model's
``wind_speed`` output with respect to the state z, and with a central finite difference.
The wind is read at h = z + height_offset.
"""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import casadi as ca
import numpy as np
import pytest

import launchopt
from launchopt.constants import KNOT
from launchopt.model import OUTPUT_NAMES, STATE_NAMES, ModelOptions, build_model
from launchopt.params import Wind, WindProfile

CASE_U = Path(__file__).parents[1] / "problems" / "daidzic_case_u.yaml"


@pytest.fixture(scope="module")
def case_u():
    return launchopt.load_scenario(CASE_U)


class Probe:
    """w(z) and dw/dz of the model built for ``wind``'s profile, at the case-U parameters."""

    def __init__(self, case_u, wind: Wind):
        self.model = build_model(ModelOptions(wind_profile=wind.profile))
        # The ceiling at 100 m covers the heights probed here: the scenario bounds the wind up to it
        # (a 0.2 1/s shear passes the 60 m/s bound at 285 m, below the default 2 km ceiling).
        self.scenario = replace(case_u, wind=wind, simulation=replace(case_u.simulation, max_height=100.0))
        self.p = self.model.parameters(self.scenario)
        x = ca.SX.sym("x", self.model.n_states)
        w = self.model.outputs(x, 0.0, self.p)[OUTPUT_NAMES.index("wind_speed")]
        dw_dz = ca.jacobian(w, x)[STATE_NAMES.index("z")]
        self.function = ca.Function("wind", [x], [w, dw_dz])

    def state(self, z: float) -> np.ndarray:
        x = np.zeros(self.model.n_states)
        x[STATE_NAMES.index("z")] = z
        x[STATE_NAMES.index("Tg")] = 381.15  # any positive temperature; w does not depend on it
        return x

    def speed(self, z: float) -> float:
        return float(self.function(self.state(z))[0])

    def slope(self, z: float) -> float:
        return float(self.function(self.state(z))[1])

    def central_difference(self, z: float, dz: float = 1e-4) -> float:
        return (self.speed(z + dz) - self.speed(z - dz)) / (2.0 * dz)


HEIGHTS = (0.0, 2.0, 10.0, 35.0)


# -- uniform and linear ---------------------------------------------------------------
@pytest.mark.parametrize("offset", [0.0, 7.5])
def test_uniform(case_u, offset):
    probe = Probe(case_u, Wind(speed=5.0, profile=WindProfile.UNIFORM, height_offset=offset))
    for z in HEIGHTS:
        assert probe.speed(z) == 5.0
        assert probe.slope(z) == 0.0
    # the model's own helper reads the same Function
    assert probe.model.wind_speed(3.0, probe.p) == 5.0


@pytest.mark.parametrize("offset", [0.0, 7.5])
def test_linear(case_u, offset):
    speed, gradient = 3.0, 0.2
    probe = Probe(case_u, Wind(speed=speed, profile=WindProfile.LINEAR, gradient=gradient, height_offset=offset))
    for z in HEIGHTS:
        # w = speed + gradient (z + offset): exact arithmetic up to rounding
        assert probe.speed(z) == pytest.approx(speed + gradient * (z + offset), rel=1e-14)
        assert probe.slope(z) == pytest.approx(gradient, rel=1e-14)
        assert probe.central_difference(z) == pytest.approx(gradient, rel=1e-9)  # FD rounding


# -- power law ------------------------------------------------------------------------
POWER = dict(speed=5.0, reference_height=10.0, exponent=1.0 / 7.0, min_height=1.0)


def power_law(h: float) -> float:
    return POWER["speed"] * (h / POWER["reference_height"]) ** POWER["exponent"]


def power_law_slope(h: float) -> float:
    return POWER["exponent"] * power_law(h) / h


@pytest.mark.parametrize("offset", [0.0, 8.0])
def test_power_law_well_above_min_height(case_u, offset):
    probe = Probe(case_u, Wind(profile=WindProfile.POWER_LAW, height_offset=offset, **POWER))
    # The package's smooth max(h, f) = (h + f + sqrt((h - f)^2 + (0.05 f)^2)) / 2 exceeds h by
    # about (0.05 f)^2 / (4 (h - f)): at h >= 20 m (f = 1 m) that is below 1.7e-6 relative in
    # h, 2.4e-7 in w = speed (h / h_ref)^alpha, so 1e-6 holds there; its slope differs by about
    # (0.05 f)^2 / (4 (h - f)^2) + (1 - alpha) 1.7e-6 < 3.2e-6, so dw/dz is checked to 1e-5.
    for z in (20.0, 50.0, 200.0):
        h = z + offset
        assert probe.speed(z) == pytest.approx(power_law(h), rel=1e-6)
        assert probe.slope(z) == pytest.approx(power_law_slope(h), rel=1e-5)
        assert probe.central_difference(z) == pytest.approx(power_law_slope(h), rel=1e-5)
    # the reference height carries the given speed (offset 0 only: reading height z)
    if offset == 0.0:
        assert probe.speed(10.0) == pytest.approx(5.0, rel=1e-6)


def test_power_law_below_min_height_is_about_constant(case_u):
    probe = Probe(case_u, Wind(profile=WindProfile.POWER_LAW, **POWER))
    floor = power_law(POWER["min_height"])  # 5 (1/10)^(1/7) = 3.597 m/s
    # Below half the floor height the smooth max is the floor to 1.3e-3 relative (at h = 0.5 f:
    # (1.5 + sqrt(0.25 + 0.0025)) / 2 = 1.00125 f), i.e. 1.8e-4 in w; 5e-4 bounds it.
    for z in (0.0, 0.25, 0.5):
        assert probe.speed(z) == pytest.approx(floor, rel=5e-4)
        assert 0.0 <= probe.slope(z) < 0.01 * power_law_slope(POWER["min_height"])
    # Only at the floor itself the smoothing is visible: max(f, f) is smoothed to 1.025 f, so
    # w is 1.025^(1/7) - 1 = 0.35 % above the floor value (a few % of the floor at most).
    assert probe.speed(POWER["min_height"]) == pytest.approx(floor * 1.025 ** POWER["exponent"], rel=1e-12)
    assert probe.speed(POWER["min_height"]) / floor - 1.0 < 0.01


# -- shelter --------------------------------------------------------------------------
SHELTER = dict(speed=12.0 * KNOT, sheltered_speed=1.0, shelter_height=10.0, transition_width=0.5)


def shelter(h: float) -> float:
    low, high = SHELTER["sheltered_speed"], SHELTER["speed"]
    return low + (high - low) * 0.5 * (1.0 + math.tanh((h - SHELTER["shelter_height"]) / SHELTER["transition_width"]))


def shelter_slope(h: float) -> float:
    low, high, width = SHELTER["sheltered_speed"], SHELTER["speed"], SHELTER["transition_width"]
    return (high - low) * 0.5 / width / math.cosh((h - SHELTER["shelter_height"]) / width) ** 2


@pytest.mark.parametrize("offset", [0.0, 4.0])
def test_shelter(case_u, offset):
    probe = Probe(case_u, Wind(profile=WindProfile.SHELTER, height_offset=offset, **SHELTER))
    low, high, top, width = SHELTER["sheltered_speed"], SHELTER["speed"], SHELTER["shelter_height"], SHELTER["transition_width"]
    z_top = top - offset  # basket height at which the wind is read at the shelter top
    # well below and well above (10 widths away): the two speeds to (high - low) e^-20 = 1.07e-8
    # (1 - tanh 10 = 2 e^-20 / (1 + e^-20)), the slope to 2 (high - low) / width e^-20 = 4.3e-8
    gap = (high - low) * math.exp(-20.0)
    assert probe.speed(z_top - 10 * width) == pytest.approx(low, abs=1.01 * gap)
    assert probe.speed(z_top + 10 * width) == pytest.approx(high, abs=1.01 * gap)
    assert probe.speed(z_top - 10 * width) > low and probe.speed(z_top + 10 * width) < high
    assert 0.0 < probe.slope(z_top - 10 * width) < 1.01 * 2.0 * gap / width
    assert 0.0 < probe.slope(z_top + 10 * width) < 1.01 * 2.0 * gap / width
    # exactly at the shelter height: the mean of the two, slope (high - low) / (2 width)
    assert probe.speed(z_top) == pytest.approx(0.5 * (low + high), rel=1e-14)
    assert probe.slope(z_top) == pytest.approx((high - low) / (2.0 * width), rel=1e-14)
    # one width above / below: the tanh blend (1 +- tanh 1) / 2 = 0.8808 / 0.1192
    assert probe.speed(z_top + width) == pytest.approx(low + (high - low) * 0.5 * (1.0 + math.tanh(1.0)), rel=1e-14)
    assert probe.speed(z_top - width) == pytest.approx(low + (high - low) * 0.5 * (1.0 - math.tanh(1.0)), rel=1e-14)
    for z in (z_top - 0.7, z_top + 0.3, z_top + 1.2):
        assert probe.speed(z) == pytest.approx(shelter(z + offset), rel=1e-13)
        assert probe.slope(z) == pytest.approx(shelter_slope(z + offset), rel=1e-12)
        assert probe.central_difference(z, dz=1e-5) == pytest.approx(shelter_slope(z + offset), rel=1e-6)  # FD: h^2 term


# -- the slip dynamics carry dw/dz v_z ---------------------------------------------------
@pytest.mark.parametrize(
    "wind",
    [
        Wind(speed=3.0, profile=WindProfile.LINEAR, gradient=0.2, height_offset=2.0),
        Wind(profile=WindProfile.SHELTER, **SHELTER),
        Wind(profile=WindProfile.POWER_LAW, **POWER),
    ],
    ids=["linear", "shelter", "power_law"],
)
def test_zero_slip_climb_feels_only_the_shear(case_u, wind):
    # At zero slip (ground speed = wind at the balloon's height) the drag is zero, so
    # du/dt = dw/dz v_z - 0: for the linear profile exactly gradient v_z.
    probe = Probe(case_u, wind)
    z, vz = 9.8, 1.5
    x = probe.state(z)
    x[STATE_NAMES.index("vz")] = vz  # slip u = 0 already
    xdot = np.asarray(probe.model.rhs(x, 0.0, probe.p)).ravel()
    y = dict(zip(OUTPUT_NAMES, np.asarray(probe.model.outputs(x, 0.0, probe.p)).ravel()))
    assert y["drag_lateral"] == 0.0 and y["accel_x"] == 0.0
    assert xdot[STATE_NAMES.index("x")] == pytest.approx(probe.speed(z), rel=1e-14)  # moves with the wind
    assert xdot[STATE_NAMES.index("u")] == pytest.approx(probe.slope(z) * vz, rel=1e-13)
    if wind.profile is WindProfile.LINEAR:
        assert xdot[STATE_NAMES.index("u")] == pytest.approx(0.2 * vz, rel=1e-14)


def test_zero_slip_climb_in_a_linear_profile_simulated(case_u):
    # Released at 20 m at the wind's speed, climbing 1 m/s in a 0.05 1/s shear: the slip grows
    # as u(t) = gradient v_z t to first order (drag ~ u^2 is second order); over the first
    # 0.01 s the change in v_z is at most |a_z| 0.01 s, so u(h) / h equals gradient v_z0 to
    # about |a_z| h / (2 v_z0) < 1 %.
    gradient, z0, vz0 = 0.05, 20.0, 1.0
    wind = Wind(speed=3.0, profile=WindProfile.LINEAR, gradient=gradient)
    launch = replace(case_u.launch, height=z0, vertical_speed=vz0, ground_speed=3.0 + gradient * z0)
    # A 0.1-s flight from 20 m: a 100-m ceiling bounds the wind where it flies (13 m/s at the top).
    simulation = replace(case_u.simulation, duration=0.1, step=0.01, max_height=100.0)
    scenario = replace(case_u, wind=wind, launch=launch, simulation=simulation)
    trajectory = launchopt.simulate(scenario)
    assert trajectory.u[0] == 0.0
    assert trajectory.u[1] / trajectory.t[1] == pytest.approx(gradient * vz0, rel=0.01)


# -- a sheltered launch shows the slip step --------------------------------------------
@pytest.fixture(scope="module")
def sheltered_launch(case_u):
    wind = Wind(speed=12.0 * KNOT, profile=WindProfile.SHELTER, sheltered_speed=0.0, shelter_height=10.0, transition_width=0.2)
    # case U's balloon at 120 degC (frozen), released from rest on the ground behind the shelter:
    # no wind at the ground, so it climbs on its aerostatic excess alone
    launch = replace(case_u.launch, envelope_temperature=393.15)
    scenario = replace(case_u, wind=wind, launch=launch, simulation=replace(case_u.simulation, duration=20.0, step=0.05))
    return scenario, launchopt.simulate(scenario)


def test_sheltered_launch_slip_step(sheltered_launch):
    scenario, trajectory = sheltered_launch
    top, width, high = scenario.wind.shelter_height, scenario.wind.transition_width, scenario.wind.speed
    t, z, u = trajectory.t, trajectory.z, trajectory.u
    ground_speed = trajectory.output("ground_speed")
    assert trajectory.ground_contact is None and np.all(np.diff(z) > 0.0)  # a steady climb
    # below the shelter (5 widths under its top) the wind is below high (1 - tanh 5) / 2 =
    # 2.8e-4 m/s: no slip and no drift (measured: |u| <= 2.7e-4 m/s, |v_x| <= 7e-8 m/s)
    sheltered = z < top - 5 * width
    assert np.count_nonzero(sheltered) > 100  # several seconds in the shelter (crossing at 12.2 s)
    assert np.max(np.abs(u[sheltered])) < 1e-3
    assert np.max(np.abs(ground_speed[sheltered])) < 1e-3
    # crossing the 0.8-m blend (4 widths) at about 1.6 m/s takes half a second: the slip jumps to
    # nearly the full 6.17 m/s (measured peak 5.91 m/s, 0.25 s after the crossing) and then
    # decays with the half-time of Eq. (8) as the drag accelerates the balloon
    crossing = float(np.interp(top, z, t))
    soon = (t >= crossing) & (t <= crossing + 1.0)
    assert np.max(u[soon]) > 5.5
    assert np.max(u) < high  # never more than the wind above the shelter
    later = t >= crossing + 3.0
    assert np.all(np.diff(u[later]) < 0.0) and u[-1] < 0.8 * np.max(u)
