"""Physics checks of the hybrid simulator (models.hybrid, MODEL.md §3, §8)."""

from __future__ import annotations

import dataclasses
import itertools
import json
import math

import numpy as np
import pytest

from centripush.design.cli import main
from centripush.design.input.case import bundled_case, load_case
from centripush.models.hybrid import (
    energy_balance,
    free_velocity,
    mean_velocity_under_load,
    motion_onset_speed,
    simulate,
    simulation_json,
)
from centripush.models.parameters import G, ParameterError, replace_dotted
from centripush.models.platform import liftoff_speed, slip_onset_speed


@pytest.fixture(scope="module")
def soft() -> object:
    return load_case(bundled_case("soft-needle-fig14"))


@pytest.fixture(scope="module")
def soft_run(soft):  # type: ignore[no-untyped-def]
    return simulate(soft, 0.3)


@pytest.fixture(scope="module")
def pin_run():  # type: ignore[no-untyped-def]
    case = load_case(bundled_case("stiff-pin-table1"))
    return case, simulate(case, 0.05)


@pytest.fixture(scope="module")
def wall_run():  # type: ignore[no-untyped-def]
    case = load_case(bundled_case("stiff-pin-wall"))
    return case, simulate(case, 0.1)


# -- exact segments against closed forms -----------------------------------------------
def test_first_slip_starts_at_the_closed_form_phase() -> None:
    # stick until F0 sin θ − μ(M_t g + F0 cos θ) = 0: θ = atan μ + asin(μ M_t g / (F0 √(1+μ²)))
    case = load_case(bundled_case("paper-platform"))
    res = simulate(case, 0.01, rtol=1e-13)
    mu, mt, f0, w = (
        case.platform.friction,
        case.total_mass,
        case.force_amplitude,
        case.actuator.speed,
    )
    theta = math.atan(mu) + math.asin(mu * mt * G / (f0 * math.sqrt(1 + mu * mu)))
    first = res.events[0]
    assert first.kind == "platform_unstick+"
    assert first.time == pytest.approx(theta / w, rel=1e-10)


def test_free_slip_velocity_matches_the_analytic_integral() -> None:
    # in slip+ from rest at t1: M_t v = ∫ (F0 sin ωt − μ(M_t g + F0 cos ωt)) dt, closed form;
    # a 1 mm gap keeps the tip off the object
    base = load_case(bundled_case("paper-platform"))
    case = replace_dotted(base, {"scenario.gap": 1e-3})
    res = simulate(case, 0.01)
    mu, mt, f0, w = (
        case.platform.friction,
        case.total_mass,
        case.force_amplitude,
        case.actuator.speed,
    )
    t1 = res.events[0].time
    t2 = next(e.time for e in res.events if e.kind == "platform_stop")
    inside = (res.t > t1) & (res.t < t2)
    t = res.t[inside]
    v_exact = (
        f0 / w * (math.cos(w * t1) - np.cos(w * t))
        - mu * mt * G * (t - t1)
        - mu * f0 / w * (np.sin(w * t) - math.sin(w * t1))
    ) / mt
    assert inside.sum() > 10
    vscale = f0 / (mt * w)
    np.testing.assert_allclose(res.v_platform[inside], v_exact, rtol=0, atol=1e-11 * vscale)


def test_liftoff_is_flagged_at_the_closed_form_instant() -> None:
    # past lift-off N = M_t g + F0 cos ωt first reaches 0 at ωt = acos(−M_t g / F0)
    base = load_case(bundled_case("paper-platform"))
    lift = float(liftoff_speed(base.total_mass, base.actuator.unbalance))
    case = replace_dotted(base, {"actuator.speed": 1.2 * lift})
    res = simulate(case, 0.05, rtol=1e-13)
    assert res.status == "liftoff" and res.liftoff
    t_lift = math.acos(-case.total_mass * G / case.force_amplitude) / case.actuator.speed
    assert res.events[-1].kind == "liftoff"
    assert res.events[-1].time == pytest.approx(t_lift, rel=1e-9)
    assert res.duration == pytest.approx(t_lift, rel=1e-9)
    assert simulation_json(res)["liftoff"] is True


