"""Frozen, validated parameter dataclasses in SI units.

Nothing here knows about YAML or units: :mod:`launchopt.scenario` converts a
file into these objects, and every other module takes them as they are. Each
dataclass checks its own ranges and raises :class:`~launchopt.errors.ParameterError`
naming the field, so the YAML layer can map the field back to a key path.

:class:`Scenario` and :func:`check_physical_bounds` add the physical bounds
that need several sections, over the heights the flight can reach (README,
"Physical bounds"): the wind from the release height to the ceiling, the
distortion laws and the accelerations up to the largest slip speed those
winds allow, and the name's length.
"""

from __future__ import annotations

import functools
import math
import numbers
import os
from dataclasses import dataclass, field
from enum import Enum

import numpy as np

from .atmosphere import air_density, density_altitude, pressure_altitude
from .constants import GAS_CONSTANT_AIR, STANDARD_GRAVITY
from .contact import damping_ratio_for_restitution
from .errors import ParameterError, ParameterTypeError, brief, printable
from .obstacles import ClearanceRequirement, Obstacle
from .checks import interval_text
from .registry import Fit, check_fields, choice, fields_pass, parameters, quantity, structured, whole
from .settings import Method, OptimizeSettings  # noqa: F401 - Method lives in settings (the CLI's --method needs no CasADi)
from .wind import MAX_WIND_SPEED, Wind, WindProfile, speed_columns, speed_range, speed_samples, time_varying_range

_damping_ratio = functools.lru_cache(maxsize=256)(damping_ratio_for_restitution)

__all__ = [
    "Balloon",
    "Site",
    "WindProfile",
    "Wind",
    "Launch",
    "Method",
    "SimulationSettings",
    "Scenario",
    "ThermalModel",
    "Thermal",
    "Burn",
    "Burners",
    "Distortion",
    "AfterContact",
    "Ground",
    "check_physical_bounds",
    "require_scenario",
    "require_number",
]


#: The equatorial diameter lies between these multiples of the diameter of the sphere of the
#: envelope's volume, (6 V / pi)^(1/3). A natural-shape envelope, V = 0.5-0.8 D^3, is 0.87-1.0
#: times it (case U's 18 m for 3,000 m^3: 1.005). Half is a cylinder 5.3 diameters tall, twice an
#: ellipsoid an eighth as thick as it is wide: beyond any envelope flown, special shapes included.
DIAMETER_TO_SPHERE = (0.5, 2.0)
#: Least inert mass per envelope area: the fabric alone. 5 g/m^2 is a quarter of a sky lantern's
#: tissue paper (about 20 g/m^2) and under a tenth of the coated ripstop nylon of hot-air envelopes
#: (50-65 g/m^2), taken over the least area that holds the volume, the sphere's
#: (pi^(1/3) (6 V)^(2/3); the isoperimetric inequality). [kg/m^2]
MIN_FABRIC_AREAL_MASS = 0.005
#: Greatest inert mass per envelope volume: the densest air of the Site range (110 kPa, 200 K:
#: 1.92 kg/m^3) rounded up; a heavier balloon could not lift even with a vacuum inside. [kg/m^3]
MAX_INERT_MASS_PER_VOLUME = 2.0


def sphere_diameter(volume: float) -> float:
    """Diameter of the sphere of ``volume``, (6 V / pi)^(1/3). [m]"""
    return (6.0 * volume / math.pi) ** (1.0 / 3.0)


