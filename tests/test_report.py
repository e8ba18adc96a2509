"""``centripush report`` and ``centripush reproduce``: files written, numbers as computed.

The numbers in the Markdown are parsed back and compared with the closed forms of
``docs/model.md`` §2 / §5 computed here, to the precision the report prints them with.
"""

from __future__ import annotations

import json
import math
import os
import re
from dataclasses import replace
from pathlib import Path
from typing import Any

import pytest
from test_display_units import second_units

from centripush.design.cli import main
from centripush.design.input.case import SCHEMA, bundled_case, load_case
from centripush.design.reporting.case_report import UNITS, case_report_sections
from centripush.models.limits import limits
from centripush.models.materials import MATERIALS
from centripush.models.parameters import Case, G, SupportGeometry
from centripush.models.periodic import periodic_orbit
from centripush.models.platform import blocking_force, liftoff_speed, slip_onset_speed
from centripush.problems.workflow.outcome import DesignOutcome
from centripush.problems.workflow.report_inputs import ReportInputs, report_inputs


def _row(md: str, label: str) -> list[str]:
    """The cells of the first Markdown table row whose first cell starts with ``label``."""
    for line in md.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if line.startswith("|") and cells[0].startswith(label):
            return cells
    raise AssertionError(f"no table row {label!r}")


def _close(text: str, value: float, digits: int) -> bool:
    """``text`` is ``value`` printed to ``digits`` significant digits (half-ulp tolerance)."""
    return math.isclose(float(text), value, rel_tol=0.51 * 10 ** (1 - digits))


def _report_and_inputs(case: Path, out: Path) -> tuple[Path, ReportInputs]:
    """``centripush report CASE --out OUT`` (exit 0) and the inputs it solved, once."""
    from centripush.design.cli import report as report_command

    seen: list[ReportInputs] = []

    def solve(*args: Any) -> ReportInputs:
        seen.append(report_inputs(*args))
        return seen[-1]

    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(report_command, "report_inputs", solve)
        assert main(["report", str(case), "--out", str(out)]) == 0
    (inputs,) = seen  # solved once for the report, result.json and the exit status
    return out, inputs


@pytest.fixture(scope="module")
def paper(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, ReportInputs]:
    return _report_and_inputs(bundled_case("paper-platform"), tmp_path_factory.mktemp("report"))


@pytest.fixture(scope="module")
def paper_report(paper: tuple[Path, ReportInputs]) -> Path:
    return paper[0]


#: every solver or simulation a design report shows the result of: its inputs solve them
#: (problems.workflow.report_inputs); the sections render closed forms only
SOLVERS = {
    "centripush.models.periodic": ("periodic_orbit", "steady_state_function"),
    "centripush.models.hybrid": ("simulate", "motion_onset_speed", "free_velocity"),
    "centripush.models.limits": ("limits",),
    "centripush.problems.compliance": (
        "optimise_compliance", "motion_onset_speed", "speed_window", "solve_safely",
    ),
    "centripush.problems.robust": ("optimise_robust", "retune_speed"),
    "centripush.problems.joint": ("optimise_joint", "pareto_front"),
    "centripush.problems.base_sizing": ("size_base", "size_base_for"),
    "centripush.problems.verification": ("verify_design",),
    "centripush.problems.workflow.main_job": ("design_case", "design_planar"),
}  # fmt: skip


