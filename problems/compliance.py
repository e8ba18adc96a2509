"""Choose the manipulator stiffness k, damping b and the motor speed ω (docs/model.md §7).

The problem (CasADi Opti, IPOPT), built in labelled blocks:

- **variables**: k [N/m], b [N·s/m], ω [rad/s]; each is free where the case gives a
  ``[bounds]`` entry for it and fixed at the case value otherwise.  k and b are
  optimised in log scale (their bounds span decades);
- **model**: the exact periodic orbit (``models.periodic.steady_state_function``), a
  CasADi function of (k, b, ω) with exact derivatives through the switching equations;
- **constraints**: mean force within ``target (1 ± tolerance)``; non-detachment, either
  force-based (min F_c >= ``force_margin``) or geometric (min δ >= 0, Eq. 5); speed
  window ``onset_margin · ω_onset <= ω <= liftoff_margin · min(ω_lift, ω_tip)``;
  with ``[platform.geometry]``, every support's least load over the cycle >= 0 with the
  orbit's contact force, anywhere between its min and max, at the needle's height
  (``requirements.tipping_rows``); τ <= τ_max; bounds;
- **objective**: the peak-to-peak force ripple over the steady period, or its RMS,
  sqrt((1/T) ∫ (F_c − F̄)² dt) (``requirements.objective = "rms_ripple"``).

The periodic function is exact only for the mode sequence (stick/slip pattern) it was
built for, so the solve is a sequence of trust-region steps (:mod:`problems.trust_region`,
shared with the robust and joint problems): each IPOPT solve is boxed
to a neighbourhood of the current point, the result is re-solved with mode-sequence
detection (``SteadyStateModel.solve``), and the model is rebuilt when the sequence
changed.  Local optima are guarded against by starting from the best point of a
coarse grid scan over (k, b) (5 x 3 by default), the speed of each scan point solved
for the target force by a safeguarded Newton iteration with the model's exact dF̄/dω.
The IPOPT steps use a limited-memory Hessian (no second derivatives through the
rootfinder).  The motion-onset speed (a few hybrid runs of the free platform) is cached
per platform.  The requirement rows (constraints, violation, report) are those of
:mod:`problems.requirements`.

:func:`rms_ripple` reconstructs the RMS ripple of a solved orbit independently of the
CasADi model (48-point quadrature per slip from the public orbit data): the check of
the model's own 10-point RMS output, which reports and JSON use.
"""

from __future__ import annotations

import math
import time
from dataclasses import asdict, dataclass, field, replace
from functools import lru_cache
from typing import TYPE_CHECKING, Any

import casadi as ca
import numpy as np

from centripush.models import display
from centripush.models.parameters import (
    Actuator,
    Case,
    Manipulator,
    Platform,
    PushedObject,
    number_argument,
    replace_dotted,
    require_case,
    whole_argument,
)
from centripush.models.periodic import periodic_json
from centripush.models.platform import platform_limits, support_load_minima
from centripush.models.status import ResultStatus
from centripush.problems.requirements import VERIFICATION_SHARE as VERIFICATION_SHARE
from centripush.problems.requirements import (
    Requirement,
    Value,
    band_rows,
    bound_rows,
    metric_rows,
    optimiser_tolerance,
    performance_rows,
    speed_rows,
    time_constant_row,
    tipping_rows,
)
from centripush.problems.trust_region import (
    IPOPT_OPTIONS,
    Trial,
    constrain,
    log_move,
    refine,
    run_ipopt,
    trust_log,
    trust_speed,
)

if TYPE_CHECKING:
    import matplotlib.figure

#: names of the design variables, their case keys and bound names
VARIABLES = (
    ("stiffness", "manipulator.stiffness"),
    ("damping", "manipulator.damping"),
    ("speed", "actuator.speed"),
)


#: scaled constraint violation accepted as feasible (IPOPT's own tolerance is 1e-8)
FEASIBILITY_TOLERANCE = 1e-6
#: a row is active when its margin is at most this share of its bound (or it has a
#: nonzero multiplier)
ACTIVE_MARGIN = 1e-4

#: SI units of the design variables
UNITS = {"stiffness": "N/m", "damping": "N·s/m", "speed": "rad/s"}


@dataclass(frozen=True)
class ConstraintReport:
    """One constraint at the returned design."""

    name: str  # e.g. "mean_force_low", "time_constant", "speed_max"
    value: float  # the constrained quantity, SI
    bound: float  # its limit, SI
    sense: str  # "<=" or ">="
    margin: float  # bound - value for "<=", value - bound for ">=" (>= 0 when satisfied)
    multiplier: float  # Lagrange multiplier: d(ripple)/d(bound) [N per unit of the bound]
    active: bool
    note: str = ""  # why the value is not the quantity itself (e.g. τ below one period)


