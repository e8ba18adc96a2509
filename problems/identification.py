"""Identification of case parameters from measured force traces (docs/model.md §11).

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

Several traces
--------------
Traces i = 1..m, each at its own motor speed ω_i, are one joint fit: θ holds the shared
keys, then (t_c,i, c_i) per trace; each trace's forward model is the case at ω_i.  The
likelihood with every σ_i profiled out is −Σ n_i/2 · log(RSS_i / n_i); its stationary
points are those of Σ RSS_i / σ_i² at σ_i² = RSS_i / n_i, so the weights are iterated
to that fixed point (:func:`_reweight`, :data:`WEIGHT_TOL`).  The scans of the global
step run per trace; the period-averaged stage, the exact fit and the well comparison
are joint.  The Fisher information is Σ_i J_iᵀ J_i / σ_i² with the degrees-of-freedom
corrected σ_i = sqrt(RSS_i / (n_i − 2 − K n_i / N)) (K keys, N samples in all: one
trace gives N − P).  The verdict (:func:`_judge`) runs on each trace seen alone
(:attr:`IdentificationResult.traces`), the joint status is the worst
(:func:`_judge_traces`).  With one trace every step is the single-trace fit above.

Intervals
---------
Each identified key gets a 95 % interval: estimate ± 1.96 standard errors ("fisher"),
or, where that approximation is poor — an |correlation| with another key above
:data:`PROFILE_CORRELATION` (the likelihood is not quadratic along a near-confounded
direction) or an estimate within :data:`PROFILE_BOUND_SE` standard errors of its search
bound — the profile-likelihood interval ("profile"): the values whose profile
−2 log L = Σ n_i log RSS_i (every other unknown refitted, σ_i profiled) lies within
:data:`PROFILE_CHI2` (χ²₁, 95 %) of the optimum, each end found by refits stepping out
from the estimate (:func:`_profile_end`).  A key that is not identifiable gets none.

Public API: :func:`identify` → :class:`IdentificationResult` (``to_dict()``, ``plot()``),
:func:`trace_force` (the forward model), :func:`trace_sensitivity` (the model force of
one trace at one speed and its sensitivities: the columns of the Fisher information),
:class:`ForceTrace`, :func:`noise_level`, :data:`FIT_KEYS`, :data:`DEFAULT_FIT`,
:class:`IdentificationStatus`.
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
    check_speeds_in_window,
    check_trace,
    contact_onset,
    fit_window,
    noise_level,
    parse_speeds,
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
    "TraceSensitivity",
    "display_kind",
    "identify",
    "noise_level",
    "synthetic_trace",
    "trace_force",
    "trace_sensitivity",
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
#: the derivative of the model force in a key is checked with a step this many times
#: larger; where the two forward differences differ by more than ROUGH_TOL of their size,
#: the force is not differentiable there (a stiff needle's impacts move with the key) and
#: no standard error can be given for the key
ROUGH_STEP_FACTOR = 10.0
ROUGH_TOL = 0.25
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
#: a parameter loading a null direction of the Fisher matrix by more than this (in the
#: unit right singular vector) is one the traces do not determine
NULL_LOADING = 0.1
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


@dataclass(frozen=True)
class TraceSensitivity:
    """The model force of one trace at one speed and its derivatives
    (:func:`trace_sensitivity`); SI and case units."""

    force: np.ndarray  # N, F(t_i) including the sensor offset
    #: (samples, keys + 2): ∂F/∂key (N per case unit of the key), ∂F/∂t_c (N/s: the slope
    #: of the period-averaged force, as identify's Fisher information), ∂F/∂c (1)
    jacobian: np.ndarray
    parameters: tuple[str, ...]  # the columns: the keys, "contact_time", "sensor_offset"
    #: keys the force is not differentiable in here (:meth:`_Problem.rough_keys`): why
    rough: dict[str, str] = field(default_factory=dict)


def trace_sensitivity(
    case: Case,
    time: np.ndarray,
    contact_time: float,
    fit: Sequence[str] | str = DEFAULT_FIT,
    sensor_offset: float = 0.0,
) -> TraceSensitivity:
    """The model force at trace times ``time`` [s] and its sensitivities to the ``fit``
    keys, the contact time and the offset, at ``case``'s values and its speed.

    The very columns :func:`identify` builds its Fisher information from (the forward
    model :func:`trace_force`; forward differences of the hybrid simulation for the keys,
    relative step :data:`FD_STEP`; the t_c column the slope of the period-averaged force,
    module docstring "wells"), so Σ_i J_iᵀ J_i / σ_i² over planned traces (one per speed,
    each at its own case speed) is the Fisher information ``identify`` reports for them.
    Raises ``ValueError`` for keys that cannot be fitted, :class:`ForwardModelError` when
    the case does not push.
    """
    keys = check_keys(case, fit)
    t = np.asarray(time, dtype=float)
    prob = _problem(case, [case], [ForceTrace(t, np.zeros_like(t), "<planned>")], keys)
    th_keys, _, _ = _bounds(prob)
    theta = np.concatenate([th_keys, [contact_time / case.period, sensor_offset / prob.sigma0[0]]])
    raw = prob.jacobian(theta)
    jac = prob.fisher_jacobian(theta, raw) @ np.linalg.inv(prob.physical_jacobian())
    return TraceSensitivity(
        force=prob.model(theta).force,
        jacobian=jac,
        parameters=(*keys, "contact_time", "sensor_offset"),
        rough={keys[k]: rough_reason(share) for k, share in prob.rough_keys(theta, raw).items()},
    )


def rough_reason(share: float) -> str:
    """Why a key the force is not differentiable in has no standard error."""
    return (
        f"the model force is not smooth in it here: its derivatives at two steps differ by "
        f"{100 * share:.0f} % (impacts that move with it, e.g. a stiff needle's)"
    )


# -- the estimation problem ------------------------------------------------------------
@dataclass(frozen=True)
class IdentificationResult:
    """Result of :func:`identify` (docs/model.md §11); SI units throughout.

    ``estimates`` and ``std_errors`` map the fitted case keys to their values (None for
    a key that is not identifiable); ``correlation`` is the correlation matrix over
    :attr:`parameters` (the fitted keys in order, then ``contact_time`` and
    ``sensor_offset``, or ``traces[i].contact_time`` and ``traces[i].sensor_offset`` per
    trace of a joint fit; rows and columns of keys that are not identifiable are None).
    A joint fit of several traces has the per-trace values in :attr:`traces` (each an
    IdentificationResult seen from that trace, with its own verdict) and None for the
    top-level ``contact_time``, ``sensor_offset``, ``noise_std`` and ``residual_rms``;
    its ``time``, ``force`` and ``fit`` are the traces one after the other.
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
    #: the 95 % interval of each fitted key (None: not identifiable), case units
    intervals: dict[str, tuple[float, float] | None] = field(default_factory=dict)
    #: how each interval was found: "fisher" (estimate ± 1.96 std errors) or "profile"
    #: (the profile likelihood; module docstring, "Intervals")
    interval_method: dict[str, str | None] = field(default_factory=dict)
    #: several traces: the fit seen from each trace (its own contact time, offset, noise,
    #: fit and verdict); () for one trace, whose values are the top-level ones
    traces: tuple[IdentificationResult, ...] = field(default=(), repr=False)

    @property
    def trace_results(self) -> tuple[IdentificationResult, ...]:
        """The fit seen from each trace: :attr:`traces`, or (self,) for one trace."""
        return self.traces or (self,)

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
            "intervals": {
                k: None if v is None else [float(v[0]), float(v[1])]
                for k, v in self.intervals.items()
            },
            "interval_method": dict(self.interval_method),
            "correlation": [list(row) for row in self.correlation],
            "parameters": list(self.parameters),
            "contact_time": self.contact_time,
            "sensor_offset": self.sensor_offset,
            "noise_std": self.noise_std,
            "residual_rms": self.residual_rms,
            "samples": self.samples,
            "message": self.message,
            "traces": [
                {
                    "file": view.source,
                    "speed": view.case.actuator.speed,
                    "samples": view.samples,
                    "contact_time": view.contact_time,
                    "sensor_offset": view.sensor_offset,
                    "noise_std": view.noise_std,
                    "residual_rms": view.residual_rms,
                    "status": view.status.value,
                }
                for view in self.trace_results
            ],
        }

    def plot(self) -> Figure:
        """A figure of every trace with the fitted model force, and its residuals (mN
        against ms): one pair of panels per trace.

        Built on :class:`matplotlib.figure.Figure` directly: pyplot and the global
        backend are left alone.
        """
        from matplotlib.figure import Figure

        views = self.trace_results
        fig = Figure(figsize=(8.0, 5.5 * len(views)), layout="constrained")
        axes = fig.subplots(2 * len(views), 1, height_ratios=(2.2, 1.0) * len(views))
        for i, view in enumerate(views):
            view._plot_pair(axes[2 * i], axes[2 * i + 1], several=len(views) > 1)
        return fig

    def _plot_pair(self, top: Any, bottom: Any, *, several: bool) -> None:
        """The trace with its fit (``top``) and the residuals (``bottom``)."""
        bottom.sharex(top)
        top.tick_params(labelbottom=False)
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
        speed = f" at ω = {self.case.actuator.speed:.5g} rad/s" if several else ""
        top.set_title(f"{_name(self.source)}{speed}: {self.status.value}", fontsize=10)
        bottom.axhline(0.0, color="k", lw=0.6)
        bottom.set_ylabel("residual [mN]")
        bottom.set_xlabel("time t [ms]")


