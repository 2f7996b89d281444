"""Verification of many launches at once: :func:`verify_launch`'s verdicts, one cvodes run for a batch.

A study's shooting answers are hundreds of launches without burns. Verified
one by one (:func:`~launchopt.ocp.verify.verify_launch`) each pays cvodes'
per-step plumbing and the derived outputs of 0.01-s samples. Here launches
that share a model and a flight span are integrated together
(:func:`launchopt.integrate.stacked.stacked_flights`: the same ODE, at the
same tolerances per launch, sampled on the same 0.01-s grid) and checked by
the same :func:`~launchopt.ocp.verify.check_flight`.

The verdicts are verify_launch's:

- a launch with burns, one that touches or sinks to the ground after
  release (verify_launch would stop at the contact and go on past the
  ground), one that has not passed its last obstacle within the longest
  flight, and one whose check fails are all verified again alone by
  verify_launch, so that every failure, and every contact, reads exactly as
  the optimisation's;
- for the others the flight is the one verify_launch re-simulates (below the
  ground is never reached, so the ground model never acts: the NLP's ODE),
  and the trajectory in the verdict carries its derived outputs lazily
  (computed when first read), and its states too: the checks read x, z, vz
  and T_g, resampled at once for the stack; the other states are resampled
  (for the whole stack, to the same numbers) when a trajectory's states are
  first read (:class:`launchopt.integrate.stacked.LaunchSamples`).
"""

from __future__ import annotations

import math
from dataclasses import replace
from functools import partial
from typing import Sequence

import numpy as np

from ..analysis import closed_forms
from ..compiled import evaluate
from ..errors import reraise_interrupt
from ..integrate.stacked import LaunchSamples, stacked_samples
from ..model import build_model, model_options
from ..obstacles import ClearanceRequirement
from ..params import AfterContact, Method, Scenario
from ..simulate import completed_message, mapped_outputs
from ..trajectory import SimulationStatus, Trajectory
from .verify import HEIGHT_TOLERANCE, TEMPERATURE_TOLERANCE, Verification, check_columns, flight_end_time, verify_launch

__all__ = ["verify_launches", "BATCH"]

#: Launches integrated together at most (bounds the memory: launches x samples x states).
BATCH = 256


def _judged(scenario: Scenario, step: float, rtol: float, atol: float, made: dict | None = None) -> Scenario:
    """The scenario as verify_launch re-simulates it (output step, tolerances, stop at ground contact).

    ``made`` keeps the judged settings and ground made so far by the sections they come from (equal
    sections give equal judged ones; a batch's scenarios mostly have equal ones): each made once.
    """
    made = {} if made is None else made
    settings, ground = scenario.simulation, scenario.ground
    if settings not in made:
        made[settings] = replace(settings, step=min(step, settings.duration), rtol=rtol, atol=atol)
    if ground not in made:
        made[ground] = replace(ground, after_contact=AfterContact.STOP)
    return replace(scenario, simulation=made[settings], ground=made[ground])


def _burns(scenario: Scenario) -> bool:
    return any(b.burners for b in scenario.burners.schedule)


def _outputs(options, flight: LaunchSamples | np.ndarray, p: np.ndarray) -> np.ndarray:
    """The model's outputs at every sample of one launch (zero control), samples x outputs.

    ``flight``: the launch's samples, or its states (a pickled LaunchSamples is its states).
    """
    model = build_model(options)
    states = flight.states() if isinstance(flight, LaunchSamples) else flight
    controls = np.zeros((len(states), model.n_controls))
    return evaluate(mapped_outputs(options, len(states)), states.T, controls.T, p)[0].T


def _closed_forms(scenario: Scenario, options, p: np.ndarray) -> dict:
    """A trajectory's closed forms, as simulate computes them."""
    wind = build_model(options).wind_speed(scenario.launch.height, p)
    return closed_forms(scenario.balloon, scenario.site, scenario.wind, scenario.launch, wind)


