"""Cross-check on random cases: the exact periodic orbit against the hybrid simulator.

Draws random platforms (M, μ, m_e, r) and manipulators (k, b) around the paper's
needle case, a speed inside each platform's window between slip onset and lift-off,
and compares ``centripush.models.periodic.periodic_orbit`` with
``centripush.models.hybrid.simulate`` (default adaptive duration): detachment verdict,
mean force, ripple, τ, and the wall time of each.  Flags a mean force off by more than
1e-3, a ripple by more than 5e-3 or τ by more than 10 % (the periodic model's τ assumes
a quasi-steady push and is not meant for τ below about two periods,
``centripush.models.periodic.time_constant``).  Prints one line per case and writes the
table to its section of ``benchmarks/RESULTS.md``.

    .venv/bin/python benchmarks/bench_crosscheck.py [--seed S] [--cases N]
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from _results import Section

from centripush.design.input.case import bundled_case, load_case
from centripush.models.hybrid import simulate
from centripush.models.parameters import replace_dotted
from centripush.models.periodic import periodic_orbit
from centripush.models.platform import liftoff_speed, slip_onset_speed


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--cases", type=int, default=12)
    args = ap.parse_args()
    rng = np.random.default_rng(args.seed)
    base = load_case(bundled_case("needle-fig10"))
    flagged = 0
    rows: list[list[object]] = []
    for i in range(args.cases):
        vals = {
            "platform.mass": float(rng.uniform(0.05, 0.2)),
            "platform.friction": float(rng.uniform(0.2, 0.6)),
            "actuator.eccentric_mass": float(rng.uniform(0.15e-3, 0.3e-3)),
            "actuator.eccentricity": float(rng.uniform(1.2e-3, 2.2e-3)),
            "manipulator.stiffness": float(np.exp(rng.uniform(np.log(30), np.log(3000)))),
            "manipulator.damping": float(np.exp(rng.uniform(np.log(0.01), np.log(0.3)))),
        }
        case = replace_dotted(base, vals)
        mt, ub, mu = case.total_mass, case.actuator.unbalance, case.platform.friction
        w_lift = float(liftoff_speed(mt, ub))
        w_slip = float(slip_onset_speed(mt, ub, mu))
        w = float(rng.uniform(w_slip + 0.15 * (w_lift - w_slip), w_lift - 0.05 * (w_lift - w_slip)))
        case = replace_dotted(case, {"actuator.speed": w})
        t0 = time.perf_counter()
        per = periodic_orbit(case, derivatives=False)
        t_per = time.perf_counter() - t0
        t0 = time.perf_counter()
        sim = simulate(case, record=False)
        t_sim = time.perf_counter() - t0
        st = sim.steady
        line = (
            f"{i:2d} k={vals['manipulator.stiffness']:7.1f} b={vals['manipulator.damping']:.3f} "
            f"mu={mu:.2f} w={w:6.1f} [{w_slip:.0f}, {w_lift:.0f}] periodic={per.status:<9}"
        )
        if per.status == "ok" and st is not None and per.mean_force and per.ripple:
            d_f = per.mean_force / st.mean_force - 1
            d_r = per.ripple / st.ripple - 1
            tau_p, tau_s = per.time_constant, sim.time_constant
            d_t = tau_p / tau_s - 1 if tau_p is not None and tau_s else math.nan
            flag = abs(d_f) > 1e-3 or abs(d_r) > 5e-3 or abs(d_t) > 0.1
            flagged += flag
            rows.append(
                [
                    i,
                    vals["manipulator.stiffness"],
                    vals["manipulator.damping"],
                    mu,
                    w,
                    per.status,
                    "attached",
                    per.mean_force * 1000.0,
                    d_f,
                    per.ripple * 1000.0,
                    d_r,
                    tau_p if tau_p is not None else math.nan,
                    d_t,
                    t_per,
                    t_sim,
                    "yes" if flag else "",
                ]
            )
            line += (
                f" F {per.mean_force * 1e3:8.3f} mN ({d_f:+.1e})  ripple {per.ripple * 1e3:7.3f}"
                f" mN ({d_r:+.1e})  tau {tau_p if tau_p is not None else math.nan:.4g} s"
                f" ({d_t:+.3f}){'  <<<' if flag else ''}"
            )
        else:
            verdict = "none" if st is None else ("detached" if st.force_detached else "attached")
            flag = per.status == "detached" and verdict == "attached"
            flagged += flag
            line += f" simulated steady: {verdict}{'  <<<' if flag else ''}"
            rows.append(
                [
                    i,
                    vals["manipulator.stiffness"],
                    vals["manipulator.damping"],
                    mu,
                    w,
                    per.status,
                    verdict,
                    "",
                    "",
                    "",
                    "",
                    "",
                    "",
                    t_per,
                    t_sim,
                    "yes" if flag else "",
                ]
            )
        print(f"{line}   ({t_per:.2f} s / {t_sim:.2f} s)", flush=True)
    print(f"flagged {flagged} of {args.cases}")
    section = Section("bench_crosscheck", "random cases, periodic orbit against hybrid simulation")
    section.table(
        [
            "#",
            "k N/m",
            "b N s/m",
            "μ",
            "ω rad/s",
            "periodic",
            "simulated",
            "F̄ mN",
            "dF̄",
            "ripple mN",
            "dripple",
            "τ s",
            "dτ",
            "periodic s",
            "hybrid s",
            "flagged",
        ],
        rows,
    )
    section.note(f"seed {args.seed}: flagged {flagged} of {args.cases} (d: periodic / hybrid − 1)")
    section.write()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
