"""Platform closed forms (MODEL.md §2) against the paper's Fig. 4 and against themselves.

Reference values: ICRA 2007 paper, Fig. 4a (blocking force 0.12 / 0.25 / 0.41 N at
800 / 900 / 1000 rad/s) and Fig. 4b (max load mass 0.065 kg at 900 rad/s, zero near
700 rad/s), read off the plots (±0.01 N, ±0.005 kg); the upper end of both plots is the
lift-off speed, about 1151 rad/s for this platform.
"""

from __future__ import annotations

import math
from dataclasses import replace

import casadi as ca
import numpy as np
import pytest

from centripush.design.input.case import bundled_case, load_case
from centripush.models.parameters import Case, G, SupportGeometry
from centripush.models.platform import (
    actuation_force,
    blocking_force,
    force_amplitude,
    liftoff_speed,
    max_load_mass,
    normal_force,
    platform_limits,
    slip_onset_speed,
    support_load_minima,
    support_normal_forces,
    tipping_speed,
)

# paper platform: ICRA 2006 Table II / TRO 2008 Table I, μ = 0.4 (MODEL.md §6)
MU = 0.4
M_BODY = 0.1  # kg
N_MOTORS = 2
M_E = 0.21e-3  # kg
R = 1.77e-3  # m
M_T = M_BODY + N_MOTORS * M_E  # kg
UNBALANCE = N_MOTORS * M_E * R  # kg·m
THETA = np.linspace(0.0, 2.0 * np.pi, 20001)


@pytest.fixture(scope="module")
def paper() -> Case:
    return load_case(bundled_case("paper-platform"))


def test_bundled_case_is_the_paper_platform(paper: Case) -> None:
    assert paper.platform.friction == MU
    assert paper.object.friction == MU  # Fig. 4b uses μ_o = μ
    assert math.isclose(paper.total_mass, M_T, rel_tol=1e-15)
    assert math.isclose(paper.actuator.unbalance, UNBALANCE, rel_tol=1e-15)


@pytest.mark.parametrize(("speed", "paper_force"), [(800.0, 0.12), (900.0, 0.25), (1000.0, 0.41)])
def test_blocking_force_matches_fig4a(speed: float, paper_force: float) -> None:
    # paper Fig. 4a, read off the plot to ±0.01 N
    assert abs(blocking_force(M_T, UNBALANCE, speed, MU) - paper_force) <= 0.01


def test_max_load_matches_fig4b() -> None:
    # paper Fig. 4b: 0.065 kg at 900 rad/s (±0.005 kg) ...
    assert abs(max_load_mass(M_T, UNBALANCE, 900.0, MU, MU) - 0.065) <= 0.005
    # ... and the curve starts from zero near 700 rad/s: the root is within 5 rad/s of it
    root = slip_onset_speed(M_T, UNBALANCE, MU)
    assert abs(root - 700.0) < 5.0
    assert abs(max_load_mass(M_T, UNBALANCE, 700.0, MU, MU)) < 1e-3  # kg
    assert abs(max_load_mass(M_T, UNBALANCE, root, MU, MU)) < 1e-12


def test_liftoff_speed_is_the_upper_end_of_fig4() -> None:
    assert abs(liftoff_speed(M_T, UNBALANCE) - 1151.0) < 1.0  # rad/s


def test_liftoff_speed_is_where_the_normal_force_first_reaches_zero() -> None:
    w = liftoff_speed(M_T, UNBALANCE)
    weight = M_T * G
    # min over θ of N = M_t g + F0 cos θ is zero at ω_lift, positive below, negative above
    assert abs(normal_force(M_T, UNBALANCE, w, THETA).min()) < 1e-12 * weight
    assert normal_force(M_T, UNBALANCE, 0.999 * w, THETA).min() > 0.0
    assert normal_force(M_T, UNBALANCE, 1.001 * w, THETA).min() < 0.0


def test_slip_onset_is_where_drive_first_beats_static_friction() -> None:
    # independent of the closed form: max over θ of |u| − μ N on a fine θ grid
    w = slip_onset_speed(M_T, UNBALANCE, MU)

    def excess(speed: float) -> float:
        u = actuation_force(UNBALANCE, speed, THETA)
        n = normal_force(M_T, UNBALANCE, speed, THETA)
        return float(np.max(np.abs(u) - MU * n))

    scale = MU * M_T * G
    assert abs(excess(w)) < 1e-6 * scale  # grid resolution of θ
    assert excess(0.99 * w) < 0.0 < excess(1.01 * w)


