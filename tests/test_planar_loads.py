"""Support loads, tipping speed and the per-step friction problem (docs/model.md §12)."""

from __future__ import annotations

import math
from dataclasses import replace

import cvxpy as cp
import numpy as np
import pytest
from planar_cases import planar
from planar_oracles import solve_friction

from centripush.models.parameters import G
from centripush.models.planar import (
    simulate_planar,
    support_loads,
    tipping_speed,
    tipping_speed_closed_form,
)
from centripush.models.planar.friction import FrictionBlock, SupportProblem
from centripush.models.planar.loads import tipping_speed_pushing


def _asymmetric():
    case = planar(left=900.0, right=-1300.0, tip=(0.021, 0.004, 0.003))
    motors = (
        replace(case.motors[0], position=(0.004, 0.012, 0.003), forward=(0.9, 0.3), phase=0.4),
        replace(case.motors[1], position=(-0.003, -0.016, 0.001), forward=(1.0, -0.2)),
    )
    plat = replace(case.platform, supports=((0.021, 0.002), (-0.014, 0.017), (-0.016, -0.02)))
    return replace(case, motors=motors, platform=plat)


def test_loads_sum_to_the_vertical_balance() -> None:
    case = _asymmetric()
    t = np.linspace(0.0, 0.05, 777)
    f = np.column_stack((-0.03 * np.ones_like(t), 0.01 * np.ones_like(t)))
    total = support_loads(case, t, f).sum(axis=1)
    expected = case.total_mass * G + sum(
        m.unbalance * m.speed**2 * np.cos(m.speed * t + m.phase) for m in case.motors
    )
    np.testing.assert_allclose(total, expected, rtol=1e-13)


def test_symmetric_case_gives_equal_rear_loads() -> None:
    case = planar()
    loads = support_loads(case, np.linspace(0, 0.02, 101), (-0.05, 0.0))
    np.testing.assert_allclose(loads[:, 1], loads[:, 2], rtol=1e-13)


def test_moment_balance_checked_with_cross_products() -> None:
    # independent of the closed form: every force as a 3-D vector at its point
    case = _asymmetric()
    fn = np.array([-0.04, 0.015])
    for t in (0.0, 0.0013, 0.0071):
        n = support_loads(case, t, fn)
        forces = [(np.array([*s, 0.0]), np.array([0.0, 0.0, ni]))
                  for s, ni in zip(case.platform.supports, n, strict=True)]  # fmt: skip
        forces.append((np.zeros(3), np.array([0.0, 0.0, -case.total_mass * G])))
        for m in case.motors:
            th = m.speed * t + m.phase
            f = (
                m.unbalance
                * m.speed**2
                * np.array(
                    [math.sin(th) * m.forward[0], math.sin(th) * m.forward[1], -math.cos(th)]
                )
            )
            forces.append((np.array(m.position), f))
        forces.append((np.array(case.needle.tip), np.array([fn[0], fn[1], 0.0])))
        total_f = sum(f for _, f in forces)
        total_m = sum(np.cross(p, f) for p, f in forces)
        assert abs(total_f[2]) < 1e-13
        np.testing.assert_allclose(total_m[:2], 0.0, atol=1e-15)


def test_tipping_speed_closed_form_against_a_scan_of_the_cycle() -> None:
    case = planar(motor_z=0.006, tip=(0.02, 0.0, 0.008))
    f = (-0.2, 0.0)  # the object pushes the held platform back
    w, i = tipping_speed_closed_form(case, f)
    th = np.linspace(0.0, 2 * math.pi, 20001)

    def min_load(speed: float) -> float:
        c = replace(case, motors=tuple(replace(m, speed=speed) for m in case.motors))
        return float(support_loads(c, th / speed, np.tile(f, (len(th), 1))).min())

    assert min_load(w * (1 - 1e-6)) > 0 > min_load(w * (1 + 1e-6))
    assert i == 0  # the front support: the needle force at height pitches the nose up


def test_tipping_speed_of_unequal_motors_against_a_scan() -> None:
    case = planar(left=900.0, right=1800.0, motor_z=0.006)
    w, _ = tipping_speed(case)
    t = np.linspace(0.0, 2 * math.pi / 900.0 * (1800.0 / w), 200001)

    def min_load(scale: float) -> float:
        c = replace(case, motors=tuple(replace(m, speed=m.speed * scale) for m in case.motors))
        return float(support_loads(c, t).min())

    s = w / 1800.0
    assert min_load(s * (1 - 1e-5)) > 0 > min_load(s * (1 + 1e-5))


