"""Results as objects: short repr, HTML table, to_dict with status and message, plot().

The displayed units are those of ``models.display.UNITS`` (mN, µm, ms, rad/s, mm/s); the
JSON stays SI (docs/json.md).
"""

from __future__ import annotations

import math
import os
import subprocess
import sys
from pathlib import Path

import matplotlib.figure
import numpy as np
import pytest

import centripush as cp
from centripush.design.study import RunSummary
from centripush.models import display
from centripush.models.hybrid import SimulateStatus
from centripush.models.limits import LimitsStatus, OperatingLimits
from centripush.models.parameters import Case, replace_dotted
from centripush.models.platform import liftoff_speed
from centripush.problems.compliance import ComplianceResult, ComplianceStatus
from centripush.problems.workflow.main_job import DesignOutcome, DesignStatus

#: a repr is one short line
REPR_MAX = 200


def _short(text: str) -> None:
    assert "\n" not in text and len(text) <= REPR_MAX, text


def _html(obj: object, *words: str) -> str:
    text = obj._repr_html_()  # type: ignore[attr-defined]
    assert text.count("<table>") == 1 and "<th>unit</th>" in text
    for w in words:
        assert w in text, w
    return text


def test_display_units_one_per_kind() -> None:
    assert display.display_value(0.0138, "force") == "13.8 mN"
    assert display.display_value(1.5e-4, "length") == "150 µm"
    assert display.display_value(0.6264, "time") == "626.4 ms"
    assert display.display_value(1e-3, "velocity") == "1 mm/s"
    assert display.display_value(None, "force") == "–"
    assert display.display_value(math.nan, "force") == "–"
    assert display.display_value(True, "flag") == "yes"
    row = display.html_table("t", "ok", "", [("a <b>", 0.002, "force")], True)
    assert "a &lt;b&gt;" in row and ">2<" in row and ">mN<" in row


def test_limits_repr_html_dict_and_plot(paper_platform: Case) -> None:
    lim = cp.limits(paper_platform)
    _short(repr(lim))
    assert repr(lim).startswith("OperatingLimits(ok: ") and "254.5 mN" in repr(lim)
    _html(lim, "ok", "rad/s", "mN", "mm/s", "254.5")
    data = lim.to_dict()
    assert data["status"] == "ok" and data["message"] == LimitsStatus.OK.message
    fig = lim.plot()
    assert isinstance(fig, matplotlib.figure.Figure)
    ax = fig.axes[0]
    # the curve is the blocking force in mN; at the case speed it is F_b(900) of Fig. 4a
    w, fb = ax.lines[0].get_data()
    assert np.interp(900.0, w, fb) == pytest.approx(1e3 * lim.blocking_force, rel=1e-3)
    assert "mN" in ax.get_ylabel() and "rad/s" in ax.get_xlabel()


def test_limits_status_words(paper_platform: Case) -> None:
    lift = float(liftoff_speed(paper_platform.total_mass, paper_platform.actuator.unbalance))
    past = cp.limits(replace_dotted(paper_platform, {"actuator.speed": 1.1 * lift}))
    assert past.status is LimitsStatus.PAST_LIFTOFF and not past.ok
    assert past.to_dict()["free_velocity"] != past.to_dict()["free_velocity"]  # NaN: null
    assert "free_velocity: do not apply" in past.to_dict()["message"]
    never = OperatingLimits(700.0, math.inf, 1151.0, None, 1151.0, 0.3, 0.25, math.inf, 0.0)
    assert never.status is LimitsStatus.NO_MOTION
    assert "unbounded" in never.message and "motion-onset" in never.message
    with pytest.raises(ValueError, match="platform constants"):
        never.plot()


def test_periodic_repr_html_dict(paper_platform: Case) -> None:
    res = cp.periodic_orbit(paper_platform, derivatives=False)
    _short(repr(res))
    assert repr(res).startswith("PeriodicResult(ok: mean force = 13.8 mN")
    _html(res, "ok", "mN", "µm", "ms")
    data = res.to_dict(500.0)
    assert data["status"] == "ok" and data["critical_stiffness"] == 500.0
    assert "critical_stiffness" in res.to_dict()["message"]  # not computed: the reason


