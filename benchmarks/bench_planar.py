"""Benchmark: one second of planar free motion (docs/model.md §12), target <= 2 s.

Runs :func:`models.planar.simulate_planar` on the bundled paper robot without its
object (free locomotion, straight: equal motors) and on the same platform turning
(left motor 850 rad/s, right 800 rad/s: at 950/900 this geometry tips, see
``limits``), for 1 s of simulated time at the default step
``limits``), for 1 s of simulated time at the default step
(200 steps per period of the fastest motor), single-threaded.  For each it prints the
wall and CPU time (best of three; the target is on the CPU time of the one
thread, the machine may be shared), the steps and friction patterns, and the accuracy of the
straight run's forward velocity against the exact event-driven 1-D simulator
(``models.hybrid.free_velocity`` of the equivalent 1-D case).  Writes the numbers to
``benchmarks/RESULTS.md`` when ``benchmarks/_results.py`` exists, else prints them.

Run: ``.venv/bin/python benchmarks/bench_planar.py``
"""

from __future__ import annotations

import importlib.util
import os
import time
from dataclasses import replace
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

from centripush.design.planar_case import bundled_planar_case, load_any_case
from centripush.models import hybrid
from centripush.models.parameters import (
    Actuator,
    Case,
    Manipulator,
    Platform,
    PushedObject,
)
from centripush.models.planar import PlanarCase, simulate_planar

TARGET = 2.0  # s of wall time for 1 s of simulated free motion


def _case() -> PlanarCase:
    case = load_any_case(bundled_planar_case("paper-robot-planar"))
    assert isinstance(case, PlanarCase)
    return replace(case, push=False)


def _one_d(case: PlanarCase) -> Case:
    m = case.motors[0]
    return Case(
        Platform(case.platform.mass, case.platform.friction),
        Actuator(len(case.motors), m.eccentric_mass, m.eccentricity, abs(m.speed)),
        Manipulator(case.needle.stiffness, case.needle.damping),
        PushedObject(1e-3, 0.4, True),
    )


def main() -> list[str]:
    straight = _case()
    turning = replace(
        straight,
        motors=(replace(straight.motors[0], speed=850.0), replace(straight.motors[1], speed=800.0)),
    )
    lines = [
        "## bench_planar: 1 s of planar free motion (target <= 2 s, one core)",
        "",
        f"load average at start: {os.getloadavg()[0]:.2f} (2 cores shared)",
        "",
        "| run | wall / CPU time [s] | steps | stick/pivot/slide/dual | sub-steps | note |",
        "|---|---|---|---|---|---|",
    ]
    ref = hybrid.free_velocity(_one_d(straight))
    for name, case in (("straight (900/900 rad/s)", straight), ("turning (850/800)", turning)):
        best = cpu = float("inf")
        res = None
        for _ in range(3):
            t0, c0 = time.perf_counter(), time.process_time()
            res = simulate_planar(case, 1.0)
            best = min(best, time.perf_counter() - t0)
            cpu = min(cpu, time.process_time() - c0)
        assert res is not None and res.metrics is not None
        c = res.counts
        m = res.metrics
        note = (
            f"v_fwd {m.velocity_forward * 1e3:.5f} mm/s, 1-D exact {ref * 1e3:.5f} mm/s "
            f"(rel. error {abs(m.velocity_forward / ref - 1):.1e})"
            if case is straight
            else f"yaw rate {m.yaw_rate:.3e} rad/s, radius {m.turning_radius or 0:.4f} m"
        )
        verdict = "meets" if cpu <= TARGET else "MISSES"
        lines.append(
            f"| {name} | {best:.2f} / {cpu:.2f} ({verdict} {TARGET:g} s) | {len(res.t) - 1} | "
            f"{c['stick']}/{c['pivot']}/{c['slide']}/{c['dual']} | {c['substeps']} | {note} |"
        )
    lines += [
        "",
        "Step convergence of the turning run (0.3 s; reference: 800 steps per period):",
        "",
        "| steps per period | v_fwd [mm/s] | rel. error | yaw rate [rad/s] | rel. error |",
        "|---|---|---|---|---|",
    ]
    runs = {spp: simulate_planar(turning, 0.3, steps_per_period=spp).metrics
            for spp in (50, 100, 200, 400, 800)}  # fmt: skip
    ref_m = runs[800]
    assert ref_m is not None
    for spp, m in runs.items():
        assert m is not None
        ev = abs(m.velocity_forward / ref_m.velocity_forward - 1)
        ey = abs(m.yaw_rate / ref_m.yaw_rate - 1)
        lines.append(
            f"| {spp} | {m.velocity_forward * 1e3:.6f} | {ev:.1e} | {m.yaw_rate:.6e} | {ey:.1e} |"
        )
    return lines


if __name__ == "__main__":
    out = main()
    print("\n".join(out))
    helper = Path(__file__).with_name("_results.py")
    if helper.exists():
        spec = importlib.util.spec_from_file_location("_results", helper)
        assert spec is not None and spec.loader is not None
        mod = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(mod)
        if hasattr(mod, "write_section"):
            mod.write_section("bench_planar", "\n".join(out))