def test_blocking_force_is_the_largest_excess_of_drive_over_friction() -> None:
    # F_b = max_θ (u − μ N): the force a rigid stop must supply at impending slip
    for speed in (750.0, 900.0, 1100.0):
        u = actuation_force(UNBALANCE, speed, THETA)
        n = normal_force(M_T, UNBALANCE, speed, THETA)
        assert math.isclose(
            float(np.max(u - MU * n)), blocking_force(M_T, UNBALANCE, speed, MU), rel_tol=1e-7
        )


def test_platform_limits_at_paper_speed(paper: Case) -> None:
    lim = platform_limits(paper)
    assert lim.tipping_speed is None
    assert lim.upper_speed == lim.liftoff_speed
    assert math.isclose(lim.blocking_force, blocking_force(M_T, UNBALANCE, 900.0, MU))
    assert math.isclose(lim.max_load_mass, lim.blocking_force / (MU * G))
    assert math.isclose(lim.force_amplitude, UNBALANCE * 900.0**2)
    # clipped at zero below slip onset
    slow = paper.with_values(actuator__speed=650.0)
    assert platform_limits(slow).blocking_force == 0.0
    assert platform_limits(slow).max_load_mass == 0.0


# -- CasADi and numeric forms are one formula ----------------------------------------
def _casadi_value(fn, *args: float) -> float:  # type: ignore[no-untyped-def]
    symbols = [ca.SX.sym(f"a{i}") for i in range(len(args))]
    f = ca.Function("f", symbols, [fn(*symbols)])
    return float(f(*args))


@pytest.mark.parametrize(
    ("fn", "args"),
    [
        (force_amplitude, (UNBALANCE, 930.0)),
        (actuation_force, (UNBALANCE, 930.0, 0.7)),
        (normal_force, (M_T, UNBALANCE, 930.0, 2.5)),
        (liftoff_speed, (M_T, UNBALANCE)),
        (slip_onset_speed, (M_T, UNBALANCE, MU)),
        (blocking_force, (M_T, UNBALANCE, 930.0, MU)),
        (max_load_mass, (M_T, UNBALANCE, 930.0, MU, 0.3)),
    ],
)
def test_casadi_and_numeric_forms_agree(fn, args: tuple[float, ...]) -> None:  # type: ignore[no-untyped-def]
    numeric = float(fn(*args))
    assert math.isclose(_casadi_value(fn, *args), numeric, rel_tol=1e-14, abs_tol=1e-300)


def test_casadi_support_forces_agree_with_numeric() -> None:
    geom = SupportGeometry(0.02, -0.015, 0.008, 0.006, 0.003)
    w, th = ca.SX.sym("w"), ca.SX.sym("th")
    f = ca.Function("f", [w, th], list(support_normal_forces(geom, M_T, UNBALANCE, w, th)))
    front, rear = support_normal_forces(geom, M_T, UNBALANCE, 1000.0, 1.2)
    cf, cr = f(1000.0, 1.2)
    assert math.isclose(float(cf), float(front), rel_tol=1e-14)
    assert math.isclose(float(cr), float(rear), rel_tol=1e-14)


def test_blocking_force_gradient_matches_finite_differences() -> None:
    # d F_b / d ω = 2 n m_e r ω sqrt(1+μ²) analytically; CasADi's AD against central FD
    w = ca.SX.sym("w")
    grad = ca.Function("g", [w], [ca.gradient(blocking_force(M_T, UNBALANCE, w, MU), w)])
    speed, h = 950.0, 1e-3
    fd = (
        blocking_force(M_T, UNBALANCE, speed + h, MU)
        - blocking_force(M_T, UNBALANCE, speed - h, MU)
    ) / (2 * h)
    exact = 2 * UNBALANCE * speed * math.sqrt(1 + MU**2)
    assert math.isclose(float(grad(speed)), exact, rel_tol=1e-12)
    assert math.isclose(fd, exact, rel_tol=1e-8)


