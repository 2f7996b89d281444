"""The fixed-step methods through ground contact, against cvodes (paper case D, which rebounds)."""

from __future__ import annotations

import numpy as np
import pytest

import launchopt
from launchopt.integrate import METHODS, FixedStep, contact_substeps
from launchopt.params import Ground, Method

# Case D with a firmer touchdown (-0.21 m/s at 150 m) than the fitted defaults' grazing one (-0.05 m/s), whose
# contact distance moves by w * dz / |vz| = 0.12 m per millimetre of height error: the distortion of the first round.
_BASE = launchopt.load_scenario(__import__("pathlib").Path(__file__).resolve().parents[1] / "problems" / "daidzic_case_d.yaml")
CASE_D = __import__("dataclasses").replace(_BASE, distortion=__import__("launchopt.params", fromlist=["Distortion"]).Distortion(
    volume_loss_per_slip=0.034, lateral_drag_per_slip=0.025, vertical_drag_per_slip=0.01, lift_per_slip=0.0, heat_loss_per_slip=0.05))


@pytest.fixture(scope="module")
def reference():
    return launchopt.simulate(CASE_D, method="cvodes", step=0.1)


@pytest.mark.parametrize("method", ["rk2", "rk4"])
def test_fixed_step_matches_cvodes_after_the_rebound(method, reference):
    # The paper's own method and step (RK2, 0.1 s). Before sub-stepping through contact, RK2 ended
    # at 19.5 m and RK4 missed the touchdown (stages dipped into the stiff ground and bounced).
    run = launchopt.simulate(CASE_D, method=method, step=0.1)
    contact, expected = run.summary()["ground_contact"], reference.summary()["ground_contact"]
    assert contact is not None
    # Contact distance to 0.2 m: RK2's O(h^2) error in x over 35 s, measured 0.08 m (RK4 2e-5 m).
    assert contact["distance_m"] == pytest.approx(expected["distance_m"], abs=0.2)
    after = reference.t >= expected["time_s"] + 0.5
    # Height after the rebound to 1 cm (measured 0.7 mm for both); it was 15 m off for RK2.
    assert np.max(np.abs(run.z[after] - reference.z[after])) < 0.01


def test_euler_through_contact_is_stable_and_close(reference):
    # First order: 13 cm at 60 s measured; 0.5 m bound. Without sub-steps Euler is unstable in the ground
    # (|1 - lambda h| = 3.5 at 0.1 s for the default ground's 45 /s mode).
    run = launchopt.simulate(CASE_D, method="euler", step=0.1)
    assert abs(run.z[-1] - reference.z[-1]) < 0.5


def test_substeps_resolve_the_grounds_fastest_mode():
    ground = Ground()
    # lambda = omega0 (zeta + sqrt(zeta^2 - 1)) = 12.566 (1.945 + 1.668) = 45.4 /s; 0.1 s * 45.4 / 0.1 = 46 -> 64.
    assert contact_substeps(0.1, ground.natural_frequency, ground.damping_ratio) == 64
    assert contact_substeps(0.001, ground.natural_frequency, ground.damping_ratio) == 1
    assert contact_substeps(10.0, 20.0, 5.0) == 4096  # capped


def test_every_fixed_step_method_is_a_tableau():
    assert set(METHODS) == set(Method)  # every method has its integrator
    tableaus = {method: entry.tableau for method, entry in METHODS.items() if isinstance(entry, FixedStep)}
    assert set(tableaus) == {Method.EULER, Method.RK2, Method.RK4}
    for tableau in tableaus.values():
        assert sum(tableau.b) == pytest.approx(1.0, abs=1e-15)  # consistency
        for row, c in zip(tableau.A, tableau.c):
            assert sum(row) == pytest.approx(c, abs=1e-15)  # row sums are the nodes


def test_batch_equals_simulate_through_contact():
    # simulate_many's grid uses the same contact step: equal to simulate(method="rk4") to rounding.
    speeds = [6.0, 6.5, 7.0]
    columns = launchopt.simulate_many(CASE_D, {"wind.speed": speeds}, jit=False)
    for j, speed in enumerate(speeds):
        import dataclasses

        one = launchopt.simulate(dataclasses.replace(CASE_D, wind=dataclasses.replace(CASE_D.wind, speed=speed)), method="rk4")
        assert columns["final_height_m"][j] == pytest.approx(one.z[-1], rel=1e-12, abs=1e-12)
