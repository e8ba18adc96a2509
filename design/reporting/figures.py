"""Figures of results shared by the commands and the reports."""

from __future__ import annotations

import math
from typing import Any

import matplotlib.figure
import matplotlib.patches as mp
import matplotlib.ticker
import numpy as np

from centripush.design.reporting.kit import quantity
from centripush.models.display import UNITS, display_value
from centripush.models.hybrid import SimulationResult
from centripush.models.parameters import Case
from centripush.models.planar import SUPPORT_NAMES, PlanarCase, PlanarResult

__all__ = ["model_figure", "robot_figure", "simulation_figure"]

#: m, margin of the drawn outline around the robot's parts (the case file gives the
#: parts' positions, not the plate's outline)
OUTLINE_MARGIN = 4e-3
#: m, length of the drawn needle behind its tip (the case gives the tip, not the base)
NEEDLE_DRAWN = 8e-3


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


def _hull(points: np.ndarray) -> np.ndarray:
    """Convex hull of 2-D points (monotone chain), counter-clockwise, closed."""
    pts = sorted({(float(x), float(y)) for x, y in points})
    if len(pts) < 3:
        return np.array([*pts, pts[0]])

    def cross(o: tuple[float, float], a: tuple[float, float], b: tuple[float, float]) -> float:
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    lower: list[tuple[float, float]] = []
    upper: list[tuple[float, float]] = []
    for p in pts:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], p) <= 0:
            lower.pop()
        lower.append(p)
    for p in reversed(pts):
        while len(upper) >= 2 and cross(upper[-2], upper[-1], p) <= 0:
            upper.pop()
        upper.append(p)
    ring = lower[:-1] + upper[:-1]
    return np.array([*ring, ring[0]])


def _outline(case: PlanarCase) -> np.ndarray:
    """The drawn plate outline [m]: the hull of supports, motors and needle tip, grown by
    ``OUTLINE_MARGIN`` (a rounded hull: each vertex moved out along its bisector)."""
    parts = [*case.platform.supports, *(m.position[:2] for m in case.motors), case.needle.tip[:2]]
    ring = _hull(np.array(parts))[:-1]
    out = []
    for i, p in enumerate(ring):
        prev, nxt = ring[i - 1], ring[(i + 1) % len(ring)]
        normals = []
        for a, b in ((prev, p), (p, nxt)):
            e = b - a
            normals.append(np.array([e[1], -e[0]]) / max(float(np.hypot(*e)), 1e-300))
        for n in normals:  # outward normals of both edges: a chamfered corner
            out.append(p + OUTLINE_MARGIN * n)
    out.append(out[0])
    return np.array(out)


