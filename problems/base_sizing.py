"""Size the aluminium cantilever base for a target stiffness (docs/model.md §5).

A disciplined geometric program (cvxpy, ``problem.solve(gp=True)``), solved once per
standard sheet gauge t (``models.materials.SHEET_GAUGES``, filtered by
``bounds.base_thickness``; a thickness fixed in ``base.thickness`` is the only one
tried) and per needle length; the best feasible solution is kept.

Problem, for one gauge t and one needle length L_n (all quantities SI):

- **variables**: base free length L [m] and width w [m] (``pos=True``); a dimension
  given in ``base`` is fixed (both its bounds equal to it);
- **stiffness**: the manipulator is the base in bending, k_base = E w t³ / (4 L³)
  (TRO 2008 eq. 35, a monomial), in series with the needle, k_n = E_n A_n / L_n.  The
  series stiffness 1 / (1/k_base + 1/k_n) is *not* a monomial, but with L_n fixed the
  target k* maps exactly to a required base stiffness k_req = 1 / (1/k* − 1/k_n), a
  constant, so the target becomes the monomial equality k_base = k_req (a band
  [k_lo, k_hi] becomes two monomial inequalities).  The needle length is therefore not
  a GP variable: when ``bounds.needle_length`` is given it is *enumerated* over
  ``needle_samples`` log-spaced values (both ends included).  Every requirement and the
  objective get worse as L_n grows (k_n falls so k_req rises, the tip mass rises, the
  buckling load falls as 1/L_n²), so the shortest needle wins; the enumeration shows it
  rather than assuming it.  (The alternative, L_n as a GP variable, keeps the lower band
  edge GP-compatible — 4L³/(E w t³) + L_n/(E_n A_n) <= 1/k_lo is a posynomial — but the
  upper edge and an exact target are signomial, so it would not be exact.);
- **root stress** at the peak force F: 6 F L / (w t²) <= fatigue limit / safety factor
  (a monomial inequality);
- **first natural frequency** (Rayleigh, ``models.beam.first_bending_frequency``)
  ω_1 >= frequency_factor · ω, written as the posynomial inequality
  (ff ω)² (m_n + 33/140 ρ L w t) <= k_base, so that the model's massless spring holds;
- **needle buckling**: P_cr = π² E_n I_n / (2 L_n)² >= buckling_factor · F.  It does not
  depend on (L, w): it is checked per needle length before the GP (needle lengths that
  fail it are skipped), so it has no dual;
- **bounds**: L in ``bounds.base_length`` (default [2, 40] mm), w in
  ``bounds.base_width`` (default [1, 20] mm);
- **objective**: ``"mass"``, the moving mass of the manipulator ρ L w t + m_n [kg], or
  ``"footprint"``, the sheet's free area L w [m²].

Duals: cvxpy solves a GP as a convex problem in log space, so the dual value of a
constraint is a log–log sensitivity.  For an inequality (``root_stress``,
``frequency``, ``stiffness_min``/``stiffness_max``, the bounds) it is
λ = −∂ log f* / ∂ log(relaxation) >= 0: relaxing the constraint by 1 % (e.g. a 1 %
higher stress limit) lowers the optimal objective by about λ %.  For the exact target
(``stiffness``, k_base = k_req) it is ν = −∂ log f* / ∂ log k_req: raising the required
base stiffness by 1 % lowers the optimum by ν % (ν < 0: it raises it).  ν > 0 is
typical when the stress limit binds: a stiffer spring at the same stress is lighter
(m = 9 ρ E F² / (σ_a² k_req) with both active).  Duals are zero on inactive
constraints (complementary slackness); ``tests/test_base_sizing.py`` checks both.
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Literal

import cvxpy as cp
import numpy as np

from centripush.models import beam
from centripush.models.display import display_value
from centripush.models.materials import MATERIALS, SHEET_GAUGES, Material
from centripush.models.parameters import Base, Bounds
from centripush.models.status import ResultStatus
from centripush.problems.requirements import Requirement, Sense, bound_rows

if TYPE_CHECKING:
    from centripush.models.parameters import Case

__all__ = [
    "ACTIVE_TOL",
    "DEFAULT_LENGTH_BOUNDS",
    "DEFAULT_NEEDLE_SAMPLES",
    "DEFAULT_WIDTH_BOUNDS",
    "REQUIREMENTS",
    "TIE_RTOL",
    "TRO2008_STATED_STIFFNESS",
    "TRO2008_TABLE_III",
    "BaseAnalysis",
    "BaseSizingResult",
    "BaseSizingStatus",
    "GaugeResult",
    "Objective",
    "Status",
    "analyse_base",
    "size_base",
    "size_base_for",
]

#: default bounds of the base's free length L [m] and width w [m]
DEFAULT_LENGTH_BOUNDS = (2e-3, 40e-3)
DEFAULT_WIDTH_BOUNDS = (1e-3, 20e-3)
#: needle lengths tried when ``bounds.needle_length`` is given
DEFAULT_NEEDLE_SAMPLES = 5
#: relative margin below which a constraint counts as active
ACTIVE_TOL = 1e-5

Objective = Literal["mass", "footprint"]


class BaseSizingStatus(ResultStatus):
    """Outcome of :func:`size_base` (and of each sheet gauge in ``gauges``)."""

    OPTIMAL = "optimal", True, "the lightest (or smallest) base that meets every requirement"
    INFEASIBLE = (
        "infeasible",
        False,
        "no base meets the requirements within the bounds; binding names the requirement",
    )


#: relative difference below which two GP optima are a tie (the thinnest gauge, the
#: shortest needle is kept): well above the solver's accuracy (relative gap ~1e-8 in log
#: space) and far below any mass difference that matters.  Ties are real: with the
#: stress and stiffness limits both active the mass is 9 ρ E F² / (σ_a² k_req) for every
#: gauge, so a tighter tolerance lets solver noise (warm starts of the re-solved
#: parametrised GP) pick the gauge, and the base changes with inputs that cannot matter
TIE_RTOL = 1e-6

Status = Literal["optimal", "infeasible"]  # of one GP solve (cvxpy)

#: the requirements that can be dropped when diagnosing infeasibility
REQUIREMENTS = ("stiffness", "root_stress", "frequency")

#: TRO 2008 Table III base: L = 15 mm, w = 8 mm, t = 100 µm (E = 70 GPa in the paper;
#: Al 5052-H32, E = 70.3 GPa, stands for the unnamed alloy, as in
#: design/cases/tro2008-soft.toml), needle about 300 µm (TRO 2008), 5 mm (ICRA 2007).
TRO2008_TABLE_III = Base(
    material="Al 5052-H32",
    length=15e-3,
    width=8e-3,
    thickness=100e-6,
    needle_material="stainless 304",
    needle_diameter=300e-6,
    needle_length=5e-3,
)
#: the stiffness TRO 2008 Table III states for that base [N/m]
TRO2008_STATED_STIFFNESS = 130.0


# -- results -----------------------------------------------------------------------------
@dataclass(frozen=True)
class GaugeResult:
    """The best design found for one sheet gauge (one row of the per-gauge table)."""

    thickness: float  # m, t
    status: BaseSizingStatus
    needle_length: float | None  # m, L_n of the best design for this gauge
    length: float | None  # m, L
    width: float | None  # m, w
    objective: float | None  # kg ("mass") or m² ("footprint")
    active: tuple[str, ...]  # constraints active at this gauge's optimum
    solver_status: str  # cvxpy status of the best (or last) solve
    solve_time: float  # s, all GP solves of this gauge


@dataclass(frozen=True)
class BaseSizingResult:
    """Outcome of :func:`size_base`; no dimensions or objective unless ``ok``."""

    status: BaseSizingStatus
    message: str
    objective_kind: Objective
    material: str
    needle_material: str
    needle_diameter: float  # m
    thickness: float | None  # m, t (the chosen gauge)
    length: float | None  # m, L
    width: float | None  # m, w
    needle_length: float | None  # m, L_n
    objective: float | None  # kg or m²
    base_stiffness: float | None  # N/m, k_base (eq. 35)
    needle_stiffness: float | None  # N/m, k_n
    assembly_stiffness: float | None  # N/m, k
    target_stiffness: tuple[float, float]  # N/m, [k_lo, k_hi] (equal for an exact target)
    gauges: tuple[GaugeResult, ...]
    duals: dict[str, float] = field(default_factory=dict)  # log–log sensitivities
    #: relative margin of each constraint (slack / |bound|, >= 0 when met; see _evaluate)
    relative_margins: dict[str, float] = field(default_factory=dict)
    active: tuple[str, ...] = ()  # constraints active at the optimum
    binding: tuple[str, ...] = ()  # when infeasible: the requirement(s) to blame
    solve_time: float = 0.0  # s, the whole call

    @property
    def ok(self) -> bool:
        """True for an optimal base."""
        return self.status.ok


@dataclass(frozen=True)
class BaseAnalysis:
    """A fixed base evaluated against the sizing requirements (:func:`analyse_base`)."""

    material: str
    needle_material: str
    length: float  # m, L
    width: float  # m, w
    thickness: float  # m, t
    needle_diameter: float  # m
    needle_length: float  # m, L_n
    base_stiffness: float  # N/m, eq. 35
    needle_stiffness: float  # N/m, E_n A_n / L_n
    assembly_stiffness: float  # N/m, series
    root_stress: float  # Pa, at the peak force
    stress_limit: float  # Pa, fatigue limit / safety factor
    natural_frequency: float  # rad/s, ω_1 (Rayleigh, needle as tip mass)
    frequency_min: float  # rad/s, frequency_factor · ω
    buckling_load: float  # N, P_cr (K = 2)
    buckling_min: float  # N, buckling_factor · peak force
    base_mass: float  # kg
    needle_mass: float  # kg
    relative_margins: dict[str, float]  # relative margins of root_stress, frequency, buckling
    ok: bool  # every margin >= 0


# -- inputs --------------------------------------------------------------------------------
def _material(name: str, key: str) -> Material:
    try:
        return MATERIALS[name]
    except KeyError:
        known = ", ".join(sorted(MATERIALS))
        raise ValueError(f"{key}: unknown material {name!r} (known: {known})") from None


def _target(target_stiffness: float | tuple[float, float]) -> tuple[float, float, bool]:
    if isinstance(target_stiffness, tuple | list):
        lo, hi = (float(v) for v in target_stiffness)
        exact = False
    else:
        lo = hi = float(target_stiffness)
        exact = True
    if not (math.isfinite(lo) and math.isfinite(hi) and 0.0 < lo <= hi):
        raise ValueError(f"target_stiffness: need 0 < k_lo <= k_hi, got {target_stiffness!r}")
    return lo, hi, exact


def _positive(name: str, value: float) -> None:
    if not (math.isfinite(value) and value > 0.0):
        raise ValueError(f"{name}: must be a finite number > 0, got {value!r}")


@dataclass(frozen=True)
class _Setup:
    """Resolved inputs of one sizing run."""

    base_material: Material
    needle_material: Material
    needle_diameter: float  # m
    length_bounds: tuple[float, float]  # m
    width_bounds: tuple[float, float]  # m
    thicknesses: tuple[float, ...]  # m
    needle_lengths: tuple[float, ...]  # m
    k_lo: float  # N/m, assembly
    k_hi: float  # N/m, assembly
    exact: bool
    peak_force: float  # N
    speed: float  # rad/s
    stress_limit: float  # Pa
    frequency_min: float  # rad/s
    buckling_min: float  # N
    objective: Objective


def _setup(
    base: Base,
    bounds: Bounds,
    target_stiffness: float | tuple[float, float],
    peak_force: float,
    speed: float,
    objective: str,
    needle_samples: int,
) -> _Setup:
    if objective not in ("mass", "footprint"):
        raise ValueError(f'objective: must be "mass" or "footprint", got {objective!r}')
    _positive("peak_force", peak_force)
    _positive("speed", speed)
    k_lo, k_hi, exact = _target(target_stiffness)
    mat = _material(base.material, "base.material")
    needle = _material(base.needle_material, "base.needle_material")

    def dim(value: float | None, bound: tuple[float, float] | None, default: tuple[float, float]):
        if value is not None:
            return (value, value)
        return bound if bound is not None else default

    length_bounds = dim(base.length, bounds.base_length, DEFAULT_LENGTH_BOUNDS)
    width_bounds = dim(base.width, bounds.base_width, DEFAULT_WIDTH_BOUNDS)
    if base.thickness is not None:
        thicknesses: tuple[float, ...] = (base.thickness,)
    elif bounds.base_thickness is not None:
        t_lo, t_hi = bounds.base_thickness
        thicknesses = tuple(t for t in SHEET_GAUGES if t_lo * (1 - 1e-9) <= t <= t_hi * (1 + 1e-9))
        if not thicknesses:
            raise ValueError(
                f"bounds.base_thickness: no standard sheet gauge in [{t_lo}, {t_hi}] m "
                f"(gauges: {', '.join(f'{t * 1e6:g} µm' for t in SHEET_GAUGES)})"
            )
    else:
        thicknesses = SHEET_GAUGES
    if bounds.needle_length is None:
        needle_lengths: tuple[float, ...] = (base.needle_length,)
    else:
        n_lo, n_hi = bounds.needle_length
        count = 1 if n_lo == n_hi else max(2, needle_samples)
        needle_lengths = tuple(float(v) for v in np.geomspace(n_lo, n_hi, count))
    return _Setup(
        base_material=mat,
        needle_material=needle,
        needle_diameter=base.needle_diameter,
        length_bounds=(float(length_bounds[0]), float(length_bounds[1])),
        width_bounds=(float(width_bounds[0]), float(width_bounds[1])),
        thicknesses=thicknesses,
        needle_lengths=needle_lengths,
        k_lo=k_lo,
        k_hi=k_hi,
        exact=exact,
        peak_force=peak_force,
        speed=speed,
        stress_limit=mat.fatigue_limit / base.safety_factor,
        frequency_min=base.frequency_factor * speed,
        buckling_min=base.buckling_factor * peak_force,
        objective=objective,  # type: ignore[arg-type]
    )


def _required_base_stiffness(k_assembly: float, k_needle: float) -> float:
    """k_req = 1 / (1/k − 1/k_n) [N/m]; +inf when the needle alone is not stiffer than k."""
    if k_assembly >= k_needle:
        return math.inf
    return 1.0 / (1.0 / k_assembly - 1.0 / k_needle)


# -- the geometric program ---------------------------------------------------------------------
class _GaugeProblem:
    """One parametrised GP (t, k_req, m_n are parameters), compiled once and re-solved."""

    def __init__(
        self, s: _Setup, omit: frozenset[str] = frozenset(), goal: str = "objective"
    ) -> None:
        mat = s.base_material
        self.length = cp.Variable(pos=True, name="L")
        self.width = cp.Variable(pos=True, name="w")
        self.t = cp.Parameter(pos=True, name="t")
        self.k_lo = cp.Parameter(pos=True, name="k_req_lo")
        self.k_hi = cp.Parameter(pos=True, name="k_req_hi")
        self.m_tip = cp.Parameter(pos=True, name="m_needle")
        L, w, t = self.length, self.width, self.t
        k_base = beam.base_stiffness(mat.youngs_modulus, w, t, L)
        m_base = beam.base_mass(mat.density, w, t, L)
        cons: dict[str, cp.Constraint] = {}
        if "stiffness" not in omit:
            if s.exact:
                cons["stiffness"] = k_base == self.k_lo
            else:
                cons["stiffness_min"] = self.k_lo <= k_base
                cons["stiffness_max"] = k_base <= self.k_hi
        if "root_stress" not in omit:
            cons["root_stress"] = beam.root_bending_stress(s.peak_force, L, w, t) <= s.stress_limit
        if "frequency" not in omit:
            cons["frequency"] = (
                s.frequency_min**2 * (self.m_tip + beam.RAYLEIGH_MASS_FRACTION * m_base) <= k_base
            )
        cons["length_min"] = s.length_bounds[0] <= L
        cons["length_max"] = L <= s.length_bounds[1]
        cons["width_min"] = s.width_bounds[0] <= w
        cons["width_max"] = w <= s.width_bounds[1]
        self.constraints = cons
        if goal == "min_stiffness":
            expr = k_base
        elif goal == "max_stiffness":
            expr = 1.0 / k_base
        else:
            expr = m_base + self.m_tip if s.objective == "mass" else L * w
        self.problem = cp.Problem(cp.Minimize(expr), list(cons.values()))
        self.setup = s
        self.omit = omit

    def solve(self, thickness: float, needle_length: float) -> _Solve:
        """Solve for one gauge and one needle length."""
        s = self.setup
        k_n = _needle_stiffness(s, needle_length)
        k_lo = _required_base_stiffness(s.k_lo, k_n)
        k_hi = _required_base_stiffness(s.k_hi, k_n)
        if "stiffness" not in self.omit and not math.isfinite(k_lo):
            return _Solve("infeasible", "needle axial stiffness below the target")
        self.t.value = thickness
        self.k_lo.value = k_lo if math.isfinite(k_lo) else _HUGE
        self.k_hi.value = k_hi if math.isfinite(k_hi) else _HUGE
        self.m_tip.value = _needle_mass(s, needle_length)
        try:
            self.problem.solve(gp=True)
            status = str(self.problem.status)
        except cp.error.SolverError as exc:  # pragma: no cover - solver breakdown
            status = f"solver_error: {exc}"
        if status not in ("optimal", "optimal_inaccurate"):
            return _Solve("infeasible", status)
        assert self.length.value is not None and self.width.value is not None
        duals: dict[str, float] = {}
        for name, con in self.constraints.items():
            dual = con.dual_value
            duals[name] = float(np.asarray(dual).ravel()[0]) if dual is not None else 0.0
        return _Solve(
            "optimal",
            status,
            length=float(self.length.value),
            width=float(self.width.value),
            objective=float(self.problem.value),
            duals=duals,
        )


#: stands for an absent upper stiffness limit (the needle alone is softer than k_hi)
_HUGE = 1e30


@dataclass(frozen=True)
class _Solve:
    status: Status
    solver_status: str
    length: float = math.nan  # m
    width: float = math.nan  # m
    objective: float = math.inf
    duals: dict[str, float] = field(default_factory=dict)


def _needle_stiffness(s: _Setup, needle_length: float) -> float:
    return float(
        beam.needle_axial_stiffness(
            s.needle_material.youngs_modulus, s.needle_diameter, needle_length
        )
    )


def _needle_mass(s: _Setup, needle_length: float) -> float:
    return float(beam.needle_mass(s.needle_material.density, s.needle_diameter, needle_length))


def _buckling_load(s: _Setup, needle_length: float) -> float:
    return float(
        beam.needle_buckling_load(
            s.needle_material.youngs_modulus, s.needle_diameter, needle_length
        )
    )


# -- evaluation of a design ----------------------------------------------------------------
def _evaluate(
    s: _Setup, thickness: float, length: float, width: float, needle_length: float
) -> tuple[float, float, float, dict[str, float]]:
    """Relative margins (``problems.requirements``: slack / |bound|, >= 0 when met) of
    every constraint, from models.beam; for an exact target, ``stiffness`` is the signed
    relative deviation (k − k*) / k*."""
    mat = s.base_material
    k_base = beam.base_stiffness(mat.youngs_modulus, width, thickness, length)
    k_n = _needle_stiffness(s, needle_length)
    k = beam.series_stiffness(k_base, k_n)
    sigma = beam.root_bending_stress(s.peak_force, length, width, thickness)
    omega1 = beam.first_bending_frequency(
        mat.youngs_modulus, mat.density, width, thickness, length, _needle_mass(s, needle_length)
    )
    rows = [
        *bound_rows("stiffness", float(k), s.k_lo, s.k_hi, "N/m"),
        _row("root_stress", float(sigma), s.stress_limit, "<=", "Pa"),
        _row("frequency", float(omega1), s.frequency_min, ">=", "rad/s"),
        _row("buckling", _buckling_load(s, needle_length), s.buckling_min, ">=", "N"),
        *bound_rows("length", length, *s.length_bounds, "m"),
        *bound_rows("width", width, *s.width_bounds, "m"),
    ]
    margins = {r.name: r.relative_margin for r in rows}
    if s.exact:  # the signed relative deviation from the exact target k*
        margins = {"stiffness": margins.pop("stiffness_min")} | margins
        del margins["stiffness_max"]
    return float(k_base), k_n, float(k), margins


def _row(name: str, value: float, bound: float, sense: Sense, unit: str) -> Requirement:
    """A requirement of the base, scaled by its bound."""
    return Requirement(name, value, bound, sense, unit, max(abs(bound), 1e-12))


def _active(margins: Mapping[str, float]) -> tuple[str, ...]:
    return tuple(name for name, m in margins.items() if abs(m) < ACTIVE_TOL)


# -- the public problem ----------------------------------------------------------------------
def _solve_all(
    s: _Setup, omit: frozenset[str] = frozenset()
) -> list[tuple[GaugeResult, _Solve | None]]:
    """Solve every (gauge, admissible needle length); the best per gauge."""
    problem = _GaugeProblem(s, omit)
    needles = [ln for ln in s.needle_lengths if _buckling_load(s, ln) >= s.buckling_min]
    rows: list[tuple[GaugeResult, _Solve | None]] = []
    for t in s.thicknesses:
        start = time.perf_counter()
        best: tuple[float, _Solve] | None = None
        last = "no needle length passes the buckling check"
        for ln in needles:
            sol = problem.solve(t, ln)
            last = sol.solver_status
            if sol.status == "optimal" and (
                best is None or sol.objective < best[1].objective * (1 - TIE_RTOL)
            ):
                best = (ln, sol)
        elapsed = time.perf_counter() - start
        if best is None:
            infeasible = BaseSizingStatus.INFEASIBLE
            rows.append(
                (GaugeResult(t, infeasible, None, None, None, None, (), last, elapsed), None)
            )
            continue
        ln, sol = best
        margins = _evaluate(s, t, sol.length, sol.width, ln)[3]
        rows.append(
            (
                GaugeResult(
                    t,
                    BaseSizingStatus.OPTIMAL,
                    ln,
                    sol.length,
                    sol.width,
                    sol.objective,
                    _active(margins),
                    sol.solver_status,
                    elapsed,
                ),
                sol,
            )
        )
    return rows


_DESCRIBE = {
    "stiffness": "the assembly stiffness target",
    "root_stress": "root stress <= fatigue limit / safety factor",
    "frequency": "first natural frequency >= frequency_factor · ω",
    "buckling": "needle buckling load >= buckling_factor · peak force",
}


def _reachable_stiffness(s: _Setup) -> tuple[float, float] | None:
    """[min, max] assembly stiffness [N/m] over all gauges with the other requirements."""
    lows: list[float] = []
    highs: list[float] = []
    needles = [ln for ln in s.needle_lengths if _buckling_load(s, ln) >= s.buckling_min]
    low_p = _GaugeProblem(s, frozenset({"stiffness"}), "min_stiffness")
    high_p = _GaugeProblem(s, frozenset({"stiffness"}), "max_stiffness")
    for t in s.thicknesses:
        for ln in needles:
            k_n = _needle_stiffness(s, ln)
            lo, hi = low_p.solve(t, ln), high_p.solve(t, ln)
            if lo.status == "optimal":
                lows.append(beam.series_stiffness(lo.objective, k_n))
            if hi.status == "optimal":
                highs.append(beam.series_stiffness(1.0 / hi.objective, k_n))
    if not lows or not highs:
        return None
    return min(lows), max(highs)


def _diagnose(s: _Setup) -> tuple[tuple[str, ...], str]:
    """The requirement(s) that make the problem infeasible, and a message."""
    gauges = ", ".join(f"{t * 1e6:g}" for t in s.thicknesses)
    head = f"infeasible: no sheet gauge ({gauges} µm) meets every requirement"
    nd = s.needle_material
    if all(_buckling_load(s, ln) < s.buckling_min for ln in s.needle_lengths):
        ln = min(s.needle_lengths)
        longest = math.sqrt(
            math.pi**2
            * nd.youngs_modulus
            * beam.needle_second_moment(s.needle_diameter)
            / (4.0 * s.buckling_min)
        )
        return ("buckling",), (
            f"{head}; binding: {_DESCRIBE['buckling']}: P_cr = {_buckling_load(s, ln):.4g} N at "
            f"L_n = {ln * 1e3:.4g} mm < {s.buckling_min:.4g} N; a {s.needle_diameter * 1e6:g} µm "
            f"{nd.name} needle must be at most {longest * 1e3:.4g} mm long"
        )
    k_n_max = max(_needle_stiffness(s, ln) for ln in s.needle_lengths)
    if s.k_lo >= k_n_max:
        return ("stiffness",), (
            f"{head}; binding: {_DESCRIBE['stiffness']} ({s.k_lo:.4g} N/m) is not below the "
            f"needle's own axial stiffness ({k_n_max:.4g} N/m)"
        )
    blame = tuple(
        r for r in REQUIREMENTS if any(sol is not None for _, sol in _solve_all(s, frozenset({r})))
    )
    if not blame:
        pairs = [
            (a, b)
            for i, a in enumerate(REQUIREMENTS)
            for b in REQUIREMENTS[i + 1 :]
            if any(sol is not None for _, sol in _solve_all(s, frozenset({a, b})))
        ]
        blame = tuple(sorted({r for pair in pairs for r in pair})) or REQUIREMENTS
        what = "the combination of " + " and ".join(_DESCRIBE[r] for r in blame)
    else:
        what = " or ".join(_DESCRIBE[r] for r in blame)
    message = f"{head} within the dimension bounds; binding: {what}"
    if "stiffness" in blame:
        target = f"{s.k_lo:.4g} N/m" if s.exact else f"[{s.k_lo:.4g}, {s.k_hi:.4g}] N/m"
        reach = _reachable_stiffness(s)
        if reach is not None:
            message += (
                f" ({target}; with the other requirements the assembly stiffness ranges over "
                f"[{reach[0]:.4g}, {reach[1]:.4g}] N/m across the gauges)"
            )
    return blame, message


def size_base(
    base: Base,
    bounds: Bounds,
    target_stiffness: float | tuple[float, float],
    peak_force: float,
    speed: float,
    objective: str = "mass",
    *,
    needle_samples: int = DEFAULT_NEEDLE_SAMPLES,
) -> BaseSizingResult:
    """Size the cantilever base (and pick the needle length) by geometric programming.

    Parameters
    ----------
    base
        Materials, needle diameter, the safety / frequency / buckling factors, and any
        dimension fixed by the case (``length``, ``width``, ``thickness``; ``None``: free).
    bounds
        ``base_length``, ``base_width`` [m] (defaults :data:`DEFAULT_LENGTH_BOUNDS`,
        :data:`DEFAULT_WIDTH_BOUNDS`), ``base_thickness`` [m] (filters the sheet gauges)
        and ``needle_length`` [m] (``None``: the needle length is ``base.needle_length``).
    target_stiffness
        k* [N/m], the assembly stiffness to hit exactly, or a band (k_lo, k_hi).
    peak_force
        Largest contact force the manipulator carries [N] (stress and buckling).
    speed
        Actuation speed ω [rad/s] (natural-frequency requirement).
    objective
        ``"mass"`` (ρ L w t + needle mass, kg) or ``"footprint"`` (L w, m²).
    needle_samples
        Needle lengths tried when ``bounds.needle_length`` is given.

    Returns
    -------
    BaseSizingResult
        ``status`` "optimal" with the best gauge, or "infeasible" with ``binding`` and a
        ``message`` naming the requirement to relax (and, for the stiffness, the
        reachable range).  ``gauges`` is the per-gauge table; ``duals`` are the log–log
        sensitivities of the chosen gauge's GP (module docstring); ``relative_margins`` the
        relative slack of every constraint at the chosen design, from ``models.beam``.
        Among gauges with equal objective (to :data:`TIE_RTOL`) the thinnest is kept.
    """
    start = time.perf_counter()
    s = _setup(base, bounds, target_stiffness, peak_force, speed, objective, needle_samples)
    rows = _solve_all(s)
    common = dict(
        objective_kind=s.objective,
        material=s.base_material.name,
        needle_material=s.needle_material.name,
        needle_diameter=s.needle_diameter,
        target_stiffness=(s.k_lo, s.k_hi),
        gauges=tuple(g for g, _ in rows),
    )
    feasible = [(g, sol) for g, sol in rows if sol is not None]
    if not feasible:
        binding, message = _diagnose(s)
        return BaseSizingResult(
            status=BaseSizingStatus.INFEASIBLE,
            message=message,
            thickness=None,
            length=None,
            width=None,
            needle_length=None,
            objective=None,
            base_stiffness=None,
            needle_stiffness=None,
            assembly_stiffness=None,
            binding=binding,
            solve_time=time.perf_counter() - start,
            **common,  # type: ignore[arg-type]
        )
    best_value = min(g.objective for g, _ in feasible if g.objective is not None)
    gauge, sol = next(
        (g, x)
        for g, x in feasible
        if g.objective is not None and g.objective <= best_value * (1 + TIE_RTOL)
    )
    assert gauge.needle_length is not None and sol is not None
    k_base, k_n, k, margins = _evaluate(
        s, gauge.thickness, sol.length, sol.width, gauge.needle_length
    )
    active = _active(margins)
    kind = "mass" if s.objective == "mass" else "area"
    message = (
        f"optimal: {s.base_material.name} t = {display_value(gauge.thickness, 'length')}, "
        f"L = {display_value(sol.length, 'dimension')}, "
        f"w = {display_value(sol.width, 'dimension')}, "
        f"needle {display_value(gauge.needle_length, 'dimension')}; "
        f"{s.objective} = {display_value(sol.objective, kind)}; "
        f"active: {', '.join(active) or 'none'}"
    )
    return BaseSizingResult(
        status=BaseSizingStatus.OPTIMAL,
        message=message,
        thickness=gauge.thickness,
        length=sol.length,
        width=sol.width,
        needle_length=gauge.needle_length,
        objective=sol.objective,
        base_stiffness=k_base,
        needle_stiffness=k_n,
        assembly_stiffness=k,
        duals=dict(sol.duals),
        relative_margins=margins,
        active=active,
        solve_time=time.perf_counter() - start,
        **common,  # type: ignore[arg-type]
    )


# -- a fixed base ----------------------------------------------------------------------------
def size_base_for(case: Case, result: Any) -> BaseSizingResult | None:
    """The lightest base of ``case.base`` for a design result's k (:func:`size_base`),
    sized for the largest contact force the manipulator carries at the fastest speed it
    runs: a nominal result's orbit, or over a robust result's scenarios.  None when the
    case has no ``[base]`` table or the result is not ok.  The one rule every workflow
    and report sizes a base by."""
    if case.base is None or not result.ok:
        return None
    scenarios = getattr(result, "scenarios", None)
    if scenarios:
        peak = max(float(s.predicted.max_force) for s in scenarios)
        speed = max(float(s.speed) for s in scenarios)
    else:
        peak, speed = float(result.predicted.max_force), float(result.design["speed"])
    return size_base(
        case.base, case.bounds, result.design["stiffness"], peak_force=peak, speed=speed
    )


def analyse_base(base: Base, peak_force: float, speed: float) -> BaseAnalysis:
    """Evaluate a base whose dimensions are all given against the sizing requirements.

    Used for the TRO 2008 Table III base (:data:`TRO2008_TABLE_III`: eq. 35 gives about
    41 N/m, not the stated :data:`TRO2008_STATED_STIFFNESS` = 130 N/m) and by
    ``design.reporting.hardware``.  Raises ``ValueError`` naming any dimension left ``None``.
    """
    missing = [f"base.{n}" for n in ("length", "width", "thickness") if getattr(base, n) is None]
    if missing:
        raise ValueError(f"{', '.join(missing)}: required to analyse a base (got None)")
    assert base.length is not None and base.width is not None and base.thickness is not None
    s = _setup(base, Bounds(), 1.0, peak_force, speed, "mass", 1)
    L, w, t, ln = base.length, base.width, base.thickness, base.needle_length
    k_base, k_n, k, margins = _evaluate(s, t, L, w, ln)
    mat = s.base_material
    keep = {n: margins[n] for n in ("root_stress", "frequency", "buckling")}
    return BaseAnalysis(
        material=mat.name,
        needle_material=s.needle_material.name,
        length=L,
        width=w,
        thickness=t,
        needle_diameter=s.needle_diameter,
        needle_length=ln,
        base_stiffness=k_base,
        needle_stiffness=k_n,
        assembly_stiffness=k,
        root_stress=float(beam.root_bending_stress(peak_force, L, w, t)),
        stress_limit=s.stress_limit,
        natural_frequency=float(
            beam.first_bending_frequency(
                mat.youngs_modulus, mat.density, w, t, L, _needle_mass(s, ln)
            )
        ),
        frequency_min=s.frequency_min,
        buckling_load=_buckling_load(s, ln),
        buckling_min=s.buckling_min,
        base_mass=float(beam.base_mass(mat.density, w, t, L)),
        needle_mass=_needle_mass(s, ln),
        relative_margins=keep,
        ok=all(m >= 0.0 for m in keep.values()),
    )