@dataclass(frozen=True)
class Balloon:
    """Envelope geometry, inert mass and aerodynamic coefficients (paper Eqs. 1-4).

    Besides each field's range, the diameter must fit the volume
    (:data:`DIAMETER_TO_SPHERE`) and the inert mass must be at least the
    lightest fabric over the sphere's area (:data:`MIN_FABRIC_AREAL_MASS`) and
    at most :data:`MAX_INERT_MASS_PER_VOLUME` per m^3.
    """

    envelope_volume: float = quantity(unit="m^3", low=0.0, high=1.0e6, low_open=True, symbol="envelope_volume",
                                      doc="Envelope volume V_B.")
    inert_mass: float = quantity(unit="kg", low=0.0, high=1.0e5, low_open=True, symbol="inert_mass", fit=Fit(10.0, 1.0e5, typical=100.0),
                                 doc="Inert mass m_B: envelope, basket, burners, fuel, crew.")
    envelope_diameter: float = quantity(unit="m", low=0.0, high=300.0, low_open=True, symbol="envelope_diameter",
                                        doc="Equatorial diameter D_e; A_ref = pi D_e^2 / 4.")
    lift_coefficient: float = quantity(unit="", low=0.0, high=5.0, symbol="lift_coefficient", fit=Fit(0.0, 3.0, typical=0.25),
                                       doc="Envelope-top lift coefficient C_L.")
    drag_coefficient_lateral: float = quantity(unit="", low=0.0, high=5.0, symbol="drag_coefficient_lateral",
                                               fit=Fit(0.01, 5.0, typical=0.5), doc="Lateral (horizontal) drag coefficient C_Dx.")
    drag_coefficient_vertical: float = quantity(unit="", low=0.0, high=5.0, symbol="drag_coefficient_vertical",
                                                fit=Fit(0.01, 5.0, typical=0.5), doc="Vertical drag coefficient C_Dz.")
    virtual_mass_coefficient: float = quantity(unit="", low=0.0, high=2.0, symbol="virtual_mass_coefficient",
                                               fit=Fit(0.0, 2.0, typical=0.5), doc="Virtual-mass coefficient C_vm.")

    def __post_init__(self):
        check_fields(self)
        self._check_proportions()

    @classmethod
    def passing(cls, changed) -> np.ndarray | None:
        """``__post_init__`` on many balloons at once (field -> values): True where one passes; False is no verdict.

        Only balloons that change none of the fields ``_check_proportions`` reads (its answer is the base's): None else.
        """
        if set(changed) & {"envelope_volume", "envelope_diameter", "inert_mass"}:
            return None
        return fields_pass(cls, changed)

    def _check_proportions(self) -> None:
        volume, sphere = self.envelope_volume, sphere_diameter(self.envelope_volume)
        low, high = (factor * sphere for factor in DIAMETER_TO_SPHERE)
        if not low <= self.envelope_diameter <= high:
            raise ParameterError(
                "envelope_diameter",
                f"expected an equatorial diameter in [{low:.3g}, {high:.3g}] m for a {volume:.4g} m^3 envelope "
                f"(half to twice the {sphere:.3g}-m sphere of that volume), got {self.envelope_diameter:.4g} m",
            )
        fabric = MIN_FABRIC_AREAL_MASS * math.pi * sphere**2
        heaviest = MAX_INERT_MASS_PER_VOLUME * volume
        if fabric > heaviest:  # below about 1.8 cm^3 the fabric alone outweighs the heaviest inert mass
            smallest = (MIN_FABRIC_AREAL_MASS * math.pi ** (1.0 / 3.0) * 6.0 ** (2.0 / 3.0) / MAX_INERT_MASS_PER_VOLUME) ** 3
            raise ParameterError(
                "envelope_volume",
                f"expected an envelope of at least {smallest:.3g} m^3 (below it {1000 * MIN_FABRIC_AREAL_MASS:g} g/m^2 of fabric "
                f"weighs more than {MAX_INERT_MASS_PER_VOLUME:g} kg/m^3), got {volume:.3g} m^3",
            )
        if not fabric <= self.inert_mass <= heaviest:
            raise ParameterError(
                "inert_mass",
                f"expected an inert mass in [{fabric:.3g}, {heaviest:.3g}] kg for a {volume:.4g} m^3 envelope "
                f"(at least {1000 * MIN_FABRIC_AREAL_MASS:g} g/m^2 of fabric over the sphere's {math.pi * sphere**2:.3g} m^2, "
                f"at most {MAX_INERT_MASS_PER_VOLUME:g} kg/m^3), got {self.inert_mass:.4g} kg",
            )

    @property
    def reference_area(self) -> float:
        """Equatorial cross-section A_ref = pi D^2 / 4 (paper Eq. 4). [m^2]"""
        return math.pi * self.envelope_diameter**2 / 4.0


@dataclass(frozen=True)
class Site:
    """Ambient air at the launch site, held constant over the launch (as in the paper)."""

    # The file gives pressure or pressure_altitude (launchopt.schema.FILE_KEYS); temperature defaults to ISA's there.
    pressure: float = quantity(unit="Pa", low=5.0e3, high=1.1e5, symbol="ambient_pressure", required=False,
                               doc="Ambient static pressure p_a (or give pressure_altitude).")
    temperature: float = quantity(unit="K", low=200.0, high=340.0, symbol="ambient_temperature", required=False,
                                  doc="Ambient temperature T_a; default: ISA at the pressure altitude.")
    gravity: float = quantity(STANDARD_GRAVITY, "m/s^2", 9.7, 9.9, symbol="gravity", doc="Acceleration of gravity g.")
    gas_constant: float = quantity(GAS_CONSTANT_AIR, "J/(kg*K)", 250.0, 320.0, symbol="gas_constant", key=False,
                                   doc="Specific gas constant of air R (ICAO).")

    def __post_init__(self):
        check_fields(self)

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


class ThermalModel(str, Enum):
    """Envelope temperature model."""

    FROZEN = "frozen"  #: T_g constant (the paper's assumption for case U)
    OPEN_ENVELOPE = "open_envelope"  #: dT_g/dt = (Q_burner - Q_loss) / (m_g c_p)


#: Natural-shape envelope: wetted area S = coefficient V^(2/3); 6.73 makes 1,400 m^2 for
#: 3,000 m^3 (Morris 1975, quoted in the seed paper). A sphere would be 4.84.
NATURAL_SHAPE_AREA_COEFFICIENT = 1400.0 / 3000.0 ** (2.0 / 3.0)


