"""The design report of one case: ``centripush report CASE``.

The report is a list of :class:`~centripush.design.report_kit.Section` built by
*providers*, each a function ``(case) -> list[Section]``, listed in report order in
:data:`PROVIDERS`; a new part of the report is one more function there.

:func:`write_case_report` renders the sections to ``report.html`` (figures inline as
SVG) and ``report.md`` and writes ``result.json`` (the ``limits`` JSON,
``docs/json.md``) beside them.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import MISSING
from pathlib import Path
from typing import Any

import matplotlib.figure
import numpy as np

from centripush.design.case import SCHEMA, table_defaults
from centripush.design.design_report import optimisation_sections
from centripush.design.hardware import hardware_summary
from centripush.design.output import atomic_dir, atomic_write, json_text
from centripush.design.report_kit import Figure, Section, Table, render_report
from centripush.models.limits import limits
from centripush.models.parameters import Case
from centripush.models.platform import blocking_force, max_load_mass, platform_limits

__all__ = [
    "PROVIDERS",
    "UNITS",
    "case_report_sections",
    "case_result",
    "case_rows",
    "case_sections",
    "default_out_dir",
    "fmt",
    "force_capability_sections",
    "hardware_sections",
    "operating_window_sections",
    "write_case_report",
]

Provider = Callable[[Case], list[Section]]

#: unit of every case key (dotted, as in ``design.case.SCHEMA``); "–" for pure numbers
UNITS: dict[str, str] = {
    f"{table}.{key}": spec.unit for table, schema in SCHEMA.items() for key, spec in schema.items()
}


def fmt(value: Any) -> str:
    """A case value as a table cell: numbers with 6 significant digits."""
    if value is None:
        return "–"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        return f"{value:.6g}"
    if isinstance(value, tuple):
        return "[" + ", ".join(fmt(v) for v in value) + "]"
    return str(value)


def _holder(case: Case, table: str) -> Any:
    """The dataclass instance behind the dotted table name (None when absent)."""
    if table == "platform.geometry":
        return case.platform.geometry
    return getattr(case, table)


def case_rows(case: Case) -> list[list[str]]:
    """One row per key of the case-file schema: key, value, unit, default.

    Every key appears, whether the file gave it or its default applies; the value is
    the one the case holds after validation (for ``damping_model = "loss_factor"`` the
    damping is b = η k / ω).
    """
    rows: list[list[str]] = [["`name`", case.name, "–", "file stem"]]
    for table, schema in SCHEMA.items():
        holder = _holder(case, table)
        defaults = table_defaults(table)
        for key, spec in schema.items():
            dotted = f"{table}.{key}"
            default = defaults.get(key, MISSING)
            default_text = "required" if default is MISSING else fmt(default)
            if default is None:
                default_text = spec.unset
            if holder is None:
                value = f"no [{table}] table"
            else:
                raw = getattr(holder, key)
                value = spec.unset if raw is None else fmt(raw)
            rows.append([f"`{dotted}`", value, spec.unit, default_text])
    return rows


def case_sections(case: Case) -> list[Section]:
    """The case table (every key with its unit) and the derived quantities."""
    lim = platform_limits(case)
    derived = Table(
        ["quantity", "symbol", "value", "unit"],
        [
            ["total platform mass M + n m_e", "M_t", f"{case.total_mass:.6g}", "kg"],
            ["unbalance n m_e r", "n m_e r", f"{case.actuator.unbalance:.6g}", "kg·m"],
            ["force amplitude at ω (Eq. 1)", "F0", f"{lim.force_amplitude:.6g}", "N"],
            ["weight of the platform", "M_t g", f"{case.total_mass * 9.81:.6g}", "N"],
            ["actuation period 2π/ω", "T", f"{case.period:.6g}", "s"],
        ],
        "Derived quantities (docs/model.md §1).",
    )
    return [
        Section(
            "Case",
            [
                f"Case **{case.name}**. All values in SI units; the *default* column says "
                "what applies when the file leaves a key out.",
                Table(["key", "value", "unit", "default"], case_rows(case), "The case file."),
                derived,
            ],
        )
    ]


def operating_window_sections(case: Case) -> list[Section]:
    """Slip onset, lift-off, tipping and the case's speed (docs/model.md §2)."""
    lim = platform_limits(case)
    w = case.actuator.speed
    req = case.requirements
    rows = [
        [
            "slip-onset speed (TRO 2008 eq. 7)",
            "ω_slip",
            f"{lim.slip_onset_speed:.1f}",
            "u can exceed the static friction μ_s N",
        ],
        [
            "motion-onset speed",
            "–",
            "not computed",
            "needs the dynamics (hybrid simulation)",
        ],
        [
            "lift-off speed",
            "ω_lift",
            f"{lim.liftoff_speed:.1f}",
            "N = M_t g + F0 cos θ reaches 0",
        ],
    ]
    if lim.tipping_speed is not None:
        rows.append(
            [
                "tipping speed (support moment balance)",
                "ω_tip",
                f"{lim.tipping_speed:.1f}",
                "a support's normal force reaches 0",
            ]
        )
    else:
        rows.append(["tipping speed", "ω_tip", "–", "no [platform.geometry]: lift-off limits"])
    rows += [
        ["upper speed", "ω_max", f"{lim.upper_speed:.1f}", "min(lift-off, tipping)"],
        [
            "lift-off margin × ω_lift",
            "–",
            f"{req.liftoff_margin * lim.liftoff_speed:.1f}",
            f"requirements.liftoff_margin = {req.liftoff_margin:g}",
        ],
        ["case speed", "ω", f"{w:.1f}", f"ω / ω_lift = {w / lim.liftoff_speed:.3f}"],
    ]
    if case.bounds.speed is not None:
        lo, hi = case.bounds.speed
        rows.append(["speed bounds", "–", f"[{lo:.1f}, {hi:.1f}]", "bounds.speed"])
    if w < lim.slip_onset_speed:
        verdict = (
            f"The case speed {w:.1f} rad/s is **below** the slip-onset speed: the motors "
            "cannot overcome static friction, the platform does not move or push."
        )
    elif w > lim.upper_speed:
        verdict = (
            f"The case speed {w:.1f} rad/s is **above** the upper speed "
            f"{lim.upper_speed:.1f} rad/s: the platform lifts off or tips."
        )
    else:
        verdict = (
            f"The case speed {w:.1f} rad/s lies **inside** the window "
            f"[{lim.slip_onset_speed:.1f}, {lim.upper_speed:.1f}] rad/s."
        )
    return [
        Section(
            "Operating window",
            [
                verdict,
                Table(
                    ["limit", "symbol", "rad/s", "meaning"], rows, "Closed forms, docs/model.md §2."
                ),
            ],
        )
    ]