@dataclass
class _Problem:
    """Variables θ of the least-squares problem: the scaled keys, then per trace t_c / T_i
    and c / σ̂_i (:meth:`tc_index`).

    The residuals of trace i are (F − y) / (σ̂_i / w_i): σ̂_i the trace's noise level (the
    scale of its offset), w_i = σ̂_i / σ_i its weight in the joint likelihood, σ_i its
    noise standard deviation at the current estimate (1 for one trace: the weight does
    not move the optimum).
    """

    case: Case
    traces: tuple[ForceTrace, ...]
    cases: tuple[Case, ...]  # the case at each trace's motor speed
    keys: tuple[str, ...]
    start: np.ndarray  # case units, the start values of the keys
    scale: np.ndarray  # case units per unit of θ
    coupled: int  # index of platform.friction_static fitted as μ_s − μ >= 0, or −1
    sigma0: np.ndarray  # N per trace, the residual scale (noise level of the trace)
    weight: np.ndarray  # per trace, w_i = σ̂_i / σ_i
    averaged: bool = False  # the period-averaged (ripple-free) forward model
    evaluations: int = 0
    cache: dict[bytes, TraceForce] = field(default_factory=dict)

    def period(self, i: int) -> float:
        return self.cases[i].period

    def tc_index(self, i: int) -> int:
        """Index of trace i's t_c / T_i in θ (its c / σ̂_i follows)."""
        return len(self.keys) + 2 * i

    def rows(self, i: int) -> slice:
        """Rows of trace i in the stacked residual vector."""
        start = sum(tr.samples for tr in self.traces[:i])
        return slice(start, start + self.traces[i].samples)

    @property
    def samples(self) -> int:
        return sum(tr.samples for tr in self.traces)

    def residual_scale(self, i: int) -> float:
        return float(self.sigma0[i] / self.weight[i])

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

    def case_at(self, theta: np.ndarray, i: int | None = None) -> Case:
        """The case with the keys at θ (at trace i's speed; the given case for None)."""
        base = self.case if i is None else self.cases[i]
        return replace_dotted(base, dict(zip(self.keys, self.values(theta).tolist(), strict=True)))

    def model(self, theta: np.ndarray, i: int = 0) -> TraceForce:
        j = self.tc_index(i)
        key = theta[: len(self.keys)].tobytes() + theta[j : j + 2].tobytes()
        key += bytes([self.averaged, i % 256])
        if key not in self.cache:
            if len(self.cache) > 8 * len(self.traces):
                self.cache.clear()
            self.evaluations += 1
            tc = float(theta[j]) * self.period(i)
            c = float(theta[j + 1]) * self.sigma0[i]
            self.cache[key] = trace_force(
                self.case_at(theta, i), self.traces[i].time, tc, c, averaged=self.averaged
            )
        return self.cache[key]

    def rss(self, theta: np.ndarray) -> np.ndarray:
        """Σ (y − F)² of every trace at θ [N²] (∞ where the forward model fails)."""
        out = np.full(len(self.traces), np.inf)
        for i, trace in enumerate(self.traces):
            try:
                r = trace.force - self.model(theta, i).force
            except (ForwardModelError, ParameterError):
                continue
            out[i] = float(r @ r)
        return out

    def residuals(self, theta: np.ndarray) -> np.ndarray:
        parts = []
        for i, trace in enumerate(self.traces):
            try:
                f = self.model(theta, i).force
            except (ForwardModelError, ParameterError):
                f = np.full_like(trace.force, float(theta[self.tc_index(i) + 1]) * self.sigma0[i])
                f += 10.0 * (np.max(trace.force) - np.min(trace.force))
            parts.append((f - trace.force) / self.residual_scale(i))
        return parts[0] if len(parts) == 1 else np.concatenate(parts)

    def jacobian(
        self, theta: np.ndarray, held: Sequence[int] = (), step_factor: float = 1.0
    ) -> np.ndarray:
        """∂r/∂θ: forward differences for the keys (relative step ``step_factor`` ×
        :data:`FD_STEP`), exact for t_c and c (``held``: key columns left at 0, not
        simulated)."""
        n = len(self.keys)
        jac = np.zeros((self.samples, n + 2 * len(self.traces)))
        for i in range(len(self.traces)):
            block = jac[self.rows(i)]
            try:
                base = self.model(theta, i)
            except (ForwardModelError, ParameterError):
                continue
            for k in range(n):
                if k in held:
                    continue
                step = step_factor * FD_STEP * max(abs(float(theta[k])), 1.0)
                for sign in (1.0, -1.0):
                    th = theta.copy()
                    th[k] += sign * step
                    try:
                        block[:, k] = sign * (self.model(th, i).force - base.force) / step
                        break
                    except (ForwardModelError, ParameterError):
                        block[:, k] = 0.0
            j = self.tc_index(i)
            block[:, j] = -base.slope * self.period(i)
            block[:, j + 1] = self.sigma0[i]
            block /= self.residual_scale(i)
        return jac

    def rough_keys(self, theta: np.ndarray, fine: np.ndarray) -> dict[int, float]:
        """The key columns whose forward differences at the step (``fine``, this
        problem's :meth:`jacobian` at ``theta``) and at :data:`ROUGH_STEP_FACTOR` times it
        differ by more than :data:`ROUGH_TOL` of their norm, with that share: the model
        force is not differentiable in them at ``theta`` (impacts that move with the key),
        so their Fisher information means nothing."""
        coarse = self.jacobian(theta, step_factor=ROUGH_STEP_FACTOR)
        out = {}
        for k in range(len(self.keys)):
            size = float(np.linalg.norm(fine[:, k]))
            if size > 0.0:
                share = float(np.linalg.norm(coarse[:, k] - fine[:, k])) / size
                if share > ROUGH_TOL:
                    out[k] = share
        return out

    def fisher_jacobian(self, theta: np.ndarray, jac: np.ndarray | None = None) -> np.ndarray:
        """∂F/∂θ [N per unit θ] at the sample times of every trace, its t_c columns the
        slope of the period-averaged force (module docstring, "wells"); ``jac``: this
        problem's :meth:`jacobian` at ``theta`` when already computed (not changed)."""
        jac = self.jacobian(theta) if jac is None else jac.copy()
        for i, trace in enumerate(self.traces):
            rows = self.rows(i)
            jac[rows] *= self.residual_scale(i)
            model = self.model(theta, i)
            T = self.period(i)
            j = self.tc_index(i)
            s_model = trace.time - float(theta[j]) * T + model.start_delay
            jac[rows, j] = -_averaged(model.simulation, s_model, T)[1] * T
        return jac

    def physical_jacobian(self) -> np.ndarray:
        """∂(keys, t_c, c …)/∂θ: the map from θ to the physical unknowns (case units, s, N)."""
        npar = len(self.keys) + 2 * len(self.traces)
        a = np.eye(npar)
        a[: len(self.keys), : len(self.keys)] = self.value_jacobian()
        for i in range(len(self.traces)):
            j = self.tc_index(i)
            a[j, j] = self.period(i)
            a[j + 1, j + 1] = self.sigma0[i]
        return a