@dataclass(frozen=True)
class SpeedWindow:
    """The admissible speeds of the platform [rad/s]."""

    low: float  # max(bounds.speed low, onset_margin · motion onset)
    high: float  # min(bounds.speed high, liftoff_margin · min(lift-off, tipping))
    motion_onset: float
    upper_limit: float  # min(lift-off, tipping)

    @property
    def empty(self) -> bool:
        return self.low > self.high


class ComplianceStatus(ResultStatus):
    """Outcome of :func:`optimise_compliance`."""

    OPTIMAL = "optimal", True, "a (locally) minimum-ripple design meets every requirement"
    INFEASIBLE = (
        "infeasible",
        False,
        "no design meets the requirements; binding names the requirement to relax",
    )


@dataclass(frozen=True)
class ComplianceResult:
    """Outcome of :func:`optimise_compliance`; no design or prediction unless ``ok``."""

    status: ComplianceStatus
    message: str
    design: dict[str, float]  # stiffness, damping, speed
    predicted: Any  # models.periodic.PeriodicResult at the design (None unless optimal)
    constraints: tuple[ConstraintReport, ...] = ()
    binding: tuple[str, ...] = ()  # the requirement(s) that make it infeasible / are active
    reachable: dict[str, float] = field(default_factory=dict)
    window: SpeedWindow | None = None
    diagnostics: dict[str, Any] = field(default_factory=dict)

    @property
    def ok(self) -> bool:
        """True for an optimal design."""
        return self.status.ok

    def _rows(self) -> list[display.Row]:
        d, p = self.design, self.predicted
        rows: list[display.Row] = [
            ("stiffness k", d.get("stiffness"), "stiffness"),
            ("damping b", d.get("damping"), "damping"),
            ("speed ω", d.get("speed"), "speed"),
        ]
        if p is not None:
            rows += [
                ("mean force", p.mean_force, "force"),
                ("ripple", p.ripple, "force"),
                ("min force", p.min_force, "force"),
                ("time constant τ", p.time_constant, "time"),
            ]
        return rows

    def __repr__(self) -> str:
        keep = ("stiffness k", "damping b", "speed ω", "ripple")
        rows = [r for r in self._rows() if r[0] in keep] if self.ok else []
        binding = "" if self.ok or not self.binding else f", binding {', '.join(self.binding)}"
        return display.repr_line("ComplianceResult", self.status + binding, rows)

    def _repr_html_(self) -> str:
        rows = self._rows()
        active = [c.name for c in self.constraints if c.active]
        rows.append(("active constraints", ", ".join(active) or "none", "text"))
        if self.binding:
            rows.append(("binding", ", ".join(self.binding), "text"))
        return display.html_table(
            "Compliance design (k, b, ω)", self.status, self.message, rows, self.ok
        )

    def plot(self) -> matplotlib.figure.Figure:
        """The predicted periodic orbit at the design (:meth:`PeriodicResult.plot`, a new
        Figure); ``ValueError`` with the status and message when there is no design."""
        if self.predicted is None or not self.predicted.ok:
            raise ValueError(f"no design to plot: {self.status}: {self.message}")
        fig: matplotlib.figure.Figure = self.predicted.plot()
        return fig

    def to_dict(self) -> dict[str, Any]:
        """The result as JSON types (docs/json.md, ``optimise``): status, message, design,
        predicted (``models.periodic.periodic_json``), binding, reachable, constraints
        and predicted_rms_ripple [N] (None unless optimal)."""
        return {
            "status": self.status.value,
            "message": self.message,
            "design": dict(self.design),
            "predicted": None if self.predicted is None else periodic_json(self.predicted),
            "binding": list(self.binding),
            "reachable": self.reachable,
            "constraints": [asdict(c) for c in self.constraints],
            "predicted_rms_ripple": self.predicted.rms_ripple if self.ok else None,
        }


@lru_cache(maxsize=32)
def _onset_of_platform(platform: Platform, actuator: Actuator) -> float:
    """Motion onset of one platform and motor set; cached (it costs a few hybrid runs)."""
    case = Case(
        name="onset",
        platform=platform,
        actuator=actuator,
        manipulator=Manipulator(stiffness=1.0, damping=0.0),
        object=PushedObject(mass=1e-3, friction=0.0),
    )
    try:
        from centripush.models.hybrid import motion_onset_speed
    except ImportError:  # pragma: no cover - the simulator is part of the package
        return platform_limits(case).slip_onset_speed
    return float(motion_onset_speed(case))


