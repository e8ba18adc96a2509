"""What the subcommands share: reading a case file (telling a study file apart), a
command's requirements, and the elapsed-time progress line of the long commands.

A case file given where a study is expected (and the reverse) is an input error that
says so (``FILE: (file): this is a case file, not a study ...``), not the first unknown
key of the other format.
"""

from __future__ import annotations

import sys
import threading
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from centripush.design.input.case import CaseError, load_case
from centripush.design.input.files import read_toml
from centripush.design.input.planar_case import load_any_case
from centripush.design.output import Progress
from centripush.models.parameters import Case
from centripush.models.planar import PlanarCase

__all__ = [
    "Elapsed",
    "elapsed",
    "file_kind",
    "read_any_case",
    "read_case",
    "require",
]

#: top-level keys that only a study file has / tables that only a case file has
_STUDY_ONLY = frozenset({"compute", "vary", "sampling", "set", "outputs", "critical_stiffness"})
_CASE_ONLY = frozenset({"platform", "actuator", "manipulator", "object"})


def file_kind(path: str | Path) -> str | None:
    """ "case", "study" or None (unreadable, not TOML, or neither) from the top-level keys.

    The file is read through the input boundary (:func:`~centripush.design.input.files.read_toml`:
    size, encoding, syntax and nesting depth checked); any failure there gives None.
    """
    try:
        data = read_toml(path, CaseError)
    except CaseError:
        return None
    keys = set(data)
    if keys & _STUDY_ONLY and not keys & _CASE_ONLY:
        return "study"
    if keys & _CASE_ONLY:
        return "case"
    return None


def _not_a_study(path: str | Path, error: CaseError) -> CaseError:
    """The error to raise when a case file failed to load: say so if it is a study."""
    if file_kind(path) == "study":
        return CaseError(
            path, "(file)", "this is a study file, not a case; run `centripush study` on it"
        )
    return error


def read_case(path: str | Path) -> Case:
    """:func:`~centripush.design.input.case.load_case`, telling a study file apart."""
    try:
        return load_case(path)
    except CaseError as exc:
        raise _not_a_study(path, exc) from None


def read_any_case(path: str | Path, *, any_speed: bool = False) -> Case | PlanarCase:
    """:func:`read_case` for the commands that also take a planar case (docs/model.md §12);
    ``any_speed``: accept a speed past lift-off (``limits``)."""
    try:
        return load_any_case(path, any_speed=any_speed)
    except CaseError as exc:
        raise _not_a_study(path, exc) from None


def require(case: Case | PlanarCase, path: str | Path, command: str, *keys: str) -> None:
    """Raise ``FILE: KEY: required by COMMAND`` for the first dotted key left unset."""
    for key in keys:
        table, name = key.split(".")
        if getattr(getattr(case, table), name) is None:
            raise CaseError(path, key, f"required by {command}")


class Elapsed(Progress):
    """The progress line of a command whose length is not known ahead: the label, the
    current stage and the elapsed time, on stderr, on a terminal only, after 2 s
    (:class:`~centripush.design.output.Progress`'s rules)."""

    def __init__(self, label: str, **kw: Any) -> None:
        super().__init__(1.0, label, **kw)
        self.stage = ""

    def update(self, done: float = 0.0) -> None:
        now = time.perf_counter()
        elapsed = now - self.start
        if not self.enabled or elapsed < self.delay:
            return
        stage = f" {self.stage}" if self.stage else ""

        sys.stderr.write(f"\r{self.label}{stage} ... {elapsed:6.1f} s\033[K")
        sys.stderr.flush()
        self._shown = True


@contextmanager
def elapsed(label: str, enabled: bool = True, **kw: Any) -> Iterator[Elapsed]:
    """An :class:`Elapsed` line refreshed every 0.5 s by a daemon thread while the block
    runs; ``enabled=False`` (``--json``) shows nothing."""
    line = Elapsed(label, **kw)
    line.enabled = line.enabled and enabled
    stop = threading.Event()

    def tick() -> None:
        while not stop.wait(0.5):
            line.update()

    thread = threading.Thread(target=tick, daemon=True)
    if line.enabled:
        thread.start()
    try:
        yield line
    finally:
        stop.set()
        if line.enabled:
            thread.join()
        line.close()
