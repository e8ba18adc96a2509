"""Robust design over uncertain platform values (docs/model.md §10).

The case's ``[uncertainty]`` names uncertain case values (intervals or distributions).
A robust design shares k and b (and the base sized for k) between every scenario and
chooses the motor speed per scenario (``requirements.robust = "retune"``: the operator
sets it on the bench) or once for all (``"fixed"``).  It meets every requirement row of
:mod:`problems.requirements` (force band, non-detachment, τ, speed window with the onset
margin, lift-off) at every scenario and minimises the worst scenario's objective.

**Scenarios.** The candidates are the centre and the corners of the scenario box
(intervals as given, a normal distribution at mean ± 2 std).  The selection starts
with the centre and the corners that the nominal optimum at the centre violates (most
violated first), at most ``requirements.robust_points``; after each solve the
candidate the design violates most (with ω retuned for it, in ``"retune"`` mode) is
added, or, when none is violated, the candidate whose objective exceeds the design's
worst (it would be the worst scenario), until there is neither or ``robust_points`` are
used; a candidate left out that way is named in the message.

**The problem** (CasADi Opti, IPOPT), in labelled blocks like
:mod:`problems.compliance`: variables log k, log b, one ω per scenario (one ω in
``"fixed"`` mode) and the epigraph variable t; the exact periodic model of each
scenario (``SteadyStateModel.function`` of that scenario's platform); the requirement
rows at every scenario; t >= objective_s / F* for every s; minimise t.  The periodic
functions are exact for the mode sequence they were built for, so the solve is the
trust-region sequence of :mod:`problems.compliance`: each IPOPT step is boxed around the
current point, every scenario is re-solved with sequence detection, a step is kept when
it is feasible and lowers the worst objective (or lowers the violation of an
infeasible point).  In ``"retune"`` mode the start is the best point of a 5 x 3 scan
over (k, b) with every scenario's ω from the retuning rule.

**One speed** (``"fixed"``).  The speeds at which a (k, b) meets every row at every
scenario can be a window of a fraction of a rad/s at 1000 rad/s, too thin for a local
search to be relied on to land in.  So every (k, b) tried is reduced to that window
exactly (:func:`problems.fixed_speed.speed_interval`: each scenario's band interval,
their intersection with the speed windows, the other rows checked over it) and scored at
its best sample; the search over (k, b) is the same 5 x 3 scan, then, when no scan point
is feasible, Nelder–Mead in the free ones of log k, log b on the least violation over the
interval (from the two least-violating scan points, :data:`FIXED_SEARCH_EVALUATIONS`
evaluations each, stopping at the first feasible point); from the best feasible point,
ω is chosen within its interval to minimise the worst objective (bounded Brent) and the
trust-region IPOPT steps above polish (k, b, ω) together.  The widest-box bisection of
an infeasible problem asks the same search, so it never calls a box infeasible for which
the scan or the Nelder–Mead search holds a point with a non-empty interval.

**Retuning rule.** The design carries one force F_aim (``retune_force``, within the
optimiser's band, a variable of the problem); for a scenario or a draw, ω is the speed
in that scenario's speed window at which the periodic model's mean force equals F_aim
(safeguarded Newton with the exact dF̄/dω, ``problems.compliance``; relative 1e-6): on
the bench, the operator turns the speed until the sensor reads F_aim.  The scenario
problem holds F̄_s = F_aim at every scenario, so the scenarios' ω are the rule's.  In
``"fixed"`` mode the speed is the design's.

**Infeasible** robust problems name the scenario and the requirement row with the
largest violation at the least-violating point found, and the widest scaled box that
is feasible: the half-widths of every uncertain value scaled by s in [0, 1] about the
centre, s found by bisection (``SCALE_STEPS`` halvings) on the feasibility of the
robust problem.

**Yield**: the fraction of ``requirements.yield_draws`` seeded draws (seed
:data:`YIELD_SEED`; intervals uniform, normals as given) that meet every requirement on
the periodic model in the user's band, with ω from the retuning rule (``"retune"``) or
the design's ω (``"fixed"``), and its Wilson score 95 % interval.  The speed window of a
draw needs its motion-onset speed (hybrid runs); it is computed only for draws whose ω
lies within 10 % of ``onset_margin`` times the largest onset of the scenarios, or that
lie outside the scenario box (the onset rises with μ and with the mass, so inside the
box the largest corner onset bounds it).
"""

from __future__ import annotations

import itertools
import math
import time
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING, Any

import casadi as ca
import numpy as np
from scipy.optimize import minimize, minimize_scalar

from centripush.models import display
from centripush.models.parameters import Case, ParameterError, Uncertainty, replace_dotted
from centripush.models.periodic import SteadyStateModel, periodic_json, steady_state_function
from centripush.models.platform import platform_limits
from centripush.models.status import ResultStatus
from centripush.problems.compliance import (
    FEASIBILITY_TOLERANCE,
    UNITS,
    SpeedWindow,
    model_rows,
    optimise_compliance,
    orbit_rows,
    solve_safely,
    speed_for_force,
    speed_window,
)
from centripush.problems.fixed_speed import SpeedInterval, assess_scenario, speed_interval
from centripush.problems.requirements import (
    Requirement,
    bound_rows,
    optimiser_tolerance,
    speed_rows,
)
from centripush.problems.sensitivity import FRICTION_CALIBRATION_WIDTH
from centripush.problems.trust_region import (
    IPOPT_OPTIONS,
    Trial,
    better,
    constrain,
    log_move,
    refine,
    run_ipopt,
    trust_log,
    trust_speed,
)

if TYPE_CHECKING:
    import matplotlib.figure

