"""Planar dynamics against the 1-D hybrid simulator, symmetry, energy, tipping (§12)."""

from __future__ import annotations

import json
import math
import subprocess
import sys
from functools import cache

import numpy as np
import pytest
from planar_cases import mirrored, one_d, planar

from centripush.design.input.planar_case import bundled_planar_case
from centripush.models import hybrid
from centripush.models.planar import PlanarResult, PlanarStatus, simulate_planar
from centripush.models.planar.energy import energy_balance


@cache
def _free_reference() -> float:
    return hybrid.free_velocity(one_d())


@cache
def _free(spp: int) -> PlanarResult:
    return simulate_planar(planar(push=False), 0.5, steps_per_period=spp)


def test_reduction_free_velocity() -> None:
    # symmetric case: two equal motors mirrored about x, in phase, symmetric supports
    ref = _free_reference()
    m = _free(200).metrics
    assert m is not None
    assert m.velocity_forward == pytest.approx(ref, rel=2e-3)
    # lateral velocity and yaw stay at rounding level
    assert abs(m.velocity_lateral) < 1e-15 * ref
    assert abs(m.yaw_rate) * 0.03 < 1e-14 * ref


def test_free_velocity_converges_with_the_step() -> None:
    # the order the module docstring states: second order in 1-D phases (transitions
    # refined); errors against the exact event-driven 1-D value
    ref = _free_reference()
    errs = []
    for spp in (50, 100, 200):
        m = _free(spp).metrics
        assert m is not None
        errs.append(abs(m.velocity_forward - ref) / ref)
    assert errs[2] < errs[1] < errs[0]
    assert errs[0] / errs[2] > 16.0  # at least second order over a factor 4 in h


def test_reduction_push_mean_force_ripple_and_time_constant() -> None:
    ref = hybrid.simulate(one_d(), 0.6)
    res = simulate_planar(planar(push=True), 0.6, steps_per_period=400)
    m, s = res.metrics, ref.steady
    assert m is not None and s is not None and m.mean_force is not None
    assert m.mean_force == pytest.approx(s.mean_force, rel=2e-3)
    assert m.ripple == pytest.approx(s.ripple, rel=2e-3)
    assert ref.time_constant is not None
    assert m.time_constant == pytest.approx(ref.time_constant, rel=2e-3)
    assert abs(m.yaw_rate) < 1e-12 and abs(m.velocity_lateral) < 1e-15
    assert m.tip_slide is not None and abs(m.tip_slide) < 1e-15


@pytest.mark.slow
@pytest.mark.parametrize(("left", "right"), [(950.0, 900.0), (900.0, -900.0)])
def test_mirror_flips_lateral_velocity_and_yaw(left: float, right: float) -> None:
    case = planar(push=False, left=left, right=right)
    a = simulate_planar(case, 0.3).metrics
    b = simulate_planar(mirrored(case), 0.3).metrics
    assert a is not None and b is not None
    scale = math.hypot(a.velocity_forward, a.velocity_lateral)
    assert abs(a.yaw_rate) > 1e-6  # it does turn
    assert b.velocity_forward == pytest.approx(a.velocity_forward, abs=1e-9 * scale)
    assert b.velocity_lateral == pytest.approx(-a.velocity_lateral, abs=1e-9 * scale)
    assert b.yaw_rate == pytest.approx(-a.yaw_rate, rel=1e-7)


def test_faster_motor_side_advances() -> None:
    # the left motor (+y) faster: the left side advances, the platform turns right
    left = simulate_planar(planar(push=False, left=950.0, right=900.0), 0.3).metrics
    right = simulate_planar(planar(push=False, left=900.0, right=950.0), 0.3).metrics
    assert left is not None and right is not None
    assert left.yaw_rate < 0 < right.yaw_rate
    assert left.turning_radius is not None and left.turning_radius > 0


@pytest.mark.parametrize(
    "case",
    [
        planar(push=False, left=950.0, right=900.0),
        planar(push=True, tip=(0.02, 0.004, 0.002), tip_friction=0.2),
    ],
    ids=["turning", "off-centre-push"],
)  # fmt: skip
def test_energy_balance_closes(case) -> None:
    res = simulate_planar(case, 0.3, steps_per_period=200)
    assert res.status in ("ok", "not_steady")  # complete (no tipping); 0.3 s may still drift
    e = energy_balance(case, res)
    assert e.dissipated > 0
    assert e.relative_residual < 1e-4
    # and it shrinks with the step (the physical powers, not the scheme's impulses)
    coarse = energy_balance(case, simulate_planar(case, 0.3, steps_per_period=100))
    assert e.relative_residual < coarse.relative_residual


