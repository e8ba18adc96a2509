"""Figures of results shared by the commands and the reports."""

from __future__ import annotations

import matplotlib.figure

from centripush.models.hybrid import SimulationResult

__all__ = ["simulation_figure"]


def simulation_figure(
    result: SimulationResult, title: str | None = None, size: tuple[float, float] = (7.0, 5.6)
) -> matplotlib.figure.Figure:
    """A recorded hybrid run: positions, velocities and the contact force against time.

    Three stacked panels sharing t [s]: tip x_M and object x_o [µm], their velocities
    [mm/s], and F_c [mN].  Used by ``simulate --out`` and the reproduction report.
    """
    fig = matplotlib.figure.Figure(figsize=size)
    ax = fig.subplots(3, 1, sharex=True)
    ax[0].plot(result.t, result.x_platform * 1e6, label="platform tip $x_M$")
    ax[0].plot(result.t, result.x_object * 1e6, "--", label="object $x_o$")
    ax[0].set_ylabel("position [µm]")
    ax[0].legend(loc="best")
    if title is not None:
        ax[0].set_title(title)
    ax[1].plot(result.t, result.v_platform * 1e3, label="$v_M$")
    ax[1].plot(result.t, result.v_object * 1e3, "--", label="$v_o$")
    ax[1].set_ylabel("velocity [mm/s]")
    ax[1].legend(loc="best")
    ax[2].plot(result.t, result.contact_force * 1e3, color="C3")
    ax[2].set_ylabel("$F_c$ [mN]")
    ax[2].set_xlabel("t [s]")
    fig.tight_layout()
    return fig
