"""Design-report sections of the answer: the optimised design or the case's push.

For a case with ``requirements.mean_force``, :func:`outcome_for` runs the main job
(``problems.workflow.main_job``) once and :func:`summary_sections` puts the answer first: status,
k, b, ω, the base as a build table, predicted against verified mean force, ripple and
τ, and each requirement passed or failed.  :func:`optimisation_sections` then gives the
details: predicted against verified with force traces, constraints with margins and
multipliers, the joint design, the Pareto front of ripple against τ_max (with the
calibration of the chosen design, each point's base sized) and the solver diagnostics.

For a fully specified case (no target), :func:`push_for` computes the push of the case
as given (periodic prediction and a hybrid run against a static object from first
contact) and :func:`summary_sections` shows it with its margins.

Every quantity is shown in the one display unit of its kind
(:func:`design.reporting.kit.quantity`: mN, µm, ms, rad/s, mm/s); docs/model.md §4, §7, §8.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, replace
from functools import lru_cache
from typing import Any

import matplotlib.figure
import matplotlib.ticker
import numpy as np

from centripush.design.reporting.figures import robot_figure
from centripush.design.reporting.kit import (
    Figure,
    Section,
    Table,
    display_unit,
    label,
    quantity,
    tau_quantity,
)
from centripush.design.reporting.robust_sections import (
    fragility_text,
    robust_constraint_blocks,
    robust_pareto_blocks,
    robust_sections,
    robust_summary_text,
)
from centripush.models.hybrid import SimulationResult, simulate
from centripush.models.hybrid.result import force_trace_figure
from centripush.models.parameters import Case
from centripush.models.periodic import PeriodicResult, periodic_orbit
from centripush.models.planar import SUPPORT_NAMES, PlanarCase
from centripush.models.planar.reduction import one_d_case
from centripush.models.platform import platform_limits
from centripush.problems.compliance import ComplianceResult, with_design
from centripush.problems.requirements import tipping_rows
from centripush.problems.verification import steady_support_loads
from centripush.problems.workflow.main_job import (
    DesignOutcome,
    DesignStatus,
    design_case,
    design_planar,
)

__all__ = [
    "CONSTRAINT_UNITS",
    "Push",
    "calibrated_case",
    "chosen_case",
    "diagnostics_rows",
    "onset_speed",
    "optimisation_sections",
    "outcome_for",
    "planar_design_case",
    "planar_sections",
    "platform_onset",
    "push_for",
    "summary_sections",
]

#: SI unit of each constraint of the compliance problem, by name prefix
CONSTRAINT_UNITS: tuple[tuple[str, str], ...] = (
    ("mean_force", "N"),
    ("force_detachment", "N"),
    ("geometric_detachment", "m"),
    ("time_constant", "s"),
    ("ripple", "N"),
    ("min_force", "N"),
    ("stiffness", "N/m"),
    ("damping", "N·s/m"),
    ("speed", "rad/s"),
    ("support", "N"),
)


def _support_rows(
    case: Case, speed: float, force: Any, sim: SimulationResult | None
) -> list[tuple[str, float, float | None]]:
    """Per support: its least load over the cycle [N] by the closed form with the force
    range of ``force`` (an orbit or a steady window: min_force, ripple) and along the
    simulated trace of ``sim``'s steady window (None without one); none without geometry."""
    if case.platform.geometry is None or force is None:
        return []
    chosen = replace(case, actuator=replace(case.actuator, speed=speed))
    rows = tipping_rows(chosen, speed=speed, min_force=float(force.min_force),
                        max_force=float(force.min_force + force.ripple))  # fmt: skip
    traced: tuple[float | None, ...] = (None, None)
    if sim is not None and sim.steady is not None and len(sim.t) > 1:
        traced = steady_support_loads(chosen, sim)
    return [
        (side, float(r.value), t)
        for side, r, t in zip(("front", "rear"), rows, traced, strict=True)
    ]


def _constraint_unit(name: str) -> str:
    return next((u for prefix, u in CONSTRAINT_UNITS if name.startswith(prefix)), "–")


#: the planar case behind each 1-D reduction the report designs (:func:`planar_design_case`)
_PLANAR: dict[Case, PlanarCase] = {}


def planar_design_case(case: PlanarCase) -> Case:
    """The 1-D reduction of a planar ``case`` (:func:`~centripush.models.planar.reduction.
    one_d_case`), the case every section of the report is built from; remembered, so that
    :func:`outcome_for` gives it the planar outcome (the design verified on the planar
    model too) and :func:`planar_sections` draws the robot."""
    reduced = one_d_case(case)
    _PLANAR[reduced] = case
    return reduced


@lru_cache(maxsize=8)
def outcome_for(case: Case) -> DesignOutcome:
    """The main job for ``case``, computed once per case for the report and the command
    (for the reduction of a planar case, :func:`planar_design_case`, the planar one)."""
    planar = _PLANAR.get(case)
    if planar is not None:
        return design_planar(planar)
    return design_case(case)


def chosen_case(case: Case) -> Case:
    """The case at the chosen design (k, b, ω of the optimum, the sized base's
    dimensions); the case itself without a target or when no design was found."""
    if case.requirements.mean_force is None:
        return case
    outcome = outcome_for(case)
    if not outcome.compliance.ok:
        return case
    chosen = with_design(case, outcome.compliance.design)
    base = outcome.base
    if base is not None and base.ok and chosen.base is not None:
        chosen = replace(
            chosen,
            base=replace(
                chosen.base,
                length=base.length,
                width=base.width,
                thickness=base.thickness,
                needle_length=base.needle_length or chosen.base.needle_length,
            ),
        )
    return chosen


