"""Benchmark: periodic studies on the process pool, serially and on local Dask.

Runs ``design/studies/speed-stiffness-map.toml`` (the 400-point speed × stiffness map,
``docs/study-file.md``) on the local process pool and, with ``--serial``, in one
process; then a ``--scattered``-point Sobol study over speed, stiffness and damping
(warm chains of near neighbours, ``design.study.plan.neighbour_chain``) on the pool,
with ``--serial`` serially too and with ``--dask`` on a local Dask cluster of 1 and 2
workers (overhead per task: the worker time beyond the serial run, per task, cluster
start included); points per minute, and whether the tables agree (wall times aside).
Then the warm start of the grid (``evaluate_group``) against cold per-point solves
(``evaluate_point``): points per second, statuses, the largest relative difference.
The numbers go to stdout and to the ``bench_study`` section of ``benchmarks/RESULTS.md``
(``benchmarks/_results.py``: date, commit, machine).

    .venv/bin/python benchmarks/bench_study.py [--workers N] [--serial] [--dask]
        [--scattered N] [--warm-points N] [--warm-only]
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
sys.path.insert(0, str(Path(__file__).resolve().parent))

from _results import Section

from centripush.design.study import (
    Study,
    bundled_study,
    evaluate_group,
    evaluate_point,
    groups_of,
    load_study,
    plan,
    read_results,
    run_study,
)
from centripush.design.study.studyfile import study_from_dict

_LINES: list[str] = []


def say(line: str) -> None:
    """Print a result line and keep it for ``RESULTS.md``."""
    print(line)
    _LINES.append(line)


def record() -> None:
    """Replace this benchmark's section of ``RESULTS.md`` with the lines of this run."""
    section = Section("bench_study", "periodic studies: pool, serial, Dask, warm groups")
    section.note(f"- load average at the end: {os.getloadavg()[0]:.1f} (2 cores, shared)")
    section.note("")
    section.note("```")
    for line in _LINES:
        section.note(line)
    section.note("```")
    section.write()


def _strip(rows: list[dict[str, str]]) -> list[dict[str, str]]:
    return [{k: v for k, v in r.items() if k != "wall_time"} for r in rows]


def warm_vs_cold(points: int) -> None:
    """The study's warm groups along the grid's stiffness lines vs cold per-point solves."""
    study = load_study(bundled_study("speed-stiffness-map"))
    groups = [g for g in groups_of(study) if g[0].index < points]
    pts = [p for g in groups for p in g]
    base = study.base
    t0 = time.perf_counter()
    cold = [evaluate_point(base, p) for p in pts]
    t_cold = time.perf_counter() - t0
    t0 = time.perf_counter()
    warm = [r for g in groups for r in evaluate_group(base, g)]
    t_warm = time.perf_counter() - t0
    status_diff, worst = 0, 0.0
    for rc, rw in zip(cold, warm, strict=True):
        if rc["status"] != rw["status"]:
            status_diff += 1
            continue
        for key, va in (rc["outputs"] or {}).items():
            vb = rw["outputs"][key]
            if isinstance(va, float) and isinstance(vb, float) and va != 0:
                worst = max(worst, abs(vb - va) / abs(va))
    same = sum(rc["outputs"] == rw["outputs"] for rc, rw in zip(cold, warm, strict=True))
    say(f"warm start over {len(pts)} points (serial, {len(groups)} warm groups):")
    say(f"  cold  {t_cold:7.2f} s   {len(pts) / t_cold:7.1f} points/s")
    say(f"  warm  {t_warm:7.2f} s   {len(pts) / t_warm:7.1f} points/s   x{t_cold / t_warm:.1f}")
    say(
        f"  rows bit-identical {same}/{len(pts)}, status differs {status_diff}, "
        f"largest relative difference {worst:.2e}"
    )


def sobol_study(points: int, method: str = "sobol") -> Study:
    """A scattered periodic study of the paper platform over speed, stiffness and damping
    (the ranges of the 400-point map, b from 0.02 to 0.2 N s/m)."""
    data = {
        "name": f"{method}-speed-stiffness-damping",
        "base": "../cases/paper-platform.toml",
        "compute": "periodic",
        "outputs": ["mean_force", "ripple", "min_force", "time_constant"],
        "vary": {
            "actuator.speed": {"from": 750.0, "to": 1120.0},
            "manipulator.stiffness": {"from": 20.0, "to": 1e4, "scale": "log"},
            "manipulator.damping": {"from": 0.02, "to": 0.2, "scale": "log"},
        },
        "sampling": {"method": method, "points": points, "seed": 3},
    }
    return study_from_dict(data, bundled_study("speed-stiffness-map"))


