"""Studies on a real Dask cluster: ``dask scheduler`` and two ``dask worker`` processes.

The cluster (``tests/dask_cluster.py``) runs as separate OS processes on this machine;
``centripush study --scheduler ADDRESS`` runs as a subprocess too.  Every table is
compared with an uninterrupted serial run's (wall times aside): on the cluster, after a
worker is SIGKILLed mid-study, and after the client is SIGKILLed mid-study and the same
command resumes.  A task whose workers all die ends as failed rows (Dask's
``allowed-failures``), not as a task run again forever.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
import tomllib
from collections.abc import Callable, Iterator
from pathlib import Path

import pytest
from dask_cluster import DaskCluster, process_env

from centripush.design.input.case import bundled_case
from centripush.design.study import read_results, run_study, study_from_dict

pytest.importorskip("distributed", reason="dask[distributed] (the dask extra) is not installed")

pytestmark = [
    pytest.mark.slow,  # a cluster start and several study processes
    pytest.mark.skipif(os.name != "posix", reason="the cluster is killed by process group"),
]

PLATFORM = str(bundled_case("paper-platform").resolve())
#: periodic points over speed, stiffness and the motors' phase: a key the periodic model
#: does not take as a parameter, so every point is its own task (32 tasks of about
#: 0.1 s): enough tasks in flight to kill a worker or the client in the middle
POINTS = 32
STUDY_TOML = f"""
base = "{PLATFORM}"
compute = "periodic"
[vary]
"actuator.speed" = {{ from = 860.0, to = 1040.0 }}
"manipulator.stiffness" = {{ from = 50.0, to = 5e3, scale = "log" }}
"actuator.phase" = {{ from = 0.0, to = 0.5 }}
[sampling]
method = "sobol"
points = {POINTS}
seed = 3
"""
#: rows stored before a worker or the client is killed
KILL_AFTER = 8
#: s, the longest a study may take on the cluster (a hang fails instead of blocking CI)
STUDY_TIMEOUT = 300.0


def _strip(rows: list[dict[str, str]]) -> list[dict[str, str]]:
    return [{k: v for k, v in r.items() if k != "wall_time"} for r in rows]


@pytest.fixture(scope="module")
def study_file(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("study") / "dask.toml"
    path.write_text(STUDY_TOML)
    return path


@pytest.fixture(scope="module")
def serial_table(study_file: Path, tmp_path_factory: pytest.TempPathFactory) -> list[dict]:
    """The table of an uninterrupted serial run (wall times aside)."""
    study = study_from_dict(tomllib.loads(study_file.read_text()), study_file)
    ref = run_study(study, tmp_path_factory.mktemp("serial"), workers=1)
    assert len(ref.records) == POINTS
    return _strip(read_results(ref.results))


@pytest.fixture(scope="module")
def module_cluster(tmp_path_factory: pytest.TempPathFactory) -> Iterator[DaskCluster]:
    with DaskCluster(tmp_path_factory.mktemp("dask"), workers=2) as cluster:
        yield cluster


@pytest.fixture
def cluster(module_cluster: DaskCluster) -> DaskCluster:
    """The module's cluster with both workers up (a killed one is replaced)."""
    module_cluster.ensure_workers()
    return module_cluster


def _study_cmd(study_file: Path, out: Path, address: str) -> list[str]:
    return [
        sys.executable,
        "-m",
        "centripush.design.cli",
        "study",
        str(study_file),
        "--out",
        str(out),
        "--scheduler",
        address,
        "--no-report",
        "--json",
    ]


def _run(run_cli: Callable[..., tuple[int, str, str]], cmd: list[str]) -> dict:
    """``centripush study ...`` (``cmd`` as for a subprocess) run in this process."""
    code, out, err = run_cli(*cmd[3:])
    assert code == 0, err
    return json.loads(out)


def _stored(points: Path) -> int:
    """Finished points in ``points.jsonl`` (whole lines)."""
    return points.read_bytes().count(b"\n") if points.exists() else 0


def _wait_for_rows(points: Path, proc: subprocess.Popen[bytes], rows: int) -> None:
    deadline = time.monotonic() + STUDY_TIMEOUT
    while _stored(points) < rows:
        assert proc.poll() is None, "the study ended before the kill"
        assert time.monotonic() < deadline, f"fewer than {rows} rows in {STUDY_TIMEOUT} s"
        time.sleep(0.01)


def _indices(points: Path) -> list[int]:
    return [json.loads(line)["index"] for line in points.read_bytes().splitlines()]


def test_study_on_the_cluster_gives_the_serial_table(
    cluster: DaskCluster,
    study_file: Path,
    serial_table: list[dict],
    tmp_path: Path,
    run_cli: Callable[..., tuple[int, str, str]],
) -> None:
    out = tmp_path / "out"
    summary = _run(run_cli, _study_cmd(study_file, out, cluster.address))
    assert (summary["points"], summary["computed"], summary["skipped"]) == (POINTS, POINTS, 0)
    assert _strip(read_results(out / "results.csv")) == serial_table
    assert sorted(_indices(out / "points.jsonl")) == list(range(POINTS))


