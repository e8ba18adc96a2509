"""The compliance optimiser: optimum against a dense scan, infeasibility, CLI."""

from __future__ import annotations

import json
import math
from dataclasses import replace

import numpy as np
import pytest

from centripush.design.cli import main
from centripush.design.input.case import bundled_case, load_case
from centripush.models.periodic import steady_state_function
from centripush.problems.compliance import optimise_compliance, speed_window
from centripush.problems.requirements import VERIFICATION_SHARE


@pytest.fixture(scope="module")
def worked():
    return load_case(bundled_case("worked-example"))


@pytest.fixture(scope="module")
def worked_result(worked):
    return optimise_compliance(worked)


def test_worked_example_is_optimal_with_tau_active(worked, worked_result):
    res = worked_result
    assert res.status == "optimal", res.message
    req = worked.requirements
    p = res.predicted
    band = (1 - VERIFICATION_SHARE) * req.mean_force_tolerance
    assert abs(p.mean_force / req.mean_force - 1) <= band * (1 + 1e-6)
    # ripple falls with k and tau rises as k falls: the time-constant bound must bind
    assert p.time_constant == pytest.approx(req.time_constant_max, rel=1e-4)
    assert "time_constant" in res.binding
    assert p.min_force > 0.0


@pytest.mark.slow
def test_optimum_beats_a_dense_scan_of_the_periodic_model(worked, worked_result):
    """No feasible point of a dense (k, b) grid, each at the speed that puts the mean
    force on the lower edge of the optimiser's band (where the ripple at fixed (k, b)
    is least), has a smaller ripple than the optimum; a second, 0.5 %-spaced k grid
    around the grid's best gets within 2 % of it (so the comparison has teeth)."""
    from centripush.problems.compliance import speed_for_force

    req = worked.requirements
    model = steady_state_function(worked)
    window = speed_window(worked)
    band = (1 - VERIFICATION_SHARE) * req.mean_force_tolerance
    aim = req.mean_force * (1 - band) * (1 + 1e-7)

    def score(k, b):
        _, r, hit = speed_for_force(model, float(k), float(b), aim, window, None, rel_tol=1e-8)
        if not hit or r.status != "ok":
            return math.inf
        if r.time_constant is None or r.time_constant > req.time_constant_max:
            return math.inf
        return r.ripple if r.min_force > 0 else math.inf

    grid = {
        (k, b): score(k, b)
        for k in np.geomspace(*worked.bounds.stiffness, 41)
        for b in np.geomspace(*worked.bounds.damping, 7)
    }
    (k0, b0), best = min(grid.items(), key=lambda kv: kv[1])
    assert math.isfinite(best)
    fine = min(score(k, b0) for k in np.geomspace(k0 / 1.15, k0 * 1.15, 57))
    opt = worked_result.predicted.ripple
    assert opt <= min(best, fine) * (1 + 1e-6)
    assert fine <= opt * 1.02


def test_target_above_platform_capability_is_infeasible(worked):
    case = replace(worked, requirements=replace(worked.requirements, mean_force=1.0))
    res = optimise_compliance(case)
    assert res.status == "infeasible"
    assert res.binding == ("requirements.mean_force",)
    # what is reachable is stated: below the blocking force at the top of the window
    assert 0 < res.reachable["mean_force_max"] < 0.5
    assert "mN" in res.message


def test_time_constant_too_short_is_infeasible(worked):
    # springs up to 300 N/m build the 50 mN push up over 0.17 s at best: 20 ms (about
    # three periods) is out of reach
    case = replace(
        worked,
        requirements=replace(worked.requirements, time_constant_max=0.02),
        bounds=replace(worked.bounds, stiffness=(20.0, 300.0)),
    )
    res = optimise_compliance(case)
    assert res.status == "infeasible"
    assert res.binding == ("requirements.time_constant_max",)
    assert res.reachable["time_constant_min_at_target"] > 0.02


def test_a_design_that_settles_within_one_period_meets_any_time_constant(worked):
    # docs/model.md §4: a push whose centred mean reaches 63.2 % within the first period
    # has no τ and meets the τ requirement, even one shorter than the period (1 ms here,
    # T about 6 ms): the stiffest spring settles that fast, and its τ row says why
    case = replace(worked, requirements=replace(worked.requirements, time_constant_max=1e-3))
    res = optimise_compliance(case)
    assert res.status == "optimal"
    p = res.predicted
    period = 2 * math.pi / res.design["speed"]
    assert p.time_constant is None and p.time_constant_below == pytest.approx(period)
    (row,) = [c for c in res.constraints if c.name == "time_constant"]
    assert row.margin >= 0.0 and "settles within one period" in row.note


def test_empty_speed_window_is_infeasible(worked):
    # the free platform does not move below its motion-onset speed (found from the
    # dynamics, above the slip-onset bound of TRO 2008 eq. 7): a window below it is empty
    onset = speed_window(worked).motion_onset
    case = replace(worked, bounds=replace(worked.bounds, speed=(720.0, 0.95 * onset)))
    case = replace(case, actuator=replace(case.actuator, speed=720.0))
    res = optimise_compliance(case)
    assert res.status == "infeasible"
    assert res.binding == ("speed window",)


