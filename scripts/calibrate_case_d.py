"""Fit the distortion law's five coefficients to all of the paper's printed case-D figures at once.

The paper (Daidzic, Figs. 5-7) prints no distortion law, only the shape it
gives. This script least-squares the coefficients of launchopt's law (volume,
C_Dx, C_Dz, C_L and the heat-loss coefficient each linear in |u|) to the
printed figures, each residual divided by the precision the paper's words
and plots give it:

    first ground contact   ~192 m downwind            +-10 m   (read off Fig. 5)
    excess lift > 0 again  ~25 s                      +-1 s    ("about 25 s")
    aerodynamic lift       ~175 N at 10 s             +-10 N   (read off Fig. 7)
    downwind at 60 s       ~300 m                     +-15 m   ("about 300 m")
    height at 60 s         about launch height, 4 m   +-1 m    ("roughly back")
    lateral drag at 10 s   below 600 N                (a bound: residual only above 600 N)

The contact distance is made smooth: it is the event-located distance at which
z first reaches 0 (launchopt.simulate's ground contact, interpolated); without
a contact the residual continues as the distance of the lowest point plus
50 m per metre it stays above the ground, so the fit can move into contact.

Run: python scripts/calibrate_case_d.py  (needs SciPy; about half a minute)
Prints the fitted coefficients, each figure's value and residual, and the
Jacobian's singular values (how well the figures determine the coefficients).
"""

from __future__ import annotations

import dataclasses
import sys
from pathlib import Path

import numpy as np

import launchopt
from launchopt.params import Distortion

ROOT = Path(__file__).resolve().parents[1]
NAMES = ("volume_loss_per_slip", "lateral_drag_per_slip", "vertical_drag_per_slip", "lift_per_slip", "heat_loss_per_slip")
#: (feature, paper's value, scale of its residual)
TARGETS = (
    ("first_contact_m", 192.0, 10.0),
    ("excess_lift_positive_s", 25.0, 1.0),
    ("aero_lift_10s_N", 175.0, 10.0),
    ("distance_60s_m", 300.0, 15.0),
    ("height_60s_m", 4.0, 1.0),
)
DRAG_BOUND, DRAG_SCALE = 600.0, 20.0


def features(scenario) -> dict[str, float]:
    """The case-D figures of one simulation (cvodes, 0.1-s samples)."""
    run = launchopt.simulate(scenario)
    summary = run.summary()
    contact = summary["ground_contact"]
    if contact is not None:
        first = contact["distance_m"]
    else:  # smooth continuation into contact: lowest point's distance plus 50 m per metre above the ground
        k = int(np.argmin(run.z))
        first = float(run.x[k]) + 50.0 * float(run.z[k])
    k10 = int(np.argmin(np.abs(run.t - 10.0)))
    zero = summary["excess_lift_zero_time_s"]
    return {
        "first_contact_m": first,
        "excess_lift_positive_s": 60.0 if zero is None else zero,
        "aero_lift_10s_N": float(run.output("aero_lift")[k10]),
        "distance_60s_m": float(run.x[-1]),
        "height_60s_m": float(run.z[-1]),
        "lateral_drag_10s_N": float(run.output("drag_lateral")[k10]),
        "contact": contact is not None,
    }


def with_coefficients(base, values) -> object:
    return dataclasses.replace(base, distortion=Distortion(**dict(zip(NAMES, (float(v) for v in values)))))


def residuals(values, base) -> np.ndarray:
    f = features(with_coefficients(base, values))
    r = [(f[name] - target) / scale for name, target, scale in TARGETS]
    r.append(max(0.0, f["lateral_drag_10s_N"] - DRAG_BOUND) / DRAG_SCALE)
    return np.array(r)


def main() -> int:
    from scipy.optimize import least_squares

    base = launchopt.load_scenario(ROOT / "problems" / "daidzic_case_d.yaml")
    start = np.array([getattr(Distortion.case_d_defaults(), n) for n in NAMES])
    low = np.array([0.0, -0.2, -0.2, -0.05, 0.0])
    high = np.array([0.08, 0.2, 0.2, 0.05, 5.0])
    best = None
    # A few starts: the shape is marginal (contact or none), so the cost has more than one basin.
    for volume in (start[0], 0.030, 0.038):
        x0 = np.clip(np.array([volume, *start[1:]]), low, high)
        fit = least_squares(residuals, x0, args=(base,), bounds=(low, high), diff_step=1e-3, x_scale=[0.005, 0.02, 0.02, 0.01, 0.5])
        print(f"start volume {volume:.3f}: cost {fit.cost:.4f}, {fit.nfev} simulations, {fit.message}")
        if best is None or fit.cost < best.cost:
            best = fit
    print("\nfitted coefficients:")
    for name, value in zip(NAMES, best.x):
        print(f"  {name:24s} {value:.5g}")
    f = features(with_coefficients(base, best.x))
    print("\nfigure                    paper      fitted    residual/scale")
    for (name, target, scale), r in zip(TARGETS, best.fun):
        print(f"  {name:24s} {target:8.1f} {f[name]:10.2f} {r:+8.2f}")
    print(f"  {'lateral_drag_10s_N':24s} {'< 600':>8s} {f['lateral_drag_10s_N']:10.1f} {best.fun[-1]:+8.2f}")
    print(f"  contact: {f['contact']}")
    singular = np.linalg.svd(best.jac, compute_uv=False)
    print(f"\nJacobian singular values (scaled residuals per coefficient): {', '.join(f'{s:.3g}' for s in singular)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
