"""The ``centripush`` command line: the JSON contract of ``docs/json.md`` and the help texts."""

from __future__ import annotations

import json
import math
import re
import subprocess
import sys
from collections.abc import Callable
from pathlib import Path

import pytest

from centripush.design.cli import COMMANDS, main
from centripush.models.parameters import Case, G
from centripush.models.platform import blocking_force, liftoff_speed, slip_onset_speed

#: ``docs/json.md``, ``limits CASE`` (docs/model.md §8: every command's JSON carries
#: ``status`` and ``message``)
LIMITS_KEYS = {
    "status",
    "message",
    "slip_onset_speed",
    "motion_onset_speed",
    "liftoff_speed",
    "blocking_force",
    "max_load_mass",
    "free_velocity",
}


def test_limits_json_has_exactly_the_model_keys_and_nothing_else_on_stdout(
    paper_platform_path: Path, paper_platform: Case
) -> None:
    # a real process: stdout must be one JSON object, nothing before or after it
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "centripush.design.cli",
            "limits",
            str(paper_platform_path),
            "--json",
        ],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 0, proc.stderr
    data = json.loads(proc.stdout)  # raises if anything else is on stdout
    assert isinstance(data, dict)
    assert set(data) == LIMITS_KEYS
    # the values are the closed forms (docs/model.md §2) of the paper platform, SI units
    c = paper_platform
    mt, ub, mu = c.total_mass, c.actuator.unbalance, c.platform.mu_s
    assert math.isclose(data["liftoff_speed"], liftoff_speed(mt, ub), rel_tol=1e-12)
    assert math.isclose(data["slip_onset_speed"], slip_onset_speed(mt, ub, mu), rel_tol=1e-12)
    fb = blocking_force(mt, ub, 900.0, mu)
    assert math.isclose(data["blocking_force"], fb, rel_tol=1e-12)
    assert math.isclose(data["max_load_mass"], fb / (c.object.friction * G), rel_tol=1e-12)


def test_limits_text_output(
    run_cli: Callable[..., tuple[int, str, str]], paper_platform_path: Path
) -> None:
    code, out, _ = run_cli("limits", paper_platform_path)
    assert code == 0
    assert "lift-off speed" in out and "1151.2" in out
    assert "blocking force" in out and "254.49" in out  # mN at 900 rad/s, paper Fig. 4a


