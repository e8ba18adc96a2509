"""The study report: figures chosen by the study's shape, and its sections.

One parameter gives line plots of the outputs against it, two on a grid give maps, any
other plan a scatter matrix; two objectives add a Pareto front.  The sections: the
plan, points by status (and, when the base case has requirements, the share of points
that meet them), the figures, the spread of the outputs over the ok points, the best
points (with objectives), the first failed points and the columns of ``results.csv``
with their units.

Axes, colour bars and tables name each column with its unit from the schema
(``design.input.case.SCHEMA``) and the JSON reference (``design.input.json_keys``), in the reports'
display units (:data:`design.reporting.kit.DISPLAY`: mN, µm, ms, mm/s).  Each failure kind
(:func:`failure_kind`: below onset, lift-off, detached, ... ) has its own marker; a
colour scale is logarithmic where the values span more than :data:`LOG_SPAN`; a map over
speed and stiffness shows the k_c boundary and the motion-onset speed.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import matplotlib.axes
import matplotlib.colors
import matplotlib.ticker
import numpy as np

from centripush.design.input.case import SCHEMA
from centripush.design.input.json_keys import COMMAND_KEYS
from centripush.design.input.study_file import Parameter, Study
from centripush.design.output import atomic_dir
from centripush.design.reporting.kit import (
    Figure,
    Section,
    Table,
    display_unit,
    label,
    quantity,
    render_report,
    scaled,
    subplots,
)
from centripush.design.study.evaluate import STATUSES
from centripush.design.study.table import column, output_columns, pareto_front, table
from centripush.models.parameters import Case
from centripush.problems.requirements import performance_rows
from centripush.problems.workflow.report_inputs import platform_onset

__all__ = [
    "FAILURE_KINDS",
    "HEADLINE",
    "LOG_SPAN",
    "column_label",
    "column_unit",
    "failure_kind",
    "figure_outputs",
    "meets_requirements",
    "shape",
    "study_figures",
    "study_sections",
    "write_report",
]

#: a colour scale (or a y axis) is logarithmic when its positive values span more than
#: this ratio (max / min) and none is <= 0
LOG_SPAN = 100.0

#: each failure kind: (legend text, marker, colour); the periodic statuses refine
#: ``infeasible`` (the message of such a point starts with the periodic status word)
FAILURE_KINDS: dict[str, tuple[str, str, str]] = {
    "below_onset": ("below motion onset (no push)", "v", "0.45"),
    "liftoff": ("lift-off", "^", "C1"),
    "detached": ("tip detached", "x", "C3"),
    "failed": ("no periodic orbit found", "s", "C4"),
    "infeasible": ("infeasible", "x", "C3"),
    "solver_failure": ("solver failure", "D", "C5"),
    "verification_mismatch": ("not verified by simulation", "P", "C6"),
    "bad_input": ("invalid case", "*", "k"),
}

#: SI units of the optimise JSON's ``design`` keys (docs/json.md)
_DESIGN_UNITS = {"stiffness": "N/m", "damping": "N·s/m", "speed": "rad/s"}


def failure_kind(record: dict[str, Any]) -> str | None:
    """The failure kind of a point (a key of :data:`FAILURE_KINDS`), None when ok."""
    status = record["status"]
    if status == "ok":
        return None
    word = str(record.get("message", "")).split(":", 1)[0].strip()
    if status == "infeasible" and word in FAILURE_KINDS:
        return word
    return status if status in FAILURE_KINDS else "solver_failure"


def column_unit(study: Study, name: str) -> str:
    """The SI unit of a column of ``results.csv`` ("–" for pure numbers and words)."""
    table, _, key = name.rpartition(".")
    if table in SCHEMA and key in SCHEMA[table]:
        return SCHEMA[table][key].unit.split(" ")[0]
    if name == "wall_time":
        return "s"
    keys = {k: u for k, u, _ in COMMAND_KEYS[study.compute]}
    if name in keys:
        return keys[name]
    if study.compute == "optimise":
        head, _, rest = name.partition(".")
        if head == "design":
            return (
                "m"
                if rest.startswith("base_") and rest != "base_material"
                else (_DESIGN_UNITS.get(rest, "–"))
            )
        sub = {"predicted": "periodic", "verified": "simulate"}.get(head)
        if sub is not None:
            return {k: u for k, u, _ in COMMAND_KEYS[sub]}.get(rest, "–")
    return "–"


def column_label(study: Study, name: str) -> str:
    """An axis label for a column: the symbol and key of a case key, the output's name,
    with the display unit: ``"ω, actuator.speed [rad/s]"``, ``"mean force [mN]"``."""
    unit = column_unit(study, name)
    table, _, key = name.rpartition(".")
    if table in SCHEMA and key in SCHEMA[table]:
        symbol = SCHEMA[table][key].doc.split(",", 1)[0]
        text = f"{symbol}, {name}" if len(symbol) <= 4 and symbol != key else name
    else:
        text = name.replace("_", " ")
    return label(text, unit)


def _shown(study: Study, name: str, values: np.ndarray) -> np.ndarray:
    """A column's values in its display unit."""
    factor = scaled(1.0, column_unit(study, name))
    return values * (1.0 if factor is None else factor)


