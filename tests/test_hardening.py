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
from collections.abc import Callable, Iterator
from pathlib import Path

import pytest

from centripush.design.input.case import CaseError, load_case
from centripush.design.input.files import SHOWN_CHARS, shown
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
    from centripush.design.cli import identify as command
    from centripush.design.input.case import bundled_case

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
    from centripush.design.reporting import case_report as report

    def boom(case: Case) -> dict[str, float]:
        raise RuntimeError("killed before result.json")

    monkeypatch.setattr(report, "case_result", boom)
    with pytest.raises(RuntimeError):
        report.write_case_report(paper_platform, tmp_path / "r")
    assert not (tmp_path / "r").exists()


# -- output folders: one run at a time, no link followed (issue 26) ------------------------
_HOLDER = """
import sys
from centripush.design.output import claim_out_dir
claim_out_dir(sys.argv[1])
print("held", flush=True)
sys.stdin.read()
"""


@pytest.fixture
def held_folder(tmp_path: Path) -> Iterator[tuple[Path, int]]:
    """A folder claimed by another process (its pid) until the test ends."""
    import subprocess
    import sys

    folder = tmp_path / "busy"
    holder = subprocess.Popen(
        [sys.executable, "-c", _HOLDER, str(folder)],
        stdin=subprocess.PIPE,
        stdout=subprocess.PIPE,
        text=True,
        cwd=tmp_path,  # not a source tree: its centripush/ would shadow an installed copy
    )
    assert holder.stdout is not None and holder.stdout.readline().strip() == "held"
    yield folder, holder.pid
    assert holder.stdin is not None
    holder.stdin.close()
    holder.wait()
    holder.stdout.close()


@pytest.mark.parametrize("command", ["study", "simulate", "report", "reproduce", "identify"])
def test_a_second_run_into_a_folder_is_refused_naming_the_holder(
    command: str, held_folder: tuple[Path, int], run_cli: RunCli
) -> None:
    from centripush.design.input.case import bundled_case

    folder, pid = held_folder
    trace = bundled_case("identify-example").with_name("identify-example-trace.csv")
    argv: dict[str, tuple[str | Path, ...]] = {
        "study": ("study", CORPUS / "study-speed-1e-9.toml"),
        "simulate": ("simulate", CORPUS / "no-requirements.toml"),
        "report": ("report", CORPUS / "no-requirements.toml"),
        "reproduce": ("reproduce",),
        "identify": ("identify", bundled_case("identify-example"), trace),
    }
    code, out, err = run_cli(*argv[command], "--out", folder, "--json")
    assert code == 2 and out == ""
    line = one_error_line(err)
    assert ": --out: in use by another centripush run" in line and f"pid {pid}" in line
    assert sorted(p.name for p in folder.iterdir()) == [".centripush.lock"]  # nothing written


def test_a_claim_is_released_and_a_folder_left_empty_is_removed(tmp_path: Path) -> None:
    from centripush.design.output import claim_out_dir, holding_out_dir, release_out_dirs

    folder = tmp_path / "a" / "b"
    with holding_out_dir(folder), holding_out_dir(tmp_path / "a" / ".." / "a" / "b"):
        assert (folder / ".centripush.lock").read_text().strip() == str(os.getpid())
    assert not folder.exists()  # created for the claim and left empty
    claim_out_dir(folder)
    (folder / "kept.txt").write_text("x")
    release_out_dirs()
    assert sorted(p.name for p in folder.iterdir()) == ["kept.txt"]
    with pytest.raises(OutputError, match="empty path"):
        claim_out_dir("")


@pytest.mark.parametrize("command", ["study", "reproduce"])
def test_an_empty_out_is_refused_everywhere(command: str, run_cli: RunCli) -> None:
    argv = ("study", CORPUS / "study-speed-1e-9.toml") if command == "study" else ("reproduce",)
    code, out, err = run_cli(*argv, "--out", "", "--json")
    assert code == 2 and out == ""
    assert ": --out: empty path" in one_error_line(err)


