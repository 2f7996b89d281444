"""``shelter``: light air behind a tree line or a building, the full wind above it."""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca

from ..registry import Fit, quantity
from .profile import MAX_WIND_SPEED, Profile


@dataclass(frozen=True)
class Shelter(Profile, name="shelter"):
    """w = sheltered_speed + (speed - sheltered_speed) (1 + tanh((h - shelter_height) / transition_width)) / 2.

    A smooth step of width ``transition_width`` at the top of the sheltered layer.
    """

    shelter_height: float = quantity(0.0, "m", 0.0, 200.0, symbol="wind_shelter_height", fit=Fit(0.0, 200.0, typical=5.0),
                                     doc="shelter: top of the sheltered layer.")
    sheltered_speed: float = quantity(0.0, "m/s", 0.0, MAX_WIND_SPEED, symbol="wind_sheltered_speed", fit=Fit(0.0, 40.0, typical=1.0),
                                      doc="shelter: wind below the shelter height.")
    transition_width: float = quantity(0.5, "m", 0.0, 50.0, low_open=True, symbol="wind_transition_width",
                                       doc="shelter: width of the tanh blend.")

    def speed(self, w, h):
        low = self.sheltered_speed
        blend = 0.5 * (1.0 + ca.tanh((h - self.shelter_height) / self.transition_width))
        return low + (w - low) * blend
