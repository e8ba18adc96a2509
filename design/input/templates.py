"""Commented templates of a case file and a study file (``centripush new``).

:func:`case_template` writes every key of :data:`centripush.design.input.case.SCHEMA`, table by
table, with its unit, meaning and default (``docs/case-file.md`` is made from the same
schema).  The values come from a bundled case (default ``worked-example``, which has
every table a design needs); keys the source leaves out are written commented out at
their default, so the file loads and runs as written and each optional key is one
uncommenting away.  :func:`study_template` does the same for a study file from the keys
of :data:`centripush.design.input.study_file.STUDY_KEYS`, with its ``base`` rewritten
relative to where the new file goes.
"""

from __future__ import annotations

import json
import os
import tomllib
from dataclasses import MISSING
from pathlib import Path
from typing import Any

from centripush.design.input.case import REQUIRED_TABLES, SCHEMA, Spec, bundled_case, table_defaults
from centripush.design.input.study_file import STUDY_KEYS, VARY_KEYS, bundled_study
from centripush.design.input.toml_text import toml_key, toml_value

__all__ = [
    "DEFAULT_CASE",
    "bundled_names",
    "case_template",
    "study_template",
    "toml_value",
]

#: the bundled case a case template starts from when no ``--from`` is given
DEFAULT_CASE = "worked-example"


def bundled_names(kind: str) -> list[str]:
    """The names of the bundled case (``kind="case"``) or study files."""
    folder = (bundled_case if kind == "case" else bundled_study)("x").parent
    return sorted(p.stem for p in folder.glob("*.toml"))


def _leading_comments(text: str) -> list[str]:
    lines = []
    for line in text.splitlines():
        if not line.startswith("#"):
            break
        lines.append(line)
    return lines


def _default_text(spec: Spec, default: object) -> str:
    if default is MISSING:
        return "required" if spec.required else "none"
    if default is None:
        return spec.unset
    return toml_value(default)


def _line(assign: str, comment: str, width: int = 34) -> str:
    return f"{assign:<{width}} # {comment}"


def _table_lines(table: str, values: dict[str, Any] | None) -> list[str]:
    """The lines of one case table: given keys set, the others commented at their default."""
    schema, defaults = SCHEMA[table], table_defaults(table)
    present = values is not None
    head = f"[{table}]" + ("" if table in REQUIRED_TABLES else "   # optional table")
    lines = [head if present else f"# {head}"]
    for key, spec in schema.items():
        default = defaults.get(key, MISSING)
        unit = "" if spec.unit == "–" else f"[{spec.unit}] "
        note = f"{unit}{spec.doc}"
        if spec.choices:
            note += " (" + " | ".join(spec.choices) + ")"
        if present and key in values:  # type: ignore[operator]
            assert values is not None
            note += "; required" if spec.required else f"; default: {_default_text(spec, default)}"
            lines.append(_line(f"{key} = {toml_value(values[key])}", note))
        elif spec.required:
            lines.append(_line(f"# {key} = ", f"{note}; required in this table"))
        elif default is MISSING or default is None:
            lines.append(_line(f"# {key} = ", f"{note}; unset: {_default_text(spec, default)}"))
        else:
            lines.append(_line(f"# {key} = {toml_value(default)}", f"{note}; the default"))
    return lines


def _sub(data: dict[str, Any], dotted: str) -> dict[str, Any] | None:
    node: Any = data
    for part in dotted.split("."):
        if not isinstance(node, dict) or part not in node:
            return None
        node = node[part]
    return node if isinstance(node, dict) else None


def case_template(source: str | None = None, name: str = "my-case") -> str:
    """A commented case file: every key of the schema with its unit, meaning and default,
    the values of the bundled case ``source`` (default :data:`DEFAULT_CASE`)."""
    path = bundled_case(source or DEFAULT_CASE).resolve()
    text = path.read_text(encoding="utf-8")
    data = tomllib.loads(text)
    out = [
        f"# centripush case file, from the bundled case {path.stem!r}; every key with its",
        "# unit, meaning and default (docs/case-file.md). A commented key is at its default",
        "# (or unset); uncomment it to set it. Units are SI: kg, m, s, N, rad/s.",
        "#",
        *_leading_comments(text),
        "",
        _line(f"name = {toml_value(name)}", "the case's name in reports"),
    ]
    for table in SCHEMA:
        out += ["", *_table_lines(table, _sub(data, table))]
    out += ["", *_uncertainty_lines(_sub(data, "uncertainty"))]
    return "\n".join(out) + "\n"


