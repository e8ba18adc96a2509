"""The results table of a study: ``DIR/results.csv`` (``docs/study-file.md``).

One row per point in plan order: the varied keys first (dotted names), then the keys
of the computed subcommand's JSON (nested keys joined with dots, e.g.
``steady.mean_force``) in the order of the JSON reference (``design.input.json_keys``, so a
fresh and a resumed run write the same columns in the same order; the JSON's own
``status`` and ``message`` are not repeated), then the point's ``status``, ``message``
and ``wall_time``.  Values are SI (the units of docs/json.md).  Floats are
written as their shortest exact round trip.  Also the column helpers the study report
uses (:func:`column`, :func:`pareto_front`).
"""

from __future__ import annotations

import csv
import io
import json
import math
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from centripush.design.input.json_keys import COMMAND_KEYS
from centripush.design.input.study_file import Study

__all__ = [
    "RESULTS_FILE",
    "canonical_order",
    "column",
    "flatten",
    "output_columns",
    "pareto_front",
    "read_results",
    "results_csv",
    "table",
]

RESULTS_FILE = "results.csv"


def flatten(data: dict[str, Any] | None, prefix: str = "") -> dict[str, Any]:
    """Nested dicts to dotted keys (``steady.mean_force``); lists stay as values."""
    out: dict[str, Any] = {}
    for key, value in (data or {}).items():
        name = f"{prefix}{key}"
        if isinstance(value, dict):
            out.update(flatten(value, name + "."))
        else:
            out[name] = value
    return out


#: the keys of the optimise JSON's ``design`` table, in output order (docs/json.md)
_DESIGN_KEYS = (
    "stiffness",
    "damping",
    "speed",
    "base_material",
    "base_length",
    "base_width",
    "base_thickness",
)


#: the command JSON's ``status`` and ``message``: the point's columns of the same name
#: carry them (the point status maps the command's words, docs/study-file.md)
_POINT_COLUMNS = frozenset({"status", "message"})


def canonical_order(compute: str) -> list[str]:
    """The output columns of ``compute`` in the order of its JSON reference, nested
    tables of ``optimise`` (``design``, ``predicted``, ``verified``) expanded."""
    nested = {
        "design": list(_DESIGN_KEYS),
        "predicted": [k for k, _, _ in COMMAND_KEYS["periodic"]],
        "verified": [k for k, _, _ in COMMAND_KEYS["simulate"]],
    }
    out: list[str] = []
    for key, _, _ in COMMAND_KEYS.get(compute, ()):
        out.append(key)
        if compute == "optimise" and key in nested:
            out += [f"{key}.{sub}" for sub in nested[key]]
    return out


def output_columns(records: Iterable[dict[str, Any]], compute: str | None = None) -> list[str]:
    """The output columns: every flattened key over the records.

    With ``compute`` in the order of :func:`canonical_order` (keys it does not list after
    the listed keys of their table, by name), so the order does not depend on the order
    of the keys in the records (a resumed run reads them back sorted); without it in
    first-seen order.  A key that is None in some record and a table in another
    (``steady`` of a run without a steady state) is represented by its dotted sub-keys
    only.
    """
    seen: dict[str, None] = {}
    for r in records:
        for k in flatten(r.get("outputs")):
            seen.setdefault(k, None)
    keys = [k for k in seen if k not in _POINT_COLUMNS]  # the point's own columns say it
    if compute is not None:
        order = {k: i for i, k in enumerate(canonical_order(compute))}
        last = len(order)

        def rank(name: str) -> tuple[int, int, str]:
            if name in order:
                return (order[name], 0, name)
            head = name.split(".", 1)[0]
            return (order.get(head, last), 1, name)

        keys.sort(key=rank)
    return [k for k in keys if not any(o.startswith(k + ".") for o in keys)]


def _cell(value: Any) -> str:
    if value is None:
        return ""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return repr(value)  # shortest exact round trip
    if isinstance(value, int | str):
        return str(value)
    return json.dumps(value, sort_keys=True)  # lists of constraints, checks


def table(study: Study, records: Sequence[dict[str, Any]]) -> tuple[list[str], list[list[str]]]:
    """Header and rows of the results table (docs/model.md §9), rows in plan order."""
    outs = output_columns(records, study.compute)
    header = [*study.keys, *outs, "status", "message", "wall_time"]
    rows = []
    for r in sorted(records, key=lambda r: int(r["index"])):
        flat = flatten(r.get("outputs"))
        rows.append(
            [_cell(r["values"][k]) for k in study.keys]
            + [_cell(flat.get(k)) for k in outs]
            + [r["status"], r["message"], _cell(float(r["wall_time"]))]
        )
    return header, rows


def results_csv(study: Study, records: Sequence[dict[str, Any]]) -> str:
    """``results.csv`` text."""
    header, rows = table(study, records)
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(header)
    writer.writerows(rows)
    return buf.getvalue()


def read_results(path: str | Path) -> list[dict[str, str]]:
    """``results.csv`` as a list of dicts of cell text (column → text)."""
    with open(path, newline="", encoding="utf-8") as fh:
        return list(csv.DictReader(fh))


def column(records: Sequence[dict[str, Any]], key: str) -> np.ndarray:
    """One column as floats over records (inputs or outputs; nan where missing)."""
    out = np.full(len(records), math.nan)
    for i, r in enumerate(records):
        v = r["values"].get(key, flatten(r.get("outputs")).get(key))
        if isinstance(v, int | float) and not isinstance(v, bool):
            out[i] = float(v)
    return out


def pareto_front(objs: np.ndarray) -> np.ndarray:
    """Indices of the non-dominated rows of ``objs`` (n × 2, both to be minimised)."""
    idx = [
        i
        for i in range(len(objs))
        if not np.any(np.all(objs <= objs[i], axis=1) & np.any(objs < objs[i], axis=1))
    ]
    return np.array(sorted(idx, key=lambda i: tuple(objs[i])), dtype=int)
