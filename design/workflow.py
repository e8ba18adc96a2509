"""The main job as one pure function of a case: optimise, size the base, verify.

``design_case_outcome(case)`` depends on nothing but the case, so a study can ship it to
a worker unchanged and repeat it.  Its :class:`DesignOutcome` carries a
:class:`DesignStatus` and gives the ``optimise --json`` object (docs/json.md) through
:meth:`DesignOutcome.to_dict`.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any

from centripush.models import display
from centripush.models.parameters import Case, Requirements
from centripush.models.periodic import steady_state_function
from centripush.models.status import ResultStatus
from centripush.problems.base_sizing import BaseSizingResult, size_base
from centripush.problems.compliance import ComplianceResult, optimise_compliance
from centripush.problems.joint import JointResult, optimise_joint
from centripush.problems.robust import RobustResult
from centripush.problems.sensitivity import Sensitivities, design_sensitivities
from centripush.problems.verification import VerificationResult, verify_design

__all__ = ["TAU_ACCEPT", "TAU_AIM", "DesignOutcome", "DesignStatus", "design_case_outcome"]

#: the simulated τ is aimed at (1 − TAU_AIM) · τ_max when the τ bound is active: the
#: periodic model's τ (window-averaged build-up, docs/model.md §4) differs from the simulated
#: one by a few per cent, and the ratio moves a little with the design
TAU_AIM = 0.004
#: a simulated τ within [1 − TAU_ACCEPT, 1] · τ_max is close enough to the bound
TAU_ACCEPT = 0.012


class DesignStatus(ResultStatus):
    """Outcome of the main job (:func:`design_case_outcome`)."""

    VERIFIED = "verified", True, "optimal design, verified by hybrid simulation"
    NOT_VERIFIED = (
        "not_verified",
        False,
        "optimal for the periodic model, but the simulation fails a check (see checks)",
    )
    PREDICTED = (
        "predicted",
        True,
        "optimal for the periodic model; not simulated (verification not asked for)",
    )
    INFEASIBLE = "infeasible", False, "no design meets the requirements (see binding)"
    NO_BASE = (
        "no_base",
        False,
        "k, b, ω were found, but the requested [base] cannot be sized for them (see message)",
    )


@dataclass(frozen=True)
class DesignOutcome:
    """Everything the design report shows for one case."""

    case: Case
    compliance: ComplianceResult
    base: BaseSizingResult | None  # when the case has [base]
    verification: VerificationResult | None
    joint: JointResult | None = None  # when the case has [base]
    joint_verification: VerificationResult | None = None  # when no sequential base exists
    robust: RobustResult | None = None  # with [uncertainty] (design.robust_workflow)
    sensitivities: Sensitivities | None = None  # of a nominal design (problems.sensitivity)

    @property
    def status(self) -> DesignStatus:
        """Verified, not verified, predicted only, or infeasible; a robust design is
        verified only when every scenario is."""
        if not self.compliance.ok:
            return DesignStatus.INFEASIBLE
        if self.base is not None and not self.base.ok:
            return DesignStatus.NO_BASE
        if self.verification is None:
            return DesignStatus.PREDICTED
        if self.robust is not None:
            scenarios = self.robust.scenarios
            ok = all(s.verification is not None and s.verification.ok for s in scenarios)
            return DesignStatus.VERIFIED if ok else DesignStatus.NOT_VERIFIED
        return DesignStatus.VERIFIED if self.verification.ok else DesignStatus.NOT_VERIFIED

    @property
    def ok(self) -> bool:
        """True for an optimal design (verified, when it was simulated)."""
        return self.status.ok

    def _rows(self) -> list[display.Row]:
        comp = self.compliance
        d, p = comp.design, comp.predicted
        rows: list[display.Row] = [
            ("stiffness k", d.get("stiffness"), "stiffness"),
            ("damping b", d.get("damping"), "damping"),
            ("speed ω", d.get("speed"), "speed"),
        ]
        if self.base is not None and self.base.ok:
            rows += [
                ("base material", self.base.material, "text"),
                ("base thickness t", self.base.thickness, "length"),
                ("base length L", self.base.length, "length"),
                ("base width w", self.base.width, "length"),
            ]
        if p is not None:
            rows += [
                ("predicted mean force", p.mean_force, "force"),
                ("predicted ripple", p.ripple, "force"),
                ("predicted τ", p.time_constant, "time"),
            ]
        sim = None if self.verification is None else self.verification.static
        if sim is not None:
            s = sim.steady
            rows += [
                ("verified mean force", None if s is None else s.mean_force, "force"),
                ("verified ripple", None if s is None else s.ripple, "force"),
                ("verified τ", sim.time_constant, "time"),
            ]
        if self.verification is not None:
            failed = [c.name for c in self.verification.checks if not c.ok]
            rows.append(("failed checks", ", ".join(failed) or "none", "text"))
        return rows

    @property
    def message(self) -> str:
        """The compliance problem's message (and, when not verified, the failed checks)."""
        text = self.compliance.message
        if self.verification is not None and not self.verification.ok:
            failed = [c.name for c in self.verification.checks if not c.ok]
            text += "; not verified: " + ", ".join(failed)
        return text

    def __repr__(self) -> str:
        keep = ("stiffness k", "damping b", "speed ω", "verified mean force", "verified τ")
        rows = [r for r in self._rows() if r[0] in keep]
        if not self.compliance.ok and self.compliance.binding:
            rows = [("binding", ", ".join(self.compliance.binding), "text")]
        return display.repr_line(f"DesignOutcome[{self.case.name}]", self.status, rows)

    def _repr_html_(self) -> str:
        return display.html_table(
            f"Design of {self.case.name}", self.status, self.message, self._rows(), self.ok
        )

    def to_dict(self) -> dict[str, Any]:
        """The ``optimise --json`` object (docs/json.md): ``status``, ``message``,
        ``design`` (with the base's material and dimensions [m] when it was sized),
        ``predicted``, ``verified``, ``verified_ok``, ``binding``, ``reachable``,
        ``constraints``, ``checks``, ``predicted_rms_ripple`` [N] and ``joint`` (the joint
        problem's result with its ``verified_ok`` when it was simulated, or None)."""
        comp = self.compliance.to_dict()
        design = comp["design"]
        if self.base is not None and self.base.ok:
            design.update(
                {
                    "base_material": self.base.material,
                    "base_length": self.base.length,
                    "base_width": self.base.width,
                    "base_thickness": self.base.thickness,
                }
            )
        ver: dict[str, Any] = (
            {"verified": None, "verified_ok": False, "checks": []}
            if self.verification is None
            else self.verification.to_dict()
        )
        joint = None
        if self.joint is not None:
            joint = self.joint.to_dict()
            jv = self.joint_verification
            joint["verified_ok"] = None if jv is None else jv.ok
        status, message = comp["status"], self.message
        if self.status == DesignStatus.NO_BASE:
            assert self.base is not None
            status = self.status.value
            message = f"{self.status.message}: {self.base.message}"
        return {
            "status": status,
            "message": message,
            "design": design,
            "predicted": comp["predicted"],
            "verified": ver["verified"],
            "verified_ok": self.status == DesignStatus.VERIFIED,
            "binding": comp["binding"],
            "reachable": comp["reachable"],
            "constraints": comp["constraints"],
            "checks": ver["checks"],
            "predicted_rms_ripple": comp["predicted_rms_ripple"],
            "joint": joint,
            "robust": None if self.robust is None else self.robust.to_dict(),
            "sensitivities": None if self.sensitivities is None else self.sensitivities.to_dict(),
        }


