"""Benchmark: one second of planar free motion (docs/model.md §12), target <= 2 s.

Runs :func:`models.planar.simulate_planar` on the bundled paper robot without its
object (free locomotion, straight: equal motors) and on the same platform turning
(left motor 850 rad/s, right 800 rad/s: at 950/900 this geometry tips, see
``limits``), for 1 s of simulated time at the default step
(200 steps per period of the fastest motor), single-threaded.  For each it prints the
wall and CPU time (best of three; the target is on the CPU time of the one
thread, the machine may be shared), the steps and friction patterns, and the accuracy of the
straight run's forward velocity against the exact event-driven 1-D simulator
(``models.hybrid.free_velocity`` of the equivalent 1-D case).  Then the step convergence
of the turning run, of a spinning one (motors of opposite sense) and of a push with the
needle off the centre line (frictionless tip, and tip friction 0.2), with the observed
order.  Prints the numbers and writes them to its section of ``benchmarks/RESULTS.md``.

Run: ``.venv/bin/python benchmarks/bench_planar.py``
"""

from __future__ import annotations

import math
import os
import time
from dataclasses import replace

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np
from _results import Section

from centripush.design.input.planar_case import bundled_planar_case, load_any_case
from centripush.models import hybrid
from centripush.models.parameters import (
    Actuator,
    Case,
    Manipulator,
    Platform,
    PushedObject,
)
from centripush.models.planar import PlanarCase, simulate_planar
from centripush.models.planar.window import common_period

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


SPPS = (50, 100, 200, 400, 800, 1600)
REFERENCE_SPP = 3200


def _convergence(
    name: str,
    case: PlanarCase,
    keys: tuple[str, str],
    length: float = 0.35,
    spps: tuple[int, ...] = SPPS,
    reference: int = REFERENCE_SPP,
) -> list[str]:
    """Step convergence of two metrics over whole common periods of the motors (at least
    ``length`` s: every step size ends at the same instant), against the run at
    ``reference`` steps per period, with the observed order: the least-squares slope of
    log(error) against log(h) from 100 steps on."""
    common = common_period([m.speed for m in case.motors])
    assert common is not None
    duration = common * math.ceil(length / common - 1e-9)
    runs = {n: simulate_planar(case, duration, steps_per_period=n).metrics
            for n in (*spps, reference)}  # fmt: skip
    ref = runs[reference]
    assert ref is not None
    a, b = keys
    lines = [
        "",
        f"Step convergence, {name}, {duration:.4f} s (reference: {reference} steps per "
        "period of the fastest motor):",
        "",
        f"| steps per period | {a} | rel. error | {b} | rel. error |",
        "|---|---|---|---|---|",
    ]
    errs: dict[str, list[float]] = {a: [], b: []}
    for n in spps:
        m = runs[n]
        assert m is not None
        cells = []
        for key in keys:
            val, exact = getattr(m, key), getattr(ref, key)
            err = abs(val / exact - 1)
            if n >= 100:
                errs[key].append(err)
            cells += [f"{val:.6e}", f"{err:.1e}"]
        lines.append(f"| {n} | " + " | ".join(cells) + " |")
    log_h = -np.log([n for n in spps if n >= 100])
    orders = [float(np.polyfit(log_h, np.log(errs[k]), 1)[0]) for k in keys]
    span = f"100 … {spps[-1]} steps"
    lines += ["", f"observed order ({span}): {a} {orders[0]:.2f}, {b} {orders[1]:.2f}"]
    return lines


def main() -> list[str]:
    straight = _case()
    turning = replace(
        straight,
        motors=(replace(straight.motors[0], speed=850.0), replace(straight.motors[1], speed=800.0)),
    )
    lines = [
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
    spinning = replace(
        straight,
        motors=(
            replace(straight.motors[0], speed=900.0),
            replace(straight.motors[1], speed=-900.0),
        ),
    )
    lines += _convergence("turning (850/800 rad/s)", turning, ("velocity_forward", "yaw_rate"))
    lines += _convergence("spinning (900/-900 rad/s)", spinning, ("velocity_lateral", "yaw_rate"))
    # pushing with the needle tip 4 mm off the centre line: the needle's moment yaws the
    # platform; with a frictionless tip, and with tip friction 0.2 (the tip then holds on
    # the face while the supports slide: the midpoint rule of a held tip)
    nd = replace(straight.needle, tip=(0.025, 0.004, 0.002))
    for mu_t in (0.0, 0.2):
        push = replace(straight, push=True, needle=replace(nd, tip_friction=mu_t))
        lines += _convergence(
            f"off-centre push, tip friction {mu_t:g}", push, ("mean_force", "yaw_drift"),
            length=0.6, spps=(50, 100, 200, 400, 800), reference=1600,
        )  # fmt: skip
    return lines


if __name__ == "__main__":
    body = main()
    print("\n".join(body))
    section = Section("bench_planar", "1 s of planar free motion (target <= 2 s, one core)")
    section.lines += body
    section.write()
