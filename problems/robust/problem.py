"""The scenario problem of a robust design (CasADi Opti, IPOPT; package docstring: the
problem): one boxed IPOPT step, the trust-region steps from a point, the (k, b) start
scan, and the "retune" mode's solve over a set of scenarios.
"""

from __future__ import annotations

import math
from typing import Any

import casadi as ca
import numpy as np

from centripush.models.parameters import Case
from centripush.problems.compliance import model_rows
from centripush.problems.requirements import optimiser_tolerance
from centripush.problems.robust.scenarios import (
    RobustPoint,
    ScenarioModel,
    common_window,
    evaluate_point,
    retune_speeds,
)
from centripush.problems.trust_region import (
    IPOPT_OPTIONS,
    Trial,
    better,
    constrain,
    log_move,
    refine,
    run_ipopt,
    trust_log,
    trust_speed,
)

__all__ = ["refine_point", "scan_axes", "solve_retune"]


def _ipopt_step(
    case: Case, scs: list[ScenarioModel], mode: str, start: RobustPoint, box: dict[str, Any]
) -> tuple[float, float, list[float], float, str]:
    """One IPOPT solve of the scenario problem within ``box`` around ``start``."""
    req = case.requirements
    target = req.mean_force
    assert target is not None
    tol = optimiser_tolerance(req)
    opti = ca.Opti()
    # -- variables: shared log k, log b; ω per scenario (one when fixed); epigraph t -------
    lk, lb, t = opti.variable(), opti.variable(), opti.variable()
    n_w = 1 if mode == "fixed" else len(scs)
    ws = [opti.variable() for _ in range(n_w)]
    k, b = ca.exp(lk), ca.exp(lb)
    opti.set_initial(lk, math.log(start.k))
    opti.set_initial(lb, math.log(max(start.b, 1e-12)))
    for w, w0 in zip(ws, start.speeds, strict=False):
        opti.set_initial(w, w0)
    opti.set_initial(t, start.worst / target if math.isfinite(start.worst) else 1.0)
    aim = opti.variable()  # F_aim / F*: every retuned scenario's mean force
    opti.set_initial(aim, start.aim)
    opti.subject_to(opti.bounded(1 - tol, aim, 1 + tol))
    # -- the periodic model and the requirement rows of every scenario -------------------
    for i, sc in enumerate(scs):
        w = ws[0 if mode == "fixed" else i]
        mean_force, ripple, min_force, min_compression, tau, rms = sc.model.function(k, b, w)
        rows = model_rows(
            sc.case,
            speed=w,
            mean_force=mean_force,
            min_force=min_force,
            max_force=min_force + ripple,  # max F_c = min + ripple
            min_compression=min_compression,
            time_constant=tau,
            tolerance=tol,
        )
        for r in rows:
            opti.subject_to(r.constraint())
        if mode == "retune":  # the retuning rule: ω_s puts F̄_s on the design's F_aim
            opti.subject_to(mean_force / target == aim)
        objective = rms if req.objective == "rms_ripple" else ripple
        opti.subject_to(objective / target <= t)
    # -- bounds: the trust box (within the bounds and every speed window) ----------------
    for name, var in (("stiffness", lk), ("damping", lb)):
        constrain(opti, var, *(math.log(max(v, 1e-12)) for v in box[name]))
    for w, (lo, hi) in zip(ws, box["speed"], strict=True):
        opti.subject_to(opti.bounded(lo, w, hi))
    # -- objective -----------------------------------------------------------------------
    opti.minimize(t)
    run = run_ipopt(opti, IPOPT_OPTIONS, ws[0])
    if isinstance(run, str):
        return start.k, start.b, list(start.speeds), start.aim, run
    value, stats = run
    speeds = [float(value(w)) for w in ws]
    if mode == "fixed":
        speeds = speeds * len(scs)
    return (
        math.exp(float(value(lk))),
        math.exp(float(value(lb))),
        speeds,
        float(value(aim)) if mode == "retune" else 1.0,
        str(stats.get("return_status")),
    )