def _problem(
    case: Case, cases: Sequence[Case], traces: Sequence[ForceTrace], keys: tuple[str, ...]
) -> _Problem:
    start = np.array([case_value(case, k) for k in keys], dtype=float)
    scale = np.array(
        [max(abs(v), FIT_KEYS[k].floor) for k, v in zip(keys, start, strict=True)], dtype=float
    )
    coupled = -1
    if "platform.friction_static" in keys and "platform.friction" in keys:
        coupled = keys.index("platform.friction_static")
        scale[coupled] = scale[keys.index("platform.friction")]
    sigma0 = []
    for trace in traces:
        level = noise_level(trace.force)
        span = float(np.max(trace.force) - np.min(trace.force))
        sigma0.append(max(level, 1e-6 * span, 1e-12))
    return _Problem(
        case,
        tuple(traces),
        tuple(cases),
        keys,
        start,
        scale,
        coupled,
        np.array(sigma0),
        np.ones(len(traces)),
    )


def case_value(case: Case, key: str) -> float:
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
    prob: _Problem, theta: np.ndarray, i: int, lo: float, hi: float, points: int
) -> tuple[float, float]:
    """(t_c, c) of trace i minimising its residual over t_c in [lo, hi] at the keys of θ:
    a scan, refined.

    The model at the keys is simulated once, for the earliest t_c; each candidate t_c
    then costs one interpolation, the offset c its closed form (the mean residual).
    """
    trace = prob.traces[i]
    t, y = trace.time, trace.force
    T = prob.period(i)
    j = prob.tc_index(i)
    theta = theta.copy()
    theta[j : j + 2] = (lo / T, 0.0)
    base = prob.model(theta, i)
    sim = base.simulation
    at = prob.case_at(theta, i)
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


