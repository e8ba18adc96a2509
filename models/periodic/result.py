"""The result of the periodic model: :class:`PeriodicResult`, its status words and JSON.

Numbers describe the steady periodic push (docs/model.md §4) and are set only under a
status whose ``ok`` is true; under every other status they are None (the free-platform
velocity, a property of the platform alone, is kept wherever it was computed).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from centripush.models.status import ResultStatus

__all__ = ["METRICS", "PeriodicResult", "PeriodicStatus", "periodic_json"]

#: the metrics of the periodic model (the keys of :attr:`PeriodicResult.derivatives`), in
#: the column order of the compiled model
METRICS = (
    "mean_force",
    "ripple",
    "min_force",
    "min_compression",
    "time_constant",
    "max_force",
    "free_velocity",
    "rms_ripple",
)

#: the fields that describe the orbit: None unless the status is ok
_ORBIT_FIELDS = (
    "mean_force",
    "ripple",
    "rms_ripple",
    "max_force",
    "min_force",
    "min_compression",
    "period_multiple",
    "time_constant",
)


class PeriodicStatus(ResultStatus):
    """Status words of :class:`PeriodicResult`."""

    OK = "ok", True, "the periodic orbit was found and validated, the tip stays attached"
    BELOW_ONSET = (
        "below_onset",
        False,
        "the platform does not advance at this speed (below slip or motion onset)",
    )
    LIFTOFF = "liftoff", False, "the speed is at or above lift-off: N < 0 in the cycle"
    DETACHED = (
        "detached",
        False,
        "the tip detaches in the steady cycle (min F_c <= 0 or min δ <= 0); the bilateral "
        "orbit's margins are in the diagnostics",
    )
    FAILED = "failed", False, "no admissible periodic orbit was found"


@dataclass(frozen=True)
class PeriodicResult:
    """The steady periodic push of one design (docs/model.md §4); the orbit's numbers are
    None unless ``status.ok``."""

    status: PeriodicStatus
    message: str
    mean_force: float | None = None  # N, F̄ = (1/mT) ∫ F_c dt
    ripple: float | None = None  # N, max F_c − min F_c
    rms_ripple: float | None = None  # N, sqrt((1/mT) ∫ (F_c − F̄)² dt)
    max_force: float | None = None  # N
    min_force: float | None = None  # N, force-detachment margin
    min_compression: float | None = None  # m, geometric-detachment margin (min δ)
    period_multiple: int | None = None  # –, m: the orbit's period is m T
    mode_sequence: tuple[str, ...] = ()  # "stick" | "slip+" | "slip-", from φ_0
    switching_angles: tuple[float, ...] = ()  # rad, start phase of each mode, in [0, 2π m)
    time_constant: float | None = None  # s, τ predicted from v̄(F) (docs/model.md §4)
    free_velocity: float | None = None  # m/s, v̄(0) of the platform alone
    derivatives: dict[str, dict[str, float]] = field(default_factory=dict)
    #  d(metric)/d(parameter): metric in METRICS, parameter in k, b, omega, total_mass,
    #  unbalance, friction, friction_static (SI units of metric per unit of parameter)
    diagnostics: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        try:
            status = PeriodicStatus(self.status)
        except ValueError:
            raise ValueError(f"unknown status {self.status!r}") from None
        object.__setattr__(self, "status", status)
        if not status.ok:
            if any(getattr(self, name) is not None for name in _ORBIT_FIELDS):
                raise ValueError(f"only an 'ok' result carries orbit metrics, not {status!r}")
            if self.mode_sequence or self.switching_angles or self.derivatives:
                raise ValueError(f"only an 'ok' result carries an orbit, not {status!r}")

    @property
    def ok(self) -> bool:
        """Are the orbit's numbers valid (the status is ok)?"""
        return self.status.ok

    def to_dict(self, critical_stiffness: float | None = None) -> dict[str, Any]:
        """The JSON of the ``periodic`` command (docs/json.md; SI units, None where a
        number does not apply); ``critical_stiffness`` [N/m] is computed separately
        (:func:`~centripush.models.periodic.critical_stiffness`)."""
        return {
            "mean_force": self.mean_force,
            "ripple": self.ripple,
            "min_force": self.min_force,
            "min_compression": self.min_compression,
            "time_constant": self.time_constant,
            "free_velocity": self.free_velocity,
            "critical_stiffness": critical_stiffness,
            "period_multiple": self.period_multiple,
        }


def periodic_json(result: PeriodicResult, critical: float | None = None) -> dict[str, Any]:
    """:meth:`PeriodicResult.to_dict`: the JSON of the ``periodic`` command."""
    return result.to_dict(critical)