def onset_speed(case: Case) -> float | None:
    """The motion-onset speed [rad/s] where the report computes it: the optimisation's
    speed window (with a target) or the dynamics of the platform (the push of a fully
    specified case); None when the optimisation stopped before its speed window."""
    if case.requirements.mean_force is not None:
        window = outcome_for(case).compliance.window
        return None if window is None else window.motion_onset
    return platform_onset(case)


def platform_onset(case: Case) -> float:
    """Motion-onset speed of the case's platform and motors [rad/s] from the dynamics:
    the optimiser's own (``problems.compliance``), computed once per platform (it does
    not depend on ω, k or b)."""
    from centripush.problems.compliance import motion_onset_speed

    return motion_onset_speed(case)


@dataclass(frozen=True)
class Push:
    """The push of a fully specified case: periodic prediction and hybrid run."""

    predicted: PeriodicResult
    simulated: SimulationResult  # static object from first contact, recorded
    onset: float  # rad/s, motion-onset speed of the platform


@lru_cache(maxsize=8)
def push_for(case: Case) -> Push:
    """Periodic orbit, a recorded hybrid run against a static object from first contact
    (``problems.verification.static_push_case``) and the motion-onset speed of ``case``."""
    from centripush.problems.verification import static_push_case

    return Push(
        predicted=periodic_orbit(case, derivatives=False),
        simulated=simulate(static_push_case(case), record=True),
        onset=platform_onset(case),
    )


def calibrated_case(outcome: DesignOutcome) -> Case:
    """The case with the internal requirements the kept design was optimised with.

    The main job calibrates the τ bound (and the force target) by what the simulation
    measured (``problems.workflow.main_job``); the bounds are read back from the kept design's
    constraint report (``time_constant``, ``mean_force_low``), so that a re-optimisation
    of this case reproduces the chosen design.
    """
    case = outcome.case
    req = case.requirements
    by_name = {c.name: c for c in outcome.compliance.constraints}
    changes: dict[str, Any] = {}
    tc = by_name.get("time_constant")
    if tc is not None and req.time_constant_max is not None:
        changes["time_constant_max"] = float(tc.bound)
    low = by_name.get("mean_force_low")
    if low is not None and req.mean_force is not None:
        changes["mean_force"] = float(low.bound) / (1 - req.mean_force_tolerance)
    return replace(case, requirements=replace(req, **changes)) if changes else case


# -- the summary (answer first) --------------------------------------------------------------
def summary_sections(case: Case) -> list[Section]:
    """The answer: the optimised design (with a target) or the case's push (without)."""
    if case.requirements.mean_force is None:
        return _push_summary(case)
    return _design_summary(outcome_for(case))


def _mark(ok: bool | None) -> str:
    return "–" if ok is None else ("passed" if ok else "**FAILED**")


def _design_rows(design: dict[str, float]) -> list[list[str]]:
    return [
        ["stiffness k", quantity(design["stiffness"], "N/m", unit=False), "N/m"],
        ["damping b", quantity(design["damping"], "N·s/m", unit=False), "N·s/m"],
        ["speed ω", quantity(design["speed"], "rad/s", 5, unit=False), "rad/s"],
    ]


def _base_table(outcome: DesignOutcome) -> Table | str | None:
    base = outcome.base
    if base is None:
        return None
    if not base.ok:
        return f"**No base can be built for this stiffness:** {base.message}"
    return Table(
        ["part", "material", "gauge t", "length L", "width w", "needle"],
        [
            [
                "base (cantilever sheet)",
                base.material,
                quantity(base.thickness, "m", 3),
                f"{base.length * 1e3:.3f} mm" if base.length is not None else "–",
                f"{base.width * 1e3:.3f} mm" if base.width is not None else "–",
                f"{base.needle_material}, d = {quantity(base.needle_diameter, 'm', 3)}, "
                + (
                    f"L_n = {base.needle_length * 1e3:.3f} mm"
                    if base.needle_length is not None
                    else "L_n as given"
                ),
            ]
        ],
        "Build table: the aluminium base sheet (TRO 2008 eq. 35 in series with the needle's "
        "axial stiffness) that gives the chosen k. Sheet dimensions in mm, gauges in µm.",
    )


def _base_text(outcome: DesignOutcome) -> str:
    """The base sizing's outcome in the report's units."""
    base = outcome.base
    assert base is not None
    if not base.ok:
        return f"**{base.status.value}**: {base.message}."
    assert base.length is not None and base.width is not None
    mass = (
        f"mass {quantity(base.objective, 'kg')}"
        if base.objective_kind == "mass"
        else f"area {base.objective * 1e6:.4g} mm²"
        if base.objective is not None
        else ""
    )
    return (
        f"**{base.status.value}**: {base.material} sheet of {quantity(base.thickness, 'm', 3)}, "
        f"L = {base.length * 1e3:.4g} mm, w = {base.width * 1e3:.4g} mm"
        + (
            f", needle L_n = {base.needle_length * 1e3:.4g} mm"
            if base.needle_length is not None
            else ""
        )
        + f"; {mass}; assembly stiffness {quantity(base.assembly_stiffness, 'N/m')} "
        f"(target {quantity(base.target_stiffness[0], 'N/m')}); active constraints: "
        + (", ".join(base.active) or "none")
        + "."
    )


def _check(outcome: DesignOutcome, name: str) -> bool | None:
    v = outcome.verification
    if v is None:
        return None
    return next((c.ok for c in v.checks if c.name == name), None)


