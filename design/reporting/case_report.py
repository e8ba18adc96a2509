"""The design report of one case: ``centripush report CASE``.

The report puts the answer first (a summary of the chosen design or of the case's
push), then the details, the operating window, force capability and hardware at the
chosen design, the diagnostics and, last, the case file.  It is a list of
:class:`~centripush.design.reporting.kit.Section` built by *providers*, each a function
``(inputs) -> list[Section]``, listed in report order in :data:`PROVIDERS`; a new part
of the report is one more function there.  The providers render the
:class:`~centripush.problems.workflow.report_inputs.ReportInputs` of the case, solved
once by :func:`~centripush.problems.workflow.report_inputs.report_inputs`; they compute
nothing but closed forms.

:func:`write_case_report` renders the sections to ``report.html`` (figures inline as
SVG) and ``report.md`` and writes ``result.json`` (:func:`case_result`: the case, its
``limits`` and the whole outcome, ``docs/json.md``) beside them.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import MISSING
from pathlib import Path
from typing import Any

import matplotlib.figure
import numpy as np

from centripush.design.input.case import SCHEMA, table_defaults
from centripush.design.output import atomic_dir, atomic_write, json_text
from centripush.design.reporting.design_sections import (
    diagnostics_sections,
    optimisation_sections,
    summary_sections,
)
from centripush.design.reporting.figures import model_figure
from centripush.design.reporting.hardware import hardware_summary
from centripush.design.reporting.kit import (
    Figure,
    Section,
    Table,
    display_unit,
    quantity,
    render_report,
)
from centripush.design.reporting.planar_sections import planar_sections
from centripush.models.hybrid import simulation_json
from centripush.models.parameters import Case, require_case
from centripush.models.periodic import periodic_json
from centripush.models.planar import PlanarCase
from centripush.models.platform import blocking_force, max_load_mass, platform_limits
from centripush.problems.workflow.report_inputs import ReportInputs, report_inputs

__all__ = [
    "PROVIDERS",
    "UNITS",
    "case_dict",
    "case_report_sections",
    "case_result",
    "case_rows",
    "case_sections",
    "default_out_dir",
    "fmt",
    "force_capability_sections",
    "hardware_sections",
    "operating_window_sections",
    "report_inputs_of",
    "report_status",
    "write_case_report",
]

Provider = Callable[[ReportInputs], list[Section]]

#: relative excess of the root stress over its limit still shown as passing: the
#: rounding of a base sized onto its stress limit (base sizing, docs/model.md §5)
STRESS_ROUNDING = 1e-6

#: unit of every case key (dotted, as in ``design.input.case.SCHEMA``); "–" for pure numbers
UNITS: dict[str, str] = {
    f"{table}.{key}": spec.unit for table, schema in SCHEMA.items() for key, spec in schema.items()
}


def fmt(value: Any) -> str:
    """A case value as a table cell: numbers with 6 significant digits."""
    if value is None:
        return "–"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        return f"{value:.6g}"
    if isinstance(value, tuple):
        return "[" + ", ".join(fmt(v) for v in value) + "]"
    return str(value)


def _holder(case: Case, table: str) -> Any:
    """The dataclass instance behind the dotted table name (None when absent)."""
    if table == "platform.geometry":
        return case.platform.geometry
    return getattr(case, table)


def case_rows(case: Case) -> list[list[str]]:
    """One row per key of the case-file schema: key, value, unit, default.

    Every key appears, whether the file gave it or its default applies; the value is
    the one the case holds after validation (for ``damping_model = "loss_factor"`` the
    damping is b = η k / ω).
    """
    rows: list[list[str]] = [["`name`", case.name, "–", "file stem"]]
    for table, schema in SCHEMA.items():
        holder = _holder(case, table)
        defaults = table_defaults(table)
        for key, spec in schema.items():
            dotted = f"{table}.{key}"
            default = defaults.get(key, MISSING)
            default_text = "required" if default is MISSING else fmt(default)
            if default is None:
                default_text = spec.unset
            if holder is None:
                value = f"no [{table}] table"
            else:
                raw = getattr(holder, key)
                value = spec.unset if raw is None else fmt(raw)
            rows.append([f"`{dotted}`", value, spec.unit, default_text])
    return rows


def case_sections(inputs: ReportInputs) -> list[Section]:
    """The case table (every key with its unit) and the derived quantities."""
    case = inputs.case
    lim = platform_limits(case)
    derived = Table(
        ["quantity", "symbol", "value", "unit"],
        [
            ["total platform mass M + n m_e", "M_t", f"{case.total_mass:.6g}", "kg"],
            [
                "unbalance of all motors n m_e r",
                "n m_e r",
                f"{case.actuator.unbalance:.6g}",
                "kg·m",
            ],
            ["force amplitude at ω (Eq. 1)", "F0", f"{lim.force_amplitude:.6g}", "N"],
            ["weight of the platform", "M_t g", f"{case.total_mass * 9.81:.6g}", "N"],
            ["actuation period 2π/ω", "T", f"{case.period:.6g}", "s"],
        ],
        "Derived quantities (docs/model.md §1).",
    )
    return [
        Section(
            "Case file",
            [
                f"Case **{case.name}**, every key of the case file. Values in SI units, as "
                "the file gives them; the *default* column says what applies when the file "
                "leaves a key out. The derived quantities are those of the case file's ω.",
                Table(["key", "value", "unit", "default"], case_rows(case), "The case file."),
                derived,
                Figure(
                    "case-model",
                    model_figure(case),
                    "The model of the case as the file gives it "
                    "(design.reporting.figures.model_figure, "
                    "docs/model.md §1–§3): platform, motors, ground friction, manipulator "
                    "spring and damper, object.",
                ),
            ],
        )
    ]


def _speed_word(inputs: ReportInputs) -> str:
    """How the report names the speed it evaluates at: the chosen or the case's."""
    return "chosen speed" if inputs.chosen is not inputs.case else "case speed"


