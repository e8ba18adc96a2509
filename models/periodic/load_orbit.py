"""The load orbit: the platform alone under a constant opposing force F, its periodic
orbit and mean velocity v̄(F; ω) (docs/model.md §2–4).

M_t v̇ = F0 sin θ − F − μ N(θ) sgn v while slipping, stick while
|F0 sin θ − F| <= μ_s N(θ), N = M_t g + F0 cos θ.  Slips starting from v = 0 at φa have
the closed form

    M_t ω v(θ) = F0 (cos φa − cos θ) − (F + s μ M_t g)(θ − φa) − s μ F0 (sin θ − sin φa),

and their displacement is its integral, so the orbit is fixed by its switching phases.
:func:`platform_orbit` finds it (exact event-driven shooting; the state at θ ≡ 0 is v
alone); :func:`load_residuals` are the switching equations of a found sequence (numpy or
CasADi) and :func:`load_solver` their cached CasADi rootfinder, so v̄ is differentiable
in F, ω and the platform parameters; :func:`load_orbit_margin` validates solved phases.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import casadi as ca
import numpy as np
from scipy.optimize import brentq

__all__ = [
    "LoadOrbit",
    "load_orbit_margin",
    "load_residuals",
    "load_slip",
    "load_solver",
    "mean_offset",
    "mean_velocity",
    "mean_velocity_symbolic",
    "platform_orbit",
    "stall_force",
]

from centripush.models.backend import array_module, constant_grid, vmax
from centripush.models.parameters import G
from centripush.models.periodic.segments import (
    STICK,
    TWO_PI,
    Params,
    first_velocity_zero,
    stick_excess,
    stick_exit,
    stick_margin,
    tolerances,
)
from centripush.models.periodic.shooting import Stuck, initial_mode
from centripush.models.platform import blocking_force

#: the types a formula evaluates with :mod:`math` (not numpy's scalar functions)
_PLAIN = frozenset({float, int, np.float64})


def load_slip(p: Any, s: float, force: Any, phi0: Any, v0: Any, theta: Any) -> tuple[Any, Any]:
    """(v [m/s], x [m]) at phase θ of a slip in direction s from (φ0, v0)."""
    w, m, ub, mu = p[2], p[3], p[4], p[5]
    # plain numbers (the scalar calls of Brent's method in the shooting): math, which
    # is several times faster than numpy's scalar functions
    plain = all(type(a) in _PLAIN for a in (w, m, ub, mu, force, phi0, v0, theta))
    xp = math if plain else array_module(w, m, ub, mu, force, phi0, v0, theta)
    f0 = ub * w**2
    c = force + s * mu * m * G
    d = theta - phi0
    mw = m * w
    v = (
        v0
        + (
            f0 * (xp.cos(phi0) - xp.cos(theta))
            - c * d
            - s * mu * f0 * (xp.sin(theta) - xp.sin(phi0))
        )
        / mw
    )
    # x = (1/ω) ∫ v dθ
    ix = (
        f0 * (xp.cos(phi0) * d - (xp.sin(theta) - xp.sin(phi0)))
        - c * d * d / 2.0
        + s * mu * f0 * ((xp.cos(theta) - xp.cos(phi0)) + xp.sin(phi0) * d)
    )
    x = (v0 * d + ix / mw) / w
    return v, x


@dataclass(frozen=True)
class LoadOrbit:
    """Periodic orbit of the platform under constant load."""

    force: float  # N, the opposing load F
    mean_velocity: float  # m/s, v̄
    modes: tuple[int, ...]  # mode sequence (0 stick, ±1 slip), from a segment start
    phases: tuple[float, ...]  # rad, start phase of each segment (one period)
    multiple: int  # period multiple


def _slip_end(p: Params, s: int, force: float, phi0: float, v0: float, stop: float) -> float | None:
    pv = p.vector()

    def vel(th: Any) -> Any:
        return load_slip(pv, s, force, phi0, v0, th)[0]

    dth = TWO_PI / 96.0
    return first_velocity_zero(vel, s, phi0, dth, stop, 1e-15, v0 == 0.0)


def _advance(
    p: Params, force: float, theta: float, v: float, stop: float
) -> tuple[float, float, list[tuple[int, float]]]:
    """Exact trajectory to ``stop``: (v, displacement, [(mode, start phase), ...])."""
    segs: list[tuple[int, float]] = []
    x = 0.0
    mode = initial_mode(p, theta, force, v)
    pv = p.vector()
    while theta < stop - 1e-14:
        if len(segs) > 10000:
            raise RuntimeError("too many segments")
        if mode == STICK:
            ex = stick_exit(p, theta, force)
            if ex is None:
                raise Stuck
            segs.append((STICK, theta))
            if ex[0] >= stop:
                return 0.0, x, segs
            theta, mode = ex
            continue
        s = mode
        end = _slip_end(p, s, force, theta, v, stop)
        segs.append((s, theta))
        if end is None:
            v1, dx = load_slip(pv, s, force, theta, v, stop)
            return float(v1), x + float(dx), segs
        x += float(load_slip(pv, s, force, theta, v, end)[1])
        theta, v = end, 0.0
        mode = -s if stick_margin(p, -s, theta, force) > 0 else STICK
    return v, x, segs


def platform_orbit(p: Params, force: float) -> LoadOrbit:
    """Periodic orbit and mean velocity v̄(F) of the platform under constant load F [N].

    Raises :class:`Stuck` when the platform never slips (below onset, or |F| beyond the
    blocking force so that it only sticks).
    """
    scale = p.m * p.w

    def pmap(u: float, m: int = 1) -> float:
        return scale * _advance(p, force, 0.0, u / scale, TWO_PI * m)[0]

    u = 0.0
    for _ in range(6):
        u = pmap(u)
    m = 1
    for _ in range(60):  # secant / Newton on the 1-D map
        fu = pmap(u) - u
        if abs(fu) < 1e-13 * max(p.f0, 1e-12):
            break
        h = 1e-7 * max(p.f0, 1e-12)
        slope = (pmap(u + h) - (u + h) - fu) / h
        if slope == 0:
            break
        u -= fu / slope
    else:
        raise RuntimeError("no periodic orbit of the loaded platform")
    v0 = u / scale
    _, _, segs = _advance(p, force, 0.0, v0, TWO_PI * (m + 1))
    starts = [sg for sg in segs if sg[1] > 0.0]
    if not starts:
        raise RuntimeError("the platform slips without a pause: no periodic orbit under this load")
    first = starts[0][1]
    orbit = [sg for sg in starts if sg[1] < first + TWO_PI * m - 1e-10]
    _, x1, _ = _advance(p, force, 0.0, v0, TWO_PI * m)
    return LoadOrbit(
        force=force,
        mean_velocity=x1 * p.w / (TWO_PI * m),
        modes=tuple(sg[0] for sg in orbit),
        phases=tuple(sg[1] for sg in orbit),
        multiple=m,
    )


def load_residuals(
    p: Any, force: Any, modes: tuple[int, ...], phases: Any, multiple: int
) -> tuple[list[Any], Any]:
    """Switching equations of a constant-load orbit and its mean velocity (CasADi or numpy).

    ``phases`` are the n segment start phases; segment i ends at phase i+1 (the last at
    φ_0 + 2π m).  Residuals [N]: stick → slip s: s(F0 sin φ − F) − μ_s N(φ) = 0; slip end:
    M_t ω v = 0.  Returns (residuals, v̄).
    """
    n = len(modes)
    res: list[Any] = []
    disp: Any = 0.0
    w, m = p[2], p[3]
    for i in range(n):
        a = phases[i]
        b = phases[i + 1] if i + 1 < n else phases[0] + TWO_PI * multiple
        nxt = modes[(i + 1) % n]
        if modes[i] == STICK:
            res.append(stick_margin(p, float(nxt), b, force))
        else:
            v, x = load_slip(p, float(modes[i]), force, a, 0.0, b)
            res.append(m * w * v)
            disp = disp + x
    return res, disp * w / (TWO_PI * multiple)


_SOLVERS: dict[tuple[tuple[int, ...], int, str], tuple[ca.Function, ca.Function]] = {}


def load_solver(
    modes: tuple[int, ...], multiple: int, plugin: str = "newton"
) -> tuple[ca.Function, ca.Function]:
    """(rootfinder (phases0, [p; F]) -> phases, v̄ function (phases, p, F)), cached by
    sequence; ``plugin``: CasADi's rootfinder (``"fast_newton"``: the same Newton
    iteration in a form CasADi can generate as C, :mod:`.native`)."""
    key = (modes, multiple, plugin)
    if key not in _SOLVERS:
        n = len(modes)
        ph = ca.SX.sym("ph", n)
        ps = ca.SX.sym("p", 7)
        fs = ca.SX.sym("F")
        res, vbar = load_residuals(ps, fs, modes, ph, multiple)
        rf = ca.rootfinder(
            "vbar_orbit",
            plugin,
            {"x": ph, "p": ca.vertcat(ps, fs), "g": ca.vertcat(*res)},
            {
                "abstol": 1e-13,
                "abstolStep": 1e-16,
                "max_iter": 30,
                "error_on_fail": False,
                "show_eval_warnings": False,
            },
        )
        _SOLVERS[key] = (rf, ca.Function("vbar", [ph, ps, fs], [vbar]))
    return _SOLVERS[key]


def mean_velocity_symbolic(p_sym: Any, force_sym: Any, orbit: LoadOrbit) -> tuple[Any, Any]:
    """(v̄, phases) as CasADi MX expressions of (p, F) via a rootfinder on the switching phases."""
    rf, vfun = load_solver(orbit.modes, orbit.multiple)
    sol = rf(ca.DM(list(orbit.phases)), ca.vertcat(p_sym, force_sym))
    return vfun(sol, p_sym, force_sym), sol


_OFFSET_NODES, _OFFSET_WEIGHTS = np.polynomial.legendre.leggauss(12)


def mean_offset(p: Any, force: Any, modes: tuple[int, ...], phases: Any, multiple: int) -> Any:
    """ξ̄ [m]: mean position over the orbit ahead of its ramp, from the forward-slip start.

    With x = 0 at the start of the orbit's first forward slip and the orbit advancing
    Δ = v̄ m T, ξ̄ = (1/2π m) ∫ x dθ − Δ/2 over one orbit (phases of ``phases``, the n
    segment starts; 12-point Gauss–Legendre per slip, exact to rounding on these
    smooth closed forms).  It is what the window average of docs/model.md §4 sees ahead of
    the contact point in the first period: a push that starts at a slip start has a
    window-mean compression ξ̄ at once (numpy or CasADi).
    """
    n = len(modes)
    i0 = modes.index(1) if 1 in modes else 0
    x_start: Any = 0.0
    area: Any = 0.0
    for j in range(n):
        i = (i0 + j) % n
        lap = TWO_PI * multiple if i0 + j >= n else 0.0
        a = phases[i] + lap
        b = (phases[i + 1] if i + 1 < n else phases[0] + TWO_PI * multiple) + lap
        if modes[i] == STICK:
            area = area + x_start * (b - a)
            continue
        half, mid = (b - a) / 2.0, (b + a) / 2.0
        acc: Any = 0.0
        if array_module(p, force, a, b) is np:  # numeric: all nodes at once
            xs = load_slip(p, float(modes[i]), force, a, 0.0, mid + half * _OFFSET_NODES)[1]
            acc = float(np.dot(_OFFSET_WEIGHTS, xs))
        else:
            # Python floats: numpy scalars times CasADi symbols dispatch slowly
            for node, weight in zip(_OFFSET_NODES.tolist(), _OFFSET_WEIGHTS.tolist(), strict=True):
                x = load_slip(p, float(modes[i]), force, a, 0.0, mid + half * node)[1]
                acc = acc + weight * x
        area = area + x_start * (b - a) + half * acc
        x_start = x_start + load_slip(p, float(modes[i]), force, a, 0.0, b)[1]
    return area / (TWO_PI * multiple) - x_start / 2.0


_UNIT_GRID = np.linspace(0.0, 1.0, 33)


def load_orbit_margin(p: Any, force: Any, orbit: LoadOrbit, phases: Any) -> Any:
    """Largest violation of the admissibility of solved phases for ``orbit``'s sequence
    under load F (> 0: not an orbit of that sequence; numpy or CasADi).

    Checks, on a grid of every segment: positive durations; the stick inequality
    |F0 sin θ − F| <= μ_s N on every stick; the velocity sign inside every slip; at a
    slip end, the stick condition (next stick) or the break-away in the opposite
    direction (next reversal).
    """
    modes, n = orbit.modes, len(orbit.modes)
    xp = array_module(p, force, phases)
    tol_f, tol_v = tolerances(p)
    margins: list[Any] = []
    for i, mode in enumerate(modes):
        a = phases[i]
        b = phases[i + 1] if i + 1 < n else phases[0] + TWO_PI * orbit.multiple
        margins.append(1e-10 - (b - a))
        if mode == STICK:
            theta = a + (b - a) * constant_grid(xp, _UNIT_GRID[:-1])
            margins.append(stick_excess(p, theta, force) - tol_f)
            continue
        theta = a + (b - a) * constant_grid(xp, _UNIT_GRID[1:-1])
        v, _ = load_slip(p, float(mode), force, a, 0.0, theta)
        margins.append(-mode * v - tol_v)
        nxt = modes[(i + 1) % n]
        if nxt == STICK:
            margins.append(stick_excess(p, b, force) - tol_f)
        elif nxt == -mode:
            margins.append(-stick_margin(p, float(nxt), b, force) - tol_f)
        else:
            margins.append(1.0)  # never admissible
    return vmax(margins)


def mean_velocity(p: Params, force: float) -> float:
    """v̄(F) [m/s] of the platform under constant opposing load F [N]; 0 when it sticks for ever."""
    try:
        return platform_orbit(p, force).mean_velocity
    except Stuck:
        return 0.0


def stall_force(p: Params) -> float:
    """The load F at which v̄(F) = 0 [N] (between 0 and the blocking force); nan if v̄(0) <= 0."""
    fb = float(blocking_force(p.m, p.ub, p.w, p.mus))
    if fb <= 0:
        return math.nan
    v0 = mean_velocity(p, 0.0)
    if v0 <= 0:
        return math.nan

    def vbar(force: float) -> float:
        try:
            return platform_orbit(p, force).mean_velocity
        except Stuck:
            return 0.0
        except RuntimeError:  # slides backwards without bound: v̄ -> -inf
            return -math.inf

    lo, hi = 0.0, math.nan
    for f in np.linspace(0.0, fb, 17)[1:]:
        if vbar(float(f)) < 0:
            hi = float(f)
            break
        lo = float(f)
    if math.isnan(hi):
        return math.nan
    return float(brentq(lambda f: max(vbar(f), -1.0), lo, hi, xtol=1e-12))
