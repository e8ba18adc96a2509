"""The commands a document shows run as written (issue 24: the identification example
leads to a design).  Each ``centripush ...`` line of the ``sh`` blocks of the document
runs in a scratch folder with the bundled files; every one must succeed."""

from __future__ import annotations

import re
import shlex
from pathlib import Path

import pytest

from centripush.design.cli import main

ROOT = Path(__file__).resolve().parents[1]


def doc_commands(doc: Path) -> list[list[str]]:
    """The ``centripush`` command lines of the ``sh`` blocks of ``doc`` (continuation
    lines joined, comments dropped), as argument lists without the program name."""
    commands = []
    for block in re.findall(r"```sh\n(.*?)```", doc.read_text(encoding="utf-8"), re.S):
        for line in block.replace("\\\n", " ").splitlines():
            words = shlex.split(line, comments=True)
            if words and words[0] == "centripush":
                commands.append(words[1:])
    return commands


def test_the_scanner_joins_continued_lines(tmp_path: Path) -> None:
    doc = tmp_path / "d.md"
    doc.write_text("```sh\ncentripush a \\\n    b --out /tmp/x   # c\nls\n```\n")
    assert doc_commands(doc) == [["a", "b", "--out", "/tmp/x"]]


@pytest.mark.slow
def test_identification_doc_commands_run_to_a_design(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    commands = doc_commands(ROOT / "docs/identification.md")
    assert ["optimise", "/tmp/identified/fitted.toml"] in commands  # the first example designs
    monkeypatch.chdir(tmp_path)
    for argv in commands:
        # the document's /tmp paths go to this test's folder; bundled paths to the repository
        args = [
            str(tmp_path / a[len("/tmp/") :])
            if a.startswith("/tmp/")
            else str(ROOT / a)
            if a.startswith("design/")
            else a
            for a in argv
        ]
        assert main(args) == 0, argv
    assert (tmp_path / "report" / "report.html").exists()
