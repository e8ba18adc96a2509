"""Benchmark: periodic studies on the process pool, serially and on local Dask.

Runs ``design/studies/speed-stiffness-map.toml`` (the 400-point speed × stiffness map,
``docs/study-file.md``) on the local process pool and, with ``--serial``, in one
process; then ``--scattered``-point Sobol studies over speed, stiffness and damping,
and over speed, stiffness and friction, and ``--draws`` draws of
``design/studies/friction-robustness.toml`` (warm chains of near neighbours,
``design.study.plan.neighbour_chain``) on the pool, with ``--serial`` serially too and
with ``--dask`` on a local Dask cluster of 1 and 2 workers (the cluster start, the
first run, a second run on the same workers and the round trip of an empty task
apart; the scaling is the second runs'); points per minute, and whether the tables
agree (wall times aside).
Then the warm start of the grid (``evaluate_group``) against cold per-point solves
(``evaluate_point``): points per second, statuses, the largest relative difference.
The numbers go to stdout and to the ``bench_study`` section of ``benchmarks/RESULTS.md``
(``benchmarks/_results.py``: date, commit, machine).

``--cli N [N ...]``: only N-point Sobol studies (speed, stiffness, damping) run end to end from
the command line (``centripush study FILE --out DIR --no-report --json`` in a new
process: start-up, plan, pool, table), ``--rounds`` times; points per minute (best and
median) with the load average, in its own section (``bench_study_cli``).

    .venv/bin/python benchmarks/bench_study.py [--workers N] [--serial] [--dask]
        [--scattered N] [--warm-points N] [--warm-only] [--cli N [N ...] [--rounds R]]
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
sys.path.insert(0, str(Path(__file__).resolve().parent))

from _results import Section

from centripush.design.input.study_file import study_from_dict
from centripush.design.study import (
    RunSummary,
    Study,
    bundled_study,
    evaluate_group,
    evaluate_point,
    groups_of,
    load_study,
    read_results,
    run_study,
)
from centripush.design.study.plan import plan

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


def _busy(run: RunSummary, workers: int) -> str:
    """The points' own time (the sum of their ``wall_time``) and its share of
    ``workers`` × the run's wall time: below 100 % is overhead or waiting for a core."""
    own = sum(float(r["wall_time"]) for r in run.records)
    return f"points' own time {own:5.1f} s ({100 * own / (workers * run.wall_time):3.0f} %)"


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


#: the third axis of the scattered studies: damping, or friction (robustness draws)
THIRD = {
    "damping": ("manipulator.damping", {"from": 0.02, "to": 0.2, "scale": "log"}),
    "friction": ("platform.friction", {"from": 0.3, "to": 0.5}),
}


def sobol_study(points: int, method: str = "sobol", third: str = "damping") -> Study:
    """A scattered periodic study of the paper platform over speed, stiffness and the
    ``third`` axis (the ranges of the 400-point map; b from 0.02 to 0.2 N s/m or μ from
    0.3 to 0.5)."""
    key, spec = THIRD[third]
    data = {
        "name": f"{method}-speed-stiffness-{third}",
        "base": "../cases/paper-platform.toml",
        "compute": "periodic",
        "outputs": ["mean_force", "ripple", "min_force", "time_constant"],
        "vary": {
            "actuator.speed": {"from": 750.0, "to": 1120.0},
            "manipulator.stiffness": {"from": 20.0, "to": 1e4, "scale": "log"},
            key: spec,
        },
        "sampling": {"method": method, "points": points, "seed": 3},
    }
    return study_from_dict(data, bundled_study("speed-stiffness-map"))


def robustness_draws(points: int) -> Study:
    """``design/studies/friction-robustness.toml`` (μ ~ N(0.4, 0.04) by LHS at the
    worked example's optimised design) with ``points`` draws."""
    return dataclasses.replace(load_study(bundled_study("friction-robustness")), points=points)