def test_needle_force_at_height_lowers_the_tipping_speed() -> None:
    case = planar(tip=(0.02, 0.0, 0.006))
    free, _ = tipping_speed_closed_form(case)
    pushing, i = tipping_speed_pushing(case, lambda w: 0.3)
    assert pushing < free and i == 0
    assert pushing == pytest.approx(tipping_speed_closed_form(case, (-0.3, 0.0))[0], rel=1e-10)


def test_held_platform_simulation_tips_at_the_closed_form_speed() -> None:
    force = 0.25
    case = planar(tip=(0.02, 0.0, 0.008), motor_z=0.005)
    w, i = tipping_speed_closed_form(case, (-force, 0.0))

    def run(speed: float):
        c = replace(case, motors=tuple(replace(m, speed=speed) for m in case.motors))
        return simulate_planar(c, 0.2, held_force=force)

    below, above = run(w * (1 - 2e-4)), run(w * (1 + 2e-4))
    assert below.status == "ok"
    assert above.status == "tipping" and above.tipping_support == "abc"[i]
    # the first zero of the load: where cos(θ − α) = 1 within the first cycle
    assert above.tipping_time is not None and above.tipping_time < 2 * math.pi / w


# -- the friction problem ----------------------------------------------------------------
def _cvxpy_solution(a, r, rho, c):
    """The minimiser by a conic solver, on the problem scaled to unit free velocity."""
    vf = np.linalg.solve(a, r)
    unit = math.sqrt(vf @ a @ vf)  # ‖v_f‖_A
    d = unit / np.sqrt(np.diag(a))  # v = d * z: A becomes the unit matrix times unit²
    z = cp.Variable(3)
    terms = [ci / unit**2 * cp.norm(np.array([[1.0, 0, -py], [0, 1.0, px]]) @ cp.multiply(d, z))
             for (px, py), ci in zip(rho, c, strict=True)]  # fmt: skip
    quad = 0.5 * cp.sum_squares(z) - (r * d / unit**2) @ z
    cp.Problem(cp.Minimize(quad + sum(terms))).solve(
        solver=cp.CLARABEL, tol_gap_abs=1e-12, tol_gap_rel=1e-12, tol_feas=1e-12
    )
    return d * np.array(z.value)


@pytest.mark.parametrize("seed", range(12))
def test_friction_problem_matches_a_conic_solver(seed: int) -> None:
    rng = np.random.default_rng(seed)
    mt, iz = 0.1, 3e-5
    rho = tuple((float(x), float(y)) for x, y in rng.uniform(-0.02, 0.02, size=(3, 2)))
    c = tuple(float(x) for x in rng.uniform(0.0, 2e-5, size=3))
    # momenta from well inside the stick region to far beyond it
    scale = [0.2, 1.0, 3.0][seed % 3] * sum(c)
    r = tuple(float(x) for x in rng.normal(size=3) * np.array([scale, scale, scale * 0.02]))
    a = np.diag([mt, mt, iz])
    prob = SupportProblem((mt, mt, iz, 0.0, 0.0, 0.0), r, rho, c, (0.0, 0.0, 0.0), 0.0,
                          (1 / mt, 1 / mt, 1 / iz))  # fmt: skip
    v, pattern, _ = prob.solve((0.0, 0.0, 0.0), "slide")
    ref = _cvxpy_solution(a, np.array(r), rho, c)
    vf = np.linalg.solve(a, r)
    norm = math.sqrt(vf @ a @ vf)
    err = math.sqrt((np.array(v) - ref) @ a @ (np.array(v) - ref))
    assert err <= 1e-6 * norm, (pattern, v, ref)
    blocks = [FrictionBlock(np.array([[1.0, 0, -py], [0, 1.0, px]]), ci, True)
              for (px, py), ci in zip(rho, c, strict=True)]  # fmt: skip
    gen = solve_friction(a, np.array(r), blocks)  # the generic solver (any blocks)
    assert math.sqrt((gen.v - ref) @ a @ (gen.v - ref)) <= 1e-6 * norm


