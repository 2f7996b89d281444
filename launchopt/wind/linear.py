"""``linear``: the wind at the ground plus a constant shear."""

from __future__ import annotations

from dataclasses import dataclass

from ..registry import Fit, quantity
from .profile import Profile


@dataclass(frozen=True)
class Linear(Profile, name="linear"):
    """w = speed + gradient h (``speed`` at the ground)."""

    gradient: float = quantity(0.0, "1/s", -1.0, 1.0, symbol="wind_gradient", fit=Fit(-1.0, 1.0, typical=0.05), doc="linear: dw/dz.")

    def speed(self, w, h):
        return w + self.gradient * h