def test_off_centre_needle_yaws_and_slides() -> None:
    case = planar(push=True, tip=(0.02, 0.006, 0.002))
    res = simulate_planar(case, 0.4)
    m = res.metrics
    assert m is not None and m.yaw_drift is not None and m.tip_slide is not None
    assert abs(m.yaw_drift) > 1e-4  # the needle's moment turns the platform
    assert abs(m.tip_slide) > 0


def test_free_platform_tips_past_the_tipping_speed() -> None:
    case = planar(push=False, left=1300.0, right=1300.0, motor_z=0.006)
    res = simulate_planar(case, 0.05)
    assert res.status == PlanarStatus.TIPPING
    assert res.tipping_support in ("a", "b", "c") and res.tipping_time is not None
    assert res.to_dict()["planar"]["tipping"] is True


def test_json_and_figure_of_a_run() -> None:
    res = simulate_planar(planar(push=True, tip=(0.02, 0.004, 0.002)), 0.3)
    d = res.to_dict()
    json.dumps(d, allow_nan=False)
    p = d["planar"]
    assert set(p) >= {"velocity", "yaw_rate", "turning_radius", "support_loads", "tipping",
                      "yaw_drift", "tip_slide"}  # fmt: skip
    assert set(p["velocity"]) == {"forward", "lateral"}
    assert set(p["support_loads"]) == {"a", "b", "c"}
    fig = res.plot()
    for ax in fig.axes:
        assert ax.get_ylabel() and "[" in ax.get_ylabel()
    assert any("[" in ax.get_xlabel() for ax in fig.axes)


def test_a_run_too_short_to_settle_is_not_steady() -> None:
    # the bundled push at 0.3 s: its window mean force still drifts by ~50 % against the
    # window before (the push settles over ~1 s, SETTLE_PUSH), far above STEADY_DRIFT
    from centripush.design.input.planar_case import load_any_case
    from centripush.models.planar import PlanarCase
    from centripush.models.planar.dynamics import STEADY_DRIFT

    case = load_any_case(bundled_planar_case("paper-robot-planar"))
    assert isinstance(case, PlanarCase)
    res = simulate_planar(case, 0.3)
    assert res.status == PlanarStatus.NOT_STEADY and not res.status.ok
    assert res.metrics is not None and res.metrics.drift is not None
    assert res.metrics.drift >= STEADY_DRIFT and "not steady" in res.message
    data = res.to_dict()
    assert data["status"] == "not_steady" and data["time_constant"] is None
    assert data["steady"] is not None  # the last window's, as in 1-D
    assert data["steady_reached"] is False  # as in 1-D: the drift test of the given duration
    assert data["drift"] == res.metrics.drift


def test_a_run_shorter_than_two_windows_is_not_steady() -> None:
    # 0.2 s: the window before reaches back past t = 0 (the platform at rest there, as in
    # 1-D); the push, which settles at 13.8 mN, is at 2.7 mN: not steady, not ok
    from centripush.design.input.planar_case import load_any_case
    from centripush.models.planar import PlanarCase

    case = load_any_case(bundled_planar_case("paper-robot-planar"))
    assert isinstance(case, PlanarCase)
    res = simulate_planar(case, 0.2)
    data = res.to_dict()
    assert res.status == PlanarStatus.NOT_STEADY and not res.status.ok
    assert data["status"] == "not_steady" and data["steady_reached"] is False
    assert data["drift"] is not None and data["drift"] > 0.1
    assert data["time_constant"] is None and data["time_constant_below"] is None
    assert "did not reach steady state" in data["message"]
    assert data["steady"]["mean_force"] < 5e-3


def test_a_push_that_never_touches_says_why_its_push_values_are_null() -> None:
    from dataclasses import replace

    from centripush.design.input.planar_case import load_any_case
    from centripush.models.planar import PlanarCase

    case = load_any_case(bundled_planar_case("paper-robot-planar"))
    assert isinstance(case, PlanarCase)
    far = replace(case, scenario=replace(case.scenario, gap=0.05))
    data = simulate_planar(far, 0.3).to_dict()
    assert data["first_contact_time"] is None and data["steady"] is None
    assert data["status"] == "ok" and data["steady_reached"] is True  # free motion, steady
    assert "the tip never touched the object" in data["message"]
    assert data["planar"]["yaw_drift"] is None and data["time_constant"] is None


