"""Actuation and platform closed forms (Eq. 1–2, Fig. 4; docs/model.md §2).

Each formula is written once and works on floats, numpy arrays and CasADi symbols
alike: the math module is chosen from the argument types
(:func:`centripush.models.backend.array_module`).  The
case-level summary :func:`platform_limits` evaluates them for one case.

Symbols: M_t total platform mass [kg], n m_e r the unbalance [kg·m], ω speed [rad/s],
μ Coulomb coefficient [–], g = 9.81 m/s².
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from centripush.models.backend import array_module
from centripush.models.parameters import Case, G, SupportGeometry, static_friction

__all__ = [
    "PlatformLimits",
    "actuation_force",
    "blocking_force",
    "force_amplitude",
    "liftoff_speed",
    "max_load_mass",
    "normal_force",
    "platform_acceleration",
    "platform_limits",
    "slip_onset_speed",
    "support_load_minima",
    "support_normal_forces",
    "tipping_speed",
]

_ops = array_module


def force_amplitude(unbalance: Any, speed: Any) -> Any:
    """F0 = n m_e r ω² [N], the amplitude of the motors' force (Eq. 1)."""
    return unbalance * speed**2


def actuation_force(unbalance: Any, speed: Any, theta: Any) -> Any:
    """Horizontal force of the motors on the platform, u = F0 sin θ [N] (Eq. 1)."""
    return force_amplitude(unbalance, speed) * _ops(theta, speed).sin(theta)


def normal_force(total_mass: Any, unbalance: Any, speed: Any, theta: Any) -> Any:
    """Normal force of the ground on the platform, N = M_t g + F0 cos θ [N] (Eq. 1)."""
    return total_mass * G + force_amplitude(unbalance, speed) * _ops(theta, speed).cos(theta)


def liftoff_speed(total_mass: Any, unbalance: Any) -> Any:
    """ω_lift = sqrt(M_t g / (n m_e r)) [rad/s]: above it N < 0 somewhere in the cycle."""
    return _ops(total_mass, unbalance).sqrt(total_mass * G / unbalance)


def slip_onset_speed(total_mass: Any, unbalance: Any, friction_static: Any) -> Any:
    """ω_slip = sqrt(μ M_t g / (n m_e r sqrt(1+μ²))) [rad/s] (TRO 2008 eq. 7).

    The smallest speed at which u can exceed the static friction μ_s N at some θ.
    """
    xp = _ops(total_mass, unbalance, friction_static)
    mu = friction_static
    return xp.sqrt(mu * total_mass * G / (unbalance * xp.sqrt(1.0 + mu**2)))


def blocking_force(total_mass: Any, unbalance: Any, speed: Any, friction_static: Any) -> Any:
    """F_b(ω) = F0 sqrt(1+μ²) − μ M_t g [N] (Fig. 4a).

    Negative below the slip-onset speed (the platform cannot press at all there);
    :func:`platform_limits` reports it clipped at zero.
    """
    xp = _ops(total_mass, unbalance, speed, friction_static)
    mu = friction_static
    return force_amplitude(unbalance, speed) * xp.hypot(1.0, mu) - mu * total_mass * G


def max_load_mass(
    total_mass: Any, unbalance: Any, speed: Any, friction_static: Any, object_friction: Any
) -> Any:
    """m_max = F_b / (μ_o g) [kg] (Fig. 4b; the paper's figure uses μ_o = μ)."""
    return blocking_force(total_mass, unbalance, speed, friction_static) / (object_friction * G)


def platform_acceleration(
    total_mass: Any,
    unbalance: Any,
    speed: Any,
    theta: Any,
    contact_force: Any,
    velocity: Any,
    friction: float,
    friction_static: float | None = None,
) -> Any:
    """The platform's acceleration a [m/s²] on the 1-D push (Eq. 3, MODEL.md §3), numpy.

    Sliding (v ≠ 0): M_t a = F0 sin θ − F_c − μ N sgn v with N = M_t g + F0 cos θ.  At
    v = 0 the set-valued law decides: it sticks (a = 0) while the force to hold it,
    |F0 sin θ − F_c|, is at most μ_s N (``friction_static``, default μ); otherwise it
    slides off in the sense of that force (a sample at a slip reversal).
    """
    n = normal_force(total_mass, unbalance, speed, theta)
    drive = actuation_force(unbalance, speed, theta) - contact_force
    v = np.asarray(velocity, dtype=float)
    mu_s = static_friction(friction, friction_static)
    sense = np.where(v != 0.0, np.sign(v), np.where(np.abs(drive) > mu_s * n, np.sign(drive), 0.0))
    return np.where(sense != 0.0, (drive - friction * n * sense) / total_mass, 0.0)


