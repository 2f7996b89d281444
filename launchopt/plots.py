"""Figures of a launch, after the paper's Figs. 2-4 (SI inside, labels for people).

Each ``plot_*`` draws on a given Axes (or a new Figure) and returns the Axes;
no global pyplot state is used, so the functions are safe in scripts, tests
and notebooks. :func:`write_figures` writes the three PNGs atomically.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path
from typing import Sequence

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from . import analysis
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
_COMPARISON_STYLES = ("--", ":", "-.")


def _axes(ax: Axes | None) -> Axes:
    if ax is not None:
        return ax
    return Figure(figsize=(8.0, 5.0), layout="constrained").add_subplot()


def _label(trajectory: Trajectory) -> str:
    names = {"cvodes": "cvodes", "rk4": "RK4", "rk2": "RK2", "euler": "Euler"}
    name = names[trajectory.method.value]
    return name if name == "cvodes" else f"{name} {trajectory.step:g} s"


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


def plot_speeds(trajectory: Trajectory, ax: Axes | None = None, comparisons: Sequence[Trajectory] = (), no_drag: bool = False) -> Axes:
    """Fig. 2: wind, ground and slip speed (left); vertical speed and acceleration (right)."""
    ax = _axes(ax)
    t = trajectory.t
    ax.plot(t, trajectory.output("wind_speed"), color="tab:gray", label="wind w")
    ax.plot(t, trajectory.output("ground_speed"), color="tab:blue", label="ground speed $v_x$")
    ax.plot(t, trajectory.u, color="tab:cyan", label="slip speed u")
    ax.set_xlabel("time since release [s]")
    ax.set_ylabel("horizontal speed [m/s]")
    right = ax.twinx()
    right.plot(t, trajectory.vz, color="tab:red", label=f"$v_z$ ({_label(trajectory)})")
    right.plot(t, 10.0 * trajectory.output("accel_z"), color="tab:orange", label=r"$10\times dv_z/dt$ [m/s$^2$]")
    for style, other in zip(_COMPARISON_STYLES, comparisons):
        right.plot(other.t, other.vz, color="tab:red", linestyle=style, label=f"$v_z$ ({_label(other)})")
    if no_drag:
        curves = no_drag_curves(trajectory)
        right.plot(curves["t"], curves["vz"], color="black", linestyle=(0, (1, 3)), label="$v_z$ no drag (Eq. 9)")
    right.axhline(0.0, color="tab:red", linewidth=0.5, alpha=0.5)
    right.set_ylabel("vertical speed [m/s], acceleration x10 [m/s$^2$]")
    _merge_legends(ax, right)
    ax.set_title(f"{trajectory.scenario.name}: speeds")
    ax.grid(True, alpha=0.3)
    return ax


def plot_trajectory(trajectory: Trajectory, ax: Axes | None = None, comparisons: Sequence[Trajectory] = (), no_drag: bool = False) -> Axes:
    """Fig. 3: height over downwind distance (left) and climb angle (right)."""
    ax = _axes(ax)
    ax.plot(trajectory.x, trajectory.z, color="tab:green", label=f"height ({_label(trajectory)})")
    for style, other in zip(_COMPARISON_STYLES, comparisons):
        ax.plot(other.x, other.z, color="tab:green", linestyle=style, label=f"height ({_label(other)})")
    if no_drag:
        curves = no_drag_curves(trajectory)
        ax.plot(curves["x"], curves["z"], color="black", linestyle=(0, (1, 3)), label="height no drag (Eq. 10)")
    if trajectory.ground_contact is not None:
        contact = trajectory.ground_contact
        ax.plot([contact.distance], [0.0], marker="v", color="black", linestyle="none", label=f"ground contact {contact.time:.1f} s")
    ax.set_ylim(bottom=min(0.0, float(np.min(trajectory.z))))
    ax.set_xlabel("downwind distance [m]")
    ax.set_ylabel("height above ground [m]")
    right = ax.twinx()
    angle = np.degrees(trajectory.output("climb_angle"))
    right.plot(trajectory.x[1:], angle[1:], color="tab:purple", label="climb angle")
    right.axhline(0.0, color="tab:purple", linewidth=0.5, alpha=0.5)
    right.set_ylabel("climb angle [deg]")
    _merge_legends(ax, right)
    ax.set_title(f"{trajectory.scenario.name}: trajectory")
    ax.grid(True, alpha=0.3)
    return ax


def plot_forces(trajectory: Trajectory, ax: Axes | None = None) -> Axes:
    """Fig. 4: aerodynamic lift, total excess lift and the drags over time."""
    ax = _axes(ax)
    t = trajectory.t
    ax.plot(t, trajectory.output("aero_lift"), color="tab:blue", label="aerodynamic lift")
    ax.plot(t, trajectory.output("excess_lift"), color="tab:green", label="total excess lift (static + aero - weight)")
    ax.plot(t, trajectory.output("drag_lateral"), color="tab:orange", label="lateral drag (+ downwind)")
    ax.plot(t, trajectory.output("drag_vertical"), color="tab:red", label="vertical drag (+ up)")
    ax.axhline(0.0, color="black", linewidth=0.6)
    ax.set_xlabel("time since release [s]")
    ax.set_ylabel("force [N]")
    ax.legend(loc="upper right", fontsize="small")
    ax.set_title(f"{trajectory.scenario.name}: forces")
    ax.grid(True, alpha=0.3)
    return ax


def _merge_legends(left: Axes, right: Axes) -> None:
    handles, labels = left.get_legend_handles_labels()
    more_handles, more_labels = right.get_legend_handles_labels()
    left.legend(handles + more_handles, labels + more_labels, loc="best", fontsize="small")


def save_figure(figure: Figure, path: str | Path, dpi: int = 120) -> Path:
    """Save ``figure`` as PNG at ``path`` atomically (temporary file + rename)."""
    path = Path(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.stem}-", suffix=".png", dir=path.parent)
    os.close(fd)
    try:
        figure.savefig(tmp, dpi=dpi)
        os.chmod(tmp, 0o644)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


def write_figures(trajectory: Trajectory, directory: str | Path, comparisons: Sequence[Trajectory] = (), no_drag: bool = False) -> list[Path]:
    """Write Figs. 2-4 as PNG into ``directory``; returns the paths."""
    directory = Path(directory)
    painters = (
        lambda ax: plot_speeds(trajectory, ax, comparisons, no_drag),
        lambda ax: plot_trajectory(trajectory, ax, comparisons, no_drag),
        lambda ax: plot_forces(trajectory, ax),
    )
    paths = []
    for name, paint in zip(FIGURE_NAMES, painters):
        figure = Figure(figsize=(9.0, 5.5), layout="constrained")
        paint(figure.add_subplot())
        path = directory / name
        save_figure(figure, path)
        paths.append(path)
    return paths


def plot_clearance(trajectory: Trajectory, obstacles=(), margin: float = 0.0, ax: Axes | None = None, title: str = "") -> Axes:
    """Height over downwind distance with the obstacles drawn to scale (margin dashed)."""
    from matplotlib.patches import Rectangle

    ax = _axes(ax)
    ax.plot(trajectory.x, trajectory.z, color="tab:green", label="height (verified re-simulation)")
    for obstacle in obstacles:
        if obstacle.width > 0.0:
            ax.add_patch(Rectangle((obstacle.distance, 0.0), obstacle.width, obstacle.height, color="tab:brown", alpha=0.5))
        else:
            ax.plot([obstacle.distance] * 2, [0.0, obstacle.height], color="tab:brown", linewidth=3)
        if obstacle.width > 0.0:
            ax.plot([obstacle.distance, obstacle.distance + obstacle.width], [obstacle.height + margin] * 2, color="tab:red", linestyle="--")
        else:  # a line: mark the required height on it
            ax.plot([obstacle.distance], [obstacle.height + margin], color="tab:red", marker="_", markersize=24, markeredgewidth=2)
        ax.annotate(obstacle.name, (obstacle.distance, obstacle.height), textcoords="offset points", xytext=(3, 3), fontsize="small")
    ax.axhline(0.0, color="black", linewidth=0.8)
    top = max([float(np.max(trajectory.z))] + [o.height + margin for o in obstacles])
    ax.set_ylim(min(0.0, float(np.min(trajectory.z))) - 0.5, 1.15 * top + 0.5)
    ax.set_xlabel("downwind distance [m]")
    ax.set_ylabel("height above ground [m]")
    ax.plot([], [], color="tab:red", linestyle="--", label=f"required height (margin {margin:g} m)")
    ax.legend(loc="best", fontsize="small")
    ax.set_title(title or f"{trajectory.scenario.name}: clearance")
    ax.grid(True, alpha=0.3)
    return ax


def plot_thermal(trajectory: Trajectory, never_exceed: float | None = None, ax: Axes | None = None) -> Axes:
    """Envelope temperature (left, degC) and burner fraction (right) over time."""
    ax = _axes(ax)
    ax.plot(trajectory.t, trajectory.Tg - 273.15, color="tab:red", label="envelope temperature")
    if never_exceed is not None:
        ax.axhline(never_exceed - 273.15, color="tab:red", linestyle="--", label="never-exceed")
    ax.set_xlabel("time since release [s]")
    ax.set_ylabel("envelope temperature [degC]")
    right = ax.twinx()
    right.step(trajectory.t, trajectory.burner_fraction, where="post", color="tab:orange", label="burner fraction")
    right.set_ylim(-0.05, 1.05)
    right.set_ylabel("burner fraction of installed power [-]")
    _merge_legends(ax, right)
    ax.set_title(f"{trajectory.scenario.name}: envelope and burner")
    ax.grid(True, alpha=0.3)
    return ax


def plot_burn_plan(continuous: Trajectory, plan: Trajectory | None, burns=(), ax: Axes | None = None) -> Axes:
    """The continuous optimum q(t) beside the pilot's whole-burner plan, with both envelopes."""
    ax = _axes(ax)
    ax.step(continuous.t, continuous.burner_fraction, where="post", color="tab:orange", label="optimal burner fraction q(t)")
    if plan is not None:
        ax.step(plan.t, plan.burner_fraction, where="post", color="tab:blue", linestyle="--", label="pilot plan")
    for burn in burns:
        ax.annotate(f"{burn.burners} burner{'s' if burn.burners > 1 else ''}\n{burn.start:g}-{burn.end:g} s", (burn.start, 1.0),
                    textcoords="offset points", xytext=(2, -28), fontsize="small")
    ax.set_ylim(-0.05, 1.1)
    ax.set_xlabel("time since release [s]")
    ax.set_ylabel("burner fraction of installed power [-]")
    right = ax.twinx()
    right.plot(continuous.t, continuous.Tg - 273.15, color="tab:red", label="envelope, optimum")
    if plan is not None:
        right.plot(plan.t, plan.Tg - 273.15, color="tab:red", linestyle="--", label="envelope, pilot plan")
    right.set_ylabel("envelope temperature [degC]")
    _merge_legends(ax, right)
    ax.set_title(f"{continuous.scenario.name}: burn plan")
    ax.grid(True, alpha=0.3)
    return ax


def write_plan_figures(trajectory: Trajectory, directory: str | Path, obstacles=(), margin: float = 0.0, never_exceed: float | None = None,
                       plan: Trajectory | None = None, burns=()) -> list[Path]:
    """Write the optimisation figures (clearance to scale; envelope and burner; burn plan) as PNG."""
    directory = Path(directory)
    paths = []
    if burns or plan is not None:
        figure = Figure(figsize=(9.0, 5.5), layout="constrained")
        plot_burn_plan(trajectory, plan, burns, figure.add_subplot())
        save_figure(figure, directory / BURN_PLAN_FIGURE)
        paths.append(directory / BURN_PLAN_FIGURE)
    for name, paint in zip(
        PLAN_FIGURE_NAMES,
        (lambda ax: plot_clearance(trajectory, obstacles, margin, ax), lambda ax: plot_thermal(trajectory, never_exceed, ax)),
    ):
        figure = Figure(figsize=(9.0, 5.5), layout="constrained")
        paint(figure.add_subplot())
        save_figure(figure, directory / name)
        paths.append(directory / name)
    return paths
