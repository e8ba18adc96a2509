"""The steady window of a planar run (docs/model.md §12).

Whole common periods of the motors: 2π/g with g the greatest common divisor of the
|ω_j| when they are commensurate within 1e-9 (relative) and 2π/g <= 1 s, repeated to
cover at least 20 periods of the slower motor; otherwise the last 2 s.
"""

from __future__ import annotations

import math
from fractions import Fraction

__all__ = ["STEADY_DRIFT", "STEADY_PERIODS", "common_period", "steady_window"]

#: periods of the slower motor the window covers at least
STEADY_PERIODS = 20
#: relative change of the window means (force, or speed and yaw rate) against the window
#: before that counts as steady
STEADY_DRIFT = 1e-4
#: s, the window when the speeds are incommensurate or their common period exceeds 1 s
INCOMMENSURATE_WINDOW = 2.0


def common_period(speeds: list[float]) -> float | None:
    """2π/g [s] for the greatest common divisor g of the |ω_j| [rad/s], or None.

    The speeds are commensurate when every ratio |ω_j|/|ω_0| is a fraction p/q with
    q <= 10^4 within 1e-9 relative; None when they are not or 2π/g > 1 s.
    """
    w = [abs(float(s)) for s in speeds]
    base = w[0]
    g = Fraction(1)
    for wj in w[1:]:
        r = Fraction(wj / base).limit_denominator(10_000)
        if abs(float(r) - wj / base) > 1e-9 * wj / base:
            return None
        g = Fraction(
            math.gcd(g.numerator * r.denominator, r.numerator * g.denominator),
            g.denominator * r.denominator,
        )
    period = 2.0 * math.pi / (base * float(g))
    return period if period <= 1.0 else None


def steady_window(speeds: list[float]) -> tuple[float, float | None]:
    """(window length [s], common period [s] or None) of the steady metrics."""
    slow = 2.0 * math.pi / min(abs(s) for s in speeds)
    tc = common_period(speeds)
    if tc is None:
        return INCOMMENSURATE_WINDOW, None
    count = math.ceil(STEADY_PERIODS * slow / tc - 1e-9)
    return count * tc, tc
