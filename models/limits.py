"""Operating limits of a case: the closed-form window and the dynamics-derived onsets.

:func:`limits` gathers, for one case at its speed, what ``centripush limits`` reports
(``docs/model.md`` §2):

- the closed forms of :func:`centripush.models.platform.platform_limits` — slip-onset
  speed ω_slip (TRO 2008 eq. 7), lift-off speed ω_lift, tipping speed (support moment
  balance of the held platform, a = 0, only with ``[platform.geometry]``; a sliding
  platform's d'Alembert force is in the design's tipping rows, docs/model.md §2), the
  upper speed min(ω_lift, ω_tip), the
  force amplitude F0 (Eq. 1), the blocking force F_b (Fig. 4a) and the max load mass
  m_max (Fig. 4b);
- two properties of the free platform's dynamics, from the closed forms of
  :mod:`centripush.models.hybrid.free_platform` (no compiled kernel): the motion-onset
  speed (the smallest ω with a non-zero mean velocity, found by bisection on the free
  orbit; ``inf`` when the platform does not move below lift-off) and the free
  velocity v_free at the case speed (NaN at or past lift-off).

The window (slip onset, motion onset, lift-off, tipping) is a property of the platform
and answered at any case speed (``docs/model.md`` §8).  The values at the case speed
depend on it: at or past lift-off the blocking force, the max load mass and the free
velocity have no meaning (NaN, null in the JSON) and the status is ``past_liftoff``;
at or past the tipping speed (below lift-off) a support of the held platform unloads,
so the blocking force and the max load mass have none (NaN) and the status is
``tipping``; below the motion onset they are valid (the platform stands still: v_free = 0) but the
status is ``no_motion``.

The closed forms are exact; the two dynamic numbers carry the tolerance of their
search (relative 1e-6 on the onset speed, the steady-state test of the free orbit on
v_free).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from centripush.models import display
from centripush.models.hybrid import free_velocity, motion_onset_speed
from centripush.models.parameters import Case, require_case
from centripush.models.platform import blocking_force, platform_limits
from centripush.models.status import ResultStatus

if TYPE_CHECKING:
    import matplotlib.figure

__all__ = ["JSON_KEYS", "LimitsStatus", "OperatingLimits", "limits"]


class LimitsStatus(ResultStatus):
    """Status words of :class:`OperatingLimits` (``centripush limits``)."""

    OK = "ok", True, "every value is valid: the platform moves at the case speed"
    NO_MOTION = (
        "no_motion",
        False,
        "the free platform does not move at the case speed: it is below the motion onset "
        "(or there is no motion onset below lift-off); the window and the values at the "
        "case speed are valid",
    )
    PAST_LIFTOFF = (
        "past_liftoff",
        False,
        "the case speed is at or above lift-off: blocking_force, max_load_mass and "
        "free_velocity do not apply (null); the window is valid",
    )
    TIPPING = (
        "tipping",
        False,
        "the case speed is at or above the tipping speed (below lift-off): the held "
        "platform tips over a support in the cycle, so blocking_force and max_load_mass "
        "do not apply (null); free_velocity is the 1-D model's, which does not tip; the "
        "window is valid",
    )


#: the keys of :meth:`OperatingLimits.to_dict`: (key, unit, meaning), in output order
JSON_KEYS: tuple[tuple[str, str, str], ...] = (
    ("status", "–", "`ok`, `no_motion`, `tipping`, `past_liftoff` (status words below)"),
    ("message", "–", "what the status means; the reason of every null value"),
    ("slip_onset_speed", "rad/s", "ω_slip: lowest ω at which u can exceed μ_s N (TRO 2008 eq. 7)"),
    (
        "motion_onset_speed",
        "rad/s",
        "lowest ω at which the free platform has a non-zero mean velocity (from the "
        "dynamics); null when it never moves below lift-off",
    ),
    ("liftoff_speed", "rad/s", "ω_lift = sqrt(M_t g / (n m_e r)): N reaches 0 in the cycle"),
    (
        "blocking_force",
        "N",
        "F_b = F0 sqrt(1+μ_s²) − μ_s M_t g at the case speed, clipped at 0; null past lift-off",
    ),
    (
        "max_load_mass",
        "kg",
        "m_max = F_b / (μ_o g) at the case speed, clipped at 0; null (unbounded) when μ_o = 0, "
        "null past lift-off",
    ),
    (
        "free_velocity",
        "m/s",
        "v_free: mean velocity with no load at the case speed; null past lift-off",
    ),
)


@dataclass(frozen=True)
class OperatingLimits:
    """Operating window and force capability of one case at its speed (SI units)."""

    slip_onset_speed: float  # rad/s, ω_slip (TRO 2008 eq. 7, with μ_s)
    motion_onset_speed: float  # rad/s, from the dynamics; inf when it never moves
    liftoff_speed: float  # rad/s, ω_lift = sqrt(M_t g / (n m_e r))
    tipping_speed: float | None  # rad/s, held platform (a = 0); None without geometry
    upper_speed: float  # rad/s, min(lift-off, tipping)
    force_amplitude: float  # N, F0 = n m_e r ω² at the case speed
    blocking_force: float  # N, F_b at the case speed, clipped at 0; NaN past lift-off
    max_load_mass: float  # kg, F_b / (μ_o g), clipped at 0 (inf for μ_o = 0); NaN past lift-off
    free_velocity: float  # m/s, mean velocity with no load; NaN at or past lift-off

    #: the case speed [rad/s] these limits were evaluated at (None: not recorded)
    speed: float | None = None
    #: M_t [kg], μ_s and n m_e r [kg·m] of the platform, for :meth:`plot` (None: not recorded)
    platform_constants: tuple[float, float, float] | None = None

    @property
    def past_liftoff(self) -> bool:
        """Is the case speed at or above lift-off (the values at it do not apply)?"""
        if self.speed is None:  # not recorded: the free velocity says it
            return not math.isfinite(self.free_velocity)
        return self.speed >= self.liftoff_speed

    @property
    def past_tipping(self) -> bool:
        """Is the case speed at or above the tipping speed (a support unloads)?"""
        tip = self.tipping_speed
        return tip is not None and self.speed is not None and self.speed >= tip

    @property
    def status(self) -> LimitsStatus:
        """``past_liftoff`` when the case speed is at or above lift-off, ``tipping`` at or
        above the tipping speed, ``no_motion`` below the motion onset (or without one),
        else ``ok``."""
        if self.past_liftoff:
            return LimitsStatus.PAST_LIFTOFF
        if self.past_tipping:
            return LimitsStatus.TIPPING
        if not math.isfinite(self.motion_onset_speed):
            return LimitsStatus.NO_MOTION
        if self.speed is not None and self.speed < self.motion_onset_speed:
            return LimitsStatus.NO_MOTION
        return LimitsStatus.OK

    @property
    def ok(self) -> bool:
        """Is every value valid (the status is ok)?"""
        return self.status.ok

    @property
    def message(self) -> str:
        """Why the status is what it is, and the reason of every null value of
        :meth:`to_dict`."""
        status = self.status
        w = "the case speed" if self.speed is None else f"omega = {self.speed:.1f} rad/s"
        if status == LimitsStatus.PAST_LIFTOFF:
            notes = [
                f"{w} is at or above lift-off ({self.liftoff_speed:.1f} rad/s): the platform "
                "leaves the ground in every cycle; blocking_force, max_load_mass, "
                "free_velocity: do not apply there (null); the window is valid"
            ]
        elif status == LimitsStatus.TIPPING:
            notes = [
                f"{w} is at or above the tipping speed ({self.tipping_speed:.1f} rad/s): a "
                "support of the held platform unloads in every cycle; blocking_force, "
                "max_load_mass: do not apply there (null); free_velocity is the 1-D model's, "
                "which does not tip"
            ]
        elif status == LimitsStatus.NO_MOTION and math.isfinite(self.motion_onset_speed):
            notes = [
                f"{w} is below the motion onset ({self.motion_onset_speed:.1f} rad/s): the "
                "free platform does not advance (free velocity 0)"
            ]
        elif status == LimitsStatus.NO_MOTION:
            notes = [
                "the free platform does not move at any speed below lift-off: no motion-onset speed"
            ]
        else:
            notes = [status.message]
        if status != LimitsStatus.NO_MOTION and not math.isfinite(self.motion_onset_speed):
            notes.append("motion_onset_speed: the platform never moves below lift-off (null)")
        if math.isinf(self.max_load_mass):
            notes.append("max_load_mass: unbounded (object.friction = 0)")
        return "; ".join(notes)

    def _rows(self) -> list[display.Row]:
        return [
            ("speed", self.speed, "speed"),
            ("slip onset", self.slip_onset_speed, "speed"),
            ("motion onset", _finite(self.motion_onset_speed), "speed"),
            ("lift-off", self.liftoff_speed, "speed"),
            ("tipping", self.tipping_speed, "speed"),
            ("force amplitude F0", self.force_amplitude, "force"),
            ("blocking force", _finite(self.blocking_force), "force"),
            ("max load mass", _finite(self.max_load_mass), "mass"),
            ("free velocity", _finite(self.free_velocity), "velocity"),
        ]

    def __repr__(self) -> str:
        rows = [r for r in self._rows() if r[0] in ("motion onset", "lift-off", "blocking force")]
        return display.repr_line("OperatingLimits", self.status, rows)

    def _repr_html_(self) -> str:
        return display.html_table(
            "Operating limits", self.status, self.message, self._rows(), self.ok
        )

    def plot(self) -> matplotlib.figure.Figure:
        """The speed window: blocking force F_b(ω) [mN] against ω [rad/s] from slip onset
        to lift-off, with the slip-onset, motion-onset, lift-off (and tipping) speeds and
        the case speed marked.  Needs :attr:`platform_constants` (set by :func:`limits`)."""
        if self.platform_constants is None:
            raise ValueError("plot: these limits carry no platform constants (use limits(case))")
        mt, mus, ub = self.platform_constants
        fig = display.new_figure()
        ax = fig.add_subplot()
        lo = 0.8 * self.slip_onset_speed
        w = np.linspace(lo, self.liftoff_speed, 200)
        fb = np.maximum(blocking_force(mt, ub, w, mus), 0.0)
        ax.plot(w, display.scaled(1.0, "force") * fb, color="C0", label="blocking force F_b")
        marks = [
            ("slip onset", self.slip_onset_speed, "C1", ":"),
            ("motion onset", self.motion_onset_speed, "C2", "--"),
            ("lift-off", self.liftoff_speed, "C3", "-"),
            ("tipping", self.tipping_speed, "C4", "-."),
            ("case speed", self.speed, "k", "-"),
        ]
        for label, speed, colour, style in marks:
            if speed is not None and math.isfinite(speed):
                ax.axvline(speed, color=colour, linestyle=style, linewidth=1.0, label=label)
        ax.axvspan(
            _finite(self.motion_onset_speed) or self.slip_onset_speed,
            self.upper_speed,
            color="C2",
            alpha=0.08,
        )
        ax.set_xlabel("speed ω [rad/s]")
        ax.set_ylabel(f"blocking force [{display.UNITS['force'][0]}]")
        ax.set_title(f"operating window: {self.status}")
        ax.legend(fontsize="small")
        return fig

    def to_dict(self) -> dict[str, Any]:
        """The JSON of ``centripush limits --json`` (``docs/json.md``), SI units.

        Non-finite values stay floats here; the JSON printer writes them as ``null``.
        """
        return {
            "status": self.status.value,
            "message": self.message,
            "slip_onset_speed": self.slip_onset_speed,
            "motion_onset_speed": self.motion_onset_speed,
            "liftoff_speed": self.liftoff_speed,
            "blocking_force": self.blocking_force,
            "max_load_mass": self.max_load_mass,
            "free_velocity": self.free_velocity,
        }


def limits(case: Case) -> OperatingLimits:
    """The operating limits of ``case`` at ``case.actuator.speed``: the window at any
    speed; at or past lift-off the values at the case speed are NaN (module docstring)."""
    require_case(case)
    closed = platform_limits(case)
    window = OperatingLimits(
        slip_onset_speed=closed.slip_onset_speed,
        motion_onset_speed=motion_onset_speed(case),
        liftoff_speed=closed.liftoff_speed,
        tipping_speed=closed.tipping_speed,
        upper_speed=closed.upper_speed,
        force_amplitude=closed.force_amplitude,
        blocking_force=closed.blocking_force,
        max_load_mass=closed.max_load_mass,
        free_velocity=math.nan,
        speed=case.actuator.speed,
        platform_constants=(case.total_mass, case.platform.mu_s, case.actuator.unbalance),
    )
    held_void = window.past_liftoff or window.past_tipping  # the held platform's values
    return dataclasses.replace(
        window,
        blocking_force=math.nan if held_void else closed.blocking_force,
        max_load_mass=math.nan if held_void else closed.max_load_mass,
        free_velocity=math.nan if window.past_liftoff else free_velocity(case),
    )


def _finite(value: float | None) -> float | None:
    return value if value is not None and math.isfinite(value) else None
