"""``centripush identify CASE TRACE [TRACE ...]``: fit case keys to measured force traces
(docs/model.md §11).

``centripush identify CASE TRACE [TRACE ...] [--speeds W,...] [--fit KEY,KEY,...]
[--time-column C] [--force-column C] [--json] [--out DIR]`` runs
:func:`centripush.problems.identification.identify` on the traces (each read by
:func:`centripush.design.input.trace.load_trace`; several are one joint fit, ``--speeds``
their motor speeds in order) with the case's values as the known parameters and the
starting point.  ``--json`` prints the object of
docs/model.md §11.  ``--out DIR`` writes ``DIR/fitted.toml`` (the case file with the
identified values), ``DIR/fit.svg`` (trace, fit and residuals) and ``DIR/report.md``;
they are written into a temporary folder beside DIR and renamed into place, so DIR
never holds a half-written set.  Exit status 0 when every key is identified (``ok``),
1 when some key is not identifiable, the model does not reproduce the trace or the fit
failed, 2 on bad input (case, trace, keys, or a trace that cannot be a push of the case:
:func:`~centripush.problems.force_trace.check_trace`).
"""

from __future__ import annotations

import argparse

from centripush.design.cli.common import elapsed, read_case
from centripush.design.input.case import CaseError
from centripush.design.input.trace import (
    DEFAULT_FORCE_COLUMN,
    DEFAULT_TIME_COLUMN,
    load_trace,
    trace_error,
)
from centripush.design.output import claim_out_dir, print_json
from centripush.design.reporting.identification import text_summary, write_identification
from centripush.problems.force_trace import parse_speeds
from centripush.problems.identification import DEFAULT_FIT, FIT_KEYS, TraceCheckError, identify

NAME = "identify"
HELP = (
    "fit case keys (default friction and stiffness) to measured contact-force traces "
    "(several: one joint fit, each at its --speeds)"
)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("case", help="case file (TOML): known parameters and start values")
    parser.add_argument(
        "trace",
        nargs="+",
        help="force trace (CSV with a header row); several traces are one joint fit",
    )
    parser.add_argument(
        "--speeds",
        default=None,
        help="comma-separated motor speed of each trace, rad/s, in order (default: the "
        "case's actuator.speed for every trace)",
    )
    parser.add_argument(
        "--fit",
        default=",".join(DEFAULT_FIT),
        help=f"comma-separated case keys to estimate (default {','.join(DEFAULT_FIT)}; "
        f"any of {', '.join(FIT_KEYS)})",
    )
    parser.add_argument(
        "--time-column", default=DEFAULT_TIME_COLUMN, help="time column, s (default t_s)"
    )
    parser.add_argument(
        "--force-column",
        default=DEFAULT_FORCE_COLUMN,
        help="force column, N (default contact_force_N)",
    )
    parser.add_argument("--json", action="store_true", help="one JSON object on stdout")
    parser.add_argument("--out", default=None, help="directory for fitted.toml, fit.svg, report.md")
    parser.add_argument(
        "--uncertainty",
        action="store_true",
        help="with --out: give fitted.toml a real [uncertainty] table of the fitted platform, "
        "actuator and object keys over their 95 %% intervals (estimate ± 1.96 std errors), "
        "for a robust optimise (default: the table is written commented out)",
    )


def run(args: argparse.Namespace) -> int:
    case = read_case(args.case)
    paths = list(args.trace)
    traces = [
        load_trace(path, time_column=args.time_column, force_column=args.force_column)
        for path in paths
    ]
    keys = tuple(k.strip() for k in str(args.fit).split(",") if k.strip())
    if args.out is not None:
        claim_out_dir(args.out)  # a bad --out fails before the fit, not after it
    try:
        speeds = parse_speeds(args.speeds)
        with elapsed(f"identify {case.name}", enabled=not args.json):
            result = identify(case, traces if len(traces) > 1 else traces[0], keys, speeds=speeds)
    except TraceCheckError as exc:  # the trace cannot be a push of this case
        path = paths[exc.trace]
        raise trace_error(exc, path, args.time_column, args.force_column) from None
    except ValueError as exc:  # the input errors identify names by prefix; others are ours
        text = str(exc)
        for prefix, option, value in (
            ("speeds: ", "--speeds", str(args.speeds)),
            ("traces: ", "TRACE", " ".join(paths)),
            ("fit: ", "--fit", ",".join(keys) or "(none)"),
        ):
            if text.startswith(prefix):
                raise CaseError(option, value, text.removeprefix(prefix)) from None
        raise
    if args.out is not None:
        write_identification(result, args.case, args.out, uncertainty=args.uncertainty)
    if args.json:
        print_json(result.to_dict())
    else:
        print(text_summary(result))
    return 0 if result.ok else 1


__all__ = ["HELP", "NAME", "add_arguments", "run"]