def operating_window_sections(inputs: ReportInputs) -> list[Section]:
    """Slip onset, motion onset, lift-off, tipping and the speed of the chosen design
    (the case's speed without a target; docs/model.md §2)."""
    case, at = inputs.case, inputs.chosen
    word = _speed_word(inputs)
    lim = platform_limits(at)
    w = at.actuator.speed
    req = case.requirements
    onset = inputs.onset
    rows = [
        [
            "slip-onset speed (TRO 2008 eq. 7)",
            "ω_slip",
            f"{lim.slip_onset_speed:.1f}",
            "u can exceed the static friction μ_s N",
        ],
        [
            "motion-onset speed",
            "ω_onset",
            "not computed" if onset is None else f"{onset:.1f}",
            "the free platform's mean velocity becomes non-zero (hybrid dynamics)"
            if onset is not None
            else "needs the dynamics (hybrid simulation)",
        ],
    ]
    if onset is not None and req.mean_force is not None:
        rows.append(
            [
                "onset margin × ω_onset",
                "–",
                f"{req.onset_margin * onset:.1f}",
                f"requirements.onset_margin = {req.onset_margin:g}",
            ]
        )
    rows.append(
        [
            "lift-off speed",
            "ω_lift",
            f"{lim.liftoff_speed:.1f}",
            "N = M_t g + F0 cos θ reaches 0",
        ]
    )
    if lim.tipping_speed is not None:
        rows.append(
            [
                "tipping speed (support moment balance)",
                "ω_tip",
                f"{lim.tipping_speed:.1f}",
                "a support's normal force reaches 0",
            ]
        )
    else:
        rows.append(["tipping speed", "ω_tip", "–", "no [platform.geometry]: lift-off limits"])
    rows += [
        ["upper speed", "ω_max", f"{lim.upper_speed:.1f}", "min(lift-off, tipping)"],
        [
            "lift-off margin × ω_max",
            "–",
            f"{req.liftoff_margin * lim.upper_speed:.1f}",
            f"requirements.liftoff_margin = {req.liftoff_margin:g}",
        ],
        [word, "ω", f"{w:.1f}", f"ω / ω_lift = {w / lim.liftoff_speed:.3f}"],
    ]
    if case.bounds.speed is not None:
        lo, hi = case.bounds.speed
        rows.append(["speed bounds", "–", f"[{lo:.1f}, {hi:.1f}]", "bounds.speed"])
    low = lim.slip_onset_speed if onset is None else max(onset, lim.slip_onset_speed)
    low_name = "slip-onset" if onset is None else "motion-onset"
    if w < lim.slip_onset_speed:
        verdict = (
            f"The {word} {w:.1f} rad/s is **below** the slip-onset speed: the motors "
            "cannot overcome static friction, the platform does not move or push."
        )
    elif onset is not None and w < onset:
        verdict = (
            f"The {word} {w:.1f} rad/s is **below** the motion-onset speed {onset:.1f} "
            "rad/s: the platform slips back and forth without net motion and does not push."
        )
    elif w > lim.upper_speed:
        verdict = (
            f"The {word} {w:.1f} rad/s is **above** the upper speed "
            f"{lim.upper_speed:.1f} rad/s: the platform lifts off or tips."
        )
    else:
        verdict = (
            f"The {word} {w:.1f} rad/s lies **inside** the window "
            f"[{low:.1f}, {lim.upper_speed:.1f}] rad/s ({low_name} to upper speed)."
        )
    return [
        Section(
            "Operating window",
            [
                verdict,
                Table(
                    ["limit", "symbol", "rad/s", "meaning"],
                    rows,
                    "Closed forms, docs/model.md §2; the motion onset from the dynamics.",
                ),
            ],
        )
    ]


