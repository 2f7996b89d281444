"""A task's verdicts in words: not reached, and why even the diagnosis flight fails.

Apart from :mod:`launchopt.ocp.driver` (which re-exports them) so that the
shooting solver of a one-decision study words its verdicts as the driver does
without loading the NLP machinery.
"""

from __future__ import annotations

from dataclasses import replace
from typing import TYPE_CHECKING

from .result import OptimizationResult, OptimizationStatus
from .verify import CheckKind, Verification

if TYPE_CHECKING:
    from ..obstacles import ClearanceRequirement

__all__ = ["not_reached_result", "diagnose"]


def not_reached_result(why: str, ground_only: OptimizationResult, clearance: ClearanceRequirement) -> OptimizationResult:
    """NOT_REACHED with the ground-only answer; INFEASIBLE if even that has none (the ground alone cannot be met)."""
    if ground_only.status is OptimizationStatus.INFEASIBLE:
        return replace(ground_only, message=f"{why}; and {ground_only.message}", clearance=clearance)
    answer = "" if not ground_only.success else " (the answer over the whole flight, ground only)"
    return replace(ground_only, status=OptimizationStatus.NOT_REACHED, success=False, clearance=clearance,
                   message=f"{why}; without it: {ground_only.message}{answer}")


def diagnose(diagnosis: Verification, how: str, end: str, nothing: str) -> str:
    """Plain words for why even the diagnosis flight fails.

    Parameters
    ----------
    diagnosis : Verification
        The diagnosis flight checked.
    how : str
        What it does, after "even" (``"at 120.00 degC"``, ``"with full burners from 1 s and ..."``).
    end : str
        The flight's end in words (:func:`~launchopt.ocp.horizon.flight_end_words`).
    nothing : str
        The verdict the reasons follow (``"no release temperature up to 120.00 degC clears"``).
    """
    if diagnosis.trajectory is None:
        return f"{nothing}: even the flight {how} could not be simulated: {diagnosis.message}"
    reasons = []
    contact = diagnosis.continued_from
    for check in diagnosis.failures:
        needs = f"{check.name} {check.where} needs {check.required:.2f} m"
        if check.kind is CheckKind.GROUND and not diagnosis.trajectory.lifted_off:
            reasons.append(f"the balloon does not lift off {how} (Eq. 5 not met)")
        elif check.kind is CheckKind.GROUND:
            when = "" if contact is None else f" (ground contact at {contact:.1f} s)"
            reasons.append(f"the balloon is back on the ground before {end} even {how}{when}")
        elif check.kind is CheckKind.OBSTACLE and check.achieved is None:
            why = "the balloon is back on the ground long before it gets there" if contact is not None else f"the balloon does not get there {how}"
            reasons.append(f"{needs}; {why}")
        elif check.kind is CheckKind.OBSTACLE and check.achieved <= 0.0:
            reasons.append(f"{needs}; the balloon is back on the ground before it gets there")
        elif check.kind is CheckKind.OBSTACLE:
            reasons.append(f"{needs}; the best reachable height there is {check.achieved:.2f} m {how}")
        else:
            reasons.append(f"{check.describe()} even {how}")
    return f"{nothing}: " + "; ".join(reasons)
