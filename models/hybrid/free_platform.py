"""The platform alone: its mean velocity under a constant load, free velocity and the
motion onset, from the closed forms of its one-degree-of-freedom dynamics
(docs/model.md §2, §4).

Without object and manipulator the platform obeys M_t v̇ = u − F − f, u = F0 sin θ,
N = M_t g + F0 cos θ (θ = ωt + θ0), with F a constant opposing load.  It sticks while
|u − F| <= μ_s N; in a slip s = ±1 the friction is s μ N and, with d = θ − φ0,

    M_t ω (v − v0) = F0 (cos φ0 − cos θ) − (F + s μ M_t g) d − s μ F0 (sin θ − sin φ0),

whose integral (1/ω) ∫ v dθ is the displacement.  :func:`advance_period` strings these
segments together event by event: a stick ends where |u − F| − μ_s N first crosses 0
(closed form, as TRO 2008 eq. 7 for F = 0); a slip ends where v returns to 0, the first
root of a function whose derivative s (u − F) − μ N is a sinusoid plus a constant, so
its extrema are in closed form and bracket every root (safeguarded Newton in each
monotone piece).  At v = 0 the platform sticks when |u − F| <= μ_s N, else slips the
way u − F points (from forward slip straight to backward slip, without a stick); a slip
that does not end within the period carries on into the next (continuous sliding).
The rules at rest are those of the hybrid engine (:meth:`.modes.System.
platform_mode_at_rest`), the lower-level truth these closed forms are tested against
(:func:`.free_engine.engine_mean_velocity_under_load`).

:func:`mean_velocity_under_load` marches period by period until the displacement per
period repeats; the motion onset is the smallest speed at which the free platform's
mean velocity exceeds rounding (:func:`~centripush.models.conventions.moving_threshold`).
Pure Python: a command that asks for them loads neither the compiled kernel nor CasADi.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from centripush.models.conventions import moving_threshold
from centripush.models.parameters import Case, G, replace_dotted
from centripush.models.platform import liftoff_speed, slip_onset_speed

__all__ = [
    "MAX_BISECTIONS",
    "FreePlatform",
    "Slip",
    "advance_period",
    "check_below_liftoff",
    "free_velocity",
    "mean_velocity_under_load",
    "motion_onset_speed",
    "repeat_tolerance",
]

#: bisection steps of :func:`motion_onset_speed`: the bracket [ω_slip, ω_lift] shrinks
#: by 2^-60 ≈ 1e-18, below any ``rel_tol`` a float can resolve, so the limit is never
#: what ends a search with a meaningful tolerance
MAX_BISECTIONS = 60

TWO_PI = 2.0 * math.pi
STICK, SLIP_P, SLIP_M = 0, 1, -1
#: periods per block of the repeat test (the hybrid engine's march takes five at a time)
_BLOCK = 5
#: segments of one period beyond which the orbit is taken as chattering
_MAX_SEGMENTS = 1000


@dataclass(frozen=True)
class FreePlatform:
    """The free platform under a constant opposing load, SI."""

    f0: float  # N, F0 = n m_e r ω²
    omega: float  # rad/s
    mass: float  # kg, M_t
    mu: float  # –, kinetic friction
    mu_s: float  # –, static friction
    load: float  # N, constant force opposing x

    @classmethod
    def of(cls, case: Case, force: float) -> FreePlatform:
        return cls(
            case.force_amplitude,
            case.actuator.speed,
            case.total_mass,
            case.platform.friction,
            case.platform.mu_s,
            float(force),
        )

    def hold(self, theta: float) -> float:
        """u − F [N]: the force the friction must balance to stick."""
        return self.f0 * math.sin(theta) - self.load

    def normal(self, theta: float) -> float:
        """N = M_t g + F0 cos θ [N]."""
        return self.mass * G + self.f0 * math.cos(theta)

    def mode_at_rest(self, theta: float) -> int:
        """Stick if |u − F| <= μ_s N (to 1e-12 relative, as the hybrid engine), else the
        slip the way u − F points."""
        r = self.hold(theta)
        if abs(r) <= self.mu_s * self.normal(theta) * (1.0 + 1e-12):
            return STICK
        return SLIP_P if r > 0 else SLIP_M

    def stick_exit(self, theta: float) -> tuple[float, int] | None:
        """(phase [rad], slip direction) of the first break of a stick after θ; None if
        the stick holds for ever.

        Forward: F0 √(1+μ_s²) sin(θ − β) = F + μ_s M_t g crossing upward; backward:
        F0 √(1+μ_s²) sin(θ + β) = F − μ_s M_t g crossing downward; β = atan μ_s.
        """
        amp = self.f0 * math.hypot(1.0, self.mu_s)
        beta = math.atan(self.mu_s)
        weight = self.mu_s * self.mass * G
        best: tuple[float, int] | None = None
        r = (self.load + weight) / amp
        if abs(r) <= 1.0:
            best = (_next_after(beta + math.asin(r), theta), SLIP_P)
        r = (self.load - weight) / amp
        if abs(r) <= 1.0:
            at = _next_after(math.pi - beta - math.asin(r), theta)
            if best is None or at < best[0]:
                best = (at, SLIP_M)
        return best


def _next_after(phase: float, theta: float) -> float:
    """The first phase ≡ ``phase`` (mod 2π) strictly after θ (by more than rounding)."""
    at = phase + (math.floor((theta - phase) / TWO_PI) + 1) * TWO_PI
    if at - theta < 1e-13 * max(1.0, abs(theta)):
        at += TWO_PI
    return at


def _one_minus_cos(d: float) -> float:
    return 2.0 * math.sin(0.5 * d) ** 2


def _d_minus_sin(d: float) -> float:
    """d − sin d without cancellation for small d (its series to d¹⁹ below |d| = 1)."""
    if abs(d) >= 1.0:
        return d - math.sin(d)
    d2 = d * d
    term = d * d2 / 6.0
    total = term
    for k in range(2, 10):
        term *= -d2 / ((2 * k) * (2 * k + 1))
        total += term
    return total


@dataclass(frozen=True)
class Slip:
    """A slip in direction s from (φ0, v0): the closed forms of v and x in d = θ − φ0."""

    plat: FreePlatform
    s: int
    phi0: float  # rad
    v0: float  # m/s

    def velocity(self, theta: float) -> float:
        p, d = self.plat, theta - self.phi0
        sn, cs = math.sin(self.phi0), math.cos(self.phi0)
        c1, sd = _one_minus_cos(d), math.sin(d)
        k = self.s * p.mu * p.f0
        c = p.load + self.s * p.mu * p.mass * G
        impulse = p.f0 * (cs * c1 + sn * sd) - c * d - k * (cs * sd - sn * c1)
        return self.v0 + impulse / (p.mass * p.omega)

    def displacement(self, theta: float) -> float:
        p, d = self.plat, theta - self.phi0
        sn, cs = math.sin(self.phi0), math.cos(self.phi0)
        c1, dm = _one_minus_cos(d), _d_minus_sin(d)
        k = self.s * p.mu * p.f0
        c = p.load + self.s * p.mu * p.mass * G
        ix = p.f0 * (cs * dm + sn * c1) - 0.5 * c * d * d - k * (cs * c1 - sn * dm)
        return (self.v0 * d + ix / (p.mass * p.omega)) / p.omega

    def drive(self, theta: float) -> float:
        """s (u − F) − μ N [N] = s M_t ω dv/dθ: the slip's acceleration along s."""
        p = self.plat
        return self.s * p.hold(theta) - p.mu * p.normal(theta)

    def extrema(self, stop: float) -> list[tuple[float, bool]]:
        """The phases in (φ0, stop] where s v has a minimum (True) or a maximum (False),
        in order.

        s F0 sin θ − μ F0 cos θ = F0 √(1+μ²) sin(θ − γ), γ = atan2(μ, s), so the drive
        vanishes where sin(θ − γ) = (s F + μ M_t g) / (F0 √(1+μ²)): rising through 0
        (a minimum of s v) on the sine's rising branch, falling (a maximum) on the other.
        """
        p = self.plat
        amp = p.f0 * math.hypot(1.0, p.mu)
        r = (self.s * p.load + p.mu * p.mass * G) / amp
        if abs(r) >= 1.0:
            return []  # the drive keeps one sign: s v is monotone
        gamma, a = math.atan2(p.mu, self.s), math.asin(r)
        out: list[tuple[float, bool]] = []
        for base, is_min in ((gamma + a, True), (gamma + math.pi - a, False)):
            at = base + (math.floor((self.phi0 - base) / TWO_PI) + 1) * TWO_PI
            while at <= stop:
                out.append((at, is_min))
                at += TWO_PI
        return sorted(out)

    def end(self, stop: float) -> float | None:
        """The first phase in (φ0, stop] where v returns to 0, None if it does not.

        s v is monotone between the extrema of :meth:`extrema`: the first of them (or
        ``stop``) where s v <= 0 closes the bracket of the root.  From rest a minimum at
        the start (within 1e-12 rad: μ_s = μ, the drive rises through 0 where the stick
        breaks) is where the slip begins, not where it ends.
        """
        lo, h_lo = self.phi0, self.s * self.v0
        for at, is_min in [*self.extrema(stop), (stop, False)]:
            if is_min and self.v0 == 0.0 and at - self.phi0 <= 1e-12:
                continue
            h = self.s * self.velocity(at)
            if h <= 0.0:  # from rest a first maximum <= 0: a grazing slip, over there
                return self._root(lo, at, h_lo) if h_lo > 0.0 else at
            lo, h_lo = at, h
        return None

    def _root(self, lo: float, hi: float, h_lo: float) -> float:
        """The root of s v in [lo, hi], s v(lo) > 0 >= s v(hi), s v monotone between:
        Newton on the closed form, kept in the bracket by bisection."""
        scale = self.plat.mass * self.plat.omega
        x = hi
        for _ in range(200):
            h = self.s * self.velocity(x)
            if h == 0.0:
                return x
            if h > 0.0:
                lo = x
            else:
                hi = x
            dh = self.drive(x) / scale
            step = h / dh if dh != 0.0 else math.inf
            nxt = x - step
            if not lo < nxt < hi:
                nxt = 0.5 * (lo + hi)
            if hi - lo <= 4e-16 * max(1.0, abs(x)) or abs(nxt - x) <= 2e-16 * max(1.0, abs(x)):
                return hi if nxt >= hi else nxt
            x = nxt
        return hi  # pragma: no cover - the bracket halves at least every other step


