"""The estimation NLP: weighted least squares over a log by multiple shooting on the shared model.

Shooting nodes sit at t = 0 (release), at every sample time and, in longer
gaps, every ``node_spacing`` seconds. Over each interval the state is carried
by fixed-step RK4 on ``model.rhs`` (``ceil(max interval / max_step)`` steps
per interval, the burner fraction held at its mean over the interval). The
decision variables are the free parameters (scaled, ``value = nominal +
typical * w``) and the states at the nodes after the first; the state at
release is a function of the parameters (slip u0 = w(z0) - v_x0). Equality
constraints join the intervals; the objective is half the sum of squared
lifted residuals e, constrained to the whitened residuals ``W (measured - model)`` (W = I / sigma for white errors;
for drifting GNSS errors the innovations filter of :mod:`launchopt.fit.whitening`, written as sparse
equality constraints on lifted filter states, so that nothing in the NLP is N x N).

Everything a fit changes without changing the structure (nominal
parameters, data, weights, burner fractions, bounds) is an NLP parameter or
a bound, so one built :class:`FitProblem` serves many logs on the same time
grid (the coverage tests fit many noisy copies with one solver).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import casadi as ca
import numpy as np

from ..integrate import RK4, rk_step
from ..model import build_model, model_options
from ..params import Scenario
from .measurements import CHANNEL_STATES, Channel, Measurements
from .parameters import FreeParameter, nominal_value, resolve_free
from .whitening import Whitening, white_whitening
from ..ocp.nlp import IPOPT_LINEAR_SOLVER

__all__ = ["ShootingSettings", "FitProblem", "RawSolution", "node_grid", "IPOPT_QUIET", "MAX_NODES", "MAX_SUBSTEPS"]

IPOPT_QUIET = {"ipopt.print_level": 0, "ipopt.sb": "yes", "print_time": False}
_STATE_SCALE = {"x": 100.0, "u": 5.0, "z": 10.0, "vz": 1.0, "Tg": 100.0, "fuel_mass": 10.0}  # [SI]
_LAUNCH_FIELDS = ("distance", "ground_speed", "height", "vertical_speed", "envelope_temperature")


@dataclass(frozen=True)
class ShootingSettings:
    """Transcription and solver settings of the estimation NLP."""

    smooth_abs: float = 0.01  #: eps of the smooth |v| v (see ModelOptions). [m/s]
    max_step: float = 0.2  #: Longest RK4 step. [s]
    node_spacing: float = 1.0  #: Longest interval between shooting nodes. [s]
    tolerance: float = 1e-10  #: Ipopt ``tol``. [-]
    max_iterations: int = 500

    def __post_init__(self):
        if not self.smooth_abs > 0.0:
            raise ValueError(f"smooth_abs: expected a value > 0 m/s (the NLP needs a smooth model), got {self.smooth_abs!r}")
        if not 0.0 < self.max_step <= self.node_spacing:
            raise ValueError(f"max_step: expected a value in (0, node_spacing = {self.node_spacing:g}] s, got {self.max_step!r}")


MAX_NODES = 20_000  #: Most shooting nodes a FitProblem builds (a fit's window gives at most about 1,200). [-]
MAX_SUBSTEPS = 1_000  #: Most RK4 steps in one shooting interval. [-]


def node_grid(times: np.ndarray, node_spacing: float) -> tuple[np.ndarray, np.ndarray]:
    """Shooting node times (0, the samples, fillers in gaps) and the node of each sample. [s]

    Raises ValueError, before allocating anything, for more than :data:`MAX_NODES` nodes
    (e.g. one huge gap, which would get a node every ``node_spacing``).
    """
    points = np.unique(np.concatenate([[0.0], np.asarray(times, dtype=float)]))
    count = 1 + int(np.sum(np.maximum(1, np.ceil(np.diff(points) / node_spacing - 1e-9))))
    if count > MAX_NODES:
        raise ValueError(f"expected at most {MAX_NODES} shooting nodes, but {points[-1]:.6g} s at a node every {node_spacing:g} s "
                         f"need {count}: fit a shorter window (FitSettings.max_span)")
    nodes = [points[0]]
    for t in points[1:]:
        gap = t - nodes[-1]
        pieces = max(1, math.ceil(gap / node_spacing - 1e-9))
        nodes.extend(nodes[-1] + gap * np.arange(1, pieces) / pieces)
        nodes.append(t)
    nodes = np.array(nodes)
    return nodes, np.searchsorted(nodes, times)


def _shifted(vector: ca.MX) -> ca.MX:
    """(0, v_0, ..., v_(n-2)): the previous sample's value of each sample."""
    return ca.vertcat(ca.MX(1, 1), vector[:-1]) if vector.numel() > 1 else ca.MX(1, 1)


