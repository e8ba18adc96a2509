"""The compliance problem (CasADi Opti, IPOPT) and its trust-region solve:
:func:`optimise_compliance` (the package docstring describes the problem).
"""

from __future__ import annotations

import math
import time
from typing import Any

import casadi as ca
import numpy as np

from centripush.models.parameters import Case, number_argument, require_case, whole_argument
from centripush.models.periodic import steady_state_function
from centripush.models.platform import platform_limits
from centripush.problems.compliance.evaluation import (
    UNITS,
    VARIABLES,
    Evaluation,
    evaluate,
    free_bounds,
    model_rows,
    orbit_rows,
    variable_rows,
)
from centripush.problems.compliance.infeasible import infeasible_result
from centripush.problems.compliance.result import (
    ACTIVE_MARGIN,
    ComplianceResult,
    ComplianceStatus,
    ConstraintReport,
)
from centripush.problems.compliance.scan import scan_grid
from centripush.problems.compliance.window import SpeedWindow, speed_window
from centripush.problems.requirements import optimiser_tolerance
from centripush.problems.trust_region import (
    IPOPT_OPTIONS,
    Trial,
    constrain,
    log_move,
    refine,
    run_ipopt,
    trust_log,
    trust_speed,
)

__all__ = ["optimise_compliance"]


def _ipopt_step(
    model: Any,
    case: Case,
    start: dict[str, float],
    box: dict[str, tuple[float, float]],
) -> tuple[dict[str, float], dict[str, Any]]:
    """One IPOPT solve of the problem within ``box`` around ``start``."""
    req = case.requirements
    opti = ca.Opti()
    # -- variables (k, b in log scale) ---------------------------------------------
    lk = opti.variable()
    lb = opti.variable()
    w = opti.variable()
    k, b = ca.exp(lk), ca.exp(lb)
    opti.set_initial(lk, math.log(start["stiffness"]))
    opti.set_initial(lb, math.log(max(start["damping"], 1e-12)))
    opti.set_initial(w, start["speed"])
    # -- model ---------------------------------------------------------------------
    mean_force, ripple, min_force, min_compression, tau, rms = model.function(k, b, w)
    # -- constraints ---------------------------------------------------------------
    target = req.mean_force
    assert target is not None
    rows = model_rows(
        case,
        speed=w,
        mean_force=mean_force,
        min_force=min_force,
        max_force=min_force + ripple,  # max F_c = min + ripple
        min_compression=min_compression,
        time_constant=tau,
        tolerance=optimiser_tolerance(req),
    )
    named: dict[str, Any] = {r.name: r.constraint() for r in rows}
    for c in named.values():
        opti.subject_to(c)
    bounds_dual: dict[str, Any] = {}
    for name, var, scale in (("stiffness", lk, "log"), ("damping", lb, "log"), ("speed", w, "")):
        lo, hi = box[name]
        if scale == "log":
            lo, hi = math.log(max(lo, 1e-12)), math.log(max(hi, 1e-12))
        bound = constrain(opti, var, lo, hi)
        if bound is not None:
            bounds_dual[name] = bound
    # -- objective -----------------------------------------------------------------
    opti.minimize((rms if req.objective == "rms_ripple" else ripple) / target)
    run = run_ipopt(opti, IPOPT_OPTIONS, w)
    if isinstance(run, str):  # failed before a first iterate
        return dict(start), {"stats": {"return_status": run}, "duals": {}, "target": target}
    value, stats = run
    dual = value
    design = {
        "stiffness": float(math.exp(float(value(lk)))),
        "damping": float(math.exp(float(value(lb)))),
        "speed": float(value(w)),
    }
    duals = {name: float(dual(opti.dual(c))) for name, c in named.items()}
    for name, c in bounds_dual.items():  # d(ripple/target)/d(log bound) for k, b; per rad/s for ω
        duals[f"{name}_bound"] = float(np.max(np.abs(np.atleast_1d(dual(opti.dual(c))))))
    return design, {"stats": stats, "duals": duals, "target": target}


