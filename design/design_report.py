"""Design-report sections of the optimisation (docs/model.md §7, §8).

:func:`optimisation_sections` is a provider of ``design.report.PROVIDERS``: for a case
with ``requirements.mean_force`` it runs the main job (``design.workflow``) and shows
the requirements, the chosen design with units, the base as a build table, the
constraints with margins and multipliers, predicted against verified numbers and force
traces, the Pareto front of ripple against τ_max, the operating window with the chosen
ω, and the solver diagnostics.
"""

from __future__ import annotations

import math
from functools import lru_cache
from typing import Any

import matplotlib.pyplot as plt
import numpy as np

from centripush.design.report_kit import Figure, Section, Table
from centripush.design.robust_report import robust_sections
from centripush.design.workflow import DesignOutcome, design_case_outcome
from centripush.models.parameters import Case


@lru_cache(maxsize=8)
def outcome_for(case: Case) -> DesignOutcome:
    """The main job for ``case``, computed once per case for the report and the command."""
    return design_case_outcome(case)


def _fmt(value: float | None, scale: float = 1.0, digits: int = 4) -> str:
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "–"
    return f"{value * scale:.{digits}g}"


def optimisation_sections(case: Case) -> list[Section]:
    """Sections of the design report for the optimised design (empty without a target)."""
    if case.requirements.mean_force is None:
        return []
    outcome = outcome_for(case)
    res = outcome.compliance
    req = case.requirements
    sections: list[Section] = []
    rows = [
        ["target mean force", _fmt(req.mean_force, 1e3), "mN"],
        ["tolerance", _fmt(req.mean_force_tolerance, 100), "%"],
        ["time constant max", _fmt(req.time_constant_max), "s"],
        ["detachment notion", req.detachment, "–"],
        ["force margin", _fmt(req.force_margin, 1e3), "mN"],
        ["lift-off margin", _fmt(req.liftoff_margin), "× ω_lift"],
        ["onset margin", _fmt(req.onset_margin), "× ω_onset"],
        ["objective (minimised)", req.objective_label, "–"],
    ]
    for name in ("stiffness", "damping", "speed"):
        bound = getattr(case.bounds, name)
        unit = {"stiffness": "N/m", "damping": "N·s/m", "speed": "rad/s"}[name]
        rows.append(
            [f"{name} bounds", "fixed" if bound is None else f"[{bound[0]:g}, {bound[1]:g}]", unit]
        )
    sections.append(Section("Requirements", [Table(["requirement", "value", "unit"], rows)]))
    if res.status != "optimal":
        reach = ", ".join(f"{k} = {v:.4g}" for k, v in res.reachable.items())
        sections.append(
            Section(
                "Design: infeasible",
                [
                    f"**Status: {res.status}.** {res.message}",
                    f"Binding requirement: {', '.join(res.binding) or '–'}. "
                    f"Reachable (SI): {reach or '–'}.",
                ],
            )
        )
        return sections
    d = res.design
    p = res.predicted
    design_rows = [
        ["stiffness k", _fmt(d["stiffness"]), "N/m"],
        ["damping b", _fmt(d["damping"]), "N·s/m"],
        ["speed ω", _fmt(d["speed"], digits=5), "rad/s"],
        ["speed / lift-off speed", _fmt(d["speed"] / res.window.upper_limit, digits=3), "–"]
        if res.window
        else ["speed window", "–", "–"],
    ]
    blocks: list[Any] = [
        f"**Status: {res.status}.** {res.message}.",
        Table(["design variable", "value", "unit"], design_rows, "The chosen design."),
    ]
    base = outcome.base
    if base is not None:
        if base.ok:
            assert base.thickness is not None and base.length is not None
            assert base.width is not None
            blocks.append(
                Table(
                    ["part", "material", "gauge / t", "L", "w"],
                    [
                        [
                            "base (cantilever sheet)",
                            base.material,
                            f"{base.thickness * 1e6:.0f} µm",
                            f"{base.length * 1e3:.3f} mm",
                            f"{base.width * 1e3:.3f} mm",
                        ]
                    ],
                    "Build table of the aluminium base (TRO 2008 eq. 35 in series with the "
                    "needle's axial stiffness).",
                )
            )
        blocks.append(f"Base sizing: {base.message}")
    sections.append(Section("Chosen design", blocks))
    crow = [
        [
            c.name,
            c.sense,
            _fmt(c.bound),
            _fmt(c.value),
            _fmt(c.margin),
            _fmt(c.multiplier),
            "yes" if c.active else "no",
        ]
        for c in res.constraints
    ]
    sections.append(
        Section(
            "Constraints, margins and multipliers",
            [
                Table(
                    ["constraint", "sense", "bound", "value", "margin", "multiplier", "active"],
                    crow,
                    f"SI units. The multiplier is the objective ({req.objective_label}, N) "
                    "gained per unit relaxation of the bound: what each requirement costs.",
                )
            ],
        )
    )
    v = outcome.verification
    if v is not None and v.static.steady is not None:
        s = v.static.steady
        comp = [
            ["mean force", _fmt(p.mean_force, 1e3), _fmt(s.mean_force, 1e3), "mN"],
            ["ripple (p-p)", _fmt(p.ripple, 1e3), _fmt(s.ripple, 1e3), "mN"],
            [
                "ripple (RMS)",
                _fmt(p.rms_ripple, 1e3),
                _fmt(_simulated_rms(v.static, res.design["speed"]), 1e3),
                "mN",
            ],
            ["min force", _fmt(p.min_force, 1e3), _fmt(s.min_force, 1e3), "mN"],
            ["min compression", _fmt(p.min_compression, 1e6), _fmt(s.min_compression, 1e6), "µm"],
            ["time constant", _fmt(p.time_constant), _fmt(v.static.time_constant), "s"],
        ]
        vblocks: list[Any] = [
            f"**Verified: {'yes' if v.ok else 'NO'}** (hybrid simulation against a static "
            "object from first contact).",
            Table(["metric", "predicted (periodic)", "verified (hybrid)", "unit"], comp),
            Table(
                ["check", "ok", "detail"],
                [[c.name, "yes" if c.ok else "NO", c.detail] for c in v.checks],
            ),
        ]
        vblocks += list(v.notes)
        vblocks.append(_trace_figure(outcome))
        sections.append(Section("Predicted against verified", vblocks))
    if outcome.joint is not None:
        sections.append(
            Section("Joint design: manipulator and base together", _joint_blocks(outcome))
        )
    sections += robust_sections(outcome)  # design.robust_report: robust design, sensitivities
    sections.append(Section("Pareto front: ripple against τ_max", _pareto_blocks(case, res)))
    sections.append(
        Section(
            "Solver diagnostics",
            [
                Table(
                    ["item", "value"],
                    [[k, str(val)] for k, val in res.diagnostics.items() if k != "duals"],
                )
            ],
        )
    )
    return sections


