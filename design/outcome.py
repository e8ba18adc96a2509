"""What the main job returns: :class:`DesignOutcome`, its :class:`DesignStatus`, and the
calibration of the internal τ bound that the nominal and the robust workflow share.

The nominal workflow (:mod:`design.workflow`) and the robust one
(:mod:`design.robust_workflow`) both build a :class:`DesignOutcome` and calibrate the
periodic model's τ by the simulated one with :func:`calibrated_tau_bound`; this module
imports neither, so both import it at module level.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass
from typing import Any

from centripush.models import display
from centripush.models.parameters import Case
from centripush.models.status import ResultStatus
from centripush.problems.base_sizing import BaseSizingResult
from centripush.problems.compliance import ACTIVE_MARGIN, ComplianceResult
from centripush.problems.joint import JointResult
from centripush.problems.robust import RobustResult
from centripush.problems.sensitivity import Sensitivities
from centripush.problems.verification import VerificationResult

__all__ = [
    "TAU_ACCEPT",
    "TAU_AIM",
    "DesignOutcome",
    "DesignStatus",
    "calibrated_tau_bound",
]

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
                ("predicted τ below (settles within)", p.time_constant_below, "time"),
            ]
        sim = None if self.verification is None else self.verification.static
        if sim is not None:
            s = sim.steady
            rows += [
                ("verified mean force", None if s is None else s.mean_force, "force"),
                ("verified ripple", None if s is None else s.ripple, "force"),
                ("verified τ", sim.time_constant, "time"),
                ("verified τ below (settles within)", sim.time_constant_below, "time"),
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


def calibrated_tau_bound(
    tau_max: float, internal_max: float, measured: Iterable[tuple[float | None, float | None]]
) -> float | None:
    """The calibrated internal τ bound [s], or None when no measurement asks for one.

    ``measured`` holds (predicted τ, simulated τ) [s] of each simulated design point (one
    for a nominal design, one per scenario for a robust one; pairs with a missing or zero
    τ are skipped); ``tau_max`` is the user's bound and ``internal_max`` the internal one
    the design was optimised with.  A point asks for calibration when its simulated τ
    exceeds τ_max, or when its τ row is active (predicted τ within ``ACTIVE_MARGIN`` of
    ``internal_max``, the optimiser's own test of an active row) while the simulated τ
    lies more than ``TAU_ACCEPT`` below τ_max (the model was conservative and the design
    pays ripple for it).  The bound is then (1 − ``TAU_AIM``) · τ_max times the smallest
    τ_pred / τ_sim of those points, so that the simulated τ lands just below τ_max.
    """
    ratios = []
    for pred, sim in measured:
        if not pred or not sim:
            continue
        active = pred >= internal_max * (1 - ACTIVE_MARGIN)
        if sim > tau_max or (active and sim < tau_max * (1 - TAU_ACCEPT)):
            ratios.append(float(pred) / float(sim))
    if not ratios:
        return None
    return (1 - TAU_AIM) * tau_max * min(ratios)
