"""Benchmark of the design optimiser: acceptance sweep, speed, scipy peer.

Run as a script (not part of the test suite)::

    .venv/bin/python benchmarks/bench_compliance.py            # everything (~15-25 min)
    .venv/bin/python benchmarks/bench_compliance.py --part sweep --targets 0.05 --taus 0.3
    .venv/bin/python benchmarks/bench_compliance.py --part onset
    .venv/bin/python benchmarks/bench_compliance.py --part speed
    .venv/bin/python benchmarks/bench_compliance.py --part scipy

1. **sweep** — on the paper's platform (the worked-example case and its bounds), for
   targets across 15–80 mN and τ_max in {0.1, 0.3, 1} s: the main job
   (``problems.workflow.main_job.design_case``: optimise, calibrate, verify) against a
   brute-force search over (k, b, ω) scored by the hybrid simulator
   (``tests/oracles.py``, ``BruteForceSearch``).  Prints verified_ok, both simulated
   ripples and the gap (optimiser − brute force) / brute force; the worst gap last.
   **onset** — low targets (about 1 mN) need speeds near motion onset: the optimiser's
   feasible / infeasible verdict against the brute force's.
2. **speed** — one ``optimise_compliance`` after the model is built (median and max of
   repeated calls over the sweep's requirements), the main job with verification, and
   the full design report, with the load average beside the numbers (shared machine).
3. **scipy** — ``scipy.optimize.minimize(method="SLSQP")`` on the same problem with
   every function value from the hybrid simulator and finite-difference gradients,
   started from the case's starting design, with a small budget (``maxiter``); prints
   its result, its time and the ratio of times.
"""

from __future__ import annotations

import argparse
import math
import os
import statistics
import sys
import tempfile
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))  # the oracles

from oracles import BruteForceSearch

from centripush.design.input.case import bundled_case, load_case
from centripush.models.parameters import Case
from centripush.problems.compliance import optimise_compliance, speed_window
from centripush.problems.verification import static_push_case, with_design
from centripush.problems.workflow.main_job import design_case

TARGETS = (0.015, 0.03, 0.05, 0.08)  # N
TAUS = (0.1, 0.3, 1.0)  # s


def _load() -> str:
    one, five, _ = os.getloadavg()
    return f"load average {one:.2f} (1 min), {five:.2f} (5 min) on {os.cpu_count()} CPUs"


def _with(case: Case, force: float, tau: float | None) -> Case:
    return replace(
        case, requirements=replace(case.requirements, mean_force=force, time_constant_max=tau)
    )


# -- 1. acceptance sweep ------------------------------------------------------------------
def sweep(case: Case, targets: tuple[float, ...], taus: tuple[float, ...]) -> float:
    print("\n== acceptance sweep: main job vs brute force scored by the hybrid simulator ==")
    print(
        "brute force: (k, b) log grid 10 x 3 over the bounds, speed per point on the simulated "
        "mean force (2 % of the band inside its lower edge), then per damping row regula "
        "falsi on the simulated tau boundary (k to 0.2 %) or a local grid; points whose "
        "predicted tau exceeds 2 x the largest tau_max are not simulated"
    )
    header = (
        f"{'F* mN':>6} {'tau_max':>7} {'status':>10} {'ok':>3} {'k N/m':>8} {'b':>8} "
        f"{'w rad/s':>8} {'rip_opt mN':>10} {'k_bf':>8} {'b_bf':>8} {'rip_bf mN':>10} "
        f"{'gap %':>7} {'t_opt s':>7} {'sims':>5}"
    )
    worst = -math.inf
    rows: list[str] = []
    print(header)
    for force in targets:
        search = BruteForceSearch(_with(case, force, max(taus)), prune_tau=2.0 * max(taus))
        for tau in taus:
            c = _with(case, force, tau)
            t0 = time.perf_counter()
            out = design_case(c)
            t_opt = time.perf_counter() - t0
            before = search.simulations
            search.case = c
            bf = search.best(tau)
            res, ver = out.compliance, out.verification
            ok = bool(ver is not None and ver.ok)
            rip = (
                ver.static.steady.ripple
                if ver is not None and ver.static.steady is not None
                else math.nan
            )
            d = (
                res.design
                if res.ok
                else {"stiffness": math.nan, "damping": math.nan, "speed": math.nan}
            )
            gap = (rip / bf.ripple - 1.0) if bf is not None and res.ok else math.nan
            if math.isfinite(gap):
                worst = max(worst, gap)
            feasible_bf = bf is not None
            if res.ok != feasible_bf:
                print(f"  !! classification differs: optimiser {res.status}, brute force "
                      f"{'feasible' if feasible_bf else 'infeasible'}")  # fmt: skip
            rows.append(
                f"{force * 1e3:6.1f} {tau:7.2f} {res.status:>10} {'yes' if ok else 'NO':>3} "
                f"{d['stiffness']:8.2f} {d['damping']:8.4f} {d['speed']:8.2f} {rip * 1e3:10.4f} "
                f"{(bf.stiffness if bf else math.nan):8.2f} "
                f"{(bf.damping if bf else math.nan):8.4f} "
                f"{(bf.ripple * 1e3 if bf else math.nan):10.4f} {100 * gap:7.2f} {t_opt:7.2f} "
                f"{search.simulations - before:5d}"
            )
            print(rows[-1], flush=True)
        print(
            f"  ({force * 1e3:.0f} mN: {search.simulations} hybrid runs, {search.pruned} pruned, "
            f"{search.no_orbit} (k, b) without a model orbit)",
            flush=True,
        )
    print(
        f"worst gap (optimiser ripple / brute-force ripple - 1): {100 * worst:+.2f} %  [{_load()}]"
    )
    return worst


