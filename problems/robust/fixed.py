"""The "fixed" mode of a robust design: one speed for every scenario (package docstring:
one speed).

The speeds at which a (k, b) meets every row at every scenario can be a window too thin
for a local search to land in, so every (k, b) tried is reduced to that window exactly
(:func:`problems.fixed_speed.speed_interval`); a Nelder–Mead search on the least
violation over the interval finds a feasible (k, b) where the scan holds none.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from scipy.optimize import minimize, minimize_scalar

from centripush.models.parameters import Case
from centripush.problems.fixed_speed import SpeedInterval, speed_interval
from centripush.problems.requirements import optimiser_tolerance
from centripush.problems.robust.problem import refine_point, scan_axes
from centripush.problems.robust.scenarios import RobustPoint, ScenarioModel, evaluate_point
from centripush.problems.trust_region import better

__all__ = ["FIXED_SEARCH_EVALUATIONS", "FIXED_SPEED_EVALUATIONS", "solve_fixed"]

#: Nelder–Mead evaluations per start of the "fixed" mode's search for a feasible (k, b)
FIXED_SEARCH_EVALUATIONS = 60
#: bounded-Brent iterations choosing the ω of a "fixed" design within its speed interval
FIXED_SPEED_EVALUATIONS = 20


class _Found(Exception):
    """A feasible point met inside the feasibility search of :func:`solve_fixed`."""

    def __init__(self, point: RobustPoint):
        super().__init__("feasible")
        self.point = point


def _best_speed(
    case: Case, scs: list[ScenarioModel], p: RobustPoint, iv: SpeedInterval, tol: float
) -> RobustPoint:
    """The point at (k, b) whose ω, within the feasible interval, minimises the worst
    objective (bounded Brent to 1e-3 of the interval's width); ``p`` if that is no better."""
    if not iv.ok or iv.high - iv.low <= 1e-9 * iv.high:
        return p

    def worst(w: float) -> float:
        q = evaluate_point(case, scs, p.k, p.b, [w] * len(scs), tol)
        return q.worst if q.feasible else math.inf

    got = minimize_scalar(
        worst, bounds=(iv.low, iv.high), method="bounded",
        options={"xatol": 1e-3 * (iv.high - iv.low), "maxiter": FIXED_SPEED_EVALUATIONS},
    )  # fmt: skip
    q = evaluate_point(case, scs, p.k, p.b, [float(got.x)] * len(scs), tol)
    return q if better(q, p) else p


def solve_fixed(
    case: Case,
    scs: list[ScenarioModel],
    start: tuple[float, float] | None,
    feasibility_only: bool = False,
) -> tuple[RobustPoint, dict[str, Any]]:
    """The "fixed" scenario problem (package docstring): every (k, b) tried is reduced to
    its exact interval of admissible speeds (:func:`problems.fixed_speed.speed_interval`);
    the scan start, a Nelder–Mead search in log k, log b on the least violation over the
    interval when no scan point is feasible, the best ω within the interval, then the
    trust-region IPOPT steps."""
    req = case.requirements
    tol = optimiser_tolerance(req)
    target = req.mean_force
    assert target is not None
    evaluated: list[tuple[RobustPoint, SpeedInterval]] = []
    guess: list[float | None] = [None]

    def evaluate(k: float, b: float) -> RobustPoint:
        iv = speed_interval(scs, k, b, target=target, tolerance=tol, guess=guess[0])
        p = evaluate_point(case, scs, k, b, [iv.speed] * len(scs), tol)
        evaluated.append((p, iv))
        if iv.ok:
            guess[0] = 0.5 * (iv.low + iv.high)
        return p

    def info(**extra: Any) -> dict[str, Any]:
        scan = evaluated[: len(grid)]
        return {
            "scan_points": len(scan),
            "scan_feasible": sum(p.feasible for p, _ in scan),
            "search_points": len(evaluated) - len(scan),
            "interval_solves": sum(iv.solves for _, iv in evaluated),
            "monotone": all(iv.monotone for _, iv in evaluated),
            **extra,
        }

    axes = scan_axes(case)
    grid = [start] if start is not None else []
    grid += [(float(k), float(b)) for b in axes[1] for k in axes[0]]
    pts = []
    for k, b in grid:
        pts.append(evaluate(k, b))
        if feasibility_only and pts[-1].feasible:
            return pts[-1], info()
    feasible = [p for p in pts if p.feasible]
    if not feasible:
        found = _feasibility_search(case, pts, evaluate)
        if found is None:
            return min(evaluated, key=lambda e: e[0].violation)[0], info()
        feasible = [found]
        if feasibility_only:
            return found, info()
    best = min(feasible, key=lambda p: p.worst)
    iv = next(iv for p, iv in evaluated if p is best)
    best = _best_speed(case, scs, best, iv, tol)
    got, log = refine_point(case, scs, "fixed", best, tol, max_steps=8)
    return (got if better(got, best) else best), info(ipopt=log)


def _feasibility_search(case: Case, pts: list[RobustPoint], evaluate: Any) -> RobustPoint | None:
    """Nelder–Mead in the free ones of log k, log b on the least violation over the
    speed interval, from the two least-violating scan points; the first feasible point met
    (None if none within :data:`FIXED_SEARCH_EVALUATIONS` evaluations per start)."""
    free = [(i, getattr(case.bounds, name)) for i, name in enumerate(("stiffness", "damping"))]
    free = [(i, bound) for i, bound in free if bound is not None]
    if not free:
        return None
    starts = sorted((p for p in pts if math.isfinite(p.violation)), key=lambda p: p.violation)
    for s in starts[:2]:
        x0 = [math.log(max((s.k, s.b)[i], 1e-12)) for i, _ in free]
        limits = [(math.log(max(lo, 1e-12)), math.log(hi)) for _, (lo, hi) in free]

        def violation(x: np.ndarray, s: RobustPoint = s) -> float:
            kb = [s.k, s.b]
            for (i, _), xi in zip(free, x, strict=True):
                kb[i] = math.exp(float(xi))
            p = evaluate(kb[0], kb[1])
            if p.feasible:
                raise _Found(p)
            return p.violation if math.isfinite(p.violation) else 1e6

        simplex = [x0]
        for j, (_, hi) in enumerate(limits):
            step = 0.3 if x0[j] + 0.3 <= hi else -0.3
            simplex.append([x + (step if m == j else 0.0) for m, x in enumerate(x0)])
        try:
            minimize(
                violation, x0, method="Nelder-Mead", bounds=limits,
                options={"initial_simplex": np.array(simplex), "maxfev": FIXED_SEARCH_EVALUATIONS,
                         "xatol": 1e-4, "fatol": 0.0},
            )  # fmt: skip
        except _Found as found:
            return found.point
    return None
