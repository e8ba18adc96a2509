"""Package exports imported on first use: a quick start for the command (issue 22).

A package ``__init__`` lists its exports as ``name -> (module, attribute)`` and sets
``__getattr__ = lazy_getattr(__name__, EXPORTS)``; the same imports under
``if TYPE_CHECKING:`` tell mypy the types (tests/test_namespace.py keeps them equal).
"""

from __future__ import annotations

import importlib
import sys
from collections.abc import Callable, Mapping
from typing import Any

__all__ = ["lazy_getattr"]


def lazy_getattr(package: str, exports: Mapping[str, tuple[str, str]]) -> Callable[[str], Any]:
    """The module ``__getattr__`` of ``package``: an export is imported when first asked
    for and then kept in the package's namespace."""
    namespace = sys.modules[package].__dict__

    def __getattr__(name: str) -> Any:
        if name not in exports:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        module, attribute = exports[name]
        value = getattr(importlib.import_module(module), attribute)
        namespace[name] = value
        return value

    return __getattr__