def advance_period(
    plat: FreePlatform,
    theta: float,
    v: float,
    mode: int,
    log: list[tuple[int, float]] | None = None,
) -> tuple[float, int, float]:
    """One actuation period [θ, θ + 2π] from velocity v [m/s] in ``mode`` (0 stick, ±1
    slip), exactly: (v, mode, displacement [m]) at its end; ``log`` gets the (mode,
    start phase [rad]) of each segment."""
    stop = theta + TWO_PI
    x = 0.0
    for _ in range(_MAX_SEGMENTS):
        if log is not None:
            log.append((mode, theta))
        if mode == STICK:
            ex = plat.stick_exit(theta)
            if ex is None or ex[0] >= stop:
                return 0.0, STICK, x
            theta, mode = ex
            continue
        slip = Slip(plat, mode, theta, v)
        end = slip.end(stop)
        if end is None:
            return slip.velocity(stop), mode, x + slip.displacement(stop)
        x += slip.displacement(end)
        theta, v = end, 0.0
        nxt = plat.mode_at_rest(end)
        mode = STICK if nxt == mode else nxt  # it cannot keep on the way it was stopping
    raise RuntimeError(f"more than {_MAX_SEGMENTS} segments in one period: chattering")


def check_below_liftoff(case: Case, force: float) -> None:
    """ValueError unless the load is finite and the case speed below lift-off (F0 < M_t g)."""
    if not math.isfinite(force):
        raise ValueError(f"force: must be finite, got {force!r}")
    if case.force_amplitude >= case.total_mass * G:
        raise ValueError(
            f"actuator.speed: {case.actuator.speed} rad/s is at or past lift-off "
            f"({float(liftoff_speed(case.total_mass, case.actuator.unbalance)):.1f} rad/s)"
        )


