"""One set of statuses for ``simulate``, ``optimize`` and ``study``, each meaning one thing.

:data:`STATUSES` is the table README's "Statuses" section shows: for each
status what it means, the exit code of a command whose result it is, and
whether the answer fields of a summary (heights, the least temperature or
fuel) hold numbers. :func:`exit_code` is the one mapping the CLI uses.
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["Status", "STATUSES", "exit_code", "SUCCESSFUL"]

EXIT_OK, EXIT_NOT_SUCCESSFUL, EXIT_FAILURE = 0, 1, 3


@dataclass(frozen=True)
class Status:
    name: str
    meaning: str
    exit: int  #: exit code of a command whose result has this status
    answered: str  #: what the summary's answer fields hold


STATUSES: dict[str, Status] = {s.name: s for s in (
    # simulate (and a study of it): every one an answer
    Status("completed", "the flight reached its end without touching the ground after lift-off", EXIT_OK, "numbers"),
    Status("ground_contact", "the balloon touched the ground after lift-off (the flight stopped there, or rebounded and went on)",
           EXIT_OK, "numbers; ground_contact holds the first touchdown"),
    Status("no_liftoff", "the launch condition (Eq. 5) is not met: the balloon stays on the ground", EXIT_OK,
           "release figures; flight figures null"),
    # simulate with duration: auto, optimize, study
    Status("not_reached", "an obstacle is not reached within the longest flight (max_duration / max_horizon); optimize answers "
           "the ground alone over that flight", EXIT_NOT_SUCCESSFUL,
           "simulate: numbers to the cap; optimize: the ground-only least temperature or fuel, obstacles' achieved_m null"),
    # optimize (and a study of it)
    Status("success", "Ipopt converged and the re-simulation clears every constraint", EXIT_OK, "numbers"),
    Status("acceptable", "Ipopt stopped at its acceptable tolerances and the re-simulation clears every constraint", EXIT_OK, "numbers"),
    Status("infeasible", "no decision meets the constraints, e.g. it needs more than the never-exceed temperature (the message "
           "names the constraint)", EXIT_NOT_SUCCESSFUL, "least temperature / fuel null; the diagnosis flight's heights"),
    Status("verification_failed", "Ipopt converged but the re-simulation violates a constraint by more than the tolerance (a robust "
           "task: or its verification scan finds a strike, or its Monte Carlo's upper bound on P(strike) is above the risk)",
           EXIT_NOT_SUCCESSFUL, "least temperature / fuel null; the re-simulated heights"),
    Status("iteration_limit", "Ipopt ran out of iterations or time", EXIT_FAILURE, "null"),
    Status("restoration_failed", "Ipopt's feasibility restoration failed", EXIT_FAILURE, "null"),
    Status("invalid_number", "NaN or inf in the functions or the solution", EXIT_FAILURE, "null"),
    Status("solver_error", "any other failure of Ipopt", EXIT_FAILURE, "null"),
    # integration failures and study rows
    Status("integrator_error", "the integrator failed", EXIT_FAILURE, "null"),
    Status("non_finite", "the integration produced NaN or inf", EXIT_FAILURE, "null"),
    Status("invalid_scenario", "a study point's values are out of range (the message names the key)", EXIT_NOT_SUCCESSFUL, "null"),
    Status("internal_error", "a bug: please report it", EXIT_FAILURE, "null"),
)}

#: Statuses that answer the question asked (a study row's ``success``).
SUCCESSFUL = frozenset({"completed", "ground_contact", "no_liftoff", "success", "acceptable"})


def exit_code(status: str) -> int:
    """The exit code of a command whose result has ``status`` (unknown statuses: 3, a failure)."""
    entry = STATUSES.get(status)
    return EXIT_FAILURE if entry is None else entry.exit


def markdown_table() -> str:
    """README's status table, from :data:`STATUSES`."""
    rows = ["| status | meaning | exit code | answer fields |", "|---|---|---|---|"]
    rows += [f"| `{s.name}` | {s.meaning} | {s.exit} | {s.answered} |" for s in STATUSES.values()]
    return "\n".join(rows)