def _speed_grid(case: Case) -> np.ndarray:
    lim = platform_limits(case)
    w = case.actuator.speed
    lo = 0.95 * min(lim.slip_onset_speed, w)
    hi = 1.03 * max(lim.upper_speed, w)
    return np.linspace(lo, hi, 400)


def _window_plot(
    case: Case,
    curve: np.ndarray,
    at_case: float,
    ylabel: str,
    title: str,
    word: str,
    onset: float | None = None,
) -> matplotlib.figure.Figure:
    """One curve over the speed grid: solid inside the operating window (from the
    motion onset when it was computed, else the slip onset, to the upper speed), the
    evaluated speed marked."""
    lim = platform_limits(case)
    speeds = _speed_grid(case)
    low = lim.slip_onset_speed if onset is None else max(onset, lim.slip_onset_speed)
    inside = (speeds >= low) & (speeds <= lim.upper_speed)
    fig = matplotlib.figure.Figure(figsize=(6.0, 3.6))
    ax = fig.add_subplot()
    ax.plot(speeds, np.where(inside, curve, np.nan), color="C0", label="operating window")
    ax.plot(speeds, np.where(inside, np.nan, curve), color="C0", ls=":", alpha=0.6)
    ax.axvline(lim.slip_onset_speed, color="0.5", ls="--", lw=0.8, label="slip onset")
    if onset is not None:
        ax.axvline(onset, color="k", ls="-.", lw=0.8, label="motion onset")
    if case.bounds.speed is not None:
        ax.axvspan(*case.bounds.speed, color="C2", alpha=0.08, label="bounds.speed")
    ax.axvline(lim.liftoff_speed, color="C3", ls="--", lw=0.8, label="lift-off")
    if lim.tipping_speed is not None:
        ax.axvline(lim.tipping_speed, color="C1", ls="--", lw=0.8, label="tipping")
    ax.plot([case.actuator.speed], [at_case], "o", color="C2", label=word)
    ax.set_xlabel("actuation speed ω [rad/s]")
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="upper left")
    fig.tight_layout()
    return fig


