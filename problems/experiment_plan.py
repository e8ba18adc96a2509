"""Planning an identification experiment: predicted standard errors (docs/model.md §11).

Before a trace is recorded, ``centripush plan`` answers which motor speeds and how long
a trace give the fitted keys to a wanted precision.  The experiment: one trace per speed
ω_j, each starting ``baseline`` s (default :data:`PLAN_BASELINE`) before first contact
and lasting ``duration`` s after it, sampled at ``sample_rate`` Hz with white Gaussian
noise of std ``noise`` N.

The prediction is the Cramér–Rao bound of the fit :func:`~centripush.problems.
identification.identify` makes, from the same forward model at the case's values:

- per trace j the sensitivities J_j = ∂F/∂(p, t_c,j, c_j) at its sample times
  (:func:`~centripush.problems.identification.trace_sensitivity`: forward differences
  of the hybrid simulation for the keys p, the period-averaged slope for the contact
  time t_c,j, 1 for the sensor offset c_j), the columns identify's Fisher information
  is built from;
- the Fisher information of the experiment, the sum over traces of J_jᵀJ_j / σ² with
  the keys shared and each trace's t_c,j and c_j its own (a block matrix of
  P + 2·M rows for P keys and M traces); its inverse, the covariance, marginalises the
  nuisance parameters.  It is computed as identify computes it: the singular value
  decomposition of the stacked sensitivities (via each trace's R factor, which has the
  same singular values), columns scaled to unit norm;
- identify's rules for what is not identifiable: a key loading a singular direction
  (singular value below :data:`~centripush.problems.identification.SINGULAR_RATIO` of
  the largest; loading above :data:`NULL_LOADING`) or with a relative standard error
  above :data:`~centripush.problems.identification.IDENTIFIABLE_RELATIVE_ERROR`.  Such
  keys are named; as identify holds them at their case values and fits the others, the
  other keys' predictions are then conditional on those values.

identify fits at most :data:`~centripush.problems.force_trace.MAX_FIT_PERIODS` periods
after the contact window and at most
:data:`~centripush.problems.force_trace.MAX_FIT_SAMPLES` samples (every m-th): the plan
predicts for the part identify uses, and says so when the duration goes beyond it.

Recommended speeds (no ``speeds`` given): candidates on a grid inside the speed window
of :func:`~centripush.models.limits.limits` (motion onset to min(lift-off, tipping)),
narrowed by the case's ``requirements.onset_margin`` and ``liftoff_margin`` and cut to
``bounds.speed`` as the design's speed window is
(:func:`~centripush.problems.compliance.design_speed_range`; a push near lift-off is one
the model may not hold), every
pair and triple of them scored by the largest relative standard error max_k SE_k/|p_k|
(with ``target``: the largest SE_k/target_k over the targeted keys), a triple's score
multiplied by √(3/2) (the same total recording time as a pair: standard errors scale as
1/√time), then the best one refined by moving one speed at a time (halving steps, the
speeds kept half a grid step apart).  With ``target`` the duration is then the shortest
one (bisection on its logarithm; the information only grows with the duration) that
meets every target, rounded up to 3 significant digits.

Accuracy: the standard errors are first order (Cramér–Rao), exact for a linear model
with white Gaussian noise; identify's empirical scatter over noise draws agrees within
the spread of the draws (tests/test_experiment_plan.py).  They do not include the
"wells" of the contact time beyond what the averaged slope covers, nor model error.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    from matplotlib.figure import Figure

from centripush.models import display
from centripush.models.parameters import Case, ParameterError, replace_dotted, require_case
from centripush.models.status import ResultStatus
from centripush.problems.compliance import design_speed_range
from centripush.problems.force_trace import (
    MAX_FIT_PERIODS,
    MAX_FIT_SAMPLES,
    MIN_SPAN_PERIODS,
    check_speeds_in_window,
    parse_speeds,
)
from centripush.problems.identification import (
    DEFAULT_FIT,
    IDENTIFIABLE_RELATIVE_ERROR,
    ForwardModelError,
    case_value,
    check_keys,
    display_kind,
    fisher_covariance,
    trace_sensitivity,
)

__all__ = [
    "PLAN_BASELINE",
    "PLAN_DURATION",
    "PLAN_NOISE",
    "PLAN_SAMPLE_RATE",
    "ExperimentPlan",
    "PlanStatus",
    "plan_experiment",
]

#: default trace length after first contact [s]
PLAN_DURATION = 2.0
#: default sampling rate [Hz]
PLAN_SAMPLE_RATE = 5000.0
#: default white-noise std [N]: 2 mN at 5 kHz, the bench level issue 21's checks use
#: (the bundled traces, design/cases/bench-two-speed*.csv, carry 10 mN at 1 kHz, the
#: strain-gauge level of the paper's Fig. 14a: plan them with --noise 0.01 --sample-rate 1000)
PLAN_NOISE = 0.002
#: each planned trace starts this long before first contact [s]: the pre-contact baseline
#: that fixes the sensor offset, and with it the level of the mean force (the
#: steady-state information on the mean force stops growing with the duration once the
#: offset's uncertainty dominates: a longer baseline helps then, a longer push does not)
PLAN_BASELINE = 0.5
#: candidate speeds of the coarse search
GRID_POINTS = 10
#: refinement rounds (halving the step) of the recommended speeds
REFINE_ROUNDS = 3
#: significant digits the duration found for a target is rounded up to
DURATION_DIGITS = 3


class PlanStatus(ResultStatus):
    """Status of an experiment plan (docs/model.md §11)."""

    OK = (
        "ok",
        True,
        "every fitted key is identifiable from the planned traces (and every target met)",
    )
    NOT_IDENTIFIABLE = (
        "not_identifiable",
        False,
        "the planned traces do not determine some fitted keys (a singular direction of the "
        "Fisher information, or a relative standard error above 1/1.96): they are named "
        "and reported as null; the other predictions are conditional on their case values",
    )
    TARGET_NOT_MET = (
        "target_not_met",
        False,
        "the targets are not reached by any duration identify uses (at most "
        f"{MAX_FIT_PERIODS} periods after contact): the predictions are at that longest "
        "duration; add speeds, lower the noise or raise the sampling rate",
    )


@dataclass(frozen=True)
class ExperimentPlan:
    """Result of :func:`plan_experiment`; SI units throughout.

    ``predicted_std_errors`` maps the fitted keys to their predicted standard errors
    (None: not identifiable); ``correlation`` is the correlation matrix of the keys
    (contact times and offsets marginalised) over :attr:`parameters`.
    """

    status: PlanStatus
    message: str
    speeds: tuple[float, ...]  # rad/s, one trace each
    duration: float  # s, each trace after first contact
    sample_rate: float  # Hz
    noise: float  # N, white-noise std
    baseline: float  # s, each trace's record before first contact
    keys: tuple[str, ...]  # the fitted case keys
    values: dict[str, float]  # the case values the prediction is made at
    predicted_std_errors: dict[str, float | None]  # same units as the keys
    correlation: list[list[float | None]]  # –, over ``parameters``
    parameters: tuple[str, ...]  # names of the correlation rows
    not_identifiable: tuple[str, ...] = ()
    recommended: bool = False  # the speeds were chosen by the plan
    target: dict[str, float] = field(default_factory=dict)  # key → wanted std error
    window: tuple[float, float] = (math.nan, math.nan)  # rad/s, the speed window
    #: s, durations of :attr:`curve_std_errors` (shorter than ``duration`` and up to it)
    curve_durations: tuple[float, ...] = field(default=(), repr=False)
    #: the predicted standard errors at :attr:`curve_durations` (None: not identifiable)
    curve_std_errors: dict[str, tuple[float | None, ...]] = field(default_factory=dict, repr=False)

    @property
    def ok(self) -> bool:
        return self.status.ok

    def relative_std_errors(self) -> dict[str, float | None]:
        """SE_k / |p_k| at the case values (None: not identifiable)."""
        return {
            k: None if se is None else se / abs(self.values[k]) if self.values[k] else math.inf
            for k, se in self.predicted_std_errors.items()
        }

    def _rows(self) -> list[display.Row]:
        rows: list[display.Row] = [
            ("speeds", ", ".join(f"{w:.1f}" for w in self.speeds) + " rad/s", "text"),
            ("duration", self.duration, "time"),
        ]
        for key, se in self.predicted_std_errors.items():
            shown = (
                "not identifiable" if se is None else display.display_value(se, display_kind(key))
            )
            rows.append((f"σ({key})", shown, "text"))
        return rows

    def __repr__(self) -> str:
        return display.repr_line("ExperimentPlan", self.status, self._rows())

    def plot(self) -> Figure:
        """The predicted relative standard error of each key [%] against the duration of
        each trace [ms] (log-log), the plan's duration and the targets marked."""
        fig = display.new_figure()
        ax = fig.add_subplot()
        ms = display.scaled(1.0, "time")
        for i, (key, ses) in enumerate(self.curve_std_errors.items()):
            v = abs(self.values[key]) or 1.0
            pts = [
                (d * ms, 100 * se / v)
                for d, se in zip(self.curve_durations, ses, strict=True)
                if se
            ]
            if pts:
                x, y = zip(*pts, strict=True)
                ax.loglog(x, y, marker=".", color=f"C{i}", label=key)
            if key in self.target:
                ax.axhline(100 * self.target[key] / v, color=f"C{i}", ls=":", lw=1.0)
        ax.axvline(self.duration * ms, color="k", lw=0.8, ls="--", label="planned duration")
        ax.set_xlabel(f"duration of each trace after first contact [{display.UNITS['time'][0]}]")
        ax.set_ylabel("predicted relative standard error [%]")
        speeds = ", ".join(f"{w:.0f}" for w in self.speeds)
        ax.set_title(f"plan at {speeds} rad/s: {self.status.value}", fontsize=10)
        ax.legend(fontsize="small")
        return fig

    def _repr_html_(self) -> str:
        return display.html_table(
            "Identification experiment plan", self.status, self.message, self._rows(), self.ok
        )

    def to_dict(self) -> dict[str, Any]:
        """The JSON of ``centripush plan`` (docs/model.md §11), SI units."""
        return {
            "status": self.status.value,
            "speeds": list(self.speeds),
            "duration": self.duration,
            "predicted_std_errors": dict(self.predicted_std_errors),
            "correlation": [list(row) for row in self.correlation],
            "parameters": list(self.parameters),
            "sample_rate": self.sample_rate,
            "noise": self.noise,
            "baseline": self.baseline,
            "message": self.message,
        }