def test_simulation_status_vocabulary_and_no_steady_metrics_under_a_failure() -> None:
    from centripush.models.hybrid import SimulationStatus

    words = {w: ok for w, ok, msg in SimulationStatus.vocabulary() if msg}
    assert words == {"ok": True, "liftoff": False, "zeno": False, "stalled": False}
    base = load_case(bundled_case("paper-platform"))
    lift = float(liftoff_speed(base.total_mass, base.actuator.unbalance))
    res = simulate(replace_dotted(base, {"actuator.speed": 1.2 * lift}), 0.05)
    assert res.run_status is SimulationStatus.LIFTOFF and res.status == "liftoff" and not res.ok
    assert res.steady is None and res.time_constant is None
    assert res.to_dict() == simulation_json(res)
    with pytest.raises(ValueError, match="no steady metrics"):
        dataclasses.replace(res, time_constant=0.1)


# -- physics checks ----------------------------------------------------------------------
def test_fixed_object_never_moves_and_force_is_nonnegative(soft_run, wall_run) -> None:  # type: ignore[no-untyped-def]
    for res in (soft_run, wall_run[1]):
        assert np.all(res.x_object == res.x_object[0])
        assert np.all(res.v_object == 0.0)
        assert res.object_displacement == 0.0
        assert np.all(res.contact_force >= 0.0)


def test_movable_object_force_is_nonnegative_and_pushes(pin_run) -> None:  # type: ignore[no-untyped-def]
    _, res = pin_run
    assert res.status == "ok"
    assert np.all(res.contact_force >= 0.0)
    assert res.contact_episodes >= 2  # an impulse train (paper Fig. 7)
    assert res.object_displacement > 0
    # the object never passes through the tip by more than the tolerance: F_c = 0 when δ < 0
    delta = res.x_platform - res.x_object
    assert np.all(res.contact_force[delta < 0] == 0.0)


@pytest.mark.parametrize("which", ["soft", "pin", "wall"])
def test_energy_balance_closes(which, soft, soft_run, pin_run, wall_run) -> None:  # type: ignore[no-untyped-def]
    case, res = {"soft": (soft, soft_run), "pin": pin_run, "wall": wall_run}[which]
    eb = energy_balance(case, res)
    assert eb.actuation_work > 0
    assert eb.relative_residual < 1e-6
    if which != "soft":
        assert eb.damper > 0  # impacts dissipate in the damper
    if which == "wall":
        assert eb.detachment_loss > 0  # force detachments drop ½kδ² (see energy_balance)


def test_platform_below_motion_onset_has_zero_mean_velocity() -> None:
    case = load_case(bundled_case("paper-platform"))
    w_slip = float(slip_onset_speed(case.total_mass, case.actuator.unbalance, case.platform.mu_s))
    w_on = motion_onset_speed(case)
    assert w_on > 1.05 * w_slip  # μ_s = μ: the mirror-image slips cancel (see docstring)
    vscale = case.force_amplitude / (case.total_mass * case.actuator.speed)
    for w in (0.9 * w_slip, 0.5 * (w_slip + w_on), 0.999 * w_on):
        c = replace_dotted(case, {"actuator.speed": w})
        assert abs(free_velocity(c)) < 1e-12 * vscale
    above = replace_dotted(case, {"actuator.speed": 1.01 * w_on})
    assert free_velocity(above) > 1e-6 * vscale


def test_static_friction_above_kinetic_moves_from_slip_onset() -> None:
    case = replace_dotted(
        load_case(bundled_case("paper-platform")), {"platform.friction_static": 0.45}
    )
    w_slip = float(slip_onset_speed(case.total_mass, case.actuator.unbalance, 0.45))
    assert motion_onset_speed(case) == pytest.approx(w_slip, rel=1e-9)


def test_force_velocity_characteristic_decreases() -> None:
    case = load_case(bundled_case("paper-platform"))
    v = [mean_velocity_under_load(case, f) for f in (0.0, 0.005, 0.01, 0.02)]
    assert v[0] == pytest.approx(free_velocity(case), rel=1e-12)
    assert all(a > b for a, b in itertools.pairwise(v))