def _corrected_requirements(
    case: Case, work: Case, compliance: ComplianceResult, verification: VerificationResult
) -> tuple[Requirements, str] | None:
    """Internal requirements corrected by what the simulation measured, or None.

    - τ: when the simulated τ exceeds τ_max, or the τ bound is active but the simulated
      τ lies more than ``TAU_ACCEPT`` below τ_max (the model was conservative and the
      design pays ripple for it), the internal bound is scaled by τ_pred / τ_sim so that
      the simulated τ lands at (1 − ``TAU_AIM``) τ_max;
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
    if (
        tau_max is not None
        and req.time_constant_max is not None
        and sim.time_constant
        and pred.time_constant
    ):
        tau_sim = float(sim.time_constant)
        too_slow = tau_sim > tau_max
        wasteful = "time_constant" in compliance.binding and tau_sim < tau_max * (1 - TAU_ACCEPT)
        if too_slow or wasteful:
            scale = float(pred.time_constant) / tau_sim
            new = replace(new, time_constant_max=(1 - TAU_AIM) * tau_max * scale)
            notes.append(
                f"tau bound calibrated to {new.time_constant_max:.5g} s "
                f"(predicted {pred.time_constant:.5g} s, simulated {tau_sim:.5g} s)"
            )
    if "mean force" in failed and sim.steady is not None and user.mean_force and req.mean_force:
        new = replace(new, mean_force=req.mean_force * user.mean_force / sim.steady.mean_force)
        notes.append(f"internal force target corrected to {new.mean_force:.5g} N")
    if not notes:
        return None
    return new, "; ".join(notes)


def design_case_outcome(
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
    if case.uncertainty is not None and case.requirements.mean_force is not None:
        from centripush.design.robust_workflow import robust_outcome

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
    base = None
    if compliance.ok and case.base is not None:
        base = size_base(
            case.base,
            case.bounds,
            compliance.design["stiffness"],
            peak_force=float(compliance.predicted.max_force),
            speed=compliance.design["speed"],
        )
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
