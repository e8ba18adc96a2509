"""Sensitivities of a nominal design (problems.sensitivity) against central finite
differences of the periodic model, and the friction range against direct solves.

Errors are measured in units of the tolerance, e = |fd − d| / (atol + rtol |d|) with
rtol = 1e-4 (the contract of docs/model.md §10) and atol = 1e-6 |metric| / |parameter|
(a normalised sensitivity of 1e-6: below it a derivative is zero for any purpose; the
model's own metrics are converged to about 1e-12 relative, so a central difference with
a relative step of 1e-4 is accurate to about 1e-8).
"""

from __future__ import annotations

import math
from dataclasses import replace

import pytest

from centripush.design.input.case import bundled_case, load_case
from centripush.models.parameters import Case, replace_dotted
from centripush.models.periodic import SteadyStateModel
from centripush.problems.compliance import optimise_compliance, with_design
from centripush.problems.sensitivity import (
    FRICTION_CALIBRATION_WIDTH,
    SENSITIVE_METRICS,
    design_sensitivities,
    friction_range,
    mass_range,
)

RTOL = 1e-4
STEP = 1e-4  # relative step of the central differences


@pytest.fixture(scope="module")
def worked() -> tuple[Case, dict[str, float]]:
    case = load_case(bundled_case("worked-example"))
    return case, dict(optimise_compliance(case).design)


def _metrics(model: SteadyStateModel, case: Case) -> dict[str, float]:
    res = model.for_case(case).last
    assert res is not None and res.ok, res
    return {m: float(getattr(res, m)) for m in SENSITIVE_METRICS}


def _perturbations(case: Case, name: str, h: float) -> tuple[Case, Case, float]:
    """(case at x − h·x, case at x + h·x, the step in the parameter's unit)."""
    p, a = case.platform, case.actuator
    if name in ("stiffness", "damping", "speed"):
        key = {"stiffness": "manipulator.stiffness", "damping": "manipulator.damping",
               "speed": "actuator.speed"}[name]  # fmt: skip
        x = {"stiffness": case.manipulator.stiffness, "damping": case.manipulator.damping,
             "speed": a.speed}[name]  # fmt: skip
        return (replace_dotted(case, {key: x * (1 - h)}),
                replace_dotted(case, {key: x * (1 + h)}), x * h)  # fmt: skip
    if name == "mass":
        d = p.mass * h
        return (replace_dotted(case, {"platform.mass": p.mass - d}),
                replace_dotted(case, {"platform.mass": p.mass + d}), d)  # fmt: skip
    if name == "unbalance":  # m_e r through r: M_t unchanged
        d = a.eccentricity * h
        return (replace_dotted(case, {"actuator.eccentricity": a.eccentricity - d}),
                replace_dotted(case, {"actuator.eccentricity": a.eccentricity + d}),
                a.eccentric_mass * d)  # fmt: skip
    if name in ("friction", "friction_tied"):
        d = p.friction * h
        return (replace(case, platform=replace(p, friction=p.friction - d)),
                replace(case, platform=replace(p, friction=p.friction + d)), d)  # fmt: skip
    assert name == "friction_static"
    d = p.mu_s * h
    return (replace(case, platform=replace(p, friction_static=p.mu_s - d)),
            replace(case, platform=replace(p, friction_static=p.mu_s + d)), d)  # fmt: skip


def _check(case: Case, design: dict[str, float]) -> None:
    sens = design_sensitivities(case, design)
    chosen = with_design(case, design)
    model = SteadyStateModel(chosen)
    nominal = _metrics(model, chosen)
    tied = case.platform.friction_static is None
    for name in sens.derivatives["mean_force"]:
        if tied and name in ("friction", "friction_static"):
            continue  # μ alone or μ_s alone would cross μ_s = μ: see the separate case
        minus, plus, dx = _perturbations(chosen, name, STEP)
        lo, hi = _metrics(model, minus), _metrics(model, plus)
        value = sens.values.get(name, sens.values["friction"])
        for metric in SENSITIVE_METRICS:
            fd = (hi[metric] - lo[metric]) / (2 * dx)
            d = sens.derivatives[metric][name]
            atol = 1e-6 * abs(nominal[metric]) / abs(value)
            e = abs(fd - d) / (atol + RTOL * abs(d))
            assert e < 1.0, (name, metric, d, fd)


