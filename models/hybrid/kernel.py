"""The compiled march of the hybrid engine: :func:`.engine.run`'s loop in numba.

One call of :func:`march` runs the event-driven integration of :mod:`.engine` — the
grid march on the cached propagator powers, the Hermite dip check, the root location
(series Horner or sub-stepped propagation, safeguarded Newton–bisection), the watches and
the mode transitions — on flat arrays, for as many segments as it can.  It returns to
Python when it needs the data of a mode not built yet (built by
:meth:`.modes.ModeData.build` and copied into the slot tables), when an output buffer
is full (the unfinished segment is rolled back and re-run after the buffers grow, so the
output does not depend on the buffer sizes), after ``seg_budget`` segments (for the
progress callback), or when the run ends.

The algorithm, its tolerances and its counters are those of the pure-Python
:func:`.engine.run_reference` step for step; the two differ only in the rounding of the
small matrix–vector products (a loop here, BLAS there), so event times agree to the
event tolerance and metrics to rounding.  Compiled once per machine (``cache=True``: the
machine code is kept in ``__pycache__``).  The helpers of the march are inlined into it
(``inline="always"``): a call of a compiled function takes a reference count of each
array argument (atomic operations that cost as much as the arithmetic of a grid step),
and the march's loops address rows by index, never through views, for the same reason.

The march is compiled with LLVM's SLP (straight-line) vectoriser on, and only the march
(:func:`call_march` turns it on for the first call, under numba's compiler lock): its
side-by-side sums (a grid point's eight state components and the sixteen g and g' of
its event rows, the series terms) are written as independent scalars for the pass to
pack into vector registers.  numba leaves the SLP pass off by default since numba PR
#8852 (miscompilations reported in LLVM's SLP pass); the compiled march is checked
against :func:`.engine.run_reference`, event by event and sample by sample, in
``tests/test_hybrid_kernel.py``.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any

import numpy as np
from numba import njit
from numba.core import config as _numba_config
from numba.core.compiler_lock import global_compiler_lock

__all__ = [
    "DONE",
    "FULL",
    "KIND_CODES",
    "KIND_NAMES",
    "LIFTOFF",
    "MMAX",
    "NEED_MODE",
    "NMODES",
    "STALLED",
    "YIELD",
    "ZENO",
    "call_march",
    "march",
    "mode_id",
    "mode_of_id",
    "tau_crossing",
]

NZ = 8
XM, VM, XO, VO = 0, 1, 2, 3
STICK, SLIP_P, SLIP_M, FIXED = 0, 1, -1, 2
MMAX = 8  # event rows per mode: at most 7 (lift-off, 2 platform, 1 object, 2 contact, 2 watches)
NMODES = 24  # (platform + 1) * 8 + (object + 1) * 2 + contact

KIND_NAMES = (
    "liftoff",
    "platform_unstick+",
    "platform_unstick-",
    "platform_stop",
    "object_stop",
    "object_unstick+",
    "contact_off",
    "delta_zero",
    "force_zero",
    "fc_extremum",
    "delta_extremum",
    "contact_on",
    "geometric_separation",
)
KIND_CODES = {k: i for i, k in enumerate(KIND_NAMES)}
_K_LIFTOFF, _K_UP, _K_UM, _K_PSTOP, _K_OSTOP, _K_OUP, _K_OFF, _K_DZ, _K_FZ = range(9)
_K_ON, _K_GEO = 11, 12

# return codes of march
DONE, NEED_MODE, FULL, LIFTOFF, ZENO, STALLED, YIELD = range(7)

# integer state slots
_S_MODE, _S_FPTR, _S_RECENT, _S_NSAMP, _S_NSEG, _S_NEV = range(6)
# counters (order of engine.COUNT_KEYS)
_C_SEG, _C_EV, _C_RC, _C_RE, _C_EXT, _C_ZENO, _C_GRID, _C_DIP = range(8)


def mode_id(platform: int, obj: int, contact: bool) -> int:
    """Slot of a mode in the tables: (platform + 1) · 8 + (object + 1) · 2 + contact."""
    return (platform + 1) * 8 + (obj + 1) * 2 + int(contact)


def mode_of_id(i: int) -> tuple[int, int, bool]:
    """(platform, object, contact) of a slot (inverse of :func:`mode_id`)."""
    return i // 8 - 1, (i % 8) // 2 - 1, bool(i % 2)


@njit(cache=True, inline="always")
def _series_product(terms, j, v, w):
    """w = (B^j/j!) v, ``terms`` stored transposed ([j, k, r], :class:`.engine._Tables`):
    eight independent sums side by side, each over k in order as a dot product would."""
    s0 = s1 = s2 = s3 = s4 = s5 = s6 = s7 = 0.0
    for k in range(NZ):
        vk = v[k]
        s0 += terms[j, k, 0] * vk
        s1 += terms[j, k, 1] * vk
        s2 += terms[j, k, 2] * vk
        s3 += terms[j, k, 3] * vk
        s4 += terms[j, k, 4] * vk
        s5 += terms[j, k, 5] * vk
        s6 += terms[j, k, 6] * vk
        s7 += terms[j, k, 7] * vk
    w[0] = s0
    w[1] = s1
    w[2] = s2
    w[3] = s3
    w[4] = s4
    w[5] = s5
    w[6] = s6
    w[7] = s7


@njit(cache=True)
def _prop(terms, norm, scale, z, tau_max, tau, out):
    """out = exp(Ã τ) z by the Taylor series of :class:`.propagator.Propagator`
    (one series interval when ‖B‖τ_max <= 0.5, else equal sub-steps); ``terms``
    transposed, [j, k, r]."""
    nt = terms.shape[0]
    v = np.empty(NZ)
    for k in range(NZ):
        v[k] = z[k] / scale[k]
    nsub = max(1, math.ceil(norm * tau_max / 0.5))
    n = 1 if nsub == 1 else max(1, math.ceil(norm * tau / 0.5))
    ts = tau / n
    w = np.empty(NZ)
    acc = np.empty(NZ)
    for _ in range(n):
        # Horner over the terms: Σ_j ts^j (B^j/j!) v
        for r in range(NZ):
            acc[r] = 0.0
        for j in range(nt - 1, -1, -1):
            _series_product(terms, j, v, w)
            for r in range(NZ):
                acc[r] = acc[r] * ts + w[r]
        for r in range(NZ):
            v[r] = acc[r]
    for k in range(NZ):
        out[k] = v[k] * scale[k]


@njit(cache=True, inline="always")
def _dot(row, z):
    s = 0.0
    for k in range(NZ):
        s += row[k] * z[k]
    return s


@njit(cache=True, inline="always")
def _rdot(m, i, z):
    """m[i]·z (a row by index: no view)."""
    s = 0.0
    for k in range(NZ):
        s += m[i, k] * z[k]
    return s


@njit(cache=True, inline="always")
def _absdot(row, z):
    s = 0.0
    for k in range(NZ):
        s += abs(row[k]) * abs(z[k])
    return s


@njit(cache=True, inline="always")
def _start_side(g0, dg0, tol):
    v = dg0 if abs(g0) <= tol else g0
    return float((v > 0) - (v < 0))


@njit(cache=True, inline="always")
def _geval(tau, series, coef, a, nt, terms, norm, scale, zl, tau_max, rw, drw, i, s, zt):
    """(g, g') at τ: Horner on the coefficients coef[a], coef[MMAX + a] (``series``) or
    the exact propagation and the rows rw[i], drw[i] (arrays and indices, no views: a
    view costs two atomic reference counts)."""
    if series:
        g = 0.0
        dg = 0.0
        for j in range(nt):
            g = g * tau + coef[a, j]
            dg = dg * tau + coef[MMAX + a, j]
        return g, dg
    _prop(terms, norm, scale, zl, tau_max, tau, zt)
    return _rdot(rw, i, zt) * s, _rdot(drw, i, zt) * s


@njit(cache=True, inline="always")
def _bracket_root(series, coef, a, nt, terms, norm, scale, zl, tau_max, rw, drw, i, s,
                  dg_left, g_left, hi, has_ghi, g_hi, xtol, counts, zt):  # fmt: skip
    """engine._bracket_root followed by engine._rtsafe (same steps and counters)."""
    lo, flo = 0.0, g_left
    if flo <= 0.0:
        if dg_left <= 0.0:
            return 0.0
        tau = hi
        found = False
        for _ in range(60):
            tau *= 0.5
            v, _d = _geval(
                tau, series, coef, a, nt, terms, norm, scale, zl, tau_max, rw, drw, i, s, zt
            )
            if v > 0:
                lo, flo = tau, v
                found = True
                break
        if not found:
            return 0.0
    if has_ghi:
        fhi = g_hi
    else:
        fhi, _d = _geval(
            hi, series, coef, a, nt, terms, norm, scale, zl, tau_max, rw, drw, i, s, zt
        )
    if fhi > 0:
        return hi
    if not hi - lo > xtol:
        return hi
    # rtsafe
    counts[_C_RC] += 1
    x = lo - flo * (hi - lo) / (fhi - flo)
    for _ in range(200):
        if not lo < x < hi:
            x = 0.5 * (lo + hi)
        g, dg = _geval(x, series, coef, a, nt, terms, norm, scale, zl, tau_max, rw, drw, i, s, zt)
        counts[_C_RE] += 1
        if g > 0:
            lo = x
        else:
            hi = x
        if hi - lo <= xtol:
            break
        xn = x - g / dg if dg != 0.0 else 0.5 * (lo + hi)
        if not lo < xn < hi:
            xn = 0.5 * (lo + hi)
        if abs(xn - x) < 0.5 * xtol:
            xn = min(x + 0.5 * xtol, hi) if g > 0 else max(x - 0.5 * xtol, lo)
            if xn == lo or xn == hi:
                break
        x = xn
    return hi


@njit(cache=True, inline="always")
def _z_coefs(terms, scale, z, nt, cz, v, w):
    """cz[j] = the coefficient of τ^(nt−1−j) of z(τ) = Σ τ^i (D B^i/i! D⁻¹) z (highest
    first); ``v`` and ``w`` work arrays of NZ (the march's: no allocation per root)."""
    for k in range(NZ):
        v[k] = z[k] / scale[k]
    for jt in range(nt):
        _series_product(terms, nt - 1 - jt, v, w)
        for r in range(NZ):
            cz[jt, r] = w[r] * scale[r]


@njit(cache=True, inline="always")
def _z_at(cz, nt, tau, out):
    """out = z(τ) from the coefficients of :func:`_z_coefs` (Horner)."""
    for r in range(NZ):
        acc = 0.0
        for jt in range(nt):
            acc = acc * tau + cz[jt, r]
        out[r] = acc


@njit(cache=True, inline="always")
def _row_coefs(cz, nt, rw, drw, i, s, coef, a):
    """Coefficients (highest power first) of s·rw[i]·z(τ) and s·drw[i]·z(τ), into
    coef[a] and coef[MMAX + a]."""
    for jt in range(nt):
        sg = 0.0
        sd = 0.0
        for r in range(NZ):
            sg += cz[jt, r] * rw[i, r]
            sd += cz[jt, r] * drw[i, r]
        coef[a, jt] = sg * s
        coef[MMAX + a, jt] = sd * s


@njit(cache=True, inline="always")
def _row_values(rw, drw, m, z, rv):
    """rv[:, i] = (rw[i]·z, drw[i]·z, |rw[i]|·|z|, |drw[i]|·|z|) for the rows i < m."""
    for i in range(m):
        g = 0.0
        dg = 0.0
        ag = 0.0
        adg = 0.0
        for k in range(NZ):
            g += rw[i, k] * z[k]
            dg += drw[i, k] * z[k]
            ag += abs(rw[i, k]) * abs(z[k])
            adg += abs(drw[i, k]) * abs(z[k])
        rv[0, i] = g
        rv[1, i] = dg
        rv[2, i] = ag
        rv[3, i] = adg


@njit(cache=True, inline="always")
def _signed_rows(rw, drw, sgn, aidx, na, art):
    """art[:, a] = sgn·row, art[:, MMAX + a] = sgn·drow of the active rows a < na and
    zero columns past them (the sign is ±1: the products over z round as the unsigned
    ones, negated), stored transposed, [k, column], for the march's sixteen side-by-side
    sums."""
    for k in range(NZ):
        for a in range(2 * MMAX):
            art[k, a] = 0.0
    for a in range(na):
        i = aidx[a]
        for k in range(NZ):
            art[k, a] = rw[i, k] * sgn[i]
            art[k, MMAX + a] = drw[i, k] * sgn[i]


@njit(cache=True, inline="always")
def _emit_rows(out_t, out_z, out_c, out_f, ns, t0, tbuf, buf, j0, j1, contact, row_phi):
    """:func:`_emit` of the states buf[j] at t0 + tbuf[j], j0 <= j < j1, from sample
    ``ns`` on; returns the next sample index.  A chunk in one call: the array arguments'
    reference counts (atomic) are taken once per chunk, not per sample."""
    for j in range(j0, j1):
        out_t[ns] = t0 + tbuf[j]
        for k in range(NZ):
            out_z[k, ns] = buf[j, k]
        out_c[ns] = contact
        fc = 0.0
        if contact:
            fc = _rdot(buf, j, row_phi)
            if fc < 0.0:
                fc = 0.0
        out_f[ns] = fc
        ns += 1
    return ns


@njit(cache=True, inline="always")
def _emit(out_t, out_z, out_c, out_f, ns, t, z, contact, row_phi):
    """Sample ``ns``: time, state (out_z is (NZ, capacity): one row per component),
    contact flag and F_c = max(kδ + bδ̇, 0) in contact, else 0 (N)."""
    out_t[ns] = t
    for k in range(NZ):
        out_z[k, ns] = z[k]
    out_c[ns] = contact
    fc = 0.0
    if contact:
        fc = _dot(row_phi, z)
        if fc < 0.0:
            fc = 0.0
    out_f[ns] = fc


@njit(cache=True, inline="always")
def _hermite_min(g0, g1, d0, d1):
    a = 2 * g0 - 2 * g1 + d0 + d1
    b = -3 * g0 + 3 * g1 - 2 * d0 - d1
    nr = 0
    r0 = r1 = 0.0
    if abs(a) > 1e-300:
        disc = b * b - 3 * a * d0
        if disc >= 0:
            sq = math.sqrt(disc)
            r0, r1, nr = (-b + sq) / (3 * a), (-b - sq) / (3 * a), 2
    elif abs(b) > 1e-300:
        r0, nr = -d0 / (2 * b), 1
    best_r, best_v = 0.5, math.inf
    for q in range(nr):
        r = r0 if q == 0 else r1
        if 0 < r < 1:
            v = ((a * r + b) * r + d0) * r + g0
            if v < best_v:
                best_r, best_v = r, v
    return best_r, best_v


@njit(cache=True, inline="always")
def _rest_platform(z, c, hold, row_n, mu_s):
    r = _dot(hold[1 if c else 0], z)
    n = _dot(row_n, z)
    lim = mu_s * n
    if abs(r) <= lim * (1.0 + 1e-12):
        return STICK
    return SLIP_P if r > 0 else SLIP_M


@njit(cache=True, inline="always")
def _rest_object(z, c, row_phi, fo, fixed):
    if fixed:
        return FIXED
    fc = _dot(row_phi, z) if c else 0.0
    if abs(fc) <= fo * (1.0 + 1e-12):
        return STICK
    return SLIP_P if fc > 0 else SLIP_M


@njit(cache=True)
def march(
    # mode tables (slot-indexed)
    built, terms, norm, scale, hstep, nterms, powers, taus, nrows, rows, drows, kinds,
    nominal, watch, i_delta, i_force, fixed_rows,
    # system
    hold, row_n, row_phi, mu_s, fo, fixed,
    # run parameters
    forced, xtol, zeno_dt, zeno_events, max_events, seg_budget,
    # state (updated in place)
    st_f, st_i, z, counts,
    # outputs
    out_t, out_z, out_c, out_f, seg_t0, seg_t1, seg_mode, seg_z0, ev_t, ev_kind, ev_before,
    ev_after,
):  # fmt: skip
    """Advance the run of :func:`.engine.run` in place; returns a code (module docstring).

    ``st_f`` = [t, t of the last event], ``st_i`` = [mode slot, forced-time index,
    consecutive short events, samples, segments, events written]; ``z`` the state.
    """
    n = powers.shape[1]
    nf = forced.shape[0]
    t_end = forced[nf - 1]
    cap_s = out_t.shape[0]
    zbuf = np.empty((n + 2, NZ))
    tbuf = np.empty(n + 2)
    gb = np.empty((n + 2, MMAX))
    dgb = np.empty((n + 2, MMAX))
    art = np.zeros((NZ, 2 * MMAX))  # the active rows and their derivatives, signed
    rv = np.empty((4, MMAX))  # rows at a state: g, g', |row|·|z|, |drow|·|z|
    wrong = np.zeros((n + 1, MMAX), dtype=np.bool_)
    rend = np.full((n + 1, MMAX), -1.0)
    zt = np.empty(NZ)
    ze = np.empty(NZ)
    zl = np.empty(NZ)
    zz = np.empty(NZ)
    zw = np.empty(NZ)  # work arrays of _z_coefs
    zw2 = np.empty(NZ)
    fidx = np.empty(NZ, dtype=np.int64)
    sgn = np.empty(MMAX)
    active = np.zeros(MMAX, dtype=np.bool_)
    aidx = np.empty(MMAX, dtype=np.int64)
    coef = np.empty((2 * MMAX, 24))
    cz = np.empty((24, NZ))
    counts0 = counts.copy()
    done_segs = 0
    while st_f[0] < t_end:
        if done_segs >= seg_budget:
            return YIELD
        mid = st_i[_S_MODE]
        if not built[mid]:
            return NEED_MODE
        if st_i[_S_NSEG] >= seg_t0.shape[0] or st_i[_S_NEV] >= ev_t.shape[0]:
            return FULL
        if st_i[_S_NSAMP] + 4 > cap_s:
            return FULL
        t = st_f[0]
        p = mid // 8 - 1
        q = (mid % 8) // 2 - 1
        contact = (mid % 2) == 1
        # snapshot for a rollback on a full buffer
        for k in range(counts.shape[0]):
            counts0[k] = counts[k]
        nsamp0 = st_i[_S_NSAMP]
        counts[_C_SEG] += 1
        iseg = st_i[_S_NSEG]
        seg_t0[iseg] = t
        seg_mode[iseg] = mid
        for k in range(NZ):
            seg_z0[iseg, k] = z[k]
        while forced[st_i[_S_FPTR]] <= t and st_i[_S_FPTR] < nf - 1:
            st_i[_S_FPTR] += 1
        t_stop = forced[st_i[_S_FPTR]]
        trm, nrm, sc, h = terms[mid], norm[mid], scale[mid], hstep[mid]
        m = nrows[mid]
        rw, drw = rows[mid], drows[mid]
        # -- start signs (engine._start_signs)
        for i in range(m):
            sgn[i] = nominal[mid, i]
            active[i] = True
        # every row's g, g' and rounding scales at z in one call (array arguments are
        # reference-counted per call)
        _row_values(rw, drw, m, z, rv)
        for i in range(m):
            g0 = rv[0, i]
            dg0 = rv[1, i]
            tol = 1e-10 * rv[2, i] + 1e-300
            if watch[mid, i]:
                sgn[i] = _start_side(g0, dg0, tol)
                active[i] = sgn[i] != 0
                continue
            if i == i_delta[mid]:
                apart = g0 > tol
                sgn[i] = 1.0 if apart else -1.0
                active[i_force[mid]] = apart
        immediate = -1
        for i in range(m):
            if active[i] and not watch[mid, i]:
                v0 = rv[0, i]
                dv0 = rv[1, i]
                tol = 1e-10 * rv[2, i] + 1e-300
                dtol = 1e-10 * rv[3, i] + 1e-300
                g0, dg0 = v0 * sgn[i], dv0 * sgn[i]
                near = abs(v0) <= tol
                if g0 < -tol or (near and dg0 < -dtol):
                    immediate = i
                    break
        stick_p = p == STICK
        rest_o = q == STICK or q == FIXED
        nfix = 0  # the mode's constant rows (zero rows of Ã), listed once per segment
        for r in range(NZ):
            if fixed_rows[mid, r]:
                fidx[nfix] = r
                nfix += 1
        ns = st_i[_S_NSAMP]
        overflow = False
        if immediate >= 0:
            idx = immediate
            t_ev = t
            for k in range(NZ):
                ze[k] = z[k]
        else:
            # -- the march (engine._advance)
            na = 0
            for i in range(m):
                if active[i]:
                    aidx[na] = i
                    na += 1
            tc = t
            for k in range(NZ):
                zz[k] = z[k]  # zc
            _signed_rows(rw, drw, sgn, aidx, na, art)
            for a in range(na):
                i = aidx[a]
                gb[0, a] = rv[0, i] * sgn[i]  # zz = z
                dgb[0, a] = rv[1, i] * sgn[i]
            tbuf[0] = 0.0
            idx = -1
            t_ev = t_stop
            while True:
                remaining = t_stop - tc
                nfull = min(n, int(remaining / h))
                for k in range(NZ):
                    zbuf[0, k] = zz[k]
                partial = False  # the chunk ends with a partial step to t_stop
                if nfull >= 1:
                    npts = nfull
                    if nfull < n and remaining - nfull * h > 1e-13 * h:
                        npts += 1
                        partial = True
                else:
                    npts = 1
                    partial = True
                if ns + npts + 2 > cap_s:
                    overflow = True
                    break
                # the chunk's points one by one (each from the chunk's left end: the same
                # products as all at once), up to the first with an event function on
                # the wrong side: the points past it are never read
                located = False
                first = npts
                # g' turning from below 0 to above over an interval (a dip candidate),
                # tested point by point on the sums (the previous point's in p0..p7;
                # a column past na is zero at the new point, never above)
                turning = False
                p0, p1, p2, p3 = dgb[0, 0], dgb[0, 1], dgb[0, 2], dgb[0, 3]
                p4, p5, p6, p7 = dgb[0, 4], dgb[0, 5], dgb[0, 6], dgb[0, 7]
                for j in range(1, npts + 1):
                    if partial and j == npts:
                        _prop(trm, nrm, sc, zz, remaining, remaining, zt)
                        for k in range(NZ):
                            zbuf[j, k] = zt[k]
                        tbuf[j] = remaining
                    else:
                        # z = P_j zz as eight independent sums side by side (powers is
                        # stored [j, k, r]), each summed over k in order as a dot product
                        # would; the rows the mode keeps constant are overwritten below
                        s0 = s1 = s2 = s3 = s4 = s5 = s6 = s7 = 0.0
                        for k in range(NZ):
                            zk = zz[k]
                            s0 += powers[mid, j - 1, k, 0] * zk
                            s1 += powers[mid, j - 1, k, 1] * zk
                            s2 += powers[mid, j - 1, k, 2] * zk
                            s3 += powers[mid, j - 1, k, 3] * zk
                            s4 += powers[mid, j - 1, k, 4] * zk
                            s5 += powers[mid, j - 1, k, 5] * zk
                            s6 += powers[mid, j - 1, k, 6] * zk
                            s7 += powers[mid, j - 1, k, 7] * zk
                        zbuf[j, 0] = s0
                        zbuf[j, 1] = s1
                        zbuf[j, 2] = s2
                        zbuf[j, 3] = s3
                        zbuf[j, 4] = s4
                        zbuf[j, 5] = s5
                        zbuf[j, 6] = s6
                        zbuf[j, 7] = s7
                        tbuf[j] = taus[mid, j - 1]
                    if not (partial and j == npts):
                        for f in range(nfix):
                            r = fidx[f]
                            zbuf[j, r] = zz[r]
                    if stick_p:
                        zbuf[j, XM] = zz[XM]
                        zbuf[j, VM] = 0.0
                    if rest_o:
                        zbuf[j, XO] = zz[XO]
                        zbuf[j, VO] = 0.0
                    # every row's g and g' as sixteen independent sums (the active
                    # rows' columns, zero past na), each over k in order as a dot
                    # product would
                    g0 = g1 = g2 = g3 = g4 = g5 = g6 = g7 = 0.0
                    d0 = d1 = d2 = d3 = d4 = d5 = d6 = d7 = 0.0
                    for k in range(NZ):
                        zk = zbuf[j, k]
                        g0 += art[k, 0] * zk
                        g1 += art[k, 1] * zk
                        g2 += art[k, 2] * zk
                        g3 += art[k, 3] * zk
                        g4 += art[k, 4] * zk
                        g5 += art[k, 5] * zk
                        g6 += art[k, 6] * zk
                        g7 += art[k, 7] * zk
                        d0 += art[k, 8] * zk
                        d1 += art[k, 9] * zk
                        d2 += art[k, 10] * zk
                        d3 += art[k, 11] * zk
                        d4 += art[k, 12] * zk
                        d5 += art[k, 13] * zk
                        d6 += art[k, 14] * zk
                        d7 += art[k, 15] * zk
                    gb[j, 0] = g0
                    gb[j, 1] = g1
                    gb[j, 2] = g2
                    gb[j, 3] = g3
                    gb[j, 4] = g4
                    gb[j, 5] = g5
                    gb[j, 6] = g6
                    gb[j, 7] = g7
                    dgb[j, 0] = d0
                    dgb[j, 1] = d1
                    dgb[j, 2] = d2
                    dgb[j, 3] = d3
                    dgb[j, 4] = d4
                    dgb[j, 5] = d5
                    dgb[j, 6] = d6
                    dgb[j, 7] = d7
                    # a row on the wrong side (the columns past na are zero, never
                    # below): tested on the sums themselves, not re-read from gb
                    if first == npts and (
                        g0 < 0 or g1 < 0 or g2 < 0 or g3 < 0 or g4 < 0 or g5 < 0 or g6 < 0 or g7 < 0
                    ):
                        first = j - 1
                    if (
                        (p0 < 0 and d0 > 0)
                        or (p1 < 0 and d1 > 0)
                        or (p2 < 0 and d2 > 0)
                        or (p3 < 0 and d3 > 0)
                        or (p4 < 0 and d4 > 0)
                        or (p5 < 0 and d5 > 0)
                        or (p6 < 0 and d6 > 0)
                        or (p7 < 0 and d7 > 0)
                    ):
                        turning = True
                    p0, p1, p2, p3, p4, p5, p6, p7 = d0, d1, d2, d3, d4, d5, d6, d7
                    if first < npts:
                        npts = j  # = first + 1
                        break
                counts[_C_GRID] += npts
                if na:
                    hit = first < npts
                    if hit or turning:
                        anydip = False
                        for j in range(npts):
                            for a in range(na):
                                wrong[j, a] = gb[j + 1, a] < 0
                                rend[j, a] = -1.0
                        if turning:
                            for j in range(min(first + 1, npts)):
                                for a in range(na):
                                    gl, gr = gb[j, a], gb[j + 1, a]
                                    dl, dr = dgb[j, a], dgb[j + 1, a]
                                    if dl < 0 and dr > 0 and gl > 0 and not wrong[j, a]:
                                        hh = tbuf[j + 1] - tbuf[j]
                                        sm, pm = _hermite_min(gl, gr, dl * hh, dr * hh)
                                        if pm < 0.25 * min(gl, gr):
                                            counts[_C_DIP] += 1
                                            _prop(trm, nrm, sc, zbuf[j], sm * hh, sm * hh, zt)
                                            i = aidx[a]
                                            if _rdot(rw, i, zt) * sgn[i] <= 0:
                                                wrong[j, a] = True
                                                rend[j, a] = sm * hh
                                                anydip = True
                                                hit = True
                        if hit:
                            jj = first
                            if anydip:
                                jj = -1
                                for j in range(npts):
                                    for a in range(na):
                                        if wrong[j, a] and jj < 0:
                                            jj = j
                            for k in range(NZ):
                                zl[k] = zbuf[jj, k]
                            span = tbuf[jj + 1] - tbuf[jj]
                            series = max(1, math.ceil(nrm * span / 0.5)) == 1
                            nt = nterms[mid]
                            if series:
                                # Taylor coefficients of z over the interval, then of g and
                                # g' for the functions on the wrong side (those located)
                                _z_coefs(trm, sc, zl, nt, cz, zw, zw2)
                                for a in range(na):
                                    if wrong[jj, a]:
                                        i = aidx[a]
                                        _row_coefs(cz, nt, rw, drw, i, sgn[i], coef, a)
                            best_tau, best_a = math.inf, -1
                            for a in range(na):
                                if not wrong[jj, a]:
                                    continue
                                i = aidx[a]
                                dip = rend[jj, a] >= 0
                                hi = rend[jj, a] if dip else span
                                if series:
                                    tau_e = _bracket_root(
                                        True, coef, a, nt, trm, nrm, sc, zl,
                                        hi, rw, drw, i, sgn[i], coef[MMAX + a, nt - 1],
                                        gb[jj, a], hi, not dip, gb[jj + 1, a], xtol, counts, zt,
                                    )  # fmt: skip
                                else:
                                    # engine._locate: a fresh propagation over [0, hi]
                                    sub = max(1, math.ceil(nrm * hi / 0.5)) == 1
                                    if sub:
                                        _z_coefs(trm, sc, zl, nt, cz, zw, zw2)
                                        _row_coefs(cz, nt, rw, drw, i, sgn[i], coef, a)
                                        dgl = coef[MMAX + a, nt - 1]
                                    else:
                                        dgl = _rdot(drw, i, zl) * sgn[i]
                                    tau_e = _bracket_root(
                                        sub, coef, a, nt, trm, nrm, sc, zl,
                                        hi, rw, drw, i, sgn[i], dgl,
                                        gb[jj, a], hi, False, 0.0, xtol, counts, zt,
                                    )  # fmt: skip
                                if tau_e < best_tau:
                                    best_tau, best_a = tau_e, a
                            # samples before the interval
                            ns = _emit_rows(
                                out_t, out_z, out_c, out_f, ns, tc, tbuf, zbuf, 1, jj + 1,
                                contact, row_phi,
                            )  # fmt: skip
                            if series:  # Horner on the interval's coefficients of z
                                _z_at(cz, nt, best_tau, ze)
                            else:
                                _prop(trm, nrm, sc, zl, span, best_tau, ze)
                            if stick_p:
                                ze[XM] = zz[XM]
                                ze[VM] = 0.0
                            if rest_o:
                                ze[XO] = zz[XO]
                                ze[VO] = 0.0
                            i = aidx[best_a]
                            t_ev = tc + tbuf[jj] + best_tau
                            if not watch[mid, i]:
                                idx = i
                                located = True
                            else:
                                # an extremum of F_c or δ: sample it, march on in this mode
                                counts[_C_EXT] += 1
                                _emit(out_t, out_z, out_c, out_f, ns, t_ev, ze, contact, row_phi)
                                ns += 1
                                _row_values(rw, drw, m, ze, rv)
                                g0 = rv[0, i]
                                dg0 = rv[1, i]
                                tol = 1e-10 * rv[2, i] + 1e-300
                                sgn[i] = _start_side(g0, dg0, tol)
                                active[i] = sgn[i] != 0
                                na = 0
                                for i2 in range(m):
                                    if active[i2]:
                                        aidx[na] = i2
                                        na += 1
                                tc = t_ev
                                for k in range(NZ):
                                    zz[k] = ze[k]
                                _signed_rows(rw, drw, sgn, aidx, na, art)
                                for a in range(na):
                                    i2 = aidx[a]
                                    gb[0, a] = rv[0, i2] * sgn[i2]  # zz = ze
                                    dgb[0, a] = rv[1, i2] * sgn[i2]
                                continue
                    if located:
                        break
                    for a in range(na):
                        gb[0, a] = gb[npts, a]
                        dgb[0, a] = dgb[npts, a]
                if tc + tbuf[npts] >= t_stop - 1e-13 * h:
                    ns = _emit_rows(
                        out_t, out_z, out_c, out_f, ns, tc, tbuf, zbuf, 1, npts, contact, row_phi
                    )
                    for k in range(NZ):
                        ze[k] = zbuf[npts, k]
                    t_ev = t_stop
                    idx = -1
                    break
                ns = _emit_rows(
                    out_t, out_z, out_c, out_f, ns, tc, tbuf, zbuf, 1, npts + 1, contact, row_phi
                )
                tc = tc + tbuf[npts]
                for k in range(NZ):
                    zz[k] = zbuf[npts, k]
            if overflow:
                for k in range(counts.shape[0]):
                    counts[k] = counts0[k]
                st_i[_S_NSAMP] = nsamp0
                return FULL
        # -- the segment's end (engine.run)
        seg_t1[iseg] = t_ev
        st_i[_S_NSEG] += 1
        done_segs += 1
        st_f[0] = t_ev
        for k in range(NZ):
            z[k] = ze[k]
        _emit(out_t, out_z, out_c, out_f, ns, t_ev, z, contact, row_phi)
        ns += 1
        st_i[_S_NSAMP] = ns
        if idx < 0:
            continue
        kind = kinds[mid, idx]
        sign = sgn[idx]
        # -- transition (engine._transition)
        p2, q2, c2 = p, q, contact
        if kind == _K_LIFTOFF:
            pass
        elif kind == _K_PSTOP:
            z[VM] = 0.0
            p2 = _rest_platform(z, contact, hold, row_n, mu_s)
            if p2 == p:
                p2 = STICK
        elif kind == _K_UP:
            p2 = SLIP_P
        elif kind == _K_UM:
            p2 = SLIP_M
        elif kind == _K_OSTOP:
            z[VO] = 0.0
            q2 = _rest_object(z, contact, row_phi, fo, fixed)
            if q2 == q:
                q2 = STICK
        elif kind == _K_OUP:
            q2 = SLIP_P
        elif kind == _K_OFF:
            c2 = False
        elif kind == _K_DZ:
            if sign < 0:
                c2 = True
                kind = _K_ON
            else:
                kind = _K_GEO
        elif kind == _K_FZ:
            c2 = True
            kind = _K_ON
        if kind != _K_LIFTOFF:
            if c2 != contact:
                if p2 == STICK:
                    p2 = _rest_platform(z, c2, hold, row_n, mu_s)
                if q2 == STICK:
                    q2 = _rest_object(z, c2, row_phi, fo, fixed)
            if p2 == STICK:
                z[VM] = 0.0
            if q2 == STICK or q2 == FIXED:
                z[VO] = 0.0
        new = (p2 + 1) * 8 + (q2 + 1) * 2 + (1 if c2 else 0)
        iev = st_i[_S_NEV]
        ev_t[iev] = t_ev
        ev_kind[iev] = kind
        ev_before[iev] = mid
        ev_after[iev] = new
        st_i[_S_NEV] += 1
        counts[_C_EV] += 1
        st_i[_S_MODE] = new
        if kind == _K_LIFTOFF:
            return LIFTOFF
        _emit(out_t, out_z, out_c, out_f, ns, t_ev, z, c2, row_phi)
        ns += 1
        st_i[_S_NSAMP] = ns
        if t_ev - st_f[1] < zeno_dt:
            st_i[_S_RECENT] += 1
            if st_i[_S_RECENT] >= zeno_events:
                counts[_C_ZENO] += 1
                st_f[1] = t_ev
                return ZENO
        else:
            st_i[_S_RECENT] = 0
        st_f[1] = t_ev
        if counts[_C_EV] >= max_events:
            return STALLED
    return DONE


@contextmanager
def _slp_vectorised() -> Iterator[None]:
    """numba compiles with LLVM's SLP vectoriser on inside this block (the module
    docstring); the compiler lock keeps any other thread's compilation out of it."""
    with global_compiler_lock:
        # numba's configuration attributes are set at run time (getattr: an older or
        # newer numba without the switch compiles as it would anyway)
        before = getattr(_numba_config, "SLP_VECTORIZE", None)
        if before is None:
            yield
            return
        setattr(_numba_config, "SLP_VECTORIZE", 1)  # noqa: B010
        try:
            yield
        finally:
            setattr(_numba_config, "SLP_VECTORIZE", before)  # noqa: B010


def call_march(*args: Any) -> int:
    """:func:`march` (its arguments as they are); the first call of a process compiles
    it, or loads it from numba's cache, with the SLP vectoriser on.  (The dispatcher's
    ``overloads`` dict tells whether it has been compiled: ``signatures`` rebuilds a list
    of types at every read, tens of µs.)"""
    if not march.overloads:
        with _slp_vectorised():
            return int(march(*args))
    return int(march(*args))


# -- post-processing: the time constant's window scan ------------------------------------
@njit(cache=True)
def _hermite_integral(t, ifc, fc, j, when):
    """∫F_c dt at ``when`` in the sample interval [t_j, t_j+1] (cubic Hermite, I' = F_c):
    :func:`.steady.integral_at` once the interval is known."""
    t0, t1 = t[j], t[j + 1]
    if t1 <= t0 or when <= t0:
        return ifc[j]
    if when >= t1:
        return ifc[j + 1]
    h = t1 - t0
    s = (when - t0) / h
    s2 = s * s
    s3 = s2 * s
    return (
        (2 * s3 - 3 * s2 + 1) * ifc[j]
        + (s3 - 2 * s2 + s) * (fc[j] * h)
        + (-2 * s3 + 3 * s2) * ifc[j + 1]
        + (s3 - s2) * (fc[j + 1] * h)
    )


@njit(cache=True)
def _interval(t, when):
    """The sample interval of ``when``: searchsorted(side="right") − 1, clipped."""
    j = np.searchsorted(t, when, side="right") - 1
    return min(max(j, 0), t.shape[0] - 2)


@njit(cache=True)
def _centred_mean(t, ifc, fc, tt, half, period):
    hi = _hermite_integral(t, ifc, fc, _interval(t, tt + half), tt + half)
    lo = 0.0
    if tt - half > t[0]:
        lo = _hermite_integral(t, ifc, fc, _interval(t, tt - half), tt - half)
    return (hi - lo) / period


@njit(cache=True)
def tau_crossing(t, ifc, fc, first, target, period):
    """The first time ≥ ``first`` at which the centred one-period mean of F_c reaches
    ``target`` (s; NaN if it never does before t_end − T/2): the scan on the sample
    times of :func:`.steady.time_constant_reference` stopped at the first sample above,
    then its bisection.  The two window edges walk forward with the scan (no search per
    sample), so the cost is that of the samples up to the crossing."""
    n = t.shape[0]
    half = 0.5 * period
    t_last = t[n - 1] - half
    j_hi = 0
    j_lo = 0
    prev = math.nan
    for i in range(n):
        ts = t[i]
        if ts < first:
            continue
        if ts > t_last:
            return math.nan
        w = ts + half
        while j_hi + 1 < n and t[j_hi + 1] <= w:
            j_hi += 1
        hi = _hermite_integral(t, ifc, fc, min(j_hi, n - 2), w)
        lo = 0.0
        if ts - half > t[0]:
            w = ts - half
            while j_lo + 1 < n and t[j_lo + 1] <= w:
                j_lo += 1
            lo = _hermite_integral(t, ifc, fc, min(j_lo, n - 2), w)
        if (hi - lo) / period >= target:
            if math.isnan(prev):
                return ts
            a, b = prev, ts
            for _ in range(60):
                mid = 0.5 * (a + b)
                if _centred_mean(t, ifc, fc, mid, half, period) >= target:
                    b = mid
                else:
                    a = mid
                if b - a < 1e-12 * period:
                    break
            return b
        prev = ts
    return math.nan
