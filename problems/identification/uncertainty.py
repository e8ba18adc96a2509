"""The uncertainty of identify's estimates (docs/model.md §11): the thresholds of
identifiability and the 95 % intervals, Fisher or profile likelihood.

The Fisher information at the optimum, I = JᵀJ / σ² (J = ∂F/∂(p, t_c, c)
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

The identify estimator (:mod:`~centripush.problems.identification.estimate`) applies
these thresholds; ``plan`` (:mod:`~centripush.problems.experiment_plan`) predicts with the
same ones.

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
"""

from __future__ import annotations

import math

import numpy as np

from centripush.problems.identification.problem import FitProblem
from centripush.problems.identification.stages import least_squares_fit, reweight

__all__ = [
    "IDENTIFIABLE_RELATIVE_ERROR",
    "INTERVAL_Z",
    "NULL_LOADING",
    "PROFILE_BOUND_SE",
    "PROFILE_CHI2",
    "PROFILE_CORRELATION",
    "PROFILE_FIT_TOL",
    "PROFILE_STEPS",
    "PROFILE_TOL",
    "SINGULAR_RATIO",
    "fisher_covariance",
    "key_intervals",
]


#: the two-sided 95 % quantile of the normal distribution: the coverage factor of the
#: intervals estimate ± INTERVAL_Z std errors (identify's fitted.toml, report.md, summary)
INTERVAL_Z = 1.96
#: a key is identifiable when its standard error is at most this fraction of its value
#: (its 95 % interval does not reach 0)
IDENTIFIABLE_RELATIVE_ERROR = 1.0 / INTERVAL_Z


#: singular values below this fraction of the largest (scaled Fisher matrix) are null
SINGULAR_RATIO = 1e-10
#: a parameter loading a null direction of the Fisher matrix by more than this (in the
#: unit right singular vector) is one the traces do not determine
NULL_LOADING = 0.1


def fisher_covariance(jac: np.ndarray, variance: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
    """The covariance variance · (JᵀJ)⁺ over the columns of ``jac`` (J = ∂F/∂θ at the
    sample times, its rows scaled to one noise level σ, ``variance`` = σ²), and per column
    whether it loads a null direction (the rule of identify and plan).

    The columns are scaled to unit norm for a meaningful singular-value test: singular
    values below :data:`SINGULAR_RATIO` of the largest are null (their directions get no
    variance), and a column loading a null right singular vector by more than
    :data:`NULL_LOADING` is one the traces do not determine.
    """
    norms = np.linalg.norm(jac, axis=0)
    norms = np.where(norms > 0, norms, 1.0)
    _, sv, vt = np.linalg.svd(jac / norms, full_matrices=False)
    null = sv < SINGULAR_RATIO * sv[0]
    inv = np.where(null, 0.0, 1.0 / np.where(null, 1.0, sv) ** 2)
    cov = (vt.T * inv) @ vt * variance / np.outer(norms, norms)
    loads = (
        (np.abs(vt[null]) > NULL_LOADING).any(axis=0)
        if null.any()
        else np.zeros(jac.shape[1], dtype=bool)
    )
    return cov, loads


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


def key_intervals(
    prob: FitProblem,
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


def _neg2_loglik(prob: FitProblem, theta: np.ndarray) -> float:
    """−2 log L with each trace's σ_i profiled out, up to a constant: Σ n_i log RSS_i."""
    rss = prob.rss(theta)
    n = np.array([tr.samples for tr in prob.traces], dtype=float)
    return float(np.sum(n * np.log(np.maximum(rss, 1e-300))))


def _profile_end(
    prob: FitProblem,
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
            sol = least_squares_fit(prob, th0, lower, upper, PROFILE_FIT_TOL, held=(i,))
            sol = reweight(prob, sol, lower, upper, PROFILE_FIT_TOL, held=(i,))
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
