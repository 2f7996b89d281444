"""The integration layer: every flight of the model is integrated here.

- :mod:`~launchopt.integrate.methods`: one builder per :class:`~launchopt.params.Method`
  (:data:`METHODS`): explicit Runge-Kutta tableaus (:mod:`~launchopt.integrate.fixed_step`,
  sub-stepping through the stiff ground contact) and cvodes (:mod:`~launchopt.integrate.adaptive`);
- :mod:`~launchopt.integrate.flight`: the built step and grid Functions, a flight over
  piecewise-constant controls (cvodes restarted at every change), chunked up to a distance;
- :mod:`~launchopt.integrate.packed`: many launches on one fixed-step grid;
- :mod:`~launchopt.integrate.events`: ground contact found on a batch of flights;
- :mod:`~launchopt.integrate.summary`: the figures of sampled flights, on a batch;
- :mod:`~launchopt.integrate.span`: where a flight of ``auto`` duration ends.

It imports only the model and below (atmosphere, params, model, compiled).
"""

from .events import EVENT_TIME_TOLERANCE, contact_steps, locate_contacts
from .fixed_step import EULER, MIDPOINT, RK4, Tableau, contact_substeps, rk_step, tableau_step
from .flight import flight, grid_function, ground_substeps, integrate, interpreted_grid, step_controls, step_function
from .methods import METHODS, FixedStep, integrator
from .adaptive import Adaptive
from .packed import PACK, available_cpus, integrate_packs, mapped_grid, sample_grid, thread_budget
from .span import crossing_time, passing_end
from .summary import SUMMARY_FIELDS, flight_summary, quadratic_peaks

__all__ = [
    "METHODS", "FixedStep", "Adaptive", "integrator", "Tableau", "EULER", "MIDPOINT", "RK4", "rk_step", "tableau_step",
    "contact_substeps", "step_function", "interpreted_grid", "grid_function", "integrate", "flight", "step_controls",
    "ground_substeps", "PACK", "available_cpus", "thread_budget", "sample_grid", "mapped_grid", "integrate_packs", "EVENT_TIME_TOLERANCE", "contact_steps",
    "locate_contacts", "SUMMARY_FIELDS", "flight_summary", "quadratic_peaks", "crossing_time", "passing_end",
]
