"""Parametric studies: a study file → a plan of points → one row per point.

A study is one TOML file (``docs/study-file.md``) naming a base case, the case keys to
vary and how (grid, Latin hypercube, scrambled Sobol) and what to compute at each
point.  The package follows the data:

- :mod:`centripush.design.input.study_file` — parse and validate the study file
  (:class:`Study`; the input room);
- :mod:`.plan` — the points in their fixed order, and the warm groups they are solved in;
- :mod:`.evaluate` — the work of one point or group, a pure function (ships to workers);
- :mod:`.store` — ``points.jsonl``: finished points stored as they finish, resuming;
- :mod:`.runner` — serial, process pool or Dask execution (:func:`run_study`);
- :mod:`.table` — ``results.csv``, one row per point in plan order;
- :mod:`centripush.design.reporting.study_report` — the study report: figures chosen by
  the study's shape, sections (the reports room).

The names below are imported on first use (:mod:`centripush._lazy`), so that a module of
the package (:mod:`.status`, :mod:`.plan`) imports without the whole study stack.  A
function named as its module (``plan.plan``, ``table.table``) is not among them: the
module, once imported, is the package's attribute of that name.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from centripush._lazy import lazy_getattr

if TYPE_CHECKING:
    from centripush.design.input.study_file import (
        COMPUTES,
        DISTRIBUTIONS,
        METHODS,
        Parameter,
        Study,
        StudyError,
        bundled_study,
        load_study,
        study_from_dict,
    )
    from centripush.design.reporting.study_report import (
        HEADLINE,
        figure_outputs,
        shape,
        study_figures,
        study_sections,
        write_report,
    )
    from centripush.design.study.evaluate import (
        STATUSES,
        PointStatus,
        Warm,
        compute_outputs,
        evaluate_group,
        evaluate_point,
    )
    from centripush.design.study.plan import (
        WARM_GROUP,
        WARM_KEYS,
        Point,
        groups_of,
        points_of,
    )
    from centripush.design.study.runner import RunSummary, run_study
    from centripush.design.study.store import POINTS_FILE, STUDY_FILE, PointStore, fingerprint
    from centripush.design.study.table import (
        RESULTS_FILE,
        column,
        flatten,
        output_columns,
        pareto_front,
        read_results,
        results_csv,
    )

#: name -> (module, attribute): the package's exports, imported on first use
EXPORTS: dict[str, tuple[str, str]] = {
    "COMPUTES": ("centripush.design.input.study_file", "COMPUTES"),
    "DISTRIBUTIONS": ("centripush.design.input.study_file", "DISTRIBUTIONS"),
    "HEADLINE": ("centripush.design.reporting.study_report", "HEADLINE"),
    "METHODS": ("centripush.design.input.study_file", "METHODS"),
    "POINTS_FILE": ("centripush.design.study.store", "POINTS_FILE"),
    "Parameter": ("centripush.design.input.study_file", "Parameter"),
    "Point": ("centripush.design.study.plan", "Point"),
    "PointStatus": ("centripush.design.study.evaluate", "PointStatus"),
    "PointStore": ("centripush.design.study.store", "PointStore"),
    "RESULTS_FILE": ("centripush.design.study.table", "RESULTS_FILE"),
    "RunSummary": ("centripush.design.study.runner", "RunSummary"),
    "STATUSES": ("centripush.design.study.evaluate", "STATUSES"),
    "STUDY_FILE": ("centripush.design.study.store", "STUDY_FILE"),
    "Study": ("centripush.design.input.study_file", "Study"),
    "StudyError": ("centripush.design.input.study_file", "StudyError"),
    "WARM_GROUP": ("centripush.design.study.plan", "WARM_GROUP"),
    "WARM_KEYS": ("centripush.design.study.plan", "WARM_KEYS"),
    "Warm": ("centripush.design.study.evaluate", "Warm"),
    "bundled_study": ("centripush.design.input.study_file", "bundled_study"),
    "column": ("centripush.design.study.table", "column"),
    "compute_outputs": ("centripush.design.study.evaluate", "compute_outputs"),
    "evaluate_group": ("centripush.design.study.evaluate", "evaluate_group"),
    "evaluate_point": ("centripush.design.study.evaluate", "evaluate_point"),
    "figure_outputs": ("centripush.design.reporting.study_report", "figure_outputs"),
    "fingerprint": ("centripush.design.study.store", "fingerprint"),
    "flatten": ("centripush.design.study.table", "flatten"),
    "groups_of": ("centripush.design.study.plan", "groups_of"),
    "load_study": ("centripush.design.input.study_file", "load_study"),
    "output_columns": ("centripush.design.study.table", "output_columns"),
    "pareto_front": ("centripush.design.study.table", "pareto_front"),
    "points_of": ("centripush.design.study.plan", "points_of"),
    "read_results": ("centripush.design.study.table", "read_results"),
    "results_csv": ("centripush.design.study.table", "results_csv"),
    "run_study": ("centripush.design.study.runner", "run_study"),
    "shape": ("centripush.design.reporting.study_report", "shape"),
    "study_figures": ("centripush.design.reporting.study_report", "study_figures"),
    "study_from_dict": ("centripush.design.input.study_file", "study_from_dict"),
    "study_sections": ("centripush.design.reporting.study_report", "study_sections"),
    "write_report": ("centripush.design.reporting.study_report", "write_report"),
}
__all__ = [
    "COMPUTES",
    "DISTRIBUTIONS",
    "HEADLINE",
    "METHODS",
    "POINTS_FILE",
    "RESULTS_FILE",
    "STATUSES",
    "STUDY_FILE",
    "WARM_GROUP",
    "WARM_KEYS",
    "Parameter",
    "Point",
    "PointStatus",
    "PointStore",
    "RunSummary",
    "Study",
    "StudyError",
    "Warm",
    "bundled_study",
    "column",
    "compute_outputs",
    "evaluate_group",
    "evaluate_point",
    "figure_outputs",
    "fingerprint",
    "flatten",
    "groups_of",
    "load_study",
    "output_columns",
    "pareto_front",
    "points_of",
    "read_results",
    "results_csv",
    "run_study",
    "shape",
    "study_figures",
    "study_from_dict",
    "study_sections",
    "write_report",
]
__getattr__ = lazy_getattr(__name__, EXPORTS)