def _speed_grid(case: Case) -> np.ndarray:
    lim = platform_limits(case)
    w = case.actuator.speed
    lo = 0.95 * min(lim.slip_onset_speed, w)
    hi = 1.03 * max(lim.upper_speed, w)
    return np.linspace(lo, hi, 400)


def _window_plot(
    case: Case, curve: np.ndarray, at_case: float, ylabel: str, title: str
) -> matplotlib.figure.Figure:
    """One curve over the speed grid: solid inside the window, the case speed marked."""
    lim = platform_limits(case)
    speeds = _speed_grid(case)
    inside = (speeds >= lim.slip_onset_speed) & (speeds <= lim.upper_speed)
    fig = matplotlib.figure.Figure(figsize=(6.0, 3.6))
    ax = fig.add_subplot()
    ax.plot(speeds, np.where(inside, curve, np.nan), color="C0", label="operating window")
    ax.plot(speeds, np.where(inside, np.nan, curve), color="C0", ls=":", alpha=0.6)
    ax.axvline(lim.slip_onset_speed, color="0.5", ls="--", lw=0.8, label="slip onset")
    if case.bounds.speed is not None:
        ax.axvspan(*case.bounds.speed, color="C2", alpha=0.08, label="bounds.speed")
    ax.axvline(lim.liftoff_speed, color="C3", ls="--", lw=0.8, label="lift-off")
    if lim.tipping_speed is not None:
        ax.axvline(lim.tipping_speed, color="C1", ls="--", lw=0.8, label="tipping")
    ax.plot([case.actuator.speed], [at_case], "o", color="C2", label="case speed")
    ax.set_xlabel("actuation speed ω [rad/s]")
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="upper left")
    fig.tight_layout()
    return fig


