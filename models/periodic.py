"""Exact periodic orbit of the static-object push with set-valued Coulomb friction (MODEL.md §4).

The object is fixed, the tip attached (δ > 0, F_c = k δ + b v > 0); the state is
(δ, v) with δ̇ = v and the friction is set-valued with the normal force modulated by
the motors, N(θ) = M_t g + F0 cos θ.  Every mode is linear with sinusoidal forcing, so
the orbit is a chain of closed-form segments (:mod:`models.periodic_segments`) fixed by
its switching phases (TRO 2008 eqs. 15–31 do this for one sequence).  Here:

1. the mode sequence is *found*: exact event-driven shooting of the return map from a
   good guess (the stall force of the loaded platform), Newton on P^m(x) = x for period
   multiples m = 1..4, the first stable orbit kept, its sequence read off;
2. the switching equations of that sequence are set up in CasADi (unknowns: the start
   phase φ_i and spring force y_i = k δ_i of every segment, plus the phases of interior
   force extrema) and solved by ``casadi.rootfinder`` (Newton), so that every metric is
   a differentiable CasADi expression of (k, b, ω, M_t, n m_e r, μ, μ_s): derivatives
   come from the implicit-function theorem;
3. after every solve the orbit is validated: positive segment durations, velocity sign
   in every slip, the stick inequality throughout every stick, the stick or reversal
   condition at every slip end, N >= 0, the tip attached (min F_c > 0, min δ > 0), and
   the force extrema being the ones tracked.  A failed check triggers re-detection.

A warm solve (new parameters, same sequence) is one buffered CasADi call: Newton on
the orbit and on the v̄ nodes of τ from their last solutions, every output, the
residual, every admissibility margin of step 3 (one backend-agnostic source,
:func:`_admissibility`, compiled once per layout) and the derivatives by the
implicit-function theorem on the stacked switching equations; Python only reads the
margins (about 0.7 ms in all, ``benchmarks/bench_periodic.py``).

The mean force is an output: over a slip between two zeros of v the impulse of F_c
equals that of u − f (momentum balance), over a stick it is k δ Δt.

The time constant τ (MODEL.md §4) is predicted without time marching from the loaded
platform's force–velocity characteristic v̄(F; ω) (:mod:`models.periodic_platform`).
The window average W(t) of F_c over [t − T/2, t + T/2] is k times the window-mean
compression X(t), and X advances at v̄(kX).  Two facts of the first periods matter when
τ is a few periods (stiff springs): (i) contact starts at a slip start, so the
window-mean compression is already ξ̄ > 0 in the first period (the forward excursion
of the free orbit ahead of its ramp, :func:`models.periodic_platform.mean_offset`):
W starts at F_i = k ξ̄, not at 0; (ii) the platform advances once per period, in the
forward slip, by an amount set by the load at the slip, so the averaged flow is the
per-period map F_{j+1} = F_j + T k v̄(F_j), whose continuous equivalent to second order
(modified equation) is dF/dt = k v̄ (1 − (T/2) k dv̄/dF).  Hence

    τ = ∫_{F_i}^{0.632 F̄} dF / (k v̄(F) (1 − (T/2) k v̄'(F))),

by 4-point Gauss–Legendre quadrature (within 2e-5 of the converged integral on the
benchmark cases, where 6 and 10 points agree to 6 digits, and within 1e-4 of 6 points
on 25 random designs: far below the model's own few per cent) whose nodes are CasADi
rootfinder solutions of the loaded-platform orbits (v̄' by the implicit-function
theorem; all differentiable).
Without (i) and (ii) τ was 20 % high at k = 1000–2000 N/m and 79 % at 5000 N/m.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import casadi as ca
import numpy as np
from scipy.optimize import brentq

from centripush.models.parameters import Case, G
from centripush.models.periodic_platform import (
    LoadOrbit,
    _load_solver,
    load_orbit_margin,
    load_residuals,
    mean_offset,
    platform_orbit,
)
from centripush.models.periodic_platform import (
    mean_velocity as _mean_velocity,
)
from centripush.models.periodic_platform import (
    stall_force as _stall_force,
)
from centripush.models.periodic_segments import (
    PARAM_NAMES,
    STICK,
    TWO_PI,
    Params,
    Stuck,
    array_module,
    constant_grid,
    find_orbit,
    slip_impulse,
    slip_state,
    stick_excess,
    stick_margin,
    tolerances,
    vmax,
)

#: fraction of the steady mean force that defines τ (MODEL.md §4)
TAU_FRACTION = 1.0 - math.exp(-1.0)  # 0.632
#: Gauss–Legendre nodes of the τ quadrature (each one loaded-platform orbit to solve)
_GAUSS_NODES = 4
#: Gauss–Legendre nodes per slip of the RMS ripple (1e-13 relative of 96 nodes, tests)
# (Python floats: a numpy scalar times a CasADi symbol goes through numpy's dispatch,
# about 40 µs per product, which made building the expressions take 0.2 s)
_RMS_X, _RMS_W = (v.tolist() for v in np.polynomial.legendre.leggauss(10))
_MODE_NAMES = {STICK: "stick", 1: "slip+", -1: "slip-"}
METRICS = (
    "mean_force",
    "ripple",
    "min_force",
    "min_compression",
    "time_constant",
    "max_force",
    "free_velocity",
    "rms_ripple",
)


@dataclass(frozen=True)
class PeriodicResult:
    """The steady periodic push of one design (MODEL.md §4); numbers None unless status "ok"."""

    status: str  # "ok" | "below_onset" | "liftoff" | "detached" | "failed"
    message: str
    mean_force: float | None = None  # N, F̄ = (1/mT) ∫ F_c dt
    ripple: float | None = None  # N, max F_c − min F_c
    rms_ripple: float | None = None  # N, sqrt((1/mT) ∫ (F_c − F̄)² dt)
    max_force: float | None = None  # N
    min_force: float | None = None  # N, force-detachment margin
    min_compression: float | None = None  # m, geometric-detachment margin (min δ)
    period_multiple: int | None = None  # –, m: the orbit's period is m T
    mode_sequence: tuple[str, ...] = ()  # "stick" | "slip+" | "slip-", from φ_0
    switching_angles: tuple[float, ...] = ()  # rad, start phase of each mode, in [0, 2π m)
    time_constant: float | None = None  # s, τ predicted from v̄(F) (MODEL.md §4)
    free_velocity: float | None = None  # m/s, v̄(0) of the platform alone
    derivatives: dict[str, dict[str, float]] = field(default_factory=dict)
    #  d(metric)/d(parameter): metric in METRICS, parameter in k, b, omega, total_mass,
    #  unbalance, friction, friction_static (SI units of metric per unit of parameter)
    diagnostics: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if self.status not in ("ok", "below_onset", "liftoff", "detached", "failed"):
            raise ValueError(f"unknown status {self.status!r}")
        if self.status != "ok" and self.mean_force is not None:
            raise ValueError("only an 'ok' result carries orbit metrics")


def _params(
    case: Case, k: float | None = None, b: float | None = None, w: float | None = None
) -> Params:
    m = case.manipulator
    return Params(
        k=float(m.stiffness if k is None else k),
        b=float(m.damping if b is None else b),
        w=float(case.actuator.speed if w is None else w),
        m=case.total_mass,
        ub=case.actuator.unbalance,
        mu=case.platform.friction,
        mus=case.platform.mu_s,
    )


# ---------------------------------------------------------------------------------------
# the switching equations of one mode sequence (numpy or CasADi)
# ---------------------------------------------------------------------------------------
@dataclass(frozen=True)
class _Layout:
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


def _ends(layout: _Layout, phis: Any) -> list[Any]:
    n = layout.n
    return [phis[i + 1] if i + 1 < n else phis[0] + TWO_PI * layout.multiple for i in range(n)]


def _extremum_slot(layout: _Layout, which: str) -> int:
    slot = 2 * layout.n
    if which == "min" and layout.max_at[0] == "interior":
        slot += 1
    return slot


def _residuals(layout: _Layout, x: Any, p: Any) -> list[Any]:
    n = layout.n
    phis = [x[i] for i in range(n)]
    ys = [x[n + i] for i in range(n)]
    ends = _ends(layout, phis)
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


def _extremum(layout: _Layout, x: Any, p: Any, which: str) -> Any:
    at = layout.max_at if which == "max" else layout.min_at
    n = layout.n
    if at[0] == "boundary":
        return x[n + at[1]]
    j = at[1]
    k, b, w = p[0], p[1], p[2]
    psi = x[_extremum_slot(layout, which)]
    d, v, _ = slip_state(p, float(layout.modes[j]), x[j], x[n + j] / k, 0.0, psi / w)
    return k * d + b * v


def _metrics(layout: _Layout, x: Any, p: Any) -> dict[str, Any]:
    n = layout.n
    phis = [x[i] for i in range(n)]
    ys = [x[n + i] for i in range(n)]
    ends = _ends(layout, phis)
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


# ---------------------------------------------------------------------------------------
# numeric evaluation and validation of a solved orbit
# ---------------------------------------------------------------------------------------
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


def _trace(layout: _Layout, x: np.ndarray, p: Params) -> _Trace:
    """δ, v, F_c on every segment's grid at once (the slips in one vectorised call)."""
    n = layout.n
    phis, ys = x[:n], x[n : 2 * n]
    ends = np.asarray(_ends(layout, list(phis)), dtype=float)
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


