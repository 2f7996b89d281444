"""Study files: a normal scenario with a ``study:`` block on top.

::

    name: AX-9 wind sweep
    balloon: {...}            # a complete scenario: the base of every point
    ...
    study:
      task: simulate          # simulate | min_launch_temperature | min_fuel
      options: {method: cvodes}
      grid:                   # Cartesian product, the last key varying fastest
        wind.speed: {start: 0 kn, stop: 16 kn, num: 17}
        balloon.inert_mass: [750 kg, 800 kg, 850 kg]
      outputs: [max_height_m] # summary fields the figures show
      warm_start: true        # NLP points start from their nearest solved neighbour (default: min_fuel yes, else no)

or, instead of ``grid``::

      monte_carlo:
        samples: 400
        seed: 1
        event: ground_contact # the quantity of interest: its probability
        confidence: 0.95
        distributions:
          balloon.lift_coefficient: {uniform: [0.20, 0.30]}
          balloon.drag_coefficient_lateral: {normal: [0.7, 0.07]}
          balloon.virtual_mass_coefficient: {triangular: [0.20, 0.25, 0.30]}

Every point is the base document with its dotted keys set to SI values, and
is validated by :func:`launchopt.scenario.scenario_from_dict` when it runs; an
invalid point is a failed row of the results, not an error of the study.
"""

from __future__ import annotations

import difflib
import hashlib
import itertools
import json
from dataclasses import dataclass, field, replace
from enum import Enum
from pathlib import Path
from typing import Any, Mapping

import numpy as np

from ..errors import ScenarioError, brief
from ..scenario import read_yaml, scenario_from_dict
from ..uncertainty.distributions import PARAMETER_NAMES, STUDY_KINDS
from .keys import KeyKind, StudyKey, apply_inputs, base_in_si, resolve_key, unit_text_of, value_to_si
from .tasks import EVENTS, TaskSpec, parse_options, task_spec

__all__ = ["StudyKind", "StudySolver", "Study", "load_study", "study_from_dict", "MAX_POINTS", "SUMMARY_FIELDS"]

MAX_POINTS = 1_000_000
_STUDY_KEYS = ("task", "options", "grid", "monte_carlo", "outputs", "solver", "warm_start")
_MONTE_CARLO_KEYS = ("samples", "seed", "distributions", "event", "confidence")
#: The distributions a Monte Carlo samples and their parameters (the ``uncertainty:`` block's, without ``interval``).
_DISTRIBUTIONS = {kind.value: PARAMETER_NAMES[kind] for kind in STUDY_KINDS}
_DEFAULT_OUTPUTS = ("max_height_m",)
#: Without ``outputs``, the figures show the task's answer.
_TASK_OUTPUTS = {"simulate": ("max_height_m",), "min_launch_temperature": ("min_launch_temperature_K",), "min_fuel": ("fuel_kg",)}

