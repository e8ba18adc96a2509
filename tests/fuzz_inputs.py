"""Mutated case and study files, and the invariant every command must keep on them.

Shared by the property-based tests (``tests/test_hardening_properties.py``, which draw
the choices with hypothesis) and the fuzz benchmark (``benchmarks/bench_fuzz.py``, which
draws them with :class:`random.Random`): a mutation is a list of :class:`Edit` applied
to a bundled case (or study) parsed as a dict, then written back as TOML text, or a
byte-level damage of that text.  :func:`check_run` states the invariant: exit 0, 1 or
2; never a traceback or a warning; exit 2 is one ``centripush: error:`` line that is
not the command line's last-resort catch; exit-0 JSON has no NaN or inf and passes the
physical checks of :func:`physical_problems`.
"""

from __future__ import annotations

import io
import json
import math
import random
from collections.abc import Mapping, Sequence
from contextlib import redirect_stderr, redirect_stdout
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from centripush.design.cli import main
from centripush.design.input.case import SCHEMA, bundled_case

CASE_NAMES = ("paper-platform", "worked-example", "needle-fig9", "tro2008-soft", "stiff-pin-wall")

#: values a mutation may write into any key: the extremes of issue 13 and type errors
EXTREMES: tuple[Any, ...] = (
    0,
    0.0,
    -0.0,
    -1.0,
    5e-324,
    2.2e-308,
    1e-300,
    1e-12,
    1e-9,
    1e-6,
    1e-3,
    0.5,
    1.0,
    2.0,
    1e3,
    1e6,
    1e12,
    1e154,
    1.79e308,
    10**400,
    -(10**30),
    True,
    "",
    "x" * 500,
    "viscous",
    "loss_factor",
    [1.0, 2.0],
    [2.0, 1.0],
    [1e-300, 1e300],
    [],
    {},
    {"a": 1},
)

#: the physical case keys (dotted), from the case schema
CASE_KEYS: tuple[str, ...] = tuple(f"{t}.{k}" for t, keys in SCHEMA.items() for k in keys)


@dataclass(frozen=True)
class Edit:
    """One change to a parsed file: set ``key`` (dotted) to ``value``, scale it, or delete it."""

    kind: str  # "set" | "scale" | "delete" | "unknown"
    key: str
    value: Any = None


def base_data(name: str) -> dict[str, Any]:
    import tomllib

    return tomllib.loads(bundled_case(name).read_text(encoding="utf-8"))


def _tables(data: dict[str, Any], key: str, create: bool) -> tuple[dict[str, Any], str]:
    *tables, leaf = key.split(".")
    node = data
    for t in tables:
        child = node.get(t)
        if not isinstance(child, dict):
            child = {}
            if create:
                node[t] = child
        node = child
    return node, leaf


def apply(data: dict[str, Any], edits: Sequence[Edit]) -> dict[str, Any]:
    """A copy of ``data`` with ``edits`` applied in order."""
    out = json.loads(json.dumps(data))
    for e in edits:
        node, leaf = _tables(out, e.key, create=e.kind in ("set", "unknown"))
        if e.kind == "set":
            node[leaf] = e.value
        elif e.kind == "scale":
            v = node.get(leaf)
            if isinstance(v, int | float) and not isinstance(v, bool):
                try:
                    node[leaf] = float(v) * float(e.value)
                except OverflowError:
                    node[leaf] = 1.79e308
        elif e.kind == "delete":
            node.pop(leaf, None)
        elif e.kind == "unknown":
            node[leaf + "_typo"] = e.value
    return out


def _toml_value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, list):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{json.dumps(k)} = {_toml_value(x)}" for k, x in v.items()) + "}"
    raise TypeError(type(v).__name__)