def _vmin(values: list[Any]) -> Any:
    """Smallest entry of a list of numbers, arrays or CasADi columns."""
    return -vmax([-v for v in values])


def _admissibility(layout: _Layout, x: Any, p: Any) -> tuple[list[tuple[str, Any]], Any, Any]:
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
    ends = _ends(layout, phis)
    k, b, w = p[0], p[1], p[2]
    tol_f, tol_v = tolerances(p)
    checks: list[tuple[str, Any]] = []
    highs: list[Any] = list(ys)
    lows: list[Any] = list(ys)
    for i, mode in enumerate(layout.modes):
        span = ends[i] - phis[i]
        checks.append((f"segment {i} ({_MODE_NAMES[mode]}) has no duration", 1e-10 - span))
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
        checks.append((f"slip {i} ({_MODE_NAMES[mode]}) reverses its velocity", reverse))
        yend, th_end = ys[(i + 1) % n], ends[i]
        if nxt == STICK:
            held = stick_excess(p, th_end, yend) - tol_f
            checks.append((f"slip {i} ends where the platform cannot stick", held))
        elif nxt == -mode:
            margin = -stick_margin(p, float(nxt), th_end, yend) - tol_f
            checks.append((f"slip {i} reverses where static friction would hold", margin))
        else:
            checks.append((f"slip {i} is followed by a slip in the same direction", 1.0))
    return checks, vmax(highs), _vmin(lows)


def _layout_from_orbit(segments: Any, multiple: int, p: Params) -> tuple[_Layout, np.ndarray]:
    """Layout and initial guess from an orbit found by shooting."""
    modes = tuple(sg.mode for sg in segments)
    x = [sg.phi0 for sg in segments] + [p.k * sg.delta0 for sg in segments]
    base = _Layout(modes, multiple, ("boundary", 0), ("boundary", 0), 0)
    layout, extra = _choose_extrema(base, np.array(x), p)
    return layout, np.array(x + extra)