def repeat_tolerance(case: Case, disp: float, rtol: float) -> float:
    """How close two periods' displacements [m] must be to count as repeated:
    ``rtol`` relative plus 1e-14 · F0 T / (M_t ω) absolute."""
    vscale = case.force_amplitude / (case.total_mass * case.actuator.speed)  # m/s
    return rtol * abs(disp) + 1e-14 * vscale * case.period


def mean_velocity_under_load(
    case: Case, force: float, *, max_periods: int = 400, rtol: float = 1e-10
) -> float:
    """Steady mean velocity v̄(F) [m/s] of the platform under a constant opposing force F.

    The platform alone (no object, no manipulator), M_t v̇ = u − F − f (docs/model.md §4),
    from rest at the case phase, propagated exactly period by period
    (:func:`advance_period`) in blocks of five; it stops when the displacement of a
    block's last period repeats that of the block before to ``rtol`` relative
    (:func:`repeat_tolerance`; the orbit is periodic after its first stick phase, a
    continuous slide converges geometrically), at most ``max_periods`` periods: past
    them the last period's mean velocity is returned (an orbit that has not repeated by
    then drifts by less than the difference of the last two periods).  The hybrid
    engine's march (:func:`.free_engine.engine_mean_velocity_under_load`) follows the
    same rule.
    """
    check_below_liftoff(case, force)
    plat = FreePlatform.of(case, force)
    theta = case.actuator.phase
    v, mode = 0.0, plat.mode_at_rest(theta)
    prev: float | None = None
    for _ in range(max_periods // _BLOCK):
        for _ in range(_BLOCK):
            v, mode, disp = advance_period(plat, theta, v, mode)
        if prev is not None and abs(disp - prev) <= repeat_tolerance(case, disp, rtol):
            return disp / case.period
        prev = disp
    assert prev is not None
    return prev / case.period


def free_velocity(case: Case) -> float:
    """Steady mean velocity of the free platform (no contact) [m/s] at the case speed.

    NaN at or past lift-off (F0 >= M_t g): there is no free orbit on the ground.
    Exactly 0 below the slip-onset speed (nothing propagated: the platform never slides);
    else :func:`mean_velocity_under_load` at F = 0.
    """
    if case.force_amplitude >= case.total_mass * G:
        return math.nan
    if _never_slips(case):
        return 0.0
    return mean_velocity_under_load(case, 0.0)


def _never_slips(case: Case) -> bool:
    """Below the slip-onset speed |u| <= μ_s N at every θ: the platform sticks for ever.

    Exact (nothing propagated), so a speed far below onset (ω = 1e-9 rad/s, a period of
    years) costs nothing; the mean velocity there is exactly 0.
    """
    mt, ub = case.total_mass, case.actuator.unbalance
    return case.actuator.speed < float(slip_onset_speed(mt, ub, case.platform.mu_s))


def motion_onset_speed(case: Case, *, rel_tol: float = 1e-6) -> float:
    """The smallest ω at which the free platform has a non-zero mean velocity [rad/s].

    Found from the dynamics (:func:`mean_velocity_under_load`, exact closed forms) by
    bisection between the slip-onset speed ω_slip (TRO 2008
    eq. 7, with μ_s) and the lift-off speed on "|v̄_free| > 1e-9 · F0/(M_t ω)"
    (:func:`~centripush.models.conventions.moving_threshold`).

    What the dynamics show: with μ_s = μ the forward slip (from stick, around
    θ = π/2 + atan μ) and the backward slip (around θ = 3π/2 − atan μ) are exact
    phase-shifted mirror images — the backward drive −F0 sin θ − μN(θ) equals the
    forward drive F0 sin θ − μN(θ) shifted by 2(π/2 + atan μ) — so while each slip
    starts from stick their displacements cancel and v̄ = 0 exactly.  Net motion
    starts only when a slip phase no longer ends in stick before the next threshold
    crossing: motion onset is *above* ω_slip.  With μ_s > μ the mirror symmetry is
    broken and the onset falls to ω_slip.
    """
    mt, ub = case.total_mass, case.actuator.unbalance
    lo = float(slip_onset_speed(mt, ub, case.platform.mu_s))
    hi = float(liftoff_speed(mt, ub)) * (1 - 1e-9)

    def moving(w: float) -> bool:
        c = replace_dotted(case, {"actuator.speed": w})
        v = mean_velocity_under_load(c, 0.0, max_periods=200)
        return abs(v) > moving_threshold(c.actuator.unbalance, w, mt)

    if not lo * (1 + 1e-9) < hi:
        return math.inf  # μ_s so large that ω_slip is lift-off to rounding: no window
    if moving(lo * (1 + 1e-9)):
        return lo
    if not moving(hi):
        return math.inf
    for _ in range(MAX_BISECTIONS):
        if hi - lo <= rel_tol * hi:
            break
        mid = 0.5 * (lo + hi)
        if moving(mid):
            hi = mid
        else:
            lo = mid
    return hi
