"""Benchmark: the 400-point speed × stiffness periodic map, process pool vs serial.

Runs ``design/studies/speed-stiffness-map.toml`` (``docs/study-file.md``; the target is
60 s on a 2-core machine) on the local process pool and, with
``--serial``, in one process; prints points per second, the ratio, and checks that
both tables agree (wall times aside).  Then measures the warm start the study uses
(``design.study.evaluate_group``: one ``SteadyStateModel`` carried along each run of a
stiffness line) against solving every point cold (``evaluate_point``): points per
second, statuses, and the largest relative difference of any output.  The numbers go
to stdout and to the ``bench_study`` section of ``benchmarks/RESULTS.md`` (with the
date, the commit and the machine).

    .venv/bin/python benchmarks/bench_study.py [--workers N] [--serial]
        [--warm-points N] [--warm-only]
"""

from __future__ import annotations

import argparse
import datetime
import math
import os
import platform
import subprocess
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

RESULTS = Path(__file__).resolve().parent / "RESULTS.md"
SECTION = "## bench_study"
_LINES: list[str] = []


def say(line: str) -> None:
    """Print a result line and keep it for ``RESULTS.md``."""
    print(line)
    _LINES.append(line)


def record() -> None:
    """Replace this benchmark's section of ``RESULTS.md`` with the lines of this run."""
    try:
        commit = subprocess.run(
            ["git", "rev-parse", "--short", "HEAD"],
            capture_output=True,
            text=True,
            cwd=RESULTS.parent,
            check=False,
        ).stdout.strip()
    except OSError:
        commit = ""
    stamp = datetime.datetime.now(datetime.UTC).strftime("%Y-%m-%d %H:%M UTC")
    machine = f"{platform.machine()}, {os.cpu_count()} CPUs, Python {platform.python_version()}"
    body = [SECTION, "", f"{stamp}, commit {commit or '?'}, {machine}", "", "```", *_LINES, "```"]
    text = RESULTS.read_text(encoding="utf-8") if RESULTS.exists() else "# Benchmark results\n"
    head, _, rest = text.partition(SECTION)
    tail = rest.split("\n## ", 1)[1] if "\n## " in rest else ""
    parts = [head.rstrip("\n"), "\n".join(body)] + ([f"## {tail}".rstrip("\n")] if tail else [])
    RESULTS.write_text("\n\n".join(parts) + "\n", encoding="utf-8")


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


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    ap.add_argument("--serial", action="store_true", help="also run in one process")
    ap.add_argument("--warm-points", type=int, default=100, help="points for the warm test")
    ap.add_argument("--warm-only", action="store_true", help="only the warm-start test")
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
            f"  pool ({args.workers} workers) {pool.wall_time:7.1f} s   {pps:7.1f} points/s   "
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
    if args.warm_points > 0:
        warm_vs_cold(min(args.warm_points, n))
    record()
    return 0 if math.isfinite(pps) else 1


if __name__ == "__main__":
    raise SystemExit(main())
