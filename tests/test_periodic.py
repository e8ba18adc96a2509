"""The exact periodic orbit against the hybrid simulator, finite differences and limits.

Reference levels: ``models.hybrid`` (exact event-driven simulation of the full hybrid
model, MODEL.md §3) for the steady metrics, τ and v̄(F); central finite differences of
validated solves for the CasADi derivatives; closed forms (lift-off, slip onset) for
the statuses.
"""

from __future__ import annotations

import math

import casadi as ca
import numpy as np
import pytest

from centripush.design.input.case import bundled_case, load_case
from centripush.models.parameters import replace_dotted
from centripush.models.periodic import (
    critical_stiffness,
    force_velocity,
    free_velocity,
    periodic_json,
    periodic_orbit,
    steady_state_function,
)


@pytest.fixture(scope="module")
def base():
    return load_case(bundled_case("paper-platform"))


def _case(base, k, b, w, mu=0.4):
    return replace_dotted(
        base,
        {
            "manipulator.stiffness": k,
            "manipulator.damping": b,
            "actuator.speed": w,
            "platform.friction": mu,
        },
    )


def _agree(res, sim):
    """The issue's tolerances: F̄ 0.1 %, ripple 0.5 %, min force 0.5 % of the ripple."""
    st = sim.steady
    assert res.mean_force == pytest.approx(st.mean_force, rel=1e-3)
    assert res.ripple == pytest.approx(st.ripple, rel=5e-3)
    assert abs(res.min_force - st.min_force) <= 5e-3 * st.ripple
    assert res.min_compression == pytest.approx(st.min_compression, rel=5e-3)


# fast hybrid cases (steady within about a second of simulated time)
FAST = [
    (1000.0, 0.1, 900.0, 0.4),
    (300.0, 0.05, 1000.0, 0.3),
    (2000.0, 0.2, 1050.0, 0.3),
    (5000.0, 0.1, 1000.0, 0.4),  # τ about one period: the stiff end of the τ model
]


@pytest.mark.parametrize(("k", "b", "w", "mu"), FAST)
def test_agrees_with_hybrid_simulator(base, k, b, w, mu):
    from centripush.models.hybrid import simulate

    case = _case(base, k, b, w, mu)
    res = periodic_orbit(case)
    assert res.status == "ok", res.message
    sim = simulate(case, record=False)
    assert sim.completed
    _agree(res, sim)
    assert res.free_velocity == pytest.approx(free_velocity(case), rel=1e-9)

    # τ from the modified averaged equation with the first-period offset (the issue's
    # 10 %); the plain quadrature from F = 0 was 20 % high at 1000-2000 N/m, 79 % at 5000.
    # A push that settles within one period has no τ: it counts as its bound T here
    # (5000 N/m at 1000 rad/s settles within the first period in both models)
    def tau(r):
        return r.time_constant if r.time_constant is not None else r.time_constant_below

    assert tau(res) == pytest.approx(tau(sim), rel=0.10)
    if k == 5000.0:
        assert res.time_constant is None and sim.time_constant is None
        assert res.time_constant_below == sim.time_constant_below == pytest.approx(case.period)


@pytest.mark.slow
@pytest.mark.parametrize(("k", "b", "w", "mu"), [(100.0, 0.1, 900.0, 0.4), (50.0, 0.1, 950.0, 0.4)])
def test_soft_springs_and_time_constant_agree_with_hybrid(base, k, b, w, mu):
    from centripush.models.hybrid import simulate

    case = _case(base, k, b, w, mu)
    res = periodic_orbit(case)
    sim = simulate(case, duration=12.0, record=False)
    _agree(res, sim)
    # τ from the v̄(F) quadrature: within 10 % where the ripple is small (soft springs)
    assert res.time_constant == pytest.approx(sim.time_constant, rel=0.10)


def test_force_velocity_against_hybrid(base):
    from centripush.models.hybrid import mean_velocity_under_load

    case = _case(base, 100.0, 0.1, 950.0)
    for force in (0.0, 0.01, 0.03):
        assert force_velocity(case, force) == pytest.approx(
            mean_velocity_under_load(case, force), rel=1e-6, abs=1e-12
        )


@pytest.fixture(scope="module")
def model(base):
    return steady_state_function(_case(base, 150.0, 0.05, 950.0))


def _fd(model, name, which, x, rel=1e-5):
    h = rel * x[which]
    lo, hi = list(x), list(x)
    lo[which] -= h
    hi[which] += h
    r_hi, r_lo = model.solve(*hi), model.solve(*lo)
    assert r_hi.mode_sequence == r_lo.mode_sequence
    return (getattr(r_hi, name) - getattr(r_lo, name)) / (2 * h)


