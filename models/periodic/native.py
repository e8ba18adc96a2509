"""CasADi functions as C shared libraries: generated, built by the system C compiler, cached.

The warm solve of a layout (:meth:`.compiled.Structure.warm`) is one CasADi function;
CasADi's virtual machine interprets it instruction by instruction.  The same function
generated as C (``casadi.CodeGenerator``), built by the system C compiler and loaded with
``casadi.external`` does the same arithmetic in the same order, several times faster.
Building costs seconds, so a library is built once per function and machine and kept on
disk.

Switch: the environment variable ``CENTRIPUSH_COMPILE`` (read at each decision):

- ``auto`` (the default): a structure that has served :data:`COMPILE_AFTER` warm solves
  in this process starts its build (the C source is written in the calling thread, a
  fraction of a second; the compiler runs as a background process) and keeps solving
  interpreted until the library is there (one already in the cache is then loaded
  without a build);
- ``1`` / ``on``: the first warm solve builds (or loads) the library and waits for it;
- ``0`` / ``off``: never (the interpreter only).

Cache: ``$CENTRIPUSH_CACHE``, else ``$XDG_CACHE_HOME/centripush``, else
``~/.cache/centripush``; one file per library, named by a SHA-256 of the function's
serialized form (``Function.serialize()``), the CasADi version, the compiler's
``--version`` line and the flags.  A library is built in a private temporary folder and
moved into place with ``os.replace``, so a process never loads a half-written one; a
lock file (created exclusively, stale after :data:`BUILD_TIMEOUT`) lets one process
build a library while the others (a study's workers) wait for it, interpreting.
Deleting the folder is safe whenever no build is under way.

Compiler: ``$CC``, else ``gcc``, else ``cc`` on the ``PATH`` (``shutil.which``); none,
a failed build or a library that does not load leaves the interpreter path (the
reason in :attr:`Build.error`).  Flags: :data:`FLAGS`.  ``-O1``: on these long
straight-line functions ``-O2``/``-O3`` builds take several times longer for no gain in
speed, and ``-O0`` code is barely faster than the interpreter.
``-fno-semantic-interposition`` and ``-finline-small-functions``: the generated helpers
(``fmax``, ``fabs``, ``sq``, called well over a thousand times per warm call) are
called directly or inlined instead of through the library's PLT: the same arithmetic
and results, in less time.
``-fno-math-errno``: the
orbit's validation grid evaluates sin and cos of the same angles (about 900 pairs per
call), which the compiler may then fuse into one ``sincos`` call (the same libm results;
errno is never read).  ``-ffp-contract=off``: no fused multiply-add, so every operation
rounds as in CasADi's virtual machine (the default contracts on targets with FMA).
``benchmarks/bench_periodic.py --api`` measures the build and the speed.
"""

from __future__ import annotations

import functools
import hashlib
import os
import shutil
import subprocess
import tempfile
import time
from pathlib import Path

import casadi as ca

__all__ = [
    "COMPILE_AFTER",
    "FLAGS",
    "Build",
    "cache_dir",
    "compile_mode",
    "compiler",
]

#: warm solves of one structure (in this process) after which ``auto`` starts a build
COMPILE_AFTER = 2000
#: the C compiler's flags (besides the source, ``-o`` and ``-lm``)
FLAGS = (
    "-O1",
    "-fno-semantic-interposition",
    "-finline-small-functions",
    "-fno-math-errno",
    "-ffp-contract=off",
    "-fPIC",
    "-shared",
)
#: seconds after which a build is abandoned (the interpreter stays)
BUILD_TIMEOUT = 900.0


def compile_mode() -> str:
    """``"off"``, ``"auto"`` or ``"on"`` from ``$CENTRIPUSH_COMPILE`` (unknown words: auto)."""
    word = os.environ.get("CENTRIPUSH_COMPILE", "auto").strip().lower()
    if word in ("0", "off", "no", "false"):
        return "off"
    if word in ("1", "on", "yes", "true"):
        return "on"
    return "auto"


def cache_dir() -> Path:
    """The folder of the compiled libraries (created on first use)."""
    given = os.environ.get("CENTRIPUSH_CACHE")
    if given:
        return Path(given)
    xdg = os.environ.get("XDG_CACHE_HOME")
    return (Path(xdg) if xdg else Path.home() / ".cache") / "centripush"


def compiler() -> str | None:
    """The C compiler's path: ``$CC``, ``gcc`` or ``cc`` (None when there is none)."""
    for name in (os.environ.get("CC", ""), "gcc", "cc"):
        if name:
            found = shutil.which(name)
            if found:
                return found
    return None


@functools.lru_cache(maxsize=8)
def _compiler_id(path: str) -> str:
    """The first line of ``path --version`` (part of a library's key)."""
    try:
        out = subprocess.run(
            [path, "--version"], capture_output=True, text=True, timeout=30, check=False
        )
    except (OSError, subprocess.SubprocessError):
        return path
    return f"{path} {out.stdout.splitlines()[0] if out.stdout else ''}"


def _key(fn: ca.Function, cc: str) -> str:
    text = "\n".join([ca.CasadiMeta.version(), _compiler_id(cc), " ".join(FLAGS), fn.serialize()])
    return hashlib.sha256(text.encode()).hexdigest()


