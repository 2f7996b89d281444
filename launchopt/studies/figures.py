"""Figures of a study (SI inside; axes in the units the study file used).

- a grid over one key: the outputs against it (``sweep_<output>.png``);
- a grid over two keys: a chart of cells, one per point (no interpolation,
  no holes), coloured by the output with its value written in
  (``contour_<output>.png``), and one line per value of the second key
  (``sweep_<output>.png``);
- a Monte Carlo: the histogram of each output, split by the event, with the
  event's probability and interval in the title (``histogram_<output>.png``),
  and each sampled input against the first output (``inputs_<output>.png``).

**A failure is never a value.** A point has a value only when it succeeded
and its output is a number (:func:`point_values`); every other point is its own
class (infeasible, obstacle not reached, no lift-off, not verified, solver
failure, invalid point, no value), drawn with that class's hatch or marker and
counted in the legend. A ``not_reached`` optimisation carries the ground-only
answer in its row: it is drawn as "not reached", not as that number. Sweep
lines break at such points, which sit in a shaded band under the axis, one row
per line. Temperatures are shown in one unit across a study's figures: the
unit of the study's own temperatures, else °C. Each ``plot_*`` draws on a given
Axes and returns it; no pyplot state.
"""

from __future__ import annotations

import re
import textwrap
from dataclasses import dataclass
from pathlib import Path
from typing import Mapping, Sequence

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from ..labels import field_name, field_unit, from_kelvin, key_name, pretty_unit
from ..plots import save_figure
from ..status import SUCCESSFUL
from .keys import StudyKey, display_scale, unit_text_of
from .quantity import estimate_event
from .results import numeric_column, parse_cell
from .spec import Study, StudyKind

__all__ = ["write_study_figures", "plot_sweep", "plot_contour", "plot_histogram", "plot_inputs", "field_label", "point_values",
           "FAILURE_CLASSES", "temperature_unit"]


@dataclass(frozen=True)
class FailureClass:
    """How a class of points without a value is drawn."""

    name: str
    label: str
    color: str
    hatch: str
    marker: str


#: The classes of points without a value, in legend order.
FAILURE_CLASSES = {c.name: c for c in (
    FailureClass("infeasible", "infeasible", "#d4d4d4", "//", "X"),
    FailureClass("not_reached", "obstacle not reached", "#f1e3c3", "..", "s"),
    FailureClass("no_liftoff", "no lift-off", "#cfe0f3", "\\\\", "o"),
    FailureClass("verification_failed", "not verified", "#f4cccc", "xx", "D"),
    FailureClass("solver_failure", "solver failure", "#9a9a9a", "++", "P"),
    FailureClass("invalid_scenario", "invalid point", "#ffffff", "--", "d"),
    FailureClass("no_value", "no value (null)", "#ffffff", "", "v"),
)}
_OWN_CLASS = {"infeasible", "not_reached", "no_liftoff", "verification_failed", "invalid_scenario"}
_BAND = "0.93"
_TEMPERATURE_KEYS = ("site.temperature", "launch.envelope_temperature", "thermal.never_exceed_temperature",
                     "optimize.max_envelope_temperature")


def point_values(rows: Sequence[Mapping[str, str]], output: str) -> tuple[np.ndarray, np.ndarray]:
    """The output of each point in SI, and its class.

    Returns
    -------
    values : ndarray
        The output where the point succeeded and has a number; NaN elsewhere.
    classes : ndarray of str
        ``""`` for a value, else a key of :data:`FAILURE_CLASSES`.
    """
    raw = numeric_column(rows, output)
    classes = []
    for row, value in zip(rows, raw):
        status = row.get("status", "")
        if status in _OWN_CLASS:  # a no-lift-off's 0-m height is not a flight's value either
            classes.append(status)
        elif row.get("success") == "True" and status in SUCCESSFUL and np.isfinite(value):
            classes.append("")
        elif row.get("success") == "True":
            classes.append("no_value")
        else:
            classes.append("solver_failure")
    classes = np.array(classes, dtype=object)
    return np.where(classes == "", raw, np.nan), classes


