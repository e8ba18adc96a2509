"""One status word per result (docs/model.md §8): a result's ``status`` is its
``to_dict()["status"]``, for every result family, and ``report`` exits like ``optimise``.

Each family is built cheaply on a bundled case (short runs, infeasible targets that the
speed window rules out at once, results assembled from a periodic orbit and a short run)
so that the words that used to differ (``verified`` against ``optimal``, ``ok`` against
``not_steady``) are all exercised.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from functools import cache
from pathlib import Path
from typing import Any

import pytest
from planar_cases import planar

import centripush as cp
from centripush.design.cli import main
from centripush.design.input.case import bundled_case, load_case
from centripush.design.study.runner import RunSummary
from centripush.models.limits import limits
from centripush.models.parameters import Case, replace_dotted
from centripush.models.planar import simulate_planar
from centripush.problems.base_sizing import size_base
from centripush.problems.compliance import ComplianceResult, ComplianceStatus, optimise_compliance
from centripush.problems.identification import identify, synthetic_trace
from centripush.problems.joint import optimise_joint
from centripush.problems.robust import optimise_robust
from centripush.problems.verification import Check, VerificationResult, VerificationStatus
from centripush.problems.workflow.outcome import DesignOutcome, DesignStatus

#: a mean force no speed of the window reaches (the blocking force is about 0.1 N)
UNREACHABLE = 2.0


@cache
def _case(name: str) -> Case:
    return load_case(bundled_case(name))


@cache
def _short_run() -> Any:
    """0.3 s of the paper platform: complete, but too short to be steady."""
    return cp.simulate(_case("paper-platform"), 0.3, record=False)


def _liftoff_run() -> Any:
    base = _case("paper-platform")
    return cp.simulate(replace_dotted(base, {"actuator.speed": 1500.0}), 0.05, record=False)


@cache
def _optimal() -> ComplianceResult:
    """An optimal compliance result at the paper platform's own k, b, ω (its orbit)."""
    case = _case("paper-platform")
    m = case.manipulator
    design = {"stiffness": m.stiffness, "damping": m.damping, "speed": case.actuator.speed}
    orbit = cp.periodic_orbit(case, derivatives=False)
    return ComplianceResult(ComplianceStatus.OPTIMAL, "assembled", design, orbit)


def _verification(ok: bool) -> VerificationResult:
    status = VerificationStatus.VERIFIED if ok else VerificationStatus.NOT_VERIFIED
    return VerificationResult(status, (Check("mean force", ok, "assembled"),), _short_run())


def _unreachable(name: str) -> Case:
    return _case(name).with_values(requirements__mean_force=UNREACHABLE)


def _outcome(verification: VerificationResult | None, base: Any = None) -> DesignOutcome:
    return DesignOutcome(_case("worked-example"), _optimal(), base, verification)


def _no_base() -> DesignOutcome:
    case = _case("worked-example")
    assert case.base is not None
    base = size_base(case.base, case.bounds, 5e6, peak_force=0.1, speed=900.0)
    assert not base.ok  # above the needle's own axial stiffness
    return _outcome(_verification(True), base)


def _infeasible_outcome() -> DesignOutcome:
    case = _unreachable("worked-example")
    return DesignOutcome(case, optimise_compliance(case), None, None)


def _identification() -> Any:
    # a short synthetic push (an all-zero trace is an input error now, not a result)
    case = _case("identify-example")
    trace = synthetic_trace(case, duration=0.4, rate=5000.0, contact_time=0.05, noise_std=2e-3)
    return identify(case, trace)


def _tipping_case() -> Case:
    """The paper's platform with its motors 12 mm high on a short front support: past its
    tipping speed (921 rad/s) at 1100 rad/s, below lift-off (1151 rad/s)."""
    from dataclasses import replace as dc_replace

    from centripush.models.parameters import SupportGeometry

    case = replace_dotted(_case("paper-platform"), {"actuator.speed": 1100.0})
    geometry = SupportGeometry(
        support_front=0.010, support_rear=-0.030, motor_height=0.012, com_height=0.004
    )
    return dc_replace(case, platform=dc_replace(case.platform, geometry=geometry))


def _study(counts: dict[str, int]) -> RunSummary:
    n = sum(counts.values())
    return RunSummary(Path("."), Path("results.csv"), [{}] * n, n, 0, counts, 0.1)


