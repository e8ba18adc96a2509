"""Identification from several traces (docs/model.md §11, docs/identification.md "Several
traces"): one joint maximum-likelihood fit, the keys shared, each trace with its own
contact time, offset and noise; the verdict per trace; the interval methods.

The traces are made by :func:`synthetic_trace` (the hybrid simulation, the verification
truth, linearly interpolated at the sample times, plus an offset and seeded white
noise), a path independent of the estimator's Hermite forward model.  The physics the
tests rest on (issue 21): at one speed the mean push fixes about μ·M_t², so μ and the
platform mass M are confounded; at two speeds the line μ·M_t² = const moves the mean
force by different amounts, so the pair is determined.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from centripush.design.cli import main
from centripush.design.input.case import bundled_case, load_case
from centripush.models.parameters import Case, replace_dotted
from centripush.problems.identification import (
    PROFILE_CORRELATION,
    IdentificationResult,
    IdentificationStatus,
    identify,
    synthetic_trace,
    trace_sensitivity,
)

EXAMPLE = load_case(bundled_case("identify-example"))
KEYS = ("platform.friction", "platform.mass")
TRUTH = {"platform.friction": 0.41, "platform.mass": 0.103}
#: (ω rad/s, first contact s, offset N, seed) of the two traces
RUNS = ((930.0, 0.40, 0.001, 1), (1060.0, 0.55, 0.002, 2))
NOISE = 0.002  # N
RATE = 5000.0  # Hz
BENCH = bundled_case("bench-two-speed")
BENCH_TRACES = [BENCH.with_name(f"bench-two-speed-{w}.csv") for w in (930, 1060)]


def _start() -> Case:
    """The case the fit is given: the truth's other keys, μ and M at the nominal values."""
    return replace_dotted(EXAMPLE, {"platform.friction": 0.40, "platform.mass": 0.100})


def _traces(duration: float = 2.0, rate: float = RATE) -> list[object]:
    truth = replace_dotted(EXAMPLE, TRUTH)
    return [
        synthetic_trace(
            replace_dotted(truth, {"actuator.speed": w}),
            duration=duration,
            rate=rate,
            contact_time=tc,
            sensor_offset=offset,
            noise_std=NOISE,
            seed=seed,
        )
        for w, tc, offset, seed in RUNS
    ]


@pytest.fixture(scope="module")
def two_speeds() -> IdentificationResult:
    return identify(_start(), _traces(), KEYS, speeds=[w for w, *_ in RUNS])


# -- the joint fit -------------------------------------------------------------------------
@pytest.mark.slow
def test_two_speeds_determine_friction_and_mass(two_speeds: IdentificationResult) -> None:
    r = two_speeds
    assert r.status == IdentificationStatus.OK, r.message
    mu, mass = r.estimates["platform.friction"], r.estimates["platform.mass"]
    se_mu, se_mass = r.std_errors["platform.friction"], r.std_errors["platform.mass"]
    assert mu is not None and mass is not None and se_mu is not None and se_mass is not None
    # issue 21: μ within 0.01, M within 3 %, each within 3 standard errors of the truth
    assert abs(mu - TRUTH["platform.friction"]) < 0.01
    assert abs(mass / TRUTH["platform.mass"] - 1.0) < 0.03
    assert abs(mu - TRUTH["platform.friction"]) <= 3.0 * se_mu
    assert abs(mass - TRUTH["platform.mass"]) <= 3.0 * se_mass
    # per trace: its own contact time within two periods, its own offset and noise level
    assert len(r.traces) == 2
    for view, (w, tc, offset, _) in zip(r.traces, RUNS, strict=True):
        assert view.status == IdentificationStatus.OK, view.message
        assert view.case.actuator.speed == w
        assert view.contact_time is not None and view.sensor_offset is not None
        assert abs(view.contact_time - tc) <= 2.0 * (2.0 * math.pi / w)
        assert view.sensor_offset_std is not None
        assert abs(view.sensor_offset - offset) <= 3.0 * view.sensor_offset_std
        assert view.noise_std == pytest.approx(NOISE, rel=0.05)
        assert view.samples == 2.0 * RATE
    assert r.samples == sum(v.samples for v in r.traces)
    # the fitted case carries the estimates at the case's own speed
    assert r.case.platform.mass == mass and r.case.actuator.speed == EXAMPLE.actuator.speed


