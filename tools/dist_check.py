"""Build the wheel and the sdist, install each into a clean environment, run from there.

``python tools/dist_check.py`` (``make dist-check``; CI runs it): ``python -m build``
writes the sdist and then the wheel built from that sdist (so a file the sdist misses
fails the wheel's checks too) into ``build/dist-check/dist``; the sdist must hold the
files its own tests read and no symbolic link.  Then for each artifact a new virtual
environment gets it with pytest and hypothesis (versions from constraints.txt), and from
a working directory outside any source tree it runs ``centripush limits`` on a bundled
case of the installed copy and a subset of the tests: the repository's tests against the
wheel, the unpacked sdist's own tests against the sdist.  Exit 0 when all pass.
"""

from __future__ import annotations

import shutil
import subprocess
import sys
import tarfile
import venv
from pathlib import Path

__all__ = ["SDIST_FILES", "TESTS", "main"]

ROOT = Path(__file__).absolute().parents[1]
WORK = ROOT / "build" / "dist-check"
#: the tests run from each installed copy: the packaging, a command, the docs and examples
TESTS = ("tests/test_namespace.py", "tests/test_limits_any_speed.py", "tests/test_examples.py")
#: files the sdist must hold (its tests read them)
SDIST_FILES = (
    "LICENSE",
    "README.md",
    "constraints.txt",
    "design/cases/paper-platform.toml",
    "design/cases/identify-example-trace.csv",
    "design/studies",
    "docs/json.md",
    "docs/model.md",
    "examples/quick_start.py",
    "reports/reproduction/report.md",
    "tests/conftest.py",
    *TESTS,
)


def _run(command: list[str], cwd: Path) -> str:
    print("+", " ".join(command), flush=True)
    done = subprocess.run(command, cwd=cwd, capture_output=True, text=True)
    if done.returncode:
        sys.stdout.write(done.stdout[-4000:] + done.stderr[-4000:])
        raise SystemExit(f"dist-check: failed (exit {done.returncode}): {' '.join(command)}")
    return done.stdout


def _check_sdist(sdist: Path) -> Path:
    with tarfile.open(sdist) as tar:
        members = tar.getmembers()
        links = [m.name for m in members if m.issym() or m.islnk()]
        if links:
            raise SystemExit(f"dist-check: {sdist.name} holds links: {links}")
        top = members[0].name.split("/")[0]
        names = {m.name.removeprefix(top + "/") for m in members}
        missing = [f for f in SDIST_FILES if f not in names]
        if missing:
            raise SystemExit(f"dist-check: {sdist.name} lacks {missing}")
        tar.extractall(WORK, filter="data")
    return WORK / top


def _install(artifact: Path, name: str) -> Path:
    env = WORK / f"venv-{name}"
    venv.EnvBuilder(with_pip=True, clear=True).create(env)
    python = env / ("Scripts" if sys.platform == "win32" else "bin") / "python"
    pip = [str(python), "-m", "pip", "install", "--quiet", "-c", str(ROOT / "constraints.txt")]
    _run([*pip, str(artifact), "pytest", "hypothesis"], WORK)
    return python


def _use(python: Path, tests_root: Path, outside: Path) -> None:
    """``centripush limits`` on the installed bundled case, then the tests, from ``outside``."""
    case = _run(
        [str(python), "-c", "import centripush; print(centripush.bundled_case('paper-platform'))"],
        outside,
    ).strip()
    if not Path(case).is_relative_to(python.parents[1]):
        raise SystemExit(f"dist-check: the bundled case is not the installed copy's: {case}")
    command = python.parent / ("centripush.exe" if sys.platform == "win32" else "centripush")
    print(_run([str(command), "limits", case], outside), end="")
    tests = [str(tests_root / t) for t in TESTS]
    print(_run([str(python), "-m", "pytest", "-q", "-p", "no:cacheprovider", *tests], outside))


def main() -> int:
    shutil.rmtree(WORK, ignore_errors=True)
    dist = WORK / "dist"
    _run([sys.executable, "-m", "build", "--outdir", str(dist), str(ROOT)], ROOT)
    (sdist,) = dist.glob("*.tar.gz")
    (wheel,) = dist.glob("*.whl")
    source = _check_sdist(sdist)
    outside = WORK / "cwd"  # no centripush/ folder here to shadow the installed copy
    outside.mkdir()
    _use(_install(wheel, "wheel"), ROOT, outside)
    _use(_install(sdist, "sdist"), source, outside)
    print(f"dist-check: {wheel.name} and {sdist.name} install and run")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
