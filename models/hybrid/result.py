"""The result of a hybrid simulation: :class:`SimulationResult`, its status words, JSON.

Under a status whose ``ok`` is false the run stopped early (lift-off, a Zeno-like
cascade, the event budget): the steady-window metrics and the time constant are then
None, and the remaining numbers describe the run up to where it stopped.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from centripush.models import display
from centripush.models.conventions import settles_message
from centripush.models.hybrid.modes import Event, Modes
from centripush.models.hybrid.steady import STEADY_ATTACHED, STEADY_DETACHED
from centripush.models.status import ResultStatus

if TYPE_CHECKING:
    import matplotlib.figure

    from centripush.models.periodic import PeriodicResult

__all__ = [
    "SegmentLog",
    "SimulateStatus",
    "SimulationResult",
    "SimulationStatus",
    "SteadyMetrics",
    "force_trace_figure",
    "simulation_json",
]


class SimulationStatus(ResultStatus):
    """Status words of :class:`SimulationResult`."""

    OK = "ok", True, "the run reached its end (see steady_reached for the adaptive duration)"
    LIFTOFF = "liftoff", False, "the normal force N reached 0: lift-off, the run stopped there"
    ZENO = "zeno", False, "a Zeno-like cascade of events: the run stopped there"
    STALLED = "stalled", False, "more events than the event budget: the run stopped there"


class SimulateStatus(ResultStatus):
    """Status words of :attr:`SimulationResult.status` and the ``simulate`` JSON: how the
    run ended (:class:`SimulationStatus`, :attr:`SimulationResult.run_status`), with
    ``not_steady`` for a complete run whose last window is not steady."""

    OK = "ok", True, "the run reached its end in steady state (or without a steady window)"
    NOT_STEADY = (
        "not_steady",
        False,
        "the run reached its end but not steady state: time_constant is null and the steady "
        "metrics are those of the last 20 periods, not the steady ones",
    )
    LIFTOFF = "liftoff", False, SimulationStatus.LIFTOFF.message
    ZENO = "zeno", False, SimulationStatus.ZENO.message
    STALLED = "stalled", False, SimulationStatus.STALLED.message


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
    ``time_constant`` are None unless the run reached its end (:attr:`completed`).

    ``run_status`` is how the run ended; :attr:`status` is the word of :meth:`to_dict`
    (the ``simulate`` JSON): ``run_status``, or ``not_steady`` for a complete run whose
    last window is not steady.
    """

    run_status: SimulationStatus
    message: str
    t: np.ndarray  # s, sample times (grid points, events, extrema; event instants twice)
    x_platform: np.ndarray  # m, x_M (tip of the manipulator)
    v_platform: np.ndarray  # m/s
    x_object: np.ndarray  # m
    v_object: np.ndarray  # m/s
    contact_force: np.ndarray  # N, F_c
    events: Sequence[Event]  # in time order (an EventLog from simulate: built on access)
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
    #: s, the period T when the push settles within one period (τ < T, docs/model.md
    #: §4): ``time_constant`` is then None
    time_constant_below: float | None = None

    def __post_init__(self) -> None:
        status = SimulationStatus.of(self.run_status)
        object.__setattr__(self, "run_status", status)
        if not status.ok and (
            self.steady is not None
            or self.time_constant is not None
            or self.time_constant_below is not None
        ):
            raise ValueError(f"a {status!r} run carries no steady metrics")
        if self.time_constant is not None and self.time_constant_below is not None:
            raise ValueError("time_constant and time_constant_below exclude each other")

    @property
    def completed(self) -> bool:
        """Did the run reach its end (``run_status`` ok), steady or not?"""
        return self.run_status.ok

    @property
    def ok(self) -> bool:
        """Are the values valid: the run reached its end, in steady state where it has a
        steady window (the status is ok)?"""
        return self.status.ok

    @property
    def steady_state_reached(self) -> bool:
        """Is the last 20-period window steady?  The adaptive duration's own test
        (:attr:`steady_reached`) when it ran; for a given duration the drift test: the
        20-period mean changed by less than ``STEADY_ATTACHED`` (2e-5, tip attached
        through the window) or ``STEADY_DETACHED`` (1e-4, detaching tips) relative
        against the 20 periods before.  False without steady metrics."""
        s = self.steady
        if s is None or not self.completed:
            return False
        if self.steady_reached is not None:
            return self.steady_reached
        attached = not (s.force_detached or s.geometric_detached)
        return bool(s.drift < (STEADY_ATTACHED if attached else STEADY_DETACHED))

    @property
    def status(self) -> SimulateStatus:
        """The word of :meth:`to_dict` (the ``simulate`` JSON): the run's status, or
        ``not_steady`` for a complete run whose steady window is not steady."""
        if self.completed and self.steady is not None and not self.steady_state_reached:
            return SimulateStatus.NOT_STEADY
        return SimulateStatus(self.run_status.value)

    def null_reasons(self) -> list[str]:
        """Why a value of :meth:`to_dict` is null (one line each)."""
        notes = []
        if self.steady is None:
            notes.append(
                "steady, drift: no steady window (no contact, or fewer than 20 periods "
                "after first contact"
                + ("" if self.completed else ", or the run stopped early")
                + ")"
            )
        elif not self.steady_state_reached:
            notes.append(
                f"time_constant: null, the run did not reach steady state (drift "
                f"{self.steady.drift:.2g} relative); run longer, or without --duration"
            )
        elif self.time_constant_below is not None:
            notes.append(f"time_constant: {settles_message(self.time_constant_below)}")
        elif self.time_constant is None:
            notes.append("time_constant: applies to a static object pushed after first contact")
        if self.first_contact_time is None:
            notes.append("first_contact_time: the tip never touched the object")
        return notes

    def _json_message(self) -> str:
        """The run's message (the status's own when the run gave only its word) and the
        reasons of the null values."""
        own = self.message if self.message not in ("", self.run_status.value) else None
        return "; ".join([own or self.status.message, *self.null_reasons()])

    def _rows(self) -> list[display.Row]:
        s = self.steady
        return [
            ("duration", self.duration, "time"),
            ("peak contact force", self.peak_contact_force, "force"),
            ("contact episodes", self.contact_episodes, "count"),
            ("first contact", self.first_contact_time, "time"),
            ("lift-off", self.liftoff, "flag"),
            ("platform displacement", self.platform_displacement, "length"),
            ("object displacement", self.object_displacement, "length"),
            ("steady mean force", None if s is None else s.mean_force, "force"),
            ("steady ripple", None if s is None else s.ripple, "force"),
            ("steady min force", None if s is None else s.min_force, "force"),
            ("steady min compression", None if s is None else s.min_compression, "length"),
            ("drift", None if s is None else s.drift, "ratio"),
            ("steady state reached", self.steady_state_reached, "flag"),
            ("time constant τ", self._reported_time_constant(), "time"),
            ("τ below (settles within)", self._reported_below(), "time"),
        ]

    def _reported_time_constant(self) -> float | None:
        return self.time_constant if self.steady_state_reached else None

    def _reported_below(self) -> float | None:
        return self.time_constant_below if self.steady_state_reached else None

    def __repr__(self) -> str:
        s = self.steady
        rows: list[display.Row] = [
            ("duration", self.duration, "time"),
            ("mean force", None if s is None else s.mean_force, "force"),
            ("ripple", None if s is None else s.ripple, "force"),
            ("τ", self._reported_time_constant(), "time"),
        ]
        return display.repr_line("SimulationResult", self.status, rows)

    def _repr_html_(self) -> str:
        message = self._json_message()
        return display.html_table("Hybrid simulation", self.status, message, self._rows(), self.ok)

    def plot(self) -> matplotlib.figure.Figure:
        """The contact force trace F_c [mN] against time [ms], with the steady mean over
        the last 20 periods and the time constant τ marked (where they apply).  Needs a
        recorded run (``record=True``)."""
        if self.t.size == 0:
            raise ValueError("plot: the run was not recorded (simulate(..., record=True))")
        f, ms = display.scaled(1.0, "force"), display.scaled(1.0, "time")
        fig = display.new_figure()
        ax = fig.add_subplot()
        ax.plot(ms * self.t, f * self.contact_force, color="C0", linewidth=0.6, label="F_c")
        if self.steady is not None:
            ax.axhline(f * self.steady.mean_force, color="C1", linestyle="--", label="steady mean")
        tau = self._reported_time_constant()
        if tau is not None and self.first_contact_time is not None:
            ax.axvline(ms * (self.first_contact_time + tau), color="C2", linestyle=":", label="τ")
        ax.set_xlabel(f"time [{display.UNITS['time'][0]}]")
        ax.set_ylabel(f"contact force [{display.UNITS['force'][0]}]")
        ax.set_title(f"hybrid simulation: {self.status}")
        ax.legend(fontsize="small")
        return fig

    def to_dict(self) -> dict[str, Any]:
        """The JSON of the ``simulate`` command (docs/json.md; SI units): ``time_constant``
        is null unless the run reached steady state (:attr:`steady_state_reached`), and
        null with ``time_constant_below`` = T when the push settles within one period,
        with the reason in ``message``."""
        s = self.steady
        return {
            "status": self.status.value,
            "message": self._json_message(),
            "steady_reached": self.steady_state_reached,
            "drift": None if s is None else s.drift,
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
            "time_constant": self._reported_time_constant(),
            "time_constant_below": self._reported_below(),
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


def force_trace_figure(
    sim: SimulationResult,
    p: PeriodicResult,
    speed: float,
    band: tuple[float, float] | None = None,
) -> matplotlib.figure.Figure:
    """Contact force of a recorded run from first contact and over its last 3 periods,
    with the periodic prediction's mean, min and max and, where the case asks for a mean
    force, ``band`` = (target [N], relative tolerance) shaded (times in ms, forces in mN).
    The steady panel's legend sits below its axes, clear of the troughs.  The verified
    run of a design (``DesignOutcome.plot`` and the design report)."""
    import matplotlib.ticker  # models load matplotlib only when a figure is asked for

    fu, tu = display.UNITS["force"][0], display.UNITS["time"][0]
    fs, ts = display.scaled(1.0, "force"), display.scaled(1.0, "time")
    fig = display.new_figure(10, 4.2, layout=None)
    ax1, ax2 = fig.subplots(1, 2)
    t = np.asarray(sim.t)
    f = np.asarray(sim.contact_force) * fs

    def shade(ax: Any, keep_limits: bool) -> None:
        if band is None:
            return
        target, tol = band
        lim = ax.get_ylim()
        ax.axhspan(
            target * (1 - tol) * fs,
            target * (1 + tol) * fs,
            color="C2",
            alpha=0.15,
            lw=0,
            label=f"required mean {target * fs:.4g} {fu} ± {100 * tol:.4g} %",
        )
        ax.axhline(target * fs, color="C2", lw=0.8)
        if keep_limits:  # the band must not squash the ripple out of view
            ax.set_ylim(lim)

    ax1.plot(t * ts, f, lw=0.6, label="hybrid simulation")
    if p.mean_force is not None:
        ax1.axhline(p.mean_force * fs, color="k", ls="--", lw=0.8, label="predicted mean")
    shade(ax1, keep_limits=False)
    ax1.set_xlabel(f"t [{tu}]")
    ax1.set_ylabel(f"contact force F_c [{fu}]")
    ax1.legend(loc="lower right", fontsize=8)
    ax1.set_title("from first contact")
    period = 2 * math.pi / speed
    sel = t >= t[-1] - 3 * period
    ax2.plot(t[sel] * ts, f[sel], label="hybrid, last 3 periods")
    for y, lab, ls in (
        (p.mean_force, "predicted mean", "--"),
        (p.min_force, "predicted min", "--"),
        (p.max_force, "predicted max", ":"),
    ):
        if y is not None:
            ax2.axhline(
                y * fs, ls=ls, lw=0.8, label=lab, color="k" if lab.endswith("mean") else None
            )
    ax2.margins(y=0.08)
    shade(ax2, keep_limits=True)
    ax2.set_xlabel(f"t [{tu}]")
    ax2.set_ylabel(f"contact force F_c [{fu}]")
    ax2.legend(fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.2), ncol=3, frameon=False)
    ax2.set_title("steady state")
    ax2.xaxis.set_major_locator(matplotlib.ticker.MaxNLocator(4))
    fig.tight_layout()
    return fig
