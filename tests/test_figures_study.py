"""Study figures (launchopt/studies/figures.py): a failed point is never drawn as a value.

Every failed row below carries a fake answer (999 K, as a ``not_reached`` row carries its
ground-only answer); the figures' artists — line data, the cell mesh, the numbers written
in cells, the histogram bars — must hold none of them, and the failed points must appear
as their classes (hatched cells, markers in the band under the data) with counts.
"""

from __future__ import annotations

import numpy as np
import pytest
from matplotlib.collections import PatchCollection, QuadMesh
from matplotlib.figure import Figure

from launchopt.labels import from_kelvin
from launchopt.scenario import read_yaml
from launchopt.studies import study_from_dict
from launchopt.studies.figures import (plot_contour, plot_histogram, plot_inputs, plot_sweep, point_values, temperature_unit,
                                       write_study_figures)

from conftest import ROOT

FAKE = 999.0  # K: what a failed row holds in its answer column (725.85 degC)
OUTPUT = "min_launch_temperature_K"
SPEEDS, MASSES = (0.0, 2.0, 4.0, 6.0), (700.0, 800.0, 900.0)
# status of each point (wind slowest): not reached in calm, infeasible at 900 kg, and one of each other failure
STATUSES = {(0, 0): "not_reached", (0, 1): "not_reached", (0, 2): "infeasible", (1, 2): "infeasible", (2, 2): "infeasible",
            (3, 2): "infeasible", (2, 1): "solver_error", (3, 0): "verification_failed", (1, 0): "invalid_scenario"}


def _grid_study():
    data = read_yaml(ROOT / "problems" / "study_launch_envelope.yaml")
    data["study"]["grid"] = {"wind.speed": [f"{v:g} kn" for v in SPEEDS], "balloon.inert_mass": [f"{m:g} kg" for m in MASSES]}
    return study_from_dict(data)


def _row(index, inputs, status, value):
    success = status == "success"
    return {"index": str(index), **{k: repr(v) for k, v in inputs.items()}, "success": str(success), "status": status,
            "message": status, OUTPUT: repr(value)}


def _grid_rows(study):
    rows = {}
    for index, point in enumerate(study.points):
        i, j = divmod(index, len(MASSES))
        status = STATUSES.get((i, j), "success")
        value = 370.0 + 10.0 * j - 0.5 * i if status == "success" else FAKE
        rows[index] = _row(index, point, status, value)
    return rows


def _valid_shown(study, rows):
    values = np.array([float(r[OUTPUT]) for r in rows if r["status"] == "success"])
    return from_kelvin(values, temperature_unit(study))


def _line_points(ax):
    points = []
    for line in ax.get_lines():
        x, y = np.asarray(line.get_xdata(), float), np.asarray(line.get_ydata(), float)
        points += [(a, b) for a, b in zip(x, y) if np.isfinite(b)]
    return points


def test_point_values_mask_every_failure_even_with_a_number():
    study = _grid_study()
    rows = [r for _, r in sorted(_grid_rows(study).items())]
    values, classes = point_values(rows, OUTPUT)
    failed = np.array([r["status"] != "success" for r in rows])
    assert np.all(np.isnan(values[failed])) and np.all(np.isfinite(values[~failed]))
    assert set(classes[failed]) == {"not_reached", "infeasible", "solver_failure", "verification_failed", "invalid_scenario"}


def test_sweep_lines_hold_no_failed_point_and_failures_sit_in_the_band():
    study = _grid_study()
    rows = [r for _, r in sorted(_grid_rows(study).items())]
    ax = plot_sweep(study, rows, OUTPUT)
    valid = _valid_shown(study, rows)
    fake = from_kelvin(FAKE, temperature_unit(study))
    points = _line_points(ax)
    assert not any(np.isclose(y, fake) for _, y in points)
    on_data = [y for _, y in points if y >= valid.min() - 1e-9]
    assert all(np.isclose(valid, y).any() for y in on_data)  # every point drawn at a value is a successful point's
    in_band = [(x, y) for x, y in points if y < valid.min() - 1e-9]
    assert len(in_band) == len(STATUSES)  # each failed point once, under the data
    low, high = ax.get_ylim()
    assert low < min(y for _, y in in_band) and high > valid.max()  # nothing clipped
    numeric = [float(t.get_text()) for t in ax.get_yticklabels() if t.get_text().replace(".", "").lstrip("-").isdigit()]
    assert min(numeric) >= valid.min() - 0.1 * np.ptp(valid)  # no number on the axis beside the band
    legend = [t.get_text() for t in ax.get_legend().get_texts()]
    assert "infeasible (4 points)" in legend and "obstacle not reached (2 points)" in legend
    assert ax.get_xlabel() == "wind speed [kn]" and ax.get_ylabel() == "minimum launch temperature [°C]"
    assert ax.get_legend().get_title().get_text() == "inert mass"