@dataclass(frozen=True)
class Thermal:
    """Envelope heat balance (open envelope at ambient pressure, constant volume)."""

    model: ThermalModel = choice(ThermalModel, ThermalModel.FROZEN, doc="Envelope temperature model.")
    heat_loss_coefficient: float = quantity(0.0, "W/(m^2*K)", 0.0, 500.0, symbol="heat_loss_coefficient", fit=Fit(0.0, 100.0, typical=5.0),
                                            doc="Overall heat-transfer coefficient U.")
    envelope_area: float | None = quantity(None, "m^2", 0.0, 1.0e6, low_open=True, optional=True, symbol="envelope_area",
                                           rule=lambda s: s.thermal.area(s.balloon.envelope_volume),
                                           doc="Wetted area S; default: natural shape from the volume, 6.73 V^(2/3).")
    emissivity: float = quantity(0.0, "", 0.0, 1.0, symbol="emissivity", fit=Fit(0.0, 1.0, typical=0.5),
                                 doc="Effective emissivity of the radiation loss (0: off).")
    specific_heat: float = quantity(1005.0, "J/(kg*K)", 500.0, 2000.0, symbol="specific_heat", doc="c_p of the hot air.")
    never_exceed_temperature: float = quantity(393.15, "K", 300.0, 600.0, doc="Envelope limit (fabric), default 120 degC.")

    def __post_init__(self):
        check_fields(self)

    def area(self, envelope_volume: float) -> float:
        """Wetted area S: given, or the natural-shape estimate from the volume. [m^2]"""
        if self.envelope_area is not None:
            return self.envelope_area
        return NATURAL_SHAPE_AREA_COEFFICIENT * envelope_volume ** (2.0 / 3.0)


@dataclass(frozen=True)
class Burn:
    """One burn of a simulation schedule: ``burners`` burners at full power over [start, end)."""

    start: float = quantity(unit="s", low=0.0, high=3600.0, doc="Start of the burn after release.")
    end: float = quantity(unit="s", low=0.0, high=3600.0, doc="End of the burn, after its start.")
    burners: int = whole(1, 1, what="burners", doc="Burners burning at full power.")

    def __post_init__(self):
        check_fields(self)
        if self.end <= self.start:
            raise ParameterError("end", f"expected a burn end after its start {self.start:g} s, got {self.end:g} s")


@dataclass(frozen=True)
class Burners:
    """Installed burners and, for simulation, a burn schedule.

    The control q in [0, 1] is the fraction of the installed power
    ``count * power`` burning; fuel flow is q count power / heating value
    and the air receives q count power efficiency.
    """

    count: int = whole(0, 0, 8, what="burners", doc="Burners installed.")
    power: float = quantity(3.0e6, "W", 0.0, 2.0e7, low_open=True, symbol="burner_power", rule=lambda s: s.burners.installed_power,
                            doc="Rated heat release of one burner (the model's entry: count x power).")
    efficiency: float = quantity(1.0, "", 0.0, 1.0, low_open=True, symbol="burner_efficiency", fit=Fit(0.05, 1.0, typical=0.5),
                                 doc="Share of the heat release that heats the envelope air.")
    fuel_heating_value: float = quantity(46.42e6, "J/kg", 1.0e6, 1.5e8, low_open=True, symbol="fuel_heating_value",
                                         doc="Fuel net heating value (propane, seed paper).")
    schedule: tuple[Burn, ...] = structured((), doc="Simulation: burns in time order, no overlap, within the horizon.")

    def __post_init__(self):
        check_fields(self)
        if not isinstance(self.schedule, (tuple, list)):
            raise ParameterTypeError("schedule", f"expected a tuple of launchopt.params.Burn, got {type(self.schedule).__name__} {brief(self.schedule)}")
        for index, burn in enumerate(self.schedule):
            if not isinstance(burn, Burn):
                raise ParameterTypeError(
                    f"schedule[{index}]", f"expected a launchopt.params.Burn(start, end, burners), got {type(burn).__name__} {brief(burn)}"
                )
        object.__setattr__(self, "schedule", tuple(self.schedule))  # frozen: a list given is kept as a tuple
        for index, burn in enumerate(self.schedule):
            if burn.burners > self.count:
                raise ParameterError(f"schedule[{index}].burners", f"expected at most the {self.count} installed burners, got {burn.burners}")
            if index and burn.start < self.schedule[index - 1].end:
                raise ParameterError(
                    f"schedule[{index}].start",
                    f"expected burns in time order without overlap: starts at {burn.start:g} s, before the previous burn ends at {self.schedule[index - 1].end:g} s",
                )

    @property
    def installed_power(self) -> float:
        """count * power. [W]"""
        return self.count * self.power

    def fraction(self, t0: float, t1: float) -> float:
        """Mean burner fraction q over [t0, t1] of the schedule. [-]"""
        if self.count == 0 or t1 <= t0:
            return 0.0
        burning = sum(b.burners * max(0.0, min(b.end, t1) - max(b.start, t0)) for b in self.schedule)
        return burning / (self.count * (t1 - t0))