def _status_head(outcome: DesignOutcome) -> str:
    """The summary's first line: the status word of ``optimise --json`` and, for an
    optimal design, whether the hybrid simulation verified it (``verified_ok``)."""
    status = outcome.status
    if status == DesignStatus.NO_BASE:
        return f"**Status: {status.value}** — {outcome.message}."
    if not status.ok:
        return f"**Status: {status.value}** — {status.message}."
    meets = "a (locally) minimum-ripple design meets every requirement on the periodic model"
    v = outcome.verification
    word = f"**Status: {status.value}"
    if v is None:
        return f"{word}** — {meets}; not simulated (verification not asked for)."
    if outcome.verified_ok:
        also = "" if outcome.planar is None else ", and so does the planar push"
        return f"{word}, verified** — {meets}, and the hybrid simulation verifies it{also}."
    names = [c.name for c in v.checks if not c.ok]
    if outcome.planar is not None and not outcome.planar.ok:
        names.append(f"the planar push ({outcome.planar.status.value})")
    failed = ", ".join(names) or "a scenario of the robust design"
    return f"{word}, NOT verified** — {meets}, but the hybrid simulation fails: {failed}."


def _design_summary(outcome: DesignOutcome) -> list[Section]:
    case = outcome.case
    res = outcome.compliance
    req = case.requirements
    head = _status_head(outcome)
    if not res.ok:
        reach = ", ".join(
            f"{k} = {quantity(v, _constraint_unit(k))}" for k, v in res.reachable.items()
        )
        return [
            Section(
                "Summary",
                [
                    head,
                    f"{res.message}. Binding requirement: {', '.join(res.binding) or '–'}. "
                    f"Reachable: {reach or '–'}.",
                ],
            )
        ]
    d, p = res.design, res.predicted
    v = outcome.verification
    sim = None if v is None else v.static
    steady = None if sim is None else sim.steady
    blocks: list[Any] = [head]
    if outcome.robust is not None and outcome.robust.ok:
        blocks.append(robust_summary_text(outcome))
    if outcome.sensitivities is not None:  # a nominal design: how far may μ and M move?
        blocks.append(fragility_text(outcome.sensitivities, req))
    blocks.append(
        Table(["design variable", "value", "unit"], _design_rows(d), "The chosen design.")
    )
    base = _base_table(outcome)
    if base is not None:
        blocks.append(base)
    comp = [
        [
            "mean force F̄",
            quantity(p.mean_force, "N", unit=False),
            quantity(None if steady is None else steady.mean_force, "N", unit=False),
            display_unit("N"),
        ],
        [
            "ripple (peak to peak)",
            quantity(p.ripple, "N", unit=False),
            quantity(None if steady is None else steady.ripple, "N", unit=False),
            display_unit("N"),
        ],
        [
            "time constant τ",
            tau_quantity(p, unit=False),
            tau_quantity(sim, unit=False),
            display_unit("s"),
        ],
    ]
    blocks.append(
        Table(
            ["metric", "predicted (periodic model)", "verified (hybrid simulation)", "unit"],
            comp,
            "The periodic model's prediction and the hybrid simulation against a static "
            "object from first contact.",
        )
    )
    window = res.window
    tol = req.mean_force_tolerance
    rows = [
        [
            "mean force",
            f"{quantity(req.mean_force, 'N')} ± {100 * tol:g} %",
            quantity(None if steady is None else steady.mean_force, "N"),
            _mark(_check(outcome, "mean force")),
        ]
    ]
    if req.time_constant_max is not None:
        rows.append(
            [
                "time constant",
                f"τ <= {quantity(req.time_constant_max, 's')}",
                tau_quantity(sim),
                _mark(_check(outcome, "time constant")),
            ]
        )
    detach = f"no {req.detachment} detachment"
    rows.append(
        [
            f"no {req.detachment} detachment",
            f"min F_c >= {quantity(req.force_margin, 'N')}"
            if req.detachment == "force"
            else "min δ >= 0",
            (
                quantity(steady.min_force, "N")
                if req.detachment == "force"
                else quantity(steady.min_compression, "m")
            )
            if steady is not None
            else "–",
            _mark(_check(outcome, detach)),
        ]
    )
    rows.append(["no lift-off", "N > 0 always", "–", _mark(_check(outcome, "no lift-off"))])
    geometry = outcome.case.platform.geometry
    for side, _, traced in _support_rows(outcome.case, d["speed"], steady, sim):
        assert geometry is not None
        height = f"{1e3 * geometry.needle_height:.4g} mm"
        rows.append(
            [
                f"{side} support load",
                f">= 0 over the cycle (F_c at needle height {height})",
                quantity(traced, "N"),
                _mark(_check(outcome, "no support unloads")),
            ]
        )
    if window is not None:
        inside = window.low * (1 - 1e-9) <= d["speed"] <= window.high * (1 + 1e-9)
        rows.append(
            [
                "speed window",
                f"{window.low:.1f} <= ω <= {window.high:.1f} rad/s (motion onset × "
                f"{req.onset_margin:g}, min(lift-off speed × {req.liftoff_margin:g}, "
                "bounds.speed))",
                f"{d['speed']:.1f} rad/s",
                _mark(inside),
            ]
        )
    blocks.append(
        Table(
            ["requirement", "required", "verified / chosen", "verdict"],
            rows,
            "Each requirement against the verification (hybrid simulation) and the chosen ω.",
        )
    )
    return [Section("Summary", blocks)]


