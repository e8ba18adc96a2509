"""Hybrid simulation of the pushing model: the verification truth (docs/model.md §3, §4, §8).

The platform (M_t), the manipulator (Kelvin–Voigt k, b, unilateral) and the object
(m_o, or a fixed wall) of the paper's Fig. 3b / Eq. 3, with set-valued Coulomb friction
on both bodies, integrated exactly between events (:mod:`.engine`).

Conventions: the platform tip starts at x_M = 0 and the object at x_o = gap, both at
rest (object: ``scenario.object_start_velocity``); δ = x_M − x_o is 0 at first touch.
First contact is the first instant with F_c > 0 (the ``contact_on`` event); τ counts
from it.  With gap 0 the tip touches at t = 0 but pushes only from the platform's first
forward slip (θ = atan μ_s + asin(μ_s M_t g / (F0 √(1+μ_s²))) from rest at θ0 = 0,
under one period), which is also where the periodic model's τ starts.

Default duration (``scenario.duration`` unset, no ``duration`` argument): the run is
extended in steps of 1 s (at least 100 periods) until it is steady (:mod:`.steady`), or
:data:`ADAPTIVE_LIMIT`; a slow attached push still approaching its limit geometrically
goes on up to :data:`SLOW_LIMIT`; no run, adaptive or not, covers more than
:data:`~centripush.models.parameters.MAX_SIMULATED_PERIODS` periods (a ``duration``
beyond is refused: ``ParameterError``, a ``ValueError``).  A run that stops unsteady says
so (``steady_reached`` False and the message; the metrics are then those of its last 20
periods).
"""

from __future__ import annotations

import dataclasses
import math
from collections import OrderedDict
from collections.abc import Callable

import numpy as np

from centripush.models.conventions import split_time_constant
from centripush.models.display import display_value
from centripush.models.hybrid.engine import RunLog, run
from centripush.models.hybrid.modes import (
    IFC,
    VM,
    VO,
    XM,
    XO,
    EventLog,
    Modes,
    System,
    initial_state,
)
from centripush.models.hybrid.result import (
    SegmentLog,
    SimulationResult,
    SimulationStatus,
    SteadyMetrics,
)
from centripush.models.hybrid.steady import (
    STEADY_PERIODS,
    integral_at,
    slow_approach,
    steady_window_test,
    steady_windows,
    time_constant,
)
from centripush.models.parameters import (
    MAX_SIMULATED_PERIODS,
    Case,
    check_duration,
    is_number,
    require_case,
)

__all__ = ["ADAPTIVE_LIMIT", "SLOW_LIMIT", "simulate"]

#: s, the adaptive duration's limit, and its limit for a slow attached push that is
#: still approaching its steady state geometrically (module docstring)
ADAPTIVE_LIMIT = 20.0
SLOW_LIMIT = 200.0


