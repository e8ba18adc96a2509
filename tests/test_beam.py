"""Manipulator hardware formulas (models/beam.py) against closed forms and numerics."""

from __future__ import annotations

import math

import casadi as ca
import numpy as np
import pytest
from scipy.integrate import quad
from scipy.optimize import brentq

from centripush.models import beam

E_AL = 70e9  # Pa, TRO 2008 Table III
RHO_AL = 2700.0  # kg/m³
E_ST = 193e9  # Pa


def test_tro2008_table3_base_is_41_not_130() -> None:
    # TRO 2008 Table III: E = 70 GPa, L = 15 mm, t = 100 µm, w = 8 mm, stated 130 N/m.
    # Eq. 35 by hand: 70e9 * 8e-3 * (1e-4)^3 / (4 * (15e-3)^3) = 41.48 N/m.
    k = beam.base_stiffness(E_AL, 8e-3, 100e-6, 15e-3)
    assert k == pytest.approx(5.6e-4 / 1.35e-5, rel=1e-12)
    assert 40.0 < k < 43.0
    assert abs(k - 130.0) / 130.0 > 0.6


def test_base_stiffness_is_three_EI_over_L_cubed_and_matches_numeric_deflection() -> None:
    w, t, L = 5e-3, 200e-6, 20e-3
    inertia = beam.sheet_second_moment(w, t)
    assert beam.base_stiffness(E_AL, w, t, L) == pytest.approx(3 * E_AL * inertia / L**3)
    # independent: tip deflection by the unit-load method, δ = ∫ M m / (E I) dx with
    # M = F (L - x), m = (L - x); numerically integrated.
    force = 1e-3
    delta, _ = quad(lambda x: force * (L - x) ** 2 / (E_AL * inertia), 0.0, L)
    assert beam.base_stiffness(E_AL, w, t, L) == pytest.approx(force / delta, rel=1e-10)


def test_needle_axial_stiffness_mass_and_series() -> None:
    d, ln = 350e-6, 5e-3
    area = math.pi * d**2 / 4
    assert beam.needle_axial_stiffness(E_ST, d, ln) == pytest.approx(E_ST * area / ln)
    assert beam.needle_mass(8000.0, d, ln) == pytest.approx(8000.0 * area * ln)
    # compliances add: 1/k = 1/k1 + 1/k2
    assert beam.series_stiffness(100.0, 300.0) == pytest.approx(75.0)
    kb = beam.base_stiffness(E_AL, 8e-3, 100e-6, 15e-3)
    kn = beam.needle_axial_stiffness(E_ST, d, ln)
    k = beam.assembly_stiffness(E_AL, 8e-3, 100e-6, 15e-3, E_ST, d, ln)
    assert 1 / k == pytest.approx(1 / kb + 1 / kn, rel=1e-12)
    assert k < kb


def test_root_bending_stress_is_Mc_over_I() -> None:
    force, L, w, t = 0.05, 15e-3, 8e-3, 100e-6
    sigma = force * L * (t / 2) / beam.sheet_second_moment(w, t)  # M c / I
    assert beam.root_bending_stress(force, L, w, t) == pytest.approx(sigma, rel=1e-12)


def _exact_first_root(mass_ratio: float) -> float:
    """First root β of the clamped–free frequency equation with a tip mass.

    1 + cos β cosh β + r β (cos β sinh β − sin β cosh β) = 0, r = m_tip / m_beam
    (Rao, Vibration of Continuous Systems, clamped–mass-loaded Euler–Bernoulli beam).
    """

    def f(b: float) -> float:
        return (
            1
            + math.cos(b) * math.cosh(b)
            + mass_ratio * b * (math.cos(b) * math.sinh(b) - math.sin(b) * math.cosh(b))
        )

    return brentq(f, 1e-3, CANTILEVER_BRACKET, xtol=1e-14)


CANTILEVER_BRACKET = 1.8751040687119611 + 1e-9  # the root decreases with the tip mass


def _exact_frequency(w: float, t: float, L: float, tip_mass: float) -> float:
    m_beam = RHO_AL * w * t * L
    beta = _exact_first_root(tip_mass / m_beam)
    inertia = beam.sheet_second_moment(w, t)
    return beta**2 * math.sqrt(E_AL * inertia / (RHO_AL * w * t * L**4))


def test_exact_root_helper_reproduces_the_textbook_cantilever_root() -> None:
    assert _exact_first_root(0.0) == pytest.approx(beam.CANTILEVER_FIRST_ROOT, rel=1e-9)