def test_periodic_force_trace_matches_the_orbit_metrics(paper_platform: Case) -> None:
    # the trace is rebuilt from the closed-form segments (models.periodic.segments); the
    # metrics come from the switching equations: two routes to the same orbit
    res = cp.periodic_orbit(paper_platform, derivatives=False)
    theta, force = res.force_trace(paper_platform, samples=8001)
    assert theta[-1] - theta[0] == pytest.approx(2 * math.pi * (res.period_multiple or 1))
    mean = np.trapezoid(force, theta) / (theta[-1] - theta[0])
    assert mean == pytest.approx(res.mean_force, rel=1e-7)
    assert force.min() == pytest.approx(res.min_force, rel=1e-6)
    assert force.max() - force.min() == pytest.approx(res.ripple, rel=1e-5)
    fig = res.plot(paper_platform)
    assert isinstance(fig, matplotlib.figure.Figure) and "mN" in fig.axes[0].get_ylabel()


def test_periodic_below_onset_has_no_trace(paper_platform: Case) -> None:
    res = cp.periodic_orbit(replace_dotted(paper_platform, {"actuator.speed": 600.0}))
    assert res.status == "below_onset"
    _short(repr(res))
    data = res.to_dict()
    assert data["status"] == "below_onset" and data["mean_force"] is None
    assert "slip onset" in data["message"]
    with pytest.raises(ValueError, match="no orbit"):
        res.plot(paper_platform)


def test_simulation_short_run_is_not_steady_and_has_no_tau(paper_platform: Case) -> None:
    run = cp.simulate(paper_platform, 0.3)
    assert run.status == "not_steady" and run.completed and run.time_constant is not None
    data = run.to_dict()
    assert data["status"] == SimulateStatus.NOT_STEADY == "not_steady"
    assert data["steady_reached"] is False and data["drift"] > 1e-3
    assert data["time_constant"] is None and "did not reach steady state" in data["message"]
    _short(repr(run))
    assert "not_steady" in repr(run) and "τ" not in repr(run)
    _html(run, "not_steady", "mN", "ms")
    fig = run.plot()
    assert isinstance(fig, matplotlib.figure.Figure)
    t, f = fig.axes[0].lines[0].get_data()
    assert max(f) == pytest.approx(1e3 * run.peak_contact_force) and max(t) == pytest.approx(300)


def test_simulation_steady_fixed_run_reports_the_adaptive_tau(paper_platform: Case) -> None:
    # a stiffer, damped needle settles within 1 s: the drift test of a given duration says
    # steady, and its τ agrees with the run whose length the adaptive test chose
    case = replace_dotted(
        paper_platform, {"manipulator.stiffness": 1000.0, "manipulator.damping": 1.0}
    )
    fixed = cp.simulate(case, 1.0, record=False)
    adaptive = cp.simulate(case, record=False)
    assert adaptive.steady_reached is True and fixed.steady_reached is None
    data = fixed.to_dict()
    assert data["status"] == "ok" and data["steady_reached"] is True
    assert data["drift"] < 2e-5
    assert data["time_constant"] == pytest.approx(adaptive.time_constant, rel=1e-3)
    assert repr(fixed).startswith("SimulationResult(ok: ") and "τ = 51.5" in repr(fixed)


def test_unrecorded_run_cannot_plot(paper_platform: Case) -> None:
    with pytest.raises(ValueError, match="not recorded"):
        cp.simulate(paper_platform, 0.05, record=False).plot()


def test_compliance_and_design_outcome_reprs(paper_platform: Case) -> None:
    infeasible = ComplianceResult(
        ComplianceStatus.INFEASIBLE, "too much", {}, None, binding=("mean_force",)
    )
    _short(repr(infeasible))
    assert repr(infeasible) == "ComplianceResult(infeasible, binding mean_force)"
    _html(infeasible, "infeasible", "too much", "mean_force")
    outcome = DesignOutcome(paper_platform, infeasible, None, None)
    assert outcome.status is DesignStatus.INFEASIBLE
    _short(repr(outcome))
    assert repr(outcome) == "DesignOutcome[paper-platform](infeasible: binding = mean_force)"
    _html(outcome, "infeasible")
    orbit = cp.periodic_orbit(paper_platform, derivatives=False)
    design = {"stiffness": 100.0, "damping": 0.1, "speed": 900.0}
    optimal = ComplianceResult(ComplianceStatus.OPTIMAL, "ok", design, orbit)
    text = repr(DesignOutcome(paper_platform, optimal, None, None))
    _short(text)
    assert "optimal, not simulated" in text and "100 N/m" in text and "900 rad/s" in text
    assert "13.8" in _html(optimal, "optimal", "N/m", "N·s/m", "rad/s")


