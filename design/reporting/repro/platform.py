"""Reproduction topic: the platform's force capability (paper Fig. 4) and the TRO 2008 base.

Parameter set: the bundled case ``paper-platform`` (ICRA 2006 Table II: m_e = 0.21 g,
r = 1.77 mm, two motors, M = 0.1 kg; μ = 0.4 fitted to Fig. 4, μ_o = μ as in Fig. 4b).
"""

from __future__ import annotations

import matplotlib.figure
import numpy as np

from centripush.design.input.case import bundled_case, load_case
from centripush.design.reporting.kit import Figure, Section, Table
from centripush.models.beam import base_stiffness
from centripush.models.materials import MATERIALS
from centripush.models.parameters import Case, G, replace_dotted
from centripush.models.platform import blocking_force, max_load_mass, platform_limits

__all__ = ["sections"]

#: paper Fig. 4a, blocking force read off the plot: (ω [rad/s], F_b [N])
PAPER_BLOCKING_FORCE: tuple[tuple[float, float], ...] = (
    (800.0, 0.12),
    (900.0, 0.25),
    (1000.0, 0.41),
)
#: paper Fig. 4b, max load mass read off the plot: (ω [rad/s], m_max [kg])
PAPER_MAX_LOAD: tuple[tuple[float, float], ...] = ((700.0, 0.0), (900.0, 0.065))

#: TRO 2008 Table III, the aluminium base of the soft manipulator (SI)
TRO_BASE_E = 70e9  # Pa, Young's modulus
TRO_BASE_LENGTH = 15e-3  # m, L
TRO_BASE_THICKNESS = 100e-6  # m, t
TRO_BASE_WIDTH = 8e-3  # m, w
TRO_BASE_STATED_STIFFNESS = 130.0  # N/m, the stiffness Table III states


def cantilever_stiffness(
    youngs_modulus: float, width: float, thickness: float, length: float
) -> float:
    """k = E w t³ / (4 L³) [N/m], TRO 2008 eq. 35, from :func:`models.beam.base_stiffness`."""
    return float(base_stiffness(youngs_modulus, width, thickness, length))


def paper_case() -> Case:
    """The parameter set of Fig. 4 (bundled case ``paper-platform``)."""
    return load_case(bundled_case("paper-platform"))


