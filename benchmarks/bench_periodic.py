"""Periodic orbit (``centripush.models.periodic``) against the hybrid simulator.

For static-object cases spanning k = 50..5000 N/m, ω across the window and two friction
coefficients: both models' steady metrics and their differences in units of the
periodic model's tolerances (F̄ 0.1 %, ripple 0.5 %, min force 0.5 % of the ripple,
τ 10 %), then the warm-solve time (values + derivatives) against the hybrid's time to a
converged steady state; then the critical stiffness k_c (force and geometric notions)
against the hybrid's steady detachment at 0.98 k_c and 1.02 k_c.  Prints the tables and
writes them to its section of ``benchmarks/RESULTS.md``.

The hybrid runs last max(1 s, 12 τ): after 12 τ the residual transient is e^-12 F̄,
below what the tolerances can see; 1 s is also the shortest run of the hybrid's own
adaptive stop.  The warm solve is timed as the optimiser uses it: new (k, b, ω) each
call, with every output, its derivatives (8 x 7) and the full admissibility check of the
orbit and of the v̄ nodes of τ.  The last columns time the shortest hybrid run that
reaches the periodic model's accuracy, 20.7 τ (transient below 1e-9) plus the 20-period
window.  Then warm solves over 200 speeds across the window (in order and shuffled) for a few
stiffnesses: median, mean and 90th percentile per solve, and the cold build time of a new
structure.  ``--quick``: the first three cases, two sweeps and one k_c case.

``--api``: only the public API's timing (its own section, ``bench_periodic_api``): the
study engine's warm solve (median, with derivatives and validation), interpreted and
with the warm call compiled to C (``models/periodic/native.py``; the one-off build into
an empty cache is timed too), and
``cp.periodic_orbit`` in a loop over 200 stiffnesses, now (the model carried from call
to call) and as before (a new model per call, its compiled functions built again), with
the load average; ``--rounds`` repetitions, best and median of the per-round medians.

Run: ``.venv/bin/python benchmarks/bench_periodic.py [--quick] [--api [--rounds N]]``.
"""

from __future__ import annotations

import argparse
import math
import os
import resource
import shutil
import tempfile
import time
from collections import Counter, OrderedDict

import numpy as np
from _results import Section

from centripush.design.input.case import bundled_case, load_case
from centripush.models.hybrid import simulate
from centripush.models.limits import limits
from centripush.models.parameters import Case, replace_dotted
from centripush.models.periodic import (
    SteadyStateModel,
    critical_stiffness,
    native,
    periodic_orbit,
    steady_state_function,
)
from centripush.models.periodic import compiled as compiled_structures
from centripush.models.periodic import model as periodic_model

CASES = [  # k [N/m], b [N s/m], ω [rad/s], μ
    (50.0, 0.1, 950.0, 0.4),
    (100.0, 0.1, 900.0, 0.4),
    (300.0, 0.05, 1000.0, 0.3),
    (1000.0, 0.1, 900.0, 0.4),
    (2000.0, 0.2, 1050.0, 0.3),
    (5000.0, 0.1, 1000.0, 0.4),
    (500.0, 0.1, 1100.0, 0.3),
]
KC_CASES = [(0.1, 900.0, 0.4), (0.01, 950.0, 0.4), (0.1, 1000.0, 0.3)]  # b, ω, μ


def _case(base: Case, k: float, b: float, w: float, mu: float) -> Case:
    return replace_dotted(
        base,
        {
            "manipulator.stiffness": k,
            "manipulator.damping": b,
            "actuator.speed": w,
            "platform.friction": mu,
        },
    )