@pytest.mark.slow
def test_one_speed_cannot_tell_friction_from_mass(two_speeds: IdentificationResult) -> None:
    # the 930 rad/s trace alone: mass not identifiable, or a std error ≥ 3 × the joint one
    one = identify(_start(), _traces()[0], KEYS, speeds=[930.0])
    joint_se = two_speeds.std_errors["platform.mass"]
    assert joint_se is not None
    se = one.std_errors["platform.mass"]
    assert one.estimates["platform.mass"] is None or (se is not None and se >= 3.0 * joint_se)
    # along the confounded line the pair is near-collinear at one speed
    assert one.estimates["platform.mass"] is None or abs(one.correlation[0][1]) > 0.99  # type: ignore[arg-type]


@pytest.mark.slow
def test_confounded_pair_gets_profile_intervals_close_to_fisher(
    two_speeds: IdentificationResult,
) -> None:
    # |correlation(μ, M)| > 0.95 even with two speeds: both intervals are profile-likelihood
    # ones, and the message says so; on this well-determined fit the log-likelihood is near
    # quadratic, so each end lies near estimate ± 1.96 se (an independent computation:
    # one from the Jacobian at the optimum, the other from refits along the key)
    r = two_speeds
    assert abs(r.correlation[0][1]) > PROFILE_CORRELATION  # type: ignore[arg-type]
    assert r.interval_method == {"platform.friction": "profile", "platform.mass": "profile"}
    assert "profile likelihood" in r.message
    for key in KEYS:
        value, se = r.estimates[key], r.std_errors[key]
        interval = r.intervals[key]
        assert value is not None and se is not None and interval is not None
        lo, hi = interval
        assert lo < value < hi
        assert lo == pytest.approx(value - 1.96 * se, abs=0.15 * 1.96 * se)
        assert hi == pytest.approx(value + 1.96 * se, abs=0.15 * 1.96 * se)
    d = r.to_dict()
    assert d["interval_method"] == r.interval_method
    assert d["intervals"]["platform.mass"] == list(r.intervals["platform.mass"])  # type: ignore[arg-type]


@pytest.mark.slow
def test_trace_sensitivity_gives_the_fisher_information_identify_reports(
    two_speeds: IdentificationResult,
) -> None:
    # Σ_i J_iᵀ J_i / σ_i² from the public per-trace sensitivities at the estimate: the
    # standard errors identify reported (the planner's forward model is identify's)
    blocks = []
    for i, view in enumerate(two_speeds.traces):
        assert view.contact_time is not None and view.sensor_offset is not None
        assert view.noise_std is not None
        sens = trace_sensitivity(view.case, view.time, view.contact_time, KEYS, view.sensor_offset)
        assert sens.parameters == (*KEYS, "contact_time", "sensor_offset")
        np.testing.assert_allclose(sens.force, view.fit, atol=1e-9)
        j = np.zeros((view.samples, 2 + 2 * len(two_speeds.traces)))
        j[:, :2] = sens.jacobian[:, :2]
        j[:, 2 + 2 * i : 4 + 2 * i] = sens.jacobian[:, 2:]
        blocks.append(j / view.noise_std)
    jac = np.vstack(blocks)
    cov = np.linalg.inv(jac.T @ jac)
    for k, key in enumerate(KEYS):
        assert math.sqrt(cov[k, k]) == pytest.approx(two_speeds.std_errors[key], rel=1e-3)