def force_capability_sections(inputs: ReportInputs) -> list[Section]:
    """Blocking force and max load over the window at the chosen speed (Fig. 4)."""
    word = _speed_word(inputs)
    onset = inputs.onset
    case = inputs.chosen
    lim = platform_limits(case)
    mt, ub, mu_s = case.total_mass, case.actuator.unbalance, case.platform.mu_s
    mu_o = case.object.friction
    speeds = _speed_grid(case)
    fb = np.maximum(blocking_force(mt, ub, speeds, mu_s), 0.0)
    w = case.actuator.speed
    rows = [
        ["blocking force (Fig. 4a)", "F_b", f"{lim.blocking_force * 1e3:.4g}", "mN"],
        ["max load mass (Fig. 4b)", "m_max", f"{lim.max_load_mass * 1e3:.4g}", "g"],
        ["force amplitude (Eq. 1)", "F0", f"{lim.force_amplitude * 1e3:.4g}", "mN"],
    ]
    blocks: list[Any] = [
        "The blocking force is the largest force the platform, held by a rigid stop, "
        "presses on it quasi-statically: F_b = F0 sqrt(1+μ_s²) − μ_s M_t g. The max load "
        "mass is the object mass at which platform and object sliding together is "
        "impending: m_max = F_b / (μ_o g). Both are clipped at zero below slip onset; "
        "dotted parts of the curves lie outside the operating window (motion onset to "
        "upper speed). F_b is a quasi-static peak, not what a compliant manipulator "
        "delivers: over a steady cycle the motors' force averages to zero, so the mean "
        "push equals the mean friction of the ground on the platform, which the stick–slip "
        "rectification (docs/model.md §4) keeps below μ_s M_t g and, on the bundled cases, "
        "well below F_b. A mean-force target below F_b can therefore still be out of reach; "
        "the optimiser's message gives the largest mean force of the speed window.",
        Table(
            ["quantity", "symbol", "value at ω", "unit"], rows, f"At the {word} ω = {w:.1f} rad/s."
        ),
        Figure(
            "blocking-force",
            _window_plot(
                case,
                fb * 1e3,
                lim.blocking_force * 1e3,
                "blocking force F_b [mN]",
                "Blocking force",
                word,
                onset,
            ),
            f"Blocking force over the speed window; the {word} {w:.1f} rad/s is marked.",
        ),
    ]
    if mu_o > 0:
        load = np.maximum(max_load_mass(mt, ub, speeds, mu_s, mu_o), 0.0)
        blocks.append(
            Figure(
                "max-load-mass",
                _window_plot(
                    case,
                    load * 1e3,
                    lim.max_load_mass * 1e3,
                    "max load mass [g]",
                    "Max load mass",
                    word,
                    onset,
                ),
                f"Max load mass (μ_o = {mu_o:g}) over the speed window; the {word} is marked.",
            )
        )
    else:
        blocks.append("object.friction = 0: any object mass can be pushed (m_max is unbounded).")
    return [Section("Force capability", blocks)]


def _verdict(ok: bool) -> str:
    return "ok" if ok else "**fails**"


def hardware_sections(inputs: ReportInputs) -> list[Section]:
    """Manipulator hardware numbers of the case's ``[base]`` (docs/model.md §5).

    The base and needle (the sized base of the chosen design when the case leaves its
    dimensions to the optimisation) are evaluated by
    :func:`design.reporting.hardware.hardware_summary` at the chosen (else the case's) speed and
    at a peak force equal to the blocking force there (the largest force the platform
    can press quasi-statically; F0 when it cannot press at all).
    """
    title = "Manipulator hardware"
    word = _speed_word(inputs)
    chosen = word == "chosen speed"
    case = inputs.chosen
    base = case.base
    if base is None:
        return [Section(title, ["The case has no `[base]` table: no hardware numbers."])]
    missing = [n for n in ("length", "width", "thickness") if getattr(base, n) is None]
    if missing:
        return [
            Section(
                title,
                [
                    "The base dimensions "
                    + ", ".join(f"`base.{n}`" for n in missing)
                    + " are left to the base-sizing problem (optimisation): no hardware "
                    "numbers for a base that is not chosen yet."
                ],
            )
        ]
    lim = platform_limits(case)
    w = case.actuator.speed
    outcome = inputs.outcome
    predicted = outcome.compliance.predicted if chosen and outcome is not None else None
    if predicted is not None and predicted.max_force is not None:
        peak = float(predicted.max_force)
        peak_text = "the predicted max contact force of the chosen design (as in the base sizing)"
    elif lim.blocking_force > 0.0:
        peak = lim.blocking_force
        peak_text = f"the blocking force at the {word}"
    else:
        peak = lim.force_amplitude
        peak_text = "F0 (the platform cannot press at this speed; F0 bounds the drive)"
    try:
        hw = hardware_summary(base, peak, w)
    except ValueError as exc:
        return [Section(title, [f"No hardware numbers: {exc}."])]
    k = case.manipulator.stiffness
    # a sized base sits on its stress limit (an active constraint of the base sizing):
    # within the sizing's rounding it passes
    stress_ok = hw.stress_ok or hw.stress_ratio <= 1.0 + STRESS_ROUNDING
    rows = [
        [
            "base stiffness E w t³/(4 L³) (TRO 2008 eq. 35)",
            f"{hw.base_stiffness:.4g}",
            "N/m",
            "–",
            "",
        ],
        ["needle axial stiffness E_n A_n / L_n", f"{hw.needle_stiffness:.4g}", "N/m", "–", ""],
        [
            "assembly stiffness (in series)",
            f"{hw.assembly_stiffness:.4g}",
            "N/m",
            f"{'chosen' if chosen else 'case'} k = {k:.4g} N/m",
            f"{hw.assembly_stiffness / k:.3g} × {'chosen' if chosen else 'case'} k",
        ],
        [
            "root bending stress 6 F L/(w t²)",
            f"{hw.root_stress / 1e6:.4g}",
            "MPa",
            f"<= fatigue limit / {base.safety_factor:g} = {hw.stress_limit / 1e6:.4g} MPa",
            f"{_verdict(stress_ok)} ({hw.stress_ratio:.3g})",
        ],
        [
            "first bending frequency (needle as tip mass)",
            f"{hw.natural_frequency:.4g}",
            "rad/s",
            f">= {hw.frequency_factor:g} ω = {hw.frequency_factor * w:.4g} rad/s",
            f"{_verdict(hw.frequency_ok)} ({hw.frequency_ratio:.3g} ω)",
        ],
        [
            "needle Euler buckling load (K = 2)",
            quantity(hw.buckling_load, "N", unit=False),
            display_unit("N"),
            f">= {hw.buckling_factor:g} × peak = {quantity(hw.buckling_factor * peak, 'N')}",
            f"{_verdict(hw.buckling_ok)} ({hw.buckling_ratio:.3g} × peak)",
        ],
        [
            "base mass ρ L w t",
            quantity(hw.base_mass, "kg", unit=False),
            display_unit("kg"),
            "–",
            "",
        ],
        ["needle mass", quantity(hw.needle_mass, "kg", unit=False), display_unit("kg"), "–", ""],
    ]
    text = (
        f"Base: {hw.material}, L = {hw.length * 1e3:.4g} mm, w = {hw.width * 1e3:.4g} mm, "
        f"t = {hw.thickness * 1e6:.4g} µm; needle: {hw.needle_material}, "
        f"d = {hw.needle_diameter * 1e6:.4g} µm, L_n = {hw.needle_length * 1e3:.4g} mm. "
        + ("Base dimensions of the base sizing for the chosen k. " if chosen else "")
        + f"Evaluated at ω = {w:.1f} rad/s and a peak force of {peak * 1e3:.4g} mN, "
        f"{peak_text}"
        + (
            ""
            if chosen
            else " (an upper bound of the quasi-static force, so the checks err on the safe side)"
        )
        + ". "
        + (
            "All three checks pass."
            if stress_ok and hw.frequency_ok and hw.buckling_ok
            else "**At least one check fails.**"
        )
    )
    return [
        Section(
            title,
            [
                text,
                Table(
                    ["quantity", "value", "unit", "requirement", "verdict"],
                    rows,
                    "Hardware of the case's [base] (docs/model.md §5).",
                ),
            ],
        )
    ]


