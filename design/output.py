"""Shared helpers of the command layer: JSON on stdout, atomic file writes, progress."""

from __future__ import annotations

import json
import math
import os
import sys
import tempfile
import time
from collections.abc import Iterator, Mapping
from contextlib import contextmanager
from pathlib import Path
from typing import Any, TextIO

__all__ = [
    "OutputError",
    "Progress",
    "atomic_dir",
    "atomic_write",
    "check_out_dir",
    "json_text",
    "jsonable",
    "print_json",
    "progress",
    "say_written",
]


class OutputError(ValueError):
    """An output folder that cannot be used: ``DIR: --out: REASON`` (exit 2)."""

    def __init__(self, path: str | Path, reason: str) -> None:
        super().__init__(f"{path}: --out: {reason}")
        self.path = str(path)
        self.reason = reason


def check_out_dir(path: str | Path) -> Path:
    """Check, before any work, that ``path`` is a directory that exists or can be created
    and that a file can be written into it; raises :class:`OutputError`.

    Creates nothing: the nearest existing ancestor must be a writable directory (and
    every existing component a directory), else the reason names what is in the way.
    """
    p = Path(path)
    if str(path) == "":
        raise OutputError(path, "empty path")
    if p.exists():
        if not p.is_dir():
            raise OutputError(path, "exists and is not a directory")
        if not os.access(p, os.W_OK | os.X_OK):
            raise OutputError(path, "directory is not writable")
        return p
    parent = p.absolute().parent
    while not parent.exists():
        if parent.is_symlink():  # a dangling link
            raise OutputError(path, f"{parent} is a broken symbolic link")
        parent = parent.parent
    if not parent.is_dir():
        raise OutputError(path, f"{parent} is not a directory")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise OutputError(path, f"cannot create it: {parent} is not writable")
    return p


@contextmanager
def atomic_dir(path: str | Path, marker: str | None = None) -> Iterator[Path]:
    """Build a folder's content in a temporary sibling, then move it into ``path``.

    Yields the temporary folder to write into; nothing in ``path`` changes until the
    block has finished.  If ``path`` does not exist, the temporary folder is renamed
    onto it (atomic).  If it exists (it may hold other files: ``--out .``), each
    top-level entry written is moved in by a rename (an entry of the same name is
    replaced), with ``marker`` — the file that says "this folder is complete", e.g.
    ``result.json`` — deleted first and moved in last: whenever ``marker`` is present,
    every other entry belongs to the same run.  On failure or interruption inside the
    block the temporary folder is removed and ``path`` is untouched.
    """
    import shutil

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(dir=path.parent, prefix=f".{path.name}.", suffix=".partial"))
    try:
        os.chmod(tmp, 0o777 & ~_umask())
        yield tmp
        if not path.exists():
            os.replace(tmp, path)
            return
        names = sorted(e.name for e in tmp.iterdir())
        if marker is not None:
            (path / marker).unlink(missing_ok=True)
            names = [n for n in names if n != marker] + (
                [marker] if (tmp / marker).exists() else []
            )
        for name in names:
            target = path / name
            if target.is_dir() and not target.is_symlink():
                aside = Path(tempfile.mkdtemp(dir=path, prefix=f".{name}.", suffix=".old"))
                os.rmdir(aside)
                os.replace(target, aside)
                os.replace(tmp / name, target)
                shutil.rmtree(aside, ignore_errors=True)
            else:
                os.replace(tmp / name, target)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def _umask() -> int:
    umask = os.umask(0)
    os.umask(umask)
    return umask


def jsonable(value: Any) -> Any:
    """Plain JSON types: numpy scalars to float/int, non-finite floats to None."""
    if isinstance(value, Mapping):
        return {str(k): jsonable(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [jsonable(v) for v in value]
    if isinstance(value, bool) or value is None or isinstance(value, str):
        return value
    if isinstance(value, int):
        return value
    if hasattr(value, "item") and callable(value.item):  # numpy scalar or 0-d array
        return jsonable(value.item())
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    raise TypeError(f"not JSON-serialisable: {type(value).__name__}")


def json_text(obj: Mapping[str, Any]) -> str:
    """The text of one JSON object as every command writes it: indented, ``null`` for NaN/inf."""
    return json.dumps(jsonable(obj), indent=2, allow_nan=False) + "\n"


def print_json(obj: Mapping[str, Any], stream: TextIO | None = None) -> None:
    """Write one JSON object to stdout (the ``--json`` contract of ``docs/json.md``)."""
    (stream or sys.stdout).write(json_text(obj))


def _file_mode(path: Path) -> int:
    """The mode a new file gets from ``open`` (0666 minus the umask), or the existing one."""
    try:
        return path.stat().st_mode & 0o777
    except FileNotFoundError:
        return 0o666 & ~_umask()


def atomic_write(path: str | Path, data: str | bytes) -> Path:
    """Write ``data`` to ``path`` through a temporary file and a rename: never half-way."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        os.chmod(tmp, _file_mode(path))  # mkstemp makes 0600; a report must be readable
        with os.fdopen(fd, "wb") as fh:
            fh.write(data.encode("utf-8") if isinstance(data, str) else data)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
    return path


class Progress:
    """A one-line progress bar with ETA on stderr, shown only after ``delay`` seconds.

    Silent when stderr is not a terminal unless ``force``; never writes to stdout.
    """

    def __init__(self, total: float, label: str, delay: float = 2.0, force: bool = False):
        self.total = max(float(total), 1e-300)
        self.label = label
        self.delay = delay
        self.start = time.perf_counter()
        self.enabled = force or sys.stderr.isatty()
        self._shown = False
        self._last = 0.0

    def update(self, done: float) -> None:
        now = time.perf_counter()
        elapsed = now - self.start
        if not self.enabled or elapsed < self.delay or now - self._last < 0.2:
            return
        self._last = now
        if done > self.total:  # the work outgrew its estimate (an extended run)
            self.total = 2.0 * done
        frac = min(max(done / self.total, 0.0), 1.0)
        eta = elapsed * (1.0 - frac) / frac if frac > 0 else math.inf
        bar = "#" * int(30 * frac)
        eta_text = f"{eta:5.1f}s" if math.isfinite(eta) else "  ?  "
        sys.stderr.write(f"\r{self.label} [{bar:<30}] {100 * frac:5.1f}% ETA {eta_text}")
        sys.stderr.flush()
        self._shown = True

    def close(self) -> None:
        if self._shown:
            sys.stderr.write("\n")
            sys.stderr.flush()


@contextmanager
def progress(total: float, label: str, **kw: Any) -> Iterator[Progress]:
    bar = Progress(total, label, **kw)
    try:
        yield bar
    finally:
        bar.close()


def file_size(n_bytes: int) -> str:
    """A file size as a person reads it: ``812 B``, ``4.1 kB``, ``33.2 MB``."""
    for unit, size in (("GB", 1e9), ("MB", 1e6), ("kB", 1e3)):
        if n_bytes >= size:
            return f"{n_bytes / size:.3g} {unit}"
    return f"{n_bytes} B"


def say_written(paths: list[Path]) -> None:
    """Tell (on stderr, so ``--json`` stays one object on stdout) which files a command
    wrote and how large they are: a 33 MB time series should not arrive unannounced."""
    shown = ", ".join(f"{p} ({file_size(p.stat().st_size)})" for p in paths)
    sys.stderr.write(f"centripush: wrote {shown}\n")