__all__ = [
    "ROBUST_KEYS",
    "SCALE_STEPS",
    "YIELD_SEED",
    "RobustResult",
    "RobustStatus",
    "ScenarioOutcome",
    "YieldEstimate",
    "candidate_scenarios",
    "optimise_robust",
    "retune_speed",
    "robust_mode",
    "scenario_speed",
    "wilson_interval",
    "with_scenarios",
    "yield_estimate",
]

#: the ``robust`` and ``sensitivities`` keys of ``optimise --json`` (docs/json.md):
#: (key, unit, meaning), nested keys dotted
ROBUST_KEYS: tuple[tuple[str, str, str], ...] = (
    ("robust", "table", "with [uncertainty]: the robust design (docs/model.md §10); else null"),
    ("robust.status", "–", '"optimal" or "infeasible" (the scenario problem)'),
    ("robust.message", "–", "what was solved; the binding scenario and requirement if infeasible"),
    ("robust.mode", "–", '"retune" (ω per scenario) or "fixed" (one ω)'),
    (
        "robust.retune_force",
        "N",
        '"retune": the mean force every scenario\'s ω is set for (the retuning rule); else null',
    ),
    (
        "robust.scenarios",
        "list",
        "each scenario used: `values` {case key: value}, `speed` (rad/s), `predicted` (the "
        "`periodic` keys), `verified` (the `simulate` keys), `verified_ok`",
    ),
    ("robust.worst", "table", "`objective` (N, the largest ripple) and its `scenario` values"),
    (
        "robust.yield",
        "table",
        "`value`: fraction of `draws` periodic-model draws meeting every requirement; `low`, "
        "`high`: its Wilson score 95 % interval",
    ),
    ("robust.binding", "table", "infeasible: the `scenario` and `requirement` that bind"),
    (
        "robust.feasible_box",
        "table",
        "infeasible: the widest scaled box {case key: [low, high]} that is feasible; null "
        "if even the centre is not",
    ),
    (
        "sensitivities",
        "table",
        "of a nominal design: `values` of the parameters, then d`mean_force` (N), "
        "d`ripple` (N), d`time_constant` (s) per unit of `friction`, `friction_static`, "
        "`friction_tied` (μ_s = μ), `mass` (kg), `unbalance` (m_e r, kg·m), `stiffness`, "
        "`damping`, `speed` (0 where the whole effect is at rounding level; the τ column "
        "null where the push settles within one period); null for a robust design",
    ),
    (
        "sensitivities.friction_range",
        "table",
        "`nominal`, `low`, `high` μ between which the design (k, b, ω unchanged) meets the "
        "force band and τ on the periodic model (μ_s shifted alike), `delta` = the largest "
        "symmetric Δμ, `width` = high − low, `met` (false: it misses them at its own μ), "
        "`binding_low`, `binding_high` (the rows that fail beyond)",
    ),
    (
        "sensitivities.mass_range",
        "table",
        "the same for the platform mass M (kg): `nominal`, `low`, `high`, `delta`, `width`, "
        "`met`, `binding_low`, `binding_high`",
    ),
    (
        "sensitivities.fragile",
        "bool",
        f"the friction range does not hold the design's μ ± {FRICTION_CALIBRATION_WIDTH / 2:g} "
        "(what a tilt test calibrates; `problems.sensitivity.FRICTION_CALIBRATION_WIDTH`): "
        "design robustly (docs/robust-design.md)",
    ),
)

#: seed of the yield draws
YIELD_SEED = 1
#: bisection steps on the box scale of an infeasible robust problem (resolution 2^-6)
SCALE_STEPS = 6
#: relative accuracy of the retuning rule's mean force
RETUNE_TOL = 1e-6
#: Nelder–Mead evaluations per start of the "fixed" mode's search for a feasible (k, b)
FIXED_SEARCH_EVALUATIONS = 60
#: bounded-Brent iterations choosing the ω of a "fixed" design within its speed interval
FIXED_SPEED_EVALUATIONS = 20
#: two-sided 95 % normal quantile (Wilson interval)
_Z95 = 1.959963984540054


class RobustStatus(ResultStatus):
    """Outcome of :func:`optimise_robust`."""

    OPTIMAL = (
        "optimal",
        True,
        "a (locally) minimum worst-case design meets every requirement at every scenario used",
    )
    INFEASIBLE = (
        "infeasible",
        False,
        "no shared design meets every requirement at every scenario; binding names the "
        "scenario and requirement, feasible_box the widest scaled box that is feasible",
    )


def robust_mode(case: Case) -> str:
    """The robust mode of a case with [uncertainty]: ``requirements.robust`` or "retune"."""
    return case.requirements.robust or "retune"


@dataclass(frozen=True)
class ScenarioOutcome:
    """One scenario of a robust design."""

    values: dict[str, float]  # uncertain key -> value
    case: Case  # the scenario's case (the design not applied)
    speed: float  # rad/s, this scenario's ω
    predicted: Any  # models.periodic.PeriodicResult at (k, b, ω)
    violation: float  # scaled violation of its rows (0 when met)
    objective: float  # N, the minimised ripple at this scenario
    worst_row: str | None = None  # the most violated row (None when met)
    verification: Any | None = None  # problems.verification.VerificationResult

    def to_dict(self) -> dict[str, Any]:
        """The entry of ``robust.scenarios`` (docs/json.md)."""
        ver = None if self.verification is None else self.verification.to_dict()
        return {
            "values": dict(self.values),
            "speed": self.speed,
            "predicted": None if not self.predicted.ok else periodic_json(self.predicted),
            "verified": None if ver is None else ver["verified"],
            "verified_ok": None if ver is None else ver["verified_ok"],
        }


