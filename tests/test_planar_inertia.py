"""Support loads with the platform's inertia: the d'Alembert force −M_t a at the CM height
(docs/model.md §12), checked along planar runs against an independent balance."""

from __future__ import annotations

import math
from dataclasses import replace
from functools import cache

import numpy as np
import pytest
from planar_cases import planar

from centripush.models.parameters import G, SupportGeometry
from centripush.models.planar import PlanarCase, PlanarResult, simulate_planar
from centripush.models.platform import support_normal_forces

SPEED = 1050.0  # rad/s, below this platform's lift-off (about 1150 rad/s)
COM_HEIGHT = 0.008  # m
MOTOR_HEIGHT = 0.004  # m


def _tall(push: bool, com_height: float = COM_HEIGHT) -> PlanarCase:
    """The symmetric test platform with its CM 8 mm and the motor axes 4 mm high."""
    case = planar(push=push, left=SPEED, right=SPEED, motor_z=MOTOR_HEIGHT)
    return replace(case, platform=replace(case.platform, com_height=com_height))


def _asymmetric_tall() -> PlanarCase:
    """Unequal motors (880 and 820 rad/s: at 1050 the motors drifting into phase tip it)
    off the axis and a skewed support triangle: the platform turns, so both tilting
    balances and the yaw coupling of the loads are exercised."""
    case = _tall(push=False)
    motors = (
        replace(case.motors[0], position=(0.003, 0.015, MOTOR_HEIGHT), speed=880.0),
        replace(case.motors[1], position=(-0.002, -0.015, MOTOR_HEIGHT), speed=820.0,
                phase=0.3),
    )  # fmt: skip
    plat = replace(case.platform, supports=((0.021, 0.002), (-0.015, 0.018), (-0.016, -0.019)))
    return replace(case, motors=motors, platform=plat)


@cache
def _run(name: str) -> tuple[PlanarCase, PlanarResult]:
    case = {"free": _tall(False), "push": _tall(True), "turning": _asymmetric_tall()}[name]
    res = simulate_planar(case, 0.6)
    assert res.status in ("ok", "not_steady"), res.message
    return case, res


def _independent_loads(case: PlanarCase, res: PlanarResult) -> np.ndarray:
    """The loads of each step of ``res`` from its trajectory, by a balance solved here.

    Per step k → k+1: the acceleration a = (V_{k+1} − V_k)/h (finite difference of the
    recorded CM velocity, rotated into the body frame at the mean heading), the motor
    forces' step means (sin θ and cos θ integrated exactly), the needle force the mean of
    the recorded forces at the step's ends along the face normal; every force a 3-D vector
    at its point, the d'Alembert force −M_t a at the CM; the three loads from the vertical
    balance and the moments about the body x and y axes through the origin (3×3 solve).
    """
    h = res.step
    t0, t1 = res.t[:-1], res.t[1:]
    phi = 0.5 * (res.heading[:-1] + res.heading[1:])
    c, s = np.cos(phi), np.sin(phi)
    dv = np.diff(res.velocity[:, :2], axis=0) / h
    acc = np.column_stack((c * dv[:, 0] + s * dv[:, 1], -s * dv[:, 0] + c * dv[:, 1]))
    mt = case.total_mass
    sup = np.array(case.platform.supports)
    matrix = np.array([np.ones(3), sup[:, 1], -sup[:, 0]])  # rows: Σ N, Σ y N, Σ −x N
    out = np.empty((len(t0), 3))
    nx, ny = case.needle.direction
    fc = 0.5 * (res.contact_force[:-1] + res.contact_force[1:])
    # the needle force on the platform, body frame: −F_c along the ground-frame face normal
    fnb = np.column_stack((-fc * (c * nx + s * ny), -fc * (-s * nx + c * ny)))
    for k in range(len(t0)):
        moment = np.zeros(3)
        vertical = -mt * G
        for m in case.motors:
            th0, th1 = m.speed * t0[k] + m.phase, m.speed * t1[k] + m.phase
            msin = (math.cos(th0) - math.cos(th1)) / (m.speed * h)
            mcos = (math.sin(th1) - math.sin(th0)) / (m.speed * h)
            amp = m.unbalance * m.speed**2
            f = amp * np.array([msin * m.forward[0], msin * m.forward[1], -mcos])
            vertical += f[2]
            moment += np.cross(np.array(m.position), f)
        tip = np.array(case.needle.tip)
        moment += np.cross(tip, np.array([fnb[k, 0], fnb[k, 1], 0.0]))
        com = np.array([0.0, 0.0, case.platform.com_height])
        moment += np.cross(com, np.array([-mt * acc[k, 0], -mt * acc[k, 1], 0.0]))
        # Σ N_i = −vertical; Σ y_i N_i + M_x = 0; Σ (−x_i) N_i − M_y = 0 ... as moments of
        # the supports' N e_z at (x_i, y_i, 0): (y_i N_i, −x_i N_i)
        rhs = np.array([-vertical, -moment[0], -moment[1]])
        out[k] = np.linalg.solve(matrix, rhs)
    return out


