"""The 1-D reduction of a planar case, and a planar case at a chosen design (§12).

The planar model reduces exactly to §2–§3 when the motors' horizontal forces all act
along the needle's axis d and their vertical forces add to one sinusoid with them: with
every motor at the same |ω|, motor j (sense s_j = sign ω_j, forward e_j, phase θ0_j)
pushes the platform horizontally by s_j m_j r_j ω² sin(|ω| t + s_j θ0_j) along e_j and
vertically by −m_j r_j ω² cos(|ω| t + s_j θ0_j).  When s_j e_j = d for every motor, the
sum is the 1-D actuation u = F0 sin θ, N = M_t g + F0 cos θ with

    F0 = |Z| ω²,  θ = |ω| t + arg Z,  Z = Σ_j m_j r_j exp(i s_j θ0_j),

and M_t = M + Σ m_j; the needle pushes along d against a face normal to d, and the
isotropic friction at the supports adds up to μ N along d whatever the load shares (as
long as every support carries load).  The yaw moments of the motors and the needle
about the CM (an off-centre needle, motors not symmetric about d) do not enter the
reduction: the planar verification measures what they do (the yaw drift, the tip slide).

:func:`one_d_case` builds that 1-D :class:`~centripush.models.parameters.Case` (the
optimiser's model of a planar case) and :func:`planar_at_design` puts a design (k, b,
ω) back into the planar case: each motor at s_j ω, phases as given.

The 1-D support geometry (``platform.geometry``, the tipping rows of the optimiser):
the supports, the motors and the needle projected on d, front and rear support lines at
the largest and the smallest projection, the motors' offset and height the m r-weighted
means of theirs, the CM height and the needle tip's.  For supports symmetric about d
(one in front, two behind, as the bundled robot) the 1-D loads are the planar ones
(front = N_a, rear = N_b + N_c); otherwise the 1-D rows are the pitch balance only and
the planar verification's support loads are the check.  Motors at ground height (z = 0)
give no 1-D geometry (§2's lift-off limit; ``platform.geometry.motor_height`` must be
> 0): the planar loads are again the check.
"""

from __future__ import annotations

import cmath
import math
from dataclasses import replace

from centripush.models.parameters import (
    Actuator,
    Case,
    Manipulator,
    ParameterError,
    Platform,
    PushedObject,
    Scenario,
    SupportGeometry,
)
from centripush.models.planar.case import PlanarCase

__all__ = ["ALIGNMENT_TOLERANCE", "one_d_case", "planar_at_design"]

#: –, largest |s_j e_j × d| accepted as "along the needle": rounding of a direction
#: normalised from the case file, not a tilt
ALIGNMENT_TOLERANCE = 1e-9


def _dot(a: tuple[float, ...], b: tuple[float, ...]) -> float:
    return a[0] * b[0] + a[1] * b[1]


def _check_reducible(case: PlanarCase) -> None:
    if not case.equal_speeds:
        raise ParameterError(
            f"{case.motors[1].key}.speed",
            "the 1-D reduction that designs a planar case needs every motor at the same "
            f"|speed| (got {', '.join(f'{m.speed:g}' for m in case.motors)} rad/s)",
        )
    d = case.needle.direction
    for m in case.motors:
        s = math.copysign(1.0, m.speed)
        along = (s * m.forward[0], s * m.forward[1])
        cross = along[0] * d[1] - along[1] * d[0]
        if abs(cross) > ALIGNMENT_TOLERANCE or _dot(along, d) <= 0.0:
            raise ParameterError(
                f"{m.key}.forward",
                f"the 1-D reduction that designs a planar case needs every motor's force "
                f"along the needle axis {list(d)} (forward times the sign of speed), got "
                f"{list(along)}",
            )
    if case.object is None or not case.push:
        raise ParameterError("object", "a design pushes an object: the case needs [object]")


def _geometry(case: PlanarCase) -> SupportGeometry | None:
    d = case.needle.direction
    xs = [_dot(p, d) for p in case.platform.supports]
    weights = [m.unbalance for m in case.motors]
    total = sum(weights)
    offset = sum(w * _dot(m.position, d) for w, m in zip(weights, case.motors, strict=True))
    height = sum(w * m.position[2] for w, m in zip(weights, case.motors, strict=True))
    if height / total <= 0.0:
        return None
    return SupportGeometry(
        support_front=max(xs),
        support_rear=min(xs),
        motor_height=height / total,
        com_height=case.platform.com_height,
        motor_offset=offset / total,
        needle_height=case.needle.tip[2],
    )


def one_d_case(case: PlanarCase) -> Case:
    """The 1-D case the planar ``case`` reduces to (module docstring): its platform,
    the motors as one equivalent actuator along the needle axis, the needle, the object,
    its scenario, requirements and bounds.  Raises
    :class:`~centripush.models.parameters.ParameterError` naming the key when the
    motors do not reduce (unequal |speeds|, a force not along the needle, no object)."""
    _check_reducible(case)
    z = case.unbalance_phasor
    n = len(case.motors)
    masses = sum(m.eccentric_mass for m in case.motors)
    if case.cancelled(abs(z)):
        raise ParameterError(
            "actuator.motor", "the motors' forces cancel (their phases): nothing to reduce"
        )
    actuator = Actuator(
        motors=n,
        eccentric_mass=masses / n,
        eccentricity=abs(z) / masses,
        speed=abs(case.motors[0].speed),
        phase=cmath.phase(z),
    )
    p = case.platform
    platform = Platform(p.mass, p.friction, p.friction_static, _geometry(case))
    nd = case.needle
    obj = case.object
    assert obj is not None  # _check_reducible
    return Case(
        platform=platform,
        actuator=actuator,
        manipulator=Manipulator(nd.stiffness, nd.damping),
        object=PushedObject(obj.mass, obj.friction, obj.fixed),
        scenario=Scenario(gap=case.scenario.gap, duration=case.scenario.duration),
        requirements=case.requirements,
        bounds=case.bounds,
        name=case.name,
    )


def planar_at_design(
    case: PlanarCase, stiffness: float, damping: float, speed: float
) -> PlanarCase:
    """``case`` with the needle's k [N/m], b [N s/m] and every motor at ``speed`` [rad/s]
    in its own sense (s_j ω), phases as given."""
    motors = tuple(replace(m, speed=math.copysign(speed, m.speed)) for m in case.motors)
    needle = replace(case.needle, stiffness=stiffness, damping=damping)
    return replace(case, motors=motors, needle=needle)