def test_optimise_cli_json_and_exit_status(tmp_path, capsys):
    text = bundled_case("worked-example").read_text()
    bad = tmp_path / "too-much.toml"
    bad.write_text(text.replace("mean_force = 0.05 ", "mean_force = 2.0 "))
    status = main(["optimise", str(bad), "--json"])
    out = json.loads(capsys.readouterr().out)
    assert status == 1
    assert out["status"] == "infeasible"
    assert out["verified_ok"] is False
    for key in ("status", "design", "predicted", "verified", "verified_ok"):
        assert key in out


def test_target_below_what_the_speed_window_allows_is_infeasible(worked):
    """Low targets need speeds near motion onset; the window starts at onset_margin x
    motion onset, where the mean force is about 1 mN on this platform.  A 0.5 mN target
    is infeasible, named as a mean-force requirement with the window's edge explained,
    and the hybrid simulator agrees that a design at the window's low edge pushes more
    than the band allows."""
    from centripush.models.hybrid import simulate
    from centripush.problems.verification import static_push_case, with_design

    case = replace(
        worked,
        requirements=replace(worked.requirements, mean_force=5e-4, time_constant_max=1.0),
    )
    res = optimise_compliance(case)
    assert res.status == "infeasible"
    assert res.binding == ("requirements.mean_force",)
    assert "motion onset" in res.message
    low = res.reachable["mean_force_min"]
    assert low > 5e-4 * 1.05
    w = speed_window(case).low
    sim = simulate(
        static_push_case(with_design(case, {"stiffness": 200.0, "damping": 0.005, "speed": w})),
        record=False,
    )
    assert sim.steady is not None
    # the scan's minimum is a minimum over designs, so one design's simulated force is
    # not below it (to the model's agreement with the simulator, 1e-3)
    assert sim.steady.mean_force >= low * (1 - 1e-3)
    assert sim.steady.mean_force > 5e-4 * 1.05


def test_movable_object_verification_runs_and_obeys_momentum_balance(worked):
    """The movable-object run of verify_design: a 1 g object on mu_o = 0.4 is pushed
    along; over the steady window the mean contact force equals the mean friction on the
    object, which cannot exceed mu_o m_o g (Coulomb), so 0 < F_mean <= mu_o m_o g."""
    from centripush.models.parameters import G
    from centripush.problems.verification import verify_design

    case = replace(worked, object=replace(worked.object, fixed=False))
    design = {"stiffness": 270.0, "damping": 0.005, "speed": 987.24}
    ver = verify_design(case, design)
    assert ver.movable is not None and ver.notes
    mov = ver.movable
    assert mov.status == "ok"
    assert mov.object_displacement > 0.0
    assert mov.steady is not None
    limit = case.object.friction * case.object.mass * G
    assert 0.0 < mov.steady.mean_force <= limit * (1 + 1e-6)
    # the static-object verification is unchanged by the movable run
    assert {c.name for c in ver.checks} >= {"mean force", "time constant"}


@pytest.mark.slow
def test_feasible_target_near_motion_onset_is_verified(worked):
    """1.2 mN needs a speed within a fraction of a per cent of the window's low edge;
    the main job finds it and the hybrid simulation verifies it (tau calibrated: the
    periodic model's tau is about 4 % short so close to onset)."""
    from centripush.problems.workflow.main_job import design_case

    case = replace(
        worked,
        requirements=replace(worked.requirements, mean_force=1.2e-3, time_constant_max=1.0),
    )
    out = design_case(case)
    assert out.compliance.ok, out.compliance.message
    assert out.verification is not None and out.verification.ok, out.verification.checks
    assert out.compliance.design["speed"] < 1.01 * speed_window(case).low


@pytest.mark.slow
@pytest.mark.parametrize(("force", "tau"), [(0.08, 0.3), (0.015, 0.1)])
def test_main_job_matches_a_brute_force_search_scored_by_simulation(worked, force, tau):
    """Issue 5 acceptance on two points of the sweep (all of it in
    benchmarks/bench_compliance.py): verified_ok, and the verified ripple within 2 % of
    the best design a brute-force (k, b, ω) search finds when every point is scored by
    the hybrid simulator against the same requirements."""
    from oracles import BruteForceSearch

    from centripush.problems.workflow.main_job import design_case

    case = replace(
        worked, requirements=replace(worked.requirements, mean_force=force, time_constant_max=tau)
    )
    out = design_case(case)
    assert out.verification is not None and out.verification.ok
    ripple = out.verification.static.steady.ripple
    search = BruteForceSearch(case, k_points=8, b_points=2, prune_tau=2.0 * tau)
    best = search.best(tau)
    assert best is not None
    assert ripple <= best.ripple * 1.02
    # and the brute force is not an easy target: it gets within 2 % of the optimiser
    assert best.ripple <= ripple * 1.02


