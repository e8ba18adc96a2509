"""Studies under failure and on Dask: SIGKILL and resume; pool vs local Dask cluster."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from centripush.design.input.case import bundled_case
from centripush.design.study import read_results, run_study, study_from_dict

PLATFORM = str(bundled_case("paper-platform").resolve())
#: 16 periodic points: long enough to be killed in the middle
STUDY_TOML = f"""
base = "{PLATFORM}"
compute = "periodic"
[vary]
"actuator.speed" = {{ from = 860.0, to = 1040.0, count = 4 }}
"manipulator.stiffness" = {{ values = [50.0, 200.0, 800.0, 2e4] }}
"""


def _lines(path: Path) -> list[bytes]:
    return path.read_bytes().splitlines(keepends=True) if path.exists() else []


def _strip(rows: list[dict[str, str]]) -> list[dict[str, str]]:
    return [{k: v for k, v in r.items() if k != "wall_time"} for r in rows]


def test_sigkill_loses_nothing_finished_and_resume_matches(tmp_path: Path) -> None:
    study_file = tmp_path / "kill.toml"
    study_file.write_text(STUDY_TOML)
    out = tmp_path / "out"
    points = out / "points.jsonl"
    cmd = [
        sys.executable,
        "-m",
        "centripush.design.cli",
        "study",
        str(study_file),
        "--out",
        str(out),
    ]
    proc = subprocess.Popen(
        [*cmd, "--workers", "2"],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        start_new_session=True,  # its own process group: the pool workers die with it
    )
    try:
        deadline = time.monotonic() + 120.0
        while len(_lines(points)) < 5 and proc.poll() is None and time.monotonic() < deadline:
            time.sleep(0.01)
        os.killpg(proc.pid, signal.SIGKILL)
    finally:
        proc.wait(timeout=30)
    assert proc.returncode == -signal.SIGKILL
    before = points.read_bytes()
    finished = [json.loads(x) for x in before.splitlines() if x.endswith(b"}")]
    assert 5 <= len(finished) < 16, "the kill must land in the middle of the study"
    assert not (out / "results.csv").exists()

    # re-run: finished points are kept byte for byte and not recomputed
    rerun = subprocess.run([*cmd, "--workers", "2", "--json"], capture_output=True, timeout=300)
    assert rerun.returncode == 0, rerun.stderr.decode()
    summary = json.loads(rerun.stdout)
    after = points.read_bytes()
    complete = before[: before.rfind(b"\n") + 1]  # a torn last line is the only loss
    assert after.startswith(complete)
    indices = [json.loads(x)["index"] for x in after.splitlines()]
    assert sorted(indices) == list(range(16))  # each point exactly once
    assert summary["skipped"] == len(complete.splitlines())
    assert summary["computed"] == 16 - summary["skipped"]

    # the final table equals an uninterrupted serial run's (wall times aside)
    ref = run_study(study_from_dict(_toml(study_file), study_file), tmp_path / "ref", workers=1)
    assert _strip(read_results(out / "results.csv")) == _strip(read_results(ref.results))


def _toml(path: Path) -> dict:
    import tomllib

    return tomllib.loads(path.read_text())


def test_local_dask_cluster_gives_the_pool_table(tmp_path: Path) -> None:
    pytest.importorskip("distributed")
    data = _toml_text(
        """
compute = "periodic"
[vary]
"actuator.speed" = { from = 870.0, to = 1000.0, count = 3 }
"manipulator.stiffness" = { values = [100.0, 2e4] }
"""
    )
    study = study_from_dict(data, tmp_path / "s.toml")
    pool = run_study(study, tmp_path / "pool", workers=2)
    dask = run_study(study, tmp_path / "dask", workers=2, scheduler="local")
    assert dask.computed == 6
    assert _strip(read_results(dask.results)) == _strip(read_results(pool.results))
    assert (tmp_path / "dask" / "points.jsonl").read_text().count("\n") == 6


def _toml_text(text: str) -> dict:
    import tomllib

    return {"base": PLATFORM, **tomllib.loads(text)}


SOBOL_TOML = """
compute = "periodic"
[vary]
"actuator.speed" = { from = 860.0, to = 1040.0 }
"manipulator.stiffness" = { from = 50.0, to = 5e3, scale = "log" }
"manipulator.damping" = { from = 0.02, to = 0.2, scale = "log" }
[sampling]
method = "sobol"
points = 48
seed = 3
"""


FRICTION_TOML = SOBOL_TOML.replace('"manipulator.damping"', '"platform.friction"').replace(
    'from = 0.02, to = 0.2, scale = "log"', "from = 0.3, to = 0.5"
)


def test_scattered_periodic_plan_is_cut_into_warm_chains(tmp_path: Path) -> None:
    import numpy as np

    from centripush.design.study import groups_of, points_of
    from centripush.design.study.plan import WARM_CHAIN, neighbour_chain

    study = study_from_dict(_toml_text(SOBOL_TOML), tmp_path / "s.toml")
    groups = groups_of(study)
    flat = [p.index for g in groups for p in g]
    assert sorted(flat) == list(range(48))  # every point once
    assert all(len(g) <= WARM_CHAIN for g in groups) and len(groups) == 1
    assert [[p.index for p in g] for g in groups_of(study)] == [
        [p.index for p in g] for g in groups
    ]
    # the chain's steps are shorter than the plan order's (rank distance)
    values = np.array([[v for _, v in p.values] for p in points_of(study)])
    ranks = np.argsort(np.argsort(values, axis=0), axis=0) / 47

    def length(order: list[int]) -> float:
        return float(np.sum(np.linalg.norm(np.diff(ranks[order], axis=0), axis=1)))

    chain = neighbour_chain(values)
    assert chain == flat and length(chain) < 0.6 * length(list(range(48)))
    # friction is in the model's parameter vector: one warm chain too
    friction = _toml_text(FRICTION_TOML)
    assert [len(g) for g in groups_of(study_from_dict(friction, tmp_path / "f"))] == [48]
    # a scattered study over a parameter the periodic model does not take: one point a task
    other = SOBOL_TOML.replace('"manipulator.damping"', '"actuator.phase"').replace(
        'from = 0.02, to = 0.2, scale = "log"', "from = 0.0, to = 0.5"
    )
    assert {len(g) for g in groups_of(study_from_dict(_toml_text(other), tmp_path / "o"))} == {1}


@pytest.mark.slow
def test_scattered_study_tables_equal_on_every_executor(tmp_path: Path) -> None:
    # the warm chains depend on the plan alone: serial, pool and Dask give one table,
    # over k, b, ω and over friction (the model carried by SteadyStateModel.for_case)
    pytest.importorskip("distributed")
    for name, toml in (("kbw", SOBOL_TOML), ("friction", FRICTION_TOML)):
        text = toml.replace("points = 48", "points = 120")  # two warm chains
        study = study_from_dict(_toml_text(text), tmp_path / f"{name}.toml")
        serial = run_study(study, tmp_path / name / "serial", workers=1)
        pool = run_study(study, tmp_path / name / "pool", workers=2)
        dask = run_study(study, tmp_path / name / "dask", workers=2, scheduler="local")
        ref = _strip(read_results(serial.results))
        assert _strip(read_results(pool.results)) == ref, name
        assert _strip(read_results(dask.results)) == ref, name