def _choose_extrema(base: _Layout, x: np.ndarray, p: Params) -> tuple[_Layout, list[float]]:
    """Locate the global max/min of F_c (interior of a slip or at a segment boundary)."""
    n = base.n
    tr = _trace(base, x[: 2 * n], p)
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
    layout = _Layout(base.modes, base.multiple, picks[0], picks[1], int(np.argmin(deltas)))
    return layout, extra


# ---------------------------------------------------------------------------------------
# the structure: rootfinder + metrics for one layout (and the v̄ nodes of τ and v_free)
# ---------------------------------------------------------------------------------------
#: outputs of the full structure function, in order
_OUT = (
    "mean_force",
    "ripple",
    "min_force",
    "min_compression",
    "time_constant",
    "max_force",
    "free_velocity",
    "rms_ripple",
)


_XG, _WG = (v.tolist() for v in np.polynomial.legendre.leggauss(_GAUSS_NODES))


def _node_forces_expr(upper: Any, lower: Any) -> list[Any]:
    """Loads of the τ Gauss nodes on [lower, upper] (numbers or CasADi expressions)."""
    return [lower + (upper - lower) * (1.0 + x) / 2.0 for x in _XG]


def _node_forces(fbar: float, f_init: float) -> list[float]:
    """Loads of the v̄ nodes: 0 (free velocity), then the Gauss nodes of τ on [F_i, 0.632 F̄]."""
    upper = TAU_FRACTION * fbar
    return [0.0, *_node_forces_expr(upper, min(f_init, upper))]


def _initial_force(p: Any, orbit: LoadOrbit, phases: Any) -> Any:
    """F_i = k ξ̄ [N]: window-mean force at first contact, from the free orbit (F = 0)."""
    return p[0] * mean_offset(p, 0.0, orbit.modes, phases, orbit.multiple)


_NODE_FNS: dict[tuple[tuple[int, ...], int], ca.Function] = {}
_LAYOUT_FNS: dict[_Layout, tuple[ca.Function, ca.Function, ca.Function, list[str]]] = {}


def _node_function(orbit: LoadOrbit) -> ca.Function:
    """SX casadi.Function (phases, p, F) -> (residuals, v̄, dv̄/dF, margin, F_i) of one
    load-orbit sequence, cached by sequence.

    Residuals: the switching equations g(φ; p, F) (:func:`load_residuals`); dv̄/dF by the
    implicit-function theorem on them, an expression of solved phases; margin: the
    largest admissibility violation (:func:`load_orbit_margin`, > 0: not an orbit of
    the sequence); F_i = k ξ̄ (:func:`_initial_force`, used for the free orbit).  Built
    once: building CasADi expressions from Python costs tens of ms, evaluating a
    Function on symbols costs microseconds.
    """
    key = (orbit.modes, orbit.multiple)
    if key not in _NODE_FNS:
        n = len(orbit.modes)
        phs, ps, fs = ca.SX.sym("ph", n), ca.SX.sym("p", 7), ca.SX.sym("F")
        res, vbar = load_residuals(ps, fs, orbit.modes, phs, orbit.multiple)
        g = ca.vertcat(*res)
        dph = -ca.solve(ca.jacobian(g, phs), ca.jacobian(g, fs))
        dv = ca.jacobian(vbar, fs) + ca.mtimes(ca.jacobian(vbar, phs), dph)
        margin = load_orbit_margin(ps, fs, orbit, phs)
        f_init = _initial_force(ps, orbit, phs)
        _NODE_FNS[key] = ca.Function("vbar_node", [phs, ps, fs], [g, vbar, dv, margin, f_init])
    return _NODE_FNS[key]


def _layout_functions(layout: _Layout) -> tuple[ca.Function, ca.Function, ca.Function, list[str]]:
    """SX Functions (x, p) -> switching residuals, metrics (the values of
    :func:`_metrics`, in order), admissibility (margins, grid max F_c, grid min F_c),
    and the admissibility messages; cached by layout."""
    if layout not in _LAYOUT_FNS:
        xs = ca.SX.sym("x", layout.size)
        ps = ca.SX.sym("p", 7)
        g = ca.vertcat(*_residuals(layout, xs, ps))
        met = _metrics(layout, xs, ps)
        checks, high, low = _admissibility(layout, xs, ps)
        _LAYOUT_FNS[layout] = (
            ca.Function("switching", [xs, ps], [g]),
            ca.Function("metrics", [xs, ps], [ca.vertcat(*met.values())]),
            ca.Function(
                "admissibility", [xs, ps], [ca.vertcat(*[c for _, c in checks]), high, low]
            ),
            [msg for msg, _ in checks],
        )
    return _LAYOUT_FNS[layout]


