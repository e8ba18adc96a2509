"""Design-report section of a planar case: the robot as built (docs/model.md §12).

:func:`planar_sections` shows the design of a planar case's 1-D reduction pushed on the
planar model (``DesignOutcome.planar``) against the 1-D prediction and verification,
with the top view of the robot; nothing for a 1-D case.
"""

from __future__ import annotations

import math

from centripush.design.reporting.figures import robot_figure
from centripush.design.reporting.kit import (
    Figure,
    Section,
    Table,
    display_unit,
    quantity,
    tau_quantity,
)
from centripush.models.planar import SUPPORT_NAMES
from centripush.problems.workflow.report_inputs import ReportInputs

__all__ = ["planar_sections"]


def planar_sections(inputs: ReportInputs) -> list[Section]:
    """For a planar case (designed on its 1-D reduction): the design pushed on the
    planar model against the 1-D prediction and verification (mean force, ripple, τ),
    the heading drift and tip slide per second of the push, the least support loads,
    and the top view of the robot with the push's trajectory.  Nothing for a 1-D case."""
    planar, outcome = inputs.planar, inputs.outcome
    if planar is None or outcome is None:
        return []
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
