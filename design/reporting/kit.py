"""Report building blocks: sections of text, tables and figures, rendered twice.

A report is a title and a list of :class:`Section`; each section holds blocks that are
markdown text (``str``), :class:`Table` or :class:`Figure`.  :func:`render_report`
writes a self-contained ``report.html`` (figures inline as SVG) and a Markdown twin
``report.md`` (figures as SVG files under ``figures/``), both atomically.
"""

from __future__ import annotations

import html
import io
import math
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import matplotlib
import matplotlib.figure

from centripush.design.output import atomic_write
from centripush.models.display import SI_KIND, UNITS

__all__ = [
    "DISPLAY",
    "Figure",
    "Section",
    "Table",
    "display_unit",
    "label",
    "quantity",
    "render_report",
    "scaled",
    "subplots",
    "svg_text",
    "tau_quantity",
]

#: the display unit of each SI unit in every report, table and figure, from the one
#: table of display units (:data:`centripush.models.display.UNITS`): SI unit ->
#: (display unit, factor from SI); units not listed are shown as they are
DISPLAY: dict[str, tuple[str, float]] = {si: UNITS[kind] for si, kind in SI_KIND.items()}


def display_unit(si_unit: str) -> str:
    """The unit reports show a quantity of SI unit ``si_unit`` in (N -> mN, s -> ms)."""
    return DISPLAY.get(si_unit, (si_unit, 1.0))[0]


def scaled(value: float | None, si_unit: str) -> float | None:
    """``value`` [``si_unit``] in the display unit (:data:`DISPLAY`); None stays None."""
    if value is None:
        return None
    return float(value) * DISPLAY.get(si_unit, (si_unit, 1.0))[1]


def quantity(value: float | None, si_unit: str, digits: int = 4, *, unit: bool = True) -> str:
    """``value`` [``si_unit``] as report text in its display unit: ``"2.027 mN"``.

    ``digits`` significant digits; None or a non-finite value gives "–"; ``unit=False``
    leaves the unit out (for a table whose column names it).
    """
    v = scaled(value, si_unit)
    if v is None or not math.isfinite(v):
        return "–"
    text = f"{v:.{digits}g}"
    shown = display_unit(si_unit)
    return f"{text} {shown}" if unit and shown not in ("–", "") else text


def tau_quantity(result: Any, digits: int = 4, *, unit: bool = True) -> str:
    """The time constant of a result (periodic, hybrid or None) as report text: τ, or
    "< T (settles within one period)" when the push settles within one period
    (``time_constant_below``, docs/model.md §4), or "–"."""
    if result is None:
        return "–"
    below = getattr(result, "time_constant_below", None)
    if result.time_constant is None and below is not None:
        return f"< {quantity(below, 's', digits, unit=unit)} (settles within one period)"
    return quantity(result.time_constant, "s", digits, unit=unit)


def label(name: str, si_unit: str) -> str:
    """An axis or column label with the display unit: ``"mean force [mN]"``."""
    shown = display_unit(si_unit)
    return name if shown in ("–", "", "bool") else f"{name} [{shown}]"


@dataclass
class Figure:
    """A matplotlib figure with a file stem and a caption."""

    name: str  # file stem under figures/, e.g. "fig4a-blocking-force"
    fig: matplotlib.figure.Figure
    caption: str


@dataclass
class Table:
    """A table of already formatted cells."""

    header: list[str]
    rows: list[list[str]]
    caption: str = ""


Block = str | Table | Figure


@dataclass
class Section:
    """A titled part of a report."""

    title: str
    blocks: list[Block] = field(default_factory=list)


#: SVG settings that make the output reproducible (no date, fixed id salt) and small
#: (text kept as text, not glyph paths: no duplicate glyph ids between inline figures)
_SVG_RC: dict[str, Any] = {"svg.hashsalt": "centripush", "svg.fonttype": "none"}


def subplots(
    *args: Any, figsize: tuple[float, float], **kw: Any
) -> tuple[matplotlib.figure.Figure, Any]:
    """``pyplot.subplots`` without pyplot: a new Figure and its axes (``Figure.subplots``),
    so a report or a result's ``plot()`` leaves the user's pyplot state alone."""
    fig = matplotlib.figure.Figure(figsize=figsize)
    return fig, fig.subplots(*args, **kw)


def svg_text(fig: matplotlib.figure.Figure, name: str) -> str:
    """The figure as reproducible inline SVG (no date, ids salted by ``name``)."""
    buf = io.StringIO()
    rc: Any = _SVG_RC | {"svg.id": name}
    with matplotlib.rc_context(rc):
        fig.savefig(buf, format="svg", bbox_inches="tight", metadata={"Date": None})
    text = buf.getvalue()
    return text[text.index("<svg") :]


