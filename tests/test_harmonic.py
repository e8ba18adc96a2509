"""The paper's linear model (Eq. 4–6) against an independent time integration."""

from __future__ import annotations

import math

import casadi as ca
import numpy as np
import pytest
from scipy.integrate import solve_ivp

from centripush.design.input.case import bundled_case, load_case
from centripush.models.harmonic import linear_function, linear_response
from centripush.models.parameters import replace_dotted


@pytest.fixture(scope="module")
def case():
    return load_case(bundled_case("needle-fig9"))


def test_amplitude_and_phase_against_time_integration(case):
    # well damped so that the transient dies within 0.8 s; the steady oscillation of
    # M δ'' + b δ' + k δ = F0 sin ωt + F̄ is the reference (scipy RK45, tight tolerances)
    c = replace_dotted(case, {"manipulator.damping": 5.0})
    fbar = 0.02
    lin = linear_response(c, fbar)
    m, k, b, w = c.total_mass, 1000.0, 5.0, c.actuator.speed
    f0 = c.force_amplitude

    def rhs(t, y):
        return [y[1], (f0 * math.sin(w * t) + fbar - k * y[0] - b * y[1]) / m]

    t_end = 0.8  # s: the transient decays as exp(−b t / 2M_t) = e^−20
    sol = solve_ivp(rhs, (0, t_end), [fbar / k, 0.0], rtol=1e-10, atol=1e-14, dense_output=True)
    ts = np.linspace(t_end - 2 * c.period, t_end, 4001)
    d = sol.sol(ts)[0]
    amp = 0.5 * (d.max() - d.min())
    assert amp == pytest.approx(lin.B, rel=1e-4)
    assert d.min() == pytest.approx(lin.min_compression, rel=1e-4)
    # Eq. 4 form: y = l0 − δ = A0 + B cos(ωt + α)
    y = c.manipulator.natural_length - d
    model = lin.A0 + lin.B * np.cos(w * ts + lin.alpha)
    assert np.max(np.abs(y - model)) < 1e-4 * lin.B
    # Eq. 6: F_m = k δ + b δ'
    force = k * d + b * sol.sol(ts)[1]
    assert 0.5 * (force.max() - force.min()) == pytest.approx(
        lin.force_amplitude_transmitted, rel=1e-4
    )


def test_eq5_lhs_peaks_at_resonance(case):
    # Fig. 8: the left side of Eq. 5 peaks at k = M_t ω² (light damping)
    ks = np.geomspace(1e4, 1e6, 2001)
    lhs = [
        linear_response(replace_dotted(case, {"manipulator.stiffness": k}), 0.01).eq5_lhs
        for k in ks
    ]
    k_peak = ks[int(np.argmax(lhs))]
    assert k_peak == pytest.approx(case.total_mass * case.actuator.speed**2, rel=0.01)


def test_casadi_matches_numeric_and_gradient(case):
    fn = linear_function()
    args = [1000.0, 0.1, 900.0, case.total_mass, case.actuator.unbalance, 0.02, 15e-3]
    lin = linear_response(case, 0.02)
    out = fn(*args)
    names = fn.name_out()
    got = {n: float(v) for n, v in zip(names, out, strict=True)}
    assert got["ripple"] == pytest.approx(lin.ripple, rel=1e-12)
    assert got["eq5_lhs"] == pytest.approx(lin.eq5_lhs, rel=1e-12)
    # d ripple / dk against central differences
    k = ca.MX.sym("k")
    expr = fn(k, *args[1:])[names.index("ripple")]
    g = ca.Function("g", [k], [ca.jacobian(expr, k)])
    h = 1e-3
    fd = (
        linear_response(replace_dotted(case, {"manipulator.stiffness": 1000 + h}), 0.02).ripple
        - linear_response(replace_dotted(case, {"manipulator.stiffness": 1000 - h}), 0.02).ripple
    ) / (2 * h)
    assert float(g(1000.0)) == pytest.approx(fd, rel=1e-6)
