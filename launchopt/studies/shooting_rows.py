"""A study's points solved by shooting, as study rows: the stream the study runner writes.

:func:`shooting_results` builds each point's scenario and task, solves all the
points together (:mod:`launchopt.studies.shooting`), verifies each results
chunk's answers together and yields the rows chunk by chunk; every failure is
a row, classified as :func:`launchopt.studies.execute.evaluate_point` does.
"""

from __future__ import annotations

import time
from dataclasses import replace
from typing import Any, Iterator

from ..errors import ScenarioError
from ..ocp.result import OptimizationResult
from ..scenario import scenario_from_dict
from .execute import PointResult, exception_outcome, failed_outcome
from .keys import apply_inputs
from .results import flatten, make_row
from .shooting import _Point, _prepare, _result, _roots, _verified
from .tasks import EVENTS

__all__ = ["shooting_results"]


def shooting_results(study, indices: list[int], sizes: list[int]) -> Iterator[list[PointResult]]:
    """Compute the study's points ``indices`` by shooting; yield their results in chunks of ``sizes``.

    Every failure is a row, as :func:`launchopt.studies.execute.evaluate_point`
    makes it: an invalid point ``invalid_scenario``, a solver failure its
    status, an unexpected exception ``internal_error`` (flagged).
    """
    events = (study.event,) if study.event else tuple(study.task.events)
    base = study.point_base()
    prepared: dict[int, _Point] = {}
    failed: dict[int, tuple[dict, bool]] = {}
    seconds: dict[int, float] = {}
    for index in indices:
        started = time.perf_counter()
        try:
            scenario = scenario_from_dict(apply_inputs(base, study.points[index]), source=study.source, default_name=f"point {index}")
        except ScenarioError as exc:
            failed[index] = (failed_outcome("invalid_scenario", exc), False)
        else:
            try:
                prepared[index] = replace(_prepare(scenario), index=index)
            except Exception as exc:  # noqa: BLE001 - as evaluate_point: a failed row, a bug flagged
                failed[index] = exception_outcome(exc)
        seconds[index] = time.perf_counter() - started
    order = sorted(prepared)
    try:
        roots, grounds = _roots([prepared[i] for i in order], None)
    except Exception as exc:  # noqa: BLE001 - the batch failed: every point of it is a failed row, as evaluate_point makes it
        roots, grounds = [], {}
        for i in order:
            failed[i] = exception_outcome(exc)
    solved = {i: (k, root) for k, (i, root) in enumerate(zip(order, roots))}
    position = 0
    for size in sizes:
        chunk = []
        # the chunk's answers verified together (a chunk's re-simulated flights held at a time, not the study's)
        members = [index for index in indices[position : position + size] if index in solved]
        started = time.perf_counter()
        try:
            checked, verifications, unreached = _verified([prepared[i] for i in members], [solved[i][1] for i in members], None)
            verified = dict(zip(members, verifications))
            solved.update({index: (solved[index][0], root) for index, root in zip(members, checked)})
            grounds.update({solved[members[j]][0]: ground for j, ground in unreached.items()})  # found not reached by the check
        except Exception as exc:  # noqa: BLE001 - as below: these points' rows fail, the study goes on
            verified = {}
            for index in members:
                failed[index] = exception_outcome(exc)
                del solved[index]
        share = (time.perf_counter() - started) / max(1, len(members))
        for index in indices[position : position + size]:
            started = time.perf_counter()
            if index in solved:
                k, root = solved[index]
                try:
                    outcome, internal = _outcome(_result(prepared[index], root, grounds.get(k), verified.get(index))), False
                except Exception as exc:  # noqa: BLE001 - one point's failure must not lose the study
                    outcome, internal = exception_outcome(exc)
                spent = seconds[index] + root.seconds + share + time.perf_counter() - started
            else:
                (outcome, internal), spent = failed[index], seconds[index]
            flat = flatten(outcome.get("summary") or {})
            answers = {name: (EVENTS[name].test(flat) if outcome.get("success") else None) for name in events}
            chunk.append(PointResult(index, make_row(index, study.points[index], outcome, answers), spent, internal))
        position += size
        yield chunk


def _outcome(result: OptimizationResult) -> dict[str, Any]:
    """A task's result dict (:mod:`launchopt.studies.tasks`) of a shooting answer."""
    # the answer's error from the batch step (the error check) and that step, for a script to read
    summary = {**result.summary(), "solver": "shooting", "temperature_error_K": result.extras.get("temperature_error_K"),
               "batch_step_s": result.extras.get("step_s")}
    return {"success": bool(result.success), "status": summary["status"], "message": summary["message"], "summary": summary}
