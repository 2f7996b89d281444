"""Points of a batch as views of one base scenario: built and checked by the scenario's own rules.

A point of :func:`launchopt.simulate_many` differs from the base scenario in a
few sections. :class:`Points` builds only those sections (each with its
dataclass's checks) and runs those of Scenario's own cross-section checks
(:attr:`Scenario.CHECKS <launchopt.params.Scenario>`) that read one of the
changed sections (found by running each on the base through a recording
view, :func:`reads`). The point is then a :class:`View` of the base with its
sections. :func:`parameter_matrix` recomputes only the parameter entries
whose rules (:attr:`launchopt.model.Model.parameter_rules`) read a changed
section, each once on all the points' values as arrays where the rule takes
them (:func:`column_rule`, :meth:`Points.columns`). No rule is restated
here: the checks and rules that run are the scenario's and the model's own.

A batch's checks are first judged at once on arrays (:meth:`Points.passing`:
each changed section's class's ``passing`` and the twins of Scenario's checks,
``Scenario.CHECKS_ON_COLUMNS``, written beside the checks they mirror, with the
same bounds); the points that pass are built without checking each again
(:meth:`Points.trusted`), every other point by :meth:`Points.point`, whose
error is the message that point reports.
"""

from __future__ import annotations

import dataclasses
import functools
import inspect
from typing import Any, Mapping

import numpy as np

from ..params import Scenario

__all__ = ["View", "Points", "reads", "scenario_with", "recomputed_entries", "parameter_matrix", "column_rule"]


class View:
    """A scenario with some sections replaced, read the way the Scenario is read.

    The scenario's properties and methods run on the view, so they see the
    replaced sections. Given ``reads``, every attribute read is noted there:
    a check or a parameter rule run on a view of the base tells which
    sections it reads. A point differs from the base only in its changed
    sections and these functions are deterministic, so a function that read
    none of them on the base gives every point the base's answer (the base
    passed Scenario's checks when it was built).
    """

    def __init__(self, base: Scenario, changed: Mapping[str, Any], reads: set | None = None):
        self.__dict__.update(changed)  # the changed sections are plain attributes (fast); the rest, __getattr__
        object.__setattr__(self, "_view", (base, dict(changed), reads))

    def __getattr__(self, name: str):
        base, _, reads = self._view
        if reads is not None:
            reads.add(name)
        attribute = _descriptor(type(base), name)
        if attribute is not None:  # property, method, cached_property, staticmethod...: bound to the view
            return attribute.__get__(self, type(base))
        return getattr(base, name)

    @property
    def changed(self) -> dict[str, Any]:
        """The changed sections by name."""
        return self._view[1]


@functools.lru_cache(maxsize=256)
def _descriptor(cls: type, name: str):
    """The class attribute ``name`` of ``cls`` if it is a descriptor (bound on access), else None."""
    attribute = inspect.getattr_static(cls, name, None)
    return attribute if hasattr(type(attribute), "__get__") else None


def reads(function, base: Scenario) -> set[str]:
    """Attributes of the scenario that ``function(scenario)`` reads, run on the base."""
    reads: set[str] = set()
    function(View(base, {}, reads))
    return reads


