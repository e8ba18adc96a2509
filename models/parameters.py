"""Parameters of a centripush case: frozen dataclasses in SI units.

Symbols follow docs/model.md §1.  Every field carries its unit in the comment beside it.
Invariants are checked at construction (``__post_init__``) and raise
:class:`ParameterError`, a ``ValueError`` that names the dotted case key, so that the
file layer (``design.input.case``) can prefix the file name and nothing else has to know
about validation.  Conversion from a TOML file happens only in ``design.input.case``.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from dataclasses import fields as dataclass_fields
from typing import Literal

__all__ = [
    "FRICTIONLESS",
    "MAX_DAMPING",
    "MAX_DIMENSION",
    "MAX_FRICTION",
    "MAX_SIMULATED_PERIODS",
    "MIN_FRICTION",
    "Actuator",
    "Base",
    "Bounds",
    "Case",
    "DampingModel",
    "Detachment",
    "G",
    "Interval",
    "Manipulator",
    "Objective",
    "ParameterError",
    "Platform",
    "PushedObject",
    "Requirements",
    "RobustMode",
    "Scenario",
    "Spread",
    "SupportGeometry",
    "UncertainValue",
    "Uncertainty",
    "check_angle",
    "check_below_liftoff",
    "check_damping",
    "check_duration",
    "check_finite",
    "check_friction",
    "check_platform",
    "check_platform_friction",
    "check_positive",
    "is_number",
    "is_whole",
    "number_argument",
    "plain",
    "replace_dotted",
    "require_case",
    "static_friction",
    "store_plain_numbers",
    "whole_argument",
]

#: acceleration of gravity [m/s²] (docs/model.md §1)
G = 9.81


class ParameterError(ValueError):
    """An invalid parameter value; ``key`` is the dotted case key (``platform.mass``)."""

    def __init__(self, key: str, reason: str) -> None:
        super().__init__(f"{key}: {reason}")
        self.key = key
        self.reason = reason


def plain(value: object) -> str:
    """``value`` as a message shows it: a numpy scalar as the Python number it holds
    (``1.5``, not ``np.float64(1.5)``), anything else by its ``repr``.  The one
    formatting of echoed values (:func:`centripush.design.input.files.shown` uses it)."""
    if type(value).__module__ == "numpy" and getattr(value, "ndim", None) == 0:
        value = value.item()  # type: ignore[attr-defined]
    return repr(value)


def is_number(value: object) -> bool:
    """Is ``value`` a real number (int, float or a numpy integer or float), not a bool?"""
    if type(value) is float:  # the common case, without the ABC check
        return True
    return isinstance(value, numbers.Real) and not isinstance(value, bool)


def is_whole(value: object) -> bool:
    """Is ``value`` a whole number (int or a numpy integer), not a bool?"""
    return isinstance(value, numbers.Integral) and not isinstance(value, bool)


def check_finite(key: str, value: float) -> None:
    """The one number check of a parameter: a real number (numpy's too; a bool is not
    one: ``mass = True`` is not 1 kg) that is finite."""
    if not is_number(value):
        raise ParameterError(key, f"must be a number, got {type(value).__name__} {plain(value)}")
    try:
        finite = math.isfinite(value)
    except OverflowError:  # a whole number beyond the float range (10**400)
        raise ParameterError(key, "is too large for a float") from None
    if not finite:
        raise ParameterError(key, f"must be a finite number, got {plain(value)}")


def check_positive(key: str, value: float) -> None:
    """A parameter that is a finite number > 0; raises :class:`ParameterError` naming ``key``."""
    check_finite(key, value)
    if value <= 0.0:
        raise ParameterError(key, f"must be > 0, got {plain(value)}")


def _nonnegative(key: str, value: float) -> None:
    check_finite(key, value)
    if value < 0.0:
        raise ParameterError(key, f"must be >= 0, got {plain(value)}")


def store_plain_numbers(obj: object) -> None:
    """Store the numpy numbers of a frozen dataclass's fields as Python ints and floats
    (a result built from them shows and serialises plainly); booleans are left for the
    checks to refuse."""
    for f in dataclass_fields(obj):  # type: ignore[arg-type]
        value = getattr(obj, f.name)
        if type(value).__module__ == "numpy" and is_number(value):
            object.__setattr__(obj, f.name, int(value) if is_whole(value) else float(value))


#: largest dimension of the manipulator hardware accepted (base sheet, needle) [m]: the
#: beam formulas of docs/model.md §5 stay in the float range and a part of the platform
#: (a body some 50 mm across) is far below it
MAX_DIMENSION = 1.0
_WHY_DIMENSION = "a part of a microrobot's manipulator"

#: largest friction coefficient accepted (μ, μ_s, μ_o): real coefficients are below ~2;
#: beyond this the closed forms (μ², μ M_t g) leave the float range long before a
#: physical question is asked
MAX_FRICTION = 1e6


def check_friction(key: str, value: float) -> None:
    """A friction coefficient: finite, in [0, :data:`MAX_FRICTION`]."""
    _nonnegative(key, value)
    if value > MAX_FRICTION:
        raise ParameterError(key, f"must be <= {MAX_FRICTION:g}, got {plain(value)}")


#: largest manipulator damping b accepted [N·s/m]: the needles of the paper have
#: 0.1, the stiff pin 200; past this the damper is a rigid link and the periodic
#: model's orbit search does not end (b = 1e12 ran for minutes)
MAX_DAMPING = 1e6

#: smallest non-zero platform friction μ accepted: below it the slip onset
#: ω_slip ≈ sqrt(μ) ω_lift is so low that one period of the motion-onset search lasts
#: 10^4.5 lift-off periods and more (μ = 1e-300: 10^150), and a product underflows to 0
MIN_FRICTION = 1e-9

#: why a frictionless platform is refused where a case is loaded (docs/case-file.md)
FRICTIONLESS = (
    "must be > 0: a frictionless platform never sticks, and the models "
    "(docs/model.md §2) are built on its stick phases"
)


def check_platform_friction(key: str, value: float) -> None:
    """The platform's μ: finite, in [MIN_FRICTION, MAX_FRICTION] (0 refused:
    :data:`FRICTIONLESS`; the 1-D and the planar platform alike)."""
    check_friction(key, value)
    if value == 0.0:
        raise ParameterError(key, FRICTIONLESS)
    if value < MIN_FRICTION:
        raise ParameterError(
            key,
            f"must be >= {MIN_FRICTION:g}, got {plain(value)} (the slip onset would be "
            "too slow to compute)",
        )


def check_platform(mass: float, friction: float, friction_static: float | None) -> None:
    """The ``[platform]`` keys a 1-D and a planar platform share: ``mass`` > 0, the
    friction μ and, when given, μ_s >= μ (ParameterError naming the key)."""
    check_positive("platform.mass", mass)
    check_platform_friction("platform.friction", friction)
    if friction_static is not None:
        check_friction("platform.friction_static", friction_static)
        if friction_static < friction:
            raise ParameterError(
                "platform.friction_static",
                f"must be >= platform.friction ({friction}), got {friction_static}",
            )


def check_below_liftoff(key: str, speed: float, liftoff: float) -> None:
    """A motor speed |ω| [rad/s] strictly below the lift-off speed ``liftoff`` [rad/s]:
    past it the platform leaves the ground in every cycle and no model of
    docs/model.md holds (the one speed bound of the 1-D and the planar case)."""
    check_finite(key, speed)
    if not abs(speed) < liftoff:
        raise ParameterError(
            key,
            f"{abs(speed):.6g} rad/s is at or past the lift-off speed {liftoff:.6g} rad/s "
            "(the platform would leave the ground; the models hold below it)",
        )


def check_angle(key: str, value: float) -> float:
    """A phase [rad], reduced to one turn: θ0 beyond ±2π is taken modulo 2π (exactly,
    :func:`math.fmod`), so that ω t + θ0 keeps the digits of ω t (θ0 = 1e300 would leave
    none); within one turn it is kept as written."""
    check_finite(key, value)
    return math.fmod(value, 2.0 * math.pi) if abs(value) > 2.0 * math.pi else value


#: most periods of the fastest motor one simulation covers: the memory of a recorded run
#: (1-D or planar) grows in proportion to its simulated periods, and at this many it stays
#: well under 2 GB (70 s at 900 rad/s)
MAX_SIMULATED_PERIODS = 10_000


def check_duration(key: str, duration: float, period: float) -> float:
    """A simulated time [s]: finite, > 0 and at most :data:`MAX_SIMULATED_PERIODS`
    periods ``period`` [s] of the fastest motor; raises :class:`ParameterError` naming
    ``key`` (``scenario.duration``, ``duration``, ``--duration``)."""
    check_positive(key, duration)
    d = float(duration)
    cap = MAX_SIMULATED_PERIODS * period
    if d > cap * (1.0 + 1e-12):
        raise ParameterError(
            key,
            f"{d:.6g} s is {d / period:.4g} periods of the fastest motor, more than the "
            f"{MAX_SIMULATED_PERIODS} one run simulates (at most {cap:.6g} s here)",
        )
    return d


def check_damping(key: str, value: float) -> None:
    """A manipulator damping b [N·s/m]: finite, in [0, MAX_DAMPING]."""
    _nonnegative(key, value)
    if value > MAX_DAMPING:
        raise ParameterError(key, f"must be <= {MAX_DAMPING:g} N·s/m, got {plain(value)}")


def _fraction(key: str, value: float) -> None:
    check_finite(key, value)
    if not 0.0 < value <= 1.0:
        raise ParameterError(key, f"must lie in (0, 1], got {plain(value)}")


@dataclass(frozen=True)
class SupportGeometry:
    """Planar support geometry of the platform for the tipping check (docs/model.md §2).

    Horizontal positions are measured along the direction of travel x from the
    centre of mass; heights from the ground.
    """

    support_front: float  # m, x of the front support line (> 0, ahead of the CoM)
    support_rear: float  # m, x of the rear support line (< 0, behind the CoM)
    motor_height: float  # m, height of the motor axes above the ground
    com_height: float  # m, height of the centre of mass above the ground
    motor_offset: float = 0.0  # m, x of the motor axes relative to the CoM
    #: m, height above the ground of the needle's line of action (the contact force's);
    #: 0 puts it at ground level, where it tilts the held platform no more than friction
    needle_height: float = 0.0

    def __post_init__(self) -> None:
        store_plain_numbers(self)
        p = "platform.geometry"
        names = ("support_front", "support_rear", "motor_height", "com_height", "motor_offset",
                 "needle_height")  # fmt: skip
        for name in names:
            check_finite(f"{p}.{name}", getattr(self, name))
        if self.support_front <= 0.0:
            raise ParameterError(f"{p}.support_front", "must be > 0 (ahead of the CoM)")
        if self.support_rear >= 0.0:
            raise ParameterError(f"{p}.support_rear", "must be < 0 (behind the CoM)")
        check_positive(f"{p}.motor_height", self.motor_height)
        check_positive(f"{p}.com_height", self.com_height)
        if not self.support_rear < self.motor_offset < self.support_front:
            raise ParameterError(f"{p}.motor_offset", "must lie between the supports")
        _nonnegative(f"{p}.needle_height", self.needle_height)


@dataclass(frozen=True)
class Platform:
    """The platform body (docs/model.md §1)."""

    mass: float  # kg, M: body *without* the eccentric masses
    friction: float  # –, kinetic Coulomb coefficient μ platform–surface
    friction_static: float | None = None  # –, μ_s (defaults to μ)
    geometry: SupportGeometry | None = None

    def __post_init__(self) -> None:
        store_plain_numbers(self)
        check_platform(self.mass, self.friction, self.friction_static)

    @property
    def mu_s(self) -> float:
        """Static friction coefficient μ_s [–]: ``friction_static``, else ``friction``."""
        return static_friction(self.friction, self.friction_static)


def static_friction(friction: float, friction_static: float | None) -> float:
    """μ_s [–]: ``platform.friction_static`` where the case gives it, else the kinetic
    ``platform.friction`` (MODEL.md §2: one coefficient unless both are given)."""
    return friction if friction_static is None else friction_static


@dataclass(frozen=True)
class Actuator:
    """The n synchronised eccentric-mass motors (Eq. 1)."""

    motors: int  # –, n synchronised motors, in phase
    eccentric_mass: float  # kg, m_e of one motor
    eccentricity: float  # m, r of one motor
    speed: float  # rad/s, ω
    phase: float = 0.0  # rad, θ0: θ = ω t + θ0

    def __post_init__(self) -> None:
        store_plain_numbers(self)
        _whole("actuator.motors", self.motors, 1)
        check_positive("actuator.eccentric_mass", self.eccentric_mass)
        check_positive("actuator.eccentricity", self.eccentricity)
        check_positive("actuator.speed", self.speed)
        object.__setattr__(self, "phase", check_angle("actuator.phase", self.phase))

    @property
    def unbalance(self) -> float:
        """n·m_e·r [kg·m]: the force amplitude is F0 = n m_e r ω²."""
        return self.motors * self.eccentric_mass * self.eccentricity


DampingModel = Literal["viscous", "loss_factor"]


@dataclass(frozen=True)
class Manipulator:
    """The compliant manipulator: Kelvin–Voigt spring and damper (docs/model.md §3, §5)."""

    stiffness: float  # N/m, k
    damping: float  # N·s/m, b (for damping_model = "loss_factor": b = η k / ω, set by Case)
    natural_length: float | None = None  # m, l0 (only for the geometric form of Eq. 5)
    damping_model: DampingModel = "viscous"
    loss_factor: float | None = None  # –, η, only with damping_model = "loss_factor"

    def __post_init__(self) -> None:
        store_plain_numbers(self)
        check_positive("manipulator.stiffness", self.stiffness)
        check_damping("manipulator.damping", self.damping)
        if self.natural_length is not None:
            check_positive("manipulator.natural_length", self.natural_length)
        if self.damping_model not in ("viscous", "loss_factor"):
            raise ParameterError(
                "manipulator.damping_model",
                f'must be "viscous" or "loss_factor", got {self.damping_model!r}',
            )
        if self.damping_model == "loss_factor":
            if self.loss_factor is None:
                raise ParameterError(
                    "manipulator.loss_factor", 'is required with damping_model = "loss_factor"'
                )
            _nonnegative("manipulator.loss_factor", self.loss_factor)


@dataclass(frozen=True)
class PushedObject:
    """The pushed object (or a wall / force sensor when ``fixed``)."""

    mass: float  # kg, m_o (the tip mass is counted in it during contact)
    friction: float  # –, μ_o object–surface (static = kinetic)
    fixed: bool = False  # a wall or a force sensor: the object never moves

    def __post_init__(self) -> None:
        store_plain_numbers(self)
        check_positive("object.mass", self.mass)
        if not isinstance(self.fixed, bool):
            raise ParameterError("object.fixed", f"must be True or False, got {plain(self.fixed)}")
        check_friction("object.friction", self.friction)


@dataclass(frozen=True)
class Scenario:
    """Initial conditions and run length of a simulation (docs/model.md §7)."""

    gap: float = 0.0  # m, initial distance tip–object (0: touching at t = 0)
    duration: float | None = None  # s, None: chosen by the simulator (long enough for steady state)
    object_start_velocity: float = 0.0  # m/s

    def __post_init__(self) -> None:
        store_plain_numbers(self)
        _nonnegative("scenario.gap", self.gap)
        if self.duration is not None:
            check_positive("scenario.duration", self.duration)
        check_finite("scenario.object_start_velocity", self.object_start_velocity)


Detachment = Literal["force", "geometric"]
Objective = Literal["ripple", "rms_ripple"]
RobustMode = Literal["retune", "fixed"]


def _whole(key: str, value: int, low: int) -> None:
    """A whole number >= ``low`` (an int or a numpy integer; not a bool, not 2.0)."""
    if not is_whole(value) or value < low:
        raise ParameterError(key, f"must be a whole number >= {low}, got {plain(value)}")


def _robust_keys(req: Requirements) -> None:
    """The robust-design keys of [requirements] (docs/model.md §10)."""
    if req.robust is not None and req.robust not in ("retune", "fixed"):
        raise ParameterError(
            "requirements.robust", f'must be "retune" or "fixed", got {req.robust!r}'
        )
    _whole("requirements.robust_points", req.robust_points, 1)
    _whole("requirements.yield_draws", req.yield_draws, 1)


@dataclass(frozen=True)
class Requirements:
    """What the user asks of the design (docs/model.md §7)."""

    mean_force: float | None = None  # N, target steady mean force
    mean_force_tolerance: float = 0.05  # –, relative tolerance on the mean force
    time_constant_max: float | None = None  # s, τ_max
    liftoff_margin: float = 0.95  # –, ω <= liftoff_margin · ω_lift
    detachment: Detachment = "force"  # which non-detachment notion constrains the design
    force_margin: float = 0.0  # N, min F_c >= force_margin (detachment = "force")
    onset_margin: float = 1.02  # –, ω >= onset_margin · motion-onset speed
    objective: Objective = "ripple"  # minimised: peak-to-peak ("ripple") or "rms_ripple"
    robust: RobustMode | None = None  # with [uncertainty]: "retune" (the default) or "fixed"
    robust_points: int = 5  # –, scenarios the robust design must satisfy at most
    yield_draws: int = 256  # –, Monte Carlo draws of the robust design's yield

    def __post_init__(self) -> None:
        store_plain_numbers(self)
        _robust_keys(self)
        if self.mean_force is not None:
            check_positive("requirements.mean_force", self.mean_force)
        check_finite("requirements.mean_force_tolerance", self.mean_force_tolerance)
        if not 0.0 < self.mean_force_tolerance < 1.0:
            raise ParameterError("requirements.mean_force_tolerance", "must lie in (0, 1)")
        if self.time_constant_max is not None:
            check_positive("requirements.time_constant_max", self.time_constant_max)
        _fraction("requirements.liftoff_margin", self.liftoff_margin)
        if self.detachment not in ("force", "geometric"):
            raise ParameterError(
                "requirements.detachment",
                f'must be "force" or "geometric", got {self.detachment!r}',
            )
        _nonnegative("requirements.force_margin", self.force_margin)
        check_finite("requirements.onset_margin", self.onset_margin)
        if self.onset_margin < 1.0:
            raise ParameterError("requirements.onset_margin", "must be >= 1")
        if self.objective not in ("ripple", "rms_ripple"):
            raise ParameterError(
                "requirements.objective",
                f'must be "ripple" or "rms_ripple", got {self.objective!r}',
            )

    @property
    def objective_label(self) -> str:
        """The minimised ripple in words: "peak-to-peak ripple" or "RMS ripple"."""
        return "RMS ripple" if self.objective == "rms_ripple" else "peak-to-peak ripple"


Interval = tuple[float, float]


def _interval(key: str, value: Interval | None, *, positive: bool) -> None:
    if value is None:
        return
    lo, hi = value
    check_finite(key, lo)
    check_finite(key, hi)
    if positive and lo <= 0.0:
        raise ParameterError(key, f"lower bound must be > 0, got {lo}")
    if not positive and lo < 0.0:
        raise ParameterError(key, f"lower bound must be >= 0, got {lo}")
    if lo > hi:
        raise ParameterError(key, f"low > high ({lo} > {hi})")


@dataclass(frozen=True)
class Bounds:
    """Bounds of the design variables; ``None``: that variable is fixed by the case."""

    stiffness: Interval | None = None  # N/m
    damping: Interval | None = None  # N·s/m
    speed: Interval | None = None  # rad/s
    base_length: Interval | None = None  # m
    base_width: Interval | None = None  # m
    base_thickness: Interval | None = None  # m
    needle_length: Interval | None = None  # m

    def __post_init__(self) -> None:
        for name in (
            "stiffness",
            "speed",
            "base_length",
            "base_width",
            "base_thickness",
            "needle_length",
        ):
            _interval(f"bounds.{name}", getattr(self, name), positive=True)
        _interval("bounds.damping", self.damping, positive=False)
        for name in ("base_length", "base_width", "base_thickness", "needle_length"):
            interval = getattr(self, name)
            if interval is not None and interval[1] > MAX_DIMENSION:
                raise ParameterError(
                    f"bounds.{name}",
                    f"high bound must be <= {MAX_DIMENSION:g} m ({_WHY_DIMENSION})",
                )
        if self.damping is not None and self.damping[1] > MAX_DAMPING:
            raise ParameterError("bounds.damping", f"high bound must be <= {MAX_DAMPING:g} N·s/m")


@dataclass(frozen=True)
class Base:
    """The aluminium cantilever base and the needle on it (docs/model.md §5).

    Dimensions left ``None`` are to be chosen by the base-sizing problem.
    """

    material: str = "Al 6061-T6"  # key of models.materials.MATERIALS
    length: float | None = None  # m, L (free length of the cantilever sheet)
    width: float | None = None  # m, w
    thickness: float | None = None  # m, t
    needle_material: str = "stainless 304"  # key of models.materials.MATERIALS
    needle_diameter: float = 350e-6  # m, body diameter (ICRA 2007: 350 µm)
    needle_length: float = 5e-3  # m (ICRA 2007: 5 mm)
    safety_factor: float = 2.0  # –, on the fatigue limit (root stress)
    frequency_factor: float = 3.0  # –, first bending frequency >= factor · ω
    buckling_factor: float = 3.0  # –, needle buckling load >= factor · peak force

    def __post_init__(self) -> None:
        for name in ("length", "width", "thickness", "needle_diameter", "needle_length"):
            value = getattr(self, name)
            if value is not None:
                check_positive(f"base.{name}", value)
                if value > MAX_DIMENSION:
                    raise ParameterError(
                        f"base.{name}",
                        f"must be <= {MAX_DIMENSION:g} m ({_WHY_DIMENSION}), got {plain(value)}",
                    )
        for name in ("safety_factor", "frequency_factor", "buckling_factor"):
            check_positive(f"base.{name}", getattr(self, name))


Spread = Literal["interval", "normal"]


@dataclass(frozen=True)
class UncertainValue:
    """One uncertain case value (docs/model.md §10): an interval, or a normal distribution.

    ``key`` is a dotted case key (``"platform.friction"``), in the key's own SI unit.  An
    interval is ``[low, high]`` (sampled uniformly for the yield); a normal distribution
    has ``mean`` and ``std`` and enters the scenario box at mean ± 2 std.
    """

    key: str
    spread: Spread
    low: float | None = None  # interval: lower end
    high: float | None = None  # interval: upper end
    mean: float | None = None  # normal: mean
    std: float | None = None  # normal: standard deviation (> 0)

    def __post_init__(self) -> None:
        k = f"uncertainty.{self.key}"
        if self.spread == "interval":
            if self.low is None or self.high is None:
                raise ParameterError(k, "an interval needs from and to")
            check_finite(k, self.low)
            check_finite(k, self.high)
            if self.low > self.high:
                raise ParameterError(k, f"from > to ({self.low} > {self.high})")
        elif self.spread == "normal":
            if self.mean is None or self.std is None:
                raise ParameterError(k, "a normal distribution needs mean and std")
            check_finite(k, self.mean)
            check_positive(k, self.std)
        else:
            raise ParameterError(k, f'spread must be "interval" or "normal", got {self.spread!r}')

    @property
    def box(self) -> tuple[float, float]:
        """The scenario range: [low, high], or mean ± 2 std."""
        if self.spread == "interval":
            assert self.low is not None and self.high is not None
            return (self.low, self.high)
        assert self.mean is not None and self.std is not None
        return (self.mean - 2.0 * self.std, self.mean + 2.0 * self.std)

    @property
    def centre(self) -> float:
        """The middle of :attr:`box`."""
        lo, hi = self.box
        return 0.5 * (lo + hi)


@dataclass(frozen=True)
class Uncertainty:
    """The ``[uncertainty]`` table: the uncertain case values, in file order."""

    values: tuple[UncertainValue, ...]

    def __post_init__(self) -> None:
        if not self.values:
            raise ParameterError("uncertainty", "needs at least one uncertain key")
        keys = [v.key for v in self.values]
        if len(set(keys)) != len(keys):
            raise ParameterError("uncertainty", f"a key is given twice: {keys}")

    @property
    def keys(self) -> tuple[str, ...]:
        """The dotted case keys."""
        return tuple(v.key for v in self.values)


@dataclass(frozen=True)
class Case:
    """One complete case: what a case file describes (docs/model.md §7)."""

    platform: Platform
    actuator: Actuator
    manipulator: Manipulator
    object: PushedObject
    scenario: Scenario = field(default_factory=Scenario)
    requirements: Requirements = field(default_factory=Requirements)
    bounds: Bounds = field(default_factory=Bounds)
    base: Base | None = None
    name: str = "case"
    uncertainty: Uncertainty | None = None  # [uncertainty]: robust design (docs/model.md §10)

    def __post_init__(self) -> None:
        for name, kind in (("platform", Platform), ("actuator", Actuator),
                           ("manipulator", Manipulator), ("object", PushedObject),
                           ("scenario", Scenario), ("requirements", Requirements),
                           ("bounds", Bounds)):  # fmt: skip
            if not isinstance(getattr(self, name), kind):
                raise TypeError(
                    f"{name}: must be a {kind.__name__}, got {type(getattr(self, name)).__name__}"
                )
        if self.base is not None and not isinstance(self.base, Base):
            raise TypeError(f"base: must be a Base or None, got {type(self.base).__name__}")
        self._check_derived()
        m = self.manipulator
        if m.damping_model == "loss_factor":
            assert m.loss_factor is not None
            b = m.loss_factor * m.stiffness / self.actuator.speed
            if not (math.isfinite(b) and b <= MAX_DAMPING):
                raise ParameterError(
                    "manipulator.loss_factor",
                    f"gives b = η k / ω = {b!r} N·s/m, not a finite damping <= {MAX_DAMPING:g}",
                )
            object.__setattr__(self, "manipulator", replace(m, damping=b))
        if self.requirements.detachment == "geometric" and self.manipulator.natural_length is None:
            raise ParameterError(
                "manipulator.natural_length",
                'is required with requirements.detachment = "geometric" (Eq. 5)',
            )

    def _check_derived(self) -> None:
        """M_t, n m_e r, F0 = n m_e r ω², T = 2π/ω and ω_lift must be finite and > 0.

        Each value passes its own check, yet products of extreme values can overflow
        (``speed = 1.79e308``) or underflow to 0 (``eccentric_mass = 5e-324``); the
        error names the key that makes the product leave the float range.
        """
        a = self.actuator
        derived: tuple[tuple[str, str, Callable[[], float]], ...] = (
            ("platform.mass", "M_t = M + n m_e", lambda: self.total_mass),
            ("actuator.eccentric_mass", "n m_e r", lambda: a.unbalance),
            ("actuator.speed", "F0 = n m_e r ω²", lambda: self.force_amplitude),
            ("actuator.speed", "T = 2π/ω", lambda: self.period),
            (
                "actuator.eccentric_mass",
                "ω_lift = sqrt(M_t g / (n m_e r))",
                lambda: math.sqrt(self.total_mass * G / a.unbalance),
            ),
        )
        for key, what, compute in derived:
            try:
                value = compute()
            except (OverflowError, ZeroDivisionError):
                value = math.inf
            if not (math.isfinite(value) and value > 0.0):
                raise ParameterError(
                    key, f"gives {what} = {value!r}, outside the range of floating-point numbers"
                )

    # -- derived quantities (docs/model.md §1) ------------------------------------------
    @property
    def total_mass(self) -> float:
        """M_t = M + n m_e [kg]."""
        return self.platform.mass + self.actuator.motors * self.actuator.eccentric_mass

    @property
    def force_amplitude(self) -> float:
        """F0 = n m_e r ω² [N] at the case's speed (Eq. 1)."""
        return self.actuator.unbalance * self.actuator.speed**2

    @property
    def period(self) -> float:
        """Actuation period T = 2π/ω [s]."""
        return 2.0 * math.pi / self.actuator.speed

    def with_values(self, **dotted: float) -> Case:
        """A copy with some values replaced by dotted key (``{"actuator.speed": 950.0}``).

        Keys are given with ``__`` for the dot so that they can be keyword arguments,
        or use :func:`replace_dotted`.
        """
        return replace_dotted(self, {k.replace("__", "."): v for k, v in dotted.items()})


