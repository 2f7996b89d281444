"""Figures of a study (SI inside; axes in the units the study file used).

- a grid over one key: the outputs against it (``sweep_<output>.png``);
- a grid over two keys: filled contours of each output over both
  (``contour_<output>.png``) and one line per value of the second key
  (``sweep_<output>.png``);
- a Monte Carlo: the histogram of each output, split by the event, with the
  event's probability and interval in the title (``histogram_<output>.png``),
  and each sampled input against the first output (``inputs_<output>.png``).

Points where the basket touched the ground are marked with a red triangle,
points that did not lift off with a grey circle, failed points with a black
cross. Each ``plot_*`` draws on a given Axes and returns it; no pyplot state.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Mapping, Sequence

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from .keys import StudyKey, display_scale
from .quantity import estimate_event
from .results import numeric_column, parse_cell
from .spec import Study, StudyKind
from ..plots import save_figure

__all__ = ["write_study_figures", "plot_sweep", "plot_contour", "plot_histogram", "plot_inputs", "field_label"]

_UNITS = (("_m_s2", "m/s²"), ("_m_s", "m/s"), ("_kg_m3", "kg/m³"), ("_deg", "deg"), ("_kg", "kg"), ("_K", "K"), ("_N", "N"), ("_s", "s"), ("_m", "m"))


def field_label(name: str) -> str:
    """``max_height_m`` -> ``max height [m]``."""
    for suffix, unit in _UNITS:
        if name.endswith(suffix):
            return f"{name[: -len(suffix)].replace('_', ' ')} [{unit}]"
    return name.replace("_", " ")


def _axis(study: Study, key: StudyKey, values: np.ndarray) -> tuple[np.ndarray, str]:
    offset, scale, unit = display_scale(key, study.display_units.get(key.path))
    label = f"{key.path} [{unit}]" if unit else key.path
    return (values - offset) / scale, label


class _Marks:
    """Per-point flags from the rows: failed, no lift-off, ground contact."""

    def __init__(self, rows: Sequence[Mapping[str, str]]):
        self.failed = np.array([row.get("success") != "True" for row in rows])
        self.no_liftoff = np.array([row.get("status") == "no_liftoff" for row in rows]) & ~self.failed
        self.contact = np.array([parse_cell(row.get("event_ground_contact", "")) is True for row in rows])

    def draw(self, ax: Axes, x: np.ndarray, y: np.ndarray, failed_y: float) -> None:
        if self.contact.any():
            ax.plot(x[self.contact], y[self.contact], "v", color="tab:red", markersize=6, linestyle="none", label="ground contact")
        if self.no_liftoff.any():
            ax.plot(x[self.no_liftoff], y[self.no_liftoff], "o", color="tab:gray", markersize=4, linestyle="none", label="no lift-off")
        if self.failed.any():
            ax.plot(x[self.failed], np.full(self.failed.sum(), failed_y), "x", color="black", linestyle="none", label="failed point")


def plot_sweep(study: Study, rows: Sequence[Mapping[str, str]], output: str, ax: Axes | None = None) -> Axes:
    """The output against the first grid key, one line per value of the second key (if any)."""
    ax = ax if ax is not None else Figure(figsize=(8.0, 5.0), layout="constrained").add_subplot()
    first = study.keys[0]
    x, xlabel = _axis(study, first, numeric_column(rows, first.path))
    y = numeric_column(rows, output)
    marks = _Marks(rows)
    groups = [(None, np.ones(len(rows), bool))]
    if len(study.keys) >= 2:
        second = study.keys[1]
        shown, _ = _axis(study, second, numeric_column(rows, second.path))
        unit = display_scale(second, study.display_units.get(second.path))[2]
        groups = [(f"{second.path} = {value:.4g} {unit}".rstrip(), shown == value) for value in np.unique(shown[np.isfinite(shown)])]
    colors = iter(_colors(len(groups)))
    for name, where in groups:
        ax.plot(x[where], y[where], marker=".", color=next(colors), label=name)
    failed_y = np.nanmin(y) if np.isfinite(y).any() else 0.0
    marks.draw(ax, x, y, failed_y)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(field_label(output))
    ax.set_title(f"{study.name}: {field_label(output)}")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize="small", loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0)
    return ax


def _colors(count: int):
    from matplotlib import colormaps

    cmap = colormaps["viridis"]
    return [cmap(0.0 if count == 1 else k / (count - 1) * 0.9) for k in range(count)]


def plot_contour(study: Study, rows: Sequence[Mapping[str, str]], output: str, ax: Axes | None = None) -> Axes:
    """Filled contours of the output over the first two grid keys, with the points marked."""
    ax = ax if ax is not None else Figure(figsize=(8.0, 6.0), layout="constrained").add_subplot()
    first, second = study.keys[:2]
    n0, n1 = study.shape[0], int(np.prod(study.shape[1:]))
    x, xlabel = _axis(study, first, numeric_column(rows, first.path))
    y, ylabel = _axis(study, second, numeric_column(rows, second.path))
    z = numeric_column(rows, output)
    label = field_label(output)
    if output.endswith("_K"):  # temperatures are shown to people in degC
        z = z - 273.15
        label = label.replace("[K]", "[degC]")
    grid_z = np.ma.masked_invalid(z.reshape(n0, n1)).T
    axis0, axis1 = x.reshape(n0, n1)[:, 0], y.reshape(n0, n1)[0, :]
    figure = ax.get_figure()
    if grid_z.count() >= 4 and np.ptp(grid_z.compressed()) > 0:
        filled = ax.contourf(axis0, axis1, grid_z, levels=12, cmap="viridis")
        lines = ax.contour(axis0, axis1, grid_z, levels=filled.levels[1:-1], colors="white", linewidths=0.5)
        ax.clabel(lines, lines.levels[::2], fmt="%.3g", fontsize="small")
        figure.colorbar(filled, ax=ax, label=label)
    marks = _Marks(rows)
    if marks.failed.any() and n0 > 1 and n1 > 1:  # hatch the region of failed points (e.g. infeasible)
        failed = marks.failed.reshape(n0, n1).T.astype(float)
        ax.contourf(axis0, axis1, failed, levels=[0.5, 1.5], colors="none", hatches=["//"])
        ax.plot([], [], color="black", linestyle="none", marker="$//$", markersize=10, label="failed (e.g. infeasible)")
    ax.plot(x, y, ".", color="white", markersize=2, alpha=0.6)
    marks.draw(ax, x, y, failed_y=np.nan)
    if marks.failed.any():
        ax.plot(x[marks.failed], y[marks.failed], "x", color="black", linestyle="none")
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(f"{study.name}: {label}")
    handles, labels = ax.get_legend_handles_labels()
    if handles:
        ax.legend(fontsize="small", loc="upper left", framealpha=0.8)
    return ax


def _estimate_text(study: Study, rows: Sequence[Mapping[str, str]]) -> str:
    if study.event is None:
        return ""
    estimate = estimate_event([parse_cell(row.get(f"event_{study.event}", "")) for row in rows], study.event, study.confidence)
    if estimate.probability is None:
        return f"P({study.event}): no successful point"
    low, high = estimate.interval
    return (f"P({study.event.replace('_', ' ')}) = {estimate.probability:.3f} ({estimate.happened}/{estimate.trials}); "
            f"{100 * study.confidence:g} % interval [{low:.3f}, {high:.3f}] (Wilson)")


def plot_histogram(study: Study, rows: Sequence[Mapping[str, str]], output: str, ax: Axes | None = None) -> Axes:
    """Histogram of the output over the successful points, stacked by the event."""
    ax = ax if ax is not None else Figure(figsize=(8.0, 5.0), layout="constrained").add_subplot()
    values = numeric_column(rows, output)
    happened = np.array([parse_cell(row.get(f"event_{study.event}", "")) is True for row in rows]) if study.event else np.zeros(len(rows), bool)
    finite = np.isfinite(values)
    bins = int(np.clip(np.sqrt(finite.sum()), 10, 50))
    label = (study.event or "event").replace("_", " ")
    ax.hist([values[finite & ~happened], values[finite & happened]], bins=bins, stacked=True,
            color=["tab:blue", "tab:red"], label=[f"no {label}", label])
    ax.set_xlabel(field_label(output))
    ax.set_ylabel("points")
    ax.set_title(f"{study.name}: {len(rows)} samples\n{_estimate_text(study, rows)}", fontsize="medium")
    ax.legend(fontsize="small")
    ax.grid(True, alpha=0.3)
    return ax


def plot_inputs(study: Study, rows: Sequence[Mapping[str, str]], output: str, figure: Figure | None = None) -> Figure:
    """One panel per sampled input: the output against it, event points in red."""
    figure = figure if figure is not None else Figure(figsize=(4.0 * len(study.keys), 4.0), layout="constrained")
    axes = figure.subplots(1, len(study.keys), squeeze=False)[0]
    values = numeric_column(rows, output)
    happened = np.array([parse_cell(row.get(f"event_{study.event}", "")) is True for row in rows]) if study.event else np.zeros(len(rows), bool)
    for ax, key in zip(axes, study.keys):
        x, xlabel = _axis(study, key, numeric_column(rows, key.path))
        ax.plot(x[~happened], values[~happened], ".", color="tab:blue", markersize=3, label="no " + (study.event or "event").replace("_", " "))
        ax.plot(x[happened], values[happened], ".", color="tab:red", markersize=4, label=(study.event or "event").replace("_", " "))
        ax.set_xlabel(xlabel)
        ax.grid(True, alpha=0.3)
    axes[0].set_ylabel(field_label(output))
    axes[0].legend(fontsize="small")
    figure.suptitle(f"{study.name}: sampled inputs")
    return figure


def _slug(name: str) -> str:
    return re.sub(r"[^A-Za-z0-9_.-]+", "_", name)


def write_study_figures(study: Study, rows: Mapping[int, Mapping[str, str]], directory: str | Path) -> list[Path]:
    """Write the study's figures (see the module docstring) into ``directory``; returns the paths.

    An output that no row has (a misspelt field, or every point failed) is skipped.
    """
    directory = Path(directory)
    ordered = [rows[i] for i in sorted(rows)]
    outputs = [o for o in study.outputs if np.isfinite(numeric_column(ordered, o)).any()]
    paths = []
    for output in outputs:
        if study.kind is StudyKind.MONTE_CARLO:
            figure = Figure(figsize=(8.0, 5.0), layout="constrained")
            plot_histogram(study, ordered, output, figure.add_subplot())
            paths.append(save_figure(figure, directory / f"histogram_{_slug(output)}.png"))
            if output == outputs[0]:
                paths.append(save_figure(plot_inputs(study, ordered, output), directory / f"inputs_{_slug(output)}.png"))
            continue
        if len(ordered) != len(study):
            continue  # an incomplete grid has no shape
        if len(study.keys) >= 2 and study.shape[0] >= 2 and study.shape[1] >= 2 and len(study.keys) == 2:
            figure = Figure(figsize=(8.0, 6.0), layout="constrained")
            plot_contour(study, ordered, output, figure.add_subplot())
            paths.append(save_figure(figure, directory / f"contour_{_slug(output)}.png"))
        if len(study.keys) <= 2:
            figure = Figure(figsize=(8.0, 5.0), layout="constrained")
            plot_sweep(study, ordered, output, figure.add_subplot())
            paths.append(save_figure(figure, directory / f"sweep_{_slug(output)}.png"))
    return paths
