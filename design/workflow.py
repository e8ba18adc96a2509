"""The main job as one pure function of a case: optimise, size the base, verify.

``design_case_outcome(case)`` depends on nothing but the case, so a study can ship it to
a worker unchanged and repeat it.
"""

from __future__ import annotations

from dataclasses import dataclass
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


def design_case_outcome(case: Case, *, verify: bool = True) -> DesignOutcome:
    """Optimise (k, b, ω), size the base for the chosen k, verify by hybrid simulation."""
    compliance = optimise_compliance(case)
    base = None
    verification = None
    if compliance.status == "optimal":
        if case.base is not None:
            from problems.base_sizing import size_base

            assert compliance.predicted is not None
            base = size_base(
                case.base,
                case.bounds,
                compliance.design["stiffness"],
                peak_force=float(compliance.predicted.max_force),
                speed=compliance.design["speed"],
            )
        if verify:
            verification = verify_design(case, compliance.design)
    return DesignOutcome(case=case, compliance=compliance, base=base, verification=verification)