#: the report's providers, in report order; add one function for a new part
PROVIDERS: tuple[Provider, ...] = (
    summary_sections,
    planar_sections,
    optimisation_sections,
    operating_window_sections,
    force_capability_sections,
    hardware_sections,
    diagnostics_sections,
    case_sections,
)


def report_inputs_of(
    case: Case | PlanarCase | ReportInputs, on_stage: Callable[[str], None] | None = None
) -> ReportInputs:
    """``case``'s :class:`~centripush.problems.workflow.report_inputs.ReportInputs`: solved
    here for a case (a planar case: on its 1-D reduction, with the planar push), as given
    when already solved; ``on_stage`` is told each solve's name."""
    if isinstance(case, ReportInputs):
        return case
    return report_inputs(case, on_stage)


def case_report_sections(
    case: Case | PlanarCase | ReportInputs, on_stage: Callable[[str], None] | None = None
) -> list[Section]:
    """All sections of the design report of ``case`` (its solved inputs,
    :func:`report_inputs_of`), provider by provider; ``on_stage(name)`` is told each
    solve's and each provider's name before it runs (a progress line)."""
    inputs = report_inputs_of(case, on_stage)
    sections: list[Section] = []
    for provider in PROVIDERS:
        if on_stage is not None:
            on_stage(provider.__name__.removesuffix("_sections").replace("_", " "))
        sections.extend(provider(inputs))
    return sections


def case_dict(case: Case) -> dict[str, Any]:
    """The case as JSON types: ``name`` and one table per schema table, every key (SI
    units, ``docs/case-file.md``); an absent optional table is null."""
    out: dict[str, Any] = {"name": case.name}
    for table, schema in SCHEMA.items():
        holder = _holder(case, table)
        values = (
            None
            if holder is None
            else {
                key: list(v) if isinstance(v := getattr(holder, key), tuple) else v
                for key in schema
            }
        )
        parent, _, child = table.partition(".")
        if child:
            if out.get(parent) is not None:
                out[parent][child] = values
        else:
            out[table] = values
    return out


