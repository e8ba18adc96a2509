"""Benchmark: a study on a real Dask cluster of one and of two worker processes.

Starts ``dask scheduler`` and ``dask worker --nworkers 1 --nthreads 1`` processes on this
machine (``tests/dask_cluster.py``: separate OS processes, free ports, a scratch
folder), first with one worker, then with two, and runs on each cluster
``run_study(..., scheduler=ADDRESS)`` (what ``centripush study --scheduler ADDRESS``
calls) on the 400-point map ``design/studies/speed-stiffness-map.toml`` and a
``--points``-point Sobol study over speed, stiffness and damping (``bench_study``'s):
a first run (the workers import centripush and build the CasADi functions of each
layout), then ``--repeat`` runs on the same workers, each with the load average before
and after.  Points per minute of the repeated runs (the best and the median), the ratio
of two workers to one, and whether every table equals the local pool's (wall times
aside).  The machine may be shared: the load averages say how much.  The numbers go to
stdout and to the ``bench_dask`` section of ``benchmarks/RESULTS.md``.

    .venv/bin/python benchmarks/bench_dask.py [--points N] [--repeat R] [--pool-workers N]
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
sys.path.insert(0, str(Path(__file__).resolve().parent))
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))  # dask_cluster

from _results import Section
from bench_study import sobol_study
from dask_cluster import DaskCluster

from centripush.design.study import (
    RunSummary,
    Study,
    bundled_study,
    groups_of,
    load_study,
    read_results,
    run_study,
)
from centripush.design.study.plan import plan

_LINES: list[str] = []


def say(line: str) -> None:
    """Print a result line and keep it for ``RESULTS.md``."""
    print(line, flush=True)
    _LINES.append(line)


def _strip(rows: list[dict[str, str]]) -> list[dict[str, str]]:
    return [{k: v for k, v in r.items() if k != "wall_time"} for r in rows]


def _load() -> str:
    return f"{os.getloadavg()[0]:.1f}"


def _own(run: RunSummary) -> float:
    """s, the points' own time (the sum of their ``wall_time``)."""
    return sum(float(r["wall_time"]) for r in run.records)


def on_cluster(
    studies: list[tuple[str, Study]], refs: dict[str, list[dict[str, str]]], n: int, repeat: int
) -> dict[str, list[float]]:
    """Every study on a fresh cluster of ``n`` workers: points/min of each repeated run."""
    rates: dict[str, list[float]] = {}
    with tempfile.TemporaryDirectory() as tmp, DaskCluster(Path(tmp) / "cluster", n) as cluster:
        say(f"cluster of {n} worker{'s' if n > 1 else ''} at {cluster.address}:")
        for label, study in studies:
            points = len(plan(study))
            first = run_study(study, Path(tmp) / f"{label}-first", scheduler=cluster.address)
            same = _strip(read_results(first.results)) == refs[label]
            say(f"  {label}: first run {first.wall_time:6.1f} s (imports, CasADi builds)")
            rates[label] = []
            for i in range(repeat):
                before = _load()
                run = run_study(study, Path(tmp) / f"{label}-{i}", scheduler=cluster.address)
                same = same and _strip(read_results(run.results)) == refs[label]
                rate = 60 * points / run.wall_time
                rates[label].append(rate)
                busy = 100 * _own(run) / (n * run.wall_time)
                say(f"    run {i + 1}: {run.wall_time:6.2f} s {rate:8.0f} points/min, "
                    f"points' own time {_own(run):6.2f} s ({busy:3.0f} % of {n} x wall), "
                    f"load average {before} -> {_load()}")  # fmt: skip
            say(f"    tables equal the pool's: {same}")
    return rates


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--points", type=int, default=2000, help="points of the Sobol study")
    ap.add_argument("--repeat", type=int, default=3, help="timed runs per cluster and study")
    ap.add_argument("--pool-workers", type=int, default=os.cpu_count() or 1)
    args = ap.parse_args()
    studies = [("map", load_study(bundled_study("speed-stiffness-map")))]
    if args.points > 0:
        studies.append(("sobol", sobol_study(args.points)))
    say(f"machine: {os.cpu_count()} cores, load average at the start {_load()}")
    refs: dict[str, list[dict[str, str]]] = {}
    with tempfile.TemporaryDirectory() as tmp:
        for label, study in studies:
            say(f"{label}: {study.name}, {len(plan(study))} points in {len(groups_of(study))} "
                f"tasks (warm groups)")  # fmt: skip
            pool = run_study(study, Path(tmp) / label, workers=args.pool_workers)
            refs[label] = _strip(read_results(pool.results))
    rates = {n: on_cluster(studies, refs, n, args.repeat) for n in (1, 2)}
    say("scaling (points/min of the timed runs: best, median):")
    for label, _ in studies:
        one, two = rates[1][label], rates[2][label]
        say(f"  {label}: 1 worker {max(one):8.0f}, {statistics.median(one):8.0f}   "
            f"2 workers {max(two):8.0f}, {statistics.median(two):8.0f}   "
            f"2/1: best x{max(two) / max(one):.2f}, median "
            f"x{statistics.median(two) / statistics.median(one):.2f}")  # fmt: skip
    say(f"load average at the end {_load()} (1, 5, 15 min: "
        f"{', '.join(f'{x:.1f}' for x in os.getloadavg())})")  # fmt: skip
    section = Section("bench_dask", "a study on a real Dask cluster: one worker and two")
    section.note(
        "- `dask scheduler` and `dask worker --nworkers 1 --nthreads 1` processes on this "
        "machine (`tests/dask_cluster.py`); `run_study(..., scheduler=ADDRESS)`, the call "
        "behind `centripush study --scheduler ADDRESS`"
    )
    section.note(
        "- the machine is shared (2 cores): read the ratio with the load averages; "
        "two workers can only beat one by the core the other jobs leave free"
    )
    section.note("")
    section.note("```")
    for line in _LINES:
        section.note(line)
    section.note("```")
    section.write()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
