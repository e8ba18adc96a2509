"""The robust design: scenario selection, the solves over a set of scenarios, the widest
feasible box of an infeasible problem, :func:`optimise_robust` (package docstring).
"""

from __future__ import annotations

import math
import time
from typing import Any

import numpy as np

from centripush.models.parameters import Case, replace_dotted
from centripush.models.periodic import SteadyStateModel, steady_state_function
from centripush.problems.compliance import (
    FEASIBILITY_TOLERANCE,
    optimise_compliance,
    speed_window,
)
from centripush.problems.fixed_speed import assess_scenario
from centripush.problems.requirements import optimiser_tolerance
from centripush.problems.robust.fixed import solve_fixed
from centripush.problems.robust.problem import solve_retune
from centripush.problems.robust.result import RobustResult, RobustStatus, ScenarioOutcome
from centripush.problems.robust.scenarios import (
    RobustPoint,
    ScenarioModel,
    build_scenario,
    candidate_scenarios,
    retune_speed,
    robust_mode,
)
from centripush.problems.robust.yield_draws import yield_estimate

__all__ = ["SCALE_STEPS", "optimise_robust", "scenario_speed", "solve_set"]

#: bisection steps on the box scale of an infeasible robust problem (resolution 2^-6)
SCALE_STEPS = 6


def solve_set(
    case: Case,
    scs: list[ScenarioModel],
    mode: str,
    start: tuple[float, float] | None,
    feasibility_only: bool = False,
) -> tuple[RobustPoint, dict[str, Any]]:
    """The scenario problem over ``scs`` in ``mode``: :func:`.fixed.solve_fixed` or
    :func:`.problem.solve_retune`.  ``feasibility_only``: return the first feasible point
    found (the bisection of :func:`_feasible_scale` asks only whether one exists)."""
    if mode == "fixed":
        return solve_fixed(case, scs, start, feasibility_only)
    return solve_retune(case, scs, start, feasibility_only)


def _worst_violator(
    case: Case, cands: list[ScenarioModel], mode: str, p: RobustPoint, design_speed: float
) -> tuple[int, float, str | None] | None:
    """The candidate most violated by (k, b) (ω retuned for it in "retune" mode); without
    a violated one, the candidate whose objective exceeds the design's worst the most
    (it would be the worst scenario); None when neither exists."""
    tol = optimiser_tolerance(case.requirements)
    target = case.requirements.mean_force
    assert target is not None
    worst: tuple[int, float, str | None] | None = None
    above: tuple[int, float, str | None] | None = None
    for i, sc in enumerate(cands):
        w = design_speed
        if mode == "retune":
            w, _, _ = retune_speed(sc.model, p.k, p.b, p.aim * target, sc.window, design_speed)
        _, viol, objective, row = assess_scenario(sc, p.k, p.b, w, tol)
        if viol > FEASIBILITY_TOLERANCE and (worst is None or viol > worst[1]):
            worst = (i, viol, row)
        excess = objective / p.worst - 1.0
        if excess > 1e-6 and (above is None or excess > above[1]):
            above = (i, excess, "objective")
    return worst if worst is not None else above


def _select_and_solve(
    case: Case, cands: list[ScenarioModel], mode: str, template: SteadyStateModel
) -> tuple[RobustPoint, list[int], list[dict[str, float]], dict[str, Any]]:
    """Scenario selection (package docstring) and the solves; returns (point, indices used,
    violated candidates left out, diagnostics)."""
    req = case.requirements
    limit = req.robust_points
    active = [0]
    nominal = optimise_compliance(cands[0].case, model=cands[0].model)
    start: tuple[float, float] | None = None
    if nominal.ok:
        start = (nominal.design["stiffness"], nominal.design["damping"])
        tol = optimiser_tolerance(req)
        target = req.mean_force
        assert target is not None
        binding = []
        for i, sc in enumerate(cands[1:], start=1):
            w = nominal.design["speed"]
            if mode == "retune":
                w, _, _ = retune_speed(sc.model, start[0], start[1], target, sc.window, w)
            _, viol, _, _ = assess_scenario(sc, start[0], start[1], w, tol)
            if viol > FEASIBILITY_TOLERANCE:
                binding.append((viol, i))
        active += [i for _, i in sorted(binding, reverse=True)][: max(limit - 1, 0)]
    diag: dict[str, Any] = {"solves": 0}
    while True:
        p, info = solve_set(case, [cands[i] for i in active], mode, start)
        diag["solves"] += 1
        diag.update(info)
        if not p.feasible:
            return p, active, [], diag
        start = (p.k, p.b)
        rest = [i for i in range(len(cands)) if i not in active]
        worst = _worst_violator(case, [cands[i] for i in rest], mode, p, p.speeds[0])
        if worst is None:
            return p, active, [], diag
        if len(active) >= limit:
            left = [cands[rest[worst[0]]].values]
            return p, active, left, diag
        active.append(rest[worst[0]])


def _infeasible_detail(case: Case, scs: list[ScenarioModel], p: RobustPoint) -> dict[str, Any]:
    i = int(np.argmax([v if math.isfinite(v) else 1e300 for v in p.violations]))
    if p.kb_violation > max(p.violations):
        return {"scenario": None, "requirement": "bounds of k or b"}
    return {"scenario": dict(scs[i].values), "requirement": p.worst_rows[i]}


