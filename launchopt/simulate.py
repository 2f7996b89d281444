"""Simulation of a launch with CasADi: cvodes, or the paper's fixed-step methods.

Every method integrates the same ``rhs`` Function of :mod:`launchopt.model`.
The time is scaled, tau = t / h, so the step length h is an input: one built
integrator serves every step length and every parameter vector, and is cached
per (model, method, number of steps, tolerances).

Ground contact after lift-off is an event z = 0 with z falling (as
``solve_ivp``'s ``terminal`` events): it is bracketed on the output grid and
located by the Illinois method on a variable-length step from the last sample
above ground. The simulation stops there.
"""

from __future__ import annotations

import dataclasses
import functools
import math

import casadi as ca
import numpy as np

from .analysis import closed_forms
from .compiled import compiled, evaluate
from .errors import SolverError
from .integrate import contact_substeps, fixed_step, passing_end
from .model import Model, ModelOptions, build_model, model_options
from .params import AfterContact, Method, Scenario, ThermalModel
from .params import require_number, require_scenario
from .trajectory import GroundContact, SimulationStatus, Trajectory

__all__ = ["simulate", "integrate", "step_function", "grid_function", "interpreted_grid", "ground_substeps"]

_EVENT_TIME_TOLERANCE = 1e-9  # [s]


def _fixed_step(model: Model, method: Method, zeros: tuple[int, ...] = (), substeps: int = 1) -> ca.Function:
    """One explicit step of Euler, midpoint RK2 or RK4 (:func:`launchopt.integrate.fixed_step`)."""
    return fixed_step(model, method, zeros, substeps)


def _cvodes_dae(options: ModelOptions) -> dict:
    """dx/dtau = h f(x, u, p) with tau = t / h; the control is a parameter (constant per call)."""
    model = build_model(options)
    x = ca.SX.sym("x", model.n_states)
    u = ca.SX.sym("u", model.n_controls)
    p = ca.SX.sym("p", model.n_parameters)
    h = ca.SX.sym("h")
    return {"x": x, "p": ca.vertcat(p, u, h), "ode": h * model.rhs(x, u, p)}


@functools.lru_cache(maxsize=64)
def _cvodes_grid(options: ModelOptions, n_steps: int, rtol: float, atol: float) -> ca.Function:
    """cvodes over n_steps steps at a constant control: ``(x0, u, p, h) -> X`` (n_states x n_steps).

    A burn schedule is integrated as segments of constant control, one cvodes
    call each, so cvodes restarts at every switch (a single multi-point cvodes
    call with piecewise controls fails its error test at such jumps; casadi
    issue #3189) while keeping its step size and order within a segment.
    """
    model = build_model(options)
    opts = {"abstol": atol, "reltol": rtol, "max_num_steps": 200000}
    integrator = ca.integrator(f"cvodes_{n_steps}", "cvodes", _cvodes_dae(options), 0.0, list(range(1, n_steps + 1)), opts)
    x0, u = ca.MX.sym("x0", model.n_states), ca.MX.sym("u", model.n_controls)
    p, h = ca.MX.sym("p", model.n_parameters), ca.MX.sym("h")
    states = integrator(x0=x0, p=ca.vertcat(p, u, h))["xf"]
    return ca.Function(f"cvodes_grid_{n_steps}", [x0, u, p, h], [states], ["x0", "u", "p", "h"], ["X"])


def integrate(options: ModelOptions, method: Method, x0: np.ndarray, controls: np.ndarray, p: np.ndarray, h: float,
              rtol: float = 1e-9, atol: float = 1e-9, substeps: int = 1) -> np.ndarray:
    """States after each step of length h: n_steps x n_states, for controls n_controls x n_steps.

    ``substeps``: sub-steps of a fixed step that touches the ground (:func:`ground_substeps`).
    """
    n_steps = controls.shape[1]
    if method is not Method.CVODES:
        return evaluate(grid_function(options, method, n_steps, substeps), x0, controls, p, h)[0].T
    changes = np.nonzero(np.any(np.diff(controls, axis=1) != 0.0, axis=0))[0] + 1
    switches = [0, *changes.tolist(), n_steps]
    pieces, state = [], np.asarray(x0, dtype=float)
    for k0, k1 in zip(switches[:-1], switches[1:]):
        piece = evaluate(_cvodes_grid(options, k1 - k0, rtol, atol), state, controls[:, k0], p, h)[0].T
        pieces.append(piece)
        state = piece[-1]
    return np.vstack(pieces)


