"""Figures of a launch, after the paper's Figs. 2-4, and of an optimised plan (SI inside, labels for people).

Quantities with different units never share an axis: a figure with several
is stacked panels sharing the time (or distance) axis. Colour is the
quantity, line style the method (``comparisons`` are drawn dashed and dotted
over the main curve, and named in the legend once). Legends sit beside the
panels, where there is no data. An axis is scaled to the flight, not to a
transient: a release climb angle near 90° (no ground speed yet) gets an inset,
a one-sample spike at a ground contact a note at the axis edge.

Each ``plot_*`` draws on a given Figure (or a new one) and returns its Axes;
:func:`plot_clearance` and :func:`plot_forces` draw on one Axes. No global pyplot
state is used, so the functions are safe in scripts, tests and notebooks.
:func:`write_figures` and :func:`write_plan_figures` write PNGs atomically with
:func:`save_figure`.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path
from typing import Sequence

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.lines import Line2D

from . import analysis
from .constants import ZERO_CELSIUS
from .trajectory import Trajectory

__all__ = [
    "plot_speeds",
    "plot_trajectory",
    "plot_forces",
    "plot_clearance",
    "plot_thermal",
    "no_drag_curves",
    "write_figures",
    "write_plan_figures",
    "FIGURE_NAMES",
    "PLAN_FIGURE_NAMES",
    "plot_burn_plan",
    "save_figure",
]

FIGURE_NAMES = ("fig2_speeds.png", "fig3_trajectory.png", "fig4_forces.png")
PLAN_FIGURE_NAMES = ("plan_trajectory.png", "plan_thermal.png")
BURN_PLAN_FIGURE = "plan_burns.png"
_COMPARISON_STYLES = ("--", "-.", ":")  #: the no-drag curve is dotted black
_NO_DRAG = dict(color="black", linestyle=(0, (1, 3)), linewidth=1.2)
_LEGEND = dict(loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0, fontsize="small")
_TRANSIENT = 0.25  #: an excursion beyond the flight's range by more than this share of it is a transient


def _figure(figure: Figure | None, size=(10.0, 7.5)) -> Figure:
    return figure if figure is not None else Figure(figsize=size, layout="constrained")


def _panels(figure: Figure | None, count: int, heights=None, size=(10.0, 7.5)) -> list[Axes]:
    axes = _figure(figure, size).subplots(count, 1, sharex=True, squeeze=False, height_ratios=heights)[:, 0]
    for ax in axes:
        ax.grid(True, alpha=0.3)
    return list(axes)


def _label(trajectory: Trajectory) -> str:
    names = {"cvodes": "cvodes", "rk4": "RK4", "rk2": "RK2", "euler": "Euler"}
    name = names[trajectory.method.value]
    return name if name == "cvodes" else f"{name} {trajectory.step:g} s"


def _methods(trajectory: Trajectory, comparisons: Sequence[Trajectory], no_drag: str = "") -> list[Line2D]:
    """Legend entries naming the line style of each method (when there is more than one) and of the no-drag curve."""
    handles = []
    if comparisons:
        handles.append(Line2D([], [], color="0.3", label=f"solid: {_label(trajectory)}"))
        handles += [Line2D([], [], color="0.3", linestyle=style, label=f"{_name(style)}: {_label(other)}")
                    for style, other in zip(_COMPARISON_STYLES, comparisons)]
    if no_drag:
        handles.append(Line2D([], [], **_NO_DRAG, label=no_drag))
    return handles


def _name(style: str) -> str:
    return {"--": "dashed", ":": "dotted", "-.": "dash-dot"}[style]


def _legend(ax: Axes, extra: Sequence[Line2D] = ()) -> None:
    handles = ax.get_legend_handles_labels()[0] + list(extra)
    if handles:
        ax.legend(handles=handles, **_LEGEND)


def _overlay(ax: Axes, trajectory: Trajectory, comparisons: Sequence[Trajectory], get, color: str, label: str, x=None) -> None:
    """The main curve (labelled) and each comparison's in its line style."""
    ax.plot(trajectory.t if x is None else x(trajectory), get(trajectory), color=color, label=label)
    for style, other in zip(_COMPARISON_STYLES, comparisons):
        ax.plot(other.t if x is None else x(other), get(other), color=color, linestyle=style)


