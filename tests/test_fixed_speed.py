"""Robust "fixed" mode on thin feasible sets (problems.fixed_speed, docs/model.md §10).

One ω for μ = 0.40 ± 0.010 with a 6 % band and τ <= 0.25 s: the speeds that hold F̄ in the
optimiser's ±4.8 % band at every scenario form a window of about 1.4 rad/s at 990 rad/s
(0.14 % of ω).  The interval reduction is checked against a brute-force scan of ω with the
periodic model, built independently of it (its own SteadyStateModel per scenario, the
requirement rows of problems.requirements)."""

from __future__ import annotations

import math
from dataclasses import replace
from typing import Any

import numpy as np
import pytest

from centripush.design.input.case import bundled_case, load_case
from centripush.models.parameters import Case, Uncertainty, UncertainValue, replace_dotted
from centripush.models.periodic import SteadyStateModel, steady_state_function
from centripush.problems.compliance import FEASIBILITY_TOLERANCE, speed_window
from centripush.problems.fixed_speed import speed_interval
from centripush.problems.requirements import metric_rows, optimiser_tolerance, speed_rows
from centripush.problems.robust import candidate_scenarios, optimise_robust
from centripush.problems.robust.scenarios import build_scenario
from centripush.problems.workflow.main_job import design_case

WORKED = bundled_case("worked-example")


def thin_case(
    half_width: float, *, mean_force: float = 0.05, tolerance: float = 0.06, tau: float = 0.25
) -> Case:
    """The worked example with one ω for μ = 0.40 ± ``half_width`` (robust = "fixed")."""
    case = load_case(WORKED)
    req = replace(case.requirements, mean_force=mean_force, mean_force_tolerance=tolerance,
                  time_constant_max=tau, robust="fixed")  # fmt: skip
    mu = UncertainValue("platform.friction", "interval", 0.40 - half_width, 0.40 + half_width)
    return replace(case, requirements=req, uncertainty=Uncertainty((mu,)))


def static_friction_case(tolerance: float = 0.0625) -> Case:
    """The worked example with μ = 0.40 and one ω for μ_s anywhere in [0.40, 0.50].

    F̄ falls with μ_s ever faster (at k 221 N/m, b 0.005 N·s/m, ω 991 rad/s: 49.70 mN at
    μ_s = 0.40, 48.4 at 0.45, 44.84 at 0.50), so the speeds that hold the band at both ends
    of the box lie well above the speed that puts the centre's F̄ on the target."""
    case = load_case(WORKED)
    req = replace(case.requirements, mean_force_tolerance=tolerance, time_constant_max=0.25,
                  robust="fixed")  # fmt: skip
    mu_s = UncertainValue("platform.friction_static", "interval", 0.40, 0.50)
    platform = replace(case.platform, friction_static=0.45)
    return replace(case, platform=platform, requirements=req, uncertainty=Uncertainty((mu_s,)))


def brute_force_scan(
    case: Case, k: float, b: float, speeds: np.ndarray, tolerance: float, slack: float = 1e-9
) -> tuple[np.ndarray, np.ndarray]:
    """The ``speeds`` [rad/s] at which (k, b) meets every requirement row at every
    candidate scenario to ``slack`` (relative to each row's scale), and the worst objective
    [N] at each, every scenario solved by its own periodic model (no interval code).  A
    design is feasible to the optimisers' FEASIBILITY_TOLERANCE: an optimum on its band
    edge holds the band to that, not to 1e-9."""
    assert case.uncertainty is not None
    met = np.ones(speeds.size, dtype=bool)
    worst = np.zeros(speeds.size)
    for values in candidate_scenarios(case.uncertainty):
        sc = replace_dotted(case, {**values, "manipulator.stiffness": k,
                                   "manipulator.damping": b,
                                   "actuator.speed": float(speeds[0])})  # fmt: skip
        model = SteadyStateModel(sc)
        window = speed_window(sc)
        for i, w in enumerate(speeds):
            if not met[i]:
                continue
            res = model.solve(k, b, float(w))
            rows = [] if not res.ok else metric_rows(
                sc.requirements, res, time_constant=res.time_constant, tolerance=tolerance
            ) + speed_rows(float(w), window.low, window.high)  # fmt: skip
            met[i] = res.ok and all(r.met(slack) for r in rows)
            if met[i]:
                worst[i] = max(worst[i], float(getattr(res, sc.requirements.objective)))
    return speeds[met], worst[met]


def brute_force_speeds(
    case: Case, k: float, b: float, speeds: np.ndarray, tolerance: float, slack: float = 1e-9
) -> np.ndarray:
    """The speeds of :func:`brute_force_scan` that meet every row."""
    return brute_force_scan(case, k, b, speeds, tolerance, slack)[0]


def _scenarios(case: Case) -> list[Any]:
    assert case.uncertainty is not None
    values = candidate_scenarios(case.uncertainty)
    template = steady_state_function(replace_dotted(case, {**values[0]}))
    return [build_scenario(case, v, template) for v in values]


