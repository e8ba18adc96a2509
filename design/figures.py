"""Figures of results shared by the commands and the reports."""

from __future__ import annotations

import math
from typing import Any

import matplotlib.figure
import matplotlib.ticker
import numpy as np

from centripush.design.report_kit import label
from centripush.models.display import UNITS, display_value
from centripush.models.hybrid import SimulationResult
from centripush.models.parameters import Case
from centripush.models.periodic import PeriodicResult

__all__ = ["force_trace_figure", "model_figure", "simulation_figure"]


def simulation_figure(
    result: SimulationResult, title: str | None = None, size: tuple[float, float] = (7.0, 5.6)
) -> matplotlib.figure.Figure:
    """A recorded hybrid run: positions, velocities and the contact force against time.

    Three stacked panels sharing t: tip x_M and object x_o, their velocities, and F_c,
    each in the display unit of its kind (``models.display.UNITS``: ms, µm, mm/s, mN, as
    in the reports).  Legends sit to the right of the axes, clear of the traces.  Used by
    ``simulate --out`` and the reproduction report.
    """
    fig = matplotlib.figure.Figure(figsize=size)
    ax = fig.subplots(3, 1, sharex=True)
    u = {kind: UNITS[kind][0] for kind in ("time", "length", "velocity", "force")}
    k = {kind: UNITS[kind][1] for kind in u}  # SI → display factors
    t = result.t * k["time"]
    ax[0].plot(t, result.x_platform * k["length"], label="platform tip $x_M$")
    ax[0].plot(t, result.x_object * k["length"], "--", label="object $x_o$")
    ax[0].set_ylabel(f"position [{u['length']}]")
    if title is not None:
        ax[0].set_title(title)
    ax[1].plot(t, result.v_platform * k["velocity"], label="$v_M$")
    ax[1].plot(t, result.v_object * k["velocity"], "--", label="$v_o$")
    ax[1].set_ylabel(f"velocity [{u['velocity']}]")
    for a in ax[:2]:
        a.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8, frameon=False)
    ax[2].plot(t, result.contact_force * k["force"], color="C3")
    ax[2].set_ylabel(f"$F_c$ [{u['force']}]")
    ax[2].set_xlabel(f"t [{u['time']}]")
    fig.tight_layout()
    return fig


def force_trace_figure(
    sim: SimulationResult,
    p: PeriodicResult,
    speed: float,
    band: tuple[float, float] | None = None,
) -> matplotlib.figure.Figure:
    """Contact force of a recorded run from first contact and over its last 3 periods,
    with the periodic prediction's mean, min and max and, where the case asks for a mean
    force, ``band`` = (target [N], relative tolerance) shaded (times in ms, forces in mN).
    The steady panel's legend sits below its axes, clear of the troughs."""
    fig = matplotlib.figure.Figure(figsize=(10, 4.2))
    ax1, ax2 = fig.subplots(1, 2)
    t = np.asarray(sim.t)
    f = np.asarray(sim.contact_force) * 1e3

    def shade(ax: Any, keep_limits: bool) -> None:
        if band is None:
            return
        target, tol = band
        lim = ax.get_ylim()
        ax.axhspan(
            target * (1 - tol) * 1e3,
            target * (1 + tol) * 1e3,
            color="C2",
            alpha=0.15,
            lw=0,
            label=f"required mean {target * 1e3:.4g} mN ± {100 * tol:.4g} %",
        )
        ax.axhline(target * 1e3, color="C2", lw=0.8)
        if keep_limits:  # the band must not squash the ripple out of view
            ax.set_ylim(lim)

    ax1.plot(t * 1e3, f, lw=0.6, label="hybrid simulation")
    if p.mean_force is not None:
        ax1.axhline(p.mean_force * 1e3, color="k", ls="--", lw=0.8, label="predicted mean")
    shade(ax1, keep_limits=False)
    ax1.set_xlabel(label("t", "s"))
    ax1.set_ylabel(label("contact force F_c", "N"))
    ax1.legend(loc="lower right", fontsize=8)
    ax1.set_title("from first contact")
    period = 2 * math.pi / speed
    sel = t >= t[-1] - 3 * period
    ax2.plot(t[sel] * 1e3, f[sel], label="hybrid, last 3 periods")
    for y, lab, ls in (
        (p.mean_force, "predicted mean", "--"),
        (p.min_force, "predicted min", "--"),
        (p.max_force, "predicted max", ":"),
    ):
        if y is not None:
            ax2.axhline(
                y * 1e3, ls=ls, lw=0.8, label=lab, color="k" if lab.endswith("mean") else None
            )
    ax2.margins(y=0.08)
    shade(ax2, keep_limits=True)
    ax2.set_xlabel(label("t", "s"))
    ax2.set_ylabel(label("contact force F_c", "N"))
    ax2.legend(fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.2), ncol=3, frameon=False)
    ax2.set_title("steady state")
    ax2.xaxis.set_major_locator(matplotlib.ticker.MaxNLocator(4))
    fig.tight_layout()
    return fig


