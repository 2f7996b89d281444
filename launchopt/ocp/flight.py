"""Free flight: the model integrated over a uniform grid with no ground.

:func:`launchopt.simulate` stops at the first ground contact, as a pilot
would. The collocation NLP knows no ground either: its ODE carries on below
z = 0, and the constraint z >= 0 is what keeps it up. Two places need that
ground-free flight: the initial guess (a trajectory over the whole horizon,
whatever the guess temperature) and the verification (how far below the
ground a flight that touched down would go, in metres). Both integrate the
model's ``rhs`` Function with cvodes here.
"""

from __future__ import annotations

import functools
import math

import casadi as ca
import numpy as np

from ..errors import SolverError
from ..model import ModelOptions, build_model

__all__ = ["free_flight"]


@functools.lru_cache(maxsize=32)
def _flight_function(options: ModelOptions, n_steps: int, rtol: float, atol: float) -> ca.Function:
    """cvodes Function ``(x0, U, p, h) -> X``: states after each of n_steps steps of length h.

    Time is scaled, tau = t / h, so one built integrator serves every step length.
    """
    model = build_model(options)
    x = ca.SX.sym("x", model.n_states)
    u = ca.SX.sym("u", model.n_controls)
    p = ca.SX.sym("p", model.n_parameters)
    h = ca.SX.sym("h")
    dae = {"x": x, "u": u, "p": ca.vertcat(p, h), "ode": h * model.rhs(x, u, p)}
    opts = {"abstol": atol, "reltol": rtol, "max_num_steps": 200000}
    integrator = ca.integrator("free_flight", "cvodes", dae, 0.0, list(range(1, n_steps + 1)), opts)
    x0 = ca.MX.sym("x0", model.n_states)
    controls = ca.MX.sym("U", model.n_controls, n_steps)
    pm = ca.MX.sym("p", model.n_parameters)
    hm = ca.MX.sym("h")
    states = integrator(x0=x0, u=controls, p=ca.vertcat(pm, hm))["xf"]
    return ca.Function("free_flight_grid", [x0, controls, pm, hm], [states], ["x0", "U", "p", "h"], ["X"])


def free_flight(
    options: ModelOptions,
    parameters: np.ndarray,
    initial_state: np.ndarray,
    duration: float,
    step: float,
    *,
    controls: np.ndarray | None = None,
    rtol: float = 1e-10,
    atol: float = 1e-10,
) -> tuple[np.ndarray, np.ndarray]:
    """Integrate the model from ``initial_state`` for ``duration``, ignoring the ground.

    Parameters
    ----------
    options : ModelOptions
        Which model (:func:`launchopt.model.model_options`).
    parameters : numpy.ndarray
        Parameter vector p (``Model.parameters``). [SI]
    initial_state : numpy.ndarray
        State at the start. [SI]
    duration : float
        Time to integrate. [s]
    step : float
        Output sampling; shortened so that ``duration`` is a whole number of steps. [s]
    controls : numpy.ndarray, optional
        n_controls x n_steps, held over each step; default all zero.
    rtol, atol : float
        cvodes tolerances. [-]

    Returns
    -------
    t : numpy.ndarray
        Sample times from 0 to ``duration``. [s]
    states : numpy.ndarray
        len(t) x n_states, the first row ``initial_state``. [SI]

    Raises
    ------
    SolverError
        cvodes failed or produced non-finite values.
    """
    model = build_model(options)
    n_steps = max(1, math.ceil(duration / step - 1e-9))
    h = duration / n_steps
    if controls is None:
        controls = np.zeros((model.n_controls, n_steps))
    grid = _flight_function(options, n_steps, float(rtol), float(atol))
    try:
        states = np.asarray(grid(initial_state, controls, parameters, h)).T
    except RuntimeError as exc:
        raise SolverError(f"free flight: cvodes failed: {exc}", status="integrator_error") from exc
    states = np.vstack([np.asarray(initial_state, dtype=float)[None, :], states])
    if not np.all(np.isfinite(states)):
        raise SolverError("free flight: non-finite states", status="non_finite")
    return h * np.arange(n_steps + 1), states
