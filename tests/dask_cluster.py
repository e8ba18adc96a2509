"""A real Dask cluster on this machine: ``dask scheduler`` and ``dask worker`` processes.

:class:`DaskCluster` starts the scheduler and each worker as a separate OS process (each
in its own process group, so a worker's nanny and the worker process it spawns die
together), on free ports of 127.0.0.1 chosen by the operating system, with their files
in a scratch folder; it waits until the scheduler reports every worker and tears the
processes down by killing their process groups, however the block that used it ended.
Used by ``tests/test_study_dask.py`` and ``benchmarks/bench_dask.py``.

Safety nets for a test process that is itself killed (so no teardown runs): the
scheduler ends after :data:`IDLE_TIMEOUT` s without clients or work, and a worker ends
:data:`DEATH_TIMEOUT` s after it lost its scheduler.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path
from types import TracebackType

__all__ = ["DEATH_TIMEOUT", "IDLE_TIMEOUT", "START_TIMEOUT", "DaskCluster", "process_env"]

#: s, the longest wait for the scheduler's address file and for every worker to join
START_TIMEOUT = 120.0
#: s, a scheduler without clients or work ends itself after this (a safety net)
IDLE_TIMEOUT = 300
#: s, a worker that lost its scheduler ends itself after this (a safety net)
DEATH_TIMEOUT = 30
#: the folder that holds ``centripush/``: first on every child's ``sys.path``
ROOT = Path(__file__).resolve().parents[1]


def process_env() -> dict[str, str]:
    """The environment of a cluster or study process: this checkout's code first on
    ``sys.path`` (so the workers import the code under test), no figure window."""
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(p for p in (str(ROOT), env.get("PYTHONPATH", "")) if p)
    env.setdefault("MPLBACKEND", "Agg")
    return env


class DaskCluster:
    """``dask scheduler`` and ``workers`` × ``dask worker --nworkers 1 --nthreads 1``.

    ``with DaskCluster(scratch, workers=2) as cluster:`` gives ``cluster.address``
    (``tcp://127.0.0.1:PORT``); :meth:`kill_worker` SIGKILLs one worker (nanny and
    worker process); :meth:`close` (the ``with`` block's end) kills everything left.
    The processes' output goes to ``scratch/scheduler.log`` and ``scratch/worker-N.log``.
    """

    def __init__(self, scratch: Path, workers: int = 2):
        self.scratch = Path(scratch)
        self.workers = workers
        self.address = ""
        self.scheduler: subprocess.Popen[bytes] | None = None
        self.worker_procs: list[subprocess.Popen[bytes]] = []
        self._logs: list[object] = []

    def _spawn(self, args: list[str], log_name: str) -> subprocess.Popen[bytes]:
        log = open(self.scratch / log_name, "ab")  # closed in close()
        self._logs.append(log)
        return subprocess.Popen(
            [sys.executable, "-m", "dask", *args],  # the `dask` command of this Python
            cwd=ROOT,
            env=process_env(),
            stdin=subprocess.DEVNULL,
            stdout=log,
            stderr=subprocess.STDOUT,
            start_new_session=True,  # its own process group: killpg ends it whole
        )

    def start(self) -> DaskCluster:
        """Start the scheduler, then the workers; return once all are connected."""
        self.scratch.mkdir(parents=True, exist_ok=True)
        address_file = self.scratch / "scheduler.json"
        self.scheduler = self._spawn(
            [
                "scheduler",
                "--host=127.0.0.1",
                "--port=0",  # a free port
                "--no-dashboard",
                f"--scheduler-file={address_file}",
                f"--idle-timeout={IDLE_TIMEOUT}s",
            ],
            "scheduler.log",
        )
        deadline = time.monotonic() + START_TIMEOUT
        while not self.address:
            self._check_alive(self.scheduler, "scheduler.log")
            if time.monotonic() > deadline:
                raise RuntimeError(f"dask scheduler: no {address_file} after {START_TIMEOUT} s")
            try:
                self.address = json.loads(address_file.read_text())["address"]
            except (OSError, ValueError, KeyError):
                time.sleep(0.05)
        self.worker_procs = [self._start_worker(i) for i in range(self.workers)]
        self.wait_for_workers(self.workers, deadline)
        return self

    def ensure_workers(self) -> None:
        """Start a new worker in place of each one that was killed; wait for all."""
        for i, proc in enumerate(self.worker_procs):
            if proc.poll() is not None:
                self.worker_procs[i] = self._start_worker(i)
        self.wait_for_workers(self.workers)

    def _start_worker(self, i: int) -> subprocess.Popen[bytes]:
        """Start worker ``i`` (``dask worker``: a nanny and one single-threaded process)."""
        local = self.scratch / f"worker-{i}"
        local.mkdir(exist_ok=True)
        return self._spawn(
            [
                "worker",
                self.address,
                "--host=127.0.0.1",
                "--nworkers=1",
                "--nthreads=1",
                f"--name=worker-{i}",
                f"--local-directory={local}",
                "--no-dashboard",
                f"--death-timeout={DEATH_TIMEOUT}s",
            ],
            f"worker-{i}.log",
        )

    def _check_alive(self, proc: subprocess.Popen[bytes], log_name: str) -> None:
        if proc.poll() is not None:
            log = (self.scratch / log_name).read_text(errors="replace")[-2000:]
            raise RuntimeError(f"dask {log_name[:-4]} exited with {proc.returncode}:\n{log}")

    def connected_workers(self) -> int:
        """How many workers the scheduler reports now."""
        from distributed import Client

        with Client(self.address, timeout=30) as client:
            return len(client.scheduler_info(n_workers=-1)["workers"])

    def processing(self, i: int) -> int:
        """How many tasks the scheduler has given worker ``i`` that it has not finished."""
        from distributed import Client

        name = f"worker-{i}"

        def count(dask_scheduler) -> int:  # type: ignore[no-untyped-def]  # on the scheduler
            return sum(len(w.processing) for w in dask_scheduler.workers.values() if w.name == name)

        with Client(self.address, timeout=30) as client:
            return int(client.run_on_scheduler(count))

    def wait_for_workers(self, n: int, deadline: float | None = None) -> None:
        """Wait until the scheduler reports exactly ``n`` workers."""
        from distributed import Client

        deadline = deadline if deadline is not None else time.monotonic() + START_TIMEOUT
        with Client(self.address, timeout=30) as client:
            while len(client.scheduler_info(n_workers=-1)["workers"]) != n:
                for i, proc in enumerate(self.worker_procs):
                    if proc.returncode is None:
                        self._check_alive(proc, f"worker-{i}.log")
                if time.monotonic() > deadline:
                    raise RuntimeError(f"dask scheduler at {self.address}: not {n} workers")
                time.sleep(0.05)

    def kill_worker(self, i: int) -> None:
        """SIGKILL worker ``i`` whole (its nanny and its worker process), as a machine
        that is lost: nothing restarts it."""
        proc = self.worker_procs[i]
        _kill_group(proc)
        proc.wait(timeout=30)

    def close(self) -> None:
        """Kill every process of the cluster (process groups, SIGKILL) and close logs."""
        for proc in [*self.worker_procs, *([self.scheduler] if self.scheduler else [])]:
            _kill_group(proc)
        for proc in [*self.worker_procs, *([self.scheduler] if self.scheduler else [])]:
            try:
                proc.wait(timeout=30)
            except subprocess.TimeoutExpired:
                pass
        for log in self._logs:
            log.close()  # type: ignore[attr-defined]
        self._logs.clear()

    def __enter__(self) -> DaskCluster:
        try:
            return self.start()
        except BaseException:
            self.close()
            raise

    def __exit__(
        self,
        kind: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.close()


def _kill_group(proc: subprocess.Popen[bytes]) -> None:
    """SIGKILL the process group that ``proc`` leads (nothing if it is gone)."""
    try:
        os.killpg(proc.pid, signal.SIGKILL)
    except (ProcessLookupError, PermissionError):
        pass
