"""The identify estimator (docs/model.md §11): maximum likelihood of case keys from one
or several force traces.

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

The trace is checked against the case before any of this
(:func:`~centripush.problems.force_trace.check_trace`) and the fit uses at most the
capped window of :func:`~centripush.problems.force_trace.fit_window`.  The ML noise level
is σ² = RSS/N (:attr:`IdentificationResult.residual_rms`);
:attr:`IdentificationResult.noise_std` is the degrees-of-freedom corrected
sqrt(RSS/(N − P)) (P = keys + 2), the value the standard errors use; the Fisher
information, its null directions and the intervals follow
:mod:`~centripush.problems.identification.uncertainty`, the verdict
:mod:`~centripush.problems.identification.verdict`.

Several traces
--------------
Traces i = 1..m, each at its own motor speed ω_i, are one joint fit: θ holds the shared
keys, then (t_c,i, c_i) per trace; each trace's forward model is the case at ω_i.  The
likelihood with every σ_i profiled out is −Σ n_i/2 · log(RSS_i / n_i); its stationary
points are those of Σ RSS_i / σ_i² at σ_i² = RSS_i / n_i, so the weights are iterated
to that fixed point (:func:`reweight`, :data:`WEIGHT_TOL`).  The scans of the global
step run per trace; the period-averaged stage, the exact fit and the well comparison
are joint.  The Fisher information is Σ_i J_iᵀ J_i / σ_i² with the degrees-of-freedom
corrected σ_i = sqrt(RSS_i / (n_i − 2 − K n_i / N)) (K keys, N samples in all: one
trace gives N − P).  The verdict (:func:`judge`) runs on each trace seen alone
(:attr:`IdentificationResult.traces`), the joint status is the worst
(:func:`judge_traces`).  With one trace every step is the single-trace fit above.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import replace
from typing import Any

import numpy as np

from centripush.models.parameters import Case, ParameterError, replace_dotted
from centripush.problems.force_trace import (
    ContactOnset,
    ForceTrace,
    TraceCheckError,
    check_speeds_in_window,
    check_trace,
    contact_onset,
    fit_window,
    parse_speeds,
)
from centripush.problems.identification.forward import ForwardModelError
from centripush.problems.identification.keys import DEFAULT_FIT, case_value, check_keys
from centripush.problems.identification.problem import fit_problem, key_bounds, rough_reason
from centripush.problems.identification.result import (
    IdentificationResult,
    IdentificationStatus,
    correlation_rows,
    failed_result,
    joint_result,
    nuisance_names,
    trace_name,
    with_status,
)
from centripush.problems.identification.stages import (
    FIT_TOL,
    PHASE_PERIODS,
    RIPPLE_KEYS,
    SCAN_POINTS,
    STAGE1_TOL,
    least_squares_fit,
    near_windows,
    reweight,
    ripple_held,
    scan_contacts,
)
from centripush.problems.identification.uncertainty import (
    IDENTIFIABLE_RELATIVE_ERROR,
    fisher_covariance,
    key_intervals,
)
from centripush.problems.identification.verdict import judge, judge_traces

__all__ = [
    "BOUND_TOL",
    "MAX_TRACES",
    "TraceLike",
    "identify",
]


#: a fitted variable within this fraction of its range from a bound is on that bound
BOUND_TOL = 1e-5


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
            notes.append(note if len(traces) == 1 else f"{trace_name(tr.source)}: {note}")
    base = cases[0] if len(traces) == 1 else case
    result = _identify(base, cases, used, keys, [], onsets)
    if notes:
        result = replace(result, message="; ".join([result.message, *notes]))
    if result.status == IdentificationStatus.FAILED:
        return result
    if len(traces) == 1:
        return judge(result, keys, onsets[0])
    return judge_traces(result, keys, onsets)


def _identify(
    case: Case,
    cases: Sequence[Case],
    traces: Sequence[ForceTrace],
    keys: tuple[str, ...],
    held: list[str],
    onsets: Sequence[ContactOnset],
) -> IdentificationResult:
    """The fit of the keys not ``held`` (the estimator's three stages, then the Fisher
    information and the identifiability of each key: a key that is not identifiable is
    held and the others fitted again), before the verdict."""
    starts = {k: case_value(case, k) for k in keys}
    free = tuple(k for k in keys if k not in held)
    prob = fit_problem(case, cases, traces, free)
    th_keys, lower, upper = key_bounds(prob)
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
        theta0 = scan_contacts(prob, theta, windows, SCAN_POINTS)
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
            one = least_squares_fit(
                prob, np.clip(start, lower, upper), lower, upper, STAGE1_TOL, ripple_held(prob)
            )
            if best1 is None or one.cost < best1.cost:
                best1 = one
        assert best1 is not None
        theta1 = best1.x
        # 2. the ripple's phase: scan t_c within a few periods with the exact model
        prob.averaged = False
        theta2 = scan_contacts(
            prob, theta1, near_windows(prob, theta1, windows), 40 * PHASE_PERIODS
        )
    except (ForwardModelError, ParameterError) as exc:
        return failed_result(case, cases, traces, keys, starts, f"the forward model fails: {exc}")
    theta2 = np.clip(theta2, lower, upper)
    # 3. the exact model; the wells one period apart (the steady orbit repeats, only the
    # slow rise tells them apart) compared at the fitted keys, the fit moved to a better one
    sol = reweight(prob, least_squares_fit(prob, theta2, lower, upper, FIT_TOL), lower, upper)
    theta = sol.x
    for _ in range(PHASE_PERIODS):
        try:
            theta3 = scan_contacts(
                prob, theta, near_windows(prob, theta, windows), 40 * PHASE_PERIODS
            )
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
        better = least_squares_fit(prob, theta3, lower, upper, FIT_TOL)
        if better.cost >= sol.cost:
            break
        sol = reweight(prob, better, lower, upper)
        theta = sol.x
    try:
        models = [prob.model(theta, i) for i in range(m)]
    except (ForwardModelError, ParameterError) as exc:
        return failed_result(
            case, cases, traces, keys, starts, f"the forward model fails at the estimate: {exc}"
        )
    fits = [mo.force for mo in models]
    if sol.status < 0:
        reason = f"least squares failed: {sol.message}"
        return failed_result(case, cases, traces, keys, starts, reason, fits)
    n_i = np.array([tr.samples for tr in traces])
    n = int(n_i.sum())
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
    cov_theta, null_load = fisher_covariance(j_theta, sigma**2)
    cov = a @ cov_theta @ a.T
    se = np.sqrt(np.maximum(np.diag(cov), 0.0))
    values = prob.values(theta)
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
        reason = f"least squares did not converge: {sol.message}"
        return failed_result(case, cases, traces, keys, starts, reason, fits)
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
        return with_status(sub, IdentificationStatus.NOT_IDENTIFIABLE, msg + extra)
    nuisance = nuisance_names(m)
    names = (*keys, *nuisance)
    full_index = {name: i for i, name in enumerate((*free, *nuisance))}
    std = np.where(se > 0, se, 1.0)
    corr_free = cov / np.outer(std, std)
    correlation = correlation_rows(names, full_index, corr_free, not_id)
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
        intervals, methods, note = key_intervals(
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
                correlation=correlation_rows(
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
    return joint_result(views, status, message, correlation, names, fitted_case, prob.evaluations)