def _scan_all(
    prob: _Problem, theta: np.ndarray, windows: Sequence[tuple[float, float]], points: int
) -> np.ndarray:
    """θ with every trace's (t_c, c) from :func:`_scan_contact` over its window [s]."""
    out = theta.copy()
    for i, (lo, hi) in enumerate(windows):
        tc, c = _scan_contact(prob, theta, i, lo, hi, points)
        j = prob.tc_index(i)
        out[j : j + 2] = (tc / prob.period(i), c / prob.sigma0[i])
    return out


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


#: the per-trace noise levels σ_i of a joint fit are iterated to the maximum-likelihood
#: fixed point σ_i² = RSS_i / n_i until every weight moves by less than this ...
WEIGHT_TOL = 1e-3
#: ... or this many refits have run
WEIGHT_ITERATIONS = 6


def _reweight(
    prob: _Problem,
    sol: Any,
    lower: np.ndarray,
    upper: np.ndarray,
    tol: float = 0.0,
    held: Sequence[int] = (),
) -> Any:
    """The joint maximum likelihood with each trace's σ_i profiled out.

    The log-likelihood profiled over σ_i is −Σ n_i/2 · log(RSS_i / n_i); its stationary
    points are those of the weighted least squares Σ RSS_i / σ_i² at σ_i² = RSS_i / n_i
    (the gradients agree there), so the weights are iterated to that fixed point, one
    refit per step (iteratively reweighted least squares).  One trace: nothing to do.
    """
    if len(prob.traces) == 1:
        return sol
    for _ in range(WEIGHT_ITERATIONS):
        rss = prob.rss(sol.x)
        if not np.all(np.isfinite(rss)):
            return sol
        n = np.array([tr.samples for tr in prob.traces], dtype=float)
        weight = prob.sigma0 / np.sqrt(np.maximum(rss / n, 1e-300))
        if np.max(np.abs(weight / prob.weight - 1.0)) < WEIGHT_TOL:
            break
        prob.weight = weight
        sol = _fit(prob, sol.x, lower, upper, tol or FIT_TOL, held)
    return sol


#: keys that act mainly on the ripple's shape, not on the period-averaged force: held at
#: their start values in the averaged stage (it cannot see them)
RIPPLE_KEYS = ("manipulator.damping", "platform.friction_static")


def _ripple_keys(prob: _Problem) -> tuple[int, ...]:
    held = tuple(i for i, k in enumerate(prob.keys) if k in RIPPLE_KEYS)
    return held if len(held) < len(prob.keys) else ()


def check_keys(case: Case, fit: Sequence[str] | str) -> tuple[str, ...]:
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


#: most traces of one joint fit (memory: the fitted samples are shared among them)
MAX_TRACES = 16

TraceLike = ForceTrace | tuple[np.ndarray, np.ndarray]


def _as_traces(trace: TraceLike | Sequence[TraceLike]) -> tuple[ForceTrace, ...]:
    """One trace (a ForceTrace or ``(time, force)``) or a sequence of them."""
    if isinstance(trace, ForceTrace):
        return (trace,)
    items: list[Any] = list(trace)
    if items and all(isinstance(x, ForceTrace | tuple) for x in items):
        out = tuple(x if isinstance(x, ForceTrace) else ForceTrace(*x) for x in items)
    else:
        out = (ForceTrace(*items),)
    if len(out) > MAX_TRACES:
        raise ValueError(f"traces: {len(out)} traces, at most {MAX_TRACES} in one fit")
    for j, b in enumerate(out):
        for i, a in enumerate(out[:j]):
            if np.array_equal(a.time, b.time) and np.array_equal(a.force, b.force):
                raise ValueError(
                    f"traces: trace {j + 1} is the same recording as trace {i + 1} (a "
                    "recording counted twice would halve the variances it reports)"
                )
    return out


def _check_speeds(case: Case, speeds: Sequence[float] | None, count: int) -> tuple[float, ...]:
    """One motor speed per trace [rad/s] (the case's for every trace by default), each in
    the case's speed window (:func:`~centripush.problems.force_trace.check_speeds_in_window`)."""
    if speeds is None:
        return (float(case.actuator.speed),) * count
    out = parse_speeds(speeds)
    assert out is not None
    if len(out) != count:
        raise ValueError(
            f"speeds: {len(out)} speed{'s' if len(out) != 1 else ''} for {count} "
            f"trace{'s' if count != 1 else ''} (give one per trace, in order)"
        )
    check_speeds_in_window(case, out)
    return out