@pytest.mark.slow
def test_the_verdict_is_given_per_trace() -> None:
    # the second trace picks up 50 Hz mains hum of 4 mN amplitude (on 2 mN of noise): the
    # model cannot reproduce it, so that trace is model_mismatch and so is the whole fit;
    # the hum leaves the mean push alone, and the first trace, with its own noise level,
    # stays ok
    first, second = _traces(duration=1.5, rate=1000.0)
    hum = 0.004 * np.sin(2.0 * math.pi * 50.0 * second.time)  # type: ignore[attr-defined]
    second = type(second)(second.time, second.force + hum, "humming.csv")  # type: ignore[attr-defined]
    r = identify(_start(), [first, second], KEYS, speeds=[930.0, 1060.0])
    assert r.status == IdentificationStatus.MODEL_MISMATCH
    assert r.traces[1].status == IdentificationStatus.MODEL_MISMATCH
    assert r.traces[0].status != IdentificationStatus.MODEL_MISMATCH
    assert "trace 2 (humming.csv)" in r.message
    assert [e["status"] for e in r.to_dict()["traces"]] == [
        r.traces[0].status.value,
        "model_mismatch",
    ]


@pytest.mark.slow
def test_each_trace_keeps_its_own_noise_level() -> None:
    # 2 mN on the first trace, 6 mN on the second: each σ_i is profiled out on its own
    # (a pooled residual would put about 4.5 mN on both, and the gate would call the
    # quiet trace a mismatch); both traces pass their own gate
    truth = replace_dotted(EXAMPLE, TRUTH)
    traces = [
        synthetic_trace(
            replace_dotted(truth, {"actuator.speed": w}),
            duration=1.5,
            rate=1000.0,
            contact_time=tc,
            noise_std=noise,
            seed=seed,
        )
        for (w, tc, _, seed), noise in zip(RUNS, (0.002, 0.006), strict=True)
    ]
    r = identify(_start(), traces, KEYS, speeds=[w for w, *_ in RUNS])
    assert r.status == IdentificationStatus.OK, r.message
    assert [v.status for v in r.traces] == [IdentificationStatus.OK] * 2
    assert r.traces[0].noise_std == pytest.approx(0.002, rel=0.08)
    assert r.traces[1].noise_std == pytest.approx(0.006, rel=0.08)
    for key, value in TRUTH.items():
        assert abs(r.estimates[key] - value) <= 3.0 * r.std_errors[key]  # type: ignore[operator]


# -- the inputs ----------------------------------------------------------------------------
def test_speeds_must_match_the_traces() -> None:
    traces = _traces(duration=0.5, rate=1000.0)
    with pytest.raises(ValueError, match=r"^speeds: 1 speed for 2 traces"):
        identify(_start(), traces, KEYS, speeds=[930.0])
    with pytest.raises(ValueError, match=r"^speeds: .* not a positive motor speed"):
        identify(_start(), traces, KEYS, speeds=[930.0, -1.0])


def test_speeds_count_mismatch_is_an_input_error(capsys: pytest.CaptureFixture[str]) -> None:
    args = ["identify", str(BENCH), *map(str, BENCH_TRACES), "--json"]
    for speeds, reason in (("930", "1 speed for 2 traces"), ("930,x", "not a number: 'x'")):
        assert main([*args, "--speeds", speeds]) == 2
        captured = capsys.readouterr()
        assert captured.out == ""
        (line,) = captured.err.strip().splitlines()
        assert line.startswith(f"centripush: error: --speeds: {speeds}: ")
        assert reason in line


