"""The outputs of an identification (docs/model.md §11): the terminal summary, the fitted
case file, the report and the folder ``centripush identify --out`` writes.

:func:`write_identification` (``centripush.write_identification``) writes
``fitted.toml`` (the case file with the identified values), ``fit.svg`` (trace, fit and
residuals) and ``report.md`` into a folder, all or none.
"""

from __future__ import annotations

import io
import tomllib
from pathlib import Path
from typing import Any

from centripush.design.input.case import uncertain_keys
from centripush.design.input.toml_text import toml_key, toml_tables, toml_value
from centripush.design.output import atomic_dir
from centripush.models.display import UNITS
from centripush.problems.identification import (
    FIT_KEYS,
    INTERVAL_Z,
    IdentificationResult,
    IdentificationStatus,
    display_kind,
)

__all__ = [
    "INTERVAL_Z",
    "MISMATCH_NOTE",
    "fitted_case_toml",
    "fitted_intervals",
    "report_markdown",
    "text_summary",
    "write_identification",
]

#: said beside the numbers of a model_mismatch (terminal summary, fitted.toml)
MISMATCH_NOTE = (
    "model_mismatch: the values below are the best fit of a model that does not reproduce "
    "the trace; do not build on them"
)


def _fmt(value: float | None, scale: float = 1.0, spec: str = ".6g") -> str:
    return "n/a" if value is None else format(value * scale, spec)


def _method(result: IdentificationResult, key: str) -> str:
    """How the interval of ``key`` was found, for a summary ("profile likelihood" or "")."""
    return "profile likelihood" if result.interval_method.get(key) == "profile" else "Fisher"


def text_summary(result: IdentificationResult) -> str:
    """The terminal summary: estimates with standard errors and 95 % intervals, and the
    contact time, offset and noise of every trace."""
    lines = [f"identify {result.source}: {result.status.value}", f"  {result.message}"]
    if result.status == IdentificationStatus.MODEL_MISMATCH:
        lines.append(f"  {MISMATCH_NOTE}")
    intervals = fitted_intervals(result)
    for key, value in result.estimates.items():
        se = result.std_errors[key]
        unit = FIT_KEYS[key].unit
        if value is None or se is None:
            lines.append(
                f"  {key:26s} not identifiable (case value {result.start_values[key]:.6g})"
            )
            continue
        kind = display_kind(key)
        shown, factor = UNITS[kind]
        unit = shown or unit.replace("–", "")
        lo, hi = intervals[key]
        lines.append(
            f"  {key:26s} {value * factor:12.6g} ± {se * factor:.3g} {unit}  "
            f"(95 % {_method(result, key)}: {lo * factor:.6g} … {hi * factor:.6g}; start "
            f"{result.start_values[key] * factor:.6g})"
        )
    views = result.trace_results
    for i, view in enumerate(views):
        indent = "  "
        if len(views) > 1:
            lines.append(
                f"  trace {i + 1}: {view.source} at {view.case.actuator.speed:.6g} rad/s: "
                f"{view.status.value}"
            )
            indent = "    "
        width = 26 if len(views) == 1 else 24
        lines.append(
            f"{indent}{'first contact':{width}s} {_fmt(view.contact_time, 1e3, '12.4f')} ± "
            f"{_fmt(view.contact_time_std, 1e3, '.3g')} ms"
        )
        lines.append(
            f"{indent}{'sensor offset':{width}s} {_fmt(view.sensor_offset, 1e3, '12.4f')} ± "
            f"{_fmt(view.sensor_offset_std, 1e3, '.3g')} mN"
        )
        lines.append(f"{indent}{'noise std':{width}s} {_fmt(view.noise_std, 1e3, '12.4f')} mN")
        lines.append(
            f"{indent}{'residual rms':{width}s} {_fmt(view.residual_rms, 1e3, '12.4f')} mN"
        )
        lines.append(f"{indent}{'samples':{width}s} {view.samples:12d}")
    return "\n".join(lines)


