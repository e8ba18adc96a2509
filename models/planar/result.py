"""Result of a planar run: status vocabulary, metrics, JSON and figure (§12)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from centripush.models import display
from centripush.models.conventions import settles_message
from centripush.models.planar.case import SUPPORT_NAMES
from centripush.models.planar.window import STEADY_DRIFT
from centripush.models.status import ResultStatus

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = [
    "MOTION_RESOLUTION",
    "YAW_ROUNDING",
    "PlanarLimitsStatus",
    "PlanarMetrics",
    "PlanarResult",
    "PlanarStatus",
]

#: rad, a heading change no larger than this is rounding, not rotation (the figure draws
#: it as 0): 1e-9 rad moves the edge of a 50 mm platform by 25 pm
YAW_ROUNDING = 1e-9


class PlanarStatus(ResultStatus):
    """Status words of a planar simulation."""

    OK = "ok", True, "the run completed; the steady metrics are over the window"
    TIPPING = (
        "tipping",
        False,
        "a support load became negative: the platform tips about the other two and the "
        "three-point model no longer holds; the run stopped there",
    )
    LIFTOFF = (
        "liftoff",
        False,
        "the three support loads reached zero together (the motors lift the platform); "
        "the run stopped there",
    )
    NOT_STEADY = (
        "not_steady",
        False,
        "the run completed but its window means still drift (by 1e-4 or more against the "
        "window before): the metrics are those of the last window, not steady ones, and "
        "time_constant is null",
    )
    SHORT = (
        "short",
        False,
        "the run is shorter than the steady window: no steady metrics",
    )


#: –, a free platform whose mean speed over the window is below this fraction of the
#: window's largest speed does not move: below the motion onset its forward and backward
#: slips cancel to the time stepping's error (about 2e-5 to 6e-5 of the largest speed on
#: the bundled robot at 750-825 rad/s; its forward-velocity error at the default step is
#: about 4e-3 relative at 900 rad/s, 2.5e-4 of the largest speed there)
MOTION_RESOLUTION = 2e-4


class PlanarLimitsStatus(ResultStatus):
    """Status words of ``limits`` on a planar case: the tipping speeds are valid at any
    case speed; the words say what the free run at the case speeds gave."""

    OK = "ok", True, "every value is valid: the free platform moves at the case speeds"
    NO_MOTION = (
        "no_motion",
        False,
        "the free platform does not move at the case speeds (its mean speed and yaw rate "
        "are rounding noise: below the motion onset); the tipping speeds are valid",
    )
    TIPPING = (
        "tipping",
        False,
        "the free run at the case speeds tips (past the tipping speed): its velocities are "
        "null; the tipping speeds are valid",
    )
    LIFTOFF = (
        "liftoff",
        False,
        "the free run at the case speeds lifts off: its velocities are null; the tipping "
        "speeds are valid",
    )
    NOT_STEADY = "not_steady", False, "the free run at the case speeds did not settle"
    SHORT = "short", False, PlanarStatus.SHORT.message


@dataclass(frozen=True)
class PlanarMetrics:
    """Steady-window and whole-run metrics of a planar run (docs/model.md §12)."""

    window: tuple[float, float]  # s, start and end of the steady window
    velocity_forward: float  # m/s, time average of the body-frame x velocity of the CM
    velocity_lateral: float  # m/s, the same along body y
    yaw_rate: float  # rad/s, heading change over the window / its length
    turning_radius: float | None  # m, |v̄| / |yaw rate|; None when straight
    support_load_min: tuple[float, float, float]  # N, min over the run of N_a, N_b, N_c
    mean_force: float | None  # N, push only: (1/window) ∫ F_c dt
    ripple: float | None  # N, max F_c − min F_c over the window
    min_force: float | None  # N
    min_compression: float | None  # m, min penetration δ over the window
    force_detached: bool | None
    geometric_detached: bool | None
    yaw_drift: float | None  # rad/s of heading change during the steady push
    tip_slide: float | None  # m/s, mean tip velocity along the face over the window
    #: –, relative change of the window mean (force of a push, else speed and yaw rate)
    #: against the window before (the platform at rest before t = 0, as in 1-D)
    drift: float | None
    time_constant: float | None  # s, §4's τ (equal motor speeds, steady push only)
    #: N, the largest change of a support load by the d'Alembert moment of the CM's
    #: acceleration (−M_t a at com_height, over the run; included in the loads)
    inertial_load: float = 0.0
    #: s, the period T when the push settles within one period (τ < T): τ is then None
    time_constant_below: float | None = None


@dataclass(frozen=True)
class PlanarResult:
    """A planar run: time series at the step ends and the metrics.

    Arrays have one row per step end (t = 0, h, 2h, ...).  Ground frame: X, Y [m],
    heading φ [rad]; ``velocity`` rows (V_X, V_Y, Ω) [m/s, m/s, rad/s].
    """

    status: PlanarStatus
    message: str
    t: np.ndarray  # s
    x: np.ndarray  # m, X of the CM
    y: np.ndarray  # m, Y of the CM
    heading: np.ndarray  # rad, φ
    velocity: np.ndarray  # (n, 3)
    support_loads: np.ndarray  # (n, 3) N
    contact_force: np.ndarray  # (n,) N
    compression: np.ndarray  # (n,) m, penetration δ of the tip into the face (<0: gap)
    tip_tangential: np.ndarray  # (n,) m, tip position along the face
    step: float  # s, time step h
    push: bool  # a face was present
    metrics: PlanarMetrics | None
    tipping_time: float | None = None  # s
    tipping_support: str | None = None  # "a" | "b" | "c"
    contact_episodes: int = 0
    first_contact_time: float | None = None  # s
    counts: dict[str, int] = field(default_factory=dict)
    #: adaptive duration only: did the window means settle (None: the duration was given)
    steady_reached: bool | None = None

    @property
    def ok(self) -> bool:
        """Are the values valid (the status is ok)?"""
        return self.status.ok

    @property
    def tipping(self) -> bool:
        return self.status in (PlanarStatus.TIPPING, PlanarStatus.LIFTOFF)

    @property
    def steady_state_reached(self) -> bool:
        """Is the last window steady?  As in 1-D: the adaptive duration's own test
        (:attr:`steady_reached`) when it ran; for a given duration the drift test (the
        window means changed by less than ``STEADY_DRIFT``, 1e-4 relative, against the
        window before).  False without a window or for a run that stopped."""
        m = self.metrics
        if m is None or self.status not in (PlanarStatus.OK, PlanarStatus.NOT_STEADY):
            return False
        if self.steady_reached is not None:
            return self.steady_reached
        return m.drift is not None and m.drift < STEADY_DRIFT

    @property
    def advances(self) -> bool | None:
        """Does the platform move on average over the window?  Its mean CM speed above
        ``MOTION_RESOLUTION`` of the window's largest CM speed, or, when it turns (a yaw
        rate above rounding: ``turning_radius`` given), its mean yaw rate above that
        fraction of the largest |yaw rate|.  None without a window."""
        m = self.metrics
        if m is None:
            return None
        sel = self.t >= m.window[0]
        vmax = float(np.max(np.hypot(self.velocity[sel, 0], self.velocity[sel, 1])))
        wmax = float(np.max(np.abs(self.velocity[sel, 2])))
        speed = math.hypot(m.velocity_forward, m.velocity_lateral)
        turns = m.turning_radius is not None and abs(m.yaw_rate) > MOTION_RESOLUTION * wmax
        return bool(speed > MOTION_RESOLUTION * vmax or turns)

    def null_reasons(self) -> list[str]:
        """Why a value of :meth:`to_dict` is null (one line each)."""
        m = self.metrics
        notes = []
        if self.push and self.first_contact_time is None:
            notes.append(
                "steady, time_constant, yaw_drift, tip_slide: the tip never touched the "
                "object (no push); first_contact_time: no contact"
            )
        elif not self.push:
            notes.append("steady, time_constant, yaw_drift, tip_slide: no object to push")
        elif m is None:
            notes.append("steady, drift, time_constant: no steady window (the run stopped "
                         "or is shorter than the window)")  # fmt: skip
        elif not self.steady_state_reached:
            notes.append("time_constant: null, the run did not reach steady state; run "
                         "longer, or without --duration")  # fmt: skip
        elif m.time_constant_below is not None:
            notes.append(f"time_constant: {settles_message(m.time_constant_below)}")
        elif m.time_constant is None:
            notes.append("time_constant: applies to a sustained push with equal motor speeds")
        return notes

    def _rows(self) -> list[display.Row]:
        m = self.metrics
        loads = np.min(self.support_loads, axis=0) if len(self.t) else [None] * 3
        rows: list[display.Row] = [
            ("run length", float(self.t[-1]) if len(self.t) else None, "time"),
            ("forward velocity", None if m is None else m.velocity_forward, "velocity"),
            # rounding shows as 0: a lateral velocity at rounding level of the forward one,
            # the yaw rate of a straight run (no turning radius)
            (
                "lateral velocity",
                None
                if m is None
                else display.rounding_zero(m.velocity_lateral, m.velocity_forward),
                "velocity",
            ),
            (
                "yaw rate",
                None if m is None else (0.0 if m.turning_radius is None else m.yaw_rate),
                "yaw_rate",
            ),
            ("mean force", None if m is None else m.mean_force, "force"),
            ("ripple", None if m is None else m.ripple, "force"),
        ]
        rows += [
            (f"least load N_{n}", float(v) if v is not None else None, "force")
            for n, v in zip(SUPPORT_NAMES, loads, strict=True)
        ]
        return rows

    def __repr__(self) -> str:
        keep = ("forward velocity", "yaw rate", "mean force")
        return display.repr_line(
            "PlanarResult", self.status, [r for r in self._rows() if r[0] in keep]
        )

    def _repr_html_(self) -> str:
        return display.html_table(
            "Planar run", self.status, self.message, self._rows(), self.status.ok
        )

    # -- JSON (docs/model.md §8 and §12) ----------------------------------------------
    def planar_dict(self) -> dict[str, Any]:
        """The ``planar`` object of §12."""
        m = self.metrics
        loads = [float(v) for v in np.min(self.support_loads, axis=0)]
        return {
            "velocity": {
                "forward": None if m is None else m.velocity_forward,
                "lateral": None if m is None else m.velocity_lateral,
            },
            "yaw_rate": None if m is None else m.yaw_rate,
            "turning_radius": None if m is None else m.turning_radius,
            "support_loads": dict(zip(SUPPORT_NAMES, loads, strict=True)),
            "tipping": self.tipping,
            "tipping_time": self.tipping_time,
            "tipping_support": self.tipping_support,
            "yaw_drift": None if m is None else m.yaw_drift,
            "tip_slide": None if m is None else m.tip_slide,
        }

    def to_dict(self) -> dict[str, Any]:
        """The ``simulate --json`` object of a planar case (§8 keys plus ``planar``), as
        in 1-D: ``steady_reached`` (:attr:`steady_state_reached`) and ``drift``;
        ``time_constant`` null unless the run reached steady state, and null with
        ``time_constant_below`` = T when the push settles within one period; the reason of
        every null value in ``message``."""
        m = self.metrics
        steady = None
        if m is not None and m.mean_force is not None:
            steady = {
                "mean_force": m.mean_force,
                "ripple": m.ripple,
                "min_force": m.min_force,
                "min_compression": m.min_compression,
                "force_detached": m.force_detached,
                "geometric_detached": m.geometric_detached,
            }
        disp = math.hypot(float(self.x[-1] - self.x[0]), float(self.y[-1] - self.y[0]))
        steady_state = self.steady_state_reached
        own = self.message if self.message not in ("", "ok") else self.status.message
        return {
            "status": self.status.value,
            "message": "; ".join([own, *self.null_reasons()]),
            "peak_contact_force": float(np.max(self.contact_force)) if self.push else 0.0,
            "contact_episodes": self.contact_episodes,
            "first_contact_time": self.first_contact_time,
            "liftoff": self.status == PlanarStatus.LIFTOFF,
            "platform_displacement": disp,
            "object_displacement": 0.0,
            "steady": steady,
            "time_constant": m.time_constant if m is not None and steady_state else None,
            "time_constant_below": m.time_constant_below
            if m is not None and steady_state
            else None,
            "steady_reached": steady_state,
            "drift": None if m is None else m.drift,
            "planar": self.planar_dict(),
        }

    # -- figure ---------------------------------------------------------------------------
    def plot(self) -> Figure:
        """Trajectory with heading, support loads and yaw over time (a new Figure).

        Uses ``matplotlib.figure.Figure`` directly: the global backend is not touched.
        """
        fig = display.new_figure(9.0, 7.0, layout=None)
        gs = fig.add_gridspec(3, 2, width_ratios=(1.1, 1.0))
        ax_xy = fig.add_subplot(gs[:, 0])
        ax_n = fig.add_subplot(gs[0, 1])
        ax_yaw = fig.add_subplot(gs[1, 1], sharex=ax_n)
        ax_f = fig.add_subplot(gs[2, 1], sharex=ax_n)
        ax_xy.plot(self.x * 1e3, self.y * 1e3, lw=1.0, color="C0", label="CM path")
        count = 12
        idx = np.linspace(0, len(self.t) - 1, count).astype(int)
        span = max(float(np.ptp(self.x)), float(np.ptp(self.y)), 1e-6) * 1e3
        length = 0.08 * span
        ax_xy.quiver(
            self.x[idx] * 1e3,
            self.y[idx] * 1e3,
            np.cos(self.heading[idx]) * length,
            np.sin(self.heading[idx]) * length,
            angles="xy",
            scale_units="xy",
            scale=1.0,
            color="C1",
            width=0.004,
            label="heading",
        )
        ax_xy.set_xlabel("X [mm]")
        ax_xy.set_ylabel("Y [mm]")
        ax_xy.set_aspect("equal", adjustable="datalim")
        ax_xy.legend(loc="best")
        ax_xy.set_title("trajectory in the plane")
        t = self.t * 1e3  # ms, as every time axis of the reports (models.display.UNITS)
        for i, name in enumerate(SUPPORT_NAMES):
            ax_n.plot(t, self.support_loads[:, i] * 1e3, lw=0.8, label=f"$N_{name}$")
        ax_n.axhline(0.0, color="k", lw=0.5)
        ax_n.set_ylabel("support load [mN]")
        ax_n.legend(loc="lower left", bbox_to_anchor=(0.0, 1.0), ncol=3, fontsize=8, frameon=False)
        yaw = self.heading - self.heading[0]
        if float(np.max(np.abs(yaw), initial=0.0)) <= YAW_ROUNDING:
            # a heading change at rounding level is no signal: draw it as the zero it is
            ax_yaw.plot(t, np.zeros_like(t), color="C2")
            ax_yaw.set_ylabel("yaw change [deg]\n(rounding level: 0)")
        else:
            ax_yaw.plot(t, np.degrees(yaw), color="C2")
            ax_yaw.set_ylabel("yaw change [deg]")
        ax_f.plot(t, self.contact_force * 1e3, color="C3")
        ax_f.set_ylabel("needle force [mN]")
        ax_f.set_xlabel("t [ms]")
        if self.metrics is not None:
            lo, hi = self.metrics.window
            for ax in (ax_n, ax_yaw, ax_f):
                ax.axvspan(lo * 1e3, hi * 1e3, color="0.9", zorder=0)
        fig.tight_layout()
        return fig
