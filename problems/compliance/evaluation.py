"""A design point of the compliance problem: its variables, its periodic solve, its
requirement rows, violation and objective.

The rows (:func:`orbit_rows` on a solved orbit, :func:`model_rows` on the CasADi model's
outputs) are the one builder of a design's rows used by the compliance, robust and yield
checks; :func:`evaluate` scores one design (scaled violation, ripple) as the scan and the
trust-region steps rank it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from centripush.models.parameters import Case, replace_dotted
from centripush.problems.compliance.window import SpeedWindow, speed_window
from centripush.problems.requirements import (
    Requirement,
    Value,
    bound_rows,
    metric_rows,
    optimiser_tolerance,
    performance_rows,
    speed_rows,
    tipping_rows,
)

__all__ = [
    "FEASIBILITY_TOLERANCE",
    "NO_ORBIT",
    "UNITS",
    "VARIABLES",
    "Evaluation",
    "NoOrbit",
    "assess",
    "evaluate",
    "free_bounds",
    "metric_value",
    "model_rows",
    "orbit_rows",
    "solve_safely",
    "variable_rows",
    "with_design",
]

#: names of the design variables, their case keys and bound names
VARIABLES = (
    ("stiffness", "manipulator.stiffness"),
    ("damping", "manipulator.damping"),
    ("speed", "actuator.speed"),
)


#: scaled constraint violation accepted as feasible (IPOPT's own tolerance is 1e-8)
FEASIBILITY_TOLERANCE = 1e-6

#: SI units of the design variables
UNITS = {"stiffness": "N/m", "damping": "N·s/m", "speed": "rad/s"}


def free_bounds(case: Case) -> dict[str, tuple[float, float] | None]:
    """The ``[bounds]`` entry of every design variable: (low, high) where it is free,
    None where it is fixed at the case's value."""
    return {name: getattr(case.bounds, name) for name, _ in VARIABLES}


def with_design(case: Case, design: dict[str, float]) -> Case:
    """The case with the design's stiffness, damping and speed (keys of :data:`VARIABLES`)."""
    return replace_dotted(case, {key: design[name] for name, key in VARIABLES})


def metric_value(result: Any, name: str) -> float:
    """The metric ``name`` of a periodic result as a float (NaN where it is None)."""
    v = getattr(result, name)
    return math.nan if v is None else float(v)


@dataclass(frozen=True)
class NoOrbit:
    """Stand-in result where no admissible periodic orbit was found."""

    status: str = "failed"
    message: str = "no admissible periodic orbit in the speed window"


#: the result of a design where no orbit was sought (the scan gave up on the platform)
NO_ORBIT = NoOrbit()


@dataclass
class Evaluation:
    """One design scored: its periodic result, feasibility and scaled violation (>= 0),
    and its objective."""

    design: dict[str, float]
    result: Any
    feasible: bool
    violation: float
    ripple: float  # N, the objective: peak-to-peak or RMS ripple (requirements.objective)

    @property
    def objective(self) -> float:
        """The minimised ripple [N] (the trust-region driver ranks points by it)."""
        return self.ripple


def evaluate(model: Any, case: Case, design: dict[str, float]) -> Evaluation:
    """Periodic solve at one design and its constraint violation (scaled, >= 0)."""
    res = solve_safely(model, design["stiffness"], design["damping"], design["speed"])
    return assess(case, design, res)


def solve_safely(model: Any, k: float, b: float, omega: float) -> Any:
    """``model.solve(k, b, omega)``, with a CasADi evaluation failure (a NaN inside the
    switching equations far from any admissible orbit) reported as a failed result."""
    try:
        return model.solve(k, b, omega)
    except RuntimeError as exc:
        return NoOrbit(message=f"periodic model evaluation failed: {str(exc).splitlines()[0]}")


def assess(case: Case, design: dict[str, float], res: Any) -> Evaluation:
    """Constraint violation (scaled, >= 0) and ripple of a solved periodic orbit."""
    req = case.requirements
    if res.status != "ok":
        return Evaluation(design, res, False, math.inf, math.inf)
    viol = sum(r.violation() for r in orbit_rows(case, res, design["speed"]))
    viol += _bound_violation(case, design)
    objective = metric_value(res, req.objective)  # "ripple" or "rms_ripple"
    return Evaluation(design, res, viol <= FEASIBILITY_TOLERANCE, viol, objective)


def orbit_rows(
    case: Case, res: Any, speed: float, tolerance: float | None = None
) -> list[Requirement]:
    """The requirement rows of a solved orbit at ``speed`` [rad/s]: the metric rows in the
    band ``tolerance`` (default: the optimiser's band), and the support loads with the
    orbit's force range (with support geometry).  The one builder of a design's rows used
    by the compliance, robust and yield checks."""
    req = case.requirements
    band = optimiser_tolerance(req) if tolerance is None else tolerance
    rows = metric_rows(
        req, res, time_constant=res.time_constant, tolerance=band,
        time_constant_below=res.time_constant_below,
    )  # fmt: skip
    return rows + tipping_rows(
        case, speed=speed, min_force=float(res.min_force), max_force=float(res.max_force)
    )


def model_rows(
    case: Case,
    *,
    speed: Value,
    mean_force: Value,
    min_force: Value,
    max_force: Value,
    min_compression: Value,
    time_constant: Value,
    tolerance: float,
) -> list[Requirement]:
    """The same rows as :func:`orbit_rows` on the periodic model's outputs (CasADi
    expressions for IPOPT, or floats)."""
    rows = performance_rows(
        case.requirements,
        mean_force=mean_force,
        min_force=min_force,
        min_compression=min_compression,
        time_constant=time_constant,
        tolerance=tolerance,
    )
    return rows + tipping_rows(case, speed=speed, min_force=min_force, max_force=max_force)


def variable_rows(case: Case, design: dict[str, float], window: SpeedWindow) -> list[Requirement]:
    """Bounds of the free design variables and the speed window, at ``design``."""
    free = free_bounds(case)
    rows: list[Requirement] = []
    for name, _ in VARIABLES:
        x = design[name]
        if name == "speed":
            rows += speed_rows(x, window.low, window.high)
        elif free[name] is not None:
            lo, hi = free[name]  # type: ignore[misc]
            rows += bound_rows(name, x, lo, hi, UNITS[name])
    return rows


def _bound_violation(case: Case, design: dict[str, float]) -> float:
    """Relative violation of the design-variable bounds and of the speed window."""
    rows = variable_rows(case, design, speed_window(case))
    return sum(r.violation() for r in rows if not math.isnan(r.bound))
