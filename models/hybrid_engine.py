"""Event-driven engine of the hybrid pushing model (MODEL.md §3, paper Fig. 3b, Eq. 3).

Exact piecewise-linear integration
----------------------------------
The phase θ = ωt + θ0 enters only through sin θ and cos θ, which obey the linear ODE
s' = ω c, c' = −ω s.  The state is augmented to

    z = [x_M, v_M, x_o, v_o, 1, sin θ, cos θ, I]          (I = ∫ F_c dt, N·s)

and in every hybrid mode (platform stick / slip+ / slip−, object stick / slip+ / slip−
or fixed, contact on / off) the dynamics are *exactly* z' = Ã z with a constant 8×8
matrix Ã.  A segment is therefore z(t0 + τ) = expm(Ã τ) z(t0) with no truncation
error.  Propagators expm(Ã h j), j = 1..n_chunk, are cached per mode and step h, so a
chunk of n_chunk grid points costs one batched matrix–vector product.

Events
------
Every event function is linear in z, g = c·z, and so is its derivative g' = (c Ã)·z.
Sign changes on the grid bracket a root; a cubic Hermite check on (g, g') at the two
ends of each grid interval catches functions that dip to the wrong side and return
between grid points; the root itself is found by a safeguarded Newton–bisection
(``rtsafe``) on the exact propagation g(τ) = c·expm(Ã τ) z_i.  The step h is
h = min(T / steps_per_period, 0.25 / |λ|_max) for the fastest eigenvalue λ of the
mode, so the grid resolves both the actuation period and the contact dynamics
(stiff pin: |λ|_max ≈ 1.9e5 1/s, h ≈ 1.3 µs).

Non-mode-changing "watch" functions locate the extrema of F_c (F_c' = 0) and of the
compression δ (δ̇ = 0, movable objects) exactly, so peak force, ripple and minimum
compression are exact values, not grid samples.

Zeno-like cascades (many events within a vanishing time) are detected: a run of
more than ``zeno_events`` consecutive events closer than ``zeno_dt`` stops the run
with status "zeno" and a message, never a stall.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from scipy.linalg import lapack

from centripush.models.parameters import Case, G

# indices of the augmented state z
XM, VM, XO, VO, ONE, SIN, COS, IFC = range(8)
NZ = 8

# platform / object modes
STICK, SLIP_P, SLIP_M = 0, 1, -1
FIXED = 2  # object only: a wall or force sensor
_MODE_NAME = {STICK: "stick", SLIP_P: "slip+", SLIP_M: "slip-", FIXED: "fixed"}


_TAYLOR_TERMS = 24
_POWERS = np.arange(_TAYLOR_TERMS, dtype=float)


def balance(a: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(B, d) with B = D⁻¹ A D, D = diag(d): LAPACK gebal balancing, no permutation."""
    # LAPACK directly: scipy.linalg.matrix_balance costs ten times more in its wrapper
    bal, _, _, scale, info = lapack.dgebal(a, scale=1, permute=0)
    if info != 0:  # pragma: no cover - gebal fails only on invalid input
        raise ValueError(f"matrix balancing failed (LAPACK dgebal info = {info})")
    return bal, scale


def expm(a: np.ndarray) -> np.ndarray:
    """exp(A) by balancing, scaling and squaring of a degree-23 Taylor polynomial.

    numpy only (small matrix products): scipy.linalg.expm calls multi-threaded BLAS
    whose thread start-up dominates for 8×8 matrices on a busy machine (measured
    5 ms instead of 11 µs per call with two OpenBLAS threads).
    """
    bal, d = balance(a)
    norm = norm1(bal)
    return _exp_from_terms(series_terms(bal, norm), norm, 1.0) * d[:, None] / d[None, :]


def norm1(a: np.ndarray) -> float:
    """The 1-norm (largest column sum of |a|) that sets the Taylor scaling."""
    return float(np.max(np.sum(np.abs(a), axis=0)))


def _matrix_powers(m: np.ndarray, count: int) -> np.ndarray:
    """m^1 .. m^count, stacked (count, n, n), by doubling: the powers j in (h, 2h] are
    the known ones times m^h, one batched product per doubling."""
    out = np.empty((count, *m.shape))
    out[0] = m
    have = 1
    while have < count:
        take = min(have, count - have)
        np.matmul(out[:take], out[have - 1], out=out[have : have + take])
        have += take
    return out


def series_terms(bal: np.ndarray, norm: float) -> np.ndarray:
    """The Taylor matrices B^j / j!, j = 0..23, of a balanced mode matrix B, stacked.

    ``norm`` is ‖B‖₁.  Powers of C = B / s, s = max(‖B‖₁, 1) (no power overflows), by
    doubling (:func:`_matrix_powers`: 5 batched products instead of 23 one by one); then
    B^j / j! = C^j · s^j / j! with the factors as a running product (rounding as the
    one-by-one recurrence: the terms agree with it to 2e-15).
    """
    s = max(norm, 1.0)
    powers = np.empty((_TAYLOR_TERMS, *bal.shape))
    powers[0] = np.eye(len(bal))
    powers[1:] = _matrix_powers(bal / s, _TAYLOR_TERMS - 1)
    factors = np.cumprod(np.concatenate(([1.0], s / _POWERS[1:])))  # s^j / j!
    powers *= factors[:, None, None]
    return powers


