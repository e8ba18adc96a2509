"""Test oracles: brute-force and independent references for the problems' results.

Used by the tests and the benchmarks only (benchmarks put ``tests/`` on ``sys.path``):

- :class:`BruteForceSearch` — a minimum-ripple (k, b, ω) search in which every point is
  scored by the hybrid simulator, the reference of :func:`problems.compliance.optimise_compliance`;
- :func:`enumerate_base` — the base-sizing problem by brute-force grid enumeration, the
  reference of :func:`problems.base_sizing.size_base`;
- :func:`rms_ripple` — the RMS ripple of a periodic orbit reconstructed independently of
  the CasADi model, the reference of the model's ``rms_ripple`` output.

The requirement checks are those of :mod:`problems.requirements` (the same rows as the
optimisers and the verification).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from centripush.models import beam
from centripush.models.hybrid import simulate
from centripush.models.parameters import Base, Bounds, Case
from centripush.models.periodic import steady_state_function
from centripush.models.periodic.segments import slip_state
from centripush.problems.base_sizing import (
    DEFAULT_NEEDLE_SAMPLES,
    _buckling_load,
    _needle_mass,
    _needle_stiffness,
    _required_base_stiffness,
    _setup,
)
from centripush.problems.compliance import speed_for_force, speed_window, with_design
from centripush.problems.requirements import band_rows, rows_met, speed_rows
from centripush.problems.verification import (
    simulated_detached,
    simulated_rows,
    static_push_case,
)

__all__ = [
    "BruteForceSearch",
    "EnumerationResult",
    "SimulatedPoint",
    "enumerate_base",
    "rms_ripple",
]


# ---------------------------------------------------------------------------------------
# brute-force reference of the compliance problem: a (k, b, ω) search scored by simulation
# ---------------------------------------------------------------------------------------
@dataclass(frozen=True)
class SimulatedPoint:
    """One design scored by the hybrid simulator (static object, from first contact)."""

    stiffness: float  # N/m
    damping: float  # N·s/m
    speed: float  # rad/s
    mean_force: float  # N, steady (nan without a steady state)
    ripple: float  # N, steady peak to peak
    min_force: float  # N
    time_constant: float  # s (inf where it does not apply; T when it settles within T)
    ok_except_tau: bool  # every requirement but τ met on the simulation
    simulations: int  # hybrid runs spent on this point (speed correction included)
    #: the push settles within one period (no τ, docs/model.md §4): it meets any τ_max
    settles_within_period: bool = False


def _simulated_tau(sim: Any) -> float:
    """τ [s] of a simulation: its bound T when it settles within one period, inf where
    τ does not apply."""
    if sim.time_constant is not None:
        return float(sim.time_constant)
    if sim.time_constant_below is not None:
        return float(sim.time_constant_below)
    return math.inf


@dataclass
class BruteForceSearch:
    """Brute-force minimum-ripple search over (k, b, ω), every point scored by simulation.

    The reference the optimiser is checked against .  For
    each (k, b) of a log grid over the case's bounds the speed is the one at which the
    *simulated* steady mean force sits just inside the lower edge of the tolerance band
    (the periodic model's speed for that force is the first guess, then secant steps on
    the simulated mean force, slope from the model); the point is then feasible for a
    τ_max when the simulation meets every requirement (mean force band, no detachment
    of the notion required, no lift-off, speed window) and τ_sim <= τ_max.

    :meth:`best` refines each damping row of the grid: where the row's feasibility
    boundary in k lies between two grid points (τ binding), regula falsi on
    log τ_sim(log k) locates it to ``k_rel_tol``; where the row's best point is interior,
    a local grid between its neighbours.  Points whose *predicted* τ exceeds
    ``prune_factor`` times the largest τ_max of interest are not simulated (the
    model's τ is within a few per cent of the simulated one); the count is kept.
    """

    case: Case
    k_points: int = 10
    b_points: int = 3
    prune_tau: float = math.inf  # s: skip points whose predicted τ exceeds this
    k_rel_tol: float = 2e-3
    model: Any = None
    points: dict[tuple[float, float], SimulatedPoint | None] = field(default_factory=dict)
    simulations: int = 0
    pruned: int = 0
    no_orbit: int = 0  # (k, b) where the model found no admissible orbit

    def __post_init__(self) -> None:
        if self.model is None:
            self.model = steady_state_function(self.case)
        self.window = speed_window(self.case)
        assert self.case.bounds.stiffness is not None and self.case.bounds.damping is not None
        self.ks = np.geomspace(*self.case.bounds.stiffness, self.k_points)
        self.bs = np.geomspace(*self.case.bounds.damping, self.b_points)

    # -- one point ------------------------------------------------------------------
    def point(self, k: float, b: float) -> SimulatedPoint | None:
        """The simulated point at (k, b) with its speed solved for the force (cached)."""
        key = (float(k), float(b))
        if key not in self.points:
            self.points[key] = self._solve_point(*key)
        return self.points[key]

    def _solve_point(self, k: float, b: float) -> SimulatedPoint | None:
        req = self.case.requirements
        target = req.mean_force
        assert target is not None
        tol = req.mean_force_tolerance
        aim = target * (1 - tol * (1 - 0.02))  # 2 % of the band inside its lower edge
        w, res, _ = speed_for_force(self.model, k, b, aim, self.window, None, rel_tol=1e-6)
        if res is None or res.status != "ok":
            self.no_orbit += 1
            return None
        if res.time_constant is not None and res.time_constant > self.prune_tau:
            self.pruned += 1
            return None
        slope = res.derivatives["mean_force"]["omega"]
        sims = 0
        sim = None
        for _ in range(3):
            sim = simulate(
                static_push_case(
                    with_design(self.case, {"stiffness": k, "damping": b, "speed": w})
                ),
                record=False,
            )
            sims += 1
            if sim.steady is None or not (slope > 0):
                break
            err = sim.steady.mean_force / target - 1.0
            if abs(err) <= tol * (1 - 1e-3):
                break
            w_new = w - (sim.steady.mean_force - aim) / slope
            if not self.window.low <= w_new <= self.window.high:
                break
            w = w_new
        self.simulations += sims
        assert sim is not None
        steady = sim.steady
        ok = bool(
            steady is not None
            and not sim.liftoff
            and sim.completed
            and rows_met(band_rows(req, steady.mean_force, tol))
            and not simulated_detached(req, sim, simulated_rows(req, sim))
            and rows_met(speed_rows(w, self.window.low, self.window.high))
        )
        nan = math.nan
        return SimulatedPoint(
            stiffness=k,
            damping=b,
            speed=float(w),
            mean_force=steady.mean_force if steady else nan,
            ripple=steady.ripple if steady else nan,
            min_force=steady.min_force if steady else nan,
            time_constant=_simulated_tau(sim),
            ok_except_tau=ok,
            simulations=sims,
            settles_within_period=sim.time_constant_below is not None,
        )

    @staticmethod
    def feasible(p: SimulatedPoint | None, tau_max: float | None) -> bool:
        """Whether a simulated point meets every requirement for this τ_max."""
        if p is None or not p.ok_except_tau:
            return False
        return tau_max is None or p.settles_within_period or p.time_constant <= tau_max

    # -- the search -----------------------------------------------------------------
    def best(self, tau_max: float | None) -> SimulatedPoint | None:
        """The feasible point of least simulated ripple for this τ_max (see the class)."""
        found: list[SimulatedPoint] = []
        for b in self.bs:
            row = [self.point(float(k), float(b)) for k in self.ks]
            ok = [i for i, p in enumerate(row) if self.feasible(p, tau_max)]
            if not ok:
                continue
            i = min(ok, key=lambda j: row[j].ripple)  # type: ignore[union-attr]
            found.append(row[i])  # type: ignore[arg-type]
            lower = row[i - 1] if i > 0 else None
            if i > 0 and lower is not None and lower.ok_except_tau and tau_max is not None:
                found += self._boundary(float(b), lower, row[i], tau_max)  # type: ignore[arg-type]
            else:  # interior (or bound) best: a local grid between the neighbours
                lo = self.ks[max(i - 1, 0)]
                hi = self.ks[min(i + 1, len(self.ks) - 1)]
                for k in np.geomspace(lo, hi, 7)[1:-1]:
                    p = self.point(float(k), float(b))
                    if self.feasible(p, tau_max):
                        found.append(p)  # type: ignore[arg-type]
        if not found:
            return None
        return min(found, key=lambda p: p.ripple)

    def _boundary(
        self, b: float, bad: SimulatedPoint, good: SimulatedPoint, tau_max: float
    ) -> list[SimulatedPoint]:
        """Regula falsi (Illinois) on g(log k) = log(τ_sim / τ_max) between two points."""
        out: list[SimulatedPoint] = []
        xa, ga = math.log(bad.stiffness), math.log(bad.time_constant / tau_max)
        xb, gb = math.log(good.stiffness), math.log(good.time_constant / tau_max)
        side = 0
        for _ in range(12):
            if xb - xa <= self.k_rel_tol:
                break
            x = xb - gb * (xb - xa) / (gb - ga) if gb != ga else 0.5 * (xa + xb)
            x = min(max(x, xa + 0.05 * (xb - xa)), xb - 0.05 * (xb - xa))
            p = self.point(math.exp(x), b)
            if p is None or not p.ok_except_tau or not math.isfinite(p.time_constant):
                xa = x  # treat as infeasible side (detached or out of band)
                continue
            g = math.log(p.time_constant / tau_max)
            if g <= 0:
                out.append(p)
                xb, gb = x, g
                if side == -1:
                    ga *= 0.5
                side = -1
            else:
                xa, ga = x, g
                if side == 1:
                    gb *= 0.5
                side = 1
        return out


# ---------------------------------------------------------------------------------------
# brute-force reference of the base sizing
# ---------------------------------------------------------------------------------------
@dataclass(frozen=True)
class EnumerationResult:
    """Brute-force reference for :func:`size_base` (:func:`enumerate_base`)."""

    objective: float | None  # kg or m²: the best feasible grid point
    thickness: float | None  # m
    length: float | None  # m
    width: float | None  # m
    needle_length: float | None  # m
    per_gauge: dict[float, float | None]  # t [m] -> best feasible objective
    evaluated: int  # grid points evaluated
    feasible: int  # of which feasible
    solve_time: float  # s


def enumerate_base(
    base: Base,
    bounds: Bounds,
    target_stiffness: float | tuple[float, float],
    peak_force: float,
    speed: float,
    objective: str = "mass",
    *,
    points: int = 1000,
    needle_samples: int = DEFAULT_NEEDLE_SAMPLES,
) -> EnumerationResult:
    """The same problem by brute force: the best feasible point of a grid (numpy).

    Band target: a ``points`` x ``points`` log-spaced grid over (L, w) per gauge and
    needle length, every constraint evaluated with ``models.beam``.  Exact target: a
    grid of ``points**2`` values of L (or of w when L is fixed), the other dimension
    solved from eq. 35 (a 2-D grid never lands on an equality).  The result is the
    feasible-grid minimum: never below the true optimum, above it by a grid step.
    """
    start = time.perf_counter()
    s = _setup(base, bounds, target_stiffness, peak_force, speed, objective, needle_samples)
    mat = s.base_material
    E, rho = mat.youngs_modulus, mat.density
    best: tuple[float, float, float, float, float] | None = None
    per_gauge: dict[float, float | None] = {}
    evaluated = feasible = 0
    for t in s.thicknesses:
        gauge_best: float | None = None
        for ln in s.needle_lengths:
            if _buckling_load(s, ln) < s.buckling_min:
                continue
            k_n = _needle_stiffness(s, ln)
            (l_lo, l_hi), (w_lo, w_hi) = s.length_bounds, s.width_bounds
            if s.exact:
                k_req = _required_base_stiffness(s.k_lo, k_n)
                if not math.isfinite(k_req):
                    continue
                if w_lo < w_hi or l_lo == l_hi:
                    L = np.geomspace(l_lo, l_hi, points**2 if l_lo < l_hi else 1)
                    w = 4.0 * k_req * L**3 / (E * t**3)
                else:
                    w = np.full(points**2 if l_lo < l_hi else 1, w_lo)
                    L = (E * w * t**3 / (4.0 * k_req)) ** (1.0 / 3.0)
                rel = 1e-9
                ok = (w >= w_lo * (1 - rel)) & (w <= w_hi * (1 + rel))
                ok &= (L >= l_lo * (1 - rel)) & (L <= l_hi * (1 + rel))
            else:
                L, w = np.meshgrid(
                    np.geomspace(l_lo, l_hi, points if l_lo < l_hi else 1),
                    np.geomspace(w_lo, w_hi, points if w_lo < w_hi else 1),
                    indexing="ij",
                )
                L, w = L.ravel(), w.ravel()
                k = beam.series_stiffness(beam.base_stiffness(E, w, t, L), k_n)
                ok = (k >= s.k_lo) & (k <= s.k_hi)
            m_n = _needle_mass(s, ln)
            ok &= beam.root_bending_stress(s.peak_force, L, w, t) <= s.stress_limit
            ok &= beam.first_bending_frequency(E, rho, w, t, L, m_n) >= s.frequency_min
            evaluated += L.size
            feasible += int(ok.sum())
            if not ok.any():
                continue
            obj = L * w if s.objective == "footprint" else beam.base_mass(rho, w, t, L) + m_n
            obj = np.where(ok, obj, np.inf)
            i = int(np.argmin(obj))
            if gauge_best is None or obj[i] < gauge_best:
                gauge_best = float(obj[i])
            if best is None or obj[i] < best[0]:
                best = (float(obj[i]), t, float(L[i]), float(w[i]), ln)
        per_gauge[t] = gauge_best
    elapsed = time.perf_counter() - start
    if best is None:
        return EnumerationResult(None, None, None, None, None, per_gauge, evaluated, 0, elapsed)
    return EnumerationResult(*best, per_gauge, evaluated, feasible, elapsed)


# ---------------------------------------------------------------------------------------
# RMS ripple of a periodic orbit, independently of the CasADi model
# ---------------------------------------------------------------------------------------
def rms_ripple(case: Case, design: dict[str, float], result: Any, nodes: int = 48) -> float:
    """RMS ripple [N]: sqrt((1/mT) ∫ (F_c − F̄)² dt) over the steady orbit of ``result``.

    Exact reconstruction from the public data of a ``models.periodic.PeriodicResult``:
    every segment starts at its switching angle φ_i with spring force y_i = k δ_i
    (``diagnostics["spring_forces"]``) and v = 0 (a slip starts from stick or a velocity
    reversal); a stick holds F_c = y_i; a slip follows the closed form
    ``models.periodic.segments.slip_state`` (F_c = k δ + b v).  Each segment is smooth,
    so ``nodes``-point Gauss–Legendre quadrature per segment converges exponentially;
    the quadrature's own mean force is checked against ``result.mean_force``
    (ValueError beyond 1e-8 relative: the reconstruction would not be the orbit).

    An independent check of the CasADi model's ``rms_ripple`` output (the objective
    with ``requirements.objective = "rms_ripple"``), which uses 10 nodes per slip.
    """
    if result.status != "ok":
        raise ValueError(f"no periodic orbit: {result.status}")
    k, b, w = design["stiffness"], design["damping"], design["speed"]
    p = (
        k,
        b,
        w,
        case.total_mass,
        case.actuator.unbalance,
        case.platform.friction,
        case.platform.mu_s,
    )
    phis = list(result.switching_angles)
    ys = list(result.diagnostics["spring_forces"])
    modes = result.mode_sequence
    m = result.period_multiple
    n = len(phis)
    xg, wg = np.polynomial.legendre.leggauss(nodes)
    f1 = 0.0  # ∫ F_c dθ
    f2 = 0.0  # ∫ F_c² dθ
    for i, mode in enumerate(modes):
        a = phis[i]
        z = phis[i + 1] if i + 1 < n else phis[0] + 2 * math.pi * m
        if mode == "stick":
            f1 += ys[i] * (z - a)
            f2 += ys[i] ** 2 * (z - a)
            continue
        s = 1.0 if mode == "slip+" else -1.0
        th = a + (z - a) * (1 + xg) / 2
        d, v, _ = slip_state(p, s, a, ys[i] / k, 0.0, (th - a) / w)
        force = k * np.asarray(d) + b * np.asarray(v)
        f1 += float(np.dot(wg, force)) * (z - a) / 2
        f2 += float(np.dot(wg, force**2)) * (z - a) / 2
    span = 2 * math.pi * m
    mean = f1 / span
    if abs(mean / result.mean_force - 1.0) > 1e-8:
        raise ValueError(
            f"orbit reconstruction mean {mean:.10g} N differs from the model's "
            f"{result.mean_force:.10g} N"
        )
    return math.sqrt(max(f2 / span - mean**2, 0.0))