def _push_summary(case: Case) -> list[Section]:
    push = push_for(case)
    p, sim = push.predicted, push.simulated
    steady = sim.steady
    lim = platform_limits(case)
    w = case.actuator.speed
    blocks: list[Any] = [
        "The case gives k, b and ω and no `requirements.mean_force`: nothing is optimised. "
        "This is the push of the case as given — the periodic model's steady orbit and a "
        "hybrid simulation against a static object from first contact.",
        Table(
            ["design variable", "value", "unit"],
            _design_rows(
                {
                    "stiffness": case.manipulator.stiffness,
                    "damping": case.manipulator.damping,
                    "speed": w,
                }
            ),
        ),
    ]
    if not p.status.ok:
        blocks.append(f"**Periodic model: {p.status.value}** — {p.message}.")
    if not sim.completed or steady is None:
        blocks.append(f"**Simulation: {sim.status.value}** — {sim.message}.")

    def sim_value(name: str) -> float | None:
        return None if steady is None else getattr(steady, name)

    rows: list[tuple[str, str, float | str | None, float | str | None]] = [
        ("mean force F̄", "N", p.mean_force, sim_value("mean_force")),
        ("ripple (peak to peak)", "N", p.ripple, sim_value("ripple")),
        ("min force (force-detachment margin)", "N", p.min_force, sim_value("min_force")),
        (
            "min compression (geometric margin)",
            "m",
            p.min_compression,
            sim_value("min_compression"),
        ),
        ("time constant τ", "s", tau_quantity(p, unit=False), tau_quantity(sim, unit=False)),
    ]
    blocks.append(
        Table(
            ["metric", "predicted (periodic model)", "simulated (hybrid)", "unit"],
            [[n, _cell(a, u), _cell(b, u), display_unit(u)] for n, u, a, b in rows],
            "The push of the case as given.",
        )
    )
    margins = [
        ["ω / motion-onset speed", f"{w / push.onset:.3f}", f"ω_onset = {push.onset:.1f} rad/s"],
        [
            "ω / upper speed (lift-off, tipping)",
            f"{w / lim.upper_speed:.3f}",
            f"ω_max = {lim.upper_speed:.1f} rad/s",
        ],
        [
            "lift-off in the run",
            "yes" if sim.liftoff else "no",
            sim.message if sim.liftoff else "N > 0 always",
        ],
    ]
    if steady is not None:
        margins.append(
            [
                "tip detaches in steady state",
                "yes" if steady.force_detached or steady.geometric_detached else "no",
                f"F_c reached 0: {'yes' if steady.force_detached else 'no'}; "
                f"δ <= 0: {'yes' if steady.geometric_detached else 'no'} (last 20 periods)",
            ]
        )
    for side, closed, traced in _support_rows(case, w, p if p.status.ok else None, sim):
        margins.append(
            [
                f"{side} support: least load",
                quantity(traced, "N"),
                f"along the simulated steady window; {quantity(closed, 'N')} by the closed "
                "form with the orbit's force range (docs/model.md §2 tipping)",
            ]
        )
    blocks.append(Table(["margin", "value", "detail"], margins, "Margins of the push."))
    if len(sim.t) > 2:
        blocks.append(
            _trace_figure(sim, p, w, "push-force-trace", "The push of the case", _band(case))
        )
    return [Section("Summary: the push of the case", blocks)]