def test_a_link_planted_in_a_study_folder_is_not_followed(tmp_path: Path, run_cli: RunCli) -> None:
    elsewhere = tmp_path / "precious.txt"
    elsewhere.write_text("not a study's points: no newline at the end")
    folder = tmp_path / "s"
    folder.mkdir()
    (folder / "points.jsonl").symlink_to(elsewhere)
    code, out, err = run_cli(
        "study", CORPUS / "study-speed-1e-9.toml", "--out", folder, "--json", "--workers", "1"
    )
    assert code == 2 and out == ""
    line = one_error_line(err)
    assert "points.jsonl is a symbolic link" in line and ": --out: " in line
    assert elsewhere.read_text() == "not a study's points: no newline at the end"
    (folder / "points.jsonl").unlink()
    (folder / "figures").symlink_to(tmp_path, target_is_directory=True)
    code, out, err = run_cli(
        "study", CORPUS / "study-speed-1e-9.toml", "--out", folder, "--json", "--workers", "1"
    )
    assert code == 2 and "figures is a symbolic link" in one_error_line(err)
    assert not (tmp_path / "report.html").exists() and not list(tmp_path.glob("*.svg"))


def test_stale_partial_entries_are_cleaned_on_the_next_run(tmp_path: Path) -> None:
    beside = tmp_path / ".r.abcd1234.partial"
    inside = tmp_path / "r" / ".figures.abcd_123.old"
    for d in (beside, inside):
        d.mkdir(parents=True)
        (d / "half.svg").write_text("<svg")
    torn = tmp_path / "r" / ".report.md.x1y2z3w4.tmp"
    torn.write_text("half")
    mine = tmp_path / "r" / ".my-notes"
    mine.write_text("the user's")
    with atomic_dir(tmp_path / "r", marker="result.json") as tmp:
        (tmp / "result.json").write_text("{}")
    assert not beside.exists() and not inside.exists() and not torn.exists()
    assert mine.read_text() == "the user's"
    assert sorted(p.name for p in (tmp_path / "r").iterdir()) == [".my-notes", "result.json"]


