"""The loop end to end: calibrate the model to a bench trace, then design for what you found.

Run: ``python examples/calibrate_and_design.py [OUT_DIR]`` (default: a temporary folder).
Uses only ``import centripush``.  Steps (docs/identification.md, docs/robust-design.md):

1. a strain-gauge trace like the paper's Fig. 14a (10 mN of noise, first contact at
   2.5 s, a 4 mN sensor offset, 1 kHz), here simulated by the hybrid simulator of the
   bundled ``calibrate-example`` case with the truth mu = 0.41 and the trial spring at
   k = 250 N/m, written as the CSV a bench would give (``trace.csv``);
2. ``identify`` on it: maximum-likelihood mu and k with standard errors;
3. ``fitted/fitted.toml``: the case with the estimates in, and (``uncertainty=True``, the
   ``--uncertainty`` option of ``centripush identify --out``) mu over its 95 % interval
   in ``[uncertainty]``; the case's ``[requirements]`` and ``[bounds]`` kept;
4. the robust design of that file (k and b shared, the motor speed retuned per mu), every
   scenario verified by hybrid simulation, and its design report in ``report/``.

Equivalent commands: ``centripush identify CASE trace.csv --out fitted --uncertainty``,
then ``centripush report fitted/fitted.toml --out report``.
"""

from __future__ import annotations

import csv
import json
import sys
import tempfile
from pathlib import Path

import centripush as cp

#: the bench's truth, unknown to the fit (the case file starts it from mu = 0.40, k = 271.3)
TRUTH = {"platform.friction": 0.41, "manipulator.stiffness": 250.0}


def record_trace(path: Path) -> None:
    """Write the 'measured' trace: the hybrid simulation at the truth, with sensor noise."""
    bench = cp.replace_dotted(cp.load_case(cp.bundled_case("calibrate-example")), TRUTH)
    trace = cp.synthetic_trace(
        bench, duration=4.0, rate=1000.0, contact_time=2.5, sensor_offset=0.004,
        noise_std=0.010, seed=1,
    )  # fmt: skip
    with path.open("w", newline="", encoding="utf-8") as f:
        writer = csv.writer(f)
        writer.writerow(["t_s", "contact_force_N"])
        writer.writerows(zip(trace.time, trace.force, strict=True))


def main(out: Path) -> dict[str, object]:
    case_path = cp.bundled_case("calibrate-example")
    record_trace(out / "trace.csv")

    # 2. identify mu and k (the default keys) from the trace
    case = cp.load_case(case_path)
    fit = cp.identify(case, cp.load_trace(out / "trace.csv"))
    print(fit)
    assert fit.ok, fit.message
    for key, value in fit.estimates.items():
        se = fit.std_errors[key]
        assert value is not None and se is not None
        print(
            f"{key}: {value:.5g} ± {se:.2g} (95 %: {value - 1.96 * se:.5g} … "
            f"{value + 1.96 * se:.5g}; truth {TRUTH[key]:.5g})"
        )

    # 3. fitted.toml with mu over its 95 % interval as a real [uncertainty] table
    cp.write_identification(fit, case_path, out / "fitted", uncertainty=True)
    fitted = cp.load_case(out / "fitted" / "fitted.toml")
    assert fitted.uncertainty is not None
    print("uncertainty:", [(v.key, v.low, v.high) for v in fitted.uncertainty.values])

    # 4. the robust design and its report (the design is computed once, for both)
    cp.write_report(fitted, out / "report")
    outcome = json.loads((out / "report" / "result.json").read_text(encoding="utf-8"))["outcome"]
    robust = outcome["robust"]
    design = outcome["design"]
    print(
        f"design: k = {design['stiffness']:.4g} N/m, b = {design['damping']:.3g} N s/m; "
        f"status {outcome['status']}, verified {outcome['verified_ok']}"
    )
    for sc in robust["scenarios"]:
        v = sc["verified"]["steady"]
        print(
            f"  mu = {sc['values']['platform.friction']:.4f}: omega = {sc['speed']:.2f} rad/s, "
            f"simulated mean {v['mean_force'] * 1e3:.2f} mN, ripple {v['ripple'] * 1e3:.3f} mN, "
            f"tau {sc['verified']['time_constant']:.4f} s, verified {sc['verified_ok']}"
        )
    y = robust["yield"]
    print(
        f"worst-case ripple {robust['worst']['objective'] * 1e3:.3f} mN; yield {y['value']:.1%} "
        f"(95 %: {y['low']:.1%} … {y['high']:.1%}, {y['draws']} draws)"
    )
    print("report:", out / "report" / "report.html")
    return {"fit": fit, "fitted": fitted, "outcome": outcome}


if __name__ == "__main__":
    if len(sys.argv) > 1:
        main(Path(sys.argv[1]))
    else:
        with tempfile.TemporaryDirectory() as tmp:
            main(Path(tmp))
