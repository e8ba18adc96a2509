"""One motor speed for every scenario: the speeds that meet every requirement (docs/model.md §10).

In ``requirements.robust = "fixed"`` mode a robust design shares k, b and the motor speed
ω between every scenario.  Over a box of friction a few hundredths wide the speeds that
hold the mean force in its band at every scenario can be a window of a few rad/s, or a
fraction of one, at about 1000 rad/s.  :func:`speed_interval` finds that window for given
(k, b) directly instead of leaving a local search to land in it:

- **band of one scenario.** The mean force F̄(ω) of the exact periodic orbit rises with ω
  inside the speed window: the friction rectification grows with the drive
  F0 = n m_e r ω², while the normal-force modulation that produces it keeps its shape
  (checked along the worked example's whole window, every k, b corner, in
  ``tests/test_fixed_speed.py``; every edge found here also checks the sign of the model's
  exact dF̄/dω and says so in ``monotone``).  So the band F* (1 − tol) <= F̄ <= F* (1 + tol)
  of a scenario is one interval of speeds, between the speeds at which F̄ equals each end
  of the band.  Each is found by the safeguarded Newton of the retuning rule
  (``problems.compliance.speed_for_force``, relative :data:`EDGE_TOL` in force) within
  the scenario's speed window; where F̄ stays inside the band up to an end of the window,
  that end of the window is the edge, and where it never reaches the band the scenario
  has no admissible speed.
- **intersection.** The candidate interval is the intersection of every scenario's band
  interval and speed window (onset margin below, lift-off or tipping margin above: the
  ``speed_min`` / ``speed_max`` rows).
- **the other rows** (non-detachment, τ, support loads) move slowly with ω across such an
  interval; every row of every scenario (:func:`scenario_rows`) is evaluated at
  :data:`SAMPLES` evenly spaced speeds of the candidate interval, ends included.  Where a
  sample fails next to one that holds, the end is moved onto the crossing by bisection
  (to :data:`SPEED_TOL` relative); the result is the longest run of holding samples so
  bounded.  Rows that fail and hold again between two samples are not seen: the sampling
  assumes that each such row crosses its bound at most once over the interval.

Feasible means what it means for every design of the project: every row's scaled
violation summed below ``FEASIBILITY_TOLERANCE``; a gap between the band intervals so
narrow that a speed in it meets that is an interval of one speed (a robust optimum whose
band binds at both ends sits there).  An empty result carries the least total violation
over its samples and the speed where it occurs (for a band gap, the ends of the gap and
its middle): the measure an outer search over (k, b) drives to zero (``problems.robust``).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np

from centripush.models.parameters import Case
from centripush.problems.compliance import (
    FEASIBILITY_TOLERANCE,
    SpeedWindow,
    orbit_rows,
    solve_safely,
    speed_for_force,
)
from centripush.problems.requirements import Requirement, speed_rows

__all__ = [
    "EDGE_TOL",
    "SAMPLES",
    "SPEED_TOL",
    "ScenarioLike",
    "SpeedInterval",
    "assess_scenario",
    "scenario_rows",
    "speed_interval",
]

#: relative accuracy in force of the speeds at which F̄ meets an end of the band
EDGE_TOL = 1e-9
#: evenly spaced speeds (ends included) at which every row is checked over the candidate
SAMPLES = 5
#: relative distance in force from the band's end at which a search that stopped on its
#: bracket still counts as on the edge
NEAR_EDGE = 1e-7
#: relative accuracy in speed of an end moved onto a row's crossing by bisection
SPEED_TOL = 1e-9


class ScenarioLike(Protocol):
    """What :func:`speed_interval` needs of a scenario
    (:class:`problems.robust.scenarios.ScenarioModel`)."""

    case: Case  # the scenario's case
    model: Any  # its warm periodic model (models.periodic.SteadyStateModel)
    window: SpeedWindow  # its admissible speeds


def scenario_rows(
    case: Case, res: Any, speed: float, window: SpeedWindow, tolerance: float
) -> list[Requirement]:
    """Every requirement row of one scenario at a solved orbit (speed window included)."""
    return orbit_rows(case, res, speed, tolerance) + speed_rows(speed, window.low, window.high)


def assess_scenario(
    sc: ScenarioLike, k: float, b: float, w: float, tolerance: float
) -> tuple[Any, float, float, str | None]:
    """(result, scaled violation, objective [N], worst row) of one scenario at (k, b, ω)."""
    res = solve_safely(sc.model, k, b, w)
    if res.status != "ok":
        return res, math.inf, math.inf, f"no attached orbit ({res.status})"
    rows = scenario_rows(sc.case, res, w, sc.window, tolerance)
    viols = [(r.violation(), r.name) for r in rows]
    viol = sum(v for v, _ in viols)
    worst = max(viols)
    objective = float(getattr(res, sc.case.requirements.objective))
    return res, viol, objective, (worst[1] if worst[0] > 0 else None)


@dataclass(frozen=True)
class SpeedInterval:
    """The speeds [rad/s] at which (k, b) meets every row at every scenario.

    ``low`` <= ``high`` when there are such speeds (``ok``); otherwise ``low`` > ``high``
    (a gap: the band intervals do not overlap) or both are NaN (no scenario has a band
    interval, or no sample holds).  ``band`` holds each scenario's band interval within
    its speed window, ``binding_low`` / ``binding_high`` the scenario index and row that
    set each end.  ``speed`` is the sample of least worst-case objective (``ok``) or of
    least total ``violation`` (empty); ``objective`` its worst objective [N].
    """

    stiffness: float  # N/m
    damping: float  # N·s/m
    low: float  # rad/s
    high: float  # rad/s
    band: tuple[tuple[float, float], ...]  # rad/s, per scenario
    binding_low: tuple[int, str]
    binding_high: tuple[int, str]
    speed: float  # rad/s, the best sample (module docstring)
    violation: float  # scaled violation of every row at ``speed`` (0 when ok)
    objective: float  # N, the worst objective over the scenarios at ``speed``
    monotone: bool  # dF̄/dω > 0 at every band edge found
    solves: int  # periodic solves spent

    @property
    def ok(self) -> bool:
        """Is there a speed that meets every row at every scenario?"""
        return bool(self.low <= self.high)

    @property
    def width(self) -> float:
        """rad/s, ``high − low`` (negative: the gap between the band intervals)."""
        return self.high - self.low


def _edge(
    sc: ScenarioLike, k: float, b: float, level: float, guess: float | None, count: list[str]
) -> tuple[float, bool, bool]:
    """The speed at which F̄ = ``level`` in the scenario's window: ``(ω, hit, slope_ok)``;
    not hit: the window's low end when F̄ exceeds the level throughout, its high end
    when F̄ stays below it (``hit`` False in both; ``ω`` NaN without any orbit)."""
    w, res, hit = speed_for_force(
        sc.model, k, b, level, sc.window, guess, rel_tol=EDGE_TOL, statuses=count
    )
    if res is None:
        return math.nan, False, True
    if hit or abs(res.mean_force / level - 1.0) <= NEAR_EDGE:
        slope = res.derivatives.get("mean_force", {}).get("omega", math.nan)
        return w, True, not slope <= 0.0
    return (sc.window.low if res.mean_force > level else sc.window.high), False, True


def _violation_at(
    scs: Sequence[ScenarioLike], k: float, b: float, w: float, tolerance: float
) -> tuple[float, float, tuple[int, str]]:
    """(total scaled violation, worst objective [N], (scenario, row) violated most) of
    every scenario at (k, b, ω)."""
    total, worst = 0.0, 0.0
    most: tuple[float, int, str] = (0.0, -1, "")
    for i, sc in enumerate(scs):
        _, viol, objective, row = assess_scenario(sc, k, b, w, tolerance)
        total += viol
        worst = max(worst, objective)
        if row is not None and viol > most[0]:
            most = (viol, i, row)
    return total, worst, (most[1], most[2])


def speed_interval(
    scenarios: Sequence[ScenarioLike],
    k: float,
    b: float,
    *,
    target: float,
    tolerance: float,
    guess: float | None = None,
) -> SpeedInterval:
    """The speeds at which (k [N/m], b [N·s/m]) meet every requirement row of every
    scenario, the band F̄ within ``target`` (1 ± ``tolerance``) (module docstring).

    ``guess`` [rad/s]: where to start the edge searches (e.g. the last interval's middle).
    """
    statuses: list[str] = []
    band: list[tuple[float, float]] = []
    lows: list[tuple[float, int, str]] = []
    highs: list[tuple[float, int, str]] = []
    monotone = True
    for i, sc in enumerate(scenarios):
        win = sc.window
        lo, hit_lo, ok_lo = _edge(sc, k, b, target * (1 - tolerance), guess, statuses)
        hi, hit_hi, ok_hi = _edge(sc, k, b, target * (1 + tolerance), lo, statuses)
        monotone = monotone and ok_lo and ok_hi
        unreachable = (not hit_lo and lo == win.high) or (not hit_hi and hi == win.low)
        if math.isnan(lo) or math.isnan(hi) or unreachable:
            lo, hi = win.high, win.low  # the band is out of reach in this window
            hit_lo = hit_hi = True  # the band rows, not the window, empty it
        band.append((lo, hi))
        lows.append((lo, i, "mean_force_low" if hit_lo else "speed_min"))
        highs.append((hi, i, "mean_force_high" if hit_hi else "speed_max"))
        guess = 0.5 * (lo + hi) if lo <= hi else guess
    low, i_lo, row_lo = max(lows)
    high, i_hi, row_hi = min(highs)
    n_solves = len(statuses)
    if not low <= high:  # a gap between the band intervals: score its ends and middle
        samples = [high, 0.5 * (low + high), low]
        scored = [_violation_at(scenarios, k, b, w, tolerance) for w in samples]
        n_solves += len(samples) * len(scenarios)
        j = int(np.argmin([s[0] for s in scored]))
        if scored[j][0] <= FEASIBILITY_TOLERANCE:  # a gap within the feasibility tolerance
            low = high = samples[j]
        return SpeedInterval(k, b, low, high, tuple(band), (i_lo, row_lo), (i_hi, row_hi),
                             samples[j], scored[j][0], scored[j][1], monotone,
                             n_solves)  # fmt: skip
    ws = [low] if high == low else list(np.linspace(low, high, SAMPLES))
    scored = [_violation_at(scenarios, k, b, w, tolerance) for w in ws]
    n_solves += len(ws) * len(scenarios)
    holds = [s[0] <= FEASIBILITY_TOLERANCE for s in scored]
    if not any(holds):
        j = int(np.argmin([s[0] for s in scored]))
        return SpeedInterval(k, b, math.nan, math.nan, tuple(band), scored[j][2],
                             scored[j][2], ws[j], scored[j][0], scored[j][1], monotone,
                             n_solves)  # fmt: skip
    # the longest run of holding samples, its ends moved onto the crossings
    runs: list[tuple[int, int]] = []
    start = None
    for j, h in enumerate([*holds, False]):
        if h and start is None:
            start = j
        elif not h and start is not None:
            runs.append((start, j - 1))
            start = None
    first, last = max(runs, key=lambda r: (r[1] - r[0], -r[0]))
    count = [0]

    def crossing(good: float, bad: float, why: tuple[int, str]) -> tuple[float, int, str]:
        """The last holding speed from ``good`` towards ``bad``; the row failing beyond."""
        while abs(bad - good) > SPEED_TOL * abs(good):
            mid = 0.5 * (good + bad)
            viol, _, row = _violation_at(scenarios, k, b, mid, tolerance)
            count[0] += len(scenarios)
            if viol <= FEASIBILITY_TOLERANCE:
                good = mid
            else:
                bad, why = mid, row
        return good, why[0], why[1]

    if first > 0:
        low, i_lo, row_lo = crossing(ws[first], ws[first - 1], scored[first - 1][2])
    if last < len(ws) - 1:
        high, i_hi, row_hi = crossing(ws[last], ws[last + 1], scored[last + 1][2])
    j = min(range(first, last + 1), key=lambda m: scored[m][1])
    return SpeedInterval(k, b, low, high, tuple(band), (i_lo, row_lo), (i_hi, row_hi), ws[j],
                         scored[j][0], scored[j][1], monotone,
                         n_solves + count[0])  # fmt: skip