def _box(
    case: Case, scs: list[ScenarioModel], mode: str, p: RobustPoint, trust: float
) -> dict[str, Any]:
    """The trust box around ``p`` (problems.trust_region): one speed interval per
    scenario, or one in the scenarios' common window when the speed is fixed."""
    box: dict[str, Any] = {}
    for name, x in (("stiffness", p.k), ("damping", p.b)):
        bound = getattr(case.bounds, name)
        box[name] = (x, x) if bound is None else trust_log(x, bound[0], bound[1], trust)
    windows = [common_window(scs)] if mode == "fixed" else [sc.window for sc in scs]
    speeds = p.speeds[:1] if mode == "fixed" else p.speeds
    box["speed"] = [
        trust_speed(w, win.low, win.high, trust) for win, w in zip(windows, speeds, strict=True)
    ]
    return box


def refine_point(
    case: Case,
    scs: list[ScenarioModel],
    mode: str,
    start: RobustPoint,
    tol: float,
    max_steps: int = 8,
    trust: float = 0.5,
) -> tuple[RobustPoint, list[str]]:
    """Trust-region IPOPT steps from ``start`` (problems.trust_region); a step that
    barely moves (k, b) is a local optimum."""

    def step(current: RobustPoint, trust: float) -> Trial[RobustPoint]:
        box = _box(case, scs, mode, current, trust)
        k, b, speeds, aim, status = _ipopt_step(case, scs, mode, current, box)
        k = min(max(k, box["stiffness"][0]), box["stiffness"][1])
        b = min(max(b, box["damping"][0]), box["damping"][1])
        return Trial(evaluate_point(case, scs, k, b, speeds, tol, aim), status)

    def done(trial: Trial[RobustPoint], previous: RobustPoint, trust: float) -> bool:
        new = trial.candidate
        return log_move([(new.k, previous.k), (new.b, previous.b)]) < 1e-7

    out = refine(start, step, done=done, max_steps=max_steps, trust=trust)
    return out.point, out.statuses


def scan_axes(case: Case) -> list[list[float]]:
    """The start scan's k and b values: 5 and 3 log-spaced over the bounds (else the case's)."""
    axes = []
    for name, n in (("stiffness", 5), ("damping", 3)):
        bound = getattr(case.bounds, name)
        x = getattr(case.manipulator, name)
        axes.append([x] if bound is None else list(np.geomspace(max(bound[0], 1e-9), bound[1], n)))
    return axes


def solve_retune(
    case: Case,
    scs: list[ScenarioModel],
    start: tuple[float, float] | None,
    feasibility_only: bool = False,
) -> tuple[RobustPoint, dict[str, Any]]:
    """The "retune" scenario problem over ``scs``: scan start (or ``start``), then
    refinement.

    From an infeasible start the refinement takes at most 4 steps per start (3 starts);
    ``feasibility_only``: return the first feasible point found (the bisection of the
    widest feasible box asks only whether one exists)."""
    tol = optimiser_tolerance(case.requirements)
    pts: list[RobustPoint] = []
    if start is not None:
        k, b = start
        pts.append(evaluate_point(case, scs, k, b, retune_speeds(case, scs, k, b, None), tol))
    axes = scan_axes(case)
    guess: list[float] | None = None
    for b in axes[1]:
        for k in axes[0]:
            speeds = retune_speeds(case, scs, float(k), float(b), guess)
            p = evaluate_point(case, scs, float(k), float(b), speeds, tol)
            pts.append(p)
            if all(math.isfinite(v) for v in p.violations):
                guess = speeds
    feasible = [p for p in pts if p.feasible]
    if feasible and feasibility_only:
        return feasible[0], {"scan_points": len(pts), "scan_feasible": len(feasible)}
    if feasible:
        starts = [min(feasible, key=lambda p: p.worst)]
    else:
        starts = sorted(pts, key=lambda p: p.violation)[:3]
    best: RobustPoint | None = None
    logs: list[str] = []
    for s in starts:
        if not math.isfinite(s.violation):
            continue
        got, log = refine_point(case, scs, "retune", s, tol, max_steps=8 if s.feasible else 4)
        logs += log
        if best is None or better(got, best):
            best = got
        if best.feasible:
            break
    if best is None:
        best = starts[0]
    return best, {"scan_points": len(pts), "scan_feasible": len(feasible), "ipopt": logs}