# -- the details of the optimisation ---------------------------------------------------------
def optimisation_sections(case: Case) -> list[Section]:
    """Sections of the design report for the optimised design (empty without a target)."""
    if case.requirements.mean_force is None:
        return []
    outcome = outcome_for(case)
    res = outcome.compliance
    req = case.requirements
    sections: list[Section] = []
    rows = [
        ["target mean force", quantity(req.mean_force, "N", unit=False), display_unit("N")],
        ["tolerance", f"{100 * req.mean_force_tolerance:.4g}", "%"],
        ["time constant max", quantity(req.time_constant_max, "s", unit=False), display_unit("s")],
        ["detachment notion", req.detachment, "–"],
        ["force margin", quantity(req.force_margin, "N", unit=False), display_unit("N")],
        ["lift-off margin", f"{req.liftoff_margin:.4g}", "× ω_max"],
        ["onset margin", f"{req.onset_margin:.4g}", "× ω_onset"],
        ["objective (minimised)", req.objective_label, "–"],
    ]
    for name in ("stiffness", "damping", "speed"):
        bound = getattr(case.bounds, name)
        unit = {"stiffness": "N/m", "damping": "N·s/m", "speed": "rad/s"}[name]
        rows.append(
            [f"{name} bounds", "fixed" if bound is None else f"[{bound[0]:g}, {bound[1]:g}]", unit]
        )
    sections.append(Section("Requirements", [Table(["requirement", "value", "unit"], rows)]))
    if not res.ok:
        return sections
    p = res.predicted
    base = outcome.base
    if base is not None:
        sections.append(Section("Base sizing", [_base_text(outcome)]))
    if outcome.robust is not None:
        sections.append(
            Section("Constraints and margins at every scenario", robust_constraint_blocks(outcome))
        )
    else:
        crow = []
        for c in res.constraints:
            unit = _constraint_unit(c.name)
            crow.append(
                [
                    c.name + (f" ({c.note})" if c.note else ""),
                    c.sense,
                    quantity(c.bound, unit, unit=False),
                    quantity(c.value, unit, unit=False),
                    quantity(c.margin, unit, unit=False),
                    display_unit(unit),
                    f"{c.multiplier:.4g}",
                    "yes" if c.active else "no",
                ]
            )
        sections.append(
            Section(
                "Constraints, margins and multipliers",
                [
                    Table(
                        [
                            "constraint",
                            "sense",
                            "bound",
                            "value",
                            "margin",
                            "unit",
                            "multiplier",
                            "active",
                        ],
                        crow,
                        "Bounds, values and margins in the unit of the row. The bounds are the "
                        "internal ones of the kept design (τ and the force target calibrated by "
                        "the simulation, see the diagnostics). The multiplier is the objective "
                        f"({req.objective_label}, N) gained per unit (SI) relaxation of the "
                        "bound: what each requirement costs.",
                    )
                ],
            )
        )
    v = outcome.verification
    if v is not None and v.static.steady is not None:
        s = v.static.steady
        comp: list[tuple[str, float | str | None, float | str | None, str]] = [
            ("mean force", p.mean_force, s.mean_force, "N"),
            ("ripple (p-p)", p.ripple, s.ripple, "N"),
            ("ripple (RMS)", p.rms_ripple, _simulated_rms(v.static, res.design["speed"]), "N"),
            ("min force", p.min_force, s.min_force, "N"),
            ("min compression", p.min_compression, s.min_compression, "m"),
            ("time constant", tau_quantity(p, unit=False), tau_quantity(v.static, unit=False), "s"),
        ]
        where = ""
        if outcome.robust is not None and outcome.robust.ok:
            at = ", ".join(f"{k} = {x:.4g}" for k, x in outcome.robust.scenarios[0].values.items())
            where = f" The centre scenario ({at}); every scenario is in *Robust design*."
        vblocks: list[Any] = [
            f"**Verified: {'yes' if v.ok else 'NO'}** (hybrid simulation against a static "
            "object from first contact)." + where,
            Table(
                ["metric", "predicted (periodic)", "verified (hybrid)", "unit"],
                [[n, _cell(a, u), _cell(b, u), display_unit(u)] for n, a, b, u in comp],
            ),
            Table(
                ["check", "ok", "detail"],
                [
                    [c.name, "yes" if c.ok else "NO", _detail(c.name, c.detail, outcome)]
                    for c in v.checks
                ],
            ),
        ]
        vblocks += list(v.notes)
        vblocks.append(
            _trace_figure(
                v.static,
                p,
                res.design["speed"],
                "design-force-trace",
                "The chosen design",
                _band(outcome.case),
            )
        )
        sections.append(Section("Predicted against verified", vblocks))
    if outcome.joint is not None:
        sections.append(
            Section("Joint design: manipulator and base together", _joint_blocks(outcome))
        )
    sections += robust_sections(
        outcome
    )  # design.reporting.robust_sections: robust design, sensitivities
    if outcome.robust is not None:
        sections.append(
            Section("Pareto front: worst-case ripple against τ_max", robust_pareto_blocks(outcome))
        )
    else:
        sections.append(Section("Pareto front: ripple against τ_max", _pareto_blocks(outcome)))
    return sections


def diagnostics_sections(case: Case) -> list[Section]:
    """The solver diagnostics of the optimisation, with units (empty without a target)."""
    if case.requirements.mean_force is None:
        return []
    res = outcome_for(case).compliance
    if not res.diagnostics:
        return []
    return [
        Section(
            "Solver diagnostics",
            [Table(["item", "value"], diagnostics_rows(res.diagnostics))],
        )
    ]


#: how each diagnostics key of the compliance problem is shown: (label, SI unit)
_DIAGNOSTICS: dict[str, tuple[str, str]] = {
    "wall_time": ("wall-clock time of the optimisation", "s"),
    "scan_points": ("grid points scanned", "–"),
    "scan_feasible": ("feasible grid points", "–"),
    "search_points": ('"fixed" robust mode: (k, b) tried by the Nelder–Mead search', "–"),
    "interval_solves": ('"fixed" robust mode: periodic solves of the speed intervals', "–"),
    "monotone": ('"fixed" robust mode: F̄ rose with ω at every band edge found', "–"),
    "steps": ("trust-region IPOPT steps", "–"),
    "ipopt": ("IPOPT return status per step", "–"),
    "note": ("note", "–"),
    "corrections": ("calibrations by the simulation", "–"),
    "target": ("internal force target", "N"),
    "time_constant_bound": ("internal τ bound of the kept design", "s"),
}


def diagnostics_rows(diagnostics: dict[str, Any]) -> list[list[str]]:
    """Diagnostics as readable rows: times in ms, lists joined, raw dicts left out."""
    rows = []
    for key, value in diagnostics.items():
        if key == "duals" or isinstance(value, dict):
            continue
        name, unit = _DIAGNOSTICS.get(key, (key.replace("_", " "), "–"))
        if isinstance(value, list | tuple):
            if not value:
                continue
            counts: dict[str, int] = {}
            for item in value:
                counts[str(item)] = counts.get(str(item), 0) + 1
            text = (
                "; ".join(_display_units(str(v)) for v in value)
                if key == "corrections"
                else ", ".join(f"{k.replace('_', ' ')} × {n}" for k, n in counts.items())
            )
        elif isinstance(value, bool) or not isinstance(value, int | float):
            text = str(value)
        elif isinstance(value, int):
            text = str(value)
        else:
            text = quantity(value, unit, 3)
        rows.append([name, text])
    return rows


def _cell(value: float | str | None, unit: str) -> str:
    """A table cell: a number in the column's unit, or text already formatted."""
    return value if isinstance(value, str) else quantity(value, unit, unit=False)


def _detail(name: str, detail: str, outcome: DesignOutcome) -> str:
    """A verification check's detail, the time constant in the report's unit (ms)."""
    v = outcome.verification
    tau_max = outcome.case.requirements.time_constant_max
    if name == "time constant" and v is not None and tau_max is not None:
        return f"τ = {tau_quantity(v.static)} vs max {quantity(tau_max, 's')}"
    return detail


