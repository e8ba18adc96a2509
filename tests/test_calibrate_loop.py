"""The calibrate-and-design loop (issue item 4; docs/identification.md, docs/robust-design.md).

A trace of the ``calibrate-example`` case simulated by the hybrid simulator at a known
truth (μ = 0.41, k = 250 N/m; noise 10 mN, first contact at 2.5 s, 4 mN offset, like the
paper's Fig. 14a) → ``centripush identify --out --uncertainty`` → ``fitted.toml`` with μ
over its 95 % interval → ``centripush optimise --json`` of that file (robust, the speed
retuned per μ) → every scenario verified by hybrid simulation.  The fast tests check the
``[uncertainty]`` block that ``fitted.toml`` carries, on results built by hand.
"""

from __future__ import annotations

import csv
import json
import tomllib
from pathlib import Path

import numpy as np
import pytest

from centripush.design.cli import main
from centripush.design.input.case import bundled_case, load_case
from centripush.design.reporting.identification import (
    INTERVAL_Z,
    fitted_case_toml,
    fitted_intervals,
)
from centripush.models.parameters import replace_dotted
from centripush.problems.identification import (
    IdentificationResult,
    IdentificationStatus,
    synthetic_trace,
)

CASE = bundled_case("calibrate-example")
TRUTH = {"platform.friction": 0.41, "manipulator.stiffness": 250.0}


def _result(
    estimates: dict[str, float | None], std_errors: dict[str, float | None]
) -> IdentificationResult:
    """An identification result with the given estimates (the TOML writer's input)."""
    case = load_case(CASE)
    n = len(estimates) + 2
    return IdentificationResult(
        status=IdentificationStatus.OK
        if all(v is not None for v in estimates.values())
        else IdentificationStatus.NOT_IDENTIFIABLE,
        message="by hand",
        estimates=estimates,
        std_errors=std_errors,
        correlation=[[1.0 if i == j else 0.0 for j in range(n)] for i in range(n)],
        contact_time=2.5,
        contact_time_std=1e-3,
        sensor_offset=0.004,
        sensor_offset_std=3e-4,
        noise_std=0.01,
        residual_rms=0.01,
        samples=4000,
        parameters=(*estimates, "contact_time", "sensor_offset"),
        case=case,
        start_values={k: 0.4 if k == "platform.friction" else 271.3 for k in estimates},
        time=np.zeros(1),
        force=np.zeros(1),
        fit=np.zeros(1),
        source="trace.csv",
    )


FIT = _result(
    {"platform.friction": 0.412, "manipulator.stiffness": 260.0},
    {"platform.friction": 0.002, "manipulator.stiffness": 13.0},
)


def test_fitted_case_has_the_95_interval_as_uncertainty(tmp_path: Path) -> None:
    path = tmp_path / "fitted.toml"
    path.write_text(fitted_case_toml(FIT, CASE, uncertainty=True), encoding="utf-8")
    fitted = load_case(path)
    assert fitted.platform.friction == 0.412 and fitted.manipulator.stiffness == 260.0
    assert fitted.uncertainty is not None
    (mu,) = fitted.uncertainty.values  # k is a design variable: no entry
    assert mu.key == "platform.friction" and mu.spread == "interval"
    assert mu.low == pytest.approx(0.412 - 1.96 * 0.002, rel=1e-6)
    assert mu.high == pytest.approx(0.412 + 1.96 * 0.002, rel=1e-6)
    assert fitted_intervals(FIT)["manipulator.stiffness"] == pytest.approx(
        (260.0 - INTERVAL_Z * 13.0, 260.0 + INTERVAL_Z * 13.0)
    )
    # the original case's requirements and bounds are kept: a robust design problem as is
    original = load_case(CASE)
    assert fitted.requirements == original.requirements
    assert fitted.bounds == original.bounds
    assert "manipulator.stiffness: not in [uncertainty]" in path.read_text(encoding="utf-8")


def test_fitted_case_without_the_option_has_it_commented(tmp_path: Path) -> None:
    text = fitted_case_toml(FIT, CASE)
    assert '# "platform.friction" = { from = 0.40808, to = 0.41592 }' in text
    assert "# [uncertainty]" in text and "uncertainty" not in tomllib.loads(text)
    path = tmp_path / "fitted.toml"
    path.write_text(text, encoding="utf-8")
    assert load_case(path).uncertainty is None


