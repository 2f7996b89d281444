"""Writing a fit: ``fit.json``, ``fit_samples.csv`` and the figures.

``fit.json`` holds the estimates, standard errors, intervals, correlations,
identifiability verdicts, residual RMS per channel, Ipopt's status and the
verification (SI; non-finite numbers, e.g. the standard error of a parameter
the log does not determine, are ``null``). Figures are drawn on their own
Figure objects (no pyplot state) and written atomically.
"""

from __future__ import annotations

import csv
import io
import math
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.figure import Figure

from ..output import atomic_write_text, json_ready, write_summary
from .measurements import CHANNEL_UNITS, Channel
from .parameters import ESTIMABLE
from ..plots import save_figure

__all__ = ["fit_summary", "write_fit_report", "plot_fit_trajectory", "plot_fit_residuals", "plot_fit_correlation", "FIT_FILES"]

FIT_FILES = ("fit.json", "fit_samples.csv", "fit_trajectory.png", "fit_residuals.png", "fit_correlation.png")
_LABELS = {Channel.DISTANCE: "downwind distance", Channel.HEIGHT: "height above launch", Channel.ENVELOPE_TEMPERATURE: "envelope temperature"}


def fit_summary(result) -> dict[str, Any]:
    """A :class:`~launchopt.fit.FitResult` as a JSON-ready dict (SI; non-finite numbers are None)."""
    a, m = result.analysis, result.measurements
    parameters = {}
    for i, name in enumerate(result.names):
        parameters[name] = {
            "kind": ESTIMABLE[name].kind,
            "unit": result.units[i],
            "estimate": float(result.estimates[i]),
            "initial": float(result.initial[i]),
            "lower_bound": float(result.bounds[i, 0]),
            "upper_bound": float(result.bounds[i, 1]),
            "standard_error": float(a.standard_errors[i]),
            "relative_standard_error": float(a.relative_standard_errors[i]),
            "interval": [float(a.intervals[i, 0]), float(a.intervals[i, 1])],
            "identifiable": bool(a.identifiable[i]),
            "reason": a.reasons[i] or None,
        }
    s = a.singular_values
    positive = s[s > 0.0]
    return json_ready({
        "log": {
            "source": m.source,
            "samples": int(m.time.size),
            "duration_s": float(m.time[-1]),
            "channels": [c.value for c in result.channels],
            "track_bearing_deg": m.track_bearing,
            "cross_track_rms_m": m.cross_track_rms,
            "burner": "log" if m.burner_times is not None else "scenario schedule",
        },
        "scenario": {"name": result.scenario.name, "source": result.scenario.source},
        "status": {
            "success": result.success,
            "ipopt_status": result.status,
            "message": result.message,
            "iterations": result.iterations,
            "objective": result.objective,
        },
        "confidence": result.settings.confidence,
        "error_model": {c.value: m.value for c, m in result.error_models.items()},
        "gauss_markov": {"drift_share": result.settings.drift_share, "correlation_time_s": result.settings.correlation_time}
        if any(m.value == "gauss_markov" for m in result.error_models.values()) else None,
        "parameters": parameters,
        "correlation": {"names": list(result.names), "matrix": a.correlation.tolist()},
        "identifiability": {
            "free_parameters": len(result.names),
            "jacobian_rank": a.rank,
            "singular_values": s.tolist(),
            "condition_number": float(positive.max() / positive.min()) if positive.size == s.size and s.size else math.inf,
            "not_identifiable": [n for n, ok in zip(result.names, a.identifiable) if not ok and ESTIMABLE[n].kind != "offset"],
        },
        "residuals": {
            c.value: {
                "unit": CHANNEL_UNITS[c],
                "rms": result.residual_rms[c],
                "sigma": result.sigma[c],
                "samples": int(np.count_nonzero(np.isfinite(result.measured[c]))),
                "error_model": result.error_models[c].value,
                "lag1_autocorrelation_whitened": result.lag1_autocorrelation[c],
            }
            for c in result.channels
        },
        "degrees_of_freedom": a.dof,
        "residual_variance": a.residual_variance,
        "t_quantile": a.t_quantile,
        "settings": {
            "smooth_abs_m_s": result.settings.shooting.smooth_abs,
            "max_step_s": result.settings.shooting.max_step,
            "node_spacing_s": result.settings.shooting.node_spacing,
            "nodes": int(result.node_times.size),
            "reweight": result.settings.reweight,
        },
        "verification": {"continuity_error": result.continuity_error, "resimulation": dict(result.resimulation)},
        "notes": list(result.notes),
    })


def _axes_grid(rows: int, height: float = 3.0) -> tuple[Figure, list]:
    figure = Figure(figsize=(9.0, 1.2 + height * rows), layout="constrained")
    axes = figure.subplots(rows, 1, sharex=True, squeeze=False)[:, 0]
    return figure, list(axes)


