"""Pilot burn plans: a continuous q(t) turned into on/off burns of whole burners.

A pilot does not set 37 % of the installed power; they open one or more
blast valves for a few seconds. :func:`pilot_burns` turns the optimal
:class:`~launchopt.ocp.schedule.BurnerSchedule` into :class:`launchopt.params.Burn`
tuples (start, end, burners) with a shortest burn, on a time grid a pilot can
follow (0.1 s by default):

- the demand is the energy the optimum burns, E(t) = count * integral of q
  (burner-seconds);
- a burn starts as soon as the demand runs ahead of what the plan has burnt
  (its start rounded *down* to the grid), with as many burners as the
  demand's peak over the next ``min_burn`` seconds needs;
- it lasts at least ``min_burn`` and goes on while the demand of the next
  ``min_burn`` seconds is not covered yet (its end rounded *up*), so a
  full-power stretch is one burn of the same length and a thin stretch
  becomes pulses of ``min_burn``.

So the plan has burnt at least as much as the optimum at every instant
(less by at most a rounding of 1e-3 burner-seconds) and in total: it lifts
at least as early, and uses at least as much propane. What it can break is
the never-exceed temperature: where the optimum holds T_g at the limit
with a trickle of heat, a whole-burner pulse overshoots it. The plan is
therefore re-simulated (:func:`verify_plan`, with :func:`launchopt.simulate`
on the scenario with the plan as its burn schedule) and judged on its own.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from ..errors import ParameterError
from ..obstacles import ClearanceRequirement
from ..params import Burn, Scenario
from .schedule import BurnerSchedule
from .verify import HEIGHT_TOLERANCE, Verification, verify_launch

__all__ = ["DEFAULT_MIN_BURN", "DEFAULT_PLAN_RESOLUTION", "PilotPlan", "pilot_burns", "verify_plan"]

DEFAULT_MIN_BURN = 2.0  #: Shortest burn of a pilot plan. [s]
DEFAULT_PLAN_RESOLUTION = 0.1  #: Time grid of a pilot plan's starts and ends. [s]
_DEMAND_SLACK = 1e-3  # [burner-seconds] demand below this is no reason to burn (Ipopt leaves ~1e-8 q on "off")


@dataclass(frozen=True)
class PilotPlan:
    """A burn plan of whole burners and its re-simulation.

    Attributes
    ----------
    burns : tuple of Burn
        In time order, without overlap.
    min_burn, resolution : float
        Shortest burn and time grid of the plan. [s]
    fuel : float
        Propane the plan burns (from the burns themselves). [kg]
    verification : Verification or None
        Re-simulation of the plan (:func:`launchopt.simulate`).
    message : str
        The verdict in words, beside the continuous optimum.
    """

    burns: tuple[Burn, ...]
    min_burn: float
    resolution: float
    fuel: float
    verification: Verification | None
    message: str

    @property
    def clears(self) -> bool:
        """The re-simulated plan meets every constraint within the tolerances."""
        return self.verification is not None and self.verification.clears

    def summary(self) -> dict:
        """Verdict of the plan's re-simulation as a JSON-ready dict."""
        v = self.verification
        finite = lambda value: None if value is None or not math.isfinite(value) else float(value)  # noqa: E731
        return {
            "clears": self.clears,
            "fuel_kg": self.fuel,
            "min_burn_s": self.min_burn,
            "max_violation_m": None if v is None else finite(v.max_violation),
            "temperature_violation_K": None if v is None else finite(v.temperature_violation),
            "message": self.message,
        }

    def as_dicts(self) -> list[dict[str, float | int]]:
        """The burns as ``{start_s, end_s, burners}`` (summary.json's ``burn_plan``)."""
        return [{"start_s": b.start, "end_s": b.end, "burners": b.burners} for b in self.burns]


def _grid(value: float, resolution: float, up: bool) -> float:
    """``value`` rounded to the grid (up or down), a few ulps of slack so grid points stay put."""
    steps = value / resolution
    steps = math.ceil(steps - 1e-9) if up else math.floor(steps + 1e-9)
    return round(steps * resolution, 9)


def _time_of_demand(edges: np.ndarray, cumulative: np.ndarray, target: float) -> float:
    """First time the cumulative demand reaches ``target`` (it is piecewise linear, non-decreasing)."""
    i = int(np.searchsorted(cumulative, target, side="left"))
    if i == 0:
        return float(edges[0])
    rise = cumulative[i] - cumulative[i - 1]
    return float(edges[i - 1] + (edges[i] - edges[i - 1]) * (target - cumulative[i - 1]) / rise)


