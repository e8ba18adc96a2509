"""The verdict on a fit of identify (docs/model.md §11): goodness of fit against the
trace's own noise, and plausibility.

The verdict (:func:`judge`): the residual against the trace's own noise (the gate,
:data:`MISMATCH_RATIO`, :data:`MISMATCH_SIGMAS`), a key on the edge of its range, t_c on
the edge of its window, an offset away from the pre-contact baseline: each gives
``model_mismatch``, with what the model misses and the fixed keys whose freeing would
explain it (a score test, :func:`_causes`).  A joint fit is judged trace by trace
(:func:`judge_traces`), its status the worst of them.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import replace

import numpy as np

from centripush.models.parameters import ParameterError, replace_dotted
from centripush.problems.force_trace import ContactOnset, scale_note
from centripush.problems.identification.forward import ForwardModelError, trace_force
from centripush.problems.identification.keys import FIT_KEYS, case_value
from centripush.problems.identification.result import (
    IdentificationResult,
    IdentificationStatus,
    trace_name,
)

__all__ = [
    "CAUSE_CHI2",
    "CAUSE_KEYS",
    "MISMATCH_RATIO",
    "MISMATCH_SIGMAS",
    "OFFSET_SIGMAS",
    "judge",
    "judge_traces",
]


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


def judge(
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


def judge_traces(
    result: IdentificationResult, keys: tuple[str, ...], onsets: Sequence[ContactOnset]
) -> IdentificationResult:
    """The verdict on a joint fit: :func:`judge` on every trace (the gate against its
    own noise, its contact time and offset), a fitted key on the edge of its range; the
    status the worst of them, the message naming each trace that fails."""
    views = tuple(
        judge(replace(view, on_bound=()), keys, onset)
        for view, onset in zip(result.traces, onsets, strict=True)
    )
    problems = [
        f"{key} = {result.estimates[key]:.6g} ran to the end of its search range (the traces "
        "ask for a value outside it, or a fixed key is wrong)"
        for key in result.on_bound
    ]
    for i, view in enumerate(views):
        if view.status == IdentificationStatus.MODEL_MISMATCH:
            problems.append(f"trace {i + 1} ({trace_name(view.source)}): {view.message}")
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
