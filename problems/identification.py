"""Identification of case parameters from a measured force trace (docs/model.md §11).

The estimation problem
----------------------
Data: a force trace y_i at times t_i (i = 1..N) from a sensor on a static object that
the platform pushes (a wall or force sensor), possibly starting before first contact.
Unknowns: the fitted case keys p (default μ and k), the first-contact time t_c, a
constant sensor offset c and the white-noise standard deviation σ.

Forward model (:func:`trace_force`): the hybrid simulation (:func:`models.hybrid.simulate`,
exact and event driven) of the case on a static object with gap 0, the platform at
rest when the tip touches — the start of the time constant τ of docs/model.md §4.  The
simulated force is 0 until the platform's first forward slip at simulated time s_c
(``first_contact_time`` of the run) and then follows the transient and the steady
orbit.  The trace model is

    F(t; p, t_c, c) = c + F_sim(t − t_c + s_c(p); p),

so t_c is the first instant with F_c > 0 in trace time (the ``first_contact_time`` of
``simulate``), F_sim is 0 before it.  F_sim between the simulator's samples (a grid of
T/96 or finer, with every event sampled) is the cubic Hermite interpolant of the
compression δ with its slope δ̇, F = k δ + b δ̇ (unilateral): within a mode δ is
smooth, so the interpolation error is O((ω h)⁴) of the ripple, about 1e-7 of it.

Estimator: maximum likelihood under white Gaussian noise, y_i = F(t_i) + ε_i, ε_i ~
N(0, σ²).  With σ profiled out this is least squares, min Σ (y_i − F(t_i))², solved by
scipy's trust-region reflective method (``least_squares``, ``trf``) with bounds on the
physical ranges (:data:`FIT_KEYS`), started from the case values.  First a global step
from the trace alone (:func:`~centripush.problems.force_trace.contact_onset`): the onset
of a first-order rise template fitted to the period means, and a window for t_c from
its profile likelihood; t_c is bounded to that window, so no minimum far from the push
can win.  Then three stages:

1. the period-averaged model (``trace_force(..., averaged=True)``, the force averaged
   over one period): t_c from a scan of the window at the case values (c in closed
   form, the mean residual), then a fit of keys, t_c and c from that scan point and, when
   it lies more than :data:`PHASE_PERIODS` periods from the template's onset, from the
   onset too (the better kept); the keys that shape only the ripple
   (:data:`RIPPLE_KEYS`: b, μ_s) held at their start values.  Its cost is smooth in t_c;
2. the ripple's phase: a scan of t_c over ±:data:`PHASE_PERIODS` periods with the exact
   model at the stage-1 keys (the exact cost has a local minimum every period T);
3. the exact model from there; the neighbouring wells t_c ± jT are scanned again at
   the fitted keys and the fit moves to a better one if there is one.

The verdict (:func:`_judge`): the residual against the trace's own noise (the gate,
:data:`MISMATCH_RATIO`, :data:`MISMATCH_SIGMAS`), a key on the edge of its range, t_c on
the edge of its window, an offset away from the pre-contact baseline: each gives
``model_mismatch``, with what the model misses and the fixed keys whose freeing would
explain it (a score test).  The trace is checked against the case before any of this
(:func:`~centripush.problems.force_trace.check_trace`) and the fit uses at most the
capped window of :func:`~centripush.problems.force_trace.fit_window`.

Derivatives: ∂F/∂c = 1 and ∂F/∂t_c = −dF_sim/ds are exact (from the interpolant); the
derivatives with respect to the case keys are forward finite differences of the hybrid
simulation (relative step :data:`FD_STEP`, one simulation per key per iteration).  The
ML noise level is σ² = RSS/N (:attr:`IdentificationResult.residual_rms`);
:attr:`IdentificationResult.noise_std` is the degrees-of-freedom corrected
sqrt(RSS/(N − P)) (P = keys + 2), the value the standard errors use.

Uncertainty: the Fisher information at the optimum, I = JᵀJ / σ² (J = ∂F/∂(p, t_c, c)
at the sample times), gives the covariance I⁻¹, the standard errors (its diagonal's
square roots) and the correlation matrix.  The "wells": the steady orbit repeats every
period, so contact times a whole period apart differ only in the slow rise of the
transient, and with noise the best well is often one or two periods from the truth
(χ² differences of order 1), the keys following it (k by a few % per period).  The
local curvature would claim t_c to a fraction of a millisecond and understate the keys'
errors; J's t_c column is therefore the slope of the period-averaged force (shifting
the transient, not the ripple's phase, which the ripple itself fixes), so that the
standard errors cover the spread over the wells.  A fitted key whose standard error
exceeds |estimate| / 1.96 (:data:`IDENTIFIABLE_RELATIVE_ERROR`: its 95 % interval reaches 0,
the trace cannot tell it from zero), or that lies in a numerically singular direction
of I (singular value below 1e-10 of the largest, columns scaled to unit norm), is *not
identifiable*: its estimate and standard error are reported as None, it is held at its
case value and the others are fitted again (their estimates and standard errors are
then conditional on that value).  μ_s fitted together with μ is judged by the excess
μ_s − μ, and a ripple key (b, μ_s) or a fit out of evaluations that ends on the edge of
its range is not identifiable either: the Fisher errors do not hold there.  The
standard errors are first-order (Cramér–Rao) values: they hold when the noise is white
and the model is right, and understate the error when the residuals are correlated
(an unmodelled drift, or a platform that was not at rest at contact).

Public API: :func:`identify` → :class:`IdentificationResult` (``to_dict()``, ``plot()``),
:func:`trace_force` (the forward model), :class:`ForceTrace`, :func:`noise_level`,
:data:`FIT_KEYS`, :data:`DEFAULT_FIT`, :class:`IdentificationStatus`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING, Any

import numpy as np
from scipy.optimize import least_squares

from centripush.models import display
from centripush.models.hybrid import SimulationResult, simulate
from centripush.models.parameters import Case, ParameterError, replace_dotted
from centripush.models.status import ResultStatus
from centripush.problems.force_trace import (
    MIN_SAMPLES,
    ContactOnset,
    ForceTrace,
    TraceCheckError,
    check_trace,
    contact_onset,
    fit_window,
    noise_level,
    scale_note,
)

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = [
    "DEFAULT_FIT",
    "FIT_KEYS",
    "INTERVAL_Z",
    "MIN_SAMPLES",
    "ForceTrace",
    "IdentificationResult",
    "IdentificationStatus",
    "TraceCheckError",
    "TraceForce",
    "display_kind",
    "identify",
    "noise_level",
    "synthetic_trace",
    "trace_force",
]

#: the display kind (models.display.UNITS) of a fitted key's SI unit
_KIND_OF_UNIT = {"N/m": "stiffness", "N·s/m": "damping", "kg": "mass", "m": "length"}


def display_kind(key: str) -> str:
    """The kind of quantity (``models.display.UNITS``) a fitted key is shown in."""
    return _KIND_OF_UNIT.get(FIT_KEYS[key].unit, "ratio") if key in FIT_KEYS else "ratio"


#: the keys fitted when none are named (docs/model.md §11)
DEFAULT_FIT = ("platform.friction", "manipulator.stiffness")


@dataclass(frozen=True)
class FitKey:
    """A case key that can be fitted: its physical range and its scale floor."""

    unit: str
    low: float | None = None  # absolute lower bound (None: start value / RANGE_FACTOR)
    high: float | None = None  # absolute upper bound (None: start value · RANGE_FACTOR)
    floor: float = 0.0  # scale of the variable when the start value is 0


#: fittable keys and their physical ranges (docs/model.md §1 symbols); positive keys
#: without an absolute range may move a factor RANGE_FACTOR either way from the case value
FIT_KEYS: dict[str, FitKey] = {
    "platform.friction": FitKey("–", low=1e-3, high=2.0),
    "platform.friction_static": FitKey("–", low=1e-3, high=2.0),
    "manipulator.stiffness": FitKey("N/m"),
    "manipulator.damping": FitKey("N·s/m", low=0.0, floor=1e-3),
    "platform.mass": FitKey("kg"),
    "actuator.eccentric_mass": FitKey("kg"),
    "actuator.eccentricity": FitKey("m"),
}
RANGE_FACTOR = 10.0
#: relative finite-difference step of the case keys (in the variables scaled to ~1)
FD_STEP = 1e-5
#: the two-sided 95 % quantile of the normal distribution: the coverage factor of the
#: intervals estimate ± INTERVAL_Z std errors (identify's fitted.toml, report.md, summary)
INTERVAL_Z = 1.96
#: a key is identifiable when its standard error is at most this fraction of its value
#: (its 95 % interval does not reach 0)
IDENTIFIABLE_RELATIVE_ERROR = 1.0 / INTERVAL_Z
#: a fitted variable within this fraction of its range from a bound is on that bound
BOUND_TOL = 1e-5
#: singular values below this fraction of the largest (scaled Fisher matrix) are null
SINGULAR_RATIO = 1e-10
#: least-squares tolerances (ftol, xtol, gtol) of the averaged start and of the exact fit:
#: a relative cost change of 1e-8 is 1e-4 σ² per 10 000 samples
STAGE1_TOL = 1e-4
FIT_TOL = 1e-8
#: candidate contact times of the start scan (averaged model)
SCAN_POINTS = 400
#: the exact model's t_c scan covers this many periods either side of the averaged fit
PHASE_PERIODS = 3


class IdentificationStatus(ResultStatus):
    """Status of an identification (docs/model.md §11)."""

    OK = (
        "ok",
        True,
        "every fitted key is determined by the trace, and the model reproduces the trace to "
        "within the trace's own noise with plausible estimates",
    )
    NOT_IDENTIFIABLE = (
        "not_identifiable",
        False,
        "the trace does not determine some fitted keys: they are reported as None and "
        "held at their case values; the other estimates are conditional on those values",
    )
    MODEL_MISMATCH = (
        "model_mismatch",
        False,
        "the case's model does not reproduce the trace: the residual is above the trace's "
        "own noise, or an estimate is implausible (on the edge of its range, a contact time "
        "on the edge of the trace's onset window, an offset that is not the baseline); the "
        "estimates are not to be built on",
    )
    FAILED = (
        "failed",
        False,
        "the fit did not converge, or the forward model failed (no push, lift-off)",
    )


# -- the forward model -----------------------------------------------------------------
@dataclass(frozen=True)
class TraceForce:
    """The model force at the trace's sample times (:func:`trace_force`)."""

    force: np.ndarray  # N, F(t_i) including the sensor offset
    slope: np.ndarray  # N/s, dF/dt at t_i (so ∂F/∂t_c = −slope)
    start_delay: float  # s, s_c: simulated time from touch (at rest) to first F_c > 0
    simulation: SimulationResult  # the run it was sampled from