@pytest.mark.parametrize(
    ("which", "k", "b"),
    [("mu", 221.0, 0.005),  # the band binds at both ends, 1.36 rad/s
     ("mu, tau 0.2498 s", 221.0, 0.005),  # τ (falling with ω) cuts the lower end
     ("mu_s", 230.0, 0.005)],  # about 0.4 rad/s, off the centre's target speed
)  # fmt: skip
def test_speed_interval_matches_a_brute_force_scan(which: str, k: float, b: float) -> None:
    case = {"mu": thin_case(0.010), "mu, tau 0.2498 s": thin_case(0.010, tau=0.2498),
            "mu_s": static_friction_case()}[which]  # fmt: skip
    tol = optimiser_tolerance(case.requirements)
    target = case.requirements.mean_force
    assert target is not None
    iv = speed_interval(_scenarios(case), k, b, target=target, tolerance=tol)
    assert iv.ok and iv.monotone
    assert 0.0 < iv.width < 2e-3 * iv.low  # a window below 0.2 % of ω
    step = 0.01
    grid = np.arange(iv.low - 0.3, iv.high + 0.3, step)
    found = brute_force_speeds(case, k, b, grid, tol)
    assert found.size > 0
    # the brute-force set is one run of the grid, and its ends are the interval's
    assert found.size == round((found[-1] - found[0]) / step) + 1
    assert found[0] == pytest.approx(iv.low, abs=step)
    assert found[-1] == pytest.approx(iv.high, abs=step)
    assert iv.low <= iv.speed <= iv.high


def test_a_band_gap_is_an_empty_interval_with_its_violation() -> None:
    """μ = 0.40 ± 0.015: F̄ moves more over the box than the band allows at any ω, so the
    scenarios' band intervals do not overlap: the interval is empty, its ends are the
    two band edges that cross, and the least violation is positive."""
    case = thin_case(0.015)
    tol = optimiser_tolerance(case.requirements)
    target = case.requirements.mean_force
    assert target is not None
    iv = speed_interval(_scenarios(case), 221.0, 0.005, target=target, tolerance=tol)
    assert not iv.ok and iv.width < 0
    assert iv.binding_low[1] == "mean_force_low" and iv.binding_high[1] == "mean_force_high"
    assert iv.violation > 0 and math.isfinite(iv.violation)
    grid = np.arange(iv.high - 1.0, iv.low + 1.0, 0.02)
    assert brute_force_speeds(case, 221.0, 0.005, grid, tol).size == 0


def test_tau_cut_end_names_the_row() -> None:
    case = thin_case(0.010, tau=0.2498)
    tol = optimiser_tolerance(case.requirements)
    iv = speed_interval(_scenarios(case), 221.0, 0.005, target=0.05, tolerance=tol)
    assert iv.ok
    assert iv.binding_low == (2, "time_constant")  # μ = 0.41: the longest τ
    assert iv.binding_high == (1, "mean_force_high")  # μ = 0.39: the largest F̄


def _work_case(case: Case, result: Any) -> Case:
    """``case`` with the τ bound the robust workflow optimised for (its calibration)."""
    bound = result.diagnostics.get("time_constant_bound", case.requirements.time_constant_max)
    return replace(case, requirements=replace(case.requirements, time_constant_max=bound))


@pytest.mark.slow
@pytest.mark.parametrize("half_width", [0.010, 0.0116])
def test_fixed_mode_designs_a_thin_window_and_every_scenario_verifies(half_width: float) -> None:
    """μ = 0.40 ± 0.010: a window of about 1.4 rad/s at the least damping; ± 0.0116: at
    most 0.06 rad/s (b = 1 N·s/m, 6e-5 of ω), and at the least-ripple design, where the
    damping is as low as keeps a window open, a single speed within the feasibility
    tolerance.  The design's ω lies in the brute-force set of its (k, b), that set is
    below 0.2 % of ω wide, and every scenario verifies in the simulator."""
    case = thin_case(half_width)
    outcome = design_case(case)
    r = outcome.robust
    assert r is not None and r.ok, r.message
    assert r.mode == "fixed" and len({s.speed for s in r.scenarios}) == 1
    assert outcome.to_dict()["verified_ok"] is True
    for s in r.scenarios:
        assert s.verification is not None and s.verification.ok, (s.values, s.verification)
    k, b, w = r.design["stiffness"], r.design["damping"], r.design["speed"]
    work = _work_case(case, r)
    tol = optimiser_tolerance(case.requirements)
    coarse, fine = np.arange(w - 2.0, w + 2.0, 0.01), np.arange(w - 0.05, w + 0.05, 5e-4)
    grid = np.unique(np.concatenate([coarse, fine, [w]]))
    found = brute_force_speeds(work, k, b, grid, tol, slack=FEASIBILITY_TOLERANCE)
    assert found.size > 0 and w in found
    assert found[-1] - found[0] < 2e-3 * w
    assert found[0] > grid[0] and found[-1] < grid[-1]  # the whole set lies in the scan