# -- 1b. classification near motion onset ----------------------------------------------------
def onset(case: Case, targets: tuple[float, ...]) -> int:
    """Low targets need speeds near motion onset: optimiser status against whether the
    brute force (a coarser grid: 6 x 2) finds any design the simulation accepts."""
    print("\n== classification near motion onset (tau_max = 1 s) ==")
    window = speed_window(case)
    print(
        f"speed window {window.low:.1f}-{window.high:.1f} rad/s, motion onset "
        f"{window.motion_onset:.1f} rad/s"
    )
    disagree = 0
    for force in targets:
        c = _with(case, force, 1.0)
        out = design_case(c)
        search = BruteForceSearch(c, k_points=6, b_points=2, prune_tau=2.0)
        bf = search.best(1.0)
        ok = out.verification is not None and out.verification.ok
        agree = out.compliance.ok == (bf is not None)
        disagree += not agree
        print(
            f"  {force * 1e3:5.2f} mN: optimiser {out.compliance.status:>10} (verified "
            f"{'yes' if ok else 'no'}), brute force {'feasible' if bf else 'infeasible':>10}"
            f" ({search.simulations} runs){'' if agree else '  !! disagree'}"
            + ("" if out.compliance.ok else f"\n      {out.compliance.message}"),
            flush=True,
        )
    return disagree


# -- 2. speed -------------------------------------------------------------------------------
def speed(case: Case) -> None:
    from centripush.design.reporting.case_report import write_case_report
    from centripush.models.periodic import steady_state_function

    print("\n== speed ==")
    t0 = time.perf_counter()
    model = steady_state_function(case)
    speed_window(case)  # the motion onset is cached per platform
    print(f"model build + speed window: {time.perf_counter() - t0:.3f} s  [{_load()}]")
    times = []
    for force in TARGETS:
        for tau in TAUS:
            c = _with(case, force, tau)
            t0 = time.perf_counter()
            r = optimise_compliance(c, model=model)
            times.append(time.perf_counter() - t0)
            assert r.ok, r.message
    print(
        f"optimise_compliance after the model is built: median {statistics.median(times):.3f} s, "
        f"max {max(times):.3f} s over {len(times)} requirement sets (limit 0.5 s)  [{_load()}]"
    )
    t0 = time.perf_counter()
    out = design_case(case)
    print(
        f"main job (optimise, calibrate, verify, size base): {time.perf_counter() - t0:.2f} s, "
        f"verified_ok = {out.verification is not None and out.verification.ok}  [{_load()}]"
    )
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()  # the report solves its inputs itself: no cache
        write_case_report(case, Path(tmp))
        print(
            f"full design report with verification (in-process, fresh): "
            f"{time.perf_counter() - t0:.2f} s (limit 10 s)  [{_load()}]"
        )


