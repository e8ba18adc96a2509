"""Parametric studies (docs/model.md §9): study files, plans, per-point work, table, report."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from centripush.design.cli import main
from centripush.design.input.case import bundled_case, load_case
from centripush.design.study import (
    HEADLINE,
    STATUSES,
    Point,
    StudyError,
    bundled_study,
    evaluate_group,
    evaluate_point,
    groups_of,
    load_study,
    pareto_front,
    read_results,
    run_study,
    shape,
    study_from_dict,
)
from centripush.design.study.plan import plan
from centripush.models.limits import limits
from centripush.models.parameters import Case, replace_dotted
from centripush.models.periodic import SteadyStateModel, periodic_json, periodic_orbit

PLATFORM = str(bundled_case("paper-platform").resolve())


def _study(**over: Any) -> dict[str, Any]:
    data: dict[str, Any] = {
        "base": PLATFORM,
        "compute": "periodic",
        "vary": {"actuator.speed": {"from": 880.0, "to": 1000.0, "count": 3}},
    }
    data.update(over)
    return data


def _strip(rows: list[dict[str, str]]) -> list[dict[str, str]]:
    """Rows without the wall time (the only column that differs between runs)."""
    return [{k: v for k, v in r.items() if k != "wall_time"} for r in rows]


# -- loading and validation ----------------------------------------------------------------
@pytest.mark.parametrize(
    ("over", "key", "reason"),
    [
        (
            {"vary": {"actuator.sped": {"values": [900.0]}}},
            "vary.actuator.sped",
            "unknown case key",
        ),
        ({"vary": {"actuatr.speed": {"values": [900.0]}}}, "vary.actuatr.speed", "not a dotted"),
        ({"vary": {"object.fixed": {"values": [1.0]}}}, "vary.object.fixed", "cannot be varied"),
        ({"vary": {}}, "vary", "missing or empty"),
        ({"compute": "simulat"}, "compute", "must be one of"),
        (
            {"vary": {"actuator.speed": {"from": 9.0, "to": 1.0, "count": 3}}},
            "vary.actuator.speed",
            "from must be < to",
        ),
        (
            {"vary": {"actuator.speed": {"from": 1.0, "to": 9.0, "count": 0}}},
            "vary.actuator.speed.count",
            ">= 1",
        ),
        (
            {"vary": {"actuator.speed": {"from": 1.0, "to": 9.0}}},
            "vary.actuator.speed.count",
            "missing",
        ),
        (
            {"vary": {"actuator.speed": {"values": [900.0, "fast"]}}},
            "vary.actuator.speed.values",
            "must be a number",
        ),
        (
            {"vary": {"actuator.motors": {"values": [2.5]}}},
            "vary.actuator.motors.values",
            "whole number",
        ),
        (
            {"vary": {"actuator.speed": {"values": [900.0], "step": 1}}},
            "vary.actuator.speed.step",
            "unknown key",
        ),
        ({"sampling": {"method": "lhs", "points": 8}}, "sampling.seed", "missing"),
        ({"sampling": {"method": "sobol", "seed": 1}}, "sampling.points", "missing"),
        ({"sampling": {"method": "random"}}, "sampling.method", "must be one of"),
        ({"sampling": {"points": 8}}, "sampling.points", "only for lhs and sobol"),
        (
            {"vary": {"platform.friction": {"distribution": "normal", "mean": 0.4, "std": 0.04}}},
            "vary.platform.friction",
            "needs sampling.method lhs or sobol",
        ),
        (
            {
                "vary": {"actuator.speed": {"values": [900.0]}},
                "sampling": {"method": "lhs", "points": 4, "seed": 1},
            },
            "vary.actuator.speed.values",
            "needs from/to",
        ),
        ({"set": {"actuator.speed": 900.0}}, "set.actuator.speed", "is also varied"),
        ({"set": {"platform.friction": -0.1}}, "set.platform.friction", ""),
        ({"base": "no-such-case.toml"}, "base", "no such case file"),
        ({"objectives": {"mean_force": "maximise"}}, "objectives.mean_force", '"max" or "min"'),
        ({"critical_stiffness": True, "compute": "limits"}, "critical_stiffness", "only with"),
        ({"vry": {}}, "vry", "unknown key"),
    ],
)
def test_bad_study_names_file_key_reason(over: dict[str, Any], key: str, reason: str) -> None:
    with pytest.raises(StudyError) as err:
        study_from_dict(_study(**over), "bad.toml")
    assert err.value.path == "bad.toml"
    assert err.value.key == key
    assert reason in err.value.reason
    assert str(err.value).startswith(f"bad.toml: {key}: ")


def test_bad_study_file_on_the_command_line_exits_2(tmp_path: Path, capsys: Any) -> None:
    path = tmp_path / "typo.toml"
    path.write_text(
        f'base = "{PLATFORM}"\ncompute = "periodic"\n'
        '[vary]\n"manipulator.stifness" = { values = [100.0] }\n'
    )
    assert main(["study", str(path), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert f"{path}: vary.manipulator.stifness: unknown case key" in err
    assert not (tmp_path / "out").exists()


def test_shipped_studies_load_with_their_plans() -> None:
    sizes = {
        "speed-stiffness-map": 400,
        "fig4-limits": 19,
        "fig5-stiff-pin": 13,
        "fig8-stiffness": 40,
        "tro-fig15": 27,
        "friction-robustness": 64,
    }
    for name, n in sizes.items():
        study = load_study(bundled_study(name))
        assert len(plan(study)) == n, name
        assert set(study.outputs) <= set(HEADLINE[study.compute]) | {
            "contact_episodes",
            "object_displacement",
            "min_compression",
        }
    shipped = {p.stem for p in bundled_study("x").parent.glob("*.toml")}
    assert shipped == set(sizes)
    robust = load_study(bundled_study("friction-robustness"))
    # design = "optimise": the design the main job chooses is in the base case of every point
    from centripush.problems.workflow.main_job import design_case

    chosen = design_case(load_case(bundled_case("worked-example"))).compliance.design
    assert robust.design == "optimise"
    assert robust.base.manipulator.stiffness == chosen["stiffness"]
    assert robust.base.manipulator.damping == chosen["damping"]
    assert robust.base.actuator.speed == chosen["speed"]
    assert f"k = {chosen['stiffness']:.5g} N/m" in robust.design_note


def test_inline_base_case_equals_the_file() -> None:
    import tomllib

    inline = tomllib.loads(Path(PLATFORM).read_text())
    a = study_from_dict(_study(base=inline), "inline.toml")
    b = study_from_dict(_study(), "file.toml")
    assert a.base.platform == b.base.platform and a.base.manipulator == b.base.manipulator


# -- plans -----------------------------------------------------------------------------------
def test_grid_plan_first_key_slowest_and_log_ranges() -> None:
    study = study_from_dict(
        _study(
            vary={
                "actuator.speed": {"values": [900.0, 950.0]},
                "manipulator.stiffness": {"from": 10.0, "to": 1000.0, "count": 3, "scale": "log"},
            }
        )
    )
    pts = plan(study)
    ks = np.geomspace(10.0, 1000.0, 3)  # 10, 100, 1000
    expected = [(w, k) for w in (900.0, 950.0) for k in ks]
    got = [(p["actuator.speed"], p["manipulator.stiffness"]) for p in pts]
    assert np.allclose(got, expected, rtol=1e-15)
    assert shape(study) == "map"


@pytest.mark.parametrize("method", ["lhs", "sobol"])
def test_sampled_plans_reproducible_with_their_seed(method: str) -> None:
    def make(seed: int) -> list[dict[str, float]]:
        return plan(
            study_from_dict(
                _study(
                    vary={
                        "actuator.speed": {"from": 850.0, "to": 1050.0},
                        "manipulator.stiffness": {"from": 10.0, "to": 1e4, "scale": "log"},
                    },
                    sampling={"method": method, "points": 16, "seed": seed},
                )
            )
        )

    a, b, c = make(3), make(3), make(4)
    assert a == b
    assert a != c
    w = np.array([p["actuator.speed"] for p in a])
    k = np.array([p["manipulator.stiffness"] for p in a])
    assert np.all((w >= 850.0) & (w < 1050.0)) and np.all((k >= 10.0) & (k < 1e4))
    # both designs put exactly one point in each of the 16 equal strata of each axis (Latin
    # hypercube by construction; a scrambled Sobol' net of 2^4 points is a (0,4,2)-net)
    for u in ((w - 850.0) / 200.0, np.log(k / 10.0) / np.log(1e3)):
        assert sorted(np.floor(16 * u).astype(int)) == list(range(16))


def test_normal_distribution_through_the_inverse_cdf() -> None:
    study = study_from_dict(
        _study(
            vary={"platform.friction": {"distribution": "normal", "mean": 0.4, "std": 0.04}},
            sampling={"method": "sobol", "points": 256, "seed": 7},
        )
    )
    mu = np.array([p["platform.friction"] for p in plan(study)])
    # quasi-Monte Carlo: errors well below the Monte Carlo 0.04/sqrt(256) = 2.5e-3
    assert abs(np.mean(mu) - 0.4) < 1e-3
    assert abs(np.std(mu) - 0.04) < 2e-3
    assert shape(study) == "lines"


# -- the per-point work ---------------------------------------------------------------------
def test_periodic_point_is_the_periodic_subcommand_json(paper_platform: Case) -> None:
    case = paper_platform
    values = (("actuator.speed", 950.0), ("manipulator.stiffness", 300.0))
    rec = evaluate_point(case, Point(0, "periodic", values))
    # what the subcommand computes in its own process: a new model (periodic_orbit in
    # this process is warm from the tests before, equal to ~1e-14, not to the bit)
    direct = periodic_json(SteadyStateModel(replace_dotted(case, dict(values))).last)
    assert rec["status"] == "ok"
    assert rec["outputs"] == direct
    assert rec["values"] == dict(values)
    json.dumps(rec, allow_nan=False)  # plain JSON types


def test_warm_group_matches_cold_points_and_survives_a_failing_point(paper_platform: Case) -> None:
    # one grid line along k at 950 rad/s, with a detached point (k far above k_c) and a
    # bad one in the middle: the chain goes on from the last valid orbit or cold
    case = paper_platform
    ks = [30.0, 120.0, 1e5, 500.0, -5.0, 2000.0, 4000.0]
    pts = [
        Point(i, "periodic", (("actuator.speed", 950.0), ("manipulator.stiffness", k)))
        for i, k in enumerate(ks)
    ]
    warm = evaluate_group(case, pts)
    cold = [evaluate_point(case, p) for p in pts]
    assert [r["status"] for r in warm] == [r["status"] for r in cold]
    assert [r["status"] for r in warm][2] == "infeasible"
    assert [r["status"] for r in warm][4] == "bad_input"
    for w, c in zip(warm, cold, strict=True):
        if c["outputs"] is None:
            assert w["outputs"] is None
            continue
        for key, vc in c["outputs"].items():
            vw = w["outputs"][key]
            if isinstance(vc, float):
                assert vw == pytest.approx(vc, rel=1e-9, abs=1e-15), key
            else:
                assert vw == vc, key


def test_warm_group_across_friction_and_masses_matches_cold_points(paper_platform: Case) -> None:
    # robustness draws: μ, μ_s, the platform mass and the unbalance change along the
    # group, with (k, b, ω); the model is carried by SteadyStateModel.for_case
    case = paper_platform
    rows = [
        (0.40, 0.40, 0.090, 1.77e-3, 950.0, 120.0),
        (0.36, 0.44, 0.090, 1.77e-3, 950.0, 120.0),
        (0.44, 0.46, 0.095, 1.77e-3, 960.0, 150.0),
        (0.38, 0.38, 0.100, 1.82e-3, 940.0, 110.0),
        (0.05, 0.05, 0.100, 1.82e-3, 940.0, 110.0),  # another mode sequence or failure
        (0.42, 0.45, 0.092, 1.72e-3, 955.0, 130.0),
    ]
    pts = [
        Point(
            i,
            "periodic",
            (
                ("platform.friction", mu),
                ("platform.friction_static", mus),
                ("platform.mass", m),
                ("actuator.eccentricity", r),
                ("actuator.speed", w),
                ("manipulator.stiffness", k),
            ),
        )
        for i, (mu, mus, m, r, w, k) in enumerate(rows)
    ]
    warm = evaluate_group(case, pts)
    cold = [evaluate_point(case, p) for p in pts]
    assert [r["status"] for r in warm] == [r["status"] for r in cold]
    assert [r["status"] for r in warm].count("ok") >= 4
    for w, c in zip(warm, cold, strict=True):
        if c["outputs"] is None:
            assert w["outputs"] is None
            continue
        for key, vc in c["outputs"].items():
            vw = w["outputs"][key]
            if isinstance(vc, float):
                assert vw == pytest.approx(vc, rel=1e-9, abs=1e-15), key
            else:
                assert vw == vc, key


def test_warm_groups_cut_grid_lines_by_the_plan_alone() -> None:
    data = _study(
        vary={
            "actuator.speed": {"from": 880.0, "to": 1000.0, "count": 3},
            "manipulator.stiffness": {"from": 20.0, "to": 1e3, "count": 45, "scale": "log"},
        }
    )
    groups = groups_of(study_from_dict(data))
    assert [len(g) for g in groups] == [15] * 9  # 3 lines of 45 in 3 runs of <= 20
    assert [p.index for g in groups for p in g] == list(range(135))
    assert all(len({p.values[0] for p in g}) == 1 for g in groups)  # one speed per group
    # a platform value of the model's parameter vector last: warm along it too
    data["vary"] = {
        "manipulator.stiffness": {"values": [50.0, 80.0]},
        "platform.friction": {"values": [0.3, 0.4]},
    }
    assert [len(g) for g in groups_of(study_from_dict(data))] == [2] * 2
    # the last parameter is not one the periodic model takes: one point per task
    data["vary"] = {
        "manipulator.stiffness": {"values": [50.0, 80.0]},
        "actuator.phase": {"values": [0.0, 0.5]},
    }
    assert [len(g) for g in groups_of(study_from_dict(data))] == [1] * 4


def test_failing_points_are_rows_with_their_kind(paper_platform: Case) -> None:
    case = paper_platform
    bad = evaluate_point(case, Point(0, "periodic", (("platform.friction", -0.2),)))
    assert bad["status"] == "bad_input" and "platform.friction" in bad["message"]
    assert bad["outputs"] is None
    # k far above the critical stiffness at 900 rad/s (k_c ≈ 5.5e3 N/m): the tip detaches
    det = evaluate_point(case, Point(1, "periodic", (("manipulator.stiffness", 1e5),)))
    assert det["status"] == "infeasible" and "detach" in det["message"]
    # above lift-off (≈ 1151 rad/s, docs/model.md §2)
    lift = evaluate_point(case, Point(2, "periodic", (("actuator.speed", 1200.0),)))
    assert lift["status"] == "infeasible" and "liftoff" in lift["message"]
    lim = evaluate_point(case, Point(3, "limits", (("actuator.speed", 950.0),)))
    assert lim["status"] == "ok"
    assert lim["outputs"] == limits(replace_dotted(case, {"actuator.speed": 950.0})).to_dict()


def test_limits_and_simulate_points_take_their_subcommand_status(paper_platform: Case) -> None:
    case = paper_platform
    # above lift-off (≈ 1151 rad/s): limits says past_liftoff, the run lifts off
    lim = evaluate_point(case, Point(0, "limits", (("actuator.speed", 1200.0),)))
    assert lim["outputs"]["status"] == "past_liftoff"
    assert lim["status"] == "infeasible" and lim["message"].startswith("past_liftoff: ")
    run = evaluate_point(case, Point(1, "simulate", (("actuator.speed", 1200.0),)))
    assert run["outputs"]["status"] == "liftoff"
    assert run["status"] == "infeasible" and run["message"].startswith("liftoff: ")
    # 0.2 s has a steady window (20 periods after contact) but the push has not settled
    short = evaluate_point(case, Point(2, "simulate", (("scenario.duration", 0.2),)))
    assert short["outputs"]["status"] == "not_steady"
    assert short["status"] == "solver_failure" and short["message"].startswith("not_steady: ")


def test_resume_of_a_folder_with_no_study_is_refused(tmp_path: Path, capsys: Any) -> None:
    path = tmp_path / "small.toml"
    path.write_text(
        f'base = "{PLATFORM}"\ncompute = "limits"\n'
        '[vary]\n"actuator.speed" = { values = [900.0] }\n'
    )
    out = tmp_path / "nothing-here"
    assert main(["study", str(path), "--out", str(out), "--resume"]) == 2
    err = capsys.readouterr().err
    assert f"--resume: {out} holds no study to resume" in err and len(err.splitlines()) == 1
    assert not out.exists()


def test_every_not_ok_subcommand_word_has_a_point_status() -> None:
    from centripush.design.study.evaluate import _SUBCOMMAND_POINT_STATUS
    from centripush.models.hybrid import SimulateStatus
    from centripush.models.limits import LimitsStatus

    words = {s.value for s in (*SimulateStatus, *LimitsStatus) if not s.ok}
    assert set(_SUBCOMMAND_POINT_STATUS) == words
    assert set(_SUBCOMMAND_POINT_STATUS.values()) <= set(STATUSES)


# -- running: table, pool vs serial, resume ---------------------------------------------------
SMALL = {
    "vary": {
        "actuator.speed": {"from": 850.0, "to": 1000.0, "count": 3},
        "manipulator.stiffness": {"values": [100.0, 2e4]},
    },
}


def test_table_columns_and_row_order_follow_model_section_9(tmp_path: Path) -> None:
    study = study_from_dict(_study(**SMALL), tmp_path / "s.toml")
    summary = run_study(study, tmp_path / "out", workers=1)
    rows = read_results(summary.results)
    header = list(rows[0])
    # the command JSON's own status and message are the point's columns of those names
    periodic_keys = [
        k
        for k in periodic_json(periodic_orbit(load_case(PLATFORM)))
        if k not in ("status", "message")
    ]
    assert header == [
        "actuator.speed",
        "manipulator.stiffness",
        *periodic_keys,
        "status",
        "message",
        "wall_time",
    ]
    order = [(float(r["actuator.speed"]), float(r["manipulator.stiffness"])) for r in rows]
    assert order == [(w, k) for w in (850.0, 925.0, 1000.0) for k in (100.0, 2e4)]
    assert [r["status"] for r in rows][1::2] == ["infeasible"] * 3  # k = 2e4 > k_c: detaches
    assert summary.counts["ok"] == 3 and summary.counts["infeasible"] == 3
    # exact round trip of every number through the CSV
    direct = periodic_json(
        SteadyStateModel(replace_dotted(load_case(PLATFORM), {"actuator.speed": 925.0})).last
    )
    assert float(rows[2]["mean_force"]) == direct["mean_force"]
    assert rows[1]["mean_force"] == ""  # None is an empty cell


def test_pool_equals_serial_and_rerun_skips_everything(tmp_path: Path) -> None:
    study = study_from_dict(_study(**SMALL), tmp_path / "s.toml")
    serial = run_study(study, tmp_path / "serial", workers=1)
    pool = run_study(study, tmp_path / "pool", workers=2)
    assert _strip(read_results(pool.results)) == _strip(read_results(serial.results))
    before = (tmp_path / "pool" / "points.jsonl").read_bytes()
    again = run_study(study, tmp_path / "pool", workers=2)
    assert again.computed == 0 and again.skipped == 6
    assert (tmp_path / "pool" / "points.jsonl").read_bytes() == before
    assert read_results(again.results) == read_results(pool.results)  # wall times kept too


def test_torn_last_line_is_dropped_and_recomputed(tmp_path: Path) -> None:
    study = study_from_dict(_study(**SMALL), tmp_path / "s.toml")
    full = run_study(study, tmp_path / "a", workers=1)
    lines = (tmp_path / "a" / "points.jsonl").read_bytes().splitlines(keepends=True)
    torn = b"".join(lines[:3]) + lines[3][:25]  # a write killed half-way
    (tmp_path / "b").mkdir()
    (tmp_path / "b" / "points.jsonl").write_bytes(torn)
    resumed = run_study(study, tmp_path / "b", workers=1)
    assert resumed.computed == 3 and resumed.skipped == 3
    text = (tmp_path / "b" / "points.jsonl").read_bytes()
    assert text.startswith(b"".join(lines[:3]))
    assert sorted(json.loads(x)["index"] for x in text.splitlines()) == list(range(6))
    assert _strip(read_results(resumed.results)) == _strip(read_results(full.results))


def test_folder_of_another_study_is_refused(tmp_path: Path) -> None:
    run_study(study_from_dict(_study(), tmp_path / "s.toml"), tmp_path / "out", workers=1)
    other = study_from_dict(_study(compute="limits"), tmp_path / "s.toml")
    with pytest.raises(StudyError, match="another study"):
        run_study(other, tmp_path / "out", workers=1)


# -- figures and report ------------------------------------------------------------------------
def test_pareto_front_of_a_known_set() -> None:
    objs = np.array([[1.0, 3.0], [2.0, 2.0], [3.0, 1.0], [2.0, 3.0], [3.0, 3.0], [1.0, 3.0]])
    # (2,3) and (3,3) are dominated; the duplicate (1,3) dominates neither copy
    assert sorted(pareto_front(objs).tolist()) == [0, 1, 2, 5]


def test_cli_writes_table_and_report_with_maps_and_pareto(tmp_path: Path, capsys: Any) -> None:
    path = tmp_path / "map.toml"
    path.write_text(
        f'base = "{PLATFORM}"\ncompute = "periodic"\n'
        "[vary]\n"
        '"actuator.speed" = { from = 900.0, to = 1000.0, count = 2 }\n'
        '"manipulator.stiffness" = { from = 100.0, to = 400.0, count = 2, scale = "log" }\n'
        '[objectives]\nmean_force = "max"\nripple = "min"\n'
    )
    out = tmp_path / "out"
    assert main(["study", str(path), "--out", str(out), "--workers", "1", "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["points"] == 4 and summary["computed"] == 4
    assert summary["counts"]["ok"] == 4
    md = (out / "report.md").read_text()
    for stem in ("map-mean_force", "map-ripple", "pareto"):
        assert (out / "figures" / f"{stem}.svg").is_file()
        assert f"figures/{stem}.svg" in md
    assert "Best points" in md and "Spread of the outputs" in md
    rows = read_results(out / "results.csv")
    ok = [(float(r["mean_force"]), float(r["ripple"])) for r in rows]
    assert all(math.isfinite(f) for pair in ok for f in pair)


@pytest.mark.slow
def test_optimise_points_map_the_outcome_statuses() -> None:
    from centripush.problems.workflow.main_job import design_case

    case = load_case(bundled_case("worked-example"))
    ok = evaluate_point(case, Point(0, "optimise", (("requirements.mean_force", 0.05),)))
    direct = design_case(case).to_dict()
    assert ok["outputs"] == json.loads(json.dumps(direct))
    assert ok["status"] == ("ok" if direct["verified_ok"] else "verification_mismatch")
    # 2 N is far above the blocking force at the top of bounds.speed (about 0.5 N, Fig. 4a)
    high = evaluate_point(case, Point(1, "optimise", (("requirements.mean_force", 2.0),)))
    assert high["status"] == "infeasible"


def test_an_optimise_point_with_an_unsizable_base_is_infeasible() -> None:
    # k, b, ω are optimal, but no base sheet carries the load with a safety factor of 1e30
    case = load_case(Path(__file__).parent / "corpus" / "safety-factor-1e30.toml")
    rec = evaluate_point(case, Point(0, "optimise", ()))
    assert rec["outputs"]["status"] == "no_base"
    assert rec["status"] == "infeasible" and "cannot be sized" in rec["message"]