def test_out_dot_writes_and_cleans_in_the_current_folder(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.chdir(tmp_path)
    stale = tmp_path / f".{tmp_path.name}.abcd1234.partial"
    stale.mkdir()
    with atomic_dir(".", marker="result.json") as tmp:
        (tmp / "result.json").write_text("{}")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["result.json"]


def test_a_failed_study_report_leaves_no_half_report(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, run_cli: RunCli
) -> None:
    from centripush.design.reporting import study_report

    real = study_report.render_report

    def killed_after_the_figures(title: str, sections: list, out: Path) -> None:
        real(title, sections, out)
        raise RuntimeError("killed before the rename")

    monkeypatch.setattr(study_report, "render_report", killed_after_the_figures)
    folder = tmp_path / "s"
    code, _, _ = run_cli(
        "study", CORPUS / "study-speed-1e-9.toml", "--out", folder, "--json", "--workers", "1"
    )
    assert code == 3
    names = sorted(p.name for p in folder.iterdir())
    assert names == ["points.jsonl", "results.csv", "study.json"]  # no report, no figures


# -- processes: a killed study takes its pool workers with it (issue 26) --------------------
def _children(pid: int) -> set[int]:
    path = Path(f"/proc/{pid}/task/{pid}/children")
    return {int(p) for p in path.read_text().split()} if path.exists() else set()


def _alive(pid: int) -> bool:
    """Running (a zombie waiting for a reaper that never comes counts as ended)."""
    try:
        status = Path(f"/proc/{pid}/status").read_text()
    except FileNotFoundError:
        return False
    state = next(line for line in status.splitlines() if line.startswith("State:"))
    return "Z" not in state.split()[1]


@pytest.mark.slow
@pytest.mark.skipif(not Path("/proc/self/task").exists(), reason="reads /proc (Linux)")
def test_sigkill_of_a_study_ends_its_pool_workers(tmp_path: Path) -> None:
    import signal
    import subprocess
    import sys
    import time

    from centripush.design.input.case import bundled_case

    study = tmp_path / "long.toml"
    study.write_text(
        f'base = "{bundled_case("paper-platform")}"\ncompute = "periodic"\n[vary]\n'
        '"actuator.speed" = { from = 750.0, to = 1120.0, count = 400 }\n'
    )
    run = subprocess.Popen(
        [sys.executable, "-m", "centripush.design.cli", "study", str(study),
         "--out", str(tmp_path / "s"), "--workers", "2", "--json"],
        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, cwd=tmp_path,
    )  # fmt: skip
    try:
        workers: set[int] = set()
        for _ in range(600):  # until both workers are up (polling, no timing asserted)
            workers = _children(run.pid)
            if len(workers) >= 2 or run.poll() is not None:
                break
            time.sleep(0.1)
        assert len(workers) >= 2, "the study did not start its workers"
        run.send_signal(signal.SIGKILL)
        run.wait()
        for _ in range(300):
            if not any(_alive(w) for w in workers):
                break
            time.sleep(0.1)
        assert not any(_alive(w) for w in workers), "pool workers outlived the study"
    finally:
        if run.poll() is None:
            run.kill()
            run.wait()
        for w in workers:
            if _alive(w):
                os.kill(w, signal.SIGKILL)


# -- issue 26: input errors, not crashes; bounded work; typed study values -----------------
#: (corpus file, key the one-line error must name): refused by limits and simulate
REJECTED_26 = [
    ("planar-speed-1e150.toml", "actuator.motor[0].speed"),
    ("planar-yaw-inertia-1e-28.toml", "platform.yaw_inertia"),
    ("duration-1e4.toml", "scenario.duration"),
]


@pytest.mark.parametrize(("name", "key"), REJECTED_26)
@pytest.mark.parametrize("command", ["limits", "simulate"])
def test_issue_26_reproducers_are_input_errors(
    name: str, key: str, command: str, run_cli: RunCli
) -> None:
    code, out, err = run_cli(command, CORPUS / name, "--json")
    assert code == 2 and out == ""
    line = one_error_line(err)
    assert f"{name}: {key}: " in line


def test_a_planar_speed_past_lift_off_is_refused_with_the_1d_rule() -> None:
    from centripush.design.input.planar_case import load_any_case

    with pytest.raises(CaseError, match="at or past the lift-off speed") as info:
        load_any_case(CORPUS / "planar-speed-1e150.toml")
    one_d = load_case(CORPUS / "no-requirements.toml")
    with pytest.raises(ParameterError, match="at or past the lift-off speed"):
        from centripush.design.input.case import check_physics

        check_physics(replace_dotted(one_d, {"actuator.speed": 1e150}))
    assert "1e+150 rad/s" in str(info.value)


def test_a_huge_phase_is_reduced_to_one_turn() -> None:
    from centripush.design.input.planar_case import load_any_case

    case = load_any_case(CORPUS / "planar-phase-1e300.toml")
    phase = case.motors[0].phase  # type: ignore[union-attr]
    assert phase == math.fmod(1e300, 2 * math.pi) and abs(phase) < 2 * math.pi
    one_d = replace_dotted(load_case(CORPUS / "no-requirements.toml"), {"actuator.phase": 7.0})
    assert one_d.actuator.phase == pytest.approx(7.0 - 2 * math.pi, abs=1e-15)
    within = replace_dotted(one_d, {"actuator.phase": 3.0})
    assert within.actuator.phase == 3.0  # within one turn: kept as written


def test_the_yaw_inertia_bound_is_relative_to_the_support_spread() -> None:
    from dataclasses import replace

    from centripush.design.input.planar_case import bundled_planar_case, load_any_case
    from centripush.models.planar.case import MIN_YAW_INERTIA_RATIO, PlanarCase

    case = load_any_case(bundled_planar_case("paper-robot-planar"))
    assert isinstance(case, PlanarCase)
    least = MIN_YAW_INERTIA_RATIO * case.total_mass * case.platform.support_spread**2
    assert case.platform.yaw_inertia > 100 * least  # the bundled robot is far above
    ok = replace(case, platform=replace(case.platform, yaw_inertia=1.01 * least))
    assert ok.platform.yaw_inertia == 1.01 * least
    with pytest.raises(ParameterError) as info:
        replace(case, platform=replace(case.platform, yaw_inertia=0.99 * least))
    assert info.value.key == "platform.yaw_inertia"


@pytest.mark.parametrize("planar", [False, True])
def test_a_long_duration_option_is_refused_before_any_work(planar: bool, run_cli: RunCli) -> None:
    from centripush.design.input.planar_case import bundled_planar_case
    from centripush.models.parameters import MAX_SIMULATED_PERIODS

    case = bundled_planar_case("paper-robot-planar") if planar else CORPUS / "no-requirements.toml"
    code, out, err = run_cli("simulate", case, "--duration", "1e4", "--json")
    assert code == 2 and out == ""
    line = one_error_line(err)
    assert ": --duration: " in line and f"more than the {MAX_SIMULATED_PERIODS}" in line


def test_the_simulated_time_cap_holds_for_the_python_api(paper_platform: Case) -> None:
    from centripush.models.hybrid import simulate
    from centripush.models.parameters import MAX_SIMULATED_PERIODS

    cap = MAX_SIMULATED_PERIODS * paper_platform.period
    with pytest.raises(ValueError, match="duration: "):
        simulate(paper_platform, 1.01 * cap, record=False)
    from centripush.design.input.case import check_physics

    long = replace_dotted(paper_platform, {"scenario.duration": 1.01 * cap})
    with pytest.raises(ParameterError) as info:
        check_physics(long)  # the file boundary; the models may build such copies
    assert info.value.key == "scenario.duration"
    with pytest.raises(ValueError, match="duration: "):
        simulate(long, record=False)
    # a copy at another speed (the motion-onset search) is not refused for its duration
    assert replace_dotted(long, {"actuator.speed": 2 * paper_platform.actuator.speed})


@pytest.mark.slow
def test_planar_limits_with_beating_motors_do_not_run_away(run_cli: RunCli) -> None:
    """900 and 900.0001 rad/s beat with a period of 6e4 s: no window of a run can settle,
    and the adaptive free run stops after its first run (it doubled to 20 s before)."""
    from centripush.design.input.planar_case import load_any_case
    from centripush.models.planar import simulate_planar
    from centripush.models.planar.dynamics import ADAPTIVE_LIMIT, beat_period

    case = load_any_case(CORPUS / "planar-beat.toml")
    assert beat_period([m.speed for m in case.motors]) > ADAPTIVE_LIMIT  # type: ignore[union-attr]
    free = simulate_planar(case.__class__(**{**case.__dict__, "push": False}))  # type: ignore[arg-type]
    assert free.status.value == "not_steady" and "beat" in free.message
    assert free.t[-1] < ADAPTIVE_LIMIT / 4
    code, out, _ = run_cli("limits", CORPUS / "planar-beat.toml", "--json")
    data = json.loads(out)
    assert code == 0 and data["status"] == "not_steady" and data["tipping_speed"] > 900


def test_beat_period() -> None:
    from centripush.models.planar.dynamics import beat_period

    assert beat_period([900.0, -900.0]) == 0.0
    assert beat_period([900.0, 850.0]) == 0.0  # commensurate: whole common periods
    assert beat_period([900.0, 900.0001]) == pytest.approx(2 * math.pi / 1e-4, rel=1e-6)


def test_a_grid_too_large_is_refused_before_the_plan_is_built(run_cli: RunCli) -> None:
    from centripush.design.input.study_file import MAX_POINTS

    with pytest.raises(CaseError) as info:
        load_study(CORPUS / "study-grid-1e8.toml")
    assert info.value.key == "vary" and "10000 x 10000 = 100000000" in str(info.value)
    assert f"more than {MAX_POINTS}" in str(info.value)
    docs = (Path(__file__).parents[1] / "docs" / "study-file.md").read_text()
    assert f"is at most {MAX_POINTS}" in docs


def test_a_study_varies_the_number_of_motors(run_cli: RunCli, tmp_path: Path) -> None:
    from centripush.design.study.plan import plan

    study = load_study(CORPUS / "study-motors.toml")
    assert [p["actuator.motors"] for p in plan(study)] == [1, 2, 3]
    assert all(type(p["actuator.motors"]) is int for p in plan(study))
    code, out, err = run_cli(
        "study", CORPUS / "study-motors.toml", "--out", tmp_path / "m", "--json",
        "--workers", "1", "--no-report",
    )  # fmt: skip
    assert code == 0, err
    data = json.loads(out)
    # every point is read as a case; one motor at 900 rad/s is below its motion onset
    # (limits says no_motion, a study's infeasible), two and three motors are ok
    assert data["counts"]["bad_input"] == 0
    assert data["counts"]["ok"] == 2 and data["counts"]["infeasible"] == 1
    rows = (tmp_path / "m" / "results.csv").read_text().splitlines()[1:]
    assert [r.split(",")[0] for r in rows] == ["1", "2", "3"]


def test_a_frictionless_study_point_names_the_friction(run_cli: RunCli, tmp_path: Path) -> None:
    code, _, err = run_cli(
        "study", CORPUS / "study-friction-0-10.toml", "--out", tmp_path / "f", "--json",
        "--workers", "1", "--no-report",
    )  # fmt: skip
    assert code == 0, err
    rows = (tmp_path / "f" / "results.csv").read_text().splitlines()
    first = rows[1]
    assert first.startswith("0.0,") and ",bad_input," in first
    assert "platform.friction: must be > 0: a frictionless platform" in first
    assert "actuator.speed" not in first


# -- issue 26: the Python API checks its arguments like the files do -------------------------
def test_the_api_refuses_what_is_not_a_case(paper_platform: Case) -> None:
    import centripush as cp

    for call in (cp.limits, cp.periodic_orbit, cp.simulate, cp.optimise, cp.design_case):
        with pytest.raises(TypeError, match=r"^case: must be a Case"):
            call(None)  # type: ignore[arg-type]
    with pytest.raises(TypeError, match=r"^case: "):
        cp.write_report("paper-platform.toml", "out")  # type: ignore[arg-type]
    with pytest.raises(TypeError, match=r"^case: "):
        cp.replace_dotted("3", {"platform.mass": 1.0})  # type: ignore[arg-type]
    with pytest.raises(TypeError, match=r"^study: "):
        cp.run_study(CORPUS / "study-motors.toml", "out")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match=r"^workers: must be a whole number >= 1"):
        cp.run_study(load_study(CORPUS / "study-motors.toml"), "out", workers=0)


