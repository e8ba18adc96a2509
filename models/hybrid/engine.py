"""Event-driven engine of the hybrid pushing model: the march and the event location.

:func:`run` integrates exactly (:mod:`.propagator`) from mode to mode.  Within a mode it
marches on the grid of :class:`.modes.ModeData`, a chunk of grid points per batched
matrix–vector product; sign changes of the event functions on the grid bracket a root, a
cubic Hermite check on (g, g') at the two ends of each grid interval catches functions
that dip to the wrong side and return between grid points, and the root itself is found
by a safeguarded Newton–bisection (``rtsafe``) on the exact propagation
g(τ) = c·exp(Ã τ) z_i, to the event-time tolerance rtol·T.  :func:`_transition` applies an
event (new modes, projected state).  Watches (extrema of F_c and δ) are sampled exactly
and passed without leaving the mode.

Zeno-like cascades (more than ``zeno_events`` consecutive events closer than 1e-9 T) stop
the run with status "zeno" and a message, and more than ``max_events`` events with
status "stalled": never a silent stall.

:func:`run` executes this algorithm compiled (:mod:`.kernel`, numba); the numpy
functions of this module (:func:`run_reference` and its helpers) are the same algorithm
in plain Python, kept as the readable statement of it and as the compiled loop's test
oracle (``tests/test_hybrid_kernel.py``: same events, counts and samples, event times
within rtol·T).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from centripush.models.hybrid import kernel
from centripush.models.hybrid.modes import (
    FIXED,
    NZ,
    SLIP_M,
    SLIP_P,
    STICK,
    VM,
    VO,
    XM,
    XO,
    Event,
    EventLog,
    ModeData,
    Modes,
    System,
)

__all__ = ["COUNT_KEYS", "RunLog", "run", "run_reference"]

#: the counters of a run, in the order of the compiled kernel's counter array
#: ("grid_points": the grid points marched, up to the first sign change in each chunk)
COUNT_KEYS = (
    "segments",
    "events",
    "root_calls",
    "root_evaluations",
    "extrema",
    "zeno",
    "grid_points",
    "dip_checks",
)


@dataclass
class RunLog:
    """Raw output of :func:`run`: samples (in one piece, :attr:`flat`; in blocks from
    :func:`run_reference`), events, segments and counts."""

    t_blocks: list[np.ndarray] = field(default_factory=list)
    z_blocks: list[np.ndarray] = field(default_factory=list)
    c_blocks: list[bool] = field(default_factory=list)  # contact flag per block
    #: a list (:func:`run_reference`) or the compiled run's arrays (:func:`run`)
    events: list[Event] | EventLog = field(default_factory=list)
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
    #: (t, z, contact) as :meth:`arrays` returns them, when the run wrote them in one
    #: piece (:func:`run`; the blocks are then empty)
    flat: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None
    #: (t0, t1, z0) as :meth:`segment_arrays` returns them, when the run wrote them as
    #: arrays (:func:`run`; the lists seg_t0, seg_t1 and seg_z0 are then empty)
    seg_flat: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None
    #: N, F_c at every sample (:func:`run` computes it with the samples; None: from z)
    fc: np.ndarray | None = None

    def add(self, t: np.ndarray, z: np.ndarray, contact: bool) -> None:
        if len(t):
            self.t_blocks.append(t)
            self.z_blocks.append(z)
            self.c_blocks.append(contact)

    def add_point(self, t: float, z: np.ndarray, contact: bool) -> None:
        self.add(np.array([t]), z[None, :].copy(), contact)

    def arrays(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(t, z, contact) of all samples, in time order (event instants twice)."""
        if self.flat is not None:
            return self.flat
        if not self.t_blocks:
            return np.zeros(0), np.zeros((0, NZ)), np.zeros(0, dtype=bool)
        sizes = [len(b) for b in self.t_blocks]
        return (
            np.concatenate(self.t_blocks),
            np.concatenate(self.z_blocks),
            np.repeat(np.array(self.c_blocks, dtype=bool), sizes),
        )

    def segment_arrays(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(t0, t1, z0) of the segments: start and end times, start states (n, NZ)."""
        if self.seg_flat is not None:
            return self.seg_flat
        return (
            np.array(self.seg_t0, dtype=float),
            np.array(self.seg_t1, dtype=float),
            np.array(self.seg_z0, dtype=float).reshape(-1, NZ),
        )

    def event_times(self, kind: str) -> np.ndarray:
        """s, the times of the events of ``kind``, in order."""
        if isinstance(self.events, EventLog):
            return self.events.times_of(kind)
        return np.array([e.time for e in self.events if e.kind == kind], dtype=float)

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


class _Tables:
    """The slot tables of :func:`.kernel.march` for one :class:`System` (filled lazily)."""

    def __init__(self, sys: System):
        n, s = sys.n_chunk, kernel.NMODES
        self.built = np.zeros(s, dtype=np.bool_)
        self.terms = np.zeros((s, 24, NZ, NZ))
        self.norm = np.zeros(s)
        self.scale = np.ones((s, NZ))
        self.h = np.ones(s)
        self.nterms = np.ones(s, dtype=np.int64)
        self.powers = np.zeros((s, n, NZ, NZ))
        self.taus = np.zeros((s, n))
        self.nrows = np.zeros(s, dtype=np.int64)
        self.rows = np.zeros((s, kernel.MMAX, NZ))
        self.drows = np.zeros((s, kernel.MMAX, NZ))
        self.kinds = np.zeros((s, kernel.MMAX), dtype=np.int64)
        self.nominal = np.zeros((s, kernel.MMAX))
        self.watch = np.zeros((s, kernel.MMAX), dtype=np.bool_)
        self.i_delta = np.full(s, -1, dtype=np.int64)
        self.i_force = np.full(s, -1, dtype=np.int64)
        #: the components a mode keeps constant (rows of its propagators that are rows
        #: of the identity: a zero row of Ã, as z[ONE] in every mode and ∫F_c off contact)
        self.fixed_rows = np.zeros((s, NZ), dtype=np.bool_)
        self.hold = np.vstack([sys.hold_row(False), sys.hold_row(True)])
        self.modes = [Modes(*kernel.mode_of_id(i)) for i in range(s)]

    def fill(self, sys: System, slot: int) -> None:
        d = sys.mode_data(self.modes[slot])
        m = len(d.kinds)
        # the series terms and the powers transposed, [j, k, r]: the march sums over k
        # with the rows r side by side
        self.terms[slot] = d.terms.transpose(0, 2, 1)
        self.norm[slot], self.scale[slot] = d.norm, d.scale
        self.h[slot], self.nterms[slot] = d.h, d.nterms
        self.powers[slot], self.taus[slot] = d.powers.transpose(0, 2, 1), d.taus
        self.nrows[slot] = m
        self.rows[slot, :m], self.drows[slot, :m] = d.rows, d.drows
        self.kinds[slot, :m] = [kernel.KIND_CODES[k] for k in d.kinds]
        self.nominal[slot, :m], self.watch[slot, :m] = d.nominal, d.is_watch
        self.i_delta[slot], self.i_force[slot] = d.i_delta, d.i_force
        # row r of every power is row r of the identity
        self.fixed_rows[slot] = (d.powers == np.eye(NZ)).all(axis=(0, 2))
        self.built[slot] = True


def _tables(sys: System) -> _Tables:
    tab = sys.__dict__.get("_kernel_tables")
    if tab is None:
        tab = _Tables(sys)
        sys.__dict__["_kernel_tables"] = tab
    return tab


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
    instants that get an exact sample (the start of the steady window).  The algorithm
    of :func:`run_reference` (the module docstring), compiled (:mod:`.kernel`): the same
    events, counters and samples, event times within the tolerance, states to rounding.
    ``progress`` is called with the simulated time every 256 segments and at the end.
    """
    tab = _tables(sys)
    forced = np.array([*sorted(t for t in forced_times if t0 < t < t_end), t_end], dtype=float)
    z = np.asarray(z0, dtype=float).copy()
    st_f = np.array([float(t0), -math.inf])
    st_i = np.zeros(6, dtype=np.int64)
    st_i[0] = kernel.mode_id(modes0.platform, modes0.object, modes0.contact)
    counts = np.zeros(len(COUNT_KEYS), dtype=np.int64)
    cap_s = 1024 + 2 * int(max(t_end - t0, 0.0) / sys.period * sys.steps_per_period)
    # about four events a period (platform stops and unsticks, contact on and off): the
    # event buffer grows (a rollback and re-run of one segment) only past that
    cap_e = 256 + 4 * int(max(t_end - t0, 0.0) / sys.period)
    # the samples: times, states (one row per component: each is contiguous), contact
    # flags and F_c
    out_t, out_z = np.empty(cap_s), np.empty((NZ, cap_s))
    out_c, out_f = np.empty(cap_s, dtype=np.bool_), np.empty(cap_s)
    seg = (np.empty(cap_e), np.empty(cap_e), np.empty(cap_e, dtype=np.int64), np.empty((cap_e, NZ)))
    ev = (
        np.empty(cap_e),
        np.empty(cap_e, dtype=np.int64),
        np.empty(cap_e, dtype=np.int64),
        np.empty(cap_e, dtype=np.int64),
    )
    out_t[0], out_z[:, 0], out_c[0] = t0, z, modes0.contact
    out_f[0] = sys.contact_force(z, modes0.contact)
    st_i[3] = 1
    budget = 256 if progress is not None else 2**62
    xtol = max(rtol, 1e-15) * sys.period
    while True:
        code = kernel.call_march(
            tab.built, tab.terms, tab.norm, tab.scale, tab.h, tab.nterms, tab.powers,
            tab.taus, tab.nrows, tab.rows, tab.drows, tab.kinds, tab.nominal, tab.watch,
            tab.i_delta, tab.i_force, tab.fixed_rows,
            tab.hold, sys.row_n, sys.row_phi, float(sys.mu_s), float(sys.fo), bool(sys.fixed),
            forced, xtol, 1e-9 * sys.period, zeno_events, max_events, budget,
            st_f, st_i, z, counts,
            out_t, out_z, out_c, out_f, *seg, *ev,
        )  # fmt: skip
        if code == kernel.NEED_MODE:
            tab.fill(sys, int(st_i[0]))
        elif code == kernel.FULL:
            if st_i[4] >= len(seg[0]) or st_i[5] >= len(ev[0]):
                seg = tuple(np.concatenate([a, np.empty_like(a)]) for a in seg)  # type: ignore[assignment]
                ev = tuple(np.concatenate([a, np.empty_like(a)]) for a in ev)  # type: ignore[assignment]
            else:  # the samples (a segment that overflowed is rolled back and re-run)
                out_t = np.concatenate([out_t, np.empty_like(out_t)])
                out_z = np.concatenate([out_z, np.empty_like(out_z)], axis=1)
                out_c = np.concatenate([out_c, np.empty_like(out_c)])
                out_f = np.concatenate([out_f, np.empty_like(out_f)])
        elif code == kernel.YIELD:
            assert progress is not None
            progress(float(st_f[0]))
        else:
            break
    if progress is not None:
        progress(float(st_f[0]))
    return _log_of(tab, code, st_f, st_i, z, counts, (out_t, out_z, out_c, out_f), seg, ev,
                   max_events, zeno_events, 1e-9 * sys.period)  # fmt: skip


def _log_of(
    tab: _Tables,
    code: int,
    st_f: np.ndarray,
    st_i: np.ndarray,
    z: np.ndarray,
    counts: np.ndarray,
    out: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray],
    seg: tuple[np.ndarray, ...],
    ev: tuple[np.ndarray, ...],
    max_events: int,
    zeno_events: int,
    zeno_dt: float,
) -> RunLog:
    """The :class:`RunLog` of a finished :func:`.kernel.march`."""
    log = RunLog()
    _, _, _, ns, nseg, nev = st_i.tolist()
    # in one piece: no blocks (RunLog.arrays returns these); z as (ns, NZ), its columns
    # contiguous
    log.flat = (out[0][:ns], out[1][:, :ns].T, out[2][:ns])
    log.fc = out[3][:ns]
    modes = tab.modes
    names = kernel.KIND_NAMES
    log.events = EventLog(ev[0][:nev], ev[1][:nev], ev[2][:nev], ev[3][:nev], names, modes)
    log.seg_flat = (seg[0][:nseg], seg[1][:nseg], seg[3][:nseg])
    log.seg_modes = list(map(modes.__getitem__, seg[2][:nseg].tolist()))
    log.counts = dict(zip(COUNT_KEYS, counts.tolist(), strict=True))
    t_now = st_f[0].item()
    m = modes[st_i[0].item()]
    last = names[ev[1][nev - 1].item()] if nev else ""
    if code == kernel.LIFTOFF:
        log.status = "liftoff"
        log.message = f"normal force N reached 0 at t = {t_now:.6g} s: lift-off, run stopped"
    elif code == kernel.ZENO:
        log.status = "zeno"
        log.message = (
            f"Zeno-like cascade: {zeno_events} consecutive events less than "
            f"{zeno_dt:.3g} s apart near t = {t_now:.6g} s (last: {last}); run stopped"
        )
    elif code == kernel.STALLED:
        log.status = "stalled"
        log.message = f"more than {max_events} events: run stopped at t = {t_now:.6g} s"
    log.t_final = t_now
    log.z_final = z
    log.modes_final = m
    return log


def run_reference(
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
    """:func:`run` in plain Python (numpy): the oracle of the compiled loop.

    ``rtol`` sets the event-time tolerance, xtol = rtol · T.  ``forced_times`` are
    instants that get an exact sample (the start of the steady window).
    """
    log = RunLog()
    events: list[Event] = []
    log.events = events
    for key in COUNT_KEYS:
        log.counts[key] = 0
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
        events.append(Event(t, kind, before, m))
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


def _start_signs(d: ModeData, z: np.ndarray) -> tuple[np.ndarray, np.ndarray, int]:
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


def _watch_sign(d: ModeData, i: int, z: np.ndarray) -> int:
    """:func:`_start_side` of watch ``i`` at z (the rounding tolerance of _start_signs)."""
    g0, dg0 = float(d.rows[i] @ z), float(d.drows[i] @ z)
    tol = 1e-10 * float(d.abs_both[i] @ np.abs(z)) + 1e-300  # rounding noise
    return _start_side(g0, dg0, tol)


def _advance(
    sys: System,
    d: ModeData,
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
            # the points up to the first sign change (those the compiled march computes)
            log.counts["grid_points"] += min(first + 1, npts)
        else:
            log.counts["grid_points"] += npts
        if na:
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
    d: ModeData,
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
