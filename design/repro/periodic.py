"""Reproduction topic: the periodic forced response (paper Eq. 4–6, Fig. 8; TRO 2008 Fig. 15, 11).

Parameter sets: the bundled cases ``needle-fig9`` (paper Fig. 8–9: M = 0.1 kg, μ = 0.4,
b = 0.1 N·s/m, ω = 900 rad/s, l0 = 15 mm) and ``tro2008-soft`` (TRO 2008: M = 0.12 kg,
k = 150 N/m, b = 0.01 N·s/m).  The linear model of Eq. 4 takes the mean force as an
input: it is given the exact orbit's F̄ at each point, so the two differ only by what
the linear model leaves out (stick phases, friction modulated by N(θ)).
"""

from __future__ import annotations

import math

import matplotlib.figure
import numpy as np

from design.case import bundled_case, load_case
from design.report_kit import Figure, Section, Table
from models.harmonic import linear_response
from models.parameters import Case, replace_dotted
from models.periodic import critical_stiffness, steady_state_function

#: TRO 2008 Fig. 15, mean force read off the plot: (ω [rad/s], F̄ [N])
TRO_MEAN_FORCE: tuple[tuple[float, float], ...] = ((885.0, 0.010), (947.0, 0.030), (1055.0, 0.080))
#: TRO 2008 Fig. 11: critical stiffness at 900 rad/s (geometric detachment) [N/m]
TRO_CRITICAL_STIFFNESS = (900.0, 980.0)


def _with(case: Case, **values: float) -> Case:
    return replace_dotted(case, {k.replace("__", "."): v for k, v in values.items()})


def _fig8(case: Case) -> tuple[matplotlib.figure.Figure, Table]:
    model = steady_state_function(case)
    b, w = case.manipulator.damping, case.actuator.speed
    l0 = case.manipulator.natural_length or 15e-3
    ks = np.geomspace(20.0, 3e5, 60)
    lin_lhs, exact_lhs, fbars = [], [], []
    fbar_last = None
    for k in ks:
        res = model.solve(float(k), b, w)
        if res.status == "ok" and res.mean_force is not None:
            fbar_last = res.mean_force
            exact_lhs.append(l0 - float(res.min_compression or 0.0))
        else:
            exact_lhs.append(math.nan)
        fbar = fbar_last if fbar_last is not None else 0.0
        fbars.append(fbar)
        lin = linear_response(_with(case, manipulator__stiffness=float(k)), fbar)
        lin_lhs.append(lin.eq5_lhs)
    fig = matplotlib.figure.Figure(figsize=(6.0, 3.8))
    ax = fig.add_subplot()
    ax.semilogx(ks, np.array(lin_lhs) * 1e3, label="linear Eq. 4–5: A0 + B (F̄ from the orbit)")
    ax.semilogx(ks, np.array(exact_lhs) * 1e3, "o", ms=3, label="exact orbit: l0 − min δ")
    ax.axhline(l0 * 1e3, color="0.4", ls="--", lw=0.8, label="l0 = 15 mm")
    ax.axvline(case.total_mass * w**2, color="0.6", ls=":", lw=0.8, label="k = M_t ω²")
    ax.set_xlabel("stiffness k [N/m]")
    ax.set_ylabel("A0 + B [mm]")
    ax.set_title(f"Fig. 8: left side of Eq. 5 at ω = {w:.0f} rad/s")
    ax.legend(fontsize=7)
    rows = []
    for k in (50.0, 100.0, 300.0, 1000.0, 3000.0):
        res = model.solve(k, b, w)
        if res.status != "ok" or res.mean_force is None:
            rows.append([f"{k:g}", res.status, "", "", "", ""])
            continue
        lin = linear_response(_with(case, manipulator__stiffness=k), res.mean_force)
        assert res.ripple is not None and res.min_force is not None
        rows.append(
            [
                f"{k:g}",
                f"{res.mean_force * 1e3:.3f}",
                f"{res.ripple * 1e3:.3f}",
                f"{lin.ripple * 1e3:.3f}",
                f"{res.min_force * 1e3:.3f}",
                f"{lin.min_force * 1e3:.3f}",
            ]
        )
    table = Table(
        ["k [N/m]", "F̄ exact [mN]", "ripple exact [mN]", "ripple linear [mN]",
         "min F exact [mN]", "min F linear [mN]"],
        rows,
        f"Linear Eq. 4–6 (given the exact F̄) against the exact orbit, ω = {w:.0f} rad/s, "
        f"b = {b:g} N s/m.",
    )  # fmt: skip
    return fig, table