def report_status(case: Case | PlanarCase | ReportInputs) -> tuple[str, str, bool]:
    """The status word, message and verdict of the report of ``case`` (its solved
    inputs, :func:`report_inputs_of`; ``result.json``'s ``status`` and ``message``; the
    verdict is what ``report`` exits 0 for).

    With a target: the ``optimise`` word
    (:class:`~centripush.problems.workflow.outcome.DesignStatus`) and message of the outcome,
    and its ``verified_ok`` as verdict, as ``optimise`` exits.
    Without one (the push of the case as given): the periodic model's word when its orbit
    is not ``ok``, else the ``simulate`` word of the static-object run, else ``ok``.
    """
    inputs = report_inputs_of(case)
    outcome = inputs.outcome
    if outcome is not None:
        return outcome.status.value, outcome.message, outcome.verified_ok
    push = inputs.push
    assert push is not None
    if not push.predicted.ok:
        p = push.predicted
        return p.status.value, f"periodic model: {p.message}", False
    sim = push.simulated
    if not sim.ok:
        return sim.status.value, f"hybrid simulation: {sim.to_dict()['message']}", False
    return "ok", "the push of the case as given (nothing optimised)", True


def case_result(case: Case | PlanarCase | ReportInputs) -> dict[str, Any]:
    """The machine-readable result beside the report of ``case`` (its solved inputs,
    :func:`report_inputs_of`; ``docs/json.md``, ``report``).

    ``status`` and ``message`` (:func:`report_status`), ``case`` (:func:`case_dict`),
    ``limits`` (the ``limits`` JSON at the case's ω), ``chosen_limits`` (at the chosen
    design's ω, else null), ``outcome`` (with a target:
    the ``optimise`` JSON, ``DesignOutcome.to_dict()``: status, design, base, predicted,
    verified, constraints with margins and multipliers, checks; else null) and ``push``
    (without a target: ``predicted``, the ``periodic`` JSON, ``simulated``, the
    ``simulate`` JSON of the static-object run, and ``motion_onset_speed`` [rad/s];
    else null).
    """
    inputs = report_inputs_of(case)
    case = inputs.case
    status, message, _ = report_status(inputs)
    result: dict[str, Any] = {
        "status": status,
        "message": message,
        "case": case_dict(case),
        "limits": inputs.limits.to_dict(),
        "chosen_limits": None if inputs.chosen_limits is None else inputs.chosen_limits.to_dict(),
        "outcome": None,
        "push": None,
    }
    if inputs.outcome is not None:
        result["outcome"] = inputs.outcome.to_dict()
    else:
        push = inputs.push
        assert push is not None
        result["push"] = {
            "predicted": periodic_json(push.predicted),
            "simulated": simulation_json(push.simulated),
            "motion_onset_speed": push.onset,
        }
    return result


def write_case_report(
    case: Case | PlanarCase | ReportInputs,
    out_dir: str | Path,
    on_stage: Callable[[str], None] | None = None,
) -> tuple[Path, Path]:
    """Write ``report.html``, ``report.md``, ``figures/`` and ``result.json`` to ``out_dir``.

    Returns the paths of the HTML and the Markdown report; ``on_stage`` as in
    :func:`case_report_sections`.  ``case`` is solved once (:func:`report_inputs_of`;
    given as its :class:`~centripush.problems.workflow.report_inputs.ReportInputs`, not
    again); a planar case is reported through its 1-D reduction, with the planar push.
    """
    if not isinstance(case, ReportInputs | PlanarCase):
        require_case(case)
    out = Path(out_dir)
    with atomic_dir(out, marker="result.json") as tmp:  # complete, or nothing changed
        inputs = report_inputs_of(case, on_stage)
        sections = case_report_sections(inputs, on_stage)
        if on_stage is not None:
            on_stage("rendering")
        title = f"centripush design report: {inputs.case.name}"
        html_path, md_path = render_report(title, sections, tmp)
        atomic_write(tmp / "result.json", json_text(case_result(inputs)))
    return out / html_path.name, out / md_path.name


def default_out_dir(case: Case | PlanarCase) -> Path:
    """``reports/<case name>/``, relative to the working directory."""
    safe = "".join(c if c.isalnum() or c in "-_." else "_" for c in case.name) or "case"
    return Path("reports") / safe
