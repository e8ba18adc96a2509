"""centripush: design the compliant manipulator of a vibration-driven microrobot.

The public API.  The physics lives in :mod:`centripush.models`, the optimisation
problems in :mod:`centripush.problems`, the user layer (case files, the command, the
reports, studies) in :mod:`centripush.design`; the names below are the ones a user
needs, re-exported from there.  The model, the case-file keys and the JSON of every
command are documented in ``docs/`` of the repository.
"""

from __future__ import annotations

from importlib.metadata import PackageNotFoundError, version

from centripush.design.case import CaseError, bundled_case, case_from_dict, load_case
from centripush.design.report import write_case_report as write_report
from centripush.design.study import load_study, run_study
from centripush.design.trace import load_trace
from centripush.design.workflow import design_case_outcome as design_case
from centripush.models.hybrid import simulate
from centripush.models.parameters import Case, ParameterError, replace_dotted
from centripush.models.periodic import periodic_orbit
from centripush.models.platform import platform_limits as limits
from centripush.problems.compliance import optimise_compliance as optimise
from centripush.problems.identification import identify

try:
    __version__ = version("centripush")
except PackageNotFoundError:  # running from a source tree that is not installed
    __version__ = "0+unknown"

__all__ = [
    "Case",
    "CaseError",
    "ParameterError",
    "__version__",
    "bundled_case",
    "case_from_dict",
    "design_case",
    "identify",
    "limits",
    "load_case",
    "load_study",
    "load_trace",
    "optimise",
    "periodic_orbit",
    "replace_dotted",
    "run_study",
    "simulate",
    "write_report",
]
