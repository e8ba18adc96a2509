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
``SimulationResult``, ``ComplianceResult``, ``DesignOutcome`` (of :func:`design_case`,
holding a ``VerificationResult``, a ``JointResult``, a ``BaseSizingResult``, the design's
``Sensitivities`` and, for a planar case, its ``PlanarVerification``), ``RobustResult``,
``IdentificationResult``, ``ExperimentPlan``, ``PlanarResult``, ``RunSummary`` (of
``run_study`` over a ``Study``).  A planar case with ``[requirements]`` is designed by
``design_planar`` (its 1-D reduction, then the design pushed on the planar model);
``robot_figure(case)`` draws a planar robot from its case, ``model_figure(case)`` the side
view of a 1-D one.
Every name is imported on first use, so ``import centripush`` itself is quick.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from centripush._lazy import lazy_getattr

if TYPE_CHECKING:  # the names below are imported on first use (start-up time): __getattr__
    from centripush.design.input.case import CaseError, bundled_case, case_from_dict, load_case
    from centripush.design.input.planar_case import bundled_planar_case, load_any_case
    from centripush.design.input.study_file import Study, bundled_study, load_study
    from centripush.design.input.trace import load_trace
    from centripush.design.reporting.case_report import write_case_report as write_report
    from centripush.design.reporting.figures import model_figure, robot_figure
    from centripush.design.reporting.identification import write_identification
    from centripush.design.study.runner import RunSummary, run_study
    from centripush.models.hybrid import SimulationResult, simulate
    from centripush.models.limits import OperatingLimits, limits
    from centripush.models.parameters import Case, ParameterError, replace_dotted
    from centripush.models.periodic import PeriodicResult, periodic_orbit
    from centripush.models.planar import PlanarCase, PlanarResult, simulate_planar
    from centripush.problems.base_sizing import BaseSizingResult
    from centripush.problems.compliance import ComplianceResult
    from centripush.problems.compliance import optimise_compliance as optimise
    from centripush.problems.experiment_plan import ExperimentPlan, plan_experiment
    from centripush.problems.identification import IdentificationResult, identify, synthetic_trace
    from centripush.problems.joint import JointResult
    from centripush.problems.planar_verification import PlanarVerification
    from centripush.problems.robust import RobustResult, optimise_robust
    from centripush.problems.sensitivity import Sensitivities
    from centripush.problems.verification import VerificationResult
    from centripush.problems.workflow.main_job import design_case, design_planar
    from centripush.problems.workflow.outcome import DesignOutcome

    __version__: str

#: public name -> (module, name there); the TYPE_CHECKING imports above say the same
#: (tests/test_namespace.py checks that they agree)
_EXPORTS: dict[str, tuple[str, str]] = {
    "CaseError": ("centripush.design.input.case", "CaseError"),
    "bundled_case": ("centripush.design.input.case", "bundled_case"),
    "case_from_dict": ("centripush.design.input.case", "case_from_dict"),
    "load_case": ("centripush.design.input.case", "load_case"),
    "model_figure": ("centripush.design.reporting.figures", "model_figure"),
    "robot_figure": ("centripush.design.reporting.figures", "robot_figure"),
    "write_identification": ("centripush.design.reporting.identification", "write_identification"),
    "bundled_planar_case": ("centripush.design.input.planar_case", "bundled_planar_case"),
    "load_any_case": ("centripush.design.input.planar_case", "load_any_case"),
    "write_report": ("centripush.design.reporting.case_report", "write_case_report"),
    "RunSummary": ("centripush.design.study.runner", "RunSummary"),
    "Study": ("centripush.design.input.study_file", "Study"),
    "bundled_study": ("centripush.design.input.study_file", "bundled_study"),
    "load_study": ("centripush.design.input.study_file", "load_study"),
    "run_study": ("centripush.design.study.runner", "run_study"),
    "load_trace": ("centripush.design.input.trace", "load_trace"),
    "DesignOutcome": ("centripush.problems.workflow.outcome", "DesignOutcome"),
    "design_case": ("centripush.problems.workflow.main_job", "design_case"),
    "design_planar": ("centripush.problems.workflow.main_job", "design_planar"),
    "SimulationResult": ("centripush.models.hybrid", "SimulationResult"),
    "simulate": ("centripush.models.hybrid", "simulate"),
    "OperatingLimits": ("centripush.models.limits", "OperatingLimits"),
    "limits": ("centripush.models.limits", "limits"),
    "Case": ("centripush.models.parameters", "Case"),
    "ParameterError": ("centripush.models.parameters", "ParameterError"),
    "replace_dotted": ("centripush.models.parameters", "replace_dotted"),
    "PeriodicResult": ("centripush.models.periodic", "PeriodicResult"),
    "periodic_orbit": ("centripush.models.periodic", "periodic_orbit"),
    "PlanarCase": ("centripush.models.planar", "PlanarCase"),
    "PlanarResult": ("centripush.models.planar", "PlanarResult"),
    "simulate_planar": ("centripush.models.planar", "simulate_planar"),
    "BaseSizingResult": ("centripush.problems.base_sizing", "BaseSizingResult"),
    "ComplianceResult": ("centripush.problems.compliance", "ComplianceResult"),
    "optimise": ("centripush.problems.compliance", "optimise_compliance"),
    "ExperimentPlan": ("centripush.problems.experiment_plan", "ExperimentPlan"),
    "plan_experiment": ("centripush.problems.experiment_plan", "plan_experiment"),
    "IdentificationResult": ("centripush.problems.identification", "IdentificationResult"),
    "identify": ("centripush.problems.identification", "identify"),
    "synthetic_trace": ("centripush.problems.identification", "synthetic_trace"),
    "JointResult": ("centripush.problems.joint", "JointResult"),
    "PlanarVerification": ("centripush.problems.planar_verification", "PlanarVerification"),
    "RobustResult": ("centripush.problems.robust", "RobustResult"),
    "optimise_robust": ("centripush.problems.robust", "optimise_robust"),
    "Sensitivities": ("centripush.problems.sensitivity", "Sensitivities"),
    "VerificationResult": ("centripush.problems.verification", "VerificationResult"),
}


if not TYPE_CHECKING:  # for mypy a missing name stays an error, not Any
    _exported = lazy_getattr(__name__, _EXPORTS)

    def __getattr__(name: str) -> Any:
        """An exported name, imported from its module on first use (and kept)."""
        if name != "__version__":
            return _exported(name)
        from importlib.metadata import PackageNotFoundError, version  # only for --version

        try:
            value = version("centripush")
        except PackageNotFoundError:  # running from a source tree that is not installed
            value = "0+unknown"
        globals()[name] = value
        return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))


__all__ = [
    "BaseSizingResult",
    "Case",
    "CaseError",
    "ComplianceResult",
    "DesignOutcome",
    "ExperimentPlan",
    "IdentificationResult",
    "JointResult",
    "OperatingLimits",
    "ParameterError",
    "PeriodicResult",
    "PlanarCase",
    "PlanarResult",
    "PlanarVerification",
    "RobustResult",
    "RunSummary",
    "Sensitivities",
    "SimulationResult",
    "Study",
    "VerificationResult",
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
    "model_figure",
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
