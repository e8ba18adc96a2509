"""The speed window of a design: the motion onset and the admissible speeds (docs/model.md §7).

A design runs between ``onset_margin`` × the motion-onset speed (a few hybrid runs of
the free platform, cached per platform) and ``liftoff_margin`` × min(lift-off, tipping),
cut to ``bounds.speed``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from functools import lru_cache

from centripush.models.hybrid.free_platform import motion_onset_speed as free_motion_onset_speed
from centripush.models.parameters import Actuator, Case, Manipulator, Platform, PushedObject
from centripush.models.platform import platform_limits

__all__ = ["SpeedWindow", "design_speed_range", "motion_onset_speed", "speed_window"]


@dataclass(frozen=True)
class SpeedWindow:
    """The admissible speeds of the platform [rad/s]."""

    low: float  # max(bounds.speed low, onset_margin · motion onset)
    high: float  # min(bounds.speed high, liftoff_margin · min(lift-off, tipping))
    motion_onset: float
    upper_limit: float  # min(lift-off, tipping)

    @property
    def empty(self) -> bool:
        return self.low > self.high


@lru_cache(maxsize=32)
def _onset_of_platform(platform: Platform, actuator: Actuator) -> float:
    """Motion onset of one platform and motor set; cached (it costs a few hybrid runs)."""
    case = Case(
        name="onset",
        platform=platform,
        actuator=actuator,
        manipulator=Manipulator(stiffness=1.0, damping=0.0),
        object=PushedObject(mass=1e-3, friction=0.0),
    )
    return float(free_motion_onset_speed(case))


def motion_onset_speed(case: Case) -> float:
    """Motion-onset speed from the dynamics [rad/s] (depends on the platform only).

    It is a property of the platform and motors alone (the free platform, docs/model.md §2),
    so it is computed once per platform and reused across designs and requirements.
    """
    return _onset_of_platform(case.platform, replace(case.actuator, speed=1.0))


def speed_window(case: Case) -> SpeedWindow:
    """The admissible speed interval for this case's platform and requirements."""
    lim = platform_limits(case)
    onset = motion_onset_speed(case)
    low, high = design_speed_range(case, onset, lim.upper_speed)
    if case.bounds.speed is None:  # the speed is fixed at the case's: in the range or none
        low = high = case.actuator.speed if low <= case.actuator.speed <= high else math.nan
    return SpeedWindow(low=low, high=high, motion_onset=onset, upper_limit=lim.upper_speed)


def design_speed_range(case: Case, onset: float, upper: float) -> tuple[float, float]:
    """The speeds a design may run at [rad/s]: ``onset_margin`` × the motion onset to
    ``liftoff_margin`` × min(lift-off, tipping) (``upper``), cut to ``bounds.speed``."""
    req = case.requirements
    low, high = req.onset_margin * onset, req.liftoff_margin * upper
    if case.bounds.speed is not None:
        low, high = max(low, case.bounds.speed[0]), min(high, case.bounds.speed[1])
    return low, high
