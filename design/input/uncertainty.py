"""The ``[uncertainty]`` table of a case file (docs/model.md §10): parsing and its reference.

Each key of the table is a dotted case key, its value an inline table: an interval
``{ from = LOW, to = HIGH }`` or a distribution ``{ distribution = "normal", mean = M,
std = S }`` (``distribution = "uniform"`` with ``from``/``to`` is the interval).  The keys
that may be uncertain are the numbers of ``[platform]``, ``[actuator]`` (but not the
speed, a design variable, nor the phase) and ``[object]``.  Every scenario corner of
the box must be a valid case (e.g. ``platform.friction_static`` stays >= the friction).
Mistakes are :class:`~centripush.design.input.case.CaseError` naming the file and the key.
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence
from dataclasses import replace
from pathlib import Path
from typing import Any

from centripush.design.input.files import CaseError, number
from centripush.models.parameters import (
    Case,
    ParameterError,
    Uncertainty,
    UncertainValue,
    replace_dotted,
)

__all__ = ["EXCLUDED_KEYS", "UNCERTAIN_TABLES", "attach_uncertainty", "uncertainty_doc"]

#: the tables whose numbers may be uncertain
UNCERTAIN_TABLES = ("platform", "actuator", "object")
#: numbers of those tables that may not be uncertain (design variables, conventions)
EXCLUDED_KEYS = ("actuator.speed", "actuator.phase", "actuator.motors")


def _number(path: str | Path, key: str, entry: dict[str, Any], name: str) -> float:
    if name not in entry:
        raise CaseError(path, key, f"missing {name}")
    return number(CaseError, path, key, entry[name], name)


def _value(path: str | Path, key: str, entry: Any) -> UncertainValue:
    dotted = key.removeprefix("uncertainty.")
    if not isinstance(entry, dict):
        raise CaseError(
            path, key, 'must be an inline table: { from = .., to = .. } or '
            '{ distribution = "normal", mean = .., std = .. }'
        )  # fmt: skip
    kind = entry.get("distribution", "uniform")
    if kind == "uniform":
        allowed = {"distribution", "from", "to"}
    elif kind == "normal":
        allowed = {"distribution", "mean", "std"}
    else:
        raise CaseError(path, key, f'distribution must be "uniform" or "normal", got {kind!r}')
    extra = sorted(set(entry) - allowed)
    if extra:
        raise CaseError(path, key, f"unknown field(s) {', '.join(extra)} for a {kind} value")
    if kind == "uniform":
        low, high = _number(path, key, entry, "from"), _number(path, key, entry, "to")
        return UncertainValue(dotted, "interval", low=low, high=high)
    mean, std = _number(path, key, entry, "mean"), _number(path, key, entry, "std")
    return UncertainValue(dotted, "normal", mean=mean, std=std)


def attach_uncertainty(case: Case, table: Any, path: str | Path, known: Sequence[str]) -> Case:
    """``case`` with its ``[uncertainty]`` (the parsed TOML table, or None: unchanged);
    ``known``: the keys that may be uncertain (:func:`centripush.design.input.case.uncertain_keys`).

    Raises :class:`~centripush.design.input.case.CaseError` for an unknown key, a bad entry, or
    a scenario corner that is not a valid case.
    """
    if table is None:
        return case
    if not isinstance(table, dict):
        raise CaseError(path, "uncertainty", "must be a table, e.g. [uncertainty]")
    values = []
    for key, entry in table.items():
        if key not in known:
            raise CaseError(
                path, f"uncertainty.{key}", f"not an uncertain case key (known: {', '.join(known)})"
            )
        try:
            values.append(_value(path, f"uncertainty.{key}", entry))
        except ParameterError as exc:
            raise CaseError(path, exc.key, exc.reason) from None
    try:
        unc = Uncertainty(tuple(values))
    except ParameterError as exc:
        raise CaseError(path, exc.key, exc.reason) from None
    for corner in itertools.product(*(v.box for v in unc.values)):
        point = dict(zip(unc.keys, corner, strict=True))
        try:
            replace_dotted(case, dict(point))
        except ParameterError as exc:
            raise CaseError(
                path, "uncertainty", f"the scenario {point} is not a valid case: {exc}"
            ) from None
    return replace(case, uncertainty=unc)


def uncertainty_doc(known: Sequence[str]) -> list[str]:
    """The ``[uncertainty]`` section of ``docs/case-file.md`` (Markdown paragraphs), for
    the keys that may be uncertain (:func:`centripush.design.input.case.uncertain_keys`)."""
    keys = ", ".join(f"`{k}`" for k in known)
    return [
        "## `[uncertainty]` (optional)",
        "Robust design (docs/model.md §10). Each key is a dotted case key, quoted, and its "
        "value an inline table: an interval `{ from = 0.36, to = 0.44 }` (uniform for the "
        'yield), or `{ distribution = "normal", mean = 0.1, std = 0.002 }` (the scenarios '
        "use mean ± 2 std). The keys that may be uncertain: " + keys + ". With this table, "
        "`optimise` designs for every scenario (`requirements.robust`, `robust_points`, "
        "`yield_draws`); every corner of the box must be a valid case.",
        '```toml\n[uncertainty]\n"platform.friction" = { from = 0.36, to = 0.44 }\n'
        '"platform.mass" = { distribution = "normal", mean = 0.1, std = 0.002 }\n```',
    ]
