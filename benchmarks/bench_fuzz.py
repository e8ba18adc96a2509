"""Benchmark: mutated case and study files through the commands, in-process (issue 13).

Generates case files from the bundled cases by random edits (``tests/fuzz_inputs.py``:
extreme values, scalings over 24 decades, deletions, unknown keys; one in ten files
damaged at the byte level) and runs ``limits`` on ``--limits N`` of them (default
10,000) and ``periodic``, ``optimise`` and ``study`` (a ``limits`` study of three
speeds over the mutated case) on ``--heavy N`` (default 300) each, every run with
``--json`` through :func:`centripush.design.cli.main`.  Each run has a time limit
(``--timeout`` s, SIGALRM in the worker): a run that reaches it counts as a hang.
Prints the counts per exit status and per failure class of
:func:`fuzz_inputs.check_run` (traceback, internal, warning, non-finite,
non-physical, hang, ...) and the most frequent error keys, and writes the
``bench_fuzz`` section of ``benchmarks/RESULTS.md``.

    .venv/bin/python benchmarks/bench_fuzz.py [--limits N] [--heavy N] [--workers 2]
        [--optimise N] [--timeout S] [--seed N] [--no-write]
"""

from __future__ import annotations

import argparse
import collections
import multiprocessing
import random
import signal
import sys
import tempfile
import time
from pathlib import Path
from types import FrameType

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "tests"))

from _results import Section  # noqa: E402
from fuzz_inputs import (  # noqa: E402
    CASE_NAMES,
    EXTREMES,
    apply,
    base_data,
    check_run,
    damage,
    error_class,
    random_edits,
    run_command,
    to_toml,
)

_TIMEOUT = 60.0


class _Hang(BaseException):
    """The per-file time limit: a BaseException, so no ``except Exception`` swallows it."""


def _alarm(signum: int, frame: FrameType | None) -> None:
    raise _Hang


def _init(timeout: float) -> None:
    global _TIMEOUT
    _TIMEOUT = timeout
    signal.signal(signal.SIGALRM, _alarm)


def _file(seed: int, folder: Path, command: str) -> Path:
    """The mutated file of ``seed`` for ``command`` (a case, or a limits study over a
    mutated case; ``optimise`` mutates the one bundled case with requirements)."""
    rng = random.Random(seed)
    name = "worked-example" if command == "optimise" else rng.choice(CASE_NAMES)
    data = apply(base_data(name), random_edits(rng))
    study = command == "study"
    if study:
        speeds = [rng.choice(EXTREMES[:20]) if rng.random() < 0.3 else rng.uniform(300, 1300)]
        speeds += [rng.uniform(300, 1300) for _ in range(2)]
        data = {"compute": "limits", "base": data, "vary": {"actuator.speed": {"values": speeds}}}
    text = to_toml(data)
    path = folder / f"f{seed}.toml"
    if rng.random() < 0.1:
        path.write_bytes(damage(text, rng))
    else:
        path.write_text(text, encoding="utf-8")
    return path


def _one(task: tuple[str, int]) -> tuple[str, int, int, str | None, str, float]:
    """Run one generated file: (command, seed, exit, failure class, error key, seconds)."""
    command, seed = task
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        path = _file(seed, folder, command)
        args: list[str | Path] = [command, path, "--json"]
        if command == "study":
            args += ["--out", folder / "out", "--no-report", "--workers", "1"]
        start = time.perf_counter()
        signal.setitimer(signal.ITIMER_REAL, _TIMEOUT)
        try:
            run = run_command(args)
        except _Hang:
            return command, seed, -1, "hang", "hang", time.perf_counter() - start
        finally:
            signal.setitimer(signal.ITIMER_REAL, 0)
        elapsed = time.perf_counter() - start
        return command, seed, run.code, check_run(command, run), error_class(run), elapsed


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--limits", type=int, default=10_000)
    ap.add_argument("--heavy", type=int, default=300, help="files for periodic and study")
    ap.add_argument("--optimise", type=int, default=None, help="files for optimise (--heavy)")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--timeout", type=float, default=60.0, help="per-file limit [s]")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--no-write", action="store_true")
    args = ap.parse_args()

    tasks = [("limits", args.seed + i) for i in range(args.limits)]
    for j, command in enumerate(("periodic", "optimise", "study")):
        base = args.seed + 1_000_000 * (j + 1)
        n = args.optimise if command == "optimise" and args.optimise is not None else args.heavy
        tasks += [(command, base + i) for i in range(n)]
    # the slow optimise runs first, so that the pool ends on many short limits runs
    tasks.sort(key=lambda t: t[0] != "optimise")
    start = time.perf_counter()
    results = []
    ctx = multiprocessing.get_context("fork")
    with ctx.Pool(args.workers, initializer=_init, initargs=(args.timeout,)) as pool:
        for i, r in enumerate(pool.imap_unordered(_one, tasks, chunksize=4)):
            results.append(r)
            if r[3] is not None:
                print(f"  {r[0]} seed {r[1]}: {r[3]} (exit {r[2]}, {r[4]})", flush=True)
            if (i + 1) % 500 == 0:
                print(f"{i + 1}/{len(tasks)} in {time.perf_counter() - start:.0f} s", flush=True)
    wall = time.perf_counter() - start

    rows = []
    failures: collections.Counter[tuple[str, str]] = collections.Counter()
    keys: collections.Counter[str] = collections.Counter()
    for command in ("limits", "periodic", "optimise", "study"):
        mine = [r for r in results if r[0] == command]
        codes = collections.Counter(r[2] for r in mine)
        bad = [r for r in mine if r[3] is not None]
        for r in bad:
            failures[(command, str(r[3]))] += 1
        for r in mine:
            if r[2] == 2:
                keys[r[4]] += 1
        slowest = max((r[5] for r in mine), default=0.0)
        rows.append(
            [
                command,
                len(mine),
                codes.get(0, 0),
                codes.get(1, 0),
                codes.get(2, 0),
                codes.get(-1, 0),
                len(bad),
                f"{slowest:.1f}",
            ]
        )
    headers = ["command", "files", "exit 0", "exit 1", "exit 2", "hang", "failures", "slowest s"]
    for row in [headers, *rows]:
        print("  ".join(f"{c!s:>9}" for c in row))
    print("failure classes:", dict(failures) or "none")
    print("most frequent exit-2 keys:", keys.most_common(12))
    print(f"wall time {wall:.0f} s with {args.workers} workers")

    if not args.no_write:
        section = Section("bench_fuzz", "Fuzzing the input boundary (issue 13)")
        section.note(
            f"{len(tasks)} generated files (seed {args.seed}), {args.workers} worker processes, "
            f"per-file limit {args.timeout:g} s (a run reaching it is a hang); "
            f"wall time {wall:.0f} s."
        )
        section.table(headers, rows)
        section.note(
            "Failure classes (tests/fuzz_inputs.py check_run): "
            + (", ".join(f"{c} {k}: {n}" for (c, k), n in sorted(failures.items())) or "none")
            + "."
        )
        section.table(["exit-2 key", "files"], keys.most_common(12))
        section.write()
    return 1 if failures else 0


if __name__ == "__main__":
    raise SystemExit(main())