# -- accuracy: convergence in the tolerance -----------------------------------------------
def test_metrics_converge_as_the_tolerance_tightens() -> None:
    # errors against a run at rtol = 1e-12, in units of the tolerance (scipy's test style)
    case = load_case(bundled_case("stiff-pin-table1"))
    ref = simulate(case, 0.03, rtol=1e-12, record=False)
    errors = []
    for rtol in (1e-4, 1e-6, 1e-8, 1e-10):
        r = simulate(case, 0.03, rtol=rtol, record=False)
        assert r.contact_episodes == ref.contact_episodes
        e_peak = abs(r.peak_contact_force - ref.peak_contact_force) / ref.peak_contact_force
        e_time = max(abs(a.time - b.time) for a, b in zip(r.events, ref.events, strict=True))
        e_disp = abs(r.object_displacement - ref.object_displacement) / ref.object_displacement
        err = max(e_peak, e_time / case.period, e_disp)
        assert err < 50 * rtol
        errors.append(err)
    assert errors[-1] < 1e-3 * errors[0]


def test_steady_metrics_converge_as_the_tolerance_tightens(soft) -> None:  # type: ignore[no-untyped-def]
    ref = simulate(soft, 0.3, rtol=1e-12, record=False)
    assert ref.steady is not None
    errors = []
    for rtol in (1e-3, 1e-5, 1e-7, 1e-9):
        r = simulate(soft, 0.3, rtol=rtol, record=False)
        assert r.steady is not None
        err = max(
            abs(r.steady.mean_force - ref.steady.mean_force) / ref.steady.mean_force,
            abs(r.steady.ripple - ref.steady.ripple) / ref.steady.ripple,
            abs(r.peak_contact_force - ref.peak_contact_force) / ref.peak_contact_force,
        )
        assert err < 50 * rtol
        errors.append(err)
    assert errors[-1] < 1e-4 * errors[0]


# -- results and bad input ---------------------------------------------------------------
def test_json_has_exactly_the_model_keys(soft_run) -> None:  # type: ignore[no-untyped-def]
    data = simulation_json(soft_run)
    assert set(data) == {
        "status",  # docs/model.md §8: every command's JSON carries status and message,
        "message",  # and simulate its steady_reached and drift
        "steady_reached",
        "drift",
        "peak_contact_force",
        "contact_episodes",
        "first_contact_time",
        "liftoff",
        "platform_displacement",
        "object_displacement",
        "steady",
        "time_constant",
        "time_constant_below",  # T when the push settles within one period (§4)
    }
    assert set(data["steady"]) == {
        "mean_force",
        "ripple",
        "min_force",
        "min_compression",
        "force_detached",
        "geometric_detached",
    }
    assert soft_run.counts["segments"] > 0 and soft_run.counts["root_calls"] > 0


def test_steady_mean_force_equals_direct_quadrature(soft_run) -> None:  # type: ignore[no-untyped-def]
    # F̄ comes from the exact ∫F_c state; the trapezoid rule on the samples agrees
    s = soft_run.steady
    t, f = soft_run.t, soft_run.contact_force
    w = t >= t[-1] - 20 * load_case(bundled_case("soft-needle-fig14")).period - 1e-12
    trap = np.trapezoid(f[w], t[w]) / (t[w][-1] - t[w][0])
    assert s.mean_force == pytest.approx(trap, rel=1e-5)
    assert s.ripple == pytest.approx(f[w].max() - f[w].min(), rel=1e-12)


@pytest.mark.parametrize("duration", [0.0, -1.0, math.nan, math.inf])
def test_bad_duration_is_an_error(soft, duration) -> None:  # type: ignore[no-untyped-def]
    with pytest.raises(ValueError, match="duration"):
        simulate(soft, duration)


def test_negative_gap_is_an_error(soft) -> None:  # type: ignore[no-untyped-def]
    with pytest.raises(ParameterError, match=r"scenario\.gap"):
        replace_dotted(soft, {"scenario.gap": -1e-6})