def fitted_intervals(result: IdentificationResult) -> dict[str, tuple[float, float]]:
    """The 95 % interval of every identified fitted key: ``result.intervals`` (Fisher or
    profile likelihood), else estimate ± 1.96 std errors."""
    out = {}
    for key, value in result.estimates.items():
        se = result.std_errors[key]
        if value is not None and se is not None:
            given = result.intervals.get(key)
            if given is not None:
                out[key] = (float(given[0]), float(given[1]))
            else:
                out[key] = (
                    float(value) - INTERVAL_Z * float(se),
                    float(value) + INTERVAL_Z * float(se),
                )
    return out


def _uncertainty_lines(
    result: IdentificationResult, table: dict[str, Any], *, real: bool
) -> list[str]:
    """The ``[uncertainty]`` block of fitted.toml: ``table`` (the case's own entries) with
    the 95 % intervals of the fitted keys that may be uncertain (docs/model.md §10);
    commented out unless ``real``."""
    allowed = set(uncertain_keys())
    fitted = {k: v for k, v in fitted_intervals(result).items() if k in allowed}
    skipped = [k for k in result.estimates if k not in fitted]
    if not result.estimates and not table:
        return []
    lines = [
        "",
        "# The fitted keys over their 95 % intervals (identify's, Fisher or profile), for a",
        "# robust `centripush optimise` (docs/model.md §10; needs [requirements]).",
    ]
    for key in skipped:
        why = (
            "not identifiable"
            if result.estimates[key] is None
            else "a design variable of optimise; this is the spring on the bench"
            if key.startswith("manipulator.")
            else "not an uncertain case key"
        )
        lines.append(f"# {key}: not in [uncertainty] ({why})")
    if not real and fitted:
        lines.append("# Uncomment the lines (or run identify with --uncertainty) to design for it.")

    def entry(key: str, value: dict[str, Any]) -> str:
        return f"{toml_key(key)} = {toml_value(value)}"

    own = [entry(k, v) for k, v in table.items() if real is False or k not in fitted]
    new = [
        ("" if real else "# ") + entry(k, {"from": float(f"{lo:.6g}"), "to": float(f"{hi:.6g}")})
        for k, (lo, hi) in fitted.items()
    ]
    if not own and not new:
        return lines
    header = "[uncertainty]" if real or own else "# [uncertainty]"
    return [*lines, header, *own, *new]


def fitted_case_toml(
    result: IdentificationResult, case_path: str | Path, *, uncertainty: bool = False
) -> str:
    """The case file at ``case_path`` with the identified values in (TOML text).

    Keys that are not identifiable keep their case values; the header comment gives
    every estimate with its standard error and the trace it came from.  Every other
    table of the case (``[requirements]``, ``[bounds]``, ``[base]``, ...) is kept.  The
    file ends with an ``[uncertainty]`` table that puts each identified ``[platform]``,
    ``[actuator]`` or ``[object]`` key over its 95 % interval (estimate ± 1.96 standard
    errors), merged with the case's own ``[uncertainty]`` entries; it is written as
    comments unless ``uncertainty`` is true (then a case with ``[requirements]`` is a
    robust design problem as it stands).  Manipulator keys get no entry: k and b are
    design variables of ``optimise``.
    """
    data = tomllib.loads(Path(case_path).read_text(encoding="utf-8"))
    data["name"] = f"{data.get('name', Path(case_path).stem)}-fitted"
    table = data.pop("uncertainty", {})
    head = [
        f"# Identified from {result.source} by centripush identify ({result.status.value}).",
        f"# {result.message}",
    ]
    if result.status == IdentificationStatus.MODEL_MISMATCH:
        head.append(f"# {MISMATCH_NOTE}")
    for key, value in result.estimates.items():
        se = result.std_errors[key]
        if value is None or se is None:
            head.append(f"# {key}: not identifiable, kept at the case value")
            continue
        table_name, _, name = key.partition(".")
        data.setdefault(table_name, {})[name] = float(value)
        head.append(f"# {key} = {value:.6g} ± {se:.2g} {FIT_KEYS[key].unit} (1 standard error)")
    for view in result.trace_results:
        where = (
            "" if not result.traces else f"{view.source} at {view.case.actuator.speed:.6g} rad/s: "
        )
        head.append(
            f"# {where}first contact {_fmt(view.contact_time)} s, sensor offset "
            f"{_fmt(view.sensor_offset)} N, noise std {_fmt(view.noise_std)} N"
        )
    body: list[str] = []
    toml_tables(data, "", body)
    body += _uncertainty_lines(result, table, real=uncertainty)
    return "\n".join(head) + "\n" + "\n".join(body).lstrip("\n") + "\n"


