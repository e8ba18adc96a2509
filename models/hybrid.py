"""Hybrid simulation of the pushing model: the verification truth (MODEL.md §3, §4, §8).

The platform (M_t), the manipulator (Kelvin–Voigt k, b, unilateral) and the object
(m_o, or a fixed wall) of the paper's Fig. 3b / Eq. 3, with set-valued Coulomb
friction on both bodies, integrated *exactly* between events (see
:mod:`models.hybrid_engine`: matrix exponentials of the phase-augmented linear
modes, events by bracketing plus safeguarded Newton on smooth event functions).

Public API
----------
- :func:`simulate` → :class:`SimulationResult` (time series, event log, metrics);
- :func:`simulation_json` → the ``simulate`` keys of MODEL.md §8;
- :func:`free_velocity`, :func:`mean_velocity_under_load` (v̄(F)),
  :func:`motion_onset_speed` (from the dynamics, MODEL.md §2);
- :func:`energy_balance` → :class:`EnergyBalance` (physics check of a run).

Conventions: the platform tip starts at x_M = 0 and the object at x_o = gap, both at
rest (object: ``scenario.object_start_velocity``); δ = x_M − x_o is 0 at first touch.
First contact is the first instant with F_c > 0 (the ``contact_on`` event); τ counts
from it.  With gap 0 the tip touches at t = 0 but pushes only from the platform's first
forward slip (θ = atan μ_s + asin(μ_s M_t g / (F0 √(1+μ_s²))) from rest at θ0 = 0,
under one period), which is also where the periodic model's τ starts
(:mod:`models.periodic`, "contact starts at a slip start").

Default duration (``scenario.duration`` unset, no ``duration`` argument): the run is
extended in steps of 1 s (at least 100 periods) until it is steady, or 20 s; a slow
attached push still approaching its limit geometrically at 20 s (τ of several seconds,
very soft springs) goes on up to 200 s.  A run that stops unsteady says so
(``steady_reached`` False and the message; the metrics are then those of its last 20
periods).  Steady:
with the tip attached through the last 20 periods, the distance of their mean force
from the limit, estimated from the last three 20-period means as a geometric
approach (Aitken: Δ r / (1 − r), r the ratio of the last two changes), and the last
change are both below 2e-5 relative (a slow push, τ ≫ 20 T, needs it: the change
between two windows understates the distance by about τ / 20T; changes that do not shrink
count only at rounding level, 1e-9); otherwise (impulse
trains, detaching tips) the last two means differ by less than 1e-4 relative.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from centripush.models.hybrid_engine import (
    COS,
    FIXED,
    IFC,
    NZ,
    ONE,
    SIN,
    SLIP_M,
    SLIP_P,
    STICK,
    VM,
    VO,
    XM,
    XO,
    Event,
    Modes,
    RunLog,
    System,
    expm,
    run,
)
from centripush.models.parameters import Case, G
from centripush.models.platform import liftoff_speed, slip_onset_speed

__all__ = [
    "EnergyBalance",
    "Event",
    "Modes",
    "SimulationResult",
    "SteadyMetrics",
    "energy_balance",
    "free_velocity",
    "mean_velocity_under_load",
    "motion_onset_speed",
    "simulate",
    "simulation_json",
]

#: number of periods of the steady window (MODEL.md §8)
STEADY_PERIODS = 20


@dataclass(frozen=True)
class SteadyMetrics:
    """Contact-force metrics over the last 20 periods of a run (MODEL.md §4, §8)."""

    mean_force: float  # N, F̄ = (1/20T) ∫ F_c dt (exact: ∫F_c is a state)
    ripple: float  # N, max F_c − min F_c (extrema located exactly)
    min_force: float  # N, min F_c (force-detachment margin)
    min_compression: float  # m, min δ (geometric-detachment margin, Eq. 5)
    force_detached: bool  # F_c reached 0 in the window
    geometric_detached: bool  # δ <= 0 somewhere in the window
    drift: float  # –, |F̄ − F̄_prev| / F̄ against the 20 periods before (steadiness)


@dataclass(frozen=True)
class SimulationResult:
    """Result of :func:`simulate`.  Arrays are empty when ``record=False``."""

    status: str  # "ok" | "liftoff" | "zeno" | "stalled"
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


@dataclass(frozen=True)
class SegmentLog:
    """The exact segments of a run: start/end times, modes and start states."""

    t0: np.ndarray  # s
    t1: np.ndarray  # s
    modes: tuple[Modes, ...]
    z0: np.ndarray  # (n, 8) augmented states
    load: float  # N


# -- set-up ----------------------------------------------------------------------------
def _initial(case: Case, sys: System) -> tuple[np.ndarray, Modes]:
    z = np.zeros(NZ)
    z[XO] = case.scenario.gap
    z[ONE] = 1.0
    z[SIN] = math.sin(case.actuator.phase)
    z[COS] = math.cos(case.actuator.phase)
    p = sys.platform_mode_at_rest(z, False)
    if sys.fixed:
        q = FIXED
    else:
        v0 = case.scenario.object_start_velocity
        z[VO] = v0
        q = SLIP_P if v0 > 0 else SLIP_M if v0 < 0 else STICK
    return z, Modes(p, q, False)


def _check_duration(duration: float) -> float:
    d = float(duration)
    if not math.isfinite(d) or d <= 0.0:
        raise ValueError(f"duration: must be a finite number > 0, got {duration!r}")
    return d


# -- simulate --------------------------------------------------------------------------
def simulate(
    case: Case,
    duration: float | None = None,
    *,
    rtol: float = 1e-9,
    record: bool = True,
    progress: Callable[[float], None] | None = None,
) -> SimulationResult:
    """Simulate the hybrid pushing model of ``case`` exactly (MODEL.md §3).

    Parameters
    ----------
    case : the case (platform, actuator, manipulator, object, scenario).
    duration : s; default ``case.scenario.duration``, else adaptive (module docstring).
    rtol : event-time tolerance relative to the period T (event times to rtol·T).
    record : keep the time series (False: metrics only, arrays empty).
    progress : called with the simulated time now and then.

    Returns
    -------
    SimulationResult; ``status`` "liftoff" when N reaches 0 (the run stops there),
    "zeno" on a Zeno-like event cascade, "stalled" past the event budget.
    """
    if not (math.isfinite(rtol) and 0 < rtol < 1):
        raise ValueError(f"rtol: must lie in (0, 1), got {rtol!r}")
    sys = System(case)
    z0, m0 = _initial(case, sys)
    T = case.period
    window = STEADY_PERIODS * T
    fixed_length = duration if duration is not None else case.scenario.duration
    if fixed_length is not None:
        t_end = _check_duration(fixed_length)
        logs = [
            run(sys, z0, m0, t_end, rtol=rtol, forced_times=_windows(t_end, T), progress=progress)
        ]
    else:
        step = max(1.0, 100 * T)
        logs = []
        t_now, z_now, m_now = 0.0, z0, m0
        reached = False
        while True:
            t_end = t_now + step
            lg = run(
                sys, z_now, m_now, t_end, t0=t_now, rtol=rtol,
                forced_times=_windows(t_end, T), progress=progress,
            )  # fmt: skip
            logs.append(lg)
            if lg.status != "ok":
                break
            t_now, z_now = lg.t_final, lg.z_final
            assert lg.modes_final is not None
            m_now = lg.modes_final
            # the last step holds the three windows the test needs (step >= 100 T)
            t, z, c = lg.arrays()
            if _steady(t, z, c, t_now, window):
                reached = True
                break
            # past the limit, only a slow push still approaching its steady state goes on
            if t_now >= ADAPTIVE_LIMIT * (1 - 1e-12) and (
                t_now >= SLOW_LIMIT * (1 - 1e-12) or not _slow_approach(t, z, c, t_now, window)
            ):
                break
        result = _result(case, sys, logs, record)
        if not reached and result.status == "ok":
            d = "n/a" if result.steady is None else f"{result.steady.drift:.2g}"
            result = dataclasses.replace(
                result,
                steady_reached=False,
                message=(
                    f"not steady after {t_now:.4g} s (last two 20-period means differ by "
                    f"{d} relative): the steady metrics are those of the last 20 periods"
                ),
            )
        else:
            result = dataclasses.replace(result, steady_reached=reached)
        return result
    return _result(case, sys, logs, record)


def _windows(t_end: float, period: float) -> tuple[float, ...]:
    # exact samples at the three window edges the steady test reads (np.interp of ∫F_c
    # between samples is off by ~1e-6 relative: as large as the changes it compares)
    w = STEADY_PERIODS * period
    return (t_end - w, t_end - 2 * w, t_end - 3 * w)


def _merge(logs: list[RunLog]) -> tuple[np.ndarray, np.ndarray, np.ndarray, RunLog]:
    if len(logs) == 1:
        t, z, c = logs[0].arrays()
        return t, z, c, logs[0]
    parts = [lg.arrays() for lg in logs]
    t = np.concatenate([p[0] for p in parts])
    z = np.concatenate([p[1] for p in parts])
    c = np.concatenate([p[2] for p in parts])
    merged = RunLog()
    for lg in logs:
        merged.events.extend(lg.events)
        merged.seg_t0.extend(lg.seg_t0)
        merged.seg_t1.extend(lg.seg_t1)
        merged.seg_modes.extend(lg.seg_modes)
        merged.seg_z0.extend(lg.seg_z0)
        for k, v in lg.counts.items():
            merged.counts[k] = merged.counts.get(k, 0) + v
    last = logs[-1]
    merged.status, merged.message = last.status, last.message
    merged.t_final, merged.z_final, merged.modes_final = (
        last.t_final,
        last.z_final,
        last.modes_final,
    )
    return t, z, c, merged


def _integral_at(t: np.ndarray, z: np.ndarray, fc: np.ndarray, when: float) -> float:
    """∫F_c dt at time ``when`` by cubic Hermite interpolation (I' = F_c) of the samples."""
    j = int(np.searchsorted(t, when, side="right")) - 1
    j = min(max(j, 0), len(t) - 2)
    t0, t1 = t[j], t[j + 1]
    if t1 <= t0 or when <= t0:
        return float(z[j, IFC])
    if when >= t1:
        return float(z[j + 1, IFC])
    h = t1 - t0
    s = (when - t0) / h
    i0, i1 = z[j, IFC], z[j + 1, IFC]
    d0, d1 = fc[j] * h, fc[j + 1] * h
    h00 = 2 * s**3 - 3 * s**2 + 1
    h10 = s**3 - 2 * s**2 + s
    h01 = -2 * s**3 + 3 * s**2
    h11 = s**3 - s**2
    return float(h00 * i0 + h10 * d0 + h01 * i1 + h11 * d1)


#: steady-state tolerances of the adaptive duration (module docstring)
STEADY_ATTACHED = 2e-5
STEADY_DETACHED = 1e-4
#: window-mean changes below this (relative) are rounding, whatever their ratio
STEADY_ROUNDING = 1e-9
#: s, the adaptive duration's limit, and its limit for a slow attached push that is
#: still approaching its steady state geometrically (module docstring)
ADAPTIVE_LIMIT = 20.0
SLOW_LIMIT = 200.0


def _window_means(
    t: np.ndarray, z: np.ndarray, t_end: float, window: float, count: int
) -> np.ndarray:
    """The mean forces of the last ``count`` windows before t_end, newest first (N; the
    runs sample every window edge exactly: :func:`_windows`)."""
    edges = np.interp(t_end - window * np.arange(count + 1), t, z[:, IFC])
    return (edges[:-1] - edges[1:]) / window


def _steady(t: np.ndarray, z: np.ndarray, c: np.ndarray, t_end: float, window: float) -> bool:
    """Is the run steady at ``t_end``?  (the adaptive-duration test, module docstring)"""
    count = min(3, int(t_end / window))
    if count < 2:
        return False
    means = _window_means(t, z, t_end, window, count)
    if means[0] <= 0:
        return False
    drift = abs(means[0] - means[1]) / means[0]
    attached = bool(np.all(c[t >= t_end - window]))
    if not attached or count < 3:
        return bool(drift < STEADY_DETACHED)
    d_now, d_before = means[0] - means[1], means[1] - means[2]
    r = d_now / d_before if d_before != 0.0 else math.inf
    if 0.0 < r < 1.0:  # geometric approach: the distance left is Δ r / (1 − r)
        remaining = max(abs(d_now), abs(d_now) * r / (1.0 - r))
    elif -1.0 < r <= 0.0:  # alternating approach: within the last change
        remaining = abs(d_now)
    else:  # not (yet) shrinking: steady only at rounding level
        remaining = abs(d_now) if abs(d_now) < STEADY_ROUNDING * means[0] else math.inf
    return bool(drift < STEADY_ATTACHED and remaining < STEADY_ATTACHED * means[0])


def _slow_approach(
    t: np.ndarray, z: np.ndarray, c: np.ndarray, t_end: float, window: float
) -> bool:
    """A slow attached push still on its way: the tip attached through the last three
    20-period windows and their means approaching a limit geometrically (the ratio of
    the last two changes in (0, 1))."""
    if int(t_end / window) < 3:
        return False
    means = _window_means(t, z, t_end, window, 3)
    if means[0] <= 0 or not bool(np.all(c[t >= t_end - 3 * window])):
        return False
    d_now, d_before = means[0] - means[1], means[1] - means[2]
    return d_before != 0.0 and 0.0 < d_now / d_before < 1.0


def _result(case: Case, sys: System, logs: list[RunLog], record: bool) -> SimulationResult:
    t, z, c, log = _merge(logs)
    T = case.period
    t_end = log.t_final
    phi = z @ sys.row_phi
    fc = np.where(c, np.maximum(phi, 0.0), 0.0)
    delta = z[:, XM] - z[:, XO]
    ons = [float(e.time) for e in log.events if e.kind == "contact_on"]
    first = ons[0] if ons else None
    liftoff = log.status == "liftoff"
    window = STEADY_PERIODS * T
    steady: SteadyMetrics | None = None
    tau: float | None = None
    if first is not None and not liftoff and t_end - window >= first:
        # exact samples exist at t_end − window (a forced time of the run)
        w = t >= t_end - window * (1 + 1e-12)
        i_a = _integral_at(t, z, fc, t_end - window)
        mean = (float(z[-1, IFC]) - i_a) / window
        i_b = _integral_at(t, z, fc, t_end - 2 * window) if t_end - 2 * window >= 0 else 0.0
        before = (i_a - i_b) / window
        fmin, fmax = float(fc[w].min()), float(fc[w].max())
        dmin = float(delta[w].min())
        steady = SteadyMetrics(
            mean_force=mean,
            ripple=fmax - fmin,
            min_force=fmin,
            min_compression=dmin,
            force_detached=bool(fmin <= 0.0 or not np.all(c[w])),
            geometric_detached=bool(dmin <= 0.0),
            drift=abs(mean - before) / mean if mean > 0 else math.inf,
        )
        # τ (MODEL.md §4) needs a sustained push on a static object: an impulse
        # train (force-detached in the steady window) has no time constant.
        if case.object.fixed and mean > 0 and not steady.force_detached:
            tau = _time_constant(t, z, fc, first, mean, T)
    counts = dict(log.counts)
    counts["samples"] = len(t)
    counts["contact_episodes"] = len(ons)
    seglog = None
    if record:
        seglog = SegmentLog(
            t0=np.array(log.seg_t0),
            t1=np.array(log.seg_t1),
            modes=tuple(log.seg_modes),
            z0=np.array(log.seg_z0),
            load=sys.load,
        )
    empty = np.zeros(0)
    return SimulationResult(
        status=log.status,
        message=log.message or "ok",
        t=t if record else empty,
        x_platform=z[:, XM].copy() if record else empty,
        v_platform=z[:, VM].copy() if record else empty,
        x_object=z[:, XO].copy() if record else empty,
        v_object=z[:, VO].copy() if record else empty,
        contact_force=fc if record else empty,
        events=tuple(log.events),
        steady=steady,
        time_constant=tau,
        peak_contact_force=float(fc.max()) if len(fc) else 0.0,
        contact_episodes=len(ons),
        first_contact_time=first,
        liftoff=liftoff,
        platform_displacement=float(log.z_final[XM]),
        object_displacement=float(log.z_final[XO] - case.scenario.gap),
        duration=t_end,
        counts=counts,
        segments=seglog,
    )


def _time_constant(
    t: np.ndarray, z: np.ndarray, fc: np.ndarray, first: float, mean: float, period: float
) -> float | None:
    """First t with (1/T)∫_{t−T/2}^{t+T/2} F_c = 0.632 F̄, minus the first-contact time."""
    target = (1.0 - math.exp(-1.0)) * mean
    half = 0.5 * period

    def avg(tt: float) -> float:
        hi = _integral_at(t, z, fc, tt + half)
        lo = _integral_at(t, z, fc, tt - half) if tt - half > t[0] else 0.0
        return (hi - lo) / period

    # coarse scan on the sample times, then bisection
    ts = t[(t >= first) & (t <= t[-1] - half)]
    if len(ts) == 0:
        return None
    i_hi = _integral_at_many(t, z, fc, ts + half)
    i_lo = np.where(ts - half > t[0], _integral_at_many(t, z, fc, ts - half), 0.0)
    a = (i_hi - i_lo) / period
    above = np.flatnonzero(a >= target)
    if len(above) == 0:
        return None
    j = int(above[0])
    if j == 0:
        return float(ts[0] - first)
    lo, hi = float(ts[j - 1]), float(ts[j])
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        if avg(mid) >= target:
            hi = mid
        else:
            lo = mid
        if hi - lo < 1e-12 * period:
            break
    return float(hi - first)


def _integral_at_many(t: np.ndarray, z: np.ndarray, fc: np.ndarray, when: np.ndarray) -> np.ndarray:
    """Vectorised :func:`_integral_at`."""
    j = np.clip(np.searchsorted(t, when, side="right") - 1, 0, len(t) - 2)
    t0, t1 = t[j], t[j + 1]
    h = np.where(t1 > t0, t1 - t0, 1.0)
    s = np.clip((when - t0) / h, 0.0, 1.0)
    s = np.where(t1 > t0, s, 0.0)
    i0, i1 = z[j, IFC], z[j + 1, IFC]
    d0, d1 = fc[j] * h, fc[j + 1] * h
    return (
        (2 * s**3 - 3 * s**2 + 1) * i0
        + (s**3 - 2 * s**2 + s) * d0
        + (-2 * s**3 + 3 * s**2) * i1
        + (s**3 - s**2) * d1
    )


def simulation_json(result: SimulationResult) -> dict[str, Any]:
    """The ``simulate`` keys of MODEL.md §8 (SI units)."""
    s = result.steady
    return {
        "peak_contact_force": result.peak_contact_force,
        "contact_episodes": result.contact_episodes,
        "first_contact_time": result.first_contact_time,
        "liftoff": result.liftoff,
        "platform_displacement": result.platform_displacement,
        "object_displacement": result.object_displacement,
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
        "time_constant": result.time_constant,
    }


# -- the platform alone: free velocity, v̄(F), motion onset -------------------------------
def mean_velocity_under_load(
    case: Case, force: float, *, max_periods: int = 400, rtol: float = 1e-10
) -> float:
    """Steady mean velocity v̄(F) [m/s] of the platform under a constant opposing force F.

    The platform alone (no object, no manipulator), M_t v̇ = u − F − f (MODEL.md §4),
    marched period by period until the displacement per period repeats to 1e-10
    relative (the orbit is periodic after its first stick phase).
    """
    if not math.isfinite(force):
        raise ValueError(f"force: must be finite, got {force!r}")
    if case.force_amplitude >= case.total_mass * G:
        raise ValueError(
            f"actuator.speed: {case.actuator.speed} rad/s is at or past lift-off "
            f"({float(liftoff_speed(case.total_mass, case.actuator.unbalance)):.1f} rad/s)"
        )
    sys = System(case, load=float(force), with_object=False)
    z, m = _initial(case, sys)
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
    """
    if case.force_amplitude >= case.total_mass * G:
        return math.nan
    return mean_velocity_under_load(case, 0.0)


def motion_onset_speed(case: Case, *, rel_tol: float = 1e-6) -> float:
    """The smallest ω at which the free platform has a non-zero mean velocity [rad/s].

    Found from the dynamics by bisection between the slip-onset speed ω_slip (TRO 2008
    eq. 7, with μ_s) and the lift-off speed on "|v̄_free| > 1e-9 · F0/(M_t ω)".

    What the dynamics show: with μ_s = μ the forward slip (from stick, around
    θ = π/2 + atan μ) and the backward slip (around θ = 3π/2 − atan μ) are exact
    phase-shifted mirror images — the backward drive −F0 sin θ − μN(θ) equals the
    forward drive F0 sin θ − μN(θ) shifted by 2(π/2 + atan μ) — so while each slip
    starts from stick their displacements cancel and v̄ = 0 exactly.  Net motion
    starts only when a slip phase no longer ends in stick before the next threshold
    crossing: motion onset is *above* ω_slip (paper platform: about 8xx vs 701 rad/s;
    the bundled test measures it).  With μ_s > μ the mirror symmetry is broken and
    the onset falls to ω_slip.
    """
    mt, ub = case.total_mass, case.actuator.unbalance
    lo = float(slip_onset_speed(mt, ub, case.platform.mu_s))
    hi = float(liftoff_speed(mt, ub)) * (1 - 1e-9)
    from centripush.models.parameters import replace_dotted

    def moving(w: float) -> bool:
        c = replace_dotted(case, {"actuator.speed": w})
        v = mean_velocity_under_load(c, 0.0, max_periods=200)
        return abs(v) > 1e-9 * c.force_amplitude / (mt * w)

    if moving(lo * (1 + 1e-9)):
        return lo
    if not moving(hi):
        return math.inf
    while hi - lo > rel_tol * hi:
        mid = 0.5 * (lo + hi)
        if moving(mid):
            hi = mid
        else:
            lo = mid
    return hi


# -- energy balance ----------------------------------------------------------------------
@dataclass(frozen=True)
class EnergyBalance:
    """Energy books of a run [J]: W_act = D_fric + D_damp + W_load + ΔE + E_jump + residual."""

    actuation_work: float  # J, ∫ u v_M dt
    platform_friction: float  # J, ∫ μ N |v_M| dt
    object_friction: float  # J, ∫ μ_o m_o g |v_o| dt
    damper: float  # J, ∫ b δ̇² dt over contact
    load_work: float  # J, ∫ F v_M dt (mean_velocity_under_load only)
    kinetic_change: float  # J, Δ(½ M_t v_M² + ½ m_o v_o²)
    spring_change: float  # J, Δ(½ k δ², counted only while in contact)
    detachment_loss: float  # J, ½kδ² dropped at force detachments minus that picked up
    residual: float  # J, W_act minus everything else

    @property
    def relative_residual(self) -> float:
        return abs(self.residual) / max(abs(self.actuation_work), 1e-300)


_GL_X, _GL_W = np.polynomial.legendre.leggauss(8)


def energy_balance(case: Case, result: SimulationResult) -> EnergyBalance:
    """Close the energy books of a recorded run by Gauss–Legendre quadrature.

    Powers are evaluated on the exact segment solutions (8 nodes per grid step).  The
    spring energy ½kδ² is counted only while in contact: the force law sets F_c = 0 when
    kδ + bδ̇ <= 0 even if δ > 0 (force detachment), and the energy then stored in the
    spring leaves the books at that instant.  It is booked as ``detachment_loss`` (and a
    re-contact at δ > 0 brings ½kδ² back in, with the opposite sign).
    """
    seg = result.segments
    if seg is None:
        raise ValueError("energy_balance needs a recorded run (simulate(..., record=True))")
    sys = System(case, load=seg.load)
    k, b = sys.k, sys.b
    w_act = d_fm = d_fo = d_damp = w_load = 0.0
    node = 0.5 * (_GL_X + 1.0)
    for t0, t1, m, z0 in zip(seg.t0, seg.t1, seg.modes, seg.z0, strict=True):
        length = t1 - t0
        if length <= 0:
            continue
        d = sys.mode_data(m)
        npieces = max(1, math.ceil(length / d.h - 1e-9))
        hp = length / npieces
        nodes = np.stack([expm(d.a * (hp * x)) for x in node])  # (8, NZ, NZ)
        step = expm(d.a * hp)
        z = z0.copy()
        for _ in range(npieces):
            zn = nodes @ z  # (8, NZ)
            wq = 0.5 * hp * _GL_W
            vm, vo = zn[:, VM], zn[:, VO]
            u = sys.f0 * zn[:, SIN]
            n = zn @ sys.row_n
            w_act += float(wq @ (u * vm))
            if m.platform != STICK:
                d_fm += float(wq @ (sys.mu * n * np.abs(vm)))
            if m.object in (SLIP_P, SLIP_M):
                d_fo += float(wq @ (sys.fo * np.abs(vo)))
            if m.contact:
                dd = zn @ sys.row_ddelta
                d_damp += float(wq @ (b * dd * dd))
            w_load += float(wq @ (seg.load * vm))
            z = step @ z
    # energies at the start and the end, and the jumps at contact switches
    z_first = seg.z0[0]
    last_m = seg.modes[-1]
    d_last = sys.mode_data(last_m)
    z_last = expm(d_last.a * (seg.t1[-1] - seg.t0[-1])) @ seg.z0[-1]

    def kinetic(zz: np.ndarray) -> float:
        return 0.5 * sys.mt * zz[VM] ** 2 + 0.5 * sys.mo * zz[VO] ** 2

    def spring(zz: np.ndarray, contact: bool) -> float:
        dl = zz[XM] - zz[XO]
        return 0.5 * k * dl * dl if contact else 0.0

    jump = 0.0
    for ev in result.events:
        if ev.modes_before.contact == ev.modes_after.contact:
            continue
        i = int(np.searchsorted(seg.t0, ev.time, side="left"))
        i = min(i, len(seg.t0) - 1)
        zz = seg.z0[i]  # the state at the start of the segment after the event
        e = spring(zz, True)
        jump += e if ev.modes_before.contact else -e
    d_kin = kinetic(z_last) - kinetic(z_first)
    d_spr = spring(z_last, last_m.contact) - spring(z_first, seg.modes[0].contact)
    residual = w_act - (d_fm + d_fo + d_damp + w_load + d_kin + d_spr + jump)
    return EnergyBalance(
        actuation_work=w_act,
        platform_friction=d_fm,
        object_friction=d_fo,
        damper=d_damp,
        load_work=w_load,
        kinetic_change=float(d_kin),
        spring_change=float(d_spr),
        detachment_loss=float(jump),
        residual=float(residual),
    )