def to_toml(data: Mapping[str, Any]) -> str:
    """TOML text of a parsed case/study: scalars first, then one ``[table]`` per table."""
    lines: list[str] = []

    def emit(prefix: str, node: Mapping[str, Any]) -> None:
        subs = []
        for k, v in node.items():
            if isinstance(v, dict) and (
                v == {} or all(not isinstance(x, dict) for x in v.values())
            ):
                subs.append((k, v))
            elif isinstance(v, dict):
                subs.append((k, v))
            else:
                lines.append(f"{json.dumps(k)} = {_toml_value(v)}")
        for k, v in subs:
            name = f"{prefix}{json.dumps(k) if '.' in k else k}"
            lines.append(f"\n[{name}]")
            emit(name + ".", v)

    emit("", data)
    return "\n".join(lines) + "\n"


def damage(text: str, rng: random.Random) -> bytes:
    """Byte-level damage of a file: truncation, a flipped byte, non-UTF-8 or NUL bytes."""
    raw = text.encode("utf-8")
    kind = rng.randrange(4)
    pos = rng.randrange(max(len(raw), 1))
    if kind == 0:
        return raw[:pos]
    if kind == 1:
        return raw[:pos] + bytes([rng.randrange(256)]) + raw[pos + 1 :]
    if kind == 2:
        return raw[:pos] + rng.choice([b"\xff\xfe", b"\xc3", b"\x80\x80", b"\xe9t\xe9"]) + raw[pos:]
    return raw[:pos] + b"\x00" + raw[pos:]


def random_edits(
    rng: random.Random, n: int | None = None, keys: Sequence[str] = CASE_KEYS
) -> list[Edit]:
    """1–3 random edits over the case keys (the benchmark's generator): scalings over
    24 decades or within 1.5 decades, extreme values, deletions, unknown keys."""
    edits = []
    for _ in range(n if n is not None else rng.choice((1, 1, 2, 3))):
        key = rng.choice(keys)
        r = rng.random()
        if r < 0.3:
            edits.append(Edit("scale", key, 10.0 ** rng.uniform(-12, 12)))
        elif r < 0.6:
            edits.append(Edit("scale", key, 10.0 ** rng.uniform(-1.5, 1.5)))
        elif r < 0.9:
            edits.append(Edit("set", key, rng.choice(EXTREMES)))
        elif r < 0.95:
            edits.append(Edit("delete", key))
        else:
            edits.append(Edit("unknown", key, 1.0))
    return edits


# -- planar cases (docs/model.md §12) -------------------------------------------------------
PLANAR_NAMES = ("paper-robot-planar",)


def _planar_keys() -> tuple[str, ...]:
    from centripush.design.input.planar_case import planar_schema

    keys = []
    for table, names in planar_schema().items():
        if table == "actuator.motor":  # the motors are an array of tables: motor[0], [1]
            keys += [f"actuator.motor.{j}.{k}" for j in (0, 1) for k in names]
        else:
            keys += [f"{table}.{k}" for k in names]
    return tuple(keys)


#: the planar case keys (dotted; ``actuator.motor.J.KEY`` for the J-th motor table)
PLANAR_KEYS: tuple[str, ...] = _planar_keys()


def planar_base_data(name: str) -> dict[str, Any]:
    import tomllib

    from centripush.design.input.planar_case import bundled_planar_case

    return tomllib.loads(bundled_planar_case(name).read_text(encoding="utf-8"))


def apply_planar(data: dict[str, Any], edits: Sequence[Edit]) -> dict[str, Any]:
    """:func:`apply` for a planar case: ``actuator.motor.J.KEY`` edits the J-th motor."""
    out = json.loads(json.dumps(data))
    for e in edits:
        parts = e.key.split(".")
        if parts[:2] == ["actuator", "motor"]:
            motors = out.get("actuator", {}).get("motor", [])
            j, leaf = int(parts[2]), parts[3]
            if j < len(motors):
                motors[j] = apply(motors[j], [Edit(e.kind, leaf, e.value)])
        else:
            out = apply(out, [e])
    return out


