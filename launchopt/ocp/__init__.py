"""Optimal control of a launch: direct collocation of the shared model, Ipopt, verification.

Layout (imports flow downwards):

``collocation``  schemes (Legendre, Radau) and defect equations, for any ``f(x, u, p)``
``nlp``          a named NLP builder over ``nlpsol``/Ipopt with parameter-driven scaling
``flight``       the model integrated without a ground (initial guess, verification)
``verify``       re-simulation with :func:`launchopt.simulate` and constraint checks
``phases``       phases between obstacle edges (free crossing times) and fixed times (reaction delay)
``launch``       the launch as a multi-phase collocation NLP over those phases (one flight or several)
``values``       its numbers: parameters, scaling, bounds and guess of each flight
``schedule``     burner fraction q(t) held per interval, its re-simulation, the hottest flight allowed
``plan``         pilot burn plans of whole burners from a q(t), re-simulated
``result``       :class:`OptimizationResult` and its statuses
``solution``     from a solved NLP to a result's trajectory and schedule
``spec``         a task as a :class:`Specification`: objective, free initial states, controls, constraints, diagnosis flight
``driver``       :func:`solve`, the one driver of every task: guess, phases, build, solve, verify, diagnose, result
``fuel``         :func:`min_fuel` and the burner inputs both burner tasks check
``tasks``        :func:`min_launch_temperature` (burners as decisions too when allowed) and :data:`TASKS`, every task by its Task
``shared``       one burn plan for several flights: q(t) on a common grid of fixed times (robust tasks)
``montecarlo``   many launches of one decision on the compiled batch grid: which strike, by how much
``robust``       a task over the ``uncertainty:`` block: :class:`RobustProblem`, :class:`RobustReport`
``worst_case``   clear every value in the bounds: vertices, the NLP, a fine scan adding striking values
``chance``       P(strike) <= risk: exact by a quantile, or sampled scenarios with a back-off; verified

Example::

    from launchopt.obstacles import ClearanceRequirement, Obstacle
    from launchopt.ocp import min_fuel, min_launch_temperature

    clearance = ClearanceRequirement((Obstacle("powerline", 150.0, 0.0, 15.0),), margin=2.0)
    result = min_launch_temperature(scenario, clearance)
    result.success, result.objective, result.verification.max_violation

    fuel = min_fuel(scenario, clearance, reaction_delay=1.0)   # open_envelope with burners
    fuel.fuel, fuel.schedule.describe(), fuel.pilot_plan.burns, fuel.pilot_plan.message
"""

from .._lazy import lazy_exports

#: Public names and the submodule each lives in, imported on first use (PEP 562): the shooting solver of a
#: one-decision study imports a few light submodules (result, spec, tasks, verify, verify_many) and
#: should not load the NLP machinery (nlp, launch, phases, collocation, driver, robust tasks) it never runs.
_LAZY = {
    "CollocationMethod": ".collocation", "CollocationScheme": ".collocation", "collocation_defects": ".collocation", "collocation_scheme": ".collocation", "interval_times": ".collocation",
    "solve": ".driver",
    "DEFAULT_FUEL_WEIGHT": ".fuel", "fuel_task": ".fuel", "min_fuel": ".fuel",
    "DEFAULT_IPOPT_OPTIONS": ".objective", "FINAL_FUEL": ".objective", "RELEASE_TEMPERATURE": ".objective", "Objective": ".objective",
    "IPOPT_LINEAR_SOLVER": ".nlp", "IPOPT_QUIET": ".nlp", "BuiltNlp": ".nlp", "NlpBuilder": ".nlp", "NlpSolution": ".nlp",
    "DEFAULT_MIN_BURN": ".plan", "PilotPlan": ".plan", "pilot_burns": ".plan",
    "CollocationTrajectory": ".result", "OptimizationResult": ".result", "OptimizationStatus": ".result", "Task": ".result", "status_from_ipopt": ".result",
    "BurnerSchedule": ".schedule", "hottest_schedule": ".schedule", "simulate_schedule": ".schedule", "verify_schedule": ".schedule",
    "Constraints": ".spec", "Controls": ".spec", "Diagnosis": ".spec", "Flight": ".spec", "SolveOptions": ".spec", "Specification": ".spec", "Words": ".spec",
    "DEFAULT_SMOOTH_ABS": ".tasks", "TASKS": ".tasks", "min_launch_temperature": ".tasks", "release_temperature_task": ".tasks", "run_task": ".tasks",
    "CLIMB_RATE_TOLERANCE": ".verify", "HEIGHT_TOLERANCE": ".verify", "TEMPERATURE_TOLERANCE": ".verify", "CheckKind": ".verify", "ConstraintCheck": ".verify", "Verification": ".verify", "check_flight": ".verify", "verify_launch": ".verify",
}


__getattr__, __dir__ = lazy_exports(__name__, _LAZY, globals())


__all__ = [
    "Constraints",
    "Controls",
    "Diagnosis",
    "FINAL_FUEL",
    "Flight",
    "Objective",
    "RELEASE_TEMPERATURE",
    "SolveOptions",
    "Specification",
    "TASKS",
    "Words",
    "fuel_task",
    "release_temperature_task",
    "run_task",
    "solve",
    "BuiltNlp",
    "BurnerSchedule",
    "CLIMB_RATE_TOLERANCE",
    "DEFAULT_FUEL_WEIGHT",
    "DEFAULT_IPOPT_OPTIONS",
    "DEFAULT_MIN_BURN",
    "PilotPlan",
    "check_flight",
    "hottest_schedule",
    "min_fuel",
    "pilot_burns",
    "simulate_schedule",
    "verify_schedule",
    "CheckKind",
    "CollocationMethod",
    "CollocationScheme",
    "CollocationTrajectory",
    "ConstraintCheck",
    "DEFAULT_SMOOTH_ABS",
    "HEIGHT_TOLERANCE",
    "IPOPT_LINEAR_SOLVER",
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
