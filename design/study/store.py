"""Crash-safe storage of finished points: ``DIR/points.jsonl`` and resuming.

Every finished point (or warm group) is appended to ``points.jsonl`` as one JSON line
per point, flushed and fsynced in one write, so a SIGKILL loses at most the tasks in
flight.  ``DIR/study.json`` holds the study's fingerprint (a hash of the base case, the
computed subcommand and the plan): a folder is never resumed with another study.
"""

from __future__ import annotations

import hashlib
import json
import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from centripush.design.input.study_file import Study, StudyError
from centripush.design.output import atomic_write, open_in_out_dir
from centripush.design.study.plan import plan

__all__ = ["POINTS_FILE", "STUDY_FILE", "PointStore", "fingerprint"]

POINTS_FILE = "points.jsonl"
STUDY_FILE = "study.json"


def fingerprint(study: Study) -> str:
    """A hash of everything that decides the rows: base case, compute and the plan."""
    spec = {
        "base": repr(study.base),
        "compute": study.compute,
        "critical_stiffness": study.critical_stiffness,
        "plan": plan(study),
    }
    return hashlib.sha256(json.dumps(spec, sort_keys=True).encode()).hexdigest()


def _read_bytes(path: Path) -> bytes:
    """The bytes of a file of the folder, refusing a symbolic link."""
    with os.fdopen(open_in_out_dir(path, os.O_RDONLY), "rb") as fh:
        return fh.read()


class PointStore:
    """``DIR/points.jsonl``: one JSON line per finished point, appended and fsynced.

    Opening it reads the finished points and cuts a torn last line (a write killed
    half-way); ``DIR/study.json`` holds the study's fingerprint so that a folder is
    never resumed with another study.
    """

    def __init__(self, out_dir: str | Path, study: Study):
        self.dir = Path(out_dir)
        self.dir.mkdir(parents=True, exist_ok=True)
        self.path = self.dir / POINTS_FILE
        fp = fingerprint(study)
        meta = self.dir / STUDY_FILE
        if os.path.lexists(meta):
            old = json.loads(_read_bytes(meta).decode("utf-8")).get("fingerprint")
            if old != fp and self.path.exists() and self.path.stat().st_size > 0:
                raise StudyError(
                    study.path,
                    "(out)",
                    f"{self.dir} holds the points of another study (or of this one before "
                    "it changed); choose another --out or delete the folder",
                )
        atomic_write(meta, json.dumps({"study": study.path, "fingerprint": fp}) + "\n")
        self.done: dict[int, dict[str, Any]] = {}
        if os.path.lexists(self.path):
            self._read()
        # never through a link planted in the folder (docs/json.md, "Output folders")
        flags = os.O_WRONLY | os.O_APPEND | os.O_CREAT
        self._fh = os.fdopen(open_in_out_dir(self.path, flags), "ab")

    def _read(self) -> None:
        data = _read_bytes(self.path)
        end = data.rfind(b"\n") + 1
        if end < len(data):  # a torn last line: drop it
            with os.fdopen(open_in_out_dir(self.path, os.O_RDWR), "r+b") as fh:
                fh.truncate(end)
                fh.flush()
                os.fsync(fh.fileno())
        for line in data[:end].splitlines():
            if line.strip():
                rec = json.loads(line)
                self.done.setdefault(int(rec["index"]), rec)

    def append(self, records: Sequence[dict[str, Any]]) -> None:
        """Store finished points (one write and one fsync for all of them)."""
        lines = "".join(json.dumps(r, allow_nan=False, sort_keys=True) + "\n" for r in records)
        self._fh.write(lines.encode("utf-8"))
        self._fh.flush()
        os.fsync(self._fh.fileno())
        for r in records:
            self.done[int(r["index"])] = r

    def close(self) -> None:
        self._fh.close()