def _series_length(x: float) -> int:
    """Terms j = 0..K−1 of Σ x^j / j! after which the tail is below 1e-18 (x <= 0.5).

    With ‖B‖₁τ <= x, the dropped terms of any (B^j / j!) v τ^j sum to less than
    1e-18 ‖v‖₁: far below the rounding of the kept ones (K = 17 at x = 0.5).
    """
    term, k = 1.0, 1
    while term >= 1e-18 and k < _TAYLOR_TERMS:
        term *= x / k
        k += 1
    return k


def _exp_from_terms(terms: np.ndarray, norm: float, tau: float) -> np.ndarray:
    """exp(B τ) from the Taylor matrices of B (scaling and squaring when ‖B‖τ > 0.5)."""
    sq = max(0, math.ceil(math.log2(norm * tau / 0.5))) if norm * tau > 0.5 else 0
    out = (((tau / 2.0**sq) ** _POWERS) @ terms.reshape(len(terms), -1)).reshape(terms.shape[1:])
    for _ in range(sq):
        out = out @ out
    return out


class Propagator:
    """z(τ) = exp(Aτ) z for one start state, any τ in [0, τ_max], by a Taylor series.

    The series Σ τ^j (B^j / j!) v in balanced coordinates (v = D⁻¹ z) is summed for
    every τ from one set of vectors (B^j / j!) v, computed by one batched product with
    the mode's cached ``terms``; when ‖B‖τ_max > 0.5 the interval is split into equal
    sub-steps.
    """

    def __init__(
        self, terms: np.ndarray, norm: float, scale: np.ndarray, z: np.ndarray, tau_max: float
    ):
        self.terms, self.norm, self.scale = terms, norm, scale
        self.nsub = max(1, math.ceil(norm * tau_max / 0.5))
        self.v0 = z / scale
        self.w = terms @ self.v0 if self.nsub == 1 else None

    def coefficients(self) -> np.ndarray:
        """(24, NZ): the Taylor coefficients of z(τ) in the original coordinates,
        z(τ) = Σ τ^j c_j (one series interval only, ``w`` not None)."""
        assert self.w is not None
        return self.w * self.scale

    def __call__(self, tau: float) -> np.ndarray:
        if self.w is not None:
            return (tau**_POWERS @ self.w) * self.scale
        v = self.v0
        n = max(1, math.ceil(self.norm * tau / 0.5))
        coef = (tau / n) ** _POWERS
        for _ in range(n):
            v = coef @ (self.terms @ v)
        return v * self.scale


@dataclass(frozen=True)
class Modes:
    """Hybrid mode: platform and object friction state, contact on/off."""

    platform: int  # STICK, SLIP_P, SLIP_M
    object: int  # STICK, SLIP_P, SLIP_M or FIXED
    contact: bool

    def __str__(self) -> str:
        c = "contact" if self.contact else "free"
        return f"platform={_MODE_NAME[self.platform]},object={_MODE_NAME[self.object]},{c}"


@dataclass(frozen=True)
class Event:
    """One logged event of a hybrid run."""

    time: float  # s
    kind: str  # e.g. "contact_on", "contact_off", "platform_stop", "platform_unstick+"
    modes_before: Modes
    modes_after: Modes


