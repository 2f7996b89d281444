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
profile at the ends of the reachable heights and at three heights between),
or name the heights where its extremes may lie (:meth:`Profile.breakpoints`).

A profile whose fields are lists (``table``: heights and speeds) overrides
:meth:`Profile.symbol_names`, :meth:`Profile.from_symbols` and
:meth:`Profile.symbol_values`: each list entry is an entry of ``p``
(``wind_table_height_0`` ...), and the number of entries, :attr:`Profile.points`,
is structural (a different model Function). :meth:`Profile.check` adds the
checks across fields.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar, Mapping

from ..registry import Fit, parameters, quantity, structured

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

    #: The file may leave out ``wind.speed`` (the profile gives its value, :meth:`default_speed`).
    speed_optional: ClassVar[bool] = False

    def speed(self, w, h):
        """The wind speed at reading height ``h`` for the wind ``w`` given as ``wind.speed``. [m/s]"""
        raise NotImplementedError

    def check(self) -> None:
        """Raise ParameterError for values each field's range does not catch (a numeric profile; default: none)."""

    def default_speed(self) -> float | None:
        """``wind.speed`` when the file leaves it out (``speed_optional``), else None. [m/s]"""
        return None

    @property
    def points(self) -> int:
        """Entries of the profile's list fields (structural: the model's ``p`` has an entry per entry); 0 for scalars."""
        return 0

    @classmethod
    def symbol_names(cls, points: int = 0) -> tuple[str, ...]:
        """Names of the profile's entries of ``p``, in vector order (its declared fields' symbols)."""
        return tuple(spec.symbol for _, spec in parameters(cls) if spec.symbol)

    @classmethod
    def from_symbols(cls, symbols: Mapping[str, object], points: int = 0) -> "Profile":
        """The profile with its fields taken from ``symbols`` (by model parameter name; symbols or numbers)."""
        return cls(**{name: symbols[spec.symbol] for name, spec in parameters(cls) if spec.symbol})

    def symbol_values(self) -> dict[str, float]:
        """The profile's entries of ``p`` by name, from its (numeric) fields, in SI."""
        return {spec.symbol: getattr(self, name) for name, spec in parameters(type(self)) if spec.symbol}

    def breakpoints(self) -> tuple[float, ...]:
        """Reading heights h, besides the ends of a range, where the profile's extremes may lie (default: none). [m]"""
        return ()


@dataclass(frozen=True)
class Common:
    """The fields every wind has, whatever its profile (the first and the last of :class:`launchopt.wind.Wind`)."""

    speed: float = quantity(
        unit="m/s", low=0.0, high=MAX_WIND_SPEED, symbol="wind_speed", fit=Fit(0.0, 40.0, typical=5.0), required=False,
        doc="Wind speed: the uniform value, the value at the ground (linear), at the reference height (power_law), "
        "above the shelter (shelter), at the lowest height of the table (table; default: its first speed). "
        "Required but for table.",
    )
    height_offset: float = quantity(
        0.0, "m", 0.0, 100.0, symbol="wind_height_offset",
        doc="The wind is read at z + height_offset (z: the basket floor's height above the ground).",
    )
    gusts: tuple = structured((), doc="1-cosine gusts added at every height: a list of {start, duration, amplitude}; "
                              "a negative amplitude is a lull.")
    turbulence: object = structured(None, doc="Stochastic gusts for Monte Carlo: {model: dryden, intensity, length_scale, seed, step}.")
