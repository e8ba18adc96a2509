"""The robust design in the ``optimise`` text and the design report (docs/model.md §10).

The report of a robust case says which scenario its summary tables show, lists the
requirement rows at every scenario instead of the nominal constraint table, and draws
the robust Pareto front (worst-case ripple against τ_max) whose point at the required
τ_max is the chosen design.  The numbers are checked against the robust result itself
and against :func:`problems.requirements.metric_rows` (the rows the optimiser holds).
"""

from __future__ import annotations

import pytest

from centripush.design.cli.optimise import robust_text
from centripush.design.input.case import bundled_case, load_case
from centripush.design.reporting.design_sections import optimisation_sections, summary_sections
from centripush.design.reporting.kit import Section, Table
from centripush.problems.robust import optimise_robust
from centripush.problems.workflow.report_inputs import report_inputs

ROBUST = bundled_case("worked-example-robust")


def test_optimise_text_lists_every_scenario() -> None:
    case = load_case(ROBUST)
    r = optimise_robust(case, with_yield=False)  # not simulated: the verified column is –
    assert r.ok, r.message
    lines = robust_text(r, case.requirements.objective_label)
    assert lines[0] == "  robust design (retune): optimal"
    header = next(i for i, line in enumerate(lines) if "ω [rad/s]" in line)
    rows = lines[header + 1 : header + 1 + len(r.scenarios)]
    for line, s in zip(rows, r.scenarios, strict=True):
        assert f"platform.friction = {s.values['platform.friction']:.4g}" in line
        assert f"{s.speed:.5g}" in line and line.rstrip().endswith("–")
    assert "    scenarios not simulated (verification not asked for)" in lines
    worst = r.scenarios[r.worst or 0]
    assert any(f"peak-to-peak ripple {worst.objective * 1e3:.3f} mN" in line for line in lines)


def test_a_robust_design_carries_no_nominal_fragile_note(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    """The uncertainty is designed for: no nominal sensitivities, no fragile note in the
    ``optimise`` text (the report's summary is checked in the slow test below)."""
    from centripush.design.cli import main
    from centripush.design.cli import optimise as optimise_command
    from centripush.problems.workflow.robust_job import robust_outcome

    outcome = robust_outcome(load_case(ROBUST), verify=False)  # not simulated: exit 1
    assert outcome.robust is not None and outcome.sensitivities is None
    assert outcome.to_dict()["sensitivities"] is None
    assert outcome.status == outcome.to_dict()["status"] == "optimal"
    monkeypatch.setattr(optimise_command, "design_case", lambda case: outcome)
    assert main(["optimise", str(ROBUST)]) == 1
    out = capsys.readouterr().out
    assert "robust design (retune): optimal" in out
    assert "Holds its force band" not in out and "Fragile" not in out


def _section(sections: list[Section], title: str) -> Section:
    return next(s for s in sections if s.title.startswith(title))


def _tables(section: Section) -> list[Table]:
    return [b for b in section.blocks if isinstance(b, Table)]


@pytest.mark.slow
def test_robust_report_sections_agree_with_the_result() -> None:
    inputs = report_inputs(load_case(ROBUST))
    outcome = inputs.outcome
    assert outcome is not None
    r = outcome.robust
    assert r is not None and r.ok and outcome.status == "optimal" and outcome.verified_ok
    summary = _section(summary_sections(inputs), "Summary")
    text = " ".join(b for b in summary.blocks if isinstance(b, str))
    assert "Holds its force band" not in text and "Fragile" not in text  # the nominal note
    note = next(b for b in summary.blocks if isinstance(b, str) and "Robust design" in b)
    n = len(r.scenarios)
    assert f"{n} of {n} verified" in note and "centre scenario (platform.friction = 0.4" in note
    assert f"ripple {r.scenarios[r.worst or 0].objective * 1e3:.4g} mN" in note
    # the summary's design table is the centre scenario's speed
    design = _tables(summary)[0]
    assert design.rows[2][1] == f"{r.scenarios[0].speed:.2f}"

    sections = optimisation_sections(inputs)
    titles = [s.title for s in sections]
    assert "Constraints, margins and multipliers" not in titles
    (rows,) = _tables(_section(sections, "Constraints and margins at every scenario"))
    firsts = [row[0] for row in rows.rows if row[0]]
    assert len(firsts) == n and "(worst)" in firsts[r.worst or 0]
    assert all(float(row[5]) >= 0 for row in rows.rows)  # every row met at every scenario
    (front,) = _tables(_section(sections, "Pareto front: worst-case ripple"))
    at_tau = next(row for row in front.rows if row[0] == "200")
    assert at_tau[2] == f"{r.worst_objective * 1e3:.4g}"  # type: ignore[operator]
    assert at_tau[3] == f"{r.design['stiffness']:.4g}"
    ripples = [float(row[2]) for row in front.rows]
    assert ripples == sorted(ripples, reverse=True)  # a longer τ_max allows less ripple