#: The summary fields of each task's results.csv rows (:func:`launchopt.studies.results.flatten`
#: of ``Trajectory.summary()`` or ``OptimizationResult.summary()``): the numbers a study's
#: ``outputs`` may name, and the other fields (text, true/false, lists), which figures cannot
#: plot. tests/test_physical_bounds.py checks them against the tasks' summaries.
_SIMULATE_NUMBERS = (
    "ambient_density_kg_m3", "density_altitude_m", "distance_at_max_height_m", "envelope_temperature_K",
    "excess_lift_zero_time_s", "final_distance_m", "final_envelope_temperature_K", "final_fuel_kg", "final_height_m",
    "final_slip_speed_m_s", "final_time_s", "final_vertical_speed_m_s", "fuel_kg", "ground_contact_distance_m",
    "ground_contact_time_s", "ground_contact_vertical_speed_m_s", "ground_contacts_count", "half_time_distance_m",
    "half_time_s", "inert_weight_N", "initial_aero_lift_N", "initial_climb_angle_deg", "max_climb_angle_deg",
    "max_envelope_temperature_K", "max_ground_penetration_m", "max_height_m", "min_safe_envelope_temperature_K",
    "never_exceed_temperature_K", "pressure_altitude_m", "simulated_half_time_s", "static_lift_N", "step_s",
    "time_of_max_height_s", "wind_speed_m_s",
)
_SIMULATE_OTHERS = (
    "scenario", "method", "status", "message", "lifted_off", "launch_condition_met", "never_exceed_exceeded",
    "ground_contacts", "obstacle_struck", "obstacles_struck", "obstacles_not_reached",
)
_OPTIMIZE_NUMBERS = (
    "burn_plan_count", "burn_plan_fuel_kg", "burn_plan_verification_fuel_kg", "burn_plan_verification_max_violation_m",
    "burn_plan_verification_min_burn_s", "burn_plan_verification_temperature_violation_K", "burner_schedule_edges_s_count",
    "burner_schedule_fractions_count", "clearance_margin_m", "diagnosis_envelope_temperature_K", "diagnosis_max_violation_m",
    "flight_time_s", "fuel_kg", "intervals", "iterations", "max_envelope_temperature_K", "min_launch_temperature_K", "obstacles_count",
    "reaction_delay_s", "release_temperature_K", "solve_time_s", "verification_max_violation_m",
    "verification_temperature_violation_K", "verification_tolerance_m",
    # a robust task's (optimize.robust); robust_worst_scenario_<key> too, one per uncertain value
    "robust_back_off_m", "robust_burn_plan_risk_estimate", "robust_burn_plan_risk_interval_count", "robust_confidence",
    "robust_design_risk", "robust_iterations", "robust_risk", "robust_risk_estimate", "robust_risk_interval_count",
    "robust_scan_points", "robust_scan_strikes", "robust_scenarios_count", "robust_verification_samples",
    "warm_start_from",  # a study's, not the task's: the point a warm-started point started from
)
_OPTIMIZE_OTHERS = (
    "task", "success", "status", "solver", "solver_status", "message", "burn_plan", "burn_plan_verification_clears",
    "burn_plan_verification_message", "burner_schedule_edges_s", "burner_schedule_fractions", "verification_clears",
    "diagnosis_clears", "obstacles",
    "robust_burn_plan_risk_interval", "robust_exact", "robust_method", "robust_monotone", "robust_note", "robust_risk_interval",
    "robust_scenarios",
    # a study's, not the task's: a point solved by the NLP with warm starts (launchopt.ocp.warm)
    "warm_start_retried",
)
#: Task -> (summary fields that are numbers, the other summary fields).
SUMMARY_FIELDS = {
    "simulate": (_SIMULATE_NUMBERS, _SIMULATE_OTHERS),
    "min_launch_temperature": (_OPTIMIZE_NUMBERS, _OPTIMIZE_OTHERS),
    "min_fuel": (_OPTIMIZE_NUMBERS, _OPTIMIZE_OTHERS),
}


class StudySolver(str, Enum):
    """How a study's optimisation points are solved (``study.solver``)."""

    AUTO = "auto"  #: shooting where the task has one decision, else nlp (the default)
    NLP = "nlp"  #: each point by launchopt.optimize: collocation and Ipopt
    SHOOTING = "shooting"  #: all points together by bracketing on batch flights (launchopt.studies.shooting)


class StudyKind(str, Enum):
    """How the points of a study are made."""

    GRID = "grid"  #: Cartesian product of listed values
    MONTE_CARLO = "monte_carlo"  #: random samples of distributions, from a seed