class Points:
    """Each point's changed sections, validated by the dataclasses' own checks and by Scenario's.

    A point builds only its changed sections (``balloon`` for C_L, C_Dx and
    C_vm), then runs those of Scenario's own cross-section checks that read
    one of them (none reads balloon, thermal or ground; for wind and launch,
    ``_check_bounds``), on the point as a Scenario whose fields are set
    without ``__init__`` (a quarter cheaper than on the view, BENCHMARKS.md).
    The checks it skips read no changed section, so they pass as on the
    base. Why a view and not a Scenario built with ``dataclasses.replace``:
    BENCHMARKS.md.
    """

    def __init__(self, base: Scenario, keys):
        self.base = base
        self.fields = [tuple(key.split(".")) for key in keys]
        self.sections = sorted({section for section, _ in self.fields})
        self.section_fields = {section: _init_fields(getattr(base, section)) for section in self.sections}
        self.scenario_fields = _init_fields(base)
        cls = type(base)
        self.check_names = tuple(name for name in cls.CHECKS if reads(getattr(cls, name), base) & set(self.sections))
        self.checks = tuple(getattr(cls, name) for name in self.check_names)
        # per changed section: its class, the base's fields, and (position in a point's values, field name) of its changed fields
        self._sections = [(section, type(getattr(base, section)), self.section_fields[section],
                           [(k, name) for k, (s, name) in enumerate(self.fields) if s == section]) for section in self.sections]
        # trusted() sets a section's init fields; a class with other fields (set by its __post_init__) or slots is always checked
        self._trustable = all(all(f.init for f in dataclasses.fields(cls)) and not hasattr(cls, "__slots__")
                              for _, cls, _, _ in self._sections)

    def point(self, values) -> View:
        """The point as a view of the base; raises ParameterError for an invalid one."""
        parts = {}
        for section, cls, base_fields, changed in self._sections:
            fields = base_fields.copy()
            for k, name in changed:
                fields[name] = values[k]
            parts[section] = cls(**fields)
        if self.checks:  # on the point as a Scenario, its fields set without __init__ (whose checks are these and the skipped ones)
            scenario = object.__new__(type(self.base))
            scenario.__dict__.update(self.scenario_fields)
            scenario.__dict__.update(parts)
            for check in self.checks:
                check(scenario)
        return View(self.base, parts)

    def passing(self, values: np.ndarray) -> np.ndarray:
        """Which points pass every check :meth:`point` runs, judged at once on the points' values as arrays.

        ``values`` is points x keys. Each changed section's class's
        ``passing`` (its ``__post_init__`` on arrays: the same rules and
        bounds, e.g. :meth:`launchopt.params.Launch.passing`) and the twin of
        each of Scenario's checks run (``Scenario.CHECKS_ON_COLUMNS``), on
        :meth:`columns`. True: the point passes them (build it with
        :meth:`trusted`). False is no verdict: :meth:`point` checks it and
        raises with the message of its first failing check. Every point is
        False where a section or a check has no such twin, or a section
        sets fields in its ``__init__`` that :meth:`trusted` would not.
        """
        count = values.shape[0]
        passing = np.ones(count, bool)
        for section, cls, _, changed in self._sections:
            rule = getattr(cls, "passing", None)
            verdict = rule({name: values[:, k] for k, name in changed}) if rule is not None and self._trustable else None
            if verdict is None:
                return np.zeros(count, bool)
            passing &= verdict
        if self.check_names and passing.any():
            view = self.columns(values)
            for name in self.check_names:
                twin = dict(type(self.base).CHECKS_ON_COLUMNS).get(name)
                try:
                    verdict = getattr(view, twin)() if twin else None
                except Exception:  # noqa: BLE001 - any failure on arrays is no verdict: the points are checked one by one
                    verdict = None
                if verdict is None:
                    return np.zeros(count, bool)
                passing &= np.broadcast_to(np.asarray(verdict, dtype=bool), (count,))
        return passing

    def trusted(self, values) -> View:
        """The point as :meth:`point` builds it, its sections' fields set without their checks (for points that
        :meth:`passing` found to pass them)."""
        parts = {}
        for section, cls, base_fields, changed in self._sections:
            parts[section] = part = object.__new__(cls)
            fields = part.__dict__
            fields.update(base_fields)
            for k, name in changed:
                fields[name] = values[k]
        return View(self.base, parts)

    def columns(self, values: np.ndarray) -> View:
        """Many points at once as one view: each changed field an array (an entry a point), the rest the base's.

        ``values`` is points x keys. For the vectorised rules of
        :func:`parameter_matrix` and the release states; not checked (each
        point is, by :meth:`point`), and each changed section is its class
        without its ``__init__`` (whose checks take numbers, not arrays).
        """
        changes = {section: dict(self.section_fields[section]) for section in self.sections}
        for k, (section, name) in enumerate(self.fields):
            changes[section][name] = np.asarray(values[:, k], dtype=float)
        parts = {}
        for section, fields in changes.items():
            parts[section] = part = object.__new__(type(getattr(self.base, section)))
            for name, value in fields.items():
                object.__setattr__(part, name, value)
        return View(self.base, parts)

    def scenario(self, view: View) -> Scenario:
        """The point as a Scenario (built and validated as any)."""
        return type(self.base)(**{**self.scenario_fields, **view.changed})


def _init_fields(instance) -> dict[str, Any]:
    return {f.name: getattr(instance, f.name) for f in dataclasses.fields(instance) if f.init}


def scenario_with(scenario: Scenario, values: Mapping[str, float]) -> Scenario:
    """The scenario with the dotted SI values set (validated by the dataclasses)."""
    points = Points(scenario, list(values))
    return points.scenario(points.point(list(values.values())))


def recomputed_entries(model, base: Scenario, changed: set[str]) -> tuple[int, ...]:
    """Entries of ``p`` whose rules read a changed section (the others are the base's at every point)."""
    return tuple(j for j, rule in enumerate(model.parameter_rules) if reads(rule, base) & changed)


def parameter_matrix(model, base_p: np.ndarray, recomputed: tuple[int, ...], points: list, columns: View | None = None) -> np.ndarray:
    """Every point's parameter vector (points x n_parameters): ``base_p`` with the
    ``recomputed`` entries computed by their rules (as ``model.parameters``).

    With ``columns`` (:meth:`Points.columns` of the same points) each rule
    runs once on the columns (:func:`column_rule`), else point by point.
    """
    p = np.tile(base_p, (len(points), 1))
    rules = model.parameter_rules
    for j in recomputed:
        p[:, j] = column_rule(rules[j], points, columns)
    return p


def column_rule(rule, points: list, columns: View | None) -> np.ndarray:
    """``[rule(point) for point in points]``, computed once on ``columns`` where the rule takes arrays.

    The rule's own arithmetic on arrays (numpy's IEEE operations, as on
    numbers). It is taken only if it gives one value or one per point and
    equals the rule run on the first and the last point; a rule that does not
    take arrays (a branch, ``math``, ``float()``) runs point by point.
    """
    if columns is not None and points:
        try:
            with np.errstate(all="ignore"):
                value = np.asarray(rule(columns), dtype=float)
        except Exception:  # noqa: BLE001 - any failure on arrays: the rule runs point by point, where its errors are reported
            value = None
        if value is not None and value.shape in ((), (len(points),)):
            value = np.broadcast_to(value, (len(points),))
            if all(_same(float(value[k]), float(rule(points[k]))) for k in {0, len(points) - 1}):
                return value
    return np.array([rule(point) for point in points], dtype=float)


def _same(a: float, b: float) -> bool:
    return a == b or (a != a and b != b)