# -- the Fisher information of one trace --------------------------------------------------
@dataclass
class _Trace:
    """Sensitivities of one planned trace, scaled by 1/σ, up to the longest duration."""

    speed: float
    time: np.ndarray  # s, after first contact (the lead before it: negative)
    jac: np.ndarray  # (samples, P + 2), ∂F/∂(p, t_c, c) / σ
    cap: float  # s, the longest duration identify fits of this trace
    step: int  # every step-th sample of the full rate (identify's sample cap)
    rough: dict[str, str]  # keys the force is not differentiable in at this speed: why

    def rows(self, duration: float) -> np.ndarray:
        """R factor of the sensitivities up to ``duration`` (same singular values)."""
        m = int(np.searchsorted(self.time, min(duration, self.cap), side="right"))
        r: np.ndarray = np.linalg.qr(self.jac[:m], mode="r")  # type: ignore[assignment]
        return r


def _trace(
    case: Case,
    keys: tuple[str, ...],
    speed: float,
    longest: float,
    rate: float,
    noise: float,
    baseline: float,
) -> _Trace:
    at = replace_dotted(case, {"actuator.speed": speed})
    cap = MAX_FIT_PERIODS * at.period
    span = min(longest, cap)
    t = np.arange(0.0, baseline + span, 1.0 / rate)
    step = max(math.ceil(len(t) / MAX_FIT_SAMPLES), 1)
    t = t[::step]
    sens = trace_sensitivity(at, t, baseline, fit=keys)
    return _Trace(speed, t - baseline, sens.jacobian / noise, cap, step, sens.rough)


