"""Robust design (problems.robust, docs/model.md §10): the [uncertainty] table, the
scenarios, the scenario problem against a brute-force grid search, the yield interval."""

from __future__ import annotations

import math
import tomllib
from dataclasses import replace
from typing import Any

import numpy as np
import pytest
from robust_oracle import RobustGridSearch

from centripush.design.input.case import CaseError, bundled_case, case_from_dict, load_case
from centripush.models.parameters import Case, replace_dotted
from centripush.models.periodic import SteadyStateModel
from centripush.problems.compliance import speed_window
from centripush.problems.requirements import metric_rows, optimiser_tolerance, speed_rows
from centripush.problems.robust import (
    RobustResult,
    candidate_scenarios,
    optimise_robust,
    robust_mode,
    wilson_interval,
    yield_estimate,
)

ROBUST = bundled_case("worked-example-robust")


def _data() -> dict[str, Any]:
    return tomllib.loads(ROBUST.read_text(encoding="utf-8"))


# -- the case file ---------------------------------------------------------------------
def test_bundled_robust_case_parses() -> None:
    case = load_case(ROBUST)
    assert case.uncertainty is not None
    (v,) = case.uncertainty.values
    assert (v.key, v.spread, v.box) == ("platform.friction", "interval", (0.36, 0.44))
    assert robust_mode(case) == "retune"
    assert case.requirements.robust_points == 5 and case.requirements.yield_draws == 256


def test_normal_distribution_enters_at_two_std() -> None:
    data = _data()
    data["uncertainty"]["platform.mass"] = {"distribution": "normal", "mean": 0.1, "std": 0.002}
    case = case_from_dict(data, "x.toml")
    assert case.uncertainty is not None
    assert case.uncertainty.values[1].box == pytest.approx((0.096, 0.104))
    cands = candidate_scenarios(case.uncertainty)
    assert cands[0] == pytest.approx({"platform.friction": 0.40, "platform.mass": 0.1})
    assert len(cands) == 5  # centre and 4 corners
    corners = sorted((c["platform.friction"], c["platform.mass"]) for c in cands[1:])
    flat = [x for corner in corners for x in corner]
    assert flat == pytest.approx([0.36, 0.096, 0.36, 0.104, 0.44, 0.096, 0.44, 0.104])


@pytest.mark.parametrize(
    ("entry", "key", "reason"),
    [
        ({"manipulator.stiffness": {"from": 1.0, "to": 2.0}}, "uncertainty.manipulator.stiffness",
         "not an uncertain case key"),
        ({"actuator.speed": {"from": 900.0, "to": 950.0}}, "uncertainty.actuator.speed",
         "not an uncertain case key"),
        ({"platform.friction": {"from": 0.5, "to": 0.4}}, "uncertainty.platform.friction",
         "from > to"),
        ({"platform.friction": {"distribution": "beta", "from": 0.3, "to": 0.4}},
         "uncertainty.platform.friction", "distribution must be"),
        ({"platform.friction": {"distribution": "normal", "mean": 0.4}},
         "uncertainty.platform.friction", "missing std"),
        ({"platform.friction": {"from": 0.3, "to": 0.4, "step": 1}},
         "uncertainty.platform.friction", "unknown field"),
        ({"platform.friction": 0.4}, "uncertainty.platform.friction", "inline table"),
    ],
)  # fmt: skip
def test_bad_uncertainty_entries_name_file_key_and_reason(
    entry: dict[str, Any], key: str, reason: str
) -> None:
    data = _data()
    data["uncertainty"] = entry
    with pytest.raises(CaseError) as err:
        case_from_dict(data, "x.toml")
    assert err.value.key == key and reason in err.value.reason
    assert str(err.value).startswith("x.toml: ")


def test_a_corner_that_is_not_a_valid_case_is_an_error() -> None:
    data = _data()
    data["platform"]["friction_static"] = 0.42  # the corner μ = 0.44 would exceed it
    with pytest.raises(CaseError) as err:
        case_from_dict(data, "x.toml")
    assert err.value.key == "uncertainty" and "not a valid case" in err.value.reason


@pytest.mark.parametrize(
    ("key", "value"), [("robust", "sometimes"), ("robust_points", 0), ("yield_draws", 1.5)]
)
def test_bad_robust_requirement_keys(key: str, value: object) -> None:
    data = _data()
    data["requirements"][key] = value
    with pytest.raises(CaseError) as err:
        case_from_dict(data, "x.toml")
    assert err.value.key == f"requirements.{key}"