def motion_onset_speed(case: Case) -> float:
    """Motion-onset speed from the dynamics [rad/s] (depends on the platform only).

    It is a property of the platform and motors alone (the free platform, docs/model.md §2),
    so it is computed once per platform and reused across designs and requirements.
    """
    return _onset_of_platform(case.platform, replace(case.actuator, speed=1.0))


def speed_window(case: Case) -> SpeedWindow:
    """The admissible speed interval for this case's platform and requirements."""
    lim = platform_limits(case)
    req = case.requirements
    onset = motion_onset_speed(case)
    low = req.onset_margin * onset
    high = req.liftoff_margin * lim.upper_speed
    if case.bounds.speed is not None:
        low = max(low, case.bounds.speed[0])
        high = min(high, case.bounds.speed[1])
    else:
        low = high = case.actuator.speed if low <= case.actuator.speed <= high else math.nan
    return SpeedWindow(low=low, high=high, motion_onset=onset, upper_limit=lim.upper_speed)


def _free(case: Case) -> dict[str, tuple[float, float] | None]:
    return {name: getattr(case.bounds, name) for name, _ in VARIABLES}


def with_design(case: Case, design: dict[str, float]) -> Case:
    """The case with the design's stiffness, damping and speed (keys of :data:`VARIABLES`)."""
    return replace_dotted(case, {key: design[name] for name, key in VARIABLES})


def _value(result: Any, name: str) -> float:
    v = getattr(result, name)
    return math.nan if v is None else float(v)


@dataclass(frozen=True)
class _NoOrbit:
    """Stand-in result where no admissible periodic orbit was found."""

    status: str = "failed"
    message: str = "no admissible periodic orbit in the speed window"


_NO_ORBIT = _NoOrbit()


@dataclass
class _Evaluation:
    design: dict[str, float]
    result: Any
    feasible: bool
    violation: float
    ripple: float  # N, the objective: peak-to-peak or RMS ripple (requirements.objective)

    @property
    def objective(self) -> float:
        """The minimised ripple [N] (the trust-region driver ranks points by it)."""
        return self.ripple


def _evaluate(model: Any, case: Case, design: dict[str, float]) -> _Evaluation:
    """Periodic solve at one design and its constraint violation (scaled, >= 0)."""
    res = solve_safely(model, design["stiffness"], design["damping"], design["speed"])
    return _assess(case, design, res)


def solve_safely(model: Any, k: float, b: float, omega: float) -> Any:
    """``model.solve(k, b, omega)``, with a CasADi evaluation failure (a NaN inside the
    switching equations far from any admissible orbit) reported as a failed result."""
    try:
        return model.solve(k, b, omega)
    except RuntimeError as exc:
        return _NoOrbit(message=f"periodic model evaluation failed: {str(exc).splitlines()[0]}")


def _assess(case: Case, design: dict[str, float], res: Any) -> _Evaluation:
    """Constraint violation (scaled, >= 0) and ripple of a solved periodic orbit."""
    req = case.requirements
    if res.status != "ok":
        return _Evaluation(design, res, False, math.inf, math.inf)
    viol = sum(r.violation() for r in orbit_rows(case, res, design["speed"]))
    viol += _bound_violation(case, design)
    objective = _value(res, req.objective)  # "ripple" or "rms_ripple"
    return _Evaluation(design, res, viol <= FEASIBILITY_TOLERANCE, viol, objective)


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


def _variable_rows(case: Case, design: dict[str, float], window: SpeedWindow) -> list[Requirement]:
    """Bounds of the free design variables and the speed window, at ``design``."""
    free = _free(case)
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
    rows = _variable_rows(case, design, speed_window(case))
    return sum(r.violation() for r in rows if not math.isnan(r.bound))


def _grid(lo: float, hi: float, n: int, log: bool) -> np.ndarray:
    if lo == hi:
        return np.array([lo])
    return np.geomspace(lo, hi, n) if log else np.linspace(lo, hi, n)


#: solves in a row without any orbit (status "failed") after which the speed search
#: of one (k, b) gives up
MAX_FAILED_SOLVES = 6
#: scan points in a row whose every solve failed after which the rest of the scan is
#: skipped (scored as "no orbit"): the periodic model finds no orbit for this platform
MAX_NO_ORBIT_POINTS = 3


