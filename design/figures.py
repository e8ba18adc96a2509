"""Figures of results shared by the commands and the reports."""

from __future__ import annotations

import matplotlib.figure

from centripush.models.display import UNITS
from centripush.models.hybrid import SimulationResult

__all__ = ["simulation_figure"]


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