def _render_without_solving(
    inputs: ReportInputs, out: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """The report of ``inputs`` written to ``out`` with every solver of :data:`SOLVERS`
    replaced, in every module that holds it, by one that fails."""
    import importlib
    import sys

    from centripush.design.reporting.case_report import write_case_report

    def boom(*args: Any, **kwargs: Any) -> None:
        raise AssertionError("the report solved something")

    solvers = {
        id(getattr(importlib.import_module(m), n)) for m, names in SOLVERS.items() for n in names
    }
    for name, module in list(sys.modules.items()):
        if name.startswith("centripush."):
            for attr, value in list(vars(module).items()):
                if id(value) in solvers:
                    monkeypatch.setattr(module, attr, boom)
    write_case_report(inputs, out)


def test_the_report_renders_its_inputs_and_solves_nothing(
    paper: tuple[Path, ReportInputs],
    worked: tuple[Path, ReportInputs],
    tmp_path: Path,
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """Given its solved inputs, the report (the push of a case as given; an optimised
    design with its Pareto front) is written with every solver failing, and is the one
    the command wrote, byte for byte."""
    for i, (written, inputs) in enumerate((paper, worked)):
        out = tmp_path / str(i)
        _render_without_solving(inputs, out, monkeypatch)
        for name in ("report.md", "report.html", "result.json"):
            assert (out / name).read_bytes() == (written / name).read_bytes(), name


def test_report_writes_html_markdown_figures_and_result(
    paper_report: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    for name in ("report.html", "report.md", "result.json"):
        assert (paper_report / name).is_file()
    svgs = sorted(p.name for p in (paper_report / "figures").glob("*.svg"))
    assert svgs == [
        "blocking-force.svg",
        "case-model.svg",
        "max-load-mass.svg",
        "push-force-trace.svg",
    ]
    html = (paper_report / "report.html").read_text()
    # self-contained: the figures are inline SVG, nothing is loaded from elsewhere
    assert html.count("<svg") == len(svgs)
    assert "<img" not in html and "src=" not in html
    assert "<link" not in html and 'href="http' not in html and "url(http" not in html


def test_report_prints_the_html_path(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "r"
    assert main(["report", str(bundled_case("needle-fig10")), "--out", str(out)]) == 0
    assert capsys.readouterr().out.strip() == str(out / "report.html")


def test_result_json_holds_the_case_limits_and_push(
    paper_report: Path, paper_platform: Case
) -> None:
    data = json.loads((paper_report / "result.json").read_text())
    assert set(data) == {"status", "message", "case", "limits", "chosen_limits", "outcome", "push"}
    assert data["status"] == "ok" and "nothing optimised" in data["message"]
    assert data["limits"] == limits(paper_platform).to_dict()
    assert data["case"]["actuator"]["speed"] == 900.0
    assert data["case"]["manipulator"]["stiffness"] == 100.0
    assert data["case"]["platform"]["geometry"] is None
    # no target: nothing optimised, the push of the case as given
    assert data["outcome"] is None and data["chosen_limits"] is None
    push = data["push"]
    assert push["predicted"] == periodic_orbit(paper_platform, derivatives=False).to_dict()
    steady = push["simulated"]["steady"]
    assert math.isclose(steady["mean_force"], push["predicted"]["mean_force"], rel_tol=0.02)


def test_push_summary_opens_the_report(paper_report: Path) -> None:
    md = (paper_report / "report.md").read_text()
    titles = [line[3:] for line in md.splitlines() if line.startswith("## ")]
    assert titles[0] == "Summary: the push of the case" and titles[-1] == "Case file"
    data = json.loads((paper_report / "result.json").read_text())
    row = _row(md, "mean force F̄")
    assert _close(row[1], data["push"]["predicted"]["mean_force"] * 1e3, 4)  # mN
    assert _close(row[2], data["push"]["simulated"]["steady"]["mean_force"] * 1e3, 4)
    tau = _row(md, "time constant τ")
    assert tau[3] == "ms" and _close(tau[1], data["push"]["predicted"]["time_constant"] * 1e3, 4)
    onset = data["push"]["motion_onset_speed"]
    # the motion onset is shown where it was computed, in the window too
    assert math.isclose(float(_row(md, "motion-onset speed")[2]), onset, abs_tol=0.051)
    assert "not computed" not in md


def test_case_table_lists_every_key_with_its_unit(paper_report: Path) -> None:
    md = (paper_report / "report.md").read_text()
    keys = [f"{t}.{k}" for t, schema in SCHEMA.items() for k in schema]
    assert set(UNITS) == set(keys)  # a new schema key needs a unit in the report
    for key in keys:
        cells = _row(md, f"`{key}`")
        assert cells[2] == UNITS[key]
    # given values and defaults
    assert _row(md, "`actuator.speed`")[1:3] == ["900", "rad/s"]
    assert _row(md, "`actuator.phase`")[1] == "0"  # default θ0
    assert _row(md, "`requirements.liftoff_margin`")[1] == "0.95"  # default


def test_markdown_numbers_match_the_closed_forms(paper_report: Path, paper_platform: Case) -> None:
    md = (paper_report / "report.md").read_text()
    c = paper_platform
    mt, ub, mu = c.total_mass, c.actuator.unbalance, c.platform.mu_s
    fb = blocking_force(mt, ub, 900.0, mu)  # N
    assert _close(_row(md, "blocking force (Fig. 4a)")[2], fb * 1e3, 4)  # mN
    assert _close(_row(md, "max load mass (Fig. 4b)")[2], fb / (0.4 * G) * 1e3, 4)  # g
    assert _close(_row(md, "force amplitude (Eq. 1)")[2], ub * 900.0**2 * 1e3, 4)  # mN
    assert math.isclose(
        float(_row(md, "slip-onset speed")[2]), slip_onset_speed(mt, ub, mu), abs_tol=0.051
    )
    assert math.isclose(float(_row(md, "lift-off speed")[2]), liftoff_speed(mt, ub), abs_tol=0.051)
    assert "lies **inside** the window" in md


def test_report_shows_tipping_when_the_case_has_geometry(paper_platform: Case) -> None:
    c = paper_platform
    geom = SupportGeometry(0.01, -0.01, 0.015, 0.008)
    case = replace(c, platform=replace(c.platform, geometry=geom))
    window = next(s for s in case_report_sections(case) if s.title == "Operating window")
    table = next(b for b in window.blocks if not isinstance(b, str))
    rows = {r[0]: r for r in table.rows}  # type: ignore[union-attr]
    # closed form (docs/model.md §2): F0 <= x_f W / hypot(x_f - x_m, h_m), symmetric supports
    tip = math.sqrt(0.01 * c.total_mass * G / math.hypot(0.01, 0.015) / c.actuator.unbalance)
    assert math.isclose(
        float(rows["tipping speed (support moment balance)"][2]), tip, abs_tol=0.051
    )
    assert math.isclose(float(rows["upper speed"][2]), tip, abs_tol=0.051)


def test_case_speed_outside_the_window_is_flagged(paper_platform: Case) -> None:
    c = paper_platform
    for speed, word in ((650.0, "below"), (1200.0, "above")):
        sections = case_report_sections(c.with_values(actuator__speed=speed))
        window = next(s for s in sections if s.title == "Operating window")
        assert f"**{word}**" in str(window.blocks[0])


def test_hardware_section(tmp_path: Path) -> None:
    out = tmp_path / "tro"
    assert main(["report", str(bundled_case("tro2008-soft")), "--out", str(out)]) == 0
    md = (out / "report.md").read_text()
    hardware = md.split("## Manipulator hardware", 1)[1]
    case = load_case(bundled_case("tro2008-soft"))
    peak = blocking_force(case.total_mass, case.actuator.unbalance, 947.0, 0.4)  # N
    # TRO 2008 eq. 35 with the case's base (Al 5052-H32, L = 15 mm, w = 8 mm, t = 100 µm)
    e, length, width, t = MATERIALS["Al 5052-H32"].youngs_modulus, 15e-3, 8e-3, 100e-6
    k_base = e * width * t**3 / (4 * length**3)
    # needle: stainless 304, d = 300 µm, 5 mm; axial E A / L; in series with the base
    e_n = MATERIALS["stainless 304"].youngs_modulus
    k_needle = e_n * math.pi * (150e-6) ** 2 / 5e-3
    k_series = 1.0 / (1.0 / k_base + 1.0 / k_needle)
    assert _close(_row(hardware, "base stiffness")[1], k_base, 4)
    assert _close(_row(hardware, "needle axial stiffness")[1], k_needle, 4)
    assert _close(_row(hardware, "assembly stiffness")[1], k_series, 4)
    # root stress of an end-loaded sheet, 6 F L / (w t²), in MPa
    stress = 6 * peak * length / (width * t**2)
    assert _close(_row(hardware, "root bending stress")[1], stress / 1e6, 4)
    # Euler buckling of a clamped-free needle: π² E I / (2 L)², I = π d⁴ / 64
    p_cr = math.pi**2 * e_n * (math.pi * (300e-6) ** 4 / 64) / (2 * 5e-3) ** 2
    assert _close(_row(hardware, "needle Euler buckling load")[1], p_cr * 1e3, 4)  # mN


def test_hardware_section_without_base_or_dimensions(paper_platform: Case) -> None:
    section = next(
        s for s in case_report_sections(paper_platform) if s.title == "Manipulator hardware"
    )
    assert "no `[base]` table" in str(section.blocks[0])


@pytest.fixture(scope="module")
def worked(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, ReportInputs]:
    return _report_and_inputs(bundled_case("worked-example"), tmp_path_factory.mktemp("worked"))


@pytest.fixture(scope="module")
def worked_report(worked: tuple[Path, ReportInputs]) -> Path:
    return worked[0]


@pytest.fixture(scope="module")
def worked_outcome(worked: tuple[Path, ReportInputs]) -> DesignOutcome:
    outcome = worked[1].outcome
    assert outcome is not None
    return outcome


def test_design_report_answers_first_at_the_chosen_design(
    worked_report: Path, worked_outcome: DesignOutcome
) -> None:
    outcome = worked_outcome
    d = outcome.compliance.design
    md = (worked_report / "report.md").read_text()
    titles = [line[3:] for line in md.splitlines() if line.startswith("## ")]
    assert titles[0] == "Summary" and titles[-1] == "Case file"
    summary = md.split("## Summary", 1)[1].split("\n## ", 1)[0]
    assert "**Status: optimal, verified**" in summary
    assert _close(_row(summary, "stiffness k")[1], d["stiffness"], 4)
    assert _close(_row(summary, "speed ω")[1], d["speed"], 5)
    assert _row(summary, "base (cantilever sheet)")[2] == f"{outcome.base.thickness * 1e6:.3g} µm"
    steady = outcome.verification.static.steady
    assert _close(_row(summary, "ripple (peak to peak)")[2], steady.ripple * 1e3, 4)
    for name in ("mean force", "time constant", "no force detachment", "speed window"):
        assert _row(summary.split("| requirement |", 1)[1], name)[-1] == "passed"
    # every quantity at the chosen ω, not the case file's starting 900 rad/s
    capability = md.split("## Force capability", 1)[1]
    assert f"At the chosen speed ω = {d['speed']:.1f} rad/s" in capability
    window = md.split("## Operating window", 1)[1]
    onset = outcome.compliance.window.motion_onset
    assert math.isclose(float(_row(window, "motion-onset speed")[2]), onset, abs_tol=0.051)
    hardware = md.split("## Manipulator hardware", 1)[1]
    assert "Base dimensions of the base sizing for the chosen k" in hardware
    assert "All three checks pass" in hardware
    # the Pareto point at the required τ_max is the chosen design and its base
    pareto = md.split("## Pareto front", 1)[1]
    row = _row(pareto, "200")
    assert _close(row[2], outcome.compliance.predicted.ripple * 1e3, 4)
    assert row[5] == _row(summary, "base (cantilever sheet)")[2]
    # diagnostics with units, no raw Python
    diag = md.split("## Solver diagnostics", 1)[1]
    assert "wall_time" not in diag and "['" not in diag and "Solve Succeeded" in diag
    data = json.loads((worked_report / "result.json").read_text())
    assert data["outcome"] == json.loads(json.dumps(outcome.to_dict()))
    assert data["chosen_limits"]["blocking_force"] != data["limits"]["blocking_force"]
    assert data["status"] == data["outcome"]["status"] == "optimal"


@pytest.fixture(scope="module")
def planar(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, ReportInputs]:
    from centripush.design.input.planar_case import bundled_planar_case

    case = bundled_planar_case("paper-robot-planar-design")
    return _report_and_inputs(case, tmp_path_factory.mktemp("planar"))


@pytest.mark.slow
def test_planar_design_report_shows_the_robot_as_built(
    planar: tuple[Path, ReportInputs],
) -> None:
    planar_report, inputs = planar
    # `make design`'s second report: the planar design case (docs/model.md §12)
    md = (planar_report / "report.md").read_text(encoding="utf-8")
    titles = [line[3:] for line in md.splitlines() if line.startswith("## ")]
    assert titles[0] == "Summary" and titles[1].startswith("The robot as built")
    summary = md.split("## Summary", 1)[1].split("\n## ", 1)[0]
    assert "**Status: optimal, verified**" in summary and "the planar push" in summary
    section = md.split("## The robot as built", 1)[1].split("\n## ", 1)[0]
    data = json.loads((planar_report / "result.json").read_text(encoding="utf-8"))
    outcome = data["outcome"]
    pv = outcome["planar_verification"]
    assert data["status"] == "optimal" and outcome["verified_ok"] and pv["status"] == "ok"
    # the report's numbers are those of result.json (predicted, 1-D hybrid, planar)
    row = _row(section, "mean force")
    assert _close(row[1], outcome["predicted"]["mean_force"] * 1e3, 4)
    assert _close(row[2], outcome["verified"]["steady"]["mean_force"] * 1e3, 4)
    assert _close(row[3], pv["mean_force"] * 1e3, 4)
    assert _close(_row(section, "time constant")[3], pv["time_constant"] * 1e3, 4)
    assert _close(_row(section, "heading drift")[1], math.degrees(pv["yaw_drift"]), 4)
    assert _close(_row(section, "tip slide")[1], pv["tip_slide"] * 1e3, 3)
    for name in ("a", "b", "c"):
        assert _close(_row(section, f"least load N_{name}")[1],
                      pv["support_loads"][name] * 1e3, 4)  # fmt: skip
    assert _row(section, "tipping")[1] == "no"
    assert second_units(section) == []
    # the top view with its axes in mm, inline in the HTML and as a figure file
    html = (planar_report / "report.html").read_text(encoding="utf-8")
    assert "top view" in html and "x [mm]" in html and "y [mm]" in html
    assert (planar_report / "figures" / "planar-robot.svg").is_file()
    # a planar push that fails makes the whole design not verified, and says why
    from centripush.problems.planar_verification import PlanarVerificationStatus

    outcome = inputs.outcome  # the report's
    assert outcome is not None and inputs.planar is not None
    assert outcome.verified_ok and outcome.planar is not None
    for word in (PlanarVerificationStatus.OFF_FACE, PlanarVerificationStatus.TIPPING):
        failed = replace(outcome, planar=replace(outcome.planar, status=word))
        assert not failed.verified_ok and not failed.ok
        assert f"not verified: planar push ({word.value}" in failed.message
        assert failed.to_dict()["verified_ok"] is False


def test_summary_and_optimise_text_say_how_far_mu_may_move(
    worked_report: Path,
    worked_outcome: DesignOutcome,
    monkeypatch: pytest.MonkeyPatch,
    capsys: pytest.CaptureFixture[str],
) -> None:
    """The worked example holds its band for μ in [0.379, 0.402]: only +0.0024 above its
    μ = 0.4, inside what a tilt test calibrates (± 0.01), so the summary calls it fragile
    and points to robust design; ``optimise`` prints the same sentence."""
    from centripush.design.cli import optimise as optimise_command
    from centripush.problems.sensitivity import FRICTION_CALIBRATION_WIDTH

    outcome = worked_outcome
    s = outcome.sensitivities
    assert s is not None
    fr, mr = s.friction, s.mass
    assert fr.high - fr.nominal < FRICTION_CALIBRATION_WIDTH / 2 < fr.nominal - fr.low
    assert s.fragile and fr.width > FRICTION_CALIBRATION_WIDTH  # wide, but off-centre
    held = f"Holds its force band (50 mN ± 5 %) and τ ≤ 200 ms for μ in [{fr.low:.3f}, "
    mu = f"{held}{fr.high:.3f}] (Δμ = {fr.width:.2g}: "
    mass = f"M in [{1e3 * mr.low:.4g}, {1e3 * mr.high:.4g}] g, with k, b, ω unchanged"
    pointer = "consider a robust design (docs/robust-design.md): an `[uncertainty]` table"
    md = (worked_report / "report.md").read_text()
    summary = md.split("## Summary", 1)[1].split("\n## ", 1)[0]
    edge = f"does not hold over μ = 0.4 ± 0.01 (above μ = {fr.high:.3f} {fr.binding_high} fails)"
    for text in (mu, mass, "Fragile: a tilt test calibrates μ to about ± 0.01", edge, pointer):
        assert text in summary, text
    assert "[0.379, 0.402] (Δμ = 0.023" in summary  # the numbers of the issue
    data = json.loads((worked_report / "result.json").read_text())
    sens = data["outcome"]["sensitivities"]
    assert sens["fragile"] is True and sens["friction_range"]["width"] == pytest.approx(fr.width)
    assert sens["mass_range"]["low"] == pytest.approx(mr.low)
    # the optimise text: the same sentence, from the same outcome
    monkeypatch.setattr(optimise_command, "design_case", lambda case: outcome)
    capsys.readouterr()
    assert main(["optimise", str(bundled_case("worked-example"))]) == 0
    out = capsys.readouterr().out
    assert out.startswith("case worked-example: optimal - ")
    for text in (mu, mass, "Fragile:", pointer):
        assert text in out, text


# -- the reproduction report (slow: it runs every topic of the paper) ----------------
@pytest.fixture(scope="module")
def reproduction(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("repro")
    assert main(["reproduce", "--out", str(out)]) == 0
    return out


@pytest.mark.slow
def test_reproduce_writes_the_report(reproduction: Path) -> None:
    html = (reproduction / "report.html").read_text()
    assert html.count("<svg") >= 2
    for stem in ("fig4a-blocking-force", "fig4b-max-load-mass"):
        assert (reproduction / "figures" / f"{stem}.svg").is_file()
        assert f'id="{stem}"' in html  # the inline SVG carries its name


@pytest.mark.slow
def test_reproduction_fig4_table_matches_the_closed_forms(
    reproduction: Path, paper_platform: Case
) -> None:
    md = (reproduction / "report.md").read_text()
    c = paper_platform
    mt, ub, mu = c.total_mass, c.actuator.unbalance, c.platform.mu_s
    rows = [
        [c.strip() for c in line.strip("|").split("|")]
        for line in md.splitlines()
        if line.startswith("| blocking force F_b [mN] (Fig. 4a)")
    ]
    assert [r[1] for r in rows] == ["800", "900", "1000"]
    for r, paper in zip(rows, (0.12, 0.25, 0.41), strict=True):
        model = blocking_force(mt, ub, float(r[1]), mu)
        assert math.isclose(float(r[2]), paper * 1e3)  # paper Fig. 4a, mN
        assert math.isclose(float(r[3]), model * 1e3, abs_tol=0.051)
        assert math.isclose(float(r[4]), (model - paper) * 1e3, abs_tol=0.051)


@pytest.mark.slow
def test_reproduction_tro_base_numbers(reproduction: Path) -> None:
    md = (reproduction / "report.md").read_text()
    # TRO 2008 eq. 35 with Table III: E = 70 GPa, w = 8 mm, t = 100 µm, L = 15 mm
    k = 70e9 * 8e-3 * (100e-6) ** 3 / (4 * (15e-3) ** 3)
    assert 41.0 < k < 42.0  # docs/model.md §5: "about 41 N/m"
    assert _close(_row(md, "k from eq. 35")[1], k, 4)
    assert _row(md, "k stated in Table III")[1] == "130"
    # the thickness that gives 130 N/m: t' = t (130 / k)^(1/3)
    t130 = 100e-6 * (130.0 / k) ** (1 / 3)
    cell = _row(md, "thickness t")[2]
    assert math.isclose(float(re.sub(r"[^\d.]", "", cell)) * 1e-6, t130, rel_tol=1e-3)


def test_written_files_are_readable_like_any_new_file(paper_report: Path) -> None:
    umask = os.umask(0)
    os.umask(umask)
    for name in ("report.html", "report.md", "result.json"):
        assert (paper_report / name).stat().st_mode & 0o777 == 0o666 & ~umask


def test_infeasible_design_report_says_so_first() -> None:
    case = load_case(bundled_case("worked-example")).with_values(requirements__mean_force=2.0)
    sections = case_report_sections(case)
    assert sections[0].title == "Summary" and sections[-1].title == "Case file"
    text = " ".join(str(b) for b in sections[0].blocks)
    assert "**Status: infeasible**" in text and "mean_force_max = " in text
    assert " mN" in text.split("Reachable:", 1)[1]
    # no design: the window and force capability are those of the case file's ω
    window = next(s for s in sections if s.title == "Operating window")
    assert "The case speed 900.0 rad/s" in str(window.blocks[0])


@pytest.mark.slow
def test_robust_pareto_label_follows_the_mode():
    """The robust Pareto line names what the scenarios share: in "fixed" mode ω too."""
    import tomllib

    from centripush.design.input.case import case_from_dict
    from centripush.design.reporting.kit import Figure
    from centripush.design.reporting.robust_sections import robust_pareto_blocks
    from centripush.problems.workflow.main_job import design_case
    from centripush.problems.workflow.report_inputs import robust_pareto_of

    data = tomllib.loads(bundled_case("worked-example-robust").read_text(encoding="utf-8"))
    data["requirements"]["robust"] = "fixed"  # one ω: a narrower box stays feasible
    data["uncertainty"]["platform.friction"] = {"from": 0.395, "to": 0.405}
    case = case_from_dict(data, "fixed.toml")
    outcome = design_case(case, verify=False, joint_design=False)
    assert outcome.robust is not None and outcome.robust.mode == "fixed"
    blocks = robust_pareto_blocks(outcome, robust_pareto_of(outcome))
    (fig,) = [b for b in blocks if isinstance(b, Figure)]
    labels = [line.get_label() for ax in fig.fig.axes for line in ax.get_lines()]
    assert "robust: k, b and ω shared" in labels
    assert not any("ω per scenario" in s for s in labels)


@pytest.mark.parametrize("which", ["paper_report", "worked_report"])
def test_design_reports_show_one_unit_per_kind(which: str, request: pytest.FixtureRequest) -> None:
    text = (request.getfixturevalue(which) / "report.md").read_text()
    assert second_units(text.split("## Case file")[0]) == []  # the case file itself is SI