# -- support geometry and tipping ----------------------------------------------------
GEOMETRIES = [
    SupportGeometry(0.02, -0.015, 0.008, 0.006, 0.0),
    SupportGeometry(0.01, -0.03, 0.012, 0.004, 0.005),
    SupportGeometry(0.025, -0.025, 0.002, 0.010, -0.01),
]


@pytest.mark.parametrize("geom", GEOMETRIES)
@pytest.mark.parametrize("friction", [None, 0.05])
def test_support_normal_forces_balance_forces_and_moments(
    geom: SupportGeometry, friction: float | None
) -> None:
    speed = 1000.0
    front, rear = support_normal_forces(geom, M_T, UNBALANCE, speed, THETA, friction)
    # vertical balance: the supports carry N = M_t g + F0 cos θ
    n = normal_force(M_T, UNBALANCE, speed, THETA)
    np.testing.assert_allclose(front + rear, n, rtol=1e-12, atol=1e-12)
    # moment balance about the rear support line (an independent reference point):
    # forces on the platform at (x, height) relative to the CoM's x.  With a given
    # ground friction the platform accelerates, M_t a = u + f; the d'Alembert force
    # −M_t a acts at the CoM (no rotation, quasi-static in the pitch direction).
    f0 = force_amplitude(UNBALANCE, speed)
    fx_motor, fy_motor = f0 * np.sin(THETA), -f0 * np.cos(THETA)
    f_ground = -fx_motor if friction is None else friction
    inertial = -(fx_motor + f_ground)
    xr = geom.support_rear

    def moment(x: float, y: float, fx: object, fy: object) -> object:
        return (x - xr) * fy - y * fx  # z-moment about (xr, 0)

    total = (
        moment(geom.support_front, 0.0, 0.0, front)
        + moment(0.0, geom.com_height, inertial, -M_T * G)
        + moment(geom.motor_offset, geom.motor_height, fx_motor, fy_motor)
        + moment(0.0, 0.0, f_ground, 0.0)
    )
    assert np.max(np.abs(total)) < 1e-12


@pytest.mark.parametrize("geom", GEOMETRIES)
def test_tipping_speed_is_where_a_support_force_first_reaches_zero(geom: SupportGeometry) -> None:
    w = tipping_speed(geom, M_T, UNBALANCE)
    assert w <= liftoff_speed(M_T, UNBALANCE) * (1 + 1e-12)

    def least(speed: float) -> float:
        front, rear = support_normal_forces(geom, M_T, UNBALANCE, speed, THETA)
        return float(min(front.min(), rear.min()))

    weight = M_T * G
    assert abs(least(w)) < 1e-6 * weight  # θ-grid resolution
    assert least(0.999 * w) > 0.0 > least(1.001 * w)


def test_tipping_reduces_to_liftoff_for_vanishing_heights_and_offset() -> None:
    # MODEL.md §2: without a moment arm the support condition is N >= 0, i.e. lift-off.
    # Heights must be > 0 in a case file, so take the limit with 1 nm heights.
    lift = liftoff_speed(M_T, UNBALANCE)
    for xf, xr in ((0.02, -0.015), (0.005, -0.04)):
        geom = SupportGeometry(xf, xr, 1e-9, 1e-9, 0.0)
        assert math.isclose(tipping_speed(geom, M_T, UNBALANCE), lift, rel_tol=1e-12)


def test_case_with_geometry_reports_tipping(paper: Case) -> None:
    from dataclasses import replace

    geom = SupportGeometry(0.01, -0.01, 0.015, 0.008, 0.0)
    case = replace(paper, platform=replace(paper.platform, geometry=geom))
    lim = platform_limits(case)
    assert lim.tipping_speed is not None
    assert lim.tipping_speed < lim.liftoff_speed  # tall motor axis: tips first
    assert lim.upper_speed == lim.tipping_speed
    # closed form: F0 = x_f W / hypot(x_f - x_m, h_m) for the symmetric supports
    expected = math.sqrt(0.01 * M_T * G / math.hypot(0.01, 0.015) / UNBALANCE)
    assert math.isclose(lim.tipping_speed, expected, rel_tol=1e-12)


