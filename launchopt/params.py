"""Frozen, validated parameter dataclasses in SI units.

Nothing here knows about YAML or units: :mod:`launchopt.scenario` converts a
file into these objects, and every other module takes them as they are. Each
dataclass checks its own ranges and raises :class:`~launchopt.errors.ParameterError`
naming the field, so the YAML layer can map the field back to a key path.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from enum import Enum

from .atmosphere import air_density, density_altitude, pressure_altitude
from .constants import GAS_CONSTANT_AIR, STANDARD_GRAVITY
from .errors import ParameterError

__all__ = [
    "Balloon",
    "Site",
    "WindProfile",
    "Wind",
    "Launch",
    "Method",
    "SimulationSettings",
    "Scenario",
]


def _check(name: str, value: float, low: float, high: float, unit: str, *, low_open: bool = False) -> None:
    """Raise ParameterError unless ``value`` is a finite number in the range."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ParameterError(name, f"expected a number, got {value!r}")
    if not math.isfinite(value):
        raise ParameterError(name, f"expected a finite number, got {value!r}")
    below = value <= low if low_open else value < low
    if below or value > high:
        bracket = "(" if low_open else "["
        raise ParameterError(name, f"expected a value in {bracket}{low:g}, {high:g}] {unit}, got {value:g} {unit}")


@dataclass(frozen=True)
class Balloon:
    """Envelope geometry, inert mass and aerodynamic coefficients (paper Eqs. 1-4)."""

    envelope_volume: float  #: Envelope volume V_B. [m^3]
    inert_mass: float  #: Inert mass m_B: envelope, basket, burners, fuel, crew. [kg]
    envelope_diameter: float  #: Equatorial diameter D_e; A_ref = pi D_e^2 / 4. [m]
    lift_coefficient: float  #: Envelope-top lift coefficient C_L. [-]
    drag_coefficient_lateral: float  #: Lateral (horizontal) drag coefficient C_Dx. [-]
    drag_coefficient_vertical: float  #: Vertical drag coefficient C_Dz. [-]
    virtual_mass_coefficient: float  #: Virtual-mass coefficient C_vm. [-]

    def __post_init__(self):
        _check("envelope_volume", self.envelope_volume, 0.0, 1.0e6, "m^3", low_open=True)
        _check("inert_mass", self.inert_mass, 0.0, 1.0e5, "kg", low_open=True)
        _check("envelope_diameter", self.envelope_diameter, 0.0, 300.0, "m", low_open=True)
        _check("lift_coefficient", self.lift_coefficient, 0.0, 5.0, "")
        _check("drag_coefficient_lateral", self.drag_coefficient_lateral, 0.0, 5.0, "")
        _check("drag_coefficient_vertical", self.drag_coefficient_vertical, 0.0, 5.0, "")
        _check("virtual_mass_coefficient", self.virtual_mass_coefficient, 0.0, 2.0, "")

    @property
    def reference_area(self) -> float:
        """Equatorial cross-section A_ref = pi D^2 / 4 (paper Eq. 4). [m^2]"""
        return math.pi * self.envelope_diameter**2 / 4.0


@dataclass(frozen=True)
class Site:
    """Ambient air at the launch site, held constant over the launch (as in the paper)."""

    pressure: float  #: Ambient static pressure p_a. [Pa]
    temperature: float  #: Ambient temperature T_a. [K]
    gravity: float = STANDARD_GRAVITY  #: Acceleration of gravity g. [m/s^2]
    gas_constant: float = GAS_CONSTANT_AIR  #: Specific gas constant of air R. [J/(kg K)]

    def __post_init__(self):
        _check("pressure", self.pressure, 5.0e3, 1.1e5, "Pa")
        _check("temperature", self.temperature, 200.0, 340.0, "K")
        _check("gravity", self.gravity, 9.7, 9.9, "m/s^2")
        _check("gas_constant", self.gas_constant, 250.0, 320.0, "J/(kg K)")

    @property
    def density(self) -> float:
        """Ambient air density rho_a. [kg/m^3]"""
        return air_density(self.pressure, self.temperature, self.gas_constant)

    @property
    def pressure_altitude(self) -> float:
        """ISA pressure altitude of the site. [m]"""
        return pressure_altitude(self.pressure)

    @property
    def density_altitude(self) -> float:
        """ISA density altitude of the site. [m]"""
        return density_altitude(self.density)


class WindProfile(str, Enum):
    """Shape of the wind speed over height."""

    UNIFORM = "uniform"