def meets_requirements(study: Study, record: dict[str, Any]) -> bool | None:
    """Whether an ok point meets the base case's requirements (mean-force band,
    non-detachment, τ <= τ_max: ``problems.requirements.performance_rows``, the user's
    band); None when the base case has no target or the computation gives no metrics
    (``limits``).  An ``optimise`` point meets them when it is ok (verified)."""
    req = study.base.requirements
    if req.mean_force is None or study.compute == "limits":
        return None
    if record["status"] != "ok":
        return False
    if study.compute == "optimise":
        return True
    out = record.get("outputs") or {}
    metrics = out if study.compute == "periodic" else (out.get("steady") or {})
    values = [metrics.get(k) for k in ("mean_force", "min_force", "min_compression")]
    if any(not isinstance(v, int | float) for v in values):
        return False
    mean_force, min_force, min_compression = (float(v) for v in values)  # type: ignore[arg-type]
    rows = performance_rows(
        req,
        mean_force=mean_force,
        min_force=min_force,
        min_compression=min_compression,
        time_constant=out.get("time_constant"),
        tolerance=req.mean_force_tolerance,
        time_constant_below=out.get("time_constant_below"),
    )
    return all(r.met() for r in rows)


#: the outputs a study's figures show by default, per computed subcommand
HEADLINE: dict[str, tuple[str, ...]] = {
    "limits": ("blocking_force", "max_load_mass", "free_velocity", "motion_onset_speed"),
    "periodic": ("mean_force", "ripple", "min_force", "time_constant"),
    "simulate": (
        "peak_contact_force",
        "steady.mean_force",
        "steady.ripple",
        "steady.min_force",
    ),
    "optimise": (
        "design.stiffness",
        "design.damping",
        "design.speed",
        "predicted.ripple",
    ),
}


def figure_outputs(study: Study, records: Sequence[dict[str, Any]]) -> list[str]:
    """The numeric output columns the figures show."""
    present = set(output_columns(records))
    wanted = study.outputs or HEADLINE[study.compute]
    return [c for c in wanted if c in present]


def shape(study: Study) -> str:
    """ "lines" (one parameter), "map" (two on a grid) or "scatter" (anything else)."""
    if len(study.parameters) == 1:
        return "lines"
    if len(study.parameters) == 2 and study.method == "grid":
        return "map"
    return "scatter"


def _axis(ax: matplotlib.axes.Axes, study: Study, p: Parameter, which: str) -> None:
    getattr(ax, f"set_{which}label")(column_label(study, p.key))
    if p.log:
        getattr(ax, f"set_{which}scale")("log")


def _spans_decades(values: np.ndarray, zeros: bool = False) -> bool:
    """Whether the finite values span more than :data:`LOG_SPAN` and none is negative
    (nor zero, unless ``zeros``: a map shows its zero cells apart)."""
    v = values[np.isfinite(values)]
    if zeros:
        if np.any(v < 0):
            return False
        v = v[v > 0]
    return len(v) > 1 and bool(np.all(v > 0)) and float(v.max() / v.min()) > LOG_SPAN


def _kinds(records: Sequence[dict[str, Any]]) -> list[str | None]:
    return [failure_kind(r) for r in records]


