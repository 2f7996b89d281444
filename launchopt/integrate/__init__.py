"""The integration layer: fixed-step Runge-Kutta methods from tableaus (with sub-steps through ground contact)."""

from .fixed_step import TABLEAUS, Tableau, contact_substeps, fixed_step

__all__ = ["TABLEAUS", "Tableau", "contact_substeps", "fixed_step"]
