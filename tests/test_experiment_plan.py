"""``plan``: predicted standard errors of an identification experiment (docs/model.md §11).

The predictions are checked against the fits they predict: identify on simulated noisy
traces (``synthetic_trace``, linear interpolation of the hybrid simulation plus seeded
white noise: a path independent of the Fisher computation), its reported standard
errors and, over noise draws, the scatter of its estimates about the truth.
"""

from __future__ import annotations

import itertools
import json
import math
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest

import centripush
from centripush.models.limits import limits
from centripush.models.parameters import Case, replace_dotted
from centripush.problems.experiment_plan import PlanStatus, plan_experiment
from centripush.problems.identification import IdentificationStatus, identify, synthetic_trace

#: the issue's experiment: friction and platform mass of the paper's robot
MU_M = ("platform.friction", "platform.mass")
TWO = (930.0, 1060.0)
NOISE, RATE, BASELINE, DURATION = 0.002, 5000.0, 0.5, 2.0


def _trace(case: Case, speed: float, seed: int) -> centripush.problems.identification.ForceTrace:
    at = replace_dotted(case, {"actuator.speed": speed})
    return synthetic_trace(
        at,
        duration=BASELINE + DURATION,
        rate=RATE,
        contact_time=BASELINE,
        noise_std=NOISE,
        seed=seed,
    )


def test_a_second_speed_separates_mass_from_friction(paper_platform: Case) -> None:
    both = plan_experiment(paper_platform, MU_M, TWO)
    assert both.status == PlanStatus.OK and both.ok
    assert both.speeds == TWO and both.duration == DURATION and not both.recommended
    se_two = both.predicted_std_errors["platform.mass"]
    assert se_two is not None and se_two > 0
    for speed in TWO:
        one = plan_experiment(paper_platform, MU_M, (speed,))
        se_one = one.predicted_std_errors["platform.mass"]
        assert one.status == PlanStatus.NOT_IDENTIFIABLE or (
            se_one is not None and se_one >= 3.0 * se_two
        ), (speed, se_one, se_two)
    # along the ridge μ·M_t² the two are strongly correlated, less so with two speeds
    r_two = both.correlation[0][1]
    r_one = plan_experiment(paper_platform, MU_M, (1060.0,)).correlation[0][1]
    assert r_two is not None and r_one is not None and abs(r_two) < abs(r_one) < 1.0
    assert both.parameters == MU_M and both.correlation[0][0] == pytest.approx(1.0)


def test_predictions_scale_with_the_noise_and_shrink_with_the_duration(
    paper_platform: Case,
) -> None:
    base = plan_experiment(paper_platform, MU_M, TWO, duration=1.0)
    noisy = plan_experiment(paper_platform, MU_M, TWO, duration=1.0, noise=2 * NOISE)
    longer = plan_experiment(paper_platform, MU_M, TWO, duration=1.5)
    for key in MU_M:
        se, se_noisy, se_long = (
            p.predicted_std_errors[key] for p in (base, noisy, longer)
        )  # fmt: skip
        assert se is not None and se_noisy is not None and se_long is not None
        assert se_noisy == pytest.approx(2 * se, rel=1e-9)  # the information is 1/σ²
        assert se_long < se


def test_keys_the_traces_cannot_tell_apart_are_named(paper_platform: Case) -> None:
    # m_e and r enter the force as the unbalance m_e r, apart from m_e's share of the total
    # mass (0.4 %): at one speed neither is determined (relative std error above 1/1.96)
    keys = ("actuator.eccentric_mass", "actuator.eccentricity")
    plan = plan_experiment(paper_platform, keys, (930.0,))
    assert plan.status == PlanStatus.NOT_IDENTIFIABLE and not plan.ok
    assert set(plan.not_identifiable) == set(keys)
    assert all(plan.predicted_std_errors[k] is None for k in keys)
    assert all(k in plan.message for k in keys)
    assert plan.to_dict()["status"] == "not_identifiable"
    assert plan.correlation == [[None, None], [None, None]]
    # μ_s = μ (no friction_static in the case): the excess μ_s − μ is 0, as identify
    # judges it; μ is then predicted with μ_s held
    both = plan_experiment(paper_platform, ("platform.friction", "platform.friction_static"), TWO)
    assert both.not_identifiable == ("platform.friction_static",)
    assert both.predicted_std_errors["platform.friction"] is not None


