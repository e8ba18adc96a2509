"""The study report: figures chosen by the study's shape, and its sections.

One parameter gives line plots of the outputs against it, two on a grid give maps, any
other plan a scatter matrix; two objectives add a Pareto front.  The sections: the
plan, points by status, the figures, the spread of the outputs over the ok points, the
best points (with objectives) and the first failed points.
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import matplotlib.axes
import matplotlib.pyplot as plt
import numpy as np

from centripush.design.report_kit import Figure, Section, Table, render_report
from centripush.design.study.evaluate import STATUSES
from centripush.design.study.studyfile import Parameter, Study
from centripush.design.study.table import column, output_columns, pareto_front

__all__ = ["HEADLINE", "figure_outputs", "shape", "study_figures", "study_sections", "write_report"]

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


def _axis(ax: matplotlib.axes.Axes, p: Parameter, which: str) -> None:
    getattr(ax, f"set_{which}label")(p.key)
    if p.log:
        getattr(ax, f"set_{which}scale")("log")


def study_figures(study: Study, records: Sequence[dict[str, Any]]) -> list[Figure]:
    """Figures chosen by the study's shape (+ a Pareto front with two objectives)."""
    outs = figure_outputs(study, records)
    ok = np.array([r["status"] == "ok" for r in records])
    figs: list[Figure] = []
    kind = shape(study)
    if kind == "lines" and outs:
        p = study.parameters[0]
        x = column(records, p.key)
        order = np.argsort(x, kind="stable")
        fig, axes = plt.subplots(len(outs), 1, figsize=(6.0, 2.2 * len(outs)), sharex=True)
        for ax, name in zip(np.atleast_1d(axes), outs, strict=True):
            y = np.where(ok, column(records, name), np.nan)
            ax.plot(x[order], y[order], ".-" if study.method == "grid" else ".")
            bad = ~ok
            if np.any(bad):
                ax.plot(
                    x[bad],
                    np.full(bad.sum(), np.nanmin(y) if np.any(ok) else 0.0),
                    "x",
                    color="C3",
                    label="failed point",
                )
                ax.legend(loc="best", fontsize="small")
            ax.set_ylabel(name)
            ax.grid(True, alpha=0.3)
            if p.log:
                ax.set_xscale("log")
        np.atleast_1d(axes)[-1].set_xlabel(p.key)
        fig.tight_layout()
        figs.append(Figure("study-lines", fig, f"Outputs against {p.key} (ok points)."))
    elif kind == "map":
        px, py = study.parameters  # first key slowest: rows of the grid
        nx, ny = len(px.values), len(py.values)
        for name in outs:
            z = np.where(ok, column(records, name), np.nan).reshape(nx, ny)
            fig, ax = plt.subplots(figsize=(6.0, 4.5))
            mesh = ax.pcolormesh(
                np.array(px.values),
                np.array(py.values),
                np.ma.masked_invalid(z.T),
                shading="nearest",
            )
            fig.colorbar(mesh, ax=ax, label=name)
            failed = ~ok.reshape(nx, ny)
            if np.any(failed):
                gx, gy = np.meshgrid(px.values, py.values, indexing="ij")
                ax.plot(gx[failed], gy[failed], "x", color="0.5", ms=3, label="failed point")
                ax.legend(loc="upper left", fontsize="small")
            _axis(ax, px, "x")
            _axis(ax, py, "y")
            ax.set_title(name)
            fig.tight_layout()
            stem = "map-" + name.replace(".", "-")
            figs.append(Figure(stem, fig, f"{name} over {px.key} × {py.key}; × = failed point."))
    else:
        cols = [*study.keys, *outs]
        n = len(cols)
        data = [
            np.where(ok, column(records, c), np.nan) if c in outs else column(records, c)
            for c in cols
        ]
        fig, axes = plt.subplots(n, n, figsize=(1.8 * n + 1, 1.8 * n + 1), squeeze=False)
        for i, j in itertools.product(range(n), range(n)):
            ax = axes[i][j]
            if i == j:
                v = data[i][np.isfinite(data[i])]
                ax.hist(v, bins=20, color="C0")
            else:
                ax.plot(data[j], data[i], ".", ms=3)
            if i == n - 1:
                ax.set_xlabel(cols[j], fontsize="small")
            if j == 0:
                ax.set_ylabel(cols[i], fontsize="small")
            ax.tick_params(labelsize="x-small")
        fig.tight_layout()
        figs.append(
            Figure("scatter-matrix", fig, "Scatter matrix of inputs and outputs (ok points).")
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
    x, y = column(records, c0)[keep], column(records, c1)[keep]
    fig, ax = plt.subplots(figsize=(6.0, 4.5))
    ax.plot(x, y, ".", color="0.6", label="ok points")
    ax.plot(x[front], y[front], "o-", color="C3", label="Pareto front")
    ax.set_xlabel(f"{c0} ({study.objectives[0][1]})")
    ax.set_ylabel(f"{c1} ({study.objectives[1][1]})")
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
    blocks.append(
        Table(
            ["status", "points"],
            [[s, str(n)] for s, n in counts.items()],
            "Points by status (failure kinds: infeasible, solver_failure, "
            "verification_mismatch, bad_input).",
        )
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
        q = np.percentile(v, [0, 5, 50, 95, 100])
        rows.append(
            [name, *(f"{x:.5g}" for x in (np.mean(v), np.std(v))), *(f"{x:.5g}" for x in q)]
        )
    spread: list[Any] = [
        Table(
            ["output", "mean", "std", "min", "5 %", "median", "95 %", "max"],
            rows,
            f"Spread over the {len(ok)} ok points (SI units).",
        )
    ]
    if len(ok) < len(records):
        spread.append(
            f"{len(records) - len(ok)} of {len(records)} points failed "
            f"({', '.join(f'{n} {s}' for s, n in counts.items() if n and s != 'ok')}); for a "
            "periodic study `infeasible` includes detachment of the tip."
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
                [Table(["#", *study.keys, "status", "message"], frows, "First 20 failed points.")],
            )
        )
    return sections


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
        [str(records[i]["index"]), *(_fmt(column([records[i]], c)[0]) for c in cols)]
        for i in chosen
    ]
    return Table(["#", *cols], rows, caption)


def write_report(study: Study, records: Sequence[dict[str, Any]], out_dir: str | Path) -> Path:
    """The study report (``report.html`` + ``report.md``) in ``out_dir``; returns the HTML."""
    html_path, _ = render_report(f"Study {study.name}", study_sections(study, records), out_dir)
    return html_path
