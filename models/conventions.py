"""Definitions shared by the model levels (docs/model.md §4).

- :data:`TAU_FRACTION`: the time constant τ is the time from first contact until the
  window-mean contact force reaches this fraction, 1 − e⁻¹ (63.2 %), of its steady value;
  the periodic model predicts it, the hybrid simulation measures it.
- :func:`split_time_constant`: a push whose centred window mean reaches that fraction
  within the first period (τ < T) has no τ in this sense: ``time_constant`` is then
  None and ``time_constant_below`` is T, with :func:`settles_message` as the reason; the
  τ requirement row counts it as met (:func:`centripush.problems.requirements.time_constant_row`).
  τ = 0 is never reported.
- :func:`moving_threshold`: the rounding level of the platform velocity,
  1e-9 F0 / (M_t ω) [m/s].  Below the motion onset the forward and backward slips of the
  free platform cancel and its mean velocity is rounding noise of either sign; a mean
  velocity above this threshold means the platform advances.  It is also the velocity
  tolerance of the periodic model's admissibility checks.
"""

from __future__ import annotations

import math
from typing import Any

__all__ = [
    "ROUNDING",
    "TAU_FRACTION",
    "moving_threshold",
    "settles_message",
    "split_time_constant",
]

#: fraction of the steady mean force that defines τ (docs/model.md §4)
TAU_FRACTION = 1.0 - math.exp(-1.0)
#: relative rounding level of forces and velocities in the model's checks
ROUNDING = 1e-9


def moving_threshold(unbalance: Any, speed: Any, total_mass: Any) -> Any:
    """1e-9 F0 / (M_t ω) [m/s], F0 = n m_e r ω²: a platform velocity above it is motion
    (floats or CasADi expressions)."""
    return ROUNDING * unbalance * speed**2 / (total_mass * speed)


def split_time_constant(
    time_constant: float | None, period: float
) -> tuple[float | None, float | None]:
    """(``time_constant``, ``time_constant_below``) [s] of a computed τ and the period T.

    τ >= T: (τ, None).  τ < T (zero included: the push settles within the first period):
    (None, T).  No τ (None, or not finite): (None, None).
    """
    if time_constant is None or not math.isfinite(time_constant):
        return None, None
    if time_constant < period:
        return None, float(period)
    return float(time_constant), None


def settles_message(period: float) -> str:
    """The reason of a null τ below one period: "settles within one period (T = … ms)"."""
    return f"settles within one period (T = {1e3 * period:.3g} ms)"