def _limits(values: np.ndarray, flight: np.ndarray) -> tuple[float, float] | None:
    """Y limits over the ``flight`` samples, or None when the others stay within them (no transient)."""
    kept = values[flight & np.isfinite(values)]
    if kept.size == 0 or flight.all():
        return None
    low, high = float(kept.min()), float(kept.max())
    span = max(high - low, 1e-9)
    rest = values[~flight & np.isfinite(values)]
    if rest.size == 0 or (rest.min() >= low - _TRANSIENT * span and rest.max() <= high + _TRANSIENT * span):
        return None
    return low - 0.08 * span, high + 0.08 * span


def _away_from_contacts(trajectory: Trajectory, t: np.ndarray, half_width: float = 0.5) -> np.ndarray:
    keep = np.ones(t.shape, bool)
    for contact in trajectory.ground_contacts:
        keep &= np.abs(t - contact.time) > half_width
    return keep


def _scale_to_flight(ax: Axes, trajectory: Trajectory, values: np.ndarray, unit: str) -> None:
    """Clip a one-sample spike at a ground contact off the axis and say so at the axis edge."""
    limits = _limits(values, _away_from_contacts(trajectory, trajectory.t))
    if limits is None:
        return
    ax.set_ylim(*limits)
    k = int(np.nanargmax(np.abs(values - 0.5 * sum(limits))))
    edge = 0.97 if values[k] > limits[1] else 0.03
    ax.annotate(f"off scale: {values[k]:.3g} {unit} at {trajectory.t[k]:.1f} s (ground contact)", (trajectory.t[k], edge),
                xycoords=ax.get_xaxis_transform(), xytext=(-6, 0), textcoords="offset points", ha="right",
                va="top" if edge > 0.5 else "bottom", fontsize="x-small", color="0.3",
                arrowprops=dict(arrowstyle="-", color="0.5", linewidth=0.6))


def no_drag_curves(trajectory: Trajectory) -> dict[str, np.ndarray]:
    """Paper Eqs. (7), (9), (10) on the trajectory's times: x, vz, z without vertical drag."""
    cf, s = trajectory.closed_form, trajectory.scenario
    t = trajectory.t
    w, slip0 = float(trajectory.output("wind_speed")[0]), float(trajectory.u[0])
    lift_to_drag = s.balloon.lift_coefficient / s.balloon.drag_coefficient_lateral if s.balloon.drag_coefficient_lateral > 0 else 0.0
    return {
        "t": t,
        "x": analysis.downwind_distance(t, w, slip0, cf["Kx"], s.launch.distance),
        "vz": analysis.no_drag_vertical_speed(t, s.launch.vertical_speed, cf["static_acceleration"], lift_to_drag, w, cf["Kx"]),
        "z": analysis.no_drag_height(t, s.launch.height, s.launch.vertical_speed, cf["static_acceleration"], lift_to_drag, w, cf["Kx"]),
    }


def plot_speeds(trajectory: Trajectory, figure: Figure | None = None, comparisons: Sequence[Trajectory] = (),
                no_drag: bool = False) -> list[Axes]:
    """Fig. 2 in three panels over time: horizontal speeds, vertical speed, vertical acceleration."""
    horizontal, vertical, acceleration = _panels(figure, 3, heights=(1.3, 1.0, 1.0))
    _overlay(horizontal, trajectory, comparisons, lambda tr: tr.output("wind_speed"), "tab:gray", "wind w")
    _overlay(horizontal, trajectory, comparisons, lambda tr: tr.output("ground_speed"), "tab:blue", "ground speed $v_x$")
    _overlay(horizontal, trajectory, comparisons, lambda tr: tr.u, "tab:cyan", "slip speed u = w − $v_x$")
    horizontal.set_ylabel("horizontal speed [m/s]")
    _overlay(vertical, trajectory, comparisons, lambda tr: tr.vz, "tab:red", "vertical speed $v_z$")
    no_drag_label = ""
    if no_drag:
        curves = no_drag_curves(trajectory)
        vertical.plot(curves["t"], curves["vz"], **_NO_DRAG)
        no_drag_label = "no vertical drag (Eq. 9)"
    vertical.axhline(0.0, color="black", linewidth=0.6)
    vertical.set_ylabel("vertical speed [m/s]")
    _overlay(acceleration, trajectory, comparisons, lambda tr: tr.output("accel_z"), "tab:orange", "vertical acceleration $dv_z/dt$")
    acceleration.axhline(0.0, color="black", linewidth=0.6)
    acceleration.set_ylabel("acceleration [m/s²]")
    acceleration.set_xlabel("time since release [s]")
    _scale_to_flight(acceleration, trajectory, trajectory.output("accel_z"), "m/s²")
    _legend(horizontal, _methods(trajectory, comparisons))
    _legend(vertical, _methods(trajectory, (), no_drag_label))
    _legend(acceleration)
    horizontal.set_title(f"{trajectory.scenario.name}: speeds")
    return [horizontal, vertical, acceleration]