def support_normal_forces(
    geometry: SupportGeometry,
    total_mass: Any,
    unbalance: Any,
    speed: Any,
    theta: Any,
    ground_friction: Any | None = None,
    contact_force: Any = 0.0,
    acceleration: Any = 0.0,
) -> tuple[Any, Any]:
    """Front and rear support normal forces (N_f, N_r) [N] from planar moment balance.

    Forces on the platform: gravity M_t g at the CoM, the motors' force
    (F0 sin θ, −F0 cos θ) at (motor_offset, motor_height), the object's force −F_c
    (``contact_force`` F_c >= 0, the needle pressing forward) at ``needle_height``, the
    ground normals at the two support lines and the ground friction f (horizontal, +x)
    at ground level.  The platform does not pitch, so the moments about the CoM balance
    (the d'Alembert force −M_t a of its acceleration a acts there).  The friction is
    ``ground_friction`` when given; otherwise it follows from the platform's
    ``acceleration`` a [m/s²] (default 0, a held or sticking platform):
    f = M_t a + F_c − F0 sin θ.  Written about the ground point below the CoM instead,
    the friction drops out and the d'Alembert force −M_t a at the CoM height h_c appears:
    the tilting moment is x_m F0 cos θ + h_m F0 sin θ − h_n F_c − h_c M_t a, the 1-D (x–z)
    form of ``models.planar.loads`` (MODEL.md §12).  Pitch dynamics are left out: the
    supports stay on the ground until a load reaches zero.
    """
    xp = _ops(speed, theta)
    f0 = force_amplitude(unbalance, speed)
    s, c = xp.sin(theta), xp.cos(theta)
    if ground_friction is None:
        ground_friction = total_mass * acceleration + contact_force - f0 * s
    xf, xr = geometry.support_front, geometry.support_rear
    xm, hm, hc = geometry.motor_offset, geometry.motor_height, geometry.com_height
    hn = geometry.needle_height
    normal = total_mass * G + f0 * c
    # moment about the CoM:
    # xf N_f + xr N_r + hc f - xm F0 c - (hm - hc) F0 s + (hn - hc) F_c = 0
    moment = xm * f0 * c + (hm - hc) * f0 * s - hc * ground_friction - (hn - hc) * contact_force
    front = (moment - xr * normal) / (xf - xr)
    rear = (xf * normal - moment) / (xf - xr)
    return front, rear


def support_load_minima(
    geometry: SupportGeometry,
    total_mass: Any,
    unbalance: Any,
    speed: Any,
    force_min: Any = 0.0,
    force_max: Any = 0.0,
    friction: float | None = None,
) -> tuple[Any, Any]:
    """Least front and rear loads [N] over a cycle of the motors (MODEL.md §2, §12).

    The contact force F_c may take any value in [``force_min``, ``force_max``] at any
    phase θ (a bound that ignores how F_c and θ are correlated on the orbit, so it is
    conservative).  :func:`support_normal_forces` is linear in F_c at each θ, so the worst
    F_c is an end of the range, and the rest, A + F0 (α cos θ + β sin θ), has the least
    value A − F0 sqrt(α² + β²) over θ.  With W = M_t g, F0 = n m_e r ω², span x_f − x_r:

    - held (sticking, a = 0; ``friction`` None: only this one):

        N_f,min = (−x_r W − h_n F_max − F0 sqrt((x_m − x_r)² + h_m²)) / span
        N_r,min = ( x_f W + h_n F_min − F0 sqrt((x_f − x_m)² + h_m²)) / span

    - sliding forward or back (σ = ±1) with the kinetic ``friction`` μ: the ground's
      friction is −σ μ N, N = W + F0 cos θ, so the platform's acceleration is
      M_t a = F0 sin θ − F_c − σ μ N, whose d'Alembert force −M_t a at the CoM height
      h_c tilts the platform (the needle's arm becomes h_n − h_c, the motors' h_m − h_c
      and the friction's lever −h_c, at the CoM):

        N_f,min = ((−x_r + σ μ h_c) W − (h_n − h_c) F_c*
                   − F0 sqrt((x_m − x_r + σ μ h_c)² + (h_m − h_c)²)) / span
        N_r,min = ((x_f − σ μ h_c) W + (h_n − h_c) F_c*
                   − F0 sqrt((x_f − x_m − σ μ h_c)² + (h_m − h_c)²)) / span

      with F_c* the end of the range that lowers each (F_max for the front when
      h_n >= h_c, else F_min; the reverse for the rear).

    With ``friction`` the result is the least over the three modes, each at any phase: a
    bound over every periodic orbit with that force range (the orbit sticks and slides
    either way at phases it decides).  Floats, arrays and CasADi expressions alike (the
    compliance problem's tipping rows, ``problems.requirements.tipping_rows``).
    """
    xp = _ops(speed, force_min, force_max)
    w = total_mass * G
    f0 = force_amplitude(unbalance, speed)
    xf, xr = geometry.support_front, geometry.support_rear
    xm, hm, hn = geometry.motor_offset, geometry.motor_height, geometry.needle_height
    span = xf - xr
    front = (-xr * w - hn * force_max - f0 * xp.sqrt((xm - xr) ** 2 + hm**2)) / span
    rear = (xf * w + hn * force_min - f0 * xp.sqrt((xf - xm) ** 2 + hm**2)) / span
    if friction is None:
        return front, rear
    hc = geometry.com_height
    arm = hn - hc
    f_front = force_max if arm >= 0.0 else force_min
    f_rear = force_min if arm >= 0.0 else force_max
    for sigma in (1.0, -1.0):
        lever = sigma * friction * hc
        amp_front = xp.sqrt((xm - xr + lever) ** 2 + (hm - hc) ** 2)
        amp_rear = xp.sqrt((xf - xm - lever) ** 2 + (hm - hc) ** 2)
        slide_front = ((-xr + lever) * w - arm * f_front - f0 * amp_front) / span
        slide_rear = ((xf - lever) * w + arm * f_rear - f0 * amp_rear) / span
        front = xp.fmin(front, slide_front)
        rear = xp.fmin(rear, slide_rear)
    return front, rear


