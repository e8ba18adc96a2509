"""The requirements of a design, one row each, on floats and CasADi expressions alike.

Every problem (:mod:`problems.compliance`, :mod:`problems.joint`,
:mod:`problems.base_sizing`), the verification by simulation
(:mod:`problems.verification`) and the brute-force reference (``tests/oracles.py``) take
their requirement checks from here (``docs/model.md §7``); the design report shows the
rows the results carry:

- **mean-force band**: ``mean_force_low`` F̄ >= F* (1 − tol), ``mean_force_high``
  F̄ <= F* (1 + tol); the optimisers hold the narrower band
  :func:`optimiser_tolerance` (a share of the tolerance kept back for the simulation's
  settling accuracy), the verification the user's;
- **non-detachment**, by the notion ``requirements.detachment`` names: ``force_detachment``
  min F_c >= ``force_margin``, or ``geometric_detachment`` min δ >= 0 (Eq. 5);
- **build-up time**: ``time_constant`` τ <= τ_max (when τ_max is given); a push that
  settles within one period (τ < T, no τ: ``time_constant_below`` = T, docs/model.md §4)
  meets it, the row's value then T (τ's bound; τ_max where τ_max < T) and its ``note``
  "settles within one period (T = … ms)";
- **speed window**: ``speed_min`` ω >= max(bounds.speed low, onset_margin · ω_onset),
  ``speed_max`` ω <= min(bounds.speed high, liftoff_margin · min(ω_lift, ω_tip))
  (:func:`speed_rows`; the window itself is ``problems.compliance.speed_window``);
- **support loads** (only with ``[platform.geometry]``): ``support_front_load`` and
  ``support_rear_load``, the least load of each support over the cycle with the contact
  force anywhere in its range [min F_c, max F_c] at the needle's height and the platform
  held or sliding either way (the d'Alembert force of its acceleration at the CoM
  height), >= 0 (:func:`tipping_rows`, the closed form
  ``models.platform.support_load_minima``; docs/model.md §2, §12), scaled by the weight
  M_t g;
- **bounds** of any design variable (:func:`bound_rows`); the base's structural rows
  (root stress, first bending frequency, needle buckling) are built by the problems that
  size the base, scaled by their bounds.

A row is a :class:`Requirement` ``(name, value, bound, sense, unit, scale)``.  The value
may be a float or a CasADi expression: :meth:`Requirement.margin` and
:meth:`Requirement.constraint` are plain arithmetic and comparisons, so the same row
gives the optimiser's constraint and the check of the solution.

**margin** has one meaning everywhere: the slack of the row in the quantity's own unit,
``bound − value`` for sense ``"<="`` and ``value − bound`` for ``">="``, >= 0 exactly when
the requirement is met.  :attr:`Requirement.relative_margin` is that slack divided by the
bound's magnitude (by the value's where the bound is 0), a pure number.
:attr:`Requirement.scale` is the row's reference size (the target force for forces,
τ_max for τ, 1 µm for the compression, the bound's magnitude for a bound): the optimisers'
constraints are ``value / scale`` against :attr:`Requirement.normalised_bound` (``bound /
scale``, or the ``ratio`` the row states exactly, e.g. 1 − tol for F̄ / F*), and the
violation of a solution is ``max(0, −margin / scale)``, 1 where the value is not finite.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass
from typing import Literal, Protocol

import casadi as ca

from centripush.models.conventions import settles_message
from centripush.models.parameters import Case, G, Requirements
from centripush.models.platform import support_load_minima

__all__ = [
    "COMPRESSION_SCALE",
    "FORCE_SCALE",
    "VERIFICATION_SHARE",
    "Metrics",
    "Requirement",
    "Sense",
    "Value",
    "band_rows",
    "bound_rows",
    "detachment_row",
    "metric_rows",
    "optimiser_tolerance",
    "performance_rows",
    "rows_met",
    "speed_rows",
    "time_constant_row",
    "tipping_rows",
]

Sense = Literal["<=", ">="]
#: a row's value: a number, or a CasADi expression inside an optimisation problem
Value = float | ca.MX | ca.SX

#: share of the mean-force tolerance kept back as a margin for the verification: the
#: optimisers hold F̄ within target · (1 ± (1 − share) · tolerance), so that a design on
#: the edge of the band is not failed by the simulation's finite settling accuracy
VERIFICATION_SHARE = 0.2
#: reference size of the tip compression δ [m] (geometric detachment)
COMPRESSION_SCALE = 1e-6
#: reference size of the contact force [N] where no target force is set
FORCE_SCALE = 1e-3


@dataclass(frozen=True)
class Requirement:
    """One requirement: ``value sense bound``, in ``unit`` (SI)."""

    name: str
    value: Value
    bound: float
    sense: Sense
    unit: str
    scale: float  # reference size of the quantity (module docstring), > 0
    ratio: float | None = None  # the normalised bound; bound / scale unless given
    note: str = ""  # why the value is what it is, where it is not the quantity itself

    @property
    def normalised_bound(self) -> float:
        """The bound of the normalised constraint ``value / scale``."""
        return self.bound / self.scale if self.ratio is None else self.ratio

    @property
    def margin(self) -> Value:
        """Slack in ``unit``: bound − value ("<=") or value − bound (">="); >= 0 when met."""
        return self.bound - self.value if self.sense == "<=" else self.value - self.bound

    @property
    def relative_margin(self) -> float:
        """``margin`` over |bound| (over |value| where the bound is 0); a float row only."""
        value = float(self.value)
        ref = max(abs(self.bound) if self.bound != 0.0 else abs(value), 1e-12)
        return float(self.margin) / ref

    def constraint(self) -> ca.MX | ca.SX | bool:
        """The normalised constraint ``value / scale sense bound / scale`` (CasADi)."""
        lhs = self.value / self.scale
        if self.sense == "<=":
            return lhs <= self.normalised_bound
        return lhs >= self.normalised_bound

    def violation(self) -> float:
        """max(0, −margin / scale) of a float row; 1 where the value is not finite."""
        value = float(self.value)
        if not math.isfinite(value):
            return 1.0
        return max(0.0, -float(self.margin) / self.scale)

    def met(self, slack: float = 0.0) -> bool:
        """Whether the row holds, to ``slack`` (relative to ``scale``)."""
        return float(self.margin) >= -slack * self.scale


def optimiser_tolerance(req: Requirements) -> float:
    """The relative mean-force band the optimisers hold: (1 − share) · tolerance."""
    return (1 - VERIFICATION_SHARE) * req.mean_force_tolerance


def band_rows(req: Requirements, mean_force: Value, tolerance: float) -> list[Requirement]:
    """F̄ within F* (1 ± ``tolerance``); none without a target."""
    target = req.mean_force
    if target is None:
        return []
    return [
        Requirement("mean_force_low", mean_force, target * (1 - tolerance), ">=", "N", target,
                    1 - tolerance),
        Requirement("mean_force_high", mean_force, target * (1 + tolerance), "<=", "N", target,
                    1 + tolerance),
    ]  # fmt: skip


def detachment_row(req: Requirements, min_force: Value, min_compression: Value) -> Requirement:
    """Non-detachment by the notion the requirements name (scaled by the target force)."""
    if req.detachment == "force":
        scale = FORCE_SCALE if req.mean_force is None else req.mean_force
        return Requirement("force_detachment", min_force, req.force_margin, ">=", "N", scale)
    return Requirement(
        "geometric_detachment", min_compression, 0.0, ">=", "m", COMPRESSION_SCALE, 0.0
    )


def time_constant_row(
    req: Requirements, time_constant: Value | None, below: float | None = None
) -> list[Requirement]:
    """τ <= τ_max (none without τ_max).

    ``below`` [s]: the period T of a push that settles within one period (τ < T, no τ;
    docs/model.md §4): met, the value T (τ_max where τ_max < T) with the reason in the
    row's ``note``.  Otherwise a missing τ (no build-up) counts as infinite.  In an
    optimisation the value is the model's τ expression itself: below one period it is
    below T, so the constraint agrees with the row wherever τ_max >= T (and is stricter
    where τ_max < T).
    """
    if req.time_constant_max is None:
        return []
    tau_max = req.time_constant_max
    if time_constant is None and below is not None:
        value, note = min(below, tau_max), settles_message(below)
        return [Requirement("time_constant", value, tau_max, "<=", "s", tau_max, 1.0, note)]
    tau = math.inf if time_constant is None else time_constant
    return [Requirement("time_constant", tau, tau_max, "<=", "s", tau_max, 1.0)]


def performance_rows(
    req: Requirements,
    *,
    mean_force: Value,
    min_force: Value,
    min_compression: Value,
    time_constant: Value | None,
    tolerance: float,
    time_constant_below: float | None = None,
) -> list[Requirement]:
    """Mean-force band (relative half-width ``tolerance``), non-detachment, τ <= τ_max
    (``time_constant_below``: :func:`time_constant_row`'s ``below``)."""
    return [
        *band_rows(req, mean_force, tolerance),
        detachment_row(req, min_force, min_compression),
        *time_constant_row(req, time_constant, time_constant_below),
    ]


class Metrics(Protocol):
    """Force metrics of an orbit or a steady window (``PeriodicResult``, ``SteadyWindow``)."""

    mean_force: float  # N
    min_force: float  # N
    min_compression: float  # m


def metric_rows(
    req: Requirements,
    metrics: Metrics,
    *,
    time_constant: float | None,
    tolerance: float,
    time_constant_below: float | None = None,
) -> list[Requirement]:
    """:func:`performance_rows` of a solved orbit or a simulated steady window."""
    return performance_rows(
        req,
        mean_force=float(metrics.mean_force),
        min_force=float(metrics.min_force),
        min_compression=float(metrics.min_compression),
        time_constant=time_constant,
        tolerance=tolerance,
        time_constant_below=time_constant_below,
    )


def bound_rows(name: str, value: Value, low: float, high: float, unit: str) -> list[Requirement]:
    """``name_min`` value >= low and ``name_max`` value <= high, scaled by the bounds."""
    return [
        Requirement(f"{name}_min", value, low, ">=", unit, max(abs(low), 1e-12)),
        Requirement(f"{name}_max", value, high, "<=", unit, max(abs(high), 1e-12)),
    ]


def speed_rows(speed: Value, low: float, high: float) -> list[Requirement]:
    """ω within the speed window [low, high] (onset margin below, lift-off margin above)."""
    return bound_rows("speed", speed, low, high, "rad/s")


def tipping_rows(
    case: Case, *, speed: Value, min_force: Value, max_force: Value
) -> list[Requirement]:
    """Each support's least load over the cycle >= 0, the contact force at the needle's
    height anywhere in [``min_force``, ``max_force``] and the platform sticking or sliding
    either way with its d'Alembert force at the CoM height (none without
    ``[platform.geometry]``).

    The values are :func:`centripush.models.platform.support_load_minima` [N] at
    ``speed`` with the kinetic friction of the case (the least over the held and the
    two sliding modes, each at any phase); the rows are scaled by the weight M_t g.
    """
    geometry = case.platform.geometry
    if geometry is None:
        return []
    front, rear = support_load_minima(
        geometry,
        case.total_mass,
        case.actuator.unbalance,
        speed,
        force_min=min_force,
        force_max=max_force,
        friction=case.platform.friction,
    )
    weight = case.total_mass * G
    return [
        Requirement("support_front_load", front, 0.0, ">=", "N", weight, 0.0),
        Requirement("support_rear_load", rear, 0.0, ">=", "N", weight, 0.0),
    ]


def rows_met(rows: Iterable[Requirement], slack: float = 0.0) -> bool:
    """Whether every row holds (to ``slack``, relative to each row's scale)."""
    return all(r.met(slack) for r in rows)