@dataclass
class System:
    """The linear mode matrices and event rows of one case.

    ``load`` is a constant force opposing the platform (N, for v̄(F));
    ``with_object = False`` removes the object (free platform, no contact possible).
    """

    case: Case
    load: float = 0.0  # N, constant force on the platform in −x
    with_object: bool = True
    steps_per_period: int = 96
    n_chunk: int = 32
    mt: float = field(init=False)  # kg, M_t
    f0: float = field(init=False)  # N, F0
    omega: float = field(init=False)  # rad/s
    period: float = field(init=False)  # s

    def __post_init__(self) -> None:
        c = self.case
        self.mt = c.total_mass
        self.f0 = c.force_amplitude
        self.omega = c.actuator.speed
        self.period = c.period
        self.mu = c.platform.friction
        self.mu_s = c.platform.mu_s
        self.k = c.manipulator.stiffness
        self.b = c.manipulator.damping
        self.mo = c.object.mass
        self.fo = c.object.friction * c.object.mass * G  # N, object friction μ_o m_o g
        self.fixed = c.object.fixed or not self.with_object
        e = np.eye(NZ)
        self.row_u = self.f0 * e[SIN]  # u = F0 sin θ
        self.row_n = self.mt * G * e[ONE] + self.f0 * e[COS]  # N = M_t g + F0 cos θ
        self.row_delta = e[XM] - e[XO]  # δ = x_M − x_o
        self.row_ddelta = e[VM] - e[VO]  # δ̇
        self.row_phi = self.k * self.row_delta + self.b * self.row_ddelta  # kδ + bδ̇
        self._zero_row = np.zeros(NZ)
        self._hold_rows = {
            c: self.row_u - (self.row_phi if c else self._zero_row) - self.load * e[ONE]
            for c in (False, True)
        }
        self._cache: dict[Modes, _ModeData] = {}

    # -- per-mode data -----------------------------------------------------------------
    def fc_row(self, contact: bool) -> np.ndarray:
        return self.row_phi if contact else self._zero_row

    def hold_row(self, contact: bool) -> np.ndarray:
        """R = u − F_c − load: the force the platform friction must balance to stick."""
        return self._hold_rows[contact]

    def matrix(self, m: Modes) -> np.ndarray:
        a = np.zeros((NZ, NZ))
        a[XM, VM] = 1.0
        a[XO, VO] = 1.0
        a[SIN, COS] = self.omega
        a[COS, SIN] = -self.omega
        fc = self.fc_row(m.contact)
        if m.platform != STICK:
            a[VM] = (self.hold_row(m.contact) - m.platform * self.mu * self.row_n) / self.mt
        if m.object in (SLIP_P, SLIP_M):
            a[VO] = (fc - m.object * self.fo * np.eye(NZ)[ONE]) / self.mo
        a[IFC] = fc
        return a

    def fastest_rate(self, m: Modes) -> float:
        """|λ|max (1/s) of the mechanical part (x_M, v_M, x_o, v_o) of mode m.

        Only the contact couples the bodies: with the moving ones' reduced mass
        m_r = 1 / (1/M_t + 1/m_o) (a body at rest or fixed drops out) the relative
        motion obeys m_r s² + b s + k = 0, and every other eigenvalue is 0.
        """
        inv = (m.platform != STICK) / self.mt
        if m.object in (SLIP_P, SLIP_M):
            inv += 1.0 / self.mo
        if not m.contact or inv == 0.0:
            return 0.0
        disc = self.b * self.b - 4.0 * self.k / inv
        if disc < 0:  # complex pair: |s| = sqrt(k / m_r)
            return math.sqrt(self.k * inv)
        return 0.5 * (self.b + math.sqrt(disc)) * inv

    def mode_data(self, m: Modes) -> _ModeData:
        d = self._cache.get(m)
        if d is None:
            d = _ModeData.build(self, m)
            self._cache[m] = d
        return d

    # -- consistent mode selection -----------------------------------------------------
    def platform_mode_at_rest(self, z: np.ndarray, contact: bool) -> int:
        """Stick if |R| <= μ_s N, else slip in the direction of R (v_M = 0)."""
        r = float(self.hold_row(contact) @ z)
        n = float(self.row_n @ z)
        lim = self.mu_s * n
        if abs(r) <= lim * (1.0 + 1e-12):
            return STICK
        return SLIP_P if r > 0 else SLIP_M

    def object_mode_at_rest(self, z: np.ndarray, contact: bool) -> int:
        if self.fixed:
            return FIXED
        fc = float(self.fc_row(contact) @ z)
        if abs(fc) <= self.fo * (1.0 + 1e-12):
            return STICK
        return SLIP_P if fc > 0 else SLIP_M

    def contact_force(self, z: np.ndarray, contact: bool) -> float:
        return max(float(self.row_phi @ z), 0.0) if contact else 0.0


#: (indices, rows, drows, signs, both) of a mode's active event rows, _ModeData.config
_Config = tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]


