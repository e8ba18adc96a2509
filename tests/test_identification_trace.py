"""Force-trace files (docs/model.md §11): what reads, and every bad trace as one line, exit 2."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from centripush.design.cli import main
from centripush.design.input import trace as trace_module
from centripush.design.input.case import bundled_case, load_case
from centripush.design.input.trace import TraceError, has_contact, load_trace
from centripush.models.parameters import replace_dotted
from centripush.problems import force_trace
from centripush.problems.force_trace import TraceCheckError, check_trace
from centripush.problems.identification import (
    ForceTrace,
    IdentificationStatus,
    identify,
    noise_level,
    synthetic_trace,
)

RNG = np.random.default_rng(5)


def _rise(t: np.ndarray, tc: float = 0.3) -> np.ndarray:
    """A push-like force: 0 before tc, then an exponential rise to 40 mN (τ = 0.1 s)."""
    return np.where(t > tc, 0.04 * (1.0 - np.exp(-(t - tc) / 0.1)), 0.0)


def _write(path: Path, header: str, rows: list[str]) -> Path:
    path.write_text(header + "\n" + "\n".join(rows) + "\n", encoding="utf-8")
    return path


def _good_rows(n: int = 500, noise: float = 0.003) -> list[str]:
    t = np.linspace(0.0, 1.0, n)
    f = _rise(t) + 0.002 + noise * RNG.standard_normal(n)
    return [f"{a:.6f},{b:.6e}" for a, b in zip(t, f, strict=True)]


def test_reads_the_default_columns_and_ignores_others(tmp_path: Path) -> None:
    rows = [f"{r},7" for r in _good_rows()]
    trace = load_trace(_write(tmp_path / "a.csv", "t_s,contact_force_N,extra", rows))
    assert isinstance(trace, ForceTrace)
    assert trace.samples == 500
    assert trace.time[0] == 0.0 and trace.time[-1] == 1.0
    assert trace.source.endswith("a.csv")


def test_reads_named_columns_in_any_order_and_uneven_sampling(tmp_path: Path) -> None:
    t = np.sort(RNG.uniform(0.0, 1.0, 300))
    f = _rise(t) + 0.001 * RNG.standard_normal(300)
    rows = [f"{b:.6e},x,{a:.7f}" for a, b in zip(t, f, strict=True)]
    trace = load_trace(
        _write(tmp_path / "b.csv", "force,note,time", rows),
        time_column="time",
        force_column="force",
    )
    np.testing.assert_allclose(trace.time, t, rtol=0, atol=1e-7)
    assert np.ptp(np.diff(trace.time)) > 0  # really uneven


def test_the_bundled_trace_reads() -> None:
    path = bundled_case("identify-example").with_name("identify-example-trace.csv")
    trace = load_trace(path)
    assert trace.samples == 3000
    assert 0.005 < noise_level(trace.force) < 0.015  # made with 10 mN of noise


@pytest.mark.parametrize(
    ("header", "rows", "kwargs", "fragment"),
    [
        ("time,force", None, {}, "no column 't_s'"),
        ("t_s,force", None, {}, "no column 'contact_force_N'"),
        ("t_s,contact_force_N", None, {"force_column": "F"}, "no column 'F'"),
        ("t_s,contact_force_N", ["0.0,0.0", "0.001,abc"], {}, "not a number: 'abc'"),
        ("t_s,contact_force_N", ["0.0,0.0", "0.001"], {}, "line 3"),
        ("t_s,contact_force_N", ["0.0,nan"], {}, "must be finite"),
    ],
)
def test_bad_columns_and_values(
    tmp_path: Path, header: str, rows: list[str] | None, kwargs: dict[str, str], fragment: str
) -> None:
    path = _write(tmp_path / "bad.csv", header, rows if rows is not None else _good_rows())
    with pytest.raises(TraceError) as exc:
        load_trace(path, **kwargs)
    message = str(exc.value)
    assert fragment in message
    assert message.startswith(str(path))
    assert "\n" not in message


def test_decreasing_time_names_the_line(tmp_path: Path) -> None:
    rows = _good_rows()
    rows[10], rows[11] = rows[11], rows[10]  # data lines 12 and 13 of the file
    with pytest.raises(TraceError, match=r"line 13: t_s: time must increase strictly"):
        load_trace(_write(tmp_path / "dec.csv", "t_s,contact_force_N", rows))
    rows = _good_rows()
    rows[5] = rows[4]  # a repeated time is not increasing either
    with pytest.raises(TraceError, match="increase strictly"):
        load_trace(_write(tmp_path / "rep.csv", "t_s,contact_force_N", rows))


def test_too_few_samples_and_empty_files(tmp_path: Path) -> None:
    with pytest.raises(TraceError, match="19 samples, at least 20"):
        load_trace(_write(tmp_path / "few.csv", "t_s,contact_force_N", _good_rows(19)))
    (tmp_path / "empty.csv").write_text("")
    with pytest.raises(TraceError, match="empty"):
        load_trace(tmp_path / "empty.csv")
    with pytest.raises(TraceError, match="cannot read"):
        load_trace(tmp_path / "missing.csv")


def test_no_contact(tmp_path: Path) -> None:
    t = np.linspace(0.0, 1.0, 1000)
    flat = 0.003 + 0.005 * RNG.standard_normal(1000)  # offset and noise only
    rows = [f"{a:.6f},{b:.6e}" for a, b in zip(t, flat, strict=True)]
    with pytest.raises(TraceError, match="no contact in the trace"):
        load_trace(_write(tmp_path / "flat.csv", "t_s,contact_force_N", rows))
    rows = [f"{a:.6f},{-b:.6e}" for a, b in zip(t, _rise(t), strict=True)]
    with pytest.raises(TraceError, match="sign reversed"):
        load_trace(_write(tmp_path / "neg.csv", "t_s,contact_force_N", rows))
    assert not has_contact(np.zeros(100))
    assert has_contact(_rise(t))  # noiseless push
    # a push of 5 noise stds is found; noise alone (many draws) is not
    assert has_contact(_rise(t) * 0.005 / 0.04 * 5 + 0.005 * RNG.standard_normal(1000))
    assert not any(has_contact(RNG.standard_normal(2000)) for _ in range(50))


def test_noise_level_of_white_noise() -> None:
    x = 0.01 * RNG.standard_normal(20000) + _rise(np.linspace(0, 4, 20000))
    assert noise_level(x) == pytest.approx(0.01, rel=0.03)


def test_force_trace_invariants() -> None:
    t = np.linspace(0.0, 1.0, 30)
    with pytest.raises(ValueError, match="at least 20"):
        ForceTrace(t[:10], t[:10])
    with pytest.raises(ValueError, match="equal length"):
        ForceTrace(t, t[:-1])
    with pytest.raises(ValueError, match="increase strictly"):
        ForceTrace(t[::-1], t)


@pytest.mark.parametrize("problem", ["columns", "text", "decreasing", "few", "flat"])
def test_the_command_exits_2_with_one_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], problem: str
) -> None:
    rows = _good_rows()
    header = "t_s,contact_force_N"
    if problem == "columns":
        header = "time,contact_force_N"
    elif problem == "text":
        rows[3] = "0.1,oops"
    elif problem == "decreasing":
        rows[3], rows[4] = rows[4], rows[3]
    elif problem == "few":
        rows = rows[:12]
    elif problem == "flat":
        rows = [f"{i * 1e-3:.6f},{0.002 + 0.004 * RNG.standard_normal():.6e}" for i in range(800)]
    path = _write(tmp_path / f"{problem}.csv", header, rows)
    code = main(["identify", str(bundled_case("identify-example")), str(path), "--json"])
    captured = capsys.readouterr()
    assert code == 2
    assert captured.out == ""
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1
    assert lines[0].startswith(f"centripush: error: {path}")


def test_bad_fit_keys_exit_2(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = _write(tmp_path / "ok.csv", "t_s,contact_force_N", _good_rows())
    case = str(bundled_case("identify-example"))
    for fit in ("object.mass", "platform.friction,platform.friction", ","):
        assert main(["identify", case, str(path), "--fit", fit]) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and err[0].startswith("centripush: error: --fit")


# -- the trace against the case (check_trace), before any fit ----------------------------
EXAMPLE = bundled_case("identify-example")
EXAMPLE_TRACE = EXAMPLE.with_name("identify-example-trace.csv")


def _bundled(path: Path, time_scale: float = 1.0, force_scale: float = 1.0) -> Path:
    trace = load_trace(EXAMPLE_TRACE)
    rows = [
        f"{a * time_scale:.7f},{b * force_scale:.6e}"
        for a, b in zip(trace.time, trace.force, strict=True)
    ]
    return _write(path, "t_s,contact_force_N", rows)


def _one_error_line(capsys: pytest.CaptureFixture[str], path: Path) -> str:
    captured = capsys.readouterr()
    assert captured.out == ""
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1
    assert lines[0].startswith(f"centripush: error: {path}")
    assert "np.float64" not in lines[0]
    return lines[0]


@pytest.mark.parametrize(
    ("time_scale", "force_scale", "fragments"),
    [
        (1e3, 1.0, ("t_s:", "sampled at 1 Hz", "below the actuation frequency", "in ms?")),
        (1.0, 1e3, ("contact_force_N:", "× the blocking force 386 mN", "in mN?")),
    ],
)
def test_unit_mistakes_are_input_errors_that_name_the_unit(
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
    time_scale: float,
    force_scale: float,
    fragments: tuple[str, ...],
) -> None:
    # the bundled trace (3 s at 1 kHz, forces of tens of mN) with its time in ms, or its
    # force in mN: refused before any fit, with the likely mistake named
    path = _bundled(tmp_path / "units.csv", time_scale, force_scale)
    assert main(["identify", str(EXAMPLE), str(path), "--json"]) == 2
    line = _one_error_line(capsys, path)
    for fragment in fragments:
        assert fragment in line


def test_a_trace_shorter_than_the_push_needs_is_an_input_error(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    # 1.3 actuation periods at 20 kHz with a clear contact
    period = load_case(EXAMPLE).period
    t = np.arange(0.0, 1.3 * period, 5e-5)
    f = np.where(t > 1e-3, 0.04, 0.0) + 1e-4 * RNG.standard_normal(len(t))
    path = _write(
        tmp_path / "short.csv",
        "t_s,contact_force_N",
        [f"{a:.7f},{b:.6e}" for a, b in zip(t, f, strict=True)],
    )
    assert main(["identify", str(EXAMPLE), str(path)]) == 2
    line = _one_error_line(capsys, path)
    assert "1.3 actuation periods" in line and "at least 10 periods" in line
    with pytest.raises(TraceCheckError, match="at least 10 periods"):
        check_trace(load_case(EXAMPLE), load_trace(path))


def test_a_push_at_the_very_end_of_the_trace_is_an_input_error() -> None:
    # contact 3 periods before the last sample: too little push to fit, said so
    case = load_case(EXAMPLE)
    t = np.arange(0.0, 1.0, 1e-4)
    f = np.where(t > 1.0 - 3.0 * case.period, 0.04, 0.0) + 1e-3 * RNG.standard_normal(len(t))
    with pytest.raises(TraceCheckError, match="at least 5 periods of push are needed"):
        identify(case, (t, f))


def test_no_contact_and_all_zero_traces_are_refused_by_the_api_too() -> None:
    case = load_case(EXAMPLE)
    t = np.linspace(0.0, 2.0, 2000)
    for force in (np.zeros_like(t), 0.003 + 0.002 * RNG.standard_normal(len(t))):
        with pytest.raises(TraceCheckError, match="no contact in the trace"):
            identify(case, (t, force))


@pytest.mark.slow
def test_a_trace_a_thousand_times_too_small_is_not_ok() -> None:
    # the bundled trace × 1e-3: a push of tens of µN against a blocking force of 386 mN
    trace = load_trace(EXAMPLE_TRACE)
    result = identify(load_case(EXAMPLE), (trace.time, trace.force * 1e-3))
    assert result.status == IdentificationStatus.MODEL_MISMATCH
    assert not result.ok
    assert "of the blocking force" in result.message
    # k runs to the end of its range (a tenth of the case value) and says so
    assert "manipulator.stiffness" in result.message
    assert "ran to the end of its search range" in result.message


def test_a_byte_order_mark_is_not_part_of_the_header(tmp_path: Path) -> None:
    path = tmp_path / "bom.csv"
    path.write_text("t_s,contact_force_N\n" + "\n".join(_good_rows()) + "\n", encoding="utf-8-sig")
    assert path.read_bytes()[:3] == b"\xef\xbb\xbf"
    assert load_trace(path).samples == 500


def test_the_sample_cap_is_checked_while_reading(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr(trace_module, "MAX_SAMPLES", 100)
    path = _write(tmp_path / "long.csv", "t_s,contact_force_N", _good_rows(500))
    with pytest.raises(TraceError, match="more than 100 samples"):
        load_trace(path)


def test_the_fit_keeps_at_most_max_fit_samples(monkeypatch: pytest.MonkeyPatch) -> None:
    # a 4,000-sample trace with the cap at 2,000: every 2nd sample is fitted, said so
    monkeypatch.setattr(force_trace, "MAX_FIT_SAMPLES", 2000)
    truth = replace_dotted(load_case(EXAMPLE), {"platform.friction": 0.41})
    trace = synthetic_trace(
        truth, duration=1.0, rate=4000.0, contact_time=0.2, noise_std=0.002, seed=3
    )
    result = identify(load_case(EXAMPLE), trace)
    assert result.samples == 2000
    assert "one sample in 2 fitted" in result.message and "MAX_FIT_SAMPLES" in result.message


def test_simulate_out_is_a_trace_identify_reads(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    # the simulator records every event twice; its CSV keeps one row per instant
    out = tmp_path / "run"
    assert main(["simulate", str(EXAMPLE), "--duration", "1.0", "--out", str(out), "--json"]) == 0
    path = out / "timeseries.csv"
    trace = load_trace(path)
    assert np.all(np.diff(trace.time) > 0.0)
    capsys.readouterr()
    assert main(["identify", str(EXAMPLE), str(path), "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["status"] == "ok", data["message"]
    assert data["estimates"]["platform.friction"] == pytest.approx(0.40, rel=1e-6)