def _curve(case: Case, ws: np.ndarray) -> list[float]:
    model = steady_state_function(case)
    k, b = case.manipulator.stiffness, case.manipulator.damping
    out = []
    for w in ws:
        res = model.solve(k, b, float(w))
        out.append(res.mean_force if res.status == "ok" and res.mean_force else math.nan)
    return out


def _mean_force_vs_speed(case: Case, light: Case) -> tuple[matplotlib.figure.Figure, Table]:
    k, b = case.manipulator.stiffness, case.manipulator.damping
    ws = np.linspace(860.0, 1120.0, 27)
    fig = matplotlib.figure.Figure(figsize=(6.0, 3.8))
    ax = fig.add_subplot()
    ax.plot(ws, np.array(_curve(case, ws)) * 1e3, label=f"exact orbit, M = {case.platform.mass} kg")
    ax.plot(
        ws,
        np.array(_curve(light, ws)) * 1e3,
        "--",
        label=f"exact orbit, M = {light.platform.mass} kg",
    )
    w_p, f_p = np.array(TRO_MEAN_FORCE).T
    ax.plot(w_p, f_p * 1e3, "s", color="C3", label="TRO 2008 Fig. 15 (read off)")
    ax.set_xlabel("actuation speed ω [rad/s]")
    ax.set_ylabel("mean force F̄ [mN]")
    ax.set_title(f"Mean force vs ω (k = {k:g} N/m, b = {b:g} N s/m, M = {case.platform.mass} kg)")
    ax.legend(fontsize=8)
    rows = []
    w_tro = np.array([w for w, _ in TRO_MEAN_FORCE])
    heavy, lite = _curve(case, w_tro), _curve(light, w_tro)
    for (w, f), g1, g2 in zip(TRO_MEAN_FORCE, heavy, lite, strict=True):
        rows.append([f"{w:.0f}", f"{f * 1e3:.0f}", f"{g1 * 1e3:.2f}", f"{g2 * 1e3:.2f}"])
    return fig, Table(
        ["ω [rad/s]", "TRO 2008 [mN]", f"orbit, M = {case.platform.mass} kg [mN]",
         f"orbit, M = {light.platform.mass} kg [mN]"],
        rows,
        "Mean force against TRO 2008 Fig. 15 (k = 150 N/m, b = 0.01 N s/m; case tro2008-soft "
        "and the same manipulator on the 0.1 kg platform of paper-platform). With TRO 2008's "
        "stated M = 0.12 kg and μ = 0.4 the onset moves up and the forces fall well short; "
        "the 0.1 kg platform comes close to the figure.",
    )  # fmt: skip


