"""The output-folder lock without ``fcntl`` (Windows: ``msvcrt.locking`` of one byte of the
pid file), run here with ``sys.platform`` set to ``win32`` and an ``msvcrt`` stand-in
that locks the same byte range with POSIX record locks (``fcntl.lockf``), which, like
``msvcrt.locking``, are held per process."""

from __future__ import annotations

import subprocess
import sys
import textwrap
from pathlib import Path

#: imports centripush.design.output as it would load on Windows, then runs ``body``
_PRELUDE = textwrap.dedent(
    """
    import errno, fcntl, os, sys, types
    fake = types.ModuleType("msvcrt")
    fake.LK_NBLCK = 2
    def locking(fd, mode, n):
        try:
            fcntl.lockf(fd, fcntl.LOCK_EX | fcntl.LOCK_NB, n, 0, os.SEEK_CUR)
        except OSError as exc:
            raise OSError(errno.EACCES, "locked") from exc
    fake.locking = locking
    sys.modules["msvcrt"] = fake
    os.O_NOINHERIT = 0
    sys.platform = "win32"
    from centripush.design import output
    assert "fcntl" not in vars(output), "the Windows branch imports no fcntl"
    """
)


def _python(body: str, *args: str) -> subprocess.Popen[str]:
    code = _PRELUDE + textwrap.dedent(body)
    return subprocess.Popen(
        [sys.executable, "-c", code, *args],
        stdin=subprocess.PIPE,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )


def test_a_folder_claimed_on_windows_is_refused_to_a_second_run(tmp_path: Path) -> None:
    out = tmp_path / "out"
    holder = _python(
        """
        p = output.claim_out_dir(sys.argv[1])
        print("held", flush=True)
        sys.stdin.readline()
        output.release_out_dirs()
        print("released", os.path.exists(sys.argv[1]), flush=True)
        """,
        str(out),
    )
    assert holder.stdout is not None and holder.stdin is not None
    assert holder.stdout.readline().strip() == "held", holder.stderr.read() if holder.stderr else ""
    pid = (out / ".centripush.lock").read_text().strip()
    assert pid == str(holder.pid)

    second = _python(
        """
        try:
            output.claim_out_dir(sys.argv[1])
        except output.OutputError as exc:
            print("refused:", exc)
        else:
            print("claimed")
        """,
        str(out),
    )
    said, err = second.communicate(timeout=60)
    assert said.startswith("refused:"), err
    assert f"in use by another centripush run (pid {holder.pid})" in said

    said, err = holder.communicate("\n", timeout=60)
    assert said.strip() == "released False", err  # the lock file gone, the empty folder too
