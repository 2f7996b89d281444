"""The integration layer: fixed-step Runge-Kutta methods from tableaus (with sub-steps through ground contact), and the end of an ``auto`` flight."""

from .fixed_step import TABLEAUS, Tableau, contact_substeps, fixed_step
from .span import crossing_time, passing_end

__all__ = ["TABLEAUS", "Tableau", "contact_substeps", "crossing_time", "fixed_step", "passing_end"]
