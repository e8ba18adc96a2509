"""Verify a design of a planar case on the planar model (docs/model.md §12).

A planar case is designed on its 1-D reduction (:func:`models.planar.reduction.one_d_case`)
and verified twice: by the 1-D hybrid simulation as every design is
(:func:`problems.verification.verify_design`), and here on the planar platform as it is
built — the needle where it is (an off-centre tip presses with a moment about the CM),
the motors at their positions and heights, three supports with their loads.  The
design (k, b, every motor at s_j ω, phases as given: :func:`planar_at_design`) pushes
the case's static face from first contact (gap 0, from rest) until steady (the adaptive
duration of :func:`models.planar.simulate_planar`).

The push is verified (status ``ok``) when the run completes and is steady and, over the
whole push,

- no support load reaches zero (``tipping``: the run stopped there; ``liftoff``: all
  three together),
- the tip stays on the face: it slides along the face by at most
  :attr:`PlanarCase.face_half_width` from its first contact point (``off_face``; the
  model's face is an unbounded plane, so the case's ``object.face_width`` bounds it, by
  default the robot's support spread).

Its numbers (mean force, ripple, τ, yaw drift, tip slide, least support loads) are
what the report sets against the 1-D prediction; the force band and τ are the 1-D
verification's checks, not repeated here (the planar push measures how far the robot
as built departs from them).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from centripush.models.display import display_value
from centripush.models.parameters import Scenario
from centripush.models.planar import SUPPORT_NAMES, PlanarCase, PlanarResult, PlanarStatus
from centripush.models.planar.dynamics import simulate_planar
from centripush.models.planar.reduction import planar_at_design
from centripush.models.status import ResultStatus

__all__ = ["PlanarVerification", "PlanarVerificationStatus", "verify_planar"]


class PlanarVerificationStatus(ResultStatus):
    """Outcome of :func:`verify_planar`: the ``planar_verification.status`` word."""

    OK = (
        "ok",
        True,
        "the planar push from first contact until steady keeps every support loaded and "
        "the tip on the face",
    )
    TIPPING = (
        "tipping",
        False,
        "a support load reached zero during the planar push: the platform tips (the run "
        "stopped there)",
    )
    LIFTOFF = "liftoff", False, "the three support loads reached zero together during the push"
    OFF_FACE = (
        "off_face",
        False,
        "the tip slid along the face by more than half the face width (object.face_width) "
        "from its first contact point within the push",
    )
    NOT_STEADY = "not_steady", False, "the planar push did not settle within the longest run"
    NO_CONTACT = "no_contact", False, "the tip never touched the face"
    SHORT = "short", False, PlanarStatus.SHORT.message


@dataclass(frozen=True)
class PlanarVerification:
    """The planar push of one design (module docstring)."""

    status: PlanarVerificationStatus
    message: str
    case: PlanarCase  # the planar case at the design (its k, b and motor speeds)
    result: PlanarResult
    slide_extent: float  # m, largest |tip travel along the face| from first contact

    @property
    def ok(self) -> bool:
        return self.status.ok

    @property
    def support_loads(self) -> tuple[float, float, float]:
        """N, the least of each support load over the push (a, b, c)."""
        least = np.min(self.result.support_loads, axis=0)
        return (float(least[0]), float(least[1]), float(least[2]))

    def to_dict(self) -> dict[str, Any]:
        """The ``planar_verification`` object of ``optimise --json`` (docs/json.md)."""
        m = self.result.metrics
        steady = self.result.steady_state_reached
        return {
            "status": self.status.value,
            "mean_force": None if m is None else m.mean_force,
            "ripple": None if m is None else m.ripple,
            "time_constant": m.time_constant if m is not None and steady else None,
            "yaw_drift": None if m is None else m.yaw_drift,
            "tip_slide": None if m is None else m.tip_slide,
            "support_loads": dict(zip(SUPPORT_NAMES, self.support_loads, strict=True)),
            "tipping": self.result.tipping,
            "message": self.message,
        }


def _slide_extent(result: PlanarResult) -> float:
    """m, the largest distance the tip travelled along the face from first contact."""
    on = np.flatnonzero(result.contact_force > 0)
    if len(on) == 0:
        return 0.0
    along = result.tip_tangential[on[0] :]
    return float(np.max(np.abs(along - along[0])))


def _band_note(case: PlanarCase, mean: float | None) -> str:
    """What the planar mean force is against the required band (information: the band
    is the 1-D verification's check; the planar push measures the robot as built)."""
    req = case.requirements
    if req.mean_force is None or mean is None:
        return ""
    lo, hi = (req.mean_force * (1 + s * req.mean_force_tolerance) for s in (-1, 1))
    where = "inside" if lo <= mean <= hi else "outside"
    return (
        f"; its mean force {display_value(mean, 'force')} is {where} the required band "
        f"[{display_value(lo, 'force')}, {display_value(hi, 'force')}] (the 1-D "
        "verification's check; shown here, not a planar check)"
    )


def verify_planar(
    case: PlanarCase,
    design: dict[str, float],
    *,
    progress: Callable[[float], None] | None = None,
) -> PlanarVerification:
    """Push the face of ``case`` with ``design`` (``stiffness``, ``damping``, ``speed``)
    on the planar model, from first contact until steady, and judge it (module
    docstring)."""
    designed = planar_at_design(case, design["stiffness"], design["damping"], design["speed"])
    designed = replace(designed, scenario=Scenario(gap=0.0, duration=None), push=True)
    result = simulate_planar(designed, None, progress=progress)
    extent = _slide_extent(result)
    half = designed.face_half_width
    words = PlanarVerificationStatus
    if result.status == PlanarStatus.TIPPING:
        status = words.TIPPING
        when = display_value(result.tipping_time, "time")
        message = (
            f"support {result.tipping_support} unloads at {when} of the push: {result.message}"
        )
    elif result.status == PlanarStatus.LIFTOFF:
        status, message = words.LIFTOFF, result.message
    elif result.first_contact_time is None:
        status, message = words.NO_CONTACT, words.NO_CONTACT.message
    elif extent > half:
        status = words.OFF_FACE
        message = (
            f"the tip slid {display_value(extent, 'dimension')} along the face, more than "
            f"half the face width ({display_value(half, 'dimension')}) from its first "
            "contact point"
        )
    elif result.status == PlanarStatus.SHORT:
        status, message = words.SHORT, result.message
    elif result.status == PlanarStatus.NOT_STEADY or not result.steady_state_reached:
        status, message = words.NOT_STEADY, result.message
    else:
        status = words.OK
        m = result.metrics
        assert m is not None
        least = min(np.min(result.support_loads, axis=0))
        message = (
            f"{words.OK.message}: least support load {display_value(float(least), 'force')}, "
            f"tip slid {display_value(extent, 'dimension')} of "
            f"{display_value(half, 'dimension')} allowed"
        )
        if m.time_constant is None:
            message += "; " + "; ".join(result.null_reasons() or ["time_constant: none"])
        message += _band_note(designed, m.mean_force)
    return PlanarVerification(status, message, designed, result, extent)