def _tau_nodes(
    p: Any, fbar: Any, nodes: list[LoadOrbit], phases_of: Callable[[int, LoadOrbit, Any], Any]
) -> tuple[Any, Any, list[Any], list[Any], list[Any]]:
    """(τ, v_free, the nodes' switching residuals, their admissibility margins, their
    phases) from the v̄ nodes (free platform, then the Gauss nodes of τ), as CasADi
    expressions.  ``phases_of(j, orbit, F)`` gives node j's phases at load F: a
    rootfinder's solution in the warm chain, plain symbols for the implicit-function
    jacobian."""
    free = nodes[0]
    ph0 = phases_of(0, free, 0.0)
    res0, vfree, _, margin0, f_init = _node_function(free)(ph0, p, 0.0)
    upper = TAU_FRACTION * fbar
    lower = ca.fmin(f_init, upper)
    residuals, margins, phases, slopes = [res0], [margin0], [ph0], []
    forces = _node_forces_expr(upper, lower)
    for j, (fj, orbit) in enumerate(zip(forces, nodes[1:], strict=True), start=1):
        ph = phases_of(j, orbit, fj)
        rj, vj, dvj, mj, _ = _node_function(orbit)(ph, p, fj)
        residuals.append(rj)
        margins.append(mj)
        phases.append(ph)
        slopes.append((vj, dvj))
    return _tau_quadrature(p, upper, lower, slopes), vfree, residuals, margins, phases


def _outputs(met: Any, tau: Any, vfree: Any) -> Any:
    """The output column in the order of ``_OUT`` from the metrics (the values of
    :func:`_metrics`: F̄, ripple, min F, min δ, max F, RMS ripple), τ and v_free."""
    return ca.vertcat(met[0], met[1], met[2], met[3], tau, met[4], vfree, met[5])


def _tau_quadrature(p: Any, upper: Any, lower: Any, slopes: list[tuple[Any, Any]]) -> Any:
    """τ of :func:`time_constant` from (v̄, dv̄/dF) at the Gauss nodes on [lower, upper]."""
    half_period = math.pi / p[2]
    acc: Any = 0.0
    for wg, (vj, dvj) in zip(_WG, slopes, strict=True):
        acc = acc + wg / (vj * (1.0 - half_period * p[0] * dvj))
    return (upper - lower) / 2.0 * acc / p[0]


class _Buffered:
    """A casadi.Function evaluated in place on numpy arrays (``Function.buffer``).

    The Python call of a Function converts every argument and result to and from DM,
    about 0.1 ms each: more than the evaluation of the orbit's switching equations.
    Inputs and outputs here must be dense; outputs come back as flat column-major
    copies.  A buffered call does not raise on a failed rootfinder: the caller checks
    the residual (as it does anyway)."""

    def __init__(self, fn: ca.Function):
        for i in range(fn.n_out()):
            if not fn.sparsity_out(i).is_dense():
                raise ValueError(f"{fn.name()}: output {i} is sparse")
        self.fn = fn
        self._buf: Any
        self._buf, self._eval = fn.buffer()
        self._args = [np.zeros(fn.numel_in(i)) for i in range(fn.n_in())]
        self._res = [np.zeros(fn.numel_out(i)) for i in range(fn.n_out())]
        for i, a in enumerate(self._args):
            self._buf.set_arg(i, a.data)
        for i, r in enumerate(self._res):
            self._buf.set_res(i, r.data)

    def __call__(self, *args: Any) -> list[np.ndarray]:
        for slot, value in zip(self._args, args, strict=True):
            slot[:] = value
        self._eval()
        return [r.copy() for r in self._res]