def _inline_table(spec: dict[str, Any]) -> str:
    return "{ " + ", ".join(f"{toml_key(k)} = {toml_value(v)}" for k, v in spec.items()) + " }"


def _uncertainty_lines(values: dict[str, Any] | None) -> list[str]:
    """The ``[uncertainty]`` table (docs/robust-design.md): dotted case keys, each an
    interval or a distribution; commented out when the source case has none."""
    lines = [
        "# robust design (docs/robust-design.md): dotted case keys, each an interval",
        '# { from, to } or a distribution { distribution = "normal", mean, std }',
        "[uncertainty]" if values else "# [uncertainty]",
    ]
    if values:
        lines += [f"{json.dumps(k)} = {_inline_table(v)}" for k, v in values.items()]
    else:
        lines.append('# "platform.friction" = { from = 0.36, to = 0.44 }')
    return lines


#: the study a study template holds when no ``--from`` is given: three periodic points
_DEFAULT_STUDY_DATA: dict[str, Any] = {
    "base": "paper-platform",
    "compute": "periodic",
    "outputs": ["mean_force", "ripple", "min_force", "time_constant"],
    "vary": {"actuator.speed": {"from": 900.0, "to": 1000.0, "count": 3}},
    "sampling": {"method": "grid"},
}


def study_template(target: str | Path, source: str | None = None) -> str:
    """A commented study file to be written at ``target``: every top-level key with its
    type, default and meaning, the values of the bundled study ``source`` (default: three
    periodic points over the speed of the paper platform), ``base`` relative to
    ``target``'s folder."""
    if source is None:
        data = dict(_DEFAULT_STUDY_DATA)
        base_path: Path | None = bundled_case(str(data["base"])).resolve()
        origin, header = "a three-point speed sweep of the paper platform", []
    else:
        path = bundled_study(source).resolve()
        text = path.read_text(encoding="utf-8")
        data = tomllib.loads(text)
        base = data.get("base")
        base_path = (path.parent / base).resolve() if isinstance(base, str) else None
        origin, header = f"the bundled study {path.stem!r}", _leading_comments(text)
    if base_path is not None:
        data["base"] = os.path.relpath(base_path, Path(target).resolve().parent)
    data["name"] = Path(target).stem
    out = [
        f"# centripush study file, from {origin}; every key with its type, default and",
        "# meaning (docs/study-file.md). A commented key is at its default.",
        "#",
        *header,
        "",
    ]
    notes = {k: f"{kind}: {meaning} (default: {d})" for k, kind, d, meaning in STUDY_KEYS}
    tables: list[str] = []
    for key in notes:
        top = key.split(".")[0]
        if "." in key or notes[key].startswith("table") or isinstance(data.get(key), dict):
            if top not in tables:
                tables.append(top)
        elif key in data:
            out.append(_line(f"{key} = {toml_value(data[key])}", notes[key]))
        else:
            out.append(_line(f"# {key} = ", notes[key]))
    for top in tables:
        value = data.get(top)
        head = f"[{top}]" if isinstance(value, dict) else f"# [{top}]"
        out += ["", _line(head, notes[top]) if top in notes else head]
        if top == "vary":
            out += [f"#   {k} ({kind}): {m}" for k, kind, m in VARY_KEYS]
        subkeys = [k for k in notes if k.startswith(top + ".")]
        if subkeys:  # a table of fixed keys (sampling)
            for full in subkeys:
                key = full.split(".", 1)[1]
                if isinstance(value, dict) and key in value:
                    out.append(_line(f"{key} = {toml_value(value[key])}", notes[full]))
                else:
                    out.append(_line(f"# {key} = ", notes[full]))
        elif isinstance(value, dict):
            if top == "base":
                raise ValueError("study_template: an inline base case is not supported")
            out += [f"{toml_key(k)} = {toml_value(v)}" for k, v in value.items()]
    return "\n".join(out) + "\n"