def test_run_summary(tmp_path: Path) -> None:
    summary = RunSummary(
        out_dir=tmp_path,
        results=tmp_path / "results.csv",
        records=[{}, {}, {}],
        computed=3,
        skipped=0,
        counts={"ok": 2, "infeasible": 1},
        wall_time=1.5,
    )
    assert summary.status == "failures" and not summary.ok
    _short(repr(summary))
    assert repr(summary) == "RunSummary(failures: points = 3, ok = 2, wall time = 1500 ms)"
    data = summary.to_dict(tmp_path / "report.html")
    assert data["status"] == "failures" and data["message"].endswith(": 1 infeasible")
    assert data["report"] == str(tmp_path / "report.html") and data["points"] == 3
    _html(summary, "failures", "infeasible")


def test_importing_and_plotting_changes_no_matplotlib_state() -> None:
    # a user's backend survives `import centripush`, the report modules and plot()
    code = (
        "import matplotlib; import centripush as cp; "
        "import centripush.design.reporting.case_report; "
        "import centripush.design.reporting.reproduce; "
        "import centripush.design.reporting.study_report; "
        "c = cp.load_case(cp.bundled_case('paper-platform')); cp.limits(c).plot(); "
        "print(matplotlib.get_backend())"
    )
    env = {**os.environ, "MPLBACKEND": "svg"}
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, env=env, check=True
    )
    assert out.stdout.strip() == "svg"


def test_every_result_plots_with_the_same_signature(tmp_path: Path, paper_platform: Case) -> None:
    # issue 24: .plot() with no argument on every result a user meets, a new Figure each,
    # built without pyplot
    orbit = cp.periodic_orbit(paper_platform, derivatives=False)
    design = {"stiffness": 100.0, "damping": 0.1, "speed": 900.0}
    optimal = ComplianceResult(ComplianceStatus.OPTIMAL, "ok", design, orbit)
    predicted = DesignOutcome(paper_platform, optimal, None, None)
    summary = cp.run_study(cp.load_study(cp.bundled_study("fig4-limits")), tmp_path / "s")
    results = [cp.limits(paper_platform), orbit, optimal, predicted, summary]
    for result in results:
        fig = result.plot()
        assert isinstance(fig, matplotlib.figure.Figure) and fig.axes, type(result).__name__
    # the orbit drawn without the case is the one drawn with it (the parameters it was solved at)
    line = orbit.plot().axes[0].lines[0].get_ydata()
    assert np.array_equal(line, orbit.plot(paper_platform).axes[0].lines[0].get_ydata())
    with pytest.raises(ValueError, match="no design to plot: infeasible"):
        ComplianceResult(ComplianceStatus.INFEASIBLE, "too much", {}, None).plot()


def test_a_verified_design_plots_its_simulated_trace_with_the_band() -> None:
    outcome = cp.design_case(cp.load_case(cp.bundled_case("worked-example")), joint_design=False)
    assert outcome.verification is not None
    fig = outcome.plot()
    steady = fig.axes[1]
    labels = [t.get_text() for t in steady.get_legend().get_texts()]
    assert "hybrid, last 3 periods" in labels
    assert any(t.startswith("required mean 50 mN ± 5 %") for t in labels)


def test_planar_and_robust_results_show_themselves_like_the_others() -> None:
    # issue 24: every exported result has the one-line repr and the notebook table
    case = cp.load_any_case(cp.bundled_planar_case("paper-robot-planar"))
    run = cp.simulate_planar(case, 0.2)  # not steady yet, but with window metrics
    _short(repr(run))
    assert repr(run).startswith("PlanarResult(") and "mm/s" in repr(run)
    _html(run, "forward velocity", "least load N_a", "mN")
    robust_case = replace_dotted(
        cp.load_case(cp.bundled_case("worked-example-robust")), {"requirements.mean_force": 2.0}
    )
    infeasible = cp.optimise_robust(robust_case, with_yield=False)
    _short(repr(infeasible))
    assert repr(infeasible) == "RobustResult(infeasible)"
    _html(infeasible, "infeasible", "retune")
    with pytest.raises(ValueError, match="no scenarios to plot"):
        infeasible.plot()


@pytest.mark.slow
def test_a_robust_design_plots_every_scenario() -> None:
    r = cp.optimise_robust(cp.load_case(cp.bundled_case("worked-example-robust")), with_yield=False)
    assert r.ok
    fig = r.plot()
    assert len(fig.axes[0].lines[0].get_xdata()) == len(r.scenarios)
    assert "mN" in fig.axes[0].get_ylabel() and "mN" in fig.axes[1].get_ylabel()