@dataclass(frozen=True)
class _Prediction:
    se: dict[str, float | None]
    corr: np.ndarray  # over the identifiable keys
    kept: tuple[str, ...]
    dropped: dict[str, str]  # not identifiable key → why


def _covariance(blocks: Sequence[np.ndarray], cols: Sequence[int]) -> tuple[np.ndarray, ...]:
    """Identify's SVD of the stacked sensitivities (key columns ``cols`` kept).

    Returns the covariance of the kept keys and the null mask per kept key
    (:func:`~centripush.problems.identification.uncertainty.fisher_covariance`)."""
    p = len(cols)
    m = len(blocks)
    stacked = np.zeros((sum(b.shape[0] for b in blocks), p + 2 * m))
    row = 0
    for j, r in enumerate(blocks):
        n = r.shape[0]
        stacked[row : row + n, :p] = r[:, list(cols)]
        stacked[row : row + n, p + 2 * j : p + 2 * j + 2] = r[:, -2:]
        row += n
    cov, loads = fisher_covariance(stacked)
    return cov[:p, :p], loads[:p]


def _predict(
    keys: tuple[str, ...],
    values: Mapping[str, float],
    blocks: Sequence[np.ndarray],
    rough: Mapping[str, str] | None = None,
) -> _Prediction:
    """Standard errors with identify's rules: drop what is not identifiable (from the
    start: the ``rough`` keys the force is not differentiable in), repeat."""
    dropped: dict[str, str] = dict(rough or {})
    while True:
        kept = tuple(k for k in keys if k not in dropped)
        if not kept:
            return _Prediction({k: None for k in keys}, np.zeros((0, 0)), kept, dropped)
        cols = [keys.index(k) for k in kept]
        cov, null = _covariance(blocks, cols)
        se = np.sqrt(np.maximum(np.diag(cov), 0.0))
        new: dict[str, str] = {}
        for i, key in enumerate(kept):
            v = values[key]
            rel = se[i] / abs(v) if v else math.inf
            if key == "platform.friction_static" and "platform.friction" in kept:
                j = kept.index("platform.friction")  # judged by the excess μ_s − μ
                excess = v - values["platform.friction"]
                var = cov[i, i] + cov[j, j] - 2.0 * cov[i, j]
                rel = math.sqrt(max(var, 0.0)) / excess if excess > 0 else math.inf
            if null[i]:
                new[key] = "it lies in a singular direction of the Fisher information"
            elif not rel <= IDENTIFIABLE_RELATIVE_ERROR:
                new[key] = (
                    f"its relative standard error would be {rel:.3g} > "
                    f"{IDENTIFIABLE_RELATIVE_ERROR:.3g}"
                )
        if not new:
            std = np.where(se > 0, se, 1.0)
            corr = cov / np.outer(std, std)
            out: dict[str, float | None] = {k: None for k in keys}
            out.update({k: float(se[i]) for i, k in enumerate(kept)})
            return _Prediction(out, corr, kept, dropped)
        dropped.update(new)


