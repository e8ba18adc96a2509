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
from scipy.optimize import brentq

from centripush.design.input.case import bundled_case, load_case
from centripush.design.reporting.kit import Figure, Section, Table
from centripush.models.harmonic import linear_response
from centripush.models.hybrid import simulate
from centripush.models.parameters import Case, replace_dotted
from centripush.models.periodic import (
    PeriodicResult,
    critical_stiffness,
    periodic_orbit,
    steady_state_function,
)

__all__ = ["sections"]

#: TRO 2008 Fig. 15, mean force read off the plot: (ω [rad/s], F̄ [N])
TRO_MEAN_FORCE: tuple[tuple[float, float], ...] = ((885.0, 0.010), (947.0, 0.030), (1055.0, 0.080))
#: TRO 2008 Fig. 11: critical stiffness at 900 rad/s (geometric detachment) [N/m]
TRO_CRITICAL_STIFFNESS = (900.0, 980.0)


def _with(case: Case, **values: float) -> Case:
    return replace_dotted(case, {k.replace("__", "."): v for k, v in values.items()})


def _fig8(case: Case) -> tuple[matplotlib.figure.Figure, Table]:
    model = steady_state_function(case, derivatives=False)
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


def _solves(case: Case, ws: np.ndarray) -> list[PeriodicResult]:
    model = steady_state_function(case, derivatives=False)
    k, b = case.manipulator.stiffness, case.manipulator.damping
    return [model.solve(k, b, float(w)) for w in ws]


def _curve(case: Case, ws: np.ndarray) -> list[float]:
    """The mean force at each speed; NaN (a gap in the curve) where there is no orbit."""
    return [
        r.mean_force if r.status == "ok" and r.mean_force else math.nan for r in _solves(case, ws)
    ]


def _force_cell(res: PeriodicResult) -> str:
    """A table cell: the mean force [mN], or the status word where there is no orbit."""
    if res.status == "ok" and res.mean_force is not None:
        return f"{res.mean_force * 1e3:.2f}"
    return f"– ({res.status.value.replace('_', ' ')})"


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
    heavy, lite = _solves(case, w_tro), _solves(light, w_tro)
    for (w, f), g1, g2 in zip(TRO_MEAN_FORCE, heavy, lite, strict=True):
        rows.append([f"{w:.0f}", f"{f * 1e3:.0f}", _force_cell(g1), _force_cell(g2)])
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
    # the two notions nearly coincide: the geometric one dashed with open markers on top
    ax.plot(ws, kf, "-o", ms=6, lw=2.5, alpha=0.6, label="force notion (min F_c = 0)")
    ax.plot(ws, kg, "--s", ms=4, mfc="none", color="C1", label="geometric notion (min δ = 0)")
    ax.plot(*TRO_CRITICAL_STIFFNESS, "D", color="C3", label="TRO 2008 Fig. 11")
    ax.set_xlabel("actuation speed ω [rad/s]")
    ax.set_ylabel("critical stiffness k_c [N/m]")
    ax.set_title(f"k_c vs ω (b = {case.manipulator.damping:g} N s/m)")
    ax.legend(fontsize=8)
    return fig, _critical_tro_table(case)


def _linear_kc(case: Case) -> tuple[float, float]:
    """(F̄ of the exact orbit [N], k_c of the linear Eq. 4–5 given that F̄ [N/m]).

    Eq. 5 is F̄/k >= B; for k << M_t ω², B ≈ n m_e r / M_t hardly depends on k, so the
    linear critical stiffness is k = F̄/B (solved exactly on the receptance below).
    """
    res = periodic_orbit(case, derivatives=False)
    if res.status != "ok" or res.mean_force is None:
        return math.nan, math.nan
    fbar = res.mean_force

    def margin(k: float) -> float:
        return linear_response(_with(case, manipulator__stiffness=k), fbar).min_compression

    return fbar, float(brentq(margin, 1.0, 0.5 * case.total_mass * case.actuator.speed**2))


