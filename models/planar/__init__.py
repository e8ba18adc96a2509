"""The planar platform of Eq. 2 (docs/model.md §12): three supports, motors, needle.

- :mod:`.case`: :class:`PlanarCase` and its parts (frozen, SI, validated);
- :mod:`.loads`: the support loads (closed form) and the tipping speed;
- :mod:`.friction`: the per-step friction problem, solved exactly;
- :mod:`.dynamics`: :func:`simulate_planar`, midpoint Moreau–Jean time stepping;
- :mod:`.result`: :class:`PlanarResult` (``to_dict()``, ``plot()``), :class:`PlanarStatus`;
- :mod:`.energy`: :func:`energy_balance` of a run.
"""

from centripush.models.planar.case import SUPPORT_NAMES, Motor, Needle, PlanarCase, PlanarPlatform
from centripush.models.planar.dynamics import default_duration, simulate_planar
from centripush.models.planar.loads import (
    LoadModel,
    load_model,
    support_loads,
    tipping_speed,
    tipping_speed_closed_form,
)
from centripush.models.planar.result import (
    PlanarLimitsStatus,
    PlanarMetrics,
    PlanarResult,
    PlanarStatus,
)
from centripush.models.planar.window import common_period, steady_window

__all__ = [
    "SUPPORT_NAMES",
    "LoadModel",
    "Motor",
    "Needle",
    "PlanarCase",
    "PlanarLimitsStatus",
    "PlanarMetrics",
    "PlanarPlatform",
    "PlanarResult",
    "PlanarStatus",
    "common_period",
    "default_duration",
    "load_model",
    "simulate_planar",
    "steady_window",
    "support_loads",
    "tipping_speed",
    "tipping_speed_closed_form",
]
