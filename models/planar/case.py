"""The planar platform case (docs/model.md §12): frozen dataclasses in SI units.

Body frame: origin at the centre of mass projected on the ground, x forward, y left,
z up.  Every invariant is checked at construction and raises
:class:`~centripush.models.parameters.ParameterError` naming the dotted case key
(``platform.supports.a``, ``actuator.motor[1].speed``), so that the file layer
(``design.input.planar_case``) can prefix the file name.
"""

from __future__ import annotations

import cmath
import math
from dataclasses import dataclass, field

from centripush.models.parameters import (
    Bounds,
    G,
    ParameterError,
    PushedObject,
    Requirements,
    Scenario,
    check_angle,
    check_below_liftoff,
    check_damping,
    check_duration,
    check_finite,
    check_friction,
    check_platform,
    check_positive,
    static_friction,
    store_plain_numbers,
)

__all__ = [
    "MIN_YAW_INERTIA_RATIO",
    "SUPPORT_NAMES",
    "Motor",
    "Needle",
    "PlanarCase",
    "PlanarPlatform",
]

#: names of the three supports, in the order of every per-support array
SUPPORT_NAMES = ("a", "b", "c")

#: smallest I_z / (M_t d²) accepted, d the largest distance between two supports: a
#: rigid body that reaches its three supports has a yaw inertia of that order (a uniform
#: square plate spanning them: about 1/6; the bundled robot: 0.15); far below it the
#: "platform" is a point mass on massless legs, and the yaw dynamics stiffen past what
#: the time step resolves (yaw_inertia = 1e-28 kg m² answered with nonsense)
MIN_YAW_INERTIA_RATIO = 1e-3
#: –, the motors' summed force counts as cancelled (their phases) below this share of
#: Σ m_j r_j
CANCEL_SHARE = 1e-12

Vec2 = tuple[float, float]
Vec3 = tuple[float, float, float]


def _vector(key: str, value: tuple[float, ...], n: int) -> None:
    if len(value) != n:
        raise ParameterError(key, f"must have {n} components, got {len(value)}")
    for v in value:
        check_finite(key, v)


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
        store_plain_numbers(self)
        check_platform(self.mass, self.friction, self.friction_static)
        check_positive("platform.yaw_inertia", self.yaw_inertia)
        check_positive("platform.com_height", self.com_height)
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
    def support_spread(self) -> float:
        """d [m]: the largest distance between two supports."""
        a, b, c = self.supports
        return max(math.dist(a, b), math.dist(b, c), math.dist(c, a))

    @property
    def mu_s(self) -> float:
        """Static friction coefficient μ_s [–]: ``friction_static``, else ``friction``."""
        return static_friction(self.friction, self.friction_static)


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
        store_plain_numbers(self)
        k = self.key
        _vector(f"{k}.position", self.position, 3)
        if self.position[2] < 0.0:
            raise ParameterError(f"{k}.position", f"height z must be >= 0, got {self.position[2]}")
        object.__setattr__(self, "forward", _unit(f"{k}.forward", self.forward))
        check_finite(f"{k}.speed", self.speed)
        if self.speed == 0.0:
            raise ParameterError(f"{k}.speed", "must be non-zero (its sign is the sense)")
        check_positive(f"{k}.eccentric_mass", self.eccentric_mass)
        check_positive(f"{k}.eccentricity", self.eccentricity)
        object.__setattr__(self, "phase", check_angle(f"{k}.phase", self.phase))
        if not math.isfinite(self.amplitude) or self.amplitude <= 0.0:
            raise ParameterError(
                f"{k}.speed",
                f"gives m r ω² = {self.amplitude!r} N, outside the range of floating-point numbers",
            )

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
        store_plain_numbers(self)
        check_positive("manipulator.stiffness", self.stiffness)
        check_damping("manipulator.damping", self.damping)
        _vector("manipulator.tip", self.tip, 3)
        if self.tip[2] < 0.0:
            raise ParameterError("manipulator.tip", f"height z must be >= 0, got {self.tip[2]}")
        object.__setattr__(self, "direction", _unit("manipulator.direction", self.direction))
        check_friction("manipulator.tip_friction", self.tip_friction)


