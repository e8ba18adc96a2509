"""The paper's linear forced response of the pushing manipulator (Eq. 4–6; docs/model.md §4).

With the object static and the tip attached, the paper approximates the platform +
manipulator as a linear mass–spring–damper driven by the motors' horizontal force
u = F0 sin θ (Eq. 1), friction entering only through the mean force F̄, which is an
*input* here (the exact orbit of :mod:`models.periodic` computes it):

    M_t δ̈ + b δ̇ + k δ = F0 sin(ωt) + (mean terms balancing F̄),

so that the compression is δ(t) = F̄/k + X sin(ωt − ψ) with the receptance amplitude
X = F0 / sqrt((k − M_t ω²)² + (b ω)²) and phase ψ = atan2(b ω, k − M_t ω²).
In the paper's variables (Eq. 4) the manipulator length is y = l0 − δ:

    y(t) = A0 + B cos(ωt + α),  A0 = l0 − F̄/k,  B = X,  α = π/2 − ψ  (mod 2π)

(cos(ωt + π/2 − ψ) = −sin(ωt − ψ)).  Eq. 5 is A0 + B <= l0, i.e. min δ = F̄/k − B >= 0;
its left side peaks at the resonance k = M_t ω² (Fig. 8).  Eq. 6, the transmitted
force F_m = k δ + b δ̇ = F̄ + X sqrt(k² + (bω)²) sin(ωt − ψ + atan2(bω, k)), has the
amplitude F0 · TR with the force transmissibility TR = sqrt(k² + (bω)²) / sqrt((k −
M_t ω²)² + (bω)²) (peak-to-peak ripple 2 F0 TR).

Each formula is written once (:func:`linear_terms`) and evaluates on floats, numpy
arrays or CasADi symbols.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import casadi as ca
import numpy as np

from centripush.models.backend import array_module
from centripush.models.parameters import Case

__all__ = [
    "HarmonicResponse",
    "linear_function",
    "linear_response",
    "linear_terms",
]

_ops = array_module


def linear_terms(
    stiffness: Any,
    damping: Any,
    speed: Any,
    total_mass: Any,
    unbalance: Any,
    mean_force: Any,
    natural_length: Any = 0.0,
) -> dict[str, Any]:
    """Closed forms of Eq. 4–6 for floats, arrays or CasADi symbols.

    Parameters: k [N/m], b [N·s/m], ω [rad/s], M_t [kg], n m_e r [kg·m], F̄ [N], l0 [m].
    Returns a dict of expressions: ``force_amplitude`` F0 [N], ``receptance`` X = B
    [m], ``phase_lag`` ψ [rad], ``alpha`` α of Eq. 4 [rad], ``A0`` [m] (Eq. 4),
    ``eq5_lhs`` A0 + B [m] (Eq. 5), ``mean_compression`` F̄/k [m],
    ``min_compression`` F̄/k − B [m], ``transmissibility`` TR [–],
    ``force_amplitude_transmitted`` F0·TR [N] (Eq. 6), ``ripple`` 2 F0 TR [N],
    ``max_force``, ``min_force`` F̄ ± F0 TR [N].
    """
    xp = _ops(stiffness, damping, speed, total_mass, unbalance, mean_force, natural_length)
    k, b, w, m = stiffness, damping, speed, total_mass
    f0 = unbalance * w**2
    detuning = k - m * w**2  # N/m, k − M_t ω²
    bw = b * w  # N/m
    dyn = xp.sqrt(detuning**2 + bw**2)  # N/m, |dynamic stiffness|
    x = f0 / dyn  # m, B
    psi = xp.arctan2(bw, detuning) if xp is np else ca.atan2(bw, detuning)
    alpha = math.pi / 2 - psi
    mean_comp = mean_force / k
    a0 = natural_length - mean_comp
    tr = xp.sqrt(k**2 + bw**2) / dyn
    famp = f0 * tr
    return {
        "force_amplitude": f0,
        "receptance": x,
        "phase_lag": psi,
        "alpha": alpha,
        "A0": a0,
        "eq5_lhs": a0 + x,
        "mean_compression": mean_comp,
        "min_compression": mean_comp - x,
        "transmissibility": tr,
        "force_amplitude_transmitted": famp,
        "ripple": 2.0 * famp,
        "max_force": mean_force + famp,
        "min_force": mean_force - famp,
    }


@dataclass(frozen=True)
class HarmonicResponse:
    """The linear forced response (Eq. 4–6) at one case and mean force."""

    mean_force: float  # N, F̄ (input)
    force_amplitude: float  # N, F0 = n m_e r ω²
    A0: float  # m, centre of oscillation of the length y (Eq. 4; needs l0, else −F̄/k)
    B: float  # m, amplitude of the oscillation (Eq. 4)
    alpha: float  # rad, phase α of Eq. 4
    phase_lag: float  # rad, ψ: lag of δ behind u
    natural_length: float | None  # m, l0
    eq5_lhs: float | None  # m, A0 + B (Eq. 5: detached when > l0); None without l0
    mean_compression: float  # m, F̄/k
    min_compression: float  # m, F̄/k − B (Eq. 5 in the form min δ >= 0)
    transmissibility: float  # –, TR
    force_amplitude_transmitted: float  # N, amplitude of F_m − F̄ (Eq. 6)
    ripple: float  # N, peak to peak 2 F0 TR
    max_force: float  # N
    min_force: float  # N
    resonance_stiffness: float  # N/m, k = M_t ω² (the peak of Fig. 8)


def linear_response(case: Case, mean_force: float) -> HarmonicResponse:
    """The paper's linear periodic response (Eq. 4–6) of ``case`` at mean force F̄ [N]."""
    m = case.manipulator
    l0 = m.natural_length
    t = linear_terms(
        m.stiffness,
        m.damping,
        case.actuator.speed,
        case.total_mass,
        case.actuator.unbalance,
        mean_force,
        0.0 if l0 is None else l0,
    )
    f = {key: float(v) for key, v in t.items()}
    return HarmonicResponse(
        mean_force=float(mean_force),
        force_amplitude=f["force_amplitude"],
        A0=f["A0"],
        B=f["receptance"],
        alpha=f["alpha"] % (2 * math.pi),
        phase_lag=f["phase_lag"],
        natural_length=l0,
        eq5_lhs=None if l0 is None else f["eq5_lhs"],
        mean_compression=f["mean_compression"],
        min_compression=f["min_compression"],
        transmissibility=f["transmissibility"],
        force_amplitude_transmitted=f["force_amplitude_transmitted"],
        ripple=f["ripple"],
        max_force=f["max_force"],
        min_force=f["min_force"],
        resonance_stiffness=case.total_mass * case.actuator.speed**2,
    )


def linear_function() -> ca.Function:
    """CasADi function of Eq. 4–6: (k, b, ω, M_t, n m_e r, F̄, l0) -> the terms above."""
    names = ("k", "b", "omega", "total_mass", "unbalance", "mean_force", "natural_length")
    syms = [ca.MX.sym(n) for n in names]
    terms = linear_terms(*syms)
    keys = list(terms)
    return ca.Function("linear_response", syms, [terms[k] for k in keys], list(names), keys)
