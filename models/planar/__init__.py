"""The planar platform of Eq. 2 (docs/model.md §12): three supports, motors, needle.

- :mod:`.case`: :class:`PlanarCase` and its parts (frozen, SI, validated);
- :mod:`.loads`: the support loads (closed form) and the tipping speed;
- :mod:`.friction`: the per-step friction problem, solved exactly;
- :mod:`.dynamics`: :func:`simulate_planar`, midpoint Moreau–Jean time stepping;
- :mod:`.result`: :class:`PlanarResult` (``to_dict()``, ``plot()``), :class:`PlanarStatus`;
- :mod:`.energy`: :func:`energy_balance` of a run.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from centripush._lazy import lazy_getattr

if TYPE_CHECKING:  # imported on first use (start-up time): __getattr__
    from centripush.models.planar.case import (
        SUPPORT_NAMES,
        Motor,
        Needle,
        PlanarCase,
        PlanarPlatform,
    )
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

#: exported name -> (module, name there); the TYPE_CHECKING imports above say the same
_EXPORTS: dict[str, tuple[str, str]] = {
    "SUPPORT_NAMES": ("centripush.models.planar.case", "SUPPORT_NAMES"),
    "Motor": ("centripush.models.planar.case", "Motor"),
    "Needle": ("centripush.models.planar.case", "Needle"),
    "PlanarCase": ("centripush.models.planar.case", "PlanarCase"),
    "PlanarPlatform": ("centripush.models.planar.case", "PlanarPlatform"),
    "default_duration": ("centripush.models.planar.dynamics", "default_duration"),
    "simulate_planar": ("centripush.models.planar.dynamics", "simulate_planar"),
    "LoadModel": ("centripush.models.planar.loads", "LoadModel"),
    "load_model": ("centripush.models.planar.loads", "load_model"),
    "support_loads": ("centripush.models.planar.loads", "support_loads"),
    "tipping_speed": ("centripush.models.planar.loads", "tipping_speed"),
    "tipping_speed_closed_form": ("centripush.models.planar.loads", "tipping_speed_closed_form"),
    "PlanarLimitsStatus": ("centripush.models.planar.result", "PlanarLimitsStatus"),
    "PlanarMetrics": ("centripush.models.planar.result", "PlanarMetrics"),
    "PlanarResult": ("centripush.models.planar.result", "PlanarResult"),
    "PlanarStatus": ("centripush.models.planar.result", "PlanarStatus"),
    "common_period": ("centripush.models.planar.window", "common_period"),
    "steady_window": ("centripush.models.planar.window", "steady_window"),
}
if not TYPE_CHECKING:  # for mypy a missing name stays an error, not Any
    __getattr__ = lazy_getattr(__name__, _EXPORTS)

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
