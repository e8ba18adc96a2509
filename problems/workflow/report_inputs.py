"""Everything a design report shows that has to be solved or simulated, solved once.

:func:`report_inputs` runs, for one case, every solve the design report of
``design.reporting`` renders: the main job (:func:`~.main_job.design_case`, the planar
:func:`~.main_job.design_planar`) for a case with ``requirements.mean_force``, or the
push of the case as given (:class:`Push`: periodic orbit, hybrid run against a static
object, motion onset) for one without; the nominal Pareto front of ripple against
τ_max (:class:`ParetoFront`, each point's base sized), or for a robust design its
Pareto front (:class:`RobustParetoFront`), its sweep across the first uncertain key
(:class:`RobustSweep`) and each scenario's speed window; and the operating limits
(``models.limits``: free velocity and motion onset from the dynamics) at the case's and
the chosen speed.  The answer,
:class:`ReportInputs`, is frozen; the report's sections read it and compute nothing.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from centripush.models.hybrid import SimulationResult, simulate
from centripush.models.limits import OperatingLimits, limits
from centripush.models.parameters import Case, replace_dotted, require_case
from centripush.models.periodic import PeriodicResult, periodic_orbit, steady_state_function
from centripush.models.planar import PlanarCase
from centripush.models.planar.reduction import one_d_case
from centripush.problems.base_sizing import BaseSizingResult, size_base_for
from centripush.problems.compliance import (
    ComplianceResult,
    SpeedWindow,
    motion_onset_speed,
    solve_safely,
    speed_window,
    with_design,
)
from centripush.problems.joint import JointResult, pareto_front
from centripush.problems.robust import RobustResult, optimise_robust, retune_speed
from centripush.problems.verification import static_push_case
from centripush.problems.workflow.main_job import design_case, design_planar
from centripush.problems.workflow.outcome import DesignOutcome

__all__ = [
    "SWEEP_POINTS",
    "ParetoFront",
    "ParetoPoint",
    "Push",
    "ReportInputs",
    "RobustParetoFront",
    "RobustParetoPoint",
    "RobustSweep",
    "calibrated_case",
    "chosen_case",
    "pareto_of",
    "pareto_taus",
    "platform_onset",
    "push_of",
    "report_inputs",
    "robust_pareto_of",
    "sweep_of",
]

#: points of the sweep of a robust design across its first uncertain key
SWEEP_POINTS = 17


@dataclass(frozen=True)
class Push:
    """The push of a fully specified case: periodic prediction and hybrid run."""

    predicted: PeriodicResult
    simulated: SimulationResult  # static object from first contact, recorded
    onset: float  # rad/s, motion-onset speed of the platform


@dataclass(frozen=True)
class ParetoPoint:
    """One point of the nominal Pareto front: the optimum at one τ_max."""

    time_constant_max: float  # s, the τ_max asked (before the calibration ratio)
    compliance: ComplianceResult
    joint: JointResult | None  # with [base]: the joint optimum at this τ_max
    base: BaseSizingResult | None  # the lightest base of the point's k (None: no [base])


@dataclass(frozen=True)
class ParetoFront:
    """Minimum ripple against τ_max; the point at the required τ_max is the chosen design."""

    points: tuple[ParetoPoint, ...]
    ratio: float  # –, internal τ bound / τ_max of the chosen design (its calibration)


@dataclass(frozen=True)
class RobustParetoPoint:
    """One point of a robust design's Pareto front (not verified but the chosen one)."""

    time_constant_max: float  # s
    robust: RobustResult
    base: BaseSizingResult | None  # the lightest base of the point's shared k


@dataclass(frozen=True)
class RobustParetoFront:
    """Worst-case ripple of the robust optimum against τ_max."""

    points: tuple[RobustParetoPoint, ...]
    ratio: float  # –, the chosen design's τ calibration


@dataclass(frozen=True)
class RobustSweep:
    """A robust design on the periodic model across its first uncertain key (μ where
    uncertain), the other uncertain values at their centre; NaN where no orbit."""

    key: str  # dotted case key swept
    values: tuple[float, ...]  # the key's values, over its box
    mean_force: tuple[float, ...]  # N
    ripple: tuple[float, ...]  # N, peak to peak
    speeds: tuple[float, ...]  # rad/s, retuned (mode "retune") or the design's
    fixed_mean_force: tuple[float, ...]  # N at the centre ω ("retune" only, else empty)


@dataclass(frozen=True)
class ReportInputs:
    """What the design report of ``case`` shows that is solved or simulated."""

    case: Case  # the case reported (for a planar case, its 1-D reduction)
    planar: PlanarCase | None  # the planar case as given, else None
    outcome: DesignOutcome | None  # with requirements.mean_force, else None
    push: Push | None  # without requirements.mean_force, else None
    chosen: Case  # the case at the chosen design; ``case`` itself without one
    onset: float | None  # rad/s; None when the optimisation stopped before its window
    pareto: ParetoFront | None  # a nominal optimal design's front
    robust_pareto: RobustParetoFront | None  # a robust optimal design's front
    robust_sweep: RobustSweep | None  # a robust optimal design's sweep
    limits: OperatingLimits  # the ``limits`` of ``case`` (at the case's ω)
    chosen_limits: OperatingLimits | None  # the ``limits`` of ``chosen``; None without one
    scenario_windows: tuple[SpeedWindow, ...] = ()  # per robust scenario, as given