def _mark_failures(
    ax: matplotlib.axes.Axes, x: np.ndarray, y: np.ndarray, kinds: Sequence[str | None]
) -> bool:
    """One marker and legend entry per failure kind; True when any was drawn."""
    drawn = False
    for kind, (text, marker, colour) in FAILURE_KINDS.items():
        sel = np.array([k == kind for k in kinds], dtype=bool)
        if np.any(sel):
            ax.plot(
                x[sel],
                y[sel],
                marker,
                color=colour,
                ms=4,
                ls="none",
                label=f"{text} ({int(sel.sum())})",
            )
            drawn = True
    return drawn


def _mark_meeting(
    ax: matplotlib.axes.Axes,
    study: Study,
    records: Sequence[dict[str, Any]],
    x: np.ndarray,
    y: np.ndarray,
) -> bool:
    """Ring the points that meet the base case's requirements; True when any did."""
    meets = np.array([meets_requirements(study, r) is True for r in records], dtype=bool)
    if not np.any(meets):
        return False
    ax.plot(
        x[meets],
        y[meets],
        "o",
        mfc="none",
        mec="C2",
        ms=7,
        mew=1.2,
        ls="none",
        label=f"meets the requirements ({int(meets.sum())})",
    )
    return True


def _speed_stiffness(study: Study) -> tuple[int, int] | None:
    """Indices (speed, stiffness) of a map over actuator.speed and manipulator.stiffness."""
    keys = list(study.keys)
    if "actuator.speed" in keys and "manipulator.stiffness" in keys:
        return keys.index("actuator.speed"), keys.index("manipulator.stiffness")
    return None


def _onset(base: Case) -> float | None:
    """Motion-onset speed of the base case's platform [rad/s] (hybrid dynamics)."""
    try:
        return platform_onset(base)
    except (ValueError, RuntimeError):
        return None


def _map_overlays(
    ax: matplotlib.axes.Axes, study: Study, records: Sequence[dict[str, Any]]
) -> None:
    """On a speed–stiffness map: the k_c boundary and the motion-onset speed."""
    idx = _speed_stiffness(study)
    if idx is None:
        return
    iw, ik = idx
    pw, pk = study.parameters[iw], study.parameters[ik]
    speeds = np.array(pw.values)
    kc = column(records, "critical_stiffness")
    grid_w = column(records, pw.key)
    grid_k = column(records, pk.key)
    kinds = _kinds(records)
    boundary = []
    for w in speeds:
        at = np.isclose(grid_w, w)
        if np.any(np.isfinite(kc[at])):
            boundary.append(float(np.nanmedian(kc[at])))
            continue
        attached = [k for k, a, kind in zip(grid_k, at, kinds, strict=True) if a and kind is None]
        detached = [
            k for k, a, kind in zip(grid_k, at, kinds, strict=True) if a and kind == "detached"
        ]
        above = [k for k in detached if not attached or k > max(attached)]
        if attached and above:
            boundary.append(math.sqrt(max(attached) * min(above)))  # between the cells
        else:
            boundary.append(math.nan)
    line = np.array(boundary)
    xy = (speeds, line) if iw == 0 else (line, speeds)
    if np.any(np.isfinite(line)):
        ax.plot(*xy, "-", color="w", lw=2.2)
        ax.plot(*xy, "--", color="k", lw=1.2, label="k_c: detachment boundary")
    onset = _onset(study.base)
    if onset is not None and speeds.min() <= onset <= speeds.max():
        draw = ax.axvline if iw == 0 else ax.axhline
        draw(onset, color="k", ls=":", lw=1.4, label=f"motion onset {onset:.0f} rad/s")


def _legend(ax: matplotlib.axes.Axes, outside: bool = False) -> None:
    if not ax.get_legend_handles_labels()[0]:
        return
    if outside:  # below the axes, clear of the map and its colour bar
        ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.16), ncol=2, fontsize="small")
    else:
        ax.legend(loc="best", fontsize="small")


