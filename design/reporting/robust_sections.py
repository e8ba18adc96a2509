"""Design-report sections of robust design and sensitivities (docs/model.md §10).

:func:`robust_sections` is called by ``design.reporting.design_sections.optimisation_sections``:

- a robust design (a case with ``[uncertainty]``): the mode and the retuning rule's
  force, the per-scenario table (values, ω, predicted and verified F̄, ripple and τ,
  verified or not), the worst case, the yield with its Wilson 95 % interval, and a
  figure of F̄, ripple and the retuned ω across the first uncertain key (μ where it is
  uncertain) on the periodic model;
- :func:`robust_summary_text`, :func:`robust_constraint_blocks` and
  :func:`robust_pareto_blocks` take the place of the nominal summary note, constraint
  table and Pareto front in a robust report: the requirement rows at every scenario,
  and the worst-case ripple of the robust optimum against τ_max;
- a nominal design: the sensitivities of F̄, ripple and τ to μ, μ_s, M, m_e r, k, b, ω
  and the range of μ over which the design meets the force band and τ;
  :func:`fragility_text`, the same ranges (μ and the platform mass) in one sentence for
  the report's summary and the ``optimise`` text, with the pointer to robust design when
  the design is fragile (``problems.sensitivity.Sensitivities.fragile``).

What is solved for them (the sweep, the robust Pareto front, each scenario's speed
window) comes from :func:`centripush.problems.workflow.report_inputs.report_inputs`.
"""

from __future__ import annotations

import math
from typing import Any

import matplotlib.figure

from centripush.design.reporting.kit import (
    Figure,
    Section,
    Table,
    display_unit,
    label,
    quantity,
    subplots,
    tau_quantity,
)
from centripush.design.reporting.pareto_sections import base_gauge
from centripush.models.display import scaled
from centripush.models.parameters import Requirements
from centripush.problems.compliance import SpeedWindow
from centripush.problems.requirements import metric_rows, speed_rows
from centripush.problems.robust import RobustResult
from centripush.problems.sensitivity import (
    FRICTION_CALIBRATION_WIDTH,
    PARAMETERS,
    ParameterRange,
    Sensitivities,
)
from centripush.problems.workflow.outcome import DesignOutcome
from centripush.problems.workflow.report_inputs import RobustParetoFront, RobustSweep

__all__ = [
    "SCENARIO_HEADERS",
    "fragility_text",
    "robust_constraint_blocks",
    "robust_pareto_blocks",
    "robust_sections",
    "robust_summary_text",
    "scenario_table",
    "yield_sentence",
]


def _fmt(value: float | None, scale: float = 1.0, digits: int = 4) -> str:
    if value is None or not math.isfinite(value):
        return "–"
    return f"{value * scale:.{digits}g}"


def robust_sections(outcome: DesignOutcome, sweep: RobustSweep | None) -> list[Section]:
    """The robust-design section (with ``sweep``, the design across its first uncertain
    key, :func:`~centripush.problems.workflow.report_inputs.sweep_of`), or the
    sensitivities section of a nominal design."""
    if outcome.robust is not None:
        return [_robust_section(outcome, outcome.robust, sweep)]
    if outcome.sensitivities is not None:
        return [_sensitivity_section(outcome.sensitivities)]
    return []


def _values(values: dict[str, float]) -> str:
    return ", ".join(f"{k} = {v:.4g}" for k, v in values.items())


#: the columns of the scenario table (report and ``optimise`` text)
SCENARIO_HEADERS = (
    "scenario",
    "ω [rad/s]",
    label("F̄ pred", "N"),
    label("F̄ sim", "N"),
    label("ripple pred", "N"),
    label("ripple sim", "N"),
    label("τ pred", "s"),
    label("τ sim", "s"),
    "verified",
)