@dataclass(frozen=True)
class Study:
    """A parsed study: the base scenario document and the SI inputs of each point, in order.

    Attributes
    ----------
    name : str
        Name of the study (the scenario's name).
    task : TaskSpec
        What each point computes.
    options : dict
        Task options, SI.
    base : dict
        The raw scenario document without ``study`` (units as written).
    kind : StudyKind
        Grid or Monte Carlo.
    keys : tuple of StudyKey
        The varied dotted keys, in the file's order.
    points : tuple of dict
        Per point, dotted key -> SI value (or choice name), in input order.
    shape : tuple of int
        Grid: the number of values of each key; Monte Carlo: (samples,).
    display_units : dict
        Dotted key -> unit text the file used for it (for figures), or None.
    seed : int or None
        Monte Carlo seed.
    event : str or None
        Event whose probability a Monte Carlo study estimates.
    confidence : float
        Confidence level of the event's interval. [-]
    outputs : tuple of str
        Summary fields the figures show.
    distributions : dict
        Monte Carlo: dotted key -> {"kind", "parameters" (SI)}.
    source : str or None
        The study file.
    """

    name: str
    task: TaskSpec
    options: dict
    base: dict
    kind: StudyKind
    keys: tuple[StudyKey, ...]
    points: tuple[dict, ...]
    shape: tuple[int, ...]
    display_units: dict = field(default_factory=dict)
    seed: int | None = None
    event: str | None = None
    confidence: float = 0.95
    outputs: tuple[str, ...] = _DEFAULT_OUTPUTS
    distributions: dict = field(default_factory=dict)
    source: str | None = None
    solver: StudySolver | None = None  #: NLP or SHOOTING for an optimisation task (``auto`` resolved), else None
    warm_start: bool | None = None  #: NLP points start from their nearest solved neighbour (``study.warm_start``); None: not by the NLP

    def __len__(self) -> int:
        return len(self.points)

    def scenario_data(self, index: int) -> dict:
        """The raw scenario document of point ``index`` (validate it with ``scenario_from_dict``)."""
        return apply_inputs(self.base, self.points[index])

    def point_base(self) -> dict:
        """The base document with its quantities in SI: what the workers apply the points to."""
        return base_in_si(self.base)

    def fingerprint(self) -> str:
        """SHA-256 of what determines the results (task, options, base, points): resume checks it."""
        content = {
            "task": self.task.name,
            "options": self.options,
            "base": self.base,
            "keys": [k.path for k in self.keys],
            "points": list(self.points),
        }
        text = json.dumps(content, sort_keys=True, default=str, separators=(",", ":"))
        return hashlib.sha256(text.encode("utf-8")).hexdigest()

    def describe(self) -> dict[str, Any]:
        """JSON-ready description for study.json."""
        return {
            "name": self.name,
            "source": self.source,
            "task": self.task.name,
            "options": self.options,
            "kind": self.kind.value,
            "points": len(self.points),
            "shape": list(self.shape),
            "keys": {k.path: {"unit": k.unit, "kind": k.kind.value} for k in self.keys},
            "seed": self.seed,
            "event": self.event,
            "confidence": self.confidence,
            "distributions": self.distributions,
            "fingerprint": self.fingerprint(),
            "solver": None if self.solver is None else self.solver.value,
            "warm_start": self.warm_start,
        }


def load_study(path: str | Path) -> Study:
    """Read a study file (a scenario with a ``study:`` block).

    Raises
    ------
    ScenarioError
        Anything wrong with the file, naming the key path (``study.grid.wind.speed``).
    """
    return study_from_dict(read_yaml(path), source=str(path), default_name=Path(path).stem)


def _check_keys(block: Any, valid: tuple[str, ...], where: str, source: str | None) -> Mapping:
    if not isinstance(block, Mapping):
        raise ScenarioError(f"expected a mapping, got {block!r}", source, where)
    for key in block:
        if key not in valid:
            close = difflib.get_close_matches(str(key), valid, n=1, cutoff=0.6)
            hint = f"did you mean {close[0]!r}? " if close else ""
            raise ScenarioError(f"unknown key {key!r}; {hint}valid keys: {', '.join(valid)}", source, f"{where}.{key}")
    return block