def _simulated_rms(sim: Any, speed: float) -> float | None:
    """RMS ripple of the simulated steady window (trapezoidal rule on the samples)."""
    t, f = np.asarray(sim.t), np.asarray(sim.contact_force)
    if len(t) < 3:
        return None
    sel = t >= t[-1] - 20 * 2 * math.pi / speed
    span = float(t[sel][-1] - t[sel][0])
    mean = float(np.trapezoid(f[sel], t[sel])) / span
    return math.sqrt(float(np.trapezoid((f[sel] - mean) ** 2, t[sel])) / span)


def _trace_figure(outcome: DesignOutcome) -> Figure:
    v = outcome.verification
    assert v is not None
    sim = v.static
    p = outcome.compliance.predicted
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(10, 3.6))
    ax1.plot(sim.t, np.asarray(sim.contact_force) * 1e3, lw=0.6, label="hybrid simulation")
    ax1.axhline(p.mean_force * 1e3, color="k", ls="--", lw=0.8, label="predicted mean")
    ax1.set_xlabel("t [s]")
    ax1.set_ylabel("contact force [mN]")
    ax1.legend(loc="lower right")
    ax1.set_title("from first contact")
    t = np.asarray(sim.t)
    period = 2 * math.pi / outcome.compliance.design["speed"]
    sel = t >= t[-1] - 3 * period
    ax2.plot(t[sel], np.asarray(sim.contact_force)[sel] * 1e3, label="hybrid, last 3 periods")
    for y, lab in ((p.mean_force, "predicted mean"), (p.min_force, "predicted min")):
        ax2.axhline(y * 1e3, ls="--", lw=0.8, label=lab)
    ax2.axhline(p.max_force * 1e3, ls=":", lw=0.8, label="predicted max")
    ax2.set_xlabel("t [s]")
    ax2.legend(fontsize=7)
    ax2.set_title("steady state")
    fig.tight_layout()
    return Figure(
        "design-force-trace",
        fig,
        "Contact force of the chosen design: hybrid simulation (verification) and the "
        "periodic model's prediction.",
    )


