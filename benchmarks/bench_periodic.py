"""Periodic orbit (models.periodic) against the hybrid simulator (models.hybrid).

Prints, for static-object cases spanning k = 50..5000 N/m, ω across the window and two
friction coefficients: both models' steady metrics and their differences in units of
the issue's tolerances (F̄ 0.1 %, ripple 0.5 %, min force 0.5 % of the ripple,
τ 10 %), then the warm-solve time (values + derivatives) against the hybrid's time to
steady state.  Run: ``.venv/bin/python benchmarks/bench_periodic.py``.
"""

from __future__ import annotations

import time

from design.case import bundled_case, load_case
from models.hybrid import simulate
from models.parameters import replace_dotted
from models.periodic import steady_state_function

CASES = [  # k [N/m], b [N s/m], ω [rad/s], μ
    (50.0, 0.1, 950.0, 0.4),
    (100.0, 0.1, 900.0, 0.4),
    (300.0, 0.05, 1000.0, 0.3),
    (1000.0, 0.1, 900.0, 0.4),
    (2000.0, 0.2, 1050.0, 0.3),
    (5000.0, 0.1, 1000.0, 0.4),
    (500.0, 0.1, 1100.0, 0.3),
]


def main() -> None:
    base = load_case(bundled_case("paper-platform"))
    print(
        f"{'k':>6} {'b':>5} {'w':>6} {'mu':>4} | {'Fbar mN':>9} {'dF/tol':>7} | "
        f"{'ripple mN':>9} {'dR/tol':>7} | {'dminF/tol':>9} | {'tau s':>7} {'tau sim':>7} "
        f"{'dtau %':>7} | {'warm ms':>7} {'sim s':>7} {'ratio':>8}"
    )
    for k, b, w, mu in CASES:
        case = replace_dotted(
            base,
            {
                "manipulator.stiffness": k,
                "manipulator.damping": b,
                "actuator.speed": w,
                "platform.friction": mu,
            },
        )
        model = steady_state_function(case)
        res = model.solve(k, b, w)
        reps = 50
        t0 = time.perf_counter()
        for i in range(reps):  # new parameter values each time (structure built once)
            model.solve(k * (1 + 1e-4 * (i % 2)), b, w)
        warm = (time.perf_counter() - t0) / reps
        t0 = time.perf_counter()
        sim = simulate(case, record=False)
        t_sim = time.perf_counter() - t0
        st = sim.steady
        if res.status != "ok" or sim.status != "ok":
            print(f"{k:6.0f} {b:5.2f} {w:6.0f} {mu:4.1f} | periodic {res.status}, sim {sim.status}")
            continue
        assert res.mean_force is not None and res.ripple is not None
        assert res.min_force is not None and res.time_constant is not None
        df = (res.mean_force / st.mean_force - 1) / 1e-3
        dr = (res.ripple / st.ripple - 1) / 5e-3
        dm = (res.min_force - st.min_force) / (5e-3 * st.ripple)
        tau_s = sim.time_constant or float("nan")
        dt = (res.time_constant / tau_s - 1) * 100
        print(
            f"{k:6.0f} {b:5.2f} {w:6.0f} {mu:4.1f} | {res.mean_force * 1e3:9.4f} {df:7.3f} | "
            f"{res.ripple * 1e3:9.4f} {dr:7.3f} | {dm:9.3f} | {res.time_constant:7.4f} "
            f"{tau_s:7.4f} {dt:7.1f} | {warm * 1e3:7.2f} {t_sim:7.2f} {t_sim / warm:8.0f}"
        )
    print("dX/tol: difference in units of the issue's tolerance (|.| < 1 passes);")
    print("sim drift (steadiness) is the hybrid's own: soft springs converge slowly.")


if __name__ == "__main__":
    main()