def study_figures(study: Study, records: Sequence[dict[str, Any]]) -> list[Figure]:
    """Figures chosen by the study's shape (+ a Pareto front with two objectives)."""
    outs = figure_outputs(study, records)
    ok = np.array([r["status"] == "ok" for r in records])
    kinds = _kinds(records)
    figs: list[Figure] = []
    kind = shape(study)
    if kind == "lines" and outs:
        p = study.parameters[0]
        x = column(records, p.key)
        order = np.argsort(x, kind="stable")
        fig, axes = subplots(len(outs), 1, figsize=(7.0, 2.4 * len(outs)), sharex=True)
        for ax, name in zip(np.atleast_1d(axes), outs, strict=True):
            y = _shown(study, name, np.where(ok, column(records, name), np.nan))
            ax.plot(
                x[order],
                y[order],
                ".-" if study.method == "grid" else ".",
                color="C0",
                label="ok points",
            )
            floor = np.full(len(records), np.nanmin(y) if np.any(np.isfinite(y)) else 0.0)
            _mark_failures(ax, x, floor, kinds)
            _mark_meeting(ax, study, records, x, y)
            if _spans_decades(y):
                ax.set_yscale("log")
            ax.set_ylabel(column_label(study, name))
            ax.grid(True, alpha=0.3)
            if p.log:
                ax.set_xscale("log")
            _legend(ax)
        np.atleast_1d(axes)[-1].set_xlabel(column_label(study, p.key))
        fig.tight_layout()
        figs.append(
            Figure(
                "study-lines",
                fig,
                f"Outputs against {p.key} at the ok points; failed points are marked at the "
                "bottom of each panel, one marker per failure kind.",
            )
        )
    elif kind == "map":
        px, py = study.parameters  # first key slowest: rows of the grid
        nx, ny = len(px.values), len(py.values)
        gx, gy = np.meshgrid(px.values, py.values, indexing="ij")
        for name in outs:
            z = _shown(study, name, np.where(ok, column(records, name), np.nan)).reshape(nx, ny)
            fig, ax = subplots(figsize=(7.5, 6.0))
            log = _spans_decades(z, zeros=True)
            zero = log & (z == 0.0)
            mesh = ax.pcolormesh(
                np.array(px.values),
                np.array(py.values),
                np.ma.masked_invalid(np.where(zero, np.nan, z).T),
                shading="nearest",
                norm=matplotlib.colors.LogNorm() if log else None,
            )
            if np.any(zero):  # a log scale has no 0: those cells get a marker
                ax.plot(
                    gx[zero],
                    gy[zero],
                    "o",
                    color="k",
                    mfc="w",
                    ms=4,
                    ls="none",
                    label=f"{name} = 0 ({int(zero.sum())})",
                )
            fig.colorbar(mesh, ax=ax, label=column_label(study, name) + (" (log)" if log else ""))
            _mark_failures(ax, gx.ravel(), gy.ravel(), kinds)
            _mark_meeting(ax, study, records, gx.ravel(), gy.ravel())
            _map_overlays(ax, study, records)
            _axis(ax, study, px, "x")
            _axis(ax, study, py, "y")
            ax.set_title(name)
            _legend(ax, outside=True)
            fig.tight_layout()
            stem = "map-" + name.replace(".", "-")
            figs.append(
                Figure(
                    stem,
                    fig,
                    f"{name} over {px.key} × {py.key} (ok points coloured"
                    + (", logarithmic scale" if log else "")
                    + "); failed points marked by kind.",
                )
            )
    else:
        cols = [*study.keys, *outs]
        n = len(cols)
        data = [
            _shown(study, c, np.where(ok, column(records, c), np.nan))
            if c in outs
            else column(records, c)
            for c in cols
        ]
        fig, axes = subplots(n, n, figsize=(2.0 * n + 1, 2.0 * n + 1), squeeze=False)
        for i, j in itertools.product(range(n), range(n)):
            ax = axes[i][j]
            if i == j:
                v = data[i][np.isfinite(data[i])]
                ax.hist(v, bins=20, color="C0")
            else:
                ax.plot(data[j], data[i], ".", ms=3)
                if study.base.requirements.mean_force is not None:
                    _mark_meeting(ax, study, records, data[j], data[i])
            if i == n - 1:
                ax.set_xlabel(column_label(study, cols[j]), fontsize="x-small")
            if j == 0:
                ax.set_ylabel(column_label(study, cols[i]), fontsize="x-small")
            ax.tick_params(labelsize="x-small")
        fig.tight_layout()
        figs.append(
            Figure(
                "scatter-matrix",
                fig,
                "Scatter matrix of inputs and outputs (ok points)"
                + (
                    "; rings: points that meet the base case's requirements."
                    if study.base.requirements.mean_force is not None
                    else "."
                ),
            )
        )
    if len(study.objectives) == 2:
        figs.extend(_pareto_figure(study, records))
    return figs