class Build:
    """The shared library of ``fn``: found in the cache, or built by a compiler process.

    ``wait``: build in the foreground (return when done); otherwise the compiler runs
    in the background and :meth:`done` polls it.  :attr:`path` is the library once it
    is in the cache, :attr:`error` the reason when there will be none, :attr:`seconds`
    the build's wall time (0 when found in the cache).
    """

    def __init__(self, fn: ca.Function, wait: bool = False):
        self.name = fn.name()
        self.error: str | None = None
        self.path: Path | None = None
        self.seconds = 0.0
        self.cached = False
        self._proc: subprocess.Popen[bytes] | None = None
        self._tmp: Path | None = None
        self._t0 = time.perf_counter()
        self._pid = os.getpid()  # a forked child does not own the compiler process
        cc = compiler()
        if cc is None:
            self.error = "no C compiler found (CC, gcc, cc)"
            return
        folder = cache_dir()
        target = folder / f"{self.name}-{_key(fn, cc)[:32]}.so"
        self._target = target
        self._lock: Path | None = None
        self._elsewhere = False  # another process holds the lock and builds it
        if target.is_file():
            self.path, self.cached = target, True
            return
        try:
            folder.mkdir(parents=True, exist_ok=True)
            if not self._take_lock(folder / f".{target.stem}.lock"):
                self._elsewhere = True
                return
            self._tmp = Path(tempfile.mkdtemp(prefix=f".{self.name}-", dir=folder))
            gen = ca.CodeGenerator(f"{self.name}.c", {"with_header": False})
            gen.add(fn)
            gen.generate(f"{self._tmp}{os.sep}")
            with open(self._tmp / "build.log", "wb") as log:
                self._proc = subprocess.Popen(
                    [cc, *FLAGS, f"{self.name}.c", "-o", "lib.so", "-lm"],
                    cwd=self._tmp,
                    stdout=log,
                    stderr=subprocess.STDOUT,
                    stdin=subprocess.DEVNULL,
                )
        except (OSError, RuntimeError, subprocess.SubprocessError) as exc:
            self._fail(f"cannot start the build in {folder}: {exc}")
            return
        if wait:
            self.wait()

    def _take_lock(self, lock: Path) -> bool:
        """Claim the build of this library among processes (a lock file created
        exclusively; one older than :data:`BUILD_TIMEOUT` is stale and taken over)."""
        for _ in range(2):
            try:
                os.close(os.open(lock, os.O_CREAT | os.O_EXCL | os.O_WRONLY))
            except FileExistsError:
                try:
                    age = time.time() - lock.stat().st_mtime
                except FileNotFoundError:
                    continue  # released meanwhile: try again
                if age < BUILD_TIMEOUT:
                    return False
                lock.unlink(missing_ok=True)
                continue
            self._lock = lock
            return True
        return False

    def wait(self) -> Build:
        """Block until the build has finished (at most :data:`BUILD_TIMEOUT` s in all)."""
        while self._elsewhere and not self.done():
            time.sleep(0.2)
        if self._proc is not None:
            left = BUILD_TIMEOUT - (time.perf_counter() - self._t0)
            try:
                self._proc.wait(timeout=max(left, 0.0))
            except subprocess.TimeoutExpired:
                pass
        self.done()
        return self

    def done(self) -> bool:
        """Has the build finished (successfully or not)?  Cheap: one ``waitpid``."""
        if self._elsewhere:  # built by another process: done when its library is there
            if self._target.is_file():
                self.path, self.cached, self._elsewhere = self._target, True, False
            elif not (self._target.parent / f".{self._target.stem}.lock").exists():
                self._elsewhere = False
                self.error = "the build in another process left no library"
            elif time.perf_counter() - self._t0 > BUILD_TIMEOUT:
                self._elsewhere = False
                self.error = f"the build in another process took over {BUILD_TIMEOUT:.0f} s"
            return not self._elsewhere
        proc = self._proc
        if proc is None:
            return True
        if os.getpid() != self._pid:  # forked while building: the parent's files, hands off
            self._proc, self._tmp, self._lock = None, None, None
            self.error = "the build belongs to the process that started it"
            return True
        if proc.poll() is None:
            if time.perf_counter() - self._t0 < BUILD_TIMEOUT:
                return False
            proc.kill()
            proc.wait()
            self._fail(f"the build took longer than {BUILD_TIMEOUT:.0f} s")
            return True
        self._proc = None
        self.seconds = time.perf_counter() - self._t0
        assert self._tmp is not None
        if proc.returncode != 0:
            log = (self._tmp / "build.log").read_text(errors="replace").strip()
            last = log.splitlines()[-1] if log else ""
            self._fail(f"the C compiler failed (exit {proc.returncode}): {last}")
            return True
        try:
            os.replace(self._tmp / "lib.so", self._target)  # atomic: whole or absent
        except OSError as exc:
            self._fail(f"cannot move the library into the cache: {exc}")
            return True
        self.path = self._target
        self._clean()
        return True

    def load(self) -> ca.Function | None:
        """The library's function (``casadi.external``), or None (reason in :attr:`error`)."""
        if self.path is None:
            return None
        try:
            return ca.external(self.name, str(self.path))
        except RuntimeError as exc:
            self.error = f"cannot load {self.path}: {exc}".splitlines()[0]
            self.path = None
            return None

    def _fail(self, reason: str) -> None:
        self.error = reason
        self._proc = None
        self._clean()

    def _clean(self) -> None:
        if self._tmp is not None:
            shutil.rmtree(self._tmp, ignore_errors=True)
            self._tmp = None
        if self._lock is not None:
            self._lock.unlink(missing_ok=True)
            self._lock = None