class _Structure:
    """Rootfinder and metric expressions for one layout; ``nodes``: v̄ orbits (free + τ)."""

    def __init__(self, layout: _Layout, nodes: list[LoadOrbit], x0: np.ndarray):
        self.layout = layout
        self.nodes = nodes
        self.residual, self.metric_fn, self.check_fn, self.check_messages = _layout_functions(
            layout
        )
        xs = ca.SX.sym("x", layout.size)
        ps = ca.SX.sym("p", 7)
        self.rootfinder = ca.rootfinder(
            "orbit",
            "newton",
            {"x": xs, "p": ps, "g": self.residual(xs, ps)},
            {
                "abstol": 1e-12,
                "abstolStep": 1e-16,
                "max_iter": 40,
                "error_on_fail": False,
                "show_eval_warnings": False,
            },
        )
        # symbolic chain (x0, node phases0, p) -> x -> metrics, τ, v_free (rootfinders,
        # warm-started at the last validated orbit and nodes; no derivatives)
        x0m = ca.MX.sym("x0", layout.size)
        pm = ca.MX.sym("p", 7)
        xm = self.rootfinder(x0m, pm)
        mm = self.metric_fn(xm, pm)
        self._built_nodes = list(nodes)  # the nodes of the chain (self.nodes may be replaced)
        complete = len(nodes) == 1 + _GAUSS_NODES
        self.node_x = np.array([ph for o in nodes for ph in o.phases] if complete else [])
        ph0m = ca.MX.sym("ph0", self.node_x.size)
        if complete:
            tau, vfree, node_phases, node_margin = self._node_exprs(pm, mm[0], ph0m)
        else:
            tau, vfree, node_phases = ca.MX(math.nan), ca.MX(math.nan), ca.MX(0, 1)
            node_margin = ca.MX(math.inf)
        out = _outputs(mm, tau, vfree)
        self.full = ca.Function("steady_full", [x0m, ph0m, pm], [xm, out])
        # the warm path in one call: root, outputs, residual, admissibility margins
        chk, hi, lo = self.check_fn(xm, pm)
        resid = ca.mmax(ca.fabs(self.residual(xm, pm)))
        outs = [xm, out, ca.densify(node_phases), resid, chk, hi, lo, node_margin]
        self._chain = (x0m, ph0m, pm, outs)
        self._warm: dict[bool, _Buffered] = {}
        # first-order predictor of the next warm start: z(p') ≈ z(p) + dz/dp (p' − p)
        self.tangent: tuple[np.ndarray, np.ndarray] | None = None  # (p, dz/dp)
        self._ift: dict[bool, _Buffered] = {}
        self.x = np.array(x0, dtype=float)

    def warm(self, derivatives: bool) -> _Buffered:
        """Buffered (x0, node phases0, p) -> (x, outputs, node phases, max |residual| [N],
        admissibility margins, grid max F_c, grid min F_c, node margin[, d outputs/dp,
        dz/dp; column-major]): the warm solve in one CasADi call."""
        if derivatives not in self._warm:
            x0m, ph0m, pm, outs = self._chain
            outs = list(outs)
            if derivatives:
                with_nodes = len(self._built_nodes) == 1 + _GAUSS_NODES
                z = ca.vertcat(outs[0], outs[2]) if with_nodes else outs[0]
                outs.extend(self.ift(with_nodes).fn(z, pm))
            self._warm[derivatives] = _Buffered(
                ca.Function("steady_warm", [x0m, ph0m, pm], [ca.densify(o) for o in outs])
            )
        return self._warm[derivatives]

    def _node_exprs(self, p: Any, fbar: Any, start: Any) -> tuple[Any, Any, Any, Any]:
        """(τ of :func:`time_constant` (quadrature of the modified averaged equation),
        v_free, the node phases, the largest admissibility violation of the nodes);
        ``start``: the nodes' initial phases, stacked (each node solved by its
        rootfinder from there)."""
        at = [0]
        for orbit in self.nodes:
            at.append(at[-1] + len(orbit.modes))

        def solved(j: int, orbit: LoadOrbit, force: Any) -> Any:
            rf, _ = _load_solver(orbit.modes, orbit.multiple)
            return rf(start[at[j] : at[j + 1]], ca.vertcat(p, force))

        tau, vfree, _, margins, phases = _tau_nodes(p, fbar, self.nodes, solved)
        return tau, vfree, ca.vertcat(*phases), ca.mmax(ca.vertcat(*margins))

    def ift(self, with_nodes: bool) -> _Buffered:
        """Function (z, p) -> (d(outputs of ``full``)/dp [8 x 7], dz/dp) at a solved orbit.

        z = (x, phases of every v̄ node; x alone without them) solves G(z, p) = 0: the
        orbit's switching equations stacked with those of the nodes, whose loads follow
        from F̄(x, p); the outputs are expressions of (z, p).  The implicit-function
        theorem gives d out/dp = out_p − out_z G_z⁻¹ G_p from the SX jacobians of G and
        out and one sparse solve, instead of differentiating through the rootfinders
        (the CasADi jacobian of ``full`` took 1.5 ms, this 0.2 ms).  A singular G_z
        gives NaN derivatives."""
        if with_nodes not in self._ift:
            layout = self.layout
            nodes = self._built_nodes if with_nodes else []
            xs = ca.SX.sym("x", layout.size)
            ps = ca.SX.sym("p", 7)
            g = [self.residual(xs, ps)]
            met = self.metric_fn(xs, ps)  # F̄, ripple, min F, min δ, max F, RMS ripple
            zs = [xs]
            if len(nodes) == 1 + _GAUSS_NODES:
                phs = [ca.SX.sym(f"ph{j}", len(o.modes)) for j, o in enumerate(nodes)]
                zs += phs
                tau, vfree, res, _, _ = _tau_nodes(ps, met[0], nodes, lambda j, o, f: phs[j])
                g += res
            else:
                tau, vfree = ca.SX(math.nan), ca.SX(math.nan)
            out = _outputs(met, tau, vfree)
            z, gv = ca.vertcat(*zs), ca.vertcat(*g)
            blocks = ca.vertcat(
                ca.horzcat(ca.jacobian(gv, z), ca.jacobian(gv, ps)),
                ca.horzcat(ca.jacobian(out, z), ca.jacobian(out, ps)),
            )
            parts = ca.Function("steady_ift_parts", [z, ps], [blocks])
            # d out/dp = out_p − out_z G_z⁻¹ G_p, the solve inside CasADi (sparse QR)
            zm, pm = ca.MX.sym("z", z.numel()), ca.MX.sym("p", 7)
            mm = parts(zm, pm)
            nz = z.numel()
            dz = -ca.solve(mm[:nz, :nz], mm[:nz, nz:], "qr")  # dz/dp, the orbit's tangent
            jac = mm[nz:, nz:] + ca.mtimes(mm[nz:, :nz], dz)
            self._ift[with_nodes] = _Buffered(
                ca.Function("steady_ift", [zm, pm], [ca.densify(jac), ca.densify(dz)])
            )
        return self._ift[with_nodes]

    def jacobian(self, x: np.ndarray, node_phases: np.ndarray | None, p: Any) -> np.ndarray:
        """d(outputs of ``full``)/dp [8 x 7] at a solved orbit, by the implicit-function
        theorem; ``node_phases`` None: rows τ and v_free NaN (the nodes do not hold here)."""
        with_nodes = node_phases is not None and len(self._built_nodes) == 1 + _GAUSS_NODES
        z = np.concatenate([x, node_phases]) if with_nodes else x
        flat, _ = self.ift(with_nodes)(z, p)
        jac = flat.reshape(7, len(_OUT)).T  # column-major
        if not with_nodes:
            jac[[4, 6], :] = math.nan
        return jac

    def function(self, platform: list[float]) -> ca.Function:
        """casadi.Function("steady", [k, b, omega], [F̄, ripple, min F, min δ, τ, RMS ripple]),
        warm at self.x (and the nodes at self.node_x)."""
        k, b, w = ca.MX.sym("k"), ca.MX.sym("b"), ca.MX.sym("omega")
        p = ca.vertcat(k, b, w, *[ca.MX(v) for v in platform])
        _, out = self.full(ca.DM(self.x), ca.DM(self.node_x), p)
        return ca.Function(
            "steady",
            [k, b, w],
            [out[0], out[1], out[2], out[3], out[4], out[7]],
            ["k", "b", "omega"],
            [
                "mean_force",
                "ripple",
                "min_force",
                "min_compression",
                "time_constant",
                "rms_ripple",
            ],
        )


