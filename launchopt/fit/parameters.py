"""What a fit may estimate: coefficients, wind, initial state and log offsets.

Three kinds of free parameter:

- ``model``: an entry of the model's parameter vector ``p`` (e.g.
  ``lift_coefficient``, ``heat_loss_coefficient``, ``wind_speed``);
- ``initial``: a component of the state at release (e.g.
  ``initial_envelope_temperature``);
- ``offset``: a constant error of the log, measured = model + offset
  (``distance_offset``, ``altitude_offset``), for logs whose zero is their
  own first, noisy fix.

Inside the NLP a free parameter is ``value = nominal + typical * w`` with the
decision variable w, so every w is of order one.
"""

from __future__ import annotations

import dataclasses
import math
import typing
from dataclasses import dataclass
from typing import Iterator

from .. import registry
from ..errors import ParameterError
from ..params import Scenario

__all__ = ["Estimable", "ESTIMABLE", "FreeParameter", "parse_free", "resolve_free", "nominal_value", "scenario_with", "DEFAULT_FREE"]


@dataclass(frozen=True)
class Estimable:
    """One parameter a fit can estimate."""

    name: str
    kind: str  #: "model", "initial" or "offset"
    section: str | None  #: Scenario section holding it ("balloon", "wind", ...), None for offsets.
    field: str | None  #: Field of that section.
    lower: float  #: Default lower bound. [SI]
    upper: float  #: Default upper bound. [SI]
    typical: float  #: Typical magnitude: scaling, and the yardstick of "identified". [SI]
    unit: str  #: SI unit ("" dimensionless).
    relative: bool = True  #: Judge the standard error relative to the estimate (else to ``typical``).


#: Constant errors of a log (measured = model + offset): not scenario parameters, so declared here.
_OFFSETS = (
    Estimable("distance_offset", "offset", None, None, -1000.0, 1000.0, 2.0, "m", False),
    Estimable("altitude_offset", "offset", None, None, -1000.0, 1000.0, 2.0, "m", False),
)


def _declared() -> Iterator[Estimable]:
    """The estimable scenario parameters, from the registry: every field declared with a ``Fit``.

    A field with a model symbol is a ``model`` parameter named by it
    (``burners.efficiency`` is ``burner_efficiency``); a field of ``launch``
    is an ``initial`` state, ``initial_<field>``. The default bounds are the
    Fit's (inside the field's range: :func:`launchopt.registry.fit_bounds`).
    """
    for section, cls in typing.get_type_hints(Scenario).items():
        if not (isinstance(cls, type) and dataclasses.is_dataclass(cls)):
            continue
        for field, spec in registry.parameters(cls):
            if spec.fit is None:
                continue
            kind, name = ("model", spec.symbol) if spec.symbol else ("initial", f"initial_{field}")
            lower, upper = registry.fit_bounds(spec, f"{section}.{field}")
            yield Estimable(name, kind, section, field, lower, upper, spec.fit.typical, spec.shown_unit, spec.fit.relative)


def _estimable() -> dict[str, Estimable]:
    """The default free parameters first (the paper's unknowns), then the scenario's in registry order, then the offsets."""
    declared = {e.name: e for e in _declared()}
    ordered = [declared[name] for name in DEFAULT_FREE] + [e for name, e in declared.items() if name not in DEFAULT_FREE]
    return {e.name: e for e in (*ordered, *_OFFSETS)}


#: Free parameters when none are named: the three aerodynamic coefficients the paper calls unknown.
DEFAULT_FREE = ("lift_coefficient", "drag_coefficient_lateral", "drag_coefficient_vertical")
#: What a fit can estimate, by name: declared on the scenario's fields (:mod:`launchopt.registry`), and the log offsets.
ESTIMABLE: dict[str, Estimable] = _estimable()


@dataclass(frozen=True)
class FreeParameter:
    """A parameter the fit estimates, with its bounds. [SI]"""

    name: str
    lower: float | None = None  #: None: the default of :data:`ESTIMABLE`.
    upper: float | None = None

    @property
    def spec(self) -> Estimable:
        return ESTIMABLE[self.name]


