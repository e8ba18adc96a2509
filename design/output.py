"""Shared helpers of the command layer: JSON on stdout, output folders, atomic writes,
progress.

Output folders (docs/json.md, "Output folders"): every writer into a folder — each
command's ``--out``, :func:`atomic_dir`, a study's point store — first *claims* it
(:func:`claim_out_dir`, :func:`holding_out_dir`): the folder is checked
(:func:`check_out_dir`), created, and locked by an exclusive ``flock`` on the folder
itself (on Windows, which has neither ``flock`` nor folder descriptors, ``msvcrt.locking``
of a byte of :data:`LOCK_FILE`), held until the run ends (the kernel drops it when the
process dies, even on SIGKILL).  A second run into a claimed folder is refused at once with
:class:`OutputError` naming the holder's pid (kept in :data:`LOCK_FILE` while the claim
is held).  Claims are re-entrant within a process.  No link inside a claimed folder is
followed: files are replaced by a rename (which replaces a link, never its target) or
opened with ``O_NOFOLLOW`` (:func:`open_in_out_dir`), and a link where a folder entry is
to be written is refused.  Temporary entries left by a killed run (``.NAME.*.partial``,
``.NAME.*.tmp``, ``.NAME.*.old``) are removed when the folder is next claimed.
"""

from __future__ import annotations

import errno
import json
import math
import os
import re
import shutil
import sys
import tempfile
import time
from collections.abc import Iterator, Mapping
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any, TextIO

if sys.platform == "win32":  # no flock and no folder descriptors: the pid file is locked
    import msvcrt
else:
    import fcntl