def plot_fit_trajectory(result) -> Figure:
    """Measured samples, the fitted model and the scenario's nominal model over time, one panel per channel."""
    figure, axes = _axes_grid(len(result.channels))
    for ax, channel in zip(axes, result.channels):
        index = result.state_names.index({Channel.DISTANCE: "x", Channel.HEIGHT: "z", Channel.ENVELOPE_TEMPERATURE: "Tg"}[channel])
        offset = result.values.get({Channel.DISTANCE: "distance_offset", Channel.HEIGHT: "altitude_offset"}.get(channel, ""), 0.0)
        ax.plot(result.time, result.measured[channel], ".", color="tab:gray", markersize=4, label="log")
        ax.plot(result.node_times, result.node_states[:, index] + offset, color="tab:blue", label="fitted model (+ log offset)")
        ax.plot(result.node_times, result.nominal_states[:, index], "--", color="tab:orange", linewidth=1.0, label="scenario (before the fit)")
        ax.set_ylabel(f"{_LABELS[channel]} [{CHANNEL_UNITS[channel]}]")
        ax.grid(True, alpha=0.3)
    axes[0].legend(loc="best", fontsize="small")
    axes[-1].set_xlabel("time since release [s]")
    lines = []
    for i, name in enumerate(result.names):
        se = result.standard_errors[i]
        kind = ESTIMABLE[name].kind
        flag = "  (log offset)" if kind == "offset" else "" if result.identifiable[i] else "  NOT IDENTIFIED"
        if math.isfinite(se):
            lines.append(f"{name} = {result.estimates[i]:.4g} ± {se:.3g} {result.units[i]}{flag}".replace(" " * 2 + "N", "  N"))
        else:
            lines.append(f"{name}: NOT DETERMINED by this log")
    axes[0].text(0.01, 0.98, "\n".join(lines), transform=axes[0].transAxes, va="top", ha="left", fontsize="small",
                 family="monospace", bbox={"facecolor": "white", "alpha": 0.8, "edgecolor": "0.8"})
    figure.suptitle(f"{result.scenario.name}: fit to {Path(result.measurements.source or 'log').name} ({result.message})", fontsize="medium")
    return figure


def plot_fit_residuals(result) -> Figure:
    """Residuals (log - fitted model) over time with the +-2 sigma band of the final weights."""
    figure, axes = _axes_grid(len(result.channels), height=2.2)
    for ax, channel in zip(axes, result.channels):
        residual = result.measured[channel] - result.fitted[channel]
        sigma = result.sigma[channel]
        ax.axhspan(-2.0 * sigma, 2.0 * sigma, color="tab:blue", alpha=0.12, label=f"±2σ (σ = {sigma:.3g} {CHANNEL_UNITS[channel]})")
        ax.axhline(0.0, color="black", linewidth=0.6)
        ax.plot(result.time, residual, ".-", color="tab:red", linewidth=0.6, markersize=4,
                label=f"residual, RMS {result.residual_rms[channel]:.3g} {CHANNEL_UNITS[channel]}, lag-1 (whitened) {result.lag1_autocorrelation[channel]:+.2f}")
        ax.set_ylabel(f"{_LABELS[channel]}\nresidual [{CHANNEL_UNITS[channel]}]")
        ax.legend(loc="upper right", fontsize="small")
        ax.grid(True, alpha=0.3)
    axes[-1].set_xlabel("time since release [s]")
    figure.suptitle(f"{result.scenario.name}: residuals (log - fitted model)", fontsize="medium")
    return figure


def plot_fit_correlation(result) -> Figure:
    """Correlation matrix of the estimates; grey cells: not determined by the log."""
    n = len(result.names)
    figure = Figure(figsize=(1.6 + 1.1 * n, 1.2 + 0.9 * n), layout="constrained")
    ax = figure.add_subplot()
    matrix = np.ma.masked_invalid(result.analysis.correlation)
    ax.set_facecolor("0.85")
    image = ax.imshow(matrix, cmap="RdBu_r", vmin=-1.0, vmax=1.0)
    for i in range(n):
        for j in range(n):
            value = result.analysis.correlation[i, j]
            ax.text(j, i, "n/a" if not np.isfinite(value) else f"{value:+.2f}", ha="center", va="center", fontsize="small",
                    color="white" if np.isfinite(value) and abs(value) > 0.7 else "black")
    labels = [name.replace("_", "\n") for name in result.names]
    ax.set_xticks(range(n), labels, fontsize="x-small")
    ax.set_yticks(range(n), labels, fontsize="x-small")
    figure.colorbar(image, ax=ax, label="correlation [-]")
    ax.set_title("correlation of the estimates", fontsize="medium")
    return figure


def _samples_csv(result) -> str:
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    header = ["time_s"]
    for c in result.channels:
        unit = CHANNEL_UNITS[c]
        header += [f"{c.value}_measured_{unit}", f"{c.value}_fitted_{unit}", f"{c.value}_residual_{unit}"]
    writer.writerow(header)
    for k, t in enumerate(result.time):
        row = [f"{t:.6g}"]
        for c in result.channels:
            measured, fitted = result.measured[c][k], result.fitted[c][k]
            row += ["" if not np.isfinite(measured) else f"{measured:.6f}", f"{fitted:.6f}", "" if not np.isfinite(measured) else f"{measured - fitted:.6f}"]
        writer.writerow(row)
    return buffer.getvalue()


def write_fit_report(result, directory: str | Path, plots: bool = True) -> list[Path]:
    """Write ``fit.json``, ``fit_samples.csv`` and (``plots``) the PNGs into ``directory``; returns the paths."""
    directory = Path(directory)
    paths = [write_summary(fit_summary(result), directory / "fit.json"), atomic_write_text(directory / "fit_samples.csv", _samples_csv(result))]
    if plots:
        paths.append(save_figure(plot_fit_trajectory(result), directory / "fit_trajectory.png", dpi=110))
        paths.append(save_figure(plot_fit_residuals(result), directory / "fit_residuals.png"))
        if len(result.names) > 1:
            paths.append(save_figure(plot_fit_correlation(result), directory / "fit_correlation.png"))
    return paths