def test_cli_simulate_json_and_outputs(tmp_path, capsys) -> None:  # type: ignore[no-untyped-def]
    path = bundled_case("needle-fig9")
    rc = main(["simulate", str(path), "--duration", "0.2", "--json", "--out", str(tmp_path)])
    assert rc == 0
    data = json.loads(capsys.readouterr().out)
    assert data["steady"]["force_detached"] is False
    assert (tmp_path / "timeseries.csv").read_text().startswith("t_s,")
    assert (tmp_path / "simulation.svg").exists()
    assert main(["simulate", str(path), "--duration", "-1", "--json"]) == 2


def test_cli_limits_reports_motion_onset(capsys) -> None:  # type: ignore[no-untyped-def]
    assert main(["limits", str(bundled_case("paper-platform")), "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["motion_onset_speed"] > data["slip_onset_speed"]
    assert data["free_velocity"] > 0


@pytest.mark.parametrize("name", ["stiff-pin-table1", "soft-needle-fig14"])
def test_mode_propagators_against_scipy_expm(name: str) -> None:
    # the engine's exp(A h) (balanced Taylor series, powers by doubling) against
    # scipy.linalg.expm (Padé) on every mode of the case, the stiff contact included
    import scipy.linalg

    from centripush.models.hybrid.modes import FIXED, SLIP_M, SLIP_P, STICK, Modes, System
    from centripush.models.hybrid.propagator import expm

    case = load_case(bundled_case(name))
    sys = System(case)
    obj = FIXED if case.object.fixed else STICK
    worst = 0.0
    for p, c in itertools.product((STICK, SLIP_P, SLIP_M), (False, True)):
        a = sys.matrix(Modes(p, obj, c))
        d = sys.mode_data(Modes(p, obj, c))
        for tau in (d.h, 7 * d.h, case.period):
            ref = scipy.linalg.expm(a * tau)
            worst = max(worst, float(np.max(np.abs(expm(a * tau) - ref)) / np.max(np.abs(ref))))
        # the cached grid propagators are powers of exp(A h)
        ref = scipy.linalg.expm(a * d.h * len(d.powers))
        assert np.max(np.abs(d.powers[-1] - ref)) <= 1e-10 * np.max(np.abs(ref))
    # normwise, entries spanning many scales (stiff pin: 3e-12 before and after the
    # doubling of the Taylor powers; soft needle 4e-16)
    assert worst < 1e-11


@pytest.mark.parametrize("name", ["stiff-pin-table1", "soft-needle-fig14", "stiff-pin-wall"])
def test_fastest_rate_is_the_largest_eigenvalue(name: str) -> None:
    # the grid step h = min(T/96, 0.25/|λ|max) uses a closed form (reduced mass of the
    # moving bodies, m_r s² + b s + k = 0): against LAPACK's eigenvalues of every mode
    from centripush.models.hybrid.modes import FIXED, SLIP_M, SLIP_P, STICK, Modes, System

    case = load_case(bundled_case(name))
    sys = System(case)
    objects = (FIXED,) if case.object.fixed else (STICK, SLIP_P, SLIP_M)
    for p, q, c in itertools.product((STICK, SLIP_P, SLIP_M), objects, (False, True)):
        m = Modes(p, q, c)
        core = sys.matrix(m)[:4, :4]
        ref = float(np.max(np.abs(np.linalg.eigvals(core))))
        assert sys.fastest_rate(m) == pytest.approx(ref, rel=1e-9, abs=1e-9), str(m)


def test_event_cascade_stops_with_zeno_status(monkeypatch) -> None:  # type: ignore[no-untyped-def]
    # a switch that chatters (every segment ends at once with a mode event) must stop
    # the run with status "zeno" and say where, not stall or run to the event budget
    import centripush.models.hybrid.engine as he

    def chatter(sys, d, t, z, t_stop, sgn, active, xtol, log):  # type: ignore[no-untyped-def]
        first = next(i for i, w in enumerate(d.is_watch) if not w and d.kinds[i] != "liftoff")
        return first, t + 1e-15, z.copy()

    import centripush.models.hybrid.simulation as hs

    case = load_case(bundled_case("stiff-pin-wall"))
    # the pure-Python engine, whose march can be replaced (the compiled one's cascade
    # check is compared with it in test_hybrid_kernel.py)
    monkeypatch.setattr(he, "_advance", chatter)
    monkeypatch.setattr(hs, "run", he.run_reference)
    r = simulate(case, 0.01, record=False)
    assert r.status == "zeno"
    assert "Zeno-like cascade" in r.message and "200 consecutive events" in r.message
    assert r.counts["events"] == 201  # the first event, then 200 closer than 1e-9 T
    assert r.duration < 1e-12


def test_event_budget_stops_with_stalled_status() -> None:
    import centripush.models.hybrid.modes as hm
    from centripush.models.hybrid.engine import run

    case = load_case(bundled_case("stiff-pin-wall"))
    sys = hm.System(case)
    z0 = np.zeros(hm.NZ)
    z0[hm.ONE], z0[hm.COS] = 1.0, 1.0
    log = run(sys, z0, hm.Modes(hm.STICK, hm.FIXED, False), 0.1, max_events=20)
    assert log.status == "stalled" and log.counts["events"] == 20
    assert "more than 20 events" in log.message and log.t_final < 0.1


def test_unsteady_adaptive_run_says_so(monkeypatch, capsys) -> None:  # type: ignore[no-untyped-def]
    # the adaptive duration stops at its limit before the push is steady (limit cut to
    # 1 s here; tro2008-soft has τ ≈ 0.6 s): the result, the command and the design
    # verification must say the metrics are not the steady ones
    import centripush.models.hybrid.simulation as hy
    from centripush.problems.verification import verify_design

    monkeypatch.setattr(hy, "ADAPTIVE_LIMIT", 1.0)
    monkeypatch.setattr(hy, "SLOW_LIMIT", 1.0)
    case = load_case(bundled_case("tro2008-soft"))
    r = simulate(case, record=False)
    assert r.status == "not_steady" and r.completed and r.steady_reached is False
    assert r.duration == pytest.approx(1.0)
    assert r.message.startswith("not steady after 1000 ms")
    assert simulate(case, 0.5, record=False).steady_reached is None  # duration given
    assert main(["simulate", str(bundled_case("tro2008-soft")), "--json"]) == 0
    assert "warning: not steady after 1000 ms" in capsys.readouterr().err
    design = {
        "stiffness": case.manipulator.stiffness,
        "damping": case.manipulator.damping,
        "speed": case.actuator.speed,
    }
    v = verify_design(case, design, movable=False)
    assert not v.ok
    assert any(c.name == "steady state" and not c.ok for c in v.checks)


@pytest.mark.slow
def test_slow_push_runs_past_20_s_to_its_periodic_orbit() -> None:
    # k = 31.7 N/m on a light platform: τ = 3.2 s, so 20 s leave the mean force 1.7e-3
    # and the ripple 1.9e-2 short of the exact orbit (bench_crosscheck --seed 7, case 4);
    # the run goes on while it approaches geometrically and ends within 2e-5
    from centripush.models.periodic import periodic_orbit

    case = replace_dotted(
        load_case(bundled_case("needle-fig10")),
        {
            "platform.mass": 0.14438393817365158,
            "platform.friction": 0.40564705863980555,
            "actuator.eccentric_mass": 0.00022453101530902562,
            "actuator.eccentricity": 0.0014475149220273308,
            "manipulator.stiffness": 31.67446628885788,
            "manipulator.damping": 0.01923983292259544,
            "actuator.speed": 1308.913085061418,
        },
    )
    r = simulate(case, record=False)
    orbit = periodic_orbit(case, derivatives=False)
    assert r.steady_reached is True and 20.0 < r.duration <= 200.0
    assert r.steady is not None and orbit.mean_force is not None and orbit.ripple is not None
    assert r.steady.mean_force == pytest.approx(orbit.mean_force, rel=5e-5)
    assert r.steady.ripple == pytest.approx(orbit.ripple, rel=5e-4)
