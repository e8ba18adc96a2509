"""A push that settles within one period has no τ (docs/model.md §4).

The stiff needle on the paper platform (k = 5198.7 N/m at ω = 905.8 rad/s, T = 6.94 ms)
reaches 63.2 % of its steady centred mean inside the first period: the periodic model's
quadrature gives 0 there and the hybrid run 0.45 ms.  Every result reports
``time_constant`` null with ``time_constant_below`` = T and the reason "settles within
one period"; the τ requirement row counts it as met; no study row is ``ok`` with a τ
below one period.
"""

from __future__ import annotations

import json
import math
from dataclasses import replace
from pathlib import Path

import pytest

from centripush.design.input.case import bundled_case, load_case
from centripush.design.study import read_results, run_study, study_from_dict
from centripush.models.conventions import settles_message, split_time_constant
from centripush.models.parameters import Case, replace_dotted
from centripush.models.periodic import periodic_json, periodic_orbit
from centripush.problems.compliance import orbit_rows
from centripush.problems.requirements import time_constant_row

STIFF = {"manipulator.stiffness": 5198.7, "actuator.speed": 905.8}
PERIOD = 2.0 * math.pi / STIFF["actuator.speed"]


@pytest.fixture(scope="module")
def stiff() -> Case:
    return replace_dotted(load_case(bundled_case("paper-platform")), STIFF)


def _with_tau_max(case: Case, tau_max: float) -> Case:
    return replace(case, requirements=replace(case.requirements, time_constant_max=tau_max))


def test_split_never_gives_zero() -> None:
    assert split_time_constant(0.0, PERIOD) == (None, PERIOD)
    assert split_time_constant(0.5 * PERIOD, PERIOD) == (None, PERIOD)
    assert split_time_constant(2.0 * PERIOD, PERIOD) == (2.0 * PERIOD, None)
    assert split_time_constant(None, PERIOD) == (None, None)
    assert split_time_constant(math.nan, PERIOD) == (None, None)
    assert settles_message(PERIOD) == "settles within one period (T = 6.94 ms)"


def test_periodic_reports_no_tau_below_one_period(stiff: Case) -> None:
    res = periodic_orbit(stiff, derivatives=False)
    assert res.status == "ok" and res.ok  # a valid answer: τ is null with its reason
    assert res.time_constant is None
    assert res.time_constant_below == pytest.approx(PERIOD, rel=1e-12)
    data = periodic_json(res)
    assert data["status"] == "ok" and data["time_constant"] is None
    assert data["time_constant_below"] == pytest.approx(PERIOD, rel=1e-12)
    assert "time_constant: settles within one period (T = 6.94 ms)" in data["message"]


def test_periodic_keeps_a_tau_longer_than_a_period() -> None:
    res = periodic_orbit(load_case(bundled_case("paper-platform")), derivatives=False)
    assert res.time_constant is not None and res.time_constant > 2 * math.pi / 900.0
    assert res.time_constant_below is None
    assert periodic_json(res)["time_constant_below"] is None


def test_tau_row_meets_below_one_period_with_the_reason(stiff: Case) -> None:
    res = periodic_orbit(stiff, derivatives=False)
    for tau_max in (0.2, 1e-3):  # above T, and below T (τ < T counts as met)
        case = _with_tau_max(stiff, tau_max)
        (row,) = time_constant_row(case.requirements, res.time_constant, res.time_constant_below)
        assert row.met() and float(row.margin) >= 0.0 and row.violation() == 0.0
        assert row.note == settles_message(PERIOD)
        assert float(row.value) == pytest.approx(min(PERIOD, tau_max))
        # the optimiser's rows of the orbit (one builder for compliance, robust, yield)
        rows = orbit_rows(case, res, STIFF["actuator.speed"])
        (tau_row,) = [r for r in rows if r.name == "time_constant"]
        assert tau_row.met() and tau_row.note
    # a missing τ without the bound still counts as infinite (no build-up)
    (row,) = time_constant_row(_with_tau_max(stiff, 0.2).requirements, None)
    assert not row.met()


def test_periodic_cli_json(stiff: Case, run_cli, tmp_path: Path, paper_platform_path: Path) -> None:  # type: ignore[no-untyped-def]
    text = paper_platform_path.read_text()
    text = text.replace("speed = 900.0", "speed = 905.8").replace(
        "stiffness = 100.0", "stiffness = 5198.7"
    )
    path = tmp_path / "stiff.toml"
    path.write_text(text)
    code, out, _ = run_cli("periodic", path, "--json")
    data = json.loads(out)
    assert code == 0 and data["status"] == "ok"
    assert data["time_constant"] is None
    assert data["time_constant_below"] == pytest.approx(PERIOD, rel=1e-12)
    assert "settles within one period" in data["message"]


def test_no_ok_study_row_has_a_tau_below_one_period(tmp_path: Path) -> None:
    study = study_from_dict(
        {
            "base": str(bundled_case("paper-platform").resolve()),
            "compute": "periodic",
            "vary": {
                "actuator.speed": {"values": [905.8]},
                "manipulator.stiffness": {"values": [100.0, 5198.7]},
            },
        },
        tmp_path / "s.toml",
    )
    rows = read_results(run_study(study, tmp_path / "out", workers=1).results)
    assert [r["status"] for r in rows] == ["ok", "ok"]
    soft, hard = rows
    assert float(soft["time_constant"]) > PERIOD and soft["time_constant_below"] == ""
    assert hard["time_constant"] == ""
    assert float(hard["time_constant_below"]) == pytest.approx(PERIOD, rel=1e-9)
    assert "settles within one period" in hard["message"]
    for r in rows:
        if r["status"] == "ok" and r["time_constant"] != "":
            assert float(r["time_constant"]) >= PERIOD


@pytest.mark.slow
def test_simulation_reports_no_tau_below_one_period(stiff: Case) -> None:
    from centripush.models.hybrid import simulate
    from centripush.problems.verification import verify_design

    run = simulate(stiff, record=False)
    data = run.to_dict()
    assert data["status"] == "ok" and data["steady_reached"]
    assert run.time_constant is None and data["time_constant"] is None
    assert data["time_constant_below"] == pytest.approx(PERIOD, rel=1e-12)
    assert "time_constant: settles within one period (T = 6.94 ms)" in data["message"]
    # the verification's τ check meets it, with the reason
    case = _with_tau_max(stiff, 0.2)
    design = {"stiffness": 5198.7, "damping": 0.1, "speed": 905.8}
    checks = {c.name: c for c in verify_design(case, design, movable=False, static=run).checks}
    assert checks["time constant"].ok
    assert "settles within one period" in checks["time constant"].detail
