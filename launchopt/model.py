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
``burner_fraction`` q in [0, 1] of the installed burner power. With the
``frozen`` thermal model of the paper Tg is constant (q still burns fuel);
with ``open_envelope`` it follows the heat balance.

Parameters (``p``) are everything a study varies: geometry, masses,
coefficients, ambient air and the wind profile's parameters, so one built
integrator or solver serves a whole sweep.
"""

from __future__ import annotations

import functools
import operator
import typing
from dataclasses import dataclass

import casadi as ca
import numpy as np

from . import registry
from . import wind as wind_profiles
from .atmosphere import air_density
from .compiled import evaluate
from .params import Balloon, Burners, Distortion, Ground, Launch, Scenario, Site, Thermal, ThermalModel, Wind, WindProfile

__all__ = ["ModelOptions", "Model", "build_model", "model_options", "STATE_NAMES", "CLOCK", "CONTROL_NAMES", "OUTPUT_NAMES"]

STATE_NAMES = ("x", "u", "z", "vz", "Tg", "fuel_mass")
#: The state added when the wind varies in time (gusts, turbulence): t itself, dt/dt = 1, 0 at release. [s]
CLOCK = "clock"
CONTROL_NAMES = ("burner_fraction",)
#: Sections of a Scenario whose declared fields carry model symbols (the wind's depend on its profile).
_PARAMETER_SECTIONS = ("balloon", "site", "thermal", "burners", "distortion", "ground")


def _declared_entries() -> dict:
    """``p`` entry -> its rule ``rule(scenario) -> value``, from the registry (:mod:`launchopt.registry`), in vector order.

    A field with a model symbol gives its entry; its value is the field itself
    (``scenario.<section>.<field>``) unless the field declares another rule.
    """
    classes = typing.get_type_hints(Scenario)
    entries = {}
    for section in _PARAMETER_SECTIONS:
        for name, spec in registry.parameters(classes[section]):
            if spec.symbol:
                entries[spec.symbol] = spec.rule or operator.attrgetter(f"{section}.{name}")
    return entries


#: ``p`` entry -> its value from a scenario's sections (the wind profile's entries: :func:`_wind_rule`).
_PARAMETER_RULES = _declared_entries()
#: The entries of ``p`` every model has, in vector order; the wind profile's follow (:func:`launchopt.wind.parameter_names`).
BASE_PARAMETER_NAMES = tuple(_PARAMETER_RULES)
STEFAN_BOLTZMANN = 5.670374419e-8  # CODATA 2018, exact in the 2019 SI [W/(m^2 K^4)]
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
    "volume",  # envelope volume after distortion [m^3]
    "heat_input",  # burner heat into the air, q P efficiency [W]
    "heat_loss",  # convective + radiative loss [W]
    "ground_force",  # push of the ground on the basket (ground model) [N]
)


@dataclass(frozen=True)
class ModelOptions:
    """Structural choices of the model (each choice is a different Function).

    Attributes
    ----------
    wind_profile : WindProfile
        Shape of w(z); its parameters enter ``p``.
    thermal : ThermalModel
        ``frozen`` (dTg/dt = 0) or ``open_envelope`` (heat balance).
    ground : bool
        Include the penalty ground model (:class:`~launchopt.params.Ground`)
        below z = 0. Simulations that continue after a touchdown use it; the
        NLPs, which constrain z >= 0, do not.
    smooth_abs : float
        0 for the exact ``|v| v`` of the paper (simulation). A positive value
        eps replaces ``|v| v`` by ``v sqrt(v^2 + eps^2)``, which is smooth for
        Newton-type solvers; the relative difference is below (eps/v)^2 / 2. [m/s]
    wind_points, gusts, turbulence_knots, turbulence_step
        The rest of the wind's structure (:class:`launchopt.wind.WindStructure`):
        a table's points, the number of 1-cosine gusts, the turbulence series'
        knots and their spacing [s]. With gusts or turbulence the model has the
        state ``clock`` (t) after the others; without, it is unchanged.
    """

    wind_profile: WindProfile = WindProfile.UNIFORM
    thermal: ThermalModel = ThermalModel.FROZEN
    ground: bool = False
    smooth_abs: float = 0.0
    wind_points: int = 0
    gusts: int = 0
    turbulence_knots: int = 0
    turbulence_step: float = 0.0

    @property
    def wind_structure(self) -> wind_profiles.WindStructure:
        return wind_profiles.WindStructure(self.wind_profile, self.wind_points, self.gusts, self.turbulence_knots, self.turbulence_step)

    @property
    def clock(self) -> bool:
        """The wind varies in time: the state ``clock`` is added."""
        return self.wind_structure.time_varying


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

    def parameter_vector(
        self,
        balloon: Balloon,
        site: Site,
        wind: Wind,
        thermal: Thermal = Thermal(),
        burners: Burners = Burners(),
        distortion: Distortion = Distortion(),
        ground: Ground = Ground(),
    ) -> np.ndarray:
        """The numeric parameter vector ``p`` for these parameters, in SI."""
        sections = _Sections(balloon, site, wind, thermal, burners, distortion, ground)
        return self.parameters(sections)  # type: ignore[arg-type]

    def parameters(self, scenario: Scenario) -> np.ndarray:
        """The numeric parameter vector ``p`` of a scenario, in SI (stable entry point)."""
        if scenario.wind.profile is not self.options.wind_profile:
            raise ValueError(f"model built for wind profile {self.options.wind_profile.value}, got {scenario.wind.profile.value}")
        built, given = self.options.wind_structure, wind_profiles.wind_structure(scenario.wind)
        if (built.points, built.gusts, built.turbulence_knots > 0) != (given.points, given.gusts, scenario.wind.turbulence is not None):
            raise ValueError(f"model built for a wind of {built.points} table points, {built.gusts} gusts, turbulence "
                             f"{built.turbulence_knots > 0}; got {given.points}, {given.gusts}, {scenario.wind.turbulence is not None}")
        return np.array([rule(scenario) for rule in self.parameter_rules], dtype=float)

    @functools.cached_property
    def parameter_rules(self) -> tuple:
        """One function per entry of ``p``, in vector order: ``rule(scenario) -> value`` [SI].

        Each reads only the sections it needs (``simulate_many`` recomputes
        only the entries whose sections a point changes).
        """
        return tuple(_PARAMETER_RULES.get(name) or _wind_rule(name, self.options.wind_structure) for name in self.parameter_names)

    def wind_speed(self, height: float, p: np.ndarray) -> float:
        """Wind speed w(z) at ``height`` for parameter vector ``p``. [m/s]"""
        probe = np.zeros(self.n_states)
        probe[self.state_index("z")] = height
        probe[self.state_index("Tg")] = 373.15  # any positive temperature; w does not depend on it
        return float(self.outputs(probe, 0.0, p)[self.output_names.index("wind_speed")])

    def release_wind_speeds(self, heights, p: np.ndarray) -> np.ndarray:
        """:meth:`wind_speed` of N launches at once (one mapped call): ``heights`` a number or N of them, ``p`` N x n_parameters. [m/s]"""
        p = np.atleast_2d(np.asarray(p, dtype=float))
        count = p.shape[0]
        probe = np.zeros((count, self.n_states))
        probe[:, self.state_index("z")] = heights
        probe[:, self.state_index("Tg")] = 373.15  # as wind_speed: w does not depend on it
        (outputs,) = evaluate(_mapped_outputs(self.outputs, count), probe.T, np.zeros((self.n_controls, count)), p.T)
        return outputs[self.output_names.index("wind_speed")]

    def scenario_initial_state(self, scenario: Scenario) -> np.ndarray:
        """State vector at release of a scenario (wind taken at the release height)."""
        p = self.parameters(scenario)
        return self.initial_state(scenario.launch, self.wind_speed(scenario.launch.height, p))

    def initial_state(self, launch: Launch, wind_speed_at_release: float | np.ndarray) -> np.ndarray:
        """State vector at release; slip speed u0 = w(z0) - v_x0. [SI]

        With an array of N wind speeds, or a launch whose fields are arrays
        of N values (N launches): N x n_states.
        """
        values = {
            "x": launch.distance,
            "u": wind_speed_at_release - launch.ground_speed,
            "z": launch.height,
            "vz": launch.vertical_speed,
            "Tg": launch.envelope_temperature,
            "fuel_mass": 0.0,
            CLOCK: 0.0,
        }
        columns = [values[name] for name in self.state_names]
        if any(np.ndim(value) for value in columns):
            return np.column_stack(np.broadcast_arrays(*(np.asarray(value, dtype=float) for value in columns)))
        return np.array(columns, dtype=float)


@functools.lru_cache(maxsize=32)
def _mapped_outputs(outputs: ca.Function, count: int) -> ca.Function:
    return outputs.map(count)


@dataclass(frozen=True)
class _Sections:
    """The parameter sections of a scenario, for :meth:`Model.parameter_vector`."""

    balloon: Balloon
    site: Site
    wind: Wind
    thermal: Thermal
    burners: Burners
    distortion: Distortion
    ground: Ground


@functools.lru_cache(maxsize=None)
def _wind_rule(name: str, structure):
    return lambda s: wind_profiles.parameter_value(s.wind, name, structure)


def _signed_square(v, eps: float):
    """|v| v, or its smooth version v sqrt(v^2 + eps^2) when eps > 0."""
    if eps > 0.0:
        return v * ca.sqrt(v * v + eps * eps)
    return v * ca.fabs(v)


def model_options(scenario: Scenario, smooth_abs: float = 0.0, ground: bool = False) -> ModelOptions:
    """The structural options a scenario needs (wind profile and structure, thermal model, ground model)."""
    wind = wind_profiles.wind_structure(scenario.wind, _longest_flight(scenario), scenario.simulation.step)
    return ModelOptions(wind_profile=scenario.wind.profile, thermal=scenario.thermal.model, ground=ground, smooth_abs=smooth_abs,
                        wind_points=wind.points, gusts=wind.gusts, turbulence_knots=wind.turbulence_knots, turbulence_step=wind.turbulence_step)


def _longest_flight(scenario: Scenario) -> float:
    """The longest flight a scenario may integrate, simulated or optimised (the turbulence knots cover it). [s]"""
    optimize = getattr(scenario, "optimize", None)
    horizon = getattr(optimize, "horizon", None)
    planned = horizon if isinstance(horizon, (int, float)) else getattr(optimize, "max_horizon", 0.0) if optimize is not None else 0.0
    return max(scenario.simulation.duration, planned)


def _equations(state: dict, burner_fraction, par: dict, options: ModelOptions) -> tuple[dict, dict]:
    """The outputs by name (:data:`OUTPUT_NAMES`) and the derivative of each state by name, as expressions.

    Eqs. (1)-(4), written out in :func:`build_model`'s Notes.
    """
    eps = options.smooth_abs
    slip, vz, z = state["u"], state["vz"], state["z"]
    abs_slip = ca.sqrt(slip * slip + eps * eps) if eps > 0.0 else ca.fabs(slip)
    y = _masses(state["Tg"], par, abs_slip)
    w = wind_profiles.wind_expression(options.wind_structure, z, state.get(CLOCK), par)
    y["wind_speed"], y["ground_speed"] = w, w - slip
    y.update(_forces(slip, vz, par, y, abs_slip, eps))
    ground_accel, friction_accel = _ground(z, vz, y["ground_speed"], par, options.ground)
    y["accel_x"] = y["drag_lateral"] / y["inertial_mass"] - friction_accel
    y["accel_z"] = (y["static_lift"] - y["inert_weight"] + y["aero_lift"] + y["drag_vertical"]) / y["inertial_mass"] + ground_accel
    y["excess_lift"] = y["static_lift"] + y["aero_lift"] - y["inert_weight"]
    y["climb_angle"] = ca.atan2(vz, y["ground_speed"])
    y["ground_force"] = ground_accel * y["inertial_mass"]
    y["heat_input"], y["heat_loss"], temperature_rate = _heat(state["Tg"], burner_fraction, par, abs_slip, y["gas_mass"], options.thermal)
    xdot = {
        "x": y["ground_speed"],
        "u": ca.jacobian(w, z) * vz - y["accel_x"],  # (dw/dz) v_z - ... (+ dw/dt below with a clock)
        "z": vz,
        "vz": y["accel_z"],
        "Tg": temperature_rate,
        "fuel_mass": burner_fraction * par["burner_power"] / par["fuel_heating_value"],
    }
    if options.clock:  # u = w(t, z) - v_x: du/dt = (dw/dz) v_z + dw/dt - dv_x/dt
        xdot["u"] = xdot["u"] + ca.jacobian(w, state[CLOCK])
        xdot[CLOCK] = 1.0 + 0.0 * z
    return y, xdot


def _masses(tg, par: dict, abs_slip) -> dict:
    """Envelope volume after distortion, air and gas densities, gas and inertial mass (Eq. 1)."""
    # Distortion never takes more than half the volume (the scenario check bounds it at the
    # wind at release; this floor holds for winds that grow with height too).
    volume = par["envelope_volume"] * ca.fmax(0.5, 1.0 - par["volume_loss_per_slip"] * abs_slip)
    rho_a = air_density(par["ambient_pressure"], par["ambient_temperature"], par["gas_constant"])
    rho_g = air_density(par["ambient_pressure"], tg, par["gas_constant"])
    gas_mass = rho_g * volume
    inertial_mass = gas_mass + par["virtual_mass_coefficient"] * rho_a * volume + par["inert_mass"]
    return {"volume": volume, "air_density": rho_a, "gas_density": rho_g, "gas_mass": gas_mass, "inertial_mass": inertial_mass}


def _forces(slip, vz, par: dict, y: dict, abs_slip, eps: float) -> dict:
    """Static and aerodynamic lift, inert weight and the drags, with the distorted coefficients (Eqs. 3-4). [N]"""
    lift_coefficient = par["lift_coefficient"] + par["lift_per_slip"] * abs_slip
    drag_lateral_coefficient = par["drag_coefficient_lateral"] + par["lateral_drag_per_slip"] * abs_slip
    drag_vertical_coefficient = par["drag_coefficient_vertical"] + par["vertical_drag_per_slip"] * abs_slip
    area = np.pi * par["envelope_diameter"] ** 2 / 4.0
    rho_a = y["air_density"]
    dynamic_pressure_area = 0.5 * rho_a * area
    return {
        "static_lift": par["gravity"] * y["volume"] * (rho_a - y["gas_density"]),
        "inert_weight": par["inert_mass"] * par["gravity"],
        "aero_lift": dynamic_pressure_area * lift_coefficient * slip * slip,
        "drag_lateral": dynamic_pressure_area * drag_lateral_coefficient * _signed_square(slip, eps),
        "drag_vertical": -dynamic_pressure_area * drag_vertical_coefficient * _signed_square(vz, eps),
    }


def _ground(z, vz, ground_speed, par: dict, enabled: bool) -> tuple:
    """Accelerations of the penalty ground model below z = 0: the push up and the friction along x (zero without it). [m/s^2]"""
    if not enabled:
        return 0.0 * z, 0.0 * z
    omega = 2.0 * np.pi * par["ground_frequency"]
    push = ca.fmax(0.0, -omega**2 * z - 2.0 * par["ground_damping_ratio"] * omega * vz)
    ground_accel = ca.if_else(z < 0.0, push, 0.0)
    return ground_accel, par["ground_friction"] * ground_accel * ca.tanh(ground_speed / 0.05)


def _heat(tg, burner_fraction, par: dict, abs_slip, gas_mass, thermal: ThermalModel) -> tuple:
    """Burner heat input and envelope heat loss [W], and dTg/dt [K/s] (zero for the frozen model)."""
    heat_input = par["burner_efficiency"] * burner_fraction * par["burner_power"]
    heat_transfer = par["heat_loss_coefficient"] + par["heat_loss_per_slip"] * abs_slip
    ta = par["ambient_temperature"]
    heat_loss = par["envelope_area"] * (heat_transfer * (tg - ta) + par["emissivity"] * STEFAN_BOLTZMANN * (tg**4 - ta**4))
    if thermal is ThermalModel.OPEN_ENVELOPE:
        rate = (heat_input - heat_loss) / (gas_mass * par["specific_heat"])
    else:
        rate = 0.0 * tg
    return heat_input, heat_loss, rate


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

    Wind that varies in time (gusts, turbulence; ``options.clock``): w = w(t, z)
    and the state ``clock`` t (dt/dt = 1, 0 at release) carries the time
    through every integrator and collocation scheme, so du/dt gains dw/dt:
    du/dt = (dw/dz) v_z + dw/dt - K_x |u| u.

    Distortion (paper section 2, "linear in slip speed"; coefficients zero by
    default): V_B, C_Dx, C_Dz, C_L and the heat-loss coefficient are each
    linear in |u| (:class:`~launchopt.params.Distortion`); A_ref is kept.

    Open-envelope heat balance (constant pressure, hot air leaving or entering
    through the mouth): dT_g/dt = (eta q P - U S (T_g - T_a) - eps sigma S (T_g^4 - T_a^4)) / (m_g c_p).
    Volume changes from distortion are taken not to change T_g (air squeezed
    out leaves at T_g; cold-air ingestion on re-inflation is neglected).
    Fuel: d m_fuel / dt = q P / H (P: installed rated power, H: heating value).
    """
    parameter_names = BASE_PARAMETER_NAMES + wind_profiles.parameter_names(options.wind_structure)
    state_names = STATE_NAMES + ((CLOCK,) if options.clock else ())
    x = ca.SX.sym("x", len(state_names))
    u = ca.SX.sym("u", len(CONTROL_NAMES))
    p = ca.SX.sym("p", len(parameter_names))
    state = dict(zip(state_names, ca.vertsplit(x)))
    par = dict(zip(parameter_names, ca.vertsplit(p)))
    y, xdot = _equations(state, u[0], par, options)
    rhs = ca.Function("rhs", [x, u, p], [ca.vertcat(*(xdot[name] for name in state_names))], ["x", "u", "p"], ["xdot"])
    out = ca.Function("outputs", [x, u, p], [ca.vertcat(*(y[name] for name in OUTPUT_NAMES))], ["x", "u", "p"], ["y"])
    return Model(
        rhs=rhs,
        outputs=out,
        options=options,
        state_names=state_names,
        control_names=CONTROL_NAMES,
        parameter_names=parameter_names,
        output_names=OUTPUT_NAMES,
    )
