"""The 1-D tipping limit with the platform's inertia (docs/model.md §2, §12).

A sliding platform accelerates, M_t a = F0 sin θ − F_c − σ μ N, and the d'Alembert force
−M_t a at the CoM height tilts it: the support loads of the orbit differ from the held
platform's.  The case: the worked example on a tall platform (CoM 25 mm above the ground
on supports 40 mm apart), where the held platform's loads stay well positive but the
sliding platform's rear support unloads.
"""

from __future__ import annotations

from dataclasses import replace
from functools import cache

import numpy as np
import pytest

from centripush.design.input.case import bundled_case, load_case
from centripush.models.hybrid import simulate
from centripush.models.parameters import Case, G, SupportGeometry
from centripush.models.periodic import periodic_orbit
from centripush.models.platform import (
    force_amplitude,
    platform_acceleration,
    support_load_minima,
    support_normal_forces,
)
from centripush.problems.compliance import ComplianceResult, optimise_compliance, with_design
from centripush.problems.requirements import tipping_rows
from centripush.problems.verification import static_push_case, steady_support_loads


def _tall(com_height: float = 0.025) -> Case:
    worked = load_case(bundled_case("worked-example"))
    geometry = SupportGeometry(0.02, -0.02, 0.005, com_height, needle_height=0.004)
    return replace(worked, platform=replace(worked.platform, geometry=geometry))


def test_loads_with_acceleration_balance_moments_about_the_com() -> None:
    # the platform does not pitch: the moments about the CoM balance, the d'Alembert
    # force −M_t a acting there; the ground friction follows from M_t a = u − F_c + f
    case = _tall()
    g = case.platform.geometry
    assert g is not None
    mt, ub, w = case.total_mass, case.actuator.unbalance, 950.0
    theta = np.linspace(0.0, 2 * np.pi, 301)
    fc = 0.05 + 0.02 * np.sin(2 * theta)
    acc = 3.0 * np.cos(theta + 0.4)
    front, rear = support_normal_forces(g, mt, ub, w, theta, contact_force=fc, acceleration=acc)
    f0 = force_amplitude(ub, w)
    fx, fz = f0 * np.sin(theta), -f0 * np.cos(theta)
    friction = mt * acc - fx + fc  # ground on platform, +x
    hc = g.com_height

    def moment(x: float, z: float, f_x: object, f_z: object) -> object:  # about the CoM
        return (x * f_z) - (z - hc) * f_x

    total = (
        moment(g.support_front, 0.0, 0.0, front)
        + moment(g.support_rear, 0.0, 0.0, rear)
        + moment(g.motor_offset, g.motor_height, fx, fz)
        + moment(g.support_front, g.needle_height, -fc, 0.0)
        + moment(0.0, 0.0, friction, 0.0)
    )
    assert np.max(np.abs(total)) < 1e-14
    np.testing.assert_allclose(front + rear, mt * G + f0 * np.cos(theta), rtol=1e-12)


@pytest.mark.parametrize("com_height", [0.004, 0.015, 0.025])
def test_closed_form_bounds_the_orbit_and_the_simulated_trace(com_height: float) -> None:
    # the rows' closed form (every mode at every phase, the force anywhere in its range)
    # is below the orbit's least loads; the orbit's agree with the hybrid run's trace
    case = _tall(com_height)
    res = periodic_orbit(case, derivatives=False)
    assert res.ok
    g = case.platform.geometry
    assert g is not None
    bound = support_load_minima(g, case.total_mass, case.actuator.unbalance,
                                case.actuator.speed, res.min_force, res.max_force,
                                friction=case.platform.friction)  # fmt: skip
    orbit = res.support_loads(case)
    weight = case.total_mass * G
    assert bound[0] <= orbit[0] + 1e-9 * weight and bound[1] <= orbit[1] + 1e-9 * weight
    sim = simulate(static_push_case(case), 1.2)
    traced = steady_support_loads(case, sim)
    # the trace is sampled where the integrator stepped (extrema, events): it sees the
    # orbit's least loads to the sampling of the phase
    np.testing.assert_allclose(traced, orbit, atol=5e-3 * weight)