def test_stick_test_is_exact_where_the_witness_fails() -> None:
    # a momentum just inside the friction limit with a yaw part (a step of a turning run):
    # the load-proportional witness leaves its disc, the exact test on the plane decides
    mt, iz = 0.1, 3e-5
    rho = ((0.02, 0.0), (-0.015, 0.018), (-0.015, -0.018))
    c = (8.034140475264448e-06, 4.927902307677258e-06, 4.861773346613821e-06)
    r = (1.7297093363653445e-05, 0.0, -1.86913973826001e-08)
    prob = SupportProblem((mt, mt, iz, 0, 0, 0), r, rho, c, (0, 0, 0), 0.0, (10, 10, 1 / iz))
    assert not prob.stick_witness()
    v, pattern, _ = prob.solve((0.0, 0.0, 0.0), "stick")
    a = np.diag([mt, mt, iz])
    ref = _cvxpy_solution(a, np.array(r), rho, c)
    vf = np.linalg.solve(a, r)
    dv = np.array(v) - ref
    assert math.sqrt(dv @ a @ dv) <= 1e-6 * math.sqrt(vf @ a @ vf), (pattern, v, ref)


@pytest.mark.parametrize("seed", range(6))
def test_friction_problem_with_the_tip_matches_a_conic_solver(seed: int) -> None:
    rng = np.random.default_rng(100 + seed)
    mt, iz = 0.1, 3e-5
    rho = ((0.02, 0.0), (-0.015, 0.018), (-0.015, -0.018))
    c = tuple(float(x) for x in rng.uniform(2e-6, 1e-5, size=3))
    tip = (0.0, 1.0, 0.02)  # tangential slip of a tip at (0.02, 0): V_y + 0.02 Ω
    c_tip = float(rng.uniform(1e-6, 1e-5))
    scale = [0.5, 1.5, 4.0][seed % 3] * sum(c)
    r = tuple(float(x) for x in rng.normal(size=3) * np.array([scale, scale, scale * 0.02]))
    a = np.diag([mt, mt, iz])
    prob = SupportProblem((mt, mt, iz, 0.0, 0.0, 0.0), r, rho, c, tip, c_tip,
                          (1 / mt, 1 / mt, 1 / iz))  # fmt: skip
    v, pattern, _ = prob.solve((0.0, 0.0, 0.0), "slide")
    vf = np.linalg.solve(a, r)
    unit = math.sqrt(vf @ a @ vf)
    d = unit / np.sqrt(np.diag(a))
    z = cp.Variable(3)
    terms = [ci / unit**2 * cp.norm(np.array([[1.0, 0, -py], [0, 1.0, px]]) @ cp.multiply(d, z))
             for (px, py), ci in zip(rho, c, strict=True)]  # fmt: skip
    terms.append(c_tip / unit**2 * cp.abs(np.array(tip) @ cp.multiply(d, z)))
    cp.Problem(cp.Minimize(0.5 * cp.sum_squares(z) - (np.array(r) * d / unit**2) @ z
                           + sum(terms))).solve(
        solver=cp.CLARABEL, tol_gap_abs=1e-12, tol_gap_rel=1e-12, tol_feas=1e-12
    )  # fmt: skip
    ref = d * np.array(z.value)
    dv = np.array(v) - ref
    assert math.sqrt(dv @ a @ dv) <= 1e-6 * unit, (pattern, v, ref)


def _onset_problem(seed: int) -> tuple[tuple, tuple, tuple]:
    """(r, rho, c) of a step near the onset of forward slip: unequal loads, |r_F| 0.7 to
    1.02 of Σc, a small yaw part, supports scattered about the robot's triangle."""
    rng = np.random.default_rng(seed)
    base = np.array([(0.02, 0.0), (-0.015, 0.018), (-0.015, -0.018)])
    rho = tuple((float(x), float(y)) for x, y in base + rng.normal(0, 2e-3, (3, 2)))
    c = tuple(float(x) for x in rng.uniform(0.5e-6, 8e-6, size=3))
    ang = float(rng.uniform(-0.2, 0.2))
    s = sum(c) * float(rng.uniform(0.7, 1.02))
    r = (s * math.cos(ang), s * math.sin(ang), float(rng.normal(0, 0.2)) * s * 0.02)
    return r, rho, c


