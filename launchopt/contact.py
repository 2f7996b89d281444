"""The clipped linear spring-damper under the basket: restitution <-> damping ratio.

The penalty ground pushes the basket up, per unit inertial mass, with
``a = max(0, -omega0^2 z - 2 zeta omega0 v_z)`` while ``z < 0``. Because the
push is clipped at zero (the ground never pulls), the contact ends when the
push falls to zero, before the basket is back at ``z = 0``; so the restitution
is *not* the textbook ``exp(-zeta pi / sqrt(1 - zeta^2))`` of the unclipped
oscillator (0.046 at zeta 0.7) but larger (0.21 at zeta 0.7). This module gives
the exact restitution of the clipped law and its inverse, so that a scenario
states the restitution it means and the damping ratio follows.

The restitution here is that of the contact law alone: the ratio of the
rebound speed at the end of the push to the impact speed, with no other
force. It does not depend on the impact speed or on omega0 (the law is
linear and homogeneous). Net weight or lift acting during the (short)
contact changes the balloon's actual rebound a little.

References
----------
T. Schwager and T. Poeschel, "Coefficient of restitution and linear-dashpot
model revisited", Granular Matter 9 (2007) 465-469 (the clipped law's end of
contact at zero force).
"""

from __future__ import annotations

import math

__all__ = ["restitution", "damping_ratio_for_restitution"]


def _penetration(zeta: float, t: float) -> tuple[float, float]:
    """Penetration xi(t) and its rate for omega0 = 1, xi(0) = 0, xi'(0) = 1 (free linear oscillator)."""
    if abs(zeta - 1.0) < 1e-9:
        e = math.exp(-t)
        return t * e, (1.0 - t) * e
    if zeta < 1.0:
        w = math.sqrt(1.0 - zeta * zeta)
        e = math.exp(-zeta * t)
        return e * math.sin(w * t) / w, e * (math.cos(w * t) - zeta / w * math.sin(w * t))
    s = math.sqrt(zeta * zeta - 1.0)
    r1, r2 = -zeta + s, -zeta - s
    return (math.exp(r1 * t) - math.exp(r2 * t)) / (2.0 * s), (r1 * math.exp(r1 * t) - r2 * math.exp(r2 * t)) / (2.0 * s)


def _push(zeta: float, t: float) -> float:
    """The restoring push omega0^2 xi + 2 zeta omega0 xi' (omega0 = 1); the contact ends where it reaches 0."""
    xi, rate = _penetration(zeta, t)
    return xi + 2.0 * zeta * rate


def restitution(damping_ratio: float) -> float:
    """Restitution coefficient of the clipped linear spring-damper. [-]

    Parameters
    ----------
    damping_ratio : float
        zeta = c / (2 sqrt(k m)), > 0. [-]

    Returns
    -------
    float
        Rebound speed / impact speed when the clipped push ends. [-]
    """
    zeta = float(damping_ratio)
    if not zeta > 0.0:
        return 1.0
    # The push starts at 2 zeta > 0 and falls through zero once, before xi returns to 0.
    # Bracket that zero by doubling (omega0 = 1; overdamped contacts end at t ~ 1/zeta), then bisect.
    lo, hi = 0.0, 0.5 / max(zeta, 1.0)
    while _push(zeta, hi) > 0.0:
        lo, hi = hi, 2.0 * hi
        if hi > 1e6:  # pragma: no cover - the push always vanishes in finite time for zeta > 0
            raise ArithmeticError(f"no end of contact found for damping ratio {zeta}")
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if _push(zeta, mid) > 0.0:
            lo = mid
        else:
            hi = mid
        if hi - lo <= 1e-15 * hi:
            break
    return abs(_penetration(zeta, hi)[1])


def damping_ratio_for_restitution(coefficient: float) -> float:
    """The damping ratio whose clipped contact rebounds with restitution ``coefficient``. [-]

    ``restitution`` falls monotonically from 1 (zeta -> 0) to 0 (zeta -> infinity);
    this inverts it by bisection on log(zeta) to 1e-12 relative.
    """
    target = float(coefficient)
    if not 0.0 < target < 1.0:
        raise ValueError(f"expected a restitution in (0, 1), got {coefficient!r}")
    lo, hi = math.log(1e-6), math.log(1e6)
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if restitution(math.exp(mid)) > target:
            lo = mid
        else:
            hi = mid
        if hi - lo < 1e-12:
            break
    return math.exp(0.5 * (lo + hi))