def _objective_matrix(
    study: Study, records: Sequence[dict[str, Any]]
) -> tuple[np.ndarray, np.ndarray]:
    """Ok points with finite objectives: (indices into records, n × 2 to minimise)."""
    ok = np.array([r["status"] == "ok" for r in records], dtype=bool)
    cols = [column(records, c) * (-1.0 if s == "max" else 1.0) for c, s in study.objectives]
    objs = np.column_stack(cols) if cols else np.zeros((len(records), 0))
    keep = np.flatnonzero(ok & np.all(np.isfinite(objs), axis=1))
    return keep, objs[keep]


def _pareto_figure(study: Study, records: Sequence[dict[str, Any]]) -> list[Figure]:
    keep, objs = _objective_matrix(study, records)
    if len(keep) == 0:
        return []
    front = pareto_front(objs)
    (c0, _), (c1, _) = study.objectives
    x = _shown(study, c0, column(records, c0)[keep])
    y = _shown(study, c1, column(records, c1)[keep])
    fig, ax = subplots(figsize=(6.5, 4.5))
    ax.plot(x, y, ".", color="0.6", label="ok points")
    ax.plot(x[front], y[front], "o-", color="C3", label="Pareto front")
    ax.set_xlabel(f"{column_label(study, c0)} ({study.objectives[0][1]})")
    ax.set_ylabel(f"{column_label(study, c1)} ({study.objectives[1][1]})")
    ax.xaxis.set_major_locator(matplotlib.ticker.MaxNLocator(6))
    ax.tick_params(axis="x", labelrotation=30)
    ax.legend(loc="best")
    ax.grid(True, alpha=0.3)
    fig.tight_layout()
    return [Figure("pareto", fig, f"Pareto front of {c0} and {c1} over the ok points.")]


def _fmt(v: Any) -> str:
    if isinstance(v, float):
        return f"{v:.5g}"
    return "" if v is None else str(v)