def test_acceleration_of_the_trace_is_the_simulated_one() -> None:
    # platform_acceleration (Eq. 3 with the sample's velocity) against the finite
    # difference of the recorded velocity inside slips
    case = _tall()
    sim = simulate(static_push_case(case), 0.4)
    t, v = np.asarray(sim.t), np.asarray(sim.v_platform)
    w = case.actuator.speed
    a = platform_acceleration(case.total_mass, case.actuator.unbalance, w, w * t,
                              np.asarray(sim.contact_force), v, case.platform.friction)  # fmt: skip
    dt = np.diff(t)
    inside = (dt > 1e-7) & (v[:-1] != 0) & (v[1:] != 0) & (np.sign(v[:-1]) == np.sign(v[1:]))
    fd = np.diff(v)[inside] / dt[inside]
    mid = 0.5 * (a[:-1] + a[1:])[inside]
    scale = force_amplitude(case.actuator.unbalance, w) / case.total_mass
    assert np.max(np.abs(fd - mid)) < 2e-2 * scale


#: the design today's main (held-platform rows) chooses for the tall case: optimal, both
#: support rows slack (least front 114 mN, rear 124 mN by the held closed form)
MAIN_DESIGN = {"stiffness": 268.6769439784979, "damping": 0.0050000019128881535,
               "speed": 987.2423296483469}  # fmt: skip


@cache
def _tall_result() -> ComplianceResult:
    return optimise_compliance(_tall())


def test_tall_platform_passes_held_rows_but_tips_when_sliding() -> None:
    case = _tall()
    chosen = with_design(case, MAIN_DESIGN)
    res = periodic_orbit(chosen, derivatives=False)
    assert res.ok
    g = case.platform.geometry
    assert g is not None
    held = support_load_minima(g, case.total_mass, case.actuator.unbalance,
                               MAIN_DESIGN["speed"], res.min_force, res.max_force)  # fmt: skip
    assert min(held) > 0.1 * case.total_mass * G  # the rows without the inertial term pass
    # the orbit itself unloads the rear support: the sliding platform tips
    front, rear = res.support_loads(chosen)
    assert rear < -0.05 * case.total_mass * G < 0.0 < front
    rows = tipping_rows(case, speed=MAIN_DESIGN["speed"], min_force=res.min_force,
                        max_force=res.max_force)  # fmt: skip
    named = {r.name: r for r in rows}
    assert not named["support_rear_load"].met()


def test_tall_platform_design_is_infeasible_by_its_com_height() -> None:
    res = _tall_result()
    assert res.status == "infeasible", res.message
    assert res.binding == ("platform.geometry.com_height",)
    assert "rear support" in res.message and "com_height" in res.message


@pytest.mark.parametrize("com_height", [0.004, 0.025])
def test_closed_form_with_modes_casadi_gradient_against_finite_differences(
    com_height: float,
) -> None:
    # the optimiser's rows are CasADi expressions of (ω, F_min, F_max): their values are
    # the float form's and their gradient the finite difference's (away from a kink of
    # the least over the modes)
    import casadi as ca

    case = _tall(com_height)
    g = case.platform.geometry
    assert g is not None
    mt, ub, mu = case.total_mass, case.actuator.unbalance, case.platform.friction
    x = ca.MX.sym("x", 3)
    front, rear = support_load_minima(g, mt, ub, x[0], x[1], x[2], friction=mu)
    fn = ca.Function("rows", [x], [ca.vertcat(front, rear)])
    jac = ca.Function("rows_jacobian", [x], [ca.jacobian(ca.vertcat(front, rear), x)])
    point = np.array([950.0, 0.03, 0.09])
    floats = support_load_minima(g, mt, ub, *point, friction=mu)
    np.testing.assert_allclose(np.array(fn(point)).ravel(), floats, rtol=1e-13)
    steps = np.array([1e-3, 1e-7, 1e-7])
    fd = np.column_stack([
        (np.array(fn(point + e)).ravel() - np.array(fn(point - e)).ravel()) / (2 * e[i])
        for i, e in enumerate(np.diag(steps))
    ])  # fmt: skip
    np.testing.assert_allclose(np.array(jac(point)), fd, rtol=1e-6, atol=1e-9)
