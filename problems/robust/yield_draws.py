"""The yield of a robust design: seeded draws of the uncertain values meeting every
requirement, and its Wilson score interval (package docstring: yield).
"""

from __future__ import annotations

import math

import numpy as np

from centripush.models.parameters import Case, ParameterError, Uncertainty, replace_dotted
from centripush.models.periodic import SteadyStateModel, steady_state_function
from centripush.models.platform import platform_limits
from centripush.problems.compliance import SpeedWindow, orbit_rows, solve_safely, speed_window
from centripush.problems.requirements import speed_rows
from centripush.problems.robust.result import YieldEstimate
from centripush.problems.robust.scenarios import (
    ScenarioModel,
    build_scenario,
    candidate_scenarios,
    retune_speed,
    robust_mode,
)

__all__ = ["YIELD_SEED", "wilson_interval", "yield_estimate"]

#: seed of the yield draws
YIELD_SEED = 1
#: two-sided 95 % normal quantile (Wilson interval)
_Z95 = 1.959963984540054


def wilson_interval(met: int, n: int, z: float = _Z95) -> tuple[float, float]:
    """Wilson score interval of a binomial proportion met / n (95 % with the default z)."""
    if n <= 0:
        return (0.0, 1.0)
    p = met / n
    den = 1.0 + z * z / n
    centre = (p + z * z / (2 * n)) / den
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / den
    return (max(0.0, centre - half), min(1.0, centre + half))


def _draws(unc: Uncertainty, n: int, seed: int) -> list[dict[str, float]]:
    rng = np.random.default_rng(seed)
    cols = []
    for v in unc.values:
        if v.spread == "interval":
            assert v.low is not None and v.high is not None
            cols.append(rng.uniform(v.low, v.high, n))
        else:
            assert v.mean is not None and v.std is not None
            cols.append(rng.normal(v.mean, v.std, n))
    return [{key: float(c[i]) for key, c in zip(unc.keys, cols, strict=True)} for i in range(n)]


def _draw_window(case: Case, draw: Case, onset_bound: float | None) -> SpeedWindow:
    """The speed window of a draw: exact (:func:`speed_window`) when ``onset_bound`` is
    None, else with the lower edge from the bound on the motion onset."""
    if onset_bound is None:
        return speed_window(draw)
    req = draw.requirements
    upper = platform_limits(draw).upper_speed
    low, high = req.onset_margin * onset_bound, req.liftoff_margin * upper
    if case.bounds.speed is not None:
        low, high = max(low, case.bounds.speed[0]), min(high, case.bounds.speed[1])
    return SpeedWindow(low=low, high=high, motion_onset=onset_bound, upper_limit=upper)


def yield_estimate(
    case: Case,
    design: dict[str, float],
    scenarios: list[ScenarioModel] | None = None,
    *,
    draws: int | None = None,
    seed: int = YIELD_SEED,
    template: SteadyStateModel | None = None,
    retune_force: float | None = None,
) -> YieldEstimate:
    """The yield of ``design`` on ``case``'s uncertainty (package docstring); in "retune"
    mode each draw's ω puts F̄ on ``retune_force`` [N] (default: the target)."""
    unc = case.uncertainty
    assert unc is not None
    req = case.requirements
    target = req.mean_force
    assert target is not None
    mode = robust_mode(case)
    n = req.yield_draws if draws is None else draws
    k, b = design["stiffness"], design["damping"]
    aim = target if retune_force is None else retune_force
    if template is None:
        template = steady_state_function(case)
    if scenarios is None:
        scenarios = [build_scenario(case, v, template) for v in candidate_scenarios(unc)]
    onset_max = max(sc.window.motion_onset for sc in scenarios)
    boxes = {v.key: v.box for v in unc.values}
    met = 0
    failures: dict[str, int] = {}
    for values in _draws(unc, n, seed):
        try:
            dcase = replace_dotted(case, dict(values))
        except ParameterError:
            failures["invalid case"] = failures.get("invalid case", 0) + 1
            continue
        nearest = min(
            scenarios,
            key=lambda sc: sum(
                ((values[kk] - sc.values[kk]) / max(hi - lo, 1e-300)) ** 2
                for kk, (lo, hi) in boxes.items()
            ),
        )
        model = nearest.model.for_case(dcase)
        inside = all(lo <= values[kk] <= hi for kk, (lo, hi) in boxes.items())
        window = _draw_window(case, dcase, onset_max if inside else None)
        w = design["speed"]
        for exact in (not inside, True):
            if mode == "retune":
                w, _, _ = retune_speed(model, k, b, aim, window, w)
            if exact or w >= 1.1 * req.onset_margin * onset_max:
                break
            window = _draw_window(case, dcase, None)  # near the lower edge: the exact onset
        low, high = window.low, window.high
        res = solve_safely(model, k, b, w)
        if res.status != "ok":
            failures[res.status] = failures.get(res.status, 0) + 1
            continue
        rows = orbit_rows(dcase, res, w, req.mean_force_tolerance) + speed_rows(w, low, high)
        bad = [r.name for r in rows if not r.met(1e-9)]
        if bad:
            failures[bad[0]] = failures.get(bad[0], 0) + 1
        else:
            met += 1
    lo, hi = wilson_interval(met, n)
    return YieldEstimate(met / n, lo, hi, n, met, failures)