def _unknown(name: str) -> ParameterError:
    return ParameterError("free", f"unknown parameter {name!r}; valid names: {', '.join(ESTIMABLE)}")


def parse_free(text: str) -> tuple[FreeParameter, ...]:
    """Parse ``"lift_coefficient,drag_coefficient_lateral=0.2:2"`` (optional ``=lower:upper`` in SI).

    Raises
    ------
    ParameterError
        Unknown name, repeated name or malformed bounds.
    """
    out: list[FreeParameter] = []
    for item in (part.strip() for part in text.split(",")):
        if not item:
            continue
        name, _, bounds = item.partition("=")
        name = name.strip()
        if name not in ESTIMABLE:
            raise _unknown(name)
        lower = upper = None
        if bounds:
            low_text, colon, high_text = bounds.partition(":")
            try:
                lower = float(low_text) if low_text.strip() else None
                upper = float(high_text) if high_text.strip() else None
            except ValueError:
                raise ParameterError("free", f"{name}: expected bounds lower:upper such as 0.1:2, got {bounds!r}") from None
            if not colon:
                raise ParameterError("free", f"{name}: expected bounds lower:upper such as 0.1:2, got {bounds!r}")
        if any(f.name == name for f in out):
            raise ParameterError("free", f"{name} is named twice")
        out.append(FreeParameter(name, lower, upper))
    if not out:
        raise ParameterError("free", f"expected at least one parameter name; valid names: {', '.join(ESTIMABLE)}")
    return tuple(out)


def nominal_value(name: str, scenario: Scenario) -> float:
    """The scenario's value of an estimable parameter (0 for the offsets). [SI]"""
    spec = ESTIMABLE[name]
    if spec.kind == "offset":
        return 0.0
    return float(getattr(getattr(scenario, spec.section), spec.field))


def resolve_free(free, scenario: Scenario, model_parameter_names) -> tuple[FreeParameter, ...]:
    """Free parameters with their bounds filled in and checked against the scenario.

    Parameters
    ----------
    free : str or sequence of str or FreeParameter
        Names (with optional bounds, see :func:`parse_free`).
    scenario : Scenario
        Supplies the nominal values (the starting point of the fit).
    model_parameter_names : sequence of str
        Parameters of the built model; a wind parameter must belong to the scenario's profile.
    """
    if isinstance(free, str):
        items = parse_free(free)
    else:
        items = tuple(f if isinstance(f, FreeParameter) else parse_free(str(f))[0] for f in free)
    names = [f.name for f in items]
    if len(set(names)) != len(names):
        raise ParameterError("free", f"a parameter is named twice: {', '.join(names)}")
    resolved = []
    for item in items:
        if item.name not in ESTIMABLE:
            raise _unknown(item.name)
        spec = item.spec
        if spec.kind == "model" and spec.name not in model_parameter_names:
            raise ParameterError("free", f"{spec.name} is not a parameter of the {scenario.wind.profile.value} wind profile")
        lower = spec.lower if item.lower is None else item.lower
        upper = spec.upper if item.upper is None else item.upper
        if not (math.isfinite(lower) and math.isfinite(upper) and lower < upper):
            raise ParameterError("free", f"{spec.name}: expected finite bounds lower < upper, got {lower:g}:{upper:g}")
        nominal = nominal_value(spec.name, scenario)
        if not lower <= nominal <= upper:
            raise ParameterError("free", f"{spec.name}: the scenario's value {nominal:g} {spec.unit} is outside the bounds [{lower:g}, {upper:g}]".replace("  ", " "))
        resolved.append(FreeParameter(spec.name, lower, upper))
    return tuple(resolved)


def scenario_with(scenario: Scenario, values: dict[str, float]) -> Scenario:
    """The scenario with estimated values put in (offsets are not part of it).

    Raises
    ------
    ParameterError
        A value outside the range of its scenario field.
    """
    sections: dict[str, dict[str, float]] = {}
    for name, value in values.items():
        spec = ESTIMABLE[name]
        if spec.kind != "offset":
            sections.setdefault(spec.section, {})[spec.field] = float(value)
    changes = {section: dataclasses.replace(getattr(scenario, section), **fields) for section, fields in sections.items()}
    return dataclasses.replace(scenario, **changes)