@pytest.mark.parametrize(
    ("metric", "param", "which"),
    [
        ("mean_force", "omega", 2),
        ("ripple", "k", 0),
        ("ripple", "b", 1),
        ("time_constant", "k", 0),
        ("min_force", "omega", 2),
    ],
)
def test_derivatives_against_central_differences(model, metric, param, which):
    x = (150.0, 0.05, 950.0)
    res = model.solve(*x)
    assert res.status == "ok"
    fd = _fd(model, metric, which, x)
    assert res.derivatives[metric][param] == pytest.approx(fd, rel=1e-4)


@pytest.mark.parametrize(
    ("param", "key", "scale"),
    [
        ("total_mass", "platform.mass", 1.0),  # M_t = M + n m_e: dM_t = dM
        ("unbalance", "actuator.eccentricity", None),  # n m_e r: d(n m_e r) = n m_e dr
        ("friction", "platform.friction", 1.0),  # μ_s tied to μ in this case
    ],
)
def test_platform_derivatives_against_central_differences(base, param, key, scale):
    case = _case(base, 150.0, 0.05, 950.0)
    res = periodic_orbit(case)
    assert res.status == "ok"
    if scale is None:
        scale = case.actuator.motors * case.actuator.eccentric_mass
    x0 = {
        "platform.mass": case.platform.mass,
        "actuator.eccentricity": case.actuator.eccentricity,
        "platform.friction": case.platform.friction,
    }[key]
    h = 1e-5 * x0
    hi = periodic_orbit(replace_dotted(case, {key: x0 + h}))
    lo = periodic_orbit(replace_dotted(case, {key: x0 - h}))
    assert hi.mode_sequence == lo.mode_sequence == res.mode_sequence
    for metric in ("mean_force", "ripple", "min_force", "time_constant", "rms_ripple"):
        fd = (getattr(hi, metric) - getattr(lo, metric)) / (2 * h * scale)
        assert res.derivatives[metric][param] == pytest.approx(fd, rel=1e-4), metric


def test_implicit_function_jacobian_equals_casadi_ad_through_the_rootfinders(model):
    # the warm path's derivatives (SX jacobians of the stacked switching equations and
    # one sparse solve) against CasADi's own AD through the nine rootfinders of ``full``
    from centripush.models.periodic import params_of

    res = model.solve(150.0, 0.05, 950.0)
    struct = model.structure
    pv = params_of(model.case, 150.0, 0.05, 950.0).vector()
    x0m, ph0m, pm = (
        ca.MX.sym("x0", struct.x.size),
        ca.MX.sym("n0", struct.node_x.size),
        ca.MX.sym("p", 7),
    )
    _, out = struct.full(x0m, ph0m, pm)
    ad = ca.Function("ad", [x0m, ph0m, pm], [ca.jacobian(out, pm)])
    ref = np.array(ad(struct.x, struct.node_x, pv))
    ours = struct.jacobian(struct.x, struct.node_x, pv)
    assert np.all(np.isfinite(ours))
    scale = np.max(np.abs(ref), axis=1, keepdims=True)
    assert np.max(np.abs(ours - ref) / scale) < 1e-8
    assert res.derivatives["mean_force"]["omega"] == pytest.approx(ref[0, 2], rel=1e-8)


def test_derivatives_read_as_the_jacobian_metric_by_parameter(model):
    # the result keeps the implicit-function jacobian and reads it as [metric][parameter]
    # (the orders of METRICS and PARAM_NAMES); μ_s tied to μ (no friction_static): both
    # friction columns hold their sum; equal to its dict of dicts, also after pickling
    import pickle

    from centripush.models.periodic import params_of
    from centripush.models.periodic.result import METRICS
    from centripush.models.periodic.segments import PARAM_NAMES

    res = model.solve(150.0, 0.05, 950.0)
    struct = model.structure
    pv = params_of(model.case, 150.0, 0.05, 950.0).vector()
    jac = struct.jacobian(struct.x, struct.node_x, pv)
    assert np.all(np.isfinite(jac))
    assert model.case.platform.friction_static is None
    assert list(res.derivatives) == list(METRICS)
    for i, metric in enumerate(METRICS):
        row = res.derivatives[metric]
        assert list(row) == list(PARAM_NAMES)
        for j, name in enumerate(PARAM_NAMES[:5]):
            assert row[name] == pytest.approx(jac[i, j], rel=1e-9, abs=1e-300), (metric, name)
        tied = jac[i, 5] + jac[i, 6]
        assert row["friction"] == row["friction_static"] == pytest.approx(tied, rel=1e-9)
    as_dicts = {metric: dict(row) for metric, row in res.derivatives.items()}
    assert res.derivatives == as_dicts
    assert pickle.loads(pickle.dumps(res)).derivatives == as_dicts


