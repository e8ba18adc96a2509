"""Force traces: a measured contact force against time, read from a CSV file (docs/model.md §11).

A trace file is comma-separated text with one header row naming the columns.  The
time column is ``t_s`` (s) and the force column ``contact_force_N`` (N) by default —
the columns ``centripush simulate --out`` writes — or the columns the caller names.
Other columns are ignored.  Rows are in strictly increasing time; the sampling may be
uneven.  The trace may start before the first contact (force about the sensor offset).

The result is a :class:`~centripush.problems.identification.ForceTrace`.  Every
problem is a :class:`TraceError` (a :class:`~centripush.design.input.case.CaseError`,
so the command prints it on one line and exits with status 2) whose message is
``FILE: WHAT: REASON``:

- the file cannot be read, is empty or has no header row;
- a named column is missing (the message lists the columns the file has);
- a row has a missing or non-numeric value in one of the two columns, or a non-finite
  one (the message gives the line number);
- the time does not increase strictly (line number and both times);
- fewer than :data:`MIN_SAMPLES` samples, or more than :data:`MAX_SAMPLES` (counted
  while reading, so a huge file is refused before it fills the memory);
- no contact: the force never rises above the trace's own noise (:func:`has_contact`).

A UTF-8 byte-order mark at the start of the file (as spreadsheets write it) is skipped.
The checks of the trace against a case (span, sampling rate, force scale) are
:func:`~centripush.problems.force_trace.check_trace`; :func:`trace_error` turns their
:class:`~centripush.problems.force_trace.TraceCheckError` into a :class:`TraceError`.
"""

from __future__ import annotations

import csv
import math
from array import array
from pathlib import Path

import numpy as np

from centripush.design.input.case import CaseError
from centripush.problems.force_trace import (
    CONTACT_SIGMAS,
    MAX_SAMPLES,
    MIN_SAMPLES,
    ForceTrace,
    TraceCheckError,
    check_contact,
    has_contact,
)

__all__ = [
    "CONTACT_SIGMAS",
    "DEFAULT_FORCE_COLUMN",
    "DEFAULT_TIME_COLUMN",
    "MAX_SAMPLES",
    "TraceError",
    "has_contact",
    "load_trace",
    "trace_error",
]

#: default column names (the ones ``centripush simulate --out`` writes)
DEFAULT_TIME_COLUMN = "t_s"
DEFAULT_FORCE_COLUMN = "contact_force_N"


class TraceError(CaseError):
    """A force-trace file that cannot be used: ``FILE: WHAT: REASON`` on one line."""


def _number(path: Path, line: int, column: str, text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise TraceError(
            path, f"line {line}", f"{column}: not a number: {text.strip()!r}"
        ) from None
    if not math.isfinite(value):
        raise TraceError(path, f"line {line}", f"{column}: must be finite, got {text.strip()!r}")
    return value


def load_trace(
    path: str | Path,
    *,
    time_column: str = DEFAULT_TIME_COLUMN,
    force_column: str = DEFAULT_FORCE_COLUMN,
) -> ForceTrace:
    """Read and check a force trace (module docstring); raises :class:`TraceError`."""
    p = Path(path)
    t, f = array("d"), array("d")  # 8 bytes a value: MAX_SAMPLES rows fit in 50 MB
    lines = array("q")
    try:
        # utf-8-sig: a byte-order mark (as spreadsheets write) is not part of the header
        with p.open(newline="", encoding="utf-8-sig") as fh:
            reader = csv.reader(fh)
            head = next(reader, None)
            if head is None:
                raise TraceError(p, "file", "empty: a header row and samples are needed")
            header = [h.strip() for h in head]
            columns = {}
            for name in (time_column, force_column):
                if name not in header:
                    have = ", ".join(repr(h) for h in header) or "none"
                    raise TraceError(p, "header", f"no column {name!r} (columns: {have})")
                columns[name] = header.index(name)
            it, jf = columns[time_column], columns[force_column]
            for row in reader:
                line = reader.line_num
                if not row or all(not c.strip() for c in row):
                    continue  # blank line
                if len(t) >= MAX_SAMPLES:  # before the rest is read: memory stays bounded
                    raise TraceError(
                        p,
                        "trace",
                        f"more than {MAX_SAMPLES:,} samples (the cap MAX_SAMPLES): cut the "
                        "trace to the push or keep every n-th sample",
                    )
                if max(it, jf) >= len(row):
                    raise TraceError(
                        p, f"line {line}", f"{len(row)} values, the header has {len(header)}"
                    )
                t.append(_number(p, line, time_column, row[it]))
                f.append(_number(p, line, force_column, row[jf]))
                lines.append(line)
    except (OSError, UnicodeDecodeError) as exc:
        reason = exc.strerror if isinstance(exc, OSError) and exc.strerror else str(exc)
        raise TraceError(p, "file", f"cannot read it: {reason}") from None
    except csv.Error as exc:
        raise TraceError(p, "file", f"not a CSV file: {exc}") from None
    time, force = np.frombuffer(t, dtype=float).copy(), np.frombuffer(f, dtype=float).copy()
    if len(time) >= 2 and np.any(np.diff(time) <= 0.0):
        i = int(np.flatnonzero(np.diff(time) <= 0.0)[0])
        a, b = float(time[i]), float(time[i + 1])
        twice = " (the same time twice)" if a == b else ""
        raise TraceError(
            p,
            f"line {lines[i + 1]}",
            f"{time_column}: time must increase strictly, {b!r} s follows {a!r} s{twice}",
        )
    if len(time) < MIN_SAMPLES:
        raise TraceError(p, "trace", f"{len(time)} samples, at least {MIN_SAMPLES} are needed")
    trace = ForceTrace(time=time, force=force, source=str(p))
    try:
        check_contact(trace.force)
    except TraceCheckError as exc:
        raise trace_error(exc, p, time_column, force_column) from None
    return trace


def trace_error(
    exc: TraceCheckError,
    path: str | Path,
    time_column: str = DEFAULT_TIME_COLUMN,
    force_column: str = DEFAULT_FORCE_COLUMN,
) -> TraceError:
    """The :class:`TraceError` of a trace check, naming the file and its column."""
    return TraceError(path, time_column if exc.column == "time" else force_column, exc.reason)