def temperature_unit(study: Study) -> str:
    """The unit temperatures are shown in: that of the study's varied temperatures, else of its base's, else degC."""
    for key in study.keys:
        if key.unit == "K":
            return study.display_units.get(key.path) or "K"
    for path in _TEMPERATURE_KEYS:
        section, name = path.split(".")
        value = (study.base.get(section) or {}).get(name) if isinstance(study.base.get(section), dict) else None
        if value is not None:
            unit = unit_text_of(value) if isinstance(value, str) else "K"
            if unit in ("K", "degC", "degF"):
                return unit
    return "degC"


def field_label(name: str, unit: str | None = None) -> str:
    """``max_height_m`` -> ``maximum height [m]`` (``unit`` overrides the field's SI unit)."""
    unit = field_unit(name) if unit is None else unit
    return f"{field_name(name)} [{pretty_unit(unit)}]" if unit else field_name(name)


def _output(study: Study, output: str, values: np.ndarray) -> tuple[np.ndarray, str]:
    """Values of an output as shown (temperatures in the study's unit), and the axis label."""
    if field_unit(output) == "K":
        unit = temperature_unit(study)
        return from_kelvin(values, unit), field_label(output, unit)
    return values, field_label(output)


def _axis(study: Study, key: StudyKey, values: np.ndarray) -> tuple[np.ndarray, str]:
    offset, scale, unit = display_scale(key, study.display_units.get(key.path))
    label = f"{key_name(key.path)} [{pretty_unit(unit)}]" if unit else key_name(key.path)
    return (values - offset) / scale, label


def _title(ax: Axes, study: Study, what: str) -> None:
    ax.set_title(textwrap.fill(f"{study.name}: {what}", 64), fontsize="medium")


def _contacts(rows: Sequence[Mapping[str, str]]) -> np.ndarray:
    return np.array([parse_cell(row.get("event_ground_contact", "")) is True for row in rows])


def _class_counts(classes: np.ndarray) -> dict[str, int]:
    return {name: int(np.sum(classes == name)) for name in FAILURE_CLASSES if np.any(classes == name)}


def _class_legend(ax: Axes, classes: np.ndarray, as_patch: bool) -> list:
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    handles = []
    for name, count in _class_counts(classes).items():
        c = FAILURE_CLASSES[name]
        label = f"{c.label} ({count} point{'s' if count > 1 else ''})"
        if as_patch:
            handles.append(Patch(facecolor=c.color, edgecolor="0.3", hatch=c.hatch, label=label))
        else:
            handles.append(Line2D([], [], marker=c.marker, color="0.3", markerfacecolor="white", linestyle="none", label=label))
    return handles


def _band(ax: Axes, lines: Sequence[tuple[str, object, np.ndarray, np.ndarray]], low: float, high: float) -> None:
    """Points without a value in a shaded band under the data, one row per line; y ticks only over the data.

    ``lines``: (row label, colour, x of its points without a value, their classes).
    """
    from matplotlib.ticker import MaxNLocator

    span = high - low if high > low else max(1.0, abs(high) * 0.1)
    pad, row = 0.06 * span, 0.08 * span
    top = low - pad
    ticks = [v for v in MaxNLocator(nbins=7).tick_values(low, high) if low - 0.5 * pad <= v <= high + pad]
    labels = [f"{v:g}" for v in ticks]
    bottom = top - row * len(lines)
    if lines:
        ax.axhspan(bottom, top + 0.3 * pad, color=_BAND, zorder=0, linewidth=0, label="points without a value (band)")
    colors = []
    for k, (label, color, xs, classes) in enumerate(lines):
        y = top - row * (k + 0.5)
        for name in np.unique(classes):
            c = FAILURE_CLASSES[name]
            where = classes == name
            ax.plot(xs[where], np.full(where.sum(), y), c.marker, color=color, markeredgecolor="black", markersize=7,
                    linestyle="none", clip_on=False)
        ticks.append(y)
        labels.append(label)
        colors.append(color)
    ax.set_ylim(bottom, high + pad)
    ax.set_yticks(ticks, labels)
    for tick, color in zip(ax.get_yticklabels()[len(ticks) - len(lines):], colors):
        tick.set_color(color)