def speed_for_force(
    model: Any,
    k: float,
    b: float,
    target: float,
    window: SpeedWindow,
    guess: float | None,
    rel_tol: float = 1e-4,
    statuses: list[str] | None = None,
) -> tuple[float, Any, bool]:
    """The speed in the window at which the mean force equals ``target`` for (k, b).

    The mean force rises with ω (friction rectification grows with the drive), so a
    safeguarded Newton iteration on ω in the speed window, with dF̄/dω from the model's
    exact derivatives and a bracket kept from the signs seen, finds it.  Below the
    motion onset (or without an admissible orbit) the bracket's low end moves up.

    Returns ``(omega, result, hit)``: ``hit`` is False when the target is not reached
    in the window (``result`` is then the last admissible orbit seen, if any, nearest
    the target).  At most 40 solves, and the search gives up after
    :data:`MAX_FAILED_SOLVES` solves in a row that find no orbit at all (status
    "failed": each costs the periodic model's whole Newton search, and a platform that
    hardly sticks, μ → 0, fails at every speed).  ``statuses``, if given, receives the
    status of every solve.
    """
    lo, hi = window.low, window.high
    w = min(max(guess if guess is not None else 0.5 * (lo + hi), lo), hi)
    last: tuple[float, Any] | None = None
    failed = 0
    for _ in range(40):
        res = solve_safely(model, k, b, w)
        if statuses is not None:
            statuses.append(res.status)
        failed = failed + 1 if res.status == "failed" else 0
        if failed >= MAX_FAILED_SOLVES:
            break
        if res.status != "ok":
            if res.status == "liftoff":
                hi = w
            else:  # below onset, detached or failed: try the upper part of the bracket
                lo = w
            w = 0.5 * (lo + hi)
            if hi - lo < 1e-9 * hi:
                break
            continue
        err = res.mean_force - target
        if last is None or abs(err) < abs(last[1].mean_force - target):
            last = (w, res)
        if abs(err) <= rel_tol * target:
            return w, res, True
        if err > 0:
            hi = w
        else:
            lo = w
        if hi - lo < 1e-9 * hi:
            break
        slope = res.derivatives.get("mean_force", {}).get("omega", 0.0)
        step = w - err / slope if slope > 0 else 0.5 * (lo + hi)
        w = step if lo < step < hi else 0.5 * (lo + hi)
    if last is None:
        return w, None, False
    return last[0], last[1], abs(last[1].mean_force / target - 1.0) <= rel_tol


def _scan(
    model: Any, case: Case, window: SpeedWindow, sizes: tuple[int, int, int]
) -> list[_Evaluation]:
    """Score a grid of (k, b); the speed of each point is the one that gives the target.

    With the speed fixed by the case, the grid is over (k, b) at that speed instead.
    A point whose target is out of reach in the window is scored at the nearest
    admissible orbit found (infeasible, but it tells what is reachable).
    """
    free = _free(case)
    axes = []
    for (name, _), n in zip(VARIABLES[:2], sizes[:2], strict=True):
        if free[name] is None:
            axes.append(np.array([getattr(case.manipulator, name)]))
        else:
            lo, hi = free[name]  # type: ignore[misc]
            axes.append(_grid(max(lo, 1e-9), hi, n, log=True))
    target = case.requirements.mean_force
    assert target is not None
    out = []
    guess: float | None = None
    no_orbit_points = 0  # consecutive scan points where every solve failed
    for b in axes[1]:
        for k in axes[0]:
            if no_orbit_points >= MAX_NO_ORBIT_POINTS:
                design = {"stiffness": float(k), "damping": float(b), "speed": window.low}
                out.append(_Evaluation(design, _NO_ORBIT, False, math.inf, math.inf))
                continue
            if window.low == window.high:
                design = {"stiffness": float(k), "damping": float(b), "speed": window.low}
                out.append(_evaluate(model, case, design))
                continue
            statuses: list[str] = []
            w, res, hit = speed_for_force(
                model, float(k), float(b), target, window, guess, statuses=statuses
            )
            design = {"stiffness": float(k), "damping": float(b), "speed": float(w)}
            all_failed = res is None and all(st == "failed" for st in statuses)
            no_orbit_points = no_orbit_points + 1 if all_failed else 0
            if res is None:
                out.append(_Evaluation(design, _NO_ORBIT, False, math.inf, math.inf))
                continue
            if hit:
                guess = w
            out.append(_assess(case, design, res))
    return out


def _force_range(
    model: Any, evaluations: list[_Evaluation], window: SpeedWindow
) -> tuple[float, float] | None:
    """Mean-force range over the scan's (k, b): least at the window's lowest speed,
    greatest at its highest (the mean force rises with ω), None without an orbit."""
    lows: list[float] = []
    highs: list[float] = []
    for kb in {(e.design["stiffness"], e.design["damping"]) for e in evaluations}:
        for w, into in ((window.low, lows), (window.high, highs)):
            r = solve_safely(model, kb[0], kb[1], w)
            if r.status == "ok":
                into.append(float(r.mean_force))
    if not lows or not highs:
        return None
    return min(lows), max(highs)


