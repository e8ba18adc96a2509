"""Benchmark: the 400-point speed × stiffness periodic map, process pool vs serial.

Runs ``design/studies/speed-stiffness-map.toml`` (MODEL.md §9; issue 6 asks for it to
finish within 60 s on a 2-core machine) on the local process pool and, with
``--serial``, in one process; prints points per second, the ratio, and checks that
both tables agree (wall times aside).  Then measures the warm start the study uses
(``design.study.evaluate_group``: one ``SteadyStateModel`` carried along each run of a
stiffness line) against solving every point cold (``evaluate_point``): points per
second, statuses, and the largest relative difference of any output.

    .venv/bin/python benchmarks/bench_study.py [--workers N] [--serial]
        [--warm-points N] [--warm-only]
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

from centripush.design.study import (
    bundled_study,
    evaluate_group,
    evaluate_point,
    groups_of,
    load_study,
    plan,
    read_results,
    run_study,
)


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
    print(f"warm start over {len(pts)} points (serial, {len(groups)} warm groups):")
    print(f"  cold  {t_cold:7.2f} s   {len(pts) / t_cold:7.1f} points/s")
    print(f"  warm  {t_warm:7.2f} s   {len(pts) / t_warm:7.1f} points/s   x{t_cold / t_warm:.1f}")
    print(
        f"  rows bit-identical {same}/{len(pts)}, status differs {status_diff}, "
        f"largest relative difference {worst:.2e}"
    )


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    ap.add_argument("--serial", action="store_true", help="also run in one process")
    ap.add_argument("--warm-points", type=int, default=100, help="points for the warm test")
    ap.add_argument("--warm-only", action="store_true", help="only the warm-start test")
    args = ap.parse_args()
    if args.warm_only:
        warm_vs_cold(args.warm_points)
        return 0
    study = load_study(bundled_study("speed-stiffness-map"))
    n = len(plan(study))
    with tempfile.TemporaryDirectory() as tmp:
        pool = run_study(study, Path(tmp) / "pool", workers=args.workers)
        pps = n / pool.wall_time
        print(f"{n}-point periodic map, load average {os.getloadavg()[0]:.1f}:")
        print(
            f"  pool ({args.workers} workers) {pool.wall_time:7.1f} s   {pps:7.1f} points/s   "
            f"{'within' if pool.wall_time <= 60 else 'OVER'} the 60 s target   {pool.counts}"
        )
        if args.serial:
            serial = run_study(study, Path(tmp) / "serial", workers=1)
            same = _strip(read_results(serial.results)) == _strip(read_results(pool.results))
            print(
                f"  serial             {serial.wall_time:7.1f} s   {n / serial.wall_time:7.1f} "
                f"points/s   pool speed-up x{serial.wall_time / pool.wall_time:.2f}   "
                f"tables identical: {same}"
            )
    if args.warm_points > 0:
        warm_vs_cold(min(args.warm_points, n))
    return 0 if math.isfinite(pps) else 1


if __name__ == "__main__":
    raise SystemExit(main())
