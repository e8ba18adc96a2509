"""The results table of a study: ``DIR/results.csv`` (``docs/study-file.md``).

One row per point in plan order: the varied keys first (dotted names), then the keys
of the computed subcommand's JSON (nested keys joined with dots, e.g.
``steady.mean_force``; the JSON's own ``status`` and ``message`` are not repeated), then
the point's ``status``, ``message`` and ``wall_time``.  Floats are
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

from centripush.design.study.studyfile import Study

__all__ = [
    "RESULTS_FILE",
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


#: the command JSON's ``status`` and ``message``: the point's columns of the same name
#: carry them (the point status maps the command's words, docs/study-file.md)
_POINT_COLUMNS = frozenset({"status", "message"})


def output_columns(records: Iterable[dict[str, Any]]) -> list[str]:
    """The output columns: every flattened key in first-seen order over the records.

    A key that is None in some record and a table in another (``steady`` of a run
    without a steady state) is represented by its dotted sub-keys only.
    """
    seen: dict[str, None] = {}
    for r in records:
        for k in flatten(r.get("outputs")):
            seen.setdefault(k, None)
    keys = [k for k in seen if k not in _POINT_COLUMNS]  # the point's own columns say it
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
    outs = output_columns(records)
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
