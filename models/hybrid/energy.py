"""Energy balance of a recorded hybrid run: a physics check of the simulation.

W_act = D_fric + D_damp + W_load + ΔE + E_jump + residual, each term a quadrature of
the exact segment solutions; a small residual shows that the event-driven integration
conserves energy.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from centripush.models.hybrid.modes import (
    SIN,
    SLIP_M,
    SLIP_P,
    STICK,
    VM,
    VO,
    XM,
    XO,
    System,
)
from centripush.models.hybrid.propagator import expm
from centripush.models.hybrid.result import SimulationResult
from centripush.models.parameters import Case

__all__ = ["EnergyBalance", "energy_balance"]


@dataclass(frozen=True)
class EnergyBalance:
    """Energy books of a run [J]: W_act = D_fric + D_damp + W_load + ΔE + E_jump + residual."""

    actuation_work: float  # J, ∫ u v_M dt
    platform_friction: float  # J, ∫ μ N |v_M| dt
    object_friction: float  # J, ∫ μ_o m_o g |v_o| dt
    damper: float  # J, ∫ b δ̇² dt over contact
    load_work: float  # J, ∫ F v_M dt (mean_velocity_under_load only)
    kinetic_change: float  # J, Δ(½ M_t v_M² + ½ m_o v_o²)
    spring_change: float  # J, Δ(½ k δ², counted only while in contact)
    detachment_loss: float  # J, ½kδ² dropped at force detachments minus that picked up
    residual: float  # J, W_act minus everything else

    @property
    def relative_residual(self) -> float:
        return abs(self.residual) / max(abs(self.actuation_work), 1e-300)


_GL_X, _GL_W = np.polynomial.legendre.leggauss(8)


def energy_balance(case: Case, result: SimulationResult) -> EnergyBalance:
    """Close the energy books of a recorded run by Gauss–Legendre quadrature.

    Powers are evaluated on the exact segment solutions (8 nodes per grid step).  The
    spring energy ½kδ² is counted only while in contact: the force law sets F_c = 0 when
    kδ + bδ̇ <= 0 even if δ > 0 (force detachment), and the energy then stored in the
    spring leaves the books at that instant.  It is booked as ``detachment_loss`` (and a
    re-contact at δ > 0 brings ½kδ² back in, with the opposite sign).
    """
    seg = result.segments
    if seg is None:
        raise ValueError("energy_balance needs a recorded run (simulate(..., record=True))")
    sys = System(case, load=seg.load)
    k, b = sys.k, sys.b
    w_act = d_fm = d_fo = d_damp = w_load = 0.0
    node = 0.5 * (_GL_X + 1.0)
    for t0, t1, m, z0 in zip(seg.t0, seg.t1, seg.modes, seg.z0, strict=True):
        length = t1 - t0
        if length <= 0:
            continue
        d = sys.mode_data(m)
        npieces = max(1, math.ceil(length / d.h - 1e-9))
        hp = length / npieces
        nodes = np.stack([expm(d.a * (hp * x)) for x in node])  # (8, NZ, NZ)
        step = expm(d.a * hp)
        z = z0.copy()
        for _ in range(npieces):
            zn = nodes @ z  # (8, NZ)
            wq = 0.5 * hp * _GL_W
            vm, vo = zn[:, VM], zn[:, VO]
            u = sys.f0 * zn[:, SIN]
            n = zn @ sys.row_n
            w_act += float(wq @ (u * vm))
            if m.platform != STICK:
                d_fm += float(wq @ (sys.mu * n * np.abs(vm)))
            if m.object in (SLIP_P, SLIP_M):
                d_fo += float(wq @ (sys.fo * np.abs(vo)))
            if m.contact:
                dd = zn @ sys.row_ddelta
                d_damp += float(wq @ (b * dd * dd))
            w_load += float(wq @ (seg.load * vm))
            z = step @ z
    # energies at the start and the end, and the jumps at contact switches
    z_first = seg.z0[0]
    last_m = seg.modes[-1]
    d_last = sys.mode_data(last_m)
    z_last = expm(d_last.a * (seg.t1[-1] - seg.t0[-1])) @ seg.z0[-1]

    def kinetic(zz: np.ndarray) -> float:
        return 0.5 * sys.mt * zz[VM] ** 2 + 0.5 * sys.mo * zz[VO] ** 2

    def spring(zz: np.ndarray, contact: bool) -> float:
        dl = zz[XM] - zz[XO]
        return 0.5 * k * dl * dl if contact else 0.0

    jump = 0.0
    for ev in result.events:
        if ev.modes_before.contact == ev.modes_after.contact:
            continue
        i = int(np.searchsorted(seg.t0, ev.time, side="left"))
        i = min(i, len(seg.t0) - 1)
        zz = seg.z0[i]  # the state at the start of the segment after the event
        e = spring(zz, True)
        jump += e if ev.modes_before.contact else -e
    d_kin = kinetic(z_last) - kinetic(z_first)
    d_spr = spring(z_last, last_m.contact) - spring(z_first, seg.modes[0].contact)
    residual = w_act - (d_fm + d_fo + d_damp + w_load + d_kin + d_spr + jump)
    return EnergyBalance(
        actuation_work=w_act,
        platform_friction=d_fm,
        object_friction=d_fo,
        damper=d_damp,
        load_work=w_load,
        kinetic_change=float(d_kin),
        spring_change=float(d_spr),
        detachment_loss=float(jump),
        residual=float(residual),
    )
