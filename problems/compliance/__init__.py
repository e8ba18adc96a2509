"""Choose the manipulator stiffness k, damping b and the motor speed ω (docs/model.md §7).

The problem (CasADi Opti, IPOPT), built in labelled blocks:

- **variables**: k [N/m], b [N·s/m], ω [rad/s]; each is free where the case gives a
  ``[bounds]`` entry for it and fixed at the case value otherwise.  k and b are
  optimised in log scale (their bounds span decades);
- **model**: the exact periodic orbit (``models.periodic.steady_state_function``), a
  CasADi function of (k, b, ω) with exact derivatives through the switching equations;
- **constraints**: mean force within ``target (1 ± tolerance)``; non-detachment, either
  force-based (min F_c >= ``force_margin``) or geometric (min δ >= 0, Eq. 5); speed
  window ``onset_margin · ω_onset <= ω <= liftoff_margin · min(ω_lift, ω_tip)``;
  with ``[platform.geometry]``, every support's least load over the cycle >= 0 with the
  orbit's contact force, anywhere between its min and max, at the needle's height
  (``requirements.tipping_rows``); τ <= τ_max; bounds;
- **objective**: the peak-to-peak force ripple over the steady period, or its RMS,
  sqrt((1/T) ∫ (F_c − F̄)² dt) (``requirements.objective = "rms_ripple"``).

The periodic function is exact only for the mode sequence (stick/slip pattern) it was
built for, so the solve is a sequence of trust-region steps (:mod:`problems.trust_region`,
shared with the robust and joint problems): each IPOPT solve is boxed
to a neighbourhood of the current point, the result is re-solved with mode-sequence
detection (``SteadyStateModel.solve``), and the model is rebuilt when the sequence
changed.  Local optima are guarded against by starting from the best point of a
coarse grid scan over (k, b) (5 x 3 by default), the speed of each scan point solved
for the target force by a safeguarded Newton iteration with the model's exact dF̄/dω.
The IPOPT steps use a limited-memory Hessian (no second derivatives through the
rootfinder).  The motion-onset speed (a few hybrid runs of the free platform) is cached
per platform.  The requirement rows (constraints, violation, report) are those of
:mod:`problems.requirements`.

``tests/oracles.py`` (``rms_ripple``) reconstructs the RMS ripple of a solved orbit
independently of the CasADi model (48-point quadrature per slip from the public orbit
data): the check of the model's own 10-point RMS output, which reports and JSON use.

The modules, lowest first: :mod:`.window` (the motion onset and the speed window),
:mod:`.evaluation` (the design variables, a design's periodic solve, requirement rows,
violation and objective), :mod:`.result` (:class:`ComplianceResult`, its status, the
constraint report), :mod:`.scan` (the speed for the target force, the start scan),
:mod:`.infeasible` (the binding requirement of an infeasible problem), :mod:`.problem`
(the IPOPT problem, its trust-region solve, :func:`optimise_compliance`).
"""

from __future__ import annotations

from centripush.problems.compliance.evaluation import (
    FEASIBILITY_TOLERANCE,
    UNITS,
    VARIABLES,
    model_rows,
    orbit_rows,
    solve_safely,
    with_design,
)
from centripush.problems.compliance.problem import optimise_compliance
from centripush.problems.compliance.result import (
    ACTIVE_MARGIN,
    ComplianceResult,
    ComplianceStatus,
    ConstraintReport,
)
from centripush.problems.compliance.scan import (
    MAX_FAILED_SOLVES,
    MAX_NO_ORBIT_POINTS,
    speed_for_force,
)
from centripush.problems.compliance.window import (
    SpeedWindow,
    design_speed_range,
    motion_onset_speed,
    speed_window,
)

__all__ = [
    "ACTIVE_MARGIN",
    "FEASIBILITY_TOLERANCE",
    "MAX_FAILED_SOLVES",
    "MAX_NO_ORBIT_POINTS",
    "UNITS",
    "VARIABLES",
    "ComplianceResult",
    "ComplianceStatus",
    "ConstraintReport",
    "SpeedWindow",
    "design_speed_range",
    "model_rows",
    "motion_onset_speed",
    "optimise_compliance",
    "orbit_rows",
    "solve_safely",
    "speed_for_force",
    "speed_window",
    "with_design",
]