def plot_trajectory(trajectory: Trajectory, figure: Figure | None = None, comparisons: Sequence[Trajectory] = (),
                    no_drag: bool = False) -> list[Axes]:
    """Fig. 3 in two panels over downwind distance: height, and climb angle (its release transient beside it, if any)."""
    degrees = lambda tr: np.degrees(tr.output("climb_angle"))[1:]
    x, angles = trajectory.x[1:], degrees(trajectory)
    start = x[0] + 0.05 * (x[-1] - x[0])
    limits = _limits(angles, x >= start)  # scaled to the flight past its first 5 % of distance
    if limits is None:
        height, angle = _panels(figure, 2, heights=(1.6, 1.0))
        side = release = None
    else:
        axes = _figure(figure).subplot_mosaic([["height", "side"], ["angle", "release"]], width_ratios=(3.0, 1.0),
                                              height_ratios=(1.6, 1.0))
        height, angle, side, release = (axes[k] for k in ("height", "angle", "side", "release"))
        angle.sharex(height)
        height.tick_params(labelbottom=False)
        side.axis("off")
        for ax in (height, angle, release):
            ax.grid(True, alpha=0.3)
    _overlay(height, trajectory, comparisons, lambda tr: tr.z, "tab:green", "height of the basket", x=lambda tr: tr.x)
    no_drag_label = ""
    if no_drag:
        curves = no_drag_curves(trajectory)
        height.plot(curves["x"], curves["z"], **_NO_DRAG)
        no_drag_label = "no vertical drag (Eq. 10)"
    for number, contact in enumerate(trajectory.ground_contacts):
        height.plot([contact.distance], [0.0], marker="v", color="black", linestyle="none",
                    label=None if number else f"ground contact ({contact.time:.1f} s, {contact.distance:.0f} m)")
    height.axhline(0.0, color="black", linewidth=0.8)
    height.set_ylim(bottom=min(0.0, float(np.min(trajectory.z))))
    height.set_ylabel("height above ground [m]")
    _overlay(angle, trajectory, comparisons, degrees, "tab:purple", "climb angle", x=lambda tr: tr.x[1:])
    angle.axhline(0.0, color="black", linewidth=0.6)
    angle.set_ylabel("climb angle [°]")
    angle.set_xlabel("downwind distance [m]")
    handles = height.get_legend_handles_labels()[0] + _methods(trajectory, comparisons, no_drag_label)
    if side is None:
        height.legend(handles=handles, **_LEGEND)
    else:
        side.legend(handles=handles, loc="upper left", fontsize="small", borderaxespad=0.0)
        angle.set_ylim(*limits)
        early = x <= start
        release.plot(x[early], angles[early], color="tab:purple")
        release.axhline(0.0, color="black", linewidth=0.6)
        release.set_title(f"just after release: {angles[0]:.0f}°\n(no ground speed yet)", fontsize="small")
        release.set_xlabel("downwind distance [m]")
    height.set_title(f"{trajectory.scenario.name}: trajectory")
    return [height, angle] + ([release] if release is not None else [])


def plot_forces(trajectory: Trajectory, ax: Axes | None = None, comparisons: Sequence[Trajectory] = ()) -> Axes:
    """Fig. 4: aerodynamic lift, total excess lift and the drags over time (one unit, one axis)."""
    if ax is None:
        ax = _panels(None, 1, size=(10.0, 5.5))[0]
    else:
        ax.grid(True, alpha=0.3)
    series = (("aero_lift", "tab:blue", "aerodynamic lift"), ("excess_lift", "tab:green", "total excess lift (static + aero − weight)"),
              ("drag_lateral", "tab:orange", "lateral drag (+ downwind)"), ("drag_vertical", "tab:red", "vertical drag (+ up)"))
    for name, color, label in series:
        _overlay(ax, trajectory, comparisons, lambda tr, name=name: tr.output(name), color, label)
    ax.axhline(0.0, color="black", linewidth=0.6)
    ax.set_xlabel("time since release [s]")
    ax.set_ylabel("force [N]")
    _legend(ax, _methods(trajectory, comparisons))
    ax.set_title(f"{trajectory.scenario.name}: forces")
    return ax


def save_figure(figure: Figure, path: str | Path, dpi: int = 120) -> Path:
    """Save ``figure`` at ``path`` atomically (temporary file + rename); the format is the suffix's (.png, .pdf)."""
    path = Path(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.stem}-", suffix=path.suffix or ".png", dir=path.parent)
    os.close(fd)
    try:
        figure.savefig(tmp, dpi=dpi)
        os.chmod(tmp, 0o644)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


