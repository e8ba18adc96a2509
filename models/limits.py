"""Operating limits of a case: the closed-form window and the dynamics-derived onsets.

:func:`limits` gathers, for one case at its speed, what ``centripush limits`` reports
(``docs/model.md`` §2):

- the closed forms of :func:`centripush.models.platform.platform_limits` — slip-onset
  speed ω_slip (TRO 2008 eq. 7), lift-off speed ω_lift, tipping speed (support moment
  balance, only with ``[platform.geometry]``), the upper speed min(ω_lift, ω_tip), the
  force amplitude F0 (Eq. 1), the blocking force F_b (Fig. 4a) and the max load mass
  m_max (Fig. 4b);
- two properties of the free platform's dynamics, from
  :mod:`centripush.models.hybrid`: the motion-onset speed (the smallest ω with a
  non-zero mean velocity, found by bisection on the free orbit; ``inf`` when the
  platform does not move below lift-off) and the free velocity v_free at the case
  speed (NaN at or past lift-off).

The closed forms are exact; the two dynamic numbers carry the tolerance of their
search (relative 1e-6 on the onset speed, the steady-state test of the free orbit on
v_free).
"""

from __future__ import annotations

from dataclasses import dataclass

from centripush.models.hybrid import free_velocity, motion_onset_speed
from centripush.models.parameters import Case
from centripush.models.platform import platform_limits

__all__ = ["JSON_KEYS", "OperatingLimits", "limits"]

#: the keys of :meth:`OperatingLimits.to_dict`: (key, unit, meaning), in output order
JSON_KEYS: tuple[tuple[str, str, str], ...] = (
    ("slip_onset_speed", "rad/s", "ω_slip: lowest ω at which u can exceed μ_s N (TRO 2008 eq. 7)"),
    (
        "motion_onset_speed",
        "rad/s",
        "lowest ω at which the free platform has a non-zero mean velocity (from the "
        "dynamics); null when it never moves below lift-off",
    ),
    ("liftoff_speed", "rad/s", "ω_lift = sqrt(M_t g / (n m_e r)): N reaches 0 in the cycle"),
    ("blocking_force", "N", "F_b = F0 sqrt(1+μ_s²) − μ_s M_t g at the case speed, clipped at 0"),
    (
        "max_load_mass",
        "kg",
        "m_max = F_b / (μ_o g) at the case speed, clipped at 0; null (unbounded) when μ_o = 0",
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
    tipping_speed: float | None  # rad/s, None without [platform.geometry]
    upper_speed: float  # rad/s, min(lift-off, tipping)
    force_amplitude: float  # N, F0 = n m_e r ω² at the case speed
    blocking_force: float  # N, F_b at the case speed, clipped at 0
    max_load_mass: float  # kg, F_b / (μ_o g), clipped at 0 (inf for μ_o = 0)
    free_velocity: float  # m/s, mean velocity with no load; NaN at or past lift-off

    def to_dict(self) -> dict[str, float]:
        """The JSON of ``centripush limits --json`` (``docs/json.md``), SI units.

        Non-finite values stay floats here; the JSON printer writes them as ``null``.
        """
        return {
            "slip_onset_speed": self.slip_onset_speed,
            "motion_onset_speed": self.motion_onset_speed,
            "liftoff_speed": self.liftoff_speed,
            "blocking_force": self.blocking_force,
            "max_load_mass": self.max_load_mass,
            "free_velocity": self.free_velocity,
        }


def limits(case: Case) -> OperatingLimits:
    """The operating limits of ``case`` at ``case.actuator.speed``."""
    closed = platform_limits(case)
    return OperatingLimits(
        slip_onset_speed=closed.slip_onset_speed,
        motion_onset_speed=motion_onset_speed(case),
        liftoff_speed=closed.liftoff_speed,
        tipping_speed=closed.tipping_speed,
        upper_speed=closed.upper_speed,
        force_amplitude=closed.force_amplitude,
        blocking_force=closed.blocking_force,
        max_load_mass=closed.max_load_mass,
        free_velocity=free_velocity(case),
    )