_SI_NUMBER = re.compile(r"(-?\d+(?:\.\d+)?(?:e[-+]?\d+)?) (s|N)\b")


def _display_units(text: str) -> str:
    """Numbers in s or N inside a message, in the report's units (ms, mN)."""
    return _SI_NUMBER.sub(lambda m: quantity(float(m.group(1)), m.group(2), 5), text)


def _simulated_rms(sim: Any, speed: float) -> float | None:
    """RMS ripple of the simulated steady window (trapezoidal rule on the samples)."""
    t, f = np.asarray(sim.t), np.asarray(sim.contact_force)
    if len(t) < 3:
        return None
    sel = t >= t[-1] - 20 * 2 * math.pi / speed
    span = float(t[sel][-1] - t[sel][0])
    mean = float(np.trapezoid(f[sel], t[sel])) / span
    return math.sqrt(float(np.trapezoid((f[sel] - mean) ** 2, t[sel])) / span)


def _trace_figure(
    sim: SimulationResult,
    p: PeriodicResult,
    speed: float,
    name: str,
    what: str,
    band: tuple[float, float] | None = None,
) -> Figure:
    """:func:`~centripush.models.hybrid.result.force_trace_figure` with its file stem and
    caption."""
    return Figure(
        name,
        force_trace_figure(sim, p, speed, band),
        f"{what}: contact force of the hybrid simulation (static object from first contact) "
        "and the periodic model's prediction"
        + ("; the shaded band is the required mean force and its tolerance." if band else "."),
    )


def _band(case: Case) -> tuple[float, float] | None:
    """The required mean force and its relative tolerance, if the case asks for one."""
    req = case.requirements
    return None if req.mean_force is None else (req.mean_force, req.mean_force_tolerance)


def _base_gauge(outcome: DesignOutcome) -> str:
    """The chosen design's base gauge, or why none can be built."""
    base = outcome.base
    if base is None:
        return "–"
    return quantity(base.thickness, "m", 3) if base.ok else f"not buildable ({base.status.value})"


def _pareto_point_base(case: Case, comp: ComplianceResult) -> str:
    """The sized base of a Pareto point's k, or why none can be built."""
    from centripush.problems.base_sizing import size_base_for

    sized = size_base_for(case, comp)
    if sized is None:
        return "–"
    if not sized.ok:
        return f"not buildable ({sized.status.value})"
    return quantity(sized.thickness, "m", 3)


def _pareto_blocks(outcome: DesignOutcome) -> list[Any]:
    """Ripple of the optimum as τ_max varies (the other requirements as given).

    The points are optimised with the chosen design's calibration
    (:func:`calibrated_case`: the internal τ bound is the user's τ_max times the ratio
    the simulation measured); the point at the user's τ_max is the chosen design itself
    (and its base), not a re-solve that could stop elsewhere on the flat optimum.
    Each point's k is given a base (``size_base``) or marked not buildable; with
    ``[base]`` each point is also solved by the joint problem
    (``problems.joint.pareto_front``).
    """
    from centripush.models.periodic import steady_state_function
    from centripush.problems.joint import pareto_front

    case = outcome.case
    res = outcome.compliance
    req = case.requirements
    work = calibrated_case(outcome)
    user_tau = req.time_constant_max
    base_tau = user_tau or (res.predicted.time_constant if res.predicted is not None else 0.3)
    taus = np.geomspace(base_tau / 2, base_tau * 4, 4)
    ratio = 1.0
    if user_tau is not None and work.requirements.time_constant_max is not None:
        ratio = work.requirements.time_constant_max / user_tau
    model = steady_state_function(case)
    # the point at the required τ_max is the chosen design itself (the optimum of the
    # calibrated problem); the other points are solved
    others = [t for t in taus if user_tau is None or not math.isclose(t, user_tau)]
    solved = {
        t: (comp, joint)
        for t, (_, comp, joint) in zip(
            others, pareto_front(work, np.array(others) * ratio, model=model), strict=True
        )
    }
    pts = []
    for tau in taus:
        if tau in solved:
            comp, joint = solved[tau]
            gauge_text = _pareto_point_base(case, comp)
        else:
            comp, joint = res, outcome.joint
            gauge_text = _base_gauge(outcome)
        pts.append(
            (
                tau,
                comp,
                joint.predicted.ripple if joint is not None and joint.ok else math.nan,
                joint.design.get("base_thickness") if joint is not None and joint.ok else None,
                gauge_text,
            )
        )
    fig = matplotlib.figure.Figure(figsize=(5.5, 3.6))
    ax = fig.add_subplot()
    good = [(t, c) for t, c, *_ in pts if c.ok]
    xs = [t * 1e3 for t, _ in good]
    ax.plot(xs, [c.predicted.ripple * 1e3 for _, c in good], "o-", label="k, b, ω")
    if case.base is not None:
        ax.plot(
            xs,
            [j * 1e3 for t, c, j, *_ in pts if c.ok],
            "s--",
            mfc="none",
            label="joint (with base)",
        )
    if user_tau is not None and res.predicted is not None:
        ax.plot([user_tau * 1e3], [res.predicted.ripple * 1e3], "r*", ms=12, label="chosen design")
    ax.legend()
    ax.set_xscale("log")
    ax.set_xticks(xs, [f"{x:.0f}" for x in xs])
    ax.minorticks_off()
    ax.set_xlabel(label("τ_max", "s"))
    ax.set_ylabel(label("minimum ripple", "N"))
    ax.grid(alpha=0.3)
    fig.tight_layout()
    header = [
        label("τ_max", "s"),
        "status",
        label("ripple", "N"),
        "k [N/m]",
        "ω [rad/s]",
        "base gauge",
    ]
    if case.base is not None:
        header += [label("joint ripple", "N"), "joint gauge"]
    rows = []
    for t, comp, jr, gauge, gauge_text in pts:
        row = [
            quantity(t, "s", 3, unit=False),
            comp.status.value,
            quantity(comp.predicted.ripple if comp.ok else None, "N", unit=False),
            quantity(comp.design.get("stiffness") if comp.ok else None, "N/m", unit=False),
            quantity(comp.design.get("speed") if comp.ok else None, "rad/s", 5, unit=False),
            gauge_text,
        ]
        if case.base is not None:
            row += [quantity(jr, "N", unit=False), quantity(gauge, "m", 3)]
        rows.append(row)
    calibrated = (
        f" Every point is optimised with the chosen design's calibration: the internal τ "
        f"bound is τ_max × {ratio:.4f} (the ratio of predicted to simulated τ the "
        "verification measured). The point at the required τ_max is the chosen design."
        if ratio != 1.0
        else ""
    )
    return [
        "Each point is a full optimisation with the time-constant bound changed: a faster "
        "build-up needs a stiffer manipulator and costs ripple."
        + calibrated
        + (
            " The base gauge is the lightest sheet the base sizing finds for the point's k "
            "(or *not buildable*). The joint problem chooses the base dimensions with k, b "
            "and ω; where the base constraints do not bind, its ripple equals the sequential "
            "one."
            if case.base is not None
            else ""
        ),
        Figure("pareto-ripple-tau", fig, "Pareto front: minimum ripple against τ_max."),
        Table(header, rows),
    ]


