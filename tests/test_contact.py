"""The ground's restitution: the clipped spring-damper law against an independent integration.

Reference: SciPy's DOP853 at rtol 1e-12 integrating the clipped law
xi'' = -max(0, omega0^2 xi + 2 zeta omega0 xi') from an impact at xi = 0,
stopped by a terminal event where the push falls to zero (the contact ends
there, as in launchopt.model), and the closed form of Schwager & Poeschel
(Granular Matter 9, 2007) for zeta < 1/sqrt(2).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import launchopt
from launchopt.contact import damping_ratio_for_restitution, restitution
from launchopt.model import build_model, model_options
from launchopt.params import Ground


def integrated_restitution(zeta: float, omega0: float = 2.0 * math.pi * 2.0, impact: float = 3.0) -> float:
    """Rebound / impact speed of the clipped law, by DOP853 (independent of launchopt.contact)."""

    def push(t, y):  # y = (z, vz), z < 0 in the ground
        return -omega0**2 * y[0] - 2.0 * zeta * omega0 * y[1]

    def rhs(t, y):
        return [y[1], max(0.0, push(t, y))]

    def ends(t, y):
        return push(t, y) if t > 0.0 else 1.0

    ends.terminal, ends.direction = True, -1
    sol = solve_ivp(rhs, (0.0, 100.0 / omega0), [0.0, -impact], method="DOP853", rtol=1e-12, atol=1e-14, events=ends)
    assert sol.status == 1
    return sol.y_events[0][0][1] / impact


@pytest.mark.parametrize("zeta", [0.2, 0.7, 1.0, 1.945, 4.0])
def test_restitution_matches_an_independent_integration(zeta):
    # 1e-7: DOP853 at rtol 1e-12 locates the end of contact (a zero of the push) to ~1e-10 relative.
    assert restitution(zeta) == pytest.approx(integrated_restitution(zeta), rel=1e-7)


def test_restitution_matches_the_closed_form_below_one_over_root_two():
    zeta = 0.7
    w = math.sqrt(1.0 - zeta**2)
    closed = math.exp(-zeta / w * (math.pi - math.atan(2.0 * zeta * w / (w * w - zeta * zeta))))
    assert restitution(zeta) == pytest.approx(closed, rel=1e-12)  # both exact; 1e-12 is rounding
    assert restitution(zeta) == pytest.approx(0.2103, abs=1e-4)  # the 0.21 the old default (zeta 0.7) gave


def test_restitution_does_not_depend_on_impact_speed_or_stiffness():
    # The clipped law is linear and homogeneous: e is a function of zeta alone (1e-7 as above).
    for omega0, impact in [(3.0, 0.2), (60.0, 20.0)]:
        assert integrated_restitution(1.3, omega0, impact) == pytest.approx(restitution(1.3), rel=1e-7)


@pytest.mark.parametrize("target", [0.01, 0.05, 0.2, 0.5, 0.8])
def test_damping_ratio_inverts_restitution(target):
    zeta = damping_ratio_for_restitution(target)
    assert integrated_restitution(zeta) == pytest.approx(target, rel=1e-7)


def test_default_ground_rebounds_at_the_documented_005():
    ground = Ground()
    assert ground.restitution == 0.05
    assert integrated_restitution(ground.damping_ratio) == pytest.approx(0.05, rel=1e-7)


def test_model_ground_law_is_the_clipped_spring_damper(case_u):
    # The model's ground acceleration is max(0, -omega0^2 z - 2 zeta omega0 vz) below the ground (exact arithmetic: 1e-12).
    model = build_model(model_options(case_u, ground=True))
    p = model.parameters(case_u)
    x = model.scenario_initial_state(case_u)
    omega0 = 2.0 * math.pi * case_u.ground.natural_frequency
    zeta = case_u.ground.damping_ratio
    index = model.output_names.index("ground_force")
    for z, vz in [(-0.01, -2.0), (-0.05, 0.5), (-0.001, 3.0), (0.01, -2.0)]:
        x[model.state_index("z")], x[model.state_index("vz")] = z, vz
        force = float(model.outputs(x, [0.0], p)[index])
        expected_accel = max(0.0, -omega0**2 * z - 2.0 * zeta * omega0 * vz) if z < 0.0 else 0.0
        mass = force / expected_accel if expected_accel > 0.0 else None
        if expected_accel == 0.0:
            assert force == 0.0
        else:
            # One inertial mass for every penetration: the force is mass times the clipped law.
            assert mass == pytest.approx(build_inertial_mass(case_u), rel=1e-12)


def build_inertial_mass(scenario) -> float:
    """m_B + (1 + C_vm) m_g, the paper's inertial mass (Eq. 2), from the closed forms."""
    trajectory = launchopt.simulate(scenario, step=1.0)
    return trajectory.closed_form["inertial_mass"]


def test_a_hard_touchdown_rebounds_at_the_stated_restitution(case_u):
    # Issue 18's reproducer: released 2 m up at -20 m/s, the old ground (0.21) rebounded at 4.2 m/s.
    # With 0.05 the balloon leaves the ground at 0.05 x the impact speed, plus at most what its net
    # upward force (excess + aerodynamic lift at release, per inertial mass) adds over the contact.
    import dataclasses

    drop = dataclasses.replace(case_u, launch=dataclasses.replace(case_u.launch, height=2.0, vertical_speed=-20.0))
    run = launchopt.simulate(drop, step=0.001)
    contact = run.summary()["ground_contact"]
    impact = -contact["vertical_speed_m_s"]
    k = np.nonzero((run.t > contact["time_s"]) & (run.z > 0.0))[0][0]  # back above the ground
    lift_accel = run.output("excess_lift")[0] / run.closed_form["inertial_mass"]
    assert 0.05 * impact <= run.vz[k] <= 0.05 * impact + lift_accel * (run.t[k] - contact["time_s"])  # measured 1.026 m/s