def identify(
    case: Case,
    trace: TraceLike | Sequence[TraceLike],
    fit: Sequence[str] | str = DEFAULT_FIT,
    *,
    speeds: Sequence[float] | None = None,
) -> IdentificationResult:
    """Maximum-likelihood estimates of the ``fit`` case keys from one or several force traces.

    Parameters
    ----------
    case : the known parameters and the start values of the fitted keys.
    trace : a :class:`ForceTrace` (or ``(time, force)`` arrays, s and N), or a sequence
        of them: one joint fit, the keys shared, each trace with its own first-contact
        time, sensor offset and noise level.
    fit : dotted case keys among :data:`FIT_KEYS` (default μ and k), or one string of
        them separated by commas.
    speeds : the motor speed ω [rad/s] of each trace, in order (default: the case's
        speed for every trace).

    Returns
    -------
    IdentificationResult with status "ok", "not_identifiable" (some keys reported as
    None, the others valid), "model_mismatch" (the fit is not one the traces support:
    a residual above a trace's own noise, an estimate on the edge of its range or of
    the contact window, an offset that is not the baseline) or "failed" (module
    docstring for the estimator, the checks and the uncertainty).  With several traces
    the verdict is given per trace (:attr:`IdentificationResult.traces`) and the status
    is the worst of them.  Raises ``ValueError`` for keys that cannot be fitted or
    speeds that do not match the traces ("speeds: ..."), and :class:`TraceCheckError` (a
    ``ValueError``; its ``trace`` the index of the trace) for a trace that cannot be a
    push of the case (:func:`~centripush.problems.force_trace.check_trace`).
    """
    traces = _as_traces(trace)
    keys = check_keys(case, fit)
    omegas = _check_speeds(case, speeds, len(traces))
    cases = tuple(
        case if w == case.actuator.speed else replace_dotted(case, {"actuator.speed": w})
        for w in omegas
    )
    onsets, used, notes = [], [], []
    for i, (tr, at) in enumerate(zip(traces, cases, strict=True)):
        try:
            check_trace(at, tr)
            onset = contact_onset(tr, at.period)
        except TraceCheckError as exc:
            exc.trace = i
            raise
        window, note = fit_window(tr, onset, at.period, share=len(traces))
        onsets.append(onset)
        used.append(window)
        if note:
            notes.append(note if len(traces) == 1 else f"{_name(tr.source)}: {note}")
    base = cases[0] if len(traces) == 1 else case
    result = _identify(base, cases, used, keys, [], onsets)
    if notes:
        result = replace(result, message="; ".join([result.message, *notes]))
    if result.status == IdentificationStatus.FAILED:
        return result
    if len(traces) == 1:
        return _judge(result, keys, onsets[0])
    return _judge_traces(result, keys, onsets)


def _name(source: str) -> str:
    """The file name of a trace's source (for messages and titles)."""
    return source.replace("\\", "/").rsplit("/", 1)[-1]


