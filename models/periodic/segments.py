"""Closed-form segments of the static-object push (docs/model.md §3–4).

Object fixed, tip attached, bilateral spring: state (δ, v), δ̇ = v, v the platform
velocity [m/s], θ = ω t the motor phase [rad].

- slip s = ±1:  M_t v̇ = F0 sin θ − (k δ + b v) − s μ (M_t g + F0 cos θ)
- stick (v = 0, δ frozen) while |F0 sin θ − k δ| <= μ_s N(θ), N = M_t g + F0 cos θ.

Each slip is a linear ODE with constant + sinusoidal forcing, solved in closed form
(:func:`slip_state`); the stick conditions and stick exits are closed forms too
(:func:`stick_margin`, :func:`stick_excess`, :func:`stick_exit`).  Every formula takes
the parameter vector ``p`` = (k, b, ω, M_t, n m_e r, μ, μ_s) of floats or CasADi symbols
and works on both backends (:mod:`centripush.models.backend`).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import casadi as ca
import numpy as np
from scipy.optimize import brentq

from centripush.models.backend import array_module
from centripush.models.conventions import ROUNDING, moving_threshold
from centripush.models.parameters import Case, G

__all__ = [
    "MODE_NAMES",
    "PARAM_NAMES",
    "STICK",
    "TWO_PI",
    "Params",
    "first_velocity_zero",
    "params_of",
    "slip_impulse",
    "slip_state",
    "stick_excess",
    "stick_exit",
    "stick_margin",
    "tolerances",
]

STICK = 0
TWO_PI = 2.0 * math.pi
#: the name of each mode in results: stick, forward slip, backward slip
MODE_NAMES = {STICK: "stick", 1: "slip+", -1: "slip-"}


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


def params_of(
    case: Case, k: float | None = None, b: float | None = None, w: float | None = None
) -> Params:
    """The parameters of ``case`` at (k [N/m], b [N·s/m], ω [rad/s]), each defaulting to
    the case's value: the vector the switching equations take (:data:`PARAM_NAMES`)."""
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


PARAM_NAMES = ("k", "b", "omega", "total_mass", "unbalance", "friction", "friction_static")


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
    and :func:`~centripush.models.conventions.moving_threshold` [m/s] (the velocity one
    is also the motion-onset test of v̄_free)."""
    w, m, ub = p[2], p[3], p[4]
    return ROUNDING * ub * w**2, moving_threshold(ub, w, m)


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


def first_velocity_zero(
    vel: Callable[[Any], Any],
    s: float,
    start: float,
    step: float,
    stop: float,
    xtol: float,
    from_rest: bool,
) -> float | None:
    """The first zero of a slip's velocity after ``start`` (time or phase), or None if
    none is found before ``stop``.

    ``vel`` evaluates the velocity (vectorised) of a slip in direction s that starts at
    ``start``; from rest (``from_rest``: v = 0 at the start) the slip first develops on
    a geometric grid step·2^-12 .. step·2^-1 (no development: a grazing slip, ``start``
    returned).  The
    velocity is then scanned in chunks of 256 steps for its first sign change, which
    Brent's method refines to ``xtol``.
    """
    anchor = start
    if from_rest:
        early = start + step * 2.0 ** -np.arange(12, 0, -1)
        ve = s * vel(early)
        pos = np.nonzero(ve > 0)[0]
        if len(pos) == 0:
            return start  # grazing: no slip develops
        anchor = float(early[pos[0]])
        neg = np.nonzero(ve[pos[0] :] <= 0)[0]
        if len(neg):
            return float(brentq(vel, anchor, early[pos[0] + neg[0]], xtol=xtol, rtol=1e-14))
    at = anchor
    while at < stop:
        xs = at + step * np.arange(1, 257)
        neg = np.nonzero(s * vel(xs) <= 0)[0]
        if len(neg):
            j = neg[0]
            lo = at if j == 0 else float(xs[j - 1])
            end = float(brentq(vel, lo, float(xs[j]), xtol=xtol, rtol=1e-14))
            return end if end <= stop else None
        at = float(xs[-1])
    return None