@dataclass
class _ModeData:
    modes: Modes
    a: np.ndarray  # Ã
    scale: np.ndarray  # diagonal of D
    terms: np.ndarray  # (24, NZ, NZ): B^j / j! of the balanced matrix
    norm: float  # 1-norm of the balanced matrix
    h: float  # s, grid step
    powers: np.ndarray  # (n_chunk, NZ, NZ): expm(Ã h j), j = 1..n_chunk
    powers_2d: np.ndarray  # the same stacked as (n_chunk NZ, NZ): one gemv per chunk
    nterms: int  # series terms that reach the last bit over one grid step (<= 24)
    taus: np.ndarray  # (n_chunk,): h j
    rows: np.ndarray  # (m, NZ) event/watch rows c
    drows: np.ndarray  # (m, NZ) their derivatives c Ã
    kinds: tuple[str, ...]
    nominal: np.ndarray  # (m,) +1/−1 for mode events, 0 for watches (sign set at start)
    is_watch: tuple[bool, ...]  # (m,) watch (True) or mode event
    both_rows: np.ndarray  # (2m, NZ): rows over drows
    abs_both: np.ndarray  # |both_rows|, for rounding tolerances
    i_delta: int  # index of "delta_zero" (−1 if absent); "force_zero" follows it
    i_force: int
    configs: dict[tuple[bytes, bytes], _Config] = field(default_factory=dict)

    def config(self, sgn: np.ndarray, active: np.ndarray) -> _Config:
        """(indices, rows, drows, signs, both) of the active event rows for a segment's
        signs and active flags, ``both`` = [s·rows; s·drows; −s·drows]ᵀ (NZ, 3 na): one
        product gives g, g' and −g' (the dip test is then a single minimum); cached (a
        mode meets only a few sign patterns)."""
        key = (sgn.tobytes(), active.tobytes())
        cfg = self.configs.get(key)
        if cfg is None:
            idx = np.flatnonzero(active)
            rows, drows, s = self.rows[idx], self.drows[idx], sgn[idx]
            signed, dsigned = rows * s[:, None], drows * s[:, None]
            both = np.ascontiguousarray(np.vstack([signed, dsigned, -dsigned]).T)
            cfg = (idx, rows, drows, s, both)
            self.configs[key] = cfg
        return cfg

    def prop(self, z: np.ndarray, tau_max: float) -> Propagator:
        """Exact propagation from state z over [0, tau_max] in this mode."""
        return Propagator(self.terms, self.norm, self.scale, z, tau_max)

    @staticmethod
    def build(sys: System, m: Modes) -> _ModeData:
        a = sys.matrix(m)
        lam = sys.fastest_rate(m)
        h = sys.period / sys.steps_per_period
        if lam > 0:
            h = min(h, 0.25 / lam)
        n = sys.n_chunk
        bal, scale = balance(a)
        norm = norm1(bal)
        terms = series_terms(bal, norm)
        # expm(Ã h) from the same Taylor matrices, then its powers by doubling
        step = _exp_from_terms(terms, norm, h) * scale[:, None] / scale[None, :]
        powers = _matrix_powers(step, n)
        rows: list[np.ndarray] = []
        kinds: list[str] = []
        nominal: list[float] = []
        watch: list[bool] = []

        def add(kind: str, row: np.ndarray, sign: float, is_watch: bool = False) -> None:
            kinds.append(kind)
            rows.append(row)
            nominal.append(sign)
            watch.append(is_watch)

        e = np.eye(NZ)
        # lift-off: N reaches 0 (only possible when F0 > M_t g)
        if sys.f0 > sys.mt * G:
            add("liftoff", sys.row_n, 1.0)
        # platform friction
        if m.platform == STICK:
            hold = sys.hold_row(m.contact)
            add("platform_unstick+", hold - sys.mu_s * sys.row_n, -1.0)
            add("platform_unstick-", hold + sys.mu_s * sys.row_n, 1.0)
        else:
            add("platform_stop", e[VM], float(m.platform))
        # object friction
        if m.object in (SLIP_P, SLIP_M):
            add("object_stop", e[VO], float(m.object))
        elif m.object == STICK and m.contact:
            add("object_unstick+", sys.row_phi - sys.fo * e[ONE], -1.0)
        # contact
        if sys.with_object:
            if m.contact:
                add("contact_off", sys.row_phi, 1.0)
            else:
                add("delta_zero", sys.row_delta, -1.0)  # sign set at segment start
                add("force_zero", sys.row_phi, -1.0)  # re-contact while δ > 0
        # watches: extrema of F_c and δ
        if m.contact and not (m.platform == STICK and m.object in (STICK, FIXED)):
            add("fc_extremum", sys.row_phi @ a, 0.0, True)
        moving = not (m.platform == STICK and m.object in (STICK, FIXED))
        if sys.with_object and not sys.fixed and moving:
            add("delta_extremum", sys.row_ddelta, 0.0, True)
        r = np.array(rows)
        dr = r @ a
        both = np.vstack([r, dr])
        i_delta = kinds.index("delta_zero") if "delta_zero" in kinds else -1
        i_force = kinds.index("force_zero") if "force_zero" in kinds else -1
        return _ModeData(
            modes=m,
            a=a,
            scale=scale,
            terms=terms,
            norm=norm,
            h=h,
            powers=powers,
            powers_2d=powers.reshape(-1, NZ),
            nterms=_series_length(min(norm * h, 0.5)),
            taus=h * np.arange(1, n + 1),
            rows=r,
            drows=dr,
            kinds=tuple(kinds),
            nominal=np.array(nominal),
            is_watch=tuple(watch),
            both_rows=both,
            abs_both=np.abs(both),
            i_delta=i_delta,
            i_force=i_force,
        )


