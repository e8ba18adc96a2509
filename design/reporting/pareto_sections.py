"""Design-report blocks of the Pareto front and the joint design (docs/model.md §7, §8).

:func:`pareto_blocks` draws and tables the nominal Pareto front of ripple against τ_max
that :func:`centripush.problems.workflow.report_inputs.pareto_of` solved (each point's
base gauge, the joint optimum with ``[base]``); :func:`joint_blocks` shows the joint
design (k, b, ω and base in one problem) beside the sequential one and says which to
build.  Both are called by ``design.reporting.design_sections.optimisation_sections``.
"""

from __future__ import annotations

import math
from typing import Any

import matplotlib.figure

from centripush.design.reporting.kit import Figure, Table, display_unit, label, quantity
from centripush.problems.base_sizing import BaseSizingResult
from centripush.problems.workflow.outcome import DesignOutcome
from centripush.problems.workflow.report_inputs import ParetoFront

__all__ = ["JOINT_GAIN", "base_gauge", "joint_blocks", "pareto_blocks"]


def base_gauge(base: BaseSizingResult | None) -> str:
    """A sized base's gauge, or why none can be built ("–": no ``[base]``)."""
    if base is None:
        return "–"
    if not base.ok:
        return f"not buildable ({base.status.value})"
    return quantity(base.thickness, "m", 3)


def pareto_blocks(outcome: DesignOutcome, front: ParetoFront) -> list[Any]:
    """Ripple of the optimum as τ_max varies (the other requirements as given), as
    :func:`~centripush.problems.workflow.report_inputs.pareto_of` solved it: the points
    optimised with the chosen design's calibration (``front.ratio``), the point at the
    user's τ_max the chosen design itself (and its base); each point's base gauge and,
    with ``[base]``, the joint optimum.
    """
    case = outcome.case
    res = outcome.compliance
    user_tau = case.requirements.time_constant_max
    ratio = front.ratio
    pts = [
        (
            pt.time_constant_max,
            pt.compliance,
            pt.joint.predicted.ripple if pt.joint is not None and pt.joint.ok else math.nan,
            pt.joint.design.get("base_thickness") if pt.joint is not None and pt.joint.ok else None,
            base_gauge(pt.base),
        )
        for pt in front.points
    ]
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


def which_to_build(outcome: DesignOutcome) -> str:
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


def joint_blocks(outcome: DesignOutcome) -> list[Any]:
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
        which_to_build(outcome),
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