@dataclass(frozen=True)
class YieldEstimate:
    """The yield of a robust design: draws meeting every requirement, Wilson 95 %."""

    value: float  # –, fraction of the draws that meet every requirement
    low: float  # –, Wilson score interval, 95 %
    high: float
    draws: int
    met: int
    failures: dict[str, int] = field(default_factory=dict)  # failed row -> count

    def to_dict(self) -> dict[str, Any]:
        return {"value": self.value, "low": self.low, "high": self.high, "draws": self.draws}


@dataclass(frozen=True)
class RobustResult:
    """Outcome of :func:`optimise_robust`; scenarios only when ``ok``."""

    status: RobustStatus
    message: str
    mode: str  # "retune" | "fixed"
    design: dict[str, float]  # stiffness, damping, speed (the centre scenario's ω)
    retune_force: float | None = None  # N, "retune": the mean force every ω is set for
    scenarios: tuple[ScenarioOutcome, ...] = ()
    worst: int | None = None  # index of the worst scenario (objective)
    candidates: int = 0  # centre and corners of the box
    unmet: tuple[dict[str, float], ...] = ()  # candidates left out that the design violates
    binding: dict[str, Any] = field(default_factory=dict)  # infeasible: scenario, requirement
    feasible_box: dict[str, list[float]] | None = None  # infeasible: widest feasible box
    feasible_scale: float | None = None  # its half-widths over the case's
    yield_: YieldEstimate | None = None
    diagnostics: dict[str, Any] = field(default_factory=dict)

    @property
    def ok(self) -> bool:
        return self.status.ok

    @property
    def worst_objective(self) -> float | None:
        """N, the largest objective over the scenarios."""
        return None if self.worst is None else self.scenarios[self.worst].objective

    def _rows(self) -> list[display.Row]:
        d = self.design
        verified = [s.verification for s in self.scenarios if s.verification is not None]
        rows: list[display.Row] = [
            ("mode", self.mode, "text"),
            ("stiffness k", d.get("stiffness"), "stiffness"),
            ("damping b", d.get("damping"), "damping"),
            ("speed ω (centre)", d.get("speed"), "speed"),
            ("scenarios", len(self.scenarios), "count"),
            ("worst objective", self.worst_objective, "force"),
            ("verified", f"{sum(v.ok for v in verified)} of {len(verified)}", "text"),
        ]
        if self.yield_ is not None:
            rows.append(("yield", f"{100 * self.yield_.value:.1f} %", "text"))
        return rows

    def __repr__(self) -> str:
        keep = ("stiffness k", "damping b", "speed ω (centre)", "worst objective")
        rows = [r for r in self._rows() if r[0] in keep] if self.ok else []
        return display.repr_line("RobustResult", self.status, rows)

    def _repr_html_(self) -> str:
        return display.html_table(
            f"Robust design ({self.mode})", self.status, self.message, self._rows(), self.ok
        )

    def plot(self) -> matplotlib.figure.Figure:
        """Mean force and ripple of every scenario, predicted (periodic model) and verified
        (hybrid simulation), with the required force band (a new Figure, no pyplot).
        ``ValueError`` when there are no scenarios (an infeasible design)."""
        if not self.scenarios:
            raise ValueError(f"no scenarios to plot: {self.status}: {self.message}")
        fig = display.new_figure(9.0, 3.6)
        ax_f, ax_r = fig.subplots(1, 2)
        x = np.arange(len(self.scenarios))
        unit = display.UNITS["force"][0]
        for ax, metric, name in ((ax_f, "mean_force", "mean force F̄"), (ax_r, "ripple", "ripple")):
            pred = [getattr(s.predicted, metric) for s in self.scenarios]
            sims = [
                None if s.verification is None or s.verification.static.steady is None
                else getattr(s.verification.static.steady, metric)
                for s in self.scenarios
            ]  # fmt: skip
            show = [math.nan if v is None else display.scaled(v, "force") for v in pred]
            ax.plot(x, show, "o", label="predicted (periodic)")
            shown = [math.nan if v is None else display.scaled(v, "force") for v in sims]
            ax.plot(x, shown, "x", ms=8, label="verified (hybrid)")
            ax.set_ylabel(f"{name} [{unit}]")
            ax.set_xlabel("scenario")
            ax.set_xticks(x)
        req = self.scenarios[0].case.requirements
        if req.mean_force is not None:
            lo, hi = (display.scaled(req.mean_force * (1 + s), "force")
                      for s in (-req.mean_force_tolerance, req.mean_force_tolerance))  # fmt: skip
            ax_f.axhspan(lo, hi, color="0.9", zorder=0, label="force band")
        ax_f.legend(fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.2), ncol=3,
                    frameon=False)  # fmt: skip
        ax_f.set_title(f"robust design ({self.mode})", fontsize=10)
        return fig

    def to_dict(self) -> dict[str, Any]:
        """The ``robust`` block of ``optimise --json`` (docs/json.md)."""
        worst = None
        if self.worst is not None:
            worst = {
                "objective": self.worst_objective,
                "scenario": dict(self.scenarios[self.worst].values),
            }
        return {
            "status": self.status.value,
            "message": self.message,
            "mode": self.mode,
            "retune_force": self.retune_force,
            "scenarios": [s.to_dict() for s in self.scenarios],
            "worst": worst,
            "yield": None if self.yield_ is None else self.yield_.to_dict(),
            "binding": dict(self.binding),
            "feasible_box": self.feasible_box,
        }


