"""The parameter registry: each parameter's facts, declared once on its dataclass field.

A field of a parameter dataclass (:mod:`launchopt.params`, the wind profiles of
:mod:`launchopt.wind`) is declared with :func:`quantity`, :func:`whole` or
:func:`choice`, which put a :class:`Parameter` in the field's metadata::

    lift_coefficient: float = quantity(unit="", low=0.0, high=5.0, symbol="lift_coefficient",
                                       fit=Fit(0.0, 3.0, typical=0.25), doc="Envelope-top lift coefficient C_L.")

From these declarations, and nowhere else, come:

- the range checks of every dataclass (:func:`check_fields`, called by each ``__post_init__``,
  through :func:`launchopt.checks.check_range`);
- the scenario file's keys, units, required keys and choices (:data:`launchopt.schema.SCHEMA`)
  and the JSON Schema for editors (:mod:`launchopt.json_schema`);
- the model's parameter vector ``p``: its entries' names and the rule reading each from a scenario
  (:mod:`launchopt.model`);
- the wind profiles' fields (:mod:`launchopt.wind`);
- the parameters a fit may estimate, with their default bounds (:mod:`launchopt.fit.parameters`).

Nothing here imports the rest of the package beyond the checker and the errors.
"""

from __future__ import annotations

import dataclasses
import functools
import math
from dataclasses import MISSING, dataclass
from enum import Enum
from typing import TYPE_CHECKING, Any, Callable, Iterator

from .checks import check_range, check_whole, interval_text
from .errors import ParameterError

if TYPE_CHECKING:
    import numpy as np

__all__ = ["Fit", "Parameter", "quantity", "whole", "choice", "structured", "parameter", "parameters", "required", "check_fields", "fields_pass", "fit_bounds"]

#: Key of the field metadata holding the Parameter.
META = "launchopt"


@dataclass(frozen=True)
class Fit:
    """A parameter ``launchopt fit`` may estimate: its default bounds and typical size. [SI]

    ``lower``/``upper`` None take the end of the parameter's range; a bound
    given must lie inside the range (an open end excluded), so an estimate at
    the bound is a valid value of its field.
    """

    lower: float | None = None
    upper: float | None = None
    typical: float = 1.0  #: scaling of the decision variable, and the yardstick of "identified"
    relative: bool = True  #: judge the standard error relative to the estimate (else to ``typical``)


@dataclass(frozen=True)
class Parameter:
    """The facts of one field: its unit and range, its model symbol, and how a fit and the file see it."""

    unit: str | None = ""  #: SI unit as a scenario file's unit strings write it ("" dimensionless); None: not a number
    low: float = -math.inf
    high: float = math.inf
    low_open: bool = False
    high_open: bool = False
    doc: str = ""  #: one line: what it is (the unit is added in brackets where shown)
    symbol: str | None = None  #: name of its entry of the model's parameter vector p; None: not in p
    rule: Callable[[Any], float] | None = None  #: p entry's value from a scenario, when it is not the field itself
    fit: Fit | None = None  #: None: not estimable
    key: bool = True  #: a key of the scenario file
    required: bool | None = None  #: required in the file; None: when the field has no default
    optional: bool = False  #: None is a valid value (not given)
    whole: bool = False  #: a whole number
    what: str = ""  #: a whole number: what it counts ("burners"), for the message
    choices: type[Enum] | None = None  #: the Enum of a choice
    words: tuple[str, ...] = ()  #: words the file accepts in place of a number ("auto")

    @property
    def shown_unit(self) -> str:
        """The unit as messages write it: ``W/(m^2 K)`` for ``W/(m^2*K)``."""
        return (self.unit or "").replace("*", " ")

    @property
    def interval(self) -> str:
        """The range as messages write it: ``(0, 1e+06] m^3``."""
        return interval_text(self.low, self.high, self.shown_unit, low_open=self.low_open, high_open=self.high_open)

    def check(self, name: str, value) -> None:
        """Raise ParameterError (ParameterTypeError) naming ``name`` unless ``value`` is valid here."""
        if value is None and self.optional:
            return
        if self.choices is not None:
            if not isinstance(value, self.choices):
                valid = ", ".join(str(c.value) for c in self.choices)
                raise ParameterError(name, f"expected one of {valid}, got {value!r}")
        elif self.whole:
            check_whole(name, value, self.low, self.high, self.what)
        elif self.unit is not None:
            check_range(name, value, self.low, self.high, self.shown_unit, low_open=self.low_open, high_open=self.high_open)

    def contains(self, value: float) -> bool:
        """Whether a number lies in the range (its open ends excluded)."""
        above = value > self.low if self.low_open else value >= self.low
        below = value < self.high if self.high_open else value <= self.high
        return above and below


def _field(default, default_factory, spec: Parameter):
    return dataclasses.field(default=default, default_factory=default_factory, metadata={META: spec})


def quantity(
    default: Any = MISSING,
    unit: str = "",
    low: float = -math.inf,
    high: float = math.inf,
    *,
    low_open: bool = False,
    high_open: bool = False,
    doc: str = "",
    symbol: str | None = None,
    rule: Callable[[Any], float] | None = None,
    fit: Fit | None = None,
    key: bool = True,
    required: bool | None = None,
    optional: bool = False,
    words: tuple[str, ...] = (),
):
    """A dataclass field holding a number in SI: ``unit`` and the range [low, high] (open ends as told).

    ``default`` MISSING: a required field (and a required key of its file section).
    See :class:`Parameter` for the rest.
    """
    spec = Parameter(
        unit=unit, low=low, high=high, low_open=low_open, high_open=high_open, doc=doc, symbol=symbol, rule=rule,
        fit=fit, key=key, required=required, optional=optional, words=words,
    )
    if fit is not None:
        fit_bounds(spec, "field")  # a bound outside the range fails at import, not in a fit
    return _field(default, MISSING, spec)


