"""Reading input files: bytes → TOML data, every failure one ``FILE: KEY: REASON`` line.

The first layer of the input boundary (``docs/case-file.md``): :func:`read_toml` reads a
file of at most :data:`MAX_BYTES`, decodes it as UTF-8 and parses it as TOML; the
second layer (:mod:`centripush.design.input.case`, :mod:`centripush.design.input.study_file`)
checks keys, types and ranges; the third (:func:`centripush.design.input.case.check_physics`)
the derived quantities.  :func:`number` converts a TOML number to a float (a whole
number too large for a float is an error, not an ``OverflowError``) and :func:`shown`
shortens a value echoed into a message to :data:`SHOWN_CHARS` characters.
"""

from __future__ import annotations

import math
import tomllib
from collections.abc import Callable
from pathlib import Path

from centripush.models.parameters import plain

#: the folder of the package ``centripush.design``: the bundled cases and studies live in
#: its ``cases/`` and ``studies/`` (installed as package data)
DESIGN_FOLDER = Path(__file__).parents[1]

__all__ = [
    "DESIGN_FOLDER",
    "MAX_BYTES",
    "SHOWN_CHARS",
    "CaseError",
    "clip",
    "number",
    "read_toml",
    "shown",
]

#: largest input file read [bytes]: a case or study file is a few kilobytes
MAX_BYTES = 1_000_000
#: longest echo of a value in an error message [characters]
SHOWN_CHARS = 60

#: builds the exception of the caller's family from (path, key, reason)
ErrorFactory = Callable[[str | Path, str, str], Exception]


def shown(value: object) -> str:
    """The value as messages show it (:func:`~centripush.models.parameters.plain`: numpy
    scalars as plain numbers) shortened to :data:`SHOWN_CHARS` characters ("…" and the
    length)."""
    try:
        text = plain(value)
    except (ValueError, OverflowError):  # an int too long for repr (sys.int_info limit)
        text = f"<a whole number of {value.bit_length() if isinstance(value, int) else '?'} bits>"
    return clip(text)


class CaseError(ValueError):
    """A case (or study) file that cannot be used: ``FILE: KEY: REASON`` (raised at the
    input boundary; :mod:`centripush.design.input.case` exports it)."""

    def __init__(self, path: str | Path, key: str, reason: str) -> None:
        key, reason = clip(key, 100), clip(reason, 400)  # one line, whatever was echoed
        super().__init__(f"{path}: {key}: {reason}")
        self.path = str(path)
        self.key = key
        self.reason = reason


def clip(text: str, limit: int = SHOWN_CHARS) -> str:
    """``text`` on one line, shortened to ``limit`` characters ("…" and the length)."""
    text = text.replace("\n", " ").replace("\r", " ")
    if len(text) <= limit:
        return text
    return f"{text[: limit - 1]}… ({len(text)} characters)"


def number(error: ErrorFactory, path: str | Path, key: str, value: object, what: str) -> float:
    """``value`` as a finite float, or ``error(path, key, reason)``.

    Booleans are not numbers; a whole number beyond the float range (a 400-digit
    ``mass``) and NaN/inf are rejected with the shortened value.
    """
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise error(
            path, key, f"{what} must be a number, got {type(value).__name__} {shown(value)}"
        )
    try:
        out = float(value)
    except OverflowError:
        raise error(path, key, f"{what} is too large for a float, got {shown(value)}") from None
    if not math.isfinite(out):
        raise error(path, key, f"{what} must be finite, got {shown(value)}")
    return out


def read_toml(path: str | Path, error: ErrorFactory) -> dict[str, object]:
    """The parsed TOML of the file ``path`` (size, encoding and syntax checked)."""
    p = Path(path)
    try:
        with p.open("rb") as fh:
            raw = fh.read(MAX_BYTES + 1)
    except OSError as exc:
        raise error(path, "(file)", f"cannot read: {exc.strerror or exc}") from None
    if len(raw) > MAX_BYTES:
        raise error(path, "(file)", f"larger than {MAX_BYTES} bytes: not a case or study file")
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise error(
            path, "(file)", f"not UTF-8 text (byte {exc.start}: {raw[exc.start : exc.start + 1]!r})"
        ) from None
    if "\x00" in text:
        raise error(path, "(file)", "not a text file (contains NUL bytes)")
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise error(path, "(syntax)", f"not valid TOML: {clip(str(exc), 200)}") from None
    except RecursionError:
        raise error(path, "(syntax)", "not valid TOML: nested too deeply") from None
