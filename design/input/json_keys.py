"""The JSON of every command, key by key: unit and meaning (``docs/json.md``).

One row per key, ``(key, unit, meaning)``, nested keys dotted (``steady.mean_force``).
``docs/json.md`` is generated from these tables; a test compares them with the keys
the commands print, so the reference cannot drift from the code.  Every object starts
with ``status`` (a word of :data:`STATUS_WORDS`, "ok" when every value is valid; the
words of ``optimise`` are :class:`~centripush.problems.workflow.outcome.DesignStatus`, beside
``verified_ok``) and ``message`` (why a value is null
or the status is not ok).
"""

from __future__ import annotations

from centripush.design.study.status import StudyStatus
from centripush.models import limits
from centripush.models.hybrid import SimulateStatus
from centripush.models.periodic import PeriodicStatus
from centripush.models.planar import PlanarLimitsStatus, PlanarStatus
from centripush.models.status import ResultStatus
from centripush.problems.experiment_plan import PlanStatus
from centripush.problems.force_trace import MAX_FIT_PERIODS, MAX_FIT_SAMPLES
from centripush.problems.identification import IdentificationStatus
from centripush.problems.planar_verification import PlanarVerificationStatus
from centripush.problems.robust import ROBUST_KEYS
from centripush.problems.workflow.outcome import DesignStatus

__all__ = ["COMMAND_KEYS", "EXIT_STATUS", "PLANAR_COMMAND_KEYS", "STATUS_WORDS", "Key"]

Key = tuple[str, str, str]


def _status(words: type[ResultStatus]) -> tuple[Key, Key]:
    return (
        ("status", "–", ", ".join(f"`{w}`" for w, _, _ in words.vocabulary())
         + " (status words below)"),
        ("message", "–", "what the status means; the reason of every null value"),
    )  # fmt: skip


_WRITTEN: tuple[Key, Key] = (
    ("status", "–", "`ok`: the files were written (a failure is an error, exit 2)"),
    ("message", "–", "where they were written"),
)

_PERIODIC: tuple[Key, ...] = (
    *_status(PeriodicStatus),
    ("mean_force", "N", "F̄ = (1/T) ∫ F_c dt over one steady period of the exact orbit"),
    ("ripple", "N", "max F_c − min F_c over the steady period (peak to peak)"),
    ("min_force", "N", "min F_c over the period: the force non-detachment margin"),
    ("min_compression", "m", "min δ over the period: the geometric non-detachment margin"),
    (
        "time_constant",
        "s",
        "τ predicted from the v̄(F) characteristic (docs/model.md §4); null when the push "
        "settles within one period (`time_constant_below`)",
    ),
    (
        "time_constant_below",
        "s",
        "T = 2π/ω when the push settles within one period (τ < T, no τ; the τ requirement "
        "is met); else null",
    ),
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
    *_status(SimulateStatus),
    (
        "steady_reached",
        "bool",
        "the last 20 periods are steady: the adaptive duration's test, or for a given "
        "duration `drift` below 2e-5 (tip attached) or 1e-4 (detaching tips)",
    ),
    (
        "drift",
        "– (relative)",
        "|F̄ − F̄_prev| / F̄: change of the 20-period mean force against the 20 periods "
        "before; null without a steady window",
    ),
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
        "τ measured from the run (docs/model.md §4); null where it does not apply, "
        "when the run did not reach steady state (`steady_reached` false) and when the "
        "push settles within one period (`time_constant_below`)",
    ),
    (
        "time_constant_below",
        "s",
        "T = 2π/ω when the push settles within one period (τ < T, no τ; the τ requirement "
        "is met) in a steady run; else null",
    ),
)

_PLANAR_WINDOW = "the steady window (whole common periods of the motors, docs/model.md §12)"

_PLANAR: tuple[Key, ...] = (
    ("planar", "table", "the planar platform's outputs (docs/model.md §12)"),
    ("planar.velocity", "table", "time average of the body-frame velocity of the CM"),
    ("planar.velocity.forward", "m/s", f"along body x over {_PLANAR_WINDOW}"),
    ("planar.velocity.lateral", "m/s", "along body y (left) over the steady window"),
    ("planar.yaw_rate", "rad/s", "heading change over the steady window / its length"),
    ("planar.turning_radius", "m", "|v̄| / |yaw rate|; null when straight"),
)