def _identify(
    case: Case,
    cases: Sequence[Case],
    traces: Sequence[ForceTrace],
    keys: tuple[str, ...],
    held: list[str],
    onsets: Sequence[ContactOnset],
) -> IdentificationResult:
    starts = {k: case_value(case, k) for k in keys}
    free = tuple(k for k in keys if k not in held)
    prob = _problem(case, cases, traces, free)
    th_keys, lower, upper = _bounds(prob)
    m, nk = len(traces), len(free)
    # the contact times stay in the windows the traces themselves give (contact_onset)
    windows = [(o.low, o.high) for o in onsets]
    periods = [prob.period(i) for i in range(m)]
    pairs = list(zip(windows, periods, strict=True))
    lower = np.concatenate([lower, *[[lo / T, -np.inf] for (lo, _), T in pairs]])
    upper = np.concatenate([upper, *[[hi / T, np.inf] for (_, hi), T in pairs]])
    theta = np.concatenate([th_keys, np.zeros(2 * m)])
    try:
        # 1. the period-averaged model: a cost without the ripple's local minima every T,
        # started from the best scan point at the case values and from the traces' own
        # onsets when they differ by more than a few periods (a two-point multistart)
        prob.averaged = True
        theta0 = _scan_all(prob, theta, windows, SCAN_POINTS)
        starts_theta = [theta0]
        alt = theta0.copy()
        for i, onset in enumerate(onsets):
            j, T = prob.tc_index(i), periods[i]
            if abs(onset.time - theta0[j] * T) > PHASE_PERIODS * T and (
                onset.low <= onset.time <= onset.high
            ):
                alt[j] = onset.time / T
        if not np.array_equal(alt, theta0):
            starts_theta.append(alt)
        best1 = None
        for start in starts_theta:
            one = _fit(prob, np.clip(start, lower, upper), lower, upper, STAGE1_TOL,
                       _ripple_keys(prob))  # fmt: skip
            if best1 is None or one.cost < best1.cost:
                best1 = one
        assert best1 is not None
        theta1 = best1.x
        # 2. the ripple's phase: scan t_c within a few periods with the exact model
        prob.averaged = False
        theta2 = _scan_all(prob, theta1, _near(prob, theta1, windows), 40 * PHASE_PERIODS)
    except (ForwardModelError, ParameterError) as exc:
        return _failed(case, cases, traces, keys, starts, f"the forward model fails: {exc}")
    theta2 = np.clip(theta2, lower, upper)
    # 3. the exact model; the wells one period apart (the steady orbit repeats, only the
    # slow rise tells them apart) compared at the fitted keys, the fit moved to a better one
    sol = _reweight(prob, _fit(prob, theta2, lower, upper, FIT_TOL), lower, upper)
    theta = sol.x
    for _ in range(PHASE_PERIODS):
        try:
            theta3 = _scan_all(prob, theta, _near(prob, theta, windows), 40 * PHASE_PERIODS)
        except (ForwardModelError, ParameterError):
            break
        moved = [
            abs(theta3[prob.tc_index(i)] - theta[prob.tc_index(i)]) * periods[i] >= 0.5 * periods[i]
            for i in range(m)
        ]
        if not any(moved):
            break
        for i in range(m):  # a trace whose well stays keeps its fitted (t_c, c)
            if not moved[i]:
                j = prob.tc_index(i)
                theta3[j : j + 2] = theta[j : j + 2]
        theta3 = np.clip(theta3, lower, upper)
        if float(np.sum(prob.residuals(theta3) ** 2)) >= 2.0 * sol.cost:
            break
        better = _fit(prob, theta3, lower, upper, FIT_TOL)
        if better.cost >= sol.cost:
            break
        sol = _reweight(prob, better, lower, upper)
        theta = sol.x
    try:
        models = [prob.model(theta, i) for i in range(m)]
    except (ForwardModelError, ParameterError) as exc:
        return _failed(
            case, cases, traces, keys, starts, f"the forward model fails at the estimate: {exc}"
        )
    fits = [mo.force for mo in models]
    if sol.status < 0:
        return _failed(case, cases, traces, keys, starts, f"least squares failed: {sol.message}",
                       fits)  # fmt: skip
    n_i = np.array([tr.samples for tr in traces])
    n, npar = int(n_i.sum()), nk + 2 * m
    rss_i = np.array(
        [float((tr.force - f) @ (tr.force - f)) for tr, f in zip(traces, fits, strict=True)]
    )
    rss = float(rss_i.sum())
    # σ_i with the degrees of freedom shared out by samples (one trace: N − P)
    sigma_i = np.sqrt(rss_i / np.maximum(n_i - 2 - nk * n_i / n, 1))
    # Fisher information in θ: Σ_i J_iᵀ J_i / σ_i² with J_i = ∂F/∂θ (N per unit θ) of
    # trace i; its rows scaled to the first trace's σ, which multiplies the inverse back
    raw = prob.jacobian(theta)
    j_theta = prob.fisher_jacobian(theta, raw)
    rough = prob.rough_keys(theta, raw)
    for i in range(1, m):
        j_theta[prob.rows(i)] *= sigma_i[0] / sigma_i[i]
    sigma = float(sigma_i[0])
    a = prob.physical_jacobian()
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
    null_load = (
        (np.abs(vt[null]) > NULL_LOADING).any(axis=0) if null.any() else np.zeros(npar, dtype=bool)
    )
    not_id: dict[str, str] = {}
    width = upper[:nk] - lower[:nk]
    at_bound = (theta[:nk] <= lower[:nk] + BOUND_TOL * width) | (
        theta[:nk] >= upper[:nk] - BOUND_TOL * width
    )
    traces_word = "this trace" if m == 1 else "these traces"
    for i, key in enumerate(free):
        rel = se[i] / abs(values[i]) if values[i] != 0 else math.inf
        if i == prob.coupled:  # μ_s fitted with μ: can the trace tell μ_s − μ from 0?
            excess = float(theta[i]) * prob.scale[i]
            se_excess = math.sqrt(max(float(cov_theta[i, i]), 0.0)) * prob.scale[i]
            rel = se_excess / excess if excess > 0 else math.inf
        if i in rough:
            not_id[key] = rough_reason(rough[i])
        elif null_load[i]:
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
        return _failed(case, cases, traces, keys, starts,
                       f"least squares did not converge: {sol.message}", fits)  # fmt: skip
    if not_id and len(not_id) < len(free):
        sub = _identify(case, cases, traces, keys, held + list(not_id), onsets)
        reasons = "; ".join(
            f"{k} is not identifiable from {traces_word} ({r})" for k, r in not_id.items()
        )
        held_txt = ", ".join(f"{k} = {starts[k]:.6g}" for k in not_id)
        msg = f"{reasons}; held at the case value ({held_txt}) while fitting the others"
        if sub.status == IdentificationStatus.FAILED:
            return sub
        extra = "" if sub.status == IdentificationStatus.OK else "; " + sub.message
        return _replace_status(sub, IdentificationStatus.NOT_IDENTIFIABLE, msg + extra)
    nuisance = _nuisance_names(m)
    names = (*keys, *nuisance)
    full_index = {name: i for i, name in enumerate((*free, *nuisance))}
    std = np.where(se > 0, se, 1.0)
    corr_free = cov / np.outer(std, std)
    correlation = _correlation(names, full_index, corr_free, not_id)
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
            f"{k} is not identifiable from {traces_word} ({r})" for k, r in not_id.items()
        )
        intervals: dict[str, tuple[float, float] | None] = dict.fromkeys(keys)
        methods: dict[str, str | None] = dict.fromkeys(keys)
    else:
        status = IdentificationStatus.OK
        message = (
            f"converged after {prob.evaluations} model evaluations; "
            f"residual rms {math.sqrt(rss / n) * 1e3:.3g} mN"
        )
        intervals, methods, note = _intervals(
            prob, theta, lower, upper, estimates, std_errors, corr_free, cov_theta
        )
        if note:
            message += f"; {note}"
    on_bound = tuple(k for i, k in enumerate(free) if at_bound[i] and k not in not_id)
    views: list[IdentificationResult] = []
    own = {k: full_index[k] for k in free}
    for i, trace in enumerate(traces):
        j = prob.tc_index(i)
        views.append(
            IdentificationResult(
                status=status,
                message="" if m > 1 else message,
                estimates=estimates,
                std_errors=std_errors,
                correlation=_correlation(
                    (*keys, "contact_time", "sensor_offset"),
                    {**own, "contact_time": j, "sensor_offset": j + 1},
                    corr_free,
                    not_id,
                ),
                contact_time=float(theta[j] * periods[i]),
                contact_time_std=float(se[j]),
                sensor_offset=float(theta[j + 1] * prob.sigma0[i]),
                sensor_offset_std=float(se[j + 1]),
                noise_std=float(sigma_i[i]),
                residual_rms=math.sqrt(rss_i[i] / n_i[i]),
                samples=int(n_i[i]),
                parameters=(*keys, "contact_time", "sensor_offset"),
                case=prob.case_at(theta, i) if not not_id else cases[i],
                start_values=starts,
                time=trace.time,
                force=trace.force,
                fit=fits[i],
                iterations=prob.evaluations,
                source=trace.source,
                on_bound=on_bound,
                intervals=intervals,
                interval_method=methods,
            )
        )
    if m == 1:
        return views[0]
    return _joint(views, status, message, correlation, names, fitted_case, prob.evaluations)


def _near(
    prob: _Problem, theta: np.ndarray, windows: Sequence[tuple[float, float]]
) -> list[tuple[float, float]]:
    """Each trace's t_c ± PHASE_PERIODS periods, inside its window [s]."""
    out = []
    for i, (lo, hi) in enumerate(windows):
        T = prob.period(i)
        tc = float(theta[prob.tc_index(i)]) * T
        out.append((max(tc - PHASE_PERIODS * T, lo), min(tc + PHASE_PERIODS * T, hi)))
    return out