def _fig4(case: Case, which: str) -> matplotlib.figure.Figure:
    lim = platform_limits(case)
    mt, ub, mu = case.total_mass, case.actuator.unbalance, case.platform.mu_s
    speeds = np.linspace(lim.slip_onset_speed, lim.upper_speed, 300)
    fig = matplotlib.figure.Figure(figsize=(6.0, 3.8))
    ax = fig.add_subplot()
    if which == "a":
        ax.plot(
            speeds,
            blocking_force(mt, ub, speeds, mu) * 1e3,
            label="model F0 sqrt(1+μ²) − μ M_t g",
        )
        w, v = np.array(PAPER_BLOCKING_FORCE).T
        ax.errorbar(
            w, v * 1e3, yerr=10.0, fmt="s", color="C3", capsize=3, label="paper Fig. 4a (±10 mN)"
        )
        ax.set_ylabel("blocking force F_b [mN]")
        ax.set_title("Fig. 4a: blocking force")
    else:
        mu_o = case.object.friction
        ax.plot(speeds, max_load_mass(mt, ub, speeds, mu, mu_o) * 1e3, label="model F_b / (μ_o g)")
        w, v = np.array(PAPER_MAX_LOAD).T
        ax.errorbar(
            w, v * 1e3, yerr=5.0, fmt="s", color="C3", capsize=3, label="paper Fig. 4b (±5 g)"
        )
        ax.set_ylabel("max load mass m_max [g]")
        ax.set_title("Fig. 4b: max load mass")
    ax.axvline(lim.liftoff_speed, color="0.4", ls="--", lw=0.8)
    ax.annotate(
        f"lift-off {lim.liftoff_speed:.0f} rad/s",
        (lim.liftoff_speed, 0.0),
        xytext=(-4, 4),
        textcoords="offset points",
        rotation=90,
        ha="right",
        va="bottom",
        fontsize=8,
    )
    ax.set_xlabel("actuation speed ω [rad/s]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="upper left")
    fig.tight_layout()
    return fig


def fig4_rows(case: Case) -> list[list[str]]:
    """Model vs paper at the speeds the paper reports (Fig. 4a, 4b)."""
    mt, ub, mu = case.total_mass, case.actuator.unbalance, case.platform.mu_s
    mu_o = case.object.friction
    rows = []
    for w, paper in PAPER_BLOCKING_FORCE:
        model = float(blocking_force(mt, ub, w, mu))
        rows.append(
            [
                "blocking force F_b [mN] (Fig. 4a)",
                f"{w:.0f}",
                f"{paper * 1e3:.3g}",
                f"{model * 1e3:.1f}",
                f"{(model - paper) * 1e3:+.1f}",
                f"{100 * (model - paper) / paper:+.1f} %",
            ]
        )
    for w, paper in PAPER_MAX_LOAD:
        model = float(max_load_mass(mt, ub, w, mu, mu_o))
        rel = f"{100 * (model - paper) / paper:+.1f} %" if paper else "–"
        rows.append(
            [
                "max load mass m_max [g] (Fig. 4b)",
                f"{w:.0f}",
                f"{paper * 1e3:.3g}",
                f"{model * 1e3:.1f}",
                f"{(model - paper) * 1e3:+.1f}",
                rel,
            ]
        )
    return rows


def _fig4_section() -> Section:
    case = paper_case()
    lim = platform_limits(case)
    tro = replace_dotted(case, {"platform.mass": 0.12})
    tro_lim = platform_limits(tro)
    mt, ub, mu = tro.total_mass, tro.actuator.unbalance, tro.platform.mu_s
    tro_rows = [
        [
            f"{w:.0f}",
            f"{float(blocking_force(case.total_mass, ub, w, mu)) * 1e3:.1f}",
            f"{float(blocking_force(mt, ub, w, mu)) * 1e3:.1f}",
            f"{paper * 1e3:.3g}",
        ]
        for w, paper in PAPER_BLOCKING_FORCE
    ]
    window = Table(
        ["limit", "model [rad/s]", "paper"],
        [
            [
                "lower bound: slip onset (TRO 2008 eq. 7)",
                f"{lim.slip_onset_speed:.1f}",
                "Fig. 4b: zero load near 700 rad/s",
            ],
            ["upper bound: lift-off", f"{lim.liftoff_speed:.1f}", "upper end of Fig. 4 (≈ 1150)"],
        ],
        "The speed window of Fig. 4 (paper platform).",
    )
    return Section(
        "Platform force capability (paper Fig. 4)",
        [
            "Parameter set: bundled case `paper-platform` — m_e = 0.21 g, r = 1.77 mm, "
            "n = 2 motors, M = 0.1 kg (ICRA 2006 Table II); the paper does not state μ, "
            "μ = 0.4 (static = kinetic) is the value that fits Fig. 4, and μ_o = μ as in "
            f"Fig. 4b. M_t = M + n m_e = {case.total_mass * 1e3:.2f} g.",
            "Model (docs/model.md §2): F_b = n m_e r ω² sqrt(1+μ²) − μ M_t g, "
            "m_max = F_b / (μ_o g); the window runs from the slip-onset speed to the "
            "lift-off speed sqrt(M_t g / (n m_e r)). Paper values are read off the plots; "
            "the error bars show the reading precision assumed (±10 mN, ±5 g).",
            Figure(
                "fig4a-blocking-force",
                _fig4(case, "a"),
                "Fig. 4a: blocking force vs actuation speed, model and paper.",
            ),
            Figure(
                "fig4b-max-load-mass",
                _fig4(case, "b"),
                "Fig. 4b: max load mass vs actuation speed, model and paper.",
            ),
            Table(
                ["quantity", "ω [rad/s]", "paper", "model", "model − paper", "relative"],
                fig4_rows(case),
                "Model vs paper, Fig. 4.",
            ),
            window,
            "The TRO 2008 platform is heavier (M = 0.12 kg, TRO 2008 Table I). With it the "
            "blocking force drops by μ g ΔM = "
            f"{mu * G * (tro.total_mass - case.total_mass) * 1e3:.1f} mN at every speed and "
            "lift-off moves to "
            f"{tro_lim.liftoff_speed:.1f} rad/s: the paper's Fig. 4 matches M = 0.1 kg.",
            Table(
                ["ω [rad/s]", "F_b, M = 100 g [mN]", "F_b, M = 120 g [mN]", "paper [mN]"],
                tro_rows,
                "Sensitivity of Fig. 4a to the platform mass.",
            ),
        ],
    )


def _tro_base_section() -> Section:
    e, length, t, w = TRO_BASE_E, TRO_BASE_LENGTH, TRO_BASE_THICKNESS, TRO_BASE_WIDTH
    k_stated = TRO_BASE_STATED_STIFFNESS
    k = cantilever_stiffness(e, w, t, length)
    ratio = k_stated / k
    # what single change of Table III gives the stated 130 N/m under eq. 35 (k ∝ E w t³/L³)
    alternatives = [
        ["thickness t", f"{t * 1e6:.0f} µm", f"{t * ratio ** (1 / 3) * 1e6:.1f} µm"],
        ["length L", f"{length * 1e3:.0f} mm", f"{length * ratio ** (-1 / 3) * 1e3:.2f} mm"],
        ["width w", f"{w * 1e3:.0f} mm", f"{w * ratio * 1e3:.1f} mm"],
        ["Young's modulus E", f"{e / 1e9:.0f} GPa", f"{e * ratio / 1e9:.0f} GPa"],
    ]
    al = MATERIALS["Al 5052-H32"]
    k_5052 = cantilever_stiffness(al.youngs_modulus, w, t, length)
    guided = e * w * t**3 / length**3  # 12 E I / L³: the sheet clamped at both ends
    return Section(
        "TRO 2008 Table III: the aluminium base (eq. 35)",
        [
            "TRO 2008 models the soft manipulator's aluminium base as an end-loaded "
            "cantilever sheet, k = E w t³ / (4 L³) (its eq. 35), and lists in Table III "
            "E = 70 GPa, L = 15 mm, t = 100 µm, w = 8 mm with a stiffness of 130 N/m. "
            f"Eq. 35 with those numbers gives **{k:.1f} N/m**, {ratio:.2f} times less than "
            "stated. centripush uses eq. 35 as written and flags the difference.",
            Table(
                ["quantity", "value", "unit"],
                [
                    ["E", f"{e / 1e9:.0f}", "GPa"],
                    ["L", f"{length * 1e3:.0f}", "mm"],
                    ["t", f"{t * 1e6:.0f}", "µm"],
                    ["w", f"{w * 1e3:.0f}", "mm"],
                    ["k from eq. 35", f"{k:.2f}", "N/m"],
                    ["k stated in Table III", f"{k_stated:.0f}", "N/m"],
                    ["stated / eq. 35", f"{ratio:.3f}", "–"],
                    [
                        f"k from eq. 35 with {al.name} (E = {al.youngs_modulus / 1e9:.1f} GPa)",
                        f"{k_5052:.2f}",
                        "N/m",
                    ],
                ],
                "TRO 2008 Table III against its eq. 35.",
            ),
            "Any one of these changes, the others kept at Table III, would make eq. 35 give "
            "130 N/m:",
            Table(
                ["parameter", "Table III", "value giving 130 N/m"],
                alternatives,
                "Single-parameter changes that reconcile eq. 35 with the stated stiffness.",
            ),
            f"A thickness of about {t * ratio ** (1 / 3) * 1e6:.0f} µm (a stock 150 µm sheet "
            f"gives {cantilever_stiffness(e, w, 150e-6, length):.0f} N/m) or a free length "
            f"near {length * ratio ** (-1 / 3) * 1e3:.0f} mm would explain the stated value; "
            "the papers do not say which. A sheet guided at its tip (12 E I / L³ = "
            f"E w t³ / L³) would give {guided:.0f} N/m, also not 130 N/m. The needle's "
            "axial stiffness in series only lowers k further.",
        ],
    )


def sections() -> list[Section]:
    """The platform topic of the reproduction report."""
    return [_fig4_section(), _tro_base_section()]