def scenario_table(r: RobustResult) -> tuple[list[str], list[list[str]]]:
    """The headers and rows of the per-scenario table of a robust design: values (the
    worst marked), ω, predicted (periodic) and verified (hybrid simulation) F̄, ripple
    and τ, and whether the scenario verified ("–" when not simulated)."""
    rows = []
    for i, s in enumerate(r.scenarios):
        p = s.predicted
        v = s.verification
        sim = None if v is None else v.static
        st = None if sim is None else sim.steady
        rows.append(
            [
                _values(s.values) + (" (worst)" if i == r.worst else ""),
                _fmt(s.speed, digits=5),
                quantity(p.mean_force, "N", unit=False),
                quantity(None if st is None else st.mean_force, "N", unit=False),
                quantity(p.ripple, "N", unit=False),
                quantity(None if st is None else st.ripple, "N", unit=False),
                tau_quantity(p, unit=False),
                tau_quantity(sim, unit=False),
                "–" if v is None else ("yes" if v.ok else "NO"),
            ]
        )
    return list(SCENARIO_HEADERS), rows


def yield_sentence(r: RobustResult) -> str | None:
    """The yield in words (met of drawn, %, Wilson 95 % interval, failures), or None."""
    if r.yield_ is None:
        return None
    y = r.yield_
    fails = ", ".join(f"{k}: {n}" for k, n in y.failures.items()) or "none"
    return (
        f"Yield: {y.met} of {y.draws} seeded draws meet every requirement on the periodic "
        f"model ({100 * y.value:.1f} %, Wilson 95 % interval {100 * y.low:.1f}–"
        f"{100 * y.high:.1f} %); failures by first failed requirement: {fails}."
    )


def _robust_section(outcome: DesignOutcome, r: RobustResult, sweep: RobustSweep | None) -> Section:
    case = outcome.case
    assert case.uncertainty is not None
    spread = "; ".join(
        f"{v.key} in [{v.box[0]:.4g}, {v.box[1]:.4g}]"
        + (f" (normal, mean {v.mean:.4g}, std {v.std:.3g})" if v.spread == "normal" else "")
        for v in case.uncertainty.values
    )
    blocks: list[Any] = [
        f"**Robust design ({r.mode}), status {r.status}.** {r.message}. Uncertainty: {spread}."
    ]
    if not r.ok:
        blocks.append(
            f"Binding: {r.binding.get('requirement')} at {r.binding.get('scenario')}. Widest "
            f"feasible box: {r.feasible_box} ({_fmt(r.feasible_scale, digits=3)} × the given "
            "half-widths)."
        )
        return Section("Robust design", blocks)
    if r.mode == "retune":
        blocks.append(
            f"k and b are shared; at each scenario the motor speed is retuned until the mean "
            f"force reads {quantity(r.retune_force, 'N')} (the retuning rule; the optimiser "
            "chose this force within the band)."
        )
    else:
        blocks.append("k, b and the motor speed are shared by every scenario.")
    headers, rows = scenario_table(r)
    blocks.append(
        Table(
            headers,
            rows,
            f"The {len(r.scenarios)} scenarios used (of {r.candidates} candidates: the centre "
            "and the corners of the box), chosen by the ones that bind; predicted by the "
            "periodic model, verified by hybrid simulation against a static object.",
        )
    )
    worst = r.scenarios[r.worst] if r.worst is not None else None
    if worst is not None:
        blocks.append(
            f"Worst case: {case.requirements.objective_label} {quantity(worst.objective, 'N')} "
            f"at {_values(worst.values)}."
        )
    sentence = yield_sentence(r)
    if sentence is not None:
        blocks.append(sentence)
    assert sweep is not None
    blocks.append(_sweep_figure(outcome, r, sweep))
    return Section("Robust design", blocks)