@dataclass(frozen=True)
class Distortion:
    """Envelope distortion and enhanced cooling, linear in the slip speed |u| (paper section 2).

    V = V_0 (1 - volume_loss_per_slip |u|); C_Dx = C_Dx0 + lateral_drag_per_slip |u|;
    C_Dz = C_Dz0 + vertical_drag_per_slip |u|; C_L = C_L0 + lift_per_slip |u|;
    U = U_0 + heat_loss_per_slip |u|. All zero: an undistorted envelope.
    """

    volume_loss_per_slip: float = quantity(0.0, "s/m", 0.0, 0.1, symbol="volume_loss_per_slip", fit=Fit(0.0, 0.1, typical=0.02),
                                           doc="V = V_0 (1 - k |u|).")
    lateral_drag_per_slip: float = quantity(0.0, "s/m", -1.0, 1.0, symbol="lateral_drag_per_slip", fit=Fit(-1.0, 1.0, typical=0.02),
                                            doc="C_Dx = C_Dx0 + k |u|.")
    vertical_drag_per_slip: float = quantity(0.0, "s/m", -1.0, 1.0, symbol="vertical_drag_per_slip", fit=Fit(-1.0, 1.0, typical=0.02),
                                             doc="C_Dz = C_Dz0 + k |u|.")
    lift_per_slip: float = quantity(0.0, "s/m", -1.0, 1.0, symbol="lift_per_slip", fit=Fit(-1.0, 1.0, typical=0.02),
                                    doc="C_L = C_L0 + k |u|.")
    heat_loss_per_slip: float = quantity(0.0, "J/(m^3*K)", 0.0, 100.0, symbol="heat_loss_per_slip", fit=Fit(0.0, 100.0, typical=1.0),
                                         doc="U = U_0 + k |u| (W/(m^2 K) per m/s).")

    @classmethod
    def case_d_defaults(cls) -> "Distortion":
        """The documented defaults: a least-squares fit to the paper's printed case-D figures.

        The paper prints no distortion law. ``scripts/calibrate_case_d.py``
        fits these five coefficients to all of its printed case-D figures at
        once (first contact ~192 m, excess lift back above zero ~25 s,
        aerodynamic lift ~175 N and lateral drag below 600 N at 10 s, ~300 m
        and about launch height at 60 s), with the ground's restitution 0.05.
        The launch is marginal: 1e-4 s/m more or less volume loss moves the
        first contact by ~20 m or removes it, so the values are given to five
        digits. README, "Case D", lists each figure's residual.
        """
        return cls(
            volume_loss_per_slip=0.034102,
            lateral_drag_per_slip=0.025055,
            vertical_drag_per_slip=0.01001,
            lift_per_slip=0.001442,
            heat_loss_per_slip=0.037147,
        )

    def __post_init__(self):
        check_fields(self)


class AfterContact(str, Enum):
    """What a simulation does at ground contact after lift-off."""

    CONTINUE = "continue"  #: go on with the ground model (the balloon may rebound)
    STOP = "stop"  #: end the simulation at the first contact


@dataclass(frozen=True)
class Ground:
    """Penalty ground model: below z = 0 a clipped spring-damper pushes the basket up.

    Per unit inertial mass the ground acceleration is max(0, -omega^2 z - 2 zeta omega v_z),
    omega = 2 pi natural_frequency, and basket friction decelerates the ground speed by
    friction_coefficient times it. The damping ratio zeta is derived from the stated
    ``restitution`` for the clipped law (:mod:`launchopt.contact`): the default 0.05 needs
    zeta = 1.945 (the unclipped textbook formula would give 0.7, which the clipped law
    turns into a restitution of 0.21). At 2 Hz the basket sinks a few centimetres per m/s
    of impact speed.
    """

    after_contact: AfterContact = choice(AfterContact, AfterContact.CONTINUE, doc="What a touchdown after lift-off does.")
    natural_frequency: float = quantity(2.0, "Hz", 0.1, 20.0, symbol="ground_frequency", doc="Of the spring-damper under the basket.")
    # The model's entry is the damping ratio that gives this restitution (launchopt.contact).
    restitution: float = quantity(0.05, "", 0.001, 0.9, symbol="ground_damping_ratio", rule=lambda s: s.ground.damping_ratio,
                                  doc="Rebound / impact speed of the contact law alone.")
    friction_coefficient: float = quantity(0.5, "", 0.0, 2.0, symbol="ground_friction", doc="Basket friction on the ground speed in contact.")

    def __post_init__(self):
        check_fields(self)

    @property
    def damping_ratio(self) -> float:
        """zeta of the clipped spring-damper that rebounds with ``restitution``. [-]"""
        return _damping_ratio(self.restitution)