def test_a_singular_direction_is_not_identifiable() -> None:
    # identify's rule on the stacked sensitivities: two equal key columns span one direction
    from centripush.problems.experiment_plan import _predict

    rng = np.random.default_rng(0)
    j = rng.standard_normal((200, 1))
    block = np.hstack([j, 2.0 * j, rng.standard_normal((200, 1)), np.ones((200, 1))])
    r = np.linalg.qr(block, mode="r")
    pred = _predict(("a", "b"), {"a": 1.0, "b": 1.0}, [r])
    assert set(pred.dropped) == {"a", "b"} and "singular" in pred.dropped["a"]
    # a regular one: the covariance is the inverse of JᵀJ, nuisance columns marginalised
    block[:, 1] = rng.standard_normal(200)
    pred = _predict(("a", "b"), {"a": 1.0, "b": 1.0}, [np.linalg.qr(block, mode="r")])
    cov = np.linalg.inv(block.T @ block)
    assert pred.se["a"] == pytest.approx(math.sqrt(cov[0, 0]), rel=1e-9)
    assert pred.se["b"] == pytest.approx(math.sqrt(cov[1, 1]), rel=1e-9)


def test_without_speeds_two_or_three_are_recommended_inside_the_window(
    paper_platform: Case,
) -> None:
    lim = limits(paper_platform)
    kw = {"duration": 1.0, "sample_rate": 1000.0}
    plan = plan_experiment(paper_platform, MU_M, **kw)  # type: ignore[arg-type]
    assert plan.recommended and plan.ok and 2 <= len(plan.speeds) <= 3
    assert all(lim.motion_onset_speed < w < lim.upper_speed for w in plan.speeds)
    assert len(set(plan.speeds)) == len(plan.speeds)

    def worst(p: centripush.ExperimentPlan) -> float:
        rel = p.relative_std_errors()
        return max(float(v) for v in rel.values() if v is not None)

    # no worse than the hand-picked pair at the same total recording time
    hand = plan_experiment(paper_platform, MU_M, TWO, **kw)  # type: ignore[arg-type]
    assert worst(plan) * math.sqrt(len(plan.speeds) / 2) <= worst(hand) * (1 + 1e-9)


def test_recommended_speeds_keep_to_the_design_bounds(paper_platform: Case) -> None:
    """bounds.speed = [900, 1000] rad/s narrows the window the speeds are chosen in, as
    the design's own speed window (problems.compliance.design_speed_range)."""
    from dataclasses import replace

    bounded = replace(paper_platform, bounds=replace(paper_platform.bounds, speed=(900.0, 1000.0)))
    plan = plan_experiment(bounded, MU_M, duration=1.0, sample_rate=1000.0)
    assert plan.recommended and all(900.0 <= w <= 1000.0 for w in plan.speeds)


def test_a_force_that_is_not_smooth_in_a_key_gives_no_standard_error() -> None:
    """The stiff pin of Table I (k = 2.5 MN/m) impacts the object: its force jumps
    as μ moves the impacts, so forward differences at two steps disagree (they scale
    as 1/step) and the plan says not_identifiable instead of a standard error of 1e-11."""
    from centripush.design.input.case import bundled_case, load_case

    pin = load_case(bundled_case("stiff-pin-table1"))
    plan = plan_experiment(pin, ("platform.friction",), duration=1.0, sample_rate=1000.0)
    assert plan.status is PlanStatus.NOT_IDENTIFIABLE
    assert plan.predicted_std_errors["platform.friction"] is None
    assert "not smooth in it" in plan.message


