"""Reproduce the seed paper's cases U (Figs. 2-4) and D (Figs. 5-7) beside the paper's numbers.

    python scripts/reproduce_paper.py [--out out/paper] [--force]

Writes OUT/case_u/fig2_speeds.png, fig3_trajectory.png, fig4_forces.png (cvodes at
tight tolerance, the accuracy reference, with the paper's RK2 0.1 s and Euler 0.1 s
overlaid on every figure, and the no-drag closed forms, Eqs. 9-10, on the vertical
speed and the height), OUT/case_d/fig5_speeds.png, fig6_trajectory.png,
fig7_forces.png (cvodes with RK2 0.1 s overlaid; no closed form: the envelope is
distorted), and comparison.json in each. OUT follows the CLI's rule: it must be new
or empty, or --force replaces it if launchopt wrote it (exit 2 otherwise, before any
work); it is assembled in a temporary folder and renamed into place.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

import launchopt
from launchopt.constants import ZERO_CELSIUS
from launchopt.output import OutputExistsError, check_output_directory, output_directory, write_summary
from launchopt.plots import write_figures

ROOT = Path(__file__).resolve().parents[1]
CASE_U_FIGURES = ("fig2_speeds.png", "fig3_trajectory.png", "fig4_forces.png")
CASE_D_FIGURES = ("fig5_speeds.png", "fig6_trajectory.png", "fig7_forces.png")  #: the paper's Figs. 5-7

# (summary key, paper's printed value, unit, how to show ours)
CASE_U_ROWS = (
    ("half_time_s", 7.47, "s"),
    ("half_time_distance_m", 13.0, "m"),
    ("static_lift_N", 7668.0, "N"),
    ("inert_weight_N", 7845.0, "N"),
    ("initial_aero_lift_N", 1150.0, "N"),
    ("min_safe_envelope_temperature_degC", 110.66, "degC"),
    ("slip_speed_60s_m_s", 0.63, "m/s"),
    ("aero_lift_below_200N_time_s", 10.0, "s"),
    ("excess_lift_zero_time_s", 12.0, "s"),
    ("max_height_m", 15.3, "m"),
    ("time_of_max_height_s", 37.0, "s"),
    ("distance_at_max_height_m", 133.0, "m"),
    ("initial_climb_angle_deg", 17.0, "deg"),
)


def case_u_figures(trajectory: launchopt.Trajectory) -> dict[str, float]:
    """The REFERENCE.md case-U figures from one trajectory."""
    s = trajectory.summary()
    t, lift = trajectory.t, trajectory.output("aero_lift")
    k = int(np.argmax(lift < 200.0))
    below_200 = t[k - 1] + (t[k] - t[k - 1]) * (lift[k - 1] - 200.0) / (lift[k - 1] - lift[k])
    return {
        **{key: s[key] for key, _, _ in CASE_U_ROWS if key in s},
        "min_safe_envelope_temperature_degC": s["min_safe_envelope_temperature_K"] - ZERO_CELSIUS,
        "slip_speed_60s_m_s": float(np.interp(60.0, t, trajectory.u)),
        "aero_lift_below_200N_time_s": float(below_200),
    }


CASE_D_ROWS = (
    ("half_time_s", 6.77, "s"),
    ("first_contact_distance_m", 192.0, "m"),
    ("excess_lift_positive_again_s", 25.0, "s"),
    ("aero_lift_10s_N", 175.0, "N"),
    ("lateral_drag_10s_N", 600.0, "N (paper: below)"),
    ("distance_60s_m", 300.0, "m"),
    ("height_60s_m", 4.0, "m (launch height)"),
)


def case_d_figures(trajectory: launchopt.Trajectory) -> dict[str, float]:
    """The REFERENCE.md case-D shape figures from one trajectory."""
    s = trajectory.summary()
    t, excess = trajectory.t, trajectory.output("excess_lift")
    up = np.nonzero((excess[:-1] < 0.0) & (excess[1:] >= 0.0))[0]
    return {
        "half_time_s": s["half_time_s"],
        "first_contact_distance_m": s["ground_contact"]["distance_m"] if s["ground_contact"] else float("nan"),
        "excess_lift_positive_again_s": float(t[up[0] + 1]) if up.size else float("nan"),
        "aero_lift_10s_N": float(np.interp(10.0, t, trajectory.output("aero_lift"))),
        "lateral_drag_10s_N": float(np.interp(10.0, t, trajectory.output("drag_lateral"))),
        "distance_60s_m": float(trajectory.x[-1]),
        "height_60s_m": float(trajectory.z[-1]),
    }


def print_rows(title: str, rows, ours: dict[str, float]) -> None:
    print(f"\n{title}\n{'figure':40s} {'paper':>10s} {'launchopt':>12s}")
    for key, paper, unit in rows:
        print(f"{key:40s} {paper:10.2f} {ours[key]:12.3f}  {unit}")


def reproduce_case_u(out: Path) -> list[Path]:
    """Case U into ``out``: Figs. 2-4 and comparison.json; prints the table."""
    out.mkdir()
    scenario = launchopt.load_scenario(ROOT / "problems" / "daidzic_case_u.yaml")
    reference = launchopt.simulate(scenario, method="cvodes", step=0.1)
    rk2 = launchopt.simulate(scenario, method="rk2", step=0.1)
    rk2_coarse = launchopt.simulate(scenario, method="rk2", step=0.2)
    rk4 = launchopt.simulate(scenario, method="rk4", step=0.1)
    euler = launchopt.simulate(scenario, method="euler", step=0.1)
    paths = write_figures(reference, out, comparisons=(rk2, euler), no_drag=True, names=CASE_U_FIGURES)
    ours = case_u_figures(reference)
    print_rows("Case U (cvodes; figures: cvodes, RK2 0.1 s dashed, Euler 0.1 s dash-dot, no drag dotted)", CASE_U_ROWS, ours)
    z_ref = np.interp(rk2_coarse.t, reference.t, reference.z)
    differences = {
        "rk2_0.1_max_abs_z_error_m": float(np.max(np.abs(rk2.z - reference.z))),
        "rk2_0.2_max_abs_z_error_m": float(np.max(np.abs(rk2_coarse.z - z_ref))),
        "rk4_0.1_max_abs_z_error_m": float(np.max(np.abs(rk4.z - reference.z))),
        "euler_0.1_max_abs_z_error_m": float(np.max(np.abs(euler.z - reference.z))),
    }
    for key, value in differences.items():
        print(f"{key:40s} {'':10s} {value:12.2e}  m (against cvodes)")
    write_summary({"case_u": ours, "paper": {k: v for k, v, _ in CASE_U_ROWS}, "methods": differences}, out / "comparison.json")
    return paths + [out / "comparison.json"]


def reproduce_case_d(out: Path) -> list[Path]:
    """Case D into ``out``: Figs. 5-7 and comparison.json; prints the table."""
    out.mkdir()
    scenario = launchopt.load_scenario(ROOT / "problems" / "daidzic_case_d.yaml")
    reference = launchopt.simulate(scenario, method="cvodes", step=0.1)
    rk2 = launchopt.simulate(scenario, method="rk2", step=0.1)
    paths = write_figures(reference, out, comparisons=(rk2,), names=CASE_D_FIGURES)
    ours = case_d_figures(reference)
    print_rows("Case D (cvodes; figures: cvodes, RK2 0.1 s dashed)", CASE_D_ROWS, ours)
    write_summary({"case_d": ours, "paper": {k: v for k, v, _ in CASE_D_ROWS}}, out / "comparison.json")
    return paths + [out / "comparison.json"]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="out/paper", help="output folder, new or empty (default: out/paper)")
    parser.add_argument("--force", action="store_true", help="replace an output folder that launchopt wrote, at the end")
    args = parser.parse_args(argv)
    try:
        check_output_directory(args.out, args.force)  # refused before any work, as the CLI does
        with output_directory(args.out, force=args.force) as staging:
            written = reproduce_case_u(staging / "case_u") + reproduce_case_d(staging / "case_d")
    except OutputExistsError as exc:
        print(f"reproduce_paper: error: {exc}", file=sys.stderr)
        return 2
    print("\nwrote " + ", ".join(str(Path(args.out) / p.relative_to(staging)) for p in written))
    return 0


if __name__ == "__main__":
    sys.exit(main())