def _window(res: PlanarResult) -> slice:
    assert res.metrics is not None
    i0 = int(np.searchsorted(res.t, res.metrics.window[0] - 0.5 * res.step))
    return slice(i0, len(res.t) - 1)  # steps starting in the window


@pytest.mark.parametrize("name", ["free", "push", "turning"])
def test_least_loads_agree_with_an_independent_balance(name: str) -> None:
    # the d'Alembert moment of an 8 mm high CM at 1050 rad/s moves the least loads by
    # tens of per cent; the recorded loads must carry it (MODEL.md §12)
    case, res = _run(name)
    ref = _independent_loads(case, res)
    w = _window(res)
    recorded = res.support_loads[1:][w].min(axis=0)
    independent = ref[w].min(axis=0)
    np.testing.assert_allclose(recorded, independent, rtol=0.03)
    # and the term matters here: without it the least loads differ by far more than 3 %
    static = _independent_loads(replace(case, platform=replace(case.platform, com_height=1e-12)),
                                res)[w].min(axis=0)  # fmt: skip
    assert np.max(np.abs(static / independent - 1.0)) > 0.1


@pytest.mark.parametrize("name", ["free", "push", "turning"])
def test_balance_with_the_inertial_term_at_every_step(name: str) -> None:
    # residual of the vertical balance and of the two moment balances, every step of the
    # run: round-off where the scheme's loads are exactly the recorded data's (free runs),
    # the needle force's discretisation for a push (its step estimate is not recorded)
    case, res = _run(name)
    ref = _independent_loads(case, res)
    rec = res.support_loads[1:]
    sup = np.array(case.platform.supports)
    weight = case.weight
    vertical = np.abs(rec.sum(axis=1) - ref.sum(axis=1))
    moments = np.abs((rec - ref) @ sup) / np.max(np.abs(sup))
    # free: round-off; turning: the heading inside refined steps (each sub-step rotates
    # its Δv at its own midpoint heading); push: the needle force's step estimate
    tol = {"free": 1e-10, "turning": 1e-7, "push": 1e-5}[name]
    assert np.max(vertical) < 1e-10 * weight  # the sub-steps' trigonometric differences
    assert np.max(moments) < tol * weight, np.max(moments) / weight


def test_straight_motion_does_not_depend_on_the_com_height() -> None:
    # with every support sliding one way the friction is μ Σ N_i: the tilt moves load
    # between the supports, not the motion (the 1-D reduction keeps holding)
    _, res = _run("push")
    low = simulate_planar(_tall(True, com_height=1e-4), 0.6)
    np.testing.assert_allclose(low.velocity, res.velocity, rtol=0, atol=1e-12)
    assert not np.allclose(low.support_loads, res.support_loads, rtol=1e-3)


def test_planar_loads_reduce_to_the_one_d_support_forces() -> None:
    # the symmetric planar case is the 1-D geometry with lines of supports: N_a is the
    # front load, N_b + N_c the rear, with the same motors, needle force and acceleration
    case, res = _run("push")
    a, b, _ = case.platform.supports
    geom = SupportGeometry(a[0], b[0], MOTOR_HEIGHT, COM_HEIGHT, 0.0, case.needle.tip[2])
    h = res.step
    rec = res.support_loads[1:]
    t0, t1 = res.t[:-1], res.t[1:]
    acc = np.diff(res.velocity[:, 0]) / h
    fc = 0.5 * (res.contact_force[:-1] + res.contact_force[1:])
    # the 1-D forms are pointwise in θ: integrate over each step by Simpson's rule
    parts = []
    for tt, wgt in ((t0, 1.0), (0.5 * (t0 + t1), 4.0), (t1, 1.0)):
        th = SPEED * tt
        f, r = support_normal_forces(geom, case.total_mass, 2 * case.motors[0].unbalance,
                                     SPEED, th, contact_force=fc, acceleration=acc)  # fmt: skip
        parts.append((wgt * f, wgt * r))
    front = sum(p[0] for p in parts) / 6.0
    rear = sum(p[1] for p in parts) / 6.0
    scale = case.weight
    assert np.max(np.abs(front - rec[:, 0])) < 2e-3 * scale
    assert np.max(np.abs(rear - rec[:, 1] - rec[:, 2])) < 2e-3 * scale


def test_sliding_tipping_speed_from_the_dynamics() -> None:
    # the held closed form (a = 0) is not the sliding platform's limit: with the CM 15 mm
    # high the free run tips well below it, at the speed the bisection reports
    from centripush.models.planar import tipping_speed
    from centripush.models.planar.dynamics import SLIDING_TIP_DURATION, tipping_speed_sliding

    case = _tall(False, com_height=0.015)
    held, _ = tipping_speed(case)
    sliding, support = tipping_speed_sliding(case, held)
    assert sliding is not None and support in ("a", "b", "c")
    assert sliding < 0.95 * held

    def run(w: float) -> PlanarResult:
        c = replace(case, push=False, motors=tuple(replace(m, speed=w) for m in case.motors))
        return simulate_planar(c, SLIDING_TIP_DURATION)

    assert run(sliding).tipping and not run(0.997 * sliding).tipping