@dataclass(frozen=True)
class PlanarCase:
    """A planar case: platform on three supports, motors, needle, static object face.

    The object is a static plane face fixed in the ground frame (§12): normal to the
    needle's axis at t = 0, ``scenario.gap`` in front of the tip.  ``object`` is kept
    for the record (its friction on the ground is not used by the planar model);
    ``push = False`` removes the face (free locomotion).  ``requirements`` and
    ``bounds`` are those of a design (§7; the 1-D reduction is designed,
    :mod:`models.planar.reduction`); ``face_width`` is the width of the object's face
    along the face, centred on the tip's first contact point: a tip that slides more
    than half of it from there has slid off the face (None: the largest distance
    between two supports, a face as wide as the robot; :attr:`face_half_width`).
    """

    platform: PlanarPlatform
    motors: tuple[Motor, ...]
    needle: Needle
    scenario: Scenario = field(default_factory=Scenario)
    object: PushedObject | None = None
    push: bool = True  # False: no object face (free locomotion)
    name: str = "planar-case"
    requirements: Requirements = field(default_factory=Requirements)
    bounds: Bounds = field(default_factory=Bounds)
    face_width: float | None = None  # m, the object's face along the face (object.face_width)

    def __post_init__(self) -> None:
        if len(self.motors) < 1:
            raise ParameterError("actuator.motor", "needs at least one [[actuator.motor]] table")
        if self.face_width is not None:
            check_positive("object.face_width", self.face_width)
        # at rest (no motor force) every support carries load: guaranteed by the CM
        # inside the triangle; past that the loads are checked through the cycle
        spread = self.platform.support_spread
        least = MIN_YAW_INERTIA_RATIO * self.total_mass * spread**2
        if not self.platform.yaw_inertia >= least:
            raise ParameterError(
                "platform.yaw_inertia",
                f"{self.platform.yaw_inertia:.6g} kg m² is below {MIN_YAW_INERTIA_RATIO:g} "
                f"M_t d² = {least:.6g} kg m² (M_t = {self.total_mass:.6g} kg, d = "
                f"{spread:.6g} m the largest distance between supports): not the yaw "
                "inertia of a rigid body that reaches its supports",
            )

    def check_below_liftoff(self) -> None:
        """Raise :class:`ParameterError` naming the fastest motor's speed when it is at or
        past :attr:`liftoff_speed` (the rule of a 1-D case's ``actuator.speed``), or
        ``scenario.duration`` when it is longer than a run may be; checked where a case
        file is read, as :func:`~centripush.design.input.case.check_physics` does for a 1-D
        case: models may scan past both (the tipping speed, the motion onset)."""
        fastest = max(self.motors, key=lambda m: abs(m.speed))
        check_below_liftoff(f"{fastest.key}.speed", fastest.speed, self.liftoff_speed)
        if self.scenario.duration is not None:
            check_duration("scenario.duration", self.scenario.duration, self.fastest_period)

    @property
    def liftoff_speed(self) -> float:
        """The fastest motor's |ω| [rad/s] at which the motors, their speeds scaled
        together, lift the platform: the sum of their vertical forces
        −Σ m_j r_j ω_j² cos θ_j reaches the weight M_t g at some instant (§12's N(t) = 0).
        Equal |speeds|: the sum's amplitude |Σ m_j r_j e^{i s_j θ0_j}| ω² (s_j the sense);
        otherwise the phases drift through every alignment and the bound is
        Σ m_j r_j ω_j².  inf when the forces cancel."""
        wmax = max(abs(m.speed) for m in self.motors)
        if self.equal_speeds:
            amplitude = abs(self.unbalance_phasor)
        else:
            amplitude = sum(m.unbalance * (m.speed / wmax) ** 2 for m in self.motors)
        if self.cancelled(amplitude):
            return math.inf
        return math.sqrt(self.weight / amplitude)

    @property
    def equal_speeds(self) -> bool:
        """Do all motors run at one |speed| (to 1e-12 of it; senses may differ)?  Then
        their phases stay locked: the closed forms of the loads and the 1-D reduction."""
        w = abs(self.motors[0].speed)
        return all(abs(abs(m.speed) - w) <= 1e-12 * w for m in self.motors)

    @property
    def unbalance_phasor(self) -> complex:
        """Σ m_j r_j e^{i s_j θ0_j} [kg·m] (s_j the sense of motor j): for motors at equal
        |speeds|, their summed force is |this| ω² with the phase arg(this)."""
        return sum(
            (m.unbalance * cmath.exp(1j * math.copysign(1.0, m.speed) * m.phase)
             for m in self.motors),
            start=0j,
        )  # fmt: skip

    def cancelled(self, amplitude: float) -> bool:
        """Is a combined unbalance of ``amplitude`` [kg·m] the motors cancelling
        (:data:`CANCEL_SHARE` of Σ m_j r_j)?"""
        return amplitude <= CANCEL_SHARE * sum(m.unbalance for m in self.motors)

    @property
    def face_half_width(self) -> float:
        """m, how far the tip may slide along the face from its first contact point before
        it leaves the face: half of ``face_width``, or half the largest distance between
        two supports when the case gives none (a face as wide as the robot)."""
        width = self.platform.support_spread if self.face_width is None else self.face_width
        return 0.5 * width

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
