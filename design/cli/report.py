"""``centripush report CASE [--out DIR] [--json]``: the design report of one case.

The report is written whatever the answer; the command exits like ``optimise``: 1 when
the design is infeasible, has no base or is not verified (and, for a case without a
target, when its push has no valid orbit or run), else 0.  A planar case (docs/model.md
§12, with ``requirements.mean_force``) is designed on its 1-D reduction and its report
adds the planar push of the design
(:func:`~centripush.design.reporting.planar_sections.planar_sections`).  What the report
shows is solved once (:func:`~centripush.problems.workflow.report_inputs.report_inputs`)
for the report, ``result.json`` and the exit status.  ``--json`` prints the
``status`` and ``message`` of ``result.json``
(:func:`~centripush.design.reporting.case_report.report_status`) and the written paths.
On a terminal a progress line (elapsed time) shows on stderr after 2 s unless ``--json``.
"""

from __future__ import annotations

import argparse
import sys

from centripush.design.cli.common import elapsed, read_any_case, require
from centripush.design.output import claim_out_dir, print_json
from centripush.design.reporting.case_report import (
    default_out_dir,
    report_status,
    write_case_report,
)
from centripush.models.planar import PlanarCase
from centripush.problems.workflow.report_inputs import report_inputs

__all__ = ["HELP", "NAME", "add_arguments", "run"]

NAME = "report"
HELP = "write the design report of a case (HTML with inline SVG, Markdown, result.json)"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("case", help="case file (TOML)")
    parser.add_argument(
        "--out", metavar="DIR", default=None, help="output folder (default: reports/<case name>/)"
    )
    parser.add_argument(
        "--json", action="store_true", help="print the written paths as one JSON object"
    )


def run(args: argparse.Namespace) -> int:
    case = read_any_case(args.case)
    if isinstance(case, PlanarCase):  # designed on its 1-D reduction (docs/model.md §12)
        require(case, args.case, "report on a planar case", "requirements.mean_force")
    out = args.out if args.out is not None else default_out_dir(case)
    claim_out_dir(out)
    with elapsed(f"report {case.name}", enabled=not args.json) as line:
        inputs = report_inputs(case, lambda s: setattr(line, "stage", s))
        html_path, md_path = write_case_report(inputs, out, lambda s: setattr(line, "stage", s))
    status, message, ok = report_status(inputs)  # solved once, for the report
    if args.json:
        print_json(
            {
                "status": status,
                "message": f"{message}; design report written to {html_path.parent}",
                "report": str(html_path),
                "markdown": str(md_path),
                "result": str(html_path.parent / "result.json"),
            }
        )
    else:
        print(html_path)
        if not ok:
            print(f"centripush: {status}: {message}", file=sys.stderr)
    return 0 if ok else 1