def test_fitted_case_keeps_the_case_uncertainty(tmp_path: Path) -> None:
    # a case with its own [uncertainty] (the mass): kept; the fitted μ replaces or joins it
    src = tmp_path / "case.toml"
    src.write_text(
        CASE.read_text(encoding="utf-8")
        + '\n[uncertainty]\n"platform.mass" = { distribution = "normal", mean = 0.1, '
        "std = 0.002 }\n"
        '"platform.friction" = { from = 0.3, to = 0.5 }\n',
        encoding="utf-8",
    )
    for real, mu_box in ((True, (0.40808, 0.41592)), (False, (0.3, 0.5))):
        out = tmp_path / f"fitted-{real}.toml"
        out.write_text(fitted_case_toml(FIT, src, uncertainty=real), encoding="utf-8")
        unc = load_case(out).uncertainty
        assert unc is not None
        by_key = {v.key: v for v in unc.values}
        assert set(by_key) == {"platform.mass", "platform.friction"}
        assert by_key["platform.mass"].spread == "normal" and by_key["platform.mass"].std == 0.002
        assert by_key["platform.friction"].box == pytest.approx(mu_box)


def test_a_key_that_is_not_identifiable_gets_no_interval(tmp_path: Path) -> None:
    result = _result(
        {"platform.friction": None, "manipulator.stiffness": 260.0},
        {"platform.friction": None, "manipulator.stiffness": 13.0},
    )
    text = fitted_case_toml(result, CASE, uncertainty=True)
    assert "# platform.friction: not in [uncertainty] (not identifiable)" in text
    assert "uncertainty" not in tomllib.loads(text)  # nothing to put in it
    data = tomllib.loads(text)
    assert data["platform"]["friction"] == 0.40  # kept at the case value


def _write_trace(path: Path, seed: int) -> None:
    bench = replace_dotted(load_case(CASE), dict(TRUTH))
    trace = synthetic_trace(
        bench, duration=4.0, rate=1000.0, contact_time=2.5, sensor_offset=0.004,
        noise_std=0.010, seed=seed,
    )  # fmt: skip
    with path.open("w", newline="", encoding="utf-8") as f:
        writer = csv.writer(f)
        writer.writerow(["t_s", "contact_force_N"])
        writer.writerows(zip(trace.time, trace.force, strict=True))


@pytest.mark.slow
def test_identify_then_robust_optimise(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """The loop through the commands: the truth inside the 95 % intervals, every scenario
    of the robust design verified by hybrid simulation, the yield over the interval.

    The seed is fixed; a 95 % interval misses the truth for about 1 draw in 20 (seed 14
    of this set-up does, μ at 2.1 standard errors), so a miss at another seed is not by
    itself a fault, but at this seed it is a change of the estimator.
    """
    _write_trace(tmp_path / "trace.csv", seed=3)
    out = tmp_path / "fitted"
    code = main(["identify", str(CASE), str(tmp_path / "trace.csv"), "--json", "--out", str(out),
                 "--uncertainty"])  # fmt: skip
    fit = json.loads(capsys.readouterr().out)
    assert code == 0, fit["message"]
    for key, truth in TRUTH.items():
        est, se = fit["estimates"][key], fit["std_errors"][key]
        assert est - 1.96 * se <= truth <= est + 1.96 * se, (key, est, se)
    assert abs(fit["estimates"]["platform.friction"] - 0.41) < 0.01  # noise 10 mN: still
    assert fit["contact_time"] == pytest.approx(2.5, abs=2 * 2 * np.pi / 987.2)

    fitted = load_case(out / "fitted.toml")
    assert fitted.uncertainty is not None
    (mu,) = fitted.uncertainty.values
    est, se = fit["estimates"]["platform.friction"], fit["std_errors"]["platform.friction"]
    assert mu.box == pytest.approx((est - 1.96 * se, est + 1.96 * se), rel=1e-5)
    assert mu.low <= TRUTH["platform.friction"] <= mu.high

    code = main(["optimise", str(out / "fitted.toml"), "--json"])
    design = json.loads(capsys.readouterr().out)
    assert code == 0, design["message"]
    assert design["status"] == "optimal" and design["verified_ok"] is True
    robust = design["robust"]
    assert robust["mode"] == "retune" and len(robust["scenarios"]) >= 2
    values = [s["values"]["platform.friction"] for s in robust["scenarios"]]
    assert min(values) == pytest.approx(mu.low) and max(values) == pytest.approx(mu.high)
    target = fitted.requirements.mean_force
    tol = fitted.requirements.mean_force_tolerance
    tau_max = fitted.requirements.time_constant_max
    assert target is not None and tau_max is not None
    for s in robust["scenarios"]:
        assert s["verified_ok"] is True, s["values"]
        sim = s["verified"]
        assert abs(sim["steady"]["mean_force"] - target) <= tol * target
        assert sim["time_constant"] <= tau_max
        assert not sim["liftoff"] and not sim["steady"]["force_detached"]
    assert robust["yield"]["value"] == 1.0  # a narrow interval: every draw meets the band
