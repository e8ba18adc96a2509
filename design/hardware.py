"""The manipulator hardware numbers of a built base, for the reports (docs/model.md §5).

:func:`hardware_summary` evaluates a base whose dimensions are all given (the case's
``[base]`` table, or the base chosen by ``problems.base_sizing.size_base``) with the
formulas of ``models.beam`` and the materials of ``models.materials.MATERIALS``: base
and needle stiffness and their series value, root stress at the peak force against the
fatigue limit over the safety factor, first bending frequency (Rayleigh, the needle as
tip mass) against the actuation speed, Euler buckling of the needle (K = 2) against
the peak force.  The evaluation itself is ``problems.base_sizing.analyse_base``, so
the report and the sizing problem judge a base by the same numbers.
"""

from __future__ import annotations

from dataclasses import dataclass

from centripush.models.parameters import Base
from centripush.problems.base_sizing import analyse_base


@dataclass(frozen=True)
class HardwareSummary:
    """Hardware numbers of one base + needle at a given peak force and speed."""

    material: str  # key of MATERIALS, the base sheet
    needle_material: str  # key of MATERIALS, the needle
    length: float  # m, L (free length of the sheet)
    width: float  # m, w
    thickness: float  # m, t
    needle_diameter: float  # m
    needle_length: float  # m, L_n
    base_stiffness: float  # N/m, E w t³ / (4 L³) (TRO 2008 eq. 35)
    needle_stiffness: float  # N/m, E_n A_n / L_n
    assembly_stiffness: float  # N/m, base and needle in series
    peak_force: float  # N, the force the numbers below are evaluated at
    speed: float  # rad/s, ω
    root_stress: float  # Pa, 6 F L / (w t²)
    stress_limit: float  # Pa, fatigue limit / safety factor
    stress_ratio: float  # –, root_stress / stress_limit (ok when <= 1)
    natural_frequency: float  # rad/s, ω_1 of the base with the needle as tip mass
    frequency_ratio: float  # –, ω_1 / ω (ok when >= base.frequency_factor)
    frequency_factor: float  # –, the required ω_1 / ω
    buckling_load: float  # N, Euler, clamped–free needle (K = 2)
    buckling_ratio: float  # –, P_cr / peak force (ok when >= base.buckling_factor)
    buckling_factor: float  # –, the required P_cr / peak force
    base_mass: float  # kg, ρ L w t
    needle_mass: float  # kg
    stress_ok: bool
    frequency_ok: bool
    buckling_ok: bool
    ok: bool  # all three


def hardware_summary(base: Base, peak_force: float, speed: float) -> HardwareSummary:
    """Evaluate a built base (every dimension given) at a peak force [N] and speed [rad/s].

    Raises
    ------
    ValueError
        When ``base.length``, ``base.width`` or ``base.thickness`` is ``None`` (the
        message names them), a material is not in ``MATERIALS``, or the peak force or
        speed is not a positive finite number.
    """
    a = analyse_base(base, peak_force, speed)
    stress_ratio = a.root_stress / a.stress_limit
    frequency_ratio = a.natural_frequency / speed
    buckling_ratio = a.buckling_load / peak_force
    stress_ok = a.relative_margins["root_stress"] >= 0.0
    frequency_ok = a.relative_margins["frequency"] >= 0.0
    buckling_ok = a.relative_margins["buckling"] >= 0.0
    return HardwareSummary(
        material=a.material,
        needle_material=a.needle_material,
        length=a.length,
        width=a.width,
        thickness=a.thickness,
        needle_diameter=a.needle_diameter,
        needle_length=a.needle_length,
        base_stiffness=a.base_stiffness,
        needle_stiffness=a.needle_stiffness,
        assembly_stiffness=a.assembly_stiffness,
        peak_force=peak_force,
        speed=speed,
        root_stress=a.root_stress,
        stress_limit=a.stress_limit,
        stress_ratio=stress_ratio,
        natural_frequency=a.natural_frequency,
        frequency_ratio=frequency_ratio,
        frequency_factor=base.frequency_factor,
        buckling_load=a.buckling_load,
        buckling_ratio=buckling_ratio,
        buckling_factor=base.buckling_factor,
        base_mass=a.base_mass,
        needle_mass=a.needle_mass,
        stress_ok=stress_ok,
        frequency_ok=frequency_ok,
        buckling_ok=buckling_ok,
        ok=stress_ok and frequency_ok and buckling_ok,
    )
