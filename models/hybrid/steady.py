"""The steady-state tests of a hybrid run and its measured time constant.

Steady window: the last :data:`STEADY_PERIODS` periods.  A run is steady
(:func:`steady_window_test`) when, with the tip attached through the window, the
distance of its mean force from the limit — estimated from the last three window means
as a geometric approach (Aitken: Δ r / (1 − r), r the ratio of the last two changes) —
and the last change are both below :data:`STEADY_ATTACHED` relative (a slow push, τ ≫
20 T, needs the estimate: the change between two windows understates the distance by
about τ / 20T; changes that do not shrink count only at rounding level,
:data:`STEADY_ROUNDING`); otherwise (impulse trains, detaching tips) when the last two
means differ by less than :data:`STEADY_DETACHED` relative.  :func:`slow_approach` says
whether a slow attached push is still approaching its limit geometrically.

:func:`time_constant` is the first time the window average of F_c over one period
reaches TAU_FRACTION (63.2 %) of the steady mean force, after first contact
(docs/model.md §4); the run reports one below a period as none (the push settles within
one period, :func:`~centripush.models.conventions.split_time_constant`).
∫F_c dt is a state of the run, so window means are exact at
sampled instants and Hermite-interpolated (I' = F_c) between them.
"""

from __future__ import annotations

import math

import numpy as np

from centripush.models.conventions import TAU_FRACTION
from centripush.models.hybrid import kernel
from centripush.models.hybrid.modes import IFC

__all__ = [
    "STEADY_ATTACHED",
    "STEADY_DETACHED",
    "STEADY_PERIODS",
    "STEADY_ROUNDING",
    "integral_at",
    "slow_approach",
    "steady_window_test",
    "steady_windows",
    "time_constant",
    "time_constant_reference",
]

#: number of periods of the steady window (docs/model.md §8)
STEADY_PERIODS = 20


def steady_windows(t_end: float, period: float) -> tuple[float, ...]:
    """The three window edges before ``t_end`` that the steady test reads [s]."""
    # exact samples at the three window edges the steady test reads (np.interp of ∫F_c
    # between samples is off by ~1e-6 relative: as large as the changes it compares)
    w = STEADY_PERIODS * period
    return (t_end - w, t_end - 2 * w, t_end - 3 * w)


def integral_at(t: np.ndarray, z: np.ndarray, fc: np.ndarray, when: float) -> float:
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


#: relative steady-state tolerances of the adaptive duration (module docstring)
STEADY_ATTACHED = 2e-5
STEADY_DETACHED = 1e-4
#: window-mean changes below this (relative) are rounding, whatever their ratio
STEADY_ROUNDING = 1e-9


def _window_means(
    t: np.ndarray, z: np.ndarray, t_end: float, window: float, count: int
) -> np.ndarray:
    """The mean forces of the last ``count`` windows before t_end, newest first (N; the
    runs sample every window edge exactly: :func:`steady_windows`)."""
    edges = np.interp(t_end - window * np.arange(count + 1), t, z[:, IFC])
    return (edges[:-1] - edges[1:]) / window


def steady_window_test(
    t: np.ndarray, z: np.ndarray, c: np.ndarray, t_end: float, window: float
) -> bool:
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


def slow_approach(t: np.ndarray, z: np.ndarray, c: np.ndarray, t_end: float, window: float) -> bool:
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


def time_constant(
    t: np.ndarray, z: np.ndarray, fc: np.ndarray, first: float, mean: float, period: float
) -> float | None:
    """First t with (1/T)∫_{t−T/2}^{t+T/2} F_c = TAU_FRACTION F̄, minus the first-contact time.

    :func:`time_constant_reference` compiled (:func:`.kernel.tau_crossing`): the scan
    stops at the first sample above the target, its window edges walk with it."""
    if len(t) < 2:
        return None
    ifc = np.ascontiguousarray(z[:, IFC])
    hit = kernel.tau_crossing(t, ifc, np.ascontiguousarray(fc), first, TAU_FRACTION * mean, period)
    return None if math.isnan(hit) else float(hit - first)


def time_constant_reference(
    t: np.ndarray, z: np.ndarray, fc: np.ndarray, first: float, mean: float, period: float
) -> float | None:
    """:func:`time_constant` in numpy (the test oracle): a vectorised scan of the
    centred one-period mean on every sample time after first contact, then bisection
    between the last sample below the target and the first above."""
    target = TAU_FRACTION * mean
    half = 0.5 * period

    def avg(tt: float) -> float:
        hi = integral_at(t, z, fc, tt + half)
        lo = integral_at(t, z, fc, tt - half) if tt - half > t[0] else 0.0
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
    """Vectorised :func:`integral_at`."""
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