#: one builder per result family (and per status that used to differ)
FAMILIES: dict[str, Callable[[], Any]] = {
    "limits ok": lambda: limits(_case("paper-platform")),
    "limits past_liftoff": lambda: limits(
        replace_dotted(_case("paper-platform"), {"actuator.speed": 1500.0})
    ),
    "limits tipping": lambda: limits(_tipping_case()),
    "periodic ok": lambda: cp.periodic_orbit(_case("paper-platform"), derivatives=False),
    "periodic below_onset": lambda: cp.periodic_orbit(
        replace_dotted(_case("paper-platform"), {"actuator.speed": 300.0}), derivatives=False
    ),
    "simulate not_steady": _short_run,
    "simulate liftoff": _liftoff_run,
    "planar short": lambda: simulate_planar(planar(push=False), 0.05),
    "compliance optimal": _optimal,
    "compliance infeasible": lambda: optimise_compliance(_unreachable("worked-example")),
    "verification verified": lambda: _verification(True),
    "verification not_verified": lambda: _verification(False),
    "design verified": lambda: _outcome(_verification(True)),
    "design not verified": lambda: _outcome(_verification(False)),
    "design predicted": lambda: _outcome(None),
    "design no_base": _no_base,
    "design infeasible": _infeasible_outcome,
    "joint infeasible": lambda: optimise_joint(
        _unreachable("worked-example"),
        compliance=optimise_compliance(_unreachable("worked-example")),
    ),
    "robust infeasible": lambda: optimise_robust(
        _unreachable("worked-example-robust"), with_yield=False
    ),
    "identification": _identification,
    "plan ok": lambda: cp.plan_experiment(
        _case("paper-platform"), "platform.friction,platform.mass", (930.0, 1060.0)
    ),
    "plan not_identifiable": lambda: cp.plan_experiment(
        _case("paper-platform"), "actuator.eccentric_mass,actuator.eccentricity", (930.0,)
    ),
    "study ok": lambda: _study({"ok": 2}),
    "study failures": lambda: _study({"ok": 1, "infeasible": 1}),
}


@pytest.mark.parametrize("family", list(FAMILIES))
def test_status_is_the_json_status(family: str) -> None:
    result = FAMILIES[family]()
    assert result.status == result.to_dict()["status"]
    assert str(result.status) == result.to_dict()["status"]
    assert result.ok == result.status.ok or isinstance(result, DesignOutcome)


def test_an_unsettled_run_says_so_in_its_status() -> None:
    run = _short_run()
    assert run.status == "not_steady" and not run.ok
    assert run.completed and run.run_status == "ok"  # it reached its end, unsettled


def test_design_status_is_the_optimise_word_and_verified_ok_the_simulation() -> None:
    verified, failed, predicted = (
        _outcome(_verification(True)),
        _outcome(_verification(False)),
        _outcome(None),
    )
    for outcome in (verified, failed, predicted):
        assert outcome.status is DesignStatus.OPTIMAL
    assert verified.verified_ok and verified.ok
    assert not failed.verified_ok and not failed.ok and "not verified" in failed.message
    assert not predicted.verified_ok and predicted.ok  # not simulated: nothing failed
    assert _no_base().status == "no_base" and not _no_base().verified_ok


def test_report_of_an_unreachable_target_exits_1_and_says_why(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    text = bundled_case("worked-example").read_text(encoding="utf-8")
    assert "mean_force = 0.05 " in text
    path = tmp_path / "unreachable.toml"
    path.write_text(text.replace("mean_force = 0.05 ", f"mean_force = {UNREACHABLE} "))
    out = tmp_path / "report"
    assert main(["report", str(path), "--out", str(out), "--json"]) == 1
    printed = json.loads(capsys.readouterr().out)
    data = json.loads((out / "result.json").read_text())
    assert data["status"] == printed["status"] == data["outcome"]["status"] == "infeasible"
    assert "exceeds what the platform can push" in data["message"]
    md = (out / "report.md").read_text()  # still written, and it says why first
    summary = md.split("## Summary", 1)[1].split("\n## ", 1)[0]
    assert "**Status: infeasible**" in summary and "mean_force_max" in summary


def test_report_of_a_push_is_ok(tmp_path: Path) -> None:
    out = tmp_path / "push"
    assert main(["report", str(bundled_case("paper-platform")), "--out", str(out)]) == 0
    data = json.loads((out / "result.json").read_text())
    assert data["status"] == "ok" and data["outcome"] is None