def _groups(study: Study, rows: Sequence[Mapping[str, str]]) -> list[tuple[str, np.ndarray]]:
    if len(study.keys) < 2:
        return [("", np.ones(len(rows), bool))]
    second = study.keys[1]
    shown, _ = _axis(study, second, numeric_column(rows, second.path))
    unit = pretty_unit(display_scale(second, study.display_units.get(second.path))[2])
    return [(f"{value:.4g} {unit}".rstrip(), shown == value) for value in np.unique(shown[np.isfinite(shown)])]


def plot_sweep(study: Study, rows: Sequence[Mapping[str, str]], output: str, ax: Axes | None = None) -> Axes:
    """The output against the first grid key, one line per value of the second key (if any)."""
    ax = ax if ax is not None else Figure(figsize=(9.0, 5.5), layout="constrained").add_subplot()
    first = study.keys[0]
    x, xlabel = _axis(study, first, numeric_column(rows, first.path))
    values, classes = point_values(rows, output)
    y, ylabel = _output(study, output, values)
    contact = _contacts(rows) & np.isfinite(y)
    groups = _groups(study, rows)
    band = []
    for (name, where), color in zip(groups, _colors(len(groups))):
        order = np.nonzero(where)[0][np.argsort(x[where], kind="stable")]
        empty = not np.isfinite(y[order]).any()
        label = f"{name} (no value)" if empty and name else (name or None)
        ax.plot(x[order], y[order], marker=".", color=color, label=label)  # NaN: the line breaks there
        failed = order[classes[order] != ""]
        if failed.size:
            band.append((name or "no value", color, x[failed], classes[failed]))
    if contact.any():
        ax.plot(x[contact], y[contact], "v", color="tab:red", markersize=6, linestyle="none", label="ground contact")
    finite = y[np.isfinite(y)]
    _band(ax, band, float(finite.min()), float(finite.max()))
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    _title(ax, study, field_name(output))
    ax.grid(True, alpha=0.3)
    handles, labels = ax.get_legend_handles_labels()
    handles += _class_legend(ax, classes, as_patch=False)
    title = key_name(study.keys[1].path) if len(study.keys) >= 2 else None
    ax.legend(handles=handles, fontsize="small", title=title, title_fontsize="small", loc="upper left",
              bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0)
    return ax


def _colors(count: int):
    from matplotlib import colormaps

    cmap = colormaps["viridis"]
    return [cmap(0.0 if count == 1 else k / (count - 1) * 0.8) for k in range(count)]


def _edges(centres: np.ndarray) -> np.ndarray:
    """Cell edges halfway between sorted grid values (the outer cells as wide as their neighbour)."""
    if centres.size == 1:
        return np.array([centres[0] - 0.5, centres[0] + 0.5])
    middle = 0.5 * (centres[1:] + centres[:-1])
    return np.concatenate([[2 * centres[0] - middle[0]], middle, [2 * centres[-1] - middle[-1]]])


