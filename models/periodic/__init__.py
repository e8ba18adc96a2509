"""Exact periodic orbit of the static-object push (docs/model.md §4).

The object is fixed and the tip attached (δ > 0, F_c = k δ + b v > 0); the friction is
set-valued with the normal force modulated by the motors.  Every mode is linear with
sinusoidal forcing, so the orbit is a chain of closed-form segments fixed by its
switching phases.  The sub-modules, one concept each:

- :mod:`.segments`: the closed-form slip and stick of the pushing platform;
- :mod:`.shooting`: exact event-driven trajectories and the periodic orbit by shooting;
- :mod:`.load_orbit`: the platform alone under a constant load, v̄(F; ω);
- :mod:`.switching`: the switching equations of one mode sequence and its metrics;
- :mod:`.admissibility`: the checks that make a root an orbit, the tracked extrema;
- :mod:`.tau`: the time constant from the load orbits;
- :mod:`.compiled`: the compiled CasADi functions of one sequence and their cache;
- :mod:`.model`: :class:`SteadyStateModel` and the public functions;
- :mod:`.result`: :class:`PeriodicResult`, its status words and JSON.
"""

from __future__ import annotations

from centripush.models.conventions import TAU_FRACTION
from centripush.models.periodic.model import (
    SteadyStateModel,
    critical_stiffness,
    force_velocity,
    free_velocity,
    params_of,
    periodic_orbit,
    stall_force,
    steady_state_function,
    time_constant,
)
from centripush.models.periodic.result import (
    METRICS,
    PeriodicResult,
    PeriodicStatus,
    periodic_json,
)
from centripush.models.periodic.segments import PARAM_NAMES, Params

__all__ = [
    "METRICS",
    "PARAM_NAMES",
    "TAU_FRACTION",
    "Params",
    "PeriodicResult",
    "PeriodicStatus",
    "SteadyStateModel",
    "critical_stiffness",
    "force_velocity",
    "free_velocity",
    "params_of",
    "periodic_json",
    "periodic_orbit",
    "stall_force",
    "steady_state_function",
    "time_constant",
]