def _nuisance_names(count: int) -> tuple[str, ...]:
    """Names of the per-trace unknowns in the correlation's rows (one trace: as before)."""
    if count == 1:
        return ("contact_time", "sensor_offset")
    return tuple(
        f"traces[{i}].{name}" for i in range(count) for name in ("contact_time", "sensor_offset")
    )


def _correlation(
    names: Sequence[str],
    index: dict[str, int],
    corr: np.ndarray,
    not_id: dict[str, str],
) -> list[list[float | None]]:
    """The correlation over ``names`` (None in the rows of keys that are not identifiable)."""
    out: list[list[float | None]] = []
    for ri in names:
        row: list[float | None] = []
        for cj in names:
            if ri in index and cj in index and ri not in not_id and cj not in not_id:
                row.append(float(corr[index[ri], index[cj]]))
            else:
                row.append(None)
        out.append(row)
    return out


def _joint(
    views: Sequence[IdentificationResult],
    status: IdentificationStatus,
    message: str,
    correlation: list[list[float | None]],
    names: tuple[str, ...],
    case: Case,
    evaluations: int,
) -> IdentificationResult:
    """The result of a joint fit over several traces from its per-trace views."""
    first = views[0]
    return IdentificationResult(
        status=status,
        message=message,
        estimates=first.estimates,
        std_errors=first.std_errors,
        correlation=correlation,
        contact_time=None,
        contact_time_std=None,
        sensor_offset=None,
        sensor_offset_std=None,
        noise_std=None,
        residual_rms=None,
        samples=sum(v.samples for v in views),
        parameters=names,
        case=case,
        start_values=first.start_values,
        time=np.concatenate([v.time for v in views]),
        force=np.concatenate([v.force for v in views]),
        fit=np.concatenate([v.fit for v in views]),
        iterations=evaluations,
        source=", ".join(v.source for v in views),
        on_bound=first.on_bound,
        intervals=first.intervals,
        interval_method=first.interval_method,
        traces=tuple(views),
    )


# -- intervals: Fisher, or the profile likelihood where that is poor ---------------------
#: a key whose |correlation| with another fitted key exceeds this ...
PROFILE_CORRELATION = 0.95
#: ... or whose estimate lies within this many standard errors of a search bound gets a
#: profile-likelihood interval instead of estimate ± 1.96 std errors (the quadratic
#: approximation of the log-likelihood is poor along a near-confounded direction, and an
#: interval cannot reach past a bound)
PROFILE_BOUND_SE = 2.0
#: the likelihood-ratio threshold of a 95 % interval: the 0.95 quantile of χ² with one
#: degree of freedom
PROFILE_CHI2 = 3.841458820694124
#: the profile's end is accepted when sqrt(Δχ²) is this close to sqrt(PROFILE_CHI2)
PROFILE_TOL = 0.02
#: profile refits per side of an interval, at most
PROFILE_STEPS = 8
#: least-squares tolerance of a profile refit (a relative cost change of 1e-6 is 0.01 χ²
#: per 10 000 samples)
PROFILE_FIT_TOL = 1e-6


def _intervals(
    prob: _Problem,
    theta: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    estimates: dict[str, float | None],
    std_errors: dict[str, float | None],
    corr: np.ndarray,
    cov_theta: np.ndarray,
) -> tuple[dict[str, tuple[float, float] | None], dict[str, str | None], str]:
    """The 95 % interval of every identified key, its method, and a note for the message.

    "fisher": estimate ± 1.96 standard errors.  "profile" where that approximation is
    poor (:data:`PROFILE_CORRELATION`, :data:`PROFILE_BOUND_SE`): the set of values whose
    profile likelihood (every other unknown refitted, each trace's σ_i profiled out)
    lies within :data:`PROFILE_CHI2` of the optimum, −2 log L = Σ n_i log RSS_i.
    """
    intervals: dict[str, tuple[float, float] | None] = {}
    methods: dict[str, str | None] = {}
    notes: list[str] = []
    nk = len(prob.keys)
    for i, key in enumerate(prob.keys):
        value, se = estimates.get(key), std_errors.get(key)
        if value is None or se is None:
            continue
        intervals[key] = (value - INTERVAL_Z * se, value + INTERVAL_Z * se)
        methods[key] = "fisher"
        if i == prob.coupled:  # μ_s = μ + excess: the profile of the excess is not μ_s's
            continue
        why = []
        others = [j for j in range(nk) if j != i and abs(corr[i, j]) > PROFILE_CORRELATION]
        if others:
            j = max(others, key=lambda j: abs(corr[i, j]))
            why.append(f"|correlation| {abs(corr[i, j]):.4g} with {prob.keys[j]}")
        se_theta = math.sqrt(max(float(cov_theta[i, i]), 0.0))
        room = min(theta[i] - lower[i], upper[i] - theta[i])
        if se_theta > 0 and room < PROFILE_BOUND_SE * se_theta:
            why.append(f"{room / se_theta:.2g} standard errors from its search bound")
        if not why or se_theta <= 0:
            continue
        lo_hi = []
        closed = True
        for sign in (-1.0, 1.0):
            end, shut = _profile_end(prob, theta, lower, upper, i, sign, se_theta)
            lo_hi.append(end)
            closed = closed and shut
        lo_val, hi_val = (float(prob.scale[i] * x) for x in lo_hi)
        intervals[key] = (lo_val, hi_val)
        methods[key] = "profile"
        open_txt = "" if closed else ", open at a search bound"
        notes.append(f"{key} ({'; '.join(why)}{open_txt})")
    note = ""
    if notes:
        note = "95 % intervals from the profile likelihood for " + ", ".join(notes)
        if any(method == "fisher" for method in methods.values()):
            note += "; the others estimate ± 1.96 std errors (Fisher)"
    for key in estimates:
        intervals.setdefault(key, None)
        methods.setdefault(key, None)
    return intervals, methods, note


