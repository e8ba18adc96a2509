"""The trust-region IPOPT driver shared by the nominal, robust and joint design problems.

The periodic model (``models.periodic.steady_state_function``) is exact only for the
mode sequence (stick/slip pattern) it was built for, so every design problem of the
toolkit is solved as a sequence of boxed steps:

1. **box**: the trust region around the current point: a factor ``e^trust`` either side
   in the log-scaled variables (stiffness, damping, the base's dimensions) and
   ``±0.1·trust`` relative in the speed (:func:`trust_log`, :func:`trust_speed`),
   cut to the variables' true bounds;
2. **step**: one IPOPT solve of the problem inside the box (:func:`run_ipopt`, with
   :data:`IPOPT_OPTIONS`), its iterate brought back into the box;
3. **assess**: the candidate re-solved with mode-sequence detection (exact periodic
   orbit, every requirement row);
4. **accept or shrink** (:func:`refine`): a candidate that :func:`better` ranks above the
   current point is accepted, and the problem's stop rule says whether it is a local
   optimum (the step ended inside the box, or barely moved); otherwise the region is
   halved, down to :data:`MIN_TRUST`.

Each problem supplies its step (its variables, constraints and objective differ) and its
stop rule; this module owns the loop, the box, the ranking and the IPOPT call.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any, Generic, Protocol, TypeVar

import casadi as ca

__all__ = [
    "IMPROVEMENT",
    "IPOPT_OPTIONS",
    "MIN_TRUST",
    "SPEED_SHARE",
    "WARM_START",
    "Ranked",
    "Refined",
    "Trial",
    "better",
    "constrain",
    "ipopt_options",
    "log_move",
    "refine",
    "run_ipopt",
    "trust_log",
    "trust_speed",
]

#: IPOPT options of every trust-region step: the limited-memory Hessian avoids second
#: derivatives through the periodic model's rootfinder; a step need not converge (the
#: next one continues from its iterate)
IPOPT_OPTIONS: dict[str, Any] = {
    "print_level": 0,
    "sb": "yes",
    "tol": 1e-10,
    "max_iter": 60,
    "hessian_approximation": "limited-memory",
}

#: a warm start for a problem started at a known good point (the joint problem starts at
#: the sequential optimum): a small initial barrier and bound push
WARM_START: dict[str, Any] = {
    "tol": 1e-9,
    "max_iter": 200,
    "mu_init": 1e-6,
    "bound_push": 1e-9,
    "bound_frac": 1e-9,
}

#: the region is halved after a rejected step, and the search ends below this half-width
MIN_TRUST = 1e-3

#: a feasible candidate must lower the objective by this share to be accepted
IMPROVEMENT = 1e-9

#: the speed's half-width is this share of ``trust`` (relative to the speed)
SPEED_SHARE = 0.1


def ipopt_options(**overrides: Any) -> dict[str, Any]:
    """:data:`IPOPT_OPTIONS` with ``overrides`` (e.g. ``**WARM_START``)."""
    return {**IPOPT_OPTIONS, **overrides}


def trust_log(centre: float, lo: float, hi: float, trust: float) -> tuple[float, float]:
    """The trust interval of a log-scaled variable: ``centre`` / e^trust to ``centre`` ·
    e^trust, cut to its bounds [lo, hi]."""
    f = math.exp(trust)
    return max(lo, centre / f), min(hi, centre * f)


def trust_speed(centre: float, lo: float, hi: float, trust: float) -> tuple[float, float]:
    """The trust interval of the speed: ±``SPEED_SHARE·trust`` relative to ``centre``, cut
    to [lo, hi] (the speed window)."""
    return (
        max(lo, centre * (1 - SPEED_SHARE * trust)),
        min(hi, centre * (1 + SPEED_SHARE * trust)),
    )


def constrain(opti: ca.Opti, var: Any, lo: float, hi: float) -> Any | None:
    """``lo <= var <= hi`` in ``opti`` (``var == lo`` when the interval is a point); the
    bound constraint (for its multiplier), or None when the variable is fixed."""
    if lo == hi:
        opti.subject_to(var == lo)
        return None
    bound = opti.bounded(lo, var, hi)
    opti.subject_to(bound)
    return bound


def run_ipopt(
    opti: ca.Opti, options: dict[str, Any], probe: ca.MX
) -> tuple[Callable[[Any], Any], dict[str, Any]] | str:
    """Solve ``opti`` with IPOPT: ``(value, stats)`` of the solution, or of the last
    iterate when IPOPT stops without success; the first line of the error (prefixed
    "failed: ") when it failed before a first iterate (``probe`` cannot be evaluated)."""
    opti.solver("ipopt", {"print_time": False, "show_eval_warnings": False}, options)
    try:
        sol = opti.solve()
        return sol.value, sol.stats()
    except RuntimeError as exc:
        try:
            value, stats = opti.debug.value, opti.stats()
            float(value(probe))
            return value, stats
        except RuntimeError:
            return f"failed: {str(exc).splitlines()[0]}"


def log_move(pairs: Sequence[tuple[float, float]]) -> float:
    """The largest |log(new / old)| over ``(new, old)`` pairs: how far a step moved."""
    return max(abs(math.log(new / max(old, 1e-300))) for new, old in pairs)


class Ranked(Protocol):
    """A point of a design problem as the driver ranks it."""

    @property
    def feasible(self) -> bool: ...

    @property
    def objective(self) -> float: ...

    @property
    def violation(self) -> float: ...


P = TypeVar("P", bound=Ranked)


def better(new: Ranked, cur: Ranked) -> bool:
    """Whether ``new`` ranks above ``cur``: feasible and (the current point infeasible or a
    lower objective by :data:`IMPROVEMENT`), or both infeasible and a lower violation."""
    if new.feasible:
        return not cur.feasible or new.objective < cur.objective * (1 - IMPROVEMENT)
    return not cur.feasible and new.violation < cur.violation


@dataclass(frozen=True)
class Trial(Generic[P]):
    """One boxed IPOPT step: the assessed candidate, IPOPT's status and what the problem
    keeps of the step (its multipliers, whether it stopped on the box's edge)."""

    candidate: P
    status: str
    info: Any = None


@dataclass
class Refined(Generic[P]):
    """The outcome of :func:`refine`: the point reached, the step it was accepted at
    (None: the start was kept), IPOPT's status of every step and the steps taken."""

    point: P
    accepted: Trial[P] | None = None
    statuses: list[str] = field(default_factory=list)
    steps: int = 0


def refine(
    start: P,
    step: Callable[[P, float], Trial[P]],
    *,
    done: Callable[[Trial[P], P, float], bool],
    settled: Callable[[Trial[P], P], bool] | None = None,
    max_steps: int,
    trust: float,
) -> Refined[P]:
    """Trust-region steps from ``start`` (module docstring).

    ``step(current, trust)`` makes one boxed IPOPT step and assesses its candidate.  An
    accepted candidate ends the search when ``done(trial, previous, trust)`` says it is a
    local optimum; a rejected one halves the region.  ``settled(trial, current)``, when
    given, is checked first: the step found nothing to change (then the candidate is
    accepted if it ranks above, and the search ends either way).
    """
    out: Refined[P] = Refined(point=start)
    for n in range(max_steps):
        trial = step(out.point, trust)
        out.statuses.append(trial.status)
        out.steps = n + 1
        if settled is not None and settled(trial, out.point):
            if better(trial.candidate, out.point):
                out.point, out.accepted = trial.candidate, trial
            elif out.accepted is None:
                out.accepted = Trial(out.point, trial.status, trial.info)
            break
        if better(trial.candidate, out.point):
            previous = out.point
            out.point, out.accepted = trial.candidate, trial
            if done(trial, previous, trust):
                break
        else:
            trust *= 0.5
            if trust < MIN_TRUST:
                break
    return out