def test_sensitivities_match_central_differences_tied_friction(
    worked: tuple[Case, dict[str, float]],
) -> None:
    case, design = worked
    assert case.platform.friction_static is None
    _check(case, design)


def test_sensitivities_match_central_differences_separate_static_friction(
    worked: tuple[Case, dict[str, float]],
) -> None:
    case, design = worked
    case = replace(case, platform=replace(case.platform, friction_static=0.43))
    sens = design_sensitivities(case, design)
    assert "friction_tied" not in sens.derivatives["mean_force"]
    _check(case, design)


def test_mean_force_sensitivity_to_friction_matches_the_model_contract(
    worked: tuple[Case, dict[str, float]],
) -> None:
    """docs/model.md §10: dF̄/dμ ≈ −0.21 N per unit μ on the worked example."""
    case, design = worked
    sens = design_sensitivities(case, design)
    assert sens.derivatives["mean_force"]["friction_tied"] == pytest.approx(-0.21, rel=0.03)
    # the tied derivative is the sum of the separate ones
    d = sens.derivatives["time_constant"]
    assert d["friction_tied"] == pytest.approx(d["friction"] + d["friction_static"], rel=1e-12)


def test_friction_range_edges_meet_and_fail_the_requirements(
    worked: tuple[Case, dict[str, float]],
) -> None:
    """Just inside each edge the band and τ hold (direct solve); just outside, the
    named row fails; the symmetric Δμ is the nearer edge."""
    case, design = worked
    fr = friction_range(case, design)
    req = case.requirements
    target = req.mean_force
    assert target is not None and req.time_constant_max is not None
    assert fr.low < fr.nominal <= fr.high
    assert fr.delta == min(fr.nominal - fr.low, fr.high - fr.nominal)

    def solve(mu: float) -> tuple[float, float]:
        res = SteadyStateModel(with_design(replace_dotted(case, {"platform.friction": mu}),
                                           design)).last  # fmt: skip
        assert res is not None and res.ok
        return float(res.mean_force), float(res.time_constant)

    tol = req.mean_force_tolerance
    f_lo, tau_lo = solve(fr.low + 1e-6)
    assert f_lo <= target * (1 + tol) and tau_lo <= req.time_constant_max * (1 + 1e-6)
    f_out, _ = solve(fr.low - 1e-4)
    assert fr.binding_low == "mean_force_high" and f_out > target * (1 + tol)
    _, tau_out = solve(fr.high + 1e-4)
    f_hi, _ = solve(fr.high + 1e-4)
    failed_tau = tau_out > req.time_constant_max * (1 + 1e-6)
    failed_band = f_hi < target * (1 - tol)
    assert failed_tau or failed_band
    assert fr.binding_high == ("time_constant" if failed_tau else "mean_force_low")
    assert math.isfinite(fr.delta)


def test_mass_range_edges_meet_and_fail_the_requirements(
    worked: tuple[Case, dict[str, float]],
) -> None:
    """The search of friction_range over the platform mass: just inside each edge the
    band and τ hold (direct solve), just outside the named row fails."""
    case, design = worked
    mr = mass_range(case, design)
    assert mr.key == "platform.mass" and mr.met and mr.low < mr.nominal == case.platform.mass
    req = case.requirements
    assert req.mean_force is not None and req.time_constant_max is not None
    tol, tau_max = req.mean_force_tolerance, req.time_constant_max * (1 + 1e-6)
    low, high = req.mean_force * (1 - tol), req.mean_force * (1 + tol)

    def rows(mass: float) -> dict[str, bool]:
        """Which rows fail at ``mass``."""
        res = SteadyStateModel(with_design(replace_dotted(case, {"platform.mass": mass}),
                                           design)).last  # fmt: skip
        assert res is not None and res.ok
        f, tau = float(res.mean_force), float(res.time_constant)
        return {
            "mean_force_low": f < low,
            "mean_force_high": f > high,
            "time_constant": tau > tau_max,
        }

    h = 1e-5 * mr.nominal
    assert not any(rows(mr.low + h).values()) and not any(rows(mr.high - h).values())
    assert rows(mr.low - 10 * h)[str(mr.binding_low)]
    assert rows(mr.high + 10 * h)[str(mr.binding_high)]


