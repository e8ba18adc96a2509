"""The result of the periodic model: :class:`PeriodicResult`, its status words and JSON.

Numbers describe the steady periodic push (docs/model.md §4) and are set only under a
status whose ``ok`` is true; under every other status they are None (the free-platform
velocity, a property of the platform alone, is kept wherever it was computed).
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from centripush.models import display
from centripush.models.conventions import settles_message
from centripush.models.periodic.segments import PARAM_NAMES, params_of, slip_state
from centripush.models.platform import support_normal_forces
from centripush.models.status import ResultStatus

if TYPE_CHECKING:
    import matplotlib.figure

    from centripush.models.parameters import Case
    from centripush.models.periodic.segments import Params

__all__ = ["METRICS", "Derivatives", "PeriodicResult", "PeriodicStatus", "periodic_json"]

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
    "time_constant_below",
)


class Derivatives(Mapping[str, Mapping[str, float]]):
    """d(metric)/d(parameter) of an orbit as a read-only mapping ``[metric][parameter]``
    (metrics of :data:`METRICS`, parameters of ``PARAM_NAMES``; SI units of the metric
    per unit of the parameter), kept as the array the model computed and turned into
    dicts on first access: a warm solve in a loop that reads no derivative does not
    pay for 56 dict entries.

    ``array``: [metric, parameter] in those orders; ``tied``: μ_s = μ (one friction
    parameter): both friction columns then hold their sum, the derivative along the
    tied friction.  Equal to the dict of dicts it reads as."""

    __slots__ = ("_array", "_rows", "_tied")

    def __init__(self, array: np.ndarray, tied: bool):
        self._array, self._tied = array, tied
        self._rows: dict[str, dict[str, float]] | None = None

    def _table(self) -> dict[str, dict[str, float]]:
        rows = self._rows
        if rows is None:
            values = self._array.tolist()
            if self._tied:
                for row in values:
                    row[5] = row[6] = row[5] + row[6]
            rows = self._rows = {
                metric: dict(zip(PARAM_NAMES, row, strict=True))
                for metric, row in zip(METRICS, values, strict=True)
            }
        return rows

    def __getitem__(self, metric: str) -> Mapping[str, float]:
        return self._table()[metric]

    def __iter__(self) -> Iterator[str]:
        return iter(METRICS)

    def __len__(self) -> int:
        return len(METRICS)

    def __repr__(self) -> str:
        return repr(self._table())

    def __reduce__(self) -> tuple[Any, ...]:
        return (Derivatives, (self._array, self._tied))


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
    #: s, the period T when the push settles within one period (τ < T): τ is then None
    time_constant_below: float | None = None
    free_velocity: float | None = None  # m/s, v̄(0) of the platform alone
    derivatives: Mapping[str, Mapping[str, float]] = field(default_factory=dict)
    #  d(metric)/d(parameter): metric in METRICS, parameter in k, b, omega, total_mass,
    #  unbalance, friction, friction_static (SI units of metric per unit of parameter)
    diagnostics: dict[str, Any] = field(default_factory=dict)
    #: the parameters (k, b, ω and the platform's) the orbit was solved at: what
    #: :meth:`force_trace` and :meth:`plot` rebuild the orbit from
    params: Params | None = field(default=None, repr=False, compare=False)

    def __post_init__(self) -> None:
        status = PeriodicStatus.of(self.status)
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

    def _rows(self) -> list[display.Row]:
        return [
            ("mean force", self.mean_force, "force"),
            ("ripple (peak to peak)", self.ripple, "force"),
            ("rms ripple", self.rms_ripple, "force"),
            ("min force", self.min_force, "force"),
            ("min compression", self.min_compression, "length"),
            ("time constant τ", self.time_constant, "time"),
            ("τ below (settles within)", self.time_constant_below, "time"),
            ("free velocity", self.free_velocity, "velocity"),
            ("period multiple", self.period_multiple, "count"),
        ]

    def __repr__(self) -> str:
        keep = ("mean force", "ripple (peak to peak)", "time constant τ")
        rows = [r for r in self._rows() if r[0] in keep]
        if not self.ok:
            rows = [("free velocity", self.free_velocity, "velocity")]
        return display.repr_line("PeriodicResult", self.status, rows)

    def _repr_html_(self) -> str:
        return display.html_table(
            "Periodic orbit", self.status, self.message, self._rows(), self.ok
        )

    def null_reasons(self, critical_stiffness: float | None = None) -> list[str]:
        """Why a value of :meth:`to_dict` is null under an ok status (one line each)."""
        if not self.ok:
            return []
        notes = []
        if self.time_constant_below is not None:
            notes.append(f"time_constant: {settles_message(self.time_constant_below)}")
        elif self.time_constant is None:
            notes.append("time_constant: not predicted (no load orbit reaches 63.2 % of F̄)")
        if critical_stiffness is None:
            notes.append("critical_stiffness: not computed, or no detachment below M_t ω²/2")
        return notes

    def force_trace(
        self, case: Case | None = None, samples: int = 400
    ) -> tuple[np.ndarray, np.ndarray]:
        """The contact force F_c [N] over one period of the orbit against the phase θ
        [rad] from the first switching angle: (θ, F_c), about ``samples`` points
        (:meth:`trace` without the acceleration)."""
        theta, force, _ = self.trace(case, samples)
        return theta, force

    def trace(
        self, case: Case | None = None, samples: int = 2000
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The orbit over one period, segment by segment: (θ [rad], F_c [N], platform
        acceleration a [m/s²]), about ``samples`` points, each segment sampled from its
        start to its end (a switch appears twice: a jumps where a slip ends).

        A stick has a = 0 and F_c its spring force; a slip follows
        :func:`~centripush.models.periodic.segments.slip_state`, whose
        a = (F0 sin θ − σ μ N − F_c) / M_t (MODEL.md §3).  Rebuilt from the closed-form
        segments at this orbit's switching angles and the spring force at each segment
        start (every segment starts at v = 0: set-valued friction switches there).  The
        parameters are the ones the orbit was solved at; ``case``, if given, must be the
        case this result was computed for (its k, b and ω)."""
        if not self.ok:
            raise ValueError(f"no orbit to trace: {self.status}: {self.message}")
        p = params_of(case) if case is not None else self.params
        if p is None:
            raise ValueError("trace: give the case this orbit was computed for")
        springs = self.diagnostics["spring_forces"]
        phis = list(self.switching_angles)
        m = self.period_multiple or 1
        ends = [*phis[1:], phis[0] + 2.0 * math.pi * m]
        span = ends[-1] - phis[0]
        thetas, forces, accs = [], [], []
        for mode, start, end, spring in zip(self.mode_sequence, phis, ends, springs, strict=True):
            theta = np.linspace(start, end, max(2, round(samples * (end - start) / span)))
            if mode == "stick":
                thetas.append(theta)
                forces.append(np.full_like(theta, spring))
                accs.append(np.zeros_like(theta))
                continue
            sign = 1.0 if mode == "slip+" else -1.0
            t = (theta - start) / p.w
            delta, v, acc = slip_state(p.vector(), sign, start, spring / p.k, 0.0, t)
            thetas.append(theta)
            forces.append(p.k * delta + p.b * v)
            accs.append(acc)
        return np.concatenate(thetas), np.concatenate(forces), np.concatenate(accs)

    def support_loads(self, case: Case, samples: int = 2000) -> tuple[float, float]:
        """Least front and rear support loads [N] over the orbit (``[platform.geometry]``):
        :func:`~centripush.models.platform.support_normal_forces` along :meth:`trace`, the
        contact force at the needle's height and the d'Alembert force −M_t a at the CoM
        height (MODEL.md §2, §12).  ``case`` as for :meth:`trace`."""
        geometry = case.platform.geometry
        if geometry is None:
            raise ValueError("support_loads: the case has no [platform.geometry]")
        theta, force, acc = self.trace(case, samples)
        front, rear = support_normal_forces(
            geometry, case.total_mass, case.actuator.unbalance, case.actuator.speed, theta,
            contact_force=force, acceleration=acc,
        )  # fmt: skip
        return float(np.min(front)), float(np.min(rear))

    def plot(self, case: Case | None = None) -> matplotlib.figure.Figure:
        """The orbit's contact force [mN] over one period against time [ms] from the first
        switching angle, its mean and the mode of each segment (:meth:`force_trace`;
        ``case`` as there)."""
        theta, force = self.force_trace(case)  # raises when neither is known
        if case is not None:
            w = case.actuator.speed
        else:
            assert self.params is not None
            w = self.params.w
        t_ms = display.scaled(1.0, "time") * (theta - theta[0]) / w
        fig = display.new_figure()
        ax = fig.add_subplot()
        ax.plot(t_ms, display.scaled(1.0, "force") * force, color="C0", label="F_c")
        assert self.mean_force is not None
        ax.axhline(
            display.scaled(self.mean_force, "force"), color="C1", linestyle="--", label="mean"
        )
        for start in self.switching_angles[1:]:
            ax.axvline(
                display.scaled(1.0, "time") * (start - theta[0]) / w,
                color="0.6",
                linewidth=0.8,
            )
        ax.set_xlabel(f"time in the period [{display.UNITS['time'][0]}]")
        ax.set_ylabel(f"contact force [{display.UNITS['force'][0]}]")
        ax.set_title("periodic orbit: " + ", ".join(self.mode_sequence))
        ax.legend(fontsize="small")
        return fig

    def to_dict(self, critical_stiffness: float | None = None) -> dict[str, Any]:
        """The JSON of the ``periodic`` command (docs/json.md; SI units, None where a
        number does not apply, with the reason in ``message``); ``critical_stiffness``
        [N/m] is computed separately
        (:func:`~centripush.models.periodic.critical_stiffness`)."""
        message = "; ".join([self.message, *self.null_reasons(critical_stiffness)])
        return {
            "status": self.status.value,
            "message": message,
            "mean_force": self.mean_force,
            "ripple": self.ripple,
            "min_force": self.min_force,
            "min_compression": self.min_compression,
            "time_constant": self.time_constant,
            "time_constant_below": self.time_constant_below,
            "free_velocity": self.free_velocity,
            "critical_stiffness": critical_stiffness,
            "period_multiple": self.period_multiple,
        }


def periodic_json(result: PeriodicResult, critical: float | None = None) -> dict[str, Any]:
    """:meth:`PeriodicResult.to_dict`: the JSON of the ``periodic`` command."""
    return result.to_dict(critical)
