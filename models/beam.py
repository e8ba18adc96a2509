"""Manipulator hardware: the cantilever base and the needle (docs/model.md §5).

The manipulator is a thin aluminium sheet clamped to the platform at one end (the
*base*, an end-loaded cantilever of free length L, width w, thickness t) carrying a
needle at its free end.  The needle's axis is along the pushing direction, i.e. along
the sheet's bending deflection, so the contact force loads the sheet in bending and
the needle axially: the two springs act in series.

Every formula is written once and works on floats, numpy arrays and CasADi symbols
(the math namespace is chosen from the argument types by :func:`_ops`, as in
:mod:`models.platform`).  Symbols: E Young's modulus [Pa], ρ density [kg/m³],
I second moment of area [m⁴], A cross-section [m²].

Sources
-------
- TRO 2008: the IEEE Transactions on Robotics (2008) follow-up of the seed paper by
  Vartholomeos & Papadopoulos, eq. 35 (base stiffness) and Table III (the base built).
- Euler–Bernoulli beam theory (Timoshenko & Gere, *Mechanics of Materials*; Rao,
  *Vibration of Continuous Systems*, §11 for the cantilever with a tip mass);
  Euler column buckling (Timoshenko & Gere, *Theory of Elastic Stability*, §2.1).
"""

from __future__ import annotations

import math
from typing import Any

from centripush.models.backend import array_module

__all__ = [
    "CANTILEVER_FIRST_ROOT",
    "RAYLEIGH_MASS_FRACTION",
    "assembly_stiffness",
    "base_mass",
    "base_stiffness",
    "first_bending_frequency",
    "needle_area",
    "needle_axial_stiffness",
    "needle_buckling_load",
    "needle_mass",
    "needle_second_moment",
    "root_bending_stress",
    "series_stiffness",
    "sheet_second_moment",
]

#: Rayleigh effective-mass fraction of a uniform cantilever under its static tip-load
#: deflection shape: the beam contributes 33/140 of its mass at the tip.
RAYLEIGH_MASS_FRACTION = 33.0 / 140.0

#: first root of the clamped–free frequency equation 1 + cos β cosh β = 0 (no tip mass)
CANTILEVER_FIRST_ROOT = 1.8751040687119611


_ops = array_module


# -- base: the cantilever sheet -------------------------------------------------------
def sheet_second_moment(width: Any, thickness: Any) -> Any:
    """I = w t³ / 12 [m⁴], rectangular section bent about its thin axis."""
    return width * thickness**3 / 12.0


def base_stiffness(youngs_modulus: Any, width: Any, thickness: Any, length: Any) -> Any:
    """k_base = E w t³ / (4 L³) [N/m] (TRO 2008 eq. 35).

    Tip stiffness of an end-loaded cantilever, 3 E I / L³ with I = w t³ / 12.
    """
    return youngs_modulus * width * thickness**3 / (4.0 * length**3)


def root_bending_stress(force: Any, length: Any, width: Any, thickness: Any) -> Any:
    """σ_root = 6 F L / (w t²) [Pa]: largest bending stress, at the clamped root.

    Bending moment F L at the root over the section modulus w t² / 6 (end-loaded
    cantilever, Euler–Bernoulli).
    """
    return 6.0 * force * length / (width * thickness**2)


def base_mass(density: Any, width: Any, thickness: Any, length: Any) -> Any:
    """m_base = ρ L w t [kg], mass of the free length of the sheet."""
    return density * length * width * thickness


def first_bending_frequency(
    youngs_modulus: Any,
    density: Any,
    width: Any,
    thickness: Any,
    length: Any,
    tip_mass: Any,
) -> Any:
    """First bending natural frequency ω_1 [rad/s] of the base with a tip mass.

    Method: Rayleigh's quotient with the static tip-load deflection shape
    y(x) ∝ x² (3L − x).  Its kinetic energy lumps 33/140 of the beam mass at the
    tip, so ω_1² = k_base / (m_tip + 33/140 ρ L w t), with k_base from eq. 35.

    Accuracy: Rayleigh's quotient is an upper bound on the exact Euler–Bernoulli
    frequency.  For m_tip = 0 it gives sqrt(420/33) = 3.5675 against the exact
    1.8751² = 3.5160 (in units of sqrt(E I / (ρ A L⁴))), +1.46 %; the error falls
    as the tip mass grows (the static shape *is* the mode in the massless-beam
    limit).  The tip mass is taken as a point mass (the needle's rotary inertia
    about the tip is neglected).
    """
    k = base_stiffness(youngs_modulus, width, thickness, length)
    m_eff = tip_mass + RAYLEIGH_MASS_FRACTION * base_mass(density, width, thickness, length)
    return _ops(k, m_eff).sqrt(k / m_eff)


# -- needle ----------------------------------------------------------------------------
def needle_area(diameter: Any) -> Any:
    """A_n = π d² / 4 [m²], solid round needle body."""
    return math.pi * diameter**2 / 4.0


def needle_second_moment(diameter: Any) -> Any:
    """I_n = π d⁴ / 64 [m⁴], solid round needle body."""
    return math.pi * diameter**4 / 64.0


def needle_axial_stiffness(youngs_modulus: Any, diameter: Any, length: Any) -> Any:
    """k_needle = E_n A_n / L_n [N/m]: axial stiffness of a uniform rod (docs/model.md §5).

    The tapered tip is short and ignored: the body diameter is used over L_n.
    """
    return youngs_modulus * needle_area(diameter) / length


def needle_mass(density: Any, diameter: Any, length: Any) -> Any:
    """m_n = ρ_n π d² L_n / 4 [kg], solid cylinder (the tip taper is ignored)."""
    return density * needle_area(diameter) * length


def needle_buckling_load(
    youngs_modulus: Any, diameter: Any, length: Any, effective_length_factor: Any = 2.0
) -> Any:
    """Euler buckling load P_cr = π² E_n I_n / (K L_n)² [N].

    ``effective_length_factor`` K = 2 by default: the needle is clamped in the base
    and its tip, pressed on the object, is free to slide sideways (friction at a
    30–50 µm tip cannot be relied on to pin it) — the clamped–free column, the
    weakest of the classical end conditions.  Use K = 0.7 for a tip that is caught
    in the object (clamped–pinned).  The compliance of the sheet under the needle's
    root makes even K = 2 slightly optimistic; the buckling factor covers it.
    """
    return (
        math.pi**2
        * youngs_modulus
        * needle_second_moment(diameter)
        / (effective_length_factor * length) ** 2
    )


# -- assembly --------------------------------------------------------------------------
def series_stiffness(k1: Any, k2: Any) -> Any:
    """k = k1 k2 / (k1 + k2) [N/m]: two springs in series (compliances add)."""
    return k1 * k2 / (k1 + k2)


def assembly_stiffness(
    base_youngs_modulus: Any,
    width: Any,
    thickness: Any,
    length: Any,
    needle_youngs_modulus: Any,
    needle_diameter: Any,
    needle_length: Any,
) -> Any:
    """k = 1 / (1/k_base + 1/k_needle) [N/m]: the manipulator stiffness (docs/model.md §5).

    The base in bending (eq. 35) in series with the needle in compression.
    """
    return series_stiffness(
        base_stiffness(base_youngs_modulus, width, thickness, length),
        needle_axial_stiffness(needle_youngs_modulus, needle_diameter, needle_length),
    )
