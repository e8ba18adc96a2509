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

from dataclasses import dataclass, fields

from centripush.models.parameters import Base
from centripush.problems.base_sizing import BaseAnalysis, analyse_base

__all__ = ["HardwareSummary", "hardware_summary"]


@dataclass(frozen=True)
class HardwareSummary(BaseAnalysis):
    """Hardware numbers of one base + needle at a given peak force and speed: the
    sizing problem's own evaluation (:class:`~centripush.problems.base_sizing.BaseAnalysis`,
    whose fields it carries) with the force, the speed, the required factors and the
    ratios a report shows."""

    peak_force: float = 0.0  # N, the force the numbers are evaluated at
    speed: float = 0.0  # rad/s, ω
    frequency_factor: float = 0.0  # –, the required ω_1 / ω
    buckling_factor: float = 0.0  # –, the required P_cr / peak force

    @property
    def stress_ratio(self) -> float:
        """root_stress / stress_limit [–] (ok when <= 1)."""
        return self.root_stress / self.stress_limit

    @property
    def frequency_ratio(self) -> float:
        """ω_1 / ω [–] (ok when >= frequency_factor)."""
        return self.natural_frequency / self.speed

    @property
    def buckling_ratio(self) -> float:
        """P_cr / peak force [–] (ok when >= buckling_factor)."""
        return self.buckling_load / self.peak_force

    @property
    def stress_ok(self) -> bool:
        return self.relative_margins["root_stress"] >= 0.0

    @property
    def frequency_ok(self) -> bool:
        return self.relative_margins["frequency"] >= 0.0

    @property
    def buckling_ok(self) -> bool:
        return self.relative_margins["buckling"] >= 0.0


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
    return HardwareSummary(
        **{f.name: getattr(a, f.name) for f in fields(BaseAnalysis)},
        peak_force=peak_force,
        speed=speed,
        frequency_factor=base.frequency_factor,
        buckling_factor=base.buckling_factor,
    )