def plot_contour(study: Study, rows: Sequence[Mapping[str, str]], output: str, ax: Axes | None = None) -> Axes:
    """One cell per point over the first two grid keys: the value's colour and number, or the point's class."""
    from matplotlib.collections import PatchCollection
    from matplotlib.colors import BoundaryNorm
    from matplotlib.patches import Rectangle
    from matplotlib.ticker import MaxNLocator

    ax = ax if ax is not None else Figure(figsize=(9.0, 6.5), layout="constrained").add_subplot()
    first, second = study.keys[:2]
    n0, n1 = study.shape[0], int(np.prod(study.shape[1:]))
    x, xlabel = _axis(study, first, numeric_column(rows, first.path))
    y, ylabel = _axis(study, second, numeric_column(rows, second.path))
    values, classes = point_values(rows, output)
    shown, label = _output(study, output, values)
    order0, order1 = np.argsort(x.reshape(n0, n1)[:, 0]), np.argsort(y.reshape(n0, n1)[0, :])
    axis0, axis1 = x.reshape(n0, n1)[order0, 0], y.reshape(n0, n1)[0, order1]
    grid = shown.reshape(n0, n1)[np.ix_(order0, order1)].T  # rows: second key
    kinds = classes.reshape(n0, n1)[np.ix_(order0, order1)].T
    edges0, edges1 = _edges(axis0), _edges(axis1)
    finite = grid[np.isfinite(grid)]
    low, high = float(finite.min()), float(finite.max())
    levels = MaxNLocator(nbins=10).tick_values(low, high) if high > low else np.array([low - 0.5, low + 0.5])
    from matplotlib import colormaps

    cmap = colormaps["viridis"]
    norm = BoundaryNorm(levels, cmap.N)
    mesh = ax.pcolormesh(edges0, edges1, np.ma.masked_invalid(grid), cmap=cmap, norm=norm)
    ax.get_figure().colorbar(mesh, ax=ax, label=label)
    for name in _class_counts(kinds.ravel()):
        c = FAILURE_CLASSES[name]
        j, i = np.nonzero(kinds == name)
        cells = [Rectangle((edges0[a], edges1[b]), edges0[a + 1] - edges0[a], edges1[b + 1] - edges1[b]) for a, b in zip(i, j)]
        ax.add_collection(PatchCollection(cells, facecolor=c.color, edgecolor="0.35", hatch=c.hatch, linewidth=0.0))
    if grid.size <= 200:
        digits = int(np.clip(2 - np.floor(np.log10(max(high - low, abs(high) * 1e-3, 1e-9))), 0, 3))  # 3 figures over the range
        for j, i in zip(*np.nonzero(np.isfinite(grid))):
            ink = "white" if sum(cmap(norm(grid[j, i]))[:3]) < 1.5 else "black"
            ax.text(axis0[i], axis1[j], f"{grid[j, i]:.{digits}f}", ha="center", va="center", fontsize="x-small", color=ink)
    contact = (_contacts(rows) & np.isfinite(shown)).reshape(n0, n1)[np.ix_(order0, order1)].T
    if contact.any():
        j, i = np.nonzero(contact)
        ax.plot(axis0[i], axis1[j] + 0.3 * np.diff(edges1)[j], "v", color="tab:red", markersize=5, linestyle="none",
                label="ground contact")
    ax.set_xlim(edges0[0], edges0[-1])
    ax.set_ylim(edges1[0], edges1[-1])
    for axis, centres in ((ax.xaxis, axis0), (ax.yaxis, axis1)):
        if centres.size <= 20:
            axis.set_ticks(centres, [f"{v:g}" for v in centres])
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    _title(ax, study, field_name(output))
    handles = ax.get_legend_handles_labels()[0] + _class_legend(ax, classes, as_patch=True)
    if handles:
        ax.legend(handles=handles, fontsize="small", loc="upper center", bbox_to_anchor=(0.5, -0.12), ncols=min(3, len(handles)),
                  frameon=False)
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


def _event(study: Study, rows: Sequence[Mapping[str, str]]) -> tuple[np.ndarray, str]:
    label = (study.event or "event").replace("_", " ")
    if not study.event:
        return np.zeros(len(rows), bool), label
    return np.array([parse_cell(row.get(f"event_{study.event}", "")) is True for row in rows]), label