# -- simulate --------------------------------------------------------------------------
def simulate(
    case: Case,
    duration: float | None = None,
    *,
    rtol: float = 1e-9,
    record: bool = True,
    progress: Callable[[float], None] | None = None,
) -> SimulationResult:
    """Simulate the hybrid pushing model of ``case`` exactly (docs/model.md §3).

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
    require_case(case)
    if not (is_number(rtol) and math.isfinite(rtol) and 0 < rtol < 1):
        raise ValueError(f"rtol: must lie in (0, 1), got {rtol!r}")
    sys = _system(case)
    z0, m0 = _start(case, sys)
    T = case.period
    window = STEADY_PERIODS * T
    fixed_length = duration if duration is not None else case.scenario.duration
    if fixed_length is not None:
        t_end = check_duration("duration", fixed_length, T)
        logs = [
            run(
                sys,
                z0,
                m0,
                t_end,
                rtol=rtol,
                forced_times=steady_windows(t_end, T),
                progress=progress,
            )
        ]
    else:
        step = max(1.0, 100 * T)
        cap = MAX_SIMULATED_PERIODS * T  # the adaptive run stops there too (fast motors)
        step = min(step, cap)
        logs = []
        t_now, z_now, m_now = 0.0, z0, m0
        reached = False
        while True:
            t_end = min(t_now + step, cap)
            lg = run(
                sys, z_now, m_now, t_end, t0=t_now, rtol=rtol,
                forced_times=steady_windows(t_end, T), progress=progress,
            )  # fmt: skip
            logs.append(lg)
            if lg.status != "ok":
                break
            t_now, z_now = lg.t_final, lg.z_final
            assert lg.modes_final is not None
            m_now = lg.modes_final
            # the last step holds the three windows the test needs (step >= 100 T)
            t, z, c = lg.arrays()
            if steady_window_test(t, z, c, t_now, window):
                reached = True
                break
            # past the limit, only a slow push still approaching its steady state goes on
            if t_now >= cap * (1 - 1e-12):
                break
            if t_now >= ADAPTIVE_LIMIT * (1 - 1e-12) and (
                t_now >= SLOW_LIMIT * (1 - 1e-12) or not slow_approach(t, z, c, t_now, window)
            ):
                break
        result = _result(case, sys, logs, record)
        if not reached and result.completed:
            d = "n/a" if result.steady is None else f"{result.steady.drift:.2g}"
            result = dataclasses.replace(
                result,
                steady_reached=False,
                message=(
                    f"not steady after {display_value(t_now, 'time')} (last two 20-period "
                    f"means differ by {d} relative): the steady metrics are those of the last "
                    "20 periods"
                ),
            )
        else:
            result = dataclasses.replace(result, steady_reached=reached)
        return result
    return _result(case, sys, logs, record)


class _Systems(OrderedDict[Case, System]):
    """Cases and their systems, newest last; :attr:`newest` is the newest entry (found
    by identity: a case's hash walks all its fields), forgotten by :meth:`clear`."""

    newest: tuple[Case, System] | None = None

    def clear(self) -> None:
        self.newest = None
        super().clear()


#: the systems (mode data, compiled slot tables) of the last cases simulated, newest last
_SYSTEMS = _Systems()
SYSTEM_CACHE_SIZE = 8


def _system(case: Case) -> System:
    """The :class:`System` of ``case``, reused when the same case (equal in every field)
    is simulated again: its per-mode propagator data and the kernel's slot tables are
    built once (they depend on the case alone; a run only fills them lazily)."""
    last = _SYSTEMS.newest
    if last is not None and last[0] is case:  # the very object simulated last: no hash
        return last[1]
    try:
        sys = _SYSTEMS.pop(case)
    except KeyError:
        sys = System(case)
    except TypeError:  # an unhashable case (a field that is a list): no reuse
        return System(case)
    _SYSTEMS[case] = sys
    _SYSTEMS.newest = (case, sys)
    while len(_SYSTEMS) > SYSTEM_CACHE_SIZE:
        _SYSTEMS.popitem(last=False)
    return sys


def _start(case: Case, sys: System) -> tuple[np.ndarray, Modes]:
    """:func:`.modes.initial_state` of ``case``, kept with its system (the runs copy z0)."""
    start = sys.__dict__.get("_initial_state")
    if start is None:
        start = initial_state(case, sys)
        sys.__dict__["_initial_state"] = start
    return start


def _merge(logs: list[RunLog]) -> RunLog:
    """The logs of consecutive runs (the adaptive duration's steps) as one."""
    if len(logs) == 1:
        return logs[0]
    parts = [lg.arrays() for lg in logs]
    merged = RunLog()
    merged.flat = (
        np.concatenate([p[0] for p in parts]),
        np.concatenate([p[1].T for p in parts], axis=1).T,  # columns contiguous
        np.concatenate([p[2] for p in parts]),
    )
    if all(lg.fc is not None for lg in logs):
        merged.fc = np.concatenate([lg.fc for lg in logs if lg.fc is not None])
    segs = [lg.segment_arrays() for lg in logs]
    merged.seg_flat = (
        np.concatenate([s[0] for s in segs]),
        np.concatenate([s[1] for s in segs]),
        np.concatenate([s[2] for s in segs]),
    )
    evs = [lg.events for lg in logs]
    if all(isinstance(e, EventLog) for e in evs):
        merged.events = EventLog.concat([e for e in evs if isinstance(e, EventLog)])
    else:
        merged.events = [e for lg in logs for e in lg.events]
    for lg in logs:
        merged.seg_modes.extend(lg.seg_modes)
        for k, v in lg.counts.items():
            merged.counts[k] = merged.counts.get(k, 0) + v
    last = logs[-1]
    merged.status, merged.message = last.status, last.message
    merged.t_final, merged.z_final, merged.modes_final = (
        last.t_final,
        last.z_final,
        last.modes_final,
    )
    return merged


def _result(case: Case, sys: System, logs: list[RunLog], record: bool) -> SimulationResult:
    log = _merge(logs)
    t, z, c = log.arrays()
    T = case.period
    t_end = log.t_final
    fc = log.fc if log.fc is not None else np.where(c, np.maximum(z @ sys.row_phi, 0.0), 0.0)
    ons = log.event_times("contact_on")
    first = float(ons[0]) if len(ons) else None
    liftoff = log.status == "liftoff"
    window = STEADY_PERIODS * T
    steady: SteadyMetrics | None = None
    tau: float | None = None
    tau_below: float | None = None
    if first is not None and log.status == SimulationStatus.OK and t_end - window >= first:
        # exact samples exist at t_end − window (a forced time of the run)
        # the window's samples: the tail of the (sorted) sample times
        w = slice(int(np.searchsorted(t, t_end - window * (1 + 1e-12), side="left")), None)
        i_a = integral_at(t, z, fc, t_end - window)
        mean = (float(z[-1, IFC]) - i_a) / window
        i_b = integral_at(t, z, fc, t_end - 2 * window) if t_end - 2 * window >= 0 else 0.0
        before = (i_a - i_b) / window
        fmin, fmax = float(fc[w].min()), float(fc[w].max())
        dmin = float((z[w, XM] - z[w, XO]).min())
        steady = SteadyMetrics(
            mean_force=mean,
            ripple=fmax - fmin,
            min_force=fmin,
            min_compression=dmin,
            force_detached=bool(fmin <= 0.0 or not np.all(c[w])),
            geometric_detached=bool(dmin <= 0.0),
            drift=abs(mean - before) / mean if mean > 0 else math.inf,
        )
        # τ (docs/model.md §4) needs a sustained push on a static object: an impulse
        # train (force-detached in the steady window) has no time constant.
        if case.object.fixed and mean > 0 and not steady.force_detached:
            # τ < T: the push settles within one period, no τ (docs/model.md §4)
            tau, tau_below = split_time_constant(time_constant(t, z, fc, first, mean, T), T)
    counts = dict(log.counts)
    counts["samples"] = len(t)
    counts["contact_episodes"] = len(ons)
    seglog = None
    if record:
        t0, t1, z0 = log.segment_arrays()
        seglog = SegmentLog(t0=t0, t1=t1, modes=tuple(log.seg_modes), z0=z0, load=sys.load)
    empty = np.zeros(0)
    return SimulationResult(
        run_status=SimulationStatus(log.status),
        message=log.message or "ok",
        t=t if record else empty,
        x_platform=z[:, XM].copy() if record else empty,
        v_platform=z[:, VM].copy() if record else empty,
        x_object=z[:, XO].copy() if record else empty,
        v_object=z[:, VO].copy() if record else empty,
        contact_force=fc if record else empty,
        events=log.events if isinstance(log.events, EventLog) else tuple(log.events),
        steady=steady,
        time_constant=tau,
        time_constant_below=tau_below,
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