__all__ = [
    "LOCK_FILE",
    "OutputError",
    "Progress",
    "atomic_dir",
    "atomic_write",
    "check_out_dir",
    "claim_out_dir",
    "held_out_dirs",
    "holding_out_dir",
    "json_text",
    "jsonable",
    "open_in_out_dir",
    "print_json",
    "progress",
    "release_out_dirs",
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
    """Build a folder's content in a temporary folder, then move it into ``path``.

    Claims ``path`` (:func:`holding_out_dir`) and yields a temporary folder inside it
    (``.NAME.XXXXXXXX.partial``) to write into; nothing else in ``path`` changes until
    the block has finished.  Then each top-level entry written is moved in by a rename
    (an entry of the same name is replaced; ``path`` may hold other files: ``--out .``),
    with ``marker`` — the file that says "this folder is complete", e.g. ``result.json``
    — deleted first and moved in last: whenever ``marker`` is present, every other entry
    belongs to the same run.  On failure or interruption inside the block the temporary
    folder is removed and ``path`` is untouched (a folder created for the block is
    removed again); after a kill it is removed when ``path`` is next claimed.  A
    symbolic link where an entry is to go is refused (:class:`OutputError`), never
    followed.
    """
    path = Path(path)
    with holding_out_dir(path):
        label = path.absolute().name or "out"  # "--out .": the folder's own name
        tmp = Path(tempfile.mkdtemp(dir=path, prefix=f".{label}.", suffix=".partial"))
        try:
            os.chmod(tmp, 0o777 & ~_umask())
            yield tmp
            names = sorted(e.name for e in tmp.iterdir())
            for name in names:
                if (path / name).is_symlink():
                    raise OutputError(path, f"{path / name} is a symbolic link: {_NO_LINKS}")
            if marker is not None:
                (path / marker).unlink(missing_ok=True)
                names = [n for n in names if n != marker] + (
                    [marker] if (tmp / marker).exists() else []
                )
            for name in names:
                target = path / name
                if target.is_dir():
                    aside = Path(tempfile.mkdtemp(dir=path, prefix=f".{name}.", suffix=".old"))
                    os.rmdir(aside)
                    os.replace(target, aside)
                    os.replace(tmp / name, target)
                    shutil.rmtree(aside, ignore_errors=True)
                else:
                    os.replace(tmp / name, target)
        finally:
            shutil.rmtree(tmp, ignore_errors=True)


#: the file of a claimed output folder that names the holder's pid (removed on release)
LOCK_FILE = ".centripush.lock"

_NO_LINKS = "centripush follows no link inside an output folder; remove it"

#: the temporary entries of an interrupted write: mkstemp/mkdtemp names (8 random
#: characters) with the suffixes used here and by the commands
_STALE = re.compile(r"^\..+\.[a-z0-9_]{8}\.(partial|tmp|old)$")


@dataclass
class _Claim:
    fd: int  # the folder, opened and flock-ed
    count: int  # re-entrant holds in this process
    created: bool  # this claim created the folder (removed again if left empty)
    path: Path


#: ``O_NOFOLLOW`` where the system has one (Windows' ``os.open`` has no such flag)
_NOFOLLOW = getattr(os, "O_NOFOLLOW", 0)
#: the byte of the pid file locked on Windows: far past the pid, so others can read it
_WINDOWS_LOCK_OFFSET = 1 << 20
#: the errors of a lock another process holds
_HELD = (errno.EWOULDBLOCK, errno.EAGAIN, errno.EACCES)

#: claims held by this process, by the folder's real path
_CLAIMS: dict[str, _Claim] = {}
#: claims made by :func:`claim_out_dir`, held until :func:`release_out_dirs`
_RUN_CLAIMS: list[str] = []


def _holder(path: Path) -> str:
    """Who holds ``path``: "pid N" from its :data:`LOCK_FILE`, or "pid unknown"."""
    try:
        fd = os.open(path / LOCK_FILE, os.O_RDONLY | _NOFOLLOW)
    except OSError:
        return "pid unknown"
    try:
        text = os.read(fd, 64).decode("ascii", "replace").strip()
    finally:
        os.close(fd)
    return f"pid {text}" if text.isdigit() else "pid unknown"


def _clean_stale(path: Path) -> None:
    """Remove what a killed run left: temporary entries in ``path`` and the
    ``.NAME.*.partial`` / ``.tmp`` folders an older write left beside it."""
    places = [(path, _STALE), (path.absolute().parent, None)]
    for where, pattern in places:
        if pattern is None:
            name = re.escape(path.absolute().name)
            pattern = re.compile(rf"^\.{name}\.[a-z0-9_]{{8}}\.(partial|tmp)$")
        try:
            entries = list(os.scandir(where))
        except OSError:
            continue
        for entry in entries:
            if not pattern.match(entry.name):
                continue
            if entry.is_dir(follow_symlinks=False):
                shutil.rmtree(entry.path, ignore_errors=True)
            elif where == path:
                Path(entry.path).unlink(missing_ok=True)


def _acquire(path: str | Path) -> Path:
    p = check_out_dir(path)
    created = not os.path.lexists(p)
    p.mkdir(parents=True, exist_ok=True)
    key = os.path.realpath(p)
    held = _CLAIMS.get(key)
    if held is not None:
        held.count += 1
        return p
    try:
        fd = _lock_folder(p)
    except OSError as exc:
        if exc.errno not in _HELD:
            raise OutputError(path, f"cannot lock it: {exc.strerror or exc}") from None
        raise OutputError(
            path,
            f"in use by another centripush run ({_holder(p)}); one run at a time writes "
            "into a folder: wait for it to end or choose another --out",
        ) from None
    try:
        _write_pid(p, fd)
        _clean_stale(p)
    except BaseException:
        os.close(fd)
        raise
    _CLAIMS[key] = _Claim(fd, 1, created, p)
    return p


def _lock_folder(p: Path) -> int:
    """A descriptor that holds the exclusive lock of folder ``p`` until it is closed:
    ``flock`` on the folder itself, on Windows ``msvcrt.locking`` of one byte of its
    :data:`LOCK_FILE`.  Raises ``OSError`` (``errno`` in :data:`_HELD`) when another
    process holds it."""
    if sys.platform == "win32":
        fd = os.open(p / LOCK_FILE, os.O_RDWR | os.O_CREAT | os.O_NOINHERIT)
        try:
            os.lseek(fd, _WINDOWS_LOCK_OFFSET, os.SEEK_SET)
            msvcrt.locking(fd, msvcrt.LK_NBLCK, 1)
        except OSError:
            os.close(fd)
            raise
        return fd
    fd = os.open(p, os.O_RDONLY | os.O_DIRECTORY | os.O_CLOEXEC)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError:
        os.close(fd)
        raise
    return fd


def _write_pid(p: Path, lock_fd: int) -> None:
    """The holder's pid into :data:`LOCK_FILE` (on Windows through the locked
    descriptor, which holds that file open)."""
    text = f"{os.getpid()}\n".encode("ascii")
    if sys.platform == "win32":
        os.lseek(lock_fd, 0, os.SEEK_SET)
        os.write(lock_fd, text)
        return
    pid = open_in_out_dir(p / LOCK_FILE, os.O_WRONLY | os.O_CREAT | os.O_TRUNC)
    with os.fdopen(pid, "wb") as fh:
        fh.write(text)


def _release(path: str | Path) -> None:
    key = os.path.realpath(path)
    held = _CLAIMS.get(key)
    if held is None:
        return
    held.count -= 1
    if held.count > 0:
        return
    del _CLAIMS[key]
    if sys.platform == "win32":
        os.close(held.fd)  # drops the lock; an open file cannot be removed there
    try:
        (held.path / LOCK_FILE).unlink(missing_ok=True)
        if held.created:
            try:
                held.path.rmdir()  # only if the run left it empty
            except OSError:
                pass
    finally:
        if sys.platform != "win32":
            os.close(held.fd)  # drops the lock


def claim_out_dir(path: str | Path) -> Path:
    """Claim the output folder ``path`` for the rest of this run (module docstring).

    Checks it (:func:`check_out_dir`), creates it and locks it; raises
    :class:`OutputError` (exit 2) when it cannot be used or another run holds it.
    The claim lasts until :func:`release_out_dirs` (the command line calls it when the
    command ends) or the process ends.  Returns ``Path(path)``.
    """
    p = _acquire(path)
    _RUN_CLAIMS.append(os.path.realpath(p))
    return p


def release_out_dirs() -> None:
    """Release every claim of :func:`claim_out_dir` (a folder left empty is removed)."""
    while _RUN_CLAIMS:
        _release(_RUN_CLAIMS.pop())


@contextmanager
def holding_out_dir(path: str | Path) -> Iterator[Path]:
    """Claim ``path`` for the block (:func:`claim_out_dir`'s checks and lock; re-entrant)."""
    p = _acquire(path)
    try:
        yield p
    finally:
        _release(p)


def held_out_dirs() -> list[int]:
    """The descriptors of the folders this process has claimed (a forked worker closes
    its copies: the lock belongs to the run, not to its workers)."""
    return [c.fd for c in _CLAIMS.values()]


def open_in_out_dir(path: str | Path, flags: int, mode: int = 0o666) -> int:
    """``os.open`` of a file inside an output folder without following a link there:
    a symbolic link at ``path`` raises :class:`OutputError` (exit 2)."""
    try:
        return os.open(path, flags | _NOFOLLOW | getattr(os, "O_CLOEXEC", 0), mode)
    except OSError as exc:
        if exc.errno == errno.ELOOP or os.path.islink(path):
            where = Path(path).parent
            raise OutputError(where, f"{path} is a symbolic link: {_NO_LINKS}") from None
        raise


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