def test_help_lists_every_subcommand(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as exc:
        main(["--help"])
    assert exc.value.code == 0
    out = capsys.readouterr().out
    assert "usage: centripush" in out
    for name in ("limits", "report", "reproduce"):
        assert name in out


@pytest.mark.parametrize("name", COMMANDS)
def test_every_subcommand_has_help(name: str, capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as exc:
        main([name, "--help"])
    assert exc.value.code == 0
    assert f"usage: centripush {name}" in capsys.readouterr().out


def test_bad_usage_exits_2_without_traceback(capsys: pytest.CaptureFixture[str]) -> None:
    for argv in (["no-such-command"], ["limits"], ["limits", "a.toml", "--bogus"]):
        with pytest.raises(SystemExit) as exc:
            main(argv)
        assert exc.value.code == 2
        captured = capsys.readouterr()
        assert captured.out == ""
        assert "centripush: error:" in captured.err
        assert "Traceback" not in captured.err


def test_report_and_reproduce_json_print_one_object(
    tmp_path: Path, run_cli: Callable[..., tuple[int, str, str]], case_paths: dict[str, Path]
) -> None:
    out = tmp_path / "r"
    code, stdout, _ = run_cli("report", case_paths["needle-fig9"], "--out", out, "--json")
    assert code == 0
    data = json.loads(stdout)
    assert Path(data["report"]) == out / "report.html"
    assert Path(data["result"]).is_file()


# --- status and message in every command's JSON, exit statuses, bad input -------------


def _json(run_cli: Callable[..., tuple[int, str, str]], *args: str | Path) -> tuple[int, dict]:
    code, out, _ = run_cli(*args, "--json")
    data = json.loads(out)
    assert isinstance(data, dict) and {"status", "message"} <= set(data), data
    assert isinstance(data["message"], str) and data["message"], data
    return code, data


def _one_line_error(err: str, *parts: str) -> None:
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("centripush: error: "), err
    assert "Traceback" not in err
    for p in parts:
        assert p in lines[0], (p, lines[0])


def test_version(capsys: pytest.CaptureFixture[str]) -> None:
    import centripush

    with pytest.raises(SystemExit) as exc:
        main(["--version"])
    assert exc.value.code == 0
    assert capsys.readouterr().out.strip() == f"centripush {centripush.__version__}"


def test_mistyped_option_shows_the_subcommand_usage(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as exc:
        main(["periodic", "a.toml", "--jsn"])
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert err.startswith("usage: centripush periodic ")
    assert "centripush: error: unrecognized arguments: --jsn" in err


def test_limits_json_status(
    run_cli: Callable[..., tuple[int, str, str]], paper_platform_path: Path
) -> None:
    code, data = _json(run_cli, "limits", paper_platform_path)
    assert code == 0 and data["status"] == "ok"


def test_periodic_json_below_onset_and_detached_say_why(
    run_cli: Callable[..., tuple[int, str, str]], paper_platform_path: Path, tmp_path: Path
) -> None:
    def case_file(name: str, **values: float) -> Path:
        text = paper_platform_path.read_text()
        for key, value in values.items():  # `key = ...` lines of the bundled file
            text, n = re.subn(rf"(?m)^{key} = .*$", f"{key} = {value!r}", text)
            assert n == 1, key
        path = tmp_path / f"{name}.toml"
        path.write_text(text)
        return path

    code, data = _json(run_cli, "periodic", case_file("slow", speed=600.0))
    assert code == 1 and data["status"] == "below_onset"
    assert data["mean_force"] is None and "slip onset" in data["message"]
    code, data = _json(run_cli, "periodic", case_file("stiff", stiffness=1e5, damping=0.0))
    assert code == 1 and data["status"] == "detached"
    assert data["mean_force"] is None and "detaches" in data["message"]
    code, data = _json(run_cli, "periodic", case_file("fine"))
    assert code == 0 and data["status"] == "ok" and data["mean_force"] > 0


def test_simulate_json_short_run_has_no_tau(
    run_cli: Callable[..., tuple[int, str, str]], paper_platform_path: Path
) -> None:
    # docs/model.md §8: a run that did not reach steady state reports no τ (the converged
    # τ of the paper platform is about 633 ms; a 1 s run would measure about 417 ms)
    code, data = _json(run_cli, "simulate", paper_platform_path, "--duration", "1")
    assert code == 0
    assert data["status"] == "not_steady" and data["steady_reached"] is False
    assert data["drift"] > 1e-2 and data["time_constant"] is None
    assert "time_constant" in data["message"]
    code, out, err = run_cli("simulate", paper_platform_path, "--duration", "1")
    assert "n/a (not steady)" in out and "417" not in out
    assert "did not reach steady state" in err


def test_optimise_without_requirements_is_bad_input(
    run_cli: Callable[..., tuple[int, str, str]], paper_platform_path: Path
) -> None:
    code, out, err = run_cli("optimise", paper_platform_path, "--json")
    assert code == 2 and out == ""
    _one_line_error(err, str(paper_platform_path), "requirements.mean_force: required by optimise")


def test_optimise_infeasible_json_exits_1(
    run_cli: Callable[..., tuple[int, str, str]], case_paths: dict[str, Path], tmp_path: Path
) -> None:
    text = case_paths["worked-example"].read_text()
    path = tmp_path / "too-much.toml"
    path.write_text(text.replace("mean_force = 0.05 ", "mean_force = 2.0 ", 1))
    code, data = _json(run_cli, "optimise", path)
    assert code == 1 and data["status"] == "infeasible" and data["design"] == {}
    assert "exceeds" in data["message"]


def test_case_and_study_files_are_told_apart(
    run_cli: Callable[..., tuple[int, str, str]], paper_platform_path: Path
) -> None:
    from centripush.design.study import bundled_study

    code, out, err = run_cli("study", paper_platform_path)
    assert code == 2 and out == ""
    _one_line_error(err, str(paper_platform_path), "this is a case file, not a study")
    study = bundled_study("fig8-stiffness")
    for command in ("limits", "periodic", "simulate", "optimise", "report"):
        code, out, err = run_cli(command, study)
        assert code == 2 and out == ""
        _one_line_error(err, str(study), "this is a study file, not a case")


@pytest.mark.parametrize(
    ("text", "key"),
    [
        (None, "(file): cannot read"),
        ("[platform\n", "(syntax): not valid TOML"),
        ("[platform]\nmass = 0.1\n", "actuator: missing required table"),
        (
            "[platform]\nmass = 0.1\n[actuator]\n[manipulator]\n[object]\n",
            "platform.friction: missing required key",
        ),
    ],
)
def test_bad_case_files_exit_2_with_one_line(
    run_cli: Callable[..., tuple[int, str, str]], tmp_path: Path, text: str | None, key: str
) -> None:
    path = tmp_path / "bad.toml"
    if text is not None:
        path.write_text(text)
    for command in ("limits", "periodic", "simulate", "optimise", "report"):
        code, out, err = run_cli(command, path, "--json")
        assert code == 2 and out == ""
        _one_line_error(err, str(path), key)


def test_new_case_template_loads_and_runs(
    run_cli: Callable[..., tuple[int, str, str]], tmp_path: Path
) -> None:
    from centripush.design.input.case import SCHEMA, load_case

    path = tmp_path / "mine.toml"
    code, data = _json(run_cli, "new", "case", path)
    assert code == 0 and data["status"] == "ok" and Path(data["path"]) == path
    text = path.read_text()
    for schema in SCHEMA.values():  # every key, set or commented, with its unit
        for key, spec in schema.items():
            line = next(x for x in text.splitlines() if x.lstrip("# ").startswith(f"{key} ="))
            if spec.unit != "–":
                assert f"[{spec.unit}]" in line, line
    case = load_case(path)
    assert case.name == "mine" and case.requirements.mean_force == 0.05  # worked example
    code, data = _json(run_cli, "limits", path)
    assert code == 0 and data["status"] == "ok"
    code, data = _json(run_cli, "periodic", path)
    assert code == 0 and data["status"] == "ok"
    # an existing file is left alone; --from names a bundled case
    code, _, err = run_cli("new", "case", path)
    assert code == 2
    _one_line_error(err, "exists already")
    code, _, err = run_cli("new", "case", "--from", "nope", tmp_path / "x.toml")
    assert code == 2
    _one_line_error(err, "no bundled case", "paper-platform")
    code, _ = _json(run_cli, "new", "case", "--from", "stiff-pin-table1", tmp_path / "pin.toml")
    assert code == 0 and load_case(tmp_path / "pin.toml").manipulator.stiffness == 2.5e6


def test_new_study_template_runs(
    run_cli: Callable[..., tuple[int, str, str]], tmp_path: Path
) -> None:
    path = tmp_path / "studies" / "sweep.toml"
    code, _ = _json(run_cli, "new", "study", path)
    assert code == 0
    code, data = _json(
        run_cli, "study", path, "--out", tmp_path / "out", "--workers", "1", "--no-report"
    )
    assert code == 0 and data["status"] == "ok" and data["points"] == 3
    assert data["counts"]["ok"] == 3 and data["report"] is None
    header = (tmp_path / "out" / "results.csv").read_text().splitlines()[0].split(",")
    assert header.count("status") == 1 and header.count("message") == 1
    code, _ = _json(run_cli, "new", "study", "--from", "fig4-limits", tmp_path / "f4.toml")
    assert code == 0
    from centripush.design.study import load_study

    assert load_study(tmp_path / "f4.toml").compute == "limits"


def test_progress_line_only_on_a_terminal_and_not_with_json(
    capsys: pytest.CaptureFixture[str],
) -> None:
    import time

    from centripush.design.cli.common import elapsed

    with elapsed("optimise x", force=True, delay=0.0) as line:
        line.stage = "verify"
        time.sleep(0.7)
    err = capsys.readouterr().err
    assert "optimise x verify ..." in err and err.endswith("\n")
    with elapsed("optimise x", enabled=False, force=True, delay=0.0):
        time.sleep(0.6)
    assert capsys.readouterr().err == ""
    with elapsed("optimise x", delay=0.0):  # stderr is not a terminal under pytest
        time.sleep(0.6)
    assert capsys.readouterr().err == ""


def test_json_reference_lists_the_new_commands_keys(
    run_cli: Callable[..., tuple[int, str, str]], tmp_path: Path, case_paths: dict[str, Path]
) -> None:
    from centripush.design.input.json_keys import COMMAND_KEYS

    documented = {c: [k for k, _, _ in keys] for c, keys in COMMAND_KEYS.items()}
    _, data = _json(run_cli, "new", "case", tmp_path / "c.toml")
    assert list(data) == documented["new"]
    _, data = _json(run_cli, "report", case_paths["needle-fig9"], "--out", tmp_path / "r")
    assert list(data) == documented["report"] and data["status"] == "ok"


def test_past_liftoff_statuses_and_exit_codes(
    run_cli: Callable[..., tuple[int, str, str]],
    paper_platform: Case,
    paper_platform_path: Path,
    tmp_path: Path,
) -> None:
    # 1200 rad/s is above the lift-off speed of 1151.2 rad/s (docs/model.md §2): a case
    # file there is refused at the input boundary (docs/case-file.md, extreme inputs) ...
    path = tmp_path / "fast.toml"
    text = paper_platform_path.read_text()
    path.write_text(re.sub(r"(?m)^speed = .*$", "speed = 1200.0", text))
    for command in ("simulate", "periodic"):
        code, out, err = run_cli(command, path, "--json")
        assert code == 2 and out == "" and ": actuator.speed: " in err
        assert "lift-off speed 1151.15" in err
    # ... but not by limits, whose window does not depend on the case speed (§8)
    code, out, err = run_cli("limits", path, "--json")
    assert code == 0 and err == ""
    assert json.loads(out)["status"] == "past_liftoff"
    # ... and a Case built in Python past lift-off is answered with a status and reason
    from centripush.models.hybrid import simulate
    from centripush.models.limits import limits
    from centripush.models.parameters import replace_dotted
    from centripush.models.periodic import periodic_orbit

    fast = replace_dotted(paper_platform, {"actuator.speed": 1200.0})
    lim = limits(fast)
    assert lim.status == "past_liftoff" and math.isnan(lim.free_velocity)
    assert "free_velocity: do not apply" in lim.message
    run = simulate(fast, 0.2)
    assert run.status == "liftoff" and run.liftoff and run.steady is None
    assert periodic_orbit(fast).status == "liftoff"


def test_every_bundled_file_makes_a_template_that_loads(tmp_path: Path) -> None:
    # the template of a bundled case holds the same case (values set, the rest at their
    # defaults); the template of a bundled study the same study, its base re-pointed
    import dataclasses

    from centripush.design.input.case import bundled_case, load_case
    from centripush.design.input.templates import bundled_names, case_template, study_template
    from centripush.design.study import bundled_study, load_study

    for name in bundled_names("case"):
        path = tmp_path / f"{name}.toml"
        path.write_text(case_template(name, name=name))
        assert load_case(path) == load_case(bundled_case(name)), name
    for name in bundled_names("study"):
        path = tmp_path / "elsewhere" / f"{name}.toml"
        path.parent.mkdir(exist_ok=True)
        path.write_text(study_template(path, name))
        new, old = load_study(path), load_study(bundled_study(name))
        assert dataclasses.replace(new, path=old.path) == old, name
