"""A measured force trace: its invariants, its own noise and contact onset, and whether it
can be what a case describes (docs/model.md §11).

Everything here is model-free: it looks at the trace alone (and at the case only for its
period and blocking force), so that :func:`~centripush.problems.identification.identify`
can judge its fit against numbers the fit did not make.

- :class:`ForceTrace`: sample times and forces, checked at construction.
- :func:`noise_level`: the white-noise level from first differences (robust, MAD).
- :func:`has_contact`: does the force rise above the trace's noise at all?
- :func:`contact_onset`: where the push starts, from a first-order rise template fitted
  to the period means of the trace, with a window for the contact time from the
  template's profile likelihood; the pre-contact baseline and the noise level of that
  segment (:class:`ContactOnset`).
- :func:`check_trace`: the trace against the case before any fit — span, sampling rate
  against the actuation frequency, force scale against the blocking force (Fig. 4a),
  contact.  A failure is a :class:`TraceCheckError` that names the likely unit mistake.
- the caps that bound memory and time for any trace: :data:`MAX_SAMPLES` (read),
  :data:`MAX_FIT_PERIODS` and :data:`MAX_FIT_SAMPLES` (what the fit uses,
  :func:`fit_window`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from centripush.models.limits import limits
from centripush.models.parameters import Case
from centripush.models.platform import blocking_force

__all__ = [
    "CONTACT_SIGMAS",
    "MAX_FIT_PERIODS",
    "MAX_FIT_SAMPLES",
    "MAX_SAMPLES",
    "MAX_SPAN",
    "MIN_SAMPLES",
    "MIN_SPAN_PERIODS",
    "ContactOnset",
    "ForceTrace",
    "TraceCheckError",
    "case_blocking_force",
    "check_contact",
    "check_speeds_in_window",
    "check_trace",
    "contact_onset",
    "fit_window",
    "has_contact",
    "noise_level",
    "parse_speeds",
    "scale_note",
]

#: fewest samples of a trace
MIN_SAMPLES = 20
#: most samples a trace file may hold (checked while reading, before the rest is read)
MAX_SAMPLES = 2_000_000
#: longest span of a trace [s]: a push on the bench lasts seconds, not hours
MAX_SPAN = 3600.0
#: shortest span of a trace, in actuation periods: the push needs its rise to be seen
MIN_SPAN_PERIODS = 10.0
#: fewest actuation periods of push after the onset
MIN_PUSH_PERIODS = 5.0
#: the fit uses the trace up to this many actuation periods after the contact window
#: (the steady orbit repeats; later periods add samples, not new behaviour)
MAX_FIT_PERIODS = 2000
#: the fit uses at most this many samples (every m-th of the window: white noise stays
#: white when subsampled, so the model and its likelihood hold unchanged)
MAX_FIT_SAMPLES = 200_000
#: a contact is present when some block mean rises this many standard errors above
#: the lowest block mean before it (:func:`has_contact`)
CONTACT_SIGMAS = 8.0
#: a force above this multiple of the case's blocking force cannot come from its
#: platform (the steady mean force is at most F_b; peaks stay within a few F_b)
FORCE_SCALE_LIMIT = 20.0
#: a push below this fraction of the blocking force is named in a mismatch's message
FORCE_SCALE_LOW = 1e-2
#: the contact-time window: the template's profile-likelihood interval at this Δχ²
#: (5 standard deviations of one parameter) ...
ONSET_CHI2 = 25.0
#: ... widened to at least this many periods either side of the template's onset (the
#: exponential template is not the push's exact rise)
ONSET_MARGIN_PERIODS = 3.0
#: fewest samples before the contact window for a baseline and a noise level of its own
BASELINE_MIN_SAMPLES = 20
#: the noise level is taken at least this fraction of the push's level: a trace quieter
#: than that is judged as if it were that noisy (a sampled record of a push and the
#: forward model differ by the interpolation between samples; docs/identification.md)
NOISE_FLOOR = 1e-3
#: relative standard deviation × √n of :func:`noise_level` for white Gaussian noise (the
#: MAD of first differences is less efficient than the sample standard deviation)
NOISE_LEVEL_SPREAD = 1.3


class TraceCheckError(ValueError):
    """A trace that cannot be what the case describes: ``column``, ``reason``.

    ``column`` is "time" or "force" (the reader names the file's column), ``reason``
    one line that names the likely mistake, ``trace`` the index of the trace among
    several.
    """

    def __init__(self, column: str, reason: str) -> None:
        super().__init__(f"{column}: {reason}")
        self.column = column
        self.reason = reason
        #: the index of the trace among several (set by ``identify``)
        self.trace = 0


def noise_level(force: np.ndarray) -> float:
    """Robust estimate of the white-noise standard deviation of a sampled force [N].

    From the first differences (white noise of std σ gives differences of std σ√2; a
    force that varies slowly on the sampling step adds little):
    1.4826 · median|Δ − median Δ| / √2.  Its relative standard deviation over n white
    samples is about :data:`NOISE_LEVEL_SPREAD` / √n.
    """
    d = np.diff(np.asarray(force, dtype=float))
    if len(d) == 0:
        return 0.0
    mad = float(np.median(np.abs(d - np.median(d))))
    return 1.4826 * mad / math.sqrt(2.0)


@dataclass(frozen=True)
class ForceTrace:
    """A measured force trace: sample times [s] and forces [N] (checked at construction).

    Raises ``ValueError`` for arrays of different shapes, non-finite values, fewer than
    :data:`MIN_SAMPLES` samples or times that do not increase strictly.
    """

    time: np.ndarray  # s, strictly increasing sample times (uneven sampling allowed)
    force: np.ndarray  # N, measured force (sensor offset and noise included)
    source: str = "<trace>"  # where it came from (a file name), for messages

    def __post_init__(self) -> None:
        t = np.asarray(self.time, dtype=float)
        f = np.asarray(self.force, dtype=float)
        object.__setattr__(self, "time", t)
        object.__setattr__(self, "force", f)
        if t.ndim != 1 or f.shape != t.shape:
            raise ValueError("time and force must be 1-D arrays of equal length")
        if len(t) < MIN_SAMPLES:
            raise ValueError(f"{len(t)} samples, at least {MIN_SAMPLES} are needed")
        if not (np.all(np.isfinite(t)) and np.all(np.isfinite(f))):
            raise ValueError("time and force must be finite")
        steps = np.diff(t)
        if np.any(steps <= 0.0):
            i = int(np.flatnonzero(steps <= 0.0)[0])
            raise ValueError(
                f"time must increase strictly: sample {i + 2} at {float(t[i + 1])!r} s "
                f"follows {float(t[i])!r} s"
            )

    @property
    def samples(self) -> int:
        """Number of samples N."""
        return len(self.time)

    @property
    def span(self) -> float:
        """Time from the first to the last sample [s]."""
        return float(self.time[-1] - self.time[0])

    @property
    def rate(self) -> float:
        """Sampling rate [Hz]: 1 / the median sampling step."""
        return 1.0 / float(np.median(np.diff(self.time)))


def has_contact(force: np.ndarray) -> bool:
    """Does the force rise above the trace's noise somewhere?

    The trace is cut into blocks of m = max(5, n/50) samples; a contact is present
    when the highest block mean exceeds the lowest one *before it* by more than
    :data:`CONTACT_SIGMAS` standard errors σ/√m (σ from :func:`noise_level`; a noiseless
    trace needs a rise of 1e-12 of its largest magnitude).  A trace that is in contact
    from its first sample to its last with a constant mean cannot be told from a sensor
    offset and counts as no contact.
    """
    f = np.asarray(force, dtype=float)
    m = max(5, len(f) // 50)
    nb = len(f) // m
    if nb < 2:
        return False
    means = f[: nb * m].reshape(nb, m).mean(axis=1)
    rise = float(np.max(means - np.minimum.accumulate(means)))
    floor = max(CONTACT_SIGMAS * noise_level(f) / math.sqrt(m), 1e-12 * float(np.max(np.abs(f))))
    return rise > floor


def check_contact(force: np.ndarray) -> None:
    """Raise :class:`TraceCheckError` when the force shows no contact (:func:`has_contact`)."""
    f = np.asarray(force, dtype=float)
    if not has_contact(f):
        hint = "; it falls instead: is the sign reversed?" if has_contact(-f) else ""
        raise TraceCheckError(
            "force",
            "no contact in the trace: the force never rises above its noise "
            f"(noise about {_newtons(noise_level(f))}){hint}",
        )


# -- the contact onset -------------------------------------------------------------------
@dataclass(frozen=True)
class ContactOnset:
    """Where the push starts, from the trace alone (:func:`contact_onset`); SI units."""

    time: float  # s, onset t_o of the rise template c + A (1 − exp(−(t − t_o)/τ))
    low: float  # s, the window for the contact time t_c: [low, high]
    high: float  # s
    rise_time: float  # s, the template's τ
    level: float  # N, the template's rise A (about the steady mean force)
    baseline: float | None  # N, mean force before the window (None: too few samples)
    baseline_std: float | None  # N, its standard error
    pre_samples: int  # samples before the window
    noise: float  # N, the noise level (noise_level of the pre-contact segment, else all)
    noise_samples: int  # samples that noise level comes from
    noise_source: str  # "the pre-contact segment" or "the whole trace"

    @property
    def noise_spread(self) -> float:
        """Relative standard deviation of :attr:`noise` (white Gaussian noise)."""
        return NOISE_LEVEL_SPREAD / math.sqrt(max(self.noise_samples, 1))


def _blocks(t: np.ndarray, y: np.ndarray, width: float) -> tuple[np.ndarray, ...]:
    """Means of time, force and the counts over consecutive bins of ``width`` s."""
    idx = np.floor((t - t[0]) / width).astype(np.int64)
    n = np.bincount(idx).astype(float)
    keep = n > 0
    tb = np.bincount(idx, t)[keep] / n[keep]
    yb = np.bincount(idx, y)[keep] / n[keep]
    return tb, yb, n[keep]


def _profile(
    tb: np.ndarray, yb: np.ndarray, w: np.ndarray, tos: np.ndarray, taus: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """min over τ of the weighted RSS of yb ≈ c + A g(t; t_o, τ), A > 0, for each t_o.

    g = 1 − exp(−(t − t_o)/τ) after t_o, 0 before; c and A in closed form.  Returns the
    RSS (∞ where no A > 0 fits), the best τ and A per t_o.
    """
    total = float(w.sum())
    my = float((w * yb).sum()) / total
    syy = float((w * (yb - my) ** 2).sum())
    rss = np.full(len(tos), np.inf)
    tau_best = np.full(len(tos), np.nan)
    a_best = np.full(len(tos), np.nan)
    lag = np.clip(tb[None, :] - tos[:, None], 0.0, None)  # (t_o, block)
    for tau in taus:
        g = -np.expm1(-lag / tau)
        mg = (g * w).sum(axis=1) / total
        gc = g - mg[:, None]
        sgg = (gc * gc * w).sum(axis=1)
        sgy = (gc * ((yb - my) * w)).sum(axis=1)
        a = np.where(sgg > 0.0, sgy / np.where(sgg > 0.0, sgg, 1.0), 0.0)
        r = np.where(a > 0.0, syy - a * sgy, np.inf)
        better = r < rss
        rss = np.where(better, r, rss)
        tau_best = np.where(better, tau, tau_best)
        a_best = np.where(better, a, a_best)
    return rss, tau_best, a_best


def _interval(
    tos: np.ndarray, rss: np.ndarray, sigma2: np.ndarray | float, dof: int
) -> tuple[int, float, float]:
    """Best t_o index and the profile-likelihood interval at Δχ² = ONSET_CHI2 (the χ²
    scaled by the template's own misfit when that exceeds the noise)."""
    i = int(np.argmin(rss))
    chi2 = rss / sigma2
    scale = max(1.0, float(chi2[i]) / max(dof, 1))
    inside = np.flatnonzero((chi2 - chi2[i]) / scale <= ONSET_CHI2)
    return i, float(tos[inside[0]]), float(tos[inside[-1]])


#: blocks of the coarse onset pass (the whole trace) and the template's τ grid
_COARSE_BLOCKS = 300
_TAU_POINTS = 32
#: most bins and t_o steps of the fine pass (memory: one array of their product)
_FINE_BLOCKS = 2000
_FINE_STEPS = 400


def contact_onset(trace: ForceTrace, period: float) -> ContactOnset:
    """The onset of the push from the trace alone, with a window for the contact time.

    The force is averaged over bins of one actuation period ``period`` [s] (the ripple
    averages out) and fitted by weighted least squares with a first-order rise
    c + A (1 − exp(−(t − t_o)/τ)) after t_o, c before (A > 0; c and A in closed form,
    t_o and τ on grids: a coarse pass over the whole trace, then a fine one with steps
    of T/4).  The window for t_c is the profile-likelihood interval of t_o at
    Δχ² = :data:`ONSET_CHI2` (χ² in units of the bins' noise, scaled by the template's
    own misfit when that is larger), widened to ± :data:`ONSET_MARGIN_PERIODS` periods
    and clipped to the trace (from a margin before its first sample to two periods
    before its last).  Before the window: the baseline (mean force) and the noise level
    of that segment (:func:`noise_level`) when it holds
    :data:`BASELINE_MIN_SAMPLES` samples, else the noise level of the whole trace (which
    the ripple and the rise can only raise); at least :data:`NOISE_FLOOR` × the rise A.
    Raises :class:`TraceCheckError` when no rising template fits, or when the trace ends
    less than :data:`MIN_PUSH_PERIODS` periods after the onset.
    """
    t, y = trace.time, trace.force
    T = float(period)
    sigma_all = max(noise_level(y), 1e-12 * float(np.max(np.abs(y))), 1e-300)
    span = trace.span
    taus = np.geomspace(T, 2.0 * span + T, _TAU_POINTS)
    # coarse pass: bins of q periods over the whole trace
    q = max(1, math.ceil(span / T / _COARSE_BLOCKS))
    tb, yb, w = _blocks(t, y, q * T)
    tos = np.arange(t[0] - q * T, t[-1], 0.5 * q * T)
    rss, _, _ = _profile(tb, yb, w, tos, taus)
    if not np.isfinite(rss).any():
        raise TraceCheckError("force", "no rise in the trace: the force never increases")
    _, lo, hi = _interval(tos, rss, sigma_all**2, len(tb) - 4)
    # fine pass over the coarse interval, with the data of _COARSE_BLOCKS periods either
    # side: bins of whole periods (at most _FINE_BLOCKS of them), t_o in steps of T/4 (at
    # most _FINE_STEPS of them)
    lo, hi = lo - q * T, hi + q * T
    near = (t >= lo - _COARSE_BLOCKS * T) & (t <= hi + _COARSE_BLOCKS * T)
    width = T * max(1, math.ceil((hi - lo) / T / _FINE_BLOCKS + 2 * _COARSE_BLOCKS / _FINE_BLOCKS))
    tb, yb, w = _blocks(t[near], y[near], width)
    tos = np.arange(lo, hi + 0.25 * T, max(0.25 * T, (hi - lo) / _FINE_STEPS))
    rss, tau, amp = _profile(tb, yb, w, tos, taus)
    if not np.isfinite(rss).any():
        raise TraceCheckError("force", "no rise in the trace: the force never increases")
    i, lo, hi = _interval(tos, rss, sigma_all**2, len(tb) - 4)
    t_o = float(tos[i])
    margin = ONSET_MARGIN_PERIODS * T
    if float(t[-1]) - t_o < MIN_PUSH_PERIODS * T:
        raise TraceCheckError(
            "time",
            f"the push starts at about {_n(t_o, 6)} s, {_n((float(t[-1]) - t_o) / T, 2)} "
            f"actuation periods before the trace ends: at least {_n(MIN_PUSH_PERIODS)} "
            "periods of push are needed",
        )
    low = max(min(lo, t_o - margin), float(t[0]) - margin)
    high = min(max(hi, t_o + margin, low + T), float(t[-1]) - 2.0 * T)
    pre = y[t < low]
    floor = NOISE_FLOOR * float(amp[i])
    if len(pre) >= BASELINE_MIN_SAMPLES:
        noise, n_noise, source = noise_level(pre), len(pre), "the pre-contact segment"
        noise = max(noise, floor)
        baseline, base_std = float(np.mean(pre)), noise / math.sqrt(len(pre))
    else:
        noise, n_noise, source = max(sigma_all, floor), len(y), "the whole trace"
        baseline, base_std = None, None
    return ContactOnset(
        time=t_o,
        low=low,
        high=high,
        rise_time=float(tau[i]),
        level=float(amp[i]),
        baseline=baseline,
        baseline_std=base_std,
        pre_samples=len(pre),
        noise=noise,
        noise_samples=n_noise,
        noise_source=source,
    )


# -- the trace against the case ----------------------------------------------------------
def _n(x: float, digits: int = 3) -> str:
    """A number for a message: plain float text, thousands separated when large."""
    x = float(x)
    if abs(x) >= 1000.0:
        return f"{x:,.0f}"
    return f"{x:.{digits}g}"


def _seconds(x: float) -> str:
    return f"{_n(x * 1e3)} ms" if abs(x) < 1.0 else f"{_n(x)} s"


def _newtons(x: float) -> str:
    return f"{_n(x * 1e3)} mN" if abs(x) < 1.0 else f"{_n(x)} N"


def case_blocking_force(case: Case) -> float:
    """F_b = F0 sqrt(1+μ_s²) − μ_s M_t g of the case at its speed [N] (Fig. 4a; negative
    below the slip onset)."""
    mt, ub = case.total_mass, case.actuator.unbalance
    return float(blocking_force(mt, ub, case.actuator.speed, case.platform.mu_s))


def scale_note(case: Case, onset: ContactOnset) -> str:
    """A note when the push is far below the case's blocking force ("" otherwise).

    Not an input error: near the motion onset a push is small; but a push below
    :data:`FORCE_SCALE_LOW` × F_b is more often a force column in another unit.
    """
    fb = case_blocking_force(case)
    if fb <= 0.0 or onset.level >= FORCE_SCALE_LOW * fb:
        return ""
    return (
        f"the push's level ({_newtons(onset.level)}) is 1/{_n(fb / onset.level)} of the "
        f"blocking force {_newtons(fb)}: is the force column in N?"
    )


def check_trace(case: Case, trace: ForceTrace) -> None:
    """Can ``trace`` be a push of ``case``'s platform?  Raises :class:`TraceCheckError`.

    Checked before any fit, in this order, each naming the likely unit mistake:

    - span at most :data:`MAX_SPAN` ("is the time column in ms?");
    - sampling rate (1 / median step) at least the actuation frequency ω/2π ("in ms?"
      when the rate × 1000 would be enough);
    - span at least :data:`MIN_SPAN_PERIODS` actuation periods;
    - a contact (:func:`has_contact`; "is the sign reversed?" when the force falls);
    - the force's rise (99.9th percentile minus 0.1th) at most :data:`FORCE_SCALE_LIMIT`
      × the case's blocking force F_b = F0 sqrt(1+μ_s²) − μ_s M_t g ("in mN?").
    """
    T = case.period
    freq = 1.0 / T
    span, rate = trace.span, trace.rate
    ms = ": is the time column in ms?"
    if span > MAX_SPAN:
        hint = ms if span / 1000.0 <= MAX_SPAN else ""
        raise TraceCheckError(
            "time",
            f"the trace spans {_n(span)} s ({_n(span / 3600.0, 2)} h), more than the "
            f"{_n(MAX_SPAN)} s a trace may span{hint}",
        )
    if rate < freq:
        hint = ms if rate * 1000.0 >= freq else ""
        raise TraceCheckError(
            "time",
            f"the trace spans {_n(span)} s sampled at {_n(rate)} Hz, below the actuation "
            f"frequency {_n(freq)} Hz (ω = {_n(case.actuator.speed, 5)} rad/s){hint}",
        )
    if span < MIN_SPAN_PERIODS * T:
        raise TraceCheckError(
            "time",
            f"the trace spans {_seconds(span)}, {_n(span / T, 2)} actuation periods "
            f"(T = {_seconds(T)}): at least {_n(MIN_SPAN_PERIODS)} periods are needed to "
            "see the push rise",
        )
    f = trace.force
    check_contact(f)
    fb = case_blocking_force(case)
    low, high = np.percentile(f, [0.1, 99.9])
    rise = float(high - low)
    if fb > 0.0 and rise > FORCE_SCALE_LIMIT * fb:
        hint = ": is the force column in mN?" if rise / 1000.0 <= FORCE_SCALE_LIMIT * fb else ""
        raise TraceCheckError(
            "force",
            f"the force reaches {_newtons(rise)}, {_n(rise / fb)} × the blocking force "
            f"{_newtons(fb)} of the case's platform at {_n(case.actuator.speed, 5)} rad/s "
            f"(at most {_n(FORCE_SCALE_LIMIT)} × is plausible){hint}",
        )


def fit_window(
    trace: ForceTrace, onset: ContactOnset, period: float, share: int = 1
) -> tuple[ForceTrace, str]:
    """The part of the trace the fit uses, and a note for the message ("" when all).

    The samples up to :data:`MAX_FIT_PERIODS` periods after the contact window, then
    every m-th of them so that at most :data:`MAX_FIT_SAMPLES` / ``share`` remain (a
    joint fit of ``share`` traces shares the cap among them).
    """
    max_samples = MAX_FIT_SAMPLES // max(share, 1)
    t, y = trace.time, trace.force
    end = onset.high + MAX_FIT_PERIODS * period
    keep = np.flatnonzero(t <= end)
    notes = []
    if len(keep) < len(t):
        notes.append(
            f"fitted up to {_n(end)} s, {MAX_FIT_PERIODS} periods after the contact window "
            f"(the cap MAX_FIT_PERIODS), of a trace to {_n(float(t[-1]))} s"
        )
    step = math.ceil(len(keep) / max_samples)
    if step > 1:
        keep = keep[::step]
        shared = "" if share <= 1 else f", shared among {share} traces"
        notes.append(
            f"one sample in {step} fitted, {len(keep):,} in all (the cap MAX_FIT_SAMPLES "
            f"= {MAX_FIT_SAMPLES:,}{shared})"
        )
    if not notes:
        return trace, ""
    return ForceTrace(time=t[keep], force=y[keep], source=trace.source), "; ".join(notes)


# -- the motor speeds of traces (identify --speeds, plan --speeds) -------------------------
def parse_speeds(speeds: Sequence[float] | str | None) -> tuple[float, ...] | None:
    """``W,W,...`` [rad/s] (or numbers) → the speeds; None stays None.  ValueError
    ("speeds: ...") for an item that is not a positive finite number or an empty list."""
    if speeds is None:
        return None
    items = speeds.split(",") if isinstance(speeds, str) else list(speeds)
    out = []
    for item in items:
        try:
            w = float(item)
        except (TypeError, ValueError):
            raise ValueError(f"speeds: not a number: {str(item).strip()!r}") from None
        if not (math.isfinite(w) and w > 0.0):
            raise ValueError(f"speeds: {w!r} rad/s is not a positive motor speed")
        out.append(w)
    if not out:
        raise ValueError("speeds: name at least one speed")
    return tuple(out)


def check_speeds_in_window(case: Case, speeds: Sequence[float]) -> tuple[float, float]:
    """The case's speed window (motion onset, lift-off/tipping: ``centripush limits``)
    [rad/s], after checking every speed lies in it: a trace at a speed outside it cannot
    be a push (the platform stands still or leaves the ground).  ValueError ("speeds:
    ...") naming the speed and the window."""
    lim = limits(case)
    lo, hi = lim.motion_onset_speed, lim.upper_speed
    if not math.isfinite(lo) or lo >= hi:
        raise ValueError("speeds: the platform does not move below lift-off: no speed pushes")
    for w in speeds:
        if not lo <= w <= hi:
            raise ValueError(
                f"speeds: {w:g} rad/s is outside the speed window {lo:.1f} … {hi:.1f} rad/s "
                "(motion onset to lift-off/tipping: centripush limits)"
            )
    return lo, hi