@dataclass
class RunLog:
    """Raw output of :func:`run`: samples (in blocks), events, segments and counts."""

    t_blocks: list[np.ndarray] = field(default_factory=list)
    z_blocks: list[np.ndarray] = field(default_factory=list)
    c_blocks: list[bool] = field(default_factory=list)  # contact flag per block
    events: list[Event] = field(default_factory=list)
    seg_t0: list[float] = field(default_factory=list)
    seg_t1: list[float] = field(default_factory=list)
    seg_modes: list[Modes] = field(default_factory=list)
    seg_z0: list[np.ndarray] = field(default_factory=list)
    counts: dict[str, int] = field(default_factory=dict)
    status: str = "ok"
    message: str = ""
    t_final: float = 0.0
    z_final: np.ndarray = field(default_factory=lambda: np.zeros(NZ))
    modes_final: Modes | None = None

    def add(self, t: np.ndarray, z: np.ndarray, contact: bool) -> None:
        if len(t):
            self.t_blocks.append(t)
            self.z_blocks.append(z)
            self.c_blocks.append(contact)

    def add_point(self, t: float, z: np.ndarray, contact: bool) -> None:
        self.add(np.array([t]), z[None, :].copy(), contact)

    def arrays(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(t, z, contact) of all samples, in time order (event instants twice)."""
        if not self.t_blocks:
            return np.zeros(0), np.zeros((0, NZ)), np.zeros(0, dtype=bool)
        sizes = [len(b) for b in self.t_blocks]
        return (
            np.concatenate(self.t_blocks),
            np.concatenate(self.z_blocks),
            np.repeat(np.array(self.c_blocks, dtype=bool), sizes),
        )

    def bump(self, key: str, n: int = 1) -> None:
        self.counts[key] = self.counts.get(key, 0) + n


Fn = Callable[[float], tuple[float, float]]


def _rtsafe(f: Fn, lo: float, hi: float, flo: float, fhi: float, xtol: float, log: RunLog) -> float:
    """Safeguarded Newton–bisection for f(τ) with f(lo) > 0 >= f(hi); f returns (g, g').

    Returns the right end of the final bracket: a point at or just past the root, so
    the state handed to the next mode is on the far side of the switching surface.
    """
    log.bump("root_calls")
    x = lo - flo * (hi - lo) / (fhi - flo)  # regula falsi start
    for _ in range(200):
        if not lo < x < hi:
            x = 0.5 * (lo + hi)
        g, dg = f(x)
        log.bump("root_evaluations")
        if g > 0:
            lo = x
        else:
            hi = x
        if hi - lo <= xtol:
            break
        xn = x - g / dg if dg != 0.0 else 0.5 * (lo + hi)
        if not lo < xn < hi:
            xn = 0.5 * (lo + hi)
        # Newton converged to within the tolerance: probe the other side of the root
        if abs(xn - x) < 0.5 * xtol:
            xn = min(x + 0.5 * xtol, hi) if g > 0 else max(x - 0.5 * xtol, lo)
            if xn in (lo, hi):
                break
        x = xn
    return hi


def run(
    sys: System,
    z0: np.ndarray,
    modes0: Modes,
    t_end: float,
    *,
    t0: float = 0.0,
    rtol: float = 1e-9,
    forced_times: tuple[float, ...] = (),
    progress: Callable[[float], None] | None = None,
    zeno_events: int = 200,
    max_events: int = 5_000_000,
) -> RunLog:
    """Integrate exactly from ``t0`` to ``t_end``; samples at grid points and events.

    ``rtol`` sets the event-time tolerance, xtol = rtol · T.  ``forced_times`` are
    instants that get an exact sample (the start of the steady window).
    """
    log = RunLog()
    for key in ("segments", "events", "root_calls", "root_evaluations", "extrema", "zeno"):
        log.counts[key] = 0
    log.counts["grid_points"] = 0
    log.counts["dip_checks"] = 0
    xtol = max(rtol, 1e-15) * sys.period
    zeno_dt = 1e-9 * sys.period
    forced = [*sorted(t for t in forced_times if t0 < t < t_end), t_end]
    t = t0
    z = np.asarray(z0, dtype=float).copy()
    m = modes0
    recent_short = 0
    last_event_t = -math.inf
    log.add_point(t, z, m.contact)
    while t < t_end:
        d = sys.mode_data(m)
        log.counts["segments"] += 1
        log.seg_t0.append(t)
        log.seg_modes.append(m)
        log.seg_z0.append(z.copy())
        while forced[0] <= t and len(forced) > 1:
            forced.pop(0)
        t_stop = forced[0]
        sgn, active, immediate = _start_signs(d, z)
        if immediate >= 0:
            idx, t_ev, z_ev = immediate, t, z.copy()
        else:
            idx, t_ev, z_ev = _advance(sys, d, t, z, t_stop, sgn, active, xtol, log)
        log.seg_t1.append(t_ev)
        if progress is not None:
            progress(t_ev)
        t, z = t_ev, z_ev
        if idx < 0:  # reached a forced time or t_end
            log.add_point(t, z, m.contact)
            continue
        kind = d.kinds[idx]  # a mode event (watches are handled inside _advance)
        before = m
        log.add_point(t, z, m.contact)
        m, z, kind = _transition(sys, m, z, kind, float(sgn[idx]))
        log.events.append(Event(t, kind, before, m))
        log.counts["events"] += 1
        if kind == "liftoff":
            log.status = "liftoff"
            log.message = f"normal force N reached 0 at t = {t:.6g} s: lift-off, run stopped"
            break
        log.add_point(t, z, m.contact)
        # Zeno-like cascade detection: many events in a vanishing time
        if t - last_event_t < zeno_dt:
            recent_short += 1
            if recent_short >= zeno_events:
                log.counts["zeno"] += 1
                log.status = "zeno"
                log.message = (
                    f"Zeno-like cascade: {zeno_events} consecutive events less than "
                    f"{zeno_dt:.3g} s apart near t = {t:.6g} s (last: {kind}); run stopped"
                )
                break
        else:
            recent_short = 0
        last_event_t = t
        if log.counts["events"] >= max_events:
            log.status = "stalled"
            log.message = f"more than {max_events} events: run stopped at t = {t:.6g} s"
            break
    log.t_final = t
    log.z_final = z
    log.modes_final = m
    return log


def _start_signs(d: _ModeData, z: np.ndarray) -> tuple[np.ndarray, np.ndarray, int]:
    """Nominal signs, active flags and the first event already triggered (−1: none)
    at a segment start.

    Two small products, then plain Python on the few rows (numpy's per-call cost
    dominates arrays this small).
    """
    m = len(d.kinds)
    vals = (d.both_rows @ z).tolist()  # g0 then g0'
    tols = (1e-10 * (d.abs_both @ np.abs(z)) + 1e-300).tolist()  # rounding noise
    sgn = d.nominal.tolist()
    active = [True] * m
    for i in range(m):
        g0, dg0, tol = vals[i], vals[m + i], tols[i]
        if d.is_watch[i]:
            sgn[i] = _start_side(g0, dg0, tol)
            active[i] = sgn[i] != 0
            continue
        if i == d.i_delta:
            # δ > 0 while not in contact (force-detached): watch the geometric separation
            # (and the force rising through 0); otherwise watch δ rising through 0
            apart = g0 > tol
            sgn[i] = 1.0 if apart else -1.0
            active[d.i_force] = apart
    immediate = -1
    for i in range(m):
        if active[i] and not d.is_watch[i]:
            g0, dg0 = vals[i] * sgn[i], vals[m + i] * sgn[i]
            near = abs(vals[i]) <= tols[i]
            if g0 < -tols[i] or (near and dg0 < -tols[m + i]):
                immediate = i
                break
    return np.array(sgn, dtype=float), np.array(active), immediate


def _start_side(g0: float, dg0: float, tol: float) -> int:
    """The side a watch starts on: the sign of g, or of g' where |g| <= tol (0: neither)."""
    v = dg0 if abs(g0) <= tol else g0
    return (v > 0) - (v < 0)


def _watch_sign(d: _ModeData, i: int, z: np.ndarray) -> int:
    """:func:`_start_side` of watch ``i`` at z (the rounding tolerance of _start_signs)."""
    g0, dg0 = float(d.rows[i] @ z), float(d.drows[i] @ z)
    tol = 1e-10 * float(d.abs_both[i] @ np.abs(z)) + 1e-300  # rounding noise
    return _start_side(g0, dg0, tol)


def _advance(
    sys: System,
    d: _ModeData,
    t: float,
    z: np.ndarray,
    t_stop: float,
    sgn: np.ndarray,
    active: np.ndarray,
    xtol: float,
    log: RunLog,
) -> tuple[int, float, np.ndarray]:
    """March on the grid from (t, z) to the first mode event (index, time, state) or
    t_stop (index −1).

    One chunk of up to n_chunk grid points costs one matrix–vector product with the
    stacked propagators and one with the (sign-folded) event rows and their
    derivatives; the buffers hold the chunk's left end in row 0, so left/right
    neighbours are views.  A watch (extremum of F_c or δ) is located, sampled and
    passed without leaving: the march restarts from it with that watch's sign flipped.
    """
    h, n = d.h, sys.n_chunk
    act_idx, rows, drows, s, both = d.config(sgn, active)
    na = len(act_idx)
    stick_p = d.modes.platform == STICK
    rest_o = d.modes.object in (STICK, FIXED)
    zbuf = np.empty((n + 2, NZ))
    gbuf = np.empty((n + 2, 3 * na))  # columns: g, g', −g' (sign-folded, nominal side > 0)
    tbuf = np.empty(n + 2)
    tbuf[0] = 0.0  # the chunk's left end, τ = 0
    tc, zc = t, z
    gbuf[0] = zc @ both
    contact = d.modes.contact
    while True:
        remaining = t_stop - tc
        nfull = min(n, int(remaining / h))
        zbuf[0] = zc
        if nfull >= 1:
            # one matrix–vector product: the propagators stacked as (n NZ, NZ)
            np.matmul(d.powers_2d[: nfull * NZ], zc, out=zbuf[1 : nfull + 1].reshape(-1))
            tbuf[1 : nfull + 1] = d.taus[:nfull]
            npts = nfull
            if nfull < n and remaining - nfull * h > 1e-13 * h:
                npts += 1
                zbuf[npts] = d.prop(zc, remaining)(remaining)
                tbuf[npts] = remaining
        else:
            npts = 1
            zbuf[1] = d.prop(zc, remaining)(remaining)
            tbuf[1] = remaining
        zs, taus = zbuf[1 : npts + 1], tbuf[1 : npts + 1]
        log.counts["grid_points"] += npts
        # bodies at rest keep their position exactly (no rounding drift through expm)
        if stick_p:
            zs[:, XM], zs[:, VM] = zc[XM], 0.0
        if rest_o:
            zs[:, XO], zs[:, VO] = zc[XO], 0.0
        if na:
            right = gbuf[1 : npts + 1]
            np.matmul(zs, both, out=right)
            g = right[:, :na]
            # (min-reductions: cheaper than building and reducing boolean masks)
            hit = bool(g.min() < 0)
            first = int((g.min(axis=1) < 0).argmax()) if hit else npts
            # Hermite check for dips between grid points: slope down, then up
            upto = min(first + 1, npts)  # the intervals up to the first sign change
            turning = bool(np.minimum(gbuf[:upto, 2 * na :], right[:upto, na : 2 * na]).max() > 0)
            if hit or turning:
                gl, dgl = gbuf[:npts, :na], gbuf[:npts, na : 2 * na]
                dg = right[:, na : 2 * na]
                wrong = g < 0
                right_end: dict[tuple[int, int], float] = {}
                if turning:
                    turn = (dgl[: first + 1] < 0) & (dg[: first + 1] > 0)
                    dips = turn & (gl[: first + 1] > 0) & ~wrong[: first + 1]
                    for j, i in zip(*np.nonzero(dips), strict=True):
                        hh = taus[j] - tbuf[j]
                        sm, pm = _hermite_min(gl[j, i], g[j, i], dgl[j, i] * hh, dg[j, i] * hh)
                        if pm < 0.25 * min(gl[j, i], g[j, i]):
                            log.counts["dip_checks"] += 1
                            zm = d.prop(zbuf[j], sm * hh)(sm * hh)
                            if float(rows[i] @ zm) * s[i] <= 0:
                                wrong[j, i] = True
                                right_end[(int(j), int(i))] = sm * hh
                    hit = hit or bool(wrong.any())
                if hit:
                    # the first wrong interval: the first sign change unless a dip came before
                    j = int(wrong.any(axis=1).argmax()) if right_end else first
                    best_tau, best_i = math.inf, -1
                    zl = zbuf[j].copy()
                    span = taus[j] - tbuf[j]
                    prop = d.prop(zl, span)
                    # one series interval: the Taylor coefficients of every active g and g'
                    # (as lists, highest power first, for Horner in _locate_series)
                    coefs = (
                        (prop.coefficients()[d.nterms - 1 :: -1] @ both).T.tolist()
                        if prop.w is not None
                        else None
                    )
                    for i in [i for i, w in enumerate(wrong[j].tolist()) if w]:
                        dip = (j, i) in right_end
                        hi = right_end[(j, i)] if dip else span
                        if coefs is not None:
                            g_hi = None if dip else float(g[j, i])
                            tau_e = _locate_series(
                                coefs[i], coefs[na + i], gl[j, i], hi, g_hi, xtol, log
                            )
                        else:
                            tau_e = _locate(d, zl, rows[i], drows[i], s[i], gl[j, i], hi, xtol, log)
                        if tau_e < best_tau:
                            best_tau, best_i = tau_e, i
                    log.add(tc + taus[:j], zs[:j].copy(), contact)
                    z_e = prop(best_tau)
                    if stick_p:
                        z_e[XM], z_e[VM] = zc[XM], 0.0
                    if rest_o:
                        z_e[XO], z_e[VO] = zc[XO], 0.0
                    idx, t_ev = int(act_idx[best_i]), tc + tbuf[j] + best_tau
                    if not d.is_watch[idx]:
                        return idx, t_ev, z_e
                    # an extremum of F_c or δ: sample it exactly, march on in this mode
                    log.counts["extrema"] += 1
                    log.add_point(t_ev, z_e, contact)
                    sgn, active = sgn.copy(), active.copy()
                    sgn[idx] = _watch_sign(d, idx, z_e)
                    active[idx] = sgn[idx] != 0
                    act_idx, rows, drows, s, both = d.config(sgn, active)
                    if len(act_idx) != na:
                        na = len(act_idx)
                        gbuf = np.empty((n + 2, 3 * na))
                    tc, zc = t_ev, z_e
                    gbuf[0] = zc @ both
                    continue
            gbuf[0] = gbuf[npts]
        if tc + taus[-1] >= t_stop - 1e-13 * h:
            log.add(tc + taus[:-1], zs[:-1].copy(), contact)
            return -1, t_stop, zs[-1].copy()
        log.add(tc + taus, zs.copy(), contact)
        tc, zc = tc + taus[-1], zs[-1].copy()


def _hermite_min(g0: float, g1: float, d0: float, d1: float) -> tuple[float, float]:
    """Minimiser and minimum over (0, 1) of the cubic Hermite interpolant.

    ``g0, g1`` are the end values, ``d0, d1`` the end slopes times the interval length.
    """
    a = 2 * g0 - 2 * g1 + d0 + d1
    b = -3 * g0 + 3 * g1 - 2 * d0 - d1
    roots: list[float] = []
    if abs(a) > 1e-300:
        disc = b * b - 3 * a * d0
        if disc >= 0:
            sq = math.sqrt(disc)
            roots = [(-b + sq) / (3 * a), (-b - sq) / (3 * a)]
    elif abs(b) > 1e-300:
        roots = [-d0 / (2 * b)]
    best = (0.5, math.inf)
    for r in roots:
        if 0 < r < 1:
            v = ((a * r + b) * r + d0) * r + g0
            if v < best[1]:
                best = (r, v)
    return best


def _locate(
    d: _ModeData,
    z_left: np.ndarray,
    row: np.ndarray,
    drow: np.ndarray,
    s: float,
    g_left: float,
    hi: float,
    xtol: float,
    log: RunLog,
) -> float:
    """First τ in [0, hi] where s·row·expm(aτ)·z_left reaches 0 (it is <= 0 at hi).

    The general case (the interval needs sub-steps of the series); one series interval
    goes to :func:`_locate_series`.
    """
    prop = d.prop(z_left, hi)
    if prop.w is not None:
        coef = prop.coefficients()[: d.nterms] @ (np.column_stack([row, drow]) * s)
        cg, cd = coef[::-1].T.tolist()
        return _locate_series(cg, cd, g_left, hi, None, xtol, log)

    def f(tau: float) -> tuple[float, float]:
        zz = prop(tau)
        return float(row @ zz) * s, float(drow @ zz) * s

    return _bracket_root(f, float(drow @ z_left) * s, g_left, hi, xtol, log)


def _locate_series(
    cg: list[float],
    cd: list[float],
    g_left: float,
    hi: float,
    g_hi: float | None,
    xtol: float,
    log: RunLog,
) -> float:
    """:func:`_locate` when g and g' are polynomials in τ on [0, hi]: ``cg`` and ``cd``
    are their coefficients, highest power first (sign folded in); ``g_hi`` is g(hi) if
    the grid knows it."""

    def f(tau: float) -> tuple[float, float]:
        # Horner on Python floats: a few dozen flops, cheaper than any numpy call
        g = dg = 0.0
        for a, b in zip(cg, cd, strict=True):
            g = g * tau + a
            dg = dg * tau + b
        return g, dg

    return _bracket_root(f, cd[-1], g_left, hi, xtol, log, g_hi)


def _bracket_root(
    f: Fn,
    dg_left: float,
    g_left: float,
    hi: float,
    xtol: float,
    log: RunLog,
    g_hi: float | None = None,
) -> float:
    """The root search of :func:`_locate`: g(0) = ``g_left``, g'(0) = ``dg_left``,
    g(hi) = ``g_hi`` if given (else evaluated)."""
    lo, flo = 0.0, g_left
    if flo <= 0.0:
        if dg_left <= 0.0:
            return 0.0
        # the slope points back to the nominal side: find a point on it first
        tau = hi
        for _ in range(60):
            tau *= 0.5
            v, _ = f(tau)
            if v > 0:
                lo, flo = tau, v
                break
        else:
            return 0.0
    fhi = f(hi)[0] if g_hi is None else g_hi
    if fhi > 0:  # pragma: no cover - guarded by the callers
        return hi
    return _rtsafe(f, lo, hi, flo, fhi, xtol, log) if hi - lo > xtol else hi


def _transition(
    sys: System, m: Modes, z: np.ndarray, kind: str, sign: float
) -> tuple[Modes, np.ndarray, str]:
    """Apply the event ``kind`` at state z: new modes, projected state, final kind."""
    z = z.copy()
    p, q, c = m.platform, m.object, m.contact
    if kind == "liftoff":
        return m, z, kind
    if kind == "platform_stop":
        z[VM] = 0.0
        p = sys.platform_mode_at_rest(z, c)
        if p == m.platform:  # cannot keep accelerating the way it was stopping
            p = STICK
    elif kind == "platform_unstick+":
        p = SLIP_P
    elif kind == "platform_unstick-":
        p = SLIP_M
    elif kind == "object_stop":
        z[VO] = 0.0
        q = sys.object_mode_at_rest(z, c)
        if q == m.object:
            q = STICK
    elif kind == "object_unstick+":
        q = SLIP_P
    elif kind == "contact_off":
        c = False
    elif kind == "delta_zero":
        if sign < 0:  # δ rising through 0: the tip touches, F_c = b δ̇ >= 0
            c = True
            kind = "contact_on"
        else:  # δ falling through 0 while force-detached
            kind = "geometric_separation"
    elif kind == "force_zero":  # kδ + bδ̇ rising through 0 with δ > 0
        c = True
        kind = "contact_on"
    else:  # pragma: no cover - every kind is handled above
        raise AssertionError(kind)
    if c != m.contact:
        # the contact force switched: re-check the bodies at rest
        if p == STICK:
            p = sys.platform_mode_at_rest(z, c)
        if q == STICK:
            q = sys.object_mode_at_rest(z, c)
    if p == STICK:
        z[VM] = 0.0
    if q in (STICK, FIXED):
        z[VO] = 0.0
    return Modes(p, q, c), z, kind