def _score(pred: _Prediction, scale: Mapping[str, float]) -> tuple[int, float]:
    """(keys not identifiable, largest SE_k / scale_k): smaller is better."""
    ratios = [se / scale[k] for k in scale if (se := pred.se.get(k)) is not None]
    worst = max(ratios, default=0.0)
    return len(pred.dropped), worst


# -- the plan ------------------------------------------------------------------------------
def parse_target(target: Mapping[str, float] | str | None, keys: Sequence[str]) -> dict[str, float]:
    """``KEY=SE,...`` (or a mapping) → {key: wanted standard error}; ValueError naming the
    problem ("target: ...")."""
    if target is None:
        return {}
    if isinstance(target, str):
        pairs: dict[str, float] = {}
        for item in (s.strip() for s in target.split(",")):
            name, eq, text = item.partition("=")
            try:
                if not eq:
                    raise ValueError
                pairs[name.strip()] = float(text)
            except ValueError:
                raise ValueError(
                    f"target: {item!r} is not KEY=SE (e.g. platform.friction=0.005)"
                ) from None
        target = pairs
    out: dict[str, float] = {}
    for key, given in target.items():
        value = float(given)
        if key not in keys:
            raise ValueError(f"target: {key!r} is not a fitted key ({', '.join(keys)})")
        if not (math.isfinite(value) and value > 0):
            raise ValueError(f"target: {key} = {value!r} must be a positive standard error")
        out[key] = float(value)
    if not out:
        raise ValueError("target: name at least one KEY=SE")
    return out


