"""Issue 13 regression corpus: every reproducer gives exit 2 with one line, or a status.

The files of ``tests/corpus/`` are the reproducers of issue 13 (each says which in its
first line); :data:`REJECTED` lists those refused at the input boundary with the key
the error must name, :data:`ANSWERED` those answered with an exit status and a JSON
whose numbers mean what their names say.  Commands run in-process
(:func:`centripush.design.cli.main`).
"""

from __future__ import annotations

import json
import math
import os
from collections.abc import Callable
from pathlib import Path

import pytest

from centripush.design.case import CaseError, load_case
from centripush.design.inputs import SHOWN_CHARS, shown
from centripush.design.output import OutputError, atomic_dir, check_out_dir
from centripush.design.study import load_study
from centripush.models.parameters import Case, ParameterError, replace_dotted
from centripush.models.periodic import periodic_orbit

CORPUS = Path(__file__).parent / "corpus"
RunCli = Callable[..., tuple[int, str, str]]


def one_error_line(err: str) -> str:
    """The single ``centripush: error: ...`` line of stderr (asserts there is one)."""
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("centripush: error: "), err
    assert "Traceback" not in err
    return lines[0]


def finite_numbers(obj: object) -> bool:
    """No NaN or inf anywhere in a parsed JSON value."""
    if isinstance(obj, float):
        return math.isfinite(obj)
    if isinstance(obj, dict):
        return all(finite_numbers(v) for v in obj.values())
    if isinstance(obj, list):
        return all(finite_numbers(v) for v in obj)
    return True


#: (corpus file, key the one-line error must name): refused by every case command
REJECTED = [
    ("binary.toml", "(file)"),
    ("latin1.toml", "(file)"),
    ("mass-400-digits.toml", "platform.mass"),
    ("speed-max-float.toml", "actuator.speed"),
    ("friction-1e308.toml", "platform.friction"),
    ("denormal-masses.toml", "actuator.eccentric_mass"),
    ("friction-0.toml", "platform.friction"),
    ("speed-1300.toml", "actuator.speed"),
    ("speed-1e12.toml", "actuator.speed"),
    ("stiffness-1e-3.toml", "manipulator.stiffness"),
    ("loss-factor-huge.toml", "manipulator.loss_factor"),
    ("friction-1e-12.toml", "platform.friction"),
    ("friction-1e-300.toml", "platform.friction"),
    ("damping-1e12.toml", "manipulator.damping"),
    ("base-width-huge.toml", "base.width"),
    ("uncertainty-401-digits.toml", "uncertainty.platform.friction"),
]


@pytest.mark.parametrize(("name", "key"), REJECTED)
def test_rejected_reproducers_fail_at_the_boundary_with_one_line(name: str, key: str) -> None:
    with pytest.raises(CaseError) as info:
        load_case(CORPUS / name)
    assert info.value.key == key
    assert "\n" not in str(info.value)


#: speeds past lift-off: refused by every command but limits, whose window does not
#: depend on the case speed (docs/model.md §8)
PAST_LIFTOFF = ("speed-1300.toml", "speed-1e12.toml")


@pytest.mark.parametrize(("name", "key"), REJECTED)
@pytest.mark.parametrize("command", ["limits", "periodic", "simulate", "optimise"])
def test_rejected_reproducers_exit_2_for_every_command(
    name: str, key: str, command: str, run_cli: RunCli
) -> None:
    if command == "limits" and name in PAST_LIFTOFF:
        code, out, err = run_cli(command, CORPUS / name, "--json")
        assert code == 0 and err == "" and json.loads(out)["status"] == "past_liftoff"
        return
    code, out, err = run_cli(command, CORPUS / name, "--json")
    assert code == 2 and out == ""
    line = one_error_line(err)
    assert f": {key}: " in line
    assert len(line) < 700  # the echoed value is shortened