def whole(default: Any = MISSING, low: float = 0, high: float = math.inf, *, what: str = "", doc: str = "", key: bool = True):
    """A dataclass field holding a whole number in [low, high]; ``what`` it counts names it in messages."""
    return _field(default, MISSING, Parameter(unit="", low=low, high=high, doc=doc, whole=True, what=what, key=key))


def choice(enum: type[Enum], default: Any = MISSING, *, doc: str = "", key: bool = True):
    """A dataclass field holding a member of ``enum`` (the file gives its value, e.g. ``open_envelope``)."""
    return _field(default, MISSING, Parameter(unit=None, doc=doc, choices=enum, key=key))


def structured(default: Any = MISSING, *, default_factory: Any = MISSING, doc: str = "", key: bool = True):
    """A dataclass field holding a structured value (a list of burns) that its class checks itself."""
    return _field(default, default_factory, Parameter(unit=None, doc=doc, key=key))


def parameter(field: dataclasses.Field) -> Parameter | None:
    """The Parameter declared on ``field``, or None for a field without one."""
    return field.metadata.get(META)


@functools.lru_cache(maxsize=None)
def parameters(cls: type) -> tuple[tuple[str, Parameter], ...]:
    """``(field name, Parameter)`` of every declared field of the dataclass ``cls``, in field order."""
    return tuple((f.name, f.metadata[META]) for f in dataclasses.fields(cls) if META in f.metadata)


def required(cls: type) -> Iterator[str]:
    """Names of the fields of ``cls`` that are required keys of its file section."""
    for f in dataclasses.fields(cls):
        spec = parameter(f)
        if spec is None or not spec.key:
            continue
        needed = spec.required if spec.required is not None else (f.default is MISSING and f.default_factory is MISSING)
        if needed:
            yield f.name


def check_fields(instance) -> None:
    """Check every declared field of the dataclass ``instance`` (its class's ``__post_init__`` calls this first).

    Raises
    ------
    ParameterError
        Naming the first field, in field order, that is out of its range, not
        a number (ParameterTypeError), not a whole number or not a valid choice.
    """
    cls = type(instance)
    plan = _PLANS.get(cls) or _plan(cls)
    for name, low, high, low_open, high_open, spec in plan:
        value = getattr(instance, name)
        # fast path: a float inside a finite range (NaN fails every comparison); anything else is judged by spec.check
        if type(value) is float and (low < value if low_open else low <= value) and (value < high if high_open else value <= high):
            continue
        spec.check(name, value)


def fields_pass(cls: type, columns) -> np.ndarray | None:
    """:func:`check_fields`' fast path on many instances at once: True where every given field passes it.

    ``columns`` maps field names of ``cls`` to arrays of floats (an entry an
    instance; the fields not given are taken to pass, as the base's do). The
    same comparisons with the same bounds; False (not a verdict: check that
    instance with :func:`check_fields`, which names the field) wherever the
    fast path would not decide: outside the range, NaN, a field without a
    finite numeric range. None for a name that is not a declared field.
    """
    import numpy as np  # the registry itself needs no numpy

    plan = {row[0]: row for row in (_PLANS.get(cls) or _plan(cls))}
    passing = None
    for name, values in columns.items():
        if name not in plan:
            return None
        _, low, high, low_open, high_open, _ = plan[name]
        values = np.asarray(values, dtype=float)
        ok = ((low < values) if low_open else (low <= values)) & ((values < high) if high_open else (values <= high))
        passing = ok if passing is None else passing & ok
    return passing


#: Per class: (name, low, high, low_open, high_open, Parameter) of its declared fields, for check_fields.
_PLANS: dict[type, tuple] = {}


def _plan(cls: type) -> tuple:
    rows = []
    for name, spec in parameters(cls):
        numeric = spec.unit is not None and spec.choices is None and not spec.whole and math.isfinite(spec.low) and math.isfinite(spec.high)
        low, high = (spec.low, spec.high) if numeric else (math.inf, -math.inf)  # an empty range: always the full check
        rows.append((name, low, high, spec.low_open, spec.high_open, spec))
    _PLANS[cls] = plan = tuple(rows)
    return plan


def fit_bounds(spec: Parameter, name: str) -> tuple[float, float]:
    """The default (lower, upper) bounds of an estimable parameter: its Fit's, else its range's ends.

    Raises
    ------
    ValueError
        A bound that is not a valid value of the field (a declaration error).
    """
    if spec.fit is None:
        raise ValueError(f"{name} is not estimable")
    lower = spec.low if spec.fit.lower is None else spec.fit.lower
    upper = spec.high if spec.fit.upper is None else spec.fit.upper
    if not (math.isfinite(lower) and math.isfinite(upper) and lower < upper and spec.contains(lower) and spec.contains(upper)):
        raise ValueError(f"{name}: fit bounds [{lower:g}, {upper:g}] must be finite and inside the range {spec.interval}")
    return lower, upper
