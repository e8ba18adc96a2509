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
finite differences in ``tests/test_sensitivity.py``.

:func:`friction_range` finds the range of μ over which the design (k, b, ω unchanged)
still meets the mean-force band and τ <= τ_max on the periodic model: from the design's
μ outwards in steps, then by Brent's method on the smallest scaled margin of those rows
(``problems.requirements``, the user's band, met to the optimiser's feasibility
tolerance ``problems.compliance.FEASIBILITY_TOLERANCE``), to 1e-7 in μ.  μ_s moves with μ (a
surface change shifts both).  The largest symmetric Δμ is the smaller of the two sides.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Any

from scipy.optimize import brentq

from centripush.models.parameters import Case
from centripush.models.periodic import PeriodicResult, SteadyStateModel
from centripush.problems.compliance import FEASIBILITY_TOLERANCE, design_case, solve_safely
from centripush.problems.requirements import band_rows, time_constant_row

__all__ = [
    "PARAMETERS",
    "SENSITIVE_METRICS",
    "FrictionRange",
    "Sensitivities",
    "design_sensitivities",
    "friction_range",
]

#: the metrics whose sensitivities are reported
SENSITIVE_METRICS = ("mean_force", "ripple", "time_constant")
#: reported parameter -> (case key, unit)
PARAMETERS: dict[str, tuple[str, str]] = {
    "friction": ("platform.friction", "–"),
    "friction_static": ("platform.friction_static", "–"),
    "friction_tied": ("platform.friction (μ_s = μ)", "–"),
    "mass": ("platform.mass", "kg"),
    "unbalance": ("actuator.eccentric_mass × actuator.eccentricity", "kg·m"),
    "stiffness": ("manipulator.stiffness", "N/m"),
    "damping": ("manipulator.damping", "N·s/m"),
    "speed": ("actuator.speed", "rad/s"),
}
#: largest |Δμ| searched on each side of the design's μ
_SEARCH_SPAN = 0.25
_MU_TOL = 1e-7


@dataclass(frozen=True)
class FrictionRange:
    """The friction coefficients over which a design meets the force band and τ."""

    nominal: float  # –, the design's μ
    low: float  # –, smallest μ that still meets them (nominal − span at most)
    high: float  # –, largest μ that still meets them
    binding_low: str | None  # requirement row that fails below ``low`` (None: not found)
    binding_high: str | None  # requirement row that fails above ``high``

    @property
    def delta(self) -> float:
        """The largest symmetric Δμ: min(nominal − low, high − nominal) [–]."""
        return min(self.nominal - self.low, self.high - self.nominal)

    def to_dict(self) -> dict[str, Any]:
        return {
            "nominal": self.nominal,
            "low": self.low,
            "high": self.high,
            "delta": self.delta,
            "binding_low": self.binding_low,
            "binding_high": self.binding_high,
        }


@dataclass(frozen=True)
class Sensitivities:
    """d(metric)/d(parameter) at one design (module docstring); SI per SI."""

    design: dict[str, float]  # stiffness, damping, speed
    values: dict[str, float]  # parameter -> its value at the design
    derivatives: dict[str, dict[str, float]]  # metric -> parameter -> derivative
    friction: FrictionRange

    def to_dict(self) -> dict[str, Any]:
        """JSON types (docs/json.md, ``optimise.sensitivities``)."""
        return {
            "values": dict(self.values),
            **{m: dict(self.derivatives[m]) for m in SENSITIVE_METRICS},
            "friction_range": self.friction.to_dict(),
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


def design_sensitivities(
    case: Case, design: dict[str, float], model: SteadyStateModel | None = None
) -> Sensitivities:
    """Sensitivities of F̄, ripple and τ at ``design`` on ``case`` (module docstring).

    ``model``: a periodic model of the case to start from (warm start; optional).
    Raises ValueError when the design has no attached periodic orbit.
    """
    chosen = _untied(design_case(case, design))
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
    return Sensitivities(
        design=dict(design),
        values=values,
        derivatives=derivs,
        friction=friction_range(case, design, model=m),
    )


def _shifted(case: Case, mu: float) -> Case:
    """``case`` with μ = ``mu`` and μ_s shifted by the same amount."""
    p = case.platform
    static = None if p.friction_static is None else p.friction_static + (mu - p.friction)
    return replace(case, platform=replace(p, friction=mu, friction_static=static))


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


def friction_range(
    case: Case, design: dict[str, float], model: SteadyStateModel | None = None
) -> FrictionRange:
    """The range of μ over which ``design`` meets the force band and τ (module docstring)."""
    chosen = design_case(case, design)
    base = SteadyStateModel(chosen) if model is None else model
    k, b, w = design["stiffness"], design["damping"], design["speed"]
    mu0 = case.platform.friction
    models: dict[float, SteadyStateModel] = {}

    def margin(mu: float) -> tuple[float, str]:
        shifted = _shifted(chosen, mu)
        nearest = min(models, key=lambda x: abs(x - mu)) if models else None
        m = base.for_case(shifted) if nearest is None else models[nearest].for_case(shifted)
        models[mu] = m
        g, row = _worst_row(case, solve_safely(m, k, b, w))
        return g + FEASIBILITY_TOLERANCE, row

    g0, _ = margin(mu0)
    if g0 < 0:
        return FrictionRange(mu0, mu0, mu0, None, None)
    ends: list[tuple[float, str | None]] = []
    for sign in (-1.0, 1.0):
        step, inner, edge, name = 0.002, mu0, None, None
        while abs(inner - mu0) < _SEARCH_SPAN:
            trial = max(mu0 + sign * min(abs(inner - mu0) + step, _SEARCH_SPAN), 0.0)
            g, row = margin(trial)
            if g < 0:
                edge, name = trial, row
                break
            inner = trial
            step *= 1.6
            if trial == 0.0:
                break
        if edge is None:
            ends.append((inner, None))
            continue
        root = brentq(lambda x: margin(x)[0], min(inner, edge), max(inner, edge), xtol=_MU_TOL)
        # the last μ inside: step back to the side that meets the rows
        inside = root if margin(root)[0] >= 0 else root - sign * _MU_TOL
        inside = max(inside, inner) if sign > 0 else min(inside, inner)
        ends.append((float(inside), name))
    (low, b_low), (high, b_high) = ends
    return FrictionRange(mu0, low, high, b_low, b_high)
