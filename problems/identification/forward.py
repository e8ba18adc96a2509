"""The forward model of a force trace (docs/model.md §11) and synthetic traces.

The forward model (:func:`trace_force`): the hybrid simulation (:func:`models.hybrid.simulate`,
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

:func:`period_average` is the same force averaged over one period (the ripple-free model
the fit starts with); :func:`synthetic_trace` records a push as a sensor would, by an
independent path (for tests, benchmarks and planning).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from centripush.models.hybrid import SimulationResult, simulate
from centripush.models.parameters import Case, replace_dotted
from centripush.problems.force_trace import ForceTrace

__all__ = [
    "ForwardModelError",
    "TraceForce",
    "cumulative_force",
    "period_average",
    "sample_force",
    "simulate_push",
    "synthetic_trace",
    "trace_force",
]


@dataclass(frozen=True)
class TraceForce:
    """The model force at the trace's sample times (:func:`trace_force`)."""

    force: np.ndarray  # N, F(t_i) including the sensor offset
    slope: np.ndarray  # N/s, dF/dt at t_i (so ∂F/∂t_c = −slope)
    start_delay: float  # s, s_c: simulated time from touch (at rest) to first F_c > 0
    simulation: SimulationResult  # the run it was sampled from


class ForwardModelError(RuntimeError):
    """The hybrid simulation cannot give a trace at these parameters (no push, lift-off)."""


def simulate_push(case: Case, duration: float) -> SimulationResult:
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


def sample_force(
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


def cumulative_force(result: SimulationResult) -> np.ndarray:
    """∫F_sim ds at the simulator's samples [N·s] (trapezoidal)."""
    t, fc = result.t, result.contact_force
    return np.concatenate([[0.0], np.cumsum(0.5 * (fc[1:] + fc[:-1]) * np.diff(t))])


def period_average(
    result: SimulationResult, s: np.ndarray, period: float, integral: np.ndarray | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """The period average (1/T)∫F_sim over [s − T/2, s + T/2] and its slope d/ds."""
    t, fc = result.t, result.contact_force
    if integral is None:
        integral = cumulative_force(result)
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
    result = simulate_push(case, duration)
    s_c = float(result.first_contact_time)  # type: ignore[arg-type]
    if s_c + float(t[-1]) - contact_time + 0.5 * T > result.t[-1]:  # contact after a period
        result = simulate_push(case, duration + s_c)
    s = t - contact_time + s_c
    if averaged:
        force, slope = period_average(result, s, T)
    else:
        force, slope = sample_force(result, case.manipulator.stiffness, case.manipulator.damping, s)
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
    result = simulate_push(case, max(duration - contact_time, 0.0) + 1.05 * case.period)
    s = t - contact_time + float(result.first_contact_time)  # type: ignore[arg-type]
    force = np.interp(s, result.t, result.contact_force, left=0.0)
    force = force + sensor_offset + noise_std * rng.standard_normal(len(t))
    return ForceTrace(time=t, force=force, source=f"synthetic:{case.name}")