@dataclass(frozen=True)
class Wind:
    """Horizontal wind at the envelope.

    ``uniform``: the speed ``speed`` at every height. Further profiles add
    their own fields; :mod:`launchopt.wind` turns a Wind into a symbolic w(z).
    """

    speed: float  #: Wind speed (uniform profile). [m/s]
    profile: WindProfile = WindProfile.UNIFORM

    def __post_init__(self):
        if not isinstance(self.profile, WindProfile):
            valid = ", ".join(p.value for p in WindProfile)
            raise ParameterError("profile", f"expected one of {valid}, got {self.profile!r}")
        _check("speed", self.speed, 0.0, 60.0, "m/s")


@dataclass(frozen=True)
class Launch:
    """State of the balloon at release (t = 0)."""

    envelope_temperature: float  #: Mean hot-air temperature T_g at release. [K]
    height: float = 0.0  #: Height of the release above the ground z_0. [m]
    vertical_speed: float = 0.0  #: Vertical speed at release v_z0. [m/s]
    ground_speed: float = 0.0  #: Horizontal ground speed at release v_x0. [m/s]
    distance: float = 0.0  #: Downwind distance at release x_0. [m]

    def __post_init__(self):
        _check("envelope_temperature", self.envelope_temperature, 200.0, 600.0, "K")
        _check("height", self.height, 0.0, 5000.0, "m")
        _check("vertical_speed", self.vertical_speed, -20.0, 20.0, "m/s")
        _check("ground_speed", self.ground_speed, -60.0, 60.0, "m/s")
        _check("distance", self.distance, -1.0e5, 1.0e5, "m")


class Method(str, Enum):
    """Integration method of a simulation."""

    CVODES = "cvodes"  #: SUNDIALS CVODES (BDF/Adams, adaptive), through CasADi
    RK4 = "rk4"  #: classical fourth-order Runge-Kutta, fixed step
    RK2 = "rk2"  #: second-order midpoint Runge-Kutta, fixed step (the paper's)
    EULER = "euler"  #: forward Euler, fixed step

    @classmethod
    def parse(cls, value: "str | Method") -> "Method":
        """Return the Method named ``value``; ValueError lists the valid names."""
        if isinstance(value, Method):
            return value
        try:
            return cls(str(value).lower())
        except ValueError:
            valid = ", ".join(m.value for m in cls)
            raise ParameterError("method", f"expected one of {valid}, got {value!r}") from None


@dataclass(frozen=True)
class SimulationSettings:
    """How to integrate: horizon, method, step and tolerances."""

    duration: float = 60.0  #: Simulated time after release. [s]
    method: Method = Method.CVODES
    step: float = 0.1  #: Fixed step (rk*, euler) and output sampling (all methods). [s]
    rtol: float = 1e-9  #: Relative tolerance of cvodes. [-]
    atol: float = 1e-9  #: Absolute tolerance of cvodes (states in SI). [-]

    def __post_init__(self):
        _check("duration", self.duration, 0.0, 3600.0, "s", low_open=True)
        if not isinstance(self.method, Method):
            raise ParameterError("method", f"expected a Method, got {self.method!r}")
        _check("step", self.step, 1e-4, 10.0, "s")
        if self.step > self.duration:
            raise ParameterError("step", f"expected a step no longer than the duration {self.duration:g} s, got {self.step:g} s")
        if self.duration / self.step > 1_000_000:
            raise ParameterError("step", f"expected at most 1e6 steps, got duration/step = {self.duration / self.step:.3g}")
        _check("rtol", self.rtol, 1e-14, 1e-2, "")
        _check("atol", self.atol, 1e-14, 1e-2, "")

    @property
    def n_steps(self) -> int:
        """Number of output intervals: duration / step, rounded up."""
        return max(1, math.ceil(self.duration / self.step - 1e-9))


@dataclass(frozen=True)
class Scenario:
    """Everything that defines one launch; built by :func:`launchopt.load_scenario`."""

    balloon: Balloon
    site: Site
    wind: Wind
    launch: Launch
    simulation: SimulationSettings = field(default_factory=SimulationSettings)
    name: str = "unnamed scenario"
    source: str | None = None  #: File the scenario was read from, if any.

    def __post_init__(self):
        if self.launch.envelope_temperature < self.site.temperature:
            raise ParameterError(
                "envelope_temperature",
                f"expected an envelope temperature at or above ambient ({self.site.temperature:.2f} K), "
                f"got {self.launch.envelope_temperature:.2f} K",
            )
