"""The steps identify's estimator is built from (docs/model.md §11): the scan of the
contact times, the bounded least-squares fit, the reweighting of a joint fit to its
maximum likelihood.

Each trace's t_c is found by a scan of its window (:func:`scan_contacts`: one simulation
at the keys, each candidate t_c one interpolation, the offset c in closed form), then
refined with the keys by scipy's trust-region reflective method
(:func:`least_squares_fit`).  Several traces: the likelihood with every σ_i profiled out
is −Σ n_i/2 · log(RSS_i / n_i); its stationary points are those of Σ RSS_i / σ_i² at
σ_i² = RSS_i / n_i, so the weights are iterated to that fixed point (:func:`reweight`,
:data:`WEIGHT_TOL`).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from scipy.optimize import least_squares

from centripush.problems.identification.forward import (
    cumulative_force,
    period_average,
    sample_force,
)
from centripush.problems.identification.problem import FitProblem

__all__ = [
    "FIT_TOL",
    "PHASE_PERIODS",
    "RIPPLE_KEYS",
    "SCAN_POINTS",
    "STAGE1_TOL",
    "WEIGHT_ITERATIONS",
    "WEIGHT_TOL",
    "least_squares_fit",
    "near_windows",
    "reweight",
    "ripple_held",
    "scan_contacts",
]


#: least-squares tolerances (ftol, xtol, gtol) of the averaged start and of the exact fit:
#: a relative cost change of 1e-8 is 1e-4 σ² per 10 000 samples
STAGE1_TOL = 1e-4
FIT_TOL = 1e-8
#: candidate contact times of the start scan (averaged model)
SCAN_POINTS = 400
#: the exact model's t_c scan covers this many periods either side of the averaged fit
PHASE_PERIODS = 3


#: keys that act mainly on the ripple's shape, not on the period-averaged force: held at
#: their start values in the averaged stage (it cannot see them)
RIPPLE_KEYS = ("manipulator.damping", "platform.friction_static")


def ripple_held(prob: FitProblem) -> tuple[int, ...]:
    """The key indices the averaged stage holds (:data:`RIPPLE_KEYS`; none when every
    fitted key is one, so that something is fitted)."""
    held = tuple(i for i, k in enumerate(prob.keys) if k in RIPPLE_KEYS)
    return held if len(held) < len(prob.keys) else ()


def _scan_contact(
    prob: FitProblem, theta: np.ndarray, i: int, lo: float, hi: float, points: int
) -> tuple[float, float]:
    """(t_c, c) of trace i minimising its residual over t_c in [lo, hi] at the keys of θ:
    a scan, refined.

    The model at the keys is simulated once, for the earliest t_c; each candidate t_c
    then costs one interpolation, the offset c its closed form (the mean residual).
    """
    trace = prob.traces[i]
    t, y = trace.time, trace.force
    T = prob.period(i)
    j = prob.tc_index(i)
    theta = theta.copy()
    theta[j : j + 2] = (lo / T, 0.0)
    base = prob.model(theta, i)
    sim = base.simulation
    at = prob.case_at(theta, i)
    k, b = at.manipulator.stiffness, at.manipulator.damping
    s_c = base.start_delay
    integral = cumulative_force(sim)

    def rss(tc: float) -> tuple[float, float]:
        s = t - tc + s_c
        f = (
            period_average(sim, s, T, integral)[0]
            if prob.averaged
            else sample_force(sim, k, b, s)[0]
        )
        c = float(np.mean(y - f))
        return float(np.sum((y - f - c) ** 2)), c

    grid = np.linspace(lo, hi, points)
    best = int(np.argmin([rss(float(tc))[0] for tc in grid]))
    step = grid[1] - grid[0]
    fine = np.linspace(max(grid[best] - step, lo), min(grid[best] + step, hi), 21)
    tc = float(fine[int(np.argmin([rss(float(x))[0] for x in fine]))])
    return tc, rss(tc)[1]


def scan_contacts(
    prob: FitProblem, theta: np.ndarray, windows: Sequence[tuple[float, float]], points: int
) -> np.ndarray:
    """θ with every trace's (t_c, c) from :func:`_scan_contact` over its window [s]."""
    out = theta.copy()
    for i, (lo, hi) in enumerate(windows):
        tc, c = _scan_contact(prob, theta, i, lo, hi, points)
        j = prob.tc_index(i)
        out[j : j + 2] = (tc / prob.period(i), c / prob.sigma0[i])
    return out


def near_windows(
    prob: FitProblem, theta: np.ndarray, windows: Sequence[tuple[float, float]]
) -> list[tuple[float, float]]:
    """Each trace's t_c ± PHASE_PERIODS periods, inside its window [s]."""
    out = []
    for i, (lo, hi) in enumerate(windows):
        T = prob.period(i)
        tc = float(theta[prob.tc_index(i)]) * T
        out.append((max(tc - PHASE_PERIODS * T, lo), min(tc + PHASE_PERIODS * T, hi)))
    return out


def least_squares_fit(
    prob: FitProblem,
    theta0: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    tol: float,
    held: Sequence[int] = (),
) -> Any:
    """least_squares (trf) from θ0 with the key variables ``held`` fixed at θ0."""
    free = np.array([i not in held for i in range(len(theta0))])

    def full(x: np.ndarray) -> np.ndarray:
        theta = theta0.copy()
        theta[free] = x
        return theta

    sol = least_squares(
        lambda x: prob.residuals(full(x)),
        theta0[free],
        jac=lambda x: prob.jacobian(full(x), held)[:, free],
        bounds=(lower[free], upper[free]),
        method="trf",
        x_scale=1.0,
        ftol=tol,
        xtol=tol,
        gtol=tol,
        max_nfev=60,
    )
    sol.x = full(sol.x)
    return sol


#: the per-trace noise levels σ_i of a joint fit are iterated to the maximum-likelihood
#: fixed point σ_i² = RSS_i / n_i until every weight moves by less than this ...
WEIGHT_TOL = 1e-3
#: ... or this many refits have run
WEIGHT_ITERATIONS = 6


def reweight(
    prob: FitProblem,
    sol: Any,
    lower: np.ndarray,
    upper: np.ndarray,
    tol: float = 0.0,
    held: Sequence[int] = (),
) -> Any:
    """The joint maximum likelihood with each trace's σ_i profiled out.

    The log-likelihood profiled over σ_i is −Σ n_i/2 · log(RSS_i / n_i); its stationary
    points are those of the weighted least squares Σ RSS_i / σ_i² at σ_i² = RSS_i / n_i
    (the gradients agree there), so the weights are iterated to that fixed point, one
    refit per step (iteratively reweighted least squares).  One trace: nothing to do.
    """
    if len(prob.traces) == 1:
        return sol
    for _ in range(WEIGHT_ITERATIONS):
        rss = prob.rss(sol.x)
        if not np.all(np.isfinite(rss)):
            return sol
        n = np.array([tr.samples for tr in prob.traces], dtype=float)
        weight = prob.sigma0 / np.sqrt(np.maximum(rss / n, 1e-300))
        if np.max(np.abs(weight / prob.weight - 1.0)) < WEIGHT_TOL:
            break
        prob.weight = weight
        sol = least_squares_fit(prob, sol.x, lower, upper, tol or FIT_TOL, held)
    return sol