@functools.lru_cache(maxsize=64)
def interpreted_grid(options: ModelOptions, method: Method, n_steps: int, substeps: int = 1) -> ca.Function:
    """The fixed-step grid ``(x0, U, p, h) -> X`` as a CasADi Function, never compiled (see :func:`grid_function`)."""
    model = build_model(options)
    one_step = _fixed_step(model, method, substeps=substeps).mapaccum(n_steps)
    x0 = ca.MX.sym("x0", model.n_states)
    controls = ca.MX.sym("U", model.n_controls, n_steps)
    p = ca.MX.sym("p", model.n_parameters)
    h = ca.MX.sym("h")
    states = one_step(x0, controls, ca.repmat(p, 1, n_steps), ca.repmat(h, 1, n_steps))
    return ca.Function(f"{method.value}_grid_{n_steps}", [x0, controls, p, h], [states], ["x0", "U", "p", "h"], ["X"])


@functools.lru_cache(maxsize=64)
def grid_function(options: ModelOptions, method: Method, n_steps: int, substeps: int = 1) -> ca.Function:
    """Built fixed-step Function ``(x0, U, p, h) -> X``: states after each of ``n_steps`` steps.

    ``U`` is n_controls x n_steps (control held over each step), ``X`` is
    n_states x n_steps. For cvodes use :func:`integrate`.

    With ``LAUNCHOPT_JIT=1`` the whole grid is compiled to C (a loop over the
    step, not an unrolled expression: about 0.5 s once per model, method and
    number of steps, then cached on disk), about 4x faster than the CasADi
    virtual machine for case U; the same operations, equal to the interpreted
    grid to 1e-12 relative (tests/test_compiled.py; measured bit for bit).
    """
    return compiled(interpreted_grid(options, method, n_steps, substeps))


@functools.lru_cache(maxsize=16)
def step_function(options: ModelOptions, method: Method, rtol: float = 1e-9, atol: float = 1e-9, substeps: int = 1) -> ca.Function:
    """Built Function ``(x0, u, p, h) -> xf``: one step of variable length h."""
    if method is Method.CVODES:
        return _cvodes_grid(options, 1, rtol, atol)
    return _fixed_step(build_model(options), method, substeps=substeps)


def ground_substeps(options: ModelOptions, method: Method, step: float, grounds) -> int:
    """Sub-steps of a fixed step through ground contact, for the stiffest of ``grounds``; 1 without the ground model."""
    if method is Method.CVODES or not options.ground:
        return 1
    return max(contact_substeps(step, g.natural_frequency, g.damping_ratio) for g in grounds)


def _locate_contact(step: ca.Function, x_before: np.ndarray, control: np.ndarray, p: np.ndarray, h: float, z_index: int):
    """Illinois (modified regula falsi) root of z(x_before, tau) = 0 for tau in (0, h].

    Returns the step length to the contact and the state there.
    """

    def height(tau: float) -> tuple[float, np.ndarray]:
        state = np.asarray(step(x_before, control, p, tau)).ravel()
        return float(state[z_index]), state

    a, fa = 0.0, float(x_before[z_index])
    b, (fb, state_b) = h, height(h)
    if fa <= 0.0:  # released on the ground and back down within the first step: find a point aloft
        for halvings in range(1, 60):
            tau = h * 0.5**halvings
            f_tau, _ = height(tau)
            if f_tau > 0.0:
                a, fa = tau, f_tau
                break
        else:
            return b, state_b
    c, state_c = b, state_b
    side = 0
    for _ in range(200):
        if b - a < _EVENT_TIME_TOLERANCE:
            break
        c = (a * fb - b * fa) / (fb - fa)
        fc, state_c = height(c)
        if fc == 0.0:
            break
        if fc * fb > 0.0:
            b, fb, state_b = c, fc, state_c
            if side == -1:
                fa /= 2.0
            side = -1
        else:
            a, fa = c, fc
            if side == 1:
                fb /= 2.0
            side = 1
    return c, state_c


