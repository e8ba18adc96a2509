"""The work of one point: a pure function of the base case and the point.

:func:`evaluate_point` applies the point's values to the base case and computes the
JSON of the study's subcommand there (``docs/json.md``), with a point status
(:class:`PointStatus`) and a message.  A point that fails is a row, never the end of a
study: invalid values are ``bad_input``, anything else the models raise is
``solver_failure``.  :func:`evaluate_group` solves a warm group (see
:mod:`centripush.design.study.plan`) in order, carrying one periodic model along it:
the first point is solved cold, each next one from its predecessor's orbit.  Both are
top-level functions of picklable arguments, so they ship to a process pool or a Dask
worker unchanged.
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from centripush.design.output import jsonable
from centripush.design.study.plan import WARM_KEYS, Point
from centripush.models.hybrid import simulate, simulation_json
from centripush.models.limits import limits
from centripush.models.parameters import Case, ParameterError, replace_dotted
from centripush.models.periodic import (
    PeriodicResult,
    SteadyStateModel,
    critical_stiffness,
    params_of,
    periodic_json,
)
from centripush.models.status import ResultStatus
from centripush.problems.workflow.main_job import DesignStatus, design_case

__all__ = [
    "STATUSES",
    "PointStatus",
    "Warm",
    "compute_outputs",
    "evaluate_group",
    "evaluate_point",
]


class PointStatus(ResultStatus):
    """The ``status`` column of a study's table (``docs/study-file.md``)."""

    OK = "ok", True, "the point was computed; its outputs are valid"
    INFEASIBLE = (
        "infeasible",
        False,
        "no admissible answer: below motion onset, lift-off or detachment (periodic), "
        "lift-off (simulate), no motion or past lift-off (limits), or an infeasible "
        "design or an unsizable [base] (optimise)",
    )
    SOLVER_FAILURE = (
        "solver_failure",
        False,
        "a solver failed or the models raised an error; a simulation that stopped early "
        "(zeno, stalled) or did not reach steady state (not_steady); a Dask task that "
        "killed every worker that ran it",
    )
    VERIFICATION_MISMATCH = (
        "verification_mismatch",
        False,
        "an optimal design that the hybrid simulation does not verify (optimise)",
    )
    BAD_INPUT = "bad_input", False, "the point's values make an invalid case"


#: point statuses, in table order; all but "ok" are failure kinds
STATUSES: tuple[str, ...] = tuple(s.value for s in PointStatus)


@dataclass
class Warm:
    """The periodic model carried along one group of points (see :func:`evaluate_group`)."""

    model: SteadyStateModel | None = None
    frame: Case | None = None  # the model's case without its parameter vector (_frame)
    #: the group's points differ only in values of the parameter vector (every other key
    #: has one value in the group): every case has the model's frame
    one_frame: bool = False


def _frame(case: Case) -> Case:
    """``case`` without what the periodic model takes as parameters (docs/model.md §4:
    k, b, ω, M_t, n m_e r, μ, μ_s): two cases with one frame share a model's structure
    (:meth:`SteadyStateModel.for_case`).  Whether μ_s is tied to μ is kept."""
    platform = case.platform
    return dataclasses.replace(
        case,
        manipulator=dataclasses.replace(case.manipulator, stiffness=1.0, damping=0.0),
        actuator=dataclasses.replace(
            case.actuator, speed=1.0, motors=1, eccentric_mass=1.0, eccentricity=1.0
        ),
        platform=dataclasses.replace(
            platform,
            mass=1.0,
            friction=1.0,
            friction_static=None if platform.friction_static is None else 1.0,
        ),
    )


def _periodic(
    case: Case, critical: bool, warm: Warm | None = None
) -> tuple[dict[str, Any], str, str]:
    res: PeriodicResult | None
    if warm is None:
        # a model of its own, not periodic_orbit's carried one: the row must not depend
        # on the points this process solved before
        res = SteadyStateModel(case, derivatives=False).last
    elif warm.model is not None and (warm.one_frame or warm.frame == _frame(case)):
        try:
            if params_of(warm.model.case).vector()[3:] == params_of(case).vector()[3:]:
                res = warm.model.solve(
                    case.manipulator.stiffness, case.manipulator.damping, case.actuator.speed
                )
            else:  # other platform values: the same structure, warm at the last orbit
                warm.model = warm.model.for_case(case)
                res = warm.model.last
        except Exception:
            warm.model = None  # the next point starts cold
            raise
    else:
        warm.model, warm.frame = None, None
        model = SteadyStateModel(case, derivatives=False)
        warm.model, warm.frame = model, _frame(case)
        res = model.last
    assert res is not None
    kc = None
    if critical:
        value = critical_stiffness(case, case.requirements.detachment)
        kc = None if math.isnan(value) else value
    status = {
        "ok": "ok",
        "below_onset": "infeasible",
        "liftoff": "infeasible",
        "detached": "infeasible",
        "failed": "solver_failure",
    }[res.status]
    data = periodic_json(res, kc)  # its message gives the reason of every null value
    message = data["message"] if res.status == "ok" else f"{res.status}: {res.message}"
    return data, status, message