def test_a_killed_client_resumes_on_the_cluster(
    cluster: DaskCluster,
    study_file: Path,
    serial_table: list[dict],
    tmp_path: Path,
    run_cli: Callable[..., tuple[int, str, str]],
) -> None:
    out = tmp_path / "out"
    points = out / "points.jsonl"
    cmd = _study_cmd(study_file, out, cluster.address)
    proc = subprocess.Popen(
        cmd,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        env=process_env(),
        start_new_session=True,
    )
    try:
        _wait_for_rows(points, proc, KILL_AFTER)
        os.killpg(proc.pid, signal.SIGKILL)
    finally:
        proc.wait(timeout=30)
    assert proc.returncode == -signal.SIGKILL
    before = points.read_bytes()
    complete = before[: before.rfind(b"\n") + 1]  # a torn last line is the only loss
    assert KILL_AFTER <= len(complete.splitlines()) < POINTS, "the kill must land mid-study"
    assert not (out / "results.csv").exists()

    # the same command with --resume: finished rows kept byte for byte, the rest computed once
    summary = _run(run_cli, [*cmd, "--resume"])
    after = points.read_bytes()
    assert after.startswith(complete)
    assert sorted(_indices(points)) == list(range(POINTS))  # no row lost or done twice
    assert summary["skipped"] == len(complete.splitlines())
    assert summary["computed"] == POINTS - summary["skipped"]
    assert _strip(read_results(out / "results.csv")) == serial_table


def test_a_killed_worker_loses_no_row(
    cluster: DaskCluster, study_file: Path, serial_table: list[dict], tmp_path: Path
) -> None:
    out = tmp_path / "out"
    proc = subprocess.Popen(
        _study_cmd(study_file, out, cluster.address),
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        env=process_env(),
    )
    try:
        _wait_for_rows(out / "points.jsonl", proc, KILL_AFTER)
        running = cluster.processing(1)
        cluster.kill_worker(1)  # nanny and worker process: a lost machine
        before = _stored(out / "points.jsonl")
        stdout, stderr = proc.communicate(timeout=STUDY_TIMEOUT)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert before < POINTS, "the kill must land in the middle of the study"
    assert running >= 1, "the killed worker must have had a task to lose"
    assert proc.returncode == 0, stderr.decode()
    summary = json.loads(stdout)
    assert summary["computed"] == POINTS
    assert cluster.connected_workers() == 1  # the worker is gone: the other did the rest
    # the tasks it was running and the results it held are run again elsewhere
    assert sorted(_indices(out / "points.jsonl")) == list(range(POINTS))
    assert _strip(read_results(out / "results.csv")) == serial_table


def test_a_task_that_kills_its_workers_ends_as_failed_rows(
    cluster: DaskCluster, study_file: Path, serial_table: list[dict], tmp_path: Path
) -> None:
    # Dask runs a task again after its worker died, up to allowed-failures times (3 by
    # default), then gives up with KilledWorker; with 0 one death is enough, so killing
    # a worker mid-study shows what happens to a point that kills every worker it meets
    from distributed import Client

    def set_allowed_failures(n: int) -> int:
        def swap(dask_scheduler) -> int:  # type: ignore[no-untyped-def]
            old = dask_scheduler.allowed_failures
            dask_scheduler.allowed_failures = n
            return old

        with Client(cluster.address, timeout=30) as client:
            return client.run_on_scheduler(swap)

    old = set_allowed_failures(0)
    out = tmp_path / "out"
    try:
        proc = subprocess.Popen(
            _study_cmd(study_file, out, cluster.address),
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            env=process_env(),
        )
        try:
            _wait_for_rows(out / "points.jsonl", proc, KILL_AFTER)
            cluster.kill_worker(0)
            stdout, stderr = proc.communicate(timeout=STUDY_TIMEOUT)
        finally:
            if proc.poll() is None:
                proc.kill()
                proc.wait()
    finally:
        set_allowed_failures(old)
    assert proc.returncode == 0, stderr.decode()  # the study ends, every point a row
    summary = json.loads(stdout)
    rows = _strip(read_results(out / "results.csv"))
    killed = [i for i, r in enumerate(rows) if "KilledWorker" in r["message"]]
    # the task the worker was running (and any sent to it): failed rows, stored once
    assert 1 <= len(killed) < POINTS - KILL_AFTER
    assert all(rows[i]["status"] == "solver_failure" for i in killed)
    assert summary["counts"]["solver_failure"] == len(killed)
    assert sorted(_indices(out / "points.jsonl")) == list(range(POINTS))
    # every other row is the serial one
    assert [r for i, r in enumerate(rows) if i not in killed] == [
        r for i, r in enumerate(serial_table) if i not in killed
    ]
