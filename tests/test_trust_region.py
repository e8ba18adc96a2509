"""The one trust-region driver (problems/trust_region.py) on problems with known answers."""

from __future__ import annotations

import math
from dataclasses import dataclass

import pytest

from centripush.problems.trust_region import (
    MIN_TRUST,
    Trial,
    better,
    refine,
    trust_log,
    trust_speed,
)


@dataclass(frozen=True)
class _P:
    x: float
    feasible: bool = True
    violation: float = 0.0

    @property
    def objective(self) -> float:
        return (math.log(self.x) - math.log(7.0)) ** 2 + 1.0  # least at x = 7


def _step_to_box_edge(current: _P, trust: float) -> Trial[_P]:
    """A model step that goes to the box's edge towards x = 7, or to 7 when inside."""
    lo, hi = trust_log(current.x, 1e-3, 1e3, trust)
    return Trial(_P(min(max(7.0, lo), hi)), "Solve_Succeeded", (lo, hi))


def _inside(trial: Trial[_P], previous: _P, trust: float) -> bool:
    lo, hi = trial.info
    return lo < trial.candidate.x < hi


def test_intervals_closed_form() -> None:
    assert trust_log(2.0, 1e-3, 1e3, 0.5) == pytest.approx(
        (2.0 / math.exp(0.5), 2.0 * math.exp(0.5))
    )
    assert trust_log(2.0, 1.5, 1e3, 0.5) == pytest.approx((1.5, 2.0 * math.exp(0.5)))
    assert trust_speed(1000.0, 0.0, 1020.0, 0.5) == pytest.approx((950.0, 1020.0))


def test_walks_to_the_optimum_in_box_steps() -> None:
    # from x = 1 with e^0.5 steps: 1 -> 1.65 -> 2.72 -> 4.48 -> 7 (inside the box: done)
    out = refine(_P(1.0), _step_to_box_edge, done=_inside, max_steps=10, trust=0.5)
    assert out.point.x == pytest.approx(7.0)
    assert out.steps == math.ceil(math.log(7.0) / 0.5)
    assert out.accepted is not None and out.accepted.candidate is out.point


def test_a_rejected_step_halves_the_region_until_the_floor() -> None:
    calls: list[float] = []

    def worse(current: _P, trust: float) -> Trial[_P]:
        calls.append(trust)
        return Trial(_P(current.x * 100.0), "Infeasible_Problem_Detected")

    out = refine(_P(7.0), worse, done=_inside, max_steps=50, trust=0.5)
    assert out.point.x == 7.0 and out.accepted is None
    assert calls == [0.5 * 0.5**n for n in range(len(calls))]
    assert calls[-1] * 0.5 < MIN_TRUST <= calls[-1]


def test_ranking() -> None:
    assert better(_P(7.0), _P(1.0))  # lower objective
    assert not better(_P(1.0), _P(7.0))
    assert better(_P(1.0), _P(7.0, feasible=False, violation=1.0))  # feasible beats infeasible
    assert not better(_P(7.0, False, 2.0), _P(7.0, False, 1.0))  # more infeasible
    assert better(_P(7.0, False, 0.5), _P(7.0, False, 1.0))
    assert not better(_P(7.0 * (1 + 1e-12)), _P(7.0 * (1 + 2e-12)))  # below the improvement
