"""One import namespace: the distribution installs ``centripush`` alone (docs/ARCHITECTURE)."""

from __future__ import annotations

import ast
import importlib
import importlib.metadata
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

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


def _from_repository(code: str) -> subprocess.CompletedProcess[str]:
    """Run ``code`` with the repository root as the working directory (first on sys.path,
    as ``python -m pytest`` and ``python -m centripush.design.cli`` run from a checkout)."""
    return subprocess.run(
        [sys.executable, "-c", code], cwd=REPO, capture_output=True, text=True, check=True
    )


#: the tests run against the repository's own files (an editable install), not a copy
EDITABLE = Path(centripush.__file__).parent == REPO / "centripush"
editable_only = pytest.mark.skipif(not EDITABLE, reason="an installed copy, not the checkout")


def test_no_symbolic_link_in_the_repository() -> None:
    # git's mode 120000 is a link; on Windows (core.symlinks=false) it checks out as a file
    if not (REPO / ".git").exists():
        pytest.skip("not a git checkout (an unpacked sdist)")
    staged = subprocess.run(
        ["git", "ls-files", "-s"], cwd=REPO, capture_output=True, text=True, check=True
    ).stdout.splitlines()
    assert staged and not [line for line in staged if line.startswith("120000")]
    links = [p for p in (REPO / "centripush").iterdir() if p.is_symlink()]
    assert not links


def test_every_package_folder_is_built() -> None:
    """Each folder of the mapped subpackages that holds modules or data is a package of
    pyproject.toml (a folder missed there is missing from the wheel)."""
    config = tomllib.loads((REPO / "pyproject.toml").read_text(encoding="utf-8"))
    setuptools = config["tool"]["setuptools"]
    mapping = setuptools["package-dir"]
    assert mapping == {f"centripush.{name}": name for name in ("design", "models", "problems")}
    built = set(setuptools["packages"])
    for package, folder in mapping.items():
        for sub in [REPO / folder, *(REPO / folder).rglob("*")]:
            if sub.is_dir() and sub.name != "__pycache__" and any(sub.glob("*.*")):
                dotted = ".".join([package, *sub.relative_to(REPO / folder).parts])
                assert dotted in built, dotted


@editable_only
def test_one_copy_of_every_class_from_the_repository_root() -> None:
    out = _from_repository(
        "import centripush as cp, centripush.models.parameters as p, centripush.design.input.case\n"
        "print(p.__file__)\n"
        "print(cp.Case is p.Case is centripush.design.input.case.Case)\n"
        "for name in ('models.parameters', 'design.input.case', 'problems.compliance'):\n"
        "    try:\n"
        "        __import__(name)\n"
        "    except ImportError as exc:\n"
        "        print(exc)\n"
    ).stdout.splitlines()
    assert Path(out[0]) == REPO / "models" / "parameters.py"
    assert out[1] == "True"
    # a folder imported by its own name would be a second copy of every class: refused
    assert len(out) == 5
    for folder, line in zip(("models", "design", "problems"), out[2:], strict=True):
        assert f"import centripush.{folder}" in line


@editable_only
def test_docs_generator_finds_the_repository_without_links() -> None:
    out = _from_repository("from centripush.design import docs; print(docs.REPOSITORY)")
    assert Path(out.stdout.strip()) == REPO


@pytest.mark.parametrize(
    "package", ["centripush", "centripush.models.hybrid", "centripush.models.planar"]
)
def test_lazy_exports_agree_with_the_typed_imports(package: str) -> None:
    """A package that imports its names on first use (``_EXPORTS``, centripush._lazy) says
    the same imports under TYPE_CHECKING for mypy: the two and ``__all__`` agree."""
    module = importlib.import_module(package)
    tree = ast.parse(Path(str(module.__file__)).read_text(encoding="utf-8"))
    typed = {}
    for node in ast.walk(tree):
        if isinstance(node, ast.If) and ast.unparse(node.test) == "TYPE_CHECKING":
            for imp in node.body:
                if isinstance(imp, ast.ImportFrom):
                    for alias in imp.names:
                        typed[alias.asname or alias.name] = (imp.module, alias.name)
    assert typed == module._EXPORTS
    assert set(module.__all__) == set(typed) | (
        {"__version__"} if package == "centripush" else set()
    )
    for name in module.__all__:
        assert getattr(module, name) is not None
    # one name per thing: an exported name is its definition's name, except the few
    # short names documented as the user's verbs
    renamed = {k: v[1] for k, v in typed.items() if k != v[1]}
    assert package != "centripush" or renamed == {
        "optimise": "optimise_compliance",
        "write_report": "write_case_report",
    }


def test_import_centripush_alone_loads_no_model() -> None:
    out = subprocess.run(
        [sys.executable, "-c", "import sys, centripush; print(sorted(sys.modules))"],
        capture_output=True,
        text=True,
        check=True,
    )
    loaded = eval(out.stdout)
    assert [m for m in loaded if m.startswith("centripush.")] == ["centripush._lazy"]
