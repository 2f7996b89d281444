"""The independent reference flight of the optimisation tests: tests/reference_model.py until a distance is passed.

The paper's equations in numpy, integrated by SciPy's DOP853 (rtol = atol = 1e-11) with two
terminal events, the ground (z = 0 falling, after release) and the passing of ``end`` (x = end,
rising). Nothing of launchopt is used but the scenario's numbers.
"""

from __future__ import annotations

import numpy as np
from scipy.integrate import solve_ivp

import reference_model as ref_model

__all__ = ["flight_until"]


def flight_until(scenario, temperature: float, end: float, cap: float = 600.0, samples: int = 100001):
    """Dense samples (x, z) [m] of the flight released at ``temperature`` [K] until it passes ``end`` [m].

    None when it does not get there: no lift-off (z >= 0 after release needs a positive push at
    release), a ground contact first, or ``end`` not passed within ``cap`` [s].
    """
    b, site = scenario.balloon, scenario.site
    c = ref_model.coefficients(b.envelope_volume, b.inert_mass, b.envelope_diameter, b.lift_coefficient, b.drag_coefficient_lateral,
                               b.drag_coefficient_vertical, b.virtual_mass_coefficient, site.pressure, site.temperature, temperature,
                               site.gravity, site.gas_constant)
    w = scenario.wind.speed
    if ref_model.launch_acceleration(c, w) <= 0.0:
        return None

    def ground(t, y):
        return y[2] if t > 0.0 else 1.0

    def passed(t, y):
        return y[0] - end

    ground.terminal, ground.direction = True, -1.0
    passed.terminal, passed.direction = True, 1.0
    sol = solve_ivp(ref_model.rhs(c, w), (0.0, cap), [0.0, w, 0.0, 0.0], method="DOP853", rtol=1e-11, atol=1e-11,
                    events=[ground, passed], dense_output=True)
    if sol.t_events[1].size == 0 or (sol.t_events[0].size and sol.t_events[0][0] < sol.t_events[1][0]):
        return None
    x, _, z, _ = sol.sol(np.linspace(0.0, sol.t_events[1][0], samples))
    return x, z
