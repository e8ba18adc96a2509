"""Closed-form segments and exact event-driven shooting of the static-object push.

The system (MODEL.md §3–4, object fixed, tip attached, bilateral spring): state
(δ, v), δ̇ = v, v the platform velocity [m/s], θ = ω t the motor phase [rad].

- slip s = ±1:  M_t v̇ = F0 sin θ − (k δ + b v) − s μ (M_t g + F0 cos θ)
- stick (v = 0, δ frozen) while |F0 sin θ − k δ| <= μ_s N(θ), N = M_t g + F0 cos θ.

Each slip is a linear ODE with constant + sinusoidal forcing, solved in closed form
(:func:`slip_state`, written once for numpy and CasADi).  Stick exits are closed forms
too (:func:`stick_exit`).  :func:`advance` strings segments together exactly (events
located by a scan plus Brent's method on the closed form); :func:`find_orbit` finds a
periodic orbit of the return map at θ ≡ 0 (mod 2π) by iteration and Newton, tries
period multiples 1..4 and keeps the first stable one, and reads its mode sequence.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import casadi as ca
import numpy as np
from scipy.optimize import brentq

from centripush.models.parameters import G

STICK = 0
TWO_PI = 2.0 * math.pi


@dataclass(frozen=True)
class Params:
    """Parameters of the static-object push, SI."""

    k: float  # N/m, stiffness
    b: float  # N·s/m, damping
    w: float  # rad/s, ω
    m: float  # kg, M_t
    ub: float  # kg·m, n m_e r
    mu: float  # –, kinetic friction
    mus: float  # –, static friction

    @property
    def f0(self) -> float:
        """F0 = n m_e r ω² [N]."""
        return self.ub * self.w**2

    def vector(self) -> list[float]:
        return [self.k, self.b, self.w, self.m, self.ub, self.mu, self.mus]

    def __getitem__(self, i: int) -> float:
        return self.vector()[i]


PARAM_NAMES = ("k", "b", "omega", "total_mass", "unbalance", "friction", "friction_static")


_SYMBOLIC = (ca.SX, ca.MX, ca.DM)


def array_module(*args: Any) -> Any:
    """casadi if any argument is a CasADi matrix, else numpy (one formula, two backends)."""
    for a in args:
        if isinstance(a, _SYMBOLIC):
            return ca
    return np


def slip_state(p: Any, s: Any, phi0: Any, delta0: Any, v0: Any, t: Any) -> tuple[Any, Any, Any]:
    """(δ, v, v̇) at local time t [s] of a slip in direction s started at (φ0, δ0, v0).

    ``p`` is a sequence (k, b, ω, M_t, n m_e r, μ, μ_s) of floats or CasADi symbols.
    Forcing f(θ) = F0 sin θ − s μ F0 cos θ − s μ M_t g; particular solution
    δ_p = R/k + c_r cos θ − c_i sin θ from the receptance 1/(k − M_t ω² + i b ω);
    homogeneous part with a = b/(2 M_t), ω_d² = k/M_t − a² (cos/sin, or cosh/sinh when
    overdamped).
    """
    k, b, w, m, ub, mu = p[0], p[1], p[2], p[3], p[4], p[5]
    xp = array_module(k, b, w, m, ub, mu, phi0, delta0, v0, t)
    f0 = ub * w**2
    pp, qq, rr = f0, -s * mu * f0, -s * mu * m * G
    d = k - m * w**2
    e = b * w
    den = d * d + e * e
    cr = (qq * d - pp * e) / den
    ci = -(pp * d + qq * e) / den
    th0 = phi0
    th = phi0 + w * t
    dp0 = rr / k + cr * xp.cos(th0) - ci * xp.sin(th0)
    vp0 = w * (-cr * xp.sin(th0) - ci * xp.cos(th0))
    dp = rr / k + cr * xp.cos(th) - ci * xp.sin(th)
    vp = w * (-cr * xp.sin(th) - ci * xp.cos(th))
    a = b / (2.0 * m)
    wn2 = k / m
    wd2 = wn2 - a * a
    if xp is np:
        wd = math.sqrt(abs(float(wd2)))
        if wd2 > 0:
            c, sn = np.cos(wd * t), np.sin(wd * t) / wd
        else:
            c, sn = np.cosh(wd * t), np.sinh(wd * t) / wd
    else:
        wd = ca.sqrt(ca.fabs(wd2))
        c = ca.if_else(wd2 > 0, ca.cos(wd * t), ca.cosh(wd * t))
        sn = ca.if_else(wd2 > 0, ca.sin(wd * t), ca.sinh(wd * t)) / wd
    c1 = delta0 - dp0
    vv0 = v0 - vp0
    ex = xp.exp(-a * t)
    delta = dp + ex * (c1 * (c + a * sn) + vv0 * sn)
    v = vp + ex * (-c1 * wn2 * sn + vv0 * (c - a * sn))
    force = f0 * xp.sin(th) - s * mu * (m * G + f0 * xp.cos(th))
    acc = (force - k * delta - b * v) / m
    return delta, v, acc


def slip_impulse(p: Any, s: float, phi0: Any, phi1: Any) -> Any:
    """ω ∫ F_c dt over a slip from v = 0 to v = 0: ∫ f(θ) dθ [N·rad] (momentum balance)."""
    _, _, w, m, ub, mu = p[0], p[1], p[2], p[3], p[4], p[5]
    xp = array_module(w, m, ub, mu, phi0, phi1)
    f0 = ub * w**2
    return (
        f0 * (xp.cos(phi0) - xp.cos(phi1))
        - s * mu * f0 * (xp.sin(phi1) - xp.sin(phi0))
        - s * mu * m * G * (phi1 - phi0)
    )


def stick_margin(p: Any, s: float, theta: Any, spring: Any) -> Any:
    """s (F0 sin θ − kδ) − μ_s N(θ) [N]: > 0 where a stick at spring force kδ breaks in s."""
    w, m, ub, mus = p[2], p[3], p[4], p[6]
    xp = array_module(w, m, ub, mus, theta, spring)
    f0 = ub * w**2
    return s * (f0 * xp.sin(theta) - spring) - mus * (m * G + f0 * xp.cos(theta))


def stick_excess(p: Any, theta: Any, spring: Any) -> Any:
    """max over s = ±1 of :func:`stick_margin`: |F0 sin θ − kδ| − μ_s N(θ) [N]; > 0 where
    a stick at spring force (or load) kδ cannot hold."""
    w, m, ub, mus = p[2], p[3], p[4], p[6]
    xp = array_module(w, m, ub, mus, theta, spring)
    f0 = ub * w**2
    return xp.fabs(f0 * xp.sin(theta) - spring) - mus * (m * G + f0 * xp.cos(theta))


def tolerances(p: Any) -> tuple[Any, Any]:
    """(force, velocity) rounding tolerances of the admissibility checks: 1e-9 F0 [N]
    and 1e-9 F0 / (M_t ω) [m/s] (also the motion-onset test of v̄_free)."""
    w, m, ub = p[2], p[3], p[4]
    tol_f = 1e-9 * ub * w**2
    return tol_f, tol_f / (m * w)


def vmax(values: list[Any]) -> Any:
    """Largest entry of a list of numbers, arrays or CasADi columns."""
    if array_module(*values) is np:
        return max(float(np.max(v)) for v in values)
    return ca.mmax(ca.vertcat(*values))


def constant_grid(xp: Any, values: np.ndarray) -> Any:
    """A constant grid for backend ``xp``: the numpy array, or a CasADi column."""
    return values if xp is np else ca.DM(values)


def stick_exit(p: Params, theta: float, spring: float) -> tuple[float, int] | None:
    """First phase after ``theta`` at which a stick at spring force kδ = ``spring`` breaks.

    Forward: F0 √(1+μ_s²) sin(θ − β) = kδ + μ_s M_t g, crossing upward; backward:
    F0 √(1+μ_s²) sin(θ + β) = kδ − μ_s M_t g, crossing downward; β = atan μ_s.
    Returns (phase, direction) or None when the stick holds for ever.
    """
    f0, mus = p.f0, p.mus
    amp = f0 * math.hypot(1.0, mus)
    beta = math.atan(mus)
    cands: list[tuple[float, int]] = []
    r = (spring + mus * p.m * G) / amp
    if abs(r) <= 1.0:
        cands.append((beta + math.asin(r), 1))
    r = (spring - mus * p.m * G) / amp
    if abs(r) <= 1.0:
        cands.append((math.pi - beta - math.asin(r), -1))
    best: tuple[float, int] | None = None
    for phase, direction in cands:
        # the first occurrence strictly after theta
        n = math.floor((theta - phase) / TWO_PI) + 1
        at = phase + n * TWO_PI
        if at - theta < 1e-13:
            at += TWO_PI
        if best is None or at < best[0]:
            best = (at, direction)
    return best


@dataclass(frozen=True)
class Segment:
    """One mode segment of a trajectory."""

    mode: int  # 0 stick, +1 forward slip, −1 backward slip
    phi0: float  # rad, start phase
    phi1: float  # rad, end phase
    delta0: float  # m, compression at the start
    v0: float  # m/s, velocity at the start


class Stuck(Exception):
    """The platform sticks for ever (no slip in a whole cycle)."""


def _initial_mode(p: Params, theta: float, delta: float, v: float) -> int:
    if v > 0:
        return 1
    if v < 0:
        return -1
    if stick_margin(p, 1.0, theta, p.k * delta) > 0:
        return 1
    if stick_margin(p, -1.0, theta, p.k * delta) > 0:
        return -1
    return STICK


def _slip_end(
    p: Params, s: int, phi0: float, delta0: float, v0: float, horizon: float
) -> float | None:
    """Local time of the first v = 0 of the slip, or None if not within ``horizon`` [s]."""
    period = TWO_PI / p.w
    wd = math.sqrt(abs(p.k / p.m - (p.b / (2 * p.m)) ** 2))
    dt = min(period, TWO_PI / max(wd, 1e-9)) / 96.0
    pv = p.vector()

    def vel(t: Any) -> Any:
        return slip_state(pv, s, phi0, delta0, v0, t)[1]

    if v0 == 0.0:
        early = dt * 2.0 ** -np.arange(12, 0, -1)
        ve = s * vel(early)
        pos = np.nonzero(ve > 0)[0]
        if len(pos) == 0:
            return 0.0  # grazing: no slip develops
        t_anchor = float(early[pos[0]])
        neg = np.nonzero(ve[pos[0] :] <= 0)[0]
        if len(neg):
            return float(brentq(vel, t_anchor, early[pos[0] + neg[0]], xtol=1e-16, rtol=1e-14))
    else:
        t_anchor = 0.0
    start = t_anchor
    chunk = 256
    while start < horizon:
        ts = start + dt * np.arange(1, chunk + 1)
        vs = s * vel(ts)
        neg = np.nonzero(vs <= 0)[0]
        if len(neg):
            j = neg[0]
            lo = start if j == 0 else float(ts[j - 1])
            t_end = float(brentq(vel, lo, float(ts[j]), xtol=1e-16, rtol=1e-14))
            return t_end if t_end <= horizon else None
        start = float(ts[-1])
    return None


def advance(
    p: Params, theta: float, delta: float, v: float, theta_stop: float, mode: int | None = None
) -> tuple[float, float, int, list[Segment]]:
    """Exact trajectory from (θ, δ, v) to θ_stop; returns (δ, v, mode, segments) there."""
    segs: list[Segment] = []
    if mode is None:
        mode = _initial_mode(p, theta, delta, v)
    guard = 0
    while theta < theta_stop - 1e-14:
        guard += 1
        if guard > 10000:
            raise RuntimeError("too many segments")
        if mode == STICK:
            ex = stick_exit(p, theta, p.k * delta)
            if ex is None:
                raise Stuck
            at, direction = ex
            if at >= theta_stop:
                segs.append(Segment(STICK, theta, theta_stop, delta, 0.0))
                return delta, 0.0, STICK, segs
            segs.append(Segment(STICK, theta, at, delta, 0.0))
            theta, v, mode = at, 0.0, direction
            continue
        s = mode
        horizon = (theta_stop - theta) / p.w
        te = _slip_end(p, s, theta, delta, v, horizon)
        if te is None:
            d1, v1, _ = slip_state(p.vector(), s, theta, delta, v, horizon)
            segs.append(Segment(s, theta, theta_stop, delta, v))
            return float(d1), float(v1), s, segs
        d1 = float(slip_state(p.vector(), s, theta, delta, v, te)[0])
        theta1 = theta + p.w * te
        if te > 0:
            segs.append(Segment(s, theta, theta1, delta, v))
        theta, delta, v = theta1, d1, 0.0
        spring = p.k * delta
        if stick_margin(p, -s, theta, spring) > 0:
            mode = -s  # reversal: the opposite slip starts at once
        else:
            mode = STICK  # (a grazing slip, te = 0, also ends here)
    return delta, v, mode, segs


@dataclass(frozen=True)
class Orbit:
    """A periodic orbit found by shooting."""

    multiple: int  # period multiple m (orbit period m T)
    segments: tuple[Segment, ...]  # one orbit, starting at a segment start (v = 0)
    state0: tuple[float, float]  # (δ, v) at θ = 0
    spectral_radius: float  # of the return map's Jacobian (< 1: stable)
    newton_iterations: int


def _map(p: Params, x: np.ndarray, m: int) -> np.ndarray:
    """Return map over m periods in scaled variables (k δ, M_t ω v) [N]."""
    delta, v = x[0] / p.k, x[1] / (p.m * p.w)
    d1, v1, _, _ = advance(p, 0.0, delta, v, TWO_PI * m)
    return np.array([p.k * d1, p.m * p.w * v1])


def _jac(p: Params, x: np.ndarray, m: int, fx: np.ndarray, scale: float) -> np.ndarray:
    jac = np.empty((2, 2))
    for j in range(2):
        h = 1e-7 * scale
        xh = x.copy()
        xh[j] += h
        jac[:, j] = (_map(p, xh, m) - fx) / h
    return jac


def find_orbit(p: Params, guess_force: float, iterations: int = 12) -> Orbit:
    """Periodic orbit of the static-object push, its period multiple and sequence.

    Iterates the return map from rest at spring force ``guess_force`` [N], then
    Newton on P^m(x) = x (finite-difference Jacobian) for m = 1, 2, 3, 4, keeping the
    first orbit whose return map is stable.  Raises :class:`Stuck` below onset and
    RuntimeError when no orbit is found.
    """
    scale = max(abs(guess_force), p.f0 * 1e-3)
    x = np.array([guess_force, 0.0])
    for _ in range(iterations):
        x = _map(p, x, 1)
    last_err = "no orbit"
    candidates: list[tuple[int, np.ndarray, float, int]] = []
    for m in (1, 2, 3, 4):
        xm = x.copy()
        if m > 1:
            for _ in range(40):
                xm = _map(p, xm, 1)
        ok = False
        its = 0
        for _ in range(1, 40):
            its += 1
            fx = _map(p, xm, m)
            r = fx - xm
            if np.max(np.abs(r)) < 1e-12 * scale:
                ok = True
                break
            jac = _jac(p, xm, m, fx, scale)
            try:
                step = np.linalg.solve(jac - np.eye(2), -r)
            except np.linalg.LinAlgError:
                break
            lim = 0.5 * scale
            nrm = np.max(np.abs(step))
            if nrm > lim:
                step *= lim / nrm
            xm = xm + step
        if not ok:
            last_err = f"Newton on the {m}-period return map did not converge"
            continue
        fx = _map(p, xm, m)
        rho = float(np.max(np.abs(np.linalg.eigvals(_jac(p, xm, m, fx, scale)))))
        candidates.append((m, xm, rho, its))
        if rho < 1.0 - 1e-9:
            break
    else:
        if not candidates:
            raise RuntimeError(last_err)
    m, xm, rho, its = min(candidates, key=lambda c: (c[2] >= 1.0 - 1e-9, c[0]))
    delta, v = xm[0] / p.k, xm[1] / (p.m * p.w)
    # one orbit starting at the first segment start after θ = 0
    _, _, _, segs = advance(p, 0.0, delta, v, TWO_PI * (m + 1))
    starts = [sg for sg in segs if sg.phi0 > 0.0]
    first = starts[0].phi0
    orbit = tuple(sg for sg in starts if sg.phi0 < first + TWO_PI * m - 1e-10)
    # reduce to the primitive period if the m-orbit repeats a shorter one
    return Orbit(m, orbit, (delta, v), rho, its)