@dataclass(frozen=True)
class Launch:
    """State of the balloon at release (t = 0)."""

    # Estimable as initial states (launchopt fit's initial_<field>): no model symbol, a state at release.
    envelope_temperature: float = quantity(unit="K", low=200.0, high=600.0, fit=Fit(250.0, 600.0, typical=5.0, relative=False),
                                           doc="Mean hot-air temperature T_g at release; not below ambient.")
    height: float = quantity(0.0, "m", 0.0, 5000.0, fit=Fit(0.0, 5000.0, typical=1.0, relative=False), doc="Height of the release above the ground z_0.")
    vertical_speed: float = quantity(0.0, "m/s", -20.0, 20.0, fit=Fit(-20.0, 20.0, typical=0.5, relative=False), doc="Vertical speed at release v_z0.")
    ground_speed: float = quantity(0.0, "m/s", -60.0, 60.0, fit=Fit(-60.0, 60.0, typical=1.0, relative=False), doc="Horizontal ground speed at release v_x0.")
    distance: float = quantity(0.0, "m", -1.0e5, 1.0e5, doc="Downwind distance at release x_0.")

    def __post_init__(self):
        check_fields(self)

    @classmethod
    def passing(cls, changed) -> np.ndarray | None:
        """``__post_init__`` on many launches at once (field -> values): True where one passes; False is no verdict."""
        return fields_pass(cls, changed)


@dataclass(frozen=True)
class SimulationSettings:
    """How to integrate: horizon, method, step and tolerances.

    With ``auto`` (YAML ``duration: auto``) the flight lasts until the balloon
    passes the far edge of the last obstacle, plus ``tail``; ``duration`` is
    then the cap (YAML ``max_duration``, default 600 s), and a flight that has
    not passed the obstacle by then ends there, ``not_reached``.
    """

    duration: float = quantity(60.0, "s", 0.0, 3600.0, low_open=True, words=("auto",),
                               doc="Simulated time after release (auto: until the last obstacle is passed, plus tail).")
    method: Method = choice(Method, Method.CVODES, doc="Integration method.")
    step: float = quantity(0.1, "s", 1e-4, 10.0, doc="Fixed step (rk*, euler) and output sampling (all methods).")
    rtol: float = quantity(1e-9, "", 1e-14, 1e-2, doc="Relative tolerance of cvodes.")
    atol: float = quantity(1e-9, "", 1e-14, 1e-2, doc="Absolute tolerance of cvodes (states in SI).")
    auto: bool = False  #: end the flight once the last obstacle is passed (plus ``tail``); the file's ``duration: auto``
    tail: float = quantity(0.0, "s", 0.0, 3600.0, doc="duration auto: time flown after passing the last obstacle.")
    max_height: float | None = quantity(
        None, "m", 0.0, 20000.0, low_open=True, optional=True,
        doc="Ceiling: the highest basket height the flight is taken to reach, up to which the physical bounds are checked; "
        "default: 2 km above the release.",
    )

    def __post_init__(self):
        if not isinstance(self.auto, bool):
            raise ParameterError("duration", f"expected a time or auto, got {self.auto!r}")
        check_fields(self)
        if self.step > self.duration:
            raise ParameterError("step", f"expected a step no longer than the duration {self.duration:g} s, got {self.step:g} s")
        if self.duration / self.step > 1_000_000:
            raise ParameterError("step", f"expected at most 1e6 steps, got duration/step = {self.duration / self.step:.3g}")

    @property
    def n_steps(self) -> int:
        """Number of output intervals: duration / step, rounded up."""
        return max(1, math.ceil(self.duration / self.step - 1e-9))


#: Ceiling of the flight above the release height without ``simulation.max_height``. [m]
DEFAULT_CEILING_ABOVE_RELEASE = 2000.0
#: Greatest acceleration, in g, at release and at the largest slip speed the winds allow. A
#: certified envelope carries a limit load factor of 1.4 (14 CFR 31.23) times a safety factor of
#: 5 (CS 31HB.25): 7 g breaks it; the model's rigid envelope with constant coefficients means
#: nothing beyond. Case U released into the 60-m/s wind bound: 8 g.
MAX_ACCELERATION_G = 10.0
#: Longest scenario name, in characters (control characters count as their escapes): names
#: are shown in titles and on the terminal; 200 fits a title line and any honest description.
MAX_NAME_LENGTH = 200


