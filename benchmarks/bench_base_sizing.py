"""Base sizing: geometric program (cvxpy) against brute-force grid enumeration.

Run: ``.venv/bin/python benchmarks/bench_base_sizing.py``.  Note the exact-target
enumeration is a 1-D scan (w eliminated through eq. 35), so it is cheap; the band
target is the honest 2-D brute force over (L, w).  For each case it prints the
wall time of ``size_base`` (all 13 gauges, one GP each, plus result assembly) and of
``enumerate_base`` at two grid sizes, the ratio, and the relative objective difference
(grid minimum − GP optimum) / GP optimum, which must be >= 0 (the grid only holds
feasible points) and shrinks with the grid step.
"""

from __future__ import annotations

import sys
import time
from collections.abc import Callable
from functools import partial
from pathlib import Path
from typing import TypeVar

from centripush.models.parameters import Base, Bounds
from centripush.problems.base_sizing import size_base

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))  # the oracles
from oracles import enumerate_base

BASE = Base(material="Al 6061-T6", needle_material="stainless 304")
SPEED = 900.0  # rad/s

CASES: list[tuple[str, float | tuple[float, float], float, str, Bounds]] = [
    ("k=1000 exact, F=0.2, mass", 1000.0, 0.2, "mass", Bounds()),
    ("k=1000 exact, F=0.2, footprint", 1000.0, 0.2, "footprint", Bounds()),
    ("k=300 exact, F=0.05, mass", 300.0, 0.05, "mass", Bounds()),
    ("k=1e5 exact, F=0.2, mass", 1e5, 0.2, "mass", Bounds()),
    ("k in [900,1100], F=0.1, mass", (900.0, 1100.0), 0.1, "mass", Bounds()),
    ("k in [900,1100], F=0.1, footprint", (900.0, 1100.0), 0.1, "footprint", Bounds()),
    ("k=500, needle 3-10 mm, mass", 500.0, 0.1, "mass", Bounds(needle_length=(3e-3, 10e-3))),
]


T = TypeVar("T")


def _time(fn: Callable[[], T], repeat: int = 3) -> tuple[T, float]:
    """The result of ``fn()`` and its best wall time [s] over ``repeat`` calls."""
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - start)
    return out, min(times)


def main() -> None:
    header = (
        f"{'case':36s} {'GP [s]':>8s} {'grid':>6s} {'enum [s]':>9s} {'ratio':>7s} "
        f"{'points':>10s} {'Δobj rel':>10s}"
    )
    print(header)
    print("-" * len(header))
    for label, target, force, objective, bounds in CASES:
        gp, t_gp = _time(partial(size_base, BASE, bounds, target, force, SPEED, objective))
        assert gp.objective is not None and gp.thickness is not None, gp.message
        band = isinstance(target, tuple)
        for points in (300, 1500) if band else (20, 60):
            brute, t_bf = _time(
                partial(
                    enumerate_base, BASE, bounds, target, force, SPEED, objective, points=points
                ),
                repeat=1,
            )
            assert brute.objective is not None
            diff = (brute.objective - gp.objective) / gp.objective
            print(
                f"{label:36s} {t_gp:8.3f} {points:6d} {t_bf:9.3f} {t_bf / t_gp:7.1f} "
                f"{brute.evaluated:10d} {diff:10.2e}"
            )
        print(f"{'':36s} chosen t = {gp.thickness * 1e6:g} µm, active: {', '.join(gp.active)}")
    print(
        "\nGP: one parametrised cvxpy problem per run, re-solved per gauge (Clarabel).\n"
        "Exact targets enumerate points² lengths with w from eq. 35; bands a points x points grid."
    )


if __name__ == "__main__":
    main()
