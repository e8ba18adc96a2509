"""How results show themselves: one display unit per kind of quantity, tables, figures.

Every result object of centripush has a short ``repr`` (its status and headline numbers
with units) and an HTML table for notebooks (``_repr_html_``); both are built here from
rows ``(name, value, kind)`` with the value in SI units and ``kind`` a key of
:data:`UNITS`.  One unit per kind across every display and the terminal output of the
command (mN, µm, ms, rad/s, mm/s, ...); JSON stays SI (``docs/json.md``).

:func:`new_figure` makes a :class:`matplotlib.figure.Figure` without pyplot, so that no
result changes the user's matplotlib state (backend, current figure) when it plots.
This module lives in ``models`` so that the result classes of every layer may use it.
"""

from __future__ import annotations

import html
import math
from collections.abc import Sequence
from typing import TYPE_CHECKING, Literal

if TYPE_CHECKING:  # matplotlib is imported only when a figure is made
    import matplotlib.figure

__all__ = [
    "ROUNDING",
    "SI_KIND",
    "UNITS",
    "Row",
    "display_value",
    "html_table",
    "new_figure",
    "repr_line",
    "rounding_zero",
    "scaled",
]

#: kind of quantity → (display unit, factor from SI): the one unit of each kind
UNITS: dict[str, tuple[str, float]] = {
    "force": ("mN", 1e3),
    "length": ("µm", 1e6),  # compressions, displacements, gaps, sheet gauges
    "dimension": ("mm", 1e3),  # the size of a part: base length and width, needle length
    "area": ("mm²", 1e6),
    "time": ("ms", 1e3),
    "speed": ("rad/s", 1.0),  # angular speed ω of a motor
    "yaw_rate": ("deg/s", 180.0 / math.pi),  # the platform's slow turn (planar)
    "velocity": ("mm/s", 1e3),  # linear velocity
    "stiffness": ("N/m", 1.0),
    "damping": ("N·s/m", 1.0),
    "mass": ("g", 1e3),
    "stress": ("MPa", 1e-6),
    "ratio": ("", 1.0),  # a pure number (relative drift, margins as fractions)
    "count": ("", 1.0),
    "flag": ("", 1.0),  # a bool, shown yes/no
    "text": ("", 1.0),
}

#: the kind of quantity of each SI unit, for displays that know a quantity by its SI unit
#: (the reports): SI unit → kind of :data:`UNITS`
SI_KIND: dict[str, str] = {
    "N": "force",
    "m": "length",
    "s": "time",
    "m/s": "velocity",
    "kg": "mass",
    "Pa": "stress",
}

#: one displayed quantity: (name, value in SI units or None, kind of :data:`UNITS`)
Row = tuple[str, float | int | bool | str | None, str]


#: relative size below which a value is rounding of a larger one of its kind (shown as 0)
ROUNDING = 1e-9


def rounding_zero(value: float, scale: float) -> float:
    """``value``, or 0.0 when it is at rounding level of ``scale`` (same unit): a lateral
    velocity of 1e-19 m/s beside a forward one of 2e-4 m/s is no lateral motion."""
    return 0.0 if abs(value) <= ROUNDING * abs(scale) else value


def scaled(value: float, kind: str) -> float:
    """``value`` [SI] in the display unit of ``kind``."""
    return value * UNITS[kind][1]


def _number(value: float | int | bool | str | None, kind: str) -> str:
    if value is None:
        return "–"
    if kind == "flag" or isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, str):
        return value
    if kind == "count" and isinstance(value, int):
        return str(value)
    v = float(value)
    if not math.isfinite(v):
        return "–" if math.isnan(v) else ("∞" if v > 0 else "−∞")
    return f"{scaled(v, kind):.4g}"


def _unit(value: float | int | bool | str | None, kind: str) -> str:
    shown = value is not None and not isinstance(value, bool | str)
    return UNITS[kind][0] if shown else ""


def display_value(value: float | int | bool | str | None, kind: str) -> str:
    """The value as shown: 4 significant digits in the display unit, with the unit;
    "–" for None or NaN, yes/no for a flag."""
    text, unit = _number(value, kind), _unit(value, kind)
    return f"{text} {unit}" if unit and text != "–" else text


def repr_line(name: str, status: str, rows: Sequence[Row]) -> str:
    """``Name(status: a = 1.234 mN, b = 5 ms)``: the short repr of a result."""
    shown = ", ".join(f"{n} = {display_value(v, k)}" for n, v, k in rows if v is not None)
    return f"{name}({status}" + (f": {shown})" if shown else ")")


def html_table(title: str, status: str, message: str, rows: Sequence[Row], ok: bool) -> str:
    """A small HTML table: the title, the status (with its message) and one row per
    quantity with its value and unit; None shows as "–"."""
    colour = "#1a7f37" if ok else "#b3261e"
    cells = (
        "<tr><td style='text-align:left'>{}</td><td style='text-align:right'>{}</td>"
        "<td style='text-align:left'>{}</td></tr>"
    )
    body = "".join(
        cells.format(html.escape(n), html.escape(_number(v, k)), html.escape(_unit(v, k)))
        for n, v, k in rows
    )
    return (
        f"<div><strong>{html.escape(title)}</strong> "
        f"<span style='color:{colour}'>{html.escape(status)}</span>"
        + (f"<br><small>{html.escape(message)}</small>" if message else "")
        + "<table><thead><tr><th>quantity</th><th>value</th><th>unit</th></tr></thead>"
        f"<tbody>{body}</tbody></table></div>"
    )


def new_figure(
    width: float = 6.0, height: float = 3.6, layout: Literal["constrained"] | None = "constrained"
) -> matplotlib.figure.Figure:
    """A matplotlib Figure (inches) made without pyplot: no global state changes.
    ``layout=None`` for a figure laid out by ``tight_layout`` when it is drawn."""
    import matplotlib.figure  # models load matplotlib only when a figure is asked for

    return matplotlib.figure.Figure(figsize=(width, height), layout=layout)