# seeds of _onset_problem where the former rotation-centre stick test reported stick
# although the platform slips (by up to 5 % of the frictionless velocity), plus the
# momentum of a half step of the turning run that it held stuck (None)
@pytest.mark.parametrize("seed", [5, 17, 22, 37, 209, 303, 378, 418, 507, 996, 1081, 1099, None])
def test_stick_test_at_a_slip_onset_with_a_far_rotation_centre(seed: int | None) -> None:
    # the critical twist of such a step is a rotation about a far-away centre: a search
    # from the supports stopped short of it and held the platform a few steps too long,
    # the error the turning runs' convergence showed.  Reference: the conic solver.
    mt, iz = 0.1, 3e-5
    if seed is None:
        mt = 0.10042
        r = (6.570665192166892e-06, 2.822921702308245e-09, 3.609714004219829e-08)
        rho = ((0.01999999815422428, 8.592498199876405e-06),
               (-0.015007731864048099, 0.017993553965151943),
               (-0.01499226536728832, -0.01800644271245176))  # fmt: skip
        c = (3.4547845869637377e-06, 3.3436269324536106e-06, 9.123170075745372e-07)
    else:
        r, rho, c = _onset_problem(seed)
    a = np.diag([mt, mt, iz])
    prob = SupportProblem((mt, mt, iz, 0.0, 0.0, 0.0), r, rho, c, (0.0, 0.0, 0.0), 0.0,
                          (1 / mt, 1 / mt, 1 / iz))  # fmt: skip
    assert not prob.stick_exact()
    v, pattern, _ = prob.solve((0.0, 0.0, 0.0), "stick")
    ref = _cvxpy_solution(a, np.array(r), rho, c)
    vf = np.linalg.solve(a, r)
    dv = np.array(v) - ref
    assert pattern == "slide"
    assert math.sqrt(ref @ a @ ref) > 1e-5 * math.sqrt(vf @ a @ vf)  # a real slip
    assert math.sqrt(dv @ a @ dv) <= 1e-6 * math.sqrt(vf @ a @ vf), (pattern, v, ref)


def _psi_min(r, rho, c) -> float:
    """min Σ c_i ‖G_i d‖ over twists with rᵀd = 1, by the conic solver (Ω scaled by L;
    solved for unit r and loads, the minimum scales as max c / ‖r‖)."""
    length = max(math.hypot(*q) for q in rho)
    rt = np.array([r[0], r[1], r[2] / length])
    cmax, rn = max(c), float(np.linalg.norm(rt))
    d = cp.Variable(3)
    terms = [ci / cmax * cp.norm(np.array([[1.0, 0, -py / length], [0, 1.0, px / length]]) @ d)
             for (px, py), ci in zip(rho, c, strict=True) if ci > 0]  # fmt: skip
    prob = cp.Problem(cp.Minimize(sum(terms)), [rt / rn @ d == 1])
    prob.solve(solver=cp.CLARABEL, tol_gap_abs=1e-9, tol_gap_rel=1e-9, tol_feas=1e-9)
    assert prob.status == "optimal"
    return float(prob.value) * cmax / rn


def _generic_problem(seed: int) -> tuple[tuple, tuple, tuple]:
    """(r, rho, c): supports anywhere in a 40 mm square, loads 0 to 20 µN s (one may be
    0), a momentum of any direction (the 3rd, 5th, … seed a pure yaw, the 4th, … a pure
    translation)."""
    rng = np.random.default_rng(seed)
    rho = tuple((float(x), float(y)) for x, y in rng.uniform(-0.02, 0.02, (3, 2)))
    c = [float(x) for x in rng.uniform(0.0, 2e-5, 3)]
    if seed % 7 == 6:
        c[seed % 3] = 0.0
    r = rng.normal(size=3) * np.array([1e-5, 1e-5, 2e-7])
    if seed % 4 == 2:
        r[:2] = 0.0
    elif seed % 4 == 3:
        r[2] = 0.0
    return tuple(float(x) for x in r), rho, tuple(c)


# onset seeds 1819 and 4473: a first plane test stopped its Newton next to a support's
# kink and reported stick at 0.2 % and 0.55 % slip
@pytest.mark.parametrize(
    ("family", "seed"),
    [("onset", s) for s in (1819, 4473, *range(8))] + [("generic", s) for s in range(16)],
)
@pytest.mark.parametrize("margin", [-1e-3, 1e-3])
def test_stick_test_decides_either_side_of_the_friction_limit(
    family: str, seed: int, margin: float
) -> None:
    # scale the momentum so that min ψ on the plane is 1/(1 + margin): slip for a
    # positive margin, stick for a negative one (the conic solver gives the scale)
    r, rho, c = (_onset_problem if family == "onset" else _generic_problem)(seed)
    scale = _psi_min(r, rho, c) * (1.0 + margin)
    r = tuple(x * scale for x in r)
    mt, iz = 0.1, 3e-5
    prob = SupportProblem((mt, mt, iz, 0.0, 0.0, 0.0), r, rho, c, (0.0, 0.0, 0.0), 0.0,
                          (1 / mt, 1 / mt, 1 / iz))  # fmt: skip
    assert prob.stick_exact() == (margin < 0)
    if margin > 0 and prob.twist is not None:  # the recorded start is a slip: J < 0
        assert prob.objective(prob.twist) < 0.0
