"""Base sizing by geometric programming (problems/base_sizing.py) and design/reporting/hardware.py.

References: a brute-force enumeration over a grid of dimensions (the feasible-grid
minimum, evaluated with models.beam and numpy only), closed forms, and finite
differences of the optimum for the duals.
"""

from __future__ import annotations

import math
from dataclasses import replace

import pytest
from oracles import enumerate_base

from centripush.design.reporting.hardware import hardware_summary
from centripush.models import beam
from centripush.models.materials import MATERIALS, SHEET_GAUGES
from centripush.models.parameters import Base, Bounds
from centripush.problems.base_sizing import (
    TRO2008_STATED_STIFFNESS,
    TRO2008_TABLE_III,
    analyse_base,
    size_base,
)

BASE = Base(material="Al 6061-T6", needle_material="stainless 304")
SPEED = 900.0  # rad/s, paper Fig. 8-10


def _compare_per_gauge(gp, brute) -> None:
    """GP optimum <= feasible-grid minimum <= GP optimum (1 + 1 %), gauge by gauge."""
    checked = 0
    for row in gp.gauges:
        grid = brute.per_gauge[row.thickness]
        if row.status == "infeasible":
            assert grid is None, f"t = {row.thickness}: GP infeasible, grid feasible"
            continue
        assert grid is not None, f"t = {row.thickness}: GP optimal, no feasible grid point"
        assert row.objective <= grid * (1 + 1e-6)
        assert grid <= row.objective * 1.01
        checked += 1
    assert checked >= 3
    assert gp.objective <= brute.objective * (1 + 1e-6)
    assert brute.objective <= gp.objective * 1.01


@pytest.mark.parametrize(
    ("target", "peak_force", "objective"),
    [
        (1000.0, 0.2, "mass"),  # stress-limited
        (1000.0, 0.2, "footprint"),
        (1e5, 0.2, "mass"),  # width bound active
        (300.0, 0.05, "mass"),
    ],
)
def test_gp_matches_enumeration_exact_target(target, peak_force, objective) -> None:
    gp = size_base(BASE, Bounds(), target, peak_force, SPEED, objective)
    assert gp.status == "optimal"
    assert gp.assembly_stiffness == pytest.approx(target, rel=1e-6)
    brute = enumerate_base(BASE, Bounds(), target, peak_force, SPEED, objective, points=60)
    _compare_per_gauge(gp, brute)


@pytest.mark.parametrize("objective", ["mass", "footprint"])
def test_gp_matches_enumeration_band_target(objective) -> None:
    band = (900.0, 1100.0)
    gp = size_base(BASE, Bounds(), band, 0.1, SPEED, objective)
    assert gp.status == "optimal"
    assert band[0] * (1 - 1e-6) <= gp.assembly_stiffness <= band[1] * (1 + 1e-6)
    brute = enumerate_base(BASE, Bounds(), band, 0.1, SPEED, objective, points=1500)
    _compare_per_gauge(gp, brute)


def test_needle_length_enumerated_shortest_wins_and_matches_enumeration() -> None:
    bounds = Bounds(needle_length=(3e-3, 10e-3))
    gp = size_base(BASE, bounds, 500.0, 0.1, SPEED, "mass", needle_samples=4)
    assert gp.status == "optimal"
    assert gp.needle_length == pytest.approx(3e-3)
    brute = enumerate_base(BASE, bounds, 500.0, 0.1, SPEED, "mass", points=60, needle_samples=4)
    assert brute.needle_length == pytest.approx(3e-3)
    _compare_per_gauge(gp, brute)


def test_optimum_satisfies_every_constraint_by_independent_evaluation() -> None:
    gp = size_base(BASE, Bounds(), 800.0, 0.1, SPEED)
    assert gp.status == "optimal"
    assert gp.thickness in SHEET_GAUGES
    mat, nd = MATERIALS[BASE.material], MATERIALS[BASE.needle_material]
    L, w, t = gp.length, gp.width, gp.thickness
    m_n = beam.needle_mass(nd.density, BASE.needle_diameter, BASE.needle_length)
    sigma = beam.root_bending_stress(0.1, L, w, t)
    assert sigma <= mat.fatigue_limit / BASE.safety_factor * (1 + 1e-6)
    om1 = beam.first_bending_frequency(mat.youngs_modulus, mat.density, w, t, L, m_n)
    assert om1 >= BASE.frequency_factor * SPEED * (1 - 1e-6)
    k = beam.assembly_stiffness(
        mat.youngs_modulus, w, t, L, nd.youngs_modulus, BASE.needle_diameter, BASE.needle_length
    )
    assert k == pytest.approx(800.0, rel=1e-6)
    assert gp.objective == pytest.approx(mat.density * L * w * t + m_n, rel=1e-6)
    assert 2e-3 * (1 - 1e-6) <= L <= 40e-3 * (1 + 1e-6)
    assert 1e-3 * (1 - 1e-6) <= w <= 20e-3 * (1 + 1e-6)
    assert all(m >= -1e-6 for name, m in gp.relative_margins.items() if name != "stiffness")


