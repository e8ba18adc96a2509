"""The JSON of every command, key by key: unit and meaning (``docs/json.md``).

One row per key, ``(key, unit, meaning)``, nested keys dotted (``steady.mean_force``).
``docs/json.md`` is generated from these tables; a test compares them with the keys
the commands print, so the reference cannot drift from the code.
"""

from __future__ import annotations

from centripush.models import limits
from centripush.problems.robust import ROBUST_KEYS

__all__ = ["COMMAND_KEYS", "EXIT_STATUS", "Key"]

Key = tuple[str, str, str]

_PERIODIC: tuple[Key, ...] = (
    ("mean_force", "N", "F̄ = (1/T) ∫ F_c dt over one steady period of the exact orbit"),
    ("ripple", "N", "max F_c − min F_c over the steady period (peak to peak)"),
    ("min_force", "N", "min F_c over the period: the force non-detachment margin"),
    ("min_compression", "m", "min δ over the period: the geometric non-detachment margin"),
    ("time_constant", "s", "τ predicted from the v̄(F) characteristic (docs/model.md §4)"),
    ("free_velocity", "m/s", "v_free, mean velocity of the free platform at the case speed"),
    (
        "critical_stiffness",
        "N/m",
        "k_c: the stiffness at which the orbit detaches (requirements.detachment notion)",
    ),
    ("period_multiple", "–", "the orbit's period in actuation periods T (1: harmonic)"),
)

_STEADY: tuple[Key, ...] = (
    ("steady.mean_force", "N", "mean F_c over the last 20 periods"),
    ("steady.ripple", "N", "max F_c − min F_c over the last 20 periods"),
    ("steady.min_force", "N", "min F_c over the last 20 periods"),
    ("steady.min_compression", "m", "min δ over the last 20 periods"),
    ("steady.force_detached", "bool", "F_c reached 0 while δ > 0 in the last 20 periods"),
    ("steady.geometric_detached", "bool", "δ <= 0 somewhere in the last 20 periods"),
)

_SIMULATE: tuple[Key, ...] = (
    ("peak_contact_force", "N", "largest F_c of the run"),
    ("contact_episodes", "–", "separate intervals with F_c > 0 (either detachment ends one)"),
    ("first_contact_time", "s", "time of first contact; null without contact"),
    ("liftoff", "bool", "the normal force reached 0 (the run stops there)"),
    ("platform_displacement", "m", "final minus initial platform (tip) position"),
    ("object_displacement", "m", "final minus initial object position"),
    ("steady", "table", "metrics over the last 20 periods; null without a steady contact"),
    *_STEADY,
    (
        "time_constant",
        "s",
        "τ measured from the run (docs/model.md §4); null where it does not apply",
    ),
)

_OPTIMISE: tuple[Key, ...] = (
    ("status", "–", '"optimal", "infeasible" or "failed" (the compliance problem)'),
    ("message", "–", "why the status is what it is; the binding requirement when infeasible"),
    (
        "design",
        "table",
        "the chosen `stiffness` (N/m), `damping` (N·s/m), `speed` (rad/s) and, with [base], "
        "`base_material`, `base_length`, `base_width`, `base_thickness` (m)",
    ),
    ("predicted", "table", "the `periodic` keys of the design (periodic model); null if none"),
    ("verified", "table", "the `simulate` keys of the design (hybrid simulation); null if none"),
    ("verified_ok", "bool", "every verification check passed"),
    ("binding", "list", "names of the binding requirements"),
    ("reachable", "table", "what the requirements can reach when infeasible"),
    (
        "constraints",
        "list",
        "each constraint at the design: `name`, `value`, `bound` (SI), `sense`, `margin` "
        "(>= 0 when met), `multiplier` (d ripple / d bound), `active`",
    ),
    ("checks", "list", "each verification check: `name`, `ok`, `detail`"),
    ("predicted_rms_ripple", "N", "sqrt((1/T) ∫ (F_c − F̄)² dt) of the predicted orbit"),
    (
        "joint",
        "table",
        "with [base]: the joint problem's `status`, `message`, `design`, `ripple` (N), "
        "`sequential_ripple` (N), `base_mass` (kg), `verified_ok`; else null",
    ),
    *ROBUST_KEYS,
)

_REPORT: tuple[Key, ...] = (
    ("report", "path", "the HTML report"),
    ("markdown", "path", "the Markdown report"),
    ("result", "path", "result.json beside it: the `limits` JSON of the case"),
)

_REPRODUCE: tuple[Key, ...] = (
    ("report", "path", "the HTML reproduction report"),
    ("markdown", "path", "the Markdown reproduction report"),
)

_STUDY: tuple[Key, ...] = (
    ("results", "path", "results.csv"),
    ("report", "path", "the study report (HTML); null with --no-report"),
    ("points", "–", "points in the plan"),
    ("computed", "–", "points computed by this call"),
    ("skipped", "–", "points found finished in the folder (resume)"),
    ("counts", "table", "points per status (docs/study-file.md)"),
    ("wall_time", "s", "wall-clock time of this call"),
)

#: the keys of each command's ``--json`` object, in output order
COMMAND_KEYS: dict[str, tuple[Key, ...]] = {
    "limits": limits.JSON_KEYS,
    "simulate": _SIMULATE,
    "periodic": _PERIODIC,
    "optimise": _OPTIMISE,
    "report": _REPORT,
    "reproduce": _REPRODUCE,
    "study": _STUDY,
}

#: the exit status of every command
EXIT_STATUS: tuple[tuple[int, str], ...] = (
    (0, "success"),
    (1, '"infeasible" or "not verified" (periodic: no admissible orbit; simulate: stopped early)'),
    (2, "bad input: a case or study file that cannot be used, a bad option"),
)