def require_case(value: object, name: str = "case", *kinds: type) -> None:
    """The argument check of the Python API's case argument: a :class:`Case` (or one of
    ``kinds``), else a ``TypeError`` naming the argument (``cp.limits(None)``)."""
    allowed = kinds or (Case,)
    if not isinstance(value, allowed):
        what = " or ".join(k.__name__ for k in allowed)
        raise TypeError(
            f"{name}: must be a {what} (centripush.load_case reads one from a case file), "
            f"got {type(value).__name__}"
        )


def whole_argument(name: str, value: object, low: int) -> int:
    """A whole-number argument of the Python API (an int or numpy integer, not a bool)
    >= ``low``, as an int; else :class:`ParameterError` (a ``ValueError``) naming it."""
    _whole(name, value, low)  # type: ignore[arg-type]
    return int(value)  # type: ignore[call-overload]


def number_argument(name: str, value: object, *, positive: bool = False) -> float:
    """A number argument of the Python API (int, float or numpy's, not a bool), finite
    (and > 0 if ``positive``), as a float; else :class:`ParameterError` naming it."""
    (check_positive if positive else check_finite)(name, value)  # type: ignore[arg-type]
    return float(value)  # type: ignore[arg-type]


def replace_dotted(case: Case, values: dict[str, object]) -> Case:
    """A copy of ``case`` with values replaced by dotted key (``"manipulator.stiffness"``).

    The copy is validated like any case; when the stiffness or speed changes under a
    loss-factor damping model the damping follows (b = η k / ω).
    """
    require_case(case)
    if not isinstance(values, dict):
        raise TypeError(f"values: must be a dict of dotted keys, got {type(values).__name__}")
    tables: dict[str, dict[str, object]] = {}
    for key, value in values.items():
        table, _, name = key.partition(".")
        if not name or table not in (
            "platform",
            "actuator",
            "manipulator",
            "object",
            "scenario",
            "requirements",
            "bounds",
            "base",
        ):
            raise ParameterError(key, "is not a dotted case key such as 'actuator.speed'")
        tables.setdefault(table, {})[name] = value
    changes: dict[str, object] = {}
    for table, fields in tables.items():
        current = getattr(case, table)
        if current is None:
            raise ParameterError(f"{table}", "the case has no such table to change")
        try:
            changes[table] = replace(current, **fields)
        except TypeError as exc:
            raise ParameterError(f"{table}", f"unknown key: {exc}") from None
    if case.manipulator.damping_model == "loss_factor" and "manipulator" not in changes:
        changes["manipulator"] = case.manipulator
    return replace(case, **changes)  # type: ignore[arg-type]