# -- model_figure: the side view of a 1-D case (docs/tutorial.md) -------------------------
# Kept in its own block: robot_figure (the planar top view) lives beside it.


def _spring(x0: float, x1: float, y: float, turns: int = 6, height: float = 1.0) -> Any:
    """The x, y points of a zigzag spring from (x0, y) to (x1, y), straight ends."""
    lead = 0.12 * (x1 - x0)
    xs = np.linspace(x0 + lead, x1 - lead, 2 * turns + 1)
    ys = y + height * np.array([0.0] + [(-1.0) ** i for i in range(2 * turns - 1)] + [0.0])
    return np.r_[x0, xs, x1], np.r_[y, ys, y]


def model_figure(case: Case, size: tuple[float, float] = (8.0, 3.8)) -> matplotlib.figure.Figure:
    """A side view of the 1-D model of ``case`` (docs/model.md §1–§3), drawn from its keys.

    The platform body with its mass M on two supports (at ``[platform.geometry]``'s
    support lines, centre of mass and motor axis when the case has that table, else at
    nominal places), the n motors with their eccentric masses m_e at radius r turning
    at ω, the ground with its friction μ, the manipulator as the spring k beside the
    damper b along the needle's axis, and the object (a fixed force sensor, or a block
    of mass m_o on a floor of friction μ_o).  Labels carry the case's values in the
    display units of ``models.display.UNITS``.  A schematic: positions follow the
    geometry's proportions, sizes are not to scale.
    """
    import matplotlib.patches as mp

    p, a, m, o = case.platform, case.actuator, case.manipulator, case.object
    geo = p.geometry
    half = 15.0  # half length of the body in drawing units
    if geo is not None:
        reach = max(geo.support_front, -geo.support_rear, abs(geo.motor_offset)) / 0.8
        scale = half / reach
        x_rear, x_front = geo.support_rear * scale, geo.support_front * scale
        x_motor = geo.motor_offset * scale
        top = max(geo.com_height, geo.motor_height, geo.needle_height) * 1.4
        yscale = 12.0 / top
        y_com, y_motor = geo.com_height * yscale, geo.motor_height * yscale
        y_needle = geo.needle_height * yscale
    else:
        x_rear, x_front, x_motor = -0.75 * half, 0.75 * half, 0.0
        y_com, y_motor, y_needle = 5.0, 9.0, 5.0
    foot, body_top, radius = 2.5, 13.0, 2.6
    # kept where the parts do not overlap: the motor inside the body, the damper above ground
    y_motor = min(max(y_motor, foot + radius + 0.5), body_top - radius - 0.5)
    y_com = min(max(y_com, foot + 0.8), body_top - 0.8)
    y_needle = min(max(y_needle, 4.5), 10.5)
    fig = matplotlib.figure.Figure(figsize=size)
    ax = fig.subplots()
    ax.set_aspect("equal")
    ax.axis("off")
    ink: dict[str, Any] = {"color": "0.15", "lw": 1.2}
    small: dict[str, Any] = {"fontsize": 8, "color": "0.1"}
    # the ground, hatched, with the platform's friction
    ax.add_patch(mp.Rectangle((-28, -2.0), 90, 2.0, hatch="////", fill=False, lw=0, color="0.5"))
    ax.plot([-28, 62], [0, 0], **ink)
    mu_s = "" if p.friction_static is None else f", μ_s = {p.friction_static:.4g}"
    ax.text(-27, -3.2, f"ground: μ = {p.friction:.4g}{mu_s}", va="top", **small)
    # the supports and the body
    for xs in (x_rear, x_front):
        ax.add_patch(mp.Polygon([(xs - 1.3, foot), (xs + 1.3, foot), (xs, 0.0)], color="0.35"))
    ax.add_patch(mp.Rectangle((-half, foot), 2 * half, body_top - foot, fc="#dde6f0", **ink))
    ax.plot([0], [y_com], marker="o", ms=7, mfc="white", mec="0.15")
    ax.plot([0], [y_com], marker="+", ms=7, color="0.15")
    side = 1.0 if x_motor < 0.0 else -1.0  # the label on the side away from the motor
    ax.text(1.2 * side, y_com, "CoM", ha="left" if side > 0 else "right", va="center", **small)
    where = "supports from [platform.geometry]" if geo is not None else "supports (nominal)"
    ax.text(half - 0.6, foot + 0.6, f"platform  M = {display_value(p.mass, 'mass')}",
            ha="right", va="bottom", **small)  # fmt: skip
    ax.text(-half, -3.2 - 2.2, where, va="top", **small)
    # the motors: an eccentric mass on a circle of radius r, turning at ω
    ax.add_patch(mp.Circle((x_motor, y_motor), radius, fill=False, ls="--", **ink))
    ex, ey = x_motor + radius * math.cos(0.8), y_motor + radius * math.sin(0.8)
    ax.plot([x_motor, ex], [y_motor, ey], **ink)
    ax.plot([ex], [ey], marker="o", ms=6, color="C3")
    ax.add_patch(
        mp.FancyArrowPatch(
            (x_motor + radius + 0.9, y_motor),
            (x_motor, y_motor + radius + 0.9),
            connectionstyle="arc3,rad=0.45",
            arrowstyle="-|>",
            mutation_scale=8,
            color="C3",
        )
    )
    motors = (
        f"{a.motors} motor{'s' if a.motors != 1 else ''}: m_e = "
        f"{display_value(a.eccentric_mass, 'mass')}, r = "
        f"{display_value(a.eccentricity, 'dimension')}, ω = {display_value(a.speed, 'speed')}"
    )
    ax.text(-half, body_top + 1.2, motors, va="bottom", **small)
    # the manipulator along the needle's axis: spring k over damper b, then the needle
    x0, x1, gap = half, half + 16.0, 1.6
    ax.plot([x0, x0 + 1], [y_needle, y_needle], **ink)
    ax.plot([x0 + 1, x0 + 1], [y_needle - gap, y_needle + gap], **ink)
    ax.plot([x1 - 1, x1 - 1], [y_needle - gap, y_needle + gap], **ink)
    sx, sy = _spring(x0 + 1, x1 - 1, y_needle + gap, height=0.7)
    ax.plot(sx, sy, **ink)
    xm = 0.5 * (x0 + x1)
    lo = y_needle - gap
    ax.plot([x0 + 1, xm + 1.0], [lo, lo], **ink)
    ax.plot([xm - 1.0, xm - 1.0, xm + 2.4, xm + 2.4], [lo - 0.9, lo + 0.9, lo + 0.9, lo - 0.9],
            **ink)  # fmt: skip
    ax.plot([xm - 1.0, xm + 2.4], [lo - 0.9, lo - 0.9], **ink)
    ax.plot([xm + 1.0, xm + 1.0], [lo - 0.6, lo + 0.6], lw=2.0, color="0.15")
    ax.plot([xm + 1.0, x1 - 1], [lo, lo], **ink)
    ax.text(xm, y_needle + gap + 1.1, f"k = {display_value(m.stiffness, 'stiffness')}",
            ha="center", va="bottom", **small)  # fmt: skip
    ax.text(xm, lo - 1.3, f"b = {display_value(m.damping, 'damping')}", ha="center", va="top",
            **small)  # fmt: skip
    x_obj = x1 + 8.0
    ax.plot([x1 - 1, x_obj - 0.4], [y_needle, y_needle], color="0.15", lw=1.8)
    ax.plot([x_obj - 0.4], [y_needle], marker=">", ms=5, color="0.15")
    ax.text(x1 + 3.5, y_needle + 0.6, "needle", ha="center", va="bottom", **small)
    if case.base is not None:  # what the spring is built from (docs/model.md §5)
        built = (
            f"built as: {case.base.material} sheet\n+ {case.base.needle_material} needle, "
            f"d = {display_value(case.base.needle_diameter, 'length')}, "
            f"L_n = {display_value(case.base.needle_length, 'dimension')}"
        )
        ax.text(x0 + 1, -3.2, built, va="top", **small)  # under the spring, clear of the wall
    # the object: a fixed force sensor, or a block on its floor
    if o.fixed:
        ax.add_patch(mp.Rectangle((x_obj, 0.0), 6.0, 14.0, fc="#f1e3d3", **ink))
        ax.add_patch(mp.Rectangle((x_obj + 6.0, 0.0), 1.5, 14.0, hatch="////", fill=False,
                                  color="0.5", lw=0))  # fmt: skip
        obj = "force sensor\n(fixed object)"
    else:
        ax.add_patch(mp.Rectangle((x_obj, 0.0), 7.0, 9.0, fc="#f1e3d3", **ink))
        obj = f"object\nm_o = {display_value(o.mass, 'mass')}\nμ_o = {o.friction:.4g}"
    ax.text(x_obj + 3.0, 15.0 if o.fixed else 10.0, obj, ha="center", va="bottom", **small)
    # the direction of travel
    ax.annotate("", xy=(-20, 16.5), xytext=(-26, 16.5),
                arrowprops={"arrowstyle": "-|>", "color": "0.15"})  # fmt: skip
    ax.text(-26, 17.2, "x", **small)
    ax.set_xlim(-28, x_obj + 9.0)
    ax.set_ylim(-7.0, 21.0)
    ax.set_title(f"{case.name}: the model of the case (side view, not to scale)", fontsize=9)
    fig.tight_layout()
    return fig


# -- end of model_figure ------------------------------------------------------------------
