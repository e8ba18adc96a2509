"""Running a study: serial, on a local process pool or on Dask, one code path.

:func:`run_study` computes the tasks (warm groups) of the plan that are not yet in
``DIR/points.jsonl``, stores each as it finishes (:class:`~.store.PointStore`) and then
writes ``DIR/results.csv`` in plan order.  ``workers = 1`` runs in this process;
otherwise a ``concurrent.futures.ProcessPoolExecutor`` or, with ``scheduler``, Dask's
``concurrent.futures`` executor runs the same submit / as-completed loop over the same
pure task function, so every executor gives the same table.
"""

from __future__ import annotations

import concurrent.futures as cf
import ctypes
import logging
import os
import signal
import sys
import threading
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

from centripush.design.input.study_file import Study
from centripush.design.output import atomic_write, held_out_dirs, holding_out_dir
from centripush.design.study.evaluate import STATUSES, evaluate_group
from centripush.design.study.plan import Point, groups_of, points_of
from centripush.design.study.status import StudyStatus
from centripush.design.study.store import PointStore
from centripush.design.study.table import RESULTS_FILE, results_csv
from centripush.models import display
from centripush.models.parameters import whole_argument

if TYPE_CHECKING:
    import matplotlib.figure

__all__ = ["RunSummary", "StudyStatus", "run_study"]


@dataclass(frozen=True)
class RunSummary:
    """What one :func:`run_study` call did."""

    out_dir: Path
    results: Path  # results.csv
    records: list[dict[str, Any]]  # every point, plan order
    computed: int  # points computed in this call
    skipped: int  # points found finished in the folder
    counts: dict[str, int]  # points per status
    wall_time: float  # s, of this call
    study: Study | None = field(default=None, repr=False, compare=False)  # what was run

    @property
    def status(self) -> StudyStatus:
        """``ok`` when every point is ok, else ``failures``."""
        failed = sum(n for word, n in self.counts.items() if word != "ok")
        return StudyStatus.FAILURES if failed else StudyStatus.OK

    @property
    def ok(self) -> bool:
        """Is every point ok?"""
        return self.status.ok

    @property
    def message(self) -> str:
        """The status's message with the failed points per status."""
        failed = ", ".join(f"{n} {w}" for w, n in self.counts.items() if n and w != "ok")
        return self.status.message + (f": {failed}" if failed else "")

    def to_dict(self, report: Path | None = None) -> dict[str, Any]:
        """The ``study --json`` object (docs/json.md); ``report``: the written report."""
        return {
            "status": self.status.value,
            "message": self.message,
            "results": str(self.results),
            "report": None if report is None else str(report),
            "points": len(self.records),
            "computed": self.computed,
            "skipped": self.skipped,
            "counts": dict(self.counts),
            "wall_time": self.wall_time,
        }

    def _rows(self) -> list[display.Row]:
        rows: list[display.Row] = [
            ("points", len(self.records), "count"),
            ("computed", self.computed, "count"),
            ("already done", self.skipped, "count"),
        ]
        rows += [(f"status {w}", n, "count") for w, n in self.counts.items() if n]
        return [*rows, ("wall time", self.wall_time, "time"), ("table", str(self.results), "text")]

    def __repr__(self) -> str:
        rows: list[display.Row] = [
            ("points", len(self.records), "count"),
            ("ok", self.counts.get("ok", 0), "count"),
            ("wall time", self.wall_time, "time"),
        ]
        return display.repr_line("RunSummary", self.status, rows)

    def _repr_html_(self) -> str:
        return display.html_table(
            f"Study in {self.out_dir}", self.status, self.message, self._rows(), self.ok
        )

    def plot(self) -> matplotlib.figure.Figure:
        """The study's first figure (a new Figure): the map, the curves or the scatter the
        study report opens with (``design.reporting.study_report.study_figures``).  Raises
        ``ValueError`` when the study has no figure (no study, or no plottable point)."""
        if self.study is None:
            raise ValueError("plot: this summary does not hold its study")
        # the report's figure code loads matplotlib: only when a figure is asked for
        from centripush.design.reporting.study_report import study_figures

        figures = study_figures(self.study, self.records)
        if not figures:
            raise ValueError(f"plot: study {self.study.name} has no figure to show")
        return figures[0].fig


#: s, how often a pool worker checks that the study that started it is still alive
PARENT_POLL = 0.5


def _end_with_parent(parent: int) -> None:
    """Initializer of the study's pool workers: they end with the study process.

    A worker forked by the pool shares nothing it needs with the study's output folder:
    it closes its copies of the folder locks (the lock belongs to the run).  On Linux it
    asks the kernel for SIGKILL when its parent dies (``prctl(PR_SET_PDEATHSIG)``: the
    workers are forked by the thread that runs :func:`run_study`, which outlives them);
    everywhere a daemon thread polls ``os.getppid()`` every :data:`PARENT_POLL` s and
    ends the worker once the study is gone (killed with SIGKILL, its workers would
    otherwise live on, reparented, holding their memory).
    """
    for fd in held_out_dirs():
        try:
            os.close(fd)
        except OSError:
            pass
    if sys.platform.startswith("linux"):
        try:
            libc = ctypes.CDLL(None, use_errno=True)
            libc.prctl(1, signal.SIGKILL, 0, 0, 0)  # PR_SET_PDEATHSIG = 1
        except (OSError, AttributeError):
            pass

    def watch() -> None:
        while os.getppid() == parent:
            time.sleep(PARENT_POLL)
        os._exit(1)

    if os.getppid() != parent:  # the study died before this worker started
        os._exit(1)
    threading.Thread(target=watch, name="centripush-parent-watch", daemon=True).start()


