"""What a launch NLP minimises (:class:`Objective`) and the Ipopt options of the launch tasks.

Apart from :mod:`launchopt.ocp.launch` (which builds the NLP) so that a task's
:class:`~launchopt.ocp.spec.Specification` can be made without loading the
NLP machinery: the shooting solver of a one-decision study makes them too.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    import numpy as np

    from ..model import Model

__all__ = ["DEFAULT_IPOPT_OPTIONS", "Objective", "RELEASE_TEMPERATURE", "FINAL_FUEL"]

#: Ipopt options of the launch tasks, each overridden by an ``ipopt_options`` entry. ``max_wall_time``
#: [s] bounds one solve so that a sweep of thousands cannot stall on a point: Ipopt then returns
#: Maximum_WallTime_Exceeded, an ITERATION_LIMIT result with the raw status in ``solver_status``. It
#: is checked between iterations, not inside a factorisation (see
#: :data:`launchopt.ocp.nlp.IPOPT_LINEAR_SOLVER` for the one kind that took minutes). 60 s leaves a
#: loaded machine ample room over the largest grid a scenario allows (BENCHMARKS.md).
DEFAULT_IPOPT_OPTIONS: dict[str, Any] = {"ipopt.tol": 1e-9, "ipopt.max_iter": 300, "ipopt.max_wall_time": 60.0}


@dataclass(frozen=True)
class Objective:
    """What the launch NLP minimises: a state at the release or at the end (Dymos' ``loc="initial" | "final"``).

    Attributes
    ----------
    state : str
        The state minimised (a model state name).
    at_end : bool
        At the end of the flight (else at the release).
    tie_break : str or None
        A state at the end added with the weight of the NLP parameter ``fuel_weight``.
    """

    state: str
    at_end: bool = False
    tie_break: str | None = None

    def value(self, model: Model, nodes: np.ndarray) -> float:
        """The minimised state of a solution's node states (n_states x N + 1). [SI]"""
        return float(nodes[model.state_index(self.state), -1 if self.at_end else 0])


#: T_g at release (+ fuel_weight * the final fuel, a tie-break among burn schedules).
RELEASE_TEMPERATURE = Objective("Tg", tie_break="fuel_mass")
#: The propane burnt by the end of the flight.
FINAL_FUEL = Objective("fuel_mass", at_end=True)