_PLANAR_SIMULATE: tuple[Key, ...] = (
    *_status(PlanarStatus),
    ("peak_contact_force", "N", "largest needle force of the run (0 without an object)"),
    ("contact_episodes", "–", "separate intervals with a needle force > 0"),
    ("first_contact_time", "s", "time of first contact; null without contact"),
    ("liftoff", "bool", "the three support loads reached zero together (the run stops there)"),
    ("platform_displacement", "m", "distance of the CM from its start at the end of the run"),
    ("object_displacement", "m", "0: the planar object's face is static"),
    ("steady", "table", "needle-force metrics over the steady window; null without a push"),
    ("steady.mean_force", "N", "mean needle force over the steady window"),
    ("steady.ripple", "N", "max − min needle force over the steady window"),
    ("steady.min_force", "N", "min needle force over the steady window"),
    ("steady.min_compression", "m", "min penetration δ of the tip into the face"),
    ("steady.force_detached", "bool", "the needle force reached 0 in the steady window"),
    ("steady.geometric_detached", "bool", "δ <= 0 somewhere in the steady window"),
    (
        "time_constant",
        "s",
        "§4's τ of the push (equal motor speeds only); null otherwise, when the run did not "
        "reach steady state and when the push settles within one period",
    ),
    (
        "time_constant_below",
        "s",
        "T = 2π/ω when the push settles within one period (τ < T, no τ) in a steady run; else null",
    ),
    (
        "steady_reached",
        "bool",
        "the last window is steady: the adaptive duration's test, or for a given duration "
        "`drift` below 1e-4; false makes the status `not_steady`",
    ),
    (
        "drift",
        "– (relative)",
        "change of the window mean (force of a push, else speed and yaw rate) against the "
        "window before (at rest before t = 0); null without a window",
    ),
    *_PLANAR,
    (
        "planar.support_loads",
        "table",
        "min over the run of each support load (the steps' "
        "mean loads, with the d'Alembert force of the CM's acceleration at com_height)",
    ),
    ("planar.support_loads.a", "N", "N_a, support `a` of `[platform.supports]`"),
    ("planar.support_loads.b", "N", "N_b"),
    ("planar.support_loads.c", "N", "N_c"),
    ("planar.tipping", "bool", "a support load became negative, or all three reached zero"),
    ("planar.tipping_time", "s", "when the run stopped for tipping; null otherwise"),
    ("planar.tipping_support", "–", "`a`, `b` or `c`: the support that unloaded; null otherwise"),
    ("planar.yaw_drift", "rad/s", "heading change per second of steady push; null without a push"),
    ("planar.tip_slide", "m/s", "mean tip velocity along the face; null without a push"),
)

_PLANAR_LIMITS: tuple[Key, ...] = (
    *_status(PlanarLimitsStatus),
    (
        "tipping_speed",
        "rad/s",
        "the fastest motor's |ω| at which a support load of the held platform (a = 0, the "
        "closed form) first reaches 0, all speeds scaled together, no needle force",
    ),
    ("tipping_support", "–", "`a`, `b` or `c`: the support that unloads first"),
    (
        "tipping_speed_pushing",
        "rad/s",
        "the same with the needle pressing with the blocking force F_b(ω) (docs/model.md §2); "
        "equal |speeds| and an object only, else null",
    ),
    ("tipping_support_pushing", "–", "the support that unloads first while pushing"),
    ("tipping_margin", "– (relative)", "tipping_speed / the fastest motor's |ω| − 1"),
    (
        "tipping_speed_sliding",
        "rad/s",
        "the same for the free, sliding platform from the dynamics (its loads with the "
        "d'Alembert force at com_height): the least |ω| at which a 0.2 s run from rest tips, "
        "to 0.1 %; null when it does not tip below 1.5 tipping_speed",
    ),
    ("tipping_support_sliding", "–", "the support that unloads first while sliding"),
    ("free_velocity", "m/s", "planar.velocity.forward of the free run; null if it stopped"),
    *_PLANAR,
)

#: the JSON of the commands on planar cases (docs/model.md §12), as COMMAND_KEYS
PLANAR_COMMAND_KEYS: dict[str, tuple[Key, ...]] = {
    "simulate": _PLANAR_SIMULATE,
    "limits": _PLANAR_LIMITS,
}