def test_contour_cells_hold_no_failed_point_and_classes_are_hatched():
    study = _grid_study()
    rows = [r for _, r in sorted(_grid_rows(study).items())]
    ax = plot_contour(study, rows, OUTPUT)
    valid = _valid_shown(study, rows)
    mesh = next(c for c in ax.collections if isinstance(c, QuadMesh))
    shown = np.ma.masked_invalid(mesh.get_array()).compressed()
    assert len(shown) == len(valid) and np.allclose(np.sort(shown), np.sort(valid))
    written = sorted(float(t.get_text()) for t in ax.texts)
    assert len(written) == len(valid) and np.allclose(written, np.sort(valid), atol=0.06)
    hatched = [c for c in ax.collections if isinstance(c, PatchCollection)]
    assert sum(len(c.get_paths()) for c in hatched) == len(STATUSES)  # one cell per failed point: no holes
    assert all(c.get_hatch() for c in hatched)
    assert (ax.get_xlim(), ax.get_ylim()) == ((-1.0, 7.0), (650.0, 950.0))  # whole cells: nothing clipped
    colorbar = ax.get_figure().axes[-1]
    assert colorbar.get_ylabel() == "minimum launch temperature [°C]"
    legend = [t.get_text() for t in ax.get_legend().get_texts()]
    assert "solver failure (1 point)" in legend and "not verified (1 point)" in legend and "invalid point (1 point)" in legend


def test_monte_carlo_figures_hold_no_failed_point():
    data = read_yaml(ROOT / "problems" / "study_launch_envelope.yaml")
    data["study"] = {"task": "min_launch_temperature", "monte_carlo": {
        "samples": 40, "seed": 1, "distributions": {"wind.speed": {"uniform": ["2 kn", "12 kn"]}}}}
    study = study_from_dict(data)
    rows = [_row(i, p, "not_reached" if i % 4 == 0 else "success", FAKE if i % 4 == 0 else 370.0 + i * 0.1)
            for i, p in enumerate(study.points)]
    valid = _valid_shown(study, rows)
    ax = plot_histogram(study, rows, OUTPUT)
    bars = [p for p in ax.patches if p.get_height() > 0]
    assert sum(p.get_height() for p in bars) == len(valid)
    assert min(p.get_x() for p in bars) >= valid.min() - 1e-9 and max(p.get_x() + p.get_width() for p in bars) <= valid.max() + 1e-9
    assert "not shown: obstacle not reached (10 points)" in [t.get_text() for t in ax.get_legend().get_texts()]
    figure = plot_inputs(study, rows, OUTPUT)
    points = _line_points(figure.axes[0])
    assert not any(np.isclose(y, from_kelvin(FAKE, "degC")) for _, y in points)
    assert sum(y < valid.min() - 1e-9 for _, y in points) == 10


def test_written_figures_and_one_temperature_unit(tmp_path):
    study = _grid_study()
    paths = write_study_figures(study, _grid_rows(study), tmp_path)
    assert [p.name for p in paths] == [f"contour_{OUTPUT}.png", f"sweep_{OUTPUT}.png"]
    assert all(p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" for p in paths)
    assert temperature_unit(study) == "degC"  # the base's temperatures are in degC


@pytest.mark.parametrize("unit", ["degF", "K"])
def test_temperature_unit_follows_a_varied_temperature(unit):
    data = read_yaml(ROOT / "problems" / "study_wind_sweep.yaml")
    values = {"degF": ["220 degF", "230 degF"], "K": [380.0, 385.0]}[unit]
    data["study"]["grid"] = {"launch.envelope_temperature": values}
    study = study_from_dict(data)
    rows = [{"index": str(i), "launch.envelope_temperature": repr(p["launch.envelope_temperature"]), "success": "True",
             "status": "completed", "message": "", "max_envelope_temperature_K": repr(p["launch.envelope_temperature"])}
            for i, p in enumerate(study.points)]
    ax = plot_sweep(study, rows, "max_envelope_temperature_K", Figure().add_subplot())
    shown = {"degF": "°F", "K": "K"}[unit]
    assert temperature_unit(study) == unit
    assert ax.get_xlabel() == f"launch temperature [{shown}]" and ax.get_ylabel() == f"maximum envelope temperature [{shown}]"
    assert np.allclose(ax.get_lines()[0].get_xdata(), ax.get_lines()[0].get_ydata())