def _optimise(case: Case) -> tuple[dict[str, Any], str, str]:
    """The point status from the design's :class:`DesignStatus` and its ``verified_ok``
    (not the compliance problem's alone: an unsizable ``[base]`` is ``no_base`` with an
    optimal k, b, ω)."""
    outcome = design_case(case)
    data = outcome.to_dict()
    if outcome.ok:
        return data, "ok", data["message"]
    if outcome.status == DesignStatus.OPTIMAL:  # optimal, but the simulation disagrees
        failed = [c["name"] for c in data["checks"] if not c["ok"]]
        reason = "not verified: " + ", ".join(failed) if failed else data["message"]
        return data, "verification_mismatch", reason
    if outcome.status in (DesignStatus.NO_BASE, DesignStatus.INFEASIBLE):
        return data, "infeasible", data["message"]
    return data, "solver_failure", data["message"]


#: the point status of each not-ok status word of ``simulate`` and ``limits``
_SUBCOMMAND_POINT_STATUS = {
    "liftoff": "infeasible",
    "zeno": "solver_failure",
    "stalled": "solver_failure",
    "not_steady": "solver_failure",
    "no_motion": "infeasible",
    "past_liftoff": "infeasible",
    "tipping": "infeasible",
}


def _status_of(data: dict[str, Any]) -> tuple[dict[str, Any], str, str]:
    """``data`` (a ``simulate`` or ``limits`` JSON) with its point status and message,
    as :func:`_periodic` maps the periodic result's status."""
    word, message = data["status"], data["message"]
    if word == "ok":
        return data, "ok", message
    return data, _SUBCOMMAND_POINT_STATUS[word], f"{word}: {message}"


def compute_outputs(
    case: Case, compute: str, critical: bool = False, warm: Warm | None = None
) -> tuple[dict[str, Any], str, str]:
    """The subcommand JSON of ``compute`` at ``case``, with a status and a message.

    ``warm`` (periodic only): the model carried along a group of points.
    """
    if compute == "limits":
        return _status_of(limits(case).to_dict())
    if compute == "periodic":
        return _periodic(case, critical, warm)
    if compute == "simulate":
        return _status_of(simulation_json(simulate(case)))
    if compute == "optimise":
        return _optimise(case)
    raise ValueError(f"unknown compute {compute!r}")


def evaluate_point(case: Case, point: Point, warm: Warm | None = None) -> dict[str, Any]:
    """The record of one point: a pure function of the base case and the point.

    ``warm``: the state of the group this point is solved in (:func:`evaluate_group`);
    None solves the point on its own (cold).

    Returns ``{"index", "values", "outputs", "status", "message", "wall_time"}`` with
    plain JSON types (``outputs`` the subcommand's JSON, None on an exception).  Never
    raises for a bad point: invalid values are ``bad_input``, model input errors too,
    anything else the models raise is ``solver_failure``.
    """
    start = time.perf_counter()
    outputs: dict[str, Any] | None = None
    try:
        here = replace_dotted(case, dict(point.values))
    except (ParameterError, TypeError, ValueError) as exc:
        status, message = "bad_input", _describe(exc)
    else:
        try:
            outputs, status, message = compute_outputs(
                here, point.compute, point.critical_stiffness, warm
            )
        except (ParameterError, ValueError) as exc:
            status, message = "bad_input", _describe(exc)
        except Exception as exc:  # a failing point is a result, never the end of a study
            status, message = "solver_failure", _describe(exc)
    return {
        "index": point.index,
        "values": dict(point.values),
        "outputs": None if outputs is None else jsonable(outputs),
        "status": status,
        "message": message,
        "wall_time": time.perf_counter() - start,
    }


def _describe(exc: BaseException) -> str:
    if isinstance(exc, ParameterError):
        return f"{exc.key}: {exc.reason}"
    return f"{type(exc).__name__}: {exc}".replace("\n", " ")


def evaluate_group(case: Case, points: Sequence[Point]) -> list[dict[str, Any]]:
    """The records of a group of points solved in order, warm along it.

    A pure function of the base case and the group (one task for a worker): the first
    point is solved cold, each next one from the model its predecessor left (periodic
    points that differ only in k, b or ω; any other change starts cold again).
    """
    warm = Warm() if len(points) > 1 else None
    if warm is not None:
        fixed: dict[str, set[float]] = {}
        for p in points:
            for key, value in p.values:
                if key not in WARM_KEYS:
                    fixed.setdefault(key, set()).add(value)
        warm.one_frame = all(len(v) == 1 for v in fixed.values())
    return [evaluate_point(case, p, warm) for p in points]
