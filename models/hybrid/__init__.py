"""Hybrid simulation of the pushing model: the verification truth (docs/model.md §3, §4, §8).

The platform, the unilateral Kelvin–Voigt manipulator and the object with set-valued
Coulomb friction, integrated exactly between events.  The sub-modules, one concept each:

- :mod:`.propagator`: matrix exponentials and Taylor terms of a linear mode;
- :mod:`.modes`: the hybrid modes, their matrices, event rows and the initial state;
- :mod:`.engine`: the event-driven march and the event location;
- :mod:`.steady`: the steady-state tests and the measured time constant;
- :mod:`.simulation`: :func:`simulate` (the adaptive duration, the metrics of a run);
- :mod:`.free_platform`: v̄(F), the free velocity and the motion onset;
- :mod:`.energy`: the energy balance of a run;
- :mod:`.result`: :class:`SimulationResult`, its status words and JSON.
"""

from __future__ import annotations

from centripush.models.hybrid.energy import EnergyBalance, energy_balance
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
    "free_velocity",
    "mean_velocity_under_load",
    "motion_onset_speed",
    "simulate",
    "simulation_json",
]