def plan_experiment(
    case: Case,
    fit: Sequence[str] | str = DEFAULT_FIT,
    speeds: Sequence[float] | str | None = None,
    *,
    duration: float = PLAN_DURATION,
    sample_rate: float = PLAN_SAMPLE_RATE,
    noise: float = PLAN_NOISE,
    baseline: float = PLAN_BASELINE,
    target: Mapping[str, float] | str | None = None,
    progress: Callable[[str], None] | None = None,
) -> ExperimentPlan:
    """Predicted standard errors and correlation of identifying ``fit`` (module docstring).

    Parameters
    ----------
    case : the case; the prediction is made at its values.
    fit : the keys identify would fit (default μ and k), a sequence or "a,b".
    speeds : motor speeds [rad/s], one trace each, inside the speed window; None: the
        recommended two or three.
    duration : each trace's length after first contact [s]; with ``target`` the search
        starts from it only for choosing speeds.
    sample_rate : Hz.  noise : white-noise std [N].
    baseline : each trace's record before first contact [s] (it fixes the offset).
    target : {key: wanted standard error} or "key=se,...": the duration reaching every
        target is searched.
    progress : called with a short stage name as the search goes (the CLI's progress line).

    Returns
    -------
    ExperimentPlan with status "ok", "not_identifiable" or "target_not_met".  Raises
    ``ValueError`` ("fit: ...", "speeds: ...", "target: ...", "duration: ...") for
    input that cannot be planned.
    """
    require_case(case)
    keys = check_keys(case, fit)
    wanted = parse_target(target, keys)
    given = parse_speeds(speeds)
    numbers = {"duration": duration, "sample_rate": sample_rate, "noise": noise}
    for name, value in numbers.items():
        if not (math.isfinite(value) and value > 0):
            raise ValueError(f"{name}: {value!r} must be a positive number")
    if not (math.isfinite(baseline) and baseline >= 0):
        raise ValueError(f"baseline: {baseline!r} must be a number >= 0")
    lo, hi = check_speeds_in_window(case, given or ())
    if given is not None:
        if len(set(given)) != len(given):
            raise ValueError("speeds: a speed is named twice (one trace per speed)")
    min_duration = MIN_SPAN_PERIODS * 2 * math.pi / lo
    if duration < min_duration:
        raise ValueError(
            f"duration: {duration:g} s is below {MIN_SPAN_PERIODS:g} periods of the slowest "
            f"speed ({min_duration * 1e3:.6g} ms)"
        )
    if duration * sample_rate < 20:
        raise ValueError("duration: fewer than 20 samples per trace")
    values = {k: case_value(case, k) for k in keys}
    scale = wanted or {k: abs(v) if v else 1.0 for k, v in values.items()}
    traces: dict[tuple[float, float], _Trace | None] = {}

    def trace(w: float, span: float) -> _Trace | None:
        if (w, span) not in traces:
            try:
                traces[w, span] = _trace(case, keys, w, span, sample_rate, noise, baseline)
            except (ForwardModelError, ParameterError):
                traces[w, span] = None
        return traces[w, span]

    def predict(ws: Sequence[float], d: float, span: float | None = None) -> _Prediction | None:
        got = [trace(w, d if span is None else span) for w in ws]
        if any(t is None for t in got):
            return None
        rough = {k: why for t in got if t is not None for k, why in t.rough.items()}
        return _predict(keys, values, [t.rows(d) for t in got if t is not None], rough)

    notes: list[str] = []
    if given is None:
        if progress:
            progress("choosing speeds")
        low, high = design_speed_range(case, lo, hi)
        if not low < high:
            raise ValueError(
                f"speeds: the design's speed window is empty ({low:.1f} … {high:.1f} rad/s: "
                "requirements.onset_margin, liftoff_margin, bounds.speed): none to recommend"
            )
        chosen = _recommend(low, high, lambda ws: predict(ws, duration), scale)
        if chosen is None:
            raise ValueError("speeds: the forward model fails at every speed of the window")
        ws = chosen
    else:
        ws = given
        for w in ws:
            if trace(w, duration) is None:
                raise ValueError(f"speeds: the case does not push at {w:g} rad/s")
    longest = MAX_FIT_PERIODS * 2 * math.pi / min(ws)  # the slowest trace's fitted span
    status = PlanStatus.OK
    span = duration  # the length the traces of the curve below are simulated for
    if wanted:
        if progress:
            progress("searching the duration")
        duration, span, met = _duration(
            lambda d, span: predict(ws, d, span), wanted, duration, min_duration, longest
        )
        if not met:
            status = PlanStatus.TARGET_NOT_MET
    pred = predict(ws, duration)
    curve_d = [float(d) for d in np.geomspace(min_duration, duration, 12)]
    curve = [predict(ws, float(d), span) for d in curve_d]
    curve_se = {k: tuple(None if c is None else c.se[k] for c in curve) for k in keys}
    if pred is None:
        raise ValueError(f"duration: the case does not push for {duration:g} s at these speeds")
    used = [traces[w, duration] for w in ws]
    caps = [t.cap for t in used if t is not None]
    if duration > min(caps):
        notes.append(
            f"identify fits at most {MAX_FIT_PERIODS} periods after contact "
            f"({min(caps) * 1e3:.6g} ms at {max(ws):.1f} rad/s): the prediction counts only those"
        )
    steps = max(t.step for t in used if t is not None)
    if steps > 1:
        notes.append(f"identify keeps one sample in {steps} (MAX_FIT_SAMPLES)")
    if pred.dropped:
        status = PlanStatus.NOT_IDENTIFIABLE
        text = "; ".join(
            f"{k} is not identifiable from these traces ({why})" for k, why in pred.dropped.items()
        )
        if pred.kept:
            text += "; the others are predicted with it held at the case value"
        message = text
    elif status == PlanStatus.TARGET_NOT_MET:
        message = "; ".join(
            f"{k}: {pred.se[k]:.3g} > target {wanted[k]:.3g}"
            for k in wanted
            if (pred.se[k] or math.inf) > wanted[k]
        )
        message = (
            f"the targets are not reached at {duration * 1e3:.6g} ms per trace ({message}); a "
            f"longer baseline before contact ({baseline * 1e3:.6g} ms) or more speeds may help"
        )
    else:
        rel = {k: float(pred.se[k]) / abs(values[k]) for k in keys if values[k]}  # type: ignore[arg-type]
        worst = max(rel, key=lambda k: rel[k])
        how = "recommended" if given is None else "given"
        traces_at = "one trace" if len(ws) == 1 else f"{len(ws)} traces"
        message = (
            f"{traces_at} at the {how} speeds, {duration * 1e3:.6g} ms each after contact: "
            f"largest relative standard error {rel[worst]:.3g} ({worst})"
        )
        if wanted:
            message += "; the shortest duration meeting every target"
    if notes:
        message += "; " + "; ".join(notes)
    correlation: list[list[float | None]] = [
        [
            float(pred.corr[pred.kept.index(a), pred.kept.index(b)])
            if a in pred.kept and b in pred.kept
            else None
            for b in keys
        ]
        for a in keys
    ]
    return ExperimentPlan(
        status=status,
        message=message,
        speeds=tuple(ws),
        duration=float(duration),
        sample_rate=float(sample_rate),
        noise=float(noise),
        baseline=float(baseline),
        keys=keys,
        values=values,
        predicted_std_errors=pred.se,
        correlation=correlation,
        parameters=keys,
        not_identifiable=tuple(pred.dropped),
        recommended=given is None,
        target=wanted,
        window=(lo, hi),
        curve_durations=tuple(float(d) for d in curve_d),
        curve_std_errors=curve_se,
    )


