"""Identification from a force trace (docs/model.md §11): the forward model against the
hybrid simulation, the estimates against the truth of hybrid-simulated noisy traces, the
not-identifiable verdict, and the command's JSON and files.

The traces are made by :func:`synthetic_trace` — the hybrid simulation (the verification
truth, :mod:`centripush.models.hybrid`) linearly interpolated at the sample times, plus an
offset and seeded white noise — a path independent of the estimator's Hermite forward
model.  The standard errors' agreement with the spread over 20 noise draws and the wide
sweep (ω, k, noise, sampling rate) are in ``benchmarks/bench_identification.py``.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import matplotlib
import numpy as np
import pytest

from centripush import identify
from centripush.design.cli import main
from centripush.design.input.case import bundled_case, load_case
from centripush.design.input.trace import load_trace
from centripush.models.hybrid import simulate
from centripush.models.parameters import replace_dotted
from centripush.problems.identification import (
    IdentificationResult,
    IdentificationStatus,
    synthetic_trace,
    trace_force,
)

#: docs/model.md §11
JSON_KEYS = {
    "status",
    "estimates",
    "std_errors",
    "intervals",
    "interval_method",
    "correlation",
    "parameters",
    "contact_time",
    "sensor_offset",
    "noise_std",
    "residual_rms",
    "samples",
    "message",
    "traces",
}
EXAMPLE = bundled_case("identify-example")
EXAMPLE_TRACE = EXAMPLE.with_name("identify-example-trace.csv")


def _case() -> object:
    return load_case(EXAMPLE)


def _truth(mu: float = 0.41, k: float = 250.0, **more: float):  # type: ignore[no-untyped-def]
    return replace_dotted(
        load_case(EXAMPLE), {"platform.friction": mu, "manipulator.stiffness": k, **more}
    )


# -- the forward model -------------------------------------------------------------------
def test_forward_model_matches_the_hybrid_simulation_between_its_samples() -> None:
    # Noise-free synthetic trace (linear interpolation of the simulator's samples, error
    # (ωh)²/8 of the ripple, ~1e-6 N here) against the Hermite forward model (~1e-10 N).
    truth = _truth()
    trace = synthetic_trace(truth, duration=0.8, rate=7919.0, contact_time=0.15)
    model = trace_force(truth, trace.time, 0.15)
    ripple = simulate(replace_dotted(truth, {"object.fixed": True}), 0.8).steady.ripple  # type: ignore[union-attr]
    h = truth.period / 96
    bound = (truth.actuator.speed * h) ** 2 / 8 * ripple
    assert np.max(np.abs(model.force - trace.force)) < 2.0 * bound
    assert np.all(model.force[trace.time < 0.15] == 0.0)
    assert np.all(model.force[trace.time > 0.1502] > 0.0)


def test_forward_model_slope_is_the_time_derivative() -> None:
    truth = _truth()
    t = np.linspace(0.2, 0.5, 777)
    eps = 1e-7
    m = trace_force(truth, t, 0.1)
    fd = (trace_force(truth, t + eps, 0.1).force - trace_force(truth, t - eps, 0.1).force) / (
        2 * eps
    )
    scale = np.max(np.abs(m.slope))
    assert np.max(np.abs(m.slope - fd)) < 2e-3 * scale


def test_averaged_model_gives_the_steady_mean_and_the_time_constant() -> None:
    # docs/model.md §4: the T-average of F_c reaches 63.2 % of the steady mean at τ after
    # first contact; simulate measures both (its own quadrature of ∫F_c dt).
    truth = _truth()
    run = simulate(replace_dotted(truth, {"object.fixed": True}), 2.0)
    assert run.steady is not None and run.time_constant is not None
    tc = 0.25
    t = np.array([tc + run.time_constant, tc + 1.9 - 0.5 * truth.period])
    avg = trace_force(truth, t, tc, averaged=True).force
    assert avg[0] == pytest.approx((1 - math.exp(-1)) * run.steady.mean_force, rel=2e-3)
    assert avg[1] == pytest.approx(run.steady.mean_force, rel=2e-3)


# -- the estimates -----------------------------------------------------------------------
def _check_within(
    result: IdentificationResult,
    truth: dict[str, float],
    tc: float,
    status: IdentificationStatus = IdentificationStatus.OK,
) -> None:
    assert result.status == status, result.message
    for key, value in truth.items():
        est, se = result.estimates[key], result.std_errors[key]
        assert est is not None and se is not None
        assert abs(est - value) <= 3.0 * se, (key, est, se, value)
    assert result.contact_time is not None and result.contact_time_std is not None
    assert abs(result.contact_time - tc) <= 3.0 * result.contact_time_std


def test_default_fit_recovers_mu_and_k_from_a_short_trace() -> None:
    # 5 mN noise, 2 kHz, offset 3 mN, first contact at 0.2 s, 1.4 s long
    truth = _truth(mu=0.39, k=300.0)
    trace = synthetic_trace(
        truth,
        duration=1.4,
        rate=2000.0,
        contact_time=0.2,
        sensor_offset=0.003,
        noise_std=0.005,
        seed=11,
    )
    result = identify(load_case(EXAMPLE), trace)
    _check_within(result, {"platform.friction": 0.39, "manipulator.stiffness": 300.0}, 0.2)
    assert abs(result.estimates["platform.friction"] - 0.39) < 0.01  # type: ignore[operator]
    assert abs(result.estimates["manipulator.stiffness"] / 300.0 - 1) < 0.10  # type: ignore[operator]
    assert result.sensor_offset is not None and result.sensor_offset_std is not None
    assert abs(result.sensor_offset - 0.003) <= 3.0 * result.sensor_offset_std
    assert result.noise_std == pytest.approx(0.005, rel=0.05)
    assert result.residual_rms is not None and result.residual_rms <= result.noise_std
    assert result.samples == trace.samples
    # the fitted case carries the estimates; correlation is a symmetric unit-diagonal matrix
    assert result.case.platform.friction == result.estimates["platform.friction"]
    c = np.array(result.correlation, dtype=float)
    assert c.shape == (4, 4)
    np.testing.assert_allclose(np.diag(c), 1.0, atol=1e-12)
    np.testing.assert_allclose(c, c.T, atol=1e-12)
    assert np.all(np.abs(c) <= 1.0 + 1e-12)
    # the dict is the JSON of §11; the repr is one short line
    d = result.to_dict()
    assert set(d) == JSON_KEYS
    json.dumps(d, allow_nan=False)
    (entry,) = d["traces"]  # one trace: its entry repeats the top-level values
    assert entry["status"] == d["status"] and entry["samples"] == d["samples"]
    for key in ("contact_time", "sensor_offset", "noise_std", "residual_rms"):
        assert entry[key] == d[key]
    assert entry["speed"] == 987.2 and entry["file"] == trace.source
    assert "\n" not in repr(result) and len(repr(result)) < 300


@pytest.mark.slow
@pytest.mark.parametrize(
    ("omega", "k", "noise", "rate", "seed"),
    [
        (900.0, 90.0, 0.005, 1000.0, 1),
        (987.2, 250.0, 0.002, 5000.0, 2),
        (1050.0, 500.0, 0.001, 10000.0, 3),
    ],
)
def test_estimates_within_3_standard_errors(
    omega: float, k: float, noise: float, rate: float, seed: int
) -> None:
    truth = _truth(mu=0.41, k=k, **{"actuator.speed": omega})
    case = replace_dotted(truth, {"platform.friction": 0.40, "manipulator.stiffness": 1.15 * k})
    trace = synthetic_trace(
        truth,
        duration=2.5,
        rate=rate,
        contact_time=0.6,
        sensor_offset=-0.002,
        noise_std=noise,
        seed=seed,
        jitter=0.3,
    )
    result = identify(case, trace)
    _check_within(result, {"platform.friction": 0.41, "manipulator.stiffness": k}, 0.6)
    assert abs(result.estimates["platform.friction"] - 0.41) < 0.01  # type: ignore[operator]
    assert abs(result.estimates["manipulator.stiffness"] / k - 1) < 0.10  # type: ignore[operator]


@pytest.mark.slow
def test_damping_is_identified_when_the_ripple_is_resolved() -> None:
    base = replace_dotted(_truth(), {"manipulator.stiffness": 150.0, "manipulator.damping": 0.1})
    truth = replace_dotted(base, {"platform.friction": 0.41, "manipulator.damping": 0.12})
    trace = synthetic_trace(
        truth, duration=2.0, rate=5000.0, contact_time=0.5, noise_std=0.002, seed=1
    )
    keys = ("platform.friction", "manipulator.stiffness", "manipulator.damping")
    result = identify(replace_dotted(base, {"platform.friction": 0.40}), trace, fit=keys)
    _check_within(
        result,
        {"platform.friction": 0.41, "manipulator.stiffness": 150.0, "manipulator.damping": 0.12},
        0.5,
    )


@pytest.mark.slow
def test_damping_the_trace_cannot_see_is_not_identifiable() -> None:
    # b = 0.005 N s/m: b δ̇ is ~35 µN against 10 mN of noise at 1 kHz (the bundled trace)
    keys = ("platform.friction", "manipulator.stiffness", "manipulator.damping")
    result = identify(load_case(EXAMPLE), load_trace(EXAMPLE_TRACE), fit=keys)
    assert result.status == IdentificationStatus.NOT_IDENTIFIABLE
    assert not result.ok
    assert result.estimates["manipulator.damping"] is None
    assert result.std_errors["manipulator.damping"] is None
    assert "manipulator.damping is not identifiable" in result.message
    # the others are still estimated, b held at its case value
    truth = {"platform.friction": 0.41, "manipulator.stiffness": 250.0}
    _check_within(result, truth, 1.2, IdentificationStatus.NOT_IDENTIFIABLE)
    assert result.case.manipulator.damping == 0.005
    row = result.parameters.index("manipulator.damping")
    assert all(v is None for v in result.correlation[row])


@pytest.mark.slow
def test_the_bundled_trace_gives_the_truth_of_its_case_file() -> None:
    # identify-example.toml states the truth: mu = 0.41, k = 250 N/m, contact at 1.2 s,
    # offset 4 mN, noise 10 mN
    result = identify(load_case(EXAMPLE), load_trace(EXAMPLE_TRACE))
    _check_within(result, {"platform.friction": 0.41, "manipulator.stiffness": 250.0}, 1.2)
    assert result.noise_std == pytest.approx(0.010, rel=0.05)


@pytest.mark.slow
def test_static_friction_beside_kinetic_is_not_identifiable_from_the_mean_push() -> None:
    # μ_s = 0.46 against μ = 0.40: along a valley of μ up, μ_s − μ down, k up the cost
    # changes by about 1 σ² (the fit drifts towards μ_s = μ), so the trace cannot tell
    # μ_s − μ from 0: μ_s is reported as such, held, and μ, k are fitted conditionally
    truth = _truth(mu=0.40, k=250.0, **{"platform.friction_static": 0.46})
    case = replace_dotted(truth, {"platform.friction_static": 0.45})
    trace = synthetic_trace(
        truth, duration=2.0, rate=5000.0, contact_time=0.3, noise_std=0.001, seed=4
    )
    keys = ("platform.friction", "platform.friction_static", "manipulator.stiffness")
    result = identify(case, trace, fit=keys)
    assert result.status == IdentificationStatus.NOT_IDENTIFIABLE
    assert result.estimates["platform.friction_static"] is None
    assert "platform.friction_static is not identifiable" in result.message
    assert "μ_s − μ" in result.message
    assert result.case.platform.mu_s == 0.45
    assert result.estimates["platform.friction"] is not None
    assert abs(result.estimates["platform.friction"] - 0.40) < 0.01


@pytest.mark.slow
def test_eccentric_mass_and_eccentricity_together_are_not_identifiable() -> None:
    # F0 = n m_e r ω² depends on the product; m_e alone adds 0.4 % to M_t (docs/model.md §1)
    truth = _truth(mu=0.41, k=271.3, **{"actuator.eccentricity": 1.80e-3})
    trace = synthetic_trace(
        truth, duration=2.0, rate=2000.0, contact_time=0.4, noise_std=0.003, seed=3
    )
    keys = "platform.friction,actuator.eccentric_mass,actuator.eccentricity"
    result = identify(load_case(EXAMPLE), trace, fit=keys)
    assert result.status == IdentificationStatus.NOT_IDENTIFIABLE
    for key in ("actuator.eccentric_mass", "actuator.eccentricity"):
        assert result.estimates[key] is None
        assert f"{key} is not identifiable" in result.message
    assert result.estimates["platform.friction"] is not None


# -- the command -----------------------------------------------------------------------
def _small_trace(path: Path, seed: int = 3) -> Path:
    trace = synthetic_trace(
        _truth(mu=0.405, k=280.0),
        duration=1.0,
        rate=1000.0,
        contact_time=0.15,
        sensor_offset=0.001,
        noise_std=0.004,
        seed=seed,
    )
    lines = ["t_s,contact_force_N"] + [
        f"{a:.7f},{b:.6e}" for a, b in zip(trace.time, trace.force, strict=True)
    ]
    path.write_text("\n".join(lines) + "\n")
    return path


def test_command_json_and_outputs(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    trace = _small_trace(tmp_path / "trace.csv")
    out = tmp_path / "fit"
    backend = matplotlib.get_backend()
    code = main(["identify", str(EXAMPLE), str(trace), "--json", "--out", str(out)])
    captured = capsys.readouterr()
    data = json.loads(captured.out)  # one object, nothing else on stdout
    assert code == 0, data["message"]
    assert set(data) == JSON_KEYS
    assert data["status"] == "ok"
    assert set(data["estimates"]) == {"platform.friction", "manipulator.stiffness"}
    assert set(data["std_errors"]) == set(data["estimates"])
    assert len(data["correlation"]) == 4 and all(len(r) == 4 for r in data["correlation"])
    assert data["samples"] == 1000
    assert matplotlib.get_backend() == backend  # the figure leaves the backend alone
    # the files: fitted.toml loads as a case with the estimates; nothing half-written
    assert sorted(p.name for p in out.iterdir()) == ["fit.svg", "fitted.toml", "report.md"]
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]
    fitted = load_case(out / "fitted.toml")
    assert fitted.platform.friction == data["estimates"]["platform.friction"]
    assert fitted.manipulator.stiffness == data["estimates"]["manipulator.stiffness"]
    assert fitted.actuator == load_case(EXAMPLE).actuator
    assert fitted.name == "identify-example-fitted"
    svg = (out / "fit.svg").read_text()
    assert "<svg" in svg and "[mN]" in svg and "[ms]" in svg
    report = (out / "report.md").read_text()
    assert "platform.friction" in report and "fit.svg" in report
    # a second run into the existing folder replaces the files; text output without --json
    assert main(["identify", str(EXAMPLE), str(trace), "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "platform.friction" in text and "± " in text
    assert sorted(p.name for p in out.iterdir()) == ["fit.svg", "fitted.toml", "report.md"]
