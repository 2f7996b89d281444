"""Case and plan figures (launchopt/plots.py): no twin axes, no hidden curve, labels off the lines, axes scaled to the flight.

Checked on the artists (lines, texts, limits), not on pixels.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import launchopt
from launchopt.obstacles import Obstacle
from launchopt.params import Burn
from launchopt.plots import (plot_burn_plan, plot_clearance, plot_forces, plot_speeds, plot_thermal, plot_trajectory, save_figure,
                             write_figures)

from conftest import ROOT


@pytest.fixture(scope="module")
def case_u_flights():
    scenario = launchopt.load_scenario(ROOT / "problems" / "daidzic_case_u.yaml")
    return launchopt.simulate(scenario), launchopt.simulate(scenario, method="rk2"), launchopt.simulate(scenario, method="euler")


@pytest.fixture(scope="module")
def case_d():
    return launchopt.simulate(launchopt.load_scenario(ROOT / "problems" / "daidzic_case_d.yaml"))


def _no_twin_axes(figure):
    boxes = [tuple(np.round(ax.get_position().bounds, 6)) for ax in figure.axes]
    assert len(set(boxes)) == len(boxes), "two axes drawn over each other (a twin axis)"


def _legend_texts(ax):
    return [t.get_text() for t in ax.get_legend().get_texts()]


def test_speeds_are_stacked_panels_with_one_unit_each(case_u_flights):
    reference, rk2, euler = case_u_flights
    axes = plot_speeds(reference, comparisons=(rk2, euler), no_drag=True)
    _no_twin_axes(axes[0].get_figure())
    assert [ax.get_ylabel() for ax in axes] == ["horizontal speed [m/s]", "vertical speed [m/s]", "acceleration [m/s²]"]
    assert all(ax.get_shared_x_axes().joined(axes[0], ax) for ax in axes)
    assert "solid: cvodes" in _legend_texts(axes[0]) and "dashed: RK2 0.1 s" in _legend_texts(axes[0])
    assert "no vertical drag (Eq. 9)" in _legend_texts(axes[1])
    low, high = axes[2].get_ylim()  # the acceleration is not scaled x10 onto a speed axis
    assert low < 0.0 < high and high < 0.5


def test_trajectory_climb_angle_has_its_own_panel_and_zero(case_u_flights):
    reference, rk2, euler = case_u_flights
    height, angle = plot_trajectory(reference, comparisons=(rk2, euler), no_drag=True)
    _no_twin_axes(height.get_figure())
    assert height.get_ylabel() == "height above ground [m]" and angle.get_ylabel() == "climb angle [°]"
    zero = [line for line in angle.get_lines() if np.all(np.asarray(line.get_ydata()) == 0.0)]
    assert zero  # the 0° line is the climb panel's, not a height of 6 m
    assert "no vertical drag (Eq. 10)" in _legend_texts(height)


def test_case_d_axes_are_scaled_to_the_flight(case_d):
    height, angle, release = plot_trajectory(case_d)
    assert angle.get_ylim()[1] < 10.0  # not stretched by the ~75 deg just after release
    assert max(np.max(line.get_ydata()) for line in release.get_lines()) > 70.0  # which the side panel shows
    axes = plot_speeds(case_d)
    assert axes[2].get_ylim()[1] < 0.1  # the one-sample spike at the touchdown is off scale ...
    assert any("off scale" in t.get_text() and "ground contact" in t.get_text() for t in axes[2].texts)  # ... and said so


def test_forces_overlay_the_comparisons(case_u_flights):
    reference, rk2, euler = case_u_flights
    ax = plot_forces(reference, comparisons=(rk2, euler))
    assert len([line for line in ax.get_lines() if len(line.get_xdata()) > 2]) == 4 * 3
    assert {"solid: cvodes", "dashed: RK2 0.1 s", "dash-dot: Euler 0.1 s"} <= set(_legend_texts(ax))


def test_thermal_without_burners_shows_the_envelope_alone(case_u_flights):
    axes = plot_thermal(case_u_flights[0], never_exceed=393.15)
    assert len(axes) == 1  # no q = 0 line hiding the frozen envelope
    lines = {line.get_label(): np.asarray(line.get_ydata()) for line in axes[0].get_lines()}
    envelope = next(v for k, v in lines.items() if k.startswith("envelope temperature"))
    assert np.allclose(envelope, 108.0)
    assert "never exceed 120 °C" in lines


def _burning(case_u_flights):
    scenario = case_u_flights[0].scenario
    burners = dataclasses.replace(scenario.burners, count=2, schedule=(Burn(1.0, 3.0, 2),))
    thermal = dataclasses.replace(scenario.thermal, model=type(scenario.thermal.model)("open_envelope"))
    return launchopt.simulate(dataclasses.replace(scenario, burners=burners, thermal=thermal))


def test_thermal_with_burners_keeps_the_limit_off_the_burner_axis(case_u_flights):
    flight = _burning(case_u_flights)
    temperature, fraction = plot_thermal(flight, never_exceed=393.15)
    _no_twin_axes(temperature.get_figure())
    assert "never exceed 120 °C" in [line.get_label() for line in temperature.get_lines()]
    assert all("never" not in line.get_label() for line in fraction.get_lines())
    for ax in (temperature, fraction):  # legends beside the panels, over no data
        assert ax.get_legend().get_bbox_to_anchor().x0 >= ax.get_window_extent().x1


def test_burn_labels_sit_above_every_line(case_u_flights):
    flight = _burning(case_u_flights)
    fraction, temperature = plot_burn_plan(flight, flight, burns=(Burn(1.0, 3.0, 2),), never_exceed=393.15)
    top = max(np.nanmax(np.asarray(line.get_ydata(), float)) for line in fraction.get_lines())
    labels = [t for t in fraction.texts if "burner" in t.get_text()]
    assert labels and all(t.xy[1] > top and t.get_va() == "bottom" for t in labels)
    assert labels[0].get_text() == "2 burners\n1–3 s" and fraction.get_ylim()[1] > 1.3


def test_clearance_legend_draws_the_required_height_as_the_plot_does(case_u_flights):
    obstacles = (Obstacle("hedge", 40.0, 10.0, 3.0), Obstacle("powerline", 150.0, 0.0, 10.0))
    ax = plot_clearance(case_u_flights[0], obstacles, margin=2.0)
    drawn = {(line.get_marker(), line.get_linestyle() if len(line.get_xdata()) > 1 else "None")  # one point: no line
             for line in ax.get_lines() if line.get_color() == "tab:red"}
    shown = {(h.get_marker(), h.get_linestyle()) for h in ax.get_legend().legend_handles
             if hasattr(h, "get_marker") and "required" in h.get_label()}
    assert shown == drawn == {("_", "None"), ("None", "--")}


def test_save_figure_writes_png_and_pdf(tmp_path, case_u_flights):
    figure = plot_forces(case_u_flights[0]).get_figure()
    assert save_figure(figure, tmp_path / "f.png").read_bytes()[:4] == b"\x89PNG"
    assert save_figure(figure, tmp_path / "f.pdf").read_bytes()[:5] == b"%PDF-"
    paths = write_figures(case_u_flights[0], tmp_path, names=("a.png", "b.png", "c.png"))
    assert [p.name for p in paths] == ["a.png", "b.png", "c.png"] and sorted(p.name for p in tmp_path.glob(".*")) == []