def platform_onset(case: Case) -> float:
    """Motion-onset speed of the case's platform and motors [rad/s] from the dynamics:
    the optimiser's own (``problems.compliance``), computed once per platform (it does
    not depend on ω, k or b)."""
    return motion_onset_speed(case)


def push_of(case: Case) -> Push:
    """Periodic orbit, a recorded hybrid run against a static object from first contact
    (``problems.verification.static_push_case``) and the motion-onset speed of ``case``."""
    return Push(
        predicted=periodic_orbit(case, derivatives=False),
        simulated=simulate(static_push_case(case), record=True),
        onset=platform_onset(case),
    )


def chosen_case(outcome: DesignOutcome) -> Case:
    """The case at the chosen design (k, b, ω of the optimum, the sized base's
    dimensions); the outcome's case itself when no design was found."""
    case = outcome.case
    if not outcome.compliance.ok:
        return case
    chosen = with_design(case, outcome.compliance.design)
    base = outcome.base
    if base is not None and base.ok and chosen.base is not None:
        chosen = replace(
            chosen,
            base=replace(
                chosen.base,
                length=base.length,
                width=base.width,
                thickness=base.thickness,
                needle_length=base.needle_length or chosen.base.needle_length,
            ),
        )
    return chosen


def calibrated_case(outcome: DesignOutcome) -> Case:
    """The case with the internal requirements the kept design was optimised with.

    The main job calibrates the τ bound (and the force target) by what the simulation
    measured (``problems.workflow.main_job``); the bounds are read back from the kept
    design's constraint report (``time_constant``, ``mean_force_low``), so that a
    re-optimisation of this case reproduces the chosen design.
    """
    case = outcome.case
    req = case.requirements
    by_name = {c.name: c for c in outcome.compliance.constraints}
    changes: dict[str, Any] = {}
    tc = by_name.get("time_constant")
    if tc is not None and req.time_constant_max is not None:
        changes["time_constant_max"] = float(tc.bound)
    low = by_name.get("mean_force_low")
    if low is not None and req.mean_force is not None:
        changes["mean_force"] = float(low.bound) / (1 - req.mean_force_tolerance)
    return replace(case, requirements=replace(req, **changes)) if changes else case


def pareto_taus(base_tau: float) -> np.ndarray:
    """The τ_max of a Pareto front [s]: four, from half to four times ``base_tau``."""
    return np.geomspace(base_tau / 2, base_tau * 4, 4)


def pareto_of(outcome: DesignOutcome) -> ParetoFront:
    """Ripple of the optimum as τ_max varies (the other requirements as given).

    The points are optimised with the chosen design's calibration
    (:func:`calibrated_case`: the internal τ bound is the user's τ_max times the ratio
    the simulation measured); the point at the user's τ_max is the chosen design itself
    (and its base), not a re-solve that could stop elsewhere on the flat optimum.
    Each point's k is given a base (``size_base_for``); with ``[base]`` each point is
    also solved by the joint problem (``problems.joint.pareto_front``).
    """
    case = outcome.case
    res = outcome.compliance
    req = case.requirements
    work = calibrated_case(outcome)
    user_tau = req.time_constant_max
    base_tau = user_tau or (res.predicted.time_constant if res.predicted is not None else 0.3)
    taus = pareto_taus(base_tau)
    ratio = 1.0
    if user_tau is not None and work.requirements.time_constant_max is not None:
        ratio = work.requirements.time_constant_max / user_tau
    model = steady_state_function(case)
    # the point at the required τ_max is the chosen design itself (the optimum of the
    # calibrated problem); the other points are solved
    others = [t for t in taus if user_tau is None or not math.isclose(t, user_tau)]
    solved = {
        t: (comp, joint)
        for t, (_, comp, joint) in zip(
            others, pareto_front(work, np.array(others) * ratio, model=model), strict=True
        )
    }
    points = []
    for tau in taus:
        if tau in solved:
            comp, joint = solved[tau]
            points.append(ParetoPoint(float(tau), comp, joint, size_base_for(case, comp)))
        else:
            points.append(ParetoPoint(float(tau), res, outcome.joint, outcome.base))
    return ParetoFront(points=tuple(points), ratio=ratio)


