"""Type-check the package ``centripush`` as it is installed: ``python tools/typecheck.py``.

The folders ``design/``, ``models/`` and ``problems/`` are mapped into the package by the
build backend (``[tool.setuptools.package-dir]`` in pyproject.toml).  mypy finds modules by
folders and cannot follow that mapping (setuptools' editable finder is an import hook, which
mypy does not run), so this script lays the package out as a wheel would, in
``build/typecheck/`` (ignored by git; only changed files are copied, so mypy's cache stays
valid), runs mypy on it with the repository's configuration and prints every reported path
as the repository's file (``design/input/case.py``, not
``build/typecheck/centripush/design/input/case.py``).
Extra arguments go to mypy.  The exit status is mypy's.
"""

from __future__ import annotations

import re
import shutil
import subprocess
import sys
import tomllib
from pathlib import Path

__all__ = ["ROOT", "TREE", "build_tree", "main", "package_sources"]

ROOT = Path(__file__).absolute().parents[1]
TREE = ROOT / "build" / "typecheck"
_SUFFIXES = (".py", ".pyi", ".typed")


def package_sources(root: Path = ROOT) -> dict[str, Path]:
    """Each package of pyproject.toml and the folder it is built from (the mapping)."""
    config = tomllib.loads((root / "pyproject.toml").read_text(encoding="utf-8"))
    setuptools = config["tool"]["setuptools"]
    mapping: dict[str, str] = setuptools.get("package-dir", {})
    sources = {}
    for package in setuptools["packages"]:
        parts = package.split(".")
        for n in range(len(parts), -1, -1):  # the longest mapped prefix
            prefix = ".".join(parts[:n])
            if prefix in mapping or n == 0:
                base = mapping.get(prefix, "")
                sources[package] = root.joinpath(base, *parts[n:])
                break
    return sources


def build_tree(root: Path = ROOT, tree: Path = TREE) -> dict[str, str]:
    """Copy the package's sources into ``tree``; returns tree path -> repository path."""
    origin: dict[str, str] = {}
    for package, source in package_sources(root).items():
        target = tree.joinpath(*package.split("."))
        for file in sorted(source.iterdir()):
            if file.is_file() and file.suffix in _SUFFIXES:
                dest = target / file.name
                origin[dest.relative_to(tree).as_posix()] = file.relative_to(root).as_posix()
                if not dest.is_file() or dest.read_bytes() != file.read_bytes():
                    dest.parent.mkdir(parents=True, exist_ok=True)
                    shutil.copy2(file, dest)
    for stale in [p for p in tree.rglob("*") if p.is_file()]:  # a file removed since
        if stale.relative_to(tree).as_posix() not in origin:
            stale.unlink()
    return origin


def main(argv: list[str] | None = None) -> int:
    origin = build_tree()
    command = [sys.executable, "-m", "mypy", "--config-file", str(ROOT / "pyproject.toml")]
    command += ["--cache-dir", str(ROOT / ".mypy_cache"), "-p", "centripush"]
    done = subprocess.run(
        [*command, *(sys.argv[1:] if argv is None else argv)],
        cwd=TREE,
        capture_output=True,
        text=True,
    )
    path = re.compile(r"^([^:\s]+\.pyi?)(?=:)", re.MULTILINE)
    for stream, text in ((sys.stdout, done.stdout), (sys.stderr, done.stderr)):
        stream.write(path.sub(lambda m: origin.get(m.group(1), m.group(1)), text))
    return done.returncode


if __name__ == "__main__":
    raise SystemExit(main())