def test_compiled_admissibility_equals_its_numpy_evaluation(model):
    # one source, two backends: the margins the warm call computes are those of numpy
    from centripush.models.periodic import params_of
    from centripush.models.periodic.admissibility import admissibility

    model.solve(150.0, 0.05, 950.0)
    struct = model.structure
    pv = params_of(model.case, 150.0, 0.05, 950.0).vector()
    checks, high, low = admissibility(struct.layout, struct.x, pv)
    got = struct.warm(False)(struct.x, struct.node_x, pv, pv, struct.no_tangent)
    compiled, c_high, c_low = got[4], got[5][0], got[6][0]
    assert [m for m, _ in checks] == struct.check_messages
    numeric = np.array([float(c) for _, c in checks])
    assert np.all(numeric < 0)  # a validated orbit violates nothing
    assert np.max(np.abs(compiled - numeric)) < 1e-9 * np.max(np.abs(numeric))
    assert c_high == pytest.approx(high, rel=1e-12)
    assert c_low == pytest.approx(low, rel=1e-12)


def test_a_warm_solve_far_from_the_orbit_is_rejected_then_redetected(base):
    # the buffered warm call does not raise when Newton diverges: the residual check
    # rejects the iterate and the sequence is re-detected (same answer as a fresh solve)
    model = steady_state_function(_case(base, 150.0, 0.05, 950.0))
    struct = model.structure
    struct.x = struct.x + 3.0  # a start nowhere near the orbit
    before = model.rebuilds
    res = model.solve(150.0, 0.05, 955.0)
    assert model.rebuilds == before + 1  # rejected, re-detected by shooting
    fresh = periodic_orbit(_case(base, 150.0, 0.05, 955.0))
    assert res.status == fresh.status == "ok"
    assert res.mean_force == pytest.approx(fresh.mean_force, rel=1e-10)


def test_function_is_usable_in_casadi_and_matches_solve(model):
    fn = model.function
    res = model.solve(150.0, 0.05, 950.0)
    out = fn(150.0, 0.05, 950.0)
    assert float(out[0]) == pytest.approx(res.mean_force, rel=1e-10)
    assert float(out[1]) == pytest.approx(res.ripple, rel=1e-10)
    assert float(out[4]) == pytest.approx(res.time_constant, rel=1e-10)
    # inside an NLP: the speed that gives 40 mN (F̄ rises monotonically with ω here)
    opti = ca.Opti()
    w = opti.variable()
    opti.set_initial(w, 950.0)
    fbar = fn(150.0, 0.05, w)[0]
    opti.minimize((fbar / 0.04 - 1.0) ** 2)
    opti.subject_to(opti.bounded(900.0, w, 1000.0))
    opti.solver("ipopt", {"print_time": False}, {"print_level": 0, "sb": "yes"})
    sol = opti.solve()
    check = model.solve(150.0, 0.05, float(sol.value(w)))
    assert check.mean_force == pytest.approx(0.04, rel=1e-6)


def test_statuses_outside_the_domain(base):
    lift = math.sqrt(base.total_mass * 9.81 / base.actuator.unbalance)
    assert periodic_orbit(_case(base, 100.0, 0.1, lift * 1.01)).status == "liftoff"
    assert periodic_orbit(_case(base, 100.0, 0.1, 600.0)).status == "below_onset"
    detached = periodic_orbit(_case(base, 20000.0, 0.1, 900.0))
    assert detached.status == "detached"
    assert detached.mean_force is None  # no number that does not describe an orbit
    assert periodic_json(detached)["mean_force"] is None


def test_status_vocabulary_and_no_number_under_a_failure(base):
    from centripush.models.periodic import PeriodicResult, PeriodicStatus

    words = {w: (ok, msg) for w, ok, msg in PeriodicStatus.vocabulary()}
    assert set(words) == {"ok", "below_onset", "liftoff", "detached", "failed"}
    assert [w for w, (ok, _) in words.items() if ok] == ["ok"]
    assert all(msg for _, msg in words.values())
    good = periodic_orbit(_case(base, 150.0, 0.05, 950.0), derivatives=False)
    assert good.ok and good.status is PeriodicStatus.OK
    assert good.to_dict(123.0) == periodic_json(good, 123.0)
    assert good.to_dict()["mean_force"] == good.mean_force
    detached = periodic_orbit(_case(base, 20000.0, 0.1, 900.0), derivatives=False)
    assert not detached.ok and detached.status is PeriodicStatus.DETACHED
    orbit_keys = ("mean_force", "ripple", "min_force", "min_compression", "time_constant")
    assert all(detached.to_dict()[key] is None for key in orbit_keys)
    with pytest.raises(ValueError, match="orbit metrics"):
        PeriodicResult("detached", "a failure with a number", ripple=1.0)
    with pytest.raises(ValueError, match="unknown status"):
        PeriodicResult("fine", "not a status word")


