"""An infeasible compliance problem: the binding requirement and what is reachable, named
from the scan (the force range over the speed window, τ near the target, the support
that every design near the target unloads).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from centripush.models.parameters import Case
from centripush.models.platform import support_load_minima
from centripush.problems.compliance.evaluation import Evaluation, metric_value, solve_safely
from centripush.problems.compliance.result import ComplianceResult, ComplianceStatus
from centripush.problems.compliance.window import SpeedWindow
from centripush.problems.requirements import (
    band_rows,
    metric_rows,
    time_constant_row,
    tipping_rows,
)

__all__ = ["infeasible_result"]


def _force_range(
    model: Any, evaluations: list[Evaluation], window: SpeedWindow
) -> tuple[float, float] | None:
    """Mean-force range over the scan's (k, b): least at the window's lowest speed,
    greatest at its highest (the mean force rises with ω), None without an orbit."""
    lows: list[float] = []
    highs: list[float] = []
    for kb in {(e.design["stiffness"], e.design["damping"]) for e in evaluations}:
        for w, into in ((window.low, lows), (window.high, highs)):
            r = solve_safely(model, kb[0], kb[1], w)
            if r.status == "ok":
                into.append(float(r.mean_force))
    if not lows or not highs:
        return None
    return min(lows), max(highs)


def infeasible_result(
    case: Case, evaluations: list[Evaluation], window: SpeedWindow, model: Any
) -> ComplianceResult:
    """Name the binding requirement and what is reachable, from the scan."""
    req = case.requirements
    ok = [e for e in evaluations if e.result.status == "ok"]
    reachable: dict[str, float] = {}
    if ok:
        forces = [metric_value(e.result, "mean_force") for e in ok]
        span = _force_range(model, evaluations, window) if window.low < window.high else None
        lo_f, hi_f = span if span is not None else (min(forces), max(forces))
        reachable["mean_force_min"] = float(min(lo_f, *forces))
        reachable["mean_force_max"] = float(max(hi_f, *forces))
        taus = [t for t in (metric_value(e.result, "time_constant") for e in ok) if t > 0]
        if taus and np.isfinite(taus).any():
            reachable["time_constant_min"] = float(np.nanmin(taus))
    target = req.mean_force or 0.0
    tol = req.mean_force_tolerance
    if not ok:
        binding = ("speed window",)
        message = (
            "no admissible periodic push anywhere in the design space "
            f"(speeds {window.low:.1f}-{window.high:.1f} rad/s)"
        )
    elif not band_rows(req, reachable["mean_force_max"], tol)[0].met():  # band above reach
        binding = ("requirements.mean_force",)
        message = (
            f"the target mean force {target * 1e3:.2f} mN exceeds what the platform can "
            f"push in its speed window: at most "
            f"{reachable['mean_force_max'] * 1e3:.2f} mN "
            f"(reachable {reachable['mean_force_min'] * 1e3:.2f}-"
            f"{reachable['mean_force_max'] * 1e3:.2f} mN over speeds "
            f"{window.low:.1f}-{window.high:.1f} rad/s: from onset_margin x motion onset "
            f"{window.motion_onset:.1f} rad/s to the lesser of bounds.speed and "
            f"liftoff_margin x lift-off {window.upper_limit:.1f} rad/s; a steady push's mean "
            "force is the cycle mean of the ground friction on the platform, not the "
            "quasi-static blocking force)"
        )
    elif not band_rows(req, reachable["mean_force_min"], tol)[1].met():  # band below reach
        binding = ("requirements.mean_force",)
        onset_edge = req.onset_margin * window.motion_onset
        origin = (
            f"= onset_margin {req.onset_margin:g} x motion onset {window.motion_onset:.1f} "
            "rad/s: the mean force vanishes as the speed falls to motion onset"
            if window.low <= onset_edge * (1 + 1e-12)
            else "= bounds.speed low"
        )
        message = (
            f"the target mean force {target * 1e3:.2f} mN is below the smallest reachable "
            f"{reachable['mean_force_min'] * 1e3:.2f} mN within the speed window "
            f"(lowest admissible speed {window.low:.1f} rad/s {origin})"
        )
    else:
        near = [e for e in ok if abs(metric_value(e.result, "mean_force") / target - 1) <= 2 * tol]
        # τ of the near designs where it is known (a τ below one period meets the row)
        known: list[tuple[float | None, float | None]] = [
            (e.result.time_constant, e.result.time_constant_below) for e in near
        ]
        known = [t for t in known if t != (None, None)] if near else [(math.inf, None)]
        tau_rows = [r for tau, below in known for r in time_constant_row(req, tau, below)]
        tau_min = min((float(r.value) for r in tau_rows), default=math.inf)
        if tau_rows and not any(r.met() for r in tau_rows):
            binding = ("requirements.time_constant_max",)
            reachable["time_constant_min_at_target"] = tau_min
            message = (
                f"time_constant_max = {req.time_constant_max:g} s is too short: the shortest "
                f"time constant the stiffness bounds allow at the target force is "
                f"{tau_min:.3g} s"
            )
        elif tipped := _tipping_everywhere(case, near):
            geometry = case.platform.geometry
            assert geometry is not None
            # held, the needle's force alone unloads it; else the d'Alembert force does
            key = "needle_height" if tipped[2] else "com_height"
            binding = (f"platform.geometry.{key}",)
            message = (
                f"every design near the target force unloads the {tipped[0]} support "
                f"(least load {tipped[1] * 1e3:.3g} mN at best, the contact force at "
                f"needle_height {geometry.needle_height:g} m"
                + ("" if tipped[2] else
                   f" and the d'Alembert force of the sliding platform at com_height "
                   f"{geometry.com_height:g} m; held it would keep its load")
                + "; docs/model.md §2, §12 tipping)"
            )  # fmt: skip
        else:
            binding = (f"requirements.detachment ({req.detachment})",)
            message = "every design near the target force detaches from the object"
    return ComplianceResult(
        status=ComplianceStatus.INFEASIBLE,
        message=message,
        design={},
        predicted=None,
        binding=binding,
        reachable=reachable,
        window=window,
    )


def _tipping_everywhere(
    case: Case, evaluations: list[Evaluation]
) -> tuple[str, float, bool] | None:
    """The support unloaded at every one of ``evaluations`` that meets the other rows
    (non-detachment, τ), its best least load [N] over them and whether the held
    platform's (a = 0) least load is negative too at that best one; None without
    geometry, without such evaluations, or where one of them keeps both supports
    loaded."""
    geometry = case.platform.geometry
    if geometry is None:
        return None
    worst: dict[str, float] = {}
    held: dict[str, float] = {}
    for e in evaluations:
        res = e.result
        others = metric_rows(case.requirements, res, time_constant=res.time_constant,
                             tolerance=case.requirements.mean_force_tolerance,
                             time_constant_below=res.time_constant_below)  # fmt: skip
        if not all(r.met() for r in others if not r.name.startswith("mean_force")):
            continue
        rows = tipping_rows(
            case,
            speed=e.design["speed"],
            min_force=float(res.min_force),
            max_force=float(res.max_force),
        )
        if all(r.met() for r in rows):
            return None
        still = support_load_minima(geometry, case.total_mass, case.actuator.unbalance,
                                    e.design["speed"], float(res.min_force),
                                    float(res.max_force))  # fmt: skip
        for r, h in zip(rows, still, strict=True):
            if float(r.value) > worst.get(r.name, -math.inf):
                worst[r.name], held[r.name] = float(r.value), float(h)
    if not worst:
        return None
    name, value = min(worst.items(), key=lambda kv: kv[1])
    return name.removeprefix("support_").removesuffix("_load"), value, held[name] < 0.0