def robust_pareto_of(outcome: DesignOutcome) -> RobustParetoFront:
    """The worst-case ripple of the robust optimum against τ_max (the other requirements
    and the uncertainty as given).  Each point other than the chosen design is one
    :func:`problems.robust.optimise_robust` (not verified), its τ bound scaled by the
    chosen design's calibration (``diagnostics["time_constant_bound"]`` over τ_max)."""
    r = outcome.robust
    assert r is not None and r.ok
    case = outcome.case
    req = case.requirements
    user_tau = req.time_constant_max
    bound = r.diagnostics.get("time_constant_bound")
    ratio = bound / user_tau if user_tau and bound else 1.0
    base_tau = user_tau or float(r.scenarios[0].predicted.time_constant or 0.3)
    assert case.uncertainty is not None
    centre = replace_dotted(case, {v.key: v.centre for v in case.uncertainty.values})
    model = steady_state_function(centre)
    points = []
    for tau in pareto_taus(base_tau):
        if user_tau is not None and math.isclose(tau, user_tau):
            points.append(RobustParetoPoint(float(tau), r, outcome.base))
            continue
        work = replace(case, requirements=replace(req, time_constant_max=float(tau) * ratio))
        got = optimise_robust(work, with_yield=False, model=model)
        points.append(RobustParetoPoint(float(tau), got, size_base_for(case, got)))
    return RobustParetoFront(points=tuple(points), ratio=ratio)


def sweep_of(outcome: DesignOutcome) -> RobustSweep:
    """F̄, ripple and ω of the robust design across the first uncertain key (μ where
    uncertain): in mode "retune" the speed retuned at each value to the design's force."""
    r = outcome.robust
    assert r is not None and r.ok
    case = outcome.case
    assert case.uncertainty is not None and case.requirements.mean_force is not None
    keys = case.uncertainty.keys
    key = "platform.friction" if "platform.friction" in keys else keys[0]
    unc = next(v for v in case.uncertainty.values if v.key == key)
    centre = {v.key: v.centre for v in case.uncertainty.values}
    lo, hi = unc.box
    xs = np.linspace(lo, hi, SWEEP_POINTS)
    k, b = r.design["stiffness"], r.design["damping"]
    aim = r.retune_force if r.retune_force is not None else case.requirements.mean_force
    model = steady_state_function(replace_dotted(case, {**centre}))
    fbar, ripple, speeds, fixed = [], [], [], []
    w = r.design["speed"]
    for x in xs:
        sc = replace_dotted(case, {**centre, key: float(x)})
        m = model.for_case(sc)
        if r.mode == "retune":
            w, _, _ = retune_speed(m, k, b, aim, speed_window(sc), w)
        res = solve_safely(m, k, b, w)
        if r.mode == "retune":
            at_centre = solve_safely(m, k, b, r.design["speed"])
            fixed.append(float(at_centre.mean_force) if at_centre.ok else math.nan)
        ok = res.status == "ok"
        fbar.append(float(res.mean_force) if ok else math.nan)
        ripple.append(float(res.ripple) if ok else math.nan)
        speeds.append(w)
    return RobustSweep(
        key=key,
        values=tuple(float(x) for x in xs),
        mean_force=tuple(fbar),
        ripple=tuple(ripple),
        speeds=tuple(speeds),
        fixed_mean_force=tuple(fixed),
    )


def report_inputs(
    case: Case | PlanarCase, on_stage: Callable[[str], None] | None = None
) -> ReportInputs:
    """Solve what the design report of ``case`` shows (a planar case: designed on its
    1-D reduction, with the planar push).  ``on_stage(name)`` is told each stage's name
    before it runs (a progress line)."""

    def stage(name: str) -> None:
        if on_stage is not None:
            on_stage(name)

    require_case(case, "case", Case, PlanarCase)
    planar = case if isinstance(case, PlanarCase) else None
    reported = one_d_case(case) if isinstance(case, PlanarCase) else case
    if reported.requirements.mean_force is None:
        stage("push")
        push = push_of(reported)
        stage("limits")
        return ReportInputs(
            case=reported, planar=planar, outcome=None, push=push, chosen=reported,
            onset=push.onset, pareto=None, robust_pareto=None, robust_sweep=None,
            limits=limits(reported), chosen_limits=None,
        )  # fmt: skip
    stage("design")
    outcome = design_planar(planar) if planar is not None else design_case(reported)
    res, r = outcome.compliance, outcome.robust
    window = res.window
    chosen = chosen_case(outcome)
    pareto = robust_pareto = sweep = None
    windows: tuple[SpeedWindow, ...] = ()
    if res.ok and r is not None:
        if r.ok:
            stage("robust sweep")
            sweep = sweep_of(outcome)
            req = outcome.case.requirements
            windows = tuple(speed_window(replace(s.case, requirements=req)) for s in r.scenarios)
            stage("robust Pareto front")
            robust_pareto = robust_pareto_of(outcome)
    elif res.ok:
        stage("Pareto front")
        pareto = pareto_of(outcome)
    stage("limits")
    at = reported if chosen is outcome.case else chosen
    return ReportInputs(
        case=reported,
        planar=planar,
        outcome=outcome,
        push=None,
        chosen=at,
        onset=None if window is None else window.motion_onset,
        pareto=pareto,
        robust_pareto=robust_pareto,
        robust_sweep=sweep,
        limits=limits(reported),
        chosen_limits=None if at is reported else limits(at),
        scenario_windows=windows,
    )
