"""Simulation of one launch: the model integrated by :mod:`launchopt.integrate`, with ground contact.

Every method (cvodes, or the paper's Euler / RK2 / RK4) is an entry of
:data:`launchopt.integrate.METHODS`; the burn schedule is applied as the mean
burner fraction of each step, and cvodes restarts at every change of it.

Ground contact after lift-off is an event z = 0 with z falling (as
``solve_ivp``'s ``terminal`` events): it is bracketed on the output grid and
located by :func:`launchopt.integrate.locate_contacts`, all of a launch's
contacts at once. With ``ground.after_contact: stop`` the simulation stops at
the first.
"""

from __future__ import annotations

import dataclasses
import functools
import math
from typing import Any

import casadi as ca
import numpy as np

from .analysis import closed_forms
from .compiled import evaluate
from .errors import SolverError, reraise_interrupt
from .integrate import contact_steps, flight, ground_substeps, locate_contacts, step_controls, step_function
from .integrate import grid_function, integrate, interpreted_grid  # noqa: F401 - launchopt.benchmarks imports them from here
from .model import ModelOptions, build_model, model_options
from .params import AfterContact, Method, Scenario, ThermalModel
from .params import require_number, require_scenario
from .trajectory import GroundContact, SimulationStatus, Trajectory

__all__ = ["simulate"]


@dataclasses.dataclass(frozen=True)
class _Launch:
    """One launch set up for integration: its grid, model, parameters and release."""

    scenario: Scenario
    method: Method
    settings: Any  #: SimulationSettings with the step asked for
    options: ModelOptions
    p: np.ndarray
    x0: np.ndarray
    t: np.ndarray  #: the grid's sample times [s]
    h: float  #: the step: the duration over a whole number of steps [s]
    controls: np.ndarray  #: n_controls x n_steps, the mean burner fraction of each step [-]
    held: bool  #: on the ground at release and not lifting by itself
    burner_heats: bool
    continues: bool  #: ground.after_contact: continue
    forms: dict

    @property
    def model(self):
        return build_model(self.options)

    @property
    def control_samples(self) -> np.ndarray:
        """Sample k carries the control of the step that starts there (the last sample repeats the last step)."""
        return np.vstack([self.controls.T, self.controls.T[-1:]])


def _prepare(scenario: Scenario, method: Method, settings) -> _Launch:
    step = settings.step
    continues = scenario.ground.after_contact is AfterContact.CONTINUE
    burner_heats = scenario.thermal.model is ThermalModel.OPEN_ENVELOPE and any(b.burners for b in scenario.burners.schedule)
    model = build_model(model_options(scenario))
    p = model.parameters(scenario)
    x0 = model.scenario_initial_state(scenario)
    on_ground = scenario.launch.height <= 0.0 and scenario.launch.vertical_speed <= 0.0
    held = on_ground and float(model.rhs(x0, scenario.burners.fraction(0.0, step), p)[model.state_index("vz")]) <= 0.0
    # Not lifting at release, but burning: it sits on (is dragged along) the ground until the
    # heat lifts it, which needs the ground model whatever ground.after_contact says.
    options = model_options(scenario, ground=continues or (held and burner_heats))
    n_steps = max(1, math.ceil(settings.duration / step - 1e-9))
    h = settings.duration / n_steps
    t = h * np.arange(n_steps + 1)
    forms = closed_forms(scenario.balloon, scenario.site, scenario.wind, scenario.launch, model.wind_speed(scenario.launch.height, p))
    return _Launch(scenario, method, settings, options, p, x0, t, h, step_controls(scenario.burners, t)[None, :], held, burner_heats,
                   continues, forms)


@functools.lru_cache(maxsize=64)
def mapped_outputs(options: ModelOptions, count: int) -> ca.Function:
    """The model's outputs at ``count`` samples sharing one parameter vector."""
    model = build_model(options)
    x, u = ca.MX.sym("X", model.n_states, count), ca.MX.sym("U", model.n_controls, count)
    p = ca.MX.sym("p", model.n_parameters)
    return ca.Function(f"outputs_{count}", [x, u, p], [model.outputs.map(count)(x, u, p)])