def _sweep_figure(outcome: DesignOutcome, r: RobustResult, sweep: RobustSweep) -> Figure:
    """F̄, ripple and ω across the first uncertain key (μ where uncertain)."""
    case = outcome.case
    assert case.requirements.mean_force is not None
    key = sweep.key
    xs = sweep.values
    fbar = [scaled(v, "force") for v in sweep.mean_force]
    ripple = [scaled(v, "force") for v in sweep.ripple]
    fixed = [scaled(v, "force") for v in sweep.fixed_mean_force]
    speeds = list(sweep.speeds)
    # three panels, not twin axes: the ripple and the force without retuning are both
    # near-linear in the key and drew on top of each other on a shared panel
    fig, (ax1, ax3, ax2) = subplots(1, 3, figsize=(12, 4.0))
    ax1.plot(xs, fbar, "o-", ms=3, label="F̄ (periodic model)")
    if fixed:
        ax1.plot(xs, fixed, ":", color="0.35", lw=1.2, label="F̄ without retuning (centre ω)")
    target = scaled(case.requirements.mean_force, "force")
    tol = case.requirements.mean_force_tolerance
    ax1.axhspan(target * (1 - tol), target * (1 + tol), color="0.9", label="force band")
    ax1.set_xlabel(key)
    ax1.set_ylabel(label("mean force F̄", "N"))
    ax1.legend(fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.2), frameon=False)
    ax3.plot(xs, ripple, "s-", ms=3, color="C3")
    ax3.set_xlabel(key)
    ax3.set_ylabel(label("ripple (peak to peak)", "N"))
    for ax in (ax1, ax3, ax2):
        for used in r.scenarios:
            ax.axvline(used.values[key], color="0.6", lw=0.6, ls=":")
    ax2.plot(xs, speeds, "o-", ms=3)
    ax2.set_xlabel(key)
    ax2.set_ylabel("speed ω [rad/s]")
    ax2.set_title("retuned ω" if r.mode == "retune" else "fixed ω")
    fig.tight_layout()
    return Figure(
        "robust-sweep",
        fig,
        f"Mean force and ripple of the robust design across {key} (other uncertain values "
        "at their centre), with the motor speed of each point "
        + ("(retuned to the design's force)" if r.mode == "retune" else "(fixed)")
        + "; dotted lines: the scenarios used.",
    )


def _ends(r: ParameterRange, show: Any) -> str:
    """``[low, high]`` with ``show`` formatting; an end the search did not close gets ≤/≥."""
    low = ("≤ " if r.binding_low is None else "") + show(r.low)
    high = ("≥ " if r.binding_high is None else "") + show(r.high)
    return f"[{low}, {high}]"


def fragility_text(s: Sensitivities, req: Requirements) -> str:
    """The summary's sentence on how far μ (and the platform mass) may move with k, b, ω
    unchanged while the design still meets the force band of ``req`` (and τ <= τ_max
    when it bounds τ) on the periodic model (``problems.sensitivity``) and, for a
    fragile design, the pointer to robust design."""
    fr, mr = s.friction, s.mass
    half = FRICTION_CALIBRATION_WIDTH / 2
    held = (
        f"its force band ({quantity(req.mean_force, 'N')} ± {100 * req.mean_force_tolerance:g} %)"
    )
    if req.time_constant_max is not None:
        held += f" and τ ≤ {quantity(req.time_constant_max, 's')}"
    pointer = (
        "consider a robust design (docs/robust-design.md): an `[uncertainty]` table over "
        '`platform.friction` and `requirements.robust = "retune"`.'
    )
    if not fr.met:
        return (
            f"Fragile: with k, b, ω unchanged the periodic model misses {held} already at "
            f"the design's μ = {fr.nominal:.4g} ({fr.binding_low} fails); {pointer}"
        )
    text = (
        f"Holds {held} for μ in {_ends(fr, lambda v: f'{v:.3f}')} "
        f"(Δμ = {fr.width:.2g}: {fr.low - fr.nominal:+.2g} / {fr.high - fr.nominal:+.2g} "
        f"about the design's μ = {fr.nominal:.4g}) and for a platform mass M in "
        f"{_ends(mr, lambda v: quantity(v, 'kg', 4, unit=False))} {display_unit('kg')}, "
        "with k, b, ω unchanged (periodic model)."
    )
    if not s.fragile:
        return text + f" That covers μ = {fr.nominal:.4g} ± {half:g}, what a tilt test calibrates."
    short = fr.short_sides(half)
    edges = [
        f"{word} μ = {edge:.3f} {row} fails"
        for side, word, edge, row in (
            ("low", "below", fr.low, fr.binding_low),
            ("high", "above", fr.high, fr.binding_high),
        )
        if side in short
    ]
    return text + (
        f" Fragile: a tilt test calibrates μ to about ± {half:g}, and the design does not "
        f"hold over μ = {fr.nominal:.4g} ± {half:g} ({'; '.join(edges)}); {pointer}"
    )


