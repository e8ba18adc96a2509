"""The main job for a case with ``[uncertainty]``: robust design, every scenario verified.

:func:`robust_outcome` is the robust branch of :func:`problems.workflow.main_job.design_case`
(docs/model.md §10): it solves the scenario problem (:mod:`problems.robust`), simulates
every scenario of the optimum with its own ω (``problems.verification``, the user's
requirements), and calibrates the internal τ bound by what the simulations measured, as
the nominal workflow does (:func:`problems.workflow.outcome.calibrated_tau_bound` over the
scenarios: (1 − TAU_AIM) τ_max times the smallest τ_pred / τ_sim of the scenarios whose
simulated τ exceeds τ_max or, with the τ row active, undercuts it by more than
TAU_ACCEPT), and the design is re-optimised (at most ``corrections`` times; the
verified design of least worst-case objective is kept).  The yield is estimated last,
for the kept design, against the user's requirements.  With ``[base]`` the base is
sized for the shared k, the largest predicted peak force and the largest speed of the
scenarios.
"""

from __future__ import annotations

from dataclasses import replace

from centripush.models.parameters import Case, replace_dotted
from centripush.models.periodic import steady_state_function
from centripush.problems.base_sizing import size_base_for
from centripush.problems.compliance import ComplianceResult, ComplianceStatus
from centripush.problems.robust import (
    RobustResult,
    ScenarioOutcome,
    candidate_scenarios,
    optimise_robust,
    with_scenarios,
    yield_estimate,
)
from centripush.problems.verification import verify_design
from centripush.problems.workflow.outcome import DesignOutcome, calibrated_tau_bound

__all__ = ["robust_outcome", "verify_scenarios"]


def verify_scenarios(case: Case, result: RobustResult) -> RobustResult:
    """``result`` with every scenario simulated against the user's requirements."""
    out = []
    for sc in result.scenarios:
        user = replace(sc.case, requirements=case.requirements)
        design = {**result.design, "speed": sc.speed}
        out.append(replace(sc, verification=verify_design(user, design, movable=False)))
    return with_scenarios(result, tuple(out))


def _all_verified(result: RobustResult) -> bool:
    return all(s.verification is not None and s.verification.ok for s in result.scenarios)


def _tau_correction(case: Case, work: Case, result: RobustResult) -> float | None:
    """The calibrated internal τ bound, or None when no scenario asks for one."""
    tau_max = case.requirements.time_constant_max
    work_max = work.requirements.time_constant_max
    if tau_max is None or work_max is None:
        return None
    measured = []
    for s in result.scenarios:
        v = s.verification
        assert v is not None
        failed = {c.name for c in v.checks if not c.ok}
        if failed - {"time constant"}:
            return None  # lift-off, detachment or force band: not a calibration matter
        measured.append((s.predicted.time_constant, v.static.time_constant))
    return calibrated_tau_bound(tau_max, work_max, measured)


def _compliance_of(result: RobustResult) -> ComplianceResult:
    """The centre scenario as the outcome's compliance result (design, prediction)."""
    if not result.ok:
        detail = result.binding
        where = detail.get("scenario")
        return ComplianceResult(
            status=ComplianceStatus.INFEASIBLE,
            message=result.message,
            design={},
            predicted=None,
            binding=(f"{detail.get('requirement')}" + (f" at {where}" if where else ""),),
            diagnostics=dict(result.diagnostics),
        )
    centre: ScenarioOutcome = result.scenarios[0]
    return ComplianceResult(
        status=ComplianceStatus.OPTIMAL,
        message=result.message,
        design=dict(result.design),
        predicted=centre.predicted,
        diagnostics=dict(result.diagnostics),
    )


def robust_outcome(case: Case, *, verify: bool = True, corrections: int = 3) -> DesignOutcome:
    """Robust design of ``case`` (module docstring); the outcome's ``robust`` holds it."""
    assert case.uncertainty is not None
    centre = replace_dotted(case, dict(candidate_scenarios(case.uncertainty)[0]))
    model = steady_state_function(centre)
    result = optimise_robust(case, with_yield=False, model=model)
    history: list[str] = []
    if verify and result.ok:
        result = verify_scenarios(case, result)
        best, best_work = result, case
        work = case
        for _ in range(corrections):
            bound = _tau_correction(case, work, result)
            if bound is None:
                break
            work = replace(work, requirements=replace(work.requirements, time_constant_max=bound))
            history.append(f"tau bound calibrated to {bound:.5g} s")
            trial = optimise_robust(work, with_yield=False, model=model)
            if not trial.ok:
                history.append(f"re-optimisation: {trial.status}: {trial.message}")
                break
            result = verify_scenarios(case, trial)
            worse = (best.worst_objective or 0.0) < (result.worst_objective or 0.0)
            if _all_verified(result) and (not _all_verified(best) or not worse):
                best, best_work = result, work
        result = best
        bound = best_work.requirements.time_constant_max
        result = replace(result, diagnostics={**result.diagnostics, "time_constant_bound": bound})
    if result.ok:
        yld = yield_estimate(case, result.design, template=model, retune_force=result.retune_force)
        diag = {**result.diagnostics, "corrections": history}
        result = replace(result, yield_=yld, diagnostics=diag)
    base = size_base_for(case, result)
    compliance = _compliance_of(result)
    verification = result.scenarios[0].verification if result.ok else None
    return DesignOutcome(
        case=case,
        compliance=compliance,
        base=base,
        verification=verification,
        robust=result,
    )
