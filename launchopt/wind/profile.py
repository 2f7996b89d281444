"""What a wind profile is: a frozen dataclass of its own fields and its w(h) in CasADi math.

A profile is one module of this package holding one subclass of
:class:`Profile`, named by its class keyword::

    @dataclass(frozen=True)
    class Linear(Profile, name="linear"):
        '''w + gradient h: the wind at the ground plus a constant shear.'''

        gradient: float = quantity(0.0, "1/s", -1.0, 1.0, symbol="wind_gradient", doc="linear: dw/dz.")

        def speed(self, w, h):
            return w + self.gradient * h

Its fields are declared with the registry (:func:`launchopt.registry.quantity`:
unit, range, model symbol, fit bounds) and become fields of
:class:`launchopt.wind.Wind`, keys of the file's ``wind:`` section used only by
that profile, and entries of the model's parameter vector. :meth:`Profile.speed`
receives the wind speed ``w`` (the ``speed`` field) and the reading height
``h = z + height_offset``, with the profile's fields as CasADi symbols (or
floats: the same expression serves the model and the numeric checks), and
returns w(h). It must be monotone in h (the physical bounds evaluate the
profile at the ends of the reachable heights and at three heights between).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

from ..registry import Fit, quantity

__all__ = ["Profile", "Common", "PROFILES", "MAX_WIND_SPEED"]

#: Greatest wind speed at any height from the release to the ceiling. 60 m/s (117 kn) is nearly
#: twice hurricane force (32.7 m/s, Beaufort 12), beyond the sustained winds of all but the
#: strongest tropical cyclones in the lowest 2 km; it is also Mach 0.18, inside the Mach 0.3 up
#: to which the model's incompressible dynamic pressure holds. The range of ``wind.speed``, and the
#: bound of the wind over the heights the flight can reach (:func:`launchopt.params.check_physical_bounds`). [m/s]
MAX_WIND_SPEED = 60.0

#: Profile name -> its class, filled as the profile modules are imported.
PROFILES: dict[str, type["Profile"]] = {}


class Profile:
    """Base of the wind profiles: a subclass is registered under its ``name`` keyword."""

    name: ClassVar[str]

    def __init_subclass__(cls, *, name: str, **kwargs):
        super().__init_subclass__(**kwargs)
        if name in PROFILES:
            raise TypeError(f"wind profile {name!r} is declared twice: {PROFILES[name].__qualname__} and {cls.__qualname__}")
        cls.name = name
        PROFILES[name] = cls

    def speed(self, w, h):
        """The wind speed at reading height ``h`` for the wind ``w`` given as ``wind.speed``. [m/s]"""
        raise NotImplementedError


@dataclass(frozen=True)
class Common:
    """The fields every wind has, whatever its profile (the first and the last of :class:`launchopt.wind.Wind`)."""

    speed: float = quantity(
        unit="m/s", low=0.0, high=MAX_WIND_SPEED, symbol="wind_speed", fit=Fit(0.0, 40.0, typical=5.0),
        doc="Wind speed: the uniform value, the value at the ground (linear), at the reference height (power_law), "
        "above the shelter (shelter).",
    )
    height_offset: float = quantity(
        0.0, "m", 0.0, 100.0, symbol="wind_height_offset",
        doc="The wind is read at z + height_offset (z: the basket floor's height above the ground).",
    )