#: Steps integrated at a time by a flight of ``auto`` duration before it looks whether it has passed the last obstacle.
_CHUNK_STEPS = 600


def _flight_states(options, method, x0, controls, p, h, settings, substeps, end_distance) -> tuple[np.ndarray, bool]:
    """Samples from release (len x n_states), and whether an ``auto`` flight passed the last obstacle.

    A fixed duration is one call. An ``auto`` flight is integrated in chunks
    and cut at :func:`~launchopt.integrate.passing_end`; it stops at the cap
    (``settings.duration``) if it has not passed by then.
    """
    n_steps = controls.shape[1]
    if not settings.auto:
        return np.vstack([x0, integrate(options, method, x0, controls, p, h, settings.rtol, settings.atol, substeps)]), True
    ix = build_model(options).state_index("x")
    t = h * np.arange(n_steps + 1)
    pieces, state, k0 = [np.asarray(x0, dtype=float)[None, :]], x0, 0
    while k0 < n_steps:
        k1 = min(n_steps, k0 + _CHUNK_STEPS)
        piece = integrate(options, method, state, controls[:, k0:k1], p, h, settings.rtol, settings.atol, substeps)
        pieces.append(piece)
        state, k0 = piece[-1], k1
        states = np.vstack(pieces)
        end = passing_end(t[: len(states)], states[:, ix], end_distance, settings.tail)
        if end is not None:
            return states[: end + 1], True
    return np.vstack(pieces), False


def step_controls(burners, t: np.ndarray) -> np.ndarray:
    """``burners.fraction(t[k], t[k + 1])`` for every step, vectorised (same arithmetic, same order). [-]"""
    t0, t1 = t[:-1], t[1:]
    if burners.count == 0:
        return np.zeros(t0.size)
    burning = np.zeros(t0.size)
    for b in burners.schedule:
        burning = burning + b.burners * np.maximum(0.0, np.minimum(b.end, t1) - np.maximum(b.start, t0))
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(t1 > t0, burning / (burners.count * (t1 - t0)), 0.0)