def test_stress_limited_minimum_mass_closed_form() -> None:
    # With the stiffness equality and the root stress both active, eliminating w and L
    # gives m_base = 9 ρ E F² / (σ_a² k_req), independent of the gauge (spring energy
    # per unit volume of a stress-limited bending spring).
    gp = size_base(BASE, Bounds(), 1000.0, 0.2, SPEED)
    assert set(gp.active) == {"stiffness", "root_stress"}
    mat, nd = MATERIALS[BASE.material], MATERIALS[BASE.needle_material]
    sigma_a = mat.fatigue_limit / BASE.safety_factor
    k_n = beam.needle_axial_stiffness(nd.youngs_modulus, BASE.needle_diameter, 5e-3)
    k_req = 1 / (1 / 1000.0 - 1 / k_n)
    m_n = beam.needle_mass(nd.density, BASE.needle_diameter, 5e-3)
    expected = 9 * mat.density * mat.youngs_modulus * 0.2**2 / (sigma_a**2 * k_req) + m_n
    assert gp.objective == pytest.approx(expected, rel=1e-6)


@pytest.mark.parametrize(
    ("target", "peak_force", "objective"),
    [
        (1000.0, 0.2, "mass"),
        (1000.0, 0.2, "footprint"),
        (1e5, 0.2, "mass"),
        (300.0, 0.05, "mass"),
        ((900.0, 1100.0), 0.1, "mass"),
    ],
)
def test_duals_nonzero_exactly_on_active_constraints(target, peak_force, objective) -> None:
    gp = size_base(BASE, Bounds(), target, peak_force, SPEED, objective)
    assert gp.status == "optimal"
    assert gp.active, "an optimum of this problem always has an active constraint"
    for name, dual in gp.duals.items():
        if name in gp.active:
            assert abs(dual) > 1e-3, f"{name} active with dual {dual}"
        else:
            assert abs(dual) < 1e-5, f"{name} inactive with dual {dual}"


def test_duals_are_log_log_sensitivities() -> None:
    # finite differences of log(objective*) with the gauge held fixed
    t = size_base(BASE, Bounds(), 1000.0, 0.2, SPEED).thickness
    fixed = replace(BASE, thickness=t)
    ref = size_base(fixed, Bounds(), 1000.0, 0.2, SPEED)
    eps = 1e-3
    # root stress: a stress limit higher by (1 + eps) lowers log f* by λ·log(1 + eps)
    relaxed = size_base(
        replace(fixed, safety_factor=BASE.safety_factor / (1 + eps)), Bounds(), 1000.0, 0.2, SPEED
    )
    slope = -(math.log(relaxed.objective) - math.log(ref.objective)) / math.log1p(eps)
    assert slope == pytest.approx(ref.duals["root_stress"], rel=1e-3)
    # stiffness equality: ν = -d log f* / d log k_req (k_req ≈ k*, the needle is 3.7e6 N/m);
    # stress-limited, a stiffer spring is lighter (m ∝ 1/k_req), so ν > 0
    k_n = ref.needle_stiffness
    up = size_base(fixed, Bounds(), 1000.0 * (1 + eps), 0.2, SPEED)
    k_req = [1 / (1 / k - 1 / k_n) for k in (1000.0, 1000.0 * (1 + eps))]
    slope = -(math.log(up.objective) - math.log(ref.objective)) / math.log(k_req[1] / k_req[0])
    assert slope == pytest.approx(ref.duals["stiffness"], rel=1e-3)


def test_infeasible_target_above_reachable_names_stiffness() -> None:
    # needle k_n = 3.7e6 N/m (350 µm, 5 mm, stainless): k* = 3.6e6 needs
    # k_base = 1.2e8 N/m, beyond E w t³/(4 L³) = 4.3e7 N/m at w = 20 mm, t = 1 mm, L = 2 mm.
    res = size_base(BASE, Bounds(), 3.6e6, 0.1, SPEED)
    assert res.status == "infeasible"
    assert res.binding == ("stiffness",)
    assert "stiffness" in res.message and "ranges over" in res.message
    assert all(g.status == "infeasible" for g in res.gauges)


def test_infeasible_target_above_needle_stiffness() -> None:
    res = size_base(BASE, Bounds(), 5e6, 0.1, SPEED)
    assert res.status == "infeasible"
    assert res.binding == ("stiffness",)
    assert "needle's own axial stiffness" in res.message


