"""Verify a chosen design by full hybrid simulation (issue 5, item 4).

The design is simulated against a *static* object from first contact (gap 0, from rest,
``object.fixed = true``); when the case's object is movable it is simulated a second
time as given, for information.  ``verified_ok`` holds only if, on the static-object run,
the steady mean force is within the tolerance of the target, the tip does not detach in
steady state (by the notion the requirements name), τ is within its bound and the
platform never lifts off.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from centripush.models.parameters import Case, Scenario, replace_dotted


@dataclass(frozen=True)
class Check:
    """One verification criterion."""

    name: str
    ok: bool
    detail: str


@dataclass(frozen=True)
class VerificationResult:
    """Hybrid-simulation verification of one design."""

    ok: bool
    checks: tuple[Check, ...]
    static: Any  # models.hybrid.SimulationResult, static object from first contact
    movable: Any | None = None  # the same design against the case's movable object
    notes: tuple[str, ...] = field(default_factory=tuple)


def design_case(case: Case, design: dict[str, float]) -> Case:
    """The case with the chosen stiffness, damping and speed."""
    return replace_dotted(
        case,
        {
            "manipulator.stiffness": design["stiffness"],
            "manipulator.damping": design["damping"],
            "actuator.speed": design["speed"],
        },
    )


def static_push_case(case: Case) -> Case:
    """The case against a fixed object, touching at t = 0, from rest."""
    scenario = Scenario(gap=0.0, duration=case.scenario.duration, object_start_velocity=0.0)
    return replace(case, object=replace(case.object, fixed=True), scenario=scenario)


def verify_design(
    case: Case, design: dict[str, float], *, movable: bool = True, static: Any | None = None
) -> VerificationResult:
    """Simulate ``design`` on ``case`` and check the requirements (module docstring).

    Parameters
    ----------
    case
        The case with its requirements (the user's, never internally corrected ones).
    design
        ``stiffness`` [N/m], ``damping`` [N·s/m], ``speed`` [rad/s].
    movable
        Also simulate the case's movable object (when it is not fixed), for information.
    static
        A static-object ``SimulationResult`` of this very design to reuse (it is
        simulated otherwise).
    """
    from centripush.models.hybrid import simulate

    req = case.requirements
    chosen = design_case(case, design)
    if static is None:
        static = simulate(static_push_case(chosen), record=True)
    checks: list[Check] = []
    lifted = bool(static.liftoff) or static.status == "liftoff"
    checks.append(Check("no lift-off", not lifted, static.message if lifted else "N > 0 always"))
    steady = static.steady
    if steady is None:
        checks.append(Check("steady state", False, f"no steady state: {static.message}"))
    elif static.steady_reached is False:  # the metrics below are not the steady ones yet
        checks.append(Check("steady state", False, static.message))
    if steady is not None:
        if req.mean_force is not None:
            err = steady.mean_force / req.mean_force - 1.0
            checks.append(
                Check(
                    "mean force",
                    abs(err) <= req.mean_force_tolerance * (1 + 1e-9),
                    f"{steady.mean_force * 1e3:.3f} mN vs target {req.mean_force * 1e3:.3f} mN "
                    f"({100 * err:+.2f} %, tolerance ±{100 * req.mean_force_tolerance:.1f} %)",
                )
            )
        detached = steady.force_detached if req.detachment == "force" else steady.geometric_detached
        checks.append(
            Check(
                f"no {req.detachment} detachment",
                not detached,
                f"min force {steady.min_force * 1e3:.3f} mN, "
                f"min compression {steady.min_compression * 1e6:.3f} µm",
            )
        )
    if req.time_constant_max is not None:
        tau = static.time_constant
        checks.append(
            Check(
                "time constant",
                tau is not None and tau <= req.time_constant_max,
                f"tau = {tau if tau is None else f'{tau:.4g}'} s vs max "
                f"{req.time_constant_max:g} s",
            )
        )
    moving_run = None
    notes: list[str] = []
    if movable and not case.object.fixed:
        moving_run = simulate(chosen, record=True)
        notes.append(
            f"movable object ({case.object.mass * 1e3:g} g): peak force "
            f"{moving_run.peak_contact_force * 1e3:.2f} mN, {moving_run.contact_episodes} "
            f"contact episodes, object displaced {moving_run.object_displacement * 1e6:.2f} µm"
        )
    return VerificationResult(
        ok=all(c.ok for c in checks),
        checks=tuple(checks),
        static=static,
        movable=moving_run,
        notes=tuple(notes),
    )


# ---------------------------------------------------------------------------------------
# brute-force reference: a (k, b, ω) search scored by the hybrid simulator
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
    time_constant: float  # s (inf where it does not apply)
    ok_except_tau: bool  # every requirement but τ met on the simulation
    simulations: int  # hybrid runs spent on this point (speed correction included)


@dataclass
class BruteForceSearch:
    """Brute-force minimum-ripple search over (k, b, ω), every point scored by simulation.

    The reference the optimiser is checked against (issue 5, "What it must show").  For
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
        from centripush.models.periodic import steady_state_function
        from centripush.problems.compliance import speed_window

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
        from centripush.models.hybrid import simulate
        from centripush.problems.compliance import _speed_for_force

        req = self.case.requirements
        target = req.mean_force
        assert target is not None
        tol = req.mean_force_tolerance
        aim = target * (1 - tol * (1 - 0.02))  # 2 % of the band inside its lower edge
        w, res, _ = _speed_for_force(self.model, k, b, aim, self.window, None, rel_tol=1e-6)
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
                    design_case(self.case, {"stiffness": k, "damping": b, "speed": w})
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
            and sim.status == "ok"
            and abs(steady.mean_force / target - 1.0) <= tol
            and (
                (not steady.force_detached and steady.min_force >= req.force_margin)
                if req.detachment == "force"
                else not steady.geometric_detached
            )
            and self.window.low <= w <= self.window.high
        )
        nan = math.nan
        return SimulatedPoint(
            stiffness=k,
            damping=b,
            speed=float(w),
            mean_force=steady.mean_force if steady else nan,
            ripple=steady.ripple if steady else nan,
            min_force=steady.min_force if steady else nan,
            time_constant=math.inf if sim.time_constant is None else float(sim.time_constant),
            ok_except_tau=ok,
            simulations=sims,
        )

    @staticmethod
    def feasible(p: SimulatedPoint | None, tau_max: float | None) -> bool:
        """Whether a simulated point meets every requirement for this τ_max."""
        if p is None or not p.ok_except_tau:
            return False
        return tau_max is None or p.time_constant <= tau_max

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
