"""Design-report sections of robust design and sensitivities (docs/model.md §10).

:func:`robust_sections` is called by ``design.design_report.optimisation_sections``:

- a robust design (a case with ``[uncertainty]``): the mode and the retuning rule's
  force, the per-scenario table (values, ω, predicted and verified F̄, ripple and τ,
  verified or not), the worst case, the yield with its Wilson 95 % interval, and a
  figure of F̄, ripple and the retuned ω across the first uncertain key (μ where it is
  uncertain) on the periodic model;
- a nominal design: the sensitivities of F̄, ripple and τ to μ, μ_s, M, m_e r, k, b, ω
  and the range of μ over which the design meets the force band and τ.
"""

from __future__ import annotations

import math
from typing import Any

import matplotlib.pyplot as plt
import numpy as np

from centripush.design.report_kit import Figure, Section, Table
from centripush.design.workflow import DesignOutcome
from centripush.models.parameters import replace_dotted
from centripush.models.periodic import steady_state_function
from centripush.problems.compliance import solve_safely, speed_window
from centripush.problems.robust import RobustResult, retune_speed
from centripush.problems.sensitivity import PARAMETERS, Sensitivities

__all__ = ["SCENARIO_HEADERS", "robust_sections", "scenario_table", "yield_sentence"]

#: points of the sweep in the robust figure
SWEEP_POINTS = 17


def _fmt(value: float | None, scale: float = 1.0, digits: int = 4) -> str:
    if value is None or not math.isfinite(value):
        return "–"
    return f"{value * scale:.{digits}g}"


def robust_sections(outcome: DesignOutcome) -> list[Section]:
    """The robust-design section, or the sensitivities section of a nominal design."""
    if outcome.robust is not None:
        return [_robust_section(outcome, outcome.robust)]
    if outcome.sensitivities is not None:
        return [_sensitivity_section(outcome.sensitivities)]
    return []


def _values(values: dict[str, float]) -> str:
    return ", ".join(f"{k} = {v:.4g}" for k, v in values.items())


#: the columns of the scenario table (report and ``optimise`` text)
SCENARIO_HEADERS = (
    "scenario",
    "ω [rad/s]",
    "F̄ pred [mN]",
    "F̄ sim [mN]",
    "ripple pred [mN]",
    "ripple sim [mN]",
    "τ pred [s]",
    "τ sim [s]",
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
                _fmt(p.mean_force, 1e3),
                _fmt(None if st is None else st.mean_force, 1e3),
                _fmt(p.ripple, 1e3),
                _fmt(None if st is None else st.ripple, 1e3),
                _fmt(p.time_constant),
                _fmt(None if sim is None else sim.time_constant),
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


def _robust_section(outcome: DesignOutcome, r: RobustResult) -> Section:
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
            f"force reads {_fmt(r.retune_force, 1e3)} mN (the retuning rule; the optimiser "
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
            f"Worst case: {case.requirements.objective_label} {_fmt(worst.objective, 1e3)} mN "
            f"at {_values(worst.values)}."
        )
    sentence = yield_sentence(r)
    if sentence is not None:
        blocks.append(sentence)
    blocks.append(_sweep_figure(outcome, r))
    return Section("Robust design", blocks)


def _sweep_figure(outcome: DesignOutcome, r: RobustResult) -> Figure:
    """F̄, ripple and ω across the first uncertain key (μ where uncertain)."""
    case = outcome.case
    assert case.uncertainty is not None and case.requirements.mean_force is not None
    keys = case.uncertainty.keys
    key = "platform.friction" if "platform.friction" in keys else keys[0]
    unc = next(v for v in case.uncertainty.values if v.key == key)
    centre = {v.key: v.centre for v in case.uncertainty.values}
    lo, hi = unc.box
    xs = np.linspace(lo, hi, SWEEP_POINTS)
    k, b = r.design["stiffness"], r.design["damping"]
    aim = r.retune_force if r.retune_force is not None else case.requirements.mean_force
    model = steady_state_function(replace_dotted(case, {**centre}))
    fbar, ripple, speeds, fixed = [], [], [], []
    w = r.design["speed"]
    for x in xs:
        sc = replace_dotted(case, {**centre, key: float(x)})
        m = model.for_case(sc)
        if r.mode == "retune":
            w, _, _ = retune_speed(m, k, b, aim, speed_window(sc), w)
        res = solve_safely(m, k, b, w)
        if r.mode == "retune":
            at_centre = solve_safely(m, k, b, r.design["speed"])
            fixed.append(at_centre.mean_force * 1e3 if at_centre.ok else math.nan)
        ok = res.status == "ok"
        fbar.append(res.mean_force * 1e3 if ok else math.nan)
        ripple.append(res.ripple * 1e3 if ok else math.nan)
        speeds.append(w)
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(10, 3.6))
    ax1.plot(xs, fbar, "o-", ms=3, label="F̄ (periodic model)")
    if fixed:
        ax1.plot(xs, fixed, "-", color="0.5", lw=0.8, label="F̄ without retuning (centre ω)")
    target = case.requirements.mean_force * 1e3
    tol = case.requirements.mean_force_tolerance
    ax1.axhspan(target * (1 - tol), target * (1 + tol), color="0.9", label="force band")
    ax1.set_xlabel(key)
    ax1.set_ylabel("mean force F̄ [mN]")
    ax1b = ax1.twinx()
    ax1b.plot(xs, ripple, "s--", ms=3, color="C3", label="ripple")
    ax1b.set_ylabel("ripple (peak to peak) [mN]", color="C3")
    ax1.legend(loc="lower left", fontsize=7)
    for s in r.scenarios:
        ax1.axvline(s.values[key], color="0.6", lw=0.6, ls=":")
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
