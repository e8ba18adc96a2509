"""The README's layout map names every module of the package (issue 22: a newcomer finds
each file's job there)."""

from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
FOLDERS = ("models", "problems", "design")
#: where the descriptions of the map start (a name is at most 18 characters wide)
DESCRIPTION_COLUMN = 19


def _layout_map() -> str:
    """The fenced block of README.md that maps the folders (it starts at ``centripush/``)."""
    blocks, current = [], None
    for line in (ROOT / "README.md").read_text(encoding="utf-8").splitlines():
        if line.startswith("```"):
            if current is None:
                current = []
            else:
                blocks.append("\n".join(current))
                current = None
        elif current is not None:
            current.append(line)
    found = [b for b in blocks if re.search(r"^models/ +physics", b, flags=re.M)]
    assert len(found) == 1, "README.md: the layout map (a block with 'models/  physics…')"
    return found[0]


def _modules() -> list[Path]:
    return sorted(
        p.relative_to(ROOT)
        for folder in FOLDERS
        for p in (ROOT / folder).rglob("*.py")
        if p.name not in {"__init__.py", "__main__.py"} and "__pycache__" not in p.parts
    )


def _entry(block: str, folder: str) -> str:
    """The text of the map's entry for ``folder/``: its line and the continuation lines
    below it (those that start in the description column)."""
    lines = block.splitlines()
    for i, line in enumerate(lines):
        if re.match(rf" *{re.escape(folder)}/ ", line):
            out = [line]
            for more in lines[i + 1 :]:
                if len(more) - len(more.lstrip()) < DESCRIPTION_COLUMN:
                    break
                out.append(more)
            return "\n".join(out)
    return ""


def test_every_module_is_in_the_layout_map() -> None:
    block = _layout_map()
    missing = []
    for path in _modules():
        named = re.search(rf"(?<![\w.]){re.escape(path.name)}", block)
        # a sub-package's entry (``study/  plan (...), evaluate (...)``) may name its modules
        inline = re.search(rf"\b{re.escape(path.stem)}\b", _entry(block, path.parent.name))
        if not (named or inline):
            missing.append(str(path))
    assert not missing, f"README.md layout map: modules not listed: {missing}"


def test_every_listed_folder_exists() -> None:
    block = _layout_map()
    for folder in re.findall(r"^ *([a-z_]+)/ ", block, flags=re.M):
        places = [ROOT, *(ROOT / f for f in FOLDERS)]
        places += [p for f in FOLDERS for p in (ROOT / f).rglob("*") if p.is_dir()]
        hits = [p for p in places if (p / folder).is_dir()]
        assert hits, f"README.md layout map lists {folder}/, which is not in the tree"
