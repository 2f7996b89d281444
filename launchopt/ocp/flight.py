"""Free flight: the model integrated over a uniform grid with no ground.

:func:`launchopt.simulate` stops at the first ground contact, as a pilot
would. The collocation NLP knows no ground either: its ODE carries on below
z = 0, and the constraint z >= 0 is what keeps it up. Two places need that
ground-free flight: the initial guess (a trajectory over the whole horizon,
whatever the guess temperature) and the verification (how far below the
ground a flight that touched down would go, in metres). Both integrate the
model's ``rhs`` with cvodes through :func:`launchopt.integrate.flight`,
restarted at every change of the controls.
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import SolverError, reraise_interrupt
from ..integrate import flight
from ..model import ModelOptions, build_model
from ..params import Method

__all__ = ["free_flight"]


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
    try:
        states, _ = flight(options, Method.CVODES, initial_state, np.asarray(controls, dtype=float), parameters, h,
                           rtol=float(rtol), atol=float(atol))
    except RuntimeError as exc:
        reraise_interrupt(exc)
        raise SolverError(f"free flight: cvodes failed: {exc}", status="integrator_error") from exc
    if not np.all(np.isfinite(states)):
        raise SolverError("free flight: non-finite states", status="non_finite")
    return h * np.arange(n_steps + 1), states