# ---------------------------------------------------------------------------------------
# scenarios
# ---------------------------------------------------------------------------------------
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
class _Scenario:
    """A scenario's case, model and speed window (mutable: the model is warm)."""

    values: dict[str, float]
    case: Case
    model: SteadyStateModel
    window: SpeedWindow


def _scenario(case: Case, values: dict[str, float], template: SteadyStateModel) -> _Scenario:
    sc = replace_dotted(case, dict(values))
    return _Scenario(dict(values), sc, template.for_case(sc), speed_window(sc))


def retune_speed(
    model: SteadyStateModel,
    k: float,
    b: float,
    target: float,
    window: SpeedWindow,
    guess: float | None = None,
) -> tuple[float, Any, bool]:
    """The retuning rule (module docstring): ``(ω, periodic result, hit)``."""
    return speed_for_force(model, k, b, target, window, guess, rel_tol=RETUNE_TOL)


def _kb_rows(case: Case, k: float, b: float) -> list[Requirement]:
    rows: list[Requirement] = []
    for name, x in (("stiffness", k), ("damping", b)):
        bound = getattr(case.bounds, name)
        if bound is not None:
            rows += bound_rows(name, x, bound[0], bound[1], UNITS[name])
    return rows


@dataclass
class _Point:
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


def _point(
    case: Case,
    scs: list[_Scenario],
    k: float,
    b: float,
    speeds: list[float],
    tolerance: float,
    aim: float = 1.0,
) -> _Point:
    got = [assess_scenario(sc, k, b, w, tolerance) for sc, w in zip(scs, speeds, strict=True)]
    kbv = sum(r.violation() for r in _kb_rows(case, k, b))
    return _Point(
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


def _speeds_for(
    case: Case, scs: list[_Scenario], k: float, b: float, guess: list[float] | None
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


def _common_window(scs: list[_Scenario]) -> SpeedWindow:
    low = max(sc.window.low for sc in scs)
    high = min(sc.window.high for sc in scs)
    w0 = scs[0].window
    return SpeedWindow(low=low, high=high, motion_onset=w0.motion_onset, upper_limit=w0.upper_limit)


# ---------------------------------------------------------------------------------------
# the scenario problem
# ---------------------------------------------------------------------------------------
def _ipopt_step(
    case: Case, scs: list[_Scenario], mode: str, start: _Point, box: dict[str, Any]
) -> tuple[float, float, list[float], float, str]:
    """One IPOPT solve of the scenario problem within ``box`` around ``start``."""
    req = case.requirements
    target = req.mean_force
    assert target is not None
    tol = optimiser_tolerance(req)
    opti = ca.Opti()
    # -- variables: shared log k, log b; ω per scenario (one when fixed); epigraph t -------
    lk, lb, t = opti.variable(), opti.variable(), opti.variable()
    n_w = 1 if mode == "fixed" else len(scs)
    ws = [opti.variable() for _ in range(n_w)]
    k, b = ca.exp(lk), ca.exp(lb)
    opti.set_initial(lk, math.log(start.k))
    opti.set_initial(lb, math.log(max(start.b, 1e-12)))
    for w, w0 in zip(ws, start.speeds, strict=False):
        opti.set_initial(w, w0)
    opti.set_initial(t, start.worst / target if math.isfinite(start.worst) else 1.0)
    aim = opti.variable()  # F_aim / F*: every retuned scenario's mean force
    opti.set_initial(aim, start.aim)
    opti.subject_to(opti.bounded(1 - tol, aim, 1 + tol))
    # -- the periodic model and the requirement rows of every scenario -------------------
    for i, sc in enumerate(scs):
        w = ws[0 if mode == "fixed" else i]
        mean_force, ripple, min_force, min_compression, tau, rms = sc.model.function(k, b, w)
        rows = model_rows(
            sc.case,
            speed=w,
            mean_force=mean_force,
            min_force=min_force,
            max_force=min_force + ripple,  # max F_c = min + ripple
            min_compression=min_compression,
            time_constant=tau,
            tolerance=tol,
        )
        for r in rows:
            opti.subject_to(r.constraint())
        if mode == "retune":  # the retuning rule: ω_s puts F̄_s on the design's F_aim
            opti.subject_to(mean_force / target == aim)
        objective = rms if req.objective == "rms_ripple" else ripple
        opti.subject_to(objective / target <= t)
    # -- bounds: the trust box (within the bounds and every speed window) ----------------
    for name, var in (("stiffness", lk), ("damping", lb)):
        constrain(opti, var, *(math.log(max(v, 1e-12)) for v in box[name]))
    for w, (lo, hi) in zip(ws, box["speed"], strict=True):
        opti.subject_to(opti.bounded(lo, w, hi))
    # -- objective -----------------------------------------------------------------------
    opti.minimize(t)
    run = run_ipopt(opti, IPOPT_OPTIONS, ws[0])
    if isinstance(run, str):
        return start.k, start.b, list(start.speeds), start.aim, run
    value, stats = run
    speeds = [float(value(w)) for w in ws]
    if mode == "fixed":
        speeds = speeds * len(scs)
    return (
        math.exp(float(value(lk))),
        math.exp(float(value(lb))),
        speeds,
        float(value(aim)) if mode == "retune" else 1.0,
        str(stats.get("return_status")),
    )


def _box(case: Case, scs: list[_Scenario], mode: str, p: _Point, trust: float) -> dict[str, Any]:
    """The trust box around ``p`` (problems.trust_region): one speed interval per
    scenario, or one in the scenarios' common window when the speed is fixed."""
    box: dict[str, Any] = {}
    for name, x in (("stiffness", p.k), ("damping", p.b)):
        bound = getattr(case.bounds, name)
        box[name] = (x, x) if bound is None else trust_log(x, bound[0], bound[1], trust)
    windows = [_common_window(scs)] if mode == "fixed" else [sc.window for sc in scs]
    speeds = p.speeds[:1] if mode == "fixed" else p.speeds
    box["speed"] = [
        trust_speed(w, win.low, win.high, trust) for win, w in zip(windows, speeds, strict=True)
    ]
    return box


def _refine(
    case: Case,
    scs: list[_Scenario],
    mode: str,
    start: _Point,
    tol: float,
    max_steps: int = 8,
    trust: float = 0.5,
) -> tuple[_Point, list[str]]:
    """Trust-region IPOPT steps from ``start`` (problems.trust_region); a step that
    barely moves (k, b) is a local optimum."""

    def step(current: _Point, trust: float) -> Trial[_Point]:
        box = _box(case, scs, mode, current, trust)
        k, b, speeds, aim, status = _ipopt_step(case, scs, mode, current, box)
        k = min(max(k, box["stiffness"][0]), box["stiffness"][1])
        b = min(max(b, box["damping"][0]), box["damping"][1])
        return Trial(_point(case, scs, k, b, speeds, tol, aim), status)

    def done(trial: Trial[_Point], previous: _Point, trust: float) -> bool:
        new = trial.candidate
        return log_move([(new.k, previous.k), (new.b, previous.b)]) < 1e-7

    out = refine(start, step, done=done, max_steps=max_steps, trust=trust)
    return out.point, out.statuses


def _scan_axes(case: Case) -> list[list[float]]:
    """The start scan's k and b values: 5 and 3 log-spaced over the bounds (else the case's)."""
    axes = []
    for name, n in (("stiffness", 5), ("damping", 3)):
        bound = getattr(case.bounds, name)
        x = getattr(case.manipulator, name)
        axes.append([x] if bound is None else list(np.geomspace(max(bound[0], 1e-9), bound[1], n)))
    return axes


class _Found(Exception):
    """A feasible point met inside the feasibility search of :func:`_solve_fixed`."""

    def __init__(self, point: _Point):
        super().__init__("feasible")
        self.point = point


def _best_speed(
    case: Case, scs: list[_Scenario], p: _Point, iv: SpeedInterval, tol: float
) -> _Point:
    """The point at (k, b) whose ω, within the feasible interval, minimises the worst
    objective (bounded Brent to 1e-3 of the interval's width); ``p`` if that is no better."""
    if not iv.ok or iv.high - iv.low <= 1e-9 * iv.high:
        return p

    def worst(w: float) -> float:
        q = _point(case, scs, p.k, p.b, [w] * len(scs), tol)
        return q.worst if q.feasible else math.inf

    got = minimize_scalar(
        worst, bounds=(iv.low, iv.high), method="bounded",
        options={"xatol": 1e-3 * (iv.high - iv.low), "maxiter": FIXED_SPEED_EVALUATIONS},
    )  # fmt: skip
    q = _point(case, scs, p.k, p.b, [float(got.x)] * len(scs), tol)
    return q if better(q, p) else p


def _solve_fixed(
    case: Case,
    scs: list[_Scenario],
    start: tuple[float, float] | None,
    feasibility_only: bool = False,
) -> tuple[_Point, dict[str, Any]]:
    """The "fixed" scenario problem (module docstring): every (k, b) tried is reduced to
    its exact interval of admissible speeds (:func:`problems.fixed_speed.speed_interval`);
    the scan start, a Nelder–Mead search in log k, log b on the least violation over the
    interval when no scan point is feasible, the best ω within the interval, then the
    trust-region IPOPT steps."""
    req = case.requirements
    tol = optimiser_tolerance(req)
    target = req.mean_force
    assert target is not None
    evaluated: list[tuple[_Point, SpeedInterval]] = []
    guess: list[float | None] = [None]

    def evaluate(k: float, b: float) -> _Point:
        iv = speed_interval(scs, k, b, target=target, tolerance=tol, guess=guess[0])
        p = _point(case, scs, k, b, [iv.speed] * len(scs), tol)
        evaluated.append((p, iv))
        if iv.ok:
            guess[0] = 0.5 * (iv.low + iv.high)
        return p

    def info(**extra: Any) -> dict[str, Any]:
        scan = evaluated[: len(grid)]
        return {
            "scan_points": len(scan),
            "scan_feasible": sum(p.feasible for p, _ in scan),
            "search_points": len(evaluated) - len(scan),
            "interval_solves": sum(iv.solves for _, iv in evaluated),
            "monotone": all(iv.monotone for _, iv in evaluated),
            **extra,
        }

    axes = _scan_axes(case)
    grid = [start] if start is not None else []
    grid += [(float(k), float(b)) for b in axes[1] for k in axes[0]]
    pts = []
    for k, b in grid:
        pts.append(evaluate(k, b))
        if feasibility_only and pts[-1].feasible:
            return pts[-1], info()
    feasible = [p for p in pts if p.feasible]
    if not feasible:
        found = _feasibility_search(case, pts, evaluate)
        if found is None:
            return min(evaluated, key=lambda e: e[0].violation)[0], info()
        feasible = [found]
        if feasibility_only:
            return found, info()
    best = min(feasible, key=lambda p: p.worst)
    iv = next(iv for p, iv in evaluated if p is best)
    best = _best_speed(case, scs, best, iv, tol)
    got, log = _refine(case, scs, "fixed", best, tol, max_steps=8)
    return (got if better(got, best) else best), info(ipopt=log)


def _feasibility_search(case: Case, pts: list[_Point], evaluate: Any) -> _Point | None:
    """Nelder–Mead in the free ones of log k, log b on the least violation over the
    speed interval, from the two least-violating scan points; the first feasible point met
    (None if none within :data:`FIXED_SEARCH_EVALUATIONS` evaluations per start)."""
    free = [(i, getattr(case.bounds, name)) for i, name in enumerate(("stiffness", "damping"))]
    free = [(i, bound) for i, bound in free if bound is not None]
    if not free:
        return None
    starts = sorted((p for p in pts if math.isfinite(p.violation)), key=lambda p: p.violation)
    for s in starts[:2]:
        x0 = [math.log(max((s.k, s.b)[i], 1e-12)) for i, _ in free]
        limits = [(math.log(max(lo, 1e-12)), math.log(hi)) for _, (lo, hi) in free]

        def violation(x: np.ndarray, s: _Point = s) -> float:
            kb = [s.k, s.b]
            for (i, _), xi in zip(free, x, strict=True):
                kb[i] = math.exp(float(xi))
            p = evaluate(kb[0], kb[1])
            if p.feasible:
                raise _Found(p)
            return p.violation if math.isfinite(p.violation) else 1e6

        simplex = [x0]
        for j, (_, hi) in enumerate(limits):
            step = 0.3 if x0[j] + 0.3 <= hi else -0.3
            simplex.append([x + (step if m == j else 0.0) for m, x in enumerate(x0)])
        try:
            minimize(
                violation, x0, method="Nelder-Mead", bounds=limits,
                options={"initial_simplex": np.array(simplex), "maxfev": FIXED_SEARCH_EVALUATIONS,
                         "xatol": 1e-4, "fatol": 0.0},
            )  # fmt: skip
        except _Found as found:
            return found.point
    return None


def _solve_set(
    case: Case,
    scs: list[_Scenario],
    mode: str,
    start: tuple[float, float] | None,
    feasibility_only: bool = False,
) -> tuple[_Point, dict[str, Any]]:
    """The scenario problem over ``scs``: scan start (or ``start``), then refinement.

    From an infeasible start the refinement takes at most 4 steps per start (3 starts);
    ``feasibility_only``: return the first feasible point found (the bisection of
    :func:`_feasible_scale` asks only whether one exists)."""
    if mode == "fixed":
        return _solve_fixed(case, scs, start, feasibility_only)
    tol = optimiser_tolerance(case.requirements)
    pts: list[_Point] = []
    if start is not None:
        k, b = start
        pts.append(_point(case, scs, k, b, _speeds_for(case, scs, k, b, None), tol))
    axes = _scan_axes(case)
    guess: list[float] | None = None
    for b in axes[1]:
        for k in axes[0]:
            speeds = _speeds_for(case, scs, float(k), float(b), guess)
            p = _point(case, scs, float(k), float(b), speeds, tol)
            pts.append(p)
            if all(math.isfinite(v) for v in p.violations):
                guess = speeds
    feasible = [p for p in pts if p.feasible]
    if feasible and feasibility_only:
        return feasible[0], {"scan_points": len(pts), "scan_feasible": len(feasible)}
    if feasible:
        starts = [min(feasible, key=lambda p: p.worst)]
    else:
        starts = sorted(pts, key=lambda p: p.violation)[:3]
    best: _Point | None = None
    logs: list[str] = []
    for s in starts:
        if not math.isfinite(s.violation):
            continue
        got, log = _refine(case, scs, mode, s, tol, max_steps=8 if s.feasible else 4)
        logs += log
        if best is None or better(got, best):
            best = got
        if best.feasible:
            break
    if best is None:
        best = starts[0]
    return best, {"scan_points": len(pts), "scan_feasible": len(feasible), "ipopt": logs}


def _worst_violator(
    case: Case, cands: list[_Scenario], mode: str, p: _Point, design_speed: float
) -> tuple[int, float, str | None] | None:
    """The candidate most violated by (k, b) (ω retuned for it in "retune" mode); without
    a violated one, the candidate whose objective exceeds the design's worst the most
    (it would be the worst scenario); None when neither exists."""
    tol = optimiser_tolerance(case.requirements)
    target = case.requirements.mean_force
    assert target is not None
    worst: tuple[int, float, str | None] | None = None
    above: tuple[int, float, str | None] | None = None
    for i, sc in enumerate(cands):
        w = design_speed
        if mode == "retune":
            w, _, _ = retune_speed(sc.model, p.k, p.b, p.aim * target, sc.window, design_speed)
        _, viol, objective, row = assess_scenario(sc, p.k, p.b, w, tol)
        if viol > FEASIBILITY_TOLERANCE and (worst is None or viol > worst[1]):
            worst = (i, viol, row)
        excess = objective / p.worst - 1.0
        if excess > 1e-6 and (above is None or excess > above[1]):
            above = (i, excess, "objective")
    return worst if worst is not None else above


def _select_and_solve(
    case: Case, cands: list[_Scenario], mode: str, template: SteadyStateModel
) -> tuple[_Point, list[int], list[dict[str, float]], dict[str, Any]]:
    """Scenario selection (module docstring) and the solves; returns (point, indices used,
    violated candidates left out, diagnostics)."""
    req = case.requirements
    limit = req.robust_points
    active = [0]
    nominal = optimise_compliance(cands[0].case, model=cands[0].model)
    start: tuple[float, float] | None = None
    if nominal.ok:
        start = (nominal.design["stiffness"], nominal.design["damping"])
        tol = optimiser_tolerance(req)
        target = req.mean_force
        assert target is not None
        binding = []
        for i, sc in enumerate(cands[1:], start=1):
            w = nominal.design["speed"]
            if mode == "retune":
                w, _, _ = retune_speed(sc.model, start[0], start[1], target, sc.window, w)
            _, viol, _, _ = assess_scenario(sc, start[0], start[1], w, tol)
            if viol > FEASIBILITY_TOLERANCE:
                binding.append((viol, i))
        active += [i for _, i in sorted(binding, reverse=True)][: max(limit - 1, 0)]
    diag: dict[str, Any] = {"solves": 0}
    while True:
        p, info = _solve_set(case, [cands[i] for i in active], mode, start)
        diag["solves"] += 1
        diag.update(info)
        if not p.feasible:
            return p, active, [], diag
        start = (p.k, p.b)
        rest = [i for i in range(len(cands)) if i not in active]
        worst = _worst_violator(case, [cands[i] for i in rest], mode, p, p.speeds[0])
        if worst is None:
            return p, active, [], diag
        if len(active) >= limit:
            left = [cands[rest[worst[0]]].values]
            return p, active, left, diag
        active.append(rest[worst[0]])


def _infeasible_detail(case: Case, scs: list[_Scenario], p: _Point) -> dict[str, Any]:
    i = int(np.argmax([v if math.isfinite(v) else 1e300 for v in p.violations]))
    if p.kb_violation > max(p.violations):
        return {"scenario": None, "requirement": "bounds of k or b"}
    return {"scenario": dict(scs[i].values), "requirement": p.worst_rows[i]}


def _feasible_scale(
    case: Case, mode: str, template: SteadyStateModel
) -> tuple[float, dict[str, list[float]] | None]:
    """The largest box scale s (bisection) for which the scenario problem is feasible."""
    unc = case.uncertainty
    assert unc is not None
    lo, hi = 0.0, 1.0
    ok_at_zero = None
    for step in range(SCALE_STEPS + 1):
        s = 0.0 if step == 0 else 0.5 * (lo + hi)
        values = candidate_scenarios(unc, s)
        scs = [_scenario(case, v, template) for v in values]
        p, _ = _solve_set(case, scs, mode, None, feasibility_only=True)
        if step == 0:
            ok_at_zero = p.feasible
            if not p.feasible:
                return 0.0, None
            continue
        if p.feasible:
            lo = s
        else:
            hi = s
    assert ok_at_zero
    box = {}
    for v in unc.values:
        a, z = v.box
        h = 0.5 * (z - a) * lo
        box[v.key] = [v.centre - h, v.centre + h]
    return lo, box


# ---------------------------------------------------------------------------------------
# yield
# ---------------------------------------------------------------------------------------
def wilson_interval(met: int, n: int, z: float = _Z95) -> tuple[float, float]:
    """Wilson score interval of a binomial proportion met / n (95 % with the default z)."""
    if n <= 0:
        return (0.0, 1.0)
    p = met / n
    den = 1.0 + z * z / n
    centre = (p + z * z / (2 * n)) / den
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / den
    return (max(0.0, centre - half), min(1.0, centre + half))


def _draws(unc: Uncertainty, n: int, seed: int) -> list[dict[str, float]]:
    rng = np.random.default_rng(seed)
    cols = []
    for v in unc.values:
        if v.spread == "interval":
            assert v.low is not None and v.high is not None
            cols.append(rng.uniform(v.low, v.high, n))
        else:
            assert v.mean is not None and v.std is not None
            cols.append(rng.normal(v.mean, v.std, n))
    return [{key: float(c[i]) for key, c in zip(unc.keys, cols, strict=True)} for i in range(n)]


def _draw_window(case: Case, draw: Case, onset_bound: float | None) -> SpeedWindow:
    """The speed window of a draw: exact (:func:`speed_window`) when ``onset_bound`` is
    None, else with the lower edge from the bound on the motion onset."""
    if onset_bound is None:
        return speed_window(draw)
    req = draw.requirements
    upper = platform_limits(draw).upper_speed
    low, high = req.onset_margin * onset_bound, req.liftoff_margin * upper
    if case.bounds.speed is not None:
        low, high = max(low, case.bounds.speed[0]), min(high, case.bounds.speed[1])
    return SpeedWindow(low=low, high=high, motion_onset=onset_bound, upper_limit=upper)


def yield_estimate(
    case: Case,
    design: dict[str, float],
    scenarios: list[_Scenario] | None = None,
    *,
    draws: int | None = None,
    seed: int = YIELD_SEED,
    template: SteadyStateModel | None = None,
    retune_force: float | None = None,
) -> YieldEstimate:
    """The yield of ``design`` on ``case``'s uncertainty (module docstring); in "retune"
    mode each draw's ω puts F̄ on ``retune_force`` [N] (default: the target)."""
    unc = case.uncertainty
    assert unc is not None
    req = case.requirements
    target = req.mean_force
    assert target is not None
    mode = robust_mode(case)
    n = req.yield_draws if draws is None else draws
    k, b = design["stiffness"], design["damping"]
    aim = target if retune_force is None else retune_force
    if template is None:
        template = steady_state_function(case)
    if scenarios is None:
        scenarios = [_scenario(case, v, template) for v in candidate_scenarios(unc)]
    onset_max = max(sc.window.motion_onset for sc in scenarios)
    boxes = {v.key: v.box for v in unc.values}
    met = 0
    failures: dict[str, int] = {}
    for values in _draws(unc, n, seed):
        try:
            dcase = replace_dotted(case, dict(values))
        except ParameterError:
            failures["invalid case"] = failures.get("invalid case", 0) + 1
            continue
        nearest = min(
            scenarios,
            key=lambda sc: sum(
                ((values[kk] - sc.values[kk]) / max(hi - lo, 1e-300)) ** 2
                for kk, (lo, hi) in boxes.items()
            ),
        )
        model = nearest.model.for_case(dcase)
        inside = all(lo <= values[kk] <= hi for kk, (lo, hi) in boxes.items())
        window = _draw_window(case, dcase, onset_max if inside else None)
        w = design["speed"]
        for exact in (not inside, True):
            if mode == "retune":
                w, _, _ = retune_speed(model, k, b, aim, window, w)
            if exact or w >= 1.1 * req.onset_margin * onset_max:
                break
            window = _draw_window(case, dcase, None)  # near the lower edge: the exact onset
        low, high = window.low, window.high
        res = solve_safely(model, k, b, w)
        if res.status != "ok":
            failures[res.status] = failures.get(res.status, 0) + 1
            continue
        rows = orbit_rows(dcase, res, w, req.mean_force_tolerance) + speed_rows(w, low, high)
        bad = [r.name for r in rows if not r.met(1e-9)]
        if bad:
            failures[bad[0]] = failures.get(bad[0], 0) + 1
        else:
            met += 1
    lo, hi = wilson_interval(met, n)
    return YieldEstimate(met / n, lo, hi, n, met, failures)


# ---------------------------------------------------------------------------------------
# the robust design
# ---------------------------------------------------------------------------------------
def optimise_robust(
    case: Case, *, with_yield: bool = True, model: SteadyStateModel | None = None
) -> RobustResult:
    """Minimum worst-case design over the case's [uncertainty] (module docstring).

    ``case.requirements.mean_force`` and ``case.uncertainty`` must be set.  The result's
    scenarios carry no verification (:func:`problems.workflow.main_job` simulates them).
    """
    started = time.perf_counter()
    unc = case.uncertainty
    req = case.requirements
    if unc is None:
        raise ValueError("the case has no [uncertainty]")
    if req.mean_force is None:
        raise ValueError("requirements.mean_force is required to optimise")
    mode = robust_mode(case)
    values = candidate_scenarios(unc)
    template = (
        model if model is not None else steady_state_function(replace_dotted(case, {**values[0]}))
    )
    cands = [_scenario(case, v, template) for v in values]
    p, active, unmet, diag = _select_and_solve(case, cands, mode, template)
    scs = [cands[i] for i in active]
    diag["wall_time"] = time.perf_counter() - started
    if not p.feasible:
        detail = _infeasible_detail(case, scs, p)
        scale, box = _feasible_scale(case, mode, template)
        where = detail["scenario"]
        message = (
            f"no shared k, b meets every requirement at every scenario: "
            f"{detail['requirement']} binds"
            + (f" at {where}" if where else "")
            + (
                f"; the widest feasible box is {scale:.3g} x the given half-widths: {box}"
                if box
                else "; even the centre scenario alone is infeasible"
            )
        )
        if diag.get("monotone") is False:
            message += (
                "; F̄ did not rise with ω at every band edge found, so the speed intervals "
                "(one per scenario) may miss admissible speeds"
            )
        return RobustResult(
            status=RobustStatus.INFEASIBLE,
            message=message,
            mode=mode,
            design={},
            candidates=len(cands),
            binding=detail,
            feasible_box=box,
            feasible_scale=scale,
            diagnostics=diag,
        )
    outcomes = tuple(
        ScenarioOutcome(
            values=dict(sc.values),
            case=sc.case,
            speed=w,
            predicted=res,
            violation=v,
            objective=o,
            worst_row=row,
        )
        for sc, w, res, v, o, row in zip(
            scs, p.speeds, p.results, p.violations, p.objectives, p.worst_rows, strict=True
        )
    )
    worst = int(np.argmax([s.objective for s in outcomes]))
    design = {"stiffness": p.k, "damping": p.b, "speed": p.speeds[0]}
    aim_force = p.aim * req.mean_force if mode == "retune" else None
    message = (
        f"robust ({mode}) design over {len(outcomes)} of {len(cands)} scenarios; worst "
        f"{req.objective_label} {outcomes[worst].objective * 1e3:.4g} mN at "
        f"{outcomes[worst].values}"
    )
    if unmet:
        message += f"; robust_points = {req.robust_points} leaves out binding {list(unmet)}"
    yld = None
    if with_yield:
        t0 = time.perf_counter()
        yld = yield_estimate(case, design, cands, template=template, retune_force=aim_force)
        diag["yield_time"] = time.perf_counter() - t0
    return RobustResult(
        status=RobustStatus.OPTIMAL,
        message=message,
        mode=mode,
        design=design,
        retune_force=aim_force,
        scenarios=outcomes,
        worst=worst,
        candidates=len(cands),
        unmet=tuple(unmet),
        yield_=yld,
        diagnostics=diag,
    )


def scenario_speed(
    case: Case,
    result: RobustResult,
    values: dict[str, float],
    model: SteadyStateModel | None = None,
) -> float:
    """The ω [rad/s] the robust design runs at where the uncertain values are ``values``:
    the retuning rule's ("retune", F̄ on ``result.retune_force``) or the design's ("fixed").
    ``model``: a periodic model of a nearby case to warm-start from."""
    if result.retune_force is None:
        return result.design["speed"]
    sc = replace_dotted(case, {**values})
    m = steady_state_function(sc) if model is None else model.for_case(sc)
    k, b = result.design["stiffness"], result.design["damping"]
    w, _, _ = retune_speed(m, k, b, result.retune_force, speed_window(sc), result.design["speed"])
    return float(w)


def with_scenarios(result: RobustResult, scenarios: tuple[ScenarioOutcome, ...]) -> RobustResult:
    """``result`` with its scenarios replaced (e.g. with their verification attached)."""
    return replace(result, scenarios=scenarios)
