"""The platform alone: its mean velocity under a constant load, free velocity and the
motion onset, from the hybrid dynamics (docs/model.md §2, §4).

The platform is simulated without object and manipulator (:mod:`.engine`), period by
period, until its displacement per period repeats; the motion onset is the smallest
speed at which the free platform's mean velocity exceeds rounding
(:func:`~centripush.models.conventions.moving_threshold`).
"""

from __future__ import annotations

import math

import numpy as np

from centripush.models.conventions import moving_threshold
from centripush.models.hybrid.engine import run
from centripush.models.hybrid.modes import (
    XM,
    XO,
    System,
    initial_state,
)
from centripush.models.parameters import Case, G, replace_dotted
from centripush.models.platform import liftoff_speed, slip_onset_speed

__all__ = ["MAX_BISECTIONS", "free_velocity", "mean_velocity_under_load", "motion_onset_speed"]

#: bisection steps of :func:`motion_onset_speed`: the bracket [ω_slip, ω_lift] shrinks
#: by 2^-60 ≈ 1e-18, below any ``rel_tol`` a float can resolve, so the limit is never
#: what ends a search with a meaningful tolerance
MAX_BISECTIONS = 60


def mean_velocity_under_load(
    case: Case, force: float, *, max_periods: int = 400, rtol: float = 1e-10
) -> float:
    """Steady mean velocity v̄(F) [m/s] of the platform under a constant opposing force F.

    The platform alone (no object, no manipulator), M_t v̇ = u − F − f (docs/model.md §4),
    marched period by period until the displacement per period repeats to 1e-10
    relative (the orbit is periodic after its first stick phase), at most
    ``max_periods`` periods: past them the last period's mean velocity is returned
    (an orbit that has not repeated by then drifts by less than the difference of the
    last two periods).
    """
    if not math.isfinite(force):
        raise ValueError(f"force: must be finite, got {force!r}")
    if case.force_amplitude >= case.total_mass * G:
        raise ValueError(
            f"actuator.speed: {case.actuator.speed} rad/s is at or past lift-off "
            f"({float(liftoff_speed(case.total_mass, case.actuator.unbalance)):.1f} rad/s)"
        )
    sys = System(case, load=float(force), with_object=False)
    z, m = initial_state(case, sys)
    z[XO] = 0.0
    T = case.period
    vscale = case.force_amplitude / (case.total_mass * case.actuator.speed)  # m/s
    t = 0.0
    prev: float | None = None
    block = 5
    for _ in range(max_periods // block):
        times = tuple(t + k * T for k in range(1, block))
        lg = run(sys, z, m, t + block * T, t0=t, rtol=rtol, forced_times=times)
        tt, zz, _ = lg.arrays()
        x_a = float(np.interp(t + (block - 1) * T, tt, zz[:, XM]))
        disp = float(lg.z_final[XM]) - x_a
        t, z = lg.t_final, lg.z_final
        assert lg.modes_final is not None
        m = lg.modes_final
        if prev is not None and abs(disp - prev) <= 1e-10 * abs(disp) + 1e-14 * vscale * T:
            return disp / T
        prev = disp
    assert prev is not None
    return prev / T


def free_velocity(case: Case) -> float:
    """Steady mean velocity of the free platform (no contact) [m/s] at the case speed.

    NaN at or past lift-off (F0 >= M_t g): there is no free orbit on the ground.
    Exactly 0 below the slip-onset speed (no simulation: the platform never slides).
    """
    if case.force_amplitude >= case.total_mass * G:
        return math.nan
    if _never_slips(case):
        return 0.0
    return mean_velocity_under_load(case, 0.0)


def _never_slips(case: Case) -> bool:
    """Below the slip-onset speed |u| <= μ_s N at every θ: the platform sticks for ever.

    Exact (no simulation), so a speed far below onset (ω = 1e-9 rad/s, a period of
    years) costs nothing; the mean velocity there is exactly 0.
    """
    mt, ub = case.total_mass, case.actuator.unbalance
    return case.actuator.speed < float(slip_onset_speed(mt, ub, case.platform.mu_s))


def motion_onset_speed(case: Case, *, rel_tol: float = 1e-6) -> float:
    """The smallest ω at which the free platform has a non-zero mean velocity [rad/s].

    Found from the dynamics by bisection between the slip-onset speed ω_slip (TRO 2008
    eq. 7, with μ_s) and the lift-off speed on "|v̄_free| > 1e-9 · F0/(M_t ω)"
    (:func:`~centripush.models.conventions.moving_threshold`).

    What the dynamics show: with μ_s = μ the forward slip (from stick, around
    θ = π/2 + atan μ) and the backward slip (around θ = 3π/2 − atan μ) are exact
    phase-shifted mirror images — the backward drive −F0 sin θ − μN(θ) equals the
    forward drive F0 sin θ − μN(θ) shifted by 2(π/2 + atan μ) — so while each slip
    starts from stick their displacements cancel and v̄ = 0 exactly.  Net motion
    starts only when a slip phase no longer ends in stick before the next threshold
    crossing: motion onset is *above* ω_slip.  With μ_s > μ the mirror symmetry is
    broken and the onset falls to ω_slip.
    """
    mt, ub = case.total_mass, case.actuator.unbalance
    lo = float(slip_onset_speed(mt, ub, case.platform.mu_s))
    hi = float(liftoff_speed(mt, ub)) * (1 - 1e-9)

    def moving(w: float) -> bool:
        c = replace_dotted(case, {"actuator.speed": w})
        v = mean_velocity_under_load(c, 0.0, max_periods=200)
        return abs(v) > moving_threshold(c.actuator.unbalance, w, mt)

    if not lo * (1 + 1e-9) < hi:
        return math.inf  # μ_s so large that ω_slip is lift-off to rounding: no window
    if moving(lo * (1 + 1e-9)):
        return lo
    if not moving(hi):
        return math.inf
    for _ in range(MAX_BISECTIONS):
        if hi - lo <= rel_tol * hi:
            break
        mid = 0.5 * (lo + hi)
        if moving(mid):
            hi = mid
        else:
            lo = mid
    return hi