def test_target_gives_the_shortest_duration_that_meets_it(paper_platform: Case) -> None:
    target = {"platform.friction": 0.0015}
    plan = plan_experiment(paper_platform, MU_M, TWO, target=target)
    assert plan.ok and plan.target == target
    assert 1.0 < plan.duration < 2.0  # 1 s gives 0.0017, 2 s gives 0.0011
    # re-evaluated from scratch at that duration the target holds; 2 % shorter it fails
    again = plan_experiment(paper_platform, MU_M, plan.speeds, duration=plan.duration)
    se = again.predicted_std_errors["platform.friction"]
    assert se is not None and se <= 0.0015
    short = plan_experiment(paper_platform, MU_M, plan.speeds, duration=0.98 * plan.duration)
    se_short = short.predicted_std_errors["platform.friction"]
    assert se_short is not None and se_short > 0.0015


@pytest.mark.slow
def test_a_target_beyond_identify_s_cap_is_not_met(paper_platform: Case) -> None:
    # no duration identify fits (2000 periods after contact of the slowest trace, 930
    # rad/s: 13.51 s) reaches it
    far = plan_experiment(paper_platform, MU_M, TWO, target="platform.friction=1e-5")
    assert far.status == PlanStatus.TARGET_NOT_MET and not far.ok
    assert "platform.friction" in far.message and "not reached" in far.message
    assert far.duration == pytest.approx(2000 * 2 * math.pi / min(TWO))


def test_plan_shows_itself_and_is_exported(paper_platform: Case) -> None:
    plan = centripush.plan_experiment(paper_platform, MU_M, TWO)
    assert isinstance(plan, centripush.ExperimentPlan)
    text = repr(plan)
    assert text.startswith("ExperimentPlan(ok: ") and "\n" not in text and " g" in text
    assert "<table>" in plan._repr_html_()
    d = plan.to_dict()
    json.dumps(d, allow_nan=False)
    assert d["status"] == plan.status.value and d["speeds"] == list(TWO)
    assert list(d["predicted_std_errors"]) == list(MU_M)
    # the curve ends at the plan's duration with the plan's numbers, and falls before it
    assert plan.curve_durations[-1] == pytest.approx(plan.duration)
    for key in MU_M:
        curve = plan.curve_std_errors[key]
        assert curve[-1] == pytest.approx(plan.predicted_std_errors[key], rel=1e-6)
        assert all(a >= b for a, b in itertools.pairwise(curve))  # type: ignore[operator]
    fig = plan.plot()
    (ax,) = fig.axes
    assert "[ms]" in ax.get_xlabel() and "[%]" in ax.get_ylabel()


# -- the command ---------------------------------------------------------------------------
def test_plan_json_keys_are_the_documented_ones(
    run_cli: Callable[..., tuple[int, str, str]], paper_platform_path: Path
) -> None:
    from centripush.design.input.json_keys import COMMAND_KEYS

    code, out, err = run_cli(
        "plan", paper_platform_path, "--fit", ",".join(MU_M), "--speeds", "930,1060", "--json"
    )
    assert code == 0, err
    data = json.loads(out)
    assert list(data) == [k for k, _, _ in COMMAND_KEYS["plan"]]
    assert data["speeds"] == [930.0, 1060.0] and data["duration"] == DURATION
    code, out, _ = run_cli(
        "plan", paper_platform_path, "--fit", ",".join(MU_M), "--speeds", "930,1060"
    )
    assert code == 0 and "platform.mass" in out and " g " in out and "correlation" in out