def _detect_nodes(p: Params, fbar: float) -> list[LoadOrbit]:
    """Shoot the loaded-platform orbits at the v̄ node loads; [] if any cannot be found."""
    try:
        free = platform_orbit(p, 0.0)
        f_init = float(_initial_force(p.vector(), free, free.phases))
        return [free] + [platform_orbit(p, f) for f in _node_forces(fbar, f_init)[1:]]
    except (Stuck, RuntimeError):
        return []


# ---------------------------------------------------------------------------------------
# public API
# ---------------------------------------------------------------------------------------
class SteadyStateModel:
    """The exact periodic orbit of one case as a CasADi function of (k, b, ω).

    Built once for the mode sequence found at the case's (k, b, ω).  ``function`` is a
    ``casadi.Function("steady", [k, b, omega], [mean_force, ripple, min_force,
    min_compression, time_constant, rms_ripple])`` (N, N, N, m, s, N), differentiable through the
    switching equations (implicit-function theorem), usable inside Opti/nlpsol; it is
    exact where the sequence it was built for holds and warm-started at the last
    validated orbit.  ``solve(k, b, omega)`` returns a validated
    :class:`PeriodicResult`, re-detecting the sequence and rebuilding when it changed
    (``function`` then follows the new sequence).  ``rebuilds`` counts the builds.
    ``derivatives=False`` leaves :attr:`PeriodicResult.derivatives` empty and skips the
    jacobian (and its one-off build) when only values are wanted.
    """

    def __init__(self, case: Case, derivatives: bool = True):
        self.case = case
        self.derivatives = derivatives  # False: results carry no derivatives (studies)
        self._platform = [
            case.total_mass,
            case.actuator.unbalance,
            case.platform.friction,
            case.platform.mu_s,
        ]
        self._struct: _Structure | None = None
        self._fn: ca.Function | None = None
        self._fn_x: np.ndarray | None = None
        self.rebuilds = 0
        self.last: PeriodicResult | None = None
        self.last = self.solve(
            case.manipulator.stiffness, case.manipulator.damping, case.actuator.speed
        )

    # -- the CasADi function -------------------------------------------------------
    @property
    def function(self) -> ca.Function:
        """casadi.Function("steady", [k, b, omega], [mean_force, ripple, min_force,
        min_compression, time_constant, rms_ripple]) for the current sequence, warm at the
        last orbit."""
        if self._struct is None:
            msg = "" if self.last is None else self.last.message
            raise RuntimeError(f"no periodic orbit to build on: {msg}")
        if self._fn is None or self._fn_x is not self._struct.x:
            self._fn = self._struct.function(self._platform)
            self._fn_x = self._struct.x
        return self._fn

    @property
    def mode_sequence(self) -> tuple[str, ...]:
        """The mode sequence the current structure solves for."""
        if self._struct is None:
            return ()
        return tuple(_MODE_NAMES[m] for m in self._struct.layout.modes)

    # -- solving -------------------------------------------------------------------
    def solve(self, k: float, b: float, omega: float) -> PeriodicResult:
        """Validated periodic orbit at (k [N/m], b [N·s/m], ω [rad/s])."""
        p = _params(self.case, k, b, omega)
        pre = _precheck(p)
        if pre is not None:
            return pre
        notes: list[str] = []
        if self._struct is not None:
            res = self._try(p, notes)
            if res is not None:
                return res
        # (re-)detect the mode sequence by shooting
        vfree = _mean_velocity(p, 0.0)
        if not _advances(p, vfree):
            return PeriodicResult(
                "below_onset",
                f"the free platform does not advance at {omega:.1f} rad/s "
                f"(v_free = {vfree:.3g} m/s)",
                free_velocity=vfree,
            )
        guess = math.nan
        if self.last is not None and self.last.mean_force:
            guess = self.last.mean_force
        else:
            guess = _stall_force(p)
        try:
            orbit = find_orbit(p, guess if math.isfinite(guess) else 0.5 * p.f0)
        except Stuck:
            return PeriodicResult(
                "below_onset", "the platform sticks for ever", free_velocity=vfree
            )
        except RuntimeError as exc:
            return PeriodicResult("failed", f"no periodic orbit found: {exc}", free_velocity=vfree)
        layout, x0 = _layout_from_orbit(orbit.segments, orbit.multiple, p)
        fbar0 = float(_metrics(layout, x0, p.vector())["mean_force"])
        nodes = _detect_nodes(p, fbar0) if fbar0 > 0 else []
        self._struct = _Structure(layout, nodes, x0)
        self.rebuilds += 1
        res = self._try(p, notes, fresh=True, vfree=vfree)
        if res is None:
            res = PeriodicResult(
                "failed",
                "the switching equations of the detected sequence have no admissible root: "
                + "; ".join(notes),
                free_velocity=vfree,
            )
        return res

    def _try(
        self, p: Params, notes: list[str], fresh: bool = False, vfree: float | None = None
    ) -> PeriodicResult | None:
        """Solve with the current structure, validate; None when it does not hold here."""
        struct = self._struct
        assert struct is not None
        pv = p.vector()
        # one call: root, outputs, residual, admissibility margins (and derivatives); a
        # diverged rootfinder returns its last iterate, which the residual rejects
        x0, n0 = struct.x, struct.node_x
        if struct.tangent is not None:  # continuation: start from the predicted orbit
            p_last, tangent = struct.tangent
            step = tangent @ (np.asarray(pv) - p_last)
            x0 = x0 + step[: x0.size]
            if step.size == x0.size + n0.size:
                n0 = n0 + step[x0.size :]
        warm = struct.warm(self.derivatives)

        def attempt(x_start: np.ndarray, n_start: np.ndarray) -> tuple[list[np.ndarray], float]:
            got = warm(x_start, n_start, pv)  # got[0]: x, got[3]: max |residual|
            return got, float(got[3][0]) if np.all(np.isfinite(got[0])) else math.inf

        got, r = attempt(x0, n0)
        if not r <= 1e-9 * p.f0 and x0 is not struct.x:  # the prediction overshot
            got, r = attempt(struct.x, struct.node_x)
        x, out, node_ph, _, checks, high, low, node_margin = got[:8]
        if not r <= 1e-9 * p.f0:
            notes.append(f"Newton did not converge (residual {r:.2e} N)")
            return None
        bad = [msg for msg, c in zip(struct.check_messages, checks, strict=True) if c > 0]
        if not bad:
            tol = 1e-7 * p.f0
            if high[0] > out[5] + tol or low[0] < out[2] - tol:
                if not fresh:
                    # same sequence, other extrema: re-layout around this root and retry
                    n2 = 2 * struct.layout.n
                    layout, extra = _choose_extrema(struct.layout, x[:n2], p)
                    x0 = np.concatenate([x[:n2], extra])
                    self._struct = _Structure(layout, struct.nodes, x0)
                    self.rebuilds += 1
                    return self._try(p, notes, fresh=True, vfree=vfree)
                bad.append("the tracked force extremum is not the global one")
        if bad:
            notes.extend(bad)
            return None
        jac = got[8].reshape(7, len(_OUT)).T if self.derivatives else None  # column-major
        dzdp: np.ndarray | None = got[9].reshape(7, -1).T if self.derivatives else None
        if out[0] > 0 and not node_margin[0] <= 0.0:  # the v̄ nodes left their sequences
            if fresh and vfree is None:
                notes.append("the v̄ nodes of τ do not follow their sequences")
                return None
            nodes = _detect_nodes(p, float(out[0]))
            if nodes and not fresh:
                self._struct = _Structure(struct.layout, nodes, x)
                self.rebuilds += 1
                return self._try(p, notes, fresh=True, vfree=vfree)
            struct.nodes = nodes
            out[4] = math.nan
            out[6] = math.nan
            if self.derivatives:
                jac = struct.jacobian(x, None, pv)
                dzdp = None
        if vfree is None:
            vfree = float(out[6]) if math.isfinite(out[6]) else _mean_velocity(p, 0.0)
        if not _advances(p, vfree):
            return PeriodicResult(
                "below_onset",
                f"the free platform does not advance at {p.w:.1f} rad/s (v_free = {vfree:.3g} m/s)",
                free_velocity=vfree,
            )
        struct.x = x
        if math.isfinite(out[4]):  # the nodes held: start from them next time
            struct.node_x = node_ph
        ok = dzdp is not None and bool(np.all(np.isfinite(dzdp)))
        struct.tangent = (np.array(pv), dzdp) if ok and dzdp is not None else None
        return _result(struct.layout, x, out, jac, p, vfree, self.case, self.rebuilds)


