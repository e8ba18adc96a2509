"""Benchmark of robust design (problems.robust, docs/model.md §10).

Run as a script (not part of the test suite)::

    .venv/bin/python benchmarks/bench_robust.py                 # everything
    .venv/bin/python benchmarks/bench_robust.py --part brute    # optimiser vs brute force
    .venv/bin/python benchmarks/bench_robust.py --part speed    # 5 scenarios, timed
    .venv/bin/python benchmarks/bench_robust.py --part verify   # scenarios + 20 draws simulated

1. **brute** — on the robust worked example (μ in [0.36, 0.44], "retune"), for several
   requirement sets (target force, τ_max, interval, tolerance): the worst-case ripple of
   :func:`optimise_robust` against :class:`tests.robust_oracle.RobustGridSearch` (grid
   over k, b and the retune force, ω by bisection on the mean force per scenario,
   scored by the periodic model, τ boundary in k by bisection); the gap (optimiser −
   brute force) / brute force; the best brute-force point confirmed by hybrid
   simulation at every scenario.
2. **speed** — the scenario problem with 5 scenarios (μ in [0.36, 0.44] and M normal
   0.1 ± 0.002 kg: centre and 4 corners), median of repeated calls, and the
   verification of its scenarios, timed separately, with the load average.
3. **verify** — the main job on the robust worked example; every scenario and 20
   seeded draws inside the interval simulated at the ω the retuning rule gives them.
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))  # the oracles

from _results import Section
from robust_oracle import RobustGridSearch

from centripush.design.input.case import bundled_case, load_case
from centripush.models.parameters import Case, Uncertainty, UncertainValue, replace_dotted
from centripush.models.periodic import steady_state_function
from centripush.problems.robust import candidate_scenarios, optimise_robust, scenario_speed
from centripush.problems.robust.optimise import solve_set
from centripush.problems.robust.scenarios import build_scenario
from centripush.problems.verification import verify_design
from centripush.problems.workflow.main_job import design_case
from centripush.problems.workflow.robust_job import verify_scenarios

#: (label, target N, τ_max s, μ interval, tolerance)
REQUIREMENT_SETS = (
    ("worked example", 0.05, 0.2, (0.36, 0.44), 0.05),
    ("30 mN", 0.03, 0.2, (0.36, 0.44), 0.05),
    ("80 mN", 0.08, 0.2, (0.36, 0.44), 0.05),
    ("tau 0.3 s", 0.05, 0.3, (0.36, 0.44), 0.05),
    ("tau 0.12 s", 0.05, 0.12, (0.36, 0.44), 0.05),
    ("mu 0.38-0.42", 0.05, 0.2, (0.38, 0.42), 0.05),
    ("mu 0.30-0.50", 0.05, 0.2, (0.30, 0.50), 0.05),
    ("tol 10 %", 0.05, 0.2, (0.36, 0.44), 0.10),
)


def _load() -> str:
    one, five, _ = os.getloadavg()
    return f"load average {one:.2f} (1 min), {five:.2f} (5 min) on {os.cpu_count()} CPUs"


def _case(target: float, tau: float, mu: tuple[float, float], tol: float) -> Case:
    case = load_case(bundled_case("worked-example-robust"))
    req = replace(
        case.requirements, mean_force=target, time_constant_max=tau, mean_force_tolerance=tol
    )
    unc = Uncertainty((UncertainValue("platform.friction", "interval", low=mu[0], high=mu[1]),))
    return replace(case, requirements=req, uncertainty=unc)


def brute(section: Section) -> None:
    print("\n== robust optimiser vs brute-force robust grid search ==")
    rows = []
    gaps = []
    for label, target, tau, mu, tol in REQUIREMENT_SETS:
        case = _case(target, tau, mu, tol)
        t0 = time.perf_counter()
        r = optimise_robust(case, with_yield=False)
        t_opt = time.perf_counter() - t0
        t0 = time.perf_counter()
        grid = RobustGridSearch(case, k_points=16, b_points=4, aim_points=5)
        best = grid.best()
        t_bf = time.perf_counter() - t0
        opt = r.worst_objective if r.ok else None
        gap = None
        confirmed = "–"
        if best is not None and opt is not None:
            gap = (opt - best.worst) / best.worst
            gaps.append(gap)
            # the brute force's best confirmed by hybrid simulation at every scenario
            assert grid.scenarios is not None
            oks = []
            for values, w in zip(grid.scenarios, best.speeds, strict=True):
                design = {"stiffness": best.stiffness, "damping": best.damping, "speed": w}
                oks.append(
                    verify_design(replace_dotted(case, {**values}), design, movable=False).ok
                )
            confirmed = f"{sum(oks)}/{len(oks)}"
        row = [
            label,
            f"{target * 1e3:g}",
            f"{tau:g}",
            f"[{mu[0]:g}, {mu[1]:g}]",
            f"{100 * tol:g}",
            r.status.value,
            "–" if opt is None else f"{opt * 1e3:.4f}",
            "–" if best is None else f"{best.worst * 1e3:.4f}",
            "–" if gap is None else f"{100 * gap:+.2f}",
            confirmed,
            f"{t_opt:.1f}",
            f"{t_bf:.1f}",
            grid.evaluated,
        ]
        print(row, flush=True)
        rows.append(row)
    headers = [
        "set",
        "F* mN",
        "τ_max s",
        "μ",
        "tol %",
        "status",
        "worst ripple opt mN",
        "worst ripple brute mN",
        "gap %",
        "brute confirmed (sim)",
        "t_opt s",
        "t_brute s",
        "brute points",
    ]
    section.table(headers, rows)
    if gaps:
        section.note(
            f"Worst gap (optimiser − brute force) / brute force over {len(gaps)} sets: "
            f"{100 * max(gaps):+.2f} % (negative: the optimiser is better than the grid). "
            "Brute force: k log grid 16 over the bounds with bisection on the feasibility "
            "boundary to 0.1 %, b log grid 4, retune force on 5 levels of the optimiser's "
            "band, ω per scenario by bisection on the mean force; scored by the periodic "
            "model, the best point simulated at every scenario. The brute force's best "
            "lies on the predicted τ bound, and the simulated τ is a few tenths of a per "
            "cent longer than the periodic model's, so its τ-binding scenario fails in "
            "the simulator; the main job calibrates the internal τ bound for exactly this "
            "(problems.workflow.robust_job)."
        )


def speed(section: Section, repeats: int) -> None:
    print("\n== robust optimise with 5 scenarios ==")
    case = load_case(bundled_case("worked-example-robust"))
    unc = Uncertainty(
        (
            UncertainValue("platform.friction", "interval", low=0.36, high=0.44),
            UncertainValue("platform.mass", "normal", mean=0.1, std=0.002),
        )
    )
    case = replace(case, uncertainty=unc)
    times = []
    r = None
    for _ in range(repeats):
        t0 = time.perf_counter()
        r = optimise_robust(case, with_yield=False)
        times.append(time.perf_counter() - t0)
    assert r is not None
    # the scenario problem over all 5 candidates at once (no selection)
    template = steady_state_function(replace_dotted(case, {**candidate_scenarios(unc)[0]}))
    scs = [build_scenario(case, v, template) for v in candidate_scenarios(unc)]
    all5 = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        p5, _ = solve_set(case, scs, "retune", None)
        all5.append(time.perf_counter() - t0)
    t0 = time.perf_counter()
    verified = verify_scenarios(case, r) if r.ok else r
    t_ver = time.perf_counter() - t0
    ok = [s.verification is not None and s.verification.ok for s in verified.scenarios]
    t0 = time.perf_counter()
    yld = optimise_robust(case).yield_ if r.ok else None
    t_yield = time.perf_counter() - t0 - statistics.median(times)
    line = (
        f"status {r.status.value}, scenarios used {len(r.scenarios)} of {r.candidates}; "
        f"optimise median {statistics.median(times):.2f} s, max {max(times):.2f} s over "
        f"{repeats} calls (first call {times[0]:.2f} s, includes the motion onsets); "
        f"the problem over all 5 scenarios at once (no selection): median "
        f"{statistics.median(all5):.2f} s, worst ripple {p5.worst * 1e3:.4f} mN against "
        f"{(r.worst_objective or float('nan')) * 1e3:.4f} mN with selection; "
        f"verification of the scenarios {t_ver:.1f} s ({sum(ok)}/{len(ok)} verified before "
        "the main job's τ calibration); "
        f"yield over {case.requirements.yield_draws} draws about {t_yield:.1f} s"
        + ("" if yld is None else f" (yield {100 * yld.value:.1f} %)")
        + f"; {_load()}"
    )
    print(line)
    section.note(f"**5 scenarios** (μ in [0.36, 0.44], M normal 0.1 ± 0.002 kg): {line}.")


def verify(section: Section) -> None:
    print("\n== robust worked example: scenarios and 20 draws simulated ==")
    case = load_case(bundled_case("worked-example-robust"))
    t0 = time.perf_counter()
    outcome = design_case(case)
    t_job = time.perf_counter() - t0
    r = outcome.robust
    assert r is not None and r.ok
    rows = []
    for s in r.scenarios:
        v = s.verification
        assert v is not None
        st = v.static.steady
        rows.append(
            [
                f"scenario μ = {s.values['platform.friction']:.4f}",
                f"{s.speed:.2f}",
                f"{st.mean_force * 1e3:.3f}",
                f"{st.ripple * 1e3:.3f}",
                f"{v.static.time_constant:.4f}",
                "yes" if v.ok else "NO",
            ]
        )
    rng = np.random.default_rng(20)
    for mu in rng.uniform(0.36, 0.44, 20):
        values = {"platform.friction": float(mu)}
        w = scenario_speed(case, r, values)
        v = verify_design(replace_dotted(case, {**values}), {**r.design, "speed": w}, movable=False)
        st = v.static.steady
        rows.append(
            [
                f"draw μ = {mu:.4f}",
                f"{w:.2f}",
                f"{st.mean_force * 1e3:.3f}",
                f"{st.ripple * 1e3:.3f}",
                f"{v.static.time_constant:.4f}",
                "yes" if v.ok else "NO",
            ]
        )
    section.table(["point", "ω rad/s", "F̄ sim mN", "ripple sim mN", "τ sim s", "verified"], rows)
    bad = sum(1 for row in rows if row[-1] != "yes")
    section.note(
        f"Main job (robust optimise, verification, τ calibration, yield) {t_job:.1f} s; "
        f"k = {r.design['stiffness']:.2f} N/m, b = {r.design['damping']:.4g} N·s/m, retune "
        f"force {r.retune_force * 1e3 if r.retune_force else float('nan'):.3f} mN; "
        f"{len(rows) - bad}/{len(rows)} simulated points meet every requirement; "
        f"yield {100 * r.yield_.value if r.yield_ else float('nan'):.1f} %."
    )
    print(f"{len(rows) - bad}/{len(rows)} verified")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--part", choices=("brute", "speed", "verify", "all"), default="all")
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    section = Section("bench_robust", "Robust design over uncertain friction and mass")
    if args.part in ("brute", "all"):
        brute(section)
    if args.part in ("speed", "all"):
        speed(section, args.repeats)
    if args.part in ("verify", "all"):
        verify(section)
    section.write()


if __name__ == "__main__":
    main()