def test_a_huge_value_is_echoed_shortened(tmp_path: Path, run_cli: RunCli) -> None:
    text = (CORPUS / "no-requirements.toml").read_text()
    bad = tmp_path / "long.toml"
    bad.write_text(
        text.replace("damping = 0.1 ", f'damping_model = "{"x" * 100_000}"\ndamping = 0.1 ')
    )
    code, _, err = run_cli("limits", bad)
    line = one_error_line(err)
    assert code == 2 and "manipulator.damping_model" in line and len(line) < 400
    assert len(shown("y" * 10_000)) <= SHOWN_CHARS + 30
    assert shown(10**5000).startswith("<a whole number")  # repr refuses ints this long


def test_oversized_and_nul_files_are_refused(tmp_path: Path) -> None:
    big = tmp_path / "big.toml"
    big.write_text("# " + "x" * 1_100_000 + "\n")
    with pytest.raises(CaseError, match="larger than"):
        load_case(big)
    nul = tmp_path / "nul.toml"
    nul.write_bytes(b'name = "a\x00b"\n')
    with pytest.raises(CaseError, match=r"NUL|TOML"):
        load_case(nul)


@pytest.mark.parametrize("command", ["limits", "study"])
def test_a_deeply_nested_file_is_a_syntax_error(
    command: str, tmp_path: Path, run_cli: RunCli
) -> None:
    deep = tmp_path / "deep.toml"
    deep.write_text("x = " + "[" * 10_000 + "]" * 10_000 + "\n")
    with pytest.raises(CaseError) as info:
        load_case(deep)
    assert info.value.key == "(syntax)"
    code, out, err = run_cli(command, deep, "--json")  # the file-kind probe too
    assert code == 2 and out == ""
    line = one_error_line(err)
    assert ": (syntax): " in line and "RecursionError" not in line


def test_speed_far_below_onset_is_answered_at_once(run_cli: RunCli) -> None:
    # ω = 1e-9 rad/s (a period of 200 years) hung in free_velocity: below the slip onset
    # the platform sticks for ever, v_free = 0 exactly, without simulating
    code, out, err = run_cli("limits", CORPUS / "speed-1e-9.toml", "--json")
    assert code == 0 and err == ""
    data = json.loads(out)
    assert data["free_velocity"] == 0.0 and data["blocking_force"] == 0.0
    assert data["motion_onset_speed"] > 700.0
    code, out, _ = run_cli("periodic", CORPUS / "speed-1e-9.toml", "--json")
    data = json.loads(out)
    assert code == 1 and data["status"] == "below_onset" and data["message"]
    assert all(v is None for k, v in data.items() if k not in ("status", "message"))
    assert periodic_orbit(load_case(CORPUS / "speed-1e-9.toml")).status == "below_onset"


def test_huge_static_friction_has_no_motion_onset(run_cli: RunCli) -> None:
    # μ_s = 1e6: ω_slip = ω_lift (1 − 2.5e-13): the window is empty to rounding
    code, out, err = run_cli("limits", CORPUS / "friction-static-1e6.toml", "--json")
    assert code == 0 and err == ""
    data = json.loads(out)
    assert data["motion_onset_speed"] is None and data["free_velocity"] == 0.0
    code, _, _ = run_cli("periodic", CORPUS / "friction-static-1e6.toml", "--json")
    assert code == 1
    assert periodic_orbit(load_case(CORPUS / "friction-static-1e6.toml")).status == "below_onset"


def test_optimise_without_requirements_is_bad_input(run_cli: RunCli) -> None:
    code, out, err = run_cli("optimise", CORPUS / "no-requirements.toml", "--json")
    assert code == 2 and out == ""
    assert ": requirements.mean_force: " in one_error_line(err)


