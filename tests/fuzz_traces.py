"""Generated force traces for the identify fuzz (issue 26: traces as a user's bench writes
them, and as a user's mistakes leave them).

:func:`trace_text` turns a seed into the text of one CSV trace and says whether the push
is in it: a base trace (a short synthetic push of ``identify-example``, the columns
``simulate --out`` writes) changed by one or two random edits — wrong units (time in ms,
force in mN or kN), a sign flip, rows shuffled, reversed, repeated or dropped, cells made
NaN, inf, empty or text, columns renamed, missing or added, a BOM, CRLF or ``;``, a
truncated last line, the file cut to its header or to nothing, binary noise, and traces
without a push at all (zeros, a constant, noise alone, only the samples before contact).
:func:`check_identify` is the invariant of one ``identify --json`` run: exit 0, 1 or 2
(never 3 or a traceback), one error line for exit 2, and never ``ok`` on a trace without
a push.  ``benchmarks/bench_fuzz_traces.py`` runs thousands; a test runs a sample.
"""

from __future__ import annotations

import json
import random
from functools import cache

import numpy as np
from fuzz_inputs import Run, check_run

from centripush.design.input.case import bundled_case, load_case
from centripush.problems.identification import synthetic_trace

#: the case every trace is identified against
CASE = bundled_case("identify-example")
#: the base push: first contact, span and rate [s, s, Hz]
CONTACT, SPAN, RATE = 0.05, 0.4, 5000.0
HEADER = ("t_s", "contact_force_N")

#: edits that leave a trace with no push in it (an ok on one of these is a failure); the
#: last reaches the fit (its noise scales with it), so it is drawn rarely
NO_PUSH = ("zeros", "constant", "noise only", "before contact only")
NO_PUSH_FITTED = "scale 1e-9"
#: edits that reach the fit with a push still in it (a fit costs a second or more: 2 %)
FITTED = (
    "as is", "offset", "more noise", "decimate 2", "jitter", "extra column", "force in kN",
    "truncate last line",
)  # fmt: skip
#: edits that should be refused before any fit (cheap)
REFUSED = (
    "time in ms", "time in us", "force in mN", "scale 1e3", "sign flip",
    "shuffle", "reverse", "repeat a time", "drop to 5", "drop to 19", "header only",
    "empty file", "nan cell", "inf cell", "empty cell", "text cell", "rename time",
    "rename force", "drop force column", "semicolons", "binary",
    "huge value", "one column", "time from 1e9", "span of hours",
)  # fmt: skip
#: a bare edit that is harmless on its own (combined with another)
HARMLESS = ("bom", "crlf", "quoted")


@cache
def _base() -> tuple[np.ndarray, np.ndarray]:
    case = load_case(CASE)
    trace = synthetic_trace(
        case, duration=SPAN, rate=RATE, contact_time=CONTACT, noise_std=2e-3, seed=11
    )
    return np.asarray(trace.time), np.asarray(trace.force)


def _rows(t: np.ndarray, f: np.ndarray) -> list[list[str]]:
    return [[f"{a:.9g}", f"{b:.9g}"] for a, b in zip(t, f, strict=True)]


