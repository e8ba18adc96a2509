"""TOML text from Python values: the one writer of the case and study templates
(:mod:`centripush.design.input.templates`) and of identify's ``fitted.toml``
(:mod:`centripush.design.cli.identify`).

Numbers are written with ``repr`` (a float reads back bit for bit); a non-finite float
is refused (a case file never holds one, docs/case-file.md).  Keys that are not bare
TOML keys (letters, digits, ``_``, ``-``) are written quoted.
"""

from __future__ import annotations

import json
import math
from typing import Any

__all__ = ["toml_key", "toml_tables", "toml_value"]


def toml_key(key: str) -> str:
    """``key`` as a TOML key: bare when it may be, else a quoted basic string."""
    bare = key.replace("_", "").replace("-", "").isalnum()
    return key if bare else json.dumps(key)


def toml_value(value: Any) -> str:
    """``value`` as a TOML value: numbers, booleans, strings, arrays, inline tables.

    Raises ValueError for a non-finite float, TypeError for any other type.
    """
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if not math.isfinite(value):
            raise ValueError(f"not a finite number: {value!r}")
        return repr(value)
    if isinstance(value, str):
        return json.dumps(value, ensure_ascii=False)  # a TOML basic string
    if isinstance(value, list | tuple):
        return "[" + ", ".join(toml_value(v) for v in value) + "]"
    if isinstance(value, dict):
        return "{ " + ", ".join(f"{toml_key(k)} = {toml_value(v)}" for k, v in value.items()) + " }"
    raise TypeError(f"no TOML form for {type(value).__name__}")


def toml_tables(data: dict[str, Any], prefix: str, out: list[str]) -> None:
    """Append to ``out`` the lines of ``data`` as TOML: its scalars (and arrays) as
    ``key = value`` under the header ``[prefix]`` (none at the top level), then each
    nested table under its dotted header."""
    scalars = {k: v for k, v in data.items() if not isinstance(v, dict)}
    tables = {k: v for k, v in data.items() if isinstance(v, dict)}
    if prefix and (scalars or not tables):
        out.append(f"\n[{prefix}]")
    for key, value in scalars.items():
        out.append(f"{toml_key(key)} = {toml_value(value)}")
    for key, value in tables.items():
        toml_tables(value, f"{prefix}.{key}" if prefix else key, out)
