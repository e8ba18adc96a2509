"""Energy books of a planar run (docs/model.md §12), from its recorded trajectory.

W_motors = D_supports + D_tip + D_damper + Δ(kinetic + spring) + residual, every term
the trapezoidal quadrature of its power on the step ends (t_k, q_k, v_k):

- motor power Σ_j m_j r_j ω_j² sin θ_j (e_j · V + (p_j × e_j)_z Ω), e_j in the ground
  frame;
- support friction Σ_i μ N_i |u_i| (u_i the velocity of support i; 0 while stuck), with
  N_i the step's mean load (the recorded row of the step's end) times the mean of |u_i|
  at the step's ends (a midpoint rule, second order as the trapezoids);
- tip friction μ_t F_c |tip velocity along the face|;
- damper b δ̇² while in contact; spring ½ k δ² while in contact; kinetic
  ½ M_t |V|² + ½ I_z Ω².

The powers come from the physical laws, not from the scheme's impulses, so the
residual is the scheme's energy error and shrinks with the step: an independent check of
the friction law and of the work of the motors.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from centripush.models.planar.case import PlanarCase
from centripush.models.planar.result import PlanarResult

__all__ = ["PlanarEnergy", "energy_balance"]


@dataclass(frozen=True)
class PlanarEnergy:
    """Energy books [J] of a planar run."""

    motor_work: float  # J
    support_friction: float  # J
    tip_friction: float  # J
    damper: float  # J
    kinetic_change: float  # J
    spring_change: float  # J
    residual: float  # J, motor work minus everything else

    @property
    def dissipated(self) -> float:
        """J, friction and damper dissipation."""
        return self.support_friction + self.tip_friction + self.damper

    @property
    def relative_residual(self) -> float:
        """|residual| / dissipated energy."""
        return abs(self.residual) / max(self.dissipated, 1e-300)


def energy_balance(case: PlanarCase, result: PlanarResult) -> PlanarEnergy:
    """Close the energy books of ``result`` (module docstring)."""
    t, v, phi = result.t, result.velocity, result.heading
    c, s = np.cos(phi), np.sin(phi)
    p_motor = np.zeros(len(t))
    for m in case.motors:
        th = m.speed * t + m.phase
        ex = c * m.forward[0] - s * m.forward[1]
        ey = s * m.forward[0] + c * m.forward[1]
        arm = m.position[0] * m.forward[1] - m.position[1] * m.forward[0]
        p_motor += (
            m.unbalance * m.speed**2 * np.sin(th) * (ex * v[:, 0] + ey * v[:, 1] + arm * v[:, 2])
        )
    p_fric = np.zeros(len(t))
    for i, (x, y) in enumerate(case.platform.supports):
        rx, ry = c * x - s * y, s * x + c * y
        ux, uy = v[:, 0] - v[:, 2] * ry, v[:, 1] + v[:, 2] * rx
        speed = np.hypot(ux, uy)
        p_fric[1:] += (
            case.platform.friction * result.support_loads[1:, i] * 0.5 * (speed[1:] + speed[:-1])
        )
    nd = case.needle
    nx, ny = nd.direction
    rtx = c * nd.tip[0] - s * nd.tip[1]
    rty = s * nd.tip[0] + c * nd.tip[1]
    ddot = nx * v[:, 0] + ny * v[:, 1] + v[:, 2] * (ny * rtx - nx * rty)
    tslide = -ny * v[:, 0] + nx * v[:, 1] + v[:, 2] * (nx * rtx + ny * rty)
    on = result.contact_force > 0
    p_damp = np.where(on, nd.damping * ddot**2, 0.0)
    p_tip = nd.tip_friction * result.contact_force * np.abs(tslide)
    e_spring = np.where(on, 0.5 * nd.stiffness * np.maximum(result.compression, 0.0) ** 2, 0.0)
    mt, iz = case.total_mass, case.platform.yaw_inertia
    e_kin = 0.5 * mt * (v[:, 0] ** 2 + v[:, 1] ** 2) + 0.5 * iz * v[:, 2] ** 2

    def integral(p: np.ndarray) -> float:
        return float(np.trapezoid(p, t))

    w = integral(p_motor)
    d_s = float(np.sum(p_fric[1:] * np.diff(t)))  # step means: one value per step
    d_t, d_d = integral(p_tip), integral(p_damp)
    dk = float(e_kin[-1] - e_kin[0])
    ds = float(e_spring[-1] - e_spring[0])
    return PlanarEnergy(
        motor_work=w,
        support_friction=d_s,
        tip_friction=d_t,
        damper=d_d,
        kinetic_change=dk,
        spring_change=ds,
        residual=w - d_s - d_t - d_d - dk - ds,
    )