def trace_text(seed: int) -> tuple[bytes, str, bool]:
    """The CSV bytes of trace ``seed``, the edits made (a label) and whether the push is
    in it (False for the edits of :data:`NO_PUSH`)."""
    rng = random.Random(seed)
    t, f = (a.copy() for a in _base())
    roll = rng.random()
    if roll < 0.02:
        edit = rng.choice(FITTED)
    elif roll < 0.025:
        edit = NO_PUSH_FITTED
    elif roll < 0.1:
        edit = rng.choice(NO_PUSH)
    else:
        edit = rng.choice(REFUSED)
    extra = rng.choice(HARMLESS) if rng.random() < 0.3 else None
    header = list(HEADER)
    push = edit not in (*NO_PUSH, NO_PUSH_FITTED)
    noise = np.random.default_rng(seed)
    if edit == "zeros":
        f[:] = 0.0
    elif edit == "constant":
        f[:] = rng.uniform(-0.05, 0.05)
    elif edit == "noise only":
        f = noise.normal(0.0, 2e-3, f.size)
    elif edit == "before contact only":
        keep = t < CONTACT
        t, f = t[keep], f[keep]
    elif edit == "scale 1e-9":
        f = f * 1e-9
    elif edit == "offset":
        f = f + rng.uniform(-0.01, 0.01)
    elif edit == "more noise":
        f = f + noise.normal(0.0, 5e-3, f.size)
    elif edit == "decimate 2":
        t, f = t[::2], f[::2]
    elif edit == "jitter":
        t = t + noise.uniform(0.0, 0.2 / RATE, t.size)
    elif edit == "time in ms":
        t = t * 1e3
    elif edit == "time in us":
        t = t * 1e6
    elif edit == "force in mN":
        f = f * 1e3
    elif edit == "force in kN":
        f = f * 1e-3
    elif edit == "scale 1e3":
        t, f = t * 1e3, f * 1e3
    elif edit == "sign flip":
        f = -f
    elif edit == "time from 1e9":
        t = t + 1e9
    elif edit == "span of hours":
        t = t * 3e4
    rows = _rows(t, f)
    if edit == "shuffle":
        rng.shuffle(rows)
    elif edit == "reverse":
        rows.reverse()
    elif edit == "repeat a time":
        i = rng.randrange(1, len(rows) - 1)
        rows[i + 1][0] = rows[i][0]
    elif edit in ("drop to 5", "drop to 19"):
        rows = rows[: int(edit.split()[-1])]
    elif edit == "header only":
        rows = []
    elif edit in ("nan cell", "inf cell", "empty cell", "text cell", "huge value"):
        cell = {"nan cell": "nan", "inf cell": "inf", "empty cell": "", "text cell": "abc"}
        i, j = rng.randrange(len(rows)), rng.randrange(2)
        rows[i][j] = cell.get(edit, "1e308")
    elif edit == "rename time":
        header[0] = "time"
    elif edit == "rename force":
        header[1] = "force"
    elif edit == "drop force column":
        header, rows = header[:1], [r[:1] for r in rows]
    elif edit == "one column":
        header, rows = ["t_s"], [r[:1] for r in rows]
    elif edit == "extra column":
        header.append("temperature_C")
        rows = [[*r, "21.5"] for r in rows]
    sep = ";" if edit == "semicolons" else ","
    if extra == "quoted":
        header = [f'"{h}"' for h in header]
    text = "\n".join(sep.join(r) for r in [header, *rows]) + "\n"
    if edit == "truncate last line":
        text = text[: -rng.randrange(2, 8)]
    if extra == "crlf":
        text = text.replace("\n", "\r\n")
    data = text.encode("utf-8")
    if extra == "bom":
        data = b"\xef\xbb\xbf" + data
    if edit == "empty file":
        data = b""
    if edit == "binary":
        data = bytes(rng.randrange(256) for _ in range(rng.randrange(1, 4096)))
    return data, edit + ("" if extra is None else f" + {extra}"), push


def check_identify(run: Run, push: bool) -> str | None:
    """The failure class of one ``identify --json`` run, or None when it keeps the rules:
    those of every command (:func:`fuzz_inputs.check_run`), an exit code that agrees with
    the status (0 for ``ok`` only), and never ``ok`` on a trace without a push."""
    failure = check_run("identify", run)
    if failure is not None or run.code == 2:
        return failure
    try:
        data = json.loads(run.out)
    except ValueError:
        return "bad json"
    if not push and data.get("status") == "ok":
        return "ok without a push"
    if (data.get("status") == "ok") != (run.code == 0):
        return "exit and status disagree"
    return None
