"""The least-squares problem of identify: its variables, residuals and Jacobians
(docs/model.md §11), and :func:`trace_sensitivity`, the columns of its Fisher information
for one planned trace.

Variables θ: the fitted keys scaled to about 1 (:func:`key_bounds`: their ranges), then per
trace t_c / T_i and c / σ̂_i.  Derivatives: ∂F/∂c = 1 and ∂F/∂t_c = −dF_sim/ds are exact
(from the interpolant of :func:`~centripush.problems.identification.forward.sample_force`);
the derivatives with respect to the case keys are forward finite differences of the hybrid
simulation (relative step :data:`FD_STEP`, one simulation per key per iteration), checked
at :data:`ROUGH_STEP_FACTOR` times the step (:meth:`FitProblem.rough_keys`).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from centripush.models.parameters import Case, ParameterError, replace_dotted
from centripush.problems.force_trace import ForceTrace, noise_level
from centripush.problems.identification.forward import (
    ForwardModelError,
    TraceForce,
    period_average,
    trace_force,
)
from centripush.problems.identification.keys import (
    DEFAULT_FIT,
    FIT_KEYS,
    RANGE_FACTOR,
    case_value,
    check_keys,
)

__all__ = [
    "FD_STEP",
    "ROUGH_STEP_FACTOR",
    "ROUGH_TOL",
    "FitProblem",
    "TraceSensitivity",
    "fit_problem",
    "key_bounds",
    "rough_reason",
    "trace_sensitivity",
]


#: relative finite-difference step of the case keys (in the variables scaled to ~1)
FD_STEP = 1e-5
#: the derivative of the model force in a key is checked with a step this many times
#: larger; where the two forward differences differ by more than ROUGH_TOL of their size,
#: the force is not differentiable there (a stiff needle's impacts move with the key) and
#: no standard error can be given for the key
ROUGH_STEP_FACTOR = 10.0
ROUGH_TOL = 0.25


@dataclass
class FitProblem:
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
        slope of the period-averaged force (the "wells" of :mod:`.uncertainty`); ``jac``: this
        problem's :meth:`jacobian` at ``theta`` when already computed (not changed)."""
        jac = self.jacobian(theta) if jac is None else jac.copy()
        for i, trace in enumerate(self.traces):
            rows = self.rows(i)
            jac[rows] *= self.residual_scale(i)
            model = self.model(theta, i)
            T = self.period(i)
            j = self.tc_index(i)
            s_model = trace.time - float(theta[j]) * T + model.start_delay
            jac[rows, j] = -period_average(model.simulation, s_model, T)[1] * T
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


def fit_problem(
    case: Case, cases: Sequence[Case], traces: Sequence[ForceTrace], keys: tuple[str, ...]
) -> FitProblem:
    """The problem of fitting ``keys`` to ``traces`` (``cases``: the case at each trace's
    speed), its variables scaled by the start values and each trace's noise level."""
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
    return FitProblem(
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


def key_bounds(prob: FitProblem) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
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


@dataclass(frozen=True)
class TraceSensitivity:
    """The model force of one trace at one speed and its derivatives
    (:func:`trace_sensitivity`); SI and case units."""

    force: np.ndarray  # N, F(t_i) including the sensor offset
    #: (samples, keys + 2): ∂F/∂key (N per case unit of the key), ∂F/∂t_c (N/s: the slope
    #: of the period-averaged force, as identify's Fisher information), ∂F/∂c (1)
    jacobian: np.ndarray
    parameters: tuple[str, ...]  # the columns: the keys, "contact_time", "sensor_offset"
    #: keys the force is not differentiable in here (:meth:`FitProblem.rough_keys`): why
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
    the "wells" of :mod:`.uncertainty`), so Σ_i J_iᵀ J_i / σ_i² over planned traces (one per speed,
    each at its own case speed) is the Fisher information ``identify`` reports for them.
    Raises ``ValueError`` for keys that cannot be fitted, :class:`ForwardModelError` when
    the case does not push.
    """
    keys = check_keys(case, fit)
    t = np.asarray(time, dtype=float)
    prob = fit_problem(case, [case], [ForceTrace(t, np.zeros_like(t), "<planned>")], keys)
    th_keys, _, _ = key_bounds(prob)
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