def force_capability_sections(case: Case) -> list[Section]:
    """Blocking force and max load over the window with the case's speed (Fig. 4)."""
    lim = platform_limits(case)
    mt, ub, mu_s = case.total_mass, case.actuator.unbalance, case.platform.mu_s
    mu_o = case.object.friction
    speeds = _speed_grid(case)
    fb = np.maximum(blocking_force(mt, ub, speeds, mu_s), 0.0)
    w = case.actuator.speed
    rows = [
        ["blocking force (Fig. 4a)", "F_b", f"{lim.blocking_force * 1e3:.4g}", "mN"],
        ["max load mass (Fig. 4b)", "m_max", f"{lim.max_load_mass * 1e3:.4g}", "g"],
        ["force amplitude (Eq. 1)", "F0", f"{lim.force_amplitude * 1e3:.4g}", "mN"],
    ]
    blocks: list[Any] = [
        "The blocking force is the largest force the platform, held by a rigid stop, "
        "presses on it quasi-statically: F_b = F0 sqrt(1+μ_s²) − μ_s M_t g. The max load "
        "mass is the object mass at which platform and object sliding together is "
        "impending: m_max = F_b / (μ_o g). Both are clipped at zero below slip onset; "
        "dotted parts of the curves lie outside the operating window.",
        Table(["quantity", "symbol", "value at ω", "unit"], rows, f"At ω = {w:.1f} rad/s."),
        Figure(
            "blocking-force",
            _window_plot(
                case,
                fb * 1e3,
                lim.blocking_force * 1e3,
                "blocking force F_b [mN]",
                "Blocking force",
            ),
            f"Blocking force over the speed window; the case speed {w:.1f} rad/s is marked.",
        ),
    ]
    if mu_o > 0:
        load = np.maximum(max_load_mass(mt, ub, speeds, mu_s, mu_o), 0.0)
        blocks.append(
            Figure(
                "max-load-mass",
                _window_plot(
                    case, load * 1e3, lim.max_load_mass * 1e3, "max load mass [g]", "Max load mass"
                ),
                f"Max load mass (μ_o = {mu_o:g}) over the speed window; the case speed is marked.",
            )
        )
    else:
        blocks.append("object.friction = 0: any object mass can be pushed (m_max is unbounded).")
    return [Section("Force capability", blocks)]


def _verdict(ok: bool) -> str:
    return "ok" if ok else "**fails**"


