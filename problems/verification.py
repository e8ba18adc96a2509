"""Verify a chosen design by full hybrid simulation (issue 5, item 4).

The design is simulated against a *static* object from first contact (gap 0, from rest,
``object.fixed = true``); when the case's object is movable it is simulated a second
time as given, for information.  ``verified_ok`` holds only if, on the static-object run,
the steady mean force is within the tolerance of the target, the tip does not detach in
steady state (by the notion the requirements name), τ is within its bound and the
platform never lifts off.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Any

from models.parameters import Case, Scenario, replace_dotted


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
    case: Case, design: dict[str, float], *, movable: bool = True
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
    """
    from models.hybrid import simulate

    req = case.requirements
    chosen = design_case(case, design)
    static = simulate(static_push_case(chosen), record=True)
    checks: list[Check] = []
    lifted = bool(static.liftoff) or static.status == "liftoff"
    checks.append(Check("no lift-off", not lifted, static.message if lifted else "N > 0 always"))
    steady = static.steady
    if steady is None:
        checks.append(Check("steady state", False, f"no steady state: {static.message}"))
    else:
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