def scattered(points: int, workers: int, serial: bool, dask: bool) -> None:
    """A scattered (Sobol) study on the pool, optionally serial and on local Dask with 1
    and 2 workers: points per minute, tables compared, Dask's overhead per task."""
    study = sobol_study(points)
    tasks = len(groups_of(study))
    say(f"{points}-point Sobol periodic study (speed, stiffness, damping), {tasks} tasks, "
        f"load average {os.getloadavg()[0]:.1f}:")  # fmt: skip
    with tempfile.TemporaryDirectory() as tmp:
        pool = run_study(study, Path(tmp) / "pool", workers=workers)
        ref = _strip(read_results(pool.results))
        say(f"  pool ({workers} workers) {pool.wall_time:7.1f} s   "
            f"{60 * points / pool.wall_time:8.0f} points/min   {pool.counts}")  # fmt: skip
        t_serial = None
        if serial:
            one = run_study(study, Path(tmp) / "serial", workers=1)
            t_serial = one.wall_time
            same = _strip(read_results(one.results)) == ref
            rate = 60 * points / one.wall_time
            say(f"  serial             {one.wall_time:7.1f} s   {rate:8.0f} points/min   "
                f"tables identical: {same}")  # fmt: skip
        if dask:
            for n in (1, 2):
                t0 = time.perf_counter()
                run = run_study(study, Path(tmp) / f"dask{n}", workers=n, scheduler="local")
                wall = time.perf_counter() - t0
                same = _strip(read_results(run.results)) == ref
                extra = ""
                if t_serial is not None:
                    per = (wall * n - t_serial) / tasks  # worker time beyond the serial run
                    extra = f"   overhead {per * 1e3:.1f} ms/task (incl. cluster start)"
                label = f"dask local {n} worker{'s' if n > 1 else ' '}"
                say(f"  {label} {wall:6.1f} s   {60 * points / wall:8.0f} points/min   "
                    f"tables identical: {same}{extra}")  # fmt: skip


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    ap.add_argument("--serial", action="store_true", help="also run in one process")
    ap.add_argument("--warm-points", type=int, default=100, help="points for the warm test")
    ap.add_argument("--warm-only", action="store_true", help="only the warm-start test")
    ap.add_argument("--scattered", type=int, default=2000, help="points of the Sobol study")
    ap.add_argument("--dask", action="store_true", help="also run it on local Dask (1, 2)")
    args = ap.parse_args()
    if args.warm_only:
        warm_vs_cold(args.warm_points)
        record()
        return 0
    study = load_study(bundled_study("speed-stiffness-map"))
    n = len(plan(study))
    with tempfile.TemporaryDirectory() as tmp:
        pool = run_study(study, Path(tmp) / "pool", workers=args.workers)
        pps = n / pool.wall_time
        say(f"{n}-point periodic map, load average {os.getloadavg()[0]:.1f}:")
        say(
            f"  pool ({args.workers} workers) {pool.wall_time:7.1f} s   {pps:7.1f} points/s "
            f"({60 * pps:.0f}/min)   "
            f"{'within' if pool.wall_time <= 60 else 'OVER'} the 60 s target   {pool.counts}"
        )
        if args.serial:
            serial = run_study(study, Path(tmp) / "serial", workers=1)
            same = _strip(read_results(serial.results)) == _strip(read_results(pool.results))
            say(
                f"  serial             {serial.wall_time:7.1f} s   {n / serial.wall_time:7.1f} "
                f"points/s   pool speed-up x{serial.wall_time / pool.wall_time:.2f}   "
                f"tables identical: {same}"
            )
    if args.scattered > 0:
        scattered(args.scattered, args.workers, args.serial, args.dask)
    if args.warm_points > 0:
        warm_vs_cold(min(args.warm_points, n))
    record()
    return 0 if math.isfinite(pps) else 1


if __name__ == "__main__":
    raise SystemExit(main())