def hardware_sections(case: Case) -> list[Section]:
    """Manipulator hardware numbers of the case's ``[base]`` (docs/model.md §5).

    The base and needle are evaluated by :func:`design.hardware.hardware_summary` at
    the case speed and at a peak force equal to the blocking force there (the largest
    force the platform can press quasi-statically; F0 when it cannot press at all).
    """
    title = "Manipulator hardware"
    base = case.base
    if base is None:
        return [Section(title, ["The case has no `[base]` table: no hardware numbers."])]
    missing = [n for n in ("length", "width", "thickness") if getattr(base, n) is None]
    if missing:
        return [
            Section(
                title,
                [
                    "The base dimensions "
                    + ", ".join(f"`base.{n}`" for n in missing)
                    + " are left to the base-sizing problem (optimisation): no hardware "
                    "numbers for a base that is not chosen yet."
                ],
            )
        ]
    lim = platform_limits(case)
    w = case.actuator.speed
    if lim.blocking_force > 0.0:
        peak = lim.blocking_force
        peak_text = "the blocking force at the case speed"
    else:
        peak = lim.force_amplitude
        peak_text = "F0 (the platform cannot press at this speed; F0 bounds the drive)"
    try:
        hw = hardware_summary(base, peak, w)
    except ValueError as exc:
        return [Section(title, [f"No hardware numbers: {exc}."])]
    k = case.manipulator.stiffness
    rows = [
        ["base stiffness E w t³/(4 L³) (TRO 2008 eq. 35)", f"{hw.base_stiffness:.4g}", "N/m",
         "–", ""],
        ["needle axial stiffness E_n A_n / L_n", f"{hw.needle_stiffness:.4g}", "N/m", "–", ""],
        ["assembly stiffness (in series)", f"{hw.assembly_stiffness:.4g}", "N/m",
         f"case: manipulator.stiffness = {k:.4g}", f"{hw.assembly_stiffness / k:.3g} × case"],
        ["root bending stress 6 F L/(w t²)", f"{hw.root_stress / 1e6:.4g}", "MPa",
         f"<= fatigue limit / {base.safety_factor:g} = {hw.stress_limit / 1e6:.4g} MPa",
         f"{_verdict(hw.stress_ok)} ({hw.stress_ratio:.3g})"],
        ["first bending frequency (needle as tip mass)", f"{hw.natural_frequency:.4g}", "rad/s",
         f">= {hw.frequency_factor:g} ω = {hw.frequency_factor * w:.4g} rad/s",
         f"{_verdict(hw.frequency_ok)} ({hw.frequency_ratio:.3g} ω)"],
        ["needle Euler buckling load (K = 2)", f"{hw.buckling_load:.4g}", "N",
         f">= {hw.buckling_factor:g} × peak = {hw.buckling_factor * peak:.4g} N",
         f"{_verdict(hw.buckling_ok)} ({hw.buckling_ratio:.3g} × peak)"],
        ["base mass ρ L w t", f"{hw.base_mass * 1e6:.4g}", "mg", "–", ""],
        ["needle mass", f"{hw.needle_mass * 1e6:.4g}", "mg", "–", ""],
    ]  # fmt: skip
    text = (
        f"Base: {hw.material}, L = {hw.length * 1e3:.4g} mm, w = {hw.width * 1e3:.4g} mm, "
        f"t = {hw.thickness * 1e6:.4g} µm; needle: {hw.needle_material}, "
        f"d = {hw.needle_diameter * 1e6:.4g} µm, L_n = {hw.needle_length * 1e3:.4g} mm. "
        f"Evaluated at ω = {w:.1f} rad/s and a peak force of {peak * 1e3:.4g} mN, "
        f"{peak_text} (an upper bound of the quasi-static force, so the checks err on the "
        "safe side). " + ("All three checks pass." if hw.ok else "**At least one check fails.**")
    )
    return [
        Section(
            title,
            [
                text,
                Table(
                    ["quantity", "value", "unit", "requirement", "verdict"],
                    rows,
                    "Hardware of the case's [base] (docs/model.md §5).",
                ),
            ],
        )
    ]


#: the report's providers, in report order; add one function for a new part
PROVIDERS: tuple[Provider, ...] = (
    case_sections,
    operating_window_sections,
    force_capability_sections,
    hardware_sections,
    optimisation_sections,
)


def case_report_sections(case: Case) -> list[Section]:
    """All sections of the design report of ``case``, provider by provider."""
    sections: list[Section] = []
    for provider in PROVIDERS:
        sections.extend(provider(case))
    return sections


def case_result(case: Case) -> dict[str, float]:
    """The machine-readable result beside the report: the ``limits`` JSON (``docs/json.md``)."""
    return limits(case).to_dict()


def write_case_report(case: Case, out_dir: str | Path) -> tuple[Path, Path]:
    """Write ``report.html``, ``report.md``, ``figures/`` and ``result.json`` to ``out_dir``.

    Returns the paths of the HTML and the Markdown report.
    """
    out = Path(out_dir)
    with atomic_dir(out, marker="result.json") as tmp:  # complete, or nothing changed
        html_path, md_path = render_report(
            f"centripush design report: {case.name}", case_report_sections(case), tmp
        )
        atomic_write(tmp / "result.json", json_text(case_result(case)))
    return out / html_path.name, out / md_path.name


def default_out_dir(case: Case) -> Path:
    """``reports/<case name>/``, relative to the working directory."""
    safe = "".join(c if c.isalnum() or c in "-_." else "_" for c in case.name) or "case"
    return Path("reports") / safe
