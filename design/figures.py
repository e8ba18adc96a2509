"""Figures of results shared by the commands and the reports."""

from __future__ import annotations

import math
from typing import Any

import matplotlib.figure
import matplotlib.ticker
import numpy as np

from centripush.design.report_kit import label
from centripush.models.display import UNITS
from centripush.models.hybrid import SimulationResult
from centripush.models.periodic import PeriodicResult

__all__ = ["force_trace_figure", "simulation_figure"]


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
