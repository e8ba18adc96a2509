"""The result of identify (docs/model.md §11): its status words, the result with its
JSON, table and figure, and the builders of a joint result and of a failed one."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING, Any

import numpy as np

from centripush.models import display
from centripush.models.parameters import Case
from centripush.models.status import ResultStatus
from centripush.problems.force_trace import ContactOnset, ForceTrace
from centripush.problems.identification.keys import display_kind

if TYPE_CHECKING:
    from matplotlib.figure import Figure


__all__ = [
    "IdentificationResult",
    "IdentificationStatus",
    "correlation_rows",
    "failed_result",
    "joint_result",
    "nuisance_names",
    "trace_name",
    "with_status",
]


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
    #: (the profile likelihood; :mod:`.uncertainty`, "Intervals")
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
        views = self.trace_results
        fig = display.new_figure(8.0, 5.5 * len(views))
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
        top.set_title(f"{trace_name(self.source)}{speed}: {self.status.value}", fontsize=10)
        bottom.axhline(0.0, color="k", lw=0.6)
        bottom.set_ylabel("residual [mN]")
        bottom.set_xlabel("time t [ms]")


def trace_name(source: str) -> str:
    """The file name of a trace's source (for messages and titles)."""
    return source.replace("\\", "/").rsplit("/", 1)[-1]


def nuisance_names(count: int) -> tuple[str, ...]:
    """Names of the per-trace unknowns in the correlation's rows (one trace: as before)."""
    if count == 1:
        return ("contact_time", "sensor_offset")
    return tuple(
        f"traces[{i}].{name}" for i in range(count) for name in ("contact_time", "sensor_offset")
    )


def correlation_rows(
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


def joint_result(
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


def with_status(
    result: IdentificationResult, status: IdentificationStatus, message: str
) -> IdentificationResult:
    """``result`` and each of its per-trace views with ``status``, the result with ``message``."""
    views = tuple(replace(view, status=status) for view in result.traces)
    return replace(result, status=status, message=message, traces=views)


def failed_result(
    case: Case,
    cases: Sequence[Case],
    traces: Sequence[ForceTrace],
    keys: tuple[str, ...],
    starts: dict[str, float],
    message: str,
    fits: Sequence[np.ndarray] | None = None,
) -> IdentificationResult:
    """A failed fit: no estimates, the per-trace views and, for several traces, the joint
    result (``fits``: the model force at the last estimate, NaN when there is none)."""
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
    every = (*keys, *nuisance_names(m))
    empty: list[list[float | None]] = [[None] * len(every) for _ in every]
    return joint_result(views, IdentificationStatus.FAILED, message, empty, every, case, 0)