#: –, the relative improvement of the objective for which the joint design is worth building
#: instead of the verified sequential one (below it the two are the same design to a user)
JOINT_GAIN = 0.01


def _which_to_build(outcome: DesignOutcome) -> str:
    """Advice: the build table's (sequential, verified) design or the joint one."""
    joint, base = outcome.joint, outcome.base
    assert joint is not None
    label = outcome.case.requirements.objective_label
    seq_value = joint.sequential_ripple
    joint_value = getattr(joint.predicted, outcome.case.requirements.objective)
    if base is None or not base.ok or seq_value is None:
        return (
            "**Which to build:** the joint design (its base above): no base of the "
            "sequential stiffness can be built."
        )
    if joint_value is None or joint_value >= seq_value * (1 - JOINT_GAIN):
        return (
            f"**Which to build:** the build table's design. The joint problem reaches the "
            f"same {label} ({quantity(seq_value, 'N')} sequential, "
            f"{quantity(joint_value, 'N')} joint, within {100 * JOINT_GAIN:g} %) with "
            "another base; the build table's design is the one verified by hybrid "
            "simulation, with the base the base sizing chose for its k."
        )
    return (
        f"**Which to build:** consider the joint design: its {label} is "
        f"{quantity(joint_value, 'N')} against {quantity(seq_value, 'N')} for the build "
        "table's, but only the build table's design is verified by hybrid simulation; "
        "verify the joint one (its k, b, ω and base in a case file) before building it."
    )


def _joint_blocks(outcome: DesignOutcome) -> list[Any]:
    """The joint design (k, b, ω and base in one problem) beside the sequential one."""
    joint = outcome.joint
    assert joint is not None
    if not joint.ok:
        return [f"**Joint problem: {joint.status}.** {joint.message}"]
    d = joint.design
    seq = outcome.compliance.design
    base = outcome.base
    objective = outcome.case.requirements.objective
    rows = [
        [
            "stiffness k",
            quantity(seq["stiffness"], "N/m", unit=False),
            quantity(d["stiffness"], "N/m", unit=False),
            "N/m",
        ],
        [
            "damping b",
            quantity(seq["damping"], "N·s/m", unit=False),
            quantity(d["damping"], "N·s/m", unit=False),
            "N·s/m",
        ],
        [
            "speed ω",
            quantity(seq["speed"], "rad/s", 6, unit=False),
            quantity(d["speed"], "rad/s", 6, unit=False),
            "rad/s",
        ],
        [
            f"{outcome.case.requirements.objective_label} (predicted)",
            quantity(joint.sequential_ripple, "N", unit=False),
            quantity(getattr(joint.predicted, objective), "N", unit=False),
            display_unit("N"),
        ],
    ]
    if base is not None and base.ok:
        assert base.length is not None and base.width is not None
        rows += [
            [
                "base thickness t",
                quantity(base.thickness, "m", unit=False),
                quantity(d["base_thickness"], "m", unit=False),
                display_unit("m"),
            ],
            ["base length L", f"{base.length * 1e3:.4g}", f"{d['base_length'] * 1e3:.4g}", "mm"],
            ["base width w", f"{base.width * 1e3:.4g}", f"{d['base_width'] * 1e3:.4g}", "mm"],
            [
                "manipulator mass",
                quantity(base.objective, "kg", unit=False),
                quantity(joint.base_mass, "kg", unit=False),
                display_unit("kg"),
            ],
        ]
    crow = [
        [
            c.name,
            c.sense,
            f"{c.bound:.4g}",
            f"{c.value:.4g}",
            f"{100 * c.relative_margin:.3g}",
            f"{c.multiplier:.4g}",
            "yes" if c.active else "no",
        ]
        for c in joint.constraints
    ]
    jv = outcome.joint_verification
    verified: list[Any] = []
    if jv is not None:
        verified = [
            f"No base of the sequential stiffness can be built, so the joint design was "
            f"simulated as well: **verified {'yes' if jv.ok else 'NO'}**.",
            Table(
                ["check", "ok", "detail"],
                [[c.name, "yes" if c.ok else "NO", c.detail] for c in jv.checks],
            ),
        ]
    return [
        f"**Joint problem: {joint.status}.** {joint.message}.",
        *verified,
        _which_to_build(outcome),
        Table(["quantity", "sequential", "joint", "unit"], rows, "Sequential against joint."),
        Table(
            ["constraint", "sense", "bound", "value", "margin [%]", "multiplier", "active"],
            crow,
            "Constraints of the joint problem (bounds and values in SI units). Multipliers "
            "are those of the scaled constraints (objective ripple / F*).",
        ),
        "Gauges solved: "
        + ", ".join(
            f"{quantity(t, 'm', 3)}: {st}" + ("" if r is None else f" ({quantity(r, 'N')})")
            for t, st, r in joint.gauges
        ),
    ]


