"""The joint problem (problems.joint): k, b, ω and the base in one CasADi problem."""

from __future__ import annotations

import math
from dataclasses import replace

import casadi as ca
import numpy as np
import pytest

from centripush.design.input.case import bundled_case, load_case
from centripush.design.reporting.hardware import hardware_summary
from centripush.models import beam
from centripush.models.materials import MATERIALS
from centripush.models.periodic import steady_state_function
from centripush.problems.base_sizing import size_base
from centripush.problems.compliance import optimise_compliance
from centripush.problems.joint import optimise_joint, pareto_front


@pytest.fixture(scope="module")
def worked():
    return load_case(bundled_case("worked-example"))


@pytest.fixture(scope="module")
def model(worked):
    return steady_state_function(worked)


@pytest.fixture(scope="module")
def sequential(worked, model):
    comp = optimise_compliance(worked, model=model)
    assert comp.ok, comp.message
    base = size_base(
        worked.base,
        worked.bounds,
        comp.design["stiffness"],
        peak_force=float(comp.predicted.max_force),
        speed=comp.design["speed"],
    )
    assert base.status == "optimal", base.message
    return comp, base


@pytest.fixture(scope="module")
def joint(worked, model, sequential):
    comp, base = sequential
    return optimise_joint(worked, compliance=comp, base=base, model=model, gauges_tried=2)


def _built_base(case, design):
    return replace(
        case.base,
        length=design["base_length"],
        width=design["base_width"],
        thickness=design["base_thickness"],
        needle_length=design["needle_length"],
    )


def test_joint_ripple_equals_sequential_when_base_constraints_do_not_bind(sequential, joint):
    # The ripple depends on (k, b, ω) only; the base constraints (stress, frequency,
    # buckling) can all be met at the sequential k (the GP found such a base), so the
    # joint optimum cannot beat the sequential ripple and must reach it.
    comp, _ = sequential
    assert joint.ok, joint.message
    assert joint.predicted.ripple == pytest.approx(comp.predicted.ripple, rel=0.01)
    assert joint.design["stiffness"] == pytest.approx(comp.design["stiffness"], rel=0.01)
    # mass comes second: no heavier than the sequential base of the same gauge choice
    _, base = sequential
    assert joint.base_mass <= base.objective * (1 + 1e-3)


def test_joint_base_satisfies_every_constraint(worked, joint):
    d = joint.design
    hw = hardware_summary(
        _built_base(worked, d), peak_force=float(joint.predicted.max_force), speed=d["speed"]
    )
    assert hw.ok, hw
    # the stiffness in the periodic model is the built base's (eq. 35 in series with the
    # needle), evaluated independently by design.reporting.hardware
    assert hw.assembly_stiffness == pytest.approx(d["stiffness"], rel=1e-9)
    lo, hi = worked.bounds.stiffness
    assert lo <= d["stiffness"] <= hi
    req = worked.requirements
    p = joint.predicted
    assert abs(p.mean_force / req.mean_force - 1) <= req.mean_force_tolerance
    assert p.time_constant <= req.time_constant_max * (1 + 1e-6)
    assert p.min_force > 0


def test_binding_frequency_requirement_costs_ripple(worked, model, sequential):
    """frequency_factor = 10: no base of the compliance optimum's k has ω_1 >= 10 ω (the
    sequential sizing is infeasible), so the joint problem must stiffen the manipulator
    until the first bending frequency (Rayleigh, needle as tip mass) reaches 10 ω.  The
    ripple rises against the sequential design and the built base meets every
    requirement, with the frequency one exactly on its bound."""
    comp, _ = sequential
    base = replace(worked.base, frequency_factor=10.0)
    case = replace(worked, base=base)
    seq = size_base(
        base,
        worked.bounds,
        comp.design["stiffness"],
        peak_force=float(comp.predicted.max_force),
        speed=comp.design["speed"],
    )
    assert seq.status == "infeasible"
    res = optimise_joint(case, compliance=comp, model=model, gauges_tried=3)
    assert res.ok, res.message
    assert res.predicted.ripple > comp.predicted.ripple * 1.05
    assert res.design["stiffness"] > comp.design["stiffness"]
    d = res.design
    hw = hardware_summary(
        _built_base(case, d), peak_force=float(res.predicted.max_force), speed=d["speed"]
    )
    assert hw.ok, hw
    assert hw.frequency_ratio == pytest.approx(10.0, rel=1e-5)
    assert "frequency" in {c.name for c in res.constraints if c.active}


def test_stiffness_chain_gradient_matches_finite_differences(worked):
    """d k / d(log L, log w) of the CasADi stiffness used by the joint problem against
    central differences of the numpy form of the same beam formulas."""
    mat = MATERIALS[worked.base.material]
    needle = MATERIALS[worked.base.needle_material]
    t = 100e-6
    kn = beam.needle_axial_stiffness(
        needle.youngs_modulus, worked.base.needle_diameter, worked.base.needle_length
    )
    x = ca.MX.sym("x", 2)
    k = beam.series_stiffness(
        beam.base_stiffness(mat.youngs_modulus, ca.exp(x[1]), t, ca.exp(x[0])), kn
    )
    jac = ca.Function("j", [x], [ca.jacobian(k, x)])
    x0 = np.log([6e-3, 4e-3])
    got = np.array(jac(x0)).ravel()

    def k_num(v):
        return beam.series_stiffness(
            beam.base_stiffness(mat.youngs_modulus, math.exp(v[1]), t, math.exp(v[0])), kn
        )

    h = 1e-6
    fd = [(k_num(x0 + h * e) - k_num(x0 - h * e)) / (2 * h) for e in np.eye(2)]
    np.testing.assert_allclose(got, fd, rtol=1e-6)


def test_pareto_front_ripple_falls_as_tau_max_relaxes(worked, model):
    # relaxing a constraint cannot raise the optimum: the front is non-increasing
    front = pareto_front(worked, [0.1, 0.2, 0.4], model=model)
    ripples = [comp.predicted.ripple for _, comp, _ in front]
    assert all(comp.ok for _, comp, _ in front)
    assert ripples[0] > ripples[1] > ripples[2]
    for _, comp, joint in front:
        assert joint is not None and joint.ok
        assert joint.predicted.ripple == pytest.approx(comp.predicted.ripple, rel=0.01)
