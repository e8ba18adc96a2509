"""Exact event-driven shooting of the static-object push (docs/model.md §4).

:func:`advance` strings the closed-form segments of :mod:`.segments` together exactly
(slip ends located by a scan plus Brent's method on the closed form, stick exits in
closed form); :func:`find_orbit` finds a periodic orbit of the return map at
θ ≡ 0 (mod 2π) by iteration and Newton, tries period multiples 1..4, keeps the first
stable one and reads its mode sequence.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

__all__ = ["Orbit", "Segment", "Stuck", "advance", "find_orbit", "initial_mode"]

from centripush.models.periodic.segments import (
    STICK,
    TWO_PI,
    Params,
    first_velocity_zero,
    slip_state,
    stick_exit,
    stick_margin,
)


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


def initial_mode(p: Params, theta: float, spring: float, v: float) -> int:
    """The mode at phase θ [rad] with velocity v [m/s] and spring force (or load) [N]:
    the slip in the direction of v, else the slip whose stick condition fails, else stick."""
    if v > 0:
        return 1
    if v < 0:
        return -1
    if stick_margin(p, 1.0, theta, spring) > 0:
        return 1
    if stick_margin(p, -1.0, theta, spring) > 0:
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

    return first_velocity_zero(vel, s, 0.0, dt, horizon, 1e-16, v0 == 0.0)


def advance(
    p: Params, theta: float, delta: float, v: float, theta_stop: float, mode: int | None = None
) -> tuple[float, float, int, list[Segment]]:
    """Exact trajectory from (θ, δ, v) to θ_stop; returns (δ, v, mode, segments) there."""
    segs: list[Segment] = []
    if mode is None:
        mode = initial_mode(p, theta, p.k * delta, v)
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
