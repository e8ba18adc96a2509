"""The planar platform case (docs/model.md §12): frozen dataclasses in SI units.

Body frame: origin at the centre of mass projected on the ground, x forward, y left,
z up.  Every invariant is checked at construction and raises
:class:`~centripush.models.parameters.ParameterError` naming the dotted case key
(``platform.supports.a``, ``actuator.motor[1].speed``), so that the file layer
(``design.planar_case``) can prefix the file name.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from centripush.models.parameters import (
    G,
    ParameterError,
    PushedObject,
    Scenario,
    _damping,
    _finite,
    _friction,
    _platform_friction,
    _positive,
)

__all__ = ["SUPPORT_NAMES", "Motor", "Needle", "PlanarCase", "PlanarPlatform"]

#: names of the three supports, in the order of every per-support array
SUPPORT_NAMES = ("a", "b", "c")

Vec2 = tuple[float, float]
Vec3 = tuple[float, float, float]


def _vector(key: str, value: tuple[float, ...], n: int) -> None:
    if len(value) != n:
        raise ParameterError(key, f"must have {n} components, got {len(value)}")
    for v in value:
        _finite(key, v)


def _unit(key: str, value: Vec2) -> Vec2:
    _vector(key, value, 2)
    norm = math.hypot(value[0], value[1])
    if norm < 1e-12:
        raise ParameterError(key, "must be a non-zero horizontal direction")
    return (value[0] / norm, value[1] / norm)


def _cross2(a: Vec2, b: Vec2) -> float:
    return a[0] * b[1] - a[1] * b[0]


@dataclass(frozen=True)
class PlanarPlatform:
    """The rigid platform on three supports (docs/model.md §12).

    ``mass`` excludes the eccentric masses (as in §1); ``yaw_inertia`` is the whole
    platform's, rotors included.
    """

    mass: float  # kg, M: body without the eccentric masses
    friction: float  # –, kinetic Coulomb coefficient μ at each support
    yaw_inertia: float  # kg m², I_z about the vertical axis through the CM
    com_height: float  # m, height of the CM above the ground (the d'Alembert moment, loads)
    supports: tuple[Vec2, Vec2, Vec2]  # m, body-frame (x, y) of the supports a, b, c
    friction_static: float | None = None  # –, μ_s (defaults to μ)

    def __post_init__(self) -> None:
        _positive("platform.mass", self.mass)
        _platform_friction("platform.friction", self.friction, allow_zero=False)
        if self.friction_static is not None:
            _friction("platform.friction_static", self.friction_static)
            if self.friction_static < self.friction:
                raise ParameterError(
                    "platform.friction_static",
                    f"must be >= platform.friction ({self.friction}), got {self.friction_static}",
                )
        _positive("platform.yaw_inertia", self.yaw_inertia)
        _positive("platform.com_height", self.com_height)
        if len(self.supports) != 3:
            raise ParameterError("platform.supports", "needs exactly three supports a, b, c")
        for name, s in zip(SUPPORT_NAMES, self.supports, strict=True):
            _vector(f"platform.supports.{name}", s, 2)
        a, b, c = self.supports
        ab = (b[0] - a[0], b[1] - a[1])
        ac = (c[0] - a[0], c[1] - a[1])
        area2 = _cross2(ab, ac)
        span = max(math.hypot(*ab), math.hypot(*ac), math.hypot(b[0] - c[0], b[1] - c[1]))
        if span <= 0.0 or abs(area2) <= 1e-9 * span * span:
            raise ParameterError("platform.supports", "the three supports are collinear")
        # the CM (the origin) strictly inside the triangle: each edge sees it on the
        # same side as the opposite vertex
        for name, p, q, r in (("c", a, b, c), ("a", b, c, a), ("b", c, a, b)):
            edge = (q[0] - p[0], q[1] - p[1])
            side_cm = _cross2(edge, (-p[0], -p[1]))
            side_r = _cross2(edge, (r[0] - p[0], r[1] - p[1]))
            if side_cm * side_r <= 1e-12 * span**4:
                raise ParameterError(
                    "platform.supports",
                    f"the centre of mass (0, 0) is not inside the support triangle "
                    f"(outside or on the edge opposite support {name})",
                )

    @property
    def mu_s(self) -> float:
        """Static friction coefficient μ_s [–]: ``friction_static``, else ``friction``."""
        return self.friction if self.friction_static is None else self.friction_static


@dataclass(frozen=True)
class Motor:
    """One vibration motor (docs/model.md §12).

    Its force on the platform is f = m r ω² (sin θ e − cos θ e_z), θ = ω t + θ0, applied
    at ``position``; e is ``forward`` (normalised at construction).  A negative speed is
    the opposite sense of rotation.
    """

    position: Vec3  # m, body-frame (x, y, z) of the rotor centre
    forward: Vec2  # –, body-frame horizontal direction of the force at θ = π/2
    speed: float  # rad/s, ω (signed, non-zero)
    eccentric_mass: float  # kg, m_e
    eccentricity: float  # m, r
    phase: float = 0.0  # rad, θ0
    key: str = "actuator.motor[0]"  # the case key of this motor, for messages

    def __post_init__(self) -> None:
        k = self.key
        _vector(f"{k}.position", self.position, 3)
        if self.position[2] < 0.0:
            raise ParameterError(f"{k}.position", f"height z must be >= 0, got {self.position[2]}")
        object.__setattr__(self, "forward", _unit(f"{k}.forward", self.forward))
        _finite(f"{k}.speed", self.speed)
        if self.speed == 0.0:
            raise ParameterError(f"{k}.speed", "must be non-zero (its sign is the sense)")
        _positive(f"{k}.eccentric_mass", self.eccentric_mass)
        _positive(f"{k}.eccentricity", self.eccentricity)
        _finite(f"{k}.phase", self.phase)

    @property
    def unbalance(self) -> float:
        """m_e r [kg m]: the force amplitude is m_e r ω²."""
        return self.eccentric_mass * self.eccentricity

    @property
    def amplitude(self) -> float:
        """m_e r ω² [N] at the motor's speed."""
        return self.unbalance * self.speed**2


