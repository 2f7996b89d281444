"""``power_law``: the boundary-layer power law, constant below a least height."""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca

from ..registry import Fit, quantity
from .profile import Profile


@dataclass(frozen=True)
class PowerLaw(Profile, name="power_law"):
    """w = speed (max(h, min_height) / reference_height)^exponent.

    The max is smooth (width 5 % of ``min_height``), so the NLPs see no kink;
    below ``min_height`` the wind is constant (no infinite shear at the ground).
    """

    reference_height: float = quantity(10.0, "m", 0.0, 1000.0, low_open=True, symbol="wind_reference_height",
                                       doc="power_law: height of speed.")
    exponent: float = quantity(1.0 / 7.0, "", 0.0, 1.0, symbol="wind_exponent", fit=Fit(0.0, 1.0, typical=0.14),
                               doc="power_law: exponent (1/7 over open terrain).")
    min_height: float = quantity(1.0, "m", 0.0, 100.0, low_open=True, symbol="wind_min_height",
                                 doc="power_law: below it the wind is constant (no infinite shear at the ground).")

    def speed(self, w, h):
        floor = self.min_height
        smooth_max = 0.5 * (h + floor + ca.sqrt((h - floor) ** 2 + (0.05 * floor) ** 2))
        return w * (smooth_max / self.reference_height) ** self.exponent
