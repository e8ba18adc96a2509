"""Support loads of the planar platform and its tipping speed (docs/model.md §12).

The three support loads N_a, N_b, N_c solve the vertical force balance and the two
tilting-moment balances about the body x and y axes through the origin (the CM
projected on the ground):

    Σ N_i                 = M_t g − Σ_j F_zj
    Σ y_i N_i             = −Σ_j (y_j F_zj − z_j F_yj) + z_t F_ny − h_c M_t a_y
    Σ (−x_i) N_i          = −Σ_j (z_j F_xj − x_j F_zj) − z_t F_nx + h_c M_t a_x

with the motor forces F_j = m_j r_j ω_j² (sin θ_j e_j − cos θ_j e_z) at their positions
(x_j, y_j, z_j), the horizontal needle force F_n on the platform at the tip height z_t
and the d'Alembert force −M_t a of the CM's horizontal acceleration a (body-frame
components of the ground-frame acceleration) at ``com_height`` h_c.  The platform
weight acts at the CM (no moment about the origin) and the support friction at ground
level (no tilting moment: its effect on the loads is through M_t a, which it is part
of).  Pitch and roll are not dynamic: the platform stays on its three supports, whose
loads take up the tilting moments, until one reaches zero (tipping).  The 3×3 matrix is
invertible exactly when the supports are not collinear (checked by
:class:`PlanarPlatform`), so the loads are a closed form, linear in cos θ_j, sin θ_j,
F_n and a:

    N = N0 + Σ_j ω_j² (Nc_j cos θ_j + Ns_j sin θ_j) + Nf F_n + Na a      (:class:`LoadModel`)

Their sum is N(t) = M_t g + Σ_j m_j r_j ω_j² cos θ_j (§2's N for equal motors in phase);
F_n and a only move load between the supports.  :func:`support_loads` evaluates the
closed form; the stepper of :mod:`models.planar.dynamics` integrates the same
coefficients over each step (with a the step's Δv / h).  A held platform (a clamp, or
every support sticking) has a = 0: the tipping speeds below are the held platform's; a
sliding platform's loads carry M_t a and are those of the planar run.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

from centripush.models.planar.case import PlanarCase
from centripush.models.planar.window import common_period

__all__ = [
    "LoadModel",
    "load_model",
    "support_loads",
    "tipping_speed",
    "tipping_speed_closed_form",
    "tipping_speed_pushing",
]


@dataclass(frozen=True)
class LoadModel:
    """The support loads as a linear function of the motor phases and the needle force.

    ``N = N0 + Σ_j ω_j² (Nc[j] cos θ_j + Ns[j] sin θ_j) + Nf @ F_n + Na @ a`` [N] with
    F_n the body-frame horizontal needle force on the platform [N] and a the body-frame
    horizontal acceleration of the CM [m/s²].
    """

    n0: np.ndarray  # (3,) N, weight only
    nc: np.ndarray  # (n_motors, 3) N s², per unit ω²: cos θ_j part
    ns: np.ndarray  # (n_motors, 3) N s², per unit ω²: sin θ_j part
    nf: np.ndarray  # (3, 2) –, per unit body-frame needle force (x, y)
    na: np.ndarray  # (3, 2) kg, per unit body-frame CM acceleration (x, y): d'Alembert
    inverse: np.ndarray  # (3, 3) the inverse of the balance matrix


def _balance_matrix(case: PlanarCase) -> np.ndarray:
    s = np.array(case.platform.supports, dtype=float)
    return np.array([np.ones(3), s[:, 1], -s[:, 0]])


def load_model(case: PlanarCase) -> LoadModel:
    """The closed form of the support loads of ``case`` (module docstring)."""
    inv = np.linalg.inv(_balance_matrix(case))
    n0 = inv @ np.array([case.weight, 0.0, 0.0])
    nc, ns = [], []
    for m in case.motors:
        x, y, z = m.position
        ex, ey = m.forward
        u = m.unbalance
        # cos part: F_z = −u ω² cos θ  →  rhs = [−F_z, −y F_z, x F_z] per unit ω² cos θ
        nc.append(inv @ np.array([u, u * y, -u * x]))
        # sin part: F_x = u ω² ex sin θ, F_y = u ω² ey sin θ  →  rhs = [0, z F_y, −z F_x]
        ns.append(inv @ np.array([0.0, u * z * ey, -u * z * ex]))
    zt = case.needle.tip[2]
    # needle: rhs = [0, z_t F_ny, −z_t F_nx]
    nf = inv @ _tilt(zt)
    # d'Alembert force −M_t a at the CM height: rhs = [0, −h_c M_t a_y, h_c M_t a_x]
    na = inv @ _tilt(case.platform.com_height) * -case.total_mass
    return LoadModel(n0=n0, nc=np.array(nc), ns=np.array(ns), nf=nf, na=na, inverse=inv)


def _tilt(height: float) -> np.ndarray:
    """(3, 2): the balance's right-hand side per unit horizontal body-frame force (x, y)
    applied at ``height`` [m]: no vertical part, tilting moments (z F_y, −z F_x)."""
    return np.array([[0.0, 0.0], [0.0, height], [-height, 0.0]])


def support_loads(
    case: PlanarCase,
    t: float | np.ndarray,
    needle_force: np.ndarray | tuple[float, float] = (0.0, 0.0),
    model: LoadModel | None = None,
    acceleration: np.ndarray | tuple[float, float] = (0.0, 0.0),
) -> np.ndarray:
    """Support loads (N_a, N_b, N_c) [N] at time(s) ``t`` [s] (module docstring).

    ``needle_force`` is the body-frame horizontal force of the object on the platform
    at the tip [N], ``acceleration`` the body-frame horizontal acceleration of the CM
    [m/s²] (0: a held platform); each of shape (2,) or (len(t), 2).  Returns shape (3,)
    or (len(t), 3).
    """
    lm = load_model(case) if model is None else model
    tt = np.asarray(t, dtype=float)
    out = np.broadcast_to(lm.n0, (*tt.shape, 3)).copy()
    for j, m in enumerate(case.motors):
        th = m.speed * tt + m.phase
        w2 = m.speed**2
        out += w2 * (np.cos(th)[..., None] * lm.nc[j] + np.sin(th)[..., None] * lm.ns[j])
    f = np.asarray(needle_force, dtype=float)
    out += f @ lm.nf.T
    out += np.asarray(acceleration, dtype=float) @ lm.na.T
    return out


def tipping_speed_closed_form(
    case: PlanarCase, needle_force: tuple[float, float] = (0.0, 0.0)
) -> tuple[float, int]:
    """Tipping speed of a held platform [rad/s] and the support that unloads first.

    All motors run at one speed ω (signs and phases as in the case); with θ_j =
    ±ω t + θ0_j every load is N_i = A_i + ω² (C_i cos ωt + S_i sin ωt), A_i = N0_i +
    (Nf F_n)_i, whose minimum over the cycle is A_i − ω² sqrt(C_i² + S_i²): support i
    unloads at ω_i = sqrt(A_i / sqrt(C_i² + S_i²)), the tipping speed is min_i ω_i.
    ``needle_force`` is the constant body-frame force of the object on the held
    platform [N].  Raises ``ValueError`` when the motor speeds differ in magnitude
    (use :func:`tipping_speed`) or a support is unloaded at rest by the needle force.
    """
    if not case.equal_speeds:
        raise ValueError("tipping_speed_closed_form: the motors' |speed| differ")
    lm = load_model(case)
    a = lm.n0 + lm.nf @ np.asarray(needle_force, dtype=float)
    amp = _amplitudes(case, lm)
    if np.any(a <= 0):
        raise ValueError("tipping_speed_closed_form: a support is unloaded at rest")
    with np.errstate(divide="ignore"):
        speeds = np.where(amp > 0, np.sqrt(a / np.where(amp > 0, amp, 1.0)), math.inf)
    i = int(np.argmin(speeds))
    return float(speeds[i]), i


def tipping_speed(
    case: PlanarCase,
    needle_force: tuple[float, float] = (0.0, 0.0),
    *,
    samples: int = 4096,
) -> tuple[float, int]:
    """Tipping speed [rad/s] with all motor speeds scaled by one factor, and the support.

    The motors keep their speed ratios, senses and phases; the speed reported is the
    fastest motor's |ω| at which the smallest support load over time first reaches 0
    with the constant body-frame needle force ``needle_force`` (a held platform).
    Equal |speeds|: the closed form (:func:`tipping_speed_closed_form`).  Otherwise the
    minimum over time is taken on ``samples`` points over the common period (or 2 s when
    the speeds are incommensurate) refined by golden-section search, and the speed by
    Brent's method on that minimum.
    """
    if case.equal_speeds:
        return tipping_speed_closed_form(case, needle_force)
    lm = load_model(case)
    wmax = max(abs(m.speed) for m in case.motors)
    ratios = [m.speed / wmax for m in case.motors]
    span = common_period([m.speed for m in case.motors]) or 2.0
    span *= wmax  # in units of the fastest motor's phase: t' = ω_max t

    def loads(s: float, tau: np.ndarray) -> np.ndarray:
        out = np.broadcast_to(lm.n0 + lm.nf @ np.asarray(needle_force), (*tau.shape, 3)).copy()
        for j, m in enumerate(case.motors):
            w = ratios[j] * s
            th = ratios[j] * tau + m.phase
            out += w * w * (np.cos(th)[..., None] * lm.nc[j] + np.sin(th)[..., None] * lm.ns[j])
        return out

    grid = np.linspace(0.0, span, samples, endpoint=False)

    def min_load(s: float) -> tuple[float, int]:
        vals = loads(s, grid)
        k = np.unravel_index(int(np.argmin(vals)), vals.shape)
        i, t0 = int(k[1]), float(grid[k[0]])
        step = span / samples
        lo, hi = t0 - step, t0 + step
        gr = (math.sqrt(5) - 1) / 2
        for _ in range(60):
            c1, c2 = hi - gr * (hi - lo), lo + gr * (hi - lo)
            if loads(s, np.array([c1]))[0, i] < loads(s, np.array([c2]))[0, i]:
                hi = c2
            else:
                lo = c1
        return float(loads(s, np.array([0.5 * (lo + hi)]))[0, i]), i

    if np.any(lm.n0 + lm.nf @ np.asarray(needle_force) <= 0):
        raise ValueError("tipping_speed: a support is unloaded at rest")
    hi = 1.0
    while min_load(hi)[0] > 0:
        hi *= 2.0
        if hi > 1e8:
            return math.inf, -1
    lo = hi / 2.0 if hi > 1.0 else 0.0
    s = brentq(lambda x: min_load(x)[0], lo, hi, xtol=1e-12 * hi, rtol=1e-14)
    return float(s), min_load(s * (1 + 1e-9))[1]


def tipping_speed_pushing(case: PlanarCase, force: Callable[[float], float]) -> tuple[float, int]:
    """Tipping speed [rad/s] of a held platform whose needle presses with ``force(ω)`` [N].

    Equal |speeds| only: the closed form of :func:`tipping_speed_closed_form` per support,
    with the object's force −F(ω) along the needle axis on the platform, and the speed
    by Brent's method between 0 and the tipping speed without force (or where the
    force-free bound is passed).  ``(inf, -1)`` when no support unloads below 1e6 rad/s.
    """
    d = np.asarray(case.needle.direction, dtype=float)

    def margin(w: float) -> float:
        f = -max(force(w), 0.0) * d
        lm = load_model(case)
        a = lm.n0 + lm.nf @ f
        amp = _amplitudes(case, lm)
        return float(np.min(a - w * w * amp))

    hi = 1.0
    while margin(hi) > 0:
        hi *= 1.5
        if hi > 1e6:
            return math.inf, -1
    lo = hi / 1.5 if hi > 1.0 else 0.0
    w = brentq(margin, lo, hi, xtol=1e-12 * hi, rtol=1e-14)
    lm = load_model(case)
    f = -max(force(w), 0.0) * d
    i = int(np.argmin(lm.n0 + lm.nf @ f - w * w * _amplitudes(case, lm)))
    return float(w), i


def _amplitudes(case: PlanarCase, lm: LoadModel) -> np.ndarray:
    """sqrt(C_i² + S_i²) per unit ω² of each load over a cycle (equal |speeds|)."""
    if not case.equal_speeds:
        raise ValueError("the motors' |speed| differ")
    cos_part = np.zeros(3)
    sin_part = np.zeros(3)
    for j, m in enumerate(case.motors):
        sgn = 1.0 if m.speed > 0 else -1.0
        c0, s0 = math.cos(m.phase), math.sin(m.phase)
        cos_part += lm.nc[j] * c0 + lm.ns[j] * s0
        sin_part += -lm.nc[j] * sgn * s0 + lm.ns[j] * sgn * c0
    return np.hypot(cos_part, sin_part)