@dataclass(frozen=True)
class Needle:
    """The compliant needle: unilateral Kelvin–Voigt contact at its tip (§12)."""

    stiffness: float  # N/m, k
    damping: float  # N s/m, b
    tip: Vec3  # m, body-frame (x, y, z) of the needle tip
    direction: Vec2 = (1.0, 0.0)  # –, body-frame horizontal axis of the needle
    tip_friction: float = 0.0  # –, Coulomb coefficient of the tip on the object's face

    def __post_init__(self) -> None:
        _positive("manipulator.stiffness", self.stiffness)
        _damping("manipulator.damping", self.damping)
        _vector("manipulator.tip", self.tip, 3)
        if self.tip[2] < 0.0:
            raise ParameterError("manipulator.tip", f"height z must be >= 0, got {self.tip[2]}")
        object.__setattr__(self, "direction", _unit("manipulator.direction", self.direction))
        _friction("manipulator.tip_friction", self.tip_friction)


@dataclass(frozen=True)
class PlanarCase:
    """A planar case: platform on three supports, motors, needle, static object face.

    The object is a static plane face fixed in the ground frame (§12): normal to the
    needle's axis at t = 0, ``scenario.gap`` in front of the tip.  ``object`` is kept
    for the record (its friction on the ground is not used by the planar model);
    ``push = False`` removes the face (free locomotion).
    """

    platform: PlanarPlatform
    motors: tuple[Motor, ...]
    needle: Needle
    scenario: Scenario = field(default_factory=Scenario)
    object: PushedObject | None = None
    push: bool = True  # False: no object face (free locomotion)
    name: str = "planar-case"

    def __post_init__(self) -> None:
        if len(self.motors) < 1:
            raise ParameterError("actuator.motor", "needs at least one [[actuator.motor]] table")
        # at rest (no motor force) every support carries load: guaranteed by the CM
        # inside the triangle; past that the loads are checked through the cycle

    @property
    def total_mass(self) -> float:
        """M_t = M + Σ m_e [kg]."""
        return self.platform.mass + sum(m.eccentric_mass for m in self.motors)

    @property
    def weight(self) -> float:
        """M_t g [N]."""
        return self.total_mass * G

    @property
    def fastest_period(self) -> float:
        """2π / max |ω_j| [s]."""
        return 2.0 * math.pi / max(abs(m.speed) for m in self.motors)

    @property
    def slowest_period(self) -> float:
        """2π / min |ω_j| [s]."""
        return 2.0 * math.pi / min(abs(m.speed) for m in self.motors)