def study_from_dict(data: Any, source: str | None = None, default_name: str = "unnamed study") -> Study:
    """Build a :class:`Study` from a parsed study document (see :func:`load_study`)."""
    if not isinstance(data, dict) or "study" not in data:
        raise ScenarioError("expected a scenario with a 'study:' block", source, "study")
    base = {k: v for k, v in data.items() if k != "study"}
    block = _check_keys(data["study"], _STUDY_KEYS, "study", source)
    scenario = scenario_from_dict(base, source=source, default_name=default_name)  # the base must be valid on its own
    spec = task_spec(block.get("task", "simulate"), source)
    _check_task_needs(spec.name, scenario, source)
    options = parse_options(spec, block.get("options"), source)
    outputs = _outputs(block.get("outputs", list(_TASK_OUTPUTS.get(spec.name, _DEFAULT_OUTPUTS))), source)
    common = dict(name=scenario.name, task=spec, options=options, base=base, outputs=outputs, source=source)
    if ("grid" in block) == ("monte_carlo" in block):
        raise ScenarioError("expected exactly one of 'grid' or 'monte_carlo'", source, "study")
    if "grid" in block:
        keys, points, shape, units = _grid(block["grid"], source)
        study = Study(kind=StudyKind.GRID, keys=keys, points=points, shape=shape, display_units=units, **common)
    else:
        study = _monte_carlo(block["monte_carlo"], spec, source, common)
    robust = scenario.optimize is not None and scenario.optimize.robust is not None and spec.name != "simulate"
    _check_outputs(study, source, tuple(f"robust_worst_scenario_{path}" for path in scenario.optimize.uncertainty.paths) if robust else ())
    study = replace(study, solver=_solver(block.get("solver", StudySolver.AUTO.value), study, scenario, source))
    return replace(study, warm_start=_warm_start(block.get("warm_start"), study, scenario, source))


#: ``study.warm_start`` when not given, by task (others: False). Measured (BENCHMARKS.md, issue 17, "min_fuel studies: ... warm
#: starts adopted"): min_fuel 12.4 instead of 16.7 Ipopt iterations a point; min_launch_temperature with burners
#: 41.5 instead of 34.1, so it starts cold.
DEFAULT_WARM_START = {"min_fuel": True}


def _warm_start(raw: Any, study: Study, scenario, source: str | None) -> bool | None:
    """``study.warm_start`` resolved: a bool for a study solved by the NLP without optimize.robust, else None."""
    if raw is not None and not isinstance(raw, bool):
        raise ScenarioError(f"expected true or false, got {raw!r}", source, "study.warm_start")
    robust = scenario.optimize is not None and scenario.optimize.robust is not None
    if study.solver is not StudySolver.NLP or robust:
        if raw:
            why = "optimize.robust solves several flights at once" if robust else f"this study is solved by {study.solver.value if study.solver else 'simulation'}"
            raise ScenarioError(f"warm_start applies to points solved by the NLP one at a time; {why}", source, "study.warm_start")
        return None
    return DEFAULT_WARM_START.get(study.task.name, False) if raw is None else raw


def _solver(raw: Any, study: Study, scenario, source: str | None) -> StudySolver | None:
    """``study.solver`` resolved: shooting for a task of one decision (auto), nlp otherwise; None for simulate."""
    valid = ", ".join(s.value for s in StudySolver)
    if not isinstance(raw, str) or raw not in {s.value for s in StudySolver}:
        raise ScenarioError(f"expected one of {valid}, got {raw!r}", source, "study.solver")
    solver = StudySolver(raw)
    if study.task.name not in SUMMARY_FIELDS or study.task.name == "simulate":
        if solver is not StudySolver.AUTO:
            raise ScenarioError(f"solver applies to the optimisation tasks, not to {study.task.name!r}", source, "study.solver")
        return None
    settings = scenario.optimize
    one_decision = (study.task.name == "min_launch_temperature" and (settings is None or (not settings.burners_allowed and settings.robust is None))
                    and not any(k.path == "optimize.burners_allowed" for k in study.keys))
    if solver is StudySolver.SHOOTING and not one_decision:
        raise ScenarioError("shooting solves a task of one decision: min_launch_temperature without burners (optimize.burners_allowed "
                            "false, not varied, no optimize.robust); use nlp or auto", source, "study.solver")
    if solver is StudySolver.AUTO:
        return StudySolver.SHOOTING if one_decision else StudySolver.NLP
    return solver


