"""The import graph of the package: no cycle, and every module imports on its own.

The graph is read from the source (``ast``): an edge for every ``import`` of a
``centripush`` module at module level (not inside a function, not under
``TYPE_CHECKING``); ``from P import name`` is an edge to ``P.name`` when that is a module,
else to ``P``.  A cycle makes the import order matter (a name is missing when the other
module is half-imported) and hides the layers.
"""

from __future__ import annotations

import ast
import importlib.util
import subprocess
import sys
from pathlib import Path

import pytest

import centripush


def _modules() -> dict[str, Path]:
    """Every module of the installed package, by dotted name (its subpackages are mapped
    folders, found through the import system, not beside ``centripush/__init__.py``)."""
    found: dict[str, Path] = {}
    todo = ["centripush", *(f"centripush.{s}" for s in ("design", "models", "problems"))]
    seen: set[str] = set()
    while todo:
        name = todo.pop()
        if name in seen:
            continue
        seen.add(name)
        spec = importlib.util.find_spec(name)
        assert spec is not None, name
        if spec.origin and spec.origin.endswith(".py"):
            found[name] = Path(spec.origin)
        for folder in spec.submodule_search_locations or []:
            for path in sorted(Path(folder).iterdir()):
                if path.name == "__pycache__" or path.name.startswith("."):
                    continue
                if path.suffix == ".py" and path.stem != "__init__":
                    found[f"{name}.{path.stem}"] = path
                elif path.is_dir() and (path / "__init__.py").is_file():
                    todo.append(f"{name}.{path.name}")
    return found


def _top_level_imports(tree: ast.Module) -> list[ast.Import | ast.ImportFrom]:
    out: list[ast.Import | ast.ImportFrom] = []
    for node in tree.body:
        if isinstance(node, ast.Import | ast.ImportFrom):
            out.append(node)
        elif isinstance(node, ast.If) and "TYPE_CHECKING" not in ast.unparse(node.test):
            out += _top_level_imports(ast.Module(body=node.body, type_ignores=[]))
        elif isinstance(node, ast.Try):
            out += _top_level_imports(ast.Module(body=node.body, type_ignores=[]))
    return out


def import_graph(everywhere: bool = False) -> dict[str, set[str]]:
    """Module -> the package modules it imports at module level (``everywhere``: also
    inside functions and under ``TYPE_CHECKING``)."""
    modules = _modules()
    graph: dict[str, set[str]] = {name: set() for name in modules}
    for name, path in modules.items():
        package = name if path.name == "__init__.py" else name.rpartition(".")[0]
        tree = ast.parse(path.read_text(encoding="utf-8"))
        nodes = _top_level_imports(tree)
        if everywhere:
            nodes = [n for n in ast.walk(tree) if isinstance(n, ast.Import | ast.ImportFrom)]
        for node in nodes:
            if isinstance(node, ast.Import):
                targets = [a.name for a in node.names]
            else:
                base = node.module or ""
                if node.level:
                    base = ".".join(
                        [*package.split(".")[: len(package.split(".")) - node.level + 1], base]
                    ).strip(".")
                targets = [
                    f"{base}.{a.name}" if f"{base}.{a.name}" in modules else base
                    for a in node.names
                ]
            graph[name] |= {t for t in targets if t in modules and t != name}
    return graph


def cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components with more than one module (Tarjan)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on: set[str] = set()
    out: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in sorted(graph[v]):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                out.append(sorted(component))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return out


def test_the_graph_sees_the_package() -> None:
    graph = import_graph()
    assert len(graph) > 90
    assert "centripush.models.parameters" in graph["centripush.models.limits"]
    assert "centripush.design.input.case" in graph["centripush.design.cli.common"]


def test_no_import_cycle() -> None:
    assert cycles(import_graph()) == []
    # nor one hidden by a function-local or TYPE_CHECKING import (issue 22 named three)
    assert cycles(import_graph(everywhere=True)) == []


def test_the_cycle_check_finds_a_cycle() -> None:
    assert cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]


@pytest.mark.slow
def test_every_module_imports_alone() -> None:
    """Each module in a fresh interpreter, alone: no module needs another imported first
    (``__main__`` modules run the command when imported: their import is the command's)."""
    names = sorted(n for n in import_graph() if not n.endswith(".__main__"))
    code = (
        "import importlib, subprocess, sys\n"
        "bad = [n for n in sys.argv[1:] if subprocess.run([sys.executable, '-c', "
        "f'import {n}'], capture_output=True).returncode]\n"
        "print(bad)\n"
    )
    out = subprocess.run(
        [sys.executable, "-c", code, *names], capture_output=True, text=True, check=True
    )
    assert out.stdout.strip() == "[]"
    assert centripush.__name__ == "centripush"


def test_no_lazy_export_is_shadowed_by_a_submodule() -> None:
    """A package that exports names on first use (``EXPORTS``, :mod:`centripush._lazy`)
    must not export a name its own submodule has: once that submodule is imported, the
    package's attribute is the module, not the function (``design.study.plan``)."""
    modules = _modules()
    for name in modules:
        if name.endswith(".__main__"):
            continue  # runs the command
        module = importlib.import_module(name)
        exports = getattr(module, "EXPORTS", None)
        if not isinstance(exports, dict) or not hasattr(module, "__path__"):
            continue
        clash = sorted(k for k in exports if f"{name}.{k}" in modules)
        assert not clash, f"{name}: EXPORTS names its own submodules {clash}"


def test_every_module_says_what_it_exports() -> None:
    """``__all__`` in every module of the package (issue 22): what a module offers to the
    others is written down, and a star import or a reader gets nothing else."""
    missing = []
    for name, path in sorted(_modules().items()):
        if name.endswith(".__main__"):
            continue
        tree = ast.parse(path.read_text(encoding="utf-8"))
        targets = [
            t.id
            for node in tree.body
            if isinstance(node, ast.Assign | ast.AnnAssign)
            for t in (node.targets if isinstance(node, ast.Assign) else [node.target])
            if isinstance(t, ast.Name)
        ]
        if "__all__" not in targets:
            missing.append(name)
    assert not missing, f"modules without __all__: {missing}"
