"""What the main job returns: :class:`DesignOutcome`, its :class:`DesignStatus`, and the
calibration of the internal τ bound that the nominal and the robust workflow share.

The nominal workflow (:mod:`problems.workflow.main_job`) and the robust one
(:mod:`problems.workflow.robust_job`) both build a :class:`DesignOutcome` and calibrate the
periodic model's τ by the simulated one with :func:`calibrated_tau_bound`; this module
imports neither, so both import it at module level.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from centripush.models import display
from centripush.models.hybrid.result import force_trace_figure
from centripush.models.parameters import Case
from centripush.models.status import ResultStatus
from centripush.problems.base_sizing import BaseSizingResult
from centripush.problems.compliance import ACTIVE_MARGIN, ComplianceResult
from centripush.problems.joint import JointResult
from centripush.problems.planar_verification import PlanarVerification
from centripush.problems.robust import RobustResult
from centripush.problems.sensitivity import Sensitivities
from centripush.problems.verification import VerificationResult

if TYPE_CHECKING:
    import matplotlib.figure

    from centripush.models.planar import PlanarCase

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
    """Outcome of the main job (:func:`design_case`): the ``status`` word of
    ``optimise --json``.  Whether the hybrid simulation confirmed an optimal design is
    :attr:`DesignOutcome.verified_ok`, beside the word, as in the JSON."""

    OPTIMAL = (
        "optimal",
        True,
        "a (locally) minimum-ripple design meets every requirement on the periodic model; "
        "verified_ok says whether the hybrid simulation confirms it",
    )
    INFEASIBLE = "infeasible", False, "no design meets the requirements (see binding)"
    NO_BASE = (
        "no_base",
        False,
        "k, b, ω were found, but the requested [base] cannot be sized for them (see message)",
    )


@dataclass(frozen=True)
class DesignOutcome:
    """Everything the design report shows for one case.

    ``status`` is the word of ``optimise --json`` (:class:`DesignStatus`); ``verified_ok``
    says whether the hybrid simulation confirmed the design, and ``ok`` (exit status 0)
    asks for both when the design was simulated.
    """

    case: Case
    compliance: ComplianceResult
    base: BaseSizingResult | None  # when the case has [base]
    verification: VerificationResult | None
    joint: JointResult | None = None  # when the case has [base]
    joint_verification: VerificationResult | None = None  # when no sequential base exists
    robust: RobustResult | None = None  # with [uncertainty] (problems.workflow.robust_job)
    sensitivities: Sensitivities | None = None  # of a nominal design (problems.sensitivity)
    #: a planar case (docs/model.md §12): the case as given (``case`` is its 1-D
    #: reduction, what was designed) and the design's planar push (None when not simulated)
    planar_case: PlanarCase | None = None
    planar: PlanarVerification | None = None

    @property
    def status(self) -> DesignStatus:
        """Optimal, infeasible, or no base: the word of :meth:`to_dict`."""
        if not self.compliance.ok:
            return DesignStatus.INFEASIBLE
        if self.base is not None and not self.base.ok:
            return DesignStatus.NO_BASE
        return DesignStatus.OPTIMAL

    @property
    def verified_ok(self) -> bool:
        """Did the hybrid simulation verify the optimal design (a robust design: every
        scenario)?  False when it was not simulated (``verify=False``) or not optimal."""
        if not self.status.ok or self.verification is None:
            return False
        if self.robust is not None:
            scenarios = self.robust.scenarios
            return all(s.verification is not None and s.verification.ok for s in scenarios)
        if self.planar_case is not None and (self.planar is None or not self.planar.ok):
            return False  # a planar case: its planar push must verify too
        return self.verification.ok

    @property
    def ok(self) -> bool:
        """True for an optimal design that the simulation verified, or that was not
        simulated (``verify=False``); what ``optimise`` exits 0 for."""
        return self.status.ok and (self.verification is None or self.verified_ok)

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
                ("base length L", self.base.length, "dimension"),
                ("base width w", self.base.width, "dimension"),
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
        if self.planar is not None:
            m = self.planar.result.metrics
            rows += [
                ("planar push", self.planar.status.value, "text"),
                ("planar mean force", None if m is None else m.mean_force, "force"),
                ("planar yaw drift", None if m is None else m.yaw_drift, "yaw_rate"),
                ("planar tip slide", None if m is None else m.tip_slide, "velocity"),
            ]
        return rows

    @property
    def message(self) -> str:
        """The compliance problem's message (and, when not verified, the failed checks)."""
        text = self.compliance.message
        if self.status == DesignStatus.NO_BASE:
            assert self.base is not None
            return f"{self.status.message}: {self.base.message}"
        if self.verification is not None and not self.verified_ok:
            failed = [c.name for c in self.verification.checks if not c.ok]
            if self.planar is not None and not self.planar.ok:
                failed.append(f"planar push ({self.planar.status.value}: {self.planar.message})")
            text += "; not verified: " + (", ".join(failed) or "a robust scenario fails")
        return text

    def __repr__(self) -> str:
        keep = ("stiffness k", "damping b", "speed ω", "verified mean force", "verified τ")
        rows = [r for r in self._rows() if r[0] in keep]
        if not self.compliance.ok and self.compliance.binding:
            rows = [("binding", ", ".join(self.compliance.binding), "text")]
        return display.repr_line(f"DesignOutcome[{self.case.name}]", self._word(), rows)

    def _word(self) -> str:
        """The status with the verification beside it: ``optimal, verified``."""
        if not self.status.ok:
            return self.status.value
        if self.verification is None:
            return f"{self.status.value}, not simulated"
        return f"{self.status.value}, {'verified' if self.verified_ok else 'NOT verified'}"

    def _repr_html_(self) -> str:
        return display.html_table(
            f"Design of {self.case.name}", self._word(), self.message, self._rows(), self.ok
        )

    def plot(self) -> matplotlib.figure.Figure:
        """The design's force trace (a new Figure, no pyplot state): the verified hybrid
        run from first contact and its steady state against the periodic prediction, with
        the required band; the predicted orbit alone when the design was not simulated.
        Raises ``ValueError`` when there is no design to draw (status and message)."""
        comp = self.compliance
        if comp.predicted is None or not comp.predicted.ok:
            raise ValueError(f"no design to plot: {self.status}: {self.message}")
        sim = None if self.verification is None else self.verification.static
        if sim is None or len(sim.t) < 3:
            return comp.predicted.plot()
        req = self.case.requirements
        band = None if req.mean_force is None else (req.mean_force, req.mean_force_tolerance)
        return force_trace_figure(sim, comp.predicted, comp.design["speed"], band)

    def to_dict(self) -> dict[str, Any]:
        """The ``optimise --json`` object (docs/json.md): ``status``, ``message``,
        ``design`` (with the base's material and dimensions [m] when it was sized),
        ``predicted``, ``verified``, ``verified_ok``, ``binding``, ``reachable``,
        ``constraints``, ``checks``, ``predicted_rms_ripple`` [N] and ``joint`` (the joint
        problem's result with its ``verified_ok`` when it was simulated, or None); a
        planar case adds ``planar_verification`` (None when not simulated)."""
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
        out: dict[str, Any] = {
            "status": self.status.value,
            "message": self.message,
            "design": design,
            "predicted": comp["predicted"],
            "verified": ver["verified"],
            "verified_ok": self.verified_ok,
            "binding": comp["binding"],
            "reachable": comp["reachable"],
            "constraints": comp["constraints"],
            "checks": ver["checks"],
            "predicted_rms_ripple": comp["predicted_rms_ripple"],
            "joint": joint,
            "robust": None if self.robust is None else self.robust.to_dict(),
            "sensitivities": None if self.sensitivities is None else self.sensitivities.to_dict(),
        }
        if self.planar_case is not None:  # a planar case only: 1-D output unchanged
            out["planar_verification"] = None if self.planar is None else self.planar.to_dict()
        return out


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