def _check_task_needs(task: str, scenario, source: str | None) -> None:
    """Refuse at load what every point would fail on (one clear error, not N failed rows)."""
    from ..params import ThermalModel

    if task == "min_fuel":
        if scenario.thermal.model is not ThermalModel.OPEN_ENVELOPE:
            raise ScenarioError("task 'min_fuel' needs thermal.model: open_envelope (burners must heat the envelope)", source, "thermal.model")
        if scenario.burners.count < 1:
            raise ScenarioError("task 'min_fuel' needs at least one burner (burners.count)", source, "burners.count")


def _outputs(raw: Any, source: str | None) -> tuple[str, ...]:
    if isinstance(raw, str):
        raw = [raw]
    if not isinstance(raw, list) or not raw or not all(isinstance(item, str) and item for item in raw):
        raise ScenarioError(f"expected a list of summary fields such as [max_height_m], got {raw!r}", source, "study.outputs")
    return tuple(raw)


def _check_outputs(study: Study, source: str | None, robust_outputs: tuple[str, ...] = ()) -> None:
    """Every output a number of the task's summary (or a varied key), with a "did you mean" otherwise."""
    if study.task.name not in SUMMARY_FIELDS:  # a task registered elsewhere: its fields are its own
        return
    numbers, others = SUMMARY_FIELDS[study.task.name]
    numeric = sorted({*numbers, *(k.path for k in study.keys if k.kind is KeyKind.NUMBER), *robust_outputs})
    for index, name in enumerate(study.outputs):
        if name in numeric:
            continue
        where = f"study.outputs[{index}]"
        if name in others or name in {k.path for k in study.keys}:
            raise ScenarioError(f"{name!r} is not a number (figures plot numbers); numeric outputs: {', '.join(numeric)}", source, where)
        close = difflib.get_close_matches(name, numeric, n=1, cutoff=0.6)
        hint = f"did you mean {close[0]!r}? " if close else ""
        raise ScenarioError(f"unknown output {brief(name)} of task {study.task.name!r}; {hint}numeric outputs: {', '.join(numeric)}", source, where)


def _grid_values(key: StudyKey, raw: Any, source: str | None, where: str) -> tuple[list, str | None]:
    """The SI values of one grid key, and the unit text the file used."""
    if isinstance(raw, Mapping):
        _check_keys(raw, ("start", "stop", "num"), where, source)
        if key.kind is not KeyKind.NUMBER:
            raise ScenarioError(f"a range {{start, stop, num}} needs a quantity; {key.path!r} takes a list of values", source, where)
        missing = [k for k in ("start", "stop", "num") if k not in raw]
        if missing:
            raise ScenarioError(f"missing {', '.join(missing)} in the range {{start, stop, num}}", source, where)
        num = raw["num"]
        if isinstance(num, bool) or not isinstance(num, int) or not 1 <= num <= MAX_POINTS:
            raise ScenarioError(f"expected a whole number of values in [1, {MAX_POINTS}], got {num!r}", source, f"{where}.num")
        start = value_to_si(key, raw["start"], source, f"{where}.start")
        stop = value_to_si(key, raw["stop"], source, f"{where}.stop")
        return [float(v) for v in np.linspace(start, stop, num)], unit_text_of(raw["start"]) or unit_text_of(raw["stop"])
    if not isinstance(raw, list) or not raw:
        raise ScenarioError(f"expected a non-empty list of values or {{start, stop, num}}, got {raw!r}", source, where)
    values = [value_to_si(key, value, source, f"{where}[{i}]") for i, value in enumerate(raw)]
    return values, next((unit_text_of(v) for v in raw if unit_text_of(v)), None)