def test_a_speed_outside_the_window_and_a_repeated_trace_are_input_errors(
    capsys: pytest.CaptureFixture[str],
) -> None:
    """The bench platform moves from 830.3 rad/s (motion onset) to 1151.2 rad/s (lift-off):
    a trace said to be at 700 or 5000 rad/s cannot be a push of it; the same recording
    given twice would halve the variances it reports."""
    one = ["identify", str(BENCH), str(BENCH_TRACES[0])]
    for speed in ("700", "5000"):
        assert main([*one, "--speeds", speed]) == 2
        (line,) = capsys.readouterr().err.strip().splitlines()
        assert line.startswith(f"centripush: error: --speeds: {speed}: ")
        assert "outside the speed window 830.3 … 1151.2 rad/s" in line
    twice = ["identify", str(BENCH), str(BENCH_TRACES[0]), str(BENCH_TRACES[0])]
    assert main([*twice, "--speeds", "930,930"]) == 2
    (line,) = capsys.readouterr().err.strip().splitlines()
    assert "trace 2 is the same recording as trace 1" in line


def test_a_bad_second_trace_is_named(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    # the second trace with its time column in ms: refused before any fit, naming that file
    text = BENCH_TRACES[1].read_text(encoding="utf-8").splitlines()
    rows = [text[0]] + [
        f"{float(a) * 1e3:.4f},{b}" for a, b in (line.split(",") for line in text[1:])
    ]
    bad = tmp_path / "in-ms.csv"
    bad.write_text("\n".join(rows) + "\n", encoding="utf-8")
    code = main(["identify", str(BENCH), str(BENCH_TRACES[0]), str(bad), "--speeds", "930,1060"])
    assert code == 2
    (line,) = capsys.readouterr().err.strip().splitlines()
    assert line.startswith(f"centripush: error: {bad}: t_s: ") and "in ms?" in line


# -- the bundled two-speed data set through the command ------------------------------------
@pytest.mark.slow
def test_the_bundled_two_speed_data_set(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    # bench-two-speed.toml states the truth: μ = 0.41, M = 0.103 kg; 10 mN at 1 kHz
    out = tmp_path / "fit"
    args = ["identify", str(BENCH), *map(str, BENCH_TRACES), "--speeds", "930,1060"]
    code = main([*args, "--fit", ",".join(KEYS), "--json", "--out", str(out)])
    data = json.loads(capsys.readouterr().out)
    assert code == 0, data["message"]
    assert data["status"] == "ok"
    for key, truth in TRUTH.items():
        assert abs(data["estimates"][key] - truth) <= 3.0 * data["std_errors"][key]
        lo, hi = data["intervals"][key]
        assert lo < data["estimates"][key] < hi
        assert data["interval_method"][key] in ("fisher", "profile")
    assert data["std_errors"]["platform.mass"] < 0.02 * TRUTH["platform.mass"]
    for key in ("contact_time", "sensor_offset", "noise_std", "residual_rms"):
        assert data[key] is None  # several traces: per trace in `traces`
    entries = data["traces"]
    assert [e["file"] for e in entries] == [str(p) for p in BENCH_TRACES]
    assert [e["speed"] for e in entries] == [930.0, 1060.0]
    for entry, tc in zip(entries, (0.9, 1.1), strict=True):
        assert entry["status"] == "ok" and entry["samples"] == 3500
        assert abs(entry["contact_time"] - tc) <= 2.0 * 2.0 * math.pi / entry["speed"]
        assert entry["noise_std"] == pytest.approx(0.010, rel=0.05)
    rows = ["platform.friction", "platform.mass"]
    rows += [f"traces[{i}].{n}" for i in (0, 1) for n in ("contact_time", "sensor_offset")]
    assert len(data["correlation"]) == len(rows)
    # the files: every trace in the figure (one panel pair each, with units) and the report
    svg = (out / "fit.svg").read_text(encoding="utf-8")
    assert svg.count('<g id="axes_') == 4 and "[mN]" in svg and "[ms]" in svg
    report = (out / "report.md").read_text(encoding="utf-8")
    for path in BENCH_TRACES:
        assert f"| {path.name} |" in report
    for name in rows:
        assert f"| {name} |" in report
    fitted = load_case(out / "fitted.toml")
    assert fitted.platform.mass == data["estimates"]["platform.mass"]
    assert fitted.actuator.speed == load_case(BENCH).actuator.speed