@pytest.mark.parametrize(
    ("kw", "name"),
    [
        ({"max_steps": 0}, "max_steps"),
        ({"max_steps": 2.5}, "max_steps"),
        ({"max_steps": True}, "max_steps"),
        ({"grid": (0, 0, 0)}, "grid[0]"),
        ({"grid": (5, 0, 1)}, "grid[1]"),
        ({"grid": 5}, "grid"),
        ({"trust": 0.0}, "trust"),
        ({"trust": math.nan}, "trust"),
    ],
)
def test_optimise_refuses_settings_that_compute_nothing(
    kw: dict[str, object], name: str, case_paths: dict[str, Path]
) -> None:
    import centripush as cp

    case = load_case(case_paths["worked-example"])
    with pytest.raises((TypeError, ValueError)) as info:
        cp.optimise(case, **kw)  # type: ignore[arg-type]
    assert str(info.value).startswith(f"{name}: ")


def test_parameters_take_numpy_numbers_and_refuse_booleans() -> None:
    import numpy as np

    from centripush.models.parameters import Actuator, Platform

    act = Actuator(
        motors=np.int64(2),  # type: ignore[arg-type]
        eccentric_mass=np.float64(2.1e-4),
        eccentricity=np.float32(1.77e-3),  # type: ignore[arg-type]
        speed=np.float64(900.0),
    )
    assert act.motors == 2 and type(act.motors) is int
    assert type(act.eccentric_mass) is float and type(act.eccentricity) is float
    for bad in (True, np.bool_(True), "0.1", None):
        with pytest.raises(ParameterError) as info:
            Platform(mass=bad, friction=0.4)  # type: ignore[arg-type]
        assert info.value.key == "platform.mass" and "must be a number" in str(info.value)
    with pytest.raises(ParameterError, match="whole number"):
        Actuator(motors=2.0, eccentric_mass=1e-4, eccentricity=1e-3, speed=900.0)  # type: ignore[arg-type]
    with pytest.raises(ParameterError) as info:
        Platform(mass=np.float64(-1.0), friction=0.4)
    assert str(info.value) == "platform.mass: must be > 0, got -1.0"  # not np.float64(-1.0)
    assert shown(np.float64(2.5)) == "2.5" and shown(np.int64(3)) == "3"