def _critical_tro_table(light: Case) -> Table:
    """k_c at 900 rad/s: which parameter set and definition give TRO 2008's 980 N/m."""
    w, target = TRO_CRITICAL_STIFFNESS
    tro = _with(load_case(bundled_case("tro2008-soft")), actuator__speed=w)
    rows = []

    def row(label: str, c: Case) -> None:
        fbar, k_lin = _linear_kc(c)
        if not math.isfinite(fbar):
            rows.append([label, "no push (below motion onset)", "–", "–", "–"])
            return
        rows.append(
            [
                label,
                f"{fbar * 1e3:.2f}",
                f"{critical_stiffness(c, 'geometric'):.0f}",
                f"{critical_stiffness(c, 'force'):.0f}",
                f"{k_lin:.0f}",
            ]
        )

    row(f"M = {light.platform.mass} kg, μ = {light.platform.friction} (paper platform)", light)
    row(f"M = {tro.platform.mass} kg, μ = {tro.platform.friction} (TRO 2008 as stated)", tro)

    def with_mu(mu: float) -> Case:
        return _with(tro, platform__friction=mu, object__friction=mu)

    def exact_gap(mu: float) -> float:
        return critical_stiffness(with_mu(mu), "geometric") - target

    def linear_gap(mu: float) -> float:
        return _linear_kc(with_mu(mu))[1] - target

    mu_exact = float(brentq(exact_gap, 0.33, 0.365, xtol=1e-4))
    mu_lin = float(brentq(linear_gap, 0.30, 0.36, xtol=1e-4))
    row(
        f"M = {tro.platform.mass} kg, μ = {mu_exact:.4f} (exact geometric k_c = 980)",
        with_mu(mu_exact),
    )
    row(f"M = {tro.platform.mass} kg, μ = {mu_lin:.4f} (linear Eq. 4–5 k_c = 980)", with_mu(mu_lin))
    ratio_exact = critical_stiffness(light, "geometric") / target
    ratio_linear = _linear_kc(light)[1] / target
    return Table(
        ["parameter set (ω = 900 rad/s)", "F̄ exact [mN]", "k_c geometric [N/m]",
         "k_c force [N/m]", "k_c linear Eq. 4–5 with F̄ [N/m]"],
        rows,
        f"Critical stiffness at 900 rad/s against TRO 2008 Fig. 11 ({target:.0f} N/m, "
        f"geometric), b = {light.manipulator.damping:g} N s/m. k_c is set by the mean "
        "force: the orbit stays attached while F̄/k exceeds the oscillation, so k_c "
        "scales with F̄, which near motion onset is very sensitive to μ and M. On the "
        f"0.1 kg platform with μ = 0.4 the exact orbit gives {ratio_exact:.1f} times the paper's "
        "value (the linear model, whose oscillation B = n m_e r / M_t ignores the stick "
        f"phases, {ratio_linear:.1f} times); with TRO 2008's stated 0.12 kg and μ = 0.4 the "
        "platform does not advance at 900 rad/s at all. 980 N/m is reproduced on the "
        "0.12 kg platform with μ slightly below 0.4 (rows 3–4, μ solved for it): the "
        "paper's value is consistent with its platform, not with the μ = 0.4 that fits "
        "ICRA 2007 Fig. 4. Checked against the hybrid simulator: attached at 0.98 k_c, "
        "detached at 1.02 k_c in both notions (benchmarks/bench_periodic.py).",
    )  # fmt: skip


def _tau_table() -> Table:
    """τ predicted by the periodic model against the hybrid simulator's transient."""
    base = load_case(bundled_case("paper-platform"))
    rows = []
    for k, b, w, mu in ((100.0, 0.1, 900.0, 0.4), (300.0, 0.05, 1000.0, 0.3),
                        (1000.0, 0.1, 900.0, 0.4), (2000.0, 0.2, 1050.0, 0.3),
                        (5000.0, 0.1, 1000.0, 0.4)):  # fmt: skip
        c = _with(base, manipulator__stiffness=k, manipulator__damping=b,
                  actuator__speed=w, platform__friction=mu)  # fmt: skip
        res = periodic_orbit(c, derivatives=False)
        sim = simulate(c, record=False)
        if res.time_constant is None or sim.time_constant is None:
            rows.append([f"{k:g}", f"{b:g}", f"{w:g}", f"{mu:g}", res.status, sim.status, "", ""])
            continue
        rows.append(
            [f"{k:g}", f"{b:g}", f"{w:g}", f"{mu:g}", f"{res.time_constant * 1e3:.2f}",
             f"{sim.time_constant * 1e3:.2f}",
             f"{(res.time_constant / sim.time_constant - 1) * 100:+.1f}",
             f"{sim.time_constant / c.period:.1f}"]
        )  # fmt: skip
    return Table(
        ["k [N/m]", "b [N s/m]", "ω [rad/s]", "μ", "τ periodic model [ms]",
         "τ hybrid [ms]", "difference [%]", "τ / T"],
        rows,
        "Time constant (docs/model.md §4) predicted without time marching (models.periodic: "
        "averaged equation dF/dt = k v̄(F)(1 − (T/2) k v̄'(F)) from the window-mean force "
        "F_i = k ξ̄ at first contact) against the hybrid simulator's transient. It holds "
        "within about 6 % down to τ of one period; below that, or where the tip detaches "
        "in the first periods, it is not verified. The plain quadrature "
        "(1/k)∫_0^{0.632F̄} dF/v̄ was 20 % high at 1000–2000 N/m and 79 % at 5000 N/m.",
    )  # fmt: skip


def _ripple_table(case: Case) -> Table:
    model = steady_state_function(case, derivatives=False)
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
        Section("Time constant: periodic model vs hybrid simulator", [_tau_table()]),
    ]
