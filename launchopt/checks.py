"""The one range checker of launchopt's parameters and settings.

Every dataclass that checks a number (the scenario sections, obstacles, the
optimisation settings, the task arguments) calls :func:`check_range`, so a
number is refused with the same words wherever it is given:

- not a real number (a bool, a text, None): :class:`~launchopt.errors.ParameterTypeError`
  (a ``ParameterError`` and a ``TypeError``), ``expected a number, got 'abc'``;
- NaN or inf: ``expected a finite number, got nan``;
- out of range: ``expected a value in (0, 1e+06] m^3, got 1e+09 m^3`` (a round
  bracket is an open end).

The field name goes into the :class:`~launchopt.errors.ParameterError`, which
the scenario reader maps back to the key path of the file.
"""

from __future__ import annotations

import math
import numbers

from .errors import ParameterError, ParameterTypeError, brief

__all__ = ["check_range", "check_whole", "interval_text"]


def interval_text(low: float, high: float, unit: str = "", *, low_open: bool = False, high_open: bool = False) -> str:
    """The range as it is written in messages: ``(0, 1e+06] m^3``, ``[0, 5]``."""
    left, right = "(" if low_open else "[", ")" if high_open else "]"
    return f"{left}{low:g}, {high:g}{right}" + (f" {unit}" if unit else "")


def check_range(
    name: str,
    value,
    low: float = -math.inf,
    high: float = math.inf,
    unit: str = "",
    *,
    low_open: bool = False,
    high_open: bool = False,
) -> float:
    """``value`` as a float, if it is a finite real number in the range; else an error naming ``name``.

    Parameters
    ----------
    name : str
        Field or key named in the error (``"envelope_volume"``, ``"horizon"``).
    value : object
        The value to check. A bool is not a number; numpy scalars are.
    low, high : float
        The ends of the range (infinite: unbounded on that side).
    unit : str
        Unit shown after the range and the value in the message (``""``: none).
    low_open, high_open : bool
        Whether that end is excluded.

    Returns
    -------
    float
        ``value`` as a float.

    Raises
    ------
    ParameterTypeError
        ``value`` is not a real number.
    ParameterError
        ``value`` is NaN, infinite or out of the range.
    """
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise ParameterTypeError(name, f"expected a number, got {brief(value)}")
    number = float(value)
    if not math.isfinite(number):
        raise ParameterError(name, f"expected a finite number, got {value!r}")
    below = number <= low if low_open else number < low
    above = number >= high if high_open else number > high
    if below or above:
        shown = f" {unit}" if unit else ""
        raise ParameterError(name, f"expected a value in {interval_text(low, high, unit, low_open=low_open, high_open=high_open)}, got {number:g}{shown}")
    return number


def check_whole(name: str, value, low: float, high: float = math.inf, what: str = "") -> int:
    """``value`` if it is a whole number (not a bool) in [low, high]; else ParameterError naming ``name``.

    ``what`` names the count in the message: ``expected a whole number of burners in [0, 8], got 9``
    (``>= 1`` when ``high`` is infinite).
    """
    if isinstance(value, bool) or not isinstance(value, numbers.Integral) or not low <= value <= high:
        noun = f"number of {what}" if what else "number"
        where = f">= {low:g}" if math.isinf(high) else f"in [{low:g}, {high:g}]"
        raise ParameterError(name, f"expected a whole {noun} {where}, got {value!r}")
    return int(value)