def _grid(raw: Any, source: str | None):
    if not isinstance(raw, Mapping) or not raw:
        raise ScenarioError(f"expected a mapping of dotted keys to values, got {raw!r}", source, "study.grid")
    keys, axes, units = [], [], {}
    for path, values in raw.items():
        where = f"study.grid.{path}"
        key = resolve_key(path, source, where)
        axis, unit_text = _grid_values(key, values, source, where)
        keys.append(key)
        axes.append(axis)
        units[key.path] = unit_text
    shape = tuple(len(axis) for axis in axes)
    if int(np.prod(shape, dtype=float)) > MAX_POINTS:
        raise ScenarioError(f"expected at most {MAX_POINTS} points, got {' x '.join(map(str, shape))}", source, "study.grid")
    points = tuple({k.path: v for k, v in zip(keys, combo)} for combo in itertools.product(*axes))
    return tuple(keys), points, shape, units


def _distribution(key: StudyKey, raw: Any, source: str | None, where: str) -> tuple[str, list[float], str | None]:
    """One distribution in SI, by the parser the ``uncertainty:`` block uses (:func:`launchopt.uncertainty.parse_distribution`)."""
    if key.kind is not KeyKind.NUMBER:
        raise ScenarioError(f"{key.path!r} is not a quantity; a Monte Carlo samples quantities only", source, where)
    from ..uncertainty import parse_distribution  # the uncertainty: block's reader, loaded for a Monte Carlo study

    distribution, unit_text, _ = parse_distribution(raw, key.unit, source, where, kinds=STUDY_KINDS)
    return distribution.kind.value, list(distribution.parameters), unit_text


def _whole(raw: Any, low: int, high: int, source: str | None, where: str) -> int:
    if isinstance(raw, bool) or not isinstance(raw, int) or not low <= raw <= high:
        raise ScenarioError(f"expected a whole number in [{low}, {high}], got {raw!r}", source, where)
    return raw


def _monte_carlo(raw: Any, spec: TaskSpec, source: str | None, common: dict) -> Study:
    block = _check_keys(raw, _MONTE_CARLO_KEYS, "study.monte_carlo", source)
    for required in ("samples", "seed", "distributions"):
        if required not in block:
            why = " (a study must be reproducible and resumable)" if required == "seed" else ""
            raise ScenarioError(f"missing required key {required!r}{why}", source, f"study.monte_carlo.{required}")
    samples = _whole(block["samples"], 1, MAX_POINTS, source, "study.monte_carlo.samples")
    seed = _whole(block["seed"], 0, 2**63 - 1, source, "study.monte_carlo.seed")
    event = block.get("event", spec.events[0] if spec.events else None)
    if event is not None and event not in spec.events:
        valid = ", ".join(spec.events) or "none"
        known = "" if event in EVENTS else " (unknown event)"
        raise ScenarioError(f"task {spec.name!r} cannot answer event {event!r}{known}; valid events: {valid}", source, "study.monte_carlo.event")
    confidence = block.get("confidence", 0.95)
    if isinstance(confidence, bool) or not isinstance(confidence, (int, float)) or not 0.0 < confidence < 1.0:
        raise ScenarioError(f"expected a confidence level in (0, 1) such as 0.95, got {confidence!r}", source, "study.monte_carlo.confidence")
    raw_distributions = block["distributions"]
    if not isinstance(raw_distributions, Mapping) or not raw_distributions:
        raise ScenarioError(f"expected a mapping of dotted keys to distributions, got {raw_distributions!r}", source, "study.monte_carlo.distributions")
    rng = np.random.default_rng(seed)
    keys, columns, distributions, units = [], [], {}, {}
    for path, raw_distribution in raw_distributions.items():
        where = f"study.monte_carlo.distributions.{path}"
        key = resolve_key(path, source, where)
        kind, parameters, unit_text = _distribution(key, raw_distribution, source, where)
        draw = getattr(rng, kind)  # numpy Generator.normal / uniform / triangular, in the file's order
        columns.append(draw(*parameters, size=samples))
        keys.append(key)
        distributions[key.path] = {"kind": kind, "parameters": parameters}
        units[key.path] = unit_text
    points = tuple({k.path: float(column[i]) for k, column in zip(keys, columns)} for i in range(samples))
    return Study(
        kind=StudyKind.MONTE_CARLO, keys=tuple(keys), points=points, shape=(samples,), display_units=units, seed=seed,
        event=event, confidence=float(confidence), distributions=distributions, **common,
    )