def _infeasibility(
    case: Case, evaluations: list[_Evaluation], window: SpeedWindow, model: Any
) -> ComplianceResult:
    """Name the binding requirement and what is reachable, from the scan."""
    req = case.requirements
    ok = [e for e in evaluations if e.result.status == "ok"]
    reachable: dict[str, float] = {}
    if ok:
        forces = [_value(e.result, "mean_force") for e in ok]
        span = _force_range(model, evaluations, window) if window.low < window.high else None
        lo_f, hi_f = span if span is not None else (min(forces), max(forces))
        reachable["mean_force_min"] = float(min(lo_f, *forces))
        reachable["mean_force_max"] = float(max(hi_f, *forces))
        taus = [t for t in (_value(e.result, "time_constant") for e in ok) if t > 0]
        if taus and np.isfinite(taus).any():
            reachable["time_constant_min"] = float(np.nanmin(taus))
    target = req.mean_force or 0.0
    tol = req.mean_force_tolerance
    if not ok:
        binding = ("speed window",)
        message = (
            "no admissible periodic push anywhere in the design space "
            f"(speeds {window.low:.1f}-{window.high:.1f} rad/s)"
        )
    elif not band_rows(req, reachable["mean_force_max"], tol)[0].met():  # band above reach
        binding = ("requirements.mean_force",)
        message = (
            f"the target mean force {target * 1e3:.2f} mN exceeds what the platform can "
            f"push in its speed window: at most "
            f"{reachable['mean_force_max'] * 1e3:.2f} mN "
            f"(reachable {reachable['mean_force_min'] * 1e3:.2f}-"
            f"{reachable['mean_force_max'] * 1e3:.2f} mN over speeds "
            f"{window.low:.1f}-{window.high:.1f} rad/s: from onset_margin x motion onset "
            f"{window.motion_onset:.1f} rad/s to the lesser of bounds.speed and "
            f"liftoff_margin x lift-off {window.upper_limit:.1f} rad/s; a steady push's mean "
            "force is the cycle mean of the ground friction on the platform, not the "
            "quasi-static blocking force)"
        )
    elif not band_rows(req, reachable["mean_force_min"], tol)[1].met():  # band below reach
        binding = ("requirements.mean_force",)
        onset_edge = req.onset_margin * window.motion_onset
        origin = (
            f"= onset_margin {req.onset_margin:g} x motion onset {window.motion_onset:.1f} "
            "rad/s: the mean force vanishes as the speed falls to motion onset"
            if window.low <= onset_edge * (1 + 1e-12)
            else "= bounds.speed low"
        )
        message = (
            f"the target mean force {target * 1e3:.2f} mN is below the smallest reachable "
            f"{reachable['mean_force_min'] * 1e3:.2f} mN within the speed window "
            f"(lowest admissible speed {window.low:.1f} rad/s {origin})"
        )
    else:
        near = [e for e in ok if abs(_value(e.result, "mean_force") / target - 1) <= 2 * tol]
        # τ of the near designs where it is known (a τ below one period meets the row)
        known: list[tuple[float | None, float | None]] = [
            (e.result.time_constant, e.result.time_constant_below) for e in near
        ]
        known = [t for t in known if t != (None, None)] if near else [(math.inf, None)]
        tau_rows = [r for tau, below in known for r in time_constant_row(req, tau, below)]
        tau_min = min((float(r.value) for r in tau_rows), default=math.inf)
        if tau_rows and not any(r.met() for r in tau_rows):
            binding = ("requirements.time_constant_max",)
            reachable["time_constant_min_at_target"] = tau_min
            message = (
                f"time_constant_max = {req.time_constant_max:g} s is too short: the shortest "
                f"time constant the stiffness bounds allow at the target force is "
                f"{tau_min:.3g} s"
            )
        elif tipped := _tipping_everywhere(case, near):
            geometry = case.platform.geometry
            assert geometry is not None
            # held, the needle's force alone unloads it; else the d'Alembert force does
            key = "needle_height" if tipped[2] else "com_height"
            binding = (f"platform.geometry.{key}",)
            message = (
                f"every design near the target force unloads the {tipped[0]} support "
                f"(least load {tipped[1] * 1e3:.3g} mN at best, the contact force at "
                f"needle_height {geometry.needle_height:g} m"
                + ("" if tipped[2] else
                   f" and the d'Alembert force of the sliding platform at com_height "
                   f"{geometry.com_height:g} m; held it would keep its load")
                + "; docs/model.md §2, §12 tipping)"
            )  # fmt: skip
        else:
            binding = (f"requirements.detachment ({req.detachment})",)
            message = "every design near the target force detaches from the object"
    return ComplianceResult(
        status=ComplianceStatus.INFEASIBLE,
        message=message,
        design={},
        predicted=None,
        binding=binding,
        reachable=reachable,
        window=window,
    )