def _neg2_loglik(prob: _Problem, theta: np.ndarray) -> float:
    """−2 log L with each trace's σ_i profiled out, up to a constant: Σ n_i log RSS_i."""
    rss = prob.rss(theta)
    n = np.array([tr.samples for tr in prob.traces], dtype=float)
    return float(np.sum(n * np.log(np.maximum(rss, 1e-300))))


def _profile_end(
    prob: _Problem,
    theta: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    i: int,
    sign: float,
    se_theta: float,
) -> tuple[float, bool]:
    """One end of key i's profile-likelihood interval in θ units, and whether it closed
    before the search bound.

    Steps d from the optimum: Δ(d) = −2 log L(θ̂_i + sign·d) − (−2 log L(θ̂)), every other
    unknown refitted from the nearest point inside; the next d from sqrt(Δ), which is
    linear in d for a quadratic profile (regula falsi once the end is bracketed).
    """
    weight = prob.weight.copy()
    base = _neg2_loglik(prob, theta)
    bound = upper[i] if sign > 0 else lower[i]
    room = abs(bound - theta[i])
    target = math.sqrt(PROFILE_CHI2)
    inside = (0.0, 0.0, theta)  # (d, sqrt Δ, θ) with Δ below the threshold
    outside: tuple[float, float] | None = None
    d = min(INTERVAL_Z * se_theta, room)
    try:
        for _ in range(PROFILE_STEPS):
            th0 = inside[2].copy()
            th0[i] = theta[i] + sign * d
            th0 = np.clip(th0, lower, upper)
            sol = _fit(prob, th0, lower, upper, PROFILE_FIT_TOL, held=(i,))
            sol = _reweight(prob, sol, lower, upper, PROFILE_FIT_TOL, held=(i,))
            root = math.sqrt(max(_neg2_loglik(prob, sol.x) - base, 0.0))
            if abs(root - target) <= PROFILE_TOL * target:
                return float(theta[i] + sign * d), True
            if root < target:
                inside = (d, root, sol.x)
                if d >= room:
                    return float(bound), False
            else:
                outside = (d, root)
            if outside is None:  # not bracketed: extrapolate, at least 1.2 × further out
                step = d * target / max(root, 1e-12)
                d = min(max(step, 1.2 * d), 4.0 * d, room)
            else:
                (d0, r0, _), (d1, r1) = inside, outside
                d = d0 + (d1 - d0) * (target - r0) / max(r1 - r0, 1e-12)
        if outside is None:
            return float(theta[i] + sign * inside[0]), False
        (d0, r0, _), (d1, r1) = inside, outside
        return float(theta[i] + sign * (d0 + (d1 - d0) * (target - r0) / max(r1 - r0, 1e-12))), True
    finally:
        prob.weight = weight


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
        value = case_value(case, key)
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
    if result.status != IdentificationStatus.OK and result.message:
        message += f"; besides: {result.message}"
    return replace(
        result, status=IdentificationStatus.MODEL_MISMATCH, message=message, causes=causes
    )


#: the order of the verdicts, best first: the joint status is the worst of its traces
_SEVERITY = (
    IdentificationStatus.OK,
    IdentificationStatus.NOT_IDENTIFIABLE,
    IdentificationStatus.MODEL_MISMATCH,
    IdentificationStatus.FAILED,
)


def _judge_traces(
    result: IdentificationResult, keys: tuple[str, ...], onsets: Sequence[ContactOnset]
) -> IdentificationResult:
    """The verdict on a joint fit: :func:`_judge` on every trace (the gate against its
    own noise, its contact time and offset), a fitted key on the edge of its range; the
    status the worst of them, the message naming each trace that fails."""
    views = tuple(
        _judge(replace(view, on_bound=()), keys, onset)
        for view, onset in zip(result.traces, onsets, strict=True)
    )
    problems = [
        f"{key} = {result.estimates[key]:.6g} ran to the end of its search range (the traces "
        "ask for a value outside it, or a fixed key is wrong)"
        for key in result.on_bound
    ]
    for i, view in enumerate(views):
        if view.status == IdentificationStatus.MODEL_MISMATCH:
            problems.append(f"trace {i + 1} ({_name(view.source)}): {view.message}")
    status = max((result.status, *(v.status for v in views)), key=_SEVERITY.index)
    if problems:
        status = max(status, IdentificationStatus.MODEL_MISMATCH, key=_SEVERITY.index)
    message = "; ".join(problems)
    if result.status != IdentificationStatus.OK or not problems:
        message = "; ".join([*problems, result.message]) if problems else result.message
    causes = tuple(dict.fromkeys(c for v in views for c in v.causes))
    return replace(
        result,
        status=status,
        message=message,
        traces=views,
        causes=causes,
        noise_reference=None,
    )


def _replace_status(
    result: IdentificationResult, status: IdentificationStatus, message: str
) -> IdentificationResult:
    views = tuple(replace(view, status=status) for view in result.traces)
    return replace(result, status=status, message=message, traces=views)


def _failed(
    case: Case,
    cases: Sequence[Case],
    traces: Sequence[ForceTrace],
    keys: tuple[str, ...],
    starts: dict[str, float],
    message: str,
    fits: Sequence[np.ndarray] | None = None,
) -> IdentificationResult:
    names = (*keys, "contact_time", "sensor_offset")
    m = len(traces)
    views = [
        IdentificationResult(
            status=IdentificationStatus.FAILED,
            message=message if m == 1 else "",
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
            case=cases[i],
            start_values=starts,
            time=trace.time,
            force=trace.force,
            fit=np.full_like(trace.force, np.nan) if fits is None else fits[i],
            source=trace.source,
            intervals=dict.fromkeys(keys),
            interval_method=dict.fromkeys(keys),
        )
        for i, trace in enumerate(traces)
    ]
    if m == 1:
        return views[0]
    every = (*keys, *_nuisance_names(m))
    empty: list[list[float | None]] = [[None] * len(every) for _ in every]
    return _joint(views, IdentificationStatus.FAILED, message, empty, every, case, 0)