def _warm_times(
    model: SteadyStateModel, k: float, b: float, w: float, reps: int = 40, rounds: int = 5
) -> tuple[float, float]:
    """(best, median) seconds per warm solve with new parameter values each time."""
    times = []
    for _ in range(rounds):
        t0 = time.perf_counter()
        for i in range(reps):
            model.solve(k * (1 + 1e-4 * (i % 2)), b, w)
        times.append((time.perf_counter() - t0) / reps)
    times.sort()
    return times[0], times[len(times) // 2]


ORBIT_HEADERS = [
    "k N/m", "b N s/m", "ω rad/s", "μ", "F̄ mN", "dF/tol", "ripple mN", "dR/tol",
    "dminF/tol", "τ s", "τ sim s", "dτ %", "sim T_end s", "drift", "warm ms", "(median)",
    "sim s", "ratio", "T_eq s", "dF_eq", "eq s", "eq ratio",
]  # fmt: skip


def orbit_table(base: Case, cases: list[tuple[float, float, float, float]]) -> list[list[object]]:
    rows: list[list[object]] = []
    print(
        f"{'k':>6} {'b':>5} {'w':>6} {'mu':>4} | {'Fbar mN':>9} {'dF/tol':>7} | "
        f"{'ripple mN':>9} {'dR/tol':>7} | {'dminF/tol':>9} | {'tau s':>7} {'tau sim':>7} "
        f"{'dtau %':>7} | {'sim T_end':>9} {'drift':>8} | {'warm ms':>7} {'(med)':>6} "
        f"{'sim s':>7} {'ratio':>8} | {'T_eq s':>7} {'dF_eq':>8} {'eq s':>6} {'ratio':>6}"
    )
    for k, b, w, mu in cases:
        case = _case(base, k, b, w, mu)
        model = steady_state_function(case)
        res = model.solve(k, b, w)
        best, med = _warm_times(model, k, b, w)
        if res.status != "ok" or res.time_constant is None:
            print(f"{k:6.0f} {b:5.2f} {w:6.0f} {mu:4.1f} | periodic {res.status}")
            continue
        duration = max(1.0, 12.0 * res.time_constant)
        t0 = time.perf_counter()
        sim = simulate(case, duration=duration, record=False)
        t_sim = time.perf_counter() - t0
        st = sim.steady
        if not sim.completed or st is None:
            print(f"{k:6.0f} {b:5.2f} {w:6.0f} {mu:4.1f} | sim {sim.status}")
            continue
        assert res.mean_force is not None and res.ripple is not None
        assert res.min_force is not None
        df = (res.mean_force / st.mean_force - 1) / 1e-3
        dr = (res.ripple / st.ripple - 1) / 5e-3
        dm = (res.min_force - st.min_force) / (5e-3 * st.ripple)
        tau_s = sim.time_constant or math.nan
        dt = (res.time_constant / tau_s - 1) * 100
        # the shortest run whose window has converged to equal accuracy: the transient
        # decayed to 1e-9 (ln 1e9 = 20.7 τ), then the 20-period window
        t_eq = 20.7 * tau_s + 20 * case.period
        t0 = time.perf_counter()
        short = simulate(case, duration=t_eq, record=False)
        t_short = time.perf_counter() - t0
        d_eq = math.nan
        if short.steady is not None:
            d_eq = short.steady.mean_force / st.mean_force - 1
        rows.append(
            [k, b, w, mu, res.mean_force * 1e3, df, res.ripple * 1e3, dr, dm, res.time_constant,
             tau_s, dt, sim.duration, st.drift, best * 1e3, med * 1e3, t_sim, t_sim / best,
             t_eq, d_eq, t_short, t_short / best]
        )  # fmt: skip
        print(
            f"{k:6.0f} {b:5.2f} {w:6.0f} {mu:4.1f} | {res.mean_force * 1e3:9.4f} {df:7.3f} | "
            f"{res.ripple * 1e3:9.4f} {dr:7.3f} | {dm:9.3f} | {res.time_constant:7.4f} "
            f"{tau_s:7.4f} {dt:7.1f} | {sim.duration:9.2f} {st.drift:8.1e} | "
            f"{best * 1e3:7.2f} {med * 1e3:6.2f} {t_sim:7.2f} {t_sim / best:8.0f} | "
            f"{t_eq:7.3f} {d_eq:8.1e} {t_short:6.3f} {t_short / best:6.0f}"
        )
    print("dX/tol: difference in units of the tolerance (|.| < 1 passes);")
    print("warm ms: best (median) of 5 rounds of 40 solves; ratio: hybrid run / best warm solve")
    print(
        "T_eq: 20.7 tau + 20 T, the shortest hybrid run at the periodic model's accuracy "
        "(dF_eq: its window mean against the long run's); ratio: that run / best warm solve"
    )
    return rows


SWEEP_CASES = [(50.0, 0.1), (300.0, 0.05), (1000.0, 0.1), (5000.0, 0.1)]  # k, b


def sweep_table(base: Case, cases: list[tuple[float, float]], n: int = 200) -> list[list[object]]:
    """Warm solves over ``n`` speeds spread across the window (1.05 ω_onset .. 0.97
    ω_upper), in order and shuffled: median, mean and 90th percentile per solve (with
    every output, the derivatives and the validation), and the cold build (sequence
    detection, CasADi functions, first solve) of the structure."""
    lim = limits(base)
    speeds = np.linspace(1.05 * lim.motion_onset_speed, 0.97 * lim.upper_speed, n)
    rows: list[list[object]] = []
    print()
    print(f"{'k':>6} {'b':>5} {'order':>8} | {'cold s':>7} | {'median ms':>9} {'mean ms':>8} "
          f"{'p90 ms':>7} | statuses")  # fmt: skip
    for k, b in cases:
        case = replace_dotted(base, {"manipulator.stiffness": k, "manipulator.damping": b})
        t0 = time.perf_counter()
        model = steady_state_function(case)
        cold = time.perf_counter() - t0
        for order in ("sweep", "shuffled"):
            seq = speeds if order == "sweep" else np.random.default_rng(0).permutation(speeds)
            times, statuses = [], Counter()
            for w in seq:
                t1 = time.perf_counter()
                res = model.solve(k, b, float(w))
                times.append(time.perf_counter() - t1)
                statuses[str(res.status)] += 1
            ms = np.array(times) * 1e3
            med, mean, p90 = float(np.median(ms)), float(ms.mean()), float(np.percentile(ms, 90))
            words = ", ".join(f"{v} {key}" for key, v in sorted(statuses.items()))
            rows.append([k, b, order, n, cold, med, mean, p90, words])
            print(f"{k:6.0f} {b:5.2f} {order:>8} | {cold:7.3f} | {med:9.3f} {mean:8.3f} "
                  f"{p90:7.3f} | {words}")  # fmt: skip
    return rows


def critical_table(base: Case, cases: list[tuple[float, float, float]]) -> list[list[object]]:
    rows: list[list[object]] = []
    print()
    print(
        f"{'b':>5} {'w':>6} {'mu':>4} {'notion':>9} | {'k_c N/m':>9} | "
        f"{'0.98 k_c':>10} {'1.02 k_c':>10} | ok"
    )
    for b, w, mu in cases:
        case = _case(base, 100.0, b, w, mu)
        for notion in ("force", "geometric"):
            kc = critical_stiffness(case, notion)
            key = "force_detached" if notion == "force" else "geometric_detached"
            flags = []
            for f in (0.98, 1.02):
                st = simulate(replace_dotted(case, {"manipulator.stiffness": f * kc}), record=False)
                flags.append(st.steady is not None and getattr(st.steady, key))
            word = ["attached" if not d else "detached" for d in flags]
            ok = flags == [False, True]
            rows.append([b, w, mu, notion, kc, word[0], word[1], "yes" if ok else "NO"])
            print(
                f"{b:5.2f} {w:6.0f} {mu:4.1f} {notion:>9} | {kc:9.1f} | "
                f"{word[0]:>10} {word[1]:>10} | {'yes' if ok else 'NO'}"
            )
    print("hybrid steady window (last 20 periods): attached below, detached above k_c passes")
    return rows


def _median(values: list[float]) -> float:
    return float(np.median(np.array(values)))


def api_table(
    base: Case, rounds: int, n: int = 200
) -> tuple[list[list[object]], dict[str, object]]:
    """Per-call medians [ms] of ``rounds`` rounds: the warm solve of the study engine
    (``SteadyStateModel.solve`` with derivatives, new k each call), interpreted and
    compiled (after the one-off C build, whose figures come second), and
    ``periodic_orbit`` over ``n`` stiffnesses (20 N/m .. 10 kN/m, log), carried and as
    before (a new ``SteadyStateModel`` per call with its compiled functions rebuilt)."""
    stiffnesses = np.geomspace(20.0, 1e4, n)
    cases = [replace_dotted(base, {"manipulator.stiffness": float(k)}) for k in stiffnesses]
    rows: list[list[object]] = []
    print()
    print(f"{'what':>56} | {'best ms':>8} {'median ms':>9} | load")
    runs: dict[str, list[float]] = {"warm": [], "compiled": [], "api": [], "before": []}
    statuses: Counter[str] = Counter()
    build = _build_warm_call(cases[60])
    for _ in range(rounds):
        for key, mode in (("warm", "0"), ("compiled", "1")):
            # a new structure each time: compiled calls are shared by a structure's copies
            compiled_structures._CACHE.structures = OrderedDict()
            os.environ["CENTRIPUSH_COMPILE"] = mode
            runs[key].append(_median(_warm_loop(cases[60])))
        os.environ["CENTRIPUSH_COMPILE"] = "0"  # the API rows as before: interpreted
        compiled_structures._CACHE.structures = OrderedDict()
        periodic_model._CARRIED.models = {}  # a fresh start: the first call detects
        times = []
        for case in cases:
            t0 = time.perf_counter()
            res = periodic_orbit(case)
            times.append(time.perf_counter() - t0)
            statuses[str(res.status)] += 1
        runs["api"].append(_median(times))
        times = []
        for case in cases[:: max(1, n // 50)]:  # as before: 50 of them (each ~0.1 s)
            compiled_structures._CACHE.structures = OrderedDict()
            t0 = time.perf_counter()
            SteadyStateModel(case)  # its first solve is the call
            times.append(time.perf_counter() - t0)
        runs["before"].append(_median(times))
    labels = {
        "warm": "warm solve (with derivatives, validated), interpreted",
        "compiled": "warm solve (with derivatives, validated), compiled",
        "api": f"cp.periodic_orbit, {n} stiffnesses, carried",
        "before": "cp.periodic_orbit as before (new model)",
    }
    load = os.getloadavg()[0]
    for key, label in labels.items():
        best, med = min(runs[key]) * 1e3, _median(runs[key]) * 1e3
        rows.append([label, rounds, best, med, f"{load:.1f}"])
        print(f"{label:>56} | {best:8.3f} {med:9.3f} | {load:.1f}")
    words = ", ".join(f"{v // rounds} {k}" for k, v in sorted(statuses.items()))
    rows.append([f"statuses of the {n} stiffnesses: {words}", "", "", "", ""])
    return rows, build


def _warm_loop(case: Case, n: int = 200) -> list[float]:
    """Seconds per ``SteadyStateModel.solve`` with derivatives, a new k each call."""
    model = steady_state_function(case)
    k0, b, w = case.manipulator.stiffness, case.manipulator.damping, case.actuator.speed
    times = []
    for i in range(n):
        t0 = time.perf_counter()
        model.solve(k0 * (1 + 1e-4 * (i % 2)), b, w)
        times.append(time.perf_counter() - t0)
    return times


def _build_warm_call(case: Case) -> dict[str, object]:
    """The one-off C build of the warm call of ``case``'s structure, into an empty cache
    (so a real build, not a cache hit): wall and CPU seconds, flags, library size; then
    the benchmark's cache is that folder, so the compiled rounds load the library."""
    os.environ["CENTRIPUSH_CACHE"] = tempfile.mkdtemp(prefix="centripush-bench-")
    os.environ["CENTRIPUSH_COMPILE"] = "0"
    compiled_structures._CACHE.structures = OrderedDict()
    struct = steady_state_function(case).structure
    assert struct is not None
    os.environ["CENTRIPUSH_COMPILE"] = "1"
    cpu0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    build = struct.compile(True, wait=True)
    wall = time.perf_counter() - t0
    cpu1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = cpu1.ru_utime - cpu0.ru_utime + cpu1.ru_stime - cpu0.ru_stime
    assert build is not None
    if build.error is not None:
        raise SystemExit(f"bench_periodic: the C build failed: {build.error}")
    assert build.path is not None
    info = {
        "wall": wall,
        "cpu": cpu,
        "flags": " ".join(native.FLAGS),
        "compiler": native.compiler(),
        "kib": build.path.stat().st_size / 1024,
    }
    print(f"C build of the warm call: {wall:.1f} s wall, {cpu:.1f} s CPU ({info['flags']})")
    return info


def api_main(rounds: int) -> None:
    base = load_case(bundled_case("paper-platform"))
    section = Section("bench_periodic_api", "the periodic solve through the public API")
    section.heading("Per call, paper platform (b = 0.1 N s/m, ω = 900 rad/s)")
    rows, build = api_table(base, rounds)
    shutil.rmtree(os.environ["CENTRIPUSH_CACHE"], ignore_errors=True)  # the bench's own cache
    section.table(
        ["what", "rounds", "best median ms", "median of medians ms", "load average"], rows
    )
    section.note(
        "Per-call median of each round; best and median over the rounds. warm solve: "
        "`SteadyStateModel.solve` with a new k each call (every output, the derivatives "
        "(8 x 7), the admissibility checks of the orbit and of the v̄ nodes of τ). "
        "carried: `cp.periodic_orbit` in a loop over 200 stiffnesses 20 N/m .. 10 kN/m "
        "(log), the model carried from call to call (a warm solve when the mode sequence "
        "holds, detection by shooting otherwise; the free velocity by shooting, kept per "
        "platform values). as before: a new `SteadyStateModel` per call with the compiled "
        "structure cache emptied (detection, CasADi build, τ nodes), 50 of the stiffnesses. "
        "Load average: 1 min, at the end (2 cores, shared with other engineers' jobs). "
        "compiled: the same solves with the warm call as a C library "
        "(`CENTRIPUSH_COMPILE=1`, models/periodic/native.py; the rootfinders as "
        "fast_newton, the results equal to the interpreter's); its one-off build "
        f"(CasADi codegen + {build['compiler']} {build['flags']}, into an empty cache): "
        f"{build['wall']:.1f} s wall, {build['cpu']:.1f} s CPU, library {build['kib']:.0f} KiB; "
        "later processes load it from the disk cache. The other rows run interpreted "
        "(`CENTRIPUSH_COMPILE=0`)."
    )
    section.write()


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="three orbit cases, one k_c case")
    ap.add_argument("--api", action="store_true", help="only the public API's timing")
    ap.add_argument("--rounds", type=int, default=3, help="rounds of the API timing")
    args = ap.parse_args()
    os.environ["CENTRIPUSH_COMPILE"] = "0"  # interpreted, as the rows' history (--api: both)
    if args.api:
        api_main(args.rounds)
        return
    cases, kc_cases = (CASES[:3], KC_CASES[:1]) if args.quick else (CASES, KC_CASES)
    base = load_case(bundled_case("paper-platform"))
    section = Section("bench_periodic", "periodic orbit against the hybrid simulator")
    section.heading("Steady metrics, τ and solve times (paper platform)")
    section.table(ORBIT_HEADERS, orbit_table(base, cases))
    section.note(
        "dX/tol: difference in units of the tolerance (|.| < 1 passes); warm ms: best "
        "(median) of 5 rounds of 40 warm solves with derivatives; ratio: hybrid run / best "
        "warm solve; T_eq = 20.7 τ + 20 T, the shortest hybrid run at the periodic model's "
        "accuracy (dF_eq: its window mean against the long run's)."
    )
    section.heading("Warm solves across the speed window (200 designs each)")
    section.table(
        ["k N/m", "b N s/m", "order", "designs", "cold build s", "median ms", "mean ms",
         "p90 ms", "statuses"],
        sweep_table(base, SWEEP_CASES[:2] if args.quick else SWEEP_CASES),
    )  # fmt: skip
    section.note(
        "median/mean/p90: one `SteadyStateModel.solve` per design with every output, the "
        "derivatives and the validation; speeds 1.05 ω_onset .. 0.97 ω_upper in order "
        "(sweep) and shuffled; cold build: `steady_state_function` of a new case "
        "(sequence detection by shooting, CasADi functions, first solve)."
    )
    section.heading("Critical stiffness against the hybrid's steady detachment")
    section.table(
        ["b N s/m", "ω rad/s", "μ", "notion", "k_c N/m", "0.98 k_c", "1.02 k_c", "ok"],
        critical_table(base, kc_cases),
    )
    section.write()


if __name__ == "__main__":
    main()
