"""``centripush reproduce [--out DIR] [--json]``: the paper reproduction report.

``--json`` prints ``status`` (``ok``), ``message`` and the written paths.  On a terminal
a progress line (elapsed time) shows on stderr after 2 s unless ``--json``.
"""

from __future__ import annotations

import argparse

from centripush.design.cli.common import elapsed
from centripush.design.output import claim_out_dir, print_json
from centripush.design.reporting.reproduce import DEFAULT_OUT, write_reproduction

__all__ = ["HELP", "NAME", "add_arguments", "run"]

NAME = "reproduce"
HELP = "rebuild the paper reproduction report (default: reports/reproduction/)"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--out", metavar="DIR", default=None, help="output folder (default: reports/reproduction/)"
    )
    parser.add_argument(
        "--json", action="store_true", help="print the written paths as one JSON object"
    )


def run(args: argparse.Namespace) -> int:
    out = claim_out_dir(args.out if args.out is not None else DEFAULT_OUT)
    with elapsed("reproduce", enabled=not args.json):
        html_path, md_path = write_reproduction(out)
    if args.json:
        print_json(
            {
                "status": "ok",
                "message": f"reproduction report written to {html_path.parent}",
                "report": str(html_path),
                "markdown": str(md_path),
            }
        )
    else:
        print(html_path)
    return 0
