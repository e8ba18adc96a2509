"""The scenarios of a robust design and a shared design scored at them (package
docstring: scenarios, the retuning rule).

:func:`candidate_scenarios` lists the centre and the corners of the scenario box; a
:class:`ScenarioModel` is one scenario's case, periodic model and speed window;
:func:`retune_speed` is the retuning rule; a :class:`RobustPoint` is a shared (k, b)
with one speed per scenario, scored at every scenario (:func:`evaluate_point`).
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass
from typing import Any

from centripush.models.parameters import Case, Uncertainty, replace_dotted
from centripush.models.periodic import SteadyStateModel
from centripush.problems.compliance import (
    FEASIBILITY_TOLERANCE,
    UNITS,
    SpeedWindow,
    speed_for_force,
    speed_window,
)
from centripush.problems.fixed_speed import assess_scenario
from centripush.problems.requirements import Requirement, bound_rows

__all__ = [
    "RETUNE_TOL",
    "RobustPoint",
    "ScenarioModel",
    "build_scenario",
    "candidate_scenarios",
    "common_window",
    "evaluate_point",
    "retune_speed",
    "retune_speeds",
    "robust_mode",
]

#: relative accuracy of the retuning rule's mean force
RETUNE_TOL = 1e-6


def robust_mode(case: Case) -> str:
    """The robust mode of a case with [uncertainty]: ``requirements.robust`` or "retune"."""
    return case.requirements.robust or "retune"


def candidate_scenarios(unc: Uncertainty, scale: float = 1.0) -> list[dict[str, float]]:
    """The centre, then every corner of the scenario box (half-widths times ``scale``)."""
    centre = {v.key: v.centre for v in unc.values}
    ranges = []
    for v in unc.values:
        lo, hi = v.box
        c, h = v.centre, 0.5 * (hi - lo) * scale
        ranges.append((c - h, c + h) if h > 0 else (c,))
    corners = [dict(zip(unc.keys, p, strict=True)) for p in itertools.product(*ranges)]
    return [centre] + [c for c in corners if c != centre]


@dataclass
class ScenarioModel:
    """A scenario's case, model and speed window (mutable: the model is warm)."""

    values: dict[str, float]
    case: Case
    model: SteadyStateModel
    window: SpeedWindow


def build_scenario(
    case: Case, values: dict[str, float], template: SteadyStateModel
) -> ScenarioModel:
    """The scenario of ``case`` at the uncertain ``values`` (dotted case keys), its
    periodic model warmed from ``template`` and its speed window."""
    sc = replace_dotted(case, dict(values))
    return ScenarioModel(dict(values), sc, template.for_case(sc), speed_window(sc))


def retune_speed(
    model: SteadyStateModel,
    k: float,
    b: float,
    target: float,
    window: SpeedWindow,
    guess: float | None = None,
) -> tuple[float, Any, bool]:
    """The retuning rule (package docstring): ``(ω, periodic result, hit)``."""
    return speed_for_force(model, k, b, target, window, guess, rel_tol=RETUNE_TOL)


def _kb_rows(case: Case, k: float, b: float) -> list[Requirement]:
    rows: list[Requirement] = []
    for name, x in (("stiffness", k), ("damping", b)):
        bound = getattr(case.bounds, name)
        if bound is not None:
            rows += bound_rows(name, x, bound[0], bound[1], UNITS[name])
    return rows


@dataclass
class RobustPoint:
    """A shared (k, b) with one speed per scenario, scored at every scenario: each one's
    periodic result, scaled violation, objective [N] and most violated row."""

    k: float
    b: float
    speeds: list[float]
    results: list[Any]
    violations: list[float]
    objectives: list[float]
    worst_rows: list[str | None]
    kb_violation: float
    aim: float = 1.0  # F_aim / F*: the retuning rule's force ("retune" mode)

    @property
    def violation(self) -> float:
        return sum(self.violations) + self.kb_violation

    @property
    def feasible(self) -> bool:
        return self.violation <= FEASIBILITY_TOLERANCE

    @property
    def worst(self) -> float:
        return max(self.objectives)

    @property
    def objective(self) -> float:
        """The worst scenario's ripple [N] (the trust-region driver ranks points by it)."""
        return self.worst


def evaluate_point(
    case: Case,
    scs: list[ScenarioModel],
    k: float,
    b: float,
    speeds: list[float],
    tolerance: float,
    aim: float = 1.0,
) -> RobustPoint:
    """(k, b) at ``speeds`` (one per scenario) scored at every scenario of ``scs`` (rows
    in the band ``tolerance``), with the bounds of k and b."""
    got = [assess_scenario(sc, k, b, w, tolerance) for sc, w in zip(scs, speeds, strict=True)]
    kbv = sum(r.violation() for r in _kb_rows(case, k, b))
    return RobustPoint(
        k,
        b,
        list(speeds),
        [g[0] for g in got],
        [g[1] for g in got],
        [g[2] for g in got],
        [g[3] for g in got],
        kbv,
        aim,
    )


def retune_speeds(
    case: Case, scs: list[ScenarioModel], k: float, b: float, guess: list[float] | None
) -> list[float]:
    """The "retune" scenarios' speeds at (k, b): each by the retuning rule for F*."""
    target = case.requirements.mean_force
    assert target is not None
    out = []
    for i, sc in enumerate(scs):
        w, _, _ = retune_speed(
            sc.model, k, b, target, sc.window, None if guess is None else guess[i]
        )
        out.append(w)
    return out


def common_window(scs: list[ScenarioModel]) -> SpeedWindow:
    """The speeds admissible at every scenario of ``scs`` (the "fixed" mode's window)."""
    low = max(sc.window.low for sc in scs)
    high = min(sc.window.high for sc in scs)
    w0 = scs[0].window
    return SpeedWindow(low=low, high=high, motion_onset=w0.motion_onset, upper_limit=w0.upper_limit)
