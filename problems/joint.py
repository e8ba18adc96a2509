"""Joint design of the manipulator and its base in one problem (docs/model.md §5, §7).

The compliance problem (:mod:`problems.compliance`) chooses k, b, ω and the base sizing
(:mod:`problems.base_sizing`) then builds a base of that k.  Here the stiffness is not
a free number but the base's: one CasADi Opti problem (IPOPT) per sheet gauge t, built
in labelled blocks:

- **variables**: base free length L [m] and width w [m] (log scale; a dimension given
  in ``[base]`` is fixed), damping b [N·s/m] (log scale) and speed ω [rad/s]; the
  needle (``base.needle_length``, ``base.needle_diameter``) is fixed;
- **stiffness** (``models.beam``): k = 1 / (1/k_base + 1/k_n) with
  k_base = E w t³ / (4 L³) (TRO 2008 eq. 35) and k_n = E_n A_n / L_n;
- **model**: the exact periodic orbit ``SteadyStateModel.function(k, b, ω)``; the peak
  force is F_max = min F_c + ripple;
- **compliance constraints** (the rows of :mod:`problems.requirements`, as in
  :mod:`problems.compliance`): mean force in its band, non-detachment, τ <= τ_max, k
  within ``bounds.stiffness``, ω in the speed window, b within its bounds;
- **base constraints** (as in :mod:`problems.base_sizing`): root stress
  6 F_max L / (w t²) <= fatigue limit / safety factor; first bending frequency
  (Rayleigh) ω_1 >= frequency_factor · ω, written k_base >= (ff ω)² (m_n + 33/140 ρ L w t);
  needle buckling P_cr >= buckling_factor · F_max; L, w bounds;
- **objective**: ripple / F* (peak-to-peak, or RMS with ``requirements.objective``)
  + ``mass_weight`` · m / m_ref (m = ρ L w t + m_n; the mass
  term only picks among designs of equal ripple: ripple is lexicographically first).

It starts from the compliance optimum and the base-sizing result (per gauge: the
sequential L, w; the three lightest feasible gauges of the sequential sizing are
tried).  Like the compliance problem, each IPOPT solve is boxed to a trust region and
the result re-validated by ``SteadyStateModel.solve`` (mode-sequence detection).

:func:`pareto_front` maps the minimum ripple against τ_max with the joint problem.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field, replace
from typing import Any

import casadi as ca
import numpy as np

from centripush.models import beam
from centripush.models.materials import MATERIALS
from centripush.models.parameters import Case
from centripush.models.periodic import steady_state_function
from centripush.models.status import ResultStatus
from centripush.problems.base_sizing import (
    DEFAULT_LENGTH_BOUNDS,
    DEFAULT_WIDTH_BOUNDS,
    TIE_RTOL,
    size_base,
    size_base_for,
)
from centripush.problems.compliance import (
    ComplianceResult,
    optimise_compliance,
    solve_safely,
    speed_for_force,
    speed_window,
)
from centripush.problems.requirements import (
    Requirement,
    Sense,
    bound_rows,
    metric_rows,
    optimiser_tolerance,
    performance_rows,
    speed_rows,
    tipping_rows,
)
from centripush.problems.trust_region import (
    WARM_START,
    Trial,
    constrain,
    ipopt_options,
    log_move,
    refine,
    run_ipopt,
    trust_log,
    trust_speed,
)

__all__ = [
    "BACKOFF",
    "BASE_CHECKS",
    "CHECK_TOL",
    "GAUGES_TRIED",
    "MASS_WEIGHT",
    "JointConstraint",
    "JointResult",
    "JointStatus",
    "optimise_joint",
    "pareto_front",
]

#: weight of the mass term (relative to ripple / target); small, so ripple comes first
MASS_WEIGHT = 1e-4
#: number of sequentially feasible gauges (lightest first) tried by the joint problem
GAUGES_TRIED = 3
#: relative violation accepted when checking a solution (IPOPT's tolerance is far below)
CHECK_TOL = 1e-6
#: the rows of :func:`_checks` that the built base's hardware check repeats strictly
#: (``design.reporting.hardware``: every margin >= 0)
BASE_CHECKS = ("root_stress", "frequency", "buckling")
#: relative back-off of the base constraints inside the NLP, so that the returned base
#: passes the strict checks of ``design.reporting.hardware`` despite IPOPT's 1e-9 tolerance
BACKOFF = 1e-6


@dataclass(frozen=True)
class JointConstraint:
    """One constraint of the joint problem at the returned design."""

    name: str
    value: float  # the constrained quantity, SI
    bound: float  # its limit, SI
    sense: str  # "<=" or ">="
    margin: float  # slack in the quantity's unit (>= 0 when met; problems.requirements)
    relative_margin: float  # margin / |bound| (/ |value| where the bound is 0)
    multiplier: float  # |dual| of the scaled constraint (objective units per unit)
    active: bool


class JointStatus(ResultStatus):
    """Outcome of :func:`optimise_joint` (and of each gauge in ``JointResult.gauges``)."""

    OPTIMAL = "optimal", True, "a joint design of least ripple (then mass) meets every constraint"
    INFEASIBLE = (
        "infeasible",
        False,
        "no joint design: the compliance problem is infeasible or no gauge gives a base",
    )
    FAILED = "failed", False, "no gauge converged to a feasible joint design"


@dataclass(frozen=True)
class JointResult:
    """Outcome of :func:`optimise_joint`; no design or prediction unless ``ok``."""

    status: JointStatus
    message: str
    design: dict[str, float]  # stiffness, damping, speed, base_length, base_width,
    #  base_thickness, needle_length (N/m, N·s/m, rad/s, m, m, m, m)
    predicted: Any = None  # models.periodic.PeriodicResult at the design
    base_mass: float | None = None  # kg, ρ L w t + needle
    material: str | None = None
    sequential_ripple: float | None = None  # N, the compliance optimum's objective ripple
    constraints: tuple[JointConstraint, ...] = ()
    #: per gauge tried: (t [m], status, objective [N] when optimal)
    gauges: tuple[tuple[float, JointStatus, float | None], ...] = ()
    diagnostics: dict[str, Any] = field(default_factory=dict)

    @property
    def ok(self) -> bool:
        """True for an optimal joint design."""
        return self.status.ok

    def to_dict(self) -> dict[str, Any]:
        """JSON types (docs/json.md, ``optimise``, ``joint``): status, message, design,
        ripple [N] (peak to peak, None unless optimal), sequential_ripple [N], base_mass
        [kg]."""
        return {
            "status": self.status.value,
            "message": self.message,
            "design": dict(self.design),
            "ripple": None if self.predicted is None else self.predicted.ripple,
            "sequential_ripple": self.sequential_ripple,
            "base_mass": self.base_mass,
        }


@dataclass
class _Setup:
    case: Case
    target: float  # N
    tol: float  # relative band held by the optimiser
    tau_max: float | None  # s
    k_bounds: tuple[float, float] | None  # N/m
    b_bounds: tuple[float, float]  # N·s/m
    w_bounds: tuple[float, float]  # rad/s
    L_bounds: tuple[float, float]  # m
    w_dim_bounds: tuple[float, float]  # m (the sheet's width)
    E: float  # Pa, base
    rho: float  # kg/m³, base
    k_n: float  # N/m, needle axial stiffness
    m_n: float  # kg, needle mass
    p_cr: float  # N, needle buckling load
    stress_limit: float  # Pa
    ff: float  # –, frequency factor
    bf: float  # –, buckling factor


def _setup(case: Case) -> _Setup:
    base = case.base
    assert base is not None
    req = case.requirements
    assert req.mean_force is not None
    mat = MATERIALS[base.material]
    needle = MATERIALS[base.needle_material]
    window = speed_window(case)
    bounds = case.bounds

    def dim(value: float | None, bound: Any, default: tuple[float, float]) -> tuple[float, float]:
        if value is not None:
            return (value, value)
        return (float(bound[0]), float(bound[1])) if bound is not None else default

    b_bounds = bounds.damping or (case.manipulator.damping, case.manipulator.damping)
    return _Setup(
        case=case,
        target=req.mean_force,
        tol=optimiser_tolerance(req),
        tau_max=req.time_constant_max,
        k_bounds=bounds.stiffness,
        b_bounds=(max(b_bounds[0], 1e-9), b_bounds[1]),
        w_bounds=(window.low, window.high),
        L_bounds=dim(base.length, bounds.base_length, DEFAULT_LENGTH_BOUNDS),
        w_dim_bounds=dim(base.width, bounds.base_width, DEFAULT_WIDTH_BOUNDS),
        E=mat.youngs_modulus,
        rho=mat.density,
        k_n=float(
            beam.needle_axial_stiffness(
                needle.youngs_modulus, base.needle_diameter, base.needle_length
            )
        ),
        m_n=float(beam.needle_mass(needle.density, base.needle_diameter, base.needle_length)),
        p_cr=float(
            beam.needle_buckling_load(
                needle.youngs_modulus, base.needle_diameter, base.needle_length
            )
        ),
        stress_limit=mat.fatigue_limit / base.safety_factor,
        ff=base.frequency_factor,
        bf=base.buckling_factor,
    )


def _stiffness(s: _Setup, L: Any, w: Any, t: float) -> tuple[Any, Any]:
    k_base = beam.base_stiffness(s.E, w, t, L)
    return k_base, beam.series_stiffness(k_base, s.k_n)


def _effective_mass(s: _Setup, L: Any, w: Any, t: float) -> Any:
    """m_n + 33/140 ρ L w t [kg]: the Rayleigh tip mass of the first bending mode."""
    return s.m_n + beam.RAYLEIGH_MASS_FRACTION * beam.base_mass(s.rho, w, t, L)


def _mass(s: _Setup, L: Any, w: Any, t: float) -> Any:
    return beam.base_mass(s.rho, w, t, L) + s.m_n


def _checks(
    s: _Setup, L: float, w: float, t: float, b: float, omega: float, res: Any
) -> list[Requirement]:
    """Every constraint at a validated design, as requirement rows."""
    _, k = _stiffness(s, L, w, t)
    fmax = float(res.max_force)
    rows = metric_rows(
        s.case.requirements, res, time_constant=res.time_constant, tolerance=s.tol,
        time_constant_below=res.time_constant_below,
    )  # fmt: skip
    rows += tipping_rows(s.case, speed=omega, min_force=float(res.min_force), max_force=fmax)
    if s.k_bounds is not None:
        rows += bound_rows("stiffness", float(k), *s.k_bounds, "N/m")
    omega_1 = beam.first_bending_frequency(s.E, s.rho, w, t, L, s.m_n)
    rows += [
        _row("root_stress", float(beam.root_bending_stress(fmax, L, w, t)), s.stress_limit,
             "<=", "Pa"),
        _row("frequency", float(omega_1), s.ff * omega, ">=", "rad/s"),
        _row("buckling", s.p_cr, s.bf * fmax, ">=", "N"),
        *speed_rows(omega, *s.w_bounds),
        *bound_rows("damping", b, *s.b_bounds, "N·s/m"),
        *bound_rows("length", L, *s.L_bounds, "m"),
        *bound_rows("width", w, *s.w_dim_bounds, "m"),
    ]  # fmt: skip
    return rows


def _row(name: str, value: float, bound: float, sense: Sense, unit: str) -> Requirement:
    """A base requirement, scaled by its bound."""
    return Requirement(name, value, bound, sense, unit, max(abs(bound), 1e-12))


def _violation(rows: list[Requirement]) -> float:
    """The worst scaled violation of the rows (0 when all are met)."""
    return max((r.violation() for r in rows), default=0.0)


@dataclass
class _Point:
    L: float
    w: float
    b: float
    omega: float
    res: Any
    feasible: bool
    objective: float
    violation: float


def _objective(s: _Setup, res: Any) -> float:
    """The minimised ripple of a solved orbit [N]: peak-to-peak or RMS (requirements)."""
    return float(getattr(res, s.case.requirements.objective))


def _assess(s: _Setup, model: Any, t: float, L: float, w: float, b: float, omega: float) -> _Point:
    _, k = _stiffness(s, L, w, t)
    res = solve_safely(model, float(k), b, omega)
    if res.status != "ok":
        return _Point(L, w, b, omega, res, False, math.inf, math.inf)
    viol = _violation(_checks(s, L, w, t, b, omega, res))
    obj = _objective(s, res) / s.target + MASS_WEIGHT * float(_mass(s, L, w, t)) / s.m_n
    return _Point(L, w, b, omega, res, viol <= CHECK_TOL, obj, viol)


def _ipopt(
    s: _Setup, model: Any, t: float, start: _Point, trust: float
) -> tuple[dict[str, float], dict[str, float], str]:
    """One trust-region IPOPT solve for gauge ``t`` from ``start``."""
    opti = ca.Opti()
    # -- variables ---------------------------------------------------------------------
    lL, lw, lb, om = opti.variable(), opti.variable(), opti.variable(), opti.variable()
    L, w, b = ca.exp(lL), ca.exp(lw), ca.exp(lb)
    opti.set_initial(lL, math.log(start.L))
    opti.set_initial(lw, math.log(start.w))
    opti.set_initial(lb, math.log(start.b))
    opti.set_initial(om, start.omega)
    # -- stiffness and model -------------------------------------------------------------
    k_base, k = _stiffness(s, L, w, t)
    mean_force, ripple, min_force, min_compression, tau, rms = model.function(k, b, om)
    fmax = min_force + ripple
    # -- constraints ---------------------------------------------------------------------
    req = s.case.requirements
    rows = performance_rows(
        req,
        mean_force=mean_force,
        min_force=min_force,
        min_compression=min_compression,
        time_constant=tau,
        tolerance=s.tol,
    )
    rows += tipping_rows(s.case, speed=om, min_force=min_force, max_force=fmax)
    named: dict[str, Any] = {r.name: r.constraint() for r in rows}
    named.update({
        "root_stress": beam.root_bending_stress(fmax, L, w, t) / s.stress_limit <= 1.0 - BACKOFF,
        "frequency": k_base / ((s.ff * om) ** 2 * _effective_mass(s, L, w, t)) >= 1.0 + BACKOFF,
        "buckling": s.bf * fmax / s.p_cr <= 1.0 - BACKOFF,
    })  # fmt: skip
    if s.k_bounds is not None:
        named["stiffness_bounds"] = opti.bounded(
            math.log(s.k_bounds[0]), ca.log(k), math.log(s.k_bounds[1])
        )
    for c in named.values():
        opti.subject_to(c)

    def box(var: Any, lo: float, hi: float, centre: float, log: bool) -> None:
        a, z = trust_log(centre, lo, hi, trust) if log else trust_speed(centre, lo, hi, trust)
        if log:
            lo, hi, a, z = (math.log(v) for v in (lo, hi, a, z))
        if hi - lo <= 1e-12 * max(1.0, abs(hi)):
            a = z = lo  # a fixed dimension
        constrain(opti, var, a, z)

    box(lL, *s.L_bounds, start.L, True)
    box(lw, *s.w_dim_bounds, start.w, True)
    box(lb, *s.b_bounds, start.b, True)
    box(om, *s.w_bounds, start.omega, False)
    # -- objective -----------------------------------------------------------------------
    chosen = rms if s.case.requirements.objective == "rms_ripple" else ripple
    opti.minimize(chosen / s.target + MASS_WEIGHT * _mass(s, L, w, t) / s.m_n)
    run = run_ipopt(opti, ipopt_options(**WARM_START), om)
    if isinstance(run, str):  # failed before a first iterate
        return {"L": start.L, "w": start.w, "b": start.b, "omega": start.omega}, {}, run
    value, stats = run
    status = f"{stats.get('return_status')} ({stats.get('iter_count')} it)"
    design = {
        "L": math.exp(float(value(lL))),
        "w": math.exp(float(value(lw))),
        "b": math.exp(float(value(lb))),
        "omega": float(value(om)),
    }
    duals: dict[str, float] = {}
    for name, c in named.items():
        try:
            duals[name] = float(np.max(np.abs(np.atleast_1d(value(opti.dual(c))))))
        except RuntimeError:  # pragma: no cover - dual unavailable after a failure
            duals[name] = math.nan
    return design, duals, status


def _solve_gauge(
    s: _Setup, model: Any, t: float, start: _Point, max_steps: int, trust: float
) -> tuple[_Point, dict[str, float], list[str]]:
    """Trust-region IPOPT steps for gauge ``t`` (problems.trust_region).  A converged
    step that changes the objective by at most 1e-7 of it, or one accepted well inside
    the box, is a local optimum."""

    def step(current: _Point, trust: float) -> Trial[_Point]:
        d, step_duals, status = _ipopt(s, model, t, current, trust)
        cand = _assess(s, model, t, d["L"], d["w"], d["b"], d["omega"])
        return Trial(cand, status, step_duals)

    def succeeded(trial: Trial[_Point]) -> bool:
        return trial.status.startswith("Solve_Succeeded")

    def settled(trial: Trial[_Point], current: _Point) -> bool:
        cand = trial.candidate
        return (
            current.feasible
            and cand.feasible
            and succeeded(trial)
            and abs(cand.objective - current.objective) <= 1e-7 * current.objective
        )

    def done(trial: Trial[_Point], previous: _Point, trust: float) -> bool:
        c = trial.candidate
        moved = max(
            log_move([(c.L, previous.L), (c.w, previous.w), (c.b, previous.b)]),
            log_move([(c.omega, previous.omega)]) * 10.0,
        )
        return c.feasible and moved < 0.9 * trust and succeeded(trial)

    out = refine(start, step, done=done, settled=settled, max_steps=max_steps, trust=trust)
    duals = out.accepted.info if out.accepted is not None else {}
    return out.point, duals, out.statuses


def optimise_joint(
    case: Case,
    *,
    compliance: ComplianceResult | None = None,
    base: Any | None = None,
    model: Any | None = None,
    max_steps: int = 6,
    trust: float = 0.4,
    gauges_tried: int = GAUGES_TRIED,
) -> JointResult:
    """k, b, ω and the base dimensions in one problem (module docstring).

    Parameters
    ----------
    case
        A case with ``[base]`` and ``requirements.mean_force``.
    compliance, base
        The sequential results to start from (computed when not given):
        ``optimise_compliance(case)`` and ``problems.base_sizing.size_base`` at its k.
    model
        The case's ``SteadyStateModel`` to reuse.
    max_steps, trust
        Trust-region steps at most, and the box half-width in log L, log w, log b
        (a tenth of it, relative, in ω).
    gauges_tried
        How many of the sequentially feasible gauges (lightest first) to solve.
    """
    started = time.perf_counter()
    if case.base is None:
        raise ValueError("optimise_joint needs a case with [base]")
    if model is None:
        model = steady_state_function(case)
    if compliance is None:
        compliance = optimise_compliance(case, model=model)
    if not compliance.ok:
        return JointResult(
            JointStatus.INFEASIBLE,
            f"the compliance problem is {compliance.status}: {compliance.message}",
            {},
        )
    d = compliance.design
    if base is None:
        base = size_base_for(case, compliance)
        assert base is not None  # the case has a [base] table and the compliance is ok
    s = _setup(case)
    start_note = "sequential base (exact k)"
    gauges = _feasible_gauges(base, gauges_tried)
    if not gauges and s.k_bounds is not None:
        # no base of exactly the compliance k: start from the lightest bases with k in
        # [k*, k_max] (size_base with a band), their speed re-solved for the force
        band = size_base(
            case.base,
            case.bounds,
            (d["stiffness"], s.k_bounds[1]),
            peak_force=float(compliance.predicted.max_force),
            speed=d["speed"],
        )
        gauges = _feasible_gauges(band, gauges_tried)
        start_note = "sequential base infeasible at k*: band-sized bases in [k*, k_max]"
    if not gauges:
        return JointResult(
            JointStatus.INFEASIBLE,
            f"no sheet gauge gives a feasible base at or above the compliance optimum's k: "
            f"{base.message}",
            {},
            sequential_ripple=_objective(s, compliance.predicted),
        )
    solve_safely(model, d["stiffness"], d["damping"], d["speed"])  # structure at the start
    results = []
    table: list[tuple[float, JointStatus, float | None]] = []
    for g in gauges:
        assert g.length is not None and g.width is not None
        omega = d["speed"]
        _, k0 = _stiffness(s, g.length, g.width, g.thickness)
        if abs(float(k0) / d["stiffness"] - 1.0) > 1e-6:
            omega, _, _ = speed_for_force(
                model, float(k0), d["damping"], s.target, speed_window(case), omega
            )
        start = _assess(s, model, g.thickness, g.length, g.width, d["damping"], omega)
        if not math.isfinite(start.violation):
            table.append((g.thickness, JointStatus.FAILED, None))
            continue
        point, duals, statuses = _solve_gauge(s, model, g.thickness, start, max_steps, trust)
        table.append(
            (g.thickness, JointStatus.OPTIMAL if point.feasible else JointStatus.INFEASIBLE,
             _objective(s, point.res) if point.feasible else None)
        )  # fmt: skip
        if point.feasible:
            results.append((g.thickness, point, duals, statuses))
    if not results:
        return JointResult(
            JointStatus.FAILED,
            "no gauge converged to a feasible joint design",
            {},
            sequential_ripple=_objective(s, compliance.predicted),
            gauges=tuple(table),
        )
    # lexicographic: least ripple (to 1e-6 relative), then least mass (to TIE_RTOL), then
    # a base that passes its checks strictly, then the thinnest sheet: with the stress and
    # stiffness limits both active every gauge has the same mass (problems.base_sizing,
    # TIE_RTOL), and the rounding of a solve must not choose between them
    least = min(_objective(s, r[1].res) for r in results)
    close = [r for r in results if _objective(s, r[1].res) <= least * (1 + 1e-6)]
    masses = [float(_mass(s, r[1].L, r[1].w, r[0])) for r in close]
    lightest = min(masses)
    ties = [r for r, m in zip(close, masses, strict=True) if m <= lightest * (1 + TIE_RTOL)]

    def strict(r: tuple[float, _Point, Any, Any]) -> bool:
        t, q = r[0], r[1]
        rows = _checks(s, q.L, q.w, t, q.b, q.omega, q.res)
        return all(row.margin >= 0.0 for row in rows if row.name in BASE_CHECKS)

    t, point, duals, statuses = min(ties, key=lambda r: (not strict(r), r[0]))
    solve_safely(model, *_kbw(s, point, t))  # leave the model at the returned design
    _, k = _stiffness(s, point.L, point.w, t)
    rows = []
    for row in _checks(s, point.L, point.w, t, point.b, point.omega, point.res):
        rel = row.relative_margin
        key = "stiffness_bounds" if row.name.startswith("stiffness_") else row.name
        mult = duals.get(key, 0.0) if row.name not in ("speed_min", "speed_max") else 0.0
        rows.append(
            JointConstraint(
                row.name, float(row.value), row.bound, row.sense, float(row.margin), rel,
                mult if rel < 1e-5 else 0.0, rel < 1e-5,
            )
        )  # fmt: skip
    assert case.base is not None
    design = {
        "stiffness": float(k),
        "damping": point.b,
        "speed": point.omega,
        "base_length": point.L,
        "base_width": point.w,
        "base_thickness": t,
        "needle_length": case.base.needle_length,
    }
    active = [c.name for c in rows if c.active]
    seq = _objective(s, compliance.predicted)
    label = s.case.requirements.objective_label
    return JointResult(
        status=JointStatus.OPTIMAL,
        message=(
            f"joint optimum: {label} {_objective(s, point.res) * 1e3:.4g} mN "
            f"({100 * (_objective(s, point.res) / seq - 1):+.3f} % against the sequential "
            "design); "
            f"active: {', '.join(active) or 'none'}"
        ),
        design=design,
        predicted=point.res,
        base_mass=float(_mass(s, point.L, point.w, t)),
        material=case.base.material,
        sequential_ripple=seq,
        constraints=tuple(rows),
        gauges=tuple(table),
        diagnostics={
            "ipopt": statuses,
            "start": start_note,
            "wall_time": time.perf_counter() - started,
        },
    )


def _feasible_gauges(base: Any, count: int) -> list[Any]:
    """The ``count`` lightest gauges of a base-sizing result that have a design, gauges
    of equal mass (to :data:`~centripush.problems.base_sizing.TIE_RTOL`) thinnest first,
    as the base sizing keeps its gauge (their order must not follow solver noise)."""
    left = [g for g in base.gauges if g.status == "optimal" and g.length is not None]
    left = [g for g in left if g.objective is not None]
    ordered: list[Any] = []
    while left and len(ordered) < count:
        least = min(g.objective for g in left)
        group = sorted((g for g in left if g.objective <= least * (1 + TIE_RTOL)),
                       key=lambda g: g.thickness)  # fmt: skip
        ordered += group
        left = [g for g in left if g not in group]
    return ordered[:count]


def _kbw(s: _Setup, point: _Point, t: float) -> tuple[float, float, float]:
    _, k = _stiffness(s, point.L, point.w, t)
    return float(k), point.b, point.omega


def pareto_front(
    case: Case, taus: Any, *, model: Any | None = None, gauges_tried: int = 1
) -> list[tuple[float, ComplianceResult, JointResult | None]]:
    """Minimum ripple against τ_max: per τ_max the compliance optimum and, with
    ``[base]``, the joint optimum (the other requirements as given; the joint problem
    tries the ``gauges_tried`` lightest gauges of the sequential sizing)."""
    if model is None:
        model = steady_state_function(case)
    out: list[tuple[float, ComplianceResult, JointResult | None]] = []
    for tau in taus:
        c = replace(case, requirements=replace(case.requirements, time_constant_max=float(tau)))
        comp = optimise_compliance(c, model=model)
        joint = (
            optimise_joint(c, compliance=comp, model=model, gauges_tried=gauges_tried)
            if comp.ok and case.base is not None
            else None
        )
        out.append((float(tau), comp, joint))
    return out
