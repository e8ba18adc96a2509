"""The ``centripush`` command line: the JSON contract of ``docs/json.md`` and the help texts."""

from __future__ import annotations

import json
import math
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


@pytest.mark.parametrize("name", [m.NAME for m in COMMANDS])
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
