"""The paper reproduction report: ``centripush reproduce``.

Assembled from topic modules ``design/reporting/repro/<topic>.py``, each exposing
``sections() -> list[Section]``.  A new topic is imported here and added to
:data:`TOPICS`.  The
report is written to ``reports/reproduction/`` by default and kept in git; regenerate
it with ``centripush reproduce`` (or ``make reproduce``), never edit it by hand.
"""

from __future__ import annotations

from pathlib import Path
from types import ModuleType

from centripush.design.output import atomic_dir
from centripush.design.reporting.kit import Section, render_report
from centripush.design.reporting.repro import hybrid, periodic, planar, platform

__all__ = ["DEFAULT_OUT", "TITLE", "TOPICS", "reproduction_sections", "write_reproduction"]

#: topic modules of the reproduction report, in report order
TOPICS: tuple[ModuleType, ...] = (platform, periodic, hybrid, planar)

#: where ``centripush reproduce`` writes by default (relative to the working directory)
DEFAULT_OUT = Path("reports") / "reproduction"

TITLE = "centripush: reproduction of the paper"

_INTRO = """\
This report sets centripush's models beside the numbers of the seed paper, "On the
Force Capabilities of Centripetal Force-actuated Microrobotic Platforms" (ICRA 2007),
and of its companions (ICRA 2006 for the platform parameters, TRO 2008 for the soft
manipulator). Every section says which parameter set it used and shows each difference
between model and paper; nothing here is tuned to hide one.

It is generated: run `centripush reproduce` (or `make reproduce`) to rebuild it from the
code. Each topic lives in its own module under `design/reporting/repro/`."""


def reproduction_sections() -> list[Section]:
    """The introduction and the sections of every topic in :data:`TOPICS`."""
    topics = ", ".join(f"`{t.__name__}`" for t in TOPICS)
    sections = [Section("About this report", [_INTRO, f"Topics: {topics}."])]
    for topic in TOPICS:
        sections.extend(topic.sections())
    return sections


def write_reproduction(out_dir: str | Path = DEFAULT_OUT) -> tuple[Path, Path]:
    """Write the reproduction report (``report.html``, ``report.md``, ``figures/``), all
    or nothing (:func:`~centripush.design.output.atomic_dir`)."""
    sections = reproduction_sections()
    with atomic_dir(out_dir, marker="report.html") as tmp:
        html_path, md_path = render_report(TITLE, sections, tmp)
    return Path(out_dir) / html_path.name, Path(out_dir) / md_path.name
