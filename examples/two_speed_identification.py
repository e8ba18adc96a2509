"""Friction and platform mass from two bench traces at two motor speeds.

Run: ``python examples/two_speed_identification.py [OUT_DIR]`` (default: a temporary
folder).  Uses only ``import centripush``.  Steps (docs/identification.md, "Several
traces"):

1. the bundled two-speed bench data set, ``bench-two-speed-930.csv`` and
   ``bench-two-speed-1060.csv`` (a strain gauge's 10 mN of noise at 1 kHz, 3.5 s each),
   recorded on the platform of ``bench-two-speed.toml`` whose friction and mass are
   unknown (the case file starts both from the nominal 0.40 and 0.100 kg);
2. the 930 rad/s trace alone: the mean push fixes about μ·M_t², so the fit of both
   keys slides along that line (a std error of the mass of a few per cent, the pair's
   correlation near −1);
3. both traces in one joint fit (the keys shared, each trace with its own contact time,
   sensor offset and noise level): the mass to about 1 %, with 95 % intervals from the
   profile likelihood where the pair is still strongly correlated;
4. ``fitted.toml`` (both estimates in), the figure of both traces with their fits and
   residuals, and the report, in ``OUT_DIR/two-speed``.

Equivalent command::

    centripush identify design/cases/bench-two-speed.toml \\
        design/cases/bench-two-speed-930.csv design/cases/bench-two-speed-1060.csv \\
        --speeds 930,1060 --fit platform.friction,platform.mass --out two-speed
"""

from __future__ import annotations

import sys
import tempfile
from pathlib import Path

import centripush as cp

KEYS = ("platform.friction", "platform.mass")
SPEEDS = (930.0, 1060.0)  # rad/s, the motor speed of each trace (the bench's tachometer)


def show(title: str, fit: cp.IdentificationResult) -> None:
    print(f"{title}: {fit.status.value}")
    for key in KEYS:
        value, se = fit.estimates[key], fit.std_errors[key]
        if value is None or se is None:
            print(f"  {key}: not identifiable")
            continue
        low, high = fit.intervals[key] or (value, value)
        print(
            f"  {key} = {value:.5g} ± {se:.2g} (1 se; 95 % {fit.interval_method[key]}: "
            f"{low:.5g} … {high:.5g})"
        )


def main(out: Path) -> dict[str, object]:
    case_path = cp.bundled_case("bench-two-speed")
    case = cp.load_case(case_path)
    traces = [cp.load_trace(case_path.with_name(f"bench-two-speed-{w:.0f}.csv")) for w in SPEEDS]

    # 2. one speed: the pair is confounded
    alone = cp.identify(case, traces[0], KEYS, speeds=SPEEDS[:1])
    show("930 rad/s alone", alone)
    print(f"  correlation(mu, M) = {alone.correlation[0][1]:+.4f}")

    # 3. two speeds: one joint fit
    joint = cp.identify(case, traces, KEYS, speeds=SPEEDS)
    show("930 and 1060 rad/s together", joint)
    print(f"  correlation(mu, M) = {joint.correlation[0][1]:+.4f}")
    for view in joint.traces:
        print(
            f"  {Path(view.source).name} at {view.case.actuator.speed:g} rad/s: "
            f"{view.status.value}, first contact {view.contact_time:.4f} s, offset "
            f"{view.sensor_offset * 1e3:.2f} mN, noise {view.noise_std * 1e3:.2f} mN"  # type: ignore[operator]
        )
    assert joint.ok, joint.message
    se_alone, se_joint = alone.std_errors["platform.mass"], joint.std_errors["platform.mass"]
    if se_alone is not None and se_joint is not None:
        print(f"  the second speed shrinks the mass's std error {se_alone / se_joint:.1f} ×")

    # 4. the files of `identify --out`
    cp.write_identification(joint, case_path, out / "two-speed")
    fitted = cp.load_case(out / "two-speed" / "fitted.toml")
    print(f"fitted.toml: mu = {fitted.platform.friction:.4f}, M = {fitted.platform.mass:.5f} kg")
    print("report:", out / "two-speed" / "report.md")
    return {"alone": alone, "joint": joint, "fitted": fitted}


if __name__ == "__main__":
    if len(sys.argv) > 1:
        main(Path(sys.argv[1]))
    else:
        with tempfile.TemporaryDirectory() as tmp:
            main(Path(tmp))