def _sensitivity_section(s: Sensitivities) -> Section:
    units = {"mean_force": "N", "ripple": "N", "time_constant": "s"}
    rows = []
    for name, (key, unit) in PARAMETERS.items():
        if name not in s.derivatives["mean_force"]:
            continue
        value = s.values.get(name, s.values.get("friction"))
        rows.append(
            [
                f"{name} ({key})",
                _fmt(value),
                unit,
                *(_fmt(s.derivatives[m][name], digits=4) for m in units),
            ]
        )
    fr = s.friction
    text = (
        f"The design meets the force band and τ ≤ τ_max on the periodic model for μ in "
        f"[{fr.low:.5g}, {fr.high:.5g}] (k, b, ω unchanged; μ_s shifted with μ): "
        f"Δμ = {fr.delta:.3g} either way; below, {fr.binding_low or '–'} fails, above, "
        f"{fr.binding_high or '–'} fails."
    )
    return Section(
        "Sensitivities of the design",
        [
            Table(
                ["parameter", "value", "unit", "dF̄ [N/unit]", "d ripple [N/unit]", "dτ [s/unit]"],
                rows,
                "Derivatives of the periodic model at the design (implicit-function "
                "theorem, exact for the orbit's mode sequence), per unit of each parameter.",
            ),
            text,
        ],
    )


def _spread(outcome: DesignOutcome) -> str:
    unc = outcome.case.uncertainty
    assert unc is not None
    return "; ".join(f"{v.key} in [{v.box[0]:.4g}, {v.box[1]:.4g}]" for v in unc.values)


def robust_summary_text(outcome: DesignOutcome) -> str:
    """The summary's note on a robust design: which scenario the tables show, how many
    scenarios verified, the worst case and the yield (one paragraph)."""
    r = outcome.robust
    assert r is not None and r.ok
    centre = r.scenarios[0]
    n_ok = sum(1 for s in r.scenarios if s.verification is not None and s.verification.ok)
    text = (
        f"**Robust design ({r.mode})** over {_spread(outcome)}: k and b are shared by "
        f"{len(r.scenarios)} scenarios"
        + (", the motor speed retuned per scenario" if r.mode == "retune" else "")
        + f"; {n_ok} of {len(r.scenarios)} verified by hybrid simulation. The tables below "
        f"show the centre scenario ({_values(centre.values)}, ω = {centre.speed:.2f} rad/s); "
        "every scenario is in *Robust design*."
    )
    if r.worst is not None:
        w = r.scenarios[r.worst]
        text += (
            f" Worst case: {outcome.case.requirements.objective_label} "
            f"{quantity(w.objective, 'N')} at {_values(w.values)}."
        )
    if r.yield_ is not None:
        y = r.yield_
        text += f" Yield {100 * y.value:.1f} % ({100 * y.low:.1f}–{100 * y.high:.1f} %)."
    return text


def robust_constraint_blocks(outcome: DesignOutcome, windows: tuple[SpeedWindow, ...]) -> list[Any]:
    """The requirement rows of a robust design at every scenario (the user's requirements
    on the predicted orbit at the scenario's ω, with its speed window of ``windows``),
    least margin marked per scenario."""
    r = outcome.robust
    assert r is not None and r.ok
    req = outcome.case.requirements
    rows = []
    for i, (s, window) in enumerate(zip(r.scenarios, windows, strict=True)):
        reqs = metric_rows(
            req, s.predicted, time_constant=s.predicted.time_constant,
            tolerance=req.mean_force_tolerance,
            time_constant_below=s.predicted.time_constant_below,
        ) + speed_rows(s.speed, window.low, window.high)  # fmt: skip
        least = min(range(len(reqs)), key=lambda j: float(reqs[j].margin) / reqs[j].scale)
        for j, row in enumerate(reqs):
            unit = row.unit
            rows.append(
                [
                    _values(s.values) + (" (worst)" if i == r.worst else "") if j == 0 else "",
                    row.name,
                    row.sense,
                    quantity(row.bound, unit, unit=False),
                    quantity(float(row.value), unit, unit=False),
                    quantity(float(row.margin), unit, unit=False),
                    display_unit(unit),
                    "yes" if j == least else "",
                ]
            )
    return [
        "A robust design has no single constraint set: every requirement holds at every "
        "scenario of one problem. Below, each scenario's rows on the periodic prediction at "
        "its own ω, against the requirements as given (the scenario problem holds the "
        "force band narrower by the verification's share and the τ bound calibrated by the "
        "simulation, see the diagnostics). The robust solver does not report multipliers.",
        Table(
            ["scenario", "requirement", "sense", "bound", "value", "margin", "unit", "least"],
            rows,
            "Bounds, values and margins in the unit of the row; *least*: the row with the "
            "smallest margin (relative to its scale) of the scenario.",
        ),
    ]


