"""Benchmark: ``plan``'s predicted standard errors against identify's scatter (docs/model.md §11).

The paper's platform (``design/cases/paper-platform.toml``) fitting μ and the platform
mass, traces of 0.5 s before and 2 s after first contact at 5 kHz with 2 mN of white
noise (the plan's defaults):

1. per speed (930 and 1060 rad/s, one trace each), N noise draws of ``synthetic_trace``
   fitted by ``identify``: the rms error of the estimates about the truth and the mean
   reported standard error against the plan's prediction (issue 21: within a factor 3);
2. the two speeds together, a diagnostic and not a check: the plan's prediction against
   the two single-trace fits' covariances combined, (C₁⁻¹ + C₂⁻¹)⁻¹ (each trace has its
   own contact time and offset, so the keys' information adds).  Each C_i is nearly
   singular along the ridge μ·M_t² and is taken at its own estimate, which lies up to
   two standard errors along the ridge: the angle between the two ridges, and so the
   combination, moves a lot from draw to draw.  The check of two speeds is the joint fit
   of several traces (identify with two traces), not this;
3. the wall and CPU time of ``plan`` with given speeds, recommending speeds, and with a
   target.

    .venv/bin/python benchmarks/bench_experiment_plan.py [--draws N]

Prints the tables and writes them to the ``bench_experiment_plan`` section of
``benchmarks/RESULTS.md`` (``benchmarks/_results.py``).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from _results import Section

from centripush import identify, load_case, plan_experiment, replace_dotted, synthetic_trace
from centripush.design.input.case import bundled_case

KEYS = ("platform.friction", "platform.mass")
SPEEDS = (930.0, 1060.0)
NOISE, RATE, BASELINE, DURATION = 0.002, 5000.0, 0.5, 2.0


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--draws", type=int, default=8, help="noise draws per speed (8)")
    args = parser.parse_args()
    case = load_case(bundled_case("paper-platform"))
    truth = {k: float(v) for k, v in (("platform.friction", 0.4), ("platform.mass", 0.1))}
    section = Section("bench_experiment_plan", "Planned standard errors against identify")
    rows: list[list[object]] = []
    covs: dict[float, list[np.ndarray]] = {w: [] for w in SPEEDS}
    ok = True
    for w in SPEEDS:
        plan = plan_experiment(case, KEYS, (w,))
        at = replace_dotted(case, {"actuator.speed": w})
        err: dict[str, list[float]] = {k: [] for k in KEYS}
        rep: dict[str, list[float]] = {k: [] for k in KEYS}
        statuses = []
        for seed in range(args.draws):
            trace = synthetic_trace(
                at,
                duration=BASELINE + DURATION,
                rate=RATE,
                contact_time=BASELINE,
                noise_std=NOISE,
                seed=100 + seed,
            )
            r = identify(at, trace, KEYS)
            statuses.append(r.status.value)
            if not r.ok:
                continue
            se = np.array([r.std_errors[k] for k in KEYS], dtype=float)
            corr = np.array([row[:2] for row in r.correlation[:2]], dtype=float)
            covs[w].append(corr * np.outer(se, se))
            for i, k in enumerate(KEYS):
                err[k].append(float(r.estimates[k]) - truth[k])  # type: ignore[arg-type]
                rep[k].append(float(se[i]))
        for k in KEYS:
            pred = plan.predicted_std_errors[k]
            rms = float(np.sqrt(np.mean(np.square(err[k])))) if err[k] else float("nan")
            mean_se = float(np.mean(rep[k])) if rep[k] else float("nan")
            good = pred is not None and 1 / 3 < rms / pred < 3 and 1 / 3 < mean_se / pred < 3
            ok = ok and good
            rows.append(
                [f"{w:.0f}", k, f"{pred:.4g}", f"{rms:.4g}", f"{mean_se:.4g}",
                 f"{len(err[k])}/{args.draws}", "yes" if good else "NO"]
            )  # fmt: skip
        print(f"{w:.0f} rad/s: statuses {statuses}")
    head = ["ω rad/s", "key", "predicted se", "rms error", "mean reported se", "ok fits",
            "within ×3"]  # fmt: skip
    section.heading("1. One trace per speed: prediction, scatter about the truth, reported")
    section.table(head, rows)
    for row in rows:
        print(" | ".join(str(c) for c in row))
    both = plan_experiment(case, KEYS, SPEEDS)
    n = min(len(covs[w]) for w in SPEEDS)
    combined = [
        np.sqrt(np.diag(np.linalg.inv(sum(np.linalg.inv(covs[w][i]) for w in SPEEDS))))
        for i in range(n)
    ]
    rows2 = []
    for j, k in enumerate(KEYS):
        pred = both.predicted_std_errors[k]
        vals = [c[j] for c in combined]
        lo, hi = (min(vals), max(vals)) if vals else (float("nan"), float("nan"))
        median = float(np.median(vals)) if vals else float("nan")
        rows2.append([k, f"{pred:.4g}", f"{median:.4g}", f"{lo:.4g} … {hi:.4g}", n])
    section.heading("2. Two speeds together (930 and 1060 rad/s): a diagnostic, not a check")
    section.table(
        ["key", "predicted se", "combined se: median", "range over draws", "draws"], rows2,
    )  # fmt: skip
    for row in rows2:
        print(" | ".join(str(c) for c in row))
    rows3 = []
    for label, kw in (
        ("given speeds 930, 1060", {"speeds": SPEEDS}),
        ("recommended speeds", {}),
        ("target μ ± 0.001, M ± 0.1 g", {"target": "platform.friction=0.001,platform.mass=1e-4"}),
    ):
        wall, cpu = time.perf_counter(), time.process_time()
        p = plan_experiment(case, KEYS, **kw)  # type: ignore[arg-type]
        wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
        speeds = ", ".join(f"{w:.1f}" for w in p.speeds)
        rows3.append([label, p.status.value, speeds, f"{p.duration:.3g}", f"{wall:.1f}",
                      f"{cpu:.1f}"])  # fmt: skip
    section.heading("3. Time of plan (2 keys, 5 kHz)")
    section.table(["plan", "status", "speeds rad/s", "duration s", "wall s", "CPU s"], rows3)
    for row in rows3:
        print(" | ".join(str(c) for c in row))
    section.note(
        "Traces: synthetic_trace (linear interpolation of the hybrid simulation, seeded white "
        "noise), 0.5 s before and 2 s after contact, 5 kHz, 2 mN; identify started at the "
        "truth (μ = 0.4, M = 0.1 kg). The machine is shared: wall times vary with its load."
    )
    section.note(
        "Part 2 combines two nearly singular covariances taken at estimates that lie apart "
        "along the ridge μ·M_t²: its spread is that of the ridges' angle, not of the plan "
        "(the two-speed check is identify's joint fit of both traces)."
    )
    section.note(f"every check of part 1 within a factor 3: {'yes' if ok else 'NO'}")
    section.write()
    return 0 if ok else 1


if __name__ == "__main__":
    raise SystemExit(main())
