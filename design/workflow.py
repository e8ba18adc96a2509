"""The main job as one pure function of a case: optimise, size the base, verify.

``design_case_outcome(case)`` depends on nothing but the case, so a study can ship it to
a worker unchanged and repeat it.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any

from models.parameters import Case
from problems.compliance import ComplianceResult, optimise_compliance
from problems.verification import VerificationResult, verify_design


@dataclass(frozen=True)
class DesignOutcome:
    """Everything the design report shows for one case."""

    case: Case
    compliance: ComplianceResult
    base: Any | None  # problems.base_sizing.BaseSizingResult, when the case has [base]
    verification: VerificationResult | None


def design_case_outcome(case: Case, *, verify: bool = True, corrections: int = 2) -> DesignOutcome:
    """Optimise (k, b, ω), size the base for the chosen k, verify by hybrid simulation.

    The periodic model predicts τ by averaging (MODEL.md §4), a few per cent off the
    simulated value; when the verification fails on τ or on the mean force alone, the
    internal bound (or target) is corrected by the measured ratio and the design
    re-optimised, at most ``corrections`` times.  The requirements reported and checked
    are always the user's.
    """
    work = case
    compliance = optimise_compliance(work)
    verification = verify_design(case, compliance.design) if verify and compliance.ok else None
    history: list[str] = []
    for _ in range(corrections if verify else 0):
        if verification is None or verification.ok:
            break
        failed = {c.name for c in verification.checks if not c.ok}
        req = work.requirements
        sim = verification.static
        if failed == {"time constant"} and sim.time_constant and req.time_constant_max:
            assert case.requirements.time_constant_max is not None
            scale = case.requirements.time_constant_max / sim.time_constant
            new_req = replace(req, time_constant_max=0.99 * req.time_constant_max * scale)
            history.append(
                f"tau bound corrected to {new_req.time_constant_max:.4g} s "
                f"(simulated tau {sim.time_constant:.4g} s)"
            )
        elif failed == {"mean force"} and sim.steady is not None and req.mean_force:
            assert case.requirements.mean_force is not None
            new_req = replace(
                req,
                mean_force=req.mean_force * case.requirements.mean_force / sim.steady.mean_force,
            )
            history.append(f"internal force target corrected to {new_req.mean_force:.5g} N")
        else:
            break
        work = replace(work, requirements=new_req)
        compliance = optimise_compliance(work)
        if not compliance.ok:
            break
        verification = verify_design(case, compliance.design)
    if history:
        compliance = replace(
            compliance, diagnostics={**compliance.diagnostics, "corrections": history}
        )
    base = None
    if compliance.ok and case.base is not None:
        from problems.base_sizing import size_base

        base = size_base(
            case.base,
            case.bounds,
            compliance.design["stiffness"],
            peak_force=float(compliance.predicted.max_force),
            speed=compliance.design["speed"],
        )
    return DesignOutcome(case=case, compliance=compliance, base=base, verification=verification)