# -- the yield interval ----------------------------------------------------------------
def test_wilson_interval_textbook_values() -> None:
    """Wilson score intervals, 95 % (Newcombe, Stat. Med. 17 (1998) 857, Table II):
    0/10 -> [0, 0.2775]; 81/263 -> [0.2553, 0.3662]."""
    assert wilson_interval(0, 10) == pytest.approx((0.0, 0.2775), abs=1e-4)
    assert wilson_interval(81, 263) == pytest.approx((0.2553, 0.3662), abs=1e-4)
    lo, hi = wilson_interval(256, 256)
    assert hi == pytest.approx(1.0) and lo == pytest.approx(1 - 3.8415 / (256 + 3.8415), abs=1e-4)


# -- the scenario problem --------------------------------------------------------------
@pytest.fixture(scope="module")
def robust() -> tuple[Case, RobustResult]:
    case = load_case(ROBUST)
    return case, optimise_robust(case, with_yield=False)


def _scenario_rows_met(case: Case, values: dict[str, float], k: float, b: float, w: float,
                       tolerance: float) -> tuple[bool, Any]:  # fmt: skip
    """Every requirement row at one scenario, on an independently built model."""
    sc = replace_dotted(case, dict(values))
    res = SteadyStateModel(sc).solve(k, b, w)
    if not res.ok:
        return False, res
    window = speed_window(sc)
    rows = metric_rows(
        sc.requirements, res, time_constant=res.time_constant, tolerance=tolerance,
        time_constant_below=res.time_constant_below,
    )  # fmt: skip
    rows += speed_rows(w, window.low, window.high)
    return all(r.met(1e-6) for r in rows), res


def test_robust_design_meets_every_row_at_every_candidate(
    robust: tuple[Case, RobustResult],
) -> None:
    case, r = robust
    assert r.ok, r.message
    assert case.uncertainty is not None
    tol = optimiser_tolerance(case.requirements)
    k, b = r.design["stiffness"], r.design["damping"]
    used = [s.values for s in r.scenarios]
    assert used[0] == pytest.approx({"platform.friction": 0.40})
    for cand in candidate_scenarios(case.uncertainty):  # every candidate is used here
        assert any(u == pytest.approx(cand) for u in used)
    for s in r.scenarios:
        ok, res = _scenario_rows_met(case, s.values, k, b, s.speed, tol)
        assert ok, (s.values, res)
        # the retuning rule: every scenario's ω puts F̄ on the design's retune force
        assert res.mean_force == pytest.approx(r.retune_force, rel=1e-6)
    assert r.worst_objective == max(s.objective for s in r.scenarios)


def test_robust_worst_ripple_matches_brute_force_grid(
    robust: tuple[Case, RobustResult],
) -> None:
    """The optimiser's worst-case ripple is within 2 % of a brute-force robust search
    (tests/robust_oracle.py: grid in k, b and the retune force, ω by bisection) and not
    above it: the grid's feasible best is a feasible point of the same problem."""
    case, r = robust
    grid = RobustGridSearch(case, k_points=10, b_points=2, aim_points=2)
    best = grid.best()
    assert best is not None
    worst = r.worst_objective
    assert worst is not None
    assert worst <= best.worst * (1 + 1e-3)
    assert worst >= best.worst * (1 - 0.02)


@pytest.mark.slow
def test_fixed_mode_over_the_wide_interval_is_infeasible_with_the_widest_box() -> None:
    """One ω for μ in [0.36, 0.44]: F̄ moves by about ±9 % (dF̄/dμ ≈ −0.21 N, docs/model.md
    §10) against the optimiser's ±4 % band, so no fixed design exists; the widest
    feasible box, centred, has the half-width the sensitivity predicts,
    Δμ ≈ 0.04 · 50 mN / 0.21 N ≈ 0.0095 (within the bisection's resolution 2^-6 and the
    band's curvature), and one ω does hold over it."""
    case = load_case(ROBUST)
    case = replace(case, requirements=replace(case.requirements, robust="fixed"))
    r = optimise_robust(case, with_yield=False)
    assert r.mode == "fixed" and not r.ok
    assert r.binding["requirement"] in ("mean_force_low", "mean_force_high")
    assert r.binding["scenario"]["platform.friction"] in (pytest.approx(0.36), pytest.approx(0.44))
    assert r.feasible_box is not None and r.feasible_scale is not None
    lo, hi = r.feasible_box["platform.friction"]
    assert (lo + hi) / 2 == pytest.approx(0.40)
    assert (hi - lo) / 2 == pytest.approx(0.04 * r.feasible_scale)
    assert 0.0095 * 0.6 < (hi - lo) / 2 < 0.0095 * 1.4
    narrowed = replace(
        case,
        uncertainty=replace(
            case.uncertainty, values=(replace(case.uncertainty.values[0], low=lo, high=hi),)
        ),
    )
    fixed = optimise_robust(narrowed, with_yield=False)
    assert fixed.ok, fixed.message
    assert len({s.speed for s in fixed.scenarios}) == 1
    tol = optimiser_tolerance(case.requirements)
    for s in fixed.scenarios:
        ok, res = _scenario_rows_met(narrowed, s.values, fixed.design["stiffness"],
                                     fixed.design["damping"], s.speed, tol)  # fmt: skip
        assert ok, (s.values, res)


