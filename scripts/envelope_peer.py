#!/usr/bin/env python3
"""The SciPy peer of issue 17's launch envelope, as a user would write it: no launchopt, plain floats.

The least release temperature of an AX-9 (3000 m^3, 18 m, C_L 0.25, C_Dx 0.7, C_Dz 0.5, C_vm
0.25; 950 hPa, 20 degC) that clears a 15-m powerline 150 m downwind by 2 m, for 20 surface
winds from 9 to 16 kn x 10 inert masses from 700 to 850 kg (the grid's order: wind outer, mass
fastest), frozen envelope, released on the ground at rest in a uniform wind. Daidzic's Eqs.
(1)-(4); bisection on [ambient, 120 degC] to 1e-4 K, each trial one ``solve_ivp`` RK45 flight
(rtol 1e-8, atol 1e-10) until it passes the line (a terminal event), failing if it comes down
to the ground first (another). The same numbers as ``problems/study_launch_envelope.yaml`` and
``launchopt.benchmarks.scipy_envelope_peer``.

Prints ``wind_m_s,inert_mass_kg,min_launch_temperature_K`` rows (empty: not even 120 degC
clears). ``--points N``: the first N points only.

    python scripts/envelope_peer.py > peer.csv
"""

import argparse
import math
import sys

from scipy.integrate import solve_ivp

GRAVITY = 9.80665  # [m/s^2]
GAS_CONSTANT = 287.05287  # dry air [J/(kg K)]
PRESSURE = 95000.0  # [Pa]
AMBIENT = 293.15  # [K]
VOLUME, DIAMETER = 3000.0, 18.0  # [m^3], [m]
LIFT, DRAG_X, DRAG_Z, VIRTUAL = 0.25, 0.7, 0.5, 0.25
LINE, HEIGHT, MARGIN = 150.0, 15.0, 2.0  # [m]
LIMIT = 393.15  # never-exceed [K]
HORIZON = 600.0  # the longest flight [s]
KNOT = 1852.0 / 3600.0  # [m/s]


def rhs_of(wind: float, mass_inert: float, temperature: float):
    rho_a = PRESSURE / (GAS_CONSTANT * AMBIENT)
    rho_g = PRESSURE / (GAS_CONSTANT * temperature)
    mass = rho_g * VOLUME + VIRTUAL * rho_a * VOLUME + mass_inert
    half_rho_area = 0.5 * rho_a * math.pi * DIAMETER**2 / 4.0
    kx, kz, n = (half_rho_area * c / mass for c in (DRAG_X, DRAG_Z, LIFT))
    static = GRAVITY * (VOLUME * (rho_a - rho_g) - mass_inert) / mass

    def rhs(t, y):
        x, u, z, vz = y
        return [wind - u, -kx * u * abs(u), vz, static + n * u * u - kz * abs(vz) * vz]

    return rhs


def passed(t, y):
    return y[0] - LINE


def ground(t, y):
    return y[2]


passed.terminal = ground.terminal = True
ground.direction = -1.0


def clears(wind: float, mass_inert: float, temperature: float) -> bool:
    flight = solve_ivp(rhs_of(wind, mass_inert, temperature), (0.0, HORIZON), [0.0, wind, 0.0, 0.0], method="RK45",
                       rtol=1e-8, atol=1e-10, events=(passed, ground))
    return flight.t_events[0].size > 0 and flight.y_events[0][0][2] >= HEIGHT + MARGIN


def least_temperature(wind: float, mass_inert: float, tolerance: float = 1e-4):
    low, high = AMBIENT, LIMIT
    if not clears(wind, mass_inert, high):
        return None
    while high - low > tolerance:
        middle = 0.5 * (low + high)
        low, high = (low, middle) if clears(wind, mass_inert, middle) else (middle, high)
    return high


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--points", type=int, default=200, help="the first N of the 200 points (default all)")
    args = parser.parse_args()
    winds = [(9.0 + 7.0 * k / 19) * KNOT for k in range(20)]
    masses = [700.0 + 150.0 * k / 9 for k in range(10)]
    points = [(w, m) for w in winds for m in masses][: args.points]
    print("wind_m_s,inert_mass_kg,min_launch_temperature_K")
    for wind, mass_inert in points:
        answer = least_temperature(wind, mass_inert)
        print(f"{wind!r},{mass_inert!r},{'' if answer is None else repr(answer)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
