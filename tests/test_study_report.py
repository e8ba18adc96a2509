"""The study report: labels with units, failure kinds, requirements share, column order."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest

from centripush.design.cli import main
from centripush.design.input.case import bundled_case
from centripush.design.reporting.kit import Section, _html_text, quantity
from centripush.design.reporting.study_report import (
    FAILURE_KINDS,
    column_label,
    column_unit,
    failure_kind,
    meets_requirements,
    study_sections,
)
from centripush.design.study import StudyError, load_study, study_from_dict
from centripush.design.study.table import output_columns, read_results

PLATFORM = str(bundled_case("paper-platform").resolve())
WORKED = str(bundled_case("worked-example").resolve())


def _study(**over: Any) -> dict[str, Any]:
    data: dict[str, Any] = {
        "base": PLATFORM,
        "compute": "periodic",
        "vary": {"actuator.speed": {"from": 880.0, "to": 1000.0, "count": 3}},
    }
    data.update(over)
    return data


def test_labels_and_units_come_from_the_schema_and_the_json_reference() -> None:
    periodic = study_from_dict(_study())
    assert column_label(periodic, "actuator.speed") == "ω, actuator.speed [rad/s]"
    assert column_label(periodic, "manipulator.stiffness") == "k, manipulator.stiffness [N/m]"
    assert column_label(periodic, "platform.friction") == "μ, platform.friction"
    assert column_label(periodic, "mean_force") == "mean force [mN]"
    assert column_label(periodic, "time_constant") == "time constant [ms]"
    assert column_unit(periodic, "min_compression") == "m"
    simulate = study_from_dict(_study(compute="simulate"))
    assert column_unit(simulate, "steady.mean_force") == "N"
    optimise = study_from_dict(_study(compute="optimise"))
    assert column_unit(optimise, "design.stiffness") == "N/m"
    assert column_unit(optimise, "design.base_thickness") == "m"
    assert column_unit(optimise, "predicted.time_constant") == "s"
    assert column_unit(optimise, "verified.steady.ripple") == "N"
    assert quantity(0.0020271, "N") == "2.027 mN" and quantity(0.1992, "s") == "199.2 ms"


def test_each_failure_kind_has_its_own_marker() -> None:
    def rec(status: str, message: str) -> dict[str, Any]:
        return {"status": status, "message": message}

    assert failure_kind(rec("ok", "fine")) is None
    assert failure_kind(rec("infeasible", "below_onset: no advance")) == "below_onset"
    assert failure_kind(rec("infeasible", "detached: min F_c <= 0")) == "detached"
    assert failure_kind(rec("infeasible", "no design meets the band")) == "infeasible"
    assert failure_kind(rec("bad_input", "platform.mass: must be > 0")) == "bad_input"
    markers = [(m, c) for _, m, c in FAILURE_KINDS.values()]
    kinds = ("below_onset", "liftoff", "detached", "failed", "solver_failure", "bad_input")
    assert len({FAILURE_KINDS[k][1:] for k in kinds}) == len(kinds)  # distinct marker+colour
    assert len(markers) == len(FAILURE_KINDS)


def test_meets_requirements_is_the_mean_force_band_detachment_and_tau() -> None:
    study = load_study(_write_worked_study())
    # the worked example: 50 mN ± 5 %, min F_c >= 0, τ <= 0.2 s
    good = {"mean_force": 0.049, "min_force": 0.04, "min_compression": 1e-4, "time_constant": 0.19}

    def rec(**over: float) -> dict[str, Any]:
        return {"status": "ok", "outputs": {**good, **over}}

    assert meets_requirements(study, rec()) is True
    assert meets_requirements(study, rec(mean_force=0.0474)) is False  # below 47.5 mN
    assert meets_requirements(study, rec(mean_force=0.0526)) is False  # above 52.5 mN
    assert meets_requirements(study, rec(time_constant=0.21)) is False
    assert meets_requirements(study, rec(min_force=-1e-4)) is False
    assert meets_requirements(study, {"status": "infeasible", "outputs": None}) is False
    assert meets_requirements(study_from_dict(_study()), rec()) is None  # no target


_WORKED_STUDY = f"""
base = "{WORKED}"
compute = "periodic"
[set]
"manipulator.stiffness" = 271.34
"manipulator.damping" = 0.005
"actuator.speed" = 987.24
[vary]
"platform.friction" = {{ values = [0.3, 0.4, 0.5] }}
"""


def _write_worked_study(tmp: Path | None = None) -> Path:
    import tempfile

    folder = tmp or Path(tempfile.mkdtemp())
    path = folder / "worked.toml"
    path.write_text(_WORKED_STUDY)
    return path


def test_report_gives_the_share_of_points_that_meet_the_requirements(tmp_path: Path) -> None:
    out = tmp_path / "out"
    path = _write_worked_study(tmp_path)
    assert main(["study", str(path), "--out", str(out), "--workers", "1"]) == 0
    rows = read_results(out / "results.csv")
    study = load_study(path)
    records = [
        {
            "status": r["status"],
            "outputs": {k: float(r[k]) for k in ("mean_force", "min_force", "min_compression",
                                                 "time_constant")},
        }
        for r in rows
    ]  # fmt: skip
    n = sum(meets_requirements(study, r) is True for r in records)
    assert 0 < n < 3  # μ = 0.4 is the design point; ±25 % leaves the band
    md = (out / "report.md").read_text()
    assert f"**{n} of 3 points" in md
    svg = next((out / "figures").glob("*.svg")).read_text()
    assert f"meets the requirements ({n})" in svg
    assert "mean force [mN]" in svg and "μ, platform.friction" in svg
    # the columns of results.csv with their units
    assert "| `mean_force` | N | mN |" in md


def test_speed_stiffness_map_marks_failure_kinds_kc_and_onset(tmp_path: Path) -> None:
    path = tmp_path / "map.toml"
    path.write_text(
        f'base = "{PLATFORM}"\ncompute = "periodic"\n'
        "[vary]\n"
        '"actuator.speed" = { values = [760.0, 900.0, 1000.0] }\n'
        '"manipulator.stiffness" = { values = [100.0, 1000.0, 10000.0] }\n'
    )
    out = tmp_path / "out"
    assert main(["study", str(path), "--out", str(out), "--workers", "1"]) == 0
    svg = (out / "figures" / "map-mean_force.svg").read_text()
    assert "below motion onset (no push) (3)" in svg  # 760 rad/s < onset (about 830)
    assert "tip detached" in svg  # 10 kN/m at 900 rad/s is above k_c
    assert "k_c: detachment boundary" in svg
    assert "motion onset 830 rad/s" in svg
    assert "ω, actuator.speed [rad/s]" in svg and "mean force [mN]" in svg
    md = (out / "report.md").read_text()
    assert "Failed points by kind: below motion onset (no push): 3" in md


def test_results_csv_columns_do_not_depend_on_the_key_order_of_the_records() -> None:
    outputs = {"mean_force": 1.0, "ripple": 2.0, "min_force": 0.5, "time_constant": 0.1}
    fresh = [{"values": {}, "outputs": outputs}]
    resumed = [{"values": {}, "outputs": dict(sorted(outputs.items()))}]  # as read back
    assert output_columns(fresh, "periodic") == output_columns(resumed, "periodic")
    assert output_columns(resumed, "periodic") == [
        "mean_force", "ripple", "min_force", "time_constant"
    ]  # fmt: skip


def test_resumed_run_writes_the_same_results_csv(tmp_path: Path) -> None:
    path = tmp_path / "s.toml"
    path.write_text(
        f'base = "{PLATFORM}"\ncompute = "simulate"\n'
        '[set]\n"scenario.duration" = 0.3\n'
        '[vary]\n"actuator.speed" = { values = [900.0, 950.0] }\n'
    )
    out = tmp_path / "out"
    assert main(["study", str(path), "--out", str(out), "--workers", "1"]) == 0
    fresh = (out / "results.csv").read_text()
    assert main(["study", str(path), "--out", str(out), "--workers", "1"]) == 0
    assert (out / "results.csv").read_text() == fresh
    header = fresh.splitlines()[0].split(",")
    assert header.index("peak_contact_force") < header.index("steady.mean_force")


@pytest.mark.parametrize(
    ("design", "base", "reason"),
    [("optimize", WORKED, 'must be "optimise"'), ("optimise", PLATFORM, "requirements.mean_force")],
)
def test_design_key_errors(design: str, base: str, reason: str) -> None:
    with pytest.raises(StudyError) as err:
        study_from_dict(_study(design=design, base=base), "s.toml")
    assert err.value.key == "design" and reason in str(err.value)


def test_markdown_lists_render_as_lists() -> None:
    html = _html_text("Lead line:\n- one\n- two\n  continued\nafter")
    assert html == ("<p>Lead line:</p>\n<ul><li>one</li><li>two continued</li></ul>\n<p>after</p>")
    assert _html_text("- a\n- b") == "<ul><li>a</li><li>b</li></ul>"


def test_study_sections_end_with_the_columns_table() -> None:
    study = study_from_dict(_study())
    rec = {
        "index": 0,
        "values": {"actuator.speed": 900.0},
        "outputs": {"mean_force": 0.01},
        "status": "ok",
        "message": "",
        "wall_time": 0.1,
    }
    sections: list[Section] = study_sections(study, [rec])
    assert sections[-1].title == "Columns of results.csv"
    assert json.dumps(rec)  # records stay JSON
