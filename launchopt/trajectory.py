"""The result of a simulation: a frozen :class:`Trajectory` and its summary."""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import Enum
from typing import Any, Mapping

import numpy as np

from .integrate.summary import flight_summary
from .params import Method, Scenario

__all__ = ["SimulationStatus", "GroundContact", "Trajectory"]


#: The final-state figures of a summary (``summary()["final"]``), in order.
_FINAL = ("time_s", "distance_m", "height_m", "slip_speed_m_s", "vertical_speed_m_s", "envelope_temperature_K", "fuel_kg")


class SimulationStatus(str, Enum):
    """How a simulation ended. All four are successful integrations."""

    COMPLETED = "completed"  #: reached the end of the flight without touching the ground after lift-off
    GROUND_CONTACT = "ground_contact"  #: touched the ground after lift-off (stopped there, or rebounded and went on)
    NO_LIFTOFF = "no_liftoff"  #: launch condition (Eq. 5) not met: the balloon stays on the ground
    NOT_REACHED = "not_reached"  #: duration auto: the last obstacle was not passed within the longest flight


@dataclass(frozen=True)
class GroundContact:
    """First touchdown after lift-off."""

    time: float  #: [s]
    distance: float  #: downwind distance at contact [m]
    vertical_speed: float  #: vertical speed at contact (negative: descending) [m/s]

    def as_dict(self) -> dict[str, float]:
        return {"time_s": self.time, "distance_m": self.distance, "vertical_speed_m_s": self.vertical_speed}


def _readonly(array: np.ndarray) -> np.ndarray:
    """A read-only float copy of ``array``; a float array that is read-only already is kept as it is (no copy)."""
    if isinstance(array, np.ndarray) and array.dtype == np.float64 and not array.flags.writeable:
        return array
    array = np.array(array, dtype=float)
    array.setflags(write=False)
    return array


def _first_sign_change(t: np.ndarray, y: np.ndarray) -> float | None:
    """Time of the first sign change of y after t[0], linearly interpolated."""
    sign = np.sign(y)
    for k in range(1, len(y)):
        if sign[k] != sign[k - 1] and sign[k - 1] != 0.0:
            return float(t[k - 1] + (t[k] - t[k - 1]) * y[k - 1] / (y[k - 1] - y[k]))
    return None


class _Derived:
    """A field given as its value, or as a zero-argument callable that computes it on first reading.

    A re-simulation whose derived quantities nobody may read (a study point's
    verification) passes callables; each is called once, when its field is
    first read, and the value kept in place of it. ``convert`` makes the
    stored value (a read-only array for ``outputs``); ``empty``, if given, is
    the field's default (a field without it is required).
    """

    def __init__(self, convert, empty=None):
        self.convert, self.empty = convert, empty

    def __set_name__(self, owner, name):
        self.slot = f"_{name}"

    def __get__(self, obj, owner=None):
        if obj is None:
            if self.empty is None:
                raise AttributeError(self.slot)  # no default: the field stays required
            return None  # the default, turned into empty() by __set__
        value = obj.__dict__[self.slot]
        if callable(value):
            value = self.convert(value())
            obj.__dict__[self.slot] = value
        return value

    def __set__(self, obj, value):
        if value is None and self.empty is not None:
            value = self.empty()
        obj.__dict__[self.slot] = value if callable(value) else self.convert(value)