def _critical_vs_speed(case: Case) -> tuple[matplotlib.figure.Figure, Table]:
    ws = np.linspace(880.0, 1100.0, 7)
    kf, kg = [], []
    for w in ws:
        c = _with(case, actuator__speed=float(w))
        kf.append(critical_stiffness(c, "force"))
        kg.append(critical_stiffness(c, "geometric"))
    fig = matplotlib.figure.Figure(figsize=(6.0, 3.8))
    ax = fig.add_subplot()
    ax.plot(ws, kf, "-o", ms=3, label="force notion (min F_c = 0)")
    ax.plot(ws, kg, "-s", ms=3, label="geometric notion (min δ = 0)")
    ax.plot(*TRO_CRITICAL_STIFFNESS, "D", color="C3", label="TRO 2008 Fig. 11")
    ax.set_xlabel("actuation speed ω [rad/s]")
    ax.set_ylabel("critical stiffness k_c [N/m]")
    ax.set_title(f"k_c vs ω (b = {case.manipulator.damping:g} N s/m)")
    ax.legend(fontsize=8)
    c900 = _with(case, actuator__speed=900.0)
    k900 = critical_stiffness(c900, "geometric")
    rows = [
        ["900", f"{TRO_CRITICAL_STIFFNESS[1]:.0f}", f"{k900:.0f}",
         f"{critical_stiffness(c900, 'force'):.0f}"],
    ]  # fmt: skip
    return fig, Table(
        ["ω [rad/s]", "TRO 2008 k_c [N/m]", "geometric k_c [N/m]", "force k_c [N/m]"],
        rows,
        "Critical stiffness at 900 rad/s, b = 0.01 N s/m on the 0.1 kg platform (with the "
        "stated 0.12 kg the platform barely pushes at 900 rad/s).",
    )


def _ripple_table(case: Case) -> Table:
    model = steady_state_function(case)
    w = case.actuator.speed
    bs = (0.01, 0.1, 0.5)
    rows = []
    for k in (50.0, 100.0, 300.0, 1000.0, 3000.0):
        row = [f"{k:g}"]
        for b in bs:
            res = model.solve(k, b, w)
            if res.status == "ok" and res.ripple is not None and res.mean_force:
                row.append(f"{res.ripple * 1e3:.3f} ({res.ripple / res.mean_force * 100:.1f} %)")
            else:
                row.append(res.status)
        rows.append(row)
    return Table(
        ["k [N/m]"] + [f"ripple at b = {b:g} [mN] (% of F̄)" for b in bs],
        rows,
        f"Peak-to-peak ripple of the exact orbit at ω = {w:.0f} rad/s (needle-fig9 platform): "
        "the guideline 'k and b as small as possible', quantified.",
    )


def sections() -> list[Section]:
    """The periodic-response sections of the reproduction report."""
    needle = load_case(bundled_case("needle-fig9"))
    tro = load_case(bundled_case("tro2008-soft"))
    fig8, table8 = _fig8(needle)
    light = _with(needle, manipulator__stiffness=150.0, manipulator__damping=0.01)
    figf, tablef = _mean_force_vs_speed(tro, light)
    figk, tablek = _critical_vs_speed(light)
    return [
        Section(
            "Periodic forced response: Eq. 4–6 and Fig. 8",
            [
                "The paper's linear model (Eq. 4) against the exact periodic orbit with "
                "set-valued friction (models.periodic). The linear model is given the "
                "orbit's own mean force, so the differences come from the stick phases and "
                "the N(θ)-modulated friction the linear model leaves out. Where the spring "
                "is soft the mean compression dominates and both agree on min δ; the "
                "ripple of the linear model is the motors' force filtered by the spring "
                "alone, the exact ripple also carries the friction's harmonics.",
                Figure("fig8_eq5_lhs", fig8, "Left side of Eq. 5 vs k (paper Fig. 8)."),
                table8,
            ],
        ),
        Section(
            "Mean force vs speed (TRO 2008 Fig. 15)",
            [Figure("tro_fig15_mean_force", figf, "Mean force of the exact orbit vs ω."), tablef],
        ),
        Section(
            "Critical stiffness vs speed (TRO 2008 Fig. 11)",
            [
                "k_c is the largest k whose bilateral periodic orbit keeps min F_c > 0 "
                "(force) or min δ > 0 (geometric), at the case's damping.",
                Figure("kc_vs_speed", figk, "Critical stiffness vs ω."),
                tablek,
            ],
        ),
        Section("Ripple vs stiffness and damping", [_ripple_table(needle)]),
    ]
