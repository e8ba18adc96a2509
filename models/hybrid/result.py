"""The result of a hybrid simulation: :class:`SimulationResult`, its status words, JSON.

Under a status whose ``ok`` is false the run stopped early (lift-off, a Zeno-like
cascade, the event budget): the steady-window metrics and the time constant are then
None, and the remaining numbers describe the run up to where it stopped.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from centripush.models.hybrid.modes import Event, Modes
from centripush.models.status import ResultStatus

__all__ = [
    "SegmentLog",
    "SimulationResult",
    "SimulationStatus",
    "SteadyMetrics",
    "simulation_json",
]


class SimulationStatus(ResultStatus):
    """Status words of :class:`SimulationResult`."""

    OK = "ok", True, "the run reached its end (see steady_reached for the adaptive duration)"
    LIFTOFF = "liftoff", False, "the normal force N reached 0: lift-off, the run stopped there"
    ZENO = "zeno", False, "a Zeno-like cascade of events: the run stopped there"
    STALLED = "stalled", False, "more events than the event budget: the run stopped there"


@dataclass(frozen=True)
class SteadyMetrics:
    """Contact-force metrics over the last 20 periods of a run (docs/model.md §4, §8)."""

    mean_force: float  # N, F̄ = (1/20T) ∫ F_c dt (exact: ∫F_c is a state)
    ripple: float  # N, max F_c − min F_c (extrema located exactly)
    min_force: float  # N, min F_c (force-detachment margin)
    min_compression: float  # m, min δ (geometric-detachment margin, Eq. 5)
    force_detached: bool  # F_c reached 0 in the window
    geometric_detached: bool  # δ <= 0 somewhere in the window
    drift: float  # –, |F̄ − F̄_prev| / F̄ against the 20 periods before (steadiness)


@dataclass(frozen=True)
class SimulationResult:
    """Result of :func:`simulate`.  Arrays are empty when ``record=False``; ``steady`` and
    ``time_constant`` are None unless ``status.ok``."""

    status: SimulationStatus
    message: str
    t: np.ndarray  # s, sample times (grid points, events, extrema; event instants twice)
    x_platform: np.ndarray  # m, x_M (tip of the manipulator)
    v_platform: np.ndarray  # m/s
    x_object: np.ndarray  # m
    v_object: np.ndarray  # m/s
    contact_force: np.ndarray  # N, F_c
    events: tuple[Event, ...]
    steady: SteadyMetrics | None
    time_constant: float | None  # s, after first contact (static object only)
    peak_contact_force: float  # N
    contact_episodes: int  # –
    first_contact_time: float | None  # s
    liftoff: bool
    platform_displacement: float  # m
    object_displacement: float  # m
    duration: float  # s, simulated time
    counts: dict[str, int] = field(default_factory=dict)
    segments: SegmentLog | None = None  # for energy_balance (kept when record=True)
    #: default (adaptive) duration only: did the run meet the steady test (None: the
    #: duration was given)
    steady_reached: bool | None = None

    def __post_init__(self) -> None:
        try:
            status = SimulationStatus(self.status)
        except ValueError:
            raise ValueError(f"unknown status {self.status!r}") from None
        object.__setattr__(self, "status", status)
        if not status.ok and (self.steady is not None or self.time_constant is not None):
            raise ValueError(f"a {status!r} run carries no steady metrics")

    @property
    def ok(self) -> bool:
        """Did the run reach its end (the status is ok)?"""
        return self.status.ok

    def to_dict(self) -> dict[str, Any]:
        """The JSON of the ``simulate`` command (docs/json.md; SI units)."""
        s = self.steady
        return {
            "peak_contact_force": self.peak_contact_force,
            "contact_episodes": self.contact_episodes,
            "first_contact_time": self.first_contact_time,
            "liftoff": self.liftoff,
            "platform_displacement": self.platform_displacement,
            "object_displacement": self.object_displacement,
            "steady": None
            if s is None
            else {
                "mean_force": s.mean_force,
                "ripple": s.ripple,
                "min_force": s.min_force,
                "min_compression": s.min_compression,
                "force_detached": s.force_detached,
                "geometric_detached": s.geometric_detached,
            },
            "time_constant": self.time_constant,
        }


@dataclass(frozen=True)
class SegmentLog:
    """The exact segments of a run: start/end times, modes and start states."""

    t0: np.ndarray  # s
    t1: np.ndarray  # s
    modes: tuple[Modes, ...]
    z0: np.ndarray  # (n, 8) augmented states
    load: float  # N


def simulation_json(result: SimulationResult) -> dict[str, Any]:
    """:meth:`SimulationResult.to_dict`: the JSON of the ``simulate`` command."""
    return result.to_dict()