@dataclass(frozen=True)
class Trajectory:
    """A simulated launch, sampled in time, all arrays in SI.

    ``states[k]`` and ``outputs[k]`` belong to time ``t[k]``, ``controls[k]``
    to the step that starts there;
    the names of their columns are ``state_names``, ``control_names`` and
    ``output_names`` (see :mod:`launchopt.model`).
    """

    t: np.ndarray
    states: np.ndarray = _Derived(_readonly)  #: or a callable computing it on first reading (see state)
    controls: np.ndarray
    outputs: np.ndarray = _Derived(_readonly)  #: or a callable computing it on first reading (see _Derived)
    state_names: tuple[str, ...]
    control_names: tuple[str, ...]
    output_names: tuple[str, ...]
    scenario: Scenario
    method: Method
    step: float
    status: SimulationStatus
    message: str
    ground_contacts: tuple[GroundContact, ...] = ()
    closed_form: Mapping[str, Any] = _Derived(dict, empty=dict)  #: or a callable computing it on first reading

    def __post_init__(self):
        for name in ("t", "controls"):
            object.__setattr__(self, name, _readonly(getattr(self, name)))

    # -- access by name -------------------------------------------------
    def state(self, name: str) -> np.ndarray:
        """Samples of the state ``name``. [SI]

        ``states`` given as a callable with a ``column(index)`` method and not read yet: that
        column alone (the same numbers), the others still not computed.
        """
        index = self.state_names.index(name)
        pending = self.__dict__["_states"]
        if callable(pending) and hasattr(pending, "column"):
            return pending.column(index)
        return self.states[:, index]

    def output(self, name: str) -> np.ndarray:
        """Samples of the derived quantity ``name``. [SI]"""
        return self.outputs[:, self.output_names.index(name)]

    @property
    def x(self) -> np.ndarray:
        """Downwind distance. [m]"""
        return self.state("x")

    @property
    def u(self) -> np.ndarray:
        """Slip speed w - v_x. [m/s]"""
        return self.state("u")

    @property
    def z(self) -> np.ndarray:
        """Height above the ground. [m]"""
        return self.state("z")

    @property
    def vz(self) -> np.ndarray:
        """Vertical speed. [m/s]"""
        return self.state("vz")

    @property
    def ground_contact(self) -> GroundContact | None:
        """The first touchdown after lift-off, or None."""
        return self.ground_contacts[0] if self.ground_contacts else None

    @property
    def Tg(self) -> np.ndarray:
        """Mean envelope (hot-air) temperature. [K]"""
        return self.state("Tg")

    @property
    def fuel_mass(self) -> np.ndarray:
        """Propane burnt since release. [kg]"""
        return self.state("fuel_mass")

    @property
    def burner_fraction(self) -> np.ndarray:
        """Burner fraction q of the step starting at each sample. [-]"""
        return self.controls[:, self.control_names.index("burner_fraction")]

    @property
    def lifted_off(self) -> bool:
        return self.status is not SimulationStatus.NO_LIFTOFF

    # -- summary ----------------------------------------------------------
    def summary(self) -> dict[str, Any]:
        """The figures of the launch as a JSON-ready dict (SI; keys carry units)."""
        cf = self.closed_form
        t = self.t
        out: dict[str, Any] = {
            "scenario": self.scenario.name,
            "method": self.method.value,
            "status": self.status.value,
            "message": self.message,
            "lifted_off": self.lifted_off,
            "step_s": self.step,
            "wind_speed_m_s": float(self.output("wind_speed")[0]),
            "ambient_density_kg_m3": cf["ambient_density"],
            "pressure_altitude_m": self.scenario.site.pressure_altitude,
            "density_altitude_m": self.scenario.site.density_altitude,
            "half_time_s": cf["half_time"],
            "half_time_distance_m": cf["half_time_distance"],
            # At release, from the model (Eq. 12, aerodynamic lift, Eq. 5 with the distorted
            # coefficients when there is distortion; equal to the closed forms otherwise).
            "static_lift_N": float(self.output("static_lift")[0]),
            "inert_weight_N": float(self.output("inert_weight")[0]),
            "initial_aero_lift_N": float(self.output("aero_lift")[0]),
            "launch_condition_met": bool(self.output("excess_lift")[0] > 0.0),
            "min_safe_envelope_temperature_K": cf["min_safe_envelope_temperature"],
            "envelope_temperature_K": float(self.state("Tg")[0]),
        }
        accel_x0, accel_z0 = self.output("accel_x")[0], self.output("accel_z")[0]
        at_rest = self.vz[0] == 0.0 and self.output("ground_speed")[0] == 0.0
        out["initial_climb_angle_deg"] = (
            math.degrees(math.atan2(accel_z0, accel_x0)) if at_rest else math.degrees(self.output("climb_angle")[0])
        )
        figures = {name: value[0].item() for name, value in self._figures().items()}
        out["max_height_m"] = figures["max_height_m"]
        out["time_of_max_height_s"] = figures["time_of_max_height_s"]
        out["distance_at_max_height_m"] = figures["distance_at_max_height_m"]
        if len(t) > 1:
            angles = np.degrees(self.output("climb_angle")[1:])
            out["max_climb_angle_deg"] = float(max(angles.max(), out["initial_climb_angle_deg"]))
        else:
            out["max_climb_angle_deg"] = None
        out["excess_lift_zero_time_s"] = _first_sign_change(t, self.output("excess_lift"))
        out["ground_contact"] = None if self.ground_contact is None else self.ground_contact.as_dict()
        out["ground_contacts"] = [c.as_dict() for c in self.ground_contacts]
        out["max_ground_penetration_m"] = figures["max_ground_penetration_m"]
        wind, ground_speed = self.output("wind_speed"), self.output("ground_speed")
        out["simulated_half_time_s"] = _first_sign_change(t, ground_speed - 0.5 * wind) if ground_speed[0] < 0.5 * wind[0] else None
        out["fuel_kg"] = figures["fuel_kg"]
        out["max_envelope_temperature_K"] = figures["max_envelope_temperature_K"]
        out["never_exceed_temperature_K"] = self.scenario.thermal.never_exceed_temperature
        out["never_exceed_exceeded"] = figures["never_exceed_exceeded"]
        out["final"] = {key: figures[f"final_{key}"] for key in _FINAL}
        return out

    def _figures(self) -> dict[str, np.ndarray]:
        """The sampled figures of :func:`launchopt.integrate.flight_summary`, as a batch of one."""
        return flight_summary(self.t, self.states.T[None], self.state_names, np.array([self.scenario.thermal.never_exceed_temperature]))