@pytest.mark.slow
def test_cli_simulate_and_limits_on_the_bundled_planar_case() -> None:
    path = str(bundled_planar_case("paper-robot-planar"))
    out = subprocess.run(
        [sys.executable, "-m", "centripush.design.cli", "simulate", path, "--duration", "0.3",
         "--json"], capture_output=True, text=True, check=True,
    )  # fmt: skip
    data = json.loads(out.stdout)
    # 0.3 s is too short for the push to settle: a complete run, not steady (exit 0)
    assert data["status"] == "not_steady" and "planar" in data
    assert "warning: not steady" in out.stderr
    out = subprocess.run(
        [sys.executable, "-m", "centripush.design.cli", "limits", path, "--json"],
        capture_output=True, text=True, check=True,
    )  # fmt: skip
    lim = json.loads(out.stdout)
    assert lim["tipping_speed"] > lim["tipping_speed_pushing"] > 900.0


@pytest.mark.slow
def test_cli_planar_duration_too_short_warns_and_a_long_one_is_steady() -> None:
    # mirrors 1-D simulate: not_steady is a complete run (exit 0, a warning on stderr)
    path = str(bundled_planar_case("paper-robot-planar"))
    out = subprocess.run(
        [sys.executable, "-m", "centripush.design.cli", "simulate", path, "--duration", "0.2",
         "--json"], capture_output=True, text=True, check=True,
    )  # fmt: skip
    data = json.loads(out.stdout)
    assert data["status"] == "not_steady" and data["steady_reached"] is False
    assert data["drift"] > 0.1 and data["time_constant"] is None
    assert "centripush: warning: not steady after 200 ms" in out.stderr
    # four times the default run's first length (window + 1.5 s), where the adaptive run
    # settles, given as a duration: steady by the drift test (the push takes seconds)
    from centripush.design.input.planar_case import load_any_case
    from centripush.models.planar import PlanarCase, default_duration

    case = load_any_case(bundled_planar_case("paper-robot-planar"))
    assert isinstance(case, PlanarCase)
    long = simulate_planar(case, 4 * default_duration(case)).to_dict()
    assert long["status"] == "ok" and long["steady_reached"] is True
    assert long["drift"] < 1e-4 and long["time_constant"] > 2 * math.pi / 900.0
    assert long["steady"]["mean_force"] == pytest.approx(13.8e-3, rel=0.01)


@pytest.mark.slow
@pytest.mark.parametrize(
    ("left", "right", "keys"),
    [(950.0, 900.0, ("velocity_forward", "yaw_rate")),
     (900.0, -900.0, ("velocity_lateral",))],
    ids=["turning", "spinning"],
)  # fmt: skip
def test_turning_metrics_converge_with_the_step_at_second_order(
    left: float, right: float, keys: tuple[str, ...]
) -> None:
    # no closed form for a turning platform: the reference is the run at 3200 steps per
    # period, four times finer than the finest run.  The runs cover whole common periods
    # of the motors, so every step size ends at the same instant over the same window;
    # the errors at 200 (the default), 400 and 800 steps fall at about second order
    # (docs/model.md §12: the slip-onset stick test and the turn-angle refinement make the
    # 2-D transitions second order too; single halvings are erratic, coarser steps more
    # so, so the order is the least-squares slope).  The spinning case's yaw rate is left
    # out: 1.3e-7 rad per period, the small remainder of the platform's rocking over a
    # period, whose discretisation error (2e-10 rad per period between 1600 and 3200
    # steps) changes sign with h, so its relative error does not fall steadily
    # (benchmarks/bench_planar.py shows it on the bundled robot, where it does)
    case = planar(push=False, left=left, right=right)
    common = 2 * math.pi / math.gcd(int(left), int(abs(right)))
    duration = common * math.ceil(0.35 / common - 1e-9)
    spps = [200, 400, 800]
    runs = {n: simulate_planar(case, duration, steps_per_period=n).metrics
            for n in [*spps, 3200]}  # fmt: skip
    ref = runs[3200]
    assert ref is not None
    log_h = -np.log(spps)
    for key in keys:
        exact = getattr(ref, key)
        errs = [abs(getattr(runs[n], key) / exact - 1) for n in spps]
        assert np.polyfit(log_h, np.log(errs), 1)[0] > 1.6, (key, errs)
        assert errs[-1] < errs[0] / 8, (key, errs)  # a factor 4 in h: order 1.5 at least
        assert errs[0] < 1e-2, (key, errs)  # the default step's accuracy