def robust_pareto_blocks(outcome: DesignOutcome, front: RobustParetoFront) -> list[Any]:
    """The worst-case ripple of the robust optimum against τ_max (the other requirements
    and the uncertainty as given), as
    :func:`~centripush.problems.workflow.report_inputs.robust_pareto_of` solved it: each
    point other than the chosen design one robust optimisation (not verified), its τ
    bound scaled by the chosen design's calibration (``front.ratio``)."""
    r = outcome.robust
    assert r is not None and r.ok
    req = outcome.case.requirements
    user_tau = req.time_constant_max
    ratio = front.ratio
    pts = [(pt.time_constant_max, pt.robust, base_gauge(pt.base)) for pt in front.points]
    fig = matplotlib.figure.Figure(figsize=(5.5, 3.6))
    ax = fig.add_subplot()
    good = [(t, p) for t, p, _ in pts if p.ok and p.worst_objective is not None]
    xs = [scaled(t, "time") for t, _ in good]
    worst = [scaled(float(p.worst_objective or math.nan), "force") for _, p in good]
    shared = "k, b shared, ω per scenario" if r.mode == "retune" else "k, b and ω shared"
    ax.plot(xs, worst, "o-", label=f"robust: {shared}")
    if user_tau is not None and r.worst_objective is not None:
        chosen = [scaled(r.worst_objective, "force")]
        ax.plot([scaled(user_tau, "time")], chosen, "r*", ms=12, label="chosen design")
    ax.legend()
    ax.set_xscale("log")
    ax.set_xticks(xs, [f"{x:.0f}" for x in xs])
    ax.minorticks_off()
    ax.set_xlabel(label("τ_max", "s"))
    ax.set_ylabel(label(f"worst-case {req.objective_label}", "N"))
    ax.grid(alpha=0.3)
    fig.tight_layout()
    rows = []
    for t, p, gauge in pts:
        speeds = [s.speed for s in p.scenarios] if p.ok else []
        rows.append(
            [
                quantity(t, "s", 3, unit=False),
                p.status.value,
                quantity(p.worst_objective if p.ok else None, "N", unit=False),
                quantity(p.design.get("stiffness") if p.ok else None, "N/m", unit=False),
                f"{min(speeds):.2f} … {max(speeds):.2f}" if speeds else "–",
                str(len(p.scenarios)) if p.ok else "–",
                gauge,
            ]
        )
    calibrated = (
        f" The τ bound of every point is τ_max × {ratio:.4f}, the chosen design's "
        "calibration by the simulation."
        if ratio != 1.0
        else ""
    )
    return [
        f"Each point is a robust optimisation over {_spread(outcome)} with the "
        "time-constant bound changed: the worst scenario's ripple against τ_max. The point "
        "at the required τ_max is the chosen design; the others are predicted by the "
        "periodic model and not verified." + calibrated,
        Figure(
            "pareto-ripple-tau",
            fig,
            f"Pareto front of the robust design: worst-case {req.objective_label} against τ_max.",
        ),
        Table(
            [
                label("τ_max", "s"),
                "status",
                label(f"worst {req.objective_label}", "N"),
                "k [N/m]",
                "ω range [rad/s]",
                "scenarios",
                "base gauge",
            ],
            rows,
        ),
    ]
