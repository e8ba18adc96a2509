"""Benchmark: generated force traces through ``identify --json``, in-process (issue 26).

Each seed is one CSV trace of ``tests/fuzz_traces.py`` (a short synthetic push of the
bundled ``identify-example`` with one or two random edits: wrong units, damaged rows and
cells, renamed or missing columns, BOM, CRLF, binary noise, and traces with no push in
them).  Every trace runs as ``centripush identify CASE TRACE --json`` through
:func:`centripush.design.cli.main` in a pool of ``--workers`` processes, each run under a
time limit (``--timeout`` s, SIGALRM): a run that reaches it is a hang.  A run breaks the
rules (:func:`fuzz_traces.check_identify`) with a traceback, an internal error (exit 3),
an exit code other than 0, 1, 2, more than one error line, or ``ok`` on a trace without a
push; a failing trace is kept in ``tests/corpus/`` as ``fuzz-trace-SEED.csv``.  Prints
the counts per edit, exit code and failure class and writes the ``bench_fuzz_traces``
section of ``benchmarks/RESULTS.md``.

    .venv/bin/python benchmarks/bench_fuzz_traces.py [--traces N] [--workers 2]
        [--timeout S] [--seed N] [--no-write]
"""

from __future__ import annotations

import argparse
import collections
import multiprocessing
import signal
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "tests"))

import bench_fuzz  # noqa: E402  (the per-run time limit: _init, _Hang)
from _results import Section  # noqa: E402
from bench_fuzz import _Hang, _init  # noqa: E402
from fuzz_inputs import run_command  # noqa: E402
from fuzz_traces import CASE, check_identify, trace_text  # noqa: E402

CORPUS = ROOT / "tests" / "corpus"


def _one(seed: int) -> tuple[int, str, bool, int, str | None, float]:
    """One trace: (seed, edit, push in it, exit code, failure class, seconds)."""
    data, edit, push = trace_text(seed)
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / f"trace{seed}.csv"
        path.write_bytes(data)
        start = time.perf_counter()
        signal.setitimer(signal.ITIMER_REAL, bench_fuzz._TIMEOUT)
        try:
            run = run_command(["identify", CASE, path, "--json"])
            code, failure = run.code, check_identify(run, push)
        except _Hang:
            code, failure = -1, "hang"
        finally:
            signal.setitimer(signal.ITIMER_REAL, 0)
        elapsed = time.perf_counter() - start
    if failure is not None:  # keep the reproducer
        (CORPUS / f"fuzz-trace-{seed}.csv").write_bytes(data)
    return seed, edit, push, code, failure, elapsed


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--traces", type=int, default=10_000)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--timeout", type=float, default=120.0, help="per-trace limit [s]")
    ap.add_argument("--seed", type=int, default=0, help="first seed")
    ap.add_argument("--no-write", action="store_true")
    args = ap.parse_args()
    seeds = range(args.seed, args.seed + args.traces)
    start = time.perf_counter()
    results = []
    ctx = multiprocessing.get_context("spawn")
    with ctx.Pool(args.workers, initializer=_init, initargs=(args.timeout,)) as pool:
        for i, res in enumerate(pool.imap_unordered(_one, seeds, chunksize=8), 1):
            results.append(res)
            if i % 500 == 0:
                print(f"{i} of {args.traces} traces, {time.perf_counter() - start:.0f} s")
    wall = time.perf_counter() - start
    edits = collections.Counter(e.split(" + ")[0] for _, e, *_ in results)
    codes = collections.Counter(c for *_, c, _, _ in results)
    failures = collections.Counter(f for *_, f, _ in results if f is not None)
    no_push = [r for r in results if not r[2]]
    slowest = max(results, key=lambda r: r[5])
    print(f"{len(results)} traces in {wall:.0f} s; exit codes {dict(codes)}")
    print(f"failures: {dict(failures) or 'none'}; slowest {slowest[5]:.1f} s ({slowest[1]})")
    section = Section("bench_fuzz_traces", "Fuzzed force traces through identify")
    section.note(
        f"{len(results)} generated traces (seeds {args.seed}..{args.seed + args.traces - 1}) "
        f"through `identify identify-example TRACE --json` in {wall:.0f} s on "
        f"{args.workers} workers, each under a {args.timeout:g} s limit. {len(no_push)} of "
        "them hold no push (zeros, a constant, noise alone, the samples before contact, a "
        "push scaled by 1e-9)."
    )
    section.table(
        ["outcome", "traces"],
        [
            ["exit 0 (ok)", codes.get(0, 0)],
            ["exit 1 (not_identifiable, model_mismatch, failed)", codes.get(1, 0)],
            ["exit 2 (input error, one line)", codes.get(2, 0)],
            ["tracebacks", failures.get("traceback", 0)],
            ["internal errors (exit 3)", failures.get("internal", 0)],
            ["hangs", failures.get("hang", 0)],
            ["ok on a trace without a push", failures.get("ok without a push", 0)],
            ["other rule broken", sum(failures.values()) - sum(
                failures.get(k, 0) for k in ("traceback", "internal", "hang", "ok without a push")
            )],
        ],
    )  # fmt: skip
    section.table(["edit", "traces"], sorted(edits.items(), key=lambda kv: -kv[1]))
    section.note(f"Slowest trace: {slowest[5]:.1f} s ({slowest[1]}).")
    if not args.no_write:
        print(f"wrote {section.write()}")
    return 1 if failures else 0


if __name__ == "__main__":
    raise SystemExit(main())
