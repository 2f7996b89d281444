"""Uncertain values of a scenario: the ``uncertainty:`` block, its distributions, samples, bounds and scans.

::

    uncertainty:
      wind.speed: {interval: [9 kn, 13 kn]}              # worst_case: every value in it
      balloon.lift_coefficient: {normal: [0.25, 0.025]}  # chance: P(strike) over these
      balloon.drag_coefficient_lateral: {triangular: [0.56, 0.70, 0.84]}
      wind.speed: {normal: [0 kn, 1.5 kn], offset: true} # about the scenario's own wind.speed

Each entry is a dotted scenario key (a quantity, as a study varies, or one of a
list's entries: ``wind.gusts[0].amplitude``) and one
distribution in the syntax of ``study.monte_carlo.distributions`` —
``uniform: [low, high]``, ``triangular: [low, mode, high]``,
``normal: [mean, standard deviation]`` (a spread: ``"2 degC"`` is 2 K) — or
``interval: [low, high]``, a range with no probabilities (worst_case only).
``offset: true`` makes the values offsets from the scenario's own value, so a
study that varies that key moves the distribution with it.

Plain floats and numpy, SI inside. :func:`parse_distribution` is the one parser of
the distribution syntax (the study's Monte Carlo uses it too); the keys are
checked against the schema the caller passes (:data:`launchopt.schema.SCHEMA`).
"""

from .._lazy import lazy_exports

#: Public names and the submodule each lives in, imported on first use (PEP 562): a grid study reads the
#: distribution kinds (:mod:`.distributions`) and needs the reader and the uncertain values only for a block.
_LAZY = {
    "PARAMETER_NAMES": ".distributions", "STUDY_KINDS": ".distributions", "Distribution": ".distributions",
    "DistributionKind": ".distributions",
    "parse_distribution": ".reader", "parse_uncertainty": ".reader",
    "UncertainValue": ".values", "Uncertainty": ".values", "scenario_at": ".values",
}


__getattr__, __dir__ = lazy_exports(__name__, _LAZY, globals())


__all__ = ["DistributionKind", "Distribution", "UncertainValue", "Uncertainty", "parse_distribution", "parse_uncertainty",
           "scenario_at", "PARAMETER_NAMES", "STUDY_KINDS"]