def tipping_speed(
    geometry: SupportGeometry,
    total_mass: float,
    unbalance: float,
    force_range: tuple[float, float] = (0.0, 0.0),
) -> float:
    """The smallest ω at which a support's normal force reaches zero in the cycle [rad/s].

    The held platform's (a = 0: no d'Alembert force; a sliding platform's loads are
    bounded by :func:`support_load_minima` with its friction).
    Closed form of :func:`support_load_minima` for the held platform with the contact
    force in ``force_range`` = (F_min, F_max) [N] at every speed: with W = M_t g,
    N_f >= 0 for all θ iff F0 <= (−x_r W − h_n F_max) / sqrt((x_m − x_r)² + h_m²), and
    N_r >= 0 iff F0 <= (x_f W + h_n F_min) / sqrt((x_f − x_m)² + h_m²).  Without a force
    and with h_m = x_m = 0 both reduce to the lift-off condition F0 <= W.  0 when the
    contact force alone unloads the front support.
    """
    w = total_mass * G
    fmin, fmax = force_range
    xf, xr = geometry.support_front, geometry.support_rear
    xm, hm, hn = geometry.motor_offset, geometry.motor_height, geometry.needle_height
    f_front = (-xr * w - hn * fmax) / math.hypot(xm - xr, hm)
    f_rear = (xf * w + hn * fmin) / math.hypot(xf - xm, hm)
    return math.sqrt(max(min(f_front, f_rear), 0.0) / unbalance)


@dataclass(frozen=True)
class PlatformLimits:
    """Closed-form operating window and force capability of one case (docs/model.md §2)."""

    slip_onset_speed: float  # rad/s
    liftoff_speed: float  # rad/s
    tipping_speed: float | None  # rad/s, None without platform geometry
    upper_speed: float  # rad/s, min(lift-off, tipping)
    blocking_force: float  # N, at the case speed, clipped at 0
    max_load_mass: float  # kg, at the case speed, clipped at 0 (inf for μ_o = 0)
    force_amplitude: float  # N, F0 at the case speed


def platform_limits(case: Case) -> PlatformLimits:
    """Evaluate the closed forms of docs/model.md §2 for ``case`` at its speed."""
    mt, ub = case.total_mass, case.actuator.unbalance
    mu_s, w = case.platform.mu_s, case.actuator.speed
    lift = float(liftoff_speed(mt, ub))
    geometry = case.platform.geometry
    tip = tipping_speed(geometry, mt, ub) if geometry is not None else None
    fb = max(0.0, float(blocking_force(mt, ub, w, mu_s)))
    mu_o = case.object.friction
    load = fb / (mu_o * G) if mu_o > 0 else (math.inf if fb > 0 else 0.0)
    return PlatformLimits(
        slip_onset_speed=float(slip_onset_speed(mt, ub, mu_s)),
        liftoff_speed=lift,
        tipping_speed=tip,
        upper_speed=lift if tip is None else min(lift, tip),
        blocking_force=fb,
        max_load_mass=load,
        force_amplitude=float(force_amplitude(ub, w)),
    )