def _feasible_scale(
    case: Case, mode: str, template: SteadyStateModel
) -> tuple[float, dict[str, list[float]] | None]:
    """The largest box scale s (bisection) for which the scenario problem is feasible."""
    unc = case.uncertainty
    assert unc is not None
    lo, hi = 0.0, 1.0
    ok_at_zero = None
    for step in range(SCALE_STEPS + 1):
        s = 0.0 if step == 0 else 0.5 * (lo + hi)
        values = candidate_scenarios(unc, s)
        scs = [build_scenario(case, v, template) for v in values]
        p, _ = solve_set(case, scs, mode, None, feasibility_only=True)
        if step == 0:
            ok_at_zero = p.feasible
            if not p.feasible:
                return 0.0, None
            continue
        if p.feasible:
            lo = s
        else:
            hi = s
    assert ok_at_zero
    box = {}
    for v in unc.values:
        a, z = v.box
        h = 0.5 * (z - a) * lo
        box[v.key] = [v.centre - h, v.centre + h]
    return lo, box


def optimise_robust(
    case: Case, *, with_yield: bool = True, model: SteadyStateModel | None = None
) -> RobustResult:
    """Minimum worst-case design over the case's [uncertainty] (package docstring).

    ``case.requirements.mean_force`` and ``case.uncertainty`` must be set.  The result's
    scenarios carry no verification (:func:`problems.workflow.main_job` simulates them).
    """
    started = time.perf_counter()
    unc = case.uncertainty
    req = case.requirements
    if unc is None:
        raise ValueError("the case has no [uncertainty]")
    if req.mean_force is None:
        raise ValueError("requirements.mean_force is required to optimise")
    mode = robust_mode(case)
    values = candidate_scenarios(unc)
    template = (
        model if model is not None else steady_state_function(replace_dotted(case, {**values[0]}))
    )
    cands = [build_scenario(case, v, template) for v in values]
    p, active, unmet, diag = _select_and_solve(case, cands, mode, template)
    scs = [cands[i] for i in active]
    diag["wall_time"] = time.perf_counter() - started
    if not p.feasible:
        detail = _infeasible_detail(case, scs, p)
        scale, box = _feasible_scale(case, mode, template)
        where = detail["scenario"]
        message = (
            f"no shared k, b meets every requirement at every scenario: "
            f"{detail['requirement']} binds"
            + (f" at {where}" if where else "")
            + (
                f"; the widest feasible box is {scale:.3g} x the given half-widths: {box}"
                if box
                else "; even the centre scenario alone is infeasible"
            )
        )
        if diag.get("monotone") is False:
            message += (
                "; F̄ did not rise with ω at every band edge found, so the speed intervals "
                "(one per scenario) may miss admissible speeds"
            )
        return RobustResult(
            status=RobustStatus.INFEASIBLE,
            message=message,
            mode=mode,
            design={},
            candidates=len(cands),
            binding=detail,
            feasible_box=box,
            feasible_scale=scale,
            diagnostics=diag,
        )
    outcomes = tuple(
        ScenarioOutcome(
            values=dict(sc.values),
            case=sc.case,
            speed=w,
            predicted=res,
            violation=v,
            objective=o,
            worst_row=row,
        )
        for sc, w, res, v, o, row in zip(
            scs, p.speeds, p.results, p.violations, p.objectives, p.worst_rows, strict=True
        )
    )
    worst = int(np.argmax([s.objective for s in outcomes]))
    design = {"stiffness": p.k, "damping": p.b, "speed": p.speeds[0]}
    aim_force = p.aim * req.mean_force if mode == "retune" else None
    message = (
        f"robust ({mode}) design over {len(outcomes)} of {len(cands)} scenarios; worst "
        f"{req.objective_label} {outcomes[worst].objective * 1e3:.4g} mN at "
        f"{outcomes[worst].values}"
    )
    if unmet:
        message += f"; robust_points = {req.robust_points} leaves out binding {list(unmet)}"
    yld = None
    if with_yield:
        t0 = time.perf_counter()
        yld = yield_estimate(case, design, cands, template=template, retune_force=aim_force)
        diag["yield_time"] = time.perf_counter() - t0
    return RobustResult(
        status=RobustStatus.OPTIMAL,
        message=message,
        mode=mode,
        design=design,
        retune_force=aim_force,
        scenarios=outcomes,
        worst=worst,
        candidates=len(cands),
        unmet=tuple(unmet),
        yield_=yld,
        diagnostics=diag,
    )


def scenario_speed(
    case: Case,
    result: RobustResult,
    values: dict[str, float],
    model: SteadyStateModel | None = None,
) -> float:
    """The ω [rad/s] the robust design runs at where the uncertain values are ``values``:
    the retuning rule's ("retune", F̄ on ``result.retune_force``) or the design's ("fixed").
    ``model``: a periodic model of a nearby case to warm-start from."""
    if result.retune_force is None:
        return result.design["speed"]
    sc = replace_dotted(case, {**values})
    m = steady_state_function(sc) if model is None else model.for_case(sc)
    k, b = result.design["stiffness"], result.design["damping"]
    w, _, _ = retune_speed(m, k, b, result.retune_force, speed_window(sc), result.design["speed"])
    return float(w)
