"""centripush: design the compliant manipulator of a vibration-driven microrobot.

The public API.  The physics lives in :mod:`centripush.models`, the optimisation
problems in :mod:`centripush.problems`, the user layer (case files, the command, the
reports, studies) in :mod:`centripush.design`; the names below are the ones a user
needs, re-exported from there.  The model, the case-file keys and the JSON of every
command are documented in ``docs/`` of the repository.

Quick start (``examples/`` of the repository has more)::

    import centripush as cp

    case = cp.load_case(cp.bundled_case("paper-platform"))
    cp.limits(case)                 # OperatingLimits(ok: motion onset = 830.3 rad/s, ...)
    orbit = cp.periodic_orbit(case)  # PeriodicResult(ok: mean force = 13.8 mN, ...)
    run = cp.simulate(case, 0.5)     # SimulationResult(not_steady: ...): too short for tau
    run.plot().savefig("force.png")  # a matplotlib Figure; no pyplot state is touched

Every result has a short ``repr``, an HTML table in notebooks, ``to_dict()`` (the JSON
of its command), ``plot()`` (a new matplotlib Figure) and a ``status`` with a documented
``message``.  Result types exported: ``OperatingLimits``, ``PeriodicResult``,
``SimulationResult``, ``ComplianceResult``, ``DesignOutcome``, ``RobustResult``,
``IdentificationResult``, ``ExperimentPlan``, ``PlanarResult``, ``RunSummary``.  A planar
case with ``[requirements]`` is designed by ``design_planar`` (its 1-D reduction, then the
design pushed on the planar model); ``robot_figure(case)`` draws a planar robot from its
case.
"""

from __future__ import annotations

from importlib.metadata import PackageNotFoundError, version

from centripush.design.case import CaseError, bundled_case, case_from_dict, load_case
from centripush.design.commands.identify import write_outputs as write_identification
from centripush.design.figures import robot_figure
from centripush.design.planar_case import bundled_planar_case, load_any_case
from centripush.design.report import write_case_report as write_report
from centripush.design.study import RunSummary, bundled_study, load_study, run_study
from centripush.design.trace import load_trace
from centripush.design.workflow import DesignOutcome
from centripush.design.workflow import design_case_outcome as design_case
from centripush.design.workflow import design_planar_outcome as design_planar
from centripush.models.hybrid import SimulationResult, simulate
from centripush.models.limits import OperatingLimits, limits
from centripush.models.parameters import Case, ParameterError, replace_dotted
from centripush.models.periodic import PeriodicResult, periodic_orbit
from centripush.models.planar import PlanarCase, PlanarResult, simulate_planar
from centripush.problems.compliance import ComplianceResult
from centripush.problems.compliance import optimise_compliance as optimise
from centripush.problems.experiment_plan import ExperimentPlan, plan_experiment
from centripush.problems.identification import IdentificationResult, identify, synthetic_trace
from centripush.problems.robust import RobustResult, optimise_robust

try:
    __version__ = version("centripush")
except PackageNotFoundError:  # running from a source tree that is not installed
    __version__ = "0+unknown"

__all__ = [
    "Case",
    "CaseError",
    "ComplianceResult",
    "DesignOutcome",
    "ExperimentPlan",
    "IdentificationResult",
    "OperatingLimits",
    "ParameterError",
    "PeriodicResult",
    "PlanarCase",
    "PlanarResult",
    "RobustResult",
    "RunSummary",
    "SimulationResult",
    "__version__",
    "bundled_case",
    "bundled_planar_case",
    "bundled_study",
    "case_from_dict",
    "design_case",
    "design_planar",
    "identify",
    "limits",
    "load_any_case",
    "load_case",
    "load_study",
    "load_trace",
    "optimise",
    "optimise_robust",
    "periodic_orbit",
    "plan_experiment",
    "replace_dotted",
    "robot_figure",
    "run_study",
    "simulate",
    "simulate_planar",
    "synthetic_trace",
    "write_identification",
    "write_report",
]