def planar_toml(data: Mapping[str, Any]) -> str:
    """TOML text of a parsed planar case (:func:`to_toml`, the motors as
    ``[[actuator.motor]]`` tables)."""
    data = json.loads(json.dumps(data))
    motors = data.get("actuator", {}).pop("motor", [])
    text = to_toml(data)
    for m in motors if isinstance(motors, list) else []:
        text += "\n[[actuator.motor]]\n" + "".join(
            f"{json.dumps(k)} = {_toml_value(v)}\n" for k, v in m.items()
        )
    return text


def random_planar_edits(rng: random.Random, n: int | None = None) -> list[Edit]:
    """:func:`random_edits` over the planar keys."""
    return random_edits(rng, n, keys=PLANAR_KEYS)


# -- running and the invariant -------------------------------------------------------------
@dataclass(frozen=True)
class Run:
    """One in-process command run: exit code, stdout, stderr."""

    code: int
    out: str
    err: str


def run_command(args: Sequence[str | Path]) -> Run:
    """``centripush ARGS`` in this process, stdout and stderr captured."""
    out, err = io.StringIO(), io.StringIO()
    with redirect_stdout(out), redirect_stderr(err):
        try:
            code = main([str(a) for a in args])
        except SystemExit as exc:  # argparse
            code = int(exc.code or 0)
    return Run(code, out.getvalue(), err.getvalue())


def _non_finite(obj: object) -> bool:
    if isinstance(obj, float):
        return not math.isfinite(obj)
    if isinstance(obj, dict):
        return any(_non_finite(v) for v in obj.values())
    if isinstance(obj, list):
        return any(_non_finite(v) for v in obj)
    return False


def physical_problems(command: str, data: Mapping[str, Any]) -> list[str]:
    """What in an exit-0 JSON does not mean what its name says (empty: all good)."""
    bad = []

    def get(key: str) -> Any:
        return data.get(key)

    if command == "limits":
        slip, lift = get("slip_onset_speed"), get("liftoff_speed")
        onset = get("motion_onset_speed")
        if not (isinstance(slip, float) and isinstance(lift, float) and 0 < slip < lift):
            bad.append(f"slip onset {slip} not in (0, lift-off {lift})")
        if onset is not None and not slip <= onset <= lift:
            bad.append(f"motion onset {onset} outside [slip onset, lift-off]")
        for k in ("blocking_force", "max_load_mass"):  # v_free < 0 is real (μ_s > μ)
            v = get(k)
            if v is not None and v < 0:
                bad.append(f"{k} = {v} < 0")
        if get("blocking_force") is None or get("free_velocity") is None:
            bad.append("blocking_force or free_velocity missing")
    elif command == "periodic":
        f, r, fmin = get("mean_force"), get("ripple"), get("min_force")
        if not (isinstance(f, float) and f >= 0 and r is not None and r >= 0):
            bad.append(f"mean force {f}, ripple {r}")
        elif fmin is not None and fmin > f * (1 + 1e-9) + 1e-15:
            bad.append(f"min force {fmin} > mean force {f}")
        tau = get("time_constant")
        if tau is not None and tau <= 0:
            bad.append(f"time constant {tau} <= 0")
    elif command == "optimise":
        design = get("design") or {}
        for k in ("stiffness", "damping", "speed"):
            v = design.get(k)
            if not isinstance(v, float) or v < 0:
                bad.append(f"design.{k} = {v}")
    return bad


def check_run(command: str, run: Run) -> str | None:
    """The failure class of a ``--json`` run of ``command`` that breaks the invariant, or None.

    Classes: ``traceback``, ``internal`` (exit 3: the command line's last-resort catch
    fired, an exception no layer handled), ``exit N`` (not 0, 1, 2, 3), ``warning``
    (anything but the one error line on stderr for exit 2, or a Python warning), ``bad
    error line``, ``non-finite`` and ``non-physical`` (exit 0 with NaN/inf or a number
    that contradicts its name), ``bad json``.
    """
    if "Traceback" in run.err:
        return "traceback"
    if run.code == 3:
        return "internal"
    if run.code not in (0, 1, 2):
        return f"exit {run.code}"
    if "Warning" in run.err:
        return "warning"
    if run.code == 2:
        lines = run.err.strip().splitlines()
        if len(lines) != 1 or not lines[0].startswith("centripush: error: "):
            # argparse prints a usage line first: allowed only for usage errors
            if not (len(lines) == 2 and lines[0].startswith("usage:")):
                return "bad error line"
        return None
    if run.code == 0 and run.out.strip():
        try:
            data = json.loads(run.out)
        except json.JSONDecodeError:
            return "bad json"
        if _non_finite(data):
            return "non-finite"
        if physical_problems(command, data):
            return "non-physical"
    return None