def optimise_compliance(
    case: Case,
    *,
    grid: tuple[int, int, int] = (5, 3, 1),
    max_steps: int = 8,
    trust: float = 0.5,
    model: Any | None = None,
) -> ComplianceResult:
    """Minimum-ripple (k, b, ω) for the case's target mean force (docs/model.md §7, §8).

    Parameters
    ----------
    case
        The case; ``requirements.mean_force`` must be set.  Design variables with an
        entry in ``[bounds]`` are free, the others are fixed at the case's values.
    grid
        Points of the starting scan in k and b (the third entry is unused: the speed
        of each scan point is solved for the target force).
    max_steps
        Trust-region steps (IPOPT solve, sequence re-detection) at most.
    trust
        Half-width of the trust box in log(k), log(b) and relative ω.
    model
        A ``SteadyStateModel`` of this platform to reuse (it is built otherwise); only
        the requirements may differ between the calls that share it.
    """
    require_case(case)
    grid = _grid_sizes(grid)
    max_steps = whole_argument("max_steps", max_steps, 1)
    trust = number_argument("trust", trust, positive=True)
    started = time.perf_counter()
    req = case.requirements
    if req.mean_force is None:
        raise ValueError("requirements.mean_force is required to optimise")
    window = speed_window(case)
    if window.empty or math.isnan(window.low):
        lim = platform_limits(case)
        return ComplianceResult(
            status=ComplianceStatus.INFEASIBLE,
            message=(
                f"empty speed window: motion onset x onset_margin = "
                f"{req.onset_margin * window.motion_onset:.1f} rad/s, lift-off x "
                f"liftoff_margin = {req.liftoff_margin * lim.upper_speed:.1f} rad/s"
                + (
                    f", bounds.speed = {list(case.bounds.speed)}"
                    if case.bounds.speed
                    else f", fixed actuator.speed = {case.actuator.speed}"
                )
            ),
            design={},
            predicted=None,
            binding=("speed window",),
            window=window,
        )
    if model is None:
        model = steady_state_function(case)
    scan = scan_grid(model, case, window, grid)
    feasible = [e for e in scan if e.feasible]
    if not feasible:
        near = sorted(scan, key=lambda e: e.violation)[:3]
        feasible_after = []
        for e in near:  # a feasible point may lie between grid points: try IPOPT from them
            if not math.isfinite(e.violation):
                continue
            refined = _refine(model, case, window, e.design, max_steps, trust)
            if refined is not None and refined[0].feasible:
                feasible_after.append(refined)
        if not feasible_after:
            return infeasible_result(case, scan, window, model)
        best_eval, info = min(feasible_after, key=lambda r: r[0].ripple)
    else:
        start = min(feasible, key=lambda e: e.ripple)
        refined = _refine(model, case, window, start.design, max_steps, trust)
        if refined is None or not refined[0].feasible or refined[0].ripple > start.ripple:
            best_eval, info = start, {"steps": 0, "duals": {}, "note": "grid point kept"}
        else:
            best_eval, info = refined
    constraints = _constraint_report(case, best_eval, info.get("duals", {}), window)
    active = tuple(c.name for c in constraints if c.active)
    info["scan_points"] = len(scan)
    info["scan_feasible"] = len(feasible)
    info["wall_time"] = time.perf_counter() - started
    return ComplianceResult(
        status=ComplianceStatus.OPTIMAL,
        message="optimal design found" + (f"; active: {', '.join(active)}" if active else ""),
        design=dict(best_eval.design),
        predicted=best_eval.result,
        constraints=constraints,
        binding=active,
        window=window,
        diagnostics=info,
    )


def _grid_sizes(grid: object) -> tuple[int, int, int]:
    """``grid`` of :func:`optimise_compliance`: three whole numbers >= 1 (points of the
    starting scan in k and b; the third unused); a scan of no point would be no search."""
    if not isinstance(grid, tuple | list) or len(grid) != 3:
        raise TypeError(f"grid: must be three whole numbers (k, b, speed), got {grid!r}")
    k, b, w = (whole_argument(f"grid[{i}]", n, 1) for i, n in enumerate(grid))
    return (k, b, w)


def _box(
    case: Case, window: SpeedWindow, centre: dict[str, float], trust: float
) -> dict[str, tuple[float, float]]:
    """The trust box around ``centre`` (problems.trust_region), a point for a fixed variable."""
    free = free_bounds(case)
    box: dict[str, tuple[float, float]] = {}
    for name, _ in VARIABLES:
        c = centre[name]
        if name == "speed":
            box[name] = trust_speed(c, window.low, window.high, trust)
        elif (bound := free[name]) is None:
            box[name] = (c, c)
        else:
            box[name] = trust_log(c, bound[0], bound[1], trust)
    return box