def _trajectory(launch: _Launch, t, states, control_samples, status, message, contacts=()) -> Trajectory:
    model = launch.model
    (outputs,) = evaluate(mapped_outputs(launch.options, len(t)), states.T, control_samples.T, launch.p)
    outputs = outputs.T
    if not (np.all(np.isfinite(states)) and np.all(np.isfinite(outputs))):
        raise SolverError(f"scenario {launch.scenario.name!r}: {launch.method.value} produced non-finite values", status="non_finite")
    return Trajectory(
        t=t, states=states, controls=control_samples, outputs=outputs,
        state_names=model.state_names, control_names=model.control_names, output_names=model.output_names,
        scenario=launch.scenario, method=launch.method, step=launch.h, status=status, message=message,
        ground_contacts=tuple(contacts), closed_form=launch.forms,
    )


def _no_liftoff_message(launch: _Launch) -> str:
    model = launch.model
    accel_z0 = float(model.rhs(launch.x0, launch.controls[:, 0], launch.p)[model.state_index("vz")])
    return (f"no lift-off: net vertical force at release {accel_z0 * launch.forms['inertial_mass']:.0f} N <= 0 "
            f"(launch condition, Eq. 5, not met)")


def _integrated(launch: _Launch, substeps: int) -> tuple[np.ndarray, bool]:
    """The samples from release (:func:`launchopt.integrate.flight`), and whether an ``auto`` flight passed its end."""
    settings, scenario = launch.settings, launch.scenario
    until = (scenario.end_distance, settings.tail) if settings.auto else None
    try:
        return flight(launch.options, launch.method, launch.x0, launch.controls, launch.p, launch.h, rtol=settings.rtol,
                      atol=settings.atol, substeps=substeps, until=until)
    except RuntimeError as exc:
        reraise_interrupt(exc)
        reason = next((line for line in str(exc).splitlines() if "returned" in line), str(exc).splitlines()[-1])
        raise SolverError(f"scenario {scenario.name!r}: {launch.method.value} integration failed: {reason.strip()}",
                          status="integrator_error") from exc


def completed_message(scenario: Scenario) -> str:
    """What a completed flight says of its end: the horizon reached, or (``auto``) the last obstacle passed."""
    if not scenario.simulation.auto:
        return "reached the end of the horizon"
    return f"passed the last obstacle's end at {scenario.end_distance:g} m"


def _ending(launch: _Launch, states: np.ndarray, passed: bool) -> tuple[SimulationStatus, str]:
    """How a flight without ground contact ends: the horizon, or (``auto``) the last obstacle passed or not reached."""
    scenario, model = launch.scenario, launch.model
    if not launch.settings.auto or passed:
        return SimulationStatus.COMPLETED, completed_message(scenario)
    return (SimulationStatus.NOT_REACHED,
            f"the last obstacle's end at {scenario.end_distance:g} m is not reached within {launch.settings.duration:g} s: the balloon is "
            f"{states[-1, model.state_index('x')]:.1f} m downwind at {states[-1, model.state_index('z')]:.1f} m then "
            "(raise simulation.max_duration, or check the wind)")


def _contacts(launch: _Launch, t, states, controls, steps, substeps) -> tuple[list[GroundContact], np.ndarray]:
    """The contacts in the steps ``steps`` (contact in (t[k], t[k + 1]]), located as one batch, and their states."""
    model, settings = launch.model, launch.settings
    stepper = step_function(launch.options, launch.method, settings.rtol, settings.atol, substeps)
    count = steps.size
    tau, located = locate_contacts(stepper, states[steps], controls[:, steps].T, np.tile(launch.p, (count, 1)), launch.h,
                                   model.state_index("z"))
    ix, ivz = model.state_index("x"), model.state_index("vz")
    contacts = [GroundContact(time=float(t[k] + tau[j]), distance=float(located[j, ix]), vertical_speed=float(located[j, ivz]))
                for j, k in enumerate(steps)]
    return contacts, located


