"""The compliance optimiser (issue 5): optimum against a dense scan, infeasibility, CLI."""

from __future__ import annotations

import json
import math
from dataclasses import replace

import numpy as np
import pytest

from design.case import bundled_case, load_case
from design.cli import main
from models.periodic import steady_state_function
from problems.compliance import (
    VERIFICATION_SHARE,
    optimise_compliance,
    speed_window,
)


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
    """No feasible point of a dense (k, b) grid, each at the speed that gives the target
    force, has a smaller ripple than the optimum (the grid's best is within 2 %)."""
    req = worked.requirements
    model = steady_state_function(worked)
    window = speed_window(worked)
    band = (1 - VERIFICATION_SHARE) * req.mean_force_tolerance
    best = math.inf
    ks = np.geomspace(*worked.bounds.stiffness, 41)
    bs = np.geomspace(*worked.bounds.damping, 7)
    for k in ks:
        for b in bs:
            # at fixed (k, b) the ripple is smallest at the lowest admissible force:
            # scan the speed finely across the force band
            for w in np.linspace(window.low, window.high, 121):
                r = model.solve(float(k), float(b), float(w))
                if r.status != "ok":
                    continue
                if abs(r.mean_force / req.mean_force - 1) > band:
                    continue
                if r.time_constant > req.time_constant_max or r.min_force <= 0:
                    continue
                best = min(best, r.ripple)
    assert math.isfinite(best)
    opt = worked_result.predicted.ripple
    assert opt <= best * (1 + 1e-6)
    assert best <= opt * 1.02 or best == pytest.approx(opt, rel=0.02)


def test_target_above_platform_capability_is_infeasible(worked):
    case = replace(worked, requirements=replace(worked.requirements, mean_force=1.0))
    res = optimise_compliance(case)
    assert res.status == "infeasible"
    assert res.binding == ("requirements.mean_force",)
    # what is reachable is stated: below the blocking force at the top of the window
    assert 0 < res.reachable["mean_force_max"] < 0.5
    assert "mN" in res.message


def test_time_constant_too_short_is_infeasible(worked):
    case = replace(worked, requirements=replace(worked.requirements, time_constant_max=1e-3))
    res = optimise_compliance(case)
    assert res.status == "infeasible"
    assert res.binding == ("requirements.time_constant_max",)
    assert res.reachable["time_constant_min_at_target"] > 1e-3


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
