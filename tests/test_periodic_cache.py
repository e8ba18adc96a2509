"""``cp.periodic_orbit`` carried from call to call against a new model per design.

The reference is a :class:`SteadyStateModel` built for each design alone (sequence
detection by shooting from the stall force, then the first solve), i.e. what
``periodic_orbit`` computed before it carried a model: the carried call must give the
same status, sequence and numbers (to Newton's convergence) on random designs that
change the mode sequence, the status, and keys that are not design values (mass,
friction, a static friction of its own).  The compiled-structure cache must give
bit-identical numbers to a structure built from scratch.
"""

from __future__ import annotations

import math
from collections import OrderedDict

import numpy as np
import pytest

from centripush.design.input.case import bundled_case, load_case
from centripush.models.parameters import replace_dotted
from centripush.models.periodic import SteadyStateModel, periodic_orbit
from centripush.models.periodic import compiled as compiled_mod
from centripush.models.periodic import model as model_mod

_NUMBERS = (
    "mean_force",
    "ripple",
    "rms_ripple",
    "max_force",
    "min_force",
    "min_compression",
    "time_constant",
    "time_constant_below",
    "free_velocity",
)


@pytest.fixture(scope="module")
def base():
    return load_case(bundled_case("paper-platform"))


def _close(a, b, rel, floor):
    if a is None or b is None:
        return a is b
    if math.isnan(a) or math.isnan(b):
        return math.isnan(a) and math.isnan(b)
    return abs(a - b) <= rel * max(abs(a), abs(b)) + floor


def _same(got, ref, rel=1e-8):
    assert got.status == ref.status, (got.message, ref.message)
    assert got.mode_sequence == ref.mode_sequence
    assert got.period_multiple == ref.period_multiple
    for name in _NUMBERS:
        a, b = getattr(got, name), getattr(ref, name)
        # v_free below onset is rounding noise (~1e-19 m/s): compare to that level
        assert _close(a, b, rel, 1e-15), (name, a, b)
    assert len(got.switching_angles) == len(ref.switching_angles)
    for a, b in zip(got.switching_angles, ref.switching_angles, strict=True):
        assert abs(a - b) <= 1e-8, (a, b)
    assert got.derivatives.keys() == ref.derivatives.keys()
    for metric, row in ref.derivatives.items():
        for key, value in row.items():
            scale = max(abs(v) for v in row.values()) or 1.0
            assert abs(got.derivatives[metric][key] - value) <= 1e-6 * scale, (metric, key)


def _designs(base, n, seed, platform=False):
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n):
        values = {
            "manipulator.stiffness": float(10 ** rng.uniform(math.log10(20), 4)),
            "manipulator.damping": float(10 ** rng.uniform(-2, math.log10(0.3))),
            "actuator.speed": float(rng.uniform(650.0, 1200.0)),  # below onset to lift-off
        }
        if platform:
            values["platform.friction"] = float(rng.uniform(0.3, 0.5))
            values["platform.mass"] = float(base.platform.mass * rng.uniform(0.8, 1.2))
        out.append(replace_dotted(base, values))
    return out


def _fresh(case, derivatives):
    return SteadyStateModel(case, derivatives).last


@pytest.fixture(autouse=True)
def _new_thread_state():
    """Each test starts without a carried model (thread-local state of the module)."""
    model_mod._CARRIED.models = {}
    yield
    model_mod._CARRIED.models = {}


def test_carried_matches_fresh_on_random_designs(base):
    designs = _designs(base, 14, seed=1)
    statuses, sequences = set(), set()
    for i, case in enumerate(designs):
        derivatives = i % 3 != 0
        got = periodic_orbit(case, derivatives=derivatives)
        _same(got, _fresh(case, derivatives))
        statuses.add(str(got.status))
        sequences.add(got.mode_sequence)
    # the designs cover a change of status and of the mode sequence
    assert {"ok", "below_onset"} <= statuses
    assert len(sequences) >= 3


@pytest.mark.slow
def test_carried_matches_fresh_many_designs(base):
    designs = _designs(base, 60, seed=2) + _designs(base, 30, seed=3, platform=True)
    sequences = set()
    for case in designs:
        got = periodic_orbit(case)
        _same(got, _fresh(case, True))
        sequences.add(got.mode_sequence)
    assert len(sequences) >= 3


def test_stiffness_sweep_is_warm_and_exact(base):
    """Only k changes: every call after the first is one warm solve (no rebuild), with
    the new model's numbers."""
    ks = np.geomspace(100.0, 600.0, 12)
    cases = [replace_dotted(base, {"manipulator.stiffness": float(k)}) for k in ks]
    periodic_orbit(cases[0])
    for case in cases[1:]:
        got = periodic_orbit(case)
        assert got.diagnostics["rebuilds"] == 0  # solved on the carried structure
        _same(got, _fresh(case, True))


def test_non_design_key_change(base):
    """A change of mass, friction or of the static friction's tie (μ_s = μ or its own
    value: the derivative rows differ) after a solved design: the carried call gives
    the new model's result, not the old platform's."""
    first = replace_dotted(base, {"manipulator.stiffness": 300.0})
    periodic_orbit(first)
    for values in (
        {"platform.mass": 1.3 * base.platform.mass},
        {"platform.friction": 0.3},
        {"platform.friction_static": 0.45},
        {"actuator.eccentric_mass": 0.8 * base.actuator.eccentric_mass},
    ):
        case = replace_dotted(first, values)
        got = periodic_orbit(case)
        _same(got, _fresh(case, True))
        assert got.mean_force != periodic_orbit(first).mean_force
    own = replace_dotted(first, {"platform.friction_static": 0.45})
    got = periodic_orbit(own)
    tied = periodic_orbit(first)
    # tied: d/dμ and d/dμ_s are the one parameter's derivative; own μ_s: distinct
    row = tied.derivatives["mean_force"]
    assert row["friction"] == row["friction_static"]
    row = got.derivatives["mean_force"]
    assert row["friction"] != row["friction_static"]


def test_structure_cache_is_bit_identical(base):
    """A structure from the compiled-structure cache computes what a structure built
    from scratch computes (the same expressions), to the last bit."""
    case = replace_dotted(base, {"manipulator.stiffness": 400.0, "actuator.speed": 1000.0})
    compiled_mod._CACHE.structures = OrderedDict()
    built = _fresh(case, True)  # builds and caches the structure
    cached = _fresh(case, True)  # on the cached structure's functions
    assert built.diagnostics["rebuilds"] == cached.diagnostics["rebuilds"] == 1
    for name in _NUMBERS:
        assert getattr(built, name) == getattr(cached, name)
    assert built.switching_angles == cached.switching_angles
    assert built.derivatives == cached.derivatives