def test_infeasible_buckling() -> None:
    # 100 µm, 10 mm stainless needle: P_cr = π² E π d⁴/64 / (2 L)² = 0.023 N < 3 x 0.05 N
    thin = replace(BASE, needle_diameter=100e-6, needle_length=10e-3)
    res = size_base(thin, Bounds(), 500.0, 0.05, SPEED)
    assert res.status == "infeasible"
    assert res.binding == ("buckling",)
    assert "buckling" in res.message and "at most" in res.message


def test_infeasible_frequency_names_frequency() -> None:
    # ff ω = 15000 rad/s needs k_base >= (15000)² m_n = 866 N/m > 100 N/m whatever the
    # dimensions: the frequency requirement (or the stiffness target) must give.
    res = size_base(BASE, Bounds(), 100.0, 0.01, 5000.0)
    assert res.status == "infeasible"
    assert set(res.binding) == {"stiffness", "frequency"}
    assert "natural frequency" in res.message


def test_infeasible_stress_names_root_stress() -> None:
    # 2 N: buckling (P_cr = 14 N >= 6 N) passes, no sheet carries the stress at 1000 N/m
    res = size_base(BASE, Bounds(), 1000.0, 2.0, SPEED)
    assert res.status == "infeasible"
    assert "root_stress" in res.binding and "frequency" not in res.binding
    assert "root stress" in res.message


def test_gauge_filter_and_fixed_thickness() -> None:
    res = size_base(BASE, Bounds(base_thickness=(90e-6, 210e-6)), 1000.0, 0.1, SPEED)
    assert tuple(g.thickness for g in res.gauges) == (100e-6, 120e-6, 150e-6, 200e-6)
    fixed = size_base(replace(BASE, thickness=150e-6), Bounds(), 1000.0, 0.1, SPEED)
    assert fixed.thickness == 150e-6 and len(fixed.gauges) == 1
    with pytest.raises(ValueError, match=r"bounds\.base_thickness"):
        size_base(BASE, Bounds(base_thickness=(1.1e-3, 2e-3)), 1000.0, 0.1, SPEED)
    with pytest.raises(ValueError, match="objective"):
        size_base(BASE, Bounds(), 1000.0, 0.1, SPEED, "volume")
    with pytest.raises(ValueError, match=r"base\.material"):
        size_base(replace(BASE, material="unobtainium"), Bounds(), 1000.0, 0.1, SPEED)


def test_tro2008_table3_base_analysed() -> None:
    # TRO 2008 Table III: L = 15 mm, w = 8 mm, t = 100 µm; eq. 35 gives ~41 N/m,
    # the paper states 130 N/m.  With E = 70.3 GPa (5052-H32): 70.3e9 * 8e-3 * 1e-12 /
    # (4 * 3.375e-6) = 41.66 N/m.
    a = analyse_base(TRO2008_TABLE_III, 0.03, 947.0)
    assert a.base_stiffness == pytest.approx(70.3e9 * 8e-3 * 1e-12 / (4 * (15e-3) ** 3))
    assert a.base_stiffness / TRO2008_STATED_STIFFNESS == pytest.approx(0.32, abs=0.01)
    assert a.assembly_stiffness < a.base_stiffness
    # 30 mN (TRO 2008 Fig. 15 mean force): 6 F L / (w t²) = 33.75 MPa < 117/2 MPa
    assert a.root_stress == pytest.approx(33.75e6)
    # relative margin (problems.requirements): (limit − stress) / limit
    assert a.relative_margins["root_stress"] == pytest.approx(1 - 33.75 / 58.5)


def test_analyse_base_requires_dimensions() -> None:
    with pytest.raises(ValueError, match=r"base\.width"):
        analyse_base(replace(TRO2008_TABLE_III, width=None), 0.03, 947.0)


def test_hardware_summary_ratios_and_flags() -> None:
    h = hardware_summary(TRO2008_TABLE_III, 0.03, 947.0)
    a = analyse_base(TRO2008_TABLE_III, 0.03, 947.0)
    assert h.stress_ratio == pytest.approx(a.root_stress / (117e6 / 2.0))
    assert h.frequency_ratio == pytest.approx(a.natural_frequency / 947.0)
    assert h.buckling_ratio == pytest.approx(a.buckling_load / 0.03)
    # ω_1 ≈ 2000 rad/s ≈ 2.1 ω: below the default factor 3, so the massless-spring
    # assumption of the model is marginal for the TRO base.
    assert h.stress_ok and h.buckling_ok and not h.frequency_ok and not h.ok
    relaxed = hardware_summary(replace(TRO2008_TABLE_III, frequency_factor=2.0), 0.03, 947.0)
    assert relaxed.ok
    with pytest.raises(ValueError, match=r"base\.length, base\.thickness"):
        hardware_summary(replace(TRO2008_TABLE_III, length=None, thickness=None), 0.03, 947.0)
    with pytest.raises(ValueError, match="peak_force"):
        hardware_summary(TRO2008_TABLE_III, 0.0, 947.0)