def _tipping_everywhere(
    case: Case, evaluations: list[_Evaluation]
) -> tuple[str, float, bool] | None:
    """The support unloaded at every one of ``evaluations`` that meets the other rows
    (non-detachment, τ), its best least load [N] over them and whether the held
    platform's (a = 0) least load is negative too at that best one; None without
    geometry, without such evaluations, or where one of them keeps both supports
    loaded."""
    geometry = case.platform.geometry
    if geometry is None:
        return None
    worst: dict[str, float] = {}
    held: dict[str, float] = {}
    for e in evaluations:
        res = e.result
        others = metric_rows(case.requirements, res, time_constant=res.time_constant,
                             tolerance=case.requirements.mean_force_tolerance,
                             time_constant_below=res.time_constant_below)  # fmt: skip
        if not all(r.met() for r in others if not r.name.startswith("mean_force")):
            continue
        rows = tipping_rows(
            case,
            speed=e.design["speed"],
            min_force=float(res.min_force),
            max_force=float(res.max_force),
        )
        if all(r.met() for r in rows):
            return None
        still = support_load_minima(geometry, case.total_mass, case.actuator.unbalance,
                                    e.design["speed"], float(res.min_force),
                                    float(res.max_force))  # fmt: skip
        for r, h in zip(rows, still, strict=True):
            if float(r.value) > worst.get(r.name, -math.inf):
                worst[r.name], held[r.name] = float(r.value), float(h)
    if not worst:
        return None
    name, value = min(worst.items(), key=lambda kv: kv[1])
    return name.removeprefix("support_").removesuffix("_load"), value, held[name] < 0.0


def _ipopt_step(
    model: Any,
    case: Case,
    start: dict[str, float],
    box: dict[str, tuple[float, float]],
) -> tuple[dict[str, float], dict[str, Any]]:
    """One IPOPT solve of the problem within ``box`` around ``start``."""
    req = case.requirements
    opti = ca.Opti()
    # -- variables (k, b in log scale) ---------------------------------------------
    lk = opti.variable()
    lb = opti.variable()
    w = opti.variable()
    k, b = ca.exp(lk), ca.exp(lb)
    opti.set_initial(lk, math.log(start["stiffness"]))
    opti.set_initial(lb, math.log(max(start["damping"], 1e-12)))
    opti.set_initial(w, start["speed"])
    # -- model ---------------------------------------------------------------------
    mean_force, ripple, min_force, min_compression, tau, rms = model.function(k, b, w)
    # -- constraints ---------------------------------------------------------------
    target = req.mean_force
    assert target is not None
    rows = model_rows(
        case,
        speed=w,
        mean_force=mean_force,
        min_force=min_force,
        max_force=min_force + ripple,  # max F_c = min + ripple
        min_compression=min_compression,
        time_constant=tau,
        tolerance=optimiser_tolerance(req),
    )
    named: dict[str, Any] = {r.name: r.constraint() for r in rows}
    for c in named.values():
        opti.subject_to(c)
    bounds_dual: dict[str, Any] = {}
    for name, var, scale in (("stiffness", lk, "log"), ("damping", lb, "log"), ("speed", w, "")):
        lo, hi = box[name]
        if scale == "log":
            lo, hi = math.log(max(lo, 1e-12)), math.log(max(hi, 1e-12))
        bound = constrain(opti, var, lo, hi)
        if bound is not None:
            bounds_dual[name] = bound
    # -- objective -----------------------------------------------------------------
    opti.minimize((rms if req.objective == "rms_ripple" else ripple) / target)
    run = run_ipopt(opti, IPOPT_OPTIONS, w)
    if isinstance(run, str):  # failed before a first iterate
        return dict(start), {"stats": {"return_status": run}, "duals": {}, "target": target}
    value, stats = run
    dual = value
    design = {
        "stiffness": float(math.exp(float(value(lk)))),
        "damping": float(math.exp(float(value(lb)))),
        "speed": float(value(w)),
    }
    duals = {name: float(dual(opti.dual(c))) for name, c in named.items()}
    for name, c in bounds_dual.items():  # d(ripple/target)/d(log bound) for k, b; per rad/s for ω
        duals[f"{name}_bound"] = float(np.max(np.abs(np.atleast_1d(dual(opti.dual(c))))))
    return design, {"stats": stats, "duals": duals, "target": target}


