"""The start of the compliance search: the speed at which a (k, b) pushes the target
force (:func:`speed_for_force`, safeguarded Newton with the model's exact dF̄/dω) and the
coarse scan of (k, b) that picks the trust-region steps' start.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from centripush.models.parameters import Case
from centripush.problems.compliance.evaluation import (
    NO_ORBIT,
    VARIABLES,
    Evaluation,
    assess,
    evaluate,
    free_bounds,
    solve_safely,
)
from centripush.problems.compliance.window import SpeedWindow

__all__ = ["MAX_FAILED_SOLVES", "MAX_NO_ORBIT_POINTS", "scan_grid", "speed_for_force"]


def _grid(lo: float, hi: float, n: int, log: bool) -> np.ndarray:
    if lo == hi:
        return np.array([lo])
    return np.geomspace(lo, hi, n) if log else np.linspace(lo, hi, n)


#: solves in a row without any orbit (status "failed") after which the speed search
#: of one (k, b) gives up
MAX_FAILED_SOLVES = 6
#: scan points in a row whose every solve failed after which the rest of the scan is
#: skipped (scored as "no orbit"): the periodic model finds no orbit for this platform
MAX_NO_ORBIT_POINTS = 3


def speed_for_force(
    model: Any,
    k: float,
    b: float,
    target: float,
    window: SpeedWindow,
    guess: float | None,
    rel_tol: float = 1e-4,
    statuses: list[str] | None = None,
) -> tuple[float, Any, bool]:
    """The speed in the window at which the mean force equals ``target`` for (k, b).

    The mean force rises with ω (friction rectification grows with the drive), so a
    safeguarded Newton iteration on ω in the speed window, with dF̄/dω from the model's
    exact derivatives and a bracket kept from the signs seen, finds it.  Below the
    motion onset (or without an admissible orbit) the bracket's low end moves up.

    Returns ``(omega, result, hit)``: ``hit`` is False when the target is not reached
    in the window (``result`` is then the last admissible orbit seen, if any, nearest
    the target).  At most 40 solves, and the search gives up after
    :data:`MAX_FAILED_SOLVES` solves in a row that find no orbit at all (status
    "failed": each costs the periodic model's whole Newton search, and a platform that
    hardly sticks, μ → 0, fails at every speed).  ``statuses``, if given, receives the
    status of every solve.
    """
    lo, hi = window.low, window.high
    w = min(max(guess if guess is not None else 0.5 * (lo + hi), lo), hi)
    last: tuple[float, Any] | None = None
    failed = 0
    for _ in range(40):
        res = solve_safely(model, k, b, w)
        if statuses is not None:
            statuses.append(res.status)
        failed = failed + 1 if res.status == "failed" else 0
        if failed >= MAX_FAILED_SOLVES:
            break
        if res.status != "ok":
            if res.status == "liftoff":
                hi = w
            else:  # below onset, detached or failed: try the upper part of the bracket
                lo = w
            w = 0.5 * (lo + hi)
            if hi - lo < 1e-9 * hi:
                break
            continue
        err = res.mean_force - target
        if last is None or abs(err) < abs(last[1].mean_force - target):
            last = (w, res)
        if abs(err) <= rel_tol * target:
            return w, res, True
        if err > 0:
            hi = w
        else:
            lo = w
        if hi - lo < 1e-9 * hi:
            break
        slope = res.derivatives.get("mean_force", {}).get("omega", 0.0)
        step = w - err / slope if slope > 0 else 0.5 * (lo + hi)
        w = step if lo < step < hi else 0.5 * (lo + hi)
    if last is None:
        return w, None, False
    return last[0], last[1], abs(last[1].mean_force / target - 1.0) <= rel_tol


def scan_grid(
    model: Any, case: Case, window: SpeedWindow, sizes: tuple[int, int, int]
) -> list[Evaluation]:
    """Score a grid of (k, b); the speed of each point is the one that gives the target.

    With the speed fixed by the case, the grid is over (k, b) at that speed instead.
    A point whose target is out of reach in the window is scored at the nearest
    admissible orbit found (infeasible, but it tells what is reachable).
    """
    free = free_bounds(case)
    axes = []
    for (name, _), n in zip(VARIABLES[:2], sizes[:2], strict=True):
        if free[name] is None:
            axes.append(np.array([getattr(case.manipulator, name)]))
        else:
            lo, hi = free[name]  # type: ignore[misc]
            axes.append(_grid(max(lo, 1e-9), hi, n, log=True))
    target = case.requirements.mean_force
    assert target is not None
    out = []
    guess: float | None = None
    no_orbit_points = 0  # consecutive scan points where every solve failed
    for b in axes[1]:
        for k in axes[0]:
            if no_orbit_points >= MAX_NO_ORBIT_POINTS:
                design = {"stiffness": float(k), "damping": float(b), "speed": window.low}
                out.append(Evaluation(design, NO_ORBIT, False, math.inf, math.inf))
                continue
            if window.low == window.high:
                design = {"stiffness": float(k), "damping": float(b), "speed": window.low}
                out.append(evaluate(model, case, design))
                continue
            statuses: list[str] = []
            w, res, hit = speed_for_force(
                model, float(k), float(b), target, window, guess, statuses=statuses
            )
            design = {"stiffness": float(k), "damping": float(b), "speed": float(w)}
            all_failed = res is None and all(st == "failed" for st in statuses)
            no_orbit_points = no_orbit_points + 1 if all_failed else 0
            if res is None:
                out.append(Evaluation(design, NO_ORBIT, False, math.inf, math.inf))
                continue
            if hit:
                guess = w
            out.append(assess(case, design, res))
    return out
