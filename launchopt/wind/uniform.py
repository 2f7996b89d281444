"""``uniform``: the same wind at every height (the paper's case)."""

from __future__ import annotations

from dataclasses import dataclass

from .profile import Profile


@dataclass(frozen=True)
class Uniform(Profile, name="uniform"):
    """w = speed at every height."""

    def speed(self, w, h):
        return w + 0.0 * h  # a function of h all the same: dw/dz = 0 by the model's Jacobian
