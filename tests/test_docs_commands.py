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
        assert main(_in_scratch(argv, tmp_path)) == 0, argv
    assert (tmp_path / "report" / "report.html").exists()


def _in_scratch(argv: list[str], scratch: Path) -> list[str]:
    """A document's command with its /tmp paths in ``scratch`` and its bundled paths
    (design/...) in the repository; other relative paths stay relative to the cwd."""
    return [
        str(scratch / a[len("/tmp/") :])
        if a.startswith("/tmp/")
        else str(ROOT / a)
        if a.startswith("design/")
        else a
        for a in argv
    ]


def doc_excerpts(doc: Path) -> list[str]:
    """The lines of the plain fenced blocks (no language) after the first ``sh`` block of
    ``doc``: the output it quotes; blank lines and lines that elide with "..." left out."""
    lines: list[str] = []
    fence: str | None = None  # the open block's language ("" for a plain block)
    seen_sh = False
    for line in doc.read_text(encoding="utf-8").splitlines():
        if line.startswith("```"):
            if fence is None:
                fence = line[3:].strip()
                seen_sh = seen_sh or fence == "sh"
            else:
                fence = None
        elif fence == "" and seen_sh and line.strip() and "..." not in line:
            lines.append(line.rstrip())
    return lines


@pytest.mark.slow
def test_tutorial_commands_run_from_a_bare_robot_to_a_build_table(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    import tomllib

    doc = ROOT / "docs/tutorial.md"
    commands = doc_commands(doc)
    verbs = [argv[0] for argv in commands]
    for verb in ("new", "limits", "plan", "identify", "optimise", "report"):
        assert verb in verbs, verb
    monkeypatch.chdir(tmp_path)
    for argv in commands:
        assert main(_in_scratch(argv, tmp_path)) == 0, argv
    report = tmp_path / "report"
    assert (report / "report.html").exists()
    text = (report / "report.md").read_text(encoding="utf-8")
    assert "| base (cantilever sheet) | Al 6061-T6 |" in text  # the build table
    assert "figures/case-model.svg" in text  # the picture of the case's model
    # the truth the bundled traces were simulated with, as the bundled case states it
    stated = (ROOT / "design/cases/bench-two-speed.toml").read_text(encoding="utf-8")
    truth = re.search(r"platform\.friction = ([\d.]+) and platform\.mass = ([\d.]+) kg", stated)
    assert truth is not None
    mu, mass = float(truth[1]), float(truth[2])
    fitted = tomllib.loads((tmp_path / "fitted" / "fitted.toml").read_text(encoding="utf-8"))
    assert abs(fitted["platform"]["friction"] - mu) <= 0.01  # issue 21: μ within 0.01
    assert abs(fitted["platform"]["mass"] - mass) <= 0.03 * mass  # and M within 3 %
    assert set(fitted["uncertainty"]) == {"platform.friction", "platform.mass"}
    # every line of output the tutorial quotes is what the commands printed or wrote
    said = capsys.readouterr()
    wrote = [report / "report.md", tmp_path / "fitted" / "fitted.toml"]
    wrote.append(ROOT / "design/cases/bench-two-speed-930.csv")  # the CSV excerpt
    corpus = "\n".join([said.out, said.err, *(p.read_text(encoding="utf-8") for p in wrote)])
    corpus = corpus.replace(f"{ROOT}/", "")  # the bundled paths as the document gives them
    missing = [line for line in doc_excerpts(doc) if line not in corpus]
    assert not missing, missing


def test_the_model_figure_labels_the_case_values() -> None:
    from dataclasses import replace

    from centripush.design.input.case import bundled_case, load_case
    from centripush.design.reporting.figures import model_figure

    case = load_case(bundled_case("bench-two-speed"))
    fig = model_figure(case)
    texts = " ".join(t.get_text() for ax in fig.axes for t in ax.texts)
    # the values of bench-two-speed.toml in the display units (g, mm, rad/s, N/m, N·s/m)
    shown_values = (
        *("M = 100 g", "μ = 0.4", "2 motors", "m_e = 0.21 g", "r = 1.77 mm"),
        *("ω = 1000 rad/s", "k = 271.3 N/m", "b = 0.005 N·s/m", "force sensor"),
    )
    for shown in shown_values:
        assert shown in texts, shown
    pushed = replace(case, object=replace(case.object, mass=2e-3, friction=0.3, fixed=False))
    moved = model_figure(pushed)  # a free 2 g object on a floor of μ_o = 0.3
    moved_texts = " ".join(t.get_text() for ax in moved.axes for t in ax.texts)
    assert "m_o = 2 g" in moved_texts and "μ_o = 0.3" in moved_texts
    assert "force sensor" not in moved_texts