@dataclass(frozen=True)
class RawSolution:
    """What Ipopt returned, in physical units."""

    values: dict[str, float]  #: Estimated free parameters. [SI]
    scaled: np.ndarray  #: Their decision variables w.
    node_states: np.ndarray  #: States at the nodes, n_nodes x n_states. [SI]
    objective: float
    status: str  #: Ipopt's return_status.
    success: bool
    iterations: int


class FitProblem:
    """A built estimation NLP for one scenario structure, sample grid, channel set and free set.

    Parameters
    ----------
    scenario : Scenario
        Gives the model structure (wind profile, thermal model) and the
        nominal values; any scenario of the same structure can be solved.
    times : array_like
        Sample times since release. [s]
    channels : sequence of Channel
        Measured channels.
    free : sequence of FreeParameter or str
        Parameters to estimate.
    settings : ShootingSettings
    whitenings : dict, optional
        Per channel, the :class:`~launchopt.fit.whitening.Whitening` of its
        errors at unit standard deviation (it also says which samples are
        measured); default: white errors, every sample measured. The
        whitening is that filter / sigma.
    """

    def __init__(self, scenario: Scenario, times, channels, free, settings: ShootingSettings = ShootingSettings(),
                 whitenings: dict | None = None):
        self.settings = settings
        self.model = build_model(model_options(scenario, smooth_abs=settings.smooth_abs))
        self.free: tuple[FreeParameter, ...] = resolve_free(free, scenario, self.model.parameter_names)
        self.channels = tuple(Channel(c) for c in channels)
        self.times = np.asarray(times, dtype=float)
        whitenings = whitenings or {}
        self.whitenings: dict[Channel, Whitening] = {c: whitenings.get(c) or white_whitening(np.ones(self.times.size, dtype=bool))
                                                     for c in self.channels}
        for channel, whitening in self.whitenings.items():
            if whitening.size != self.times.size:
                raise ValueError(f"{channel.value}: expected a whitening of {self.times.size} samples, got {whitening.size}")
        self.node_times, self.sample_nodes = node_grid(self.times, settings.node_spacing)
        self.steps = np.diff(self.node_times)
        self.substeps = max(1, math.ceil(float(self.steps.max()) / settings.max_step - 1e-9))
        if self.substeps > MAX_SUBSTEPS:
            raise ValueError(f"expected at most {MAX_SUBSTEPS} RK4 steps per shooting interval, got {self.substeps} "
                             f"(node spacing {settings.node_spacing:g} s, max_step {settings.max_step:g} s)")
        self.state_scale = np.array([_STATE_SCALE[n] for n in self.model.state_names])  #: Scale of each state in the NLP. [SI]
        self._typical = np.array([f.spec.typical for f in self.free])
        self._build()

    # -- symbolic pieces ------------------------------------------------
    def _interval(self) -> ca.Function:
        """``substeps`` RK4 steps of length h / substeps on model.rhs: (x, q, p, h) -> x_end (:func:`launchopt.integrate.rk_step`)."""
        m = self.model
        x, q, p, h = ca.SX.sym("x", m.n_states), ca.SX.sym("q"), ca.SX.sym("p", m.n_parameters), ca.SX.sym("h")
        dt, state = h / self.substeps, x
        for _ in range(self.substeps):
            state = rk_step(m.rhs, RK4, state, q, p, dt)
        return ca.Function("fit_interval", [x, q, p, h], [state], ["x0", "q", "p", "h"], ["xf"])

    def _parameters_and_start(self, w, p_nominal, launch, free_nominal):
        """Full parameter vector, state at release and log offsets as functions of the free w."""
        m = self.model
        value = {f.name: free_nominal[i] + self._typical[i] * w[i] for i, f in enumerate(self.free)}
        p = ca.vertcat(*[value.get(name, p_nominal[i]) for i, name in enumerate(m.parameter_names)])
        start = {key: value.get(f"initial_{key}", launch[i]) for i, key in enumerate(_LAUNCH_FIELDS)}
        # w(z0) from the model's outputs; vz = 1 keeps the climb angle atan2(vz, v_x) differentiable at rest in calm air.
        probe = ca.vertcat(*[{"z": start["height"], "Tg": start["envelope_temperature"], "vz": 1.0}.get(n, 0.0) for n in m.state_names])
        wind = m.outputs(probe, 0.0, p)[m.output_names.index("wind_speed")]
        initial = {"x": start["distance"], "u": wind - start["ground_speed"], "z": start["height"],
                   "vz": start["vertical_speed"], "Tg": start["envelope_temperature"], "fuel_mass": 0.0}
        x0 = ca.vertcat(*[initial[n] for n in m.state_names])
        offsets = {Channel.DISTANCE: value.get("distance_offset", 0.0), Channel.HEIGHT: value.get("altitude_offset", 0.0),
                   Channel.ENVELOPE_TEMPERATURE: 0.0}
        return p, x0, offsets

    def _weighted(self, states, offsets, data, weights) -> list:
        """Per channel, the weighted residuals weight_c (measured - model) at every sample (a column, not yet whitened)."""
        columns = []
        for c, channel in enumerate(self.channels):
            predicted = states[self.model.state_index(CHANNEL_STATES[channel]), list(self.sample_nodes)] + offsets[channel]
            columns.append(weights[c] * (data[c, :] - predicted).T)
        return columns

    def _whitened(self, weighted: list, filters: dict) -> tuple[ca.MX, ca.MX]:
        """Whitened residuals of the weighted ones, and the filter equations (zero at the filtered drift ``filters``).

        e = scale (y - carry m_prev), and m = carry m_prev + gain (y - carry m_prev): the innovations
        filter as sparse, linear equations in y and the lifted filter states m (one per sample).
        """
        whitened, equations = [], []
        for channel, y in zip(self.channels, weighted):
            whitening = self.whitenings[channel]
            if channel not in filters:
                whitened.append(ca.DM(whitening.scale) * y)
                continue
            means = filters[channel]
            innovation = y - ca.DM(whitening.carry) * _shifted(means)
            whitened.append(ca.DM(whitening.scale) * innovation)
            equations.append(means - ca.DM(whitening.carry) * _shifted(means) - ca.DM(whitening.gain) * innovation)
        return ca.vertcat(*whitened), ca.vertcat(*equations) if equations else ca.MX(0, 1)

    def _build(self) -> None:
        m, n_free, n_nodes = self.model, len(self.free), self.node_times.size
        n_int, n_samples, n_ch = n_nodes - 1, self.times.size, len(self.channels)
        w = ca.MX.sym("w", n_free)
        nodes = ca.MX.sym("nodes", m.n_states, n_int)
        p_nominal, launch = ca.MX.sym("p_nominal", m.n_parameters), ca.MX.sym("launch", len(_LAUNCH_FIELDS))
        free_nominal, controls = ca.MX.sym("free_nominal", n_free), ca.MX.sym("controls", 1, n_int)
        data, weights = ca.MX.sym("data", n_ch, n_samples), ca.MX.sym("weights", n_ch)
        params = [p_nominal, launch, free_nominal, controls, data, weights]
        p, x0, offsets = self._parameters_and_start(ca.vertsplit(w), ca.vertsplit(p_nominal), ca.vertsplit(launch), ca.vertsplit(free_nominal))
        scale = ca.DM(self.state_scale)
        states = ca.horzcat(x0, nodes * ca.repmat(scale, 1, n_int))
        interval = self._interval()
        h = ca.DM(self.steps).T
        ends = interval.map(n_int)(states[:, :-1], controls, ca.repmat(p, 1, n_int), h)
        gaps = (ends - states[:, 1:]) / ca.repmat(scale, 1, n_int)
        # Lifted residuals e = W (measured - model) and lifted filter states: all linear in the
        # variables, so the Hessian of the Lagrangian is the identity on e plus the shooting
        # constraints', and every constraint row touches O(1) variables (nothing N x N).
        weighted = self._weighted(states, offsets, data, weights)
        drifting = [c for c in self.channels if self.whitenings[c].drifting]
        means = ca.MX.sym("m", n_samples * len(drifting))
        filters = dict(zip(drifting, ca.vertsplit(means, n_samples))) if drifting else {}
        residual, equations = self._whitened(weighted, filters)
        lifted = ca.MX.sym("e", residual.numel())
        nlp = {"x": ca.vertcat(w, ca.vec(nodes), lifted, means), "p": ca.vertcat(*[ca.vec(v) for v in params]),
               "f": 0.5 * ca.sumsqr(lifted), "g": ca.vertcat(ca.vec(gaps), lifted - residual, equations)}
        # MUMPS's iterative scaling (as the OCPs use, launchopt.ocp.nlp.IPOPT_LINEAR_SOLVER): its
        # default MC64 scaling underflows on long shooting/collocation grids.
        opts = {**IPOPT_QUIET, **IPOPT_LINEAR_SOLVER, "ipopt.tol": self.settings.tolerance, "ipopt.max_iter": self.settings.max_iterations,
                "ipopt.max_wall_time": 120.0}
        self._solver = ca.nlpsol("fit", "ipopt", nlp, opts)
        self._n_residuals, self._drifting = residual.numel(), tuple(drifting)
        # Single shooting from the same pieces: prediction and the Jacobian for the statistics
        # (weighted, not yet whitened: shoot() runs the filter on numbers, O(N) per column).
        carried = interval.mapaccum(n_int)(x0, controls, ca.repmat(p, 1, n_int), h)
        shot = ca.horzcat(x0, carried)
        shot_residual = ca.vertcat(*self._weighted(shot, offsets, data, weights))
        self._shoot = ca.Function("fit_shoot", [w] + params, [shot, shot_residual, ca.jacobian(shot_residual, w)],
                                  ["w", "p_nominal", "launch", "free_nominal", "controls", "data", "weights"], ["X", "y", "J"])

    # -- numeric --------------------------------------------------------
    def _numeric_parameters(self, scenario: Scenario, measurements: Measurements | None, sigma: dict) -> list[np.ndarray]:
        n_samples = self.times.size
        data = np.zeros((len(self.channels), n_samples))
        weights = np.zeros(len(self.channels))
        q = np.zeros(self.steps.size)
        for j, (t0, t1) in enumerate(zip(self.node_times[:-1], self.node_times[1:])):
            logged = None if measurements is None else measurements.burner_fraction(t0, t1)
            q[j] = scenario.burners.fraction(t0, t1) if logged is None else logged
        if measurements is not None:
            if measurements.time.shape != self.times.shape or np.max(np.abs(measurements.time - self.times)) > 1e-9:
                raise ValueError("the measurements are not on the sample times this FitProblem was built for")
            for c, channel in enumerate(self.channels):
                values = measurements.values(channel)
                finite = np.isfinite(values)
                if np.any(self.whitenings[channel].measured & ~finite):
                    raise ValueError(f"{channel.value}: a sample is missing that this FitProblem was built to measure")
                data[c, finite] = values[finite]
                weights[c] = 1.0 / sigma[channel]
        launch = [float(getattr(scenario.launch, key)) for key in _LAUNCH_FIELDS]
        free_nominal = [nominal_value(f.name, scenario) for f in self.free]
        return [self.model.parameters(scenario), np.array(launch), np.array(free_nominal), q[None, :], data, weights]

    def scaled(self, scenario: Scenario, values: dict[str, float]) -> np.ndarray:
        """Decision variables w of given physical values (missing names: nominal, w = 0)."""
        return np.array([(values.get(f.name, nominal_value(f.name, scenario)) - nominal_value(f.name, scenario)) / f.spec.typical for f in self.free])

    def _whiten(self, weighted: np.ndarray, jacobian: np.ndarray | None = None):
        """Whitened residuals (channel after channel), their Jacobian, and the filtered drift of each drifting channel."""
        n = self.times.size
        residual, columns, means = np.empty_like(weighted), None if jacobian is None else np.empty_like(jacobian), []
        for c, channel in enumerate(self.channels):
            rows = slice(c * n, (c + 1) * n)
            residual[rows], mean = self.whitenings[channel].filter(weighted[rows])
            if channel in self._drifting:
                means.append(mean)
            if jacobian is not None:
                columns[rows] = self.whitenings[channel].apply(jacobian[rows])
        return residual, columns, np.concatenate(means) if means else np.zeros(0)

    def shoot(self, scenario: Scenario, values: dict[str, float], measurements: Measurements | None = None, sigma: dict | None = None):
        """Single shooting at given values: node states (n_nodes x n_states), whitened residuals, their Jacobian in w."""
        args = self._numeric_parameters(scenario, measurements, sigma or {})
        states, weighted, jacobian = self._shoot(self.scaled(scenario, values), *args)
        residual, jacobian, _ = self._whiten(np.asarray(weighted).ravel(), np.asarray(jacobian).reshape(-1, len(self.free)))
        return np.asarray(states).T, residual, jacobian

    def solve(self, scenario: Scenario, measurements: Measurements, sigma: dict, start: dict[str, float] | None = None) -> RawSolution:
        """Solve the NLP for one log.

        Parameters
        ----------
        scenario : Scenario
            Nominal values (initial guess) and fixed parameters.
        measurements : Measurements
            On this problem's sample times.
        sigma : dict
            Standard deviation of each channel's errors (the whitening is
            ``whitenings[channel] / sigma``). [SI]
        start : dict, optional
            Initial guess of free parameters (default: the scenario's values).
        """
        args = self._numeric_parameters(scenario, measurements, sigma)
        start = start or {}
        w0 = self.scaled(scenario, start)
        states, _, _ = self.shoot(scenario, start, measurements, sigma)  # the logged burner, if any
        states = states.copy()
        for channel in (Channel.DISTANCE, Channel.HEIGHT):  # measured positions as the node guess (multiple shooting)
            values = measurements.values(channel) if channel in self.channels else None
            if values is not None and np.all(np.isfinite(values)):
                states[:, self.model.state_index(CHANNEL_STATES[channel])] = np.interp(self.node_times, self.times, values)
        nominal = np.array([nominal_value(f.name, scenario) for f in self.free])
        lower = (np.array([f.lower for f in self.free]) - nominal) / self._typical
        upper = (np.array([f.upper for f in self.free]) - nominal) / self._typical
        node_lower = np.full_like(states[1:].T, -np.inf)
        node_lower[self.model.state_index("Tg")] = 150.0 / self.state_scale[self.model.state_index("Tg")]
        w0 = np.clip(w0, lower, upper)
        p = np.concatenate([np.asarray(a, dtype=float).ravel(order="F") for a in args])
        _, y0, _ = self._shoot(w0, *args)
        e0, _, m0 = self._whiten(np.asarray(y0).ravel())
        x0 = np.concatenate([w0, (states[1:] / self.state_scale).ravel(), e0, m0])
        lifted = self._n_residuals + m0.size
        lbx = np.concatenate([lower, node_lower.ravel(order="F"), np.full(lifted, -np.inf)])
        ubx = np.concatenate([upper, np.full(node_lower.size + lifted, np.inf)])
        result = self._solver(x0=x0, p=p, lbx=lbx, ubx=ubx, lbg=0.0, ubg=0.0)
        stats = self._solver.stats()
        solution = np.asarray(result["x"]).ravel()
        w = solution[: len(self.free)]
        nodes = solution[len(self.free) : len(self.free) + node_lower.size].reshape(-1, self.model.n_states) * self.state_scale
        values = {f.name: float(nominal[i] + self._typical[i] * w[i]) for i, f in enumerate(self.free)}
        x_release, _, _ = self.shoot(scenario, values, measurements, sigma)
        return RawSolution(
            values=values,
            scaled=w,
            node_states=np.vstack([x_release[:1], nodes]),
            objective=float(result["f"]),
            status=str(stats.get("return_status", "unknown")),
            success=bool(stats.get("success", False)),
            iterations=int(stats.get("iter_count", -1)),
        )