def test_yield_counts_draws_meeting_every_requirement(robust: tuple[Case, RobustResult]) -> None:
    case, r = robust
    y = yield_estimate(case, r.design, draws=24, retune_force=r.retune_force)
    assert y.draws == 24 and 0 <= y.met <= 24
    assert y.value == y.met / 24
    assert (y.low, y.high) == pytest.approx(wilson_interval(y.met, 24))
    assert sum(y.failures.values()) == 24 - y.met
    assert y.value > 0.9  # every corner and the centre hold; μ is monotone here
    assert math.isfinite(y.low)


def test_for_case_warm_copy_matches_a_fresh_model() -> None:
    """SteadyStateModel.for_case (the scenarios' warm start) gives the orbit a model built
    from scratch gives, without re-detecting the sequence nearby, and leaves the
    template's warm start alone."""
    case = load_case(ROBUST)
    design = {"manipulator.stiffness": 290.0, "manipulator.damping": 0.005,
              "actuator.speed": 990.0}  # fmt: skip
    centre = replace_dotted(case, design)
    template = SteadyStateModel(centre)
    before = template.structure.x.copy() if template.structure is not None else None
    for mu in (0.36, 0.44):
        sc = replace_dotted(centre, {"platform.friction": mu})
        warm, fresh = template.for_case(sc), SteadyStateModel(sc)
        assert warm.rebuilds == 0
        assert warm.last is not None and fresh.last is not None and warm.last.ok
        for metric in ("mean_force", "ripple", "min_force", "time_constant"):
            assert getattr(warm.last, metric) == pytest.approx(
                getattr(fresh.last, metric), rel=1e-9
            )
    assert template.structure is not None and before is not None
    assert np.array_equal(template.structure.x, before)


# -- the support loads (docs/model.md §2) in every scenario ------------------------------
def _least_loads(sc_case: Case, speed: float, res: Any) -> tuple[float, float]:
    """Both supports' least loads [N] of one scenario's orbit, by the closed form of
    ``models.platform.support_load_minima`` (checked in tests/test_platform.py)."""
    from centripush.models.platform import support_load_minima

    assert sc_case.platform.geometry is not None
    front, rear = support_load_minima(sc_case.platform.geometry, sc_case.total_mass,
                                      sc_case.actuator.unbalance, speed,
                                      force_min=float(res.min_force),
                                      force_max=float(res.max_force))  # fmt: skip
    return float(front), float(rear)


def test_a_robust_design_that_tips_is_not_reported_optimal() -> None:
    """With the needle as high as makes the needle-free robust design's front support
    unload in a scenario, the robust problem must move away from it or say it cannot:
    never "optimal" with a support unloaded (the case of tests/test_tipping_design.py)."""
    from centripush.models.parameters import G, SupportGeometry

    base = load_case(ROBUST)
    base = replace(base, requirements=replace(base.requirements, mean_force=0.08))

    def with_needle(height: float) -> Case:
        geometry = SupportGeometry(support_front=0.02, support_rear=-0.02, motor_height=0.005,
                                   com_height=0.004, needle_height=height)  # fmt: skip
        return replace(base, platform=replace(base.platform, geometry=geometry))

    def at_height(sc_case: Case, like: Case) -> Case:
        return replace(sc_case, platform=replace(sc_case.platform, geometry=like.platform.geometry))

    free = optimise_robust(with_needle(0.0), with_yield=False)
    assert free.ok, free.message
    span = 0.04
    # N_f,min falls by h_n F_max / (x_f − x_r): the height that unloads the first support
    height = min(_least_loads(s.case, s.speed, s.predicted)[0] * span
                 / float(s.predicted.max_force) for s in free.scenarios)  # fmt: skip
    tall = with_needle(1.2 * height)
    weight = tall.total_mass * G
    # the needle-free design at this height unloads a support: the rows must matter
    unloaded = [
        _least_loads(at_height(s.case, tall), s.speed, s.predicted)[0] for s in free.scenarios
    ]
    assert min(unloaded) < -1e-3 * weight
    res = optimise_robust(tall, with_yield=False)
    if res.status.value == "optimal":
        for s in res.scenarios:
            front, rear = _least_loads(s.case, s.speed, s.predicted)
            assert min(front, rear) >= -1e-6 * weight, (s.values, front, rear)
    else:
        assert not res.ok
