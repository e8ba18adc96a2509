"""Fixtures shared by the tests: the bundled case and study files, loaded cases, the CLI."""

from __future__ import annotations

from collections.abc import Callable, Iterator
from pathlib import Path

import pytest

from centripush.design.cli import main
from centripush.design.input.case import bundled_case, load_case
from centripush.models.parameters import Case

#: the folder of the bundled case files
CASES_DIR = bundled_case("paper-platform").parent


@pytest.fixture(scope="session", autouse=True)
def _interpreted_by_default(tmp_path_factory: pytest.TempPathFactory) -> Iterator[None]:
    """No test builds C libraries of the periodic model unless it asks for them
    (``CENTRIPUSH_COMPILE=0``; tests/test_periodic_native.py turns it on), and any
    library goes to the session's temporary folder, not the user's cache."""
    patch = pytest.MonkeyPatch()
    patch.setenv("CENTRIPUSH_COMPILE", "0")
    patch.setenv("CENTRIPUSH_CACHE", str(tmp_path_factory.mktemp("centripush-cache")))
    yield
    patch.undo()


@pytest.fixture(scope="session")
def case_paths() -> dict[str, Path]:
    """Every bundled case file by name (``"paper-platform"`` → its path)."""
    return {p.stem: p for p in sorted(CASES_DIR.glob("*.toml"))}


@pytest.fixture(scope="session")
def paper_platform_path() -> Path:
    """The bundled paper-platform case file (ICRA 2006/2007 parameters, ω = 900 rad/s)."""
    return bundled_case("paper-platform")


@pytest.fixture(scope="session")
def paper_platform(paper_platform_path: Path) -> Case:
    """The paper-platform case, loaded (a frozen value: safe to share)."""
    return load_case(paper_platform_path)


@pytest.fixture
def run_cli(capsys: pytest.CaptureFixture[str]) -> Callable[..., tuple[int, str, str]]:
    """Run ``centripush ARGS...`` in this process: (exit status, stdout, stderr)."""

    def run(*args: str | Path) -> tuple[int, str, str]:
        code = main([str(a) for a in args])
        captured = capsys.readouterr()
        return code, captured.out, captured.err

    return run