def write_figures(trajectory: Trajectory, directory: str | Path, comparisons: Sequence[Trajectory] = (), no_drag: bool = False,
                  names: Sequence[str] = FIGURE_NAMES) -> list[Path]:
    """Write Figs. 2-4 (speeds, trajectory, forces) as PNG into ``directory`` under ``names``; returns the paths."""
    directory = Path(directory)
    painters = (
        lambda: plot_speeds(trajectory, None, comparisons, no_drag)[0].get_figure(),
        lambda: plot_trajectory(trajectory, None, comparisons, no_drag)[0].get_figure(),
        lambda: plot_forces(trajectory, None, comparisons).get_figure(),
    )
    return [save_figure(paint(), directory / name) for name, paint in zip(names, painters)]


def plot_clearance(trajectory: Trajectory, obstacles=(), margin: float = 0.0, ax: Axes | None = None, title: str | None = "",
                   flight_label: str = "height (verified re-simulation)", fan: Sequence[Trajectory] = (),
                   fan_label: str = "every scenario of the robust task ({count}), the same plan") -> Axes:
    """Height over downwind distance with the obstacles drawn to scale and the required heights in red.

    ``title``: "" for the default, None for none. ``fan``: a robust task's scenarios
    (:attr:`launchopt.ocp.robust.RobustReport.trajectories`), each flight drawn thin and grey beneath,
    named in the legend by ``fan_label`` (``{count}``: how many).
    """
    ax = ax if ax is not None else Figure(figsize=(10.0, 5.5), layout="constrained").add_subplot()
    for k, flight in enumerate(fan):  # the scenario fan: every scenario of the robust task flies the one plan
        ax.plot(flight.x, flight.z, color="0.55", linewidth=0.9, alpha=0.8,
                label=fan_label.format(count=len(fan)) if k == 0 else None)
    ax.plot(trajectory.x, trajectory.z, color="tab:green", label=flight_label)
    for obstacle in obstacles:  # each type draws itself and its required height
        obstacle.draw(ax, margin)
    ax.axhline(0.0, color="black", linewidth=0.8)
    flights = [trajectory, *fan]
    top = max([float(np.max(f.z)) for f in flights] + [o.height + margin for o in obstacles])
    ax.set_ylim(min([0.0] + [float(np.min(f.z)) for f in flights]) - 0.5, 1.15 * top + 0.5)
    ax.set_xlabel("downwind distance [m]")
    ax.set_ylabel("height above ground [m]")
    ax.legend(handles=ax.get_legend_handles_labels()[0] + _obstacle_legend(ax, 1 + len(fan), margin), loc="upper center",
              bbox_to_anchor=(0.5, -0.14), ncols=2, fontsize="small", frameon=False)
    if title is not None:
        ax.set_title(title or f"{trajectory.scenario.name}: clearance")
    ax.grid(True, alpha=0.3)
    return ax


def _obstacle_legend(ax: Axes, drawn_from: int, margin: float) -> list:
    """Legend entries drawn as the obstacles drew themselves (artists after index ``drawn_from``): a line's
    required height is a red bar on it, a wide obstacle's a dashed red line over it."""
    from matplotlib.patches import Patch

    lines, areas = ax.get_lines()[drawn_from:], ax.patches + ax.collections  # a block's Rectangle, a terrain's fill
    handles = []
    if areas:
        handles.append(Patch(color="tab:brown", alpha=0.5, label="obstacle (to scale)"))
    if any(line.get_color() == "tab:brown" for line in lines):
        handles.append(Line2D([], [], color="tab:brown", linewidth=3, label="line obstacle (to scale)"))
    red = [line for line in lines if line.get_color() == "tab:red"]
    if any(len(line.get_xdata()) > 1 and line.get_linestyle() == "--" for line in red):
        handles.append(Line2D([], [], color="tab:red", linestyle="--", label=f"required height over it (margin {margin:g} m)"))
    if any(line.get_marker() == "_" for line in red):
        handles.append(Line2D([], [], color="tab:red", marker="_", markersize=14, markeredgewidth=2, linestyle="none",
                              label=f"required height at the line (margin {margin:g} m)"))
    return handles


def _celsius(kelvin):
    return np.asarray(kelvin, dtype=float) - ZERO_CELSIUS


def _never_exceed(ax: Axes, never_exceed: float | None) -> None:
    if never_exceed is not None:
        ax.axhline(_celsius(never_exceed), color="black", linestyle="--", linewidth=1.0,
                   label=f"never exceed {_celsius(never_exceed):.0f} °C")