def test_below_motion_onset_is_below_onset_despite_rounding():
    # between slip onset and motion onset (1303 rad/s here, the hybrid's bisection) the
    # free platform's v̄ is 2e-19 m/s: rounding of cancelling slips, which must not
    # count as advancing (it used to, and the bilateral orbit then reported "detached")
    from centripush.models.hybrid import motion_onset_speed

    case = replace_dotted(
        load_case(bundled_case("needle-fig10")),
        {
            "platform.mass": 0.15875422398352196,
            "platform.friction": 0.3678263902492829,
            "actuator.eccentric_mass": 0.000163066122644376,
            "actuator.eccentricity": 0.001385789124369029,
            "manipulator.stiffness": 379.88353838586283,
            "manipulator.damping": 0.09401568150738106,
            "actuator.speed": 1222.9330259767733,
        },
    )
    assert case.actuator.speed < motion_onset_speed(case, rel_tol=1e-3)
    res = periodic_orbit(case, derivatives=False)
    assert res.status == "below_onset"
    assert res.free_velocity is not None and abs(res.free_velocity) < 1e-15


def test_sweep_across_sequence_change_matches_fresh_detection(base):
    # μ = 0.3: the stick phase disappears between 1000 and 1100 rad/s (sequence change);
    # a warm model sweeping ω must re-detect it and agree with an independent fresh solve
    model = steady_state_function(_case(base, 200.0, 0.05, 1000.0, 0.3))
    seqs = set()
    for w in (1000.0, 1030.0, 1060.0, 1090.0, 1100.0):
        warm = model.solve(200.0, 0.05, w)
        fresh = periodic_orbit(_case(base, 200.0, 0.05, w, 0.3))
        assert warm.status == fresh.status == "ok"
        assert sorted(warm.mode_sequence) == sorted(fresh.mode_sequence)
        assert warm.mean_force == pytest.approx(fresh.mean_force, rel=1e-9)
        assert warm.ripple == pytest.approx(fresh.ripple, rel=1e-7)
        seqs.add(frozenset(warm.mode_sequence))
    assert len(seqs) == 2


@pytest.mark.slow
def test_sweep_across_sequence_change_matches_hybrid(base):
    from centripush.models.hybrid import simulate

    model = steady_state_function(_case(base, 2000.0, 0.2, 1000.0, 0.3))
    for w in (1000.0, 1050.0, 1100.0):
        for k in (1000.0, 3000.0):
            case = _case(base, k, 0.2, w, 0.3)
            res = model.solve(k, 0.2, w)
            assert res.status == "ok"
            _agree(res, simulate(case, record=False))


@pytest.mark.parametrize("notion", ["force", "geometric"])
def test_critical_stiffness_against_hybrid_detachment(base, notion):
    # k_c of the bilateral orbit against the unilateral hybrid simulator (the issue's
    # 2 %): attached in steady state at 0.98 k_c, detached at 1.02 k_c, in both notions
    from centripush.models.hybrid import simulate

    case = _case(base, 100.0, 0.1, 900.0)
    kc = critical_stiffness(case, notion)
    assert 500.0 < kc < 20000.0
    below = replace_dotted(case, {"manipulator.stiffness": 0.98 * kc})
    above = replace_dotted(case, {"manipulator.stiffness": 1.02 * kc})
    assert periodic_orbit(below).status == "ok"
    assert periodic_orbit(above).status == "detached"
    st_below = simulate(below, record=False).steady
    st_above = simulate(above, record=False).steady
    detached = "force_detached" if notion == "force" else "geometric_detached"
    assert not getattr(st_below, detached)
    assert getattr(st_above, detached)


@pytest.mark.parametrize(("k", "w"), [(5000.0, 900.0), (5000.0, 1000.0)])
def test_damped_extremum_next_to_a_slip_end_is_found_cold(base, k, w):
    """With damping the min of F_c = kδ + bv lies about b/k before a slip ends (there
    dF_c/dt = b v̇ != 0): a fresh solve must find it like the hybrid simulator does.
    Both levels are exact, so they agree far below the issue's 0.5 %-of-ripple bound."""
    from centripush.models.hybrid import simulate

    case = _case(base, k, 0.1, w)
    cold = periodic_orbit(case)
    sim = simulate(case, duration=1.0).steady
    assert cold.status == "ok"
    assert cold.min_force == pytest.approx(sim.min_force, rel=1e-6)
    assert cold.max_force - cold.ripple == pytest.approx(sim.min_force, rel=1e-6)