@pytest.mark.parametrize(
    "design",
    [
        {"stiffness": 271.3, "damping": 0.005, "speed": 987.24},
        {"stiffness": 2000.0, "damping": 0.3, "speed": 950.0},
    ],
)
def test_rms_ripple_is_exact_and_matches_the_hybrid_trace(worked, design):
    """The RMS ripple reconstructed from the periodic orbit converges to round-off in
    the quadrature order, and agrees with the RMS of the hybrid simulation's steady
    window (trapezoidal rule on its ~100 samples per period: error ~1e-4 relative)."""
    from oracles import rms_ripple

    from centripush.models.hybrid import simulate
    from centripush.problems.verification import static_push_case, with_design

    model = steady_state_function(worked)
    res = model.solve(design["stiffness"], design["damping"], design["speed"])
    assert res.status == "ok"
    coarse = rms_ripple(worked, design, res, nodes=16)
    fine = rms_ripple(worked, design, res, nodes=96)
    assert coarse == pytest.approx(fine, rel=1e-10)
    # the CasADi model's own RMS output (the "rms_ripple" objective) is the same number
    assert res.rms_ripple == pytest.approx(fine, rel=1e-10)
    # a sinusoid has RMS = p-p / sqrt(8); the force is close to one, not equal
    assert 0.8 < fine / (res.ripple / math.sqrt(8)) < 1.25
    sim = simulate(static_push_case(with_design(worked, design)), record=True)
    t, f = np.asarray(sim.t), np.asarray(sim.contact_force)
    sel = t >= t[-1] - 20 * 2 * math.pi / design["speed"]
    span = t[sel][-1] - t[sel][0]
    mean = np.trapezoid(f[sel], t[sel]) / span
    rms_sim = math.sqrt(np.trapezoid((f[sel] - mean) ** 2, t[sel]) / span)
    assert fine == pytest.approx(rms_sim, rel=1e-3)


def test_rms_objective_minimises_the_rms_ripple(worked, worked_result):
    """Each objective's optimum is best in its own measure: the RMS design has no
    larger RMS ripple than the peak-to-peak design, and no smaller peak-to-peak ripple
    (both meet the same constraints)."""
    rms_case = replace(worked, requirements=replace(worked.requirements, objective="rms_ripple"))
    res = optimise_compliance(rms_case)
    assert res.status == "optimal", res.message
    p2p = worked_result.predicted
    r = res.predicted
    assert r.rms_ripple <= p2p.rms_ripple * (1 + 1e-6)
    assert r.ripple >= p2p.ripple * (1 - 1e-6)
    band = (1 - VERIFICATION_SHARE) * worked.requirements.mean_force_tolerance
    assert abs(r.mean_force / worked.requirements.mean_force - 1) <= band * (1 + 1e-6)
    assert r.time_constant <= worked.requirements.time_constant_max * (1 + 1e-6)


@pytest.mark.slow
def test_main_job_lands_the_simulated_tau_on_its_bound(worked):
    """The periodic model's tau is an averaged prediction, within about 1 % of the
    simulated one here; the main job calibrates its internal bound so that the
    *simulated* tau (the hybrid run, docs/model.md §4) ends just inside tau_max: neither
    violated nor given away (a conservative bound costs ripple)."""
    from centripush.problems.workflow.main_job import TAU_ACCEPT, design_case

    out = design_case(worked, joint_design=False)
    ver = out.verification
    assert ver is not None and ver.ok
    tau_max = worked.requirements.time_constant_max
    assert (1 - TAU_ACCEPT) * tau_max <= ver.static.time_constant <= tau_max
    # the verified ripple is the periodic prediction of the same design (exact orbit)
    assert ver.static.steady.ripple == pytest.approx(out.compliance.predicted.ripple, rel=2e-3)


def test_calibrated_tau_bound_rule():
    """The one τ calibration rule of both workflows, by hand: (1 − TAU_AIM) τ_max times
    the smallest τ_pred / τ_sim of the points too slow, or active and wasteful."""
    from centripush.problems.workflow.outcome import TAU_ACCEPT, TAU_AIM, calibrated_tau_bound

    aim = 1 - TAU_AIM
    # too slow: simulated 0.21 s against 0.2 s, predicted at the bound
    assert calibrated_tau_bound(0.2, 0.2, [(0.2, 0.21)]) == pytest.approx(aim * 0.2 * 0.2 / 0.21)
    # active and wasteful (simulated 5 % under τ_max): relaxed; inactive: left alone
    wasteful = 0.2 * (1 - 5 * TAU_ACCEPT)
    assert calibrated_tau_bound(0.2, 0.19, [(0.19, wasteful)]) == pytest.approx(
        aim * 0.2 * 0.19 / wasteful
    )
    assert calibrated_tau_bound(0.2, 0.19, [(0.15, wasteful)]) is None
    # close enough, missing τ: nothing asked; several points: the smallest ratio
    assert calibrated_tau_bound(0.2, 0.2, [(0.2, 0.2 * (1 - TAU_ACCEPT / 2)), (None, 0.3)]) is None
    both = calibrated_tau_bound(0.2, 0.2, [(0.2, 0.21), (0.2, 0.22)])
    assert both == pytest.approx(aim * 0.2 * 0.2 / 0.22)