def _dask_executor(
    scheduler: str, workers: int | None
) -> tuple[cf.Executor, Callable[[], None], tuple[type[BaseException], ...]]:
    """A ``concurrent.futures`` executor on a Dask cluster, how to shut it down, and the
    error of a task the cluster gave up on because its workers died.

    ``scheduler`` is a scheduler address (``tcp://host:8786``) or ``"local"`` for a local
    cluster of ``workers`` single-threaded worker processes.  When a worker dies, the
    scheduler runs its tasks again on the others (those it was running, and those whose
    results it held that the client had not fetched yet); a task that was running on
    ``distributed.scheduler.allowed-failures`` + 1 workers that died (default 3 + 1)
    ends with ``KilledWorker`` instead of running again (:func:`_killed_records`).
    """
    from distributed import Client, KilledWorker, LocalCluster  # optional: the dask extra

    if scheduler == "local":
        cluster = LocalCluster(
            n_workers=workers or os.cpu_count() or 1,
            threads_per_worker=1,
            processes=True,
            dashboard_address=":0",  # any free port: the machine may run other clusters
            silence_logs=logging.ERROR,
        )
        client = Client(cluster)

        def close() -> None:
            client.close()
            cluster.close()

    else:
        client = Client(scheduler)

        def close() -> None:
            client.close()

    return client.get_executor(pure=False), close, (KilledWorker,)


def _killed_records(group: Sequence[Point], exc: BaseException) -> list[dict[str, Any]]:
    """The records of a group whose Dask task killed every worker that ran it: failed
    rows (``solver_failure``), stored like any failed point, so the study ends with every
    row instead of running the task on one worker after another."""
    message = f"its Dask task killed every worker that ran it: {type(exc).__name__}: {exc}"
    return [
        {
            "index": p.index,
            "values": dict(p.values),
            "outputs": None,
            "status": "solver_failure",
            "message": message.replace("\n", " "),
            "wall_time": 0.0,
        }
        for p in group
    ]


def run_study(
    study: Study,
    out_dir: str | Path,
    *,
    workers: int | None = None,
    scheduler: str | None = None,
    on_progress: Callable[[int, int], None] | None = None,
) -> RunSummary:
    """Run the points of ``study`` not yet in ``out_dir``, then write ``results.csv``.

    ``workers``: 1 runs in this process; otherwise a local ``ProcessPoolExecutor`` of
    ``workers`` processes (default: the CPU count).  ``scheduler``: a Dask scheduler
    address, or ``"local"`` for a local Dask cluster of ``workers`` processes: the same
    submit / as-completed loop runs on Dask's ``concurrent.futures`` executor.
    ``on_progress(done, total)`` is called after every finished point.  The folder is
    claimed for the run (:func:`~centripush.design.output.holding_out_dir`): a second
    run into it is refused.
    """
    if not isinstance(study, Study):
        raise TypeError(
            f"study: must be a Study (centripush.load_study reads one), got {type(study).__name__}"
        )
    if workers is not None:
        workers = whole_argument("workers", workers, 1)
    with holding_out_dir(out_dir):
        return _run_study(study, out_dir, workers, scheduler, on_progress)


def _run_study(
    study: Study,
    out_dir: str | Path,
    workers: int | None,
    scheduler: str | None,
    on_progress: Callable[[int, int], None] | None,
) -> RunSummary:
    start = time.perf_counter()
    points = points_of(study)
    store = PointStore(out_dir, study)
    # a group with a missing point is solved whole (its warm chain is fixed); only the
    # missing points are stored
    todo = [g for g in groups_of(study) if any(p.index not in store.done for p in g)]
    total = sum(p.index not in store.done for g in todo for p in g)
    skipped = len(points) - total
    done = 0

    def finish(records: list[dict[str, Any]]) -> None:
        nonlocal done
        new = [r for r in records if int(r["index"]) not in store.done]
        store.append(new)
        done += len(new)
        if on_progress:
            on_progress(done, total)

    try:
        if on_progress:
            on_progress(0, total)
        if todo and scheduler is None and workers == 1:
            for group in todo:
                finish(evaluate_group(study.base, group))
        elif todo:
            close: Callable[[], None]
            killed: tuple[type[BaseException], ...] = ()  # Dask gave up on a task
            if scheduler is not None:
                executor, close, killed = _dask_executor(scheduler, workers)
            else:
                executor = cf.ProcessPoolExecutor(
                    max_workers=workers, initializer=_end_with_parent, initargs=(os.getpid(),)
                )
                close = executor.shutdown
            try:
                futures = {executor.submit(evaluate_group, study.base, g): g for g in todo}
                for fut in cf.as_completed(futures):
                    try:
                        records = fut.result()
                    except killed as exc:
                        records = _killed_records(futures[fut], exc)
                    finish(records)
            finally:
                close()
    finally:
        store.close()
    records = [store.done[p.index] for p in points]
    results = atomic_write(Path(out_dir) / RESULTS_FILE, results_csv(study, records))
    counts = {s: 0 for s in STATUSES}
    for r in records:
        counts[r["status"]] = counts.get(r["status"], 0) + 1
    return RunSummary(
        Path(out_dir),
        results,
        records,
        total,
        skipped,
        counts,
        time.perf_counter() - start,
        study,
    )
