"""The switching equations of one mode sequence and the orbit metrics they fix
(docs/model.md §4; numpy or CasADi).

A :class:`Layout` names what the rootfinder solves for: the start phase φ_i and spring
force y_i = k δ_i of every segment, plus the phase of each force extremum tracked inside
a slip.  :func:`switching_residuals` are the equations of a periodic orbit with that
sequence (a stick keeps its spring force and ends where its stick condition fails; a slip
ends at v = 0 with the next segment's spring force; a tracked interior extremum has
dF_c/dt = 0).  :func:`orbit_metrics` are the metrics of :data:`ORBIT_METRICS` as
expressions of the solution: the mean force from the momentum balance (over a slip
between two zeros of v the impulse of F_c equals that of u − f, over a stick it is
k δ Δt), the extrema, min δ, and the RMS ripple (exact on sticks, Gauss–Legendre on
slips).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from centripush.models.periodic.segments import (
    STICK,
    TWO_PI,
    slip_impulse,
    slip_state,
    stick_margin,
)

__all__ = ["ORBIT_METRICS", "Layout", "orbit_metrics", "segment_ends", "switching_residuals"]

#: Gauss–Legendre nodes per slip of the RMS ripple (as Python floats: a numpy scalar
#: times a CasADi symbol goes through numpy's slow dispatch)
_RMS_X, _RMS_W = (v.tolist() for v in np.polynomial.legendre.leggauss(10))
#: the metrics of :func:`orbit_metrics`, in the order of its values
ORBIT_METRICS = (
    "mean_force",
    "ripple",
    "min_force",
    "min_compression",
    "max_force",
    "rms_ripple",
)


@dataclass(frozen=True)
class Layout:
    """What the rootfinder solves for: one mode sequence and its tracked extrema."""

    modes: tuple[int, ...]
    multiple: int
    max_at: tuple[str, int]  # ("interior", slip segment j) or ("boundary", i: y_i)
    min_at: tuple[str, int]
    dmin_index: int  # i of min δ = y_i / k (δ is monotone in every slip)

    @property
    def n(self) -> int:
        return len(self.modes)

    @property
    def size(self) -> int:
        return 2 * self.n + (self.max_at[0] == "interior") + (self.min_at[0] == "interior")


def segment_ends(layout: Layout, phis: Any) -> list[Any]:
    n = layout.n
    return [phis[i + 1] if i + 1 < n else phis[0] + TWO_PI * layout.multiple for i in range(n)]


def _extremum_slot(layout: Layout, which: str) -> int:
    slot = 2 * layout.n
    if which == "min" and layout.max_at[0] == "interior":
        slot += 1
    return slot


def switching_residuals(layout: Layout, x: Any, p: Any) -> list[Any]:
    n = layout.n
    phis = [x[i] for i in range(n)]
    ys = [x[n + i] for i in range(n)]
    ends = segment_ends(layout, phis)
    k, b, w, m = p[0], p[1], p[2], p[3]
    res: list[Any] = []
    for i, mode in enumerate(layout.modes):
        nxt = layout.modes[(i + 1) % n]
        ynext = ys[(i + 1) % n]
        if mode == STICK:
            res.append(ynext - ys[i])
            res.append(stick_margin(p, float(nxt), ends[i], ys[i]))
        else:
            d1, v1, _ = slip_state(p, float(mode), phis[i], ys[i] / k, 0.0, (ends[i] - phis[i]) / w)
            res.append(m * w * v1)
            res.append(k * d1 - ynext)
    for which, at in (("max", layout.max_at), ("min", layout.min_at)):
        if at[0] == "interior":
            j = at[1]
            psi = x[_extremum_slot(layout, which)]
            _, v, acc = slip_state(p, float(layout.modes[j]), phis[j], ys[j] / k, 0.0, psi / w)
            res.append((k * v + b * acc) / w)
    return res


def _extremum(layout: Layout, x: Any, p: Any, which: str) -> Any:
    at = layout.max_at if which == "max" else layout.min_at
    n = layout.n
    if at[0] == "boundary":
        return x[n + at[1]]
    j = at[1]
    k, b, w = p[0], p[1], p[2]
    psi = x[_extremum_slot(layout, which)]
    d, v, _ = slip_state(p, float(layout.modes[j]), x[j], x[n + j] / k, 0.0, psi / w)
    return k * d + b * v


def orbit_metrics(layout: Layout, x: Any, p: Any) -> dict[str, Any]:
    n = layout.n
    phis = [x[i] for i in range(n)]
    ys = [x[n + i] for i in range(n)]
    ends = segment_ends(layout, phis)
    imp: Any = 0.0
    for i, mode in enumerate(layout.modes):
        if mode == STICK:
            imp = imp + ys[i] * (ends[i] - phis[i])
        else:
            imp = imp + slip_impulse(p, float(mode), phis[i], ends[i])
    fmax = _extremum(layout, x, p, "max")
    fmin = _extremum(layout, x, p, "min")
    fbar = imp / (TWO_PI * layout.multiple)
    # RMS ripple: ∫ (F_c − F̄)² dθ, exact on sticks (F_c constant), Gauss–Legendre on
    # slips (smooth closed form: the quadrature converges exponentially)
    k, b, w = p[0], p[1], p[2]
    sq: Any = 0.0
    for i, mode in enumerate(layout.modes):
        span = ends[i] - phis[i]
        if mode == STICK:
            sq = sq + (ys[i] - fbar) ** 2 * span
            continue
        for xg, wg in zip(_RMS_X, _RMS_W, strict=True):
            tq = span * (1.0 + xg) / 2.0 / w
            d, v, _ = slip_state(p, float(mode), phis[i], ys[i] / k, 0.0, tq)
            sq = sq + wg * span / 2.0 * (k * d + b * v - fbar) ** 2
    return {
        "mean_force": fbar,
        "ripple": fmax - fmin,
        "min_force": fmin,
        "min_compression": ys[layout.dmin_index] / p[0],
        "max_force": fmax,
        "rms_ripple": (sq / (TWO_PI * layout.multiple)) ** 0.5,
    }