@pytest.mark.slow
def test_a_band_too_narrow_for_any_design_is_infeasible_with_a_consistent_box() -> None:
    """30 mN, μ = 0.40 ± 0.010: F̄ moves by more than the ±4.8 % band over the box at
    every (k, b) in the bounds (the band intervals are about 3 rad/s apart), so no fixed
    design exists.  The widest feasible box is where the interval reduction says: at its
    scale a design exists, one bisection step (2^-6) wider no (k, b) of a grid has a
    non-empty interval."""
    from centripush.problems.robust import SCALE_STEPS

    case = thin_case(0.010, mean_force=0.03)
    r = optimise_robust(case, with_yield=False)
    assert not r.ok and r.status.value == "infeasible"
    assert r.binding["requirement"] in ("mean_force_low", "mean_force_high")
    assert r.feasible_scale is not None and 0.0 < r.feasible_scale < 1.0
    assert r.feasible_box is not None
    lo, hi = r.feasible_box["platform.friction"]
    narrowed = thin_case(0.5 * (hi - lo), mean_force=0.03)
    fixed = optimise_robust(narrowed, with_yield=False)
    assert fixed.ok, fixed.message
    wider = thin_case(0.010 * (r.feasible_scale + 2.0**-SCALE_STEPS), mean_force=0.03)
    tol = optimiser_tolerance(case.requirements)
    scs = _scenarios(wider)
    assert wider.bounds.stiffness is not None and wider.bounds.damping is not None
    for kk in np.geomspace(*wider.bounds.stiffness, 6):
        for bb in np.geomspace(*wider.bounds.damping, 4):
            iv = speed_interval(scs, float(kk), float(bb), target=0.03, tolerance=tol)
            assert not iv.ok, (kk, bb, iv)


@pytest.mark.parametrize("mu", [0.36, 0.44])
def test_mean_force_rises_with_speed_across_the_window(mu: float) -> None:
    """The premise of the band interval (problems.fixed_speed): on the worked example's
    platform, at every corner of its (k, b) bounds and both ends of the robust example's
    μ box, F̄ of every attached orbit rises with ω across the whole speed window, and the
    model's exact dF̄/dω is positive there."""
    case = replace_dotted(load_case(WORKED), {"platform.friction": mu})
    window = speed_window(case)
    assert case.bounds.stiffness is not None and case.bounds.damping is not None
    speeds = np.linspace(window.low, window.high, 40)
    for k in case.bounds.stiffness:
        for b in case.bounds.damping:
            model = SteadyStateModel(replace_dotted(case, {"manipulator.stiffness": k,
                                                           "manipulator.damping": b}))  # fmt: skip
            forces, slopes = [], []
            for w in speeds:
                res = model.solve(k, b, float(w))
                if res.ok:
                    assert res.mean_force is not None
                    forces.append(res.mean_force)
                    slopes.append(res.derivatives["mean_force"]["omega"])
            assert len(forces) > 20, (k, b)  # attached over most of the window
            assert np.all(np.diff(forces) > 0), (k, b)
            assert min(slopes) > 0, (k, b)


@pytest.mark.slow
def test_fixed_mode_off_centre_window_is_not_worse_than_brute_force() -> None:
    """μ_s in [0.40, 0.50]: the speed that puts the centre's F̄ on the target lies outside
    every window of good (k, b), about 0.4 rad/s wide (0.04 % of ω).  The design's worst
    ripple is not above that of the best speed a brute-force scan finds at k = 230 N/m,
    b = 0.005 N·s/m (a feasible point of the same problem); its ω lies in the brute-force
    set of its (k, b), below 0.2 % of ω wide; every scenario verifies in the simulator."""
    case = static_friction_case()
    tol = optimiser_tolerance(case.requirements)
    r = optimise_robust(case, with_yield=False)
    assert r.ok and r.mode == "fixed", r.message
    grid = np.arange(995.0, 999.0, 0.01)
    speeds, worst = brute_force_scan(case, 230.0, 0.005, grid, tol)
    assert 0 < speeds.size < 0.002 * 997.0 / 0.01  # a thin but sampled window
    assert r.worst_objective is not None
    assert r.worst_objective <= float(worst.min()) * (1 + 1e-3)
    outcome = design_case(case)
    got = outcome.robust
    assert got is not None and got.ok, got
    assert outcome.to_dict()["verified_ok"] is True
    for s in got.scenarios:
        assert s.verification is not None and s.verification.ok, (s.values, s.verification)
    k, b, w = got.design["stiffness"], got.design["damping"], got.design["speed"]
    coarse, fine = np.arange(w - 2.0, w + 2.0, 0.01), np.arange(w - 0.05, w + 0.05, 5e-4)
    around = np.unique(np.concatenate([coarse, fine, [w]]))
    found = brute_force_speeds(_work_case(case, got), k, b, around, tol, FEASIBILITY_TOLERANCE)
    assert w in found and found[-1] - found[0] < 2e-3 * w
    assert found[0] > around[0] and found[-1] < around[-1]
