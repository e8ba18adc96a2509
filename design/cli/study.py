"""``centripush study STUDY [--out DIR] [--workers N] [--scheduler ADDRESS] [--json]``.

Runs a parametric study (``docs/study-file.md``, :mod:`centripush.design.study`): every
point of the plan not yet in ``DIR/points.jsonl``, then writes ``DIR/results.csv`` and
the study report (``DIR/report.html``, ``DIR/report.md``).  Points run on a local process pool of
``--workers`` processes (default: the CPU count; 1 runs them in this process), or on
Dask: ``--scheduler tcp://HOST:8786`` for a running cluster (its workers need centripush
installed), ``--scheduler local`` for a local Dask cluster of ``--workers`` processes.
Re-running into the same ``DIR`` resumes; ``--resume`` says so explicitly and is refused
when ``DIR`` holds no study.  ``--json`` prints a summary object
(:meth:`~centripush.design.study.RunSummary.to_dict`): ``status`` (``ok``, or
``failures`` when some point failed), ``message``, ``results``, ``report``, ``points``,
``computed``, ``skipped``, ``counts`` (points per status) and ``wall_time``.  Exit 0 when
every point has a row (failed points are rows too), 2 on a bad study file (or a case
file given as a study).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from centripush.design.cli.common import file_kind
from centripush.design.input.case import CaseError
from centripush.design.output import claim_out_dir, print_json, progress
from centripush.design.study import Study, load_study, run_study, write_report
from centripush.design.study.store import POINTS_FILE

__all__ = ["HELP", "NAME", "add_arguments", "run"]

NAME = "study"
HELP = "parametric study over case keys (grid, lhs, sobol) on a process pool or Dask"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("study", help="study file (TOML, docs/study-file.md)")
    parser.add_argument(
        "--out", help="output folder (default: studies/<study name>); re-use it to resume"
    )
    parser.add_argument(
        "--workers", type=int, help="worker processes (default: CPU count; 1 = in process)"
    )
    parser.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        help="Dask scheduler address (tcp://host:8786), or 'local' for a local Dask cluster",
    )
    parser.add_argument(
        "--resume",
        action="store_true",
        help="continue the study already in --out (refused when it holds none); a re-run "
        "into the same folder resumes anyway",
    )
    parser.add_argument("--no-report", action="store_true", help="write results.csv only")
    parser.add_argument("--json", action="store_true", help="one JSON summary on stdout")


def run(args: argparse.Namespace) -> int:
    study = read_study(args.study)
    if args.workers is not None and args.workers < 1:
        print("centripush: error: --workers: must be >= 1", file=sys.stderr)
        return 2
    out_arg = args.out if args.out is not None else Path("studies") / study.name
    if args.resume and args.out != "" and not (Path(out_arg) / POINTS_FILE).is_file():
        print(
            f"centripush: error: --resume: {out_arg} holds no study to resume "
            f"(no {POINTS_FILE}); run without --resume to start it",
            file=sys.stderr,
        )
        return 2
    out = claim_out_dir(out_arg)
    with progress(1, f"study {study.name}") as bar:
        bar.enabled = bar.enabled and not args.json

        def report(done: int, total: int) -> None:
            bar.total = max(float(total), 1e-300)
            bar.update(done)

        summary = run_study(
            study, out, workers=args.workers, scheduler=args.scheduler, on_progress=report
        )
    report_path = None if args.no_report else write_report(study, summary.records, out)
    if args.json:
        print_json(summary.to_dict(report_path))
        return 0
    failed = ", ".join(f"{n} {s}" for s, n in summary.counts.items() if n and s != "ok")
    print(
        f"study {study.name}: {len(summary.records)} points ({summary.computed} computed, "
        f"{summary.skipped} already done) in {summary.wall_time:.1f} s"
        + (f"; failed: {failed}" if failed else "")
    )
    print(f"  table   {summary.results}")
    if report_path is not None:
        print(f"  report  {report_path}")
    return 0


def read_study(path: str | Path) -> Study:
    """:func:`~centripush.design.study.load_study`, telling a case file apart."""
    try:
        return load_study(path)
    except CaseError:
        if file_kind(path) == "case":
            raise CaseError(
                path,
                "(file)",
                "this is a case file, not a study; a study names a case in `base` "
                "(docs/study-file.md)",
            ) from None
        raise