def test_fragile_note_follows_the_calibration_width(worked: tuple[Case, dict[str, float]]) -> None:
    """At the worked example's design: a band narrowed to 4.5 % is fragile and points to
    robust design; missed at the design's own μ it says so; a 30 % band without the τ
    bound covers μ ± 0.01 and carries no pointer."""
    from centripush.design.reporting.robust_sections import fragility_text

    case, design = worked
    pointer = "consider a robust design (docs/robust-design.md)"
    cases = {
        "narrow": case.with_values(requirements__mean_force_tolerance=0.045),
        "missed": case.with_values(requirements__mean_force_tolerance=0.01),
        "wide": case.with_values(
            requirements__mean_force_tolerance=0.3, requirements__time_constant_max=1.0
        ),
    }
    s = {name: design_sensitivities(c, design) for name, c in cases.items()}
    texts = {name: fragility_text(s[name], cases[name].requirements) for name in cases}
    narrow = s["narrow"].friction
    assert s["narrow"].fragile and narrow.met and narrow.delta < FRICTION_CALIBRATION_WIDTH / 2
    assert f"μ in [{narrow.low:.3f}, {narrow.high:.3f}]" in texts["narrow"]
    assert "Fragile: a tilt test calibrates μ to about ± 0.01" in texts["narrow"]
    assert pointer in texts["narrow"]
    missed = s["missed"].friction
    assert s["missed"].fragile and not missed.met and missed.width == 0.0
    assert texts["missed"].startswith("Fragile: with k, b, ω unchanged the periodic model misses")
    assert pointer in texts["missed"]
    wide = s["wide"].friction
    assert not s["wide"].fragile and wide.delta >= FRICTION_CALIBRATION_WIDTH / 2
    assert "Fragile" not in texts["wide"] and pointer not in texts["wide"]
    assert "That covers μ = 0.4 ± 0.01, what a tilt test calibrates." in texts["wide"]
    assert "(50 mN ± 30 %) and τ ≤ 1000 ms for μ in" in texts["wide"]


def test_a_derivative_at_rounding_level_is_zero_and_no_tau_has_no_tau_column(
    worked: tuple[Case, dict[str, float]],
) -> None:
    """At the worked example's design (μ_s = μ = 0.4) F̄ grows only quadratically with μ_s
    above μ: one-sided slopes over h = 4e-4 and 4e-5 fall tenfold with h, so dF̄/dμ_s is
    0, and it is reported as exactly 0 (the model gave 1e-14 N of rounding noise).  A
    needle that settles within one period (k = 5198.7 N/m at 905.8 rad/s, τ null) has no τ
    to differentiate: its τ column is NaN (null in the JSON), the others are numbers."""
    case, design = worked
    sens = design_sensitivities(case, design)
    chosen = with_design(case, design)
    model = SteadyStateModel(chosen)
    base = _metrics(model, chosen)["mean_force"]

    def slope(h: float) -> float:
        up = replace(chosen, platform=replace(chosen.platform, friction_static=0.4 + h))
        return (_metrics(model, up)["mean_force"] - base) / h

    coarse, fine = slope(4e-4), slope(4e-5)
    assert abs(coarse) < 2e-3 * abs(sens.derivatives["mean_force"]["friction"])
    assert abs(fine) < 0.2 * abs(coarse)  # → 0 with h: the derivative at μ_s = μ is 0
    assert sens.derivatives["mean_force"]["friction_static"] == 0.0
    assert sens.derivatives["mean_force"]["friction"] != 0.0
    stiff = {**design, "stiffness": 5198.7, "speed": 905.8}
    res = SteadyStateModel(with_design(case, stiff)).last
    assert res is not None and res.ok and res.time_constant is None
    quick = design_sensitivities(case, stiff)
    assert all(math.isnan(d) for d in quick.derivatives["time_constant"].values())
    assert all(math.isfinite(d) for d in quick.derivatives["mean_force"].values())