def test_rayleigh_frequency_without_tip_mass_within_rayleigh_error() -> None:
    w, t, L = 8e-3, 100e-6, 15e-3
    ray = beam.first_bending_frequency(E_AL, RHO_AL, w, t, L, 0.0)
    exact = _exact_frequency(w, t, L, 0.0)
    # Rayleigh overestimates: sqrt(420/33)/1.8751² − 1 = 1.46 %
    assert ray == pytest.approx(exact * math.sqrt(420 / 33) / 1.8751040687**2, rel=1e-8)
    assert 0.0 < ray / exact - 1.0 < 0.015


@pytest.mark.parametrize("mass_ratio", [0.1, 1.0, 10.0])
def test_rayleigh_frequency_with_tip_mass_against_frequency_equation(mass_ratio: float) -> None:
    w, t, L = 8e-3, 100e-6, 15e-3
    tip = mass_ratio * RHO_AL * w * t * L
    ray = beam.first_bending_frequency(E_AL, RHO_AL, w, t, L, tip)
    exact = _exact_frequency(w, t, L, tip)
    err = ray / exact - 1.0
    assert 0.0 < err < 0.015  # an upper bound, never worse than with no tip mass
    if mass_ratio >= 10.0:
        assert err < 1e-4  # heavy tip: the static shape is nearly the mode


def test_needle_buckling_euler_clamped_free() -> None:
    d, ln = 350e-6, 5e-3
    inertia = math.pi * d**4 / 64
    p_cf = beam.needle_buckling_load(E_ST, d, ln)
    assert p_cf == pytest.approx(math.pi**2 * E_ST * inertia / (4 * ln**2), rel=1e-12)
    # clamped–free critical load is π² E I / (4 L²): a quarter of the pinned–pinned one
    assert beam.needle_buckling_load(E_ST, d, ln, 1.0) == pytest.approx(4 * p_cf)


def test_needle_buckling_against_numeric_eigenvalue() -> None:
    # Independent: finite-difference eigenvalue of E I y'''' + P y'' = 0 for the
    # clamped–free column, written as E I θ'' + P θ = 0 for the slope θ = y' with
    # θ(0) = 0 (clamped) and θ'(L) = 0 (free end: no moment).
    d, ln, n = 300e-6, 4e-3, 800
    inertia = math.pi * d**4 / 64
    h = ln / n
    # unknowns θ_1..θ_n (θ_0 = 0); ghost node θ_{n+1} = θ_{n-1} for θ'(L) = 0
    a = np.zeros((n, n))
    for i in range(n):
        a[i, i] = 2.0
        if i > 0:
            a[i, i - 1] = -1.0
        if i < n - 1:
            a[i, i + 1] = -1.0
    a[n - 1, n - 2] = -2.0
    lam = np.min(np.linalg.eigvals(a).real) / h**2
    p_numeric = E_ST * inertia * lam
    assert beam.needle_buckling_load(E_ST, d, ln) == pytest.approx(p_numeric, rel=1e-4)


def test_formulas_accept_casadi_symbols() -> None:
    w, L = ca.SX.sym("w"), ca.SX.sym("L")
    k = beam.assembly_stiffness(E_AL, w, 100e-6, L, E_ST, 350e-6, 5e-3)
    om = beam.first_bending_frequency(E_AL, RHO_AL, w, 100e-6, L, 1e-5)
    f = ca.Function("f", [w, L], [k, om])
    k_num, om_num = f(8e-3, 15e-3)
    assert float(k_num) == pytest.approx(
        beam.assembly_stiffness(E_AL, 8e-3, 100e-6, 15e-3, E_ST, 350e-6, 5e-3), rel=1e-12
    )
    assert float(om_num) == pytest.approx(
        beam.first_bending_frequency(E_AL, RHO_AL, 8e-3, 100e-6, 15e-3, 1e-5), rel=1e-12
    )
    # gradient check against central differences (STYLE.md: every CasADi expression)
    jac = ca.Function("j", [w, L], [ca.jacobian(k, ca.vertcat(w, L))])
    x0 = np.array([8e-3, 15e-3])
    g = np.array(jac(*x0)).ravel()
    for i in range(2):
        dx = np.zeros(2)
        dx[i] = 1e-6 * x0[i]
        fd = (float(f(*(x0 + dx))[0]) - float(f(*(x0 - dx))[0])) / (2 * dx[i])
        assert g[i] == pytest.approx(fd, rel=1e-6)