@functools.lru_cache(maxsize=64)
def _mapped_outputs(options: ModelOptions, count: int) -> ca.Function:
    """The model's outputs at ``count`` samples sharing one parameter vector."""
    model = build_model(options)
    x, u = ca.MX.sym("X", model.n_states, count), ca.MX.sym("U", model.n_controls, count)
    p = ca.MX.sym("p", model.n_parameters)
    return ca.Function(f"outputs_{count}", [x, u, p], [model.outputs.map(count)(x, u, p)])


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
    model = build_model(options)
    n_steps = max(1, math.ceil(settings.duration / step - 1e-9))
    h = settings.duration / n_steps
    t = h * np.arange(n_steps + 1)
    controls = step_controls(scenario.burners, t)[None, :]
    # Sample k carries the control of the step that starts there (the last sample repeats the last step).
    control_samples = np.vstack([controls.T, controls.T[-1:]])
    forms = closed_forms(scenario.balloon, scenario.site, scenario.wind, scenario.launch, model.wind_speed(scenario.launch.height, p))
    z_index = model.state_index("z")

    def finish(t, states, control_samples, status, message, contacts=()):
        (outputs,) = evaluate(_mapped_outputs(options, len(t)), states.T, control_samples.T, p)
        outputs = outputs.T
        if not (np.all(np.isfinite(states)) and np.all(np.isfinite(outputs))):
            raise SolverError(f"scenario {scenario.name!r}: {method.value} produced non-finite values", status="non_finite")
        return Trajectory(
            t=t, states=states, controls=control_samples, outputs=outputs,
            state_names=model.state_names, control_names=model.control_names, output_names=model.output_names,
            scenario=scenario, method=method, step=h, status=status, message=message,
            ground_contacts=tuple(contacts), closed_form=forms,
        )

    accel_z0 = float(model.rhs(x0, controls[:, 0], p)[model.state_index("vz")])
    no_liftoff = (
        f"no lift-off: net vertical force at release {accel_z0 * forms['inertial_mass']:.0f} N <= 0 "
        f"(launch condition, Eq. 5, not met)"
    )
    if held and not burner_heats:
        return finish(t[:1], x0[None, :], control_samples[:1], SimulationStatus.NO_LIFTOFF, no_liftoff)

    try:
        substeps = ground_substeps(options, method, h, [scenario.ground])
        states, passed = _flight_states(options, method, x0, controls, p, h, settings, substeps, scenario.end_distance)
    except RuntimeError as exc:
        reason = next((line for line in str(exc).splitlines() if "returned" in line), str(exc).splitlines()[-1])
        raise SolverError(f"scenario {scenario.name!r}: {method.value} integration failed: {reason.strip()}", status="integrator_error") from exc
    t, controls, control_samples = t[: len(states)], controls[:, : len(states) - 1], control_samples[: len(states)]
    ending = SimulationStatus.COMPLETED, "reached the end of the horizon"
    if settings.auto:
        ix = model.state_index("x")
        ending = (SimulationStatus.COMPLETED, f"passed the last obstacle's end at {scenario.end_distance:g} m") if passed else (
            SimulationStatus.NOT_REACHED,
            f"the last obstacle's end at {scenario.end_distance:g} m is not reached within {settings.duration:g} s: the balloon is "
            f"{states[-1, ix]:.1f} m downwind at {states[-1, z_index]:.1f} m then (raise simulation.max_duration, or check the wind)")

    z = states[:, z_index]
    if held and not np.any(z > 0.0):
        return finish(t, states, control_samples, SimulationStatus.NO_LIFTOFF, no_liftoff + "; the burns did not lift it within the horizon")
    crossing = (z[1:] <= 0.0) & (z[:-1] > 0.0)
    # Lifted off from the ground (checked above) but below it after the first step: a hop
    # shorter than one step. (Euler's first step from rest stays at exactly z = 0: not a contact.)
    crossing[0] |= (not held) and z[0] <= 0.0 and z[1] < 0.0
    steps_with_contact = np.nonzero(crossing)[0]
    if steps_with_contact.size == 0:
        return finish(t, states, control_samples, *ending)
    if not continues:
        steps_with_contact = steps_with_contact[:1]
    stepper = step_function(options, method, settings.rtol, settings.atol, substeps)
    contacts, contact_states = [], []
    for k in steps_with_contact:  # contact in (t[k], t[k+1]]
        tau, state_c = _locate_contact(stepper, states[k], controls[:, k], p, h, z_index)
        state_c[z_index] = 0.0  # on the ground, to the event tolerance
        contact_states.append(state_c)
        contacts.append(GroundContact(time=float(t[k] + tau), distance=float(state_c[model.state_index("x")]), vertical_speed=float(state_c[model.state_index("vz")])))
    first = contacts[0]
    if continues:
        message = f"{len(contacts)} ground contact(s), the first at {first.time:.2f} s, {first.distance:.1f} m downwind"
        if ending[0] is SimulationStatus.NOT_REACHED:
            return finish(t, states, control_samples, ending[0], f"{ending[1]}; {message}", contacts)
        return finish(t, states, control_samples, SimulationStatus.GROUND_CONTACT, message, contacts)
    k = int(steps_with_contact[0])
    t = np.append(t[: k + 1], first.time)
    states = np.vstack([states[: k + 1], contact_states[0]])
    message = f"stopped at ground contact at {first.time:.2f} s, {first.distance:.1f} m downwind"
    return finish(t, states, control_samples[: k + 2], SimulationStatus.GROUND_CONTACT, message, contacts)