def _refine(
    model: Any,
    case: Case,
    window: SpeedWindow,
    start: dict[str, float],
    max_steps: int,
    trust: float,
) -> tuple[Evaluation, dict[str, Any]] | None:
    """Trust-region IPOPT steps from ``start`` (problems.trust_region), re-detecting the
    mode sequence each time.  A step accepted inside the box, or one that barely moved,
    is a local optimum."""

    def step(current: Evaluation, trust: float) -> Trial[Evaluation]:
        box = _box(case, window, current.design, trust)
        design, step_info = _ipopt_step(model, case, current.design, box)
        # an iterate from a failed solve may lie outside the box: bring it back in
        design = {n: min(max(design[n], box[n][0]), box[n][1]) for n, _ in VARIABLES}
        candidate = evaluate(model, case, design)  # re-detects the sequence
        at_edge = _at_trust_edge(case, window, box, design)
        status = step_info["stats"].get("return_status")
        return Trial(candidate, status, (step_info["duals"], at_edge))

    def done(trial: Trial[Evaluation], previous: Evaluation, trust: float) -> bool:
        pairs = [(trial.candidate.design[n], previous.design[n]) for n, _ in VARIABLES]
        return log_move(pairs) < 1e-7 or not trial.info[1]

    out = refine(evaluate(model, case, start), step, done=done, max_steps=max_steps, trust=trust)
    duals = out.accepted.info[0] if out.accepted is not None else {}
    return out.point, {"steps": out.steps, "duals": duals, "ipopt": out.statuses}


def _at_trust_edge(
    case: Case, window: SpeedWindow, box: dict[str, tuple[float, float]], design: dict[str, float]
) -> bool:
    """Whether a variable stopped on an edge of the trust box that is not a true bound."""
    free = free_bounds(case)
    for name, (lo, hi) in box.items():
        if lo == hi:
            continue
        true_lo, true_hi = (window.low, window.high) if name == "speed" else free[name]  # type: ignore[misc]
        x = design[name]
        if lo > true_lo * (1 + 1e-9) and x <= lo * (1 + 1e-6):
            return True
        if hi < true_hi * (1 - 1e-9) and x >= hi * (1 - 1e-6):
            return True
    return False


def _constraint_report(
    case: Case, ev: Evaluation, duals: dict[str, float], window: SpeedWindow
) -> tuple[ConstraintReport, ...]:
    """Margins and multipliers at the design; multipliers in N of ripple per unit bound."""
    req = case.requirements
    target = req.mean_force or 1.0
    out = []
    for row in orbit_rows(case, ev.result, ev.design["speed"]) + variable_rows(
        case, ev.design, window
    ):
        # multipliers: the problem was scaled by 1/target (objective), each requirement
        # row by 1/scale; the bounds of log-scaled k, b are per unit log, so their dual
        # is divided by the value to get N of ripple per unit of the bound
        variable = row.name.rsplit("_", 1)[0]
        if variable in UNITS:
            scale = 1.0 if variable == "speed" else ev.design[variable]
            mult = duals.get(f"{variable}_bound", 0.0) * target / scale
            # the bound's dual also carries the trust box: count it only on a true bound
            lo, hi = (
                (window.low, window.high) if variable == "speed" else free_bounds(case)[variable]  # type: ignore[misc]
            )
            x = ev.design[variable]
            at_lo = x - lo <= 1e-6 * max(abs(lo), 1e-12)
            at_hi = hi - x <= 1e-6 * max(abs(hi), 1e-12)
            mult = (
                (mult if at_lo else 0.0)
                if row.sense == ">="
                else (mult if at_hi and not at_lo else 0.0)
            )
        else:
            dual = duals.get(row.name, 0.0)
            mult = dual if row.scale == target else dual * target / row.scale
        margin = float(row.margin)
        out.append(
            ConstraintReport(
                name=row.name,
                value=float(row.value),
                bound=row.bound,
                sense=row.sense,
                margin=margin,
                multiplier=abs(mult),
                active=margin <= ACTIVE_MARGIN * max(abs(row.bound), 1e-12) or abs(mult) > 1e-8,
                note=row.note,
            )
        )
    return tuple(out)