@dataclass(frozen=True)
class Scenario:
    """Everything that defines one launch; built by :func:`launchopt.load_scenario`.

    Besides the sections' own checks, the wind is bounded
    (:data:`MAX_WIND_SPEED`) over the heights the flight can reach, from the
    release height to :attr:`ceiling`, and so is the volume loss of distortion
    up to the largest slip speed those winds allow (:attr:`largest_slip`);
    :func:`check_physical_bounds` adds the bounds that read the balloon.
    ``name`` is at most :data:`MAX_NAME_LENGTH` characters, its control
    characters kept as escapes (:func:`launchopt.errors.printable`).
    """

    balloon: Balloon
    site: Site
    wind: Wind
    launch: Launch
    simulation: SimulationSettings = field(default_factory=SimulationSettings)
    thermal: Thermal = field(default_factory=Thermal)
    burners: Burners = field(default_factory=Burners)
    distortion: Distortion = field(default_factory=Distortion)
    ground: Ground = field(default_factory=Ground)
    obstacles: tuple[Obstacle, ...] = ()
    optimize: OptimizeSettings | None = None  #: the ``optimize:`` block, if any
    name: str = "unnamed scenario"
    source: str | None = None  #: File the scenario was read from, if any.

    @property
    def clearance(self) -> ClearanceRequirement:
        """The obstacles with the optimisation's clearance margin (0 without an optimize block)."""
        margin = self.optimize.clearance_margin if self.optimize is not None else 0.0
        return ClearanceRequirement(tuple(self.obstacles), margin)

    @property
    def end_distance(self) -> float | None:
        """Downwind end of the last obstacle, where an ``auto`` flight ends (None without obstacles). [m]"""
        return max((o.far_edge for o in self.obstacles), default=None)

    @property
    def ceiling(self) -> float:
        """The highest basket height the flight is taken to reach: ``simulation.max_height``, or 2 km above the release. [m]"""
        return _ceiling(self.launch, self.simulation)

    @property
    def wind_extremes(self) -> tuple[tuple[float, float], tuple[float, float]]:
        """(height, speed) of the least and of the greatest wind from the release height to the ceiling, gusts included. [m], [m/s]"""
        (low_height, least), (high_height, greatest) = speed_range(self.wind, self.launch.height, self.ceiling)
        lull, gust = time_varying_range(self.wind, self.simulation.duration, self.simulation.step)
        return (low_height, least + lull), (high_height, greatest + gust)

    @property
    def largest_slip(self) -> float:
        """A bound on the slip speed |u| over the flight below the ceiling (:func:`_largest_slip`). [m/s]"""
        return _largest_slip(self.wind_extremes, self.launch)

    #: The cross-section checks ``__post_init__`` runs, in order (simulate_many runs on a point only
    #: those that read a section it changes: launchopt.studies.points).
    CHECKS = ("_check_name", "_check_plan", "_check_bounds")

    #: (check, its twin) for the checks of CHECKS with a twin judging many points at once (simulate_many:
    #: launchopt.studies.points).
    CHECKS_ON_COLUMNS = (("_check_bounds", "_bounds_pass"),)

    def __post_init__(self):
        for check in self.CHECKS:
            getattr(self, check)()

    def _check_plan(self) -> None:
        """The obstacles (sorted, not overlapping, distinct names), an ``auto`` horizon's obstacles, the burns within the horizon."""
        self.clearance  # noqa: B018 - validates: sorted, not overlapping, distinct names
        if self.simulation.auto and not self.obstacles:
            raise ParameterError("simulation.duration", "duration: auto runs until the last obstacle is passed, but there are no obstacles; give a time")
        for burn in self.burners.schedule:
            if burn.end > self.simulation.duration + 1e-9:
                raise ParameterError(
                    "burners.schedule",
                    f"expected burns within the {self.simulation.duration:g}-s horizon, got one ending at {burn.end:g} s",
                )

    def _check_bounds(self) -> None:
        """The wind up to the ceiling, the distortion's volume loss at the largest slip, the envelope at or above ambient."""
        # Never balloon, thermal or ground here: simulate_many's points that change only those skip
        # these checks (studies/points.py); the bounds that read them are check_physical_bounds.
        launch, site, distortion = self.launch, self.site, self.distortion
        largest_slip = _largest_slip(_extremes(_check_wind(self.wind, launch, self.simulation)), launch)
        if distortion.volume_loss_per_slip * largest_slip > 0.5:
            raise ParameterError(
                "distortion.volume_loss_per_slip",
                f"expected a volume loss below 50 % at the largest slip speed {largest_slip:.2f} m/s, "
                f"got {100 * distortion.volume_loss_per_slip * largest_slip:.0f} %",
            )
        if launch.envelope_temperature < site.temperature:
            raise ParameterError(
                "envelope_temperature",
                f"expected an envelope temperature at or above ambient ({site.temperature:.2f} K), "
                f"got {launch.envelope_temperature:.2f} K",
            )

    def _bounds_pass(self) -> np.ndarray | bool | None:
        """:meth:`_check_bounds` on many points at once: the scenario's wind and launch fields arrays (an entry a point).

        True where every bound holds, with a margin of 1e-9 relative where a
        profile's function of numpy may differ from the scalar's in the last
        bit (:func:`launchopt.wind.speed_columns`). False is no verdict: that
        point is checked by :meth:`_check_bounds`, which gives the message.
        None: not judged here (gusts, turbulence, a release height or a
        profile that varies per point): every point is checked one by one.
        """
        wind, launch, site, distortion = self.wind, self.launch, self.site, self.distortion
        release, ceiling = launch.height, _ceiling(launch, self.simulation)
        if wind.gusts or wind.turbulence is not None or np.ndim(release) or np.ndim(ceiling) or ceiling < release:
            return None
        speeds = speed_columns(wind, release, ceiling)
        if speeds is None:
            return None
        margin = 1.0 - 1e-9
        least, greatest = speeds.min(axis=0), speeds.max(axis=0)
        # _largest_slip's max(speeds) - min(speeds) of (least, greatest, 0, ground speed), point by point
        largest_slip = (np.maximum(np.maximum(least, greatest), np.maximum(0.0, launch.ground_speed))
                        - np.minimum(np.minimum(least, greatest), np.minimum(0.0, launch.ground_speed)))
        with np.errstate(invalid="ignore"):
            return ((np.abs(speeds).max(axis=0) <= margin * MAX_WIND_SPEED)
                    & (distortion.volume_loss_per_slip * largest_slip <= margin * 0.5)
                    & (launch.envelope_temperature >= site.temperature))

    def _check_name(self) -> None:
        name = self.name
        if not isinstance(name, str) or not name.strip():
            raise ParameterError("name", f"expected a non-empty text, got {brief(name)}")
        shown = printable(name)
        if len(shown) > MAX_NAME_LENGTH:
            raise ParameterError(
                "name", f"expected a name of at most {MAX_NAME_LENGTH} characters (control characters count as their escapes), got {len(shown)}"
            )
        if shown is not name:
            object.__setattr__(self, "name", shown)


