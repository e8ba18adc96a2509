"""The tipping limit with the needle's force in the compliance problem (docs/model.md §2).

The case: the README's worked example with support geometry and a larger target force.
The ripple optimum already holds the least speed and the least peak force the target
allows, so the support-load row cannot trade against the objective: it binds where the
needle is as high as the force-free optimum tolerates (there its front support's least
load over the cycle is exactly zero), and a needle higher still makes the target
unreachable.  The needle height of the test is computed from the force-free optimum
with the closed form of ``models.platform.support_load_minima`` (checked against a
brute-force phase and force scan in ``tests/test_platform.py``); the hybrid verification
then checks the support loads along the simulated force trace.
"""

from __future__ import annotations

from dataclasses import replace

import pytest
from scipy.optimize import brentq

from centripush.design.input.case import bundled_case, load_case
from centripush.models.parameters import Case, G, SupportGeometry
from centripush.models.platform import support_load_minima
from centripush.problems.compliance import ComplianceResult, optimise_compliance, with_design
from centripush.problems.verification import steady_support_loads, verify_design

GEOMETRY = SupportGeometry(
    support_front=0.02, support_rear=-0.02, motor_height=0.005, com_height=0.004
)


def _with_needle(case: Case, height: float) -> Case:
    geometry = replace(GEOMETRY, needle_height=height)
    return replace(case, platform=replace(case.platform, geometry=geometry))


@pytest.fixture(scope="module")
def force_free() -> tuple[Case, ComplianceResult]:
    worked = load_case(bundled_case("worked-example"))
    case = replace(worked, requirements=replace(worked.requirements, mean_force=0.08))
    case = _with_needle(case, 0.0)
    return case, optimise_compliance(case)


@pytest.fixture(scope="module")
def tallest(force_free: tuple[Case, ComplianceResult]) -> tuple[Case, ComplianceResult]:
    """The needle height at which the force-free optimum's front load reaches zero."""
    case, res = force_free
    p = res.predicted

    def front(height: float) -> float:
        # the rows' closed form: held or sliding either way (the d'Alembert force at h_c)
        geometry = replace(GEOMETRY, needle_height=height)
        return float(support_load_minima(geometry, case.total_mass, case.actuator.unbalance,
                                         res.design["speed"], p.min_force, p.max_force,
                                         friction=case.platform.friction)[0])  # fmt: skip

    tall = _with_needle(case, brentq(front, 0.0, 0.2, xtol=1e-15, rtol=1e-15))
    return tall, optimise_compliance(tall)


def test_needle_free_rows_are_slack(force_free: tuple[Case, ComplianceResult]) -> None:
    case, res = force_free
    assert res.status == "optimal", res.message
    rows = {c.name: c for c in res.constraints}
    # h_n = 0: both least loads are the force-free closed form, well above zero
    assert rows["support_front_load"].margin > 0.05 * case.total_mass * G
    assert not rows["support_front_load"].active


def test_tipping_row_binds_for_the_tallest_needle(tallest: tuple[Case, ComplianceResult]) -> None:
    case, res = tallest
    assert res.status == "optimal", res.message
    row = next(c for c in res.constraints if c.name == "support_front_load")
    assert row.active and "support_front_load" in res.binding
    assert abs(row.margin) <= 1e-6 * case.total_mass * G
    assert row.multiplier > 0.0
    rear = next(c for c in res.constraints if c.name == "support_rear_load")
    assert rear.margin > 0.1 * case.total_mass * G and not rear.active


def test_verification_confirms_no_support_unloads(tallest: tuple[Case, ComplianceResult]) -> None:
    case, res = tallest
    v = verify_design(case, res.design, movable=False)
    check = next(c for c in v.checks if c.name == "no support unloads")
    assert check.ok, check.detail
    # along the trace the front support keeps some load: the closed form's worst phase,
    # peak force and mode (held, or sliding either way with the d'Alembert force) do not
    # coincide on the orbit (it is conservative)
    front, rear = steady_support_loads(with_design(case, res.design), v.static)
    assert 0.0 <= front < 0.05 * case.total_mass * G
    assert rear > 0.1 * case.total_mass * G


def test_a_taller_needle_makes_the_target_unreachable(
    tallest: tuple[Case, ComplianceResult],
) -> None:
    case, _ = tallest
    assert case.platform.geometry is not None
    taller = _with_needle(case, 1.02 * case.platform.geometry.needle_height)
    res = optimise_compliance(taller)
    assert res.status == "infeasible"
    assert res.binding == ("platform.geometry.needle_height",)
    assert "front support" in res.message


def test_push_report_shows_the_margin_per_support() -> None:
    from centripush.design.reporting.design_sections import summary_sections
    from centripush.design.reporting.kit import Table
    from centripush.problems.requirements import tipping_rows
    from centripush.problems.workflow.report_inputs import report_inputs

    paper = load_case(bundled_case("paper-platform"))
    case = _with_needle(paper, 0.02)
    inputs = report_inputs(case)
    blocks = summary_sections(inputs)[0].blocks
    margins = next(b for b in blocks if isinstance(b, Table) and b.rows[0][0].startswith("ω /"))
    rows = {r[0]: r for r in margins.rows}
    push = inputs.push
    assert push is not None
    traced = steady_support_loads(case, push.simulated)
    p = push.predicted
    closed = tipping_rows(case, speed=case.actuator.speed, min_force=p.min_force,
                          max_force=p.max_force)  # fmt: skip
    for i, side in enumerate(("front", "rear")):
        value, detail = rows[f"{side} support: least load"][1:]
        assert float(value.split()[0]) == pytest.approx(1e3 * traced[i], rel=1e-3)  # mN
        assert f"{float(closed[i].value) * 1e3:.4g}" in detail