def error_class(run: Run) -> str:
    """A short label for a run's outcome: ``exit 0``, ``exit 1`` or the key of its error."""
    if run.code != 2:
        return f"exit {run.code}"
    line = run.err.strip().splitlines()[-1] if run.err.strip() else ""
    parts = line.split(": ")
    # centripush: error: FILE: KEY: REASON → KEY
    return parts[3] if len(parts) > 3 else line[:40]


# -- the Python API (issue 26) -------------------------------------------------------------
#: argument values a Python caller may pass by mistake (or on purpose: numpy numbers)
API_VALUES: tuple[Any, ...] = (
    None, True, False, 0, -1, 0.0, -0.0, 1e-300, 2.5, 1e300, math.nan, math.inf, "3", [], (),
    (0, 0, 0), (5, 3, 1), (1, 1, 1), (5, 0, 1), 10**400,
)  # fmt: skip


def numpy_values() -> tuple[Any, ...]:
    import numpy as np

    return (np.int64(2), np.float64(0.5), np.float32(3.0), np.bool_(True), np.array([1.0]))


def api_call(rng: random.Random) -> tuple[str, dict[str, Any]]:
    """A random Python API call: (function name, keyword arguments) on a bundled case or
    a bad value, with random settings."""
    values = API_VALUES + numpy_values()
    name = rng.choice(("limits", "periodic_orbit", "simulate", "optimise", "replace_dotted"))
    kwargs: dict[str, Any] = {}
    if rng.random() < 0.2:
        kwargs["case"] = rng.choice(values)
    if name == "simulate":
        kwargs["duration"] = rng.choice((*values, 0.05, 0.2))
        kwargs["record"] = rng.random() < 0.5
    elif name == "optimise":
        for key in ("grid", "max_steps", "trust"):
            if rng.random() < 0.5:
                kwargs[key] = rng.choice(values)
    elif name == "replace_dotted":
        key = rng.choice(CASE_KEYS)
        kwargs["values"] = {key: rng.choice((*values, *EXTREMES))}
    return name, kwargs


def run_api(name: str, kwargs: Mapping[str, Any]) -> str | None:
    """Call :func:`api_call`'s function; the failure class, or None when it kept the
    contract: it returned a result (whose ``to_dict`` has no NaN or inf for an ``ok``
    result), or raised ``TypeError``, ``ValueError`` (``ParameterError``) or ``CaseError``
    naming the argument."""
    import warnings

    import numpy as np

    import centripush as cp

    args = dict(kwargs)
    case = (
        args.pop("case", None)
        if "case" in args
        else cp.load_case(
            bundled_case("worked-example" if name == "optimise" else "paper-platform")
        )
    )
    func = getattr(cp, name)
    try:
        with warnings.catch_warnings(), np.errstate(all="ignore"):
            warnings.simplefilter("error")
            result = func(case, **args)
    except (TypeError, ValueError, cp.CaseError) as exc:
        return None if str(exc) and "\n" not in str(exc) else "bad message"
    except Warning as w:
        return f"warning {type(w).__name__}"
    except Exception as exc:  # the point: anything else is a failure
        return f"raised {type(exc).__name__}"
    if name == "replace_dotted":
        return None
    ok = getattr(result, "ok", False)
    data = result.to_dict() if hasattr(result, "to_dict") else {}
    if ok and _non_finite(data):
        return "non-finite"
    return None
