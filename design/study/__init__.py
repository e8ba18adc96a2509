"""Parametric studies: a study file → a plan of points → one row per point.

A study is one TOML file (``docs/study-file.md``) naming a base case, the case keys to
vary and how (grid, Latin hypercube, scrambled Sobol) and what to compute at each
point.  The package follows the data:

- :mod:`.studyfile` — parse and validate the study file (:class:`Study`);
- :mod:`.plan` — the points in their fixed order, and the warm groups they are solved in;
- :mod:`.evaluate` — the work of one point or group, a pure function (ships to workers);
- :mod:`.store` — ``points.jsonl``: finished points stored as they finish, resuming;
- :mod:`.runner` — serial, process pool or Dask execution (:func:`run_study`);
- :mod:`.table` — ``results.csv``, one row per point in plan order;
- :mod:`.report` — the study report: figures chosen by the study's shape, sections.
"""

from __future__ import annotations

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
    plan,
    points_of,
)
from centripush.design.study.report import (
    HEADLINE,
    figure_outputs,
    shape,
    study_figures,
    study_sections,
    write_report,
)
from centripush.design.study.runner import RunSummary, run_study
from centripush.design.study.store import POINTS_FILE, STUDY_FILE, PointStore, fingerprint
from centripush.design.study.studyfile import (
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
from centripush.design.study.table import (
    RESULTS_FILE,
    column,
    flatten,
    output_columns,
    pareto_front,
    read_results,
    results_csv,
    table,
)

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
    "plan",
    "points_of",
    "read_results",
    "results_csv",
    "run_study",
    "shape",
    "study_figures",
    "study_from_dict",
    "study_sections",
    "table",
    "write_report",
]