# The scenario's physical bounds take the sections as arguments: simulate_many runs them on a view
# of the base scenario for every point, where each attribute read costs a lookup.
def _ceiling(launch: Launch, simulation: SimulationSettings) -> float:
    given = simulation.max_height
    return launch.height + DEFAULT_CEILING_ABOVE_RELEASE if given is None else given


def _largest_slip(extremes, launch: Launch) -> float:
    """A bound on |u| from the wind's extremes below the ceiling and the release ground speed. [m/s]

    The ground speed moves only toward the wind at the balloon's height (drag)
    or toward 0 (ground friction), so it stays between the least and the
    greatest of those winds, 0 and the release ground speed; so does the wind,
    and |u| = |w - v_x| is at most their span.
    """
    (_, least), (_, greatest) = extremes
    speeds = (least, greatest, 0.0, launch.ground_speed)
    return max(speeds) - min(speeds)


def _extremes(samples):
    return min(samples, key=lambda hw: hw[1]), max(samples, key=lambda hw: hw[1])


def _check_wind(wind: Wind, launch: Launch, simulation: SimulationSettings):
    """The wind sampled from the release height (first) to the ceiling, every sample at most MAX_WIND_SPEED.

    With gusts or turbulence, each height's steady wind plus their least and
    their greatest (:func:`launchopt.wind.time_varying_range`) over the horizon,
    after the steady samples (the first is still the release's steady wind).
    """
    release, ceiling = launch.height, _ceiling(launch, simulation)
    if ceiling < release:
        raise ParameterError("simulation.max_height", f"expected a ceiling at or above the release height {release:g} m, got {ceiling:g} m")
    samples = speed_samples(wind, release, ceiling)
    lull, gust = time_varying_range(wind, simulation.duration, simulation.step) if wind.gusts or wind.turbulence is not None else (0.0, 0.0)
    if lull or gust:
        samples = samples + tuple((h, w + change) for h, w in samples for change in (lull, gust))
    height, speed = max(samples, key=lambda hw: abs(hw[1]))
    if abs(speed) > MAX_WIND_SPEED:
        varying = " with its gusts" if lull or gust else ""
        raise ParameterError(
            "wind",
            f"expected a wind of at most {MAX_WIND_SPEED:g} m/s at every height the flight can reach ({release:g} to "
            f"{ceiling:g} m; simulation.max_height sets the ceiling), got {speed:.3g} m/s at {height:.4g} m "
            f"({wind.profile.value} profile{varying})",
        )
    return samples


def check_physical_bounds(scenario: Scenario) -> None:
    """The physical bounds of a scenario that read its balloon, besides Scenario's own checks.

    Each distortion law within its quantity's range up to the largest slip
    speed, and the accelerations at release and at that slip at most
    :data:`MAX_ACCELERATION_G`. Run where a scenario is read
    (:func:`launchopt.scenario.scenario_from_dict`, so every file and every
    study point); not in ``Scenario.__post_init__``, so that the points of
    :func:`launchopt.simulate_many` that change only balloon coefficients keep
    skipping the cross-section checks.

    Raises
    ------
    ParameterError
        Naming the key path (``distortion.lift_per_slip``, ``balloon``).
    """
    launch = scenario.launch
    samples = _check_wind(scenario.wind, launch, scenario.simulation)
    largest_slip = _largest_slip(_extremes(samples), launch)
    _check_distortion_laws(scenario.balloon, scenario.thermal, scenario.distortion, largest_slip)
    release_slip = abs(samples[0][1] - launch.ground_speed)
    _check_accelerations(scenario.balloon, scenario.site, launch, scenario.distortion, release_slip, largest_slip)