def verify_launches(
    scenarios: Sequence[Scenario],
    clearances: Sequence[ClearanceRequirement],
    max_envelope_temperatures: Sequence[float],
    *,
    tolerance: float = HEIGHT_TOLERANCE,
    temperature_tolerance: float = TEMPERATURE_TOLERANCE,
    step: float = 0.01,
    rtol: float = 1e-10,
    atol: float = 1e-10,
) -> list[Verification]:
    """:func:`~launchopt.ocp.verify.verify_launch` of each scenario, the batch integrated together.

    Parameters are verify_launch's, one clearance and never-exceed
    temperature per scenario. Returns the verifications in input order.
    """
    count = len(scenarios)
    if not (len(clearances) == len(max_envelope_temperatures) == count):
        raise ValueError("verify_launches: one clearance and one never-exceed temperature per scenario")
    common = dict(tolerance=tolerance, temperature_tolerance=temperature_tolerance, step=step, rtol=rtol, atol=atol)
    results: list[Verification | None] = [None] * count
    groups: dict[tuple, list[int]] = {}
    made: dict = {}  # the sections as judged, by the sections they come from
    judged = [_judged(s, step, rtol, atol, made) for s in scenarios]
    for k, scenario in enumerate(judged):
        if _burns(scenario):
            continue
        settings = scenario.simulation
        n_steps = max(1, math.ceil(settings.duration / settings.step - 1e-9))
        key = (model_options(scenario), settings.auto, settings.duration, settings.tail if settings.auto else 0.0, n_steps)
        groups.setdefault(key, []).append(k)
    for (options, auto, duration, tail, n_steps), members in groups.items():
        for start in range(0, len(members), BATCH):
            chunk = members[start : start + BATCH]
            for k, verdict in zip(chunk, _verify_group([judged[k] for k in chunk], options, auto, duration, tail, n_steps,
                                                       [clearances[k] for k in chunk],
                                                       [max_envelope_temperatures[k] for k in chunk], tolerance,
                                                       temperature_tolerance, rtol, atol)):
                results[k] = verdict
    for k in range(count):
        if results[k] is None:  # burns, ground, not passed or failed: verify_launch's own verdict
            results[k] = verify_launch(scenarios[k], clearances[k], max_envelope_temperatures[k], **common)
    return results  # type: ignore[return-value]


def _verify_group(scenarios, options, auto, duration, tail, n_steps, clearances, limits, tolerance, temperature_tolerance,
                  rtol, atol) -> list[Verification | None]:
    """The verdicts of launches of one model and span that clear everything in the air; None for the rest."""
    model = build_model(options)
    p = np.array([model.parameters(s) for s in scenarios])
    winds = model.release_wind_speeds(np.array([s.launch.height for s in scenarios]), p)
    x0 = np.array([model.initial_state(s.launch, w) for s, w in zip(scenarios, winds)])
    h = duration / n_steps
    names = model.state_names
    ix, iz, ivz, itg = (names.index(name) for name in ("x", "z", "vz", "Tg"))
    until = (np.array([s.end_distance for s in scenarios], dtype=float), tail) if auto else None
    try:
        # the states the checks read resampled now; the others when a trajectory's states are read
        samples, passed = stacked_samples(options, x0, p, h, n_steps, rtol=rtol, atol=atol, until=until, ix=ix,
                                          columns=(ix, iz, ivz, itg))
    except RuntimeError as exc:
        reraise_interrupt(exc)
        return [None] * len(scenarios)  # each verified alone: its failure reported as verify_launch reports it
    verdicts: list[Verification | None] = []
    longest = max(flight.count for flight in samples)
    times = h * np.arange(longest)  # every launch's times are the first of these (read-only views)
    times.setflags(write=False)
    no_controls = np.broadcast_to(0.0, (longest, model.n_controls))
    for j, scenario in enumerate(scenarios):
        flight = samples[j]
        z = flight.column(iz)
        if not passed[j] or len(z) < 2 or not np.min(z[1:]) > 0.0 or not flight.finite():
            verdicts.append(None)
            continue
        t = times[: flight.count]
        trajectory = Trajectory(
            t=t, states=flight, controls=no_controls[: len(t)],
            outputs=partial(_outputs, options, flight, p[j]),
            state_names=names, control_names=model.control_names, output_names=model.output_names,
            scenario=scenario, method=Method.CVODES, step=h, status=SimulationStatus.COMPLETED,
            message=completed_message(scenario), closed_form=partial(_closed_forms, scenario, options, p[j]),
        )
        x = flight.column(ix)
        verdict = check_columns(t, x, z, flight.column(itg), flight.column(ivz), True, clearances[j], limits[j],
                                tolerance=tolerance, temperature_tolerance=temperature_tolerance, trajectory=trajectory,
                                end_time=flight_end_time(t, x, scenario))
        verdicts.append(verdict if verdict.clears else None)
    return verdicts
