"""Optimal control of a launch: direct collocation of the shared model, Ipopt, verification.

Layout (imports flow downwards):

``collocation``  schemes (Legendre, Radau) and defect equations, for any ``f(x, u, p)``
``nlp``          a named NLP builder over ``nlpsol``/Ipopt with parameter-driven scaling
``flight``       the model integrated without a ground (initial guess, verification)
``verify``       re-simulation with :func:`launchopt.simulate` and constraint checks
``launch``       the launch as a multi-phase NLP, obstacle edges as free-time phase boundaries
``result``       :class:`OptimizationResult` and its statuses
``tasks``        :func:`min_launch_temperature`

Example::

    from launchopt.obstacles import ClearanceRequirement, Obstacle
    from launchopt.ocp import min_launch_temperature

    clearance = ClearanceRequirement((Obstacle("powerline", 150.0, 0.0, 15.0),), margin=2.0)
    result = min_launch_temperature(scenario, clearance)
    result.success, result.objective, result.verification.max_violation
"""

from .collocation import CollocationMethod, CollocationScheme, collocation_defects, collocation_scheme, interval_times
from .nlp import IPOPT_QUIET, BuiltNlp, NlpBuilder, NlpSolution
from .result import CollocationTrajectory, OptimizationResult, OptimizationStatus, Task, status_from_ipopt
from .tasks import DEFAULT_SMOOTH_ABS, min_launch_temperature
from .verify import HEIGHT_TOLERANCE, TEMPERATURE_TOLERANCE, CheckKind, ConstraintCheck, Verification, verify_launch

__all__ = [
    "BuiltNlp",
    "CheckKind",
    "CollocationMethod",
    "CollocationScheme",
    "CollocationTrajectory",
    "ConstraintCheck",
    "DEFAULT_SMOOTH_ABS",
    "HEIGHT_TOLERANCE",
    "IPOPT_QUIET",
    "NlpBuilder",
    "NlpSolution",
    "OptimizationResult",
    "OptimizationStatus",
    "TEMPERATURE_TOLERANCE",
    "Task",
    "Verification",
    "collocation_defects",
    "collocation_scheme",
    "interval_times",
    "min_launch_temperature",
    "status_from_ipopt",
    "verify_launch",
]
