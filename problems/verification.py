"""Verify a chosen design by full hybrid simulation (docs/model.md §7, §8).

The design is simulated against a *static* object from first contact (gap 0, from rest,
``object.fixed = true``); when the case's object is movable it is simulated a second
time as given, for information.  The design is verified (status ``verified``) only if,
on the static-object run, the platform never lifts off, a steady state is reached, the
steady mean force is within the user's tolerance of the target, the tip does not detach
in steady state (by the notion the requirements name: the simulator's detachment flag,
and min F_c >= ``force_margin`` for the force notion), τ is within its bound and, with
``[platform.geometry]``, no support unloads in steady state: the support loads
(``models.platform.support_normal_forces``, with the d'Alembert force of the platform's
acceleration at the CoM height) along the simulated trace of the steady window stay
>= 0, and so do the closed-form rows (``requirements.tipping_rows``) with the window's
force range.  The
requirement rows are those of :mod:`problems.requirements`, in the user's band.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field, replace
from typing import Any

import numpy as np

from centripush.models.display import display_value
from centripush.models.hybrid import simulate, simulation_json
from centripush.models.parameters import Case, Requirements, Scenario
from centripush.models.platform import platform_acceleration, support_normal_forces
from centripush.models.status import ResultStatus
from centripush.problems.compliance import with_design
from centripush.problems.requirements import (
    Requirement,
    band_rows,
    metric_rows,
    rows_met,
    time_constant_row,
    tipping_rows,
)

__all__ = [
    "Check",
    "VerificationResult",
    "VerificationStatus",
    "simulated_detached",
    "simulated_rows",
    "static_push_case",
    "steady_support_loads",
    "verify_design",
    "with_design",
]

#: relative slack of the mean-force band in the verification (rounding of F̄ / F*)
BAND_SLACK = 1e-9
#: slack of the closed-form support-load rows in the verification, relative to the
#: weight: a design on the tipping edge (margin 0 in the optimiser) is not failed by the
#: simulated window's force extrema differing from the orbit's at the simulator's accuracy
SUPPORT_SLACK = 1e-6


class VerificationStatus(ResultStatus):
    """Outcome of :func:`verify_design`."""

    VERIFIED = "verified", True, "the simulated design meets every requirement"
    NOT_VERIFIED = "not_verified", False, "the simulation fails at least one check (see checks)"


@dataclass(frozen=True)
class Check:
    """One verification criterion."""

    name: str
    ok: bool
    detail: str


@dataclass(frozen=True)
class VerificationResult:
    """Hybrid-simulation verification of one design."""

    status: VerificationStatus
    checks: tuple[Check, ...]
    static: Any  # models.hybrid.SimulationResult, static object from first contact
    movable: Any | None = None  # the same design against the case's movable object
    notes: tuple[str, ...] = field(default_factory=tuple)

    @property
    def ok(self) -> bool:
        """True when every check passed."""
        return self.status.ok

    @property
    def message(self) -> str:
        """What the status means."""
        return self.status.message

    def to_dict(self) -> dict[str, Any]:
        """JSON types (docs/json.md, ``optimise``): ``status``, ``verified`` (the static-object run,
        ``models.hybrid.simulation_json``), ``verified_ok`` and ``checks``."""
        return {
            "status": self.status.value,
            "verified": simulation_json(self.static),
            "verified_ok": self.ok,
            "checks": [asdict(c) for c in self.checks],
        }


def static_push_case(case: Case) -> Case:
    """The case against a fixed object, touching at t = 0, from rest, run until steady.

    ``scenario.duration`` is the ``simulate`` command's run length, not a property of
    the design: the verification always runs until the push is steady (the adaptive
    duration of ``models.hybrid.simulate``), so the design cannot depend on it.
    """
    scenario = Scenario(gap=0.0, duration=None, object_start_velocity=0.0)
    return replace(case, object=replace(case.object, fixed=True), scenario=scenario)


def simulated_rows(req: Requirements, sim: Any) -> list[Requirement]:
    """The requirement rows of a simulation's steady window, in the user's band.

    ``sim`` is a ``models.hybrid.SimulationResult`` with a steady window.
    """
    return metric_rows(
        req,
        sim.steady,
        time_constant=sim.time_constant,
        tolerance=req.mean_force_tolerance,
        time_constant_below=sim.time_constant_below,
    )


def simulated_detached(req: Requirements, sim: Any, rows: list[Requirement]) -> bool:
    """Detachment by the required notion: the simulator's flag, or the detachment row."""
    steady = sim.steady
    flag = steady.force_detached if req.detachment == "force" else steady.geometric_detached
    row = next(r for r in rows if r.name.endswith("_detachment"))
    return bool(flag) or not row.met()


