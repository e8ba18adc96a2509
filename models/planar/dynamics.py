"""Planar dynamics of the platform on three supports: Moreau–Jean time stepping (§12).

Model (docs/model.md §12): pose (X, Y, φ) of the CM in the ground frame, velocity
v = (V_X, V_Y, Ω); M_t (Ẍ, Ÿ) = Σ horizontal forces, I_z φ̈ = Σ yaw moments (Eq. 2,
planar).  Forces: the motors (f_j = m_j r_j ω_j² sin θ_j e_j horizontally, at their
positions), set-valued isotropic Coulomb friction at the three supports with the loads
of :mod:`models.planar.loads`, and the unilateral Kelvin–Voigt needle contact
F_c = max(0, k δ + b δ̇) while δ > 0 (δ the tip's penetration along the face normal)
acting at the tip along the face normal, with Coulomb friction of the tip on the face.

The time step, its friction problem, the loads' fixed point and the tipping test are
:class:`~centripush.models.planar.stepper.Stepper` (the scheme in that module's
docstring); this module runs it: the run's length and step size, the adaptive duration,
the steady window and the sliding-tip tipping speed.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable
from dataclasses import replace

from centripush.models.display import display_value
from centripush.models.parameters import MAX_SIMULATED_PERIODS, check_duration
from centripush.models.planar.case import PlanarCase
from centripush.models.planar.result import PlanarResult, PlanarStatus
from centripush.models.planar.stepper import Stepper
from centripush.models.planar.window import STEADY_DRIFT, steady_window

__all__ = [
    "DEFAULT_STEPS_PER_PERIOD",
    "SLIDING_TIP_DURATION",
    "STEADY_DRIFT",
    "beat_period",
    "default_duration",
    "simulate_planar",
    "tipping_speed_sliding",
]

#: steps per period of the fastest motor (the step is adjusted to fit the common period)
DEFAULT_STEPS_PER_PERIOD = 200
#: s, settling time before the steady window when the duration is not given
SETTLE_FREE = 0.5
SETTLE_PUSH = 1.5
#: s, the longest adaptive run
ADAPTIVE_LIMIT = 20.0


def default_duration(case: PlanarCase) -> float:
    """First run length without a duration [s]: settling time plus the window.

    Settling: 0.5 s for free locomotion, 1.5 s for a push.  :func:`simulate_planar`
    then doubles the run until the means of the last two windows (the mean force of a
    push; the body-frame speed and the yaw rate of free motion) differ by less than
    1e-4 relative, at most 20 s (one run only when the speeds beat slower than that:
    :func:`beat_period`; and at most
    :data:`~centripush.models.parameters.MAX_SIMULATED_PERIODS` periods of the fastest
    motor, the bound of every run; a longer ``duration`` is refused).
    """
    window, _ = steady_window([m.speed for m in case.motors])
    return window + (SETTLE_PUSH if case.push else SETTLE_FREE)


def _step_size(case: PlanarCase, steps_per_period: int) -> float:
    _, tc = steady_window([m.speed for m in case.motors])
    h0 = case.fastest_period / steps_per_period
    if tc is None:
        return h0
    return tc / math.ceil(tc / h0 - 1e-9)


def simulate_planar(
    case: PlanarCase,
    duration: float | None = None,
    *,
    steps_per_period: int = DEFAULT_STEPS_PER_PERIOD,
    held_force: float | None = None,
    progress: Callable[[float], None] | None = None,
) -> PlanarResult:
    """Simulate the planar platform of ``case`` (module docstring).

    Parameters
    ----------
    duration : s; default ``case.scenario.duration``, else :func:`default_duration`.
    steps_per_period : steps per period of the fastest motor (>= 8); the step is
        shortened so that the common period of the motors is a whole number of steps.
    held_force : N; when given the platform is held in place (a clamp) and pressed on
        by a constant needle force of this size along the needle axis: only the support
        loads and the tipping check run (the held-platform tipping test of §12).
    progress : called with the simulated time now and then.
    """
    if steps_per_period < 8:
        raise ValueError(f"steps_per_period: must be >= 8, got {steps_per_period}")
    total = duration if duration is not None else case.scenario.duration
    h = _step_size(case, steps_per_period)
    cap = MAX_SIMULATED_PERIODS * case.fastest_period  # no run covers more
    if total is not None:
        total = check_duration("duration", total, case.fastest_period)
        res = Stepper(case, h, max(1, round(total / h)), held_force, progress).run()
        # a held platform (the tipping test) has no push to settle
        if held_force is None and res.status == PlanarStatus.OK and not res.steady_state_reached:
            return _not_steady(res, total)
        return res
    # adaptive: double the run until the window means are steady (or ADAPTIVE_LIMIT);
    # speeds that beat slower than the longest run cannot settle: one run, not steady
    total = min(default_duration(case), cap)
    beat = beat_period([m.speed for m in case.motors])
    limit = min(ADAPTIVE_LIMIT, cap) if beat <= ADAPTIVE_LIMIT else total
    while True:
        res = Stepper(case, h, max(1, round(total / h)), held_force, progress).run()
        steady = res.steady_state_reached  # the drift test (the duration's own result)
        if res.status != PlanarStatus.OK or steady or total >= limit:
            if res.status == PlanarStatus.OK and not steady:
                out = _not_steady(res, total)
                if beat > ADAPTIVE_LIMIT:
                    out = replace(out, message=out.message + (
                        f"; the motor speeds beat with a period of {beat:.4g} s, longer "
                        f"than the longest adaptive run ({ADAPTIVE_LIMIT:g} s): the window "
                        "means follow the motors' relative phase"))  # fmt: skip
                return replace(out, steady_reached=False)
            return replace(res, steady_reached=steady)
        total = min(2.0 * total, limit)


def beat_period(speeds: list[float]) -> float:
    """2π / (smallest difference of two distinct |ω_j|) [s]: the time over which the
    motors' relative phase turns once when the speeds are incommensurate (a window
    mean drifts on this scale); 0 when every |ω_j| is equal (no beat)."""
    w = sorted({abs(float(s)) for s in speeds})
    if len(w) < 2:
        return 0.0
    _, common = steady_window(list(w))
    if common is not None:  # whole common periods: the window holds every phase
        return 0.0
    return 2.0 * math.pi / min(b - a for a, b in itertools.pairwise(w))


#: s, the run from rest in which :func:`tipping_speed_sliding` looks for tipping ...
SLIDING_TIP_DURATION = 0.2
#: ... or this many periods of the fastest motor if shorter: a fast platform's run stays
#: within the simulated-time cap (MAX_SIMULATED_PERIODS) and a few seconds of stepping
SLIDING_TIP_PERIODS = 200


def tipping_speed_sliding(
    case: PlanarCase, held: float, *, rel_tol: float = 1e-3
) -> tuple[float | None, str | None]:
    """Tipping speed of the free, sliding platform [rad/s] from the dynamics, and the
    support that unloads, or (None, None) when it does not tip below 1.5 ``held``.

    The held platform's tipping speed ``held`` (:func:`models.planar.loads.tipping_speed`,
    a = 0) is a closed form; a sliding platform's loads carry the d'Alembert force
    −M_t a at ``com_height`` (docs/model.md §12), which no closed form follows through
    stick and slip.  Reported: the fastest motor's |ω| (all speeds scaled together, no
    face) at which a run from rest of :data:`SLIDING_TIP_DURATION` s (or
    :data:`SLIDING_TIP_PERIODS` periods of the fastest motor if shorter) stops with status
    ``tipping`` (or ``liftoff``), by bisection to ``rel_tol`` between a speed that does not
    tip and one that does, bracketed from ``held``.
    """
    free = replace(case, push=False)
    wmax = max(abs(m.speed) for m in case.motors)

    def run(w: float) -> PlanarResult:
        s = w / wmax
        c = replace(free, motors=tuple(replace(m, speed=m.speed * s) for m in free.motors))
        return simulate_planar(c, min(SLIDING_TIP_DURATION, SLIDING_TIP_PERIODS * 2 * math.pi / w))

    hi_run = run(held)
    lo, hi = 0.0, held
    if not hi_run.tipping:
        lo = held
        while True:
            hi = lo * 1.1
            if hi > 1.5 * held:
                return None, None
            hi_run = run(hi)
            if hi_run.tipping:
                break
            lo = hi
    else:  # it tips sliding below the held speed: halve down to one that does not
        lo = 0.5 * held
        while (r := run(lo)).tipping:
            hi, hi_run = lo, r  # the support reported is the one of the speed reported
            if lo < 1e-3 * held:
                return lo, r.tipping_support
            lo = 0.5 * lo
    while hi - lo > rel_tol * hi:
        mid = 0.5 * (lo + hi)
        r = run(mid)
        if r.tipping:
            hi, hi_run = mid, r
        else:
            lo = mid
    return hi, hi_run.tipping_support


def _not_steady(res: PlanarResult, total: float) -> PlanarResult:
    """``res``, a complete run whose window means still drift by STEADY_DRIFT or more
    against the window before, as :attr:`PlanarStatus.NOT_STEADY`: as the 1-D
    ``not_steady`` (docs/json.md), the metrics are those of the last window and the JSON's
    ``time_constant`` is null (:meth:`PlanarResult.to_dict`)."""
    m = res.metrics
    assert res.status == PlanarStatus.OK and m is not None
    drift = math.nan if m.drift is None else m.drift
    msg = (f"not steady after {display_value(total, 'time')} (window means drift by "
           f"{drift:.2g} relative): the steady metrics are those of the last window")  # fmt: skip
    return replace(res, status=PlanarStatus.NOT_STEADY, message=msg)


def with_duration(case: PlanarCase, duration: float) -> PlanarCase:
    """A copy of ``case`` with ``scenario.duration`` set [s]."""
    return replace(case, scenario=replace(case.scenario, duration=duration))
