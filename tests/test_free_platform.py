"""The free platform's closed-form propagator (models.hybrid.free_platform, docs/model.md
§2, §4) against the hybrid engine (models.hybrid.free_engine), the lower-level truth.

The engine marches the same one-degree-of-freedom platform with its matrix exponentials
and event location; at ``rtol = 1e-12`` its event times are exact to 1e-12 T, so the two
mean velocities agree to about 1e-12 relative (1e-9 is asserted).  The motion onset,
found by the same bisection on either route, agrees to its tolerance.
"""

from __future__ import annotations

import itertools
import math
import subprocess
import sys

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from scipy.integrate import quad

from centripush.design.input.case import bundled_case, load_case
from centripush.models.conventions import moving_threshold
from centripush.models.hybrid import free_platform as fp
from centripush.models.hybrid.free_engine import engine_mean_velocity_under_load
from centripush.models.parameters import Case, G, replace_dotted
from centripush.models.platform import blocking_force, liftoff_speed, slip_onset_speed

ENGINE_RTOL = 1e-12  # the engine's event-time tolerance, × T
AGREE = 1e-9  # relative agreement asserted (measured: below 1e-10)


def _case(name: str = "paper-platform", **values: float) -> Case:
    base = load_case(bundled_case(name))
    return replace_dotted(base, values) if values else base


def _vscale(case: Case) -> float:
    return case.force_amplitude / (case.total_mass * case.actuator.speed)  # m/s


def _agree(case: Case, force: float) -> tuple[float, float]:
    exact = fp.mean_velocity_under_load(case, force)
    engine = engine_mean_velocity_under_load(case, force, rtol=ENGINE_RTOL)
    assert exact == pytest.approx(engine, rel=AGREE, abs=1e-12 * _vscale(case))
    return exact, engine


def _orbit(case: Case, force: float, periods: int = 60) -> list[tuple[int, float]]:
    """The (mode, start phase) of each segment of the last of ``periods`` periods."""
    plat = fp.FreePlatform.of(case, force)
    theta = case.actuator.phase
    v, mode = 0.0, plat.mode_at_rest(theta)
    for _ in range(periods - 1):
        v, mode, _ = fp.advance_period(plat, theta, v, mode)
    log: list[tuple[int, float]] = []
    fp.advance_period(plat, theta, v, mode, log)
    return log


def test_slip_closed_forms_integrate_the_equation_of_motion() -> None:
    # dv/dθ = (s (u − F) − μ N) s / (M_t ω) by a central difference, x = (1/ω) ∫ v dθ
    # by quadrature: the closed forms of one slip against the ODE they solve
    case = _case(**{"platform.friction_static": 0.45})
    plat = fp.FreePlatform.of(case, 0.01)
    for s, phi0, v0 in ((1, 2.1, 0.0), (-1, 4.0, 0.0), (1, 5.5, 3e-4), (-1, 0.3, -2e-4)):
        slip = fp.Slip(plat, s, phi0, v0)
        for d in (1e-3, 0.4, 1.7, 3.0):
            th, h = phi0 + d, 1e-6
            dv = (slip.velocity(th + h) - slip.velocity(th - h)) / (2 * h)
            want = s * slip.drive(th) / (plat.mass * plat.omega)
            assert dv == pytest.approx(want, rel=1e-7, abs=1e-12)
            x = quad(slip.velocity, phi0, th, epsabs=0, epsrel=1e-13)[0] / plat.omega
            assert slip.displacement(th) == pytest.approx(x, rel=1e-11, abs=1e-18)


@pytest.mark.parametrize("friction_static", [0.4, 0.45])
@pytest.mark.parametrize("speed", [835.0, 900.0, 1100.0, 1150.0])
@pytest.mark.parametrize("share", [0.0, 0.3, -0.3, 0.9])
def test_mean_velocity_agrees_with_the_engine(friction_static, speed, share) -> None:  # type: ignore[no-untyped-def]
    # μ_s = μ and μ_s > μ, from just above the motion onset (830 rad/s) to 1 rad/s below
    # lift-off (1151 rad/s), pushed (F > 0, up to 90 % of the blocking force) and pulled
    case = _case(**{"platform.friction_static": friction_static, "actuator.speed": speed})
    fb = float(blocking_force(case.total_mass, case.actuator.unbalance, speed, friction_static))
    exact, _ = _agree(case, share * fb)
    if share == 0.0:
        assert exact == fp.free_velocity(case)


@pytest.mark.parametrize("name", ["stiff-pin-table1", "tro2008-soft", "calibrate-example"])
def test_bundled_free_velocities_agree_with_the_engine(name: str) -> None:
    case = _case(name)
    exact, _ = _agree(case, 0.0)
    assert exact > 0


