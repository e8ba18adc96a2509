"""Validation of a solved orbit and the choice of the tracked force extrema.

A root of the switching equations is an orbit only if it passes the checks of
:func:`admissibility` (one source for numpy and CasADi; compiled once per layout, it is
the warm path's validation): positive segment durations, the stick inequality throughout
every stick, the velocity sign inside every slip, at every slip end the stick condition
(next stick) or the break-away in the opposite direction (next reversal).  The grid
extremes of F_c check that the tracked extrema are the global ones;
:func:`choose_extrema` picks them (slip interior or segment boundary) on a grid clustered
at the segment ends, where a damped slip's force extremum sits.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from centripush.models.backend import array_module, constant_grid, vmax, vmin
from centripush.models.periodic.segments import (
    MODE_NAMES,
    STICK,
    Params,
    slip_state,
    stick_excess,
    stick_margin,
    tolerances,
)
from centripush.models.periodic.switching import Layout, segment_ends

__all__ = ["admissibility", "choose_extrema", "layout_from_orbit", "trace"]

_GRID = 48


#: relative offsets from each end of a segment added to its uniform grid
_END_OFFSETS = np.geomspace(1e-7, 0.5, 40)


#: the grid of one segment on [0, 1]: uniform plus points clustered at both ends.  At a
#: slip end v = 0, so dF_c/dt = b v̇ there: with damping the force extremum sits
#: *inside* the slip at about b/k from the end (dip depth b² |v̇| / 2k), which a uniform
#: grid misses when b/k is small against its step.  Geometric clusters at the ends
#: resolve it, for the choice of the tracked extremum and its validation.
_UNIT_SEGMENT = np.unique(
    np.concatenate([np.linspace(0.0, 1.0, _GRID + 1), _END_OFFSETS, 1.0 - _END_OFFSETS])
)


@dataclass(frozen=True)
class _Trace:
    """F_c and the state on every segment's grid (rows: segments, columns: phases)."""

    theta: np.ndarray  # rad, (n, G) including both ends
    delta: np.ndarray  # m
    v: np.ndarray  # m/s
    force: np.ndarray  # N, k δ + b v


def trace(layout: Layout, x: np.ndarray, p: Params) -> _Trace:
    """δ, v, F_c on every segment's grid at once (the slips in one vectorised call)."""
    n = layout.n
    phis, ys = x[:n], x[n : 2 * n]
    ends = np.asarray(segment_ends(layout, list(phis)), dtype=float)
    th = phis[:, None] + (ends - phis)[:, None] * _UNIT_SEGMENT
    th[:, -1] = ends
    modes = np.asarray(layout.modes, dtype=float)
    d = np.repeat((ys / p.k)[:, None], th.shape[1], axis=1)
    v = np.zeros_like(th)
    slip = modes != STICK
    if np.any(slip):
        d[slip], v[slip], _ = slip_state(
            p.vector(),
            modes[slip, None],
            phis[slip, None],
            ys[slip, None] / p.k,
            0.0,
            (th[slip] - phis[slip, None]) / p.w,
        )
    return _Trace(th, d, v, p.k * d + p.b * v)


def admissibility(layout: Layout, x: Any, p: Any) -> tuple[list[tuple[str, Any]], Any, Any]:
    """The checks that make a root of the switching equations an orbit (numpy or CasADi).

    Returns ([(violation message, margin)], grid max F_c, grid min F_c); a margin > 0 is
    a violation.  Checks: positive segment durations; the stick inequality throughout
    every stick; the velocity sign inside every slip; at every slip end the stick
    condition (next stick) or the break-away in the opposite direction (next reversal).
    The grid extremes of F_c (slip interiors and segment starts) check that the
    tracked extrema are the global ones.  Compiled once per layout
    (:func:`_layout_functions`), it is the warm path's validation; the messages name
    what failed.
    """
    n = layout.n
    xp = array_module(x, p)
    phis = [x[i] for i in range(n)]
    ys = [x[n + i] for i in range(n)]
    ends = segment_ends(layout, phis)
    k, b, w = p[0], p[1], p[2]
    tol_f, tol_v = tolerances(p)
    checks: list[tuple[str, Any]] = []
    highs: list[Any] = list(ys)
    lows: list[Any] = list(ys)
    for i, mode in enumerate(layout.modes):
        span = ends[i] - phis[i]
        checks.append((f"segment {i} ({MODE_NAMES[mode]}) has no duration", 1e-10 - span))
        nxt = layout.modes[(i + 1) % n]
        if mode == STICK:
            th = phis[i] + span * constant_grid(xp, _UNIT_SEGMENT[:-1])
            excess = vmax([stick_excess(p, th, ys[i])]) - tol_f
            checks.append((f"stick {i} breaks before its switching angle", excess))
            continue
        t = span * constant_grid(xp, _UNIT_SEGMENT[1:-1]) / w
        d, v, _ = slip_state(p, float(mode), phis[i], ys[i] / k, 0.0, t)
        force = k * d + b * v
        highs.append(force)
        lows.append(force)
        reverse = vmax([-mode * v]) - tol_v
        checks.append((f"slip {i} ({MODE_NAMES[mode]}) reverses its velocity", reverse))
        yend, th_end = ys[(i + 1) % n], ends[i]
        if nxt == STICK:
            held = stick_excess(p, th_end, yend) - tol_f
            checks.append((f"slip {i} ends where the platform cannot stick", held))
        elif nxt == -mode:
            margin = -stick_margin(p, float(nxt), th_end, yend) - tol_f
            checks.append((f"slip {i} reverses where static friction would hold", margin))
        else:
            checks.append((f"slip {i} is followed by a slip in the same direction", 1.0))
    return checks, vmax(highs), vmin(lows)


def layout_from_orbit(segments: Any, multiple: int, p: Params) -> tuple[Layout, np.ndarray]:
    """Layout and initial guess from an orbit found by shooting."""
    modes = tuple(sg.mode for sg in segments)
    x = [sg.phi0 for sg in segments] + [p.k * sg.delta0 for sg in segments]
    base = Layout(modes, multiple, ("boundary", 0), ("boundary", 0), 0)
    layout, extra = choose_extrema(base, np.array(x), p)
    return layout, np.array(x + extra)


def choose_extrema(base: Layout, x: np.ndarray, p: Params) -> tuple[Layout, list[float]]:
    """Locate the global max/min of F_c (interior of a slip or at a segment boundary)."""
    n = base.n
    tr = trace(base, x[: 2 * n], p)
    ys = x[n : 2 * n]
    picks: list[tuple[str, int]] = []
    extra: list[float] = []
    for sign in (1.0, -1.0):
        best_val, best = sign * np.max(sign * ys), ("boundary", int(np.argmax(sign * ys)))
        best_psi = 0.0
        for j, mode in enumerate(base.modes):
            if mode == STICK or p.b == 0.0:
                continue
            f = tr.force[j]
            idx = int(np.argmax(sign * f[1:-1])) + 1
            if sign * f[idx] > sign * best_val + 1e-14 * p.f0:
                best_val = f[idx]
                best = ("interior", j)
                best_psi = float(tr.theta[j, idx] - x[j])
        picks.append(best)
        if best[0] == "interior":
            extra.append(best_psi)
    deltas = [float(y) for y in ys]
    layout = Layout(base.modes, base.multiple, picks[0], picks[1], int(np.argmin(deltas)))
    return layout, extra