# -- the needle's contact force at its height (docs/model.md §2 tipping) --------------
NEEDLED = [
    replace(g, needle_height=h) for g, h in zip(GEOMETRIES, (0.01, 0.03, 0.004), strict=True)
]


@pytest.mark.parametrize("geom", NEEDLED)
@pytest.mark.parametrize("friction", [None, 0.05])
def test_support_forces_with_contact_balance_forces_and_moments(
    geom: SupportGeometry, friction: float | None
) -> None:
    # the object's force −F_c at the needle's height: the same independent balance about
    # the rear support line as above, with F_c varying over the cycle
    speed, fc = 1000.0, 0.05 + 0.02 * np.sin(3.0 * THETA)
    front, rear = support_normal_forces(
        geom, M_T, UNBALANCE, speed, THETA, friction, contact_force=fc
    )
    np.testing.assert_allclose(front + rear, normal_force(M_T, UNBALANCE, speed, THETA),
                               rtol=1e-12, atol=1e-12)  # fmt: skip
    f0 = force_amplitude(UNBALANCE, speed)
    fx_motor, fy_motor = f0 * np.sin(THETA), -f0 * np.cos(THETA)
    f_ground = fc - fx_motor if friction is None else friction
    inertial = -(fx_motor + f_ground - fc)
    xr = geom.support_rear

    def moment(x: float, y: float, fx: object, fy: object) -> object:
        return (x - xr) * fy - y * fx  # z-moment about (xr, 0)

    total = (
        moment(geom.support_front, 0.0, 0.0, front)
        + moment(0.0, geom.com_height, inertial, -M_T * G)
        + moment(geom.motor_offset, geom.motor_height, fx_motor, fy_motor)
        + moment(0.0, 0.0, f_ground, 0.0)
        + moment(geom.support_front, geom.needle_height, -fc, 0.0)
    )
    assert np.max(np.abs(total)) < 1e-12


@pytest.mark.parametrize("geom", NEEDLED)
def test_support_load_minima_are_the_worst_over_phase_and_force_range(
    geom: SupportGeometry,
) -> None:
    # brute force: every phase of a fine grid with every force of the range
    speed, fmin, fmax = 950.0, 0.02, 0.09
    forces = np.linspace(fmin, fmax, 15)[:, None]
    front, rear = support_normal_forces(geom, M_T, UNBALANCE, speed, THETA[None, :],
                                        contact_force=forces)  # fmt: skip
    f_min, r_min = support_load_minima(geom, M_T, UNBALANCE, speed, fmin, fmax)
    assert f_min == pytest.approx(float(front.min()), abs=1e-6 * M_T * G)
    assert r_min == pytest.approx(float(rear.min()), abs=1e-6 * M_T * G)
    assert f_min <= front.min() and r_min <= rear.min()
    # without a force they are the force-free closed form's: zero at the tipping speed
    w = tipping_speed(geom, M_T, UNBALANCE)
    assert min(support_load_minima(geom, M_T, UNBALANCE, w)) == pytest.approx(0.0, abs=1e-12)
    # and CasADi gives the same numbers
    sw, sf = ca.SX.sym("w"), ca.SX.sym("f")
    fn = ca.Function("m", [sw, sf], list(support_load_minima(geom, M_T, UNBALANCE, sw, 0.0, sf)))
    num = support_load_minima(geom, M_T, UNBALANCE, speed, 0.0, fmax)
    np.testing.assert_allclose([float(v) for v in fn(speed, fmax)], num, rtol=1e-14)


@pytest.mark.parametrize("geom", NEEDLED)
def test_tipping_speed_with_a_contact_force_range(geom: SupportGeometry) -> None:
    span = (0.03, 0.08)
    w = tipping_speed(geom, M_T, UNBALANCE, span)

    def least(speed: float) -> float:
        front, rear = support_normal_forces(geom, M_T, UNBALANCE, speed, THETA[None, :],
                                            contact_force=np.array(span)[:, None])  # fmt: skip
        return float(min(front.min(), rear.min()))

    assert abs(least(w)) < 1e-6 * M_T * G
    assert least(0.999 * w) > 0.0 > least(1.001 * w)
    # a needle force alone can unload the front support: no admissible speed
    assert tipping_speed(geom, M_T, UNBALANCE, (0.0, 10.0)) == 0.0