def plot_histogram(study: Study, rows: Sequence[Mapping[str, str]], output: str, ax: Axes | None = None) -> Axes:
    """Histogram of the output over the points with a value, stacked by the event; the others counted in the legend."""
    ax = ax if ax is not None else Figure(figsize=(8.0, 5.0), layout="constrained").add_subplot()
    values, classes = point_values(rows, output)
    shown, xlabel = _output(study, output, values)
    happened, label = _event(study, rows)
    finite = np.isfinite(shown)
    bins = int(np.clip(np.sqrt(finite.sum()), 10, 50))
    ax.hist([shown[finite & ~happened], shown[finite & happened]], bins=bins, stacked=True,
            color=["tab:blue", "tab:red"], label=[f"no {label}", label])
    ax.set_xlabel(xlabel)
    ax.set_ylabel("points")
    ax.set_title(f"{textwrap.fill(study.name, 64)}: {len(rows)} samples\n{_estimate_text(study, rows)}", fontsize="medium")
    handles = ax.get_legend_handles_labels()[0]
    lost = _class_legend(ax, classes, as_patch=True)
    if lost:
        lost[0].set_label("not shown: " + lost[0].get_label())
    ax.legend(handles=handles + lost, fontsize="small")
    ax.grid(True, alpha=0.3)
    return ax


def plot_inputs(study: Study, rows: Sequence[Mapping[str, str]], output: str, figure: Figure | None = None) -> Figure:
    """One panel per sampled input: the output against it, event points in red, points without a value in the band."""
    figure = figure if figure is not None else Figure(figsize=(4.2 * len(study.keys), 4.4), layout="constrained")
    axes = figure.subplots(1, len(study.keys), squeeze=False, sharey=True)[0]
    values, classes = point_values(rows, output)
    shown, ylabel = _output(study, output, values)
    happened, label = _event(study, rows)
    finite = shown[np.isfinite(shown)]
    failed = classes != ""
    for ax, key in zip(axes, study.keys):
        x, xlabel = _axis(study, key, numeric_column(rows, key.path))
        ax.plot(x[~happened], shown[~happened], ".", color="tab:blue", markersize=3, label=f"no {label}")
        ax.plot(x[happened], shown[happened], ".", color="tab:red", markersize=4, label=label)
        _band(ax, [("no value", "0.4", x[failed], classes[failed])] if failed.any() else [], float(finite.min()), float(finite.max()))
        ax.set_xlabel(xlabel)
        ax.grid(True, alpha=0.3)
    axes[0].set_ylabel(ylabel)
    axes[0].legend(handles=axes[0].get_legend_handles_labels()[0] + _class_legend(axes[0], classes, as_patch=False), fontsize="small")
    figure.suptitle(textwrap.fill(f"{study.name}: sampled inputs", 90), fontsize="medium")
    return figure


def _slug(name: str) -> str:
    return re.sub(r"[^A-Za-z0-9_.-]+", "_", name)


def write_study_figures(study: Study, rows: Mapping[int, Mapping[str, str]], directory: str | Path) -> list[Path]:
    """Write the study's figures (see the module docstring) into ``directory``; returns the paths.

    An output that no point has a value of (a misspelt field, or every point failed) is skipped.
    """
    directory = Path(directory)
    ordered = [rows[i] for i in sorted(rows)]
    outputs = [o for o in study.outputs if np.isfinite(point_values(ordered, o)[0]).any()]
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
        if len(study.keys) == 2 and study.shape[0] >= 2 and study.shape[1] >= 2:
            figure = Figure(figsize=(9.0, 6.5), layout="constrained")
            plot_contour(study, ordered, output, figure.add_subplot())
            paths.append(save_figure(figure, directory / f"contour_{_slug(output)}.png"))
        if len(study.keys) <= 2:
            figure = Figure(figsize=(9.0, 5.5), layout="constrained")
            plot_sweep(study, ordered, output, figure.add_subplot())
            paths.append(save_figure(figure, directory / f"sweep_{_slug(output)}.png"))
    return paths