def optimise_compliance(
    case: Case,
    *,
    grid: tuple[int, int, int] = (5, 3, 1),
    max_steps: int = 8,
    trust: float = 0.5,
    model: Any | None = None,
) -> ComplianceResult:
    """Minimum-ripple (k, b, ω) for the case's target mean force (docs/model.md §7, §8).

    Parameters
    ----------
    case
        The case; ``requirements.mean_force`` must be set.  Design variables with an
        entry in ``[bounds]`` are free, the others are fixed at the case's values.
    grid
        Points of the starting scan in k and b (the third entry is unused: the speed
        of each scan point is solved for the target force).
    max_steps
        Trust-region steps (IPOPT solve, sequence re-detection) at most.
    trust
        Half-width of the trust box in log(k), log(b) and relative ω.
    model
        A ``SteadyStateModel`` of this platform to reuse (it is built otherwise); only
        the requirements may differ between the calls that share it.
    """
    from centripush.models.periodic import steady_state_function

    require_case(case)
    grid = _grid_sizes(grid)
    max_steps = whole_argument("max_steps", max_steps, 1)
    trust = number_argument("trust", trust, positive=True)
    started = time.perf_counter()
    req = case.requirements
    if req.mean_force is None:
        raise ValueError("requirements.mean_force is required to optimise")
    window = speed_window(case)
    if window.empty or math.isnan(window.low):
        lim = platform_limits(case)
        return ComplianceResult(
            status=ComplianceStatus.INFEASIBLE,
            message=(
                f"empty speed window: motion onset x onset_margin = "
                f"{req.onset_margin * window.motion_onset:.1f} rad/s, lift-off x "
                f"liftoff_margin = {req.liftoff_margin * lim.upper_speed:.1f} rad/s"
                + (
                    f", bounds.speed = {list(case.bounds.speed)}"
                    if case.bounds.speed
                    else f", fixed actuator.speed = {case.actuator.speed}"
                )
            ),
            design={},
            predicted=None,
            binding=("speed window",),
            window=window,
        )
    if model is None:
        model = steady_state_function(case)
    scan = _scan(model, case, window, grid)
    feasible = [e for e in scan if e.feasible]
    if not feasible:
        near = sorted(scan, key=lambda e: e.violation)[:3]
        feasible_after = []
        for e in near:  # a feasible point may lie between grid points: try IPOPT from them
            if not math.isfinite(e.violation):
                continue
            refined = _refine(model, case, window, e.design, max_steps, trust)
            if refined is not None and refined[0].feasible:
                feasible_after.append(refined)
        if not feasible_after:
            return _infeasibility(case, scan, window, model)
        best_eval, info = min(feasible_after, key=lambda r: r[0].ripple)
    else:
        start = min(feasible, key=lambda e: e.ripple)
        refined = _refine(model, case, window, start.design, max_steps, trust)
        if refined is None or not refined[0].feasible or refined[0].ripple > start.ripple:
            best_eval, info = start, {"steps": 0, "duals": {}, "note": "grid point kept"}
        else:
            best_eval, info = refined
    constraints = _constraint_report(case, best_eval, info.get("duals", {}), window)
    active = tuple(c.name for c in constraints if c.active)
    info["scan_points"] = len(scan)
    info["scan_feasible"] = len(feasible)
    info["wall_time"] = time.perf_counter() - started
    return ComplianceResult(
        status=ComplianceStatus.OPTIMAL,
        message="optimal design found" + (f"; active: {', '.join(active)}" if active else ""),
        design=dict(best_eval.design),
        predicted=best_eval.result,
        constraints=constraints,
        binding=active,
        window=window,
        diagnostics=info,
    )


def _grid_sizes(grid: object) -> tuple[int, int, int]:
    """``grid`` of :func:`optimise_compliance`: three whole numbers >= 1 (points of the
    starting scan in k and b; the third unused); a scan of no point would be no search."""
    if not isinstance(grid, tuple | list) or len(grid) != 3:
        raise TypeError(f"grid: must be three whole numbers (k, b, speed), got {grid!r}")
    k, b, w = (whole_argument(f"grid[{i}]", n, 1) for i, n in enumerate(grid))
    return (k, b, w)


