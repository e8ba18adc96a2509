"""One import namespace: the distribution installs ``centripush`` alone (docs/ARCHITECTURE)."""

from __future__ import annotations

import importlib.metadata
import subprocess
import sys
from pathlib import Path

import centripush

REPO = Path(__file__).resolve().parents[1]


def test_distribution_installs_one_top_level_name() -> None:
    dist = importlib.metadata.distribution("centripush")
    top_level = (dist.read_text("top_level.txt") or "").split()
    assert top_level == ["centripush"]


def test_public_api_is_exported() -> None:
    for name in centripush.__all__:
        assert hasattr(centripush, name), name
    for name in ("load_case", "Case", "limits", "periodic_orbit", "simulate", "optimise"):
        assert name in centripush.__all__


def test_user_folder_with_models_and_design_does_not_shadow(tmp_path: Path) -> None:
    """A user's ``models.py`` and ``design/`` beside their script do not shadow centripush."""
    (tmp_path / "models.py").write_text("raise ImportError('the user module was imported')\n")
    (tmp_path / "design").mkdir()
    (tmp_path / "design" / "__init__.py").write_text("raise ImportError('user design')\n")
    case = REPO / "design" / "cases" / "paper-platform.toml"
    code = (
        "import centripush; "
        f"c = centripush.load_case({str(case)!r}); "
        "print(round(centripush.limits(c).liftoff_speed, 1))"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], cwd=tmp_path, capture_output=True, text=True, check=True
    )
    assert out.stdout.strip() == "1151.2"
