"""Force traces: a measured contact force against time, read from a CSV file (docs/model.md §11).

A trace file is comma-separated text with one header row naming the columns.  The
time column is ``t_s`` (s) and the force column ``contact_force_N`` (N) by default —
the columns ``centripush simulate --out`` writes — or the columns the caller names.
Other columns are ignored.  Rows are in strictly increasing time; the sampling may be
uneven.  The trace may start before the first contact (force about the sensor offset).

The result is a :class:`~centripush.problems.identification.ForceTrace`.  Every
problem is a :class:`TraceError` (a :class:`~centripush.design.case.CaseError`,
so the command prints it on one line and exits with status 2) whose message is
``FILE: WHAT: REASON``:

- the file cannot be read, is empty or has no header row;
- a named column is missing (the message lists the columns the file has);
- a row has a missing or non-numeric value in one of the two columns, or a non-finite
  one (the message gives the line number);
- the time does not increase strictly (line number and both times);
- fewer than :data:`MIN_SAMPLES` samples;
- no contact: the force never rises above the trace's own noise (:func:`has_contact`).
"""

from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np

from centripush.design.case import CaseError
from centripush.problems.identification import MIN_SAMPLES, ForceTrace, noise_level

__all__ = [
    "DEFAULT_FORCE_COLUMN",
    "DEFAULT_TIME_COLUMN",
    "TraceError",
    "has_contact",
    "load_trace",
]

#: default column names (the ones ``centripush simulate --out`` writes)
DEFAULT_TIME_COLUMN = "t_s"
DEFAULT_FORCE_COLUMN = "contact_force_N"
#: a contact is present when some block mean rises this many standard errors above
#: the lowest block mean (:func:`has_contact`)
CONTACT_SIGMAS = 8.0


class TraceError(CaseError):
    """A force-trace file that cannot be used: ``FILE: WHAT: REASON`` on one line."""


def has_contact(force: np.ndarray) -> bool:
    """Does the force rise above the trace's noise somewhere?

    The trace is cut into blocks of m = max(5, n/50) samples; a contact is present
    when the highest block mean exceeds the lowest one *before it* by more than
    :data:`CONTACT_SIGMAS` standard errors σ/√m (σ from :func:`noise_level`; a noiseless
    trace needs a rise of 1e-12 of its largest magnitude).  A trace that is in contact
    from its first sample to its last with a constant mean cannot be told from a sensor
    offset and counts as no contact.
    """
    f = np.asarray(force, dtype=float)
    m = max(5, len(f) // 50)
    nb = len(f) // m
    if nb < 2:
        return False
    means = f[: nb * m].reshape(nb, m).mean(axis=1)
    rise = float(np.max(means - np.minimum.accumulate(means)))
    floor = max(CONTACT_SIGMAS * noise_level(f) / math.sqrt(m), 1e-12 * float(np.max(np.abs(f))))
    return rise > floor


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
    try:
        with p.open(newline="", encoding="utf-8") as fh:
            rows = list(csv.reader(fh))
    except (OSError, UnicodeDecodeError) as exc:
        reason = exc.strerror if isinstance(exc, OSError) and exc.strerror else str(exc)
        raise TraceError(p, "file", f"cannot read it: {reason}") from None
    except csv.Error as exc:
        raise TraceError(p, "file", f"not a CSV file: {exc}") from None
    if not rows:
        raise TraceError(p, "file", "empty: a header row and samples are needed")
    header = [h.strip() for h in rows[0]]
    columns = {}
    for name in (time_column, force_column):
        if name not in header:
            have = ", ".join(repr(h) for h in header) or "none"
            raise TraceError(p, "header", f"no column {name!r} (columns: {have})")
        columns[name] = header.index(name)
    it, jf = columns[time_column], columns[force_column]
    t: list[float] = []
    f: list[float] = []
    lines: list[int] = []
    for line, row in enumerate(rows[1:], start=2):
        if not row or all(not c.strip() for c in row):
            continue  # blank line
        if max(it, jf) >= len(row):
            raise TraceError(p, f"line {line}", f"{len(row)} values, the header has {len(header)}")
        t.append(_number(p, line, time_column, row[it]))
        f.append(_number(p, line, force_column, row[jf]))
        lines.append(line)
    time, force = np.array(t), np.array(f)
    if len(time) >= 2 and np.any(np.diff(time) <= 0.0):
        i = int(np.flatnonzero(np.diff(time) <= 0.0)[0])
        raise TraceError(
            p,
            f"line {lines[i + 1]}",
            f"{time_column}: time must increase strictly, {time[i + 1]!r} s follows {time[i]!r} s",
        )
    if len(time) < MIN_SAMPLES:
        raise TraceError(p, "trace", f"{len(time)} samples, at least {MIN_SAMPLES} are needed")
    trace = ForceTrace(time=time, force=force, source=str(p))
    if not has_contact(trace.force):
        hint = "; it falls instead: is the sign reversed?" if has_contact(-trace.force) else ""
        raise TraceError(
            p,
            force_column,
            "no contact in the trace: the force never rises above its noise "
            f"(noise about {noise_level(trace.force) * 1e3:.3g} mN){hint}",
        )
    return trace