def test_physical_check_keys(paper_platform: Case) -> None:
    """The derived checks name the key to change; values just inside are accepted."""
    with pytest.raises(ParameterError) as info:
        replace_dotted(paper_platform, {"actuator.speed": 1.5e154})  # F0 overflows
    assert info.value.key == "actuator.speed"
    with pytest.raises(ParameterError) as info:
        replace_dotted(paper_platform, {"platform.friction_static": 2e6})
    assert info.value.key == "platform.friction_static"
    replace_dotted(paper_platform, {"platform.friction_static": 1e6})  # the limit itself


@pytest.mark.parametrize(
    ("name", "key"),
    [
        ("study-binary.toml", "(file)"),
        ("study-huge-int.toml", "vary.platform.mass.values"),
        ("study-escaped-name.toml", "name"),
        ("study-unknown-objective.toml", "objectives.no_such_column"),
    ],
)
def test_bad_studies_exit_2(name: str, key: str, run_cli: RunCli, tmp_path: Path) -> None:
    with pytest.raises(CaseError):
        load_study(CORPUS / name)
    code, out, err = run_cli("study", CORPUS / name, "--out", tmp_path / "s", "--json")
    assert code == 2 and out == ""
    assert f": {key}: " in one_error_line(err)
    assert not (tmp_path / "s").exists()


def test_study_far_below_onset_finishes(run_cli: RunCli, tmp_path: Path) -> None:
    out_dir = tmp_path / "slow"
    code, _, err = run_cli(
        "study", CORPUS / "study-speed-1e-9.toml", "--out", out_dir, "--json", "--no-report"
    )
    assert code == 0, err
    assert (out_dir / "results.csv").is_file()


# -- output folders --------------------------------------------------------------------------
def _bad_outs(tmp_path: Path) -> list[Path]:
    a_file = tmp_path / "a-file"
    a_file.write_text("x")
    locked = tmp_path / "locked"
    locked.mkdir()
    locked.chmod(0o500)
    outs = [a_file, a_file / "under"]
    if os.geteuid() != 0:  # root writes anywhere
        outs.append(locked / "new")
    return outs


def test_check_out_dir(tmp_path: Path) -> None:
    for bad in _bad_outs(tmp_path):
        with pytest.raises(OutputError):
            check_out_dir(bad)
    assert check_out_dir(tmp_path / "new" / "deeper") == tmp_path / "new" / "deeper"
    assert not (tmp_path / "new").exists()  # checking creates nothing


@pytest.mark.parametrize("command", ["simulate", "report", "study"])
def test_bad_out_exits_2_before_any_work(command: str, tmp_path: Path, run_cli: RunCli) -> None:
    source = CORPUS / ("study-speed-1e-9.toml" if command == "study" else "no-requirements.toml")
    for bad in _bad_outs(tmp_path):
        code, out, err = run_cli(command, source, "--out", bad, "--json")
        assert code == 2 and out == ""
        assert ": --out: " in one_error_line(err)


def test_identify_bad_out_exits_2_before_the_fit(
    tmp_path: Path, run_cli: RunCli, monkeypatch: pytest.MonkeyPatch
) -> None:
    from centripush.design.case import bundled_case
    from centripush.design.commands import identify as command

    def no_fit(*args: object, **kw: object) -> None:
        raise AssertionError("the fit ran before --out was checked")

    monkeypatch.setattr(command, "identify", no_fit)
    case = bundled_case("identify-example")
    trace = case.with_name("identify-example-trace.csv")
    for bad in _bad_outs(tmp_path):
        code, out, err = run_cli("identify", case, trace, "--out", bad, "--json")
        assert code == 2 and out == ""
        assert ": --out: " in one_error_line(err)


