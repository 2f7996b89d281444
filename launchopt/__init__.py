"""launchopt: hot-air balloon launch in surface wind (Daidzic's liftoff model in CasADi).

Public API::

    scenario = launchopt.load_scenario("problems/daidzic_case_u.yaml")
    trajectory = launchopt.simulate(scenario)          # method="cvodes" | "rk4" | "rk2" | "euler"
    trajectory.summary()                               # dict, SI units
    result = launchopt.optimize(scenario)              # the scenario's optimize: task, verified
"""

from .errors import LaunchoptError, ParameterError, ScenarioError, SolverError
from .model import Model, ModelOptions, build_model
from .params import Balloon, Launch, Method, Scenario, SimulationSettings, Site, Wind, WindProfile
from .optimize import optimize
from .scenario import load_scenario
from .simulate import simulate
from .studies import simulate_many
from .trajectory import GroundContact, SimulationStatus, Trajectory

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