@pytest.mark.parametrize(
    ("args", "parts"),
    [
        (("--fit", "platform.bogus"), ("--fit", "platform.bogus", "cannot be fitted")),
        (("--speeds", "500"), ("--speeds", "500", "outside the speed window")),
        (("--speeds", "930,fast"), ("--speeds", "not a number: 'fast'")),
        (("--target", "platform.friction"), ("--target", "not KEY=SE")),
        (("--target", "platform.friction=abc"), ("--target", "not KEY=SE")),
        (("--target", "platform.mass=1e-3"), ("--target", "not a fitted key")),
        (("--duration", "-1"), ("--duration", "positive")),
    ],
)
def test_bad_plan_input_is_one_line_and_exit_2(
    run_cli: Callable[..., tuple[int, str, str]],
    paper_platform_path: Path,
    args: tuple[str, ...],
    parts: tuple[str, ...],
) -> None:
    code, out, err = run_cli("plan", paper_platform_path, *args, "--json")
    assert code == 2 and out == ""
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("centripush: error: "), err
    assert "Traceback" not in err
    for p in parts:
        assert p in lines[0], (p, lines[0])


# -- against identify ------------------------------------------------------------------------
@pytest.mark.slow
@pytest.mark.parametrize("speed", TWO)
def test_one_speed_prediction_matches_identify_within_a_factor_3(
    paper_platform: Case, speed: float
) -> None:
    # the two-speed experiment needs identify's joint fit of several traces; at one speed
    # the prediction is checked against identify's own Fisher errors at its estimate
    plan = plan_experiment(paper_platform, MU_M, (speed,), baseline=BASELINE)
    at = replace_dotted(paper_platform, {"actuator.speed": speed})
    result = identify(at, _trace(paper_platform, speed, seed=11), MU_M)
    assert result.status == IdentificationStatus.OK, result.message
    for key in MU_M:
        predicted, reported = plan.predicted_std_errors[key], result.std_errors[key]
        assert predicted is not None and reported is not None
        assert 1 / 3 < reported / predicted < 3, (key, reported, predicted)


@pytest.mark.slow
def test_prediction_matches_the_scatter_of_identify_over_noise_draws(
    paper_platform: Case,
) -> None:
    speed, seeds = 1060.0, (21, 22, 23, 24, 25)
    plan = plan_experiment(paper_platform, MU_M, (speed,), baseline=BASELINE)
    at = replace_dotted(paper_platform, {"actuator.speed": speed})
    truth = {"platform.friction": 0.4, "platform.mass": 0.1}
    errors: dict[str, list[float]] = {k: [] for k in MU_M}
    for seed in seeds:
        result = identify(at, _trace(paper_platform, speed, seed), MU_M)
        assert result.status == IdentificationStatus.OK, result.message
        for key in MU_M:
            errors[key].append(float(result.estimates[key]) - truth[key])  # type: ignore[arg-type]
    for key in MU_M:
        predicted = plan.predicted_std_errors[key]
        assert predicted is not None
        rms = float(np.sqrt(np.mean(np.square(errors[key]))))  # about the truth: bias counts
        # 5 draws: the rms of 5 normal errors is within 0.3 … 1.6 of σ at 99 %
        assert 1 / 3 < rms / predicted < 3, (key, rms, predicted)


@pytest.mark.slow
def test_two_speed_prediction_matches_the_joint_fit_within_a_factor_3(
    paper_platform: Case,
) -> None:
    """Issue 21: ``plan`` for the two-speed experiment (930 and 1060 rad/s, 2 mN at
    5 kHz) predicts the standard errors the joint ``identify`` of those traces reports
    within a factor of 3, and the mass's is at least 3× smaller than at one speed."""
    both = plan_experiment(paper_platform, MU_M, TWO, baseline=BASELINE)
    one = plan_experiment(paper_platform, MU_M, TWO[:1], baseline=BASELINE)
    traces = [_trace(paper_platform, w, seed=31 + i) for i, w in enumerate(TWO)]
    result = identify(paper_platform, traces, MU_M, speeds=TWO)
    assert result.status == IdentificationStatus.OK, result.message
    for key in MU_M:
        predicted, reported = both.predicted_std_errors[key], result.std_errors[key]
        assert predicted is not None and reported is not None
        assert 1 / 3 < reported / predicted < 3, (key, reported, predicted)
    single = one.predicted_std_errors["platform.mass"]
    together = both.predicted_std_errors["platform.mass"]
    assert together is not None and (single is None or single >= 3 * together)