def plot_thermal(trajectory: Trajectory, never_exceed: float | None = None, figure: Figure | None = None) -> list[Axes]:
    """Envelope temperature over time, and (with burners) the burner fraction in a panel below."""
    burners = trajectory.scenario.burners.count > 0
    axes = _panels(figure, 2 if burners else 1, heights=(1.4, 1.0) if burners else None, size=(10.0, 6.5 if burners else 5.0))
    temperature = axes[0]
    frozen = trajectory.scenario.thermal.model.value == "frozen"
    label = "envelope temperature" + (", frozen (constant from release)" if frozen and not burners else "")
    temperature.plot(trajectory.t, _celsius(trajectory.Tg), color="tab:red", linewidth=2.0, label=label)
    _never_exceed(temperature, never_exceed)
    temperature.set_ylabel("envelope temperature [°C]")
    if burners:
        count, power = trajectory.scenario.burners.count, trajectory.scenario.burners.power
        axes[1].step(trajectory.t, trajectory.burner_fraction, where="post", color="tab:orange",
                     label=f"burner fraction of {count} × {power / 1e6:g} MW")
        axes[1].set_ylim(-0.05, 1.1)
        axes[1].set_ylabel("burner fraction [-]")
    axes[-1].set_xlabel("time since release [s]")
    if burners:
        for ax in axes:
            _legend(ax)
    else:  # one panel: the legend below it, the panel keeps the width
        temperature.legend(loc="upper center", bbox_to_anchor=(0.5, -0.14), ncols=2, fontsize="small", frameon=False)
    temperature.set_title(f"{trajectory.scenario.name}: envelope" + (" and burners" if burners else ""))
    return axes


def plot_burn_plan(continuous: Trajectory, plan: Trajectory | None, burns=(), never_exceed: float | None = None,
                   figure: Figure | None = None) -> list[Axes]:
    """The continuous optimum q(t) beside the pilot's whole-burner plan (top), and both envelopes (below)."""
    fraction, temperature = _panels(figure, 2, heights=(1.0, 1.2), size=(10.0, 7.0))
    fraction.step(continuous.t, continuous.burner_fraction, where="post", color="tab:orange", label="optimal burner fraction q(t)")
    if plan is not None:
        fraction.step(plan.t, plan.burner_fraction, where="post", color="tab:blue", linestyle="--", label="pilot plan (whole burners)")
    for burn in burns:  # above every line (fractions are at most 1)
        fraction.annotate(f"{burn.burners} burner{'s' if burn.burners > 1 else ''}\n{burn.start:g}–{burn.end:g} s",
                          (0.5 * (burn.start + burn.end), 1.04), ha="center", va="bottom", fontsize="small", color="tab:blue")
    fraction.set_ylim(-0.05, 1.4)
    fraction.set_yticks([0.0, 0.25, 0.5, 0.75, 1.0])
    fraction.set_ylabel("burner fraction [-]")
    temperature.plot(continuous.t, _celsius(continuous.Tg), color="tab:red", label="envelope, optimum")
    if plan is not None:
        temperature.plot(plan.t, _celsius(plan.Tg), color="tab:red", linestyle="--", label="envelope, pilot plan")
    _never_exceed(temperature, never_exceed)
    temperature.set_ylabel("envelope temperature [°C]")
    temperature.set_xlabel("time since release [s]")
    _legend(fraction)
    _legend(temperature)
    fraction.set_title(f"{continuous.scenario.name}: burn plan")
    return [fraction, temperature]


def write_plan_figures(trajectory: Trajectory, directory: str | Path, obstacles=(), margin: float = 0.0, never_exceed: float | None = None,
                       plan: Trajectory | None = None, burns=(), fan: Sequence[Trajectory] = ()) -> list[Path]:
    """Write the optimisation figures (clearance to scale, with a robust task's scenario ``fan``; envelope and burner; burn plan) as PNG."""
    directory = Path(directory)
    paths = []
    if burns or plan is not None:
        figure = plot_burn_plan(trajectory, plan, burns, never_exceed)[0].get_figure()
        paths.append(save_figure(figure, directory / BURN_PLAN_FIGURE))
    clearance = plot_clearance(trajectory, obstacles, margin, fan=fan).get_figure()
    paths.append(save_figure(clearance, directory / PLAN_FIGURE_NAMES[0]))
    paths.append(save_figure(plot_thermal(trajectory, never_exceed)[0].get_figure(), directory / PLAN_FIGURE_NAMES[1]))
    return paths