def test_atomic_dir_is_all_or_nothing(tmp_path: Path) -> None:
    target = tmp_path / "report"
    with atomic_dir(target, marker="result.json") as tmp:
        (tmp / "report.md").write_text("one")
        (tmp / "figures").mkdir()
        (tmp / "result.json").write_text("{}")
    assert sorted(p.name for p in target.iterdir()) == ["figures", "report.md", "result.json"]
    (target / "mine.txt").write_text("the user's")
    with pytest.raises(RuntimeError), atomic_dir(target, marker="result.json") as tmp:
        (tmp / "report.md").write_text("two, half-way")
        raise RuntimeError("killed mid-way")
    assert (target / "report.md").read_text() == "one"  # untouched
    assert (target / "result.json").is_file()
    with atomic_dir(target, marker="result.json") as tmp:
        (tmp / "report.md").write_text("three")
        (tmp / "figures").mkdir()
        (tmp / "result.json").write_text("{}")
    assert (target / "report.md").read_text() == "three"
    assert (target / "mine.txt").read_text() == "the user's"  # other files stay
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]  # no leftovers


def test_a_failed_report_leaves_the_folder_as_it_was(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, paper_platform: Case
) -> None:
    from centripush.design import report

    def boom(case: Case) -> dict[str, float]:
        raise RuntimeError("killed before result.json")

    monkeypatch.setattr(report, "case_result", boom)
    with pytest.raises(RuntimeError):
        report.write_case_report(paper_platform, tmp_path / "r")
    assert not (tmp_path / "r").exists()


# -- design outcomes ---------------------------------------------------------------------------
@pytest.mark.slow
def test_a_base_that_cannot_be_sized_fails_the_outcome(run_cli: RunCli) -> None:
    code, out, _ = run_cli("optimise", CORPUS / "safety-factor-1e30.toml", "--json")
    data = json.loads(out)
    assert code == 1 and data["status"] == "no_base"
    assert "cannot be sized" in data["message"] and "infeasible" in data["message"]
    assert "base_length" not in data["design"]


@pytest.mark.slow
def test_the_design_does_not_depend_on_the_start_or_the_duration(
    case_paths: dict[str, Path],
) -> None:
    """Same k, b, ω and the same base whatever the starting speed (within bounds) or
    ``scenario.duration``.  Before the fix the gauge changed: six gauges tie on mass
    (stress and stiffness active, m = 9 ρ E F² / (σ² k_req)) and solver noise chose."""
    from centripush.design.workflow import design_case_outcome

    worked = load_case(case_paths["worked-example"])
    ref = design_case_outcome(worked).to_dict()["design"]
    for change in ({"actuator.speed": 1000.0}, {"scenario.duration": 0.05}):
        other = design_case_outcome(replace_dotted(worked, change)).to_dict()["design"]
        assert other["base_thickness"] == ref["base_thickness"], change
        for key in ref:
            if isinstance(ref[key], float):
                assert other[key] == pytest.approx(ref[key], rel=1e-6), (change, key)


def test_an_unexpected_error_is_one_line_and_exit_2(
    monkeypatch: pytest.MonkeyPatch, run_cli: RunCli
) -> None:
    import warnings

    import numpy as np

    from centripush.design.commands import limits as limits_command

    def broken(args: object) -> int:
        warnings.warn("overflow encountered", RuntimeWarning, stacklevel=1)
        np.float64(1e308) * np.float64(10.0)  # an overflow numpy would warn about
        raise ZeroDivisionError("float division by zero\nsecond line")

    monkeypatch.setattr(limits_command, "run", broken)
    code, out, err = run_cli("limits", CORPUS / "no-requirements.toml")
    line = one_error_line(err)
    assert code == 2 and out == ""
    assert "no-requirements.toml: cannot be treated: ZeroDivisionError" in line


@pytest.mark.slow
@pytest.mark.parametrize("name", ["friction-1e-9-optimise.toml"])
def test_optimise_of_a_platform_that_hardly_sticks_ends_infeasible(
    name: str, run_cli: RunCli
) -> None:
    # μ = 1e-9 ran past 120 s: the speed search now gives up after MAX_FAILED_SOLVES
    code, out, _ = run_cli("optimise", CORPUS / name, "--json")
    data = json.loads(out)
    assert code == 1 and data["status"] == "infeasible"
