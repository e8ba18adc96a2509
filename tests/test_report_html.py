"""The HTML every report is rendered to reads on a phone (issue 24: viewport, tables)."""

from __future__ import annotations

import re
from pathlib import Path

from centripush.design.reporting.kit import Section, Table, render_report


def test_page_has_a_viewport_and_tables_scroll_in_their_box(tmp_path: Path) -> None:
    wide = Table(["a", "b", "c"], [["1", "2", "3"]], caption="a *wide* table")
    html_path, md_path = render_report("t", [Section("s", ["text", wide])], tmp_path)
    page = html_path.read_text()
    # without the viewport a phone lays the page out at ~980 px and shrinks it
    assert "<meta name='viewport' content='width=device-width, initial-scale=1'>" in page
    # every table sits in a box that scrolls sideways (the CSS rule names the box)
    assert page.count("<table>") == page.count("<div class='table'><table>") == 1
    assert re.search(r"div\.table\{[^}]*overflow-x:auto", page)
    # the caption stays outside the scrolling box, so it wraps with the page
    assert "</table></div><p class='caption'>a <i>wide</i> table</p>" in page
    assert "*a *wide* table*" in md_path.read_text()


def test_the_reproduction_report_shows_no_raw_nan() -> None:
    # a missing number is "–" with its reason (the TRO Fig. 15 row at 885 rad/s on the
    # 0.12 kg platform is below the motion onset), never a bare nan or inf
    text = (Path(__file__).parents[1] / "reports/reproduction/report.md").read_text()
    cells = [
        c.strip() for line in text.splitlines() if line.startswith("|") for c in line.split("|")
    ]
    assert not [c for c in cells if c.lower() in ("nan", "inf", "-inf", "nan mn")]