@pytest.mark.parametrize("share", [0.7, 0.99])
def test_continuous_sliding_agrees_with_the_engine(share: float) -> None:
    # μ = 0.02: the platform never sticks, v̄ converges geometrically; the stopping rule
    # (the same on both routes) ends both within rtol = 1e-10 of the limit
    case = _case(**{"platform.friction": 0.02})
    w = share * float(liftoff_speed(case.total_mass, case.actuator.unbalance))
    case = replace_dotted(case, {"actuator.speed": w})
    assert {mode for mode, _ in _orbit(case, 0.0)} <= {1, -1}
    exact = fp.mean_velocity_under_load(case, 0.0)
    engine = engine_mean_velocity_under_load(case, 0.0, rtol=ENGINE_RTOL)
    assert exact == pytest.approx(engine, rel=1e-9)


def test_forward_slip_turns_into_backward_slip_without_a_stick() -> None:
    # pulled by F < 0 beyond what the static friction holds at the forward slip's end,
    # v crosses 0 straight into a backward slip: a slip+ segment followed by slip−
    case = _case(**{"platform.friction": 0.1, "actuator.speed": 1100.0})
    force = -0.05
    modes = [mode for mode, _ in _orbit(case, force)]
    assert any(a == 1 and b == -1 for a, b in itertools.pairwise(modes))
    _agree(case, force)


@pytest.mark.parametrize(
    ("mu", "speed", "force", "phase"),
    [(0.7176963472011124, 879.1024491940663, 6.6e-5, 1.94), (0.97996, 963.15, 1.17e-4, 3.0)],
)
def test_slips_just_above_slip_onset_agree_with_the_engine(mu, speed, force, phase) -> None:  # type: ignore[no-untyped-def]
    # μ_s = μ, ω within 0.05 % of the window above ω_slip, a small load: each slip starts
    # with zero acceleration (v grows as (θ − φ0)²) and lasts 0.05 rad; the small load
    # breaks the mirror symmetry, v̄ ≈ −5e-10 m/s.  Found by a random search: the engine
    # at rtol = 1e-12 stops at such a start (its zeno guard: v̄ = 0), at its default
    # rtol = 1e-10 it agrees
    case = _case(**{"platform.friction": mu, "actuator.speed": speed, "actuator.phase": phase})
    exact = fp.mean_velocity_under_load(case, force)
    assert exact < -50 * moving_threshold(case.actuator.unbalance, speed, case.total_mass)
    engine = engine_mean_velocity_under_load(case, force)
    assert exact == pytest.approx(engine, rel=AGREE)


def test_sticking_for_ever_is_zero_and_past_liftoff_is_refused() -> None:
    case = _case()
    w_slip = float(slip_onset_speed(case.total_mass, case.actuator.unbalance, 0.4))
    below = replace_dotted(case, {"actuator.speed": 0.99 * w_slip})
    assert fp.mean_velocity_under_load(below, 0.0) == 0.0
    # a load smaller than the static friction's margin μ_s M_t g − F0 √(1+μ_s²) holds the
    # platform at any phase: stick for ever, on both routes
    slack = 0.4 * below.total_mass * G - below.force_amplitude * math.hypot(1.0, 0.4)
    assert slack > 0
    assert fp.FreePlatform.of(below, 0.5 * slack).stick_exit(0.0) is None
    assert fp.mean_velocity_under_load(below, 0.5 * slack) == 0.0
    assert engine_mean_velocity_under_load(below, 0.5 * slack) == 0.0
    w_lift = float(liftoff_speed(case.total_mass, case.actuator.unbalance))
    with pytest.raises(ValueError, match="lift-off"):
        fp.mean_velocity_under_load(replace_dotted(case, {"actuator.speed": w_lift}), 0.0)
    with pytest.raises(ValueError, match="finite"):
        fp.mean_velocity_under_load(case, math.nan)


@pytest.mark.parametrize(
    "values",
    [{}, {"platform.friction": 0.1}, {"platform.friction_static": 0.45}],
    ids=["mu-0.4", "mu-0.1", "mus-0.45"],
)
def test_motion_onset_agrees_with_the_engine(values, monkeypatch) -> None:  # type: ignore[no-untyped-def]
    # the same bisection on the engine's v̄ (the function it calls patched): the two
    # onsets agree to the bisection tolerance rel_tol = 1e-6
    case = _case(**values)
    exact = fp.motion_onset_speed(case)

    def engine(c: Case, force: float, *, max_periods: int = 400) -> float:
        return engine_mean_velocity_under_load(c, force, max_periods=max_periods)

    monkeypatch.setattr(fp, "mean_velocity_under_load", engine)
    by_engine = fp.motion_onset_speed(case)
    assert exact == pytest.approx(by_engine, rel=1e-6)