def dask_scaling(study: Study, ref: list[dict[str, str]], t_serial: float | None) -> None:
    """The study on a local Dask cluster of 1 and 2 workers: the cluster start, the run
    (a client connected to the running cluster) and the round trip of an empty task
    (submit → result, median of 50) apart."""
    import logging

    from distributed import Client, LocalCluster

    tasks = len(groups_of(study))
    points = len(plan(study))
    walls: dict[int, float] = {}
    for n in (1, 2):
        t0 = time.perf_counter()
        cluster = LocalCluster(
            n_workers=n,
            threads_per_worker=1,
            processes=True,
            dashboard_address=":0",
            silence_logs=logging.ERROR,
        )
        t_start = time.perf_counter() - t0
        try:
            with Client(cluster) as client:
                trips = []
                for _ in range(50):
                    t1 = time.perf_counter()
                    client.submit(_empty, pure=False).result()
                    trips.append(time.perf_counter() - t1)
            trip = sorted(trips)[len(trips) // 2]
            with tempfile.TemporaryDirectory() as tmp:
                first = run_study(
                    study, Path(tmp) / "first", workers=n, scheduler=cluster.scheduler_address
                )
                # again on the same workers: imported, CasADi functions of every layout
                # built (a fresh process builds each layout's functions once)
                run = run_study(
                    study, Path(tmp) / "again", workers=n, scheduler=cluster.scheduler_address
                )
                same = _strip(read_results(first.results)) == ref
                same = same and _strip(read_results(run.results)) == ref
                busy = _busy(run, n)
        finally:
            cluster.close()
        walls[n] = run.wall_time
        extra = f"   x{walls[1] / run.wall_time:.2f} of 1 worker" if n > 1 else ""
        if t_serial is not None:
            extra += f"   x{t_serial / run.wall_time:.2f} of serial"
        label = f"dask local {n} worker{'s' if n > 1 else ' '}"
        say(f"  {label} start {t_start:5.1f} s, first run {first.wall_time:5.1f} s, again "
            f"{run.wall_time:5.1f} s {60 * points / run.wall_time:8.0f} points/min "
            f"({tasks} tasks), empty task {trip * 1e3:.1f} ms   {busy}   "
            f"tables identical: {same}{extra}")  # fmt: skip


def _empty() -> None:
    """An empty Dask task (its round trip is the per-task overhead)."""


def scattered(study: Study, label: str, workers: int, serial: bool, dask: bool) -> None:
    """A scattered study on the pool, optionally serial and on local Dask with 1 and 2
    workers: points per minute, tables compared, Dask's start, run and per-task cost."""
    points = len(plan(study))
    tasks = len(groups_of(study))
    say(f"{label}, {points} points, {tasks} tasks, load average {os.getloadavg()[0]:.1f}:")
    with tempfile.TemporaryDirectory() as tmp:
        pool = run_study(study, Path(tmp) / "pool", workers=workers)
        ref = _strip(read_results(pool.results))
        say(f"  pool ({workers} workers) {pool.wall_time:7.1f} s   "
            f"{60 * points / pool.wall_time:8.0f} points/min   {_busy(pool, workers)}   "
            f"{pool.counts}")  # fmt: skip
        t_serial = None
        if serial:
            one = run_study(study, Path(tmp) / "serial", workers=1)
            t_serial = one.wall_time
            same = _strip(read_results(one.results)) == ref
            rate = 60 * points / one.wall_time
            say(f"  serial             {one.wall_time:7.1f} s   {rate:8.0f} points/min   "
                f"{_busy(one, 1)}   tables identical: {same}")  # fmt: skip
    if dask:
        dask_scaling(study, ref, t_serial)


def cli_studies(sizes: list[int], rounds: int, workers: int) -> int:
    """:func:`cli_study` for every size, then this benchmark's ``bench_study_cli`` section."""
    for points in sizes:
        if cli_study(points, rounds, workers):
            return 1
    section = Section("bench_study_cli", "a Sobol study end to end from the command line")
    section.note("```")
    for line in _LINES:
        section.note(line)
    section.note("```")
    section.note("")
    section.note(
        "Wall time of `centripush study FILE --out DIR --no-report --json` in a new process "
        "(Python start-up, imports, plan, the pool, points.jsonl and results.csv). "
        "Load average: 1 min, after each run (2 cores, shared with other engineers' jobs)."
    )
    section.write()
    return 0


def cli_study(points: int, rounds: int, workers: int) -> int:
    """The ``points``-point Sobol study of :func:`sobol_study` (damping) from the command
    line, ``rounds`` times: wall time of the whole process, points per minute."""
    root = Path(__file__).resolve().parents[1]
    base = root / "design" / "cases" / "paper-platform.toml"
    text = f"""name = "sobol-cli"
base = "{base}"
compute = "periodic"
outputs = ["mean_force", "ripple", "min_force", "time_constant"]
[vary]
"actuator.speed" = {{ from = 750.0, to = 1120.0 }}
"manipulator.stiffness" = {{ from = 20.0, to = 1e4, scale = "log" }}
"manipulator.damping" = {{ from = 0.02, to = 0.2, scale = "log" }}
[sampling]
method = "sobol"
points = {points}
seed = 3
"""
    walls, loads, counts, tables = [], [], None, []
    with tempfile.TemporaryDirectory() as tmp:
        study_file = Path(tmp) / "sobol-cli.toml"
        study_file.write_text(text)
        for i in range(rounds):
            out = Path(tmp) / f"run{i}"
            cmd = [sys.executable, "-m", "centripush.design.cli", "study", str(study_file)]
            cmd += ["--out", str(out), "--workers", str(workers), "--no-report", "--json"]
            t0 = time.perf_counter()
            done = subprocess.run(cmd, cwd=root, capture_output=True, text=True, check=False)
            walls.append(time.perf_counter() - t0)
            loads.append(os.getloadavg()[0])
            if done.returncode not in (0, 1):  # 1: some points failed (infeasible)
                print(done.stderr)
                return 1
            counts = json.loads(done.stdout)["counts"]
            tables.append(_strip(read_results(out / "results.csv")))
    rates = sorted(60 * points / w for w in walls)
    same = all(t == tables[0] for t in tables)
    say(f"Sobol periodic study (speed, stiffness, damping), {points} points, {workers} "
        f"workers, from the command line, {rounds} runs:")  # fmt: skip
    for w, load in zip(walls, loads, strict=True):
        say(f"  {w:6.1f} s   {60 * points / w:8.0f} points/min   load average {load:.1f}")
    say(f"  best {rates[-1]:.0f} points/min, median {rates[len(rates) // 2]:.0f} points/min; "
        f"tables of the runs identical: {same}; {counts}")  # fmt: skip
    return 0


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    ap.add_argument("--serial", action="store_true", help="also run in one process")
    ap.add_argument("--warm-points", type=int, default=100, help="points for the warm test")
    ap.add_argument("--warm-only", action="store_true", help="only the warm-start test")
    ap.add_argument("--scattered", type=int, default=2000, help="points of the Sobol study")
    ap.add_argument("--dask", action="store_true", help="also run it on local Dask (1, 2)")
    ap.add_argument("--draws", type=int, default=2000, help="friction-robustness draws")
    ap.add_argument(
        "--cli", type=int, nargs="+", default=[], help="only N-point studies from the CLI"
    )
    ap.add_argument("--rounds", type=int, default=3, help="runs of the --cli study")
    args = ap.parse_args()
    if args.cli:
        return cli_studies(args.cli, args.rounds, args.workers)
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
        for third in THIRD:
            scattered(
                sobol_study(args.scattered, third=third),
                f"Sobol periodic study (speed, stiffness, {third})",
                args.workers,
                args.serial,
                args.dask,
            )
    if args.draws > 0:
        scattered(
            robustness_draws(args.draws),
            "friction-robustness.toml draws (μ normal, worked-example design)",
            args.workers,
            args.serial,
            args.dask,
        )
    if args.warm_points > 0:
        warm_vs_cold(min(args.warm_points, n))
    record()
    return 0 if math.isfinite(pps) else 1


if __name__ == "__main__":
    raise SystemExit(main())