# -- the robot as built (planar cases, docs/model.md §12) ----------------------------------
def planar_sections(case: Case) -> list[Section]:
    """For the reduction of a planar case (:func:`planar_design_case`): the design pushed
    on the planar model against the 1-D prediction and verification (mean force, ripple,
    τ), the heading drift and tip slide per second of the push, the least support loads,
    and the top view of the robot with the push's trajectory.  Nothing for a 1-D case."""
    planar = _PLANAR.get(case)
    if planar is None:
        return []
    outcome = outcome_for(case)
    title = "The robot as built: the design pushed on the planar model"
    intro = (
        f"This case is a planar robot (docs/model.md §12): {len(planar.motors)} motors at "
        "their positions and heights, three supports, the needle tip at "
        f"({', '.join(f'{v * 1e3:.3g}' for v in planar.needle.tip)}) mm. The design was "
        "chosen on the periodic model of its 1-D reduction (every motor's force along the "
        "needle, the supports projected on its axis: the tables of this report other than "
        "this section are the reduction's) and verified by 1-D hybrid simulation; here it "
        "pushes the face on the planar model, the needle where it is, from first contact "
        "until steady. An off-centre needle presses with a moment about the CM: the "
        "platform turns while it pushes and the tip slides along the face."
    )
    pv = outcome.planar
    if pv is None:
        reason = (
            "no design to push" if not outcome.status.ok else "not simulated (verification off)"
        )
        return [Section(title, [intro, f"The planar push: {reason}."])]
    m = pv.result.metrics
    p = outcome.compliance.predicted
    sim = None if outcome.verification is None else outcome.verification.static
    steady = None if sim is None else sim.steady

    def cell(value: float | None, unit: str) -> str:
        return quantity(value, unit, unit=False)

    def rel(value: float | None, ref: float | None) -> str:
        if value is None or not ref:
            return "–"
        return f"{100 * (value / ref - 1):+.2f} %"

    pm = None if m is None else m.mean_force
    pr = None if m is None else m.ripple
    tau = pv.to_dict()["time_constant"]
    rows = [
        ["mean force F̄", cell(p.mean_force, "N"),
         cell(None if steady is None else steady.mean_force, "N"), cell(pm, "N"),
         rel(pm, p.mean_force), display_unit("N")],
        ["ripple (peak to peak)", cell(p.ripple, "N"),
         cell(None if steady is None else steady.ripple, "N"), cell(pr, "N"),
         rel(pr, p.ripple), display_unit("N")],
        ["time constant τ", tau_quantity(p, unit=False), tau_quantity(sim, unit=False),
         cell(tau, "s"), rel(tau, p.time_constant), display_unit("s")],
    ]  # fmt: skip
    least = pv.support_loads
    yaw = None if m is None else m.yaw_drift
    slide = None if m is None else m.tip_slide
    push_rows = [
        ["status", pv.status.value, "–", pv.message],
        ["heading drift", "–" if yaw is None else f"{math.degrees(yaw):.4g}", "deg/s",
         "heading change per second of steady push (+: to the left)"],
        ["tip slide", cell(slide, "m/s"), display_unit("m/s"),
         "tip velocity along the face (+: to the left of the needle)"],
        ["tip travel along the face", f"{pv.slide_extent * 1e3:.4g}", "mm",
         "largest from first contact; the face allows "
         f"{pv.case.face_half_width * 1e3:.4g} mm (half of object.face_width)"],
        *[[f"least load N_{n}", cell(v, "N"), display_unit("N"), "over the push"]
          for n, v in zip(SUPPORT_NAMES, least, strict=True)],
        ["tipping", "yes" if pv.result.tipping else "no", "–", "a support load reached 0"],
    ]  # fmt: skip
    span = float(pv.result.t[-1])
    fig = robot_figure(planar, pv.result, title=f"{planar.name}: top view")
    return [
        Section(
            title,
            [
                intro,
                Table(
                    [
                        "quantity",
                        "predicted (1-D periodic)",
                        "1-D hybrid",
                        "planar push",
                        "planar vs predicted",
                        "unit",
                    ],
                    rows,
                    "The design's steady push: predicted by the periodic model of the 1-D "
                    "reduction, simulated in 1-D (the verification), and on the planar model.",
                ),
                Table(
                    ["quantity", "value", "unit", "note"],
                    push_rows,
                    f"The planar push of the design ({quantity(span, 's')} from first "
                    "contact): "
                    "verified only when no support unloads and the tip stays on the face.",
                ),
                Figure(
                    "planar-robot",
                    fig,
                    "Top view of the robot drawn from the case file (body frame, mm): plate "
                    "outline (the hull of its parts), supports a, b, c, motors with their "
                    "forward directions, the needle and the object's face, the CM; below: "
                    "the CM and the needle tip during the push, from first contact.",
                ),
            ],
        )
    ]