# -- the reproducers benchmarks/bench_fuzz.py kept ------------------------------------------
@pytest.mark.parametrize("path", sorted(CORPUS.glob("fuzz-*.toml")), ids=lambda p: p.stem)
def test_bench_fuzz_reproducers_keep_the_invariant(path: Path, tmp_path: Path) -> None:
    from fuzz_inputs import check_run, run_command

    command = path.stem.split("-")[1]  # fuzz-COMMAND-SEED
    if command == "planar":
        command = path.stem.split("-")[2]
    args: list[str | Path] = [command, path, "--json"]
    if command == "study":
        args += ["--out", tmp_path / "out", "--no-report", "--workers", "1"]
    run = run_command(args)
    assert check_run(command, run) is None, run.err


def test_api_reproducers_of_bench_fuzz(paper_platform: Case) -> None:
    from centripush.models.hybrid import simulate

    with pytest.raises(ParameterError, match="too large for a float"):
        simulate(paper_platform, 10**400, record=False)  # OverflowError before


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
    from centripush.problems.workflow.main_job import design_case

    worked = load_case(case_paths["worked-example"])
    ref = design_case(worked).to_dict()["design"]
    for change in ({"actuator.speed": 1000.0}, {"scenario.duration": 0.05}):
        other = design_case(replace_dotted(worked, change)).to_dict()["design"]
        assert other["base_thickness"] == ref["base_thickness"], change
        for key in ref:
            if isinstance(ref[key], float):
                assert other[key] == pytest.approx(ref[key], rel=1e-6), (change, key)