def _advances(p: Params, vfree: float) -> bool:
    """Does the free platform advance?  v_free above rounding (the velocity tolerance,
    1e-9 F0 / (M_t ω), the test of :func:`models.hybrid.motion_onset_speed`; below the
    onset the forward and backward slips cancel and v_free is a few 1e-19 m/s of either
    sign)."""
    return vfree > tolerances(p.vector())[1]


def _precheck(p: Params) -> PeriodicResult | None:
    lift = math.sqrt(p.m * G / p.ub)
    if p.w >= lift:
        return PeriodicResult(
            "liftoff",
            f"omega = {p.w:.1f} rad/s is at or above lift-off ({lift:.1f} rad/s): "
            "N < 0 in the cycle",
        )
    fb = p.f0 * math.hypot(1.0, p.mus) - p.mus * p.m * G
    if fb <= 0:
        return PeriodicResult(
            "below_onset", f"omega = {p.w:.1f} rad/s is below slip onset: the platform never slips"
        )
    return None


def _result(
    layout: _Layout,
    x: np.ndarray,
    out: np.ndarray,
    jac: np.ndarray | None,
    p: Params,
    vfree: float,
    case: Case,
    rebuilds: int,
) -> PeriodicResult:
    n = layout.n
    fbar, ripple, fmin, dmin, tau, fmax, _, rms = (float(v) for v in out)
    tied = case.platform.friction_static is None
    derivs: dict[str, dict[str, float]] = {}
    if jac is not None:
        for metric, values in zip(METRICS, jac.tolist(), strict=True):
            row = dict(zip(PARAM_NAMES, values, strict=True))
            if tied:  # μ_s = μ: one parameter
                row["friction"] = row["friction"] + row["friction_static"]
                row["friction_static"] = row["friction"]
            derivs[metric] = row
    phis = x[:n]
    shift = math.floor(phis[0] / TWO_PI) * TWO_PI
    diag: dict[str, Any] = {
        "spring_forces": [float(v) for v in x[n : 2 * n]],  # N, k δ at each segment start
        "extrema": {"max": layout.max_at, "min": layout.min_at},
        "rebuilds": rebuilds,
        "bilateral": {"min_force": fmin, "min_compression": dmin, "mean_force": fbar},
    }
    if fmin <= 0.0 or dmin <= 0.0:
        which = "force (min F_c <= 0)" if fmin <= 0.0 else "geometric (min δ <= 0)"
        return PeriodicResult(
            "detached",
            f"the tip detaches: {which}; bilateral orbit min F_c = {fmin:.4g} N, "
            f"min δ = {dmin:.4g} m",
            free_velocity=vfree,
            period_multiple=None,
            diagnostics=diag,
        )
    return PeriodicResult(
        status="ok",
        message="periodic orbit found and validated"
        + (f" (period {layout.multiple} T)" if layout.multiple > 1 else ""),
        mean_force=fbar,
        ripple=ripple,
        rms_ripple=rms,
        max_force=fmax,
        min_force=fmin,
        min_compression=dmin,
        period_multiple=layout.multiple,
        mode_sequence=tuple(_MODE_NAMES[m] for m in layout.modes),
        switching_angles=tuple(float(v - shift) for v in phis),
        time_constant=tau if math.isfinite(tau) else None,
        free_velocity=vfree,
        derivatives=derivs,
        diagnostics=diag,
    )