def _pareto_blocks(case: Case, res: Any) -> list[Any]:
    """Ripple of the optimum as τ_max varies (the other requirements as given).

    With ``[base]`` each point is also solved by the joint problem (k from the base
    dimensions, the base constraints alongside: ``problems.joint.pareto_front``).
    """
    from centripush.models.periodic import steady_state_function
    from centripush.problems.joint import pareto_front

    req = case.requirements
    base_tau = req.time_constant_max or (
        res.predicted.time_constant if res.predicted is not None else 0.3
    )
    taus = np.geomspace(base_tau / 2, base_tau * 4, 4)
    model = steady_state_function(case)
    front = pareto_front(case, taus, model=model)
    pts = [
        (
            tau,
            comp.status,
            comp.predicted.ripple if comp.ok else math.nan,
            joint.predicted.ripple if joint is not None and joint.ok else math.nan,
            joint.design.get("base_thickness") if joint is not None and joint.ok else None,
        )
        for tau, comp, joint in front
    ]
    fig, ax = plt.subplots(figsize=(5, 3.4))
    xs = [t for t, s, *_ in pts if s == "optimal"]
    ax.plot(xs, [r * 1e3 for _, s, r, *_ in pts if s == "optimal"], "o-", label="k, b, ω")
    if case.base is not None:
        ax.plot(xs, [j * 1e3 for _, s, _, j, _ in pts if s == "optimal"], "s--", mfc="none",
                label="joint (with base)")  # fmt: skip
    if req.time_constant_max is not None and res.predicted is not None:
        ax.plot([req.time_constant_max], [res.predicted.ripple * 1e3], "r*", ms=12, label="design")
    ax.legend()
    ax.set_xscale("log")
    ax.set_xlabel("τ_max [s]")
    ax.set_ylabel("minimum ripple [mN]")
    fig.tight_layout()
    header = ["τ_max [s]", "status", "ripple [mN]"]
    if case.base is not None:
        header += ["joint ripple [mN]", "joint gauge"]
    rows = []
    for t, s, rp, jr, gauge in pts:
        row = [f"{t:.3g}", s, _fmt(rp, 1e3)]
        if case.base is not None:
            row += [_fmt(jr, 1e3), "–" if gauge is None else f"{gauge * 1e6:.0f} µm"]
        rows.append(row)
    return [
        "Each point is a full optimisation with the time-constant bound changed (τ as the "
        "periodic model predicts it): a faster build-up needs a stiffer manipulator and "
        "costs ripple."
        + (
            " The joint problem chooses the base dimensions with k, b and ω; where the base "
            "constraints do not bind, its ripple equals the sequential one."
            if case.base is not None
            else ""
        ),
        Figure("pareto-ripple-tau", fig, "Pareto front: minimum ripple against τ_max."),
        Table(header, rows),
    ]


def _joint_blocks(outcome: DesignOutcome) -> list[Any]:
    """The joint design (k, b, ω and base in one problem) beside the sequential one."""
    joint = outcome.joint
    assert joint is not None
    if not joint.ok:
        return [f"**Joint problem: {joint.status}.** {joint.message}"]
    d = joint.design
    seq = outcome.compliance.design
    base = outcome.base
    rows = [
        ["stiffness k", _fmt(seq["stiffness"]), _fmt(d["stiffness"]), "N/m"],
        ["damping b", _fmt(seq["damping"]), _fmt(d["damping"]), "N·s/m"],
        ["speed ω", _fmt(seq["speed"], digits=6), _fmt(d["speed"], digits=6), "rad/s"],
        [
            f"{outcome.case.requirements.objective_label} (predicted)",
            _fmt(joint.sequential_ripple, 1e3),
            _fmt(getattr(joint.predicted, outcome.case.requirements.objective), 1e3),
            "mN",
        ],
    ]
    if base is not None and base.ok:
        rows += [
            ["base thickness t", _fmt(base.thickness, 1e6), _fmt(d["base_thickness"], 1e6), "µm"],
            ["base length L", _fmt(base.length, 1e3), _fmt(d["base_length"], 1e3), "mm"],
            ["base width w", _fmt(base.width, 1e3), _fmt(d["base_width"], 1e3), "mm"],
            ["manipulator mass", _fmt(base.objective), _fmt(joint.base_mass), "kg"],
        ]
    crow = [
        [c.name, c.sense, _fmt(c.bound), _fmt(c.value), _fmt(c.relative_margin, 100, 3),
         _fmt(c.multiplier), "yes" if c.active else "no"]
        for c in joint.constraints
    ]  # fmt: skip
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
        Table(["quantity", "sequential", "joint", "unit"], rows, "Sequential against joint."),
        Table(
            ["constraint", "sense", "bound", "value", "margin [%]", "multiplier", "active"],
            crow,
            "Constraints of the joint problem (SI). Multipliers are those of the scaled "
            "constraints (objective ripple / F*).",
        ),
        "Gauges solved: "
        + ", ".join(
            f"{t * 1e6:.0f} µm: {st}" + ("" if r is None else f" ({r * 1e3:.4g} mN)")
            for t, st, r in joint.gauges
        ),
    ]