def _flown(launch: _Launch, substeps: int) -> Trajectory:
    """Integrate the launch and end it at the horizon, at its first contact (stop), or after its contacts (continue)."""
    states, passed = _integrated(launch, substeps)
    n = len(states)
    t, controls, control_samples = launch.t[:n], launch.controls[:, : n - 1], launch.control_samples[:n]
    ending = _ending(launch, states, passed)
    z = states[:, launch.model.state_index("z")]
    if launch.held and not np.any(z > 0.0):
        return _trajectory(launch, t, states, control_samples, SimulationStatus.NO_LIFTOFF,
                           _no_liftoff_message(launch) + "; the burns did not lift it within the horizon")
    steps = np.nonzero(contact_steps(z[None, :], np.array([launch.held]))[0])[0]
    if steps.size == 0:
        return _trajectory(launch, t, states, control_samples, *ending)
    if not launch.continues:
        steps = steps[:1]
    contacts, located = _contacts(launch, t, states, controls, steps, substeps)
    first = contacts[0]
    if launch.continues:
        message = f"{len(contacts)} ground contact(s), the first at {first.time:.2f} s, {first.distance:.1f} m downwind"
        if ending[0] is SimulationStatus.NOT_REACHED:
            return _trajectory(launch, t, states, control_samples, ending[0], f"{ending[1]}; {message}", contacts)
        return _trajectory(launch, t, states, control_samples, SimulationStatus.GROUND_CONTACT, message, contacts)
    k = int(steps[0])
    message = f"stopped at ground contact at {first.time:.2f} s, {first.distance:.1f} m downwind"
    return _trajectory(launch, np.append(t[: k + 1], first.time), np.vstack([states[: k + 1], located[0]]), control_samples[: k + 2],
                       SimulationStatus.GROUND_CONTACT, message, contacts)


def simulate(scenario: Scenario, method: Method | str | None = None, step: float | None = None) -> Trajectory:
    """Simulate a launch.

    Parameters
    ----------
    scenario : Scenario
        The launch, e.g. from :func:`launchopt.load_scenario`.
    method : {"cvodes", "rk4", "rk2", "euler"}, optional
        Integration method; default ``scenario.simulation.method``.
    step : float, optional
        Fixed step of rk4/rk2/euler and output sampling of every method;
        default ``scenario.simulation.step``. The step is shortened so that
        the horizon is a whole number of steps. The burn schedule is applied
        as the mean burner fraction of each step (exact on boundaries that
        fall on the step grid; the fuel is exact either way). [s]

    Returns
    -------
    Trajectory
        Samples from release to the horizon; with ``ground.after_contact:
        stop``, to the first ground contact after lift-off.

    Raises
    ------
    SolverError
        The integrator failed or produced non-finite values.
    TypeError
        ``scenario`` is not a Scenario, or ``step`` not a number (a bool is not).
    """
    require_scenario(scenario, "simulate")
    require_number(step, "simulate", "step", "s")
    settings = scenario.simulation
    method = settings.method if method is None else Method.parse(method)
    if step is not None:  # validated like a scenario's step: [1e-4, 10] s, <= duration, <= 1e6 steps
        settings = dataclasses.replace(settings, step=float(step))
    launch = _prepare(scenario, method, settings)
    if launch.held and not launch.burner_heats:
        return _trajectory(launch, launch.t[:1], launch.x0[None, :], launch.control_samples[:1], SimulationStatus.NO_LIFTOFF,
                           _no_liftoff_message(launch))
    substeps = ground_substeps(launch.options, method, launch.h, [scenario.ground])
    return _flown(launch, substeps)