def pilot_burns(schedule: BurnerSchedule, count: int, *, min_burn: float = DEFAULT_MIN_BURN,
                resolution: float = DEFAULT_PLAN_RESOLUTION, burners_from: float = 0.0) -> tuple[Burn, ...]:
    """On/off burns of whole burners that burn at least what ``schedule`` burns, at every instant.

    Parameters
    ----------
    schedule : BurnerSchedule
        The continuous optimum, q of ``count`` burners.
    count : int
        Installed burners.
    min_burn : float
        Shortest burn (a burn near the horizon may be cut by it); 0 means
        one grid step. [s]
    resolution : float
        Time grid of the starts and ends. [s]
    burners_from : float
        No burn starts before this (the reaction delay). [s]

    Returns
    -------
    tuple of Burn
        Adjacent burns with the same number of burners are merged.
    """
    if isinstance(count, bool) or not isinstance(count, int) or count < 1:
        raise ParameterError("burners.count", f"expected at least one installed burner, got {count!r}")
    if not (math.isfinite(resolution) and resolution > 0.0):
        raise ParameterError("resolution", f"expected a positive number of seconds, got {resolution!r}")
    if not (math.isfinite(min_burn) and min_burn >= 0.0):
        raise ParameterError("min_burn", f"expected a number of seconds >= 0, got {min_burn!r}")
    min_burn = max(min_burn, resolution)
    edges = np.asarray(schedule.edges)
    horizon = float(edges[-1])
    demand = count * schedule.cumulative()  # burner-seconds at each edge

    def demand_at(t: float) -> float:
        return float(np.interp(min(t, horizon), edges, demand))

    burns: list[Burn] = []
    burnt, free_from = 0.0, float(edges[0])
    while demand[-1] - burnt > _DEMAND_SLACK and free_from < horizon - 1e-9:
        due = _time_of_demand(edges, demand, burnt + _DEMAND_SLACK)
        start = max(_grid(due, resolution, up=False), burners_from, free_from)
        if start >= horizon - 1e-9:
            break
        window = (edges[:-1] < start + min_burn) & (edges[1:] > start)
        peak = float(np.max(schedule.fractions[window])) * count if np.any(window) else 1.0
        burners = int(min(count, max(1, math.ceil(peak - 1e-6))))
        end = min(_grid(start + min_burn, resolution, up=True), horizon)
        while end < horizon and burnt + burners * (end - start) < demand_at(end + min_burn) - _DEMAND_SLACK:
            end = min(round(end + resolution, 9), horizon)
        if end - start < min_burn:  # cut by the horizon: start earlier if there is room
            start = max(burners_from, free_from, _grid(end - min_burn, resolution, up=False))
        burnt += burners * (end - start)
        if burns and burns[-1].burners == burners and abs(burns[-1].end - start) < 1e-9:
            burns[-1] = Burn(burns[-1].start, end, burners)
        else:
            burns.append(Burn(start, end, burners))
        free_from = end
    return tuple(burns)


def verify_plan(
    scenario: Scenario,
    burns: tuple[Burn, ...],
    clearance: ClearanceRequirement,
    max_envelope_temperature: float,
    *,
    min_burn: float,
    resolution: float,
    continuous_fuel: float,
    continuous_clears: bool,
    tolerance: float = HEIGHT_TOLERANCE,
    min_final_height: float | None = None,
    min_final_climb_rate: float | None = None,
) -> PilotPlan:
    """Re-simulate ``burns`` as the scenario's burn schedule and word the verdict beside the optimum.

    Parameters
    ----------
    scenario : Scenario
        The launch at the release temperature of the optimum.
    burns : tuple of Burn
        The plan (:func:`pilot_burns`).
    clearance, max_envelope_temperature, tolerance, min_final_height, min_final_climb_rate
        As for :func:`launchopt.ocp.verify.verify_launch`.
    min_burn, resolution : float
        Recorded in the plan. [s]
    continuous_fuel : float
        Propane of the continuous optimum, for the comparison. [kg]
    continuous_clears : bool
        Whether the continuous optimum's re-simulation cleared everything.
    """
    burners = scenario.burners
    fuel = sum(b.burners * (b.end - b.start) for b in burns) * burners.power / burners.fuel_heating_value
    planned = replace(scenario, burners=replace(burners, schedule=tuple(burns)))
    verification = verify_launch(planned, clearance, max_envelope_temperature, tolerance=tolerance,
                                 min_final_height=min_final_height, min_final_climb_rate=min_final_climb_rate)
    words = "; ".join(f"{b.burners} burner{'s' if b.burners > 1 else ''} {b.start:.1f}-{b.end:.1f} s" for b in burns) or "no burn"
    versus = f"{fuel:.3f} kg against {continuous_fuel:.3f} kg for the continuous optimum"
    if verification.clears:
        message = f"pilot plan ({words}) clears every constraint, {versus}"
    elif continuous_clears:
        message = f"pilot plan ({words}) FAILS where the continuous optimum passes: {verification.message}; {versus}"
    else:
        message = f"pilot plan ({words}) fails, as the continuous optimum does: {verification.message}; {versus}"
    return PilotPlan(tuple(burns), float(min_burn), float(resolution), float(fuel), verification, message)
