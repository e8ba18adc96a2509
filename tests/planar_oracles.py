"""Reference solvers of the planar model for the tests (docs/model.md §12).

:func:`solve_friction` solves the per-step friction problem (1) of
:mod:`centripush.models.planar.friction` for any friction blocks with numpy arrays: the
stick, pivot and slide patterns tried generically, then the module's dual iteration.  It
is a second, independent implementation of what :class:`SupportProblem` solves with
floats for three supports and the tip; the tests compare both with a conic solver.

Patterns (module docstring of ``friction``): (iii) v = 0 with the witness λ_i = c_i G_i m,
(Σ c_i G_iᵀ G_i) m = r; (ii) a pivot about support i, Ω in closed form and λ_i from the
optimality condition; (i) damped Newton with Armijo backtracking.  A candidate is
accepted only when it satisfies the optimality condition to 1e-12 of the problem's scale.
"""

from __future__ import annotations

import math

import numpy as np

from centripush.models.planar.friction import (
    FREE,
    PIVOT,
    SLIDE,
    STICK,
    TOL,
    FrictionBlock,
    FrictionSolution,
    _dual,
    _objective,
)

__all__ = ["solve_friction"]


def _anorm_inv(a_inv: np.ndarray, x: np.ndarray) -> float:
    return math.sqrt(max(float(x @ a_inv @ x), 0.0))


def solve_friction(
    a: np.ndarray,
    r: np.ndarray,
    blocks: list[FrictionBlock],
    warm: np.ndarray | None = None,
    hint: str = SLIDE,
) -> FrictionSolution:
    """Solve the friction problem (1) exactly (module docstring).

    ``warm`` is a start for Newton (the previous step's velocity), ``hint`` the pattern
    tried first.  Raises ``RuntimeError`` only if the dual iteration does not reach its
    tolerance within its budget.
    """
    a_inv = np.linalg.inv(a)
    vf = a_inv @ r
    active = [b for b in blocks if b.c > 0.0]
    if not active:
        return FrictionSolution(vf, tuple(np.zeros(len(b.g)) for b in blocks), FREE, -1, 0)
    scale = _anorm_inv(a_inv, r) + sum(
        b.c * math.sqrt(np.trace(b.g @ a_inv @ b.g.T)) for b in active
    )
    tol = TOL * scale
    order = [hint] + [p for p in (STICK, PIVOT, SLIDE) if p != hint]
    for pattern in order:
        if pattern == STICK:
            sol = _try_stick(a_inv, r, blocks, tol)
        elif pattern == PIVOT:
            sol = _try_pivots(a, a_inv, r, blocks, tol)
        else:
            sol = _try_slide(a, a_inv, r, blocks, warm if warm is not None else vf, tol)
        if sol is not None:
            return sol

    def polish(v: np.ndarray) -> FrictionSolution | None:
        return _try_slide(a, a_inv, r, blocks, v, tol, max_iter=10) or _try_pivots(
            a, a_inv, r, blocks, tol
        )

    return _dual(a, a_inv, r, blocks, vf, polish)


def _try_stick(
    a_inv: np.ndarray, r: np.ndarray, blocks: list[FrictionBlock], tol: float
) -> FrictionSolution | None:
    k = sum(b.c * b.g.T @ b.g for b in blocks)
    try:
        m = np.linalg.solve(k, r)
    except np.linalg.LinAlgError:
        return None
    lam = []
    for b in blocks:
        gm = b.g @ m
        if b.c > 0 and float(np.linalg.norm(gm)) > 1.0 + 1e-12:
            return None
        lam.append(b.c * gm)
    resid = r - sum(b.g.T @ lm for b, lm in zip(blocks, lam, strict=True))
    if _anorm_inv(a_inv, resid) > tol:
        return None
    return FrictionSolution(np.zeros(3), tuple(lam), STICK, -1, 0)


def _pivot_solution(
    a: np.ndarray, a_inv: np.ndarray, r: np.ndarray, blocks: list[FrictionBlock], i: int, tol: float
) -> FrictionSolution | None:
    gi = blocks[i].g
    w = np.cross(gi[0], gi[1])  # the null direction of G_i
    if not np.any(w):
        return None
    w = w / w[2] if w[2] != 0 else w
    aw = float(w @ a @ w)
    beta = float(w @ r)
    speeds = [float(np.linalg.norm(b.g @ w)) for b in blocks]
    cc = sum(b.c * s for j, (b, s) in enumerate(zip(blocks, speeds, strict=True)) if j != i)
    if abs(beta) <= cc:
        return None  # Ω = 0: the body at rest (the stick pattern)
    omega = math.copysign(abs(beta) - cc, beta) / aw
    v = omega * w
    lam: list[np.ndarray] = []
    resid = r - a @ v
    for j, b in enumerate(blocks):
        if j == i:
            lam.append(np.zeros(len(b.g)))
            continue
        u = b.g @ v
        nu = float(np.linalg.norm(u))
        if b.c > 0 and nu == 0.0:
            return None  # another point at rest too: not this pattern
        lj = b.c * u / nu if nu > 0 else np.zeros(len(b.g))
        lam.append(lj)
        resid = resid - b.g.T @ lj
    li = np.linalg.solve(gi @ gi.T, gi @ resid)
    if _anorm_inv(a_inv, resid - gi.T @ li) > tol:
        return None
    if float(np.linalg.norm(li)) > blocks[i].c * (1.0 + 1e-12):
        return None
    lam[i] = li
    return FrictionSolution(v, tuple(lam), PIVOT, i, 0)


def _try_pivots(
    a: np.ndarray, a_inv: np.ndarray, r: np.ndarray, blocks: list[FrictionBlock], tol: float
) -> FrictionSolution | None:
    for i, b in enumerate(blocks):
        if b.support and b.c > 0:
            sol = _pivot_solution(a, a_inv, r, blocks, i, tol)
            if sol is not None:
                return sol
    return None


def _gradient(
    a: np.ndarray, r: np.ndarray, blocks: list[FrictionBlock], v: np.ndarray
) -> tuple[np.ndarray, np.ndarray, list[np.ndarray]] | None:
    grad = a @ v - r
    hess = a.copy()
    lam = []
    for b in blocks:
        u = b.g @ v
        nu = float(np.linalg.norm(u))
        if b.c == 0.0:
            lam.append(np.zeros(len(b.g)))
            continue
        if nu == 0.0:
            return None
        n = u / nu
        lam.append(b.c * n)
        grad = grad + b.c * (b.g.T @ n)
        proj = np.eye(len(u)) - np.outer(n, n)
        hess = hess + (b.c / nu) * (b.g.T @ proj @ b.g)
    return grad, hess, lam


def _try_slide(
    a: np.ndarray,
    a_inv: np.ndarray,
    r: np.ndarray,
    blocks: list[FrictionBlock],
    v0: np.ndarray,
    tol: float,
    max_iter: int = 40,
) -> FrictionSolution | None:
    v = v0.astype(float).copy()
    for it in range(max_iter):
        gh = _gradient(a, r, blocks, v)
        if gh is None:
            return None
        grad, hess, lam = gh
        if _anorm_inv(a_inv, grad) <= tol:
            return FrictionSolution(v, tuple(lam), SLIDE, -1, it)
        d = -np.linalg.solve(hess, grad)
        j0 = _objective(a, r, blocks, v)
        slope = float(grad @ d)
        step = 1.0
        while True:
            vn = v + step * d
            if _objective(a, r, blocks, vn) <= j0 + 1e-4 * step * slope:
                break
            step *= 0.5
            if step < 1e-12:
                return None
        v = vn
    return None
