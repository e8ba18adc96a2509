"""``centripush new case|study [--from BUNDLED] PATH [--force] [--json]``: a commented template.

Writes a case file (every key of the schema with its unit, meaning and default, values
from a bundled case, default ``worked-example``) or a study file (every key with its
type, default and meaning; default: a three-point speed sweep of the paper platform),
made by :mod:`centripush.design.input.templates`.  The file loads and runs as written.  An
existing PATH is left alone unless ``--force``.  ``--json`` prints ``status``,
``message`` and ``path``.  Exit 0 when written, 2 on a bad name or an existing file.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from centripush.design.input.case import CaseError
from centripush.design.input.templates import bundled_names, case_template, study_template
from centripush.design.output import atomic_write, print_json

__all__ = ["HELP", "NAME", "add_arguments", "run"]

NAME = "new"
HELP = "write a commented case or study file to start from (every key, unit and default)"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("kind", choices=("case", "study"), help="what to write")
    parser.add_argument("path", help="the file to write (TOML)")
    parser.add_argument(
        "--from",
        dest="source",
        metavar="BUNDLED",
        default=None,
        help="bundled case or study to take the values from (design/cases/, design/studies/)",
    )
    parser.add_argument("--force", action="store_true", help="overwrite an existing file")
    parser.add_argument("--json", action="store_true", help="one JSON object on stdout")


def run(args: argparse.Namespace) -> int:
    path = Path(args.path)
    names = bundled_names(args.kind)
    if args.source is not None and args.source not in names:
        raise CaseError(
            args.source, "--from", f"no bundled {args.kind} of that name ({', '.join(names)})"
        )
    if path.exists() and not args.force:
        raise CaseError(path, "(file)", "exists already; choose another path or give --force")
    if args.kind == "case":
        text = case_template(args.source, name=path.stem)
    else:
        text = study_template(path, args.source)
    atomic_write(path, text)
    if args.json:
        print_json({"status": "ok", "message": f"{args.kind} template written", "path": str(path)})
    else:
        print(path)
    return 0