def test_an_unexpected_error_is_an_internal_error_exit_3(
    monkeypatch: pytest.MonkeyPatch, run_cli: RunCli
) -> None:
    """Issue 26: an exception that is not the input's is exit 3, one line saying it is
    centripush's own error (type and message), not blaming the case file; ``--debug``
    (before or after the subcommand) adds the traceback."""
    import warnings

    import numpy as np

    from centripush.design.cli import limits as limits_command

    def broken(args: object) -> int:
        warnings.warn("overflow encountered", RuntimeWarning, stacklevel=1)
        np.float64(1e308) * np.float64(10.0)  # an overflow numpy would warn about
        raise ZeroDivisionError("float division by zero\nsecond line")

    monkeypatch.setattr(limits_command, "run", broken)
    code, out, err = run_cli("limits", CORPUS / "no-requirements.toml")
    lines = err.strip().splitlines()
    assert code == 3 and out == "" and len(lines) == 1, err
    assert lines[0].startswith("centripush: internal error of centripush")
    assert "ZeroDivisionError: float division by zero second line" in lines[0]
    assert "no-requirements.toml" not in lines[0] and "--debug" in lines[0]
    for argv in (("--debug", "limits", CORPUS / "no-requirements.toml"),
                 ("limits", CORPUS / "no-requirements.toml", "--debug")):  # fmt: skip
        code, out, err = run_cli(*argv)
        assert code == 3 and "Traceback (most recent call last)" in err
        assert err.strip().splitlines()[-1].startswith("centripush: internal error")


@pytest.mark.parametrize("exc", [RuntimeError("boom"), MemoryError(), AttributeError("x")])
def test_every_kind_of_internal_error_is_exit_3(
    exc: BaseException, monkeypatch: pytest.MonkeyPatch, run_cli: RunCli
) -> None:
    from centripush.design.cli import periodic as periodic_command

    def broken(args: object) -> int:
        raise exc

    monkeypatch.setattr(periodic_command, "run", broken)
    code, out, err = run_cli("periodic", CORPUS / "no-requirements.toml", "--json")
    assert code == 3 and out == ""
    (line,) = err.strip().splitlines()
    assert line.startswith("centripush: internal error") and type(exc).__name__ in line
    if isinstance(exc, MemoryError):
        assert "out of memory" in line


@pytest.mark.slow
@pytest.mark.parametrize("name", ["friction-1e-9-optimise.toml"])
def test_optimise_of_a_platform_that_hardly_sticks_ends_infeasible(
    name: str, run_cli: RunCli
) -> None:
    # μ = 1e-9 ran past 120 s: the speed search now gives up after MAX_FAILED_SOLVES
    code, out, _ = run_cli("optimise", CORPUS / name, "--json")
    data = json.loads(out)
    assert code == 1 and data["status"] == "infeasible"
