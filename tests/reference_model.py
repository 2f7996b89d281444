"""Independent reference for the liftoff model of Daidzic, Eqs. (1)-(5), in plain numpy.

Written from the seed paper (``/work/shared/seed-paper.md``), not from
:mod:`launchopt.model`, so the tests can compare the package against it.
Integrated with SciPy's DOP853 at rtol = atol = 1e-12, with a terminal
ground-contact event (z = 0 while falling), as ``solve_ivp`` events are meant
to be used. Plain floats in SI throughout.

Equations (undistorted envelope: every coefficient is a constant)
------------------------------------------------------------------
- densities: rho_a = p_a / (R T_a), rho_g = p_a / (R T_g) (ideal gas, Eq. 1);
- inertial mass (Eq. 1): M_i = rho_g V + C_vm rho_a V + m_B;
- A_ref = pi D^2 / 4; K_x = rho_a C_Dx A_ref / (2 M_i), K_z = rho_a C_Dz A_ref / (2 M_i),
  N = rho_a C_L A_ref / (2 M_i) (Eq. 4);
- slip speed u = w - v_x, uniform wind (Eq. 2): dx/dt = w - u, du/dt = -K_x |u| u
  (the paper writes du/dt + K_x u^2 = 0 for u > 0; |u| u keeps drag opposing the slip
  when u < 0);
- vertical (Eq. 3): dz/dt = v_z,
  dv_z/dt = g ((rho_a - rho_g) - rho_B) / rho_i + N u^2 - K_z |v_z| v_z,
  with rho_i = M_i / V and rho_B = m_B / V, i.e. g (V (rho_a - rho_g) - m_B) / M_i + ...;
- launch condition (Eq. 5): g ((rho_a - rho_g) - rho_B) / rho_i + N u0^2 > 0.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp

__all__ = ["Coefficients", "ReferenceSolution", "coefficients", "launch_acceleration", "rhs", "solve"]

STANDARD_GRAVITY = 9.80665  # [m/s^2]
GAS_CONSTANT = 287.05287  # ICAO dry air, R* / M0 [J/(kg K)]
RTOL = 1e-12
ATOL = 1e-12


@dataclass(frozen=True)
class Coefficients:
    """The constant coefficients of Eqs. (1)-(4) for one parameter set. [SI]"""

    rho_a: float  #: ambient density [kg/m^3]
    rho_g: float  #: hot-air density [kg/m^3]
    inertial_mass: float  #: M_i [kg]
    area: float  #: A_ref [m^2]
    Kx: float  #: [1/m]
    Kz: float  #: [1/m]
    N: float  #: [1/m]
    static_acceleration: float  #: g ((rho_a - rho_g) - rho_B) / rho_i [m/s^2]
    static_lift: float  #: g V (rho_a - rho_g), Eq. (12) [N]
    inert_weight: float  #: m_B g [N]


def coefficients(V, m_B, D, C_L, C_Dx, C_Dz, C_vm, p_a, T_a, T_g, g=STANDARD_GRAVITY, R=GAS_CONSTANT) -> Coefficients:
    """Constant coefficients of Eqs. (1)-(4)."""
    rho_a = p_a / (R * T_a)
    rho_g = p_a / (R * T_g)
    mass = rho_g * V + C_vm * rho_a * V + m_B
    area = math.pi * D * D / 4.0
    rho_i = mass / V
    rho_B = m_B / V
    return Coefficients(
        rho_a=rho_a,
        rho_g=rho_g,
        inertial_mass=mass,
        area=area,
        Kx=rho_a * C_Dx * area / (2.0 * mass),
        Kz=rho_a * C_Dz * area / (2.0 * mass),
        N=rho_a * C_L * area / (2.0 * mass),
        static_acceleration=g * ((rho_a - rho_g) / rho_i - rho_B / rho_i),
        static_lift=g * V * (rho_a - rho_g),
        inert_weight=m_B * g,
    )


def launch_acceleration(c: Coefficients, slip0: float) -> float:
    """Left side of the launch condition, Eq. (5), with the initial slip u0. [m/s^2]"""
    return c.static_acceleration + c.N * slip0 * slip0


def rhs(c: Coefficients, w: float):
    """f(t, y) of Eqs. (2)-(3) for y = (x, u, z, v_z)."""

    def f(t, y):
        x, u, z, vz = y
        return np.array(
            [
                w - u,
                -c.Kx * abs(u) * u,
                vz,
                c.static_acceleration + c.N * u * u - c.Kz * abs(vz) * vz,
            ]
        )

    return f


@dataclass(frozen=True)
class ReferenceSolution:
    """A reference trajectory: samples, dense output and the ground contact if any."""

    t: np.ndarray  #: sample times [s]
    y: np.ndarray  #: samples, shape (len(t), 4): x [m], u [m/s], z [m], v_z [m/s]
    coefficients: Coefficients
    lifted_off: bool  #: False when the balloon starts on the ground and Eq. (5) fails
    contact: tuple[float, float, float] | None  #: (time [s], x [m], v_z [m/s]) of the first touchdown
    dense: object | None  #: scipy OdeSolution, or None without lift-off

    @property
    def x(self):
        return self.y[:, 0]

    @property
    def u(self):
        return self.y[:, 1]

    @property
    def z(self):
        return self.y[:, 2]

    @property
    def vz(self):
        return self.y[:, 3]

    def at(self, t) -> np.ndarray:
        """State (x, u, z, v_z) at time(s) t from the dense output, shape (4,) or (4, n)."""
        return self.dense(t)

    def max_height(self) -> tuple[float, float, float]:
        """(time [s], height [m], x [m]) of the maximum height, located where v_z = 0 from above.

        Falls back to the largest sample if v_z never changes sign from + to -.
        """
        vz = self.vz
        crossings = np.nonzero((vz[:-1] > 0.0) & (vz[1:] <= 0.0))[0]
        if crossings.size == 0:
            k = int(np.argmax(self.z))
            return float(self.t[k]), float(self.z[k]), float(self.x[k])
        k = int(crossings[0])
        a, b = float(self.t[k]), float(self.t[k + 1])
        for _ in range(100):  # bisection on the dense v_z, to round-off
            m = 0.5 * (a + b)
            if self.dense(m)[3] > 0.0:
                a = m
            else:
                b = m
            if b - a < 1e-13:
                break
        t_peak = 0.5 * (a + b)
        state = self.dense(t_peak)
        return t_peak, float(state[2]), float(state[0])


def solve(
    V,
    m_B,
    D,
    C_L,
    C_Dx,
    C_Dz,
    C_vm,
    p_a,
    T_a,
    w,
    T_g,
    z0=0.0,
    vz0=0.0,
    vx0=0.0,
    x0=0.0,
    g=STANDARD_GRAVITY,
    R=GAS_CONSTANT,
    t_end=60.0,
    t_eval=None,
) -> ReferenceSolution:
    """Integrate Eqs. (2)-(3) from release to ``t_end`` or the first ground contact.

    The ground-contact event z = 0 is terminal, counts only while falling
    (direction -1) and is ignored at t = 0 (a release from the ground).
    A release at rest on the ground that fails Eq. (5) does not lift off:
    the solution is the initial state alone.
    """
    c = coefficients(V, m_B, D, C_L, C_Dx, C_Dz, C_vm, p_a, T_a, T_g, g, R)
    u0 = w - vx0
    y0 = np.array([x0, u0, z0, vz0], dtype=float)
    if z0 <= 0.0 and vz0 <= 0.0 and launch_acceleration(c, u0) <= 0.0:
        return ReferenceSolution(np.zeros(1), y0[None, :], c, False, None, None)

    def ground(t, y):
        return y[2] if t > 0.0 else 1.0

    ground.terminal = True
    ground.direction = -1.0

    sol = solve_ivp(
        rhs(c, w), (0.0, t_end), y0, method="DOP853", rtol=RTOL, atol=ATOL,
        t_eval=t_eval, events=ground, dense_output=True,
    )
    if sol.status < 0:
        raise RuntimeError(f"reference integration failed: {sol.message}")
    contact = None
    t, y = sol.t, sol.y.T
    if sol.status == 1 and sol.t_events[0].size:
        tc = float(sol.t_events[0][0])
        yc = sol.y_events[0][0]
        contact = (tc, float(yc[0]), float(yc[3]))
        if t.size == 0 or t[-1] < tc:
            t = np.append(t, tc)
            y = np.vstack([y, yc]) if y.size else yc[None, :]
    return ReferenceSolution(t, y, c, True, contact, sol.sol)
