"""Hybrid simulation of the pushing model: the verification truth (docs/model.md §3, §4, §8).

The platform, the unilateral Kelvin–Voigt manipulator and the object with set-valued
Coulomb friction, integrated exactly between events.  The sub-modules, one concept each:

- :mod:`.propagator`: matrix exponentials and Taylor terms of a linear mode;
- :mod:`.modes`: the hybrid modes, their matrices, event rows and the initial state;
- :mod:`.engine`: the event-driven march and the event location;
- :mod:`.steady`: the steady-state tests and the measured time constant;
- :mod:`.simulation`: :func:`simulate` (the adaptive duration, the metrics of a run);
- :mod:`.free_platform`: v̄(F), the free velocity and the motion onset, from the closed
  forms of the platform alone (no kernel);
- :mod:`.free_engine`: the same v̄(F) by the engine, the truth its tests use;
- :mod:`.energy`: the energy balance of a run;
- :mod:`.result`: :class:`SimulationResult`, its status words and JSON.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from centripush._lazy import lazy_getattr

if TYPE_CHECKING:  # imported on first use (start-up time: the kernel): __getattr__
    from centripush.models.hybrid.energy import EnergyBalance, energy_balance
    from centripush.models.hybrid.free_engine import engine_mean_velocity_under_load
    from centripush.models.hybrid.free_platform import (
        free_velocity,
        mean_velocity_under_load,
        motion_onset_speed,
    )
    from centripush.models.hybrid.modes import Event, Modes
    from centripush.models.hybrid.result import (
        SegmentLog,
        SimulateStatus,
        SimulationResult,
        SimulationStatus,
        SteadyMetrics,
        simulation_json,
    )
    from centripush.models.hybrid.simulation import simulate
    from centripush.models.hybrid.steady import STEADY_PERIODS

#: exported name -> (module, name there); the TYPE_CHECKING imports above say the same
_EXPORTS: dict[str, tuple[str, str]] = {
    "EnergyBalance": ("centripush.models.hybrid.energy", "EnergyBalance"),
    "energy_balance": ("centripush.models.hybrid.energy", "energy_balance"),
    "engine_mean_velocity_under_load": (
        "centripush.models.hybrid.free_engine",
        "engine_mean_velocity_under_load",
    ),
    "free_velocity": ("centripush.models.hybrid.free_platform", "free_velocity"),
    "mean_velocity_under_load": (
        "centripush.models.hybrid.free_platform",
        "mean_velocity_under_load",
    ),
    "motion_onset_speed": ("centripush.models.hybrid.free_platform", "motion_onset_speed"),
    "Event": ("centripush.models.hybrid.modes", "Event"),
    "Modes": ("centripush.models.hybrid.modes", "Modes"),
    "SegmentLog": ("centripush.models.hybrid.result", "SegmentLog"),
    "SimulateStatus": ("centripush.models.hybrid.result", "SimulateStatus"),
    "SimulationResult": ("centripush.models.hybrid.result", "SimulationResult"),
    "SimulationStatus": ("centripush.models.hybrid.result", "SimulationStatus"),
    "SteadyMetrics": ("centripush.models.hybrid.result", "SteadyMetrics"),
    "simulation_json": ("centripush.models.hybrid.result", "simulation_json"),
    "simulate": ("centripush.models.hybrid.simulation", "simulate"),
    "STEADY_PERIODS": ("centripush.models.hybrid.steady", "STEADY_PERIODS"),
}
if not TYPE_CHECKING:  # for mypy a missing name stays an error, not Any
    __getattr__ = lazy_getattr(__name__, _EXPORTS)

__all__ = [
    "STEADY_PERIODS",
    "EnergyBalance",
    "Event",
    "Modes",
    "SegmentLog",
    "SimulateStatus",
    "SimulationResult",
    "SimulationStatus",
    "SteadyMetrics",
    "energy_balance",
    "engine_mean_velocity_under_load",
    "free_velocity",
    "mean_velocity_under_load",
    "motion_onset_speed",
    "simulate",
    "simulation_json",
]
