"""The scripts in ``examples/`` run as written and use only ``import centripush``."""

from __future__ import annotations

import ast
import runpy
import sys
from pathlib import Path

import pytest

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
SCRIPTS = sorted(EXAMPLES.glob("*.py"))
#: examples that take more than a few seconds
SLOW = {"design_optimise.py", "calibrate_and_design.py", "two_speed_identification.py"}


def test_there_are_examples() -> None:
    assert {p.name for p in SCRIPTS} >= {
        "quick_start.py",
        "design_optimise.py",
        "small_study.py",
        "calibrate_and_design.py",
        "two_speed_identification.py",
    }


@pytest.mark.parametrize("script", SCRIPTS, ids=lambda p: p.name)
def test_example_imports_only_the_public_api(script: Path) -> None:
    # the public API is `import centripush`: no sub-module imports, nothing else non-stdlib
    tree = ast.parse(script.read_text(encoding="utf-8"))
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            names = [node.module or ""]
        else:
            continue
        for name in names:
            top = name.split(".")[0]
            assert (
                name == "centripush"
                or (top in sys.stdlib_module_names and top != "centripush")
                or name == "__future__"
            ), f"{script.name} imports {name}"


def _run(script: Path, argv: list[str], monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(sys, "argv", [str(script), *argv])
    runpy.run_path(str(script), run_name="__main__")


@pytest.mark.parametrize(
    "script",
    [
        pytest.param(p, marks=[pytest.mark.slow] if p.name in SLOW else [], id=p.name)
        for p in SCRIPTS
    ],
)
def test_example_runs(
    script: Path,
    tmp_path: Path,
    monkeypatch: pytest.MonkeyPatch,
    capsys: pytest.CaptureFixture[str],
) -> None:
    takes_out_dir = "OUT_DIR" in script.read_text(encoding="utf-8")
    _run(script, [str(tmp_path)] if takes_out_dir else [], monkeypatch)
    out = capsys.readouterr().out
    assert out.strip(), f"{script.name} printed nothing"
    if script.name == "quick_start.py":
        for name in ("window.png", "orbit.png", "force.png"):
            assert (tmp_path / name).stat().st_size > 1000
        assert out.startswith("OperatingLimits(ok: ")
    if script.name == "calibrate_and_design.py":
        assert (tmp_path / "fitted" / "fitted.toml").is_file()
        assert (tmp_path / "report" / "report.html").stat().st_size > 1000
        assert "verified True" in out and "verified False" not in out
    if script.name == "two_speed_identification.py":
        assert (tmp_path / "two-speed" / "fitted.toml").is_file()
        assert "930 and 1060 rad/s together: ok" in out
        assert "the second speed shrinks the mass's std error" in out
    if script.name == "small_study.py":
        assert (tmp_path / "speed-sweep" / "results.csv").is_file()
        assert "RunSummary(ok: points = 4" in out
