"""The liftoff model of Daidzic, Eqs. (1)-(4), built once as CasADi Functions.

One :class:`Model` holds two named Functions over the same symbols:

``rhs(x, u, p) -> xdot``
    the state derivative, used by every integrator, the collocation NLPs and
    the batch ``map``;
``outputs(x, u, p) -> y``
    the derived quantities for plots and summaries (forces, climb angle).

States (``x``): downwind distance ``x`` [m], slip speed ``u = w(z) - v_x``
[m/s], height ``z`` [m], vertical speed ``vz`` [m/s], mean envelope (hot-air)
temperature ``Tg`` [K] and burnt propane ``fuel_mass`` [kg]. Controls (``u``):
``burner_fraction`` q in [0, 1]. With the ``frozen`` thermal model of the
paper, Tg and fuel_mass are constant and q has no effect; the states are there
so the thermal model slots in without changing this interface.

Parameters (``p``) are everything a study varies: geometry, masses,
coefficients, ambient air and the wind profile's parameters, so one built
integrator or solver serves a whole sweep.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import casadi as ca
import numpy as np

from . import wind as wind_profiles
from .atmosphere import air_density
from .params import Balloon, Launch, Scenario, Site, Wind, WindProfile

__all__ = ["ModelOptions", "Model", "build_model", "model_options", "STATE_NAMES", "CONTROL_NAMES", "OUTPUT_NAMES"]

STATE_NAMES = ("x", "u", "z", "vz", "Tg", "fuel_mass")
CONTROL_NAMES = ("burner_fraction",)
BASE_PARAMETER_NAMES = (
    "envelope_volume",
    "inert_mass",
    "envelope_diameter",
    "lift_coefficient",
    "drag_coefficient_lateral",
    "drag_coefficient_vertical",
    "virtual_mass_coefficient",
    "ambient_pressure",
    "ambient_temperature",
    "gravity",
    "gas_constant",
)
OUTPUT_NAMES = (
    "wind_speed",  # w(z) [m/s]
    "ground_speed",  # v_x = w - u [m/s]
    "accel_x",  # dv_x/dt [m/s^2]
    "accel_z",  # dv_z/dt [m/s^2]
    "air_density",  # rho_a [kg/m^3]
    "gas_mass",  # m_g = p V / (R T_g) [kg]
    "inertial_mass",  # M_i = m_g + C_vm rho_a V + m_B [kg]
    "aero_lift",  # 1/2 rho_a u^2 C_L A [N]
    "static_lift",  # net aerostatic lift g V (rho_a - rho_g), Eq. (12) [N]
    "inert_weight",  # m_B g [N]
    "excess_lift",  # static + aero lift - inert weight [N]
    "drag_lateral",  # force on the balloon along +x, 1/2 rho_a C_Dx A u|u| [N]
    "drag_vertical",  # force on the balloon along +z, -1/2 rho_a C_Dz A |vz|vz [N]
    "climb_angle",  # atan2(v_z, v_x) [rad]
)


@dataclass(frozen=True)
class ModelOptions:
    """Structural choices of the model (each choice is a different Function).

    Attributes
    ----------
    wind_profile : WindProfile
        Shape of w(z); its parameters enter ``p``.
    smooth_abs : float
        0 for the exact ``|v| v`` of the paper (simulation). A positive value
        eps replaces ``|v| v`` by ``v sqrt(v^2 + eps^2)``, which is smooth for
        Newton-type solvers; the relative difference is below (eps/v)^2 / 2. [m/s]
    """

    wind_profile: WindProfile = WindProfile.UNIFORM
    smooth_abs: float = 0.0


@dataclass(frozen=True)
class Model:
    """A built model: named CasADi Functions and the names of their entries."""

    rhs: ca.Function
    outputs: ca.Function
    options: ModelOptions
    state_names: tuple[str, ...]
    control_names: tuple[str, ...]
    parameter_names: tuple[str, ...]
    output_names: tuple[str, ...]

    @property
    def n_states(self) -> int:
        return len(self.state_names)

    @property
    def n_controls(self) -> int:
        return len(self.control_names)

    @property
    def n_parameters(self) -> int:
        return len(self.parameter_names)

    def state_index(self, name: str) -> int:
        return self.state_names.index(name)

    def parameter_index(self, name: str) -> int:
        return self.parameter_names.index(name)

    def parameter_vector(self, balloon: Balloon, site: Site, wind: Wind) -> np.ndarray:
        """The numeric parameter vector ``p`` for these parameters, in SI."""
        if wind.profile is not self.options.wind_profile:
            raise ValueError(f"model built for wind profile {self.options.wind_profile.value}, got {wind.profile.value}")
        values = {
            "envelope_volume": balloon.envelope_volume,
            "inert_mass": balloon.inert_mass,
            "envelope_diameter": balloon.envelope_diameter,
            "lift_coefficient": balloon.lift_coefficient,
            "drag_coefficient_lateral": balloon.drag_coefficient_lateral,
            "drag_coefficient_vertical": balloon.drag_coefficient_vertical,
            "virtual_mass_coefficient": balloon.virtual_mass_coefficient,
            "ambient_pressure": site.pressure,
            "ambient_temperature": site.temperature,
            "gravity": site.gravity,
            "gas_constant": site.gas_constant,
            **wind_profiles.parameter_values(wind),
        }
        return np.array([values[name] for name in self.parameter_names], dtype=float)

    def parameters(self, scenario: Scenario) -> np.ndarray:
        """The numeric parameter vector ``p`` of a scenario, in SI (stable entry point)."""
        return self.parameter_vector(scenario.balloon, scenario.site, scenario.wind)

    def wind_speed(self, height: float, p: np.ndarray) -> float:
        """Wind speed w(z) at ``height`` for parameter vector ``p``. [m/s]"""
        probe = np.zeros(self.n_states)
        probe[self.state_index("z")] = height
        probe[self.state_index("Tg")] = 373.15  # any positive temperature; w does not depend on it
        return float(self.outputs(probe, 0.0, p)[self.output_names.index("wind_speed")])

    def scenario_initial_state(self, scenario: Scenario) -> np.ndarray:
        """State vector at release of a scenario (wind taken at the release height)."""
        p = self.parameters(scenario)
        return self.initial_state(scenario.launch, self.wind_speed(scenario.launch.height, p))

    def initial_state(self, launch: Launch, wind_speed_at_release: float) -> np.ndarray:
        """State vector at release; slip speed u0 = w(z0) - v_x0. [SI]"""
        values = {
            "x": launch.distance,
            "u": wind_speed_at_release - launch.ground_speed,
            "z": launch.height,
            "vz": launch.vertical_speed,
            "Tg": launch.envelope_temperature,
            "fuel_mass": 0.0,
        }
        return np.array([values[name] for name in self.state_names], dtype=float)


def _signed_square(v, eps: float):
    """|v| v, or its smooth version v sqrt(v^2 + eps^2) when eps > 0."""
    if eps > 0.0:
        return v * ca.sqrt(v * v + eps * eps)
    return v * ca.fabs(v)


def model_options(scenario: Scenario, smooth_abs: float = 0.0) -> ModelOptions:
    """The structural options a scenario needs (wind profile, thermal model, ...)."""
    return ModelOptions(wind_profile=scenario.wind.profile, smooth_abs=smooth_abs)


@functools.lru_cache(maxsize=None)
def build_model(options: ModelOptions = ModelOptions()) -> Model:
    """Build the liftoff model once (cached per ``options``).

    Notes
    -----
    Implements Daidzic Eqs. (1)-(4) with the slip speed u = w(z) - v_x:

    - inertial mass (Eq. 1): M_i = m_g + C_vm rho_a V_B + m_B, m_g = p_a V_B / (R T_g);
    - dx/dt = w - u; du/dt = (dw/dz) v_z - K_x |u| u (Eq. 2; for uniform wind
      dw/dz = 0 and u > 0 this is the paper's du/dt + K_x u^2 = 0);
    - dz/dt = v_z; dv_z/dt = g (V_B (rho_a - rho_g) - m_B) / M_i + N u^2 - K_z |v_z| v_z (Eq. 3);
    - K_x = rho_a C_Dx A / (2 M_i), K_z = rho_a C_Dz A / (2 M_i), N = rho_a C_L A / (2 M_i) (Eq. 4).
    """
    profile = options.wind_profile
    parameter_names = BASE_PARAMETER_NAMES + wind_profiles.parameter_names(profile)
    x = ca.SX.sym("x", len(STATE_NAMES))
    u = ca.SX.sym("u", len(CONTROL_NAMES))
    p = ca.SX.sym("p", len(parameter_names))
    s = dict(zip(STATE_NAMES, ca.vertsplit(x)))
    par = dict(zip(parameter_names, ca.vertsplit(p)))

    volume = par["envelope_volume"]
    area = np.pi * par["envelope_diameter"] ** 2 / 4.0
    rho_a = air_density(par["ambient_pressure"], par["ambient_temperature"], par["gas_constant"])
    rho_g = air_density(par["ambient_pressure"], s["Tg"], par["gas_constant"])
    gas_mass = rho_g * volume
    inertial_mass = gas_mass + par["virtual_mass_coefficient"] * rho_a * volume + par["inert_mass"]

    w = wind_profiles.speed_expression(profile, s["z"], par)
    dw_dz = ca.jacobian(w, s["z"])
    slip, vz = s["u"], s["vz"]
    eps = options.smooth_abs
    dynamic_pressure_area = 0.5 * rho_a * area

    static_lift = par["gravity"] * volume * (rho_a - rho_g)
    inert_weight = par["inert_mass"] * par["gravity"]
    aero_lift = dynamic_pressure_area * par["lift_coefficient"] * slip * slip
    drag_lateral = dynamic_pressure_area * par["drag_coefficient_lateral"] * _signed_square(slip, eps)
    drag_vertical = -dynamic_pressure_area * par["drag_coefficient_vertical"] * _signed_square(vz, eps)

    accel_x_drag = drag_lateral / inertial_mass  # d v_x / dt from drag alone
    accel_z = (static_lift - inert_weight + aero_lift + drag_vertical) / inertial_mass
    du_dt = dw_dz * vz - accel_x_drag
    xdot = ca.vertcat(
        w - slip,  # dx/dt
        du_dt,  # du/dt
        vz,  # dz/dt
        accel_z,  # dvz/dt
        0.0 * s["Tg"],  # dTg/dt: frozen envelope temperature (paper's assumption)
        0.0 * s["fuel_mass"],  # no burner in the frozen model
    )
    ground_speed = w - slip
    outputs = ca.vertcat(
        w,
        ground_speed,
        accel_x_drag,
        accel_z,
        rho_a,
        gas_mass,
        inertial_mass,
        aero_lift,
        static_lift,
        inert_weight,
        static_lift + aero_lift - inert_weight,
        drag_lateral,
        drag_vertical,
        ca.atan2(vz, ground_speed),
    )
    rhs = ca.Function("rhs", [x, u, p], [xdot], ["x", "u", "p"], ["xdot"])
    out = ca.Function("outputs", [x, u, p], [outputs], ["x", "u", "p"], ["y"])
    return Model(
        rhs=rhs,
        outputs=out,
        options=options,
        state_names=STATE_NAMES,
        control_names=CONTROL_NAMES,
        parameter_names=parameter_names,
        output_names=OUTPUT_NAMES,
    )
