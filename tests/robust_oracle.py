"""Brute-force reference of the robust design (``problems.robust``), for tests and benchmarks.

:class:`RobustGridSearch` searches the shared (k, b) and the retuning force F_aim on a
grid: at every scenario the speed is found by **bisection** (``scipy.optimize.brentq``,
independent of the optimiser's Newton iteration) on F̄(ω) = F_aim within that scenario's
speed window, every point scored by the periodic model; a point is feasible when every
requirement row (``problems.requirements``, the optimiser's band) holds at every
scenario.  The feasible set in k is bounded by τ (from below) and by detachment (from
above), so where the best grid point of a (b, F_aim) row has an infeasible neighbour in
k the boundary between them is located by bisection in log k to ``k_rel_tol``.  The
result is the least worst-case ripple found: above the true optimum by the grid's
resolution in b and F_aim.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from scipy.optimize import brentq

from centripush.models.parameters import Case, replace_dotted
from centripush.models.periodic import steady_state_function
from centripush.problems.compliance import solve_safely, speed_window
from centripush.problems.requirements import metric_rows, optimiser_tolerance, speed_rows
from centripush.problems.robust import candidate_scenarios


@dataclass
class RobustPoint:
    stiffness: float
    damping: float
    aim: float  # N
    speeds: list[float]
    feasible: bool
    worst: float  # N, the largest objective over the scenarios (inf when not scored)


@dataclass
class RobustGridSearch:
    """Grid search of the "retune" robust problem over the case's candidate scenarios."""

    case: Case
    k_points: int = 16
    b_points: int = 3
    aim_points: int = 3
    k_rel_tol: float = 1e-3
    scenarios: list[dict[str, float]] | None = None
    evaluated: int = 0
    _models: list[Any] = field(default_factory=list)

    def __post_init__(self) -> None:
        assert self.case.uncertainty is not None
        if self.scenarios is None:
            self.scenarios = candidate_scenarios(self.case.uncertainty)
        self.cases = [replace_dotted(self.case, dict(v)) for v in self.scenarios]
        base = steady_state_function(self.cases[0])
        self._models = [base.for_case(c) for c in self.cases]
        self.windows = [speed_window(c) for c in self.cases]

    def _speed(self, i: int, k: float, b: float, aim: float) -> float | None:
        model, win = self._models[i], self.windows[i]

        def g(w: float) -> float:
            res = solve_safely(model, k, b, w)
            if res.status == "liftoff":
                return 1.0
            if res.status != "ok":
                return -1.0 if w < 0.5 * (win.low + win.high) else 1.0
            return float(res.mean_force) / aim - 1.0

        lo, hi = win.low, win.high
        glo, ghi = g(lo), g(hi)
        if glo > 0 or ghi < 0:
            return None
        return float(brentq(g, lo, hi, xtol=1e-9 * hi, rtol=1e-12))

    def point(self, k: float, b: float, aim: float) -> RobustPoint:
        """The scored point: ω per scenario by bisection, every row checked."""
        self.evaluated += 1
        req = self.case.requirements
        tol = optimiser_tolerance(req)
        speeds: list[float] = []
        worst = 0.0
        feasible = True
        for i in range(len(self.cases)):
            w = self._speed(i, k, b, aim)
            if w is None:
                return RobustPoint(k, b, aim, speeds, False, math.inf)
            speeds.append(w)
            res = solve_safely(self._models[i], k, b, w)
            if res.status != "ok":
                return RobustPoint(k, b, aim, speeds, False, math.inf)
            rows = metric_rows(
                req, res, time_constant=res.time_constant, tolerance=tol,
                time_constant_below=res.time_constant_below,
            )  # fmt: skip
            rows += speed_rows(w, self.windows[i].low, self.windows[i].high)
            feasible = feasible and all(r.met(1e-9) for r in rows)
            worst = max(worst, float(getattr(res, req.objective)))
        return RobustPoint(k, b, aim, speeds, feasible, worst)

    def best(self) -> RobustPoint | None:
        """The feasible point of least worst-case objective (class docstring)."""
        req = self.case.requirements
        target = req.mean_force
        assert target is not None and self.case.bounds.stiffness is not None
        tol = optimiser_tolerance(req)
        ks = np.geomspace(*self.case.bounds.stiffness, self.k_points)
        bounds_b = self.case.bounds.damping
        bs = (
            [self.case.manipulator.damping]
            if bounds_b is None
            else list(np.geomspace(max(bounds_b[0], 1e-9), bounds_b[1], self.b_points))
        )
        aims = target * np.linspace(1 - tol, 1 + tol, self.aim_points)
        found: list[RobustPoint] = []
        for b in bs:
            for aim in aims:
                row = [self.point(float(k), float(b), float(aim)) for k in ks]
                ok = [i for i, p in enumerate(row) if p.feasible]
                if not ok:
                    continue
                i = min(ok, key=lambda j: row[j].worst)
                found.append(row[i])
                for j in (i - 1, i + 1):
                    if 0 <= j < len(row) and not row[j].feasible:
                        found += self._boundary(row[i], row[j])
        return min(found, key=lambda p: p.worst) if found else None

    def _boundary(self, good: RobustPoint, bad: RobustPoint) -> list[RobustPoint]:
        """Bisection in log k between a feasible and an infeasible point of one row."""
        xa, xb = math.log(good.stiffness), math.log(bad.stiffness)
        out = []
        while abs(xb - xa) > self.k_rel_tol:
            x = 0.5 * (xa + xb)
            p = self.point(math.exp(x), good.damping, good.aim)
            if p.feasible:
                out.append(p)
                xa = x
            else:
                xb = x
        return out