@settings(
    max_examples=40,
    deadline=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.too_slow],
)
@given(
    mu=st.floats(0.05, 0.8),
    extra=st.floats(0.0, 0.3),
    where=st.floats(0.02, 0.995),
    share=st.floats(-0.5, 0.95),
    phase=st.floats(0.0, 2 * math.pi),
)
def test_mean_velocity_agrees_with_the_engine_anywhere(mu, extra, where, share, phase) -> None:  # type: ignore[no-untyped-def]
    # any μ, μ_s up to 30 % above μ, any speed in the window [ω_slip, ω_lift), a load
    # from a pull of half the sliding friction μ M_t g to 95 % of the blocking force
    mus = mu * (1.0 + extra)
    case = _case(**{"platform.friction": mu, "platform.friction_static": mus})
    mt, ub = case.total_mass, case.actuator.unbalance
    lo, hi = float(slip_onset_speed(mt, ub, mus)), float(liftoff_speed(mt, ub))
    w = lo + where * (hi - lo)
    case = replace_dotted(case, {"actuator.speed": w, "actuator.phase": phase})
    fb = float(blocking_force(mt, ub, w, mus))
    force = share * fb if share >= 0 else share * mu * mt * G
    _agree(case, force)


def test_limits_loads_neither_the_kernel_nor_casadi_nor_scipy() -> None:
    case = str(bundled_case("paper-platform"))
    code = (
        "import sys\n"
        "from centripush.design.cli import main\n"
        f"main(['limits', {case!r}, '--json'])\n"
        "print(sorted(m for m in sys.modules if m.split('.')[0] in "
        "('numba', 'casadi', 'scipy') or m.startswith('centripush.models.hybrid.')))"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True
    ).stdout
    loaded = eval(out.splitlines()[-1])
    assert loaded == ["centripush.models.hybrid.free_platform"]


def test_free_velocity_is_independent_of_the_phase_origin() -> None:
    # starting a whole number of periods later, or at another phase, reaches the same
    # orbit: the steady v̄ does not depend on where the march starts (to rounding)
    case = _case()
    ref = fp.free_velocity(case)
    for phase in (2 * math.pi, 1.0, 4.0):
        other = replace_dotted(case, {"actuator.phase": phase})
        assert fp.free_velocity(other) == pytest.approx(ref, rel=1e-13)
    assert np.isfinite(ref)


@pytest.mark.filterwarnings("ignore::scipy.integrate.IntegrationWarning")
@pytest.mark.parametrize("name", ["paper-platform", "stiff-pin-table1", "tro2008-soft"])
def test_steady_period_is_the_quadrature_of_the_equation_of_motion(name: str) -> None:
    # the steady period's segments (their phases from the closed forms): v by quadrature of
    # M_t ω dv/dθ = u − F − s μ N from each slip's start, x by quadrature of v / ω: a slip
    # that ends inside the period (into a stick or the reverse slip) ends at v = 0, and
    # the period's displacement is the quadratures' (stiff-pin-table1, μ = 0.1, never
    # sticks: slip− → slip+ → slip−)
    case = _case(name)
    plat = fp.FreePlatform.of(case, 0.0)
    theta = case.actuator.phase
    v, mode = 0.0, plat.mode_at_rest(theta)
    for _ in range(20):
        v, mode, _ = fp.advance_period(plat, theta, v, mode)
    log: list[tuple[int, float]] = []
    _, _, disp = fp.advance_period(plat, theta, v, mode, log)
    ends = [phase for _, phase in log[1:]] + [theta + 2 * math.pi]
    scale = plat.mass * plat.omega
    total, v0 = 0.0, v
    for (s, start), end in zip(log, ends, strict=True):
        if s == 0:
            v0 = 0.0
            continue

        def acc(t: float, s: int = s) -> float:
            return (plat.hold(t) - s * plat.mu * plat.normal(t)) / scale

        def vel(t: float, start: float = start, v0: float = v0) -> float:
            return v0 + quad(acc, start, t, epsabs=0, epsrel=1e-13, limit=200)[0]

        total += quad(vel, start, end, epsabs=0, epsrel=1e-13, limit=200)[0] / plat.omega
        v0 = vel(end)
        if end < ends[-1]:  # a slip that ends inside the period ends at v = 0
            assert abs(v0) < 1e-13 * _vscale(case)
    assert disp == pytest.approx(total, rel=1e-12)