def _box(
    case: Case, window: SpeedWindow, centre: dict[str, float], trust: float
) -> dict[str, tuple[float, float]]:
    """The trust box around ``centre`` (problems.trust_region), a point for a fixed variable."""
    free = _free(case)
    box: dict[str, tuple[float, float]] = {}
    for name, _ in VARIABLES:
        c = centre[name]
        if name == "speed":
            box[name] = trust_speed(c, window.low, window.high, trust)
        elif (bound := free[name]) is None:
            box[name] = (c, c)
        else:
            box[name] = trust_log(c, bound[0], bound[1], trust)
    return box


def _refine(
    model: Any,
    case: Case,
    window: SpeedWindow,
    start: dict[str, float],
    max_steps: int,
    trust: float,
) -> tuple[_Evaluation, dict[str, Any]] | None:
    """Trust-region IPOPT steps from ``start`` (problems.trust_region), re-detecting the
    mode sequence each time.  A step accepted inside the box, or one that barely moved,
    is a local optimum."""

    def step(current: _Evaluation, trust: float) -> Trial[_Evaluation]:
        box = _box(case, window, current.design, trust)
        design, step_info = _ipopt_step(model, case, current.design, box)
        # an iterate from a failed solve may lie outside the box: bring it back in
        design = {n: min(max(design[n], box[n][0]), box[n][1]) for n, _ in VARIABLES}
        candidate = _evaluate(model, case, design)  # re-detects the sequence
        at_edge = _at_trust_edge(case, window, box, design)
        status = step_info["stats"].get("return_status")
        return Trial(candidate, status, (step_info["duals"], at_edge))

    def done(trial: Trial[_Evaluation], previous: _Evaluation, trust: float) -> bool:
        pairs = [(trial.candidate.design[n], previous.design[n]) for n, _ in VARIABLES]
        return log_move(pairs) < 1e-7 or not trial.info[1]

    out = refine(_evaluate(model, case, start), step, done=done, max_steps=max_steps, trust=trust)
    duals = out.accepted.info[0] if out.accepted is not None else {}
    return out.point, {"steps": out.steps, "duals": duals, "ipopt": out.statuses}


def _at_trust_edge(
    case: Case, window: SpeedWindow, box: dict[str, tuple[float, float]], design: dict[str, float]
) -> bool:
    """Whether a variable stopped on an edge of the trust box that is not a true bound."""
    free = _free(case)
    for name, (lo, hi) in box.items():
        if lo == hi:
            continue
        true_lo, true_hi = (window.low, window.high) if name == "speed" else free[name]  # type: ignore[misc]
        x = design[name]
        if lo > true_lo * (1 + 1e-9) and x <= lo * (1 + 1e-6):
            return True
        if hi < true_hi * (1 - 1e-9) and x >= hi * (1 - 1e-6):
            return True
    return False


def _constraint_report(
    case: Case, ev: _Evaluation, duals: dict[str, float], window: SpeedWindow
) -> tuple[ConstraintReport, ...]:
    """Margins and multipliers at the design; multipliers in N of ripple per unit bound."""
    req = case.requirements
    target = req.mean_force or 1.0
    out = []
    for row in orbit_rows(case, ev.result, ev.design["speed"]) + _variable_rows(
        case, ev.design, window
    ):
        # multipliers: the problem was scaled by 1/target (objective), each requirement
        # row by 1/scale; the bounds of log-scaled k, b are per unit log, so their dual
        # is divided by the value to get N of ripple per unit of the bound
        variable = row.name.rsplit("_", 1)[0]
        if variable in UNITS:
            scale = 1.0 if variable == "speed" else ev.design[variable]
            mult = duals.get(f"{variable}_bound", 0.0) * target / scale
            # the bound's dual also carries the trust box: count it only on a true bound
            lo, hi = (window.low, window.high) if variable == "speed" else _free(case)[variable]  # type: ignore[misc]
            x = ev.design[variable]
            at_lo = x - lo <= 1e-6 * max(abs(lo), 1e-12)
            at_hi = hi - x <= 1e-6 * max(abs(hi), 1e-12)
            mult = (
                (mult if at_lo else 0.0)
                if row.sense == ">="
                else (mult if at_hi and not at_lo else 0.0)
            )
        else:
            dual = duals.get(row.name, 0.0)
            mult = dual if row.scale == target else dual * target / row.scale
        margin = float(row.margin)
        out.append(
            ConstraintReport(
                name=row.name,
                value=float(row.value),
                bound=row.bound,
                sense=row.sense,
                margin=margin,
                multiplier=abs(mult),
                active=margin <= ACTIVE_MARGIN * max(abs(row.bound), 1e-12) or abs(mult) > 1e-8,
                note=row.note,
            )
        )
    return tuple(out)