def steady_support_loads(case: Case, sim: Any) -> tuple[float, float]:
    """Least front and rear loads [N] along the simulated trace of the steady window
    (the last 20 periods of a recorded run).

    The loads are :func:`centripush.models.platform.support_normal_forces` at the
    samples' phases θ = ω t + θ0 with their contact force and the platform's acceleration
    (:func:`centripush.models.platform.platform_acceleration` of the sample's velocity:
    0 while it sticks); between samples they are not resolved (the closed-form rows bound
    them).  Requires support geometry.
    """
    geometry = case.platform.geometry
    if geometry is None:
        raise ValueError("steady_support_loads: the case has no [platform.geometry]")
    t = np.asarray(sim.t, dtype=float)
    w = case.actuator.speed
    window = t >= t[-1] - 20 * 2 * math.pi / w
    theta = w * t[window] + case.actuator.phase
    force = np.asarray(sim.contact_force, dtype=float)[window]
    mt, ub = case.total_mass, case.actuator.unbalance
    velocity = np.asarray(sim.v_platform, dtype=float)[window]
    acc = platform_acceleration(mt, ub, w, theta, force, velocity, case.platform.friction,
                                case.platform.mu_s)  # fmt: skip
    front, rear = support_normal_forces(
        geometry, mt, ub, w, theta, contact_force=force, acceleration=acc
    )
    return float(np.min(front)), float(np.min(rear))


def _support_check(case: Case, sim: Any) -> Check:
    """No support unloads in steady state: the simulated trace and the closed form."""
    steady = sim.steady
    rows = tipping_rows(
        case,
        speed=case.actuator.speed,
        min_force=steady.min_force,
        max_force=steady.min_force + steady.ripple,
    )
    traced = steady_support_loads(case, sim) if len(sim.t) > 1 else (math.nan, math.nan)
    ok = rows_met(rows, SUPPORT_SLACK) and all(v >= 0.0 for v in traced)
    detail = "; ".join(
        f"{side}: least load {1e3 * v:.2f} mN along the trace, {1e3 * float(r.value):.2f} mN "
        "closed form"
        for side, v, r in zip(("front", "rear"), traced, rows, strict=True)
    )
    return Check("no support unloads", ok, detail)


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
    req = case.requirements
    chosen = with_design(case, design)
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
        rows = simulated_rows(req, static)
        if req.mean_force is not None:
            err = steady.mean_force / req.mean_force - 1.0
            checks.append(
                Check(
                    "mean force",
                    rows_met(band_rows(req, steady.mean_force, req.mean_force_tolerance),
                             BAND_SLACK * req.mean_force_tolerance),
                    f"{steady.mean_force * 1e3:.3f} mN vs target {req.mean_force * 1e3:.3f} mN "
                    f"({100 * err:+.2f} %, tolerance ±{100 * req.mean_force_tolerance:.1f} %)",
                )
            )  # fmt: skip
        checks.append(
            Check(
                f"no {req.detachment} detachment",
                not simulated_detached(req, static, rows),
                f"min force {steady.min_force * 1e3:.3f} mN, "
                f"min compression {steady.min_compression * 1e6:.3f} µm",
            )
        )
        if chosen.platform.geometry is not None:
            checks.append(_support_check(chosen, static))
    if req.time_constant_max is not None:
        tau = static.time_constant
        (row,) = time_constant_row(req, tau, static.time_constant_below)
        shown = row.note or f"tau = {display_value(tau, 'time')}"
        checks.append(
            Check(
                "time constant",
                row.met(),
                f"{shown} vs max {display_value(req.time_constant_max, 'time')}",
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
    ok = all(c.ok for c in checks)
    return VerificationResult(
        status=VerificationStatus.VERIFIED if ok else VerificationStatus.NOT_VERIFIED,
        checks=tuple(checks),
        static=static,
        movable=moving_run,
        notes=tuple(notes),
    )