def _md_inline(text: str) -> str:
    """The small Markdown subset used in report text, as HTML (bold, code, italics)."""
    out = html.escape(text)
    out = re.sub(r"\*\*(.+?)\*\*", r"<b>\1</b>", out)
    out = re.sub(r"`(.+?)`", r"<code>\1</code>", out)
    out = re.sub(r"(?<![\w*])\*(?!\s)(.+?)(?<!\s)\*(?![\w*])", r"<i>\1</i>", out)
    return out


def _is_item(line: str) -> bool:
    return line.lstrip().startswith(("- ", "* "))


def _html_text(block: str) -> str:
    """Markdown paragraphs as HTML: lines starting ``- `` or ``* `` are list items
    (an indented line continues the item above), other runs of lines are paragraphs."""
    parts = []
    for para in block.strip().split("\n\n"):
        runs: list[tuple[bool, list[str]]] = []  # (is a list, its lines or items)
        for line in para.splitlines():
            if _is_item(line):
                if not runs or not runs[-1][0]:
                    runs.append((True, []))
                runs[-1][1].append(line.lstrip()[2:])
            elif runs and runs[-1][0] and line.startswith((" ", "\t")):
                runs[-1][1][-1] += " " + line.strip()
            else:
                if not runs or runs[-1][0]:
                    runs.append((False, []))
                runs[-1][1].append(line)
        for is_list, lines in runs:
            if is_list:
                parts.append("<ul>" + "".join(f"<li>{_md_inline(t)}</li>" for t in lines) + "</ul>")
            else:
                parts.append(f"<p>{_md_inline(' '.join(lines))}</p>")
    return "\n".join(parts)


def _md_table(t: Table) -> str:
    lines = ["| " + " | ".join(t.header) + " |", "|" + "---|" * len(t.header)]
    lines += ["| " + " | ".join(r) + " |" for r in t.rows]
    text = "\n".join(lines)
    return f"{text}\n\n*{t.caption}*" if t.caption else text


def _html_table(t: Table) -> str:
    head = "".join(f"<th>{_md_inline(h)}</th>" for h in t.header)
    body = "".join(
        "<tr>" + "".join(f"<td>{_md_inline(c)}</td>" for c in r) + "</tr>" for r in t.rows
    )
    # the box scrolls sideways on a narrow screen instead of squeezing the columns
    table = f"<table><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>"
    cap = f"<p class='caption'>{_md_inline(t.caption)}</p>" if t.caption else ""
    return f"<div class='table'>{table}</div>{cap}"


_CSS = """
body{font-family:system-ui,sans-serif;max-width:60rem;margin:2rem auto;padding:0 1rem;
line-height:1.45;color:#222;overflow-wrap:break-word}
div.table{overflow-x:auto;margin:1rem 0;max-width:100%}
table{border-collapse:collapse}td,th{border:1px solid #bbb;padding:.25rem .6rem;
text-align:left;vertical-align:top}th{background:#eee}td{min-width:3.5rem}
p.caption,figcaption{font-style:italic;margin-top:.3rem}figure{margin:1.5rem 0}
svg{max-width:100%;height:auto}code{background:#f3f3f3;padding:0 .2rem;overflow-wrap:anywhere}
pre{overflow-x:auto;max-width:100%}
@media (max-width:40rem){body{margin:1rem auto;padding:0 .6rem;font-size:15px}
td,th{padding:.2rem .35rem}h1{font-size:1.5rem}h2{font-size:1.25rem}}
"""


def render_report(title: str, sections: list[Section], out_dir: str | Path) -> tuple[Path, Path]:
    """Write ``report.html`` and ``report.md`` (+ ``figures/*.svg``) into ``out_dir``."""
    out = Path(out_dir)
    md: list[str] = [f"# {title}"]
    body: list[str] = [f"<h1>{html.escape(title)}</h1>"]
    toc = [f'<li><a href="#s{i}">{html.escape(s.title)}</a></li>' for i, s in enumerate(sections)]
    body.append("<nav><ol>" + "".join(toc) + "</ol></nav>")
    for i, section in enumerate(sections):
        md.append(f"## {section.title}")
        body.append(f'<h2 id="s{i}">{html.escape(section.title)}</h2>')
        for block in section.blocks:
            if isinstance(block, str):
                md.append(block.strip())
                body.append(_html_text(block))
            elif isinstance(block, Table):
                md.append(_md_table(block))
                body.append(_html_table(block))
            else:
                svg = svg_text(block.fig, block.name)
                atomic_write(out / "figures" / f"{block.name}.svg", svg)
                md.append(f"![{block.caption}](figures/{block.name}.svg)\n\n*{block.caption}*")
                body.append(
                    f"<figure>{svg}<figcaption>{_md_inline(block.caption)}</figcaption></figure>"
                )
    page = (
        "<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'>"
        "<meta name='viewport' content='width=device-width, initial-scale=1'>"
        f"<title>{html.escape(title)}</title><style>{_CSS}</style></head><body>"
        + "\n".join(body)
        + "</body></html>\n"
    )
    html_path = atomic_write(out / "report.html", page)
    md_path = atomic_write(out / "report.md", "\n\n".join(md) + "\n")
    return html_path, md_path