@functools.lru_cache(maxsize=None)
def _declared(cls: type, name: str):
    """The registry's Parameter of the field ``name`` of ``cls``."""
    return dict(parameters(cls))[name]


def _check_distortion_laws(balloon: Balloon, thermal: Thermal, d: Distortion, largest_slip: float) -> None:
    """Each distortion law, linear in |u|, within its quantity's range from |u| = 0 to the largest slip."""
    laws = (  # (law, symbol, the quantity's section and field, whose declared range the law must keep)
        ("lateral_drag_per_slip", "C_Dx", balloon, "drag_coefficient_lateral"),
        ("vertical_drag_per_slip", "C_Dz", balloon, "drag_coefficient_vertical"),
        ("lift_per_slip", "C_L", balloon, "lift_coefficient"),
        ("heat_loss_per_slip", "U", thermal, "heat_loss_coefficient"),
    )
    for name, symbol, section, field_name in laws:
        slope, spec = getattr(d, name), _declared(type(section), field_name)
        value = getattr(section, field_name) + slope * largest_slip
        if slope and not spec.contains(value):
            raise ParameterError(
                f"distortion.{name}",
                f"expected {symbol} + k |u| in {interval_text(spec.low, spec.high)} up to the largest slip speed {largest_slip:.3g} m/s, got {value:.4g}",
            )


def _check_accelerations(balloon: Balloon, site: Site, launch: Launch, distortion: Distortion, release_slip: float, largest_slip: float) -> None:
    """The accelerations at release and at the largest slip, each at most MAX_ACCELERATION_G."""
    limit = MAX_ACCELERATION_G * site.gravity
    for slip, where in ((release_slip, "at release"), (largest_slip, "at the largest slip speed below the ceiling")):
        acceleration, mass = acceleration_at_slip(balloon, site, launch, distortion, slip)
        if acceleration > limit:
            raise ParameterError(
                "balloon",
                f"expected an acceleration of at most {MAX_ACCELERATION_G:g} g, got {acceleration / site.gravity:.3g} g "
                f"{where} (slip {slip:.3g} m/s; drag and lift over the {mass:.3g}-kg inertial mass)",
            )


def acceleration_at_slip(balloon: Balloon, site: Site, launch: Launch, distortion: Distortion, slip: float) -> tuple[float, float]:
    """|acceleration| of the balloon at slip speed ``slip``, at the release state otherwise, and its inertial mass.

    The model's Eqs. (1)-(4) (:func:`launchopt.model.build_model`) at one state off the ground,
    with the distortion laws at |u| = ``slip``; tests/test_physical_bounds.py compares it with
    the model's accel_x and accel_z. [m/s^2], [kg]
    """
    b, d = balloon, distortion
    volume = b.envelope_volume * max(0.5, 1.0 - d.volume_loss_per_slip * slip)
    rho_a = air_density(site.pressure, site.temperature, site.gas_constant)
    rho_g = air_density(site.pressure, launch.envelope_temperature, site.gas_constant)
    mass = rho_g * volume + b.virtual_mass_coefficient * rho_a * volume + b.inert_mass
    dynamic_area = 0.5 * rho_a * b.reference_area
    drag_lateral = dynamic_area * (b.drag_coefficient_lateral + d.lateral_drag_per_slip * slip) * slip * slip
    aero_lift = dynamic_area * (b.lift_coefficient + d.lift_per_slip * slip) * slip * slip
    vz = launch.vertical_speed
    drag_vertical = -dynamic_area * (b.drag_coefficient_vertical + d.vertical_drag_per_slip * slip) * vz * abs(vz)
    vertical = site.gravity * volume * (rho_a - rho_g) - b.inert_mass * site.gravity + aero_lift + drag_vertical
    return math.hypot(drag_lateral, vertical) / mass, mass


def require_scenario(value, function: str) -> None:
    """Raise TypeError unless ``value`` is a Scenario, naming ``function``'s argument and how to get one."""
    if isinstance(value, Scenario):
        return
    if isinstance(value, (str, os.PathLike)):
        hint = "; read the file with launchopt.load_scenario(path)"
    elif isinstance(value, dict):
        hint = "; build it from a dict with launchopt.scenario.scenario_from_dict(data)"
    else:
        hint = " (from launchopt.load_scenario)"
    raise TypeError(f"{function}: expected a launchopt.Scenario as 'scenario', got {type(value).__name__} {brief(value)}{hint}")


def require_number(value, function: str, argument: str, unit: str = "") -> None:
    """Raise TypeError unless ``value`` is None or a real number (a bool, a text or a list is not)."""
    if value is None or (isinstance(value, (int, float)) and not isinstance(value, bool)):
        return
    if isinstance(value, numbers.Real) and not isinstance(value, (bool, np.bool_)):  # numpy scalars
        return
    unit = f" [{unit}]" if unit else ""
    raise TypeError(f"{function}: expected a number{unit} or None as {argument!r}, got {type(value).__name__} {brief(value)}")