def report_markdown(result: IdentificationResult, case_path: str | Path) -> str:
    """A short report: inputs, estimates with intervals, every trace, correlation, the figure."""
    views = result.trace_results
    names = ", ".join(Path(v.source).name for v in views)
    lines = [
        f"# Identification: {Path(case_path).name} from {names}",
        "",
        f"Status **{result.status.value}**: {result.message}.",
        "",
        f"Maximum likelihood under white Gaussian noise over {result.samples} samples"
        + (f" of {len(views)} traces (one joint fit: the keys shared, each trace with its "
           "own contact time, offset and noise level)" if len(views) > 1 else "")
        + "; the forward model is the hybrid simulation of the case from first contact "
        "(platform at rest, static object); standard errors from the Fisher information at "
        "the optimum; 95 % intervals from it (estimate ± 1.96 std errors) or, where that "
        "approximation is poor, from the profile likelihood (column *method*).",
        "",
        "| parameter | start | estimate | std error | 95 % interval | method | unit |",
        "|---|---|---|---|---|---|---|",
    ]  # fmt: skip
    intervals = fitted_intervals(result)
    for key, value in result.estimates.items():
        se = result.std_errors[key]
        start = f"{result.start_values[key]:.6g}"
        unit = FIT_KEYS[key].unit
        if value is None or se is None:
            lines.append(f"| `{key}` | {start} | not identifiable | – | – | – | {unit} |")
        else:
            lo, hi = intervals[key]
            method = result.interval_method.get(key) or "fisher"
            lines.append(
                f"| `{key}` | {start} | {value:.6g} | {se:.3g} | {lo:.6g} … {hi:.6g} | "
                f"{method} | {unit} |"
            )
    lines += [
        "",
        "| trace | speed [rad/s] | samples | first contact t_c [ms] | sensor offset c [mN] "
        "| noise std σ [mN] | residual rms [mN] | status |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for view in views:
        lines.append(
            f"| {Path(view.source).name} | {view.case.actuator.speed:.6g} | {view.samples} | "
            f"{_fmt(view.contact_time, 1e3)} ± {_fmt(view.contact_time_std, 1e3, '.3g')} | "
            f"{_fmt(view.sensor_offset, 1e3)} ± {_fmt(view.sensor_offset_std, 1e3, '.3g')} | "
            f"{_fmt(view.noise_std, 1e3)} | {_fmt(view.residual_rms, 1e3, '.4g')} | "
            f"{view.status.value} |"
        )
    lines += [
        "",
        "Correlation matrix:",
        "",
        "| | " + " | ".join(result.parameters) + " |",
        "|---" * (len(result.parameters) + 1) + "|",
    ]
    for name, row in zip(result.parameters, result.correlation, strict=True):
        cells = " | ".join("–" if c is None else f"{c:+.3f}" for c in row)
        lines.append(f"| {name} | {cells} |")
    lines += ["", "![every trace, its fit and residuals](fit.svg)", ""]
    return "\n".join(lines)


def write_identification(
    result: IdentificationResult,
    case_path: str | Path,
    out_dir: str | Path,
    *,
    uncertainty: bool = False,
) -> Path:
    """Write fitted.toml, fit.svg and report.md into ``out_dir``, all or none
    (:func:`~centripush.design.output.atomic_dir`, with fitted.toml moved in last: a folder
    holding a fitted.toml holds the figure and report of the same fit).

    ``uncertainty``: fitted.toml's ``[uncertainty]`` table is real, not commented out
    (:func:`fitted_case_toml`).  Returns ``out_dir`` as a Path.
    """
    out = Path(out_dir)
    toml = fitted_case_toml(result, case_path, uncertainty=uncertainty)
    buf = io.StringIO()
    result.plot().savefig(buf, format="svg")
    report = report_markdown(result, case_path)
    with atomic_dir(out, marker="fitted.toml") as tmp:
        (tmp / "fitted.toml").write_text(toml, encoding="utf-8")
        (tmp / "fit.svg").write_text(buf.getvalue(), encoding="utf-8")
        (tmp / "report.md").write_text(report, encoding="utf-8")
    return out