def study_sections(study: Study, records: Sequence[dict[str, Any]]) -> list[Section]:
    """The sections of the study report: plan, summary, figures, spread, best points."""
    counts = {s: 0 for s in STATUSES}
    for r in records:
        counts[r["status"]] = counts.get(r["status"], 0) + 1
    plan_text = (
        f"Base case **{study.base.name}**, compute `{study.compute}`, "
        f"{len(records)} points ({study.method}"
        + (f", seed {study.seed}" if study.seed is not None else "")
        + ")."
    )
    prow = []
    for p in study.parameters:
        if p.distribution == "normal":
            how = f"normal, mean {p.mean:g}, std {p.std:g}"
        elif study.method == "grid":
            how = f"{len(p.values)} values in [{min(p.values):g}, {max(p.values):g}]" + (
                ", geometric" if p.log else ""
            )
        else:
            how = f"{'log-' if p.log else ''}uniform in [{p.low:g}, {p.high:g}]"
        prow.append([f"`{p.key}`", how])
    fixed = ", ".join(f"`{k}` = {v:g}" for k, v in study.fixed.items())
    blocks: list[Any] = [plan_text, Table(["parameter", "values"], prow, "Varied case keys.")]
    if fixed:
        blocks.append(f"Set at every point: {fixed}.")
    if study.design_note:
        blocks.append(study.design_note)
    kinds: dict[str, int] = {}
    for r in records:
        k = failure_kind(r)
        if k is not None:
            kinds[k] = kinds.get(k, 0) + 1
    blocks.append(
        Table(
            ["status", "points"],
            [[s, str(n)] for s, n in counts.items()],
            "Points by status (failure kinds: infeasible, solver_failure, "
            "verification_mismatch, bad_input).",
        )
    )
    if kinds:
        blocks.append(
            "Failed points by kind: "
            + ", ".join(f"{FAILURE_KINDS[k][0]}: {n}" for k, n in kinds.items())
            + "."
        )
    meets = [meets_requirements(study, r) for r in records]
    if any(m is not None for m in meets):
        req = study.base.requirements
        n_meet = sum(m is True for m in meets)
        tau = (
            f", τ <= {quantity(req.time_constant_max, 's')}"
            if req.time_constant_max is not None
            else ""
        )
        blocks.append(
            f"**{n_meet} of {len(records)} points ({100 * n_meet / max(len(records), 1):.0f} %) "
            f"meet the base case's requirements** (mean force "
            f"{quantity(req.mean_force, 'N')} ± {100 * req.mean_force_tolerance:g} %, "
            f"no {req.detachment} detachment{tau}); the figures ring them."
        )
    sections = [Section("Study", blocks)]
    sections.append(Section("Figures", list(study_figures(study, records))))
    outs = figure_outputs(study, records)
    ok = [r for r in records if r["status"] == "ok"]
    rows = []
    for name in outs:
        v = column(ok, name)
        v = v[np.isfinite(v)]
        if len(v) == 0:
            continue
        v = _shown(study, name, v)
        q = np.percentile(v, [0, 5, 50, 95, 100])
        rows.append(
            [
                name,
                display_unit(column_unit(study, name)),
                *(f"{x:.5g}" for x in (np.mean(v), np.std(v))),
                *(f"{x:.5g}" for x in q),
            ]
        )
    spread: list[Any] = [
        Table(
            ["output", "unit", "mean", "std", "min", "5 %", "median", "95 %", "max"],
            rows,
            f"Spread over the {len(ok)} ok points.",
        )
    ]
    if len(ok) < len(records):
        spread.append(
            f"{len(records) - len(ok)} of {len(records)} points failed "
            f"({', '.join(f'{n} {s}' for s, n in counts.items() if n and s != 'ok')}); "
            "the Study section counts them by kind."
        )
    sections.append(Section("Spread of the outputs", spread))
    best = _best_points(study, records)
    if best is not None:
        sections.append(Section("Best points", [best]))
    failed = [r for r in records if r["status"] != "ok"][:20]
    if failed:
        frows = [
            [
                str(r["index"]),
                *(_fmt(r["values"][k]) for k in study.keys),
                r["status"],
                r["message"],
            ]
            for r in failed
        ]
        sections.append(
            Section(
                "Failed points",
                [
                    Table(
                        ["#", *(column_label(study, k) for k in study.keys), "status", "message"],
                        frows,
                        "First 20 failed points (the message as the computation gives it).",
                    )
                ],
            )
        )
    sections.append(Section("Columns of results.csv", [_columns_table(study, records)]))
    return sections


def _columns_table(study: Study, records: Sequence[dict[str, Any]]) -> Table:
    """Every column of ``results.csv`` with its SI unit (the file holds SI values)."""
    header, _ = table(study, records)
    rows = [[f"`{c}`", column_unit(study, c), display_unit(column_unit(study, c))] for c in header]
    return Table(
        ["column", "unit in results.csv (SI)", "unit in this report"],
        rows,
        "results.csv holds SI values (docs/study-file.md); the report shows them in its units.",
    )


def _best_points(study: Study, records: Sequence[dict[str, Any]]) -> Table | str | None:
    if not study.objectives:
        return None
    keep, objs = _objective_matrix(study, records)
    if len(keep) == 0:
        return "No ok point has finite objectives."
    if len(study.objectives) == 2:
        chosen = keep[pareto_front(objs)]
        caption = "The Pareto front (non-dominated ok points)."
    else:
        order = np.lexsort(objs.T[::-1])
        chosen = keep[order[:10]]
        caption = "The 10 best ok points by " + ", then ".join(
            f"{c} ({s})" for c, s in study.objectives
        )
    cols = [*study.keys, *(c for c, _ in study.objectives)]
    rows = [
        [
            str(records[i]["index"]),
            *(_fmt(float(_shown(study, c, column([records[i]], c))[0])) for c in cols),
        ]
        for i in chosen
    ]
    return Table(["#", *(column_label(study, c) for c in cols)], rows, caption)


def write_report(study: Study, records: Sequence[dict[str, Any]], out_dir: str | Path) -> Path:
    """The study report (``report.html`` + ``report.md`` + ``figures/``) in ``out_dir``,
    all or nothing (:func:`~centripush.design.output.atomic_dir`); returns the HTML."""
    sections = study_sections(study, records)
    with atomic_dir(out_dir, marker="report.html") as tmp:
        html_path = render_report(f"Study {study.name}", sections, tmp)[0]
    return Path(out_dir) / html_path.name
