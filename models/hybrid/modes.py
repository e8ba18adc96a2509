"""The hybrid modes of the pushing model and their linear dynamics (docs/model.md §3).

The phase θ = ωt + θ0 enters only through sin θ and cos θ, which obey the linear ODE
s' = ω c, c' = −ω s.  The state is augmented to

    z = [x_M, v_M, x_o, v_o, 1, sin θ, cos θ, I]          (I = ∫ F_c dt, N·s)

and in every hybrid mode (:class:`Modes`: platform stick / slip+ / slip−, object stick /
slip+ / slip− or fixed, contact on / off) the dynamics are exactly z' = Ã z with a
constant matrix (:meth:`System.matrix`).  :class:`ModeData` caches, per mode, the
propagators of the grid step h = min(T / steps_per_period, 0.25 / |λ|_max) (so the grid
resolves both the actuation period and the contact dynamics) and the mode's event rows:
every event function is linear in z, g = c·z, and so is its derivative g' = (c Ã)·z.
Non-mode-changing "watch" rows locate the extrema of F_c and of δ exactly.
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field
from typing import Any, overload

import numpy as np

from centripush.models.hybrid.propagator import (
    Propagator,
    balance,
    exp_from_terms,
    matrix_powers,
    norm1,
    series_length,
    series_terms,
)
from centripush.models.parameters import Case, G

__all__ = [
    "COS",
    "FIXED",
    "IFC",
    "NZ",
    "ONE",
    "SIN",
    "SLIP_M",
    "SLIP_P",
    "STICK",
    "VM",
    "VO",
    "XM",
    "XO",
    "Event",
    "EventLog",
    "ModeData",
    "Modes",
    "System",
    "initial_state",
]

# indices of the augmented state z
XM, VM, XO, VO, ONE, SIN, COS, IFC = range(8)
NZ = 8

# platform / object modes
STICK, SLIP_P, SLIP_M = 0, 1, -1
FIXED = 2  # object only: a wall or force sensor
_MODE_NAME = {STICK: "stick", SLIP_P: "slip+", SLIP_M: "slip-", FIXED: "fixed"}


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


class EventLog(Sequence[Event]):
    """The events of a compiled run as the kernel wrote them: times, kind codes and the
    mode slots before and after, read as an immutable sequence of :class:`Event`.

    The :class:`Event` objects are built on first access (a run of a few seconds logs
    thousands of events; the metrics need only their arrays, :meth:`times_of`).
    ``names``: the kind of each code; ``modes``: the :class:`Modes` of each slot.
    """

    __slots__ = ("_after", "_before", "_codes", "_events", "_modes", "_names", "_times")

    def __init__(
        self,
        times: np.ndarray,
        codes: np.ndarray,
        before: np.ndarray,
        after: np.ndarray,
        names: tuple[str, ...],
        modes: Sequence[Modes],
    ):
        self._times, self._codes, self._before, self._after = times, codes, before, after
        self._names, self._modes = names, modes
        self._events: tuple[Event, ...] | None = None

    @classmethod
    def concat(cls, logs: Sequence[EventLog]) -> EventLog:
        """The events of consecutive runs of one system, in one log."""
        first = logs[0]
        return cls(
            np.concatenate([lg._times for lg in logs]),
            np.concatenate([lg._codes for lg in logs]),
            np.concatenate([lg._before for lg in logs]),
            np.concatenate([lg._after for lg in logs]),
            first._names,
            first._modes,
        )

    def times_of(self, kind: str) -> np.ndarray:
        """s, the times of the events of ``kind``, in order."""
        if kind not in self._names:
            return self._times[:0]
        return self._times[self._codes == self._names.index(kind)]

    def _all(self) -> tuple[Event, ...]:
        if self._events is None:
            names, modes = self._names, self._modes
            self._events = tuple(
                Event(t, names[k], modes[b], modes[a])
                for t, k, b, a in zip(
                    self._times.tolist(),
                    self._codes.tolist(),
                    self._before.tolist(),
                    self._after.tolist(),
                    strict=True,
                )
            )
        return self._events

    def __len__(self) -> int:
        return len(self._times)

    @overload
    def __getitem__(self, i: int) -> Event: ...
    @overload
    def __getitem__(self, i: slice) -> tuple[Event, ...]: ...
    def __getitem__(self, i: int | slice) -> Event | tuple[Event, ...]:
        return self._all()[i]

    def __iter__(self) -> Iterator[Event]:
        return iter(self._all())

    def __eq__(self, other: object) -> bool:
        if isinstance(other, EventLog | tuple | list):
            return tuple(self) == tuple(other)
        return NotImplemented

    __hash__ = None  # type: ignore[assignment]

    def __repr__(self) -> str:
        return f"EventLog({len(self)} events)"

    def __reduce__(self) -> tuple[Any, ...]:
        return (
            EventLog,
            (self._times, self._codes, self._before, self._after, self._names, self._modes),
        )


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
        self._cache: dict[Modes, ModeData] = {}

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

    def mode_data(self, m: Modes) -> ModeData:
        d = self._cache.get(m)
        if d is None:
            d = ModeData.build(self, m)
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


#: (indices, rows, drows, signs, both) of a mode's active event rows, ModeData.config
_Config = tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]


@dataclass
class ModeData:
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
    def build(sys: System, m: Modes) -> ModeData:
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
        step = exp_from_terms(terms, norm, h) * scale[:, None] / scale[None, :]
        powers = matrix_powers(step, n)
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
        return ModeData(
            modes=m,
            a=a,
            scale=scale,
            terms=terms,
            norm=norm,
            h=h,
            powers=powers,
            powers_2d=powers.reshape(-1, NZ),
            nterms=series_length(min(norm * h, 0.5)),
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


def initial_state(case: Case, sys: System) -> tuple[np.ndarray, Modes]:
    z = np.zeros(NZ)
    z[XO] = case.scenario.gap
    z[ONE] = 1.0
    z[SIN] = math.sin(case.actuator.phase)
    z[COS] = math.cos(case.actuator.phase)
    p = sys.platform_mode_at_rest(z, False)
    if sys.fixed:
        q = FIXED
    else:
        v0 = case.scenario.object_start_velocity
        z[VO] = v0
        q = SLIP_P if v0 > 0 else SLIP_M if v0 < 0 else STICK
    return z, Modes(p, q, False)
