"""Case D of the paper (Figs. 5-7): distorted envelope with enhanced cooling.

The paper does not print its distortion law; launchopt's defaults
(Distortion.case_d_defaults, written out in problems/daidzic_case_d.yaml) are a
least-squares fit of the law's five coefficients to all of the paper's printed
case-D figures at once (scripts/calibrate_case_d.py), with the ground's
restitution 0.05. These tests hold each of REFERENCE.md's rows to the precision
the paper prints it with (the scales of the fit), so a change to the model or the
defaults that loses the shape fails here. The fit leaves the 60-s distance at
284 m against the paper's "about 300 m" (5 %): asserted within 10 % -- see
README, "Case D".
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import launchopt
from launchopt.params import Distortion

CASE_D = Path(__file__).resolve().parents[1] / "problems" / "daidzic_case_d.yaml"


@pytest.fixture(scope="module")
def case_d():
    return launchopt.load_scenario(CASE_D)


@pytest.fixture(scope="module")
def run(case_d):
    return launchopt.simulate(case_d)


def test_problem_file_writes_out_the_documented_defaults(case_d):
    assert case_d.distortion == Distortion.case_d_defaults()


def test_half_time(run):
    # Paper: HT 6.77 s (Eq. 8 at 12 kn, 115 degC); printed to 0.01 s.
    assert run.summary()["half_time_s"] == pytest.approx(6.77, abs=0.01)


def test_initial_net_loss_of_lift_and_height_despite_aerodynamic_lift(run, case_d):
    # Paper: "initially a net loss of lift and height despite transient aerodynamic lift".
    assert run.output("aero_lift")[0] > 1000.0
    assert run.output("excess_lift")[0] < 0.0
    assert run.z.min() < case_d.launch.height  # it sinks below its release height ...


def test_ground_contact_then_rebound(run):
    s = run.summary()
    contact = s["ground_contact"]
    assert contact is not None and contact["vertical_speed_m_s"] < 0.0
    # ... touches the ground and rebounds: after the contact it climbs again.
    after = run.t > contact["time_s"] + 5.0
    assert np.all(np.diff(run.z[after]) > 0.0)
    # Paper: "after about 192 m"; the fit's scale for it is 10 m (read off Fig. 5). Fitted: 189.0 m.
    assert contact["distance_m"] == pytest.approx(192.0, abs=10.0)


def test_excess_lift_back_above_zero_about_25_s(run):
    # Paper: excess lift restored to positive about 25 s after launch; +-2 s (the paper reads a plot).
    t, excess = run.t, run.output("excess_lift")
    k = int(np.nonzero((excess[:-1] < 0.0) & (excess[1:] >= 0.0))[0][0])
    assert t[k + 1] == pytest.approx(25.0, abs=2.0)


def test_forces_at_10_s(run):
    k = int(np.argmin(np.abs(run.t - 10.0)))
    # Paper: aerodynamic lift "only 175 N" at 10 s (+-15 N: the paper rounds and reads a plot).
    assert run.output("aero_lift")[k] == pytest.approx(175.0, abs=15.0)
    # Paper: lateral drag "less than 600 N" at 10 s.
    assert 0.0 < run.output("drag_lateral")[k] < 600.0


def test_yo_yo_back_near_launch_height_at_60_s(run, case_d):
    # Paper: at 60 s, "almost 300 m downwind", "essentially at the same height" as at launch (4 m).
    # Reached: ~283 m (asserted within 10 %) and ~5.4 m (asserted within 2 m of the launch height).
    assert run.t[-1] == pytest.approx(60.0)
    assert run.x[-1] == pytest.approx(300.0, rel=0.10)
    assert abs(run.z[-1] - case_d.launch.height) < 2.0


def test_enhanced_cooling_cools(run, case_d):
    # Forced-convection loss only (no baseline loss): the envelope cools, but by little.
    assert np.all(np.diff(run.Tg) <= 0.0)
    assert 0.0 < case_d.launch.envelope_temperature - run.Tg[-1] < 2.0
