"""Write a benchmark script's section of ``benchmarks/RESULTS.md``.

Every benchmark script collects its figures in a :class:`Section` (Markdown tables and
notes) and calls :meth:`Section.write` at the end.  The section starts with the
provenance of the numbers — date, git commit, machine (CPU model, cores), Python and the
versions of the key packages — and replaces only that script's previous section, so that
several scripts share one file::

    section = Section("bench_periodic", "Periodic orbit against the hybrid simulator")
    section.table(["k N/m", "F̄ mN"], [[50.0, 1.234]])
    section.note("dX/tol: difference in units of the tolerance")
    section.write()
"""

from __future__ import annotations

import datetime
import os
import platform
import re
import subprocess
import sys
from collections.abc import Sequence
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path

__all__ = ["RESULTS", "Section", "machine", "markdown_table", "provenance"]

#: the shared results file
RESULTS = Path(__file__).resolve().parent / "RESULTS.md"
#: packages whose versions are recorded with every section
PACKAGES = ("numpy", "scipy", "casadi", "cvxpy", "centripush")
_TITLE = (
    "# Benchmark results\n\n"
    "Written by the scripts in `benchmarks/`; each replaces only its own section.\n"
)
_ROOT = Path(__file__).resolve().parents[1]


def _cpu_model() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.lower().startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine() or "unknown"


def machine() -> str:
    """CPU model, number of logical cores and operating system, one line."""
    return f"{_cpu_model()}, {os.cpu_count()} cores, {platform.system()} {platform.release()}"


def _git_commit() -> str:
    try:
        head = subprocess.run(
            ["git", "rev-parse", "--short=12", "HEAD"],
            cwd=_ROOT,
            capture_output=True,
            text=True,
            check=True,
        ).stdout.strip()
        dirty = subprocess.run(
            ["git", "status", "--porcelain", "--untracked-files=no"],
            cwd=_ROOT,
            capture_output=True,
            text=True,
            check=True,
        ).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"
    return f"{head} (with uncommitted changes)" if dirty else head


def _version(name: str) -> str:
    try:
        return version(name)
    except PackageNotFoundError:
        return "not installed"


def provenance() -> list[str]:
    """The Markdown lines that say where the numbers come from."""
    now = datetime.datetime.now(datetime.UTC).strftime("%Y-%m-%d %H:%M UTC")
    packages = ", ".join(f"{name} {_version(name)}" for name in PACKAGES)
    return [
        f"- date: {now}",
        f"- commit: {_git_commit()}",
        f"- machine: {machine()}",
        f"- Python {platform.python_version()}; {packages}",
        f"- command: `{' '.join([Path(sys.argv[0]).name, *sys.argv[1:]])}`",
    ]


def _cell(value: object) -> str:
    if isinstance(value, float):
        return f"{value:.4g}"
    return str(value).replace("|", "\\|")


def markdown_table(headers: Sequence[str], rows: Sequence[Sequence[object]]) -> list[str]:
    """A Markdown table (floats to 4 significant digits; strings as given)."""
    lines = ["| " + " | ".join(headers) + " |", "|" + "---|" * len(headers)]
    lines += ["| " + " | ".join(_cell(v) for v in row) + " |" for row in rows]
    return lines


class Section:
    """One script's section of ``RESULTS.md``: a title, provenance, tables and notes."""

    def __init__(self, name: str, title: str, path: Path = RESULTS):
        self.name, self.title, self.path = name, title, path
        self.lines: list[str] = []

    def heading(self, text: str) -> None:
        """A sub-heading inside the section."""
        self.lines += ["", f"### {text}", ""]

    def table(self, headers: Sequence[str], rows: Sequence[Sequence[object]]) -> None:
        self.lines += ["", *markdown_table(headers, rows), ""]

    def note(self, text: str) -> None:
        self.lines.append(text)

    def markdown(self) -> str:
        """The section's text, between its begin and end markers."""
        body = "\n".join(self.lines).strip("\n")
        return (
            f"<!-- begin {self.name} -->\n## {self.name}: {self.title}\n\n"
            + "\n".join(provenance())
            + f"\n\n{body}\n<!-- end {self.name} -->\n"
        )

    def write(self) -> Path:
        """Replace this script's section of the file (append it if new); the file path."""
        text = self.path.read_text() if self.path.exists() else _TITLE
        block = re.compile(
            rf"<!-- begin {re.escape(self.name)} -->\n.*?<!-- end {re.escape(self.name)} -->\n",
            re.S,
        )
        new = self.markdown()
        if block.search(text):
            text = block.sub(lambda _: new, text, count=1)
        else:
            text = text.rstrip("\n") + "\n\n" + new
        self.path.write_text(text)
        print(f"wrote the {self.name} section of {self.path}")
        return self.path