def _recommend(
    lo: float,
    hi: float,
    predict: Callable[[Sequence[float]], _Prediction | None],
    scale: Mapping[str, float],
) -> tuple[float, ...] | None:
    """Two or three speeds in [lo, hi] minimising the largest SE_k/scale_k (module
    docstring): every pair and triple of a grid, then the best refined one speed at a
    time."""
    a, b = lo, hi
    grid = [float(w) for w in np.linspace(a, b, GRID_POINTS)]

    def score(ws: Sequence[float]) -> tuple[int, float]:
        pred = predict(tuple(sorted(ws)))
        if pred is None:
            return (len(scale) + 1, math.inf)
        n_bad, worst = _score(pred, scale)
        return n_bad, worst * math.sqrt(len(ws) / 2.0)  # the same total recording time

    best: tuple[tuple[int, float], tuple[float, ...]] | None = None
    for size in (2, 3):
        for ws in itertools.combinations(grid, size):
            s = score(ws)
            if best is None or s < best[0]:
                best = (s, ws)
    assert best is not None
    if math.isinf(best[0][1]):
        return None
    (s_best, ws_best) = best
    step = (b - a) / (GRID_POINTS - 1) / 2.0
    apart = step  # the speeds stay at least half a grid step apart
    for _ in range(REFINE_ROUNDS):
        for i in range(len(ws_best)):
            for sign in (-1.0, 1.0):
                w = min(max(ws_best[i] + sign * step, a), b)
                trial = tuple(sorted((*ws_best[:i], w, *ws_best[i + 1 :])))
                if min(np.diff(trial)) < apart:
                    continue
                s = score(trial)
                if s < s_best:
                    s_best, ws_best = s, trial
        step /= 2.0
    return tuple(round(w, 1) for w in sorted(ws_best))


