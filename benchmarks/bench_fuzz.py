"""Benchmark: mutated case and study files through the commands, in-process (issues 13, 26).

Generates case files from the bundled cases by random edits (``tests/fuzz_inputs.py``:
extreme values, scalings over 24 decades, deletions, unknown keys; one in ten files
damaged at the byte level) and runs ``limits`` on ``--limits N`` of them (default
10,000) and ``periodic``, ``optimise`` and ``study`` (a ``limits`` study of three
speeds over the mutated case) on ``--heavy N`` (default 300) each, every run with
``--json`` through :func:`centripush.design.cli.main`.  Each run has a time limit
(``--timeout`` s, SIGALRM in the worker): a run that reaches it counts as a hang.
Planar cases (issue 26): ``--planar N`` mutated planar cases (default 100) through
``simulate --duration 0.05`` and ``--planar-limits N`` (default 20) through ``limits``
(a free planar run each).  The Python API: ``--api N`` (default 200) random calls of
``cp.limits``, ``cp.periodic_orbit``, ``cp.simulate``, ``cp.optimise`` and
``cp.replace_dotted`` with bad or numpy arguments and settings
(:func:`fuzz_inputs.run_api`: a result, or TypeError/ValueError/CaseError naming the
argument).  A failing generated file is kept in ``tests/corpus/`` as
``fuzz-COMMAND-SEED.toml`` (a reproducer for the regression tests).
Prints the counts per exit status and per failure class of
:func:`fuzz_inputs.check_run` (traceback, internal, warning, non-finite,
non-physical, hang, ...) and the most frequent error keys, and writes the
``bench_fuzz`` section of ``benchmarks/RESULTS.md``.

    .venv/bin/python benchmarks/bench_fuzz.py [--limits N] [--heavy N] [--workers 2]
        [--optimise N] [--planar N] [--planar-limits N] [--api N] [--timeout S]
        [--seed N] [--no-write]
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
    PLANAR_NAMES,
    api_call,
    apply,
    apply_planar,
    base_data,
    check_run,
    damage,
    error_class,
    planar_base_data,
    planar_toml,
    random_edits,
    random_planar_edits,
    run_api,
    run_command,
    to_toml,
)

CORPUS = ROOT / "tests" / "corpus"
#: the commands of the generated files, in the table's order
COMMANDS = ("limits", "periodic", "optimise", "study", "planar-simulate", "planar-limits", "api")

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
    if command.startswith("planar"):
        data = apply_planar(planar_base_data(rng.choice(PLANAR_NAMES)), random_planar_edits(rng))
        path = folder / f"f{seed}.toml"
        text = planar_toml(data)
        if rng.random() < 0.1:
            path.write_bytes(damage(text, rng))
        else:
            path.write_text(text, encoding="utf-8")
        return path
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
    if command == "api":
        return _api(seed)
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        path = _file(seed, folder, command)
        sub = command.removeprefix("planar-")
        args: list[str | Path] = [sub, path, "--json"]
        if command == "study":
            args += ["--out", folder / "out", "--no-report", "--workers", "1"]
        if command == "planar-simulate":
            args += ["--duration", "0.05"]
        start = time.perf_counter()
        signal.setitimer(signal.ITIMER_REAL, _TIMEOUT)
        try:
            run = run_command(args)
            failure = None if sub != command else check_run(command, run)
            if sub != command:  # planar JSON: the exit and stderr rules, not 1-D physics
                failure = check_run("planar", run)
        except _Hang:
            failure, run = "hang", None
        finally:
            signal.setitimer(signal.ITIMER_REAL, 0)
        elapsed = time.perf_counter() - start
        if failure is not None:  # keep the reproducer
            kept = CORPUS / f"fuzz-{command}-{seed}.toml"
            kept.write_bytes(
                f"# bench_fuzz reproducer ({command}, seed {seed}): {failure}\n".encode()
                + path.read_bytes()
            )
        if run is None:
            return command, seed, -1, "hang", "hang", elapsed
        return command, seed, run.code, failure, error_class(run), elapsed


def _api(seed: int) -> tuple[str, int, int, str | None, str, float]:
    """One random Python API call (:func:`fuzz_inputs.api_call`)."""
    rng = random.Random(seed)
    name, kwargs = api_call(rng)
    start = time.perf_counter()
    signal.setitimer(signal.ITIMER_REAL, _TIMEOUT)
    try:
        failure = run_api(name, kwargs)
    except _Hang:
        failure = "hang"
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
    code = 0 if failure is None else 3
    return "api", seed, code, failure, name, time.perf_counter() - start


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--limits", type=int, default=10_000)
    ap.add_argument("--heavy", type=int, default=300, help="files for periodic and study")
    ap.add_argument("--optimise", type=int, default=None, help="files for optimise (--heavy)")
    ap.add_argument("--planar", type=int, default=100, help="planar files for simulate")
    ap.add_argument("--planar-limits", type=int, default=20, help="planar files for limits")
    ap.add_argument("--api", type=int, default=200, help="random Python API calls")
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
    for j, (command, n) in enumerate(
        (("planar-simulate", args.planar), ("planar-limits", args.planar_limits), ("api", args.api))
    ):
        base = args.seed + 1_000_000 * (j + 4)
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
    for command in COMMANDS:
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
                codes.get(3, 0),
                codes.get(-1, 0),
                len(bad),
                f"{slowest:.1f}",
            ]
        )
    headers = [
        "command", "files", "exit 0", "exit 1", "exit 2", "exit 3", "hang", "failures",
        "slowest s",
    ]  # fmt: skip
    for row in [headers, *rows]:
        print("  ".join(f"{c!s:>9}" for c in row))
    print("failure classes:", dict(failures) or "none")
    print("most frequent exit-2 keys:", keys.most_common(12))
    print(f"wall time {wall:.0f} s with {args.workers} workers")

    if not args.no_write:
        section = Section("bench_fuzz", "Fuzzing the input boundary (issues 13, 26)")
        section.note(
            f"{len(tasks)} generated files (seed {args.seed}), {args.workers} worker processes, "
            f"per-file limit {args.timeout:g} s (a run reaching it is a hang); "
            f"wall time {wall:.0f} s.  planar-simulate: `simulate --duration 0.05` on mutated "
            "planar cases; planar-limits: `limits` on them; api: random Python API calls "
            "(exit 0: the call kept its contract, 3: it did not)."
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