def robot_figure(
    case: PlanarCase,
    result: PlanarResult | None = None,
    *,
    title: str | None = None,
    size: tuple[float, float] | None = None,
) -> matplotlib.figure.Figure:
    """The top view of a planar robot drawn from its case (docs/model.md §12), in mm.

    Body frame (x forward, y left, origin at the CM projected on the ground): the plate
    outline (the hull of the parts grown by ``OUTLINE_MARGIN``: the case file gives the
    parts, not the plate), the support triangle with supports a, b, c, the motors with
    their forward directions e_j (the horizontal force at θ = π/2, times the sense of
    rotation), the needle (``NEEDLE_DRAWN`` of it behind the tip, along its axis), the
    object's face (``object.face_width`` wide, or the support spread, normal to the
    needle and ``scenario.gap`` ahead of the tip) and the CM.  With ``result`` (a push
    of the case, from t = 0 in the body frame of t = 0) a second panel below draws the push's
    trajectory in the ground frame: the CM and the needle tip from first contact,
    relative to where they were at first contact (mm; they move by micrometres), with
    the heading change in the legend.  A new Figure, no pyplot state.
    """
    unit, k = UNITS["dimension"]  # m -> mm: a part's size, the unit of both panels' axes
    panels = 1 if result is None else 2
    # the panels stacked: a report page narrower than two panels (a phone) keeps them legible
    fig = matplotlib.figure.Figure(figsize=size or ((5.6, 10.0) if panels == 2 else (5.6, 5.2)))
    axes = fig.subplots(panels, 1, squeeze=False)[:, 0]
    ax = axes[0]
    outline = _outline(case) * k
    ax.fill(outline[:, 0], outline[:, 1], color="0.93", zorder=0)
    ax.plot(outline[:, 0], outline[:, 1], color="0.5", lw=0.8, label="plate (hull of the parts)")
    sup = np.array(case.platform.supports) * k
    tri = np.vstack([sup, sup[:1]])
    ax.plot(tri[:, 0], tri[:, 1], ":", color="0.35", lw=0.8)
    ax.plot(sup[:, 0], sup[:, 1], "^", color="k", ms=8, label="supports")
    for name, (x, y) in zip(SUPPORT_NAMES, sup, strict=True):
        ax.annotate(name, (x, y), xytext=(5, 4), textcoords="offset points", fontsize=9)
    arrow = 6e-3 * k
    for j, m in enumerate(case.motors):
        x, y = m.position[0] * k, m.position[1] * k
        s = math.copysign(1.0, m.speed)
        ax.plot(x, y, "o", color="C0", ms=9, mfc="white", mew=1.5,
                label="motors (forward e_j)" if j == 0 else None)  # fmt: skip
        head = (x + s * m.forward[0] * arrow, y + s * m.forward[1] * arrow)
        style = {"arrowstyle": "->", "color": "C0", "lw": 1.4}
        ax.annotate("", xy=head, xytext=(x, y), arrowprops=style)
        ax.annotate(f"{j}", (x, y), xytext=(-12, -12), textcoords="offset points", fontsize=8,
                    color="C0")  # fmt: skip
    nd = case.needle
    d = np.array(nd.direction)
    tip = np.array(nd.tip[:2]) * k
    base = tip - d * NEEDLE_DRAWN * k
    ax.plot([base[0], tip[0]], [base[1], tip[1]], color="C3", lw=2.0, label="needle")
    ax.plot(*tip, "o", color="C3", ms=3)
    if case.push:
        normal_t = np.array([-d[1], d[0]])
        face_c = tip + d * case.scenario.gap * k
        half = case.face_half_width * k
        ends = np.array([face_c - normal_t * half, face_c + normal_t * half])
        ax.plot(ends[:, 0], ends[:, 1], color="C1", lw=3.0, label="object face")
        depth = 2.5e-3 * k
        body = np.array([ends[0], ends[1], ends[1] + d * depth, ends[0] + d * depth])
        ax.fill(body[:, 0], body[:, 1], color="C1", alpha=0.25, lw=0)
    ax.plot(0.0, 0.0, "P", color="k", ms=9, label="centre of mass")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel(f"x [{unit}]")
    ax.set_ylabel(f"y [{unit}]")
    ax.set_title(title or f"{case.name}: top view")
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.16), ncol=3, fontsize=7, frameon=False)
    if result is not None:
        _push_trajectory(axes[1], case, result)
    fig.tight_layout()
    return fig


def _push_trajectory(ax: Any, case: PlanarCase, r: PlanarResult) -> None:
    """The push's CM and tip paths from first contact (ground frame, mm, relative)."""
    on = np.flatnonzero(r.contact_force > 0)
    i0 = int(on[0]) if len(on) else 0
    c, s = np.cos(r.heading), np.sin(r.heading)
    tx, ty = case.needle.tip[0], case.needle.tip[1]
    tip_x, tip_y = r.x + c * tx - s * ty, r.y + s * tx + c * ty
    unit, k = UNITS["dimension"]
    ax.plot((r.x[i0:] - r.x[i0]) * k, (r.y[i0:] - r.y[i0]) * k, color="k", lw=1.0,
            label="CM")  # fmt: skip
    ax.plot((tip_x[i0:] - tip_x[i0]) * k, (tip_y[i0:] - tip_y[i0]) * k, color="C3", lw=1.0,
            label="needle tip (along the face)")  # fmt: skip
    ax.plot(0.0, 0.0, "o", color="0.3", ms=4)
    turn = math.degrees(float(r.heading[-1] - r.heading[i0]))
    span = float(r.t[-1] - r.t[i0])
    ax.set_title(f"push from first contact: {quantity(span, 's')}\nheading change {turn:+.3g}°")
    ax.set_xlabel(f"X − X(first contact) [{unit}]")
    ax.set_ylabel(f"Y − Y(first contact) [{unit}]")
    ax.ticklabel_format(style="sci", scilimits=(-3, 3), useMathText=True)
    ax.legend(loc="best", fontsize=8)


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