# -- 3. scipy SLSQP peer ----------------------------------------------------------------------
def scipy_peer(case: Case, maxiter: int) -> None:
    from scipy.optimize import minimize

    from centripush.models.hybrid import simulate

    print(f"\n== scipy SLSQP through the hybrid simulator (maxiter = {maxiter}) ==")
    req = case.requirements
    assert req.mean_force is not None and req.time_constant_max is not None
    assert case.bounds.stiffness and case.bounds.damping and case.bounds.speed
    window = speed_window(case)
    target, tol = req.mean_force, req.mean_force_tolerance
    # fixed duration: adaptive run lengths would make the metrics step with the design
    duration = max(2.0, 8.0 * req.time_constant_max)
    cache: dict[tuple[float, ...], tuple[float, float, float, float]] = {}

    def metrics(x: np.ndarray) -> tuple[float, float, float, float]:
        key = tuple(float(v) for v in x)
        if key not in cache:
            d = {"stiffness": math.exp(x[0]), "damping": math.exp(x[1]), "speed": x[2] * 1e3}
            sim = simulate(static_push_case(with_design(case, d)), duration=duration, record=False)
            s = sim.steady
            if s is None or sim.liftoff:
                cache[key] = (1.0, 0.0, -1.0, 10.0)
            else:
                tau = sim.time_constant if sim.time_constant is not None else 10.0
                cache[key] = (s.ripple, s.mean_force, s.min_force, tau)
        return cache[key]

    cons = [
        {"type": "ineq", "fun": lambda x: metrics(x)[1] / target - (1 - tol)},
        {"type": "ineq", "fun": lambda x: (1 + tol) - metrics(x)[1] / target},
        {"type": "ineq", "fun": lambda x: metrics(x)[2] / target},
        {"type": "ineq", "fun": lambda x: 1.0 - metrics(x)[3] / req.time_constant_max},
    ]
    bounds = [
        tuple(math.log(v) for v in case.bounds.stiffness),
        tuple(math.log(v) for v in case.bounds.damping),
        (window.low / 1e3, window.high / 1e3),
    ]
    x0 = np.array(
        [
            math.log(case.manipulator.stiffness),
            math.log(case.manipulator.damping),
            case.actuator.speed / 1e3,
        ]
    )
    t0 = time.perf_counter()
    sol = minimize(
        lambda x: metrics(x)[0] / target,
        x0,
        method="SLSQP",
        bounds=bounds,
        constraints=cons,
        options={"maxiter": maxiter, "eps": 1e-4},
    )
    t_sp = time.perf_counter() - t0
    rip, fbar, fmin, tau = metrics(sol.x)
    print(
        f"SLSQP: {sol.message} after {sol.nit} iterations, {len(cache)} hybrid runs "
        f"({duration:g} s simulated each), {t_sp:.1f} s"
    )
    print(
        f"  k = {math.exp(sol.x[0]):.4g} N/m, b = {math.exp(sol.x[1]):.4g} N s/m, "
        f"w = {sol.x[2] * 1e3:.2f} rad/s: ripple {rip * 1e3:.4f} mN, mean {fbar * 1e3:.3f} mN, "
        f"min {fmin * 1e3:.3f} mN, tau {tau:.4g} s"
    )
    t0 = time.perf_counter()
    out = design_case(case)
    t_cp = time.perf_counter() - t0
    v = out.verification
    assert v is not None and v.static.steady is not None
    print(
        f"centripush main job: {t_cp:.2f} s, "
        f"verified ripple {v.static.steady.ripple * 1e3:.4f} mN, "
        f"tau {v.static.time_constant:.4g} s, verified_ok {v.ok}"
    )
    t0 = time.perf_counter()
    optimise_compliance(case)
    t_o = time.perf_counter() - t0
    print(
        f"time ratio scipy / centripush: {t_sp / t_cp:.1f} (main job with verification), "
        f"{t_sp / t_o:.1f} (optimise alone, {t_o:.2f} s incl. model build)  [{_load()}]"
    )


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--part", choices=("all", "sweep", "onset", "speed", "scipy"), default="all")
    ap.add_argument("--onset-targets", type=float, nargs="*", default=[0.9e-3, 1.1e-3, 1.4e-3])
    ap.add_argument("--targets", type=float, nargs="*", default=list(TARGETS))
    ap.add_argument("--taus", type=float, nargs="*", default=list(TAUS))
    ap.add_argument("--maxiter", type=int, default=8)
    args = ap.parse_args(argv)
    case = load_case(bundled_case("worked-example"))
    print(f"case worked-example, {_load()}")
    worst = 0.0
    if args.part in ("all", "speed"):
        speed(case)
    if args.part in ("all", "scipy"):
        scipy_peer(case, args.maxiter)
    disagree = 0
    if args.part in ("all", "onset"):
        disagree = onset(case, tuple(args.onset_targets))
    if args.part in ("all", "sweep"):
        worst = sweep(case, tuple(args.targets), tuple(args.taus))
    return 0 if worst <= 0.02 and not disagree else 1


if __name__ == "__main__":
    raise SystemExit(main())
