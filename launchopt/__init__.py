"""launchopt: hot-air balloon launch in surface wind (Daidzic's liftoff model in CasADi).

Public API::

    scenario = launchopt.load_scenario("problems/daidzic_case_u.yaml")
    trajectory = launchopt.simulate(scenario)          # method="cvodes" | "rk4" | "rk2" | "euler"
    trajectory.summary()                               # dict, SI units
    result = launchopt.optimize(scenario)              # the scenario's optimize: task, verified
"""

import sys
import types

from ._lazy import lazy_exports
from .errors import LaunchoptError, ParameterError, ScenarioError, SolverError

#: Public names and the module each lives in, imported on first use (PEP 562): ``launchopt --help``
#: and ``import launchopt.errors`` need not load CasADi, pint or matplotlib.
_LAZY = {
    "Model": ".model", "ModelOptions": ".model", "build_model": ".model",
    "Balloon": ".params", "Launch": ".params", "Method": ".params", "Scenario": ".params", "SimulationSettings": ".params",
    "Site": ".params", "Wind": ".params", "WindProfile": ".params",
    "load_scenario": ".scenario", "optimize": ".optimize", "simulate": ".simulate", "simulate_many": ".studies",
    "GroundContact": ".trajectory", "SimulationStatus": ".trajectory", "Trajectory": ".trajectory",
}
#: Functions named like the submodule they live in: importing the submodule would set the package's
#: attribute to the module (the import system does so on a submodule's first import); the function keeps it.
_FUNCTIONS_NAMED_LIKE_MODULES = ("optimize", "simulate")


class _Package(types.ModuleType):
    """This package: ``launchopt.simulate`` and ``launchopt.optimize`` stay the functions, however imported."""

    def __setattr__(self, name, value):
        if name in _FUNCTIONS_NAMED_LIKE_MODULES and isinstance(value, types.ModuleType):
            return  # the submodule stays reachable as sys.modules["launchopt.<name>"]
        super().__setattr__(name, value)


sys.modules[__name__].__class__ = _Package


__getattr__, __dir__ = lazy_exports(__name__, _LAZY, globals())


__version__ = "0.1.0"

__all__ = [
    "Balloon",
    "GroundContact",
    "Launch",
    "LaunchoptError",
    "Method",
    "Model",
    "ModelOptions",
    "ParameterError",
    "Scenario",
    "ScenarioError",
    "SimulationSettings",
    "SimulationStatus",
    "Site",
    "SolverError",
    "Trajectory",
    "Wind",
    "WindProfile",
    "build_model",
    "load_scenario",
    "optimize",
    "simulate",
    "simulate_many",
]
