"""The main job as one pure function of a case: optimise, size the base, verify.

``design_case(case)`` depends on nothing but the case, so a study can ship it to
a worker unchanged and repeat it.  Its :class:`~centripush.problems.workflow.outcome.DesignOutcome`
carries a :class:`~centripush.problems.workflow.outcome.DesignStatus` and gives the ``optimise
--json`` object (docs/json.md) through ``DesignOutcome.to_dict``.
"""

from __future__ import annotations

from dataclasses import replace

from centripush.models.parameters import Case, Requirements, require_case, whole_argument
from centripush.models.periodic import steady_state_function
from centripush.models.planar import PlanarCase
from centripush.models.planar.reduction import one_d_case
from centripush.problems.base_sizing import size_base_for
from centripush.problems.compliance import ComplianceResult, optimise_compliance
from centripush.problems.joint import optimise_joint
from centripush.problems.planar_verification import verify_planar
from centripush.problems.sensitivity import design_sensitivities
from centripush.problems.verification import VerificationResult, verify_design
from centripush.problems.workflow.outcome import (
    TAU_ACCEPT,
    TAU_AIM,
    DesignOutcome,
    DesignStatus,
    calibrated_tau_bound,
)
from centripush.problems.workflow.robust_job import robust_outcome

#: DesignOutcome, DesignStatus and the τ constants live in problems.workflow.outcome (re-exported)
__all__ = [
    "TAU_ACCEPT",
    "TAU_AIM",
    "DesignOutcome",
    "DesignStatus",
    "design_case",
    "design_case_outcome",
    "design_planar",
]


def _corrected_requirements(
    case: Case, work: Case, compliance: ComplianceResult, verification: VerificationResult
) -> tuple[Requirements, str] | None:
    """Internal requirements corrected by what the simulation measured, or None.

    - τ: the internal bound of :func:`~centripush.problems.workflow.outcome.calibrated_tau_bound`
      (when the simulated τ exceeds τ_max, or the τ row is active but the simulated τ
      lies more than ``TAU_ACCEPT`` below τ_max, the bound that puts the simulated τ
      at (1 − ``TAU_AIM``) τ_max);
    - mean force: when the simulated mean force misses the band, the internal target is
      scaled by target / F̄_sim.
    """
    user = case.requirements
    req = work.requirements
    sim = verification.static
    pred = compliance.predicted
    notes: list[str] = []
    new = req
    failed = {c.name for c in verification.checks if not c.ok}
    if failed - {"time constant", "mean force"}:
        return None  # lift-off or detachment: not a calibration matter
    tau_max = user.time_constant_max
    if tau_max is not None and req.time_constant_max is not None:
        bound = calibrated_tau_bound(
            tau_max, req.time_constant_max, [(pred.time_constant, sim.time_constant)]
        )
        if bound is not None:
            new = replace(new, time_constant_max=bound)
            notes.append(
                f"tau bound calibrated to {bound:.5g} s "
                f"(predicted {pred.time_constant:.5g} s, simulated {sim.time_constant:.5g} s)"
            )
    if "mean force" in failed and sim.steady is not None and user.mean_force and req.mean_force:
        new = replace(new, mean_force=req.mean_force * user.mean_force / sim.steady.mean_force)
        notes.append(f"internal force target corrected to {new.mean_force:.5g} N")
    if not notes:
        return None
    return new, "; ".join(notes)


def design_case(
    case: Case, *, verify: bool = True, corrections: int = 3, joint_design: bool = True
) -> DesignOutcome:
    """Optimise (k, b, ω), size the base for the chosen k, verify by hybrid simulation.

    The periodic model predicts τ by averaging (docs/model.md §4), a few per cent off the
    simulated value.  After each verification the internal τ bound (and, if the mean
    force missed its band, the internal target) is calibrated by the measured ratio and
    the design re-optimised, at most ``corrections`` times: the bound is tightened when
    the simulation finds τ too long and relaxed when it finds the model conservative
    (an active τ bound that the simulated τ undercuts costs ripple).  The verified
    design with the smallest ripple is kept.  The requirements reported and checked
    are always the user's.  With ``[base]`` (and ``joint_design``) the joint problem
    (:mod:`problems.joint`: k from the base dimensions, base constraints alongside) is
    solved from the kept design and its base; it is reported beside the sequential
    design, which remains the verified one.
    """
    require_case(case)
    corrections = whole_argument("corrections", corrections, 0)
    if case.uncertainty is not None and case.requirements.mean_force is not None:
        return robust_outcome(case, verify=verify, corrections=corrections)
    model = steady_state_function(case)
    compliance = optimise_compliance(case, model=model)
    verification = None
    history: list[str] = []
    work = case
    if verify and compliance.ok:
        verification = verify_design(case, compliance.design, movable=False)
        best = (compliance, verification, work)
        for _ in range(corrections):
            fix = _corrected_requirements(case, work, compliance, verification)
            if fix is None:
                break
            work = replace(work, requirements=fix[0])
            history.append(fix[1])
            trial = optimise_compliance(work, model=model)
            if not trial.ok:
                history.append(f"re-optimisation: {trial.status}: {trial.message}")
                break
            compliance = trial
            verification = verify_design(case, trial.design, movable=False)
            b_comp, b_ver, _ = best
            if verification.ok and (
                not b_ver.ok or compliance.predicted.ripple < b_comp.predicted.ripple
            ):
                best = (compliance, verification, work)
        compliance, verification, work = best
        if not case.object.fixed:
            verification = verify_design(
                case, compliance.design, movable=True, static=verification.static
            )
    if history:
        compliance = replace(
            compliance, diagnostics={**compliance.diagnostics, "corrections": history}
        )
    base = size_base_for(case, compliance)
    joint = None
    if joint_design and compliance.ok and case.base is not None:
        # the joint problem holds the internal (calibrated) requirements of the kept design
        joint = optimise_joint(work, compliance=compliance, base=base, model=model)
    joint_verification = None
    if verify and joint is not None and joint.ok and (base is None or not base.ok):
        # no base of the sequential k can be built: the joint design is the buildable
        # one, so it is simulated too
        joint_verification = verify_design(case, joint.design, movable=False)
    sensitivities = None
    if compliance.ok:
        sensitivities = design_sensitivities(case, compliance.design, model=model)
    return DesignOutcome(
        case=case,
        compliance=compliance,
        base=base,
        verification=verification,
        joint=joint,
        joint_verification=joint_verification,
        sensitivities=sensitivities,
    )


def design_planar(case: PlanarCase, *, verify: bool = True) -> DesignOutcome:
    """Design a planar case (docs/model.md §12): k, b and ω on the periodic model of its
    1-D reduction (:func:`~centripush.models.planar.reduction.one_d_case`), exactly as
    :func:`design_case` designs a 1-D case (and verifies it by 1-D hybrid
    simulation), then the chosen design pushed on the planar model
    (:func:`~centripush.problems.planar_verification.verify_planar`): its
    ``DesignOutcome.planar``, which ``verified_ok`` asks for too.  Raises
    :class:`~centripush.models.parameters.ParameterError` when the case does not reduce."""
    outcome = design_case(one_d_case(case), verify=verify)
    if not verify or not outcome.status.ok:
        return replace(outcome, planar_case=case)
    planar = verify_planar(case, outcome.compliance.design)
    return replace(outcome, planar_case=case, planar=planar)


#: deprecated: the former name of :func:`design_case` (``centripush.design_case``)
design_case_outcome = design_case