def steady_state_function(case: Case, derivatives: bool = True) -> SteadyStateModel:
    """The CasADi periodic model of ``case`` built at its (k, b, ω): :class:`SteadyStateModel`."""
    return SteadyStateModel(case, derivatives)


def periodic_orbit(case: Case, derivatives: bool = True) -> PeriodicResult:
    """The validated exact periodic orbit of ``case`` (object held static, tip attached);
    ``derivatives=False``: without :attr:`PeriodicResult.derivatives` (cheaper build)."""
    res = SteadyStateModel(case, derivatives).last
    assert res is not None
    return res


def force_velocity(case: Case, force: float) -> float:
    """v̄(F; ω) [m/s] of the platform alone under a constant opposing force F [N]."""
    return _mean_velocity(_params(case), float(force))


def free_velocity(case: Case) -> float:
    """Mean velocity of the free platform v̄(0) [m/s] at the case's speed."""
    return force_velocity(case, 0.0)


def stall_force(case: Case) -> float:
    """The constant load at which the platform stops on average, v̄(F) = 0 [N]."""
    return _stall_force(_params(case))


def time_constant(case: Case) -> float | None:
    """τ [s] of MODEL.md §4 predicted from v̄(F) (no time marching); None if no orbit.

    τ = ∫_{F_i}^{0.632 F̄} dF / (k v̄ (1 − (T/2) k v̄')), F_i = k ξ̄ (module docstring).
    Against the hybrid simulator (benchmarks/bench_periodic.py, paper platform,
    k = 50–5000 N/m, ω = 900–1100 rad/s, μ = 0.3 and 0.4) it holds within 6 %
    (−5 % at k = 1000 N/m, −5 % at 5000 N/m where τ is one period; within 1 % for
    k <= 500 N/m).  It assumes a quasi-steady push: where (T/2) k |v̄'| approaches 1
    (τ below about one period) the modified equation and the window-mean picture fail,
    and the tip may detach during the first periods (the bilateral orbits used here do
    not model that); F_i >= 0.632 F̄ gives τ = 0.  On 108 random cases
    (``benchmarks/bench_crosscheck.py``, seeds 1 and 7–14; 87 attached) it is within
    10 % wherever τ >= 2 T (worst 9.8 % low, at 6 T), with one exception near motion
    onset (F̄ = 1.1 mN, b = 0.27 N s/m: 12 % low); in the eight with τ below 2 T it
    is low by 12 % (at 1.95 T) to 100 % (τ = 0 predicted for a measured 0.02 T).
    """
    return periodic_orbit(case, derivatives=False).time_constant


def critical_stiffness(case: Case, notion: str = "force") -> float:
    """k_c(ω) [N/m]: the largest k that keeps the tip attached at the case's b and ω.

    ``notion``: "force" (min F_c > 0) or "geometric" (min δ > 0), both from the
    bilateral orbit (the spring may pull) whose margins cross zero at k_c.  nan when no
    stiffness in [1, M_t ω²/2] N/m is attached.
    """
    if notion not in ("force", "geometric"):
        raise ValueError('notion must be "force" or "geometric"')
    key = "min_force" if notion == "force" else "min_compression"
    model = SteadyStateModel(case, derivatives=False)
    b, w = case.manipulator.damping, case.actuator.speed

    def margin(k: float) -> float:
        res = model.solve(k, b, w)
        if res.status == "ok":
            return float(getattr(res, key))
        bil = res.diagnostics.get("bilateral")
        return math.nan if bil is None else float(bil[key])

    k_hi_limit = 0.5 * case.total_mass * w**2
    k = 10.0
    last_ok = None
    while k < k_hi_limit:
        mk = margin(k)
        if math.isnan(mk):
            return math.nan
        if mk <= 0:
            if last_ok is None:
                return math.nan
            return float(brentq(margin, last_ok, k, xtol=1e-6 * last_ok, rtol=1e-10))
        last_ok = k
        k *= 1.5
    return math.nan


def periodic_json(result: PeriodicResult, critical: float | None = None) -> dict[str, Any]:
    """The ``periodic`` keys of MODEL.md §8 (SI units; None where they do not apply)."""
    return {
        "mean_force": result.mean_force,
        "ripple": result.ripple,
        "min_force": result.min_force,
        "min_compression": result.min_compression,
        "time_constant": result.time_constant,
        "free_velocity": result.free_velocity,
        "critical_stiffness": critical,
        "period_multiple": result.period_multiple,
    }
