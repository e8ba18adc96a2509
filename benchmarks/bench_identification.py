"""Benchmark: identification from hybrid-simulated noisy force traces (docs/model.md §11).

Three parts, on the identification example's platform (``design/cases/identify-example.toml``)
with the truth μ = 0.41 and the fit started from μ = 0.40 and 1.15 k:

1. the sweep: several ω, k from 90 to 500 N/m, noise 1–10 mN, sampling 1–10 kHz (with
   30 % jitter: uneven), unknown sensor offset and contact time; per trace the estimates,
   their standard errors, the error in standard errors, and the checks of issue 15
   (every estimate within 3 standard errors; μ within 0.01 and k within 10 % where the
   noise is at most 5 mN);
2. 20 noise draws of one trace: the spread (sample standard deviation) of the estimates
   against the mean reported standard error (issue 15: within a factor 1.5);
3. the wall time of ``identify`` on a 5 s trace at 5 kHz (issue 15: at most 30 s);
4. several traces (``--multi``): noise draws of a two-speed experiment (930 and 1060
   rad/s, μ and the platform mass M fitted jointly; issue 21): per key the spread of
   the estimates against the mean reported standard error, and the coverage of the
   reported 95 % intervals (Fisher or profile likelihood, as ``identify`` chose) with
   its binomial 95 % interval; the same for the 930 rad/s trace alone.

    .venv/bin/python benchmarks/bench_identification.py [--draws N] [--skip-sweep]
    .venv/bin/python benchmarks/bench_identification.py --multi [--multi-draws N]

Prints the tables and writes them, with the verdict of each check of issue 15, to the
``bench_identification`` section of ``benchmarks/RESULTS.md`` (``benchmarks/_results.py``);
part 4 to the ``bench_identification_multi`` section.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from _results import Section
from scipy.stats import beta

from centripush import identify, load_case, replace_dotted
from centripush.design.input.case import bundled_case
from centripush.models.parameters import Case
from centripush.problems.identification import IdentificationResult, synthetic_trace

MU, MU_START, K_START = 0.41, 0.40, 1.15
KEYS = ("platform.friction", "manipulator.stiffness")

#: (ω rad/s, k N/m, noise N, rate Hz, seed)
SWEEP = [
    (900.0, 90.0, 0.001, 1000.0, 1),
    (900.0, 90.0, 0.005, 5000.0, 2),
    (950.0, 150.0, 0.010, 2000.0, 3),
    (987.2, 250.0, 0.005, 1000.0, 4),
    (987.2, 271.3, 0.002, 10000.0, 5),
    (1000.0, 200.0, 0.005, 2000.0, 6),
    (1050.0, 400.0, 0.010, 10000.0, 7),
    (1050.0, 500.0, 0.001, 5000.0, 8),
]


def _cases(omega: float, k: float) -> tuple[Case, Case]:
    base = load_case(bundled_case("identify-example"))
    truth = replace_dotted(
        base, {"actuator.speed": omega, "manipulator.stiffness": k, "platform.friction": MU}
    )
    start = replace_dotted(
        truth, {"platform.friction": MU_START, "manipulator.stiffness": K_START * k}
    )
    return truth, start


def _run(
    omega: float,
    k: float,
    noise: float,
    rate: float,
    seed: int,
    duration: float = 2.5,
) -> tuple[IdentificationResult, float, float, float]:
    """(result, wall time s, true contact time, true offset) of one trace."""
    truth, start = _cases(omega, k)
    rng = np.random.default_rng(1000 + seed)
    tc = float(rng.uniform(0.3, 0.8))
    offset = float(rng.uniform(-0.005, 0.005))
    trace = synthetic_trace(
        truth,
        duration=duration,
        rate=rate,
        contact_time=tc,
        sensor_offset=offset,
        noise_std=noise,
        seed=seed,
        jitter=0.3,
    )
    t0 = time.perf_counter()
    result = identify(start, trace, fit=KEYS)
    return result, time.perf_counter() - t0, tc, offset


def sweep() -> tuple[list[str], list[list[object]], bool]:
    headers = [
        "ω rad/s", "k N/m", "noise mN", "rate kHz", "status", "μ̂", "se μ", "|Δμ|/se",
        "k̂ N/m", "se k", "|Δk|/se", "|Δt_c|/se", "|Δc|/se", "checks", "wall s",
    ]  # fmt: skip
    rows: list[list[object]] = []
    all_ok = True
    for omega, k, noise, rate, seed in SWEEP:
        r, wall, tc, offset = _run(omega, k, noise, rate, seed)
        mu, kk = r.estimates[KEYS[0]], r.estimates[KEYS[1]]
        smu, sk = r.std_errors[KEYS[0]], r.std_errors[KEYS[1]]
        if mu is None or kk is None or smu is None or sk is None:
            rows.append([omega, k, noise * 1e3, rate / 1e3, r.status.value] + ["–"] * 9 + [wall])
            all_ok = False
            continue
        assert r.contact_time is not None and r.contact_time_std is not None
        assert r.sensor_offset is not None and r.sensor_offset_std is not None
        z = [
            abs(mu - MU) / smu,
            abs(kk - k) / sk,
            abs(r.contact_time - tc) / r.contact_time_std,
            abs(r.sensor_offset - offset) / r.sensor_offset_std,
        ]
        ok = max(z) <= 3.0
        if noise <= 0.005 + 1e-12:
            ok = ok and abs(mu - MU) < 0.01 and abs(kk / k - 1) < 0.10
        all_ok = all_ok and ok
        numbers = [f"{mu:.5f}", f"{smu:.2g}", f"{z[0]:.2f}", f"{kk:.2f}", f"{sk:.2g}"]
        numbers += [f"{z[1]:.2f}", f"{z[2]:.2f}", f"{z[3]:.2f}"]
        verdict = "pass" if ok else "FAIL"
        rows.append(
            [omega, k, noise * 1e3, rate / 1e3, r.status.value, *numbers, verdict, f"{wall:.1f}"]
        )
        print(" ".join(str(c) for c in rows[-1]), flush=True)
    return headers, rows, all_ok


def draws(count: int) -> tuple[list[str], list[list[object]], bool]:
    omega, k, noise, rate = 987.2, 250.0, 0.005, 2000.0
    est: list[list[float]] = []
    ses: list[list[float]] = []
    for seed in range(count):
        r, _, tc, _ = _run(omega, k, noise, rate, 100 + seed, duration=2.0)
        values = [r.estimates[KEYS[0]], r.estimates[KEYS[1]], r.contact_time]
        errors = [r.std_errors[KEYS[0]], r.std_errors[KEYS[1]], r.contact_time_std]
        if any(v is None for v in values + errors):
            print(f"draw {seed}: {r.status.value}: {r.message}", flush=True)
            continue
        est.append([float(v) for v in values if v is not None])
        ses.append([float(v) for v in errors if v is not None])
        # contact times differ per draw: compare the error, not the value
        est[-1][2] -= tc
        print(f"draw {seed}: " + ", ".join(f"{v:.6g}" for v in est[-1]), flush=True)
    e, s = np.array(est), np.array(ses)
    spread = e.std(axis=0, ddof=1)
    mean_se = s.mean(axis=0)
    ratio = spread / mean_se
    rows = [
        [name, f"{e[:, i].mean():.6g}", f"{spread[i]:.3g}", f"{mean_se[i]:.3g}", f"{ratio[i]:.2f}"]
        for i, name in enumerate(("platform.friction", "manipulator.stiffness", "t_c error"))
    ]
    ok = bool(np.all((ratio <= 1.5) & (ratio >= 1 / 1.5))) and len(est) == count
    headers = ["parameter", "mean estimate", "spread (std)", "mean reported se", "ratio"]
    return headers, rows, ok


def wall_time() -> tuple[float, float, IdentificationResult]:
    """(wall s, CPU s of this process, result): the machine may be shared."""
    cpu = time.process_time()
    r, wall, _, _ = _run(987.2, 271.3, 0.005, 5000.0, 42, duration=5.0)
    return wall, time.process_time() - cpu, r


#: part 4: the two-speed experiment (issue 21) on the identification example's platform
MULTI_KEYS = ("platform.friction", "platform.mass")
MULTI_TRUTH = {"platform.friction": 0.41, "platform.mass": 0.103}
MULTI_SPEEDS = (930.0, 1060.0)
#: noise N, rate Hz, duration s of each trace
MULTI_NOISE, MULTI_RATE, MULTI_DURATION = 0.002, 2000.0, 1.5


def _coverage_interval(hits: int, count: int) -> tuple[float, float]:
    """Clopper–Pearson 95 % interval of a binomial fraction."""
    lo = 0.0 if hits == 0 else float(beta.ppf(0.025, hits, count - hits + 1))
    hi = 1.0 if hits == count else float(beta.ppf(0.975, hits + 1, count - hits))
    return lo, hi


def multi_draws(count: int) -> tuple[list[str], list[list[object]], bool, str]:
    """Noise draws of the two-speed fit and of its first trace alone."""
    base = load_case(bundled_case("identify-example"))
    truth = replace_dotted(base, MULTI_TRUTH)
    start = replace_dotted(truth, {"platform.friction": 0.40, "platform.mass": 0.100})
    fits: dict[str, list[IdentificationResult]] = {"two speeds": [], "930 rad/s alone": []}
    walls: list[float] = []
    for draw in range(count):
        rng = np.random.default_rng(5000 + draw)
        traces = [
            synthetic_trace(
                replace_dotted(truth, {"actuator.speed": w}),
                duration=MULTI_DURATION,
                rate=MULTI_RATE,
                contact_time=float(rng.uniform(0.3, 0.6)),
                sensor_offset=float(rng.uniform(-0.005, 0.005)),
                noise_std=MULTI_NOISE,
                seed=7000 + 2 * draw + i,
            )
            for i, w in enumerate(MULTI_SPEEDS)
        ]
        t0 = time.perf_counter()
        joint = identify(start, traces, MULTI_KEYS, speeds=MULTI_SPEEDS)
        walls.append(time.perf_counter() - t0)
        alone = identify(start, traces[0], MULTI_KEYS, speeds=MULTI_SPEEDS[:1])
        fits["two speeds"].append(joint)
        fits["930 rad/s alone"].append(alone)
        print(f"draw {draw}: {joint!r} | alone {alone!r}", flush=True)
    headers = [
        "experiment", "parameter", "identified", "mean estimate", "spread (std)",
        "mean reported se", "ratio", "method", "95 % coverage", "coverage interval",
        "coverage of ± 1.96 se",
    ]  # fmt: skip
    rows: list[list[object]] = []
    ok = True
    for name, results in fits.items():
        for key in MULTI_KEYS:
            got = [r for r in results if r.estimates[key] is not None]
            if not got:
                rows.append([name, key, f"0/{count}", *["–"] * 8])
                continue
            est = np.array([float(r.estimates[key]) for r in got])  # type: ignore[arg-type]
            se = np.array([float(r.std_errors[key]) for r in got])  # type: ignore[arg-type]
            hits = sum(
                1
                for r in got
                if r.intervals.get(key) is not None
                and r.intervals[key][0] <= MULTI_TRUTH[key] <= r.intervals[key][1]  # type: ignore[index]
            )
            fisher = int(np.sum(np.abs(est - MULTI_TRUTH[key]) <= 1.96 * se))
            methods = sorted({str(r.interval_method.get(key)) for r in got})
            spread = float(est.std(ddof=1)) if len(est) > 1 else float("nan")
            ratio = spread / float(se.mean())
            lo, hi = _coverage_interval(hits, len(got))
            rows.append([
                name, key, f"{len(got)}/{count}", f"{est.mean():.6g}", f"{spread:.3g}",
                f"{se.mean():.3g}", f"{ratio:.2f}", "/".join(methods),
                f"{hits}/{len(got)}", f"{lo:.2f}–{hi:.2f}", f"{fisher}/{len(got)}",
            ])  # fmt: skip
            if name == "two speeds":
                ok = ok and len(got) == count and lo <= 0.95 <= hi and 1 / 1.5 <= ratio <= 1.5
    joint_se = np.mean([float(r.std_errors["platform.mass"] or np.nan) for r in fits["two speeds"]])
    alone_se = [r.std_errors["platform.mass"] for r in fits["930 rad/s alone"]]
    alone_ok = all(s is None or s >= 3.0 * joint_se for s in alone_se)
    two_ok = ok
    ok = two_ok and alone_ok
    verdict = (
        f"two speeds: every draw identified, the 95 % coverage's interval holds 0.95, spread / "
        f"se within a factor 1.5: {two_ok}; one speed: mass not identifiable or "
        f"its se at least 3 × the two-speed one in every draw: {alone_ok}; wall time of the "
        f"joint fit {np.median(walls):.1f} s median, {max(walls):.1f} s max"
    )
    return headers, rows, ok, verdict


def main_multi(count: int) -> int:
    print(f"4. {count} noise draws of the two-speed experiment")
    headers, rows, ok, verdict = multi_draws(count)
    for row in rows:
        print("   " + " | ".join(str(c) for c in row))
    print("   " + verdict)
    section = Section(
        "bench_identification_multi", "Identification from several traces: coverage (issue 21)"
    )
    section.heading(f"{count} noise draws: spread, reported standard errors, interval coverage")
    section.table(headers, rows)
    load = os.getloadavg()
    section.note(
        f"Traces: the identify-example platform with μ = {MULTI_TRUTH['platform.friction']} "
        f"and M = {MULTI_TRUTH['platform.mass']} kg (fit started from 0.40 and 0.100 kg), "
        f"{MULTI_DURATION} s at {MULTI_RATE / 1e3:g} kHz with {MULTI_NOISE * 1e3:g} mN of "
        f"noise at {' and '.join(f'{w:g}' for w in MULTI_SPEEDS)} rad/s, random contact "
        "times and offsets; coverage: the fraction of draws whose reported 95 % interval "
        "holds the truth, with its Clopper–Pearson 95 % interval, beside that of estimate ± "
        "1.96 std errors (the Fisher interval, whatever identify chose). Checks: "
        f"{verdict}. Load average {load[0]:.2f} (1 min) on {os.cpu_count()} CPUs."
    )
    print(f"written to {section.write()}")
    return 0 if ok else 1


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--draws", type=int, default=20, help="noise draws of part 2 (20)")
    parser.add_argument("--skip-sweep", action="store_true", help="parts 2 and 3 only")
    parser.add_argument("--multi", action="store_true", help="part 4 only: several traces")
    parser.add_argument("--multi-draws", type=int, default=20, help="draws of part 4 (20)")
    args = parser.parse_args()
    if args.multi:
        return main_multi(args.multi_draws)
    ok = True
    sweep_ok = True
    results: list[tuple[str, list[str], list[list[object]]]] = []
    if not args.skip_sweep:
        print("1. sweep (truth μ = 0.41; start μ = 0.40, k × 1.15)")
        h, rows, good = sweep()
        sweep_ok = good
        results.append(("Sweep: estimates against the truth", h, rows))
        ok = ok and good
        print(f"   all checks pass: {good}")
    print(f"2. {args.draws} noise draws (ω = 987.2 rad/s, k = 250 N/m, 5 mN, 2 kHz, 2 s)")
    h, rows, good = draws(args.draws)
    draws_ok = good
    for row in rows:
        print("   " + " | ".join(str(c) for c in row))
    print(f"   spread / se within a factor 1.5: {good}")
    results.append(
        (f"{args.draws} noise draws: spread against the reported standard errors", h, rows)
    )
    ok = ok and good
    wall, cpu, r = wall_time()
    print(f"3. identify on a 5 s trace at 5 kHz: {wall:.1f} s wall, {cpu:.1f} s CPU "
          f"({r.status.value}, {r.iterations} model evaluations; target <= 30 s)")  # fmt: skip
    results.append(
        (
            "Wall time of identify, 5 s trace at 5 kHz (25 000 samples)",
            ["wall s", "CPU s", "model evaluations", "status", "target s"],
            [[f"{wall:.1f}", f"{cpu:.1f}", r.iterations, r.status.value, 30]],
        )
    )
    ok = ok and wall <= 30.0
    verdicts = [f"identify on 5 s at 5 kHz within 30 s: {wall <= 30.0} ({wall:.1f} s wall)"]
    if not args.skip_sweep:
        verdicts.insert(0, f"sweep, every check of issue 15: {sweep_ok}")
    verdicts.insert(-1, f"{args.draws} draws, spread / se within a factor 1.5: {draws_ok}")
    section = Section("bench_identification", "Identification from noisy force traces")
    for title, headers, rows in results:
        section.heading(title)
        section.table(headers, rows)
    load = os.getloadavg()
    section.note(
        "Traces: hybrid simulation, linearly interpolated at jittered sample times, plus "
        "offset and white noise; |Δ|/se is the error in reported standard errors. Checks: "
        + "; ".join(verdicts)
        + f". Load average {load[0]:.2f} (1 min), {load[1]:.2f} (5 min) on "
        f"{os.cpu_count()} CPUs."
    )
    print(f"written to {section.write()}")
    return 0 if ok else 1


if __name__ == "__main__":
    raise SystemExit(main())
