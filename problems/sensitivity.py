"""Sensitivities of a nominal design to the parameters that are uncertain in practice
(docs/model.md §10).

At a design (k, b, ω) on a case, :func:`design_sensitivities` gives the derivatives of
the mean force F̄ [N], the peak-to-peak ripple [N] and the time constant τ [s] of the
exact periodic orbit with respect to

- ``friction`` μ (kinetic, μ_s held) and ``friction_static`` μ_s (μ held) [per unit];
  where the case ties them (no ``platform.friction_static``) also ``friction_tied``,
  both moving together, which is what a change of surface does to such a case;
- ``mass`` M [per kg] (the platform body: M_t = M + n m_e moves with it);
- ``unbalance`` m_e r of one motor [per kg·m] at fixed total mass (as a change of the
  eccentricity r does): F0 = n m_e r ω²;
- ``stiffness`` k [per N/m], ``damping`` b [per N·s/m], ``speed`` ω [per rad/s].

They are the periodic model's own derivatives (implicit-function theorem through the
switching equations and the v̄ nodes of τ, ``models.periodic``), exact for the mode
sequence of the orbit; the separate μ and μ_s columns come from the model with μ_s
given explicitly (= μ for a tied case; the μ-alone derivative of a tied case is then
one-sided in effect, since μ may not exceed μ_s).  They are checked against central
finite differences in ``tests/test_sensitivity.py``.  A derivative whose whole effect is
at rounding level of its metric is reported as 0; τ's are null where the push settles
within one period (no τ).

:func:`parameter_range` finds the range of one case key (:data:`RANGE_SEARCH`: μ and
the platform mass M) over which the design (k, b, ω unchanged) still meets the
mean-force band and τ <= τ_max on the periodic model: from the design's value outwards
in steps, then by Brent's method on the smallest scaled margin of those rows
(``problems.requirements``, the user's band, met to the optimiser's feasibility
tolerance ``problems.compliance.FEASIBILITY_TOLERANCE``), to 1e-7 in μ (1e-7 M in M).
:func:`friction_range` and :func:`mass_range` are that search for μ and M.  μ_s moves
with μ (a surface change shifts both).  The largest symmetric change is the smaller of
the two sides.

A design is *fragile* (:attr:`Sensitivities.fragile`) when its μ range does not hold
the interval of width :data:`FRICTION_CALIBRATION_WIDTH` centred on the design's μ: the
friction a user can calibrate is known only that well, so such a design may miss its
band on the very surface it was designed for; a robust design (docs/robust-design.md)
is the remedy.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Any

from scipy.optimize import brentq

from centripush.models.display import rounding_zero
from centripush.models.parameters import Case, replace_dotted
from centripush.models.periodic import PeriodicResult, SteadyStateModel
from centripush.problems.compliance import FEASIBILITY_TOLERANCE, solve_safely, with_design
from centripush.problems.requirements import band_rows, time_constant_row

__all__ = [
    "FRICTION_CALIBRATION_WIDTH",
    "PARAMETERS",
    "RANGE_SEARCH",
    "SENSITIVE_METRICS",
    "ParameterRange",
    "RangeSearch",
    "Sensitivities",
    "design_sensitivities",
    "friction_range",
    "mass_range",
    "parameter_range",
]

#: the metrics whose sensitivities are reported
SENSITIVE_METRICS = ("mean_force", "ripple", "time_constant")
#: reported parameter -> (case key, unit)
PARAMETERS: dict[str, tuple[str, str]] = {
    "friction": ("platform.friction", "–"),
    "friction_static": ("platform.friction_static", "–"),
    "friction_tied": ("platform.friction (μ_s = μ)", "–"),
    "mass": ("platform.mass", "kg"),
    # one motor's m_e r (the case keys); the derived table's "unbalance n m_e r" is all motors'
    "unbalance": ("one motor's m_e r: actuator.eccentric_mass × actuator.eccentricity", "kg·m"),
    "stiffness": ("manipulator.stiffness", "N/m"),
    "damping": ("manipulator.damping", "N·s/m"),
    "speed": ("actuator.speed", "rad/s"),
}
#: [–] total width of the friction interval a user can calibrate: a tilt test gives μ
#: to about ±0.01 (issue 20), so a design that does not meet its requirements over the
#: design's μ ± FRICTION_CALIBRATION_WIDTH / 2 may fail on the surface it was made for
FRICTION_CALIBRATION_WIDTH = 0.02


@dataclass(frozen=True)
class RangeSearch:
    """How :func:`parameter_range` searches one case key (values in the key's unit, or
    fractions of the design's value when ``relative``)."""

    step: float  # first step outwards from the design's value
    span: float  # largest change searched on each side
    tol: float  # Brent's tolerance on the ends
    floor: float = 0.0  # smallest value tried
    relative: bool = False


#: the case keys :func:`parameter_range` searches, with their search
RANGE_SEARCH: dict[str, RangeSearch] = {
    "platform.friction": RangeSearch(step=0.002, span=0.25, tol=1e-7),
    "platform.mass": RangeSearch(step=0.005, span=0.5, tol=1e-7, relative=True),
}


@dataclass(frozen=True)
class ParameterRange:
    """The values of one case key over which a design meets the force band and τ."""

    key: str  # the dotted case key (``platform.friction``, ``platform.mass``)
    nominal: float  # the design's value, in the key's unit
    low: float  # smallest value that still meets them (nominal − span at most)
    high: float  # largest value that still meets them
    binding_low: str | None  # requirement row that fails below ``low`` (None: not found)
    binding_high: str | None  # requirement row that fails above ``high``
    #: the design meets the rows at its own value (else low = high = nominal and both
    #: bindings name the row that fails there)
    met: bool = True

    @property
    def delta(self) -> float:
        """The largest symmetric change: min(nominal − low, high − nominal)."""
        return min(self.nominal - self.low, self.high - self.nominal)

    @property
    def width(self) -> float:
        """high − low."""
        return self.high - self.low

    def short_sides(self, half: float) -> tuple[str, ...]:
        """The sides (``"low"``, ``"high"``) on which a requirement fails within ``half``
        of the nominal value; an end the search did not close (the span, or μ = 0) holds.
        Both sides when the design misses the rows at its own value."""
        if not self.met:
            return ("low", "high")
        sides = []
        if self.binding_low is not None and self.nominal - self.low < half:
            sides.append("low")
        if self.binding_high is not None and self.high - self.nominal < half:
            sides.append("high")
        return tuple(sides)

    def to_dict(self) -> dict[str, Any]:
        return {
            "nominal": self.nominal,
            "low": self.low,
            "high": self.high,
            "delta": self.delta,
            "width": self.width,
            "met": self.met,
            "binding_low": self.binding_low,
            "binding_high": self.binding_high,
        }


@dataclass(frozen=True)
class Sensitivities:
    """d(metric)/d(parameter) at one design (module docstring); SI per SI."""

    design: dict[str, float]  # stiffness, damping, speed
    values: dict[str, float]  # parameter -> its value at the design
    derivatives: dict[str, dict[str, float]]  # metric -> parameter -> derivative
    friction: ParameterRange  # of μ (platform.friction)
    mass: ParameterRange  # of M (platform.mass)

    @property
    def fragile(self) -> bool:
        """Does a requirement fail within the design's μ ± FRICTION_CALIBRATION_WIDTH / 2,
        the friction a user can calibrate (module docstring)?"""
        return bool(self.friction.short_sides(FRICTION_CALIBRATION_WIDTH / 2))

    def to_dict(self) -> dict[str, Any]:
        """JSON types (docs/json.md, ``optimise.sensitivities``)."""
        return {
            "values": dict(self.values),
            **{m: dict(self.derivatives[m]) for m in SENSITIVE_METRICS},
            "friction_range": self.friction.to_dict(),
            "mass_range": self.mass.to_dict(),
            "fragile": self.fragile,
        }


def _untied(case: Case) -> Case:
    """The case with μ_s given explicitly (same physics; separate μ and μ_s columns)."""
    return replace(case, platform=replace(case.platform, friction_static=case.platform.mu_s))


def _columns(res: PeriodicResult, case: Case) -> dict[str, dict[str, float]]:
    n = case.actuator.motors
    out: dict[str, dict[str, float]] = {}
    for metric in SENSITIVE_METRICS:
        d = res.derivatives[metric]
        out[metric] = {
            "friction": d["friction"],
            "friction_static": d["friction_static"],
            "friction_tied": d["friction"] + d["friction_static"],
            "mass": d["total_mass"],
            "unbalance": n * d["unbalance"],
            "stiffness": d["k"],
            "damping": d["b"],
            "speed": d["omega"],
        }
    return out


def _judged(
    derivs: dict[str, dict[str, float]], values: dict[str, float], res: PeriodicResult
) -> None:
    """What the derivatives can say, in place: a derivative whose full effect |d·x| is at
    rounding level of its metric (``models.display.rounding_zero``) is 0 (dF̄/dμ_s of an
    orbit that never sticks is 1e-14 N of noise); τ's are NaN (null) where the push
    settles within one period and has no τ to differentiate."""
    levels = {
        "mean_force": res.mean_force,
        "ripple": res.ripple,
        "time_constant": res.time_constant,
    }
    for metric, column in derivs.items():
        level = levels[metric]
        for name, d in column.items():
            x = values.get(name, values["friction"])  # friction_tied: per unit of μ = μ_s
            if level is None:
                column[name] = math.nan
            elif rounding_zero(d * x, level) == 0.0:
                column[name] = 0.0


def design_sensitivities(
    case: Case, design: dict[str, float], model: SteadyStateModel | None = None
) -> Sensitivities:
    """Sensitivities of F̄, ripple and τ at ``design`` on ``case`` (module docstring).

    ``model``: a periodic model of the case to start from (warm start; optional).
    Raises ValueError when the design has no attached periodic orbit.
    """
    chosen = _untied(with_design(case, design))
    m = SteadyStateModel(chosen) if model is None else model.for_case(chosen)
    res = m.last
    if res is None or not res.ok:
        raise ValueError(f"no periodic orbit at the design: {None if res is None else res.message}")
    derivs = _columns(res, case)
    if case.platform.friction_static is not None:
        for metric in SENSITIVE_METRICS:
            del derivs[metric]["friction_tied"]
    values = {
        "friction": case.platform.friction,
        "friction_static": case.platform.mu_s,
        "mass": case.platform.mass,
        "unbalance": case.actuator.eccentric_mass * case.actuator.eccentricity,
        **{name: float(design[name]) for name in ("stiffness", "damping", "speed")},
    }
    _judged(derivs, values, res)
    return Sensitivities(
        design=dict(design),
        values=values,
        derivatives=derivs,
        friction=friction_range(case, design, model=m),
        mass=mass_range(case, design, model=m),
    )


def _shifted(case: Case, key: str, value: float) -> Case:
    """``case`` with ``key`` = ``value``; for μ, μ_s shifted by the same amount."""
    if key != "platform.friction":
        return replace_dotted(case, {key: value})
    p = case.platform
    static = None if p.friction_static is None else p.friction_static + (value - p.friction)
    return replace(case, platform=replace(p, friction=value, friction_static=static))


def _worst_row(case: Case, res: Any) -> tuple[float, str]:
    """The smallest scaled margin of the force band and τ rows, and its row's name."""
    req = case.requirements
    if res.status != "ok":
        return -1.0, f"no attached orbit ({res.status})"
    rows = [
        *band_rows(req, float(res.mean_force), req.mean_force_tolerance),
        *time_constant_row(req, res.time_constant, res.time_constant_below),
    ]
    if not rows:
        return math.inf, ""
    scaled = [(float(r.margin) / r.scale, r.name) for r in rows]
    scaled = [(v if math.isfinite(v) else -1.0, n) for v, n in scaled]
    return min(scaled)


def parameter_range(
    case: Case, design: dict[str, float], key: str, model: SteadyStateModel | None = None
) -> ParameterRange:
    """The range of the case key ``key`` (one of :data:`RANGE_SEARCH`) over which
    ``design`` meets the force band and τ (module docstring)."""
    search = RANGE_SEARCH[key]
    chosen = with_design(case, design)
    base = SteadyStateModel(chosen) if model is None else model
    k, b, w = design["stiffness"], design["damping"], design["speed"]
    table, _, attr = key.partition(".")
    x0 = float(getattr(getattr(case, table), attr))
    unit = abs(x0) if search.relative else 1.0
    span, tol = search.span * unit, search.tol * unit
    models: dict[float, SteadyStateModel] = {}

    def margin(x: float) -> tuple[float, str]:
        shifted = _shifted(chosen, key, x)
        nearest = min(models, key=lambda y: abs(y - x)) if models else None
        m = base.for_case(shifted) if nearest is None else models[nearest].for_case(shifted)
        models[x] = m
        g, row = _worst_row(case, solve_safely(m, k, b, w))
        return g + FEASIBILITY_TOLERANCE, row

    g0, row0 = margin(x0)
    if g0 < 0:
        return ParameterRange(key, x0, x0, x0, row0, row0, met=False)
    ends: list[tuple[float, str | None]] = []
    for sign in (-1.0, 1.0):
        step, inner, edge, name = search.step * unit, x0, None, None
        while abs(inner - x0) < span:
            trial = max(x0 + sign * min(abs(inner - x0) + step, span), search.floor)
            g, row = margin(trial)
            if g < 0:
                edge, name = trial, row
                break
            inner = trial
            step *= 1.6
            if trial == search.floor:
                break
        if edge is None:
            ends.append((inner, None))
            continue
        root = brentq(lambda x: margin(x)[0], min(inner, edge), max(inner, edge), xtol=tol)
        # the last value inside: step back to the side that meets the rows
        inside = root if margin(root)[0] >= 0 else root - sign * tol
        inside = max(inside, inner) if sign > 0 else min(inside, inner)
        ends.append((float(inside), name))
    (low, b_low), (high, b_high) = ends
    return ParameterRange(key, x0, low, high, b_low, b_high)


def friction_range(
    case: Case, design: dict[str, float], model: SteadyStateModel | None = None
) -> ParameterRange:
    """The range of μ over which ``design`` meets the force band and τ (module docstring)."""
    return parameter_range(case, design, "platform.friction", model=model)


def mass_range(
    case: Case, design: dict[str, float], model: SteadyStateModel | None = None
) -> ParameterRange:
    """The range of the platform mass M over which ``design`` meets the force band and τ."""
    return parameter_range(case, design, "platform.mass", model=model)