class ForwardModelError(RuntimeError):
    """The hybrid simulation cannot give a trace at these parameters (no push, lift-off)."""


def _simulate_push(case: Case, duration: float) -> SimulationResult:
    """The push from rest on a static object, gap 0, for ``duration`` s of simulated time."""
    push = replace_dotted(
        case, {"object.fixed": True, "scenario.gap": 0.0, "scenario.object_start_velocity": 0.0}
    )
    result = simulate(push, duration)
    if not result.completed:
        raise ForwardModelError(
            f"the hybrid simulation stopped: {result.status} ({result.message})"
        )
    if result.first_contact_time is None:
        raise ForwardModelError(
            f"the platform never pushes in {duration:.3g} s (below its motion onset?)"
        )
    return result


def _sample(
    result: SimulationResult, k: float, b: float, s: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """F_sim and dF_sim/ds at simulated times ``s`` (0 before the run; module docstring)."""
    t = result.t
    delta = result.x_platform - result.x_object
    rate = result.v_platform - result.v_object
    fc = result.contact_force
    j = np.clip(np.searchsorted(t, s, side="right") - 1, 0, len(t) - 2)
    t0, t1 = t[j], t[j + 1]
    h = np.where(t1 > t0, t1 - t0, 1.0)
    u = np.clip((s - t0) / h, 0.0, 1.0)
    x0, x1, v0, v1 = delta[j], delta[j + 1], rate[j] * h, rate[j + 1] * h
    u2, u3 = u * u, u * u * u
    x = (
        (2 * u3 - 3 * u2 + 1) * x0
        + (u3 - 2 * u2 + u) * v0
        + (-2 * u3 + 3 * u2) * x1
        + (u3 - u2) * v1
    )
    dx = (
        (6 * u2 - 6 * u) * x0
        + (3 * u2 - 4 * u + 1) * v0
        + (6 * u - 6 * u2) * x1
        + (3 * u2 - 2 * u) * v1
    ) / h
    ddx = ((12 * u - 6) * x0 + (6 * u - 4) * v0 + (6 - 12 * u) * x1 + (6 * u - 2) * v1) / h**2
    raw = k * x + b * dx
    touching = ((fc[j] > 0.0) | (fc[j + 1] > 0.0)) & (s >= t[0]) & (raw > 0.0)
    force = np.where(touching, raw, 0.0)
    slope = np.where(touching, k * dx + b * ddx, 0.0)
    return force, slope


def _cumulative(result: SimulationResult) -> np.ndarray:
    """∫F_sim ds at the simulator's samples [N·s] (trapezoidal)."""
    t, fc = result.t, result.contact_force
    return np.concatenate([[0.0], np.cumsum(0.5 * (fc[1:] + fc[:-1]) * np.diff(t))])


def _averaged(
    result: SimulationResult, s: np.ndarray, period: float, integral: np.ndarray | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """The period average (1/T)∫F_sim over [s − T/2, s + T/2] and its slope d/ds."""
    t, fc = result.t, result.contact_force
    if integral is None:
        integral = _cumulative(result)
    hi = np.interp(s + 0.5 * period, t, integral, left=0.0)
    lo = np.interp(s - 0.5 * period, t, integral, left=0.0)
    f_hi = np.interp(s + 0.5 * period, t, fc, left=0.0)
    f_lo = np.interp(s - 0.5 * period, t, fc, left=0.0)
    return (hi - lo) / period, (f_hi - f_lo) / period


def trace_force(
    case: Case,
    time: np.ndarray,
    contact_time: float,
    sensor_offset: float = 0.0,
    *,
    averaged: bool = False,
) -> TraceForce:
    """The model force at trace times ``time`` [s] for first contact at ``contact_time`` [s].

    F(t) = sensor_offset + F_sim(t − t_c + s_c): the hybrid simulation of ``case`` pushing
    a static object from rest (gap 0; module docstring), shifted so that its first
    F_c > 0 falls at ``contact_time``.  Exact up to the event tolerance of
    :func:`simulate` and the Hermite interpolation between its samples (about 1e-7 of
    the ripple).  ``averaged``: the period average of F_sim over [t − T/2, t + T/2]
    instead (trapezoidal on the simulator's samples, about 1e-4 of the mean force): the
    ripple-free force the fit starts with.  Raises :class:`ForwardModelError` when the
    case does not push.
    """
    t = np.asarray(time, dtype=float)
    T = case.period
    duration = max(float(t[-1]) - contact_time, 0.0) + 1.6 * T
    result = _simulate_push(case, duration)
    s_c = float(result.first_contact_time)  # type: ignore[arg-type]
    if s_c + float(t[-1]) - contact_time + 0.5 * T > result.t[-1]:  # contact after a period
        result = _simulate_push(case, duration + s_c)
    s = t - contact_time + s_c
    if averaged:
        force, slope = _averaged(result, s, T)
    else:
        force, slope = _sample(result, case.manipulator.stiffness, case.manipulator.damping, s)
    return TraceForce(force=force + sensor_offset, slope=slope, start_delay=s_c, simulation=result)


def synthetic_trace(
    case: Case,
    *,
    duration: float,
    rate: float,
    contact_time: float,
    sensor_offset: float = 0.0,
    noise_std: float = 0.0,
    seed: int = 0,
    jitter: float = 0.0,
) -> ForceTrace:
    """A trace as a sensor would record the case's push: for tests, benchmarks, planning.

    Samples at ``rate`` [Hz] over [0, duration] s (each time moved by up to ``jitter``
    of a step, uniformly, for uneven sampling), the hybrid simulation of the push from
    rest with its first F_c > 0 at ``contact_time`` [s], linearly interpolated between the
    simulator's samples (an independent path from :func:`trace_force`; error about
    (ωh)²/8 ≈ 5e-4 of the ripple), plus ``sensor_offset`` [N] and white Gaussian noise of
    std ``noise_std`` [N] drawn with ``numpy.random.default_rng(seed)``.
    """
    rng = np.random.default_rng(seed)
    t = np.arange(0.0, duration, 1.0 / rate)
    if jitter:
        t = t + rng.uniform(-0.5 * jitter, 0.5 * jitter, len(t)) / rate
        t = np.sort(np.clip(t, 0.0, duration))
    result = _simulate_push(case, max(duration - contact_time, 0.0) + 1.05 * case.period)
    s = t - contact_time + float(result.first_contact_time)  # type: ignore[arg-type]
    force = np.interp(s, result.t, result.contact_force, left=0.0)
    force = force + sensor_offset + noise_std * rng.standard_normal(len(t))
    return ForceTrace(time=t, force=force, source=f"synthetic:{case.name}")


# -- the estimation problem ------------------------------------------------------------
@dataclass(frozen=True)
class IdentificationResult:
    """Result of :func:`identify` (docs/model.md §11); SI units throughout.

    ``estimates`` and ``std_errors`` map the fitted case keys to their values (None for
    a key that is not identifiable); ``correlation`` is the correlation matrix over
    :attr:`parameters` (the fitted keys in order, then ``contact_time`` and
    ``sensor_offset``; rows and columns of keys that are not identifiable are None).
    """

    status: IdentificationStatus
    message: str
    estimates: dict[str, float | None]  # case units (docs/model.md §1)
    std_errors: dict[str, float | None]  # same units as the estimates
    correlation: list[list[float | None]]  # –, over ``parameters``
    contact_time: float | None  # s, first F_c > 0 in trace time
    contact_time_std: float | None  # s
    sensor_offset: float | None  # N
    sensor_offset_std: float | None  # N
    noise_std: float | None  # N, sqrt(RSS / (N − P))
    residual_rms: float | None  # N, sqrt(RSS / N) (the ML noise level)
    samples: int  # N
    parameters: tuple[str, ...]  # names of the correlation rows
    case: Case  # the case with the estimates in (identifiable keys only)
    start_values: dict[str, float]  # the case values the fit started from
    time: np.ndarray = field(repr=False)  # s, the trace
    force: np.ndarray = field(repr=False)  # N, the trace
    fit: np.ndarray = field(repr=False)  # N, the model force at the estimate (NaN: failed)
    iterations: int = 0  # model evaluations of the optimiser (each one hybrid simulation)
    source: str = "<trace>"
    on_bound: tuple[str, ...] = ()  # fitted keys that ended on the edge of their range
    noise_reference: float | None = None  # N, the trace's noise without the model (onset)
    onset: ContactOnset | None = field(default=None, repr=False)  # the trace's own onset
    causes: tuple[
        str, ...
    ] = ()  # model_mismatch: fixed keys that could explain it, likeliest first

    @property
    def ok(self) -> bool:
        """True when every fitted key was identified."""
        return self.status.ok

    @property
    def residuals(self) -> np.ndarray:
        """y_i − F(t_i) [N]."""
        return self.force - self.fit

    def _rows(self) -> list[display.Row]:
        rows: list[display.Row] = []
        for key, value in self.estimates.items():
            kind = display_kind(key)
            se = self.std_errors.get(key)
            shown = display.display_value(value, kind)
            rows.append(
                (
                    key,
                    shown if se is None else f"{shown} ± {display.display_value(se, kind)}",
                    "text",
                )
            )
        rows += [
            ("first contact", self.contact_time, "time"),
            ("sensor offset", self.sensor_offset, "force"),
            ("noise std", self.noise_std, "force"),
            ("residual rms", self.residual_rms, "force"),
            ("samples", self.samples, "count"),
        ]
        return rows

    def __repr__(self) -> str:
        keep = (*self.estimates, "first contact", "noise std")
        rows = [r for r in self._rows() if r[0] in keep]
        return display.repr_line("IdentificationResult", self.status, rows)

    def _repr_html_(self) -> str:
        return display.html_table(
            f"Identification from {self.source}", self.status, self.message, self._rows(), self.ok
        )

    def to_dict(self) -> dict[str, Any]:
        """The JSON of ``centripush identify`` (docs/model.md §11), SI units."""
        return {
            "status": self.status.value,
            "estimates": dict(self.estimates),
            "std_errors": dict(self.std_errors),
            "correlation": [list(row) for row in self.correlation],
            "contact_time": self.contact_time,
            "sensor_offset": self.sensor_offset,
            "noise_std": self.noise_std,
            "residual_rms": self.residual_rms,
            "samples": self.samples,
            "message": self.message,
            "traces": [
                {
                    "file": self.source,
                    "speed": self.case.actuator.speed,
                    "samples": self.samples,
                    "contact_time": self.contact_time,
                    "sensor_offset": self.sensor_offset,
                    "noise_std": self.noise_std,
                    "residual_rms": self.residual_rms,
                    "status": self.status.value,
                }
            ],
        }

    def plot(self) -> Figure:
        """A figure of the trace with the fitted model force, and the residuals (mN).

        Built on :class:`matplotlib.figure.Figure` directly: pyplot and the global
        backend are left alone.
        """
        from matplotlib.figure import Figure

        fig = Figure(figsize=(8.0, 5.5), layout="constrained")
        top, bottom = fig.subplots(2, 1, sharex=True, height_ratios=(2.2, 1.0))
        t = self.time * 1e3  # ms, the time unit of every display (models.display.UNITS)
        top.plot(t, self.force * 1e3, ".", ms=1.5, color="0.55", label="trace", rasterized=True)
        if np.all(np.isfinite(self.fit)):
            top.plot(t, self.fit * 1e3, color="C3", lw=0.9, label="fitted model")
            bottom.plot(t, self.residuals * 1e3, ".", ms=1.5, color="C0", rasterized=True)
        if self.contact_time is not None:
            for ax in (top, bottom):
                ax.axvline(self.contact_time * 1e3, color="C2", lw=0.8, ls="--")
            top.plot([], [], color="C2", ls="--", lw=0.8, label="first contact $t_c$")
        top.set_ylabel("contact force $F_c$ [mN]")
        top.legend(loc="lower right")
        name = self.source.replace("\\", "/").rsplit("/", 1)[-1]
        top.set_title(f"{name}: {self.status.value}", fontsize=10)
        bottom.axhline(0.0, color="k", lw=0.6)
        bottom.set_ylabel("residual [mN]")
        bottom.set_xlabel("time t [ms]")
        return fig


@dataclass
class _Problem:
    """Variables θ of the least-squares problem: scaled keys, t_c / T, c / σ̂."""

    case: Case
    trace: ForceTrace
    keys: tuple[str, ...]
    start: np.ndarray  # case units, the start values of the keys
    scale: np.ndarray  # case units per unit of θ
    coupled: int  # index of platform.friction_static fitted as μ_s − μ >= 0, or −1
    sigma0: float  # N, the residual scale (noise level of the trace)
    averaged: bool = False  # the period-averaged (ripple-free) forward model
    evaluations: int = 0
    cache: dict[bytes, TraceForce] = field(default_factory=dict)

    @property
    def period(self) -> float:
        return self.case.period

    def values(self, theta: np.ndarray) -> np.ndarray:
        """Case-unit values of the keys at θ (μ_s = μ + excess when both are fitted)."""
        p = self.scale * theta[: len(self.keys)]
        if self.coupled >= 0:
            p[self.coupled] += p[self.keys.index("platform.friction")]
        return p

    def value_jacobian(self) -> np.ndarray:
        """∂p/∂θ (constant: the map θ → p is linear)."""
        a = np.diag(self.scale)
        if self.coupled >= 0:
            i = self.keys.index("platform.friction")
            a[self.coupled, i] = self.scale[i]
        return a

    def case_at(self, theta: np.ndarray) -> Case:
        return replace_dotted(
            self.case, dict(zip(self.keys, self.values(theta).tolist(), strict=True))
        )

    def model(self, theta: np.ndarray) -> TraceForce:
        key = theta.tobytes() + bytes([self.averaged])
        if key not in self.cache:
            if len(self.cache) > 8:
                self.cache.clear()
            self.evaluations += 1
            tc = float(theta[-2]) * self.period
            c = float(theta[-1]) * self.sigma0
            self.cache[key] = trace_force(
                self.case_at(theta), self.trace.time, tc, c, averaged=self.averaged
            )
        return self.cache[key]

    def residuals(self, theta: np.ndarray) -> np.ndarray:
        try:
            f = self.model(theta).force
        except (ForwardModelError, ParameterError):
            f = np.full_like(self.trace.force, float(theta[-1]) * self.sigma0)
            f += 10.0 * (np.max(self.trace.force) - np.min(self.trace.force))
        return (f - self.trace.force) / self.sigma0

    def jacobian(self, theta: np.ndarray, held: Sequence[int] = ()) -> np.ndarray:
        """∂r/∂θ: forward differences for the keys, exact for t_c and c (``held``: key
        columns left at 0, not simulated)."""
        n = len(self.keys)
        jac = np.zeros((self.trace.samples, n + 2))
        try:
            base = self.model(theta)
        except (ForwardModelError, ParameterError):
            return np.zeros((self.trace.samples, n + 2))
        for i in range(n):
            if i in held:
                continue
            step = FD_STEP * max(abs(float(theta[i])), 1.0)
            for sign in (1.0, -1.0):
                th = theta.copy()
                th[i] += sign * step
                try:
                    jac[:, i] = sign * (self.model(th).force - base.force) / step
                    break
                except (ForwardModelError, ParameterError):
                    jac[:, i] = 0.0
        jac[:, n] = -base.slope * self.period
        jac[:, n + 1] = self.sigma0
        return jac / self.sigma0


def _problem(case: Case, trace: ForceTrace, keys: tuple[str, ...]) -> _Problem:
    start = np.array([_case_value(case, k) for k in keys], dtype=float)
    scale = np.array(
        [max(abs(v), FIT_KEYS[k].floor) for k, v in zip(keys, start, strict=True)], dtype=float
    )
    coupled = -1
    if "platform.friction_static" in keys and "platform.friction" in keys:
        coupled = keys.index("platform.friction_static")
        scale[coupled] = scale[keys.index("platform.friction")]
    sigma0 = noise_level(trace.force)
    span = float(np.max(trace.force) - np.min(trace.force))
    sigma0 = max(sigma0, 1e-6 * span, 1e-12)
    return _Problem(case, trace, keys, start, scale, coupled, sigma0)


def _case_value(case: Case, key: str) -> float:
    table, _, name = key.partition(".")
    if key == "platform.friction_static":
        return float(case.platform.mu_s)
    return float(getattr(getattr(case, table), name))


def _bounds(prob: _Problem) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(θ0, lower, upper) of the keys (the t_c and c parts are filled by the caller)."""
    lo, hi, th0 = [], [], []
    for i, key in enumerate(prob.keys):
        spec = FIT_KEYS[key]
        v, s = prob.start[i], prob.scale[i]
        low = spec.low if spec.low is not None else v / RANGE_FACTOR
        high = spec.high if spec.high is not None else max(v, spec.floor) * RANGE_FACTOR
        if spec.low is not None and spec.high is None:
            high = max(v, spec.floor) * RANGE_FACTOR
        if key == "platform.friction_static":
            if prob.coupled == i:  # the excess μ_s − μ >= 0
                mu = float(prob.start[prob.keys.index("platform.friction")])
                lo.append(0.0)
                hi.append((high - mu) / s)
                th0.append((v - mu) / s)
                continue
            low = max(low, float(prob.case.platform.friction))
        if key == "platform.friction" and "platform.friction_static" not in prob.keys:
            if prob.case.platform.friction_static is not None:
                high = min(high, float(prob.case.platform.friction_static))
        lo.append(low / s)
        hi.append(high / s)
        th0.append(v / s)
    lower, upper = np.array(lo), np.array(hi)
    theta0 = np.clip(np.array(th0), lower, upper)
    return theta0, lower, upper


def _scan_contact(
    prob: _Problem, theta_keys: np.ndarray, lo: float, hi: float, points: int
) -> tuple[float, float]:
    """(t_c, c) minimising the residual over t_c in [lo, hi] at fixed keys: a scan, refined.

    The model at the keys is simulated once, for the earliest t_c; each candidate t_c
    then costs one interpolation, the offset c its closed form (the mean residual).
    """
    t, y = prob.trace.time, prob.trace.force
    T = prob.period
    theta = np.concatenate([theta_keys, [lo / T, 0.0]])
    base = prob.model(theta)
    sim = base.simulation
    at = prob.case_at(theta)
    k, b = at.manipulator.stiffness, at.manipulator.damping
    s_c = base.start_delay
    integral = _cumulative(sim)

    def rss(tc: float) -> tuple[float, float]:
        s = t - tc + s_c
        f = _averaged(sim, s, T, integral)[0] if prob.averaged else _sample(sim, k, b, s)[0]
        c = float(np.mean(y - f))
        return float(np.sum((y - f - c) ** 2)), c

    grid = np.linspace(lo, hi, points)
    best = int(np.argmin([rss(float(tc))[0] for tc in grid]))
    step = grid[1] - grid[0]
    fine = np.linspace(max(grid[best] - step, lo), min(grid[best] + step, hi), 21)
    tc = float(fine[int(np.argmin([rss(float(x))[0] for x in fine]))])
    return tc, rss(tc)[1]


def _fit(
    prob: _Problem,
    theta0: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    tol: float,
    held: Sequence[int] = (),
) -> Any:
    """least_squares (trf) from θ0 with the key variables ``held`` fixed at θ0."""
    free = np.array([i not in held for i in range(len(theta0))])

    def full(x: np.ndarray) -> np.ndarray:
        theta = theta0.copy()
        theta[free] = x
        return theta

    sol = least_squares(
        lambda x: prob.residuals(full(x)),
        theta0[free],
        jac=lambda x: prob.jacobian(full(x), held)[:, free],
        bounds=(lower[free], upper[free]),
        method="trf",
        x_scale=1.0,
        ftol=tol,
        xtol=tol,
        gtol=tol,
        max_nfev=60,
    )
    sol.x = full(sol.x)
    return sol


#: keys that act mainly on the ripple's shape, not on the period-averaged force: held at
#: their start values in the averaged stage (it cannot see them)
RIPPLE_KEYS = ("manipulator.damping", "platform.friction_static")


def _ripple_keys(prob: _Problem) -> tuple[int, ...]:
    held = tuple(i for i, k in enumerate(prob.keys) if k in RIPPLE_KEYS)
    return held if len(held) < len(prob.keys) else ()


def _check_keys(case: Case, fit: Sequence[str] | str) -> tuple[str, ...]:
    keys = tuple(k.strip() for k in fit.split(",")) if isinstance(fit, str) else tuple(fit)
    if not keys:
        raise ValueError("fit: name at least one case key")
    for key in keys:
        if key not in FIT_KEYS:
            raise ValueError(f"fit: {key!r} cannot be fitted (choose from {', '.join(FIT_KEYS)})")
    if len(set(keys)) != len(keys):
        raise ValueError(f"fit: a key is named twice in {', '.join(keys)}")
    if "manipulator.damping" in keys and case.manipulator.damping_model == "loss_factor":
        raise ValueError(
            'fit: manipulator.damping follows the loss factor (damping_model = "loss_factor")'
        )
    return keys


def identify(
    case: Case,
    trace: ForceTrace | tuple[np.ndarray, np.ndarray],
    fit: Sequence[str] | str = DEFAULT_FIT,
) -> IdentificationResult:
    """Maximum-likelihood estimates of the ``fit`` case keys from a force trace.

    Parameters
    ----------
    case : the known parameters and the start values of the fitted keys.
    trace : a :class:`ForceTrace` (or ``(time, force)`` arrays, s and N).
    fit : dotted case keys among :data:`FIT_KEYS` (default μ and k), or one string of
        them separated by commas.

    Returns
    -------
    IdentificationResult with status "ok", "not_identifiable" (some keys reported as
    None, the others valid), "model_mismatch" (the fit is not one the trace supports:
    residual above the trace's own noise, an estimate on the edge of its range or of
    the contact window, an offset that is not the baseline) or "failed" (module
    docstring for the estimator, the checks and the uncertainty).  Raises
    ``ValueError`` for keys that cannot be fitted and :class:`TraceCheckError` (a
    ``ValueError``) for a trace that cannot be a push of the case
    (:func:`~centripush.problems.force_trace.check_trace`).
    """
    if not isinstance(trace, ForceTrace):
        trace = ForceTrace(*trace)
    keys = _check_keys(case, fit)
    check_trace(case, trace)
    onset = contact_onset(trace, case.period)
    used, note = fit_window(trace, onset, case.period)
    result = _identify(case, used, keys, [], onset)
    if note:
        result = replace(result, message=f"{result.message}; {note}")
    if result.status == IdentificationStatus.FAILED:
        return result
    return _judge(result, keys, onset)


def _identify(
    case: Case, trace: ForceTrace, keys: tuple[str, ...], held: list[str], onset: ContactOnset
) -> IdentificationResult:
    starts = {k: _case_value(case, k) for k in keys}
    free = tuple(k for k in keys if k not in held)
    prob = _problem(case, trace, free)
    th_keys, lower, upper = _bounds(prob)
    T = case.period
    # the contact time stays in the window the trace itself gives (contact_onset)
    lo_tc, hi_tc = onset.low, onset.high
    lower = np.concatenate([lower, [lo_tc / T, -np.inf]])
    upper = np.concatenate([upper, [hi_tc / T, np.inf]])
    try:
        # 1. the period-averaged model: a cost without the ripple's local minima every T,
        # started from the best scan point at the case values and from the trace's own
        # onset when they differ by more than a few periods (a two-point multistart)
        prob.averaged = True
        tc0, c0 = _scan_contact(prob, th_keys, lo_tc, hi_tc, SCAN_POINTS)
        starts_tc = [tc0]
        if abs(onset.time - tc0) > PHASE_PERIODS * T and lo_tc <= onset.time <= hi_tc:
            starts_tc.append(onset.time)
        best1 = None
        for tc_start in starts_tc:
            theta0 = np.concatenate([th_keys, [tc_start / T, c0 / prob.sigma0]])
            one = _fit(prob, np.clip(theta0, lower, upper), lower, upper, STAGE1_TOL,
                       _ripple_keys(prob))  # fmt: skip
            if best1 is None or one.cost < best1.cost:
                best1 = one
        assert best1 is not None
        theta1 = best1.x
        # 2. the ripple's phase: scan t_c within a few periods with the exact model
        prob.averaged = False
        tc1 = float(theta1[-2]) * T
        lo1, hi1 = max(tc1 - PHASE_PERIODS * T, lo_tc), min(tc1 + PHASE_PERIODS * T, hi_tc)
        tc2, c2 = _scan_contact(prob, theta1[:-2], lo1, hi1, 40 * PHASE_PERIODS)
    except (ForwardModelError, ParameterError) as exc:
        return _failed(case, trace, keys, starts, f"the forward model fails: {exc}")
    theta2 = np.clip(np.concatenate([theta1[:-2], [tc2 / T, c2 / prob.sigma0]]), lower, upper)
    # 3. the exact model; the wells one period apart (the steady orbit repeats, only the
    # slow rise tells them apart) compared at the fitted keys, the fit moved to a better one
    sol = _fit(prob, theta2, lower, upper, FIT_TOL)
    theta = sol.x
    for _ in range(PHASE_PERIODS):
        tc = float(theta[-2]) * T
        lo1, hi1 = max(tc - PHASE_PERIODS * T, lo_tc), min(tc + PHASE_PERIODS * T, hi_tc)
        try:
            tc3, c3 = _scan_contact(prob, theta[:-2], lo1, hi1, 40 * PHASE_PERIODS)
        except (ForwardModelError, ParameterError):
            break
        if abs(tc3 - tc) < 0.5 * T:
            break
        theta3 = np.clip(np.concatenate([theta[:-2], [tc3 / T, c3 / prob.sigma0]]), lower, upper)
        if float(np.sum(prob.residuals(theta3) ** 2)) >= 2.0 * sol.cost:
            break
        better = _fit(prob, theta3, lower, upper, FIT_TOL)
        if better.cost >= sol.cost:
            break
        sol, theta = better, better.x
    try:
        model = prob.model(theta)
    except (ForwardModelError, ParameterError) as exc:
        return _failed(case, trace, keys, starts, f"the forward model fails at the estimate: {exc}")
    if sol.status < 0:
        return _failed(
            case, trace, keys, starts, f"least squares failed: {sol.message}", model.force
        )
    res = trace.force - model.force
    n, npar = trace.samples, len(free) + 2
    rss = float(res @ res)
    sigma = math.sqrt(rss / max(n - npar, 1))
    # Fisher information in θ: J_θᵀ J_θ / σ² with J_θ = ∂F/∂θ (N per unit θ); the t_c
    # column is the slope of the period-averaged force (module docstring, "wells")
    j_theta = prob.jacobian(theta) * prob.sigma0
    s_model = trace.time - float(theta[-2]) * T + model.start_delay
    j_theta[:, len(free)] = -_averaged(model.simulation, s_model, T)[1] * T
    a = np.eye(npar)
    a[: len(free), : len(free)] = prob.value_jacobian()
    a[len(free), len(free)] = T
    a[-1, -1] = prob.sigma0
    # scale columns to unit norm for a meaningful singular-value test
    norms = np.linalg.norm(j_theta, axis=0)
    norms = np.where(norms > 0, norms, 1.0)
    _, sv, vt = np.linalg.svd(j_theta / norms, full_matrices=False)
    null = sv < SINGULAR_RATIO * sv[0]
    inv = np.where(null, 0.0, 1.0 / np.where(null, 1.0, sv) ** 2)
    cov_scaled = (vt.T * inv) @ vt * sigma**2
    cov_theta = cov_scaled / np.outer(norms, norms)
    cov = a @ cov_theta @ a.T
    se = np.sqrt(np.maximum(np.diag(cov), 0.0))
    values = prob.values(theta)
    null_load = (np.abs(vt[null]) > 0.1).any(axis=0) if null.any() else np.zeros(npar, dtype=bool)
    not_id: dict[str, str] = {}
    width = upper[: len(free)] - lower[: len(free)]
    at_bound = (theta[: len(free)] <= lower[: len(free)] + BOUND_TOL * width) | (
        theta[: len(free)] >= upper[: len(free)] - BOUND_TOL * width
    )
    for i, key in enumerate(free):
        rel = se[i] / abs(values[i]) if values[i] != 0 else math.inf
        if i == prob.coupled:  # μ_s fitted with μ: can the trace tell μ_s − μ from 0?
            excess = float(theta[i]) * prob.scale[i]
            se_excess = math.sqrt(max(float(cov_theta[i, i]), 0.0)) * prob.scale[i]
            rel = se_excess / excess if excess > 0 else math.inf
        if null_load[i]:
            not_id[key] = "lies in a singular direction of the Fisher information"
        elif not rel <= IDENTIFIABLE_RELATIVE_ERROR:
            what = "of μ_s − μ " if i == prob.coupled else ""
            not_id[key] = (
                f"its relative standard error {what}is {rel:.3g} > "
                f"{IDENTIFIABLE_RELATIVE_ERROR:.3g}"
            )
        elif at_bound[i] and (key in RIPPLE_KEYS or sol.status == 0):
            edge = "μ_s = μ" if i == prob.coupled else f"{values[i]:.6g}"
            not_id[key] = f"the fit ran to the end of its range ({edge})"
    if sol.status == 0 and not not_id:  # out of evaluations, and not for want of information
        return _failed(
            case, trace, keys, starts, f"least squares did not converge: {sol.message}", model.force
        )
    if not_id and len(not_id) < len(free):
        sub = _identify(case, trace, keys, held + list(not_id), onset)
        reasons = "; ".join(
            f"{k} is not identifiable from this trace ({r})" for k, r in not_id.items()
        )
        held_txt = ", ".join(f"{k} = {starts[k]:.6g}" for k in not_id)
        msg = f"{reasons}; held at the case value ({held_txt}) while fitting the others"
        if sub.status == IdentificationStatus.FAILED:
            return sub
        extra = "" if sub.status == IdentificationStatus.OK else "; " + sub.message
        return _replace_status(sub, IdentificationStatus.NOT_IDENTIFIABLE, msg + extra)
    names = (*keys, "contact_time", "sensor_offset")
    full_index = {name: i for i, name in enumerate((*free, "contact_time", "sensor_offset"))}
    std = np.where(se > 0, se, 1.0)
    corr_free = cov / np.outer(std, std)
    correlation: list[list[float | None]] = []
    for ri in names:
        row: list[float | None] = []
        for cj in names:
            if ri in full_index and cj in full_index and ri not in not_id and cj not in not_id:
                row.append(float(corr_free[full_index[ri], full_index[cj]]))
            else:
                row.append(None)
        correlation.append(row)
    estimates: dict[str, float | None] = {}
    std_errors: dict[str, float | None] = {}
    for key in keys:
        if key in full_index and key not in not_id:
            estimates[key] = float(values[full_index[key]])
            std_errors[key] = float(se[full_index[key]])
        else:
            estimates[key] = None
            std_errors[key] = None
    fitted_case = prob.case_at(theta) if not not_id else case
    if not_id:  # every key: nothing identifiable
        status = IdentificationStatus.NOT_IDENTIFIABLE
        message = "; ".join(
            f"{k} is not identifiable from this trace ({r})" for k, r in not_id.items()
        )
    else:
        status = IdentificationStatus.OK
        message = (
            f"converged after {prob.evaluations} model evaluations; "
            f"residual rms {math.sqrt(rss / n) * 1e3:.3g} mN"
        )
    return IdentificationResult(
        status=status,
        message=message,
        estimates=estimates,
        std_errors=std_errors,
        correlation=correlation,
        contact_time=float(theta[-2] * T),
        contact_time_std=float(se[-2]),
        sensor_offset=float(theta[-1] * prob.sigma0),
        sensor_offset_std=float(se[-1]),
        noise_std=sigma,
        residual_rms=math.sqrt(rss / n),
        samples=n,
        parameters=names,
        case=fitted_case,
        start_values=starts,
        time=trace.time,
        force=trace.force,
        fit=model.force,
        iterations=prob.evaluations,
        source=trace.source,
        on_bound=tuple(k for i, k in enumerate(free) if at_bound[i] and k not in not_id),
    )


# -- the verdict: goodness of fit and plausibility --------------------------------------
#: the gate: a residual (noise_std) more than this factor above the trace's own noise
#: level is a model mismatch ...
MISMATCH_RATIO = 1.25
#: ... or more than this many standard deviations of the ratio's sampling spread above 1
#: when the noise level rests on few samples (docs/identification.md, "The verdict")
MISMATCH_SIGMAS = 4.0
#: a fitted offset further than this many standard errors from the pre-contact baseline
#: is implausible
OFFSET_SIGMAS = 5.0
#: a fixed key is named as a possible cause when freeing it would lower the χ² by this
#: much (its score statistic, in units of the trace's noise)
CAUSE_CHI2 = 25.0
#: the fixed keys the score test of a mismatch looks at (beside the fittable ones)
CAUSE_KEYS = (*FIT_KEYS, "actuator.speed")


def _gate(result: IdentificationResult, onset: ContactOnset) -> tuple[float, float]:
    """(ratio, limit): noise_std / the trace's own noise, and the largest ratio a right
    model gives.  ln(ratio) has the sampling spread s² = 1/(2(N − P)) + spread², the
    second term that of :func:`noise_level` over its samples; the limit is
    max(MISMATCH_RATIO, exp(MISMATCH_SIGMAS · s))."""
    assert result.noise_std is not None
    npar = len(result.parameters)
    spread = math.sqrt(1.0 / (2.0 * max(result.samples - npar, 1)) + onset.noise_spread**2)
    limit = max(MISMATCH_RATIO, math.exp(MISMATCH_SIGMAS * spread))
    return result.noise_std / max(onset.noise, 1e-300), limit


def _what_misfits(result: IdentificationResult, onset: ContactOnset) -> str:
    """Which part of the push the model cannot reproduce: the steady mean level, the
    transient's shape or the ripple within a period (the largest excess χ²)."""
    assert result.contact_time is not None
    case = result.case
    T = case.period
    r = result.residuals
    t = result.time
    sigma2 = onset.noise**2
    after = t >= result.contact_time
    idx = np.floor((t[after] - result.contact_time) / T).astype(np.int64)
    if len(idx) == 0:
        return "the push"
    counts = np.bincount(idx).astype(float)
    sums = np.bincount(idx, r[after])
    means = np.where(counts > 0, sums / np.where(counts > 0, counts, 1.0), 0.0)
    fast = float(np.sum((r[after] - means[idx]) ** 2)) / sigma2 - float(
        np.sum(counts - (counts > 0))
    )
    rise_end = 3.0 * max(onset.rise_time, T)
    block_t = (np.arange(len(counts)) + 0.5) * T
    rise = block_t < rise_end
    slow = counts * means**2 / sigma2 - (counts > 0)
    parts = {
        "rise": float(np.sum(slow[rise])),
        "steady": float(np.sum(slow[~rise])),
        "ripple": fast,
    }
    worst = max(parts, key=lambda k: parts[k])
    if worst == "steady":
        mean = float(np.sum(sums[~rise]) / max(np.sum(counts[~rise]), 1.0))
        side = "below" if mean > 0 else "above"
        return (
            f"the steady mean force level (the model lies {abs(mean) * 1e3:.3g} mN {side} "
            f"the trace over the push after {rise_end:.3g} s of contact)"
        )
    if worst == "rise":
        return f"the transient's shape (the rise over the first {rise_end:.3g} s of contact)"
    return "the ripple's shape within a period"


def _causes(
    result: IdentificationResult, keys: tuple[str, ...], onset: ContactOnset
) -> tuple[str, tuple[str, ...]]:
    """The fixed case keys whose freeing would explain the residual: the score test.

    For each fixed key q, the Δχ² = (rᵀ P j)² / (σ² jᵀ P j) of its model-force column
    j = ∂F/∂q (forward difference), P the projection off the fitted columns (the fitted
    keys, t_c, c); listed when above :data:`CAUSE_CHI2`, largest first.
    """
    assert result.contact_time is not None and result.sensor_offset is not None
    case, t = result.case, result.time
    tc, c = result.contact_time, result.sensor_offset

    def column(key: str) -> np.ndarray | None:
        value = _case_value(case, key)
        step = 1e-4 * max(abs(value), FIT_KEYS[key].floor if key in FIT_KEYS else 0.0, 1e-12)
        try:
            moved = replace_dotted(case, {key: value + step})
            return (trace_force(moved, t, tc, c).force - result.fit) / step
        except (ForwardModelError, ParameterError, ValueError):
            return None

    base = trace_force(case, t, tc, c)
    cols = [-base.slope, np.ones_like(t)]
    for key in keys:
        if result.estimates.get(key) is not None:
            j = column(key)
            if j is not None:
                cols.append(j)
    fitted = np.column_stack(cols)
    r = result.residuals
    found = []
    for key in CAUSE_KEYS:
        if key in keys or (key == "platform.friction_static" and case.platform.friction_static
                           is None):  # fmt: skip
            continue
        j = column(key)
        if j is None:
            continue
        coef = np.linalg.lstsq(fitted, j, rcond=None)[0]
        pj = j - fitted @ coef
        norm2 = float(pj @ pj)
        if norm2 <= 0.0:
            continue
        chi2 = float(r @ pj) ** 2 / (norm2 * onset.noise**2)
        if chi2 >= CAUSE_CHI2:
            found.append((chi2, key))
    if not found:
        return (
            "no single fixed case key explains it (something outside the case: a platform "
            "not at rest at contact, a drifting sensor, a different contact?)",
            (),
        )
    found.sort(reverse=True)
    listed = ", ".join(f"{k} (Δχ² {x:,.0f})" for x, k in found)
    text = f"fixed keys that could be the cause, by the χ² their freeing would gain: {listed}"
    return text, tuple(k for _, k in found)


def _judge(
    result: IdentificationResult, keys: tuple[str, ...], onset: ContactOnset
) -> IdentificationResult:
    """The verdict on a fit: the gate against the trace's own noise, then plausibility.

    A residual above the gate, a fitted key on the edge of its range, a contact time on
    the edge of its window, or an offset that is not the pre-contact baseline give
    ``model_mismatch`` with the reasons (and, for the gate, what the model misses and
    which fixed keys could explain it); the estimates stay in the result, but the status
    says they cannot be built on.
    """
    result = replace(result, noise_reference=onset.noise, onset=onset)
    T = result.case.period
    assert result.contact_time is not None and result.sensor_offset is not None
    problems: list[str] = []
    causes: tuple[str, ...] = ()
    ratio, limit = _gate(result, onset)
    if ratio > limit:
        why, causes = _causes(result, keys, onset)
        problems.append(
            f"the residual ({result.noise_std * 1e3:.3g} mN) is {ratio:.3g} × the trace's own "  # type: ignore[operator]
            f"noise {onset.noise * 1e3:.3g} mN (from {onset.noise_source}, "
            f"{onset.noise_samples:,} samples; at most {limit:.3g} × for a right model): the "
            f"model with its fixed keys cannot reproduce {_what_misfits(result, onset)}; {why}"
        )
    for key in result.on_bound:
        value = result.estimates[key]
        problems.append(
            f"{key} = {value:.6g} ran to the end of its search range (the trace asks for a "
            "value outside it, or a fixed key is wrong)"
        )
    tc = result.contact_time
    edge = 1e-3 * T
    if tc <= onset.low + edge or tc >= onset.high - edge:
        problems.append(
            f"the contact time {tc:.6g} s ran to the edge of its window "
            f"[{onset.low:.6g}, {onset.high:.6g}] s around the onset {onset.time:.6g} s the "
            "trace itself shows"
        )
    if onset.baseline is not None and onset.baseline_std is not None:
        se_c = result.sensor_offset_std or 0.0
        gap = result.sensor_offset - onset.baseline
        if abs(gap) > OFFSET_SIGMAS * math.hypot(se_c, onset.baseline_std):
            problems.append(
                f"the fitted sensor offset {result.sensor_offset * 1e3:.4g} mN is not the "
                f"pre-contact baseline {onset.baseline * 1e3:.4g} ± "
                f"{onset.baseline_std * 1e3:.2g} mN ({onset.pre_samples:,} samples before "
                f"{onset.low:.6g} s)"
            )
    if not problems:
        return result
    note = scale_note(result.case, onset)
    message = "; ".join([*problems, note] if note else problems)
    if result.status != IdentificationStatus.OK:
        message += f"; besides: {result.message}"
    return replace(
        result, status=IdentificationStatus.MODEL_MISMATCH, message=message, causes=causes
    )


def _replace_status(
    result: IdentificationResult, status: IdentificationStatus, message: str
) -> IdentificationResult:
    return replace(result, status=status, message=message)


def _failed(
    case: Case,
    trace: ForceTrace,
    keys: tuple[str, ...],
    starts: dict[str, float],
    message: str,
    fit: np.ndarray | None = None,
) -> IdentificationResult:
    names = (*keys, "contact_time", "sensor_offset")
    return IdentificationResult(
        status=IdentificationStatus.FAILED,
        message=message,
        estimates=dict.fromkeys(keys),
        std_errors=dict.fromkeys(keys),
        correlation=[[None] * len(names) for _ in names],
        contact_time=None,
        contact_time_std=None,
        sensor_offset=None,
        sensor_offset_std=None,
        noise_std=None,
        residual_rms=None,
        samples=trace.samples,
        parameters=names,
        case=case,
        start_values=starts,
        time=trace.time,
        force=trace.force,
        fit=np.full_like(trace.force, np.nan) if fit is None else fit,
        source=trace.source,
    )


def force_sensitivities(
    case: Case, keys: Sequence[str], time: np.ndarray, contact_time: float
) -> np.ndarray:
    """∂F/∂(keys, t_c, c) at trace times ``time`` [s]: the columns of identify's Fisher
    information, for planning (:mod:`centripush.problems.experiment_plan`).

    The forward model of :func:`trace_force` at the case values with first contact at
    ``contact_time`` [s]; columns: the keys in order (N per case unit, forward
    differences of the hybrid simulation, :data:`FD_STEP`), t_c (N/s: minus the slope of
    the period-averaged force, the "wells" rule of the module docstring) and the sensor
    offset c (1).  Raises :class:`ForwardModelError` when the case does not push.
    """
    t = np.asarray(time, dtype=float)
    prob = _problem(case, ForceTrace(t, np.zeros_like(t)), tuple(keys))
    n, T = len(prob.keys), case.period
    theta = np.concatenate([prob.start / prob.scale, [contact_time / T, 0.0]])
    model = prob.model(theta)  # raises ForwardModelError: the case does not push
    jac = prob.jacobian(theta) * prob.sigma0  # N per unit θ
    s_model = t - contact_time + model.start_delay
    cols = np.empty((len(t), n + 2))
    cols[:, :n] = jac[:, :n] @ np.linalg.inv(prob.value_jacobian())
    cols[:, n] = -_averaged(model.simulation, s_model, T)[1]
    cols[:, n + 1] = 1.0
    return cols
