"""The post-processing of a hybrid run (models/hybrid/steady.py, simulation.py).

The compiled time-constant scan (steady.time_constant, kernel.tau_crossing) against the
numpy implementation it replaced (steady.time_constant_reference, kept as the oracle):
the same crossing to rounding on runs with attached pushes, detaching tips and impulse
trains, stick phases, crossings at the first sample (pushes that settle within one
period) and targets never reached.  The reuse of a case's System by ``simulate`` changes
no number.
"""

from __future__ import annotations

import dataclasses
import pickle

import numpy as np
import pytest

from centripush.design.input.case import bundled_case, load_case
from centripush.models.hybrid import engine, simulate, simulation
from centripush.models.hybrid.modes import IFC, EventLog, System, initial_state
from centripush.models.hybrid.steady import (
    steady_windows,
    time_constant,
    time_constant_reference,
)
from centripush.models.parameters import Case


def _variant(name: str, stiffness: float = 1.0, damping: float = 1.0) -> Case:
    case = load_case(bundled_case(name))
    m = case.manipulator
    return dataclasses.replace(
        case,
        manipulator=dataclasses.replace(
            m, stiffness=m.stiffness * stiffness, damping=m.damping * damping
        ),
    )


def _samples(case: Case, t_end: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
    """(t, z, F_c, first contact) of a compiled run, as simulation._result builds them."""
    sys = System(case)
    z0, m0 = initial_state(case, sys)
    log = engine.run(sys, z0, m0, t_end)
    t, z, c = log.arrays()
    fc = np.where(c, np.maximum(z @ sys.row_phi, 0.0), 0.0)
    ons = [e.time for e in log.events if e.kind == "contact_on"]
    return t, z, fc, ons[0] if ons else 0.0


RUNS = [
    ("needle-fig9", 1.0, 1.0, 0.6),  # attached push, τ of a few periods
    ("soft-needle-fig14", 1.0, 1.0, 0.8),  # slow attached push
    ("stiff-pin-table1", 1.0, 1.0, 0.1),  # impact train: the tip detaches every period
    ("stiff-pin-wall", 1.0, 1.0, 0.1),  # fixed wall, stiff pin
    ("needle-fig9", 1.0, 0.02, 0.4),  # light damping: detaching tip, stick phases
    ("needle-fig9", 30.0, 3.0, 0.3),  # stiff and damped: settles within about a period
    ("tro2008-soft", 1.0, 1.0, 0.6),
    ("paper-platform", 1.0, 1.0, 0.6),
]


@pytest.mark.parametrize(("name", "k", "b", "t_end"), RUNS)
def test_compiled_time_constant_matches_reference(
    name: str, k: float, b: float, t_end: float
) -> None:
    case = _variant(name, k, b)
    t, z, fc, first = _samples(case, t_end)
    T = case.period
    window = 20 * T
    mean = (z[-1, IFC] - np.interp(t[-1] - min(window, t[-1]), t, z[:, IFC])) / min(window, t[-1])
    found = 0
    # steady means (τ at TAU_FRACTION of them) from the first sample's level to beyond
    # the largest window mean (never met), from first contact and from later starts
    for frac in (0.01, 0.1, 0.3, 0.5, 0.632, 0.8, 0.95, 1.0, 1.05, 3.0, 1e6):
        for start in (first, first + 0.37 * T, first + 3.1 * T):
            ref = time_constant_reference(t, z, fc, start, frac * mean, T)
            new = time_constant(t, z, fc, start, frac * mean, T)
            if ref is None:
                assert new is None, (frac, start)
                continue
            found += 1
            assert new is not None
            assert abs(new - ref) <= 1e-11 * T, (frac, start, new, ref)
    assert found >= 5


def test_time_constant_crossing_at_the_first_sample_and_never() -> None:
    # a target met at the first sample after the start (the j == 0 branch) and one
    # beyond the largest window mean
    t, z, fc, first = _samples(_variant("needle-fig9"), 0.3)
    T = load_case(bundled_case("needle-fig9")).period
    tiny = 1e-300
    assert time_constant(t, z, fc, first, tiny, T) == time_constant_reference(
        t, z, fc, first, tiny, T
    )
    assert time_constant(t, z, fc, first, fc.max() * 2, T) is None
    assert time_constant_reference(t, z, fc, first, fc.max() * 2, T) is None


def test_simulate_time_constant_is_the_reference_one() -> None:
    # through the public API: the τ of the result against the numpy scan on the same run
    case = load_case(bundled_case("needle-fig9"))
    r = simulate(case, 1.0)
    assert r.steady is not None and r.time_constant is not None and r.first_contact_time
    t, z, fc, first = _samples(case, 1.0)
    assert first == r.first_contact_time
    ref = time_constant_reference(t, z, fc, first, r.steady.mean_force, case.period)
    assert ref is not None
    assert r.time_constant == pytest.approx(ref, rel=1e-12)


def test_reused_system_changes_no_number() -> None:
    # simulate keeps the System of recent cases (mode data, kernel tables): a second
    # run, a run on an equal copy of the case and a run on a fresh System agree exactly
    case = load_case(bundled_case("stiff-pin-table1"))
    simulation._SYSTEMS.clear()
    first = simulate(case, 0.1, rtol=1e-6).to_dict()
    assert case in simulation._SYSTEMS
    again = simulate(dataclasses.replace(case), 0.1, rtol=1e-6).to_dict()
    assert len(simulation._SYSTEMS) == 1
    simulation._SYSTEMS.clear()
    fresh = simulate(case, 0.1, rtol=1e-6).to_dict()
    assert first == again == fresh
    for i in range(simulation.SYSTEM_CACHE_SIZE + 3):
        simulate(_variant("stiff-pin-table1", 1.0 + 0.01 * i), 0.01)
    assert len(simulation._SYSTEMS) == simulation.SYSTEM_CACHE_SIZE


def test_event_log_reads_as_the_reference_events() -> None:
    # simulate's events come as an EventLog over the kernel's arrays (Event objects built
    # on access): the same sequence as the pure-Python engine's list, indexable from both
    # ends, sliced, pickled, and its contact times those the metrics read
    case = load_case(bundled_case("stiff-pin-table1"))
    r = simulate(case, 0.1)
    log = r.events
    assert isinstance(log, EventLog)
    sys = System(case)
    z0, m0 = initial_state(case, sys)
    ref = engine.run_reference(sys, z0, m0, 0.1, forced_times=steady_windows(0.1, case.period))
    assert len(log) == len(ref.events) > 10
    assert [(e.kind, e.modes_before, e.modes_after) for e in log] == [
        (e.kind, e.modes_before, e.modes_after) for e in ref.events
    ]
    assert max(abs(a.time - b.time) for a, b in zip(log, ref.events, strict=True)) < 1e-9 * (
        case.period
    )
    assert log[-1] == tuple(log)[-1] and log[1:3] == tuple(log)[1:3]
    assert pickle.loads(pickle.dumps(log)) == log
    ons = [e.time for e in ref.events if e.kind == "contact_on"]
    assert np.allclose(log.times_of("contact_on"), ons, rtol=0, atol=1e-9 * case.period)
    assert r.contact_episodes == len(ons) and r.first_contact_time == log.times_of("contact_on")[0]
    assert len(log.times_of("liftoff")) == 0


def test_adaptive_run_merges_its_logs() -> None:
    # the adaptive duration runs in steps; the merged result holds every step's events,
    # segments and samples in order, as one run of the same length does
    case = load_case(bundled_case("tro2008-soft"))
    r = simulate(case)  # steady after seven steps of 1 s
    assert r.steady_reached and r.duration > 5.0
    one = simulate(case, r.duration)
    assert isinstance(r.events, EventLog)  # the steps' logs concatenated
    assert [e.kind for e in r.events] == [e.kind for e in one.events]
    assert np.all(np.diff([e.time for e in r.events]) >= 0)
    assert r.segments is not None and one.segments is not None
    assert len(r.segments.t0) == len(r.segments.modes) == len(r.segments.z0)
    assert np.all(np.diff(r.t) >= 0) and len(r.t) == len(r.contact_force)
    assert r.peak_contact_force == pytest.approx(one.peak_contact_force, rel=1e-9)
