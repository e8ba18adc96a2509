"""Design-report sections of the answer: the optimised design or the case's push.

The sections render the :class:`~centripush.problems.workflow.report_inputs.ReportInputs`
of a case (solved once by :func:`~centripush.problems.workflow.report_inputs.report_inputs`)
and compute nothing.  For a case with ``requirements.mean_force``,
:func:`summary_sections` puts the answer first: status, k, b, ω, the base as a build
table, predicted against verified mean force, ripple and τ, and each requirement passed
or failed.  :func:`optimisation_sections` then gives the details: predicted against
verified with force traces, constraints with margins and multipliers, the joint design
and the Pareto front of ripple against τ_max (``design.reporting.pareto_sections``), and
:func:`diagnostics_sections` the solver diagnostics.

For a fully specified case (no target), :func:`summary_sections` shows the push of the
case as given (periodic prediction and a hybrid run against a static object from first
contact) with its margins.

Every quantity is shown in the one display unit of its kind
(:func:`design.reporting.kit.quantity`: mN, µm, ms, rad/s, mm/s); docs/model.md §4, §7, §8.
"""

from __future__ import annotations

import math
import re
from dataclasses import replace
from typing import Any

import numpy as np

from centripush.design.reporting.kit import (
    Figure,
    Section,
    Table,
    display_unit,
    quantity,
    tau_quantity,
)
from centripush.design.reporting.pareto_sections import joint_blocks, pareto_blocks
from centripush.design.reporting.robust_sections import (
    fragility_text,
    robust_constraint_blocks,
    robust_pareto_blocks,
    robust_sections,
    robust_summary_text,
)
from centripush.models.hybrid import SimulationResult
from centripush.models.hybrid.result import force_trace_figure
from centripush.models.parameters import Case
from centripush.models.periodic import PeriodicResult
from centripush.models.platform import platform_limits
from centripush.problems.requirements import tipping_rows
from centripush.problems.verification import steady_support_loads
from centripush.problems.workflow.outcome import DesignOutcome, DesignStatus
from centripush.problems.workflow.report_inputs import Push, ReportInputs

__all__ = [
    "CONSTRAINT_UNITS",
    "diagnostics_rows",
    "diagnostics_sections",
    "optimisation_sections",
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


# -- the summary (answer first) --------------------------------------------------------------
def summary_sections(inputs: ReportInputs) -> list[Section]:
    """The answer: the optimised design (with a target) or the case's push (without)."""
    if inputs.outcome is None:
        assert inputs.push is not None
        return _push_summary(inputs.case, inputs.push)
    return _design_summary(inputs.outcome)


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


def _push_summary(case: Case, push: Push) -> list[Section]:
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
def optimisation_sections(inputs: ReportInputs) -> list[Section]:
    """Sections of the design report for the optimised design (empty without a target)."""
    outcome = inputs.outcome
    if outcome is None:
        return []
    case = inputs.case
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
            Section(
                "Constraints and margins at every scenario",
                robust_constraint_blocks(outcome, inputs.scenario_windows),
            )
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
            Section("Joint design: manipulator and base together", joint_blocks(outcome))
        )
    # design.reporting.robust_sections: robust design, sensitivities
    sections += robust_sections(outcome, inputs.robust_sweep)
    if outcome.robust is not None:
        assert inputs.robust_pareto is not None
        sections.append(
            Section(
                "Pareto front: worst-case ripple against τ_max",
                robust_pareto_blocks(outcome, inputs.robust_pareto),
            )
        )
    else:
        assert inputs.pareto is not None
        sections.append(
            Section("Pareto front: ripple against τ_max", pareto_blocks(outcome, inputs.pareto))
        )
    return sections


def diagnostics_sections(inputs: ReportInputs) -> list[Section]:
    """The solver diagnostics of the optimisation, with units (empty without a target)."""
    if inputs.outcome is None:
        return []
    res = inputs.outcome.compliance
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
