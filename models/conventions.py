"""Definitions shared by the model levels (docs/model.md §4).

- :data:`TAU_FRACTION`: the time constant τ is the time from first contact until the
  window-mean contact force reaches this fraction, 1 − e⁻¹ (63.2 %), of its steady value;
  the periodic model predicts it, the hybrid simulation measures it.
- :func:`moving_threshold`: the rounding level of the platform velocity,
  1e-9 F0 / (M_t ω) [m/s].  Below the motion onset the forward and backward slips of the
  free platform cancel and its mean velocity is rounding noise of either sign; a mean
  velocity above this threshold means the platform advances.  It is also the velocity
  tolerance of the periodic model's admissibility checks.
"""

from __future__ import annotations

import math
from typing import Any

__all__ = ["ROUNDING", "TAU_FRACTION", "moving_threshold"]

#: fraction of the steady mean force that defines τ (docs/model.md §4)
TAU_FRACTION = 1.0 - math.exp(-1.0)
#: relative rounding level of forces and velocities in the model's checks
ROUNDING = 1e-9


def moving_threshold(unbalance: Any, speed: Any, total_mass: Any) -> Any:
    """1e-9 F0 / (M_t ω) [m/s], F0 = n m_e r ω²: a platform velocity above it is motion
    (floats or CasADi expressions)."""
    return ROUNDING * unbalance * speed**2 / (total_mass * speed)