def _meets(pred: _Prediction | None, wanted: Mapping[str, float]) -> bool:
    if pred is None or pred.dropped:
        return False
    return all(float(pred.se[k]) <= se for k, se in wanted.items())  # type: ignore[arg-type]


def _round_up(x: float, digits: int = DURATION_DIGITS) -> float:
    e = math.floor(math.log10(x)) - digits + 1
    return math.ceil(x / 10.0**e - 1e-9) * 10.0**e


def _duration(
    predict: Callable[[float, float], _Prediction | None],
    wanted: Mapping[str, float],
    start: float,
    shortest: float,
    longest: float,
) -> tuple[float, float, bool]:
    """The shortest duration in [shortest, longest] meeting every target, rounded up:
    (duration, the span simulated, met).  ``predict(d, span)`` uses traces simulated for
    ``span`` s.  The bracket doubles from ``start`` (each step simulates the longer
    traces once), then a bisection on the log of the duration within it (the
    information only grows with the duration)."""
    hi = min(max(start, shortest), longest)
    lo = shortest
    while not _meets(predict(hi, hi), wanted):
        if hi >= longest:
            return longest, longest, False
        lo, hi = hi, min(2.0 * hi, longest)
    span = hi
    if lo >= hi or _meets(predict(lo, span), wanted):
        return _round_up(lo), span, True
    while hi / lo > 1.0 + 10.0 ** (-DURATION_DIGITS):
        mid = math.sqrt(lo * hi)
        if _meets(predict(mid, span), wanted):
            hi = mid
        else:
            lo = mid
    return min(_round_up(hi), longest), span, True
