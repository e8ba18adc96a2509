"""The compiled hybrid engine (models/hybrid/kernel.py) against the pure-Python one.

engine.run_reference is the oracle: the same algorithm step by step in numpy, so the
two must give the same event kinds in the same order, event times within the event
tolerance rtol·T, the same segment and root-search counts, and samples and states that
agree to rounding (the two differ only in the order of the small sums).
"""

from __future__ import annotations

import numpy as np
import pytest

from centripush.design.input.case import bundled_case, load_case
from centripush.models.hybrid import engine
from centripush.models.hybrid.modes import ONE, System, initial_state

CASES = [
    ("soft-needle-fig14", 0.6),
    ("stiff-pin-table1", 0.1),
    ("stiff-pin-wall", 0.05),
    ("needle-fig9", 0.2),
    ("tro2008-soft", 0.3),
]


def _both(sys: System, z0: np.ndarray, m0, t_end: float, **kw):  # type: ignore[no-untyped-def]
    return engine.run(sys, z0, m0, t_end, **kw), engine.run_reference(sys, z0, m0, t_end, **kw)


def _assert_same(a: engine.RunLog, b: engine.RunLog, sys: System, rtol: float) -> None:
    assert a.status == b.status and a.message == b.message
    assert [e.kind for e in a.events] == [e.kind for e in b.events]
    assert [(e.modes_before, e.modes_after) for e in a.events] == [
        (e.modes_before, e.modes_after) for e in b.events
    ]
    for ea, eb in zip(a.events, b.events, strict=True):
        assert abs(ea.time - eb.time) <= rtol * sys.period
    for key in ("segments", "events", "root_calls", "extrema", "grid_points", "dip_checks"):
        assert a.counts[key] == b.counts[key], key
    assert a.seg_modes == b.seg_modes
    ta, za, ca = a.arrays()
    tb, zb, cb = b.arrays()
    assert len(ta) == len(tb) and (ca == cb).all()
    assert np.abs(ta - tb).max() <= rtol * sys.period
    # states: positions and velocities move with the event times (slope × rtol T)
    scale = np.abs(zb).max(axis=0) + 1e-300
    assert (np.abs(za - zb).max(axis=0) / scale).max() < 1e-6
    assert a.modes_final == b.modes_final and a.t_final == pytest.approx(b.t_final, abs=1e-15)


@pytest.mark.parametrize(("name", "t_end"), CASES)
def test_compiled_engine_matches_reference(name: str, t_end: float) -> None:
    case = load_case(bundled_case(name))
    sys = System(case)
    z0, m0 = initial_state(case, sys)
    a, b = _both(sys, z0, m0, t_end, forced_times=(0.5 * t_end,))
    assert a.counts["events"] > 10
    _assert_same(a, b, sys, 1e-9)
    # the integral of F_c (the mean force) to rounding
    assert a.z_final[-1] == pytest.approx(b.z_final[-1], rel=1e-9, abs=1e-15)


def test_compiled_engine_free_platform_under_load() -> None:
    case = load_case(bundled_case("paper-platform"))
    sys = System(case, load=0.2 * case.total_mass * 9.81 * case.platform.friction,
                 with_object=False)  # fmt: skip
    z0, m0 = initial_state(case, sys)
    a, b = _both(sys, z0, m0, 20 * case.period)
    assert a.counts["events"] > 10
    _assert_same(a, b, sys, 1e-9)


def test_compiled_engine_stops_as_the_reference() -> None:
    # the cascade check (two events at one instant with zeno_events = 1), the event
    # budget, and buffers grown mid-run (a long run: many sample and event blocks)
    case = load_case(bundled_case("soft-needle-fig14"))
    sys = System(case)
    z0, m0 = initial_state(case, sys)
    a, b = _both(sys, z0, m0, 0.2, zeno_events=1)
    assert a.status == "zeno" and len(a.events) == 2
    _assert_same(a, b, sys, 1e-9)
    a, b = _both(sys, z0, m0, 0.2, max_events=7)
    assert a.status == "stalled"
    _assert_same(a, b, sys, 1e-9)
    seen: list[float] = []
    a = engine.run(sys, z0, m0, 2.0, progress=seen.append)
    assert a.counts["events"] > 256 and seen  # past the first event buffer
    assert sorted(seen) == seen and seen[-1] <= 2.0


def test_compiled_engine_liftoff() -> None:
    # F0 > M_t g: the normal force reaches 0 and both engines stop at the same instant
    case = load_case(bundled_case("paper-platform"))
    sys = System(case, with_object=False)
    sys.f0 = 3.0 * sys.mt * 9.81  # a drive that lifts the platform off
    sys.row_n = sys.mt * 9.81 * np.eye(8)[ONE] + sys.f0 * np.eye(8)[6]
    z0, m0 = initial_state(case, sys)
    a, b = _both(sys, z0, m0, 5 * case.period)
    assert a.status == "liftoff"
    _assert_same(a, b, sys, 1e-9)