_OPTIMISE: tuple[Key, ...] = (
    _status(DesignStatus)[0],
    (
        "message",
        "–",
        "why the status is what it is; the binding requirement when infeasible; the failed "
        "checks when the design is not verified",
    ),
    (
        "design",
        "table",
        "the chosen `stiffness` (N/m), `damping` (N·s/m), `speed` (rad/s) and, with [base], "
        "`base_material`, `base_length`, `base_width`, `base_thickness` (m)",
    ),
    ("predicted", "table", "the `periodic` keys of the design (periodic model); null if none"),
    ("verified", "table", "the `simulate` keys of the design (hybrid simulation); null if none"),
    (
        "verified_ok",
        "bool",
        "the hybrid simulation verified the optimal design (every check passed; a robust "
        "design: at every scenario); false when not simulated",
    ),
    ("binding", "list", "names of the binding requirements"),
    ("reachable", "table", "what the requirements can reach when infeasible"),
    (
        "constraints",
        "list",
        "each constraint at the design: `name`, `value`, `bound` (SI), `sense`, `margin` "
        "(>= 0 when met), `multiplier` (d ripple / d bound), `active`, `note` (why the value "
        "is not the quantity itself: a τ below one period shows T)",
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

_PLANAR_VERIFICATION: tuple[Key, ...] = (
    (
        "planar_verification",
        "table",
        "the design pushed on the planar model (docs/model.md §12: the needle where it is, "
        "from first contact until steady); null when it was not simulated (no design). "
        "`verified_ok` is false unless its status is `ok`",
    ),
    (
        "planar_verification.status",
        "–",
        ", ".join(f"`{w}`" for w, _, _ in PlanarVerificationStatus.vocabulary())
        + " (status words below)",
    ),
    ("planar_verification.mean_force", "N", "mean needle force over the steady window"),
    ("planar_verification.ripple", "N", "max − min needle force over the steady window"),
    (
        "planar_verification.time_constant",
        "s",
        "§4's τ of the planar push; null when it settles within one period or is not steady",
    ),
    (
        "planar_verification.yaw_drift",
        "rad/s",
        "heading change per second of steady push (+: to the left, the sign of the needle "
        "force's moment about the CM)",
    ),
    ("planar_verification.tip_slide", "m/s", "mean tip velocity along the face (+: left)"),
    (
        "planar_verification.support_loads",
        "table",
        "the least of each support load over the push (`a`, `b`, `c`, N; with the "
        "d'Alembert force at com_height)",
    ),
    ("planar_verification.support_loads.a", "N", "least N_a"),
    ("planar_verification.support_loads.b", "N", "least N_b"),
    ("planar_verification.support_loads.c", "N", "least N_c"),
    ("planar_verification.tipping", "bool", "a support load reached zero: the push stopped"),
    (
        "planar_verification.message",
        "–",
        "what the status means: the least load and the tip's travel along the face against "
        "half of `object.face_width`",
    ),
)

#: ``optimise`` on a planar case: the 1-D keys (of its 1-D reduction) and the planar push
PLANAR_COMMAND_KEYS["optimise"] = (*_OPTIMISE, *_PLANAR_VERIFICATION)

_REPORT: tuple[Key, ...] = (
    (
        "status",
        "–",
        "the status of `result.json`: with a target, the `optimise` word (exit 1 unless "
        "the design is optimal and verified, as `optimise`); for the push of a case "
        "without one, `ok` or the first word of `periodic` and `simulate` that is not ok "
        "(then exit 1). The report is written either way",
    ),
    ("message", "–", "why the status is what it is, and where the report was written"),
    ("report", "path", "the HTML report"),
    ("markdown", "path", "the Markdown report"),
    (
        "result",
        "path",
        "result.json beside it: `status` and `message` (as printed here), `case`, `limits`, "
        "`chosen_limits`, `outcome` (the `optimise` JSON) or `push` (`predicted`, "
        "`simulated`, `motion_onset_speed`) of the case",
    ),
)

_REPRODUCE: tuple[Key, ...] = (
    *_WRITTEN,
    ("report", "path", "the HTML reproduction report"),
    ("markdown", "path", "the Markdown reproduction report"),
)

_STUDY: tuple[Key, ...] = (
    *_status(StudyStatus),
    ("results", "path", "results.csv"),
    ("report", "path", "the study report (HTML); null with --no-report"),
    ("points", "–", "points in the plan"),
    ("computed", "–", "points computed by this call"),
    ("skipped", "–", "points found finished in the folder (resume)"),
    ("counts", "table", "points per status (docs/study-file.md)"),
    ("wall_time", "s", "wall-clock time of this call"),
)

_IDENTIFY: tuple[Key, ...] = (
    _status(IdentificationStatus)[0],
    (
        "estimates",
        "table",
        "the fitted case keys: value in the key's unit, null if not identifiable",
    ),
    ("std_errors", "table", "standard error of each estimate (Fisher information), same units"),
    (
        "intervals",
        "table",
        "the 95 % interval [low, high] of each estimate, same units; null if not "
        "identifiable; found by `interval_method`",
    ),
    (
        "interval_method",
        "table",
        "how each interval was found: `fisher` (estimate ± 1.96 std errors) or `profile` "
        "(profile likelihood, likelihood ratio χ²₁ 3.84: where a key's |correlation| with "
        "another exceeds 0.95 or it lies within 2 std errors of its search bound); null if "
        "not identifiable",
    ),
    (
        "correlation",
        "–",
        "correlation matrix of the fit: rows and columns are the keys of `estimates` in "
        "their order, then the first-contact time and the sensor offset (every estimated "
        "quantity but the noise; several traces: `traces[i].contact_time`, "
        "`traces[i].sensor_offset` for each trace in order); null entries in the row and "
        "column of a key that is not identifiable",
    ),
    ("parameters", "–", "the names of the rows of `correlation`, in order"),
    (
        "contact_time",
        "s",
        "first-contact time t_c in the trace's time base (null with several traces: see `traces`)",
    ),
    (
        "sensor_offset",
        "N",
        "constant offset of the force sensor (null with several traces: see `traces`)",
    ),
    (
        "noise_std",
        "N",
        "standard deviation of the white measurement noise, sqrt(RSS/(N − P)); the gate "
        "compares it with the trace's own noise (docs/identification.md); null with "
        "several traces (each has its own: `traces`)",
    ),
    ("residual_rms", "N", "RMS of trace minus fitted model (null with several traces)"),
    (
        "samples",
        "–",
        f"number of trace samples fitted, over every trace (at most {MAX_FIT_SAMPLES:,} in "
        f"all, every m-th, up to {MAX_FIT_PERIODS:,} periods after the contact window)",
    ),
    _status(IdentificationStatus)[1],
    (
        "traces",
        "list",
        "one entry per trace, in the order given: `file`, `speed` (rad/s, `--speeds`), "
        "`samples`, `contact_time` (s), `sensor_offset` (N), `noise_std` (N, sqrt(RSS_i/(n_i "
        "− 2 − K n_i/N)), K fitted keys), `residual_rms` (N), `status` (the verdict on that "
        "trace: the gate against its own noise, its contact time and offset; the top-level "
        "status is the worst); with one trace the same values as the top-level keys",
    ),
)

_PLAN: tuple[Key, ...] = (
    _status(PlanStatus)[0],
    ("speeds", "rad/s", "the motor speed of each planned trace (recommended without --speeds)"),
    (
        "duration",
        "s",
        "each trace's length after first contact (with --target: the shortest meeting "
        "every target)",
    ),
    (
        "predicted_std_errors",
        "table",
        "the standard error identify would report for each fitted key (Fisher information "
        "of the planned traces, contact times and offsets marginalised), the key's unit; "
        "null if not identifiable",
    ),
    (
        "correlation",
        "–",
        "predicted correlation matrix of the fitted keys, rows and columns in the order of "
        "`parameters`; null in the row and column of a key that is not identifiable",
    ),
    ("parameters", "–", "the names of the rows of `correlation` (the fitted keys in order)"),
    ("sample_rate", "Hz", "sampling rate of the planned traces"),
    ("noise", "N", "white-noise standard deviation of the planned traces"),
    ("baseline", "s", "each planned trace's record before first contact (fixes the offset)"),
    _status(PlanStatus)[1],
)

_NEW: tuple[Key, ...] = (
    ("status", "–", "`ok`: the template was written (an existing file is an error, exit 2)"),
    ("message", "–", "what was written"),
    ("path", "path", "the file written"),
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
    "identify": _IDENTIFY,
    "plan": _PLAN,
    "new": _NEW,
}

#: the status vocabulary of each command's JSON (word, ok, message)
STATUS_WORDS: dict[str, type[ResultStatus]] = {
    "limits": limits.LimitsStatus,
    "simulate": SimulateStatus,
    "periodic": PeriodicStatus,
    "optimise": DesignStatus,
    "study": StudyStatus,
    "identify": IdentificationStatus,
    "plan": PlanStatus,
}

#: the exit status of every command
EXIT_STATUS: tuple[tuple[int, str], ...] = (
    (0, "success"),
    (
        1,
        '"infeasible", "no_base" or not verified (optimise and report: `verified_ok` false), '
        "a push without a valid orbit or run (report of a case without a target), no "
        "admissible orbit (periodic: any status "
        "but `ok`), a run stopped early (simulate: `liftoff`, `zeno`, `stalled`), any status but "
        "`ok` (identify, plan); `limits`, "
        "`simulate` with `not_steady` and `study` with `failures` exit 0, their status says "
        "which values do not apply",
    ),
    (
        2,
        "bad input: a case or study file that cannot be used (one line naming the file and "
        "the key, e.g. `requirements.mean_force: required by optimise`; a case file given "
        "as a study and the reverse), a bad option (the subcommand's usage), a trace that "
        "cannot be read or cannot be a push of the case (identify: e.g. `t_s: the trace "
        "spans 2,999 s sampled at 1 Hz, ...: is the time column in ms?`), an output "
        "folder that cannot be used: `DIR: --out: REASON` (not writable, an empty path, "
        "in use by another run — one run at a time writes into a folder, the holder's pid "
        "is named — or holding a symbolic link where an output goes: no link inside it is "
        "followed)",
    ),
    (
        3,
        "internal error: centripush failed whatever the input (one line `centripush: "
        "internal error of centripush ...` with the exception's type and message; "
        "`centripush --debug ...` shows the traceback)",
    ),
)
