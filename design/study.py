"""Parametric studies: a study file → a plan of points → one row per point (MODEL.md §9).

A study is one TOML file (format of MODEL.md §9)::

    base = "../cases/paper-platform.toml"   # a case file, relative to the study file
    compute = "periodic"                     # limits | periodic | simulate | optimise
    [vary]                                   # dotted case keys
    "actuator.speed" = { from = 900.0, to = 1050.0, count = 16 }
    "manipulator.stiffness" = { values = [100.0, 200.0, 400.0] }
    [sampling]
    method = "grid"                          # grid | lhs | sobol
    points = 64                              # lhs and sobol only
    seed = 1

Keys beyond MODEL.md §9 (all optional, documented here):

- ``name`` (str): the study's name in its report (default: the file's stem);
- ``base`` may also be an inline case: a table with the case tables of MODEL.md §7
  (``[base.platform]``, ``[base.actuator]``, ...);
- ``[set]``: dotted case keys given one value for every point (e.g. the design of a
  robustness study); applied before the varied keys, not a column of the table;
- a ``[vary]`` entry may have ``scale = "log"`` (a range with geometric spacing on a
  grid, log-uniform sampling with lhs/sobol) or, with lhs/sobol only, be a
  distribution: ``{ distribution = "normal", mean = 0.4, std = 0.04 }`` or
  ``{ distribution = "uniform", from = 0.3, to = 0.5 }`` (the quasi-random unit sample
  is mapped through the inverse CDF, so the points keep their low discrepancy);
- ``critical_stiffness`` (bool, false): compute k_c(ω) at each ``periodic`` point.  It
  costs a bracketing search of many orbits (about 2x the point itself on the paper
  platform), so by default the column ``critical_stiffness`` stays empty;
- ``[objectives]``: output columns to rank points by, each ``"max"`` or ``"min"``
  (``"mean_force" = "max"``); two objectives give a Pareto front in the report;
- ``outputs`` (array of output columns): what the figures show (default: the headline
  outputs of the computed subcommand present in the table).

The plan is a list of points, each a dict of dotted key → value, in a fixed order: a
grid is the Cartesian product with the first ``[vary]`` key varying slowest; lhs and
sobol draw ``points`` samples of the unit cube with ``scipy.stats.qmc`` (``seed``) and map
them to the parameters' ranges or distributions.

The work of one point is :func:`evaluate_point` (a pure top-level function of the base
case and the point, picklable, so it ships to a process pool or a Dask worker
unchanged).  A point that fails returns a row with ``status`` one of ``infeasible``,
``solver_failure``, ``verification_mismatch`` or ``bad_input`` and its message; it never
stops the study.  :func:`run_study` appends every finished point to
``DIR/points.jsonl`` (one JSON line, flushed and fsynced), so a re-run into the same
folder skips finished points and a SIGKILL loses at most the points in flight; then it
writes ``DIR/results.csv`` in plan order.

Warm starts: in a grid plan whose last (fastest-varying) parameter is the stiffness,
the damping or the speed, a ``periodic`` study solves each run of up to
``WARM_GROUP`` consecutive points of a grid line as one task (:func:`evaluate_group`),
carrying one ``SteadyStateModel`` along it: the first point is solved cold, the next
from its neighbour's orbit.  ``benchmarks/bench_study.py --warm-only --warm-points 400``
measures it on the 400-point map: 13x faster than cold solves (73 vs 5.8 points/s,
serial), every status the same, largest relative difference of any output 3.4e-11
(Newton's last step).  The groups are fixed by the plan alone and a group is stored
in one write when it finishes, so the table does not depend on the workers, the
executor or a resume: a killed run loses its groups in flight and recomputes them
whole.
"""

from __future__ import annotations

import concurrent.futures as cf
import csv
import dataclasses
import hashlib
import io
import itertools
import json
import math
import os
import time
import tomllib
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from centripush.design.case import SCHEMA, CaseError, case_from_dict, load_case
from centripush.design.output import atomic_write, jsonable
from centripush.models.parameters import Case, ParameterError, replace_dotted

COMPUTES = ("limits", "periodic", "simulate", "optimise")
METHODS = ("grid", "lhs", "sobol")
DISTRIBUTIONS = ("normal", "uniform")
#: point statuses (MODEL.md §9 ``status`` column); all but "ok" are failure kinds
STATUSES = ("ok", "infeasible", "solver_failure", "verification_mismatch", "bad_input")
#: the outputs a study's figures show by default, per computed subcommand
HEADLINE: dict[str, tuple[str, ...]] = {
    "limits": ("blocking_force", "max_load_mass", "free_velocity", "motion_onset_speed"),
    "periodic": ("mean_force", "ripple", "min_force", "time_constant"),
    "simulate": (
        "peak_contact_force",
        "steady.mean_force",
        "steady.ripple",
        "steady.min_force",
    ),
    "optimise": (
        "design.stiffness",
        "design.damping",
        "design.speed",
        "predicted.ripple",
    ),
}
POINTS_FILE = "points.jsonl"
RESULTS_FILE = "results.csv"
STUDY_FILE = "study.json"
#: keys a SteadyStateModel re-solves for without a rebuild (warm along a grid line)
WARM_KEYS = frozenset({"manipulator.stiffness", "manipulator.damping", "actuator.speed"})
#: points per warm group (fixed: the table must not depend on the number of workers)
WARM_GROUP = 20


class StudyError(CaseError):
    """A study file that cannot be used: ``FILE: KEY: REASON``."""


# ---------------------------------------------------------------------------------------
# the study file
# ---------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Parameter:
    """One varied case key and how its values are chosen."""

    key: str  # dotted case key, e.g. "actuator.speed"
    values: tuple[float, ...] = ()  # grid values (explicit or from a range)
    low: float | None = None  # range, for lhs/sobol (uniform or log-uniform)
    high: float | None = None
    log: bool = False  # geometric spacing / log-uniform sampling
    distribution: str | None = None  # "normal" | "uniform" (lhs/sobol only)
    mean: float | None = None  # normal distribution, units of the key
    std: float | None = None
    integer: bool = False  # the key is a whole number (actuator.motors)

    def from_unit(self, u: np.ndarray) -> np.ndarray:
        """Map unit-cube samples u in [0, 1) to this parameter's values."""
        from scipy import stats

        if self.distribution == "normal":
            assert self.mean is not None and self.std is not None
            return np.asarray(stats.norm.ppf(u, loc=self.mean, scale=self.std), dtype=float)
        assert self.low is not None and self.high is not None
        if self.log:
            return np.exp(np.log(self.low) + u * (np.log(self.high) - np.log(self.low)))
        return self.low + u * (self.high - self.low)


@dataclass(frozen=True)
class Study:
    """A validated study: base case, what to compute, the parameters and the plan."""

    path: str
    name: str
    base: Case
    compute: str  # one of COMPUTES
    parameters: tuple[Parameter, ...]
    method: str = "grid"  # one of METHODS
    points: int | None = None  # lhs / sobol sample size
    seed: int | None = None
    fixed: dict[str, Any] = field(default_factory=dict)  # the [set] table
    critical_stiffness: bool = False
    objectives: tuple[tuple[str, str], ...] = ()  # (output column, "max" | "min")
    outputs: tuple[str, ...] = ()  # columns the figures show; () = HEADLINE

    @property
    def keys(self) -> tuple[str, ...]:
        """The varied dotted keys, in the order of the table's first columns."""
        return tuple(p.key for p in self.parameters)


_TOP_KEYS = {
    "name",
    "base",
    "compute",
    "vary",
    "sampling",
    "set",
    "critical_stiffness",
    "objectives",
    "outputs",
}


def _case_key(path: str | Path, where: str, key: str) -> tuple[str, bool]:
    """Check that ``key`` is a dotted case key a study may change; returns (key, integer)."""
    table, _, name = key.rpartition(".")
    if table not in SCHEMA or "." in table:
        tables = ", ".join(t for t in SCHEMA if "." not in t)
        raise StudyError(path, f"{where}.{key}", f"not a dotted case key (tables: {tables})")
    spec = SCHEMA[table].get(name)
    if spec is None:
        known = ", ".join(sorted(SCHEMA[table]))
        raise StudyError(path, f"{where}.{key}", f"unknown case key (known in {table}: {known})")
    if spec.kind not in ("float", "int"):
        raise StudyError(path, f"{where}.{key}", f"a {spec.kind} key cannot be varied")
    return key, spec.kind == "int"


def _number(path: str | Path, key: str, value: Any, *, integer: bool = False) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise StudyError(path, key, f"must be a number, got {value!r}")
    if not math.isfinite(value):
        raise StudyError(path, key, f"must be finite, got {value!r}")
    if integer and value != int(value):
        raise StudyError(path, key, f"must be a whole number, got {value!r}")
    return float(value)


def _count(path: str | Path, key: str, value: Any, least: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or value < least:
        raise StudyError(path, key, f"must be a whole number >= {least}, got {value!r}")
    return value


def _parameter(path: str | Path, key: str, spec: Any, method: str) -> Parameter:
    key, integer = _case_key(path, "vary", key)
    where = f"vary.{key}"
    if not isinstance(spec, dict):
        raise StudyError(path, where, "must be a table: { values = [...] } or { from, to, count }")
    allowed = {"values", "from", "to", "count", "scale", "distribution", "mean", "std"}
    for k in spec:
        if k not in allowed:
            raise StudyError(
                path, f"{where}.{k}", f"unknown key (known: {', '.join(sorted(allowed))})"
            )
    scale = spec.get("scale", "linear")
    if scale not in ("linear", "log"):
        raise StudyError(path, f"{where}.scale", f'must be "linear" or "log", got {scale!r}')
    log = scale == "log"
    if "distribution" in spec:
        dist = spec["distribution"]
        if dist not in DISTRIBUTIONS:
            raise StudyError(
                path, f"{where}.distribution", f"must be one of {', '.join(DISTRIBUTIONS)}"
            )
        if method == "grid":
            raise StudyError(path, where, "a distribution needs sampling.method lhs or sobol")
        if dist == "normal":
            for k in ("mean", "std"):
                if k not in spec:
                    raise StudyError(path, f"{where}.{k}", "missing (normal distribution)")
            mean = _number(path, f"{where}.mean", spec["mean"])
            std = _number(path, f"{where}.std", spec["std"])
            if std <= 0:
                raise StudyError(path, f"{where}.std", f"must be > 0, got {std}")
            if integer:
                raise StudyError(path, where, "a whole-number key cannot follow a distribution")
            return Parameter(key, distribution="normal", mean=mean, std=std)
    if "values" in spec:
        if method != "grid":
            raise StudyError(path, f"{where}.values", f"{method} sampling needs from/to")
        extra = set(spec) - {"values"}
        if extra:
            raise StudyError(path, where, f"values excludes {', '.join(sorted(extra))}")
        vals = spec["values"]
        if not isinstance(vals, list) or not vals:
            raise StudyError(path, f"{where}.values", "must be a non-empty array of numbers")
        values = tuple(_number(path, f"{where}.values", v, integer=integer) for v in vals)
        return Parameter(key, values=values, integer=integer)
    for k in ("from", "to"):
        if k not in spec:
            raise StudyError(path, f"{where}.{k}", "missing (give values, or from, to and count)")
    lo = _number(path, f"{where}.from", spec["from"], integer=integer)
    hi = _number(path, f"{where}.to", spec["to"], integer=integer)
    if not lo < hi:
        raise StudyError(path, where, f"from must be < to, got {lo} >= {hi}")
    if log and lo <= 0:
        raise StudyError(path, f"{where}.from", 'must be > 0 with scale = "log"')
    if method != "grid":
        if "count" in spec:
            raise StudyError(path, f"{where}.count", "only for grids (lhs/sobol use points)")
        if integer:
            raise StudyError(path, where, "a whole-number key can only be varied on a grid")
        return Parameter(key, low=lo, high=hi, log=log, distribution="uniform")
    if "count" not in spec:
        raise StudyError(path, f"{where}.count", "missing (a grid range needs a count)")
    n = _count(path, f"{where}.count", spec["count"], 1)
    grid = np.geomspace(lo, hi, n) if log else np.linspace(lo, hi, n)
    if integer:
        grid = np.unique(np.round(grid))
    return Parameter(
        key, values=tuple(float(v) for v in grid), low=lo, high=hi, log=log, integer=integer
    )


def study_from_dict(data: dict[str, Any], path: str | Path = "<study>") -> Study:
    """Build and validate a :class:`Study` from the parsed TOML ``data``."""
    for key in data:
        if key not in _TOP_KEYS:
            raise StudyError(path, key, f"unknown key (known: {', '.join(sorted(_TOP_KEYS))})")
    name = data.get("name", Path(str(path)).stem)
    if not isinstance(name, str):
        raise StudyError(path, "name", f"must be a string, got {name!r}")
    # base case: a path relative to the study file, or an inline case table
    if "base" not in data:
        raise StudyError(path, "base", "missing (a case file, relative to the study file)")
    base_spec = data["base"]
    if isinstance(base_spec, str):
        base_path = Path(str(path)).parent / base_spec
        if not base_path.is_file():
            raise StudyError(path, "base", f"no such case file: {base_path}")
        base = load_case(base_path)
    elif isinstance(base_spec, dict):
        base = case_from_dict(base_spec, f"{path} [base]")
    else:
        raise StudyError(path, "base", "must be a case file path or an inline case table")
    compute = data.get("compute")
    if compute not in COMPUTES:
        raise StudyError(path, "compute", f"must be one of {', '.join(COMPUTES)}, got {compute!r}")
    sampling = data.get("sampling", {})
    if not isinstance(sampling, dict):
        raise StudyError(path, "sampling", "must be a table")
    for k in sampling:
        if k not in ("method", "points", "seed"):
            raise StudyError(path, f"sampling.{k}", "unknown key (known: method, points, seed)")
    method = sampling.get("method", "grid")
    if method not in METHODS:
        raise StudyError(
            path, "sampling.method", f"must be one of {', '.join(METHODS)}, got {method!r}"
        )
    points: int | None = None
    seed: int | None = None
    if method == "grid":
        for k in ("points", "seed"):
            if k in sampling:
                raise StudyError(path, f"sampling.{k}", "only for lhs and sobol sampling")
    else:
        if "points" not in sampling:
            raise StudyError(path, "sampling.points", f"missing ({method} sampling)")
        points = _count(path, "sampling.points", sampling["points"], 1)
        if "seed" not in sampling:
            raise StudyError(
                path, "sampling.seed", f"missing ({method} needs it to be reproducible)"
            )
        seed = _count(path, "sampling.seed", sampling["seed"], 0)
    vary = data.get("vary")
    if not isinstance(vary, dict) or not vary:
        raise StudyError(path, "vary", "missing or empty (a table of dotted case keys)")
    parameters = tuple(_parameter(path, k, v, method) for k, v in vary.items())
    fixed_raw = data.get("set", {})
    if not isinstance(fixed_raw, dict):
        raise StudyError(path, "set", "must be a table of dotted case keys")
    fixed: dict[str, Any] = {}
    for k, v in fixed_raw.items():
        k, integer = _case_key(path, "set", k)
        if k in vary:
            raise StudyError(path, f"set.{k}", "is also varied")
        value = _number(path, f"set.{k}", v, integer=integer)
        fixed[k] = int(value) if integer else value
    if fixed:
        try:
            base = replace_dotted(base, fixed)
        except ParameterError as exc:
            raise StudyError(path, f"set.{exc.key}", exc.reason) from None
    critical = data.get("critical_stiffness", False)
    if not isinstance(critical, bool):
        raise StudyError(path, "critical_stiffness", f"must be true or false, got {critical!r}")
    if critical and compute != "periodic":
        raise StudyError(path, "critical_stiffness", 'only with compute = "periodic"')
    objectives_raw = data.get("objectives", {})
    if not isinstance(objectives_raw, dict):
        raise StudyError(path, "objectives", 'must be a table: column = "max" | "min"')
    objectives = []
    for col, sense in objectives_raw.items():
        if sense not in ("max", "min"):
            raise StudyError(path, f"objectives.{col}", f'must be "max" or "min", got {sense!r}')
        objectives.append((col, sense))
    outputs = data.get("outputs", [])
    if not isinstance(outputs, list) or not all(isinstance(o, str) for o in outputs):
        raise StudyError(path, "outputs", "must be an array of output column names")
    return Study(
        path=str(path),
        name=name,
        base=base,
        compute=compute,
        parameters=parameters,
        method=method,
        points=points,
        seed=seed,
        fixed=fixed,
        critical_stiffness=critical,
        objectives=tuple(objectives),
        outputs=tuple(outputs),
    )


def load_study(path: str | Path) -> Study:
    """Read and validate the study file ``path``; raises :class:`StudyError`."""
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except OSError as exc:
        raise StudyError(path, "(file)", f"cannot read: {exc.strerror or exc}") from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise StudyError(path, "(syntax)", f"not valid TOML: {exc}") from None
    return study_from_dict(data, path)


def bundled_study(name: str) -> Path:
    """Path of a study shipped in ``design/studies`` (``"speed-stiffness-map"``)."""
    return Path(__file__).parent / "studies" / f"{name}.toml"


# ---------------------------------------------------------------------------------------
# the plan
# ---------------------------------------------------------------------------------------
def plan(study: Study) -> list[dict[str, float]]:
    """The study's points in their fixed order (dotted key → value)."""
    params = study.parameters
    if study.method == "grid":
        return [
            {p.key: v for p, v in zip(params, combo, strict=True)}
            for combo in itertools.product(*(p.values for p in params))
        ]
    from scipy.stats import qmc

    assert study.points is not None
    d = len(params)
    if study.method == "lhs":
        u = qmc.LatinHypercube(d=d, seed=study.seed).random(study.points)
    else:
        # scrambled Sobol; a sample size that is not a power of 2 loses balance, which
        # scipy warns about: the sample is still a valid low-discrepancy prefix
        sampler = qmc.Sobol(d=d, scramble=True, seed=study.seed)
        m = math.ceil(math.log2(max(study.points, 1)))
        u = sampler.random_base2(m)[: study.points]
    columns = [p.from_unit(u[:, j]) for j, p in enumerate(params)]
    return [
        {p.key: float(columns[j][i]) for j, p in enumerate(params)} for i in range(study.points)
    ]


# ---------------------------------------------------------------------------------------
# the work of one point (pure, top level: ships to any worker)
# ---------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Point:
    """One point of a plan: its position in the plan, what to compute and the values."""

    index: int
    compute: str  # one of COMPUTES
    values: tuple[tuple[str, float], ...]  # (dotted key, value) in the study's key order
    critical_stiffness: bool = False


@dataclass
class Warm:
    """The periodic model carried along one group of points (see :func:`evaluate_group`)."""

    model: Any = None  # models.periodic.SteadyStateModel
    frame: Case | None = None  # the model's case with k, b and ω blanked


def _frame(case: Case) -> Case:
    """``case`` without the parameters a SteadyStateModel re-solves for (k, b, ω)."""
    return dataclasses.replace(
        case,
        manipulator=dataclasses.replace(case.manipulator, stiffness=1.0, damping=0.0),
        actuator=dataclasses.replace(case.actuator, speed=1.0),
    )


def _periodic(
    case: Case, critical: bool, warm: Warm | None = None
) -> tuple[dict[str, Any], str, str]:
    from centripush.models.periodic import (
        SteadyStateModel,
        critical_stiffness,
        periodic_json,
        periodic_orbit,
    )

    if warm is None:
        res = periodic_orbit(case, derivatives=False)
    elif warm.model is not None and warm.frame == _frame(case):
        try:
            res = warm.model.solve(
                case.manipulator.stiffness, case.manipulator.damping, case.actuator.speed
            )
        except Exception:
            warm.model = None  # the next point starts cold
            raise
    else:
        warm.model, warm.frame = None, None
        model = SteadyStateModel(case, derivatives=False)
        warm.model, warm.frame = model, _frame(case)
        last = model.last
        assert last is not None
        res = last
    kc = None
    if critical:
        value = critical_stiffness(case, case.requirements.detachment)
        kc = None if math.isnan(value) else value
    status = {
        "ok": "ok",
        "below_onset": "infeasible",
        "liftoff": "infeasible",
        "detached": "infeasible",
        "failed": "solver_failure",
    }[res.status]
    message = res.message if res.status == "ok" else f"{res.status}: {res.message}"
    return periodic_json(res, kc), status, message


def _optimise(case: Case) -> tuple[dict[str, Any], str, str]:
    from centripush.design.workflow import design_case_outcome

    outcome = design_case_outcome(case)
    data = outcome.to_dict()
    res = outcome.compliance
    if res.status == "infeasible":
        return data, "infeasible", res.message
    if res.status != "optimal":
        return data, "solver_failure", res.message
    if not data["verified_ok"]:
        failed = [c["name"] for c in data["checks"] if not c["ok"]]
        return data, "verification_mismatch", "not verified: " + ", ".join(failed)
    return data, "ok", res.message


def compute_outputs(
    case: Case, compute: str, critical: bool = False, warm: Warm | None = None
) -> tuple[dict[str, Any], str, str]:
    """The subcommand JSON of ``compute`` at ``case``, with a status and a message.

    ``warm`` (periodic only): the model carried along a group of points.
    """
    if compute == "limits":
        from centripush.design.commands.limits import limits_json

        return limits_json(case), "ok", ""
    if compute == "periodic":
        return _periodic(case, critical, warm)
    if compute == "simulate":
        from centripush.models.hybrid import simulate, simulation_json

        res = simulate(case)
        return simulation_json(res), "ok", ""
    if compute == "optimise":
        return _optimise(case)
    raise ValueError(f"unknown compute {compute!r}")


def evaluate_point(case: Case, point: Point, warm: Warm | None = None) -> dict[str, Any]:
    """The record of one point: a pure function of the base case and the point.

    ``warm``: the state of the group this point is solved in (:func:`evaluate_group`);
    None solves the point on its own (cold).

    Returns ``{"index", "values", "outputs", "status", "message", "wall_time"}`` with
    plain JSON types (``outputs`` the subcommand's JSON, None on an exception).  Never
    raises for a bad point: invalid values are ``bad_input``, model input errors too,
    anything else the models raise is ``solver_failure``.
    """
    start = time.perf_counter()
    outputs: dict[str, Any] | None = None
    try:
        here = replace_dotted(case, dict(point.values))
    except (ParameterError, TypeError, ValueError) as exc:
        status, message = "bad_input", _describe(exc)
    else:
        try:
            outputs, status, message = compute_outputs(
                here, point.compute, point.critical_stiffness, warm
            )
        except (ParameterError, ValueError) as exc:
            status, message = "bad_input", _describe(exc)
        except Exception as exc:  # a failing point is a result, never the end of a study
            status, message = "solver_failure", _describe(exc)
    return {
        "index": point.index,
        "values": dict(point.values),
        "outputs": None if outputs is None else jsonable(outputs),
        "status": status,
        "message": message,
        "wall_time": time.perf_counter() - start,
    }


def _describe(exc: BaseException) -> str:
    if isinstance(exc, ParameterError):
        return f"{exc.key}: {exc.reason}"
    return f"{type(exc).__name__}: {exc}".replace("\n", " ")


def evaluate_group(case: Case, points: Sequence[Point]) -> list[dict[str, Any]]:
    """The records of a group of points solved in order, warm along it.

    A pure function of the base case and the group (one task for a worker): the first
    point is solved cold, each next one from the model its predecessor left (periodic
    points that differ only in k, b or ω; any other change starts cold again).
    """
    warm = Warm() if len(points) > 1 else None
    return [evaluate_point(case, p, warm) for p in points]


def points_of(study: Study) -> list[Point]:
    """The plan as :class:`Point` objects (what :func:`evaluate_point` takes)."""
    return [
        Point(i, study.compute, tuple(p.items()), study.critical_stiffness)
        for i, p in enumerate(plan(study))
    ]


def groups_of(study: Study) -> list[tuple[Point, ...]]:
    """The plan's points as the tasks :func:`evaluate_group` solves, in plan order.

    A ``periodic`` grid whose last parameter is k, b or ω: each line along that
    parameter cut into runs of at most ``WARM_GROUP`` points; otherwise one point per
    task.  Fixed by the plan alone.
    """
    points = points_of(study)
    last = study.parameters[-1] if study.parameters else None
    if study.compute != "periodic" or study.method != "grid" or last is None:
        return [(p,) for p in points]
    if last.key not in WARM_KEYS:
        return [(p,) for p in points]
    line = len(last.values)
    pieces = math.ceil(line / WARM_GROUP)
    groups: list[tuple[Point, ...]] = []
    for start in range(0, len(points), line):
        run = points[start : start + line]
        for cut in np.array_split(np.arange(len(run)), pieces):
            groups.append(tuple(run[int(i)] for i in cut))
    return groups


# ---------------------------------------------------------------------------------------
# crash-safe storage of finished points
# ---------------------------------------------------------------------------------------
def fingerprint(study: Study) -> str:
    """A hash of everything that decides the rows: base case, compute and the plan."""
    spec = {
        "base": repr(study.base),
        "compute": study.compute,
        "critical_stiffness": study.critical_stiffness,
        "plan": plan(study),
    }
    return hashlib.sha256(json.dumps(spec, sort_keys=True).encode()).hexdigest()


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
        if meta.exists():
            old = json.loads(meta.read_text(encoding="utf-8")).get("fingerprint")
            if old != fp and self.path.exists() and self.path.stat().st_size > 0:
                raise StudyError(
                    study.path,
                    "(out)",
                    f"{self.dir} holds the points of another study (or of this one before "
                    "it changed); choose another --out or delete the folder",
                )
        atomic_write(meta, json.dumps({"study": study.path, "fingerprint": fp}) + "\n")
        self.done: dict[int, dict[str, Any]] = {}
        if self.path.exists():
            self._read()
        self._fh = open(self.path, "ab")

    def _read(self) -> None:
        data = self.path.read_bytes()
        end = data.rfind(b"\n") + 1
        if end < len(data):  # a torn last line: drop it
            with open(self.path, "r+b") as fh:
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


# ---------------------------------------------------------------------------------------
# execution: serial, local process pool or Dask, one code path
# ---------------------------------------------------------------------------------------
@dataclass(frozen=True)
class RunSummary:
    """What one :func:`run_study` call did."""

    out_dir: Path
    results: Path  # results.csv
    records: list[dict[str, Any]]  # every point, plan order
    computed: int  # points computed in this call
    skipped: int  # points found finished in the folder
    counts: dict[str, int]  # points per status
    wall_time: float  # s, of this call


def _dask_executor(scheduler: str, workers: int | None) -> tuple[cf.Executor, Callable[[], None]]:
    """A ``concurrent.futures`` executor on a Dask cluster, and how to shut it down.

    ``scheduler`` is a scheduler address (``tcp://host:8786``) or ``"local"`` for a local
    cluster of ``workers`` single-threaded worker processes.
    """
    import logging

    from distributed import Client, LocalCluster

    if scheduler == "local":
        cluster = LocalCluster(
            n_workers=workers or os.cpu_count() or 1,
            threads_per_worker=1,
            processes=True,
            dashboard_address=None,
            silence_logs=logging.ERROR,
        )
        client = Client(cluster)

        def close() -> None:
            client.close()
            cluster.close()

    else:
        client = Client(scheduler)

        def close() -> None:
            client.close()

    return client.get_executor(pure=False), close


def run_study(
    study: Study,
    out_dir: str | Path,
    *,
    workers: int | None = None,
    scheduler: str | None = None,
    on_progress: Callable[[int, int], None] | None = None,
) -> RunSummary:
    """Run the points of ``study`` not yet in ``out_dir``, then write ``results.csv``.

    ``workers``: 1 runs in this process; otherwise a local ``ProcessPoolExecutor`` of
    ``workers`` processes (default: the CPU count).  ``scheduler``: a Dask scheduler
    address, or ``"local"`` for a local Dask cluster of ``workers`` processes: the same
    submit / as-completed loop runs on Dask's ``concurrent.futures`` executor.
    ``on_progress(done, total)`` is called after every finished point.
    """
    start = time.perf_counter()
    points = points_of(study)
    store = PointStore(out_dir, study)
    # a group with a missing point is solved whole (its warm chain is fixed); only the
    # missing points are stored
    todo = [g for g in groups_of(study) if any(p.index not in store.done for p in g)]
    total = sum(p.index not in store.done for g in todo for p in g)
    skipped = len(points) - total
    done = 0

    def finish(records: list[dict[str, Any]]) -> None:
        nonlocal done
        new = [r for r in records if int(r["index"]) not in store.done]
        store.append(new)
        done += len(new)
        if on_progress:
            on_progress(done, total)

    try:
        if on_progress:
            on_progress(0, total)
        if todo and scheduler is None and workers == 1:
            for group in todo:
                finish(evaluate_group(study.base, group))
        elif todo:
            close: Callable[[], None]
            if scheduler is not None:
                executor, close = _dask_executor(scheduler, workers)
            else:
                executor = cf.ProcessPoolExecutor(max_workers=workers)
                close = executor.shutdown
            try:
                futures = [executor.submit(evaluate_group, study.base, g) for g in todo]
                for fut in cf.as_completed(futures):
                    finish(fut.result())
            finally:
                close()
    finally:
        store.close()
    records = [store.done[p.index] for p in points]
    results = atomic_write(Path(out_dir) / RESULTS_FILE, results_csv(study, records))
    counts = {s: 0 for s in STATUSES}
    for r in records:
        counts[r["status"]] = counts.get(r["status"], 0) + 1
    return RunSummary(
        Path(out_dir), results, records, total, skipped, counts, time.perf_counter() - start
    )


# ---------------------------------------------------------------------------------------
# the table
# ---------------------------------------------------------------------------------------
def flatten(data: dict[str, Any] | None, prefix: str = "") -> dict[str, Any]:
    """Nested dicts to dotted keys (``steady.mean_force``); lists stay as values."""
    out: dict[str, Any] = {}
    for key, value in (data or {}).items():
        name = f"{prefix}{key}"
        if isinstance(value, dict):
            out.update(flatten(value, name + "."))
        else:
            out[name] = value
    return out


def output_columns(records: Iterable[dict[str, Any]]) -> list[str]:
    """The output columns: every flattened key in first-seen order over the records.

    A key that is None in some record and a table in another (``steady`` of a run
    without a steady state) is represented by its dotted sub-keys only.
    """
    seen: dict[str, None] = {}
    for r in records:
        for k in flatten(r.get("outputs")):
            seen.setdefault(k, None)
    keys = list(seen)
    return [k for k in keys if not any(o.startswith(k + ".") for o in keys)]


def _cell(value: Any) -> str:
    if value is None:
        return ""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return repr(value)  # shortest exact round trip
    if isinstance(value, int | str):
        return str(value)
    return json.dumps(value, sort_keys=True)  # lists of constraints, checks


def table(study: Study, records: Sequence[dict[str, Any]]) -> tuple[list[str], list[list[str]]]:
    """Header and rows of the results table (MODEL.md §9), rows in plan order."""
    outs = output_columns(records)
    header = [*study.keys, *outs, "status", "message", "wall_time"]
    rows = []
    for r in sorted(records, key=lambda r: int(r["index"])):
        flat = flatten(r.get("outputs"))
        rows.append(
            [_cell(r["values"][k]) for k in study.keys]
            + [_cell(flat.get(k)) for k in outs]
            + [r["status"], r["message"], _cell(float(r["wall_time"]))]
        )
    return header, rows


def results_csv(study: Study, records: Sequence[dict[str, Any]]) -> str:
    """``results.csv`` text."""
    header, rows = table(study, records)
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(header)
    writer.writerows(rows)
    return buf.getvalue()


def read_results(path: str | Path) -> list[dict[str, str]]:
    """``results.csv`` as a list of dicts of cell text (column → text)."""
    with open(path, newline="", encoding="utf-8") as fh:
        return list(csv.DictReader(fh))


def column(records: Sequence[dict[str, Any]], key: str) -> np.ndarray:
    """One column as floats over records (inputs or outputs; nan where missing)."""
    out = np.full(len(records), math.nan)
    for i, r in enumerate(records):
        v = r["values"].get(key, flatten(r.get("outputs")).get(key))
        if isinstance(v, int | float) and not isinstance(v, bool):
            out[i] = float(v)
    return out


def pareto_front(objs: np.ndarray) -> np.ndarray:
    """Indices of the non-dominated rows of ``objs`` (n × 2, both to be minimised)."""
    idx = [
        i
        for i in range(len(objs))
        if not np.any(np.all(objs <= objs[i], axis=1) & np.any(objs < objs[i], axis=1))
    ]
    return np.array(sorted(idx, key=lambda i: tuple(objs[i])), dtype=int)


# ---------------------------------------------------------------------------------------
# figures and the study report
# ---------------------------------------------------------------------------------------
def figure_outputs(study: Study, records: Sequence[dict[str, Any]]) -> list[str]:
    """The numeric output columns the figures show."""
    present = set(output_columns(records))
    wanted = study.outputs or HEADLINE[study.compute]
    return [c for c in wanted if c in present]


def shape(study: Study) -> str:
    """ "lines" (one parameter), "map" (two on a grid) or "scatter" (anything else)."""
    if len(study.parameters) == 1:
        return "lines"
    if len(study.parameters) == 2 and study.method == "grid":
        return "map"
    return "scatter"


def _axis(ax: Any, p: Parameter, which: str) -> None:
    getattr(ax, f"set_{which}label")(p.key)
    if p.log:
        getattr(ax, f"set_{which}scale")("log")


def study_figures(study: Study, records: Sequence[dict[str, Any]]) -> list[Any]:
    """Figures chosen by the study's shape (+ a Pareto front with two objectives)."""
    import matplotlib.pyplot as plt

    from centripush.design.report_kit import Figure

    outs = figure_outputs(study, records)
    ok = np.array([r["status"] == "ok" for r in records])
    figs: list[Figure] = []
    kind = shape(study)
    if kind == "lines" and outs:
        p = study.parameters[0]
        x = column(records, p.key)
        order = np.argsort(x, kind="stable")
        fig, axes = plt.subplots(len(outs), 1, figsize=(6.0, 2.2 * len(outs)), sharex=True)
        for ax, name in zip(np.atleast_1d(axes), outs, strict=True):
            y = np.where(ok, column(records, name), np.nan)
            ax.plot(x[order], y[order], ".-" if study.method == "grid" else ".")
            bad = ~ok
            if np.any(bad):
                ax.plot(
                    x[bad],
                    np.full(bad.sum(), np.nanmin(y) if np.any(ok) else 0.0),
                    "x",
                    color="C3",
                    label="failed point",
                )
                ax.legend(loc="best", fontsize="small")
            ax.set_ylabel(name)
            ax.grid(True, alpha=0.3)
            if p.log:
                ax.set_xscale("log")
        np.atleast_1d(axes)[-1].set_xlabel(p.key)
        fig.tight_layout()
        figs.append(Figure("study-lines", fig, f"Outputs against {p.key} (ok points)."))
    elif kind == "map":
        px, py = study.parameters  # first key slowest: rows of the grid
        nx, ny = len(px.values), len(py.values)
        for name in outs:
            z = np.where(ok, column(records, name), np.nan).reshape(nx, ny)
            fig, ax = plt.subplots(figsize=(6.0, 4.5))
            mesh = ax.pcolormesh(
                np.array(px.values),
                np.array(py.values),
                np.ma.masked_invalid(z.T),
                shading="nearest",
            )
            fig.colorbar(mesh, ax=ax, label=name)
            failed = ~ok.reshape(nx, ny)
            if np.any(failed):
                gx, gy = np.meshgrid(px.values, py.values, indexing="ij")
                ax.plot(gx[failed], gy[failed], "x", color="0.5", ms=3, label="failed point")
                ax.legend(loc="upper left", fontsize="small")
            _axis(ax, px, "x")
            _axis(ax, py, "y")
            ax.set_title(name)
            fig.tight_layout()
            stem = "map-" + name.replace(".", "-")
            figs.append(Figure(stem, fig, f"{name} over {px.key} × {py.key}; × = failed point."))
    else:
        cols = [*study.keys, *outs]
        n = len(cols)
        data = [
            np.where(ok, column(records, c), np.nan) if c in outs else column(records, c)
            for c in cols
        ]
        fig, axes = plt.subplots(n, n, figsize=(1.8 * n + 1, 1.8 * n + 1), squeeze=False)
        for i, j in itertools.product(range(n), range(n)):
            ax = axes[i][j]
            if i == j:
                v = data[i][np.isfinite(data[i])]
                ax.hist(v, bins=20, color="C0")
            else:
                ax.plot(data[j], data[i], ".", ms=3)
            if i == n - 1:
                ax.set_xlabel(cols[j], fontsize="small")
            if j == 0:
                ax.set_ylabel(cols[i], fontsize="small")
            ax.tick_params(labelsize="x-small")
        fig.tight_layout()
        figs.append(
            Figure("scatter-matrix", fig, "Scatter matrix of inputs and outputs (ok points).")
        )
    if len(study.objectives) == 2:
        figs.extend(_pareto_figure(study, records))
    return figs


def _objective_matrix(
    study: Study, records: Sequence[dict[str, Any]]
) -> tuple[np.ndarray, np.ndarray]:
    """Ok points with finite objectives: (indices into records, n × 2 to minimise)."""
    ok = np.array([r["status"] == "ok" for r in records], dtype=bool)
    cols = [column(records, c) * (-1.0 if s == "max" else 1.0) for c, s in study.objectives]
    objs = np.column_stack(cols) if cols else np.zeros((len(records), 0))
    keep = np.flatnonzero(ok & np.all(np.isfinite(objs), axis=1))
    return keep, objs[keep]


def _pareto_figure(study: Study, records: Sequence[dict[str, Any]]) -> list[Any]:
    import matplotlib.pyplot as plt

    from centripush.design.report_kit import Figure

    keep, objs = _objective_matrix(study, records)
    if len(keep) == 0:
        return []
    front = pareto_front(objs)
    (c0, _), (c1, _) = study.objectives
    x, y = column(records, c0)[keep], column(records, c1)[keep]
    fig, ax = plt.subplots(figsize=(6.0, 4.5))
    ax.plot(x, y, ".", color="0.6", label="ok points")
    ax.plot(x[front], y[front], "o-", color="C3", label="Pareto front")
    ax.set_xlabel(f"{c0} ({study.objectives[0][1]})")
    ax.set_ylabel(f"{c1} ({study.objectives[1][1]})")
    ax.legend(loc="best")
    ax.grid(True, alpha=0.3)
    fig.tight_layout()
    return [Figure("pareto", fig, f"Pareto front of {c0} and {c1} over the ok points.")]


def _fmt(v: Any) -> str:
    if isinstance(v, float):
        return f"{v:.5g}"
    return "" if v is None else str(v)


def study_sections(study: Study, records: Sequence[dict[str, Any]]) -> list[Any]:
    """The sections of the study report: plan, summary, figures, spread, best points."""
    from centripush.design.report_kit import Section, Table

    counts = {s: 0 for s in STATUSES}
    for r in records:
        counts[r["status"]] = counts.get(r["status"], 0) + 1
    plan_text = (
        f"Base case **{study.base.name}**, compute `{study.compute}`, "
        f"{len(records)} points ({study.method}"
        + (f", seed {study.seed}" if study.seed is not None else "")
        + ")."
    )
    prow = []
    for p in study.parameters:
        if p.distribution == "normal":
            how = f"normal, mean {p.mean:g}, std {p.std:g}"
        elif study.method == "grid":
            how = f"{len(p.values)} values in [{min(p.values):g}, {max(p.values):g}]" + (
                ", geometric" if p.log else ""
            )
        else:
            how = f"{'log-' if p.log else ''}uniform in [{p.low:g}, {p.high:g}]"
        prow.append([f"`{p.key}`", how])
    fixed = ", ".join(f"`{k}` = {v:g}" for k, v in study.fixed.items())
    blocks: list[Any] = [plan_text, Table(["parameter", "values"], prow, "Varied case keys.")]
    if fixed:
        blocks.append(f"Set at every point: {fixed}.")
    blocks.append(
        Table(
            ["status", "points"],
            [[s, str(n)] for s, n in counts.items()],
            "Points by status (failure kinds: infeasible, solver_failure, "
            "verification_mismatch, bad_input).",
        )
    )
    sections = [Section("Study", blocks)]
    sections.append(Section("Figures", list(study_figures(study, records))))
    outs = figure_outputs(study, records)
    ok = [r for r in records if r["status"] == "ok"]
    rows = []
    for name in outs:
        v = column(ok, name)
        v = v[np.isfinite(v)]
        if len(v) == 0:
            continue
        q = np.percentile(v, [0, 5, 50, 95, 100])
        rows.append(
            [name, *(f"{x:.5g}" for x in (np.mean(v), np.std(v))), *(f"{x:.5g}" for x in q)]
        )
    spread: list[Any] = [
        Table(
            ["output", "mean", "std", "min", "5 %", "median", "95 %", "max"],
            rows,
            f"Spread over the {len(ok)} ok points (SI units).",
        )
    ]
    if len(ok) < len(records):
        spread.append(
            f"{len(records) - len(ok)} of {len(records)} points failed "
            f"({', '.join(f'{n} {s}' for s, n in counts.items() if n and s != 'ok')}); for a "
            "periodic study `infeasible` includes detachment of the tip."
        )
    sections.append(Section("Spread of the outputs", spread))
    best = _best_points(study, records)
    if best is not None:
        sections.append(Section("Best points", [best]))
    failed = [r for r in records if r["status"] != "ok"][:20]
    if failed:
        frows = [
            [
                str(r["index"]),
                *(_fmt(r["values"][k]) for k in study.keys),
                r["status"],
                r["message"],
            ]
            for r in failed
        ]
        sections.append(
            Section(
                "Failed points",
                [Table(["#", *study.keys, "status", "message"], frows, "First 20 failed points.")],
            )
        )
    return sections


def _best_points(study: Study, records: Sequence[dict[str, Any]]) -> Any:
    from centripush.design.report_kit import Table

    if not study.objectives:
        return None
    keep, objs = _objective_matrix(study, records)
    if len(keep) == 0:
        return "No ok point has finite objectives."
    if len(study.objectives) == 2:
        chosen = keep[pareto_front(objs)]
        caption = "The Pareto front (non-dominated ok points)."
    else:
        order = np.lexsort(objs.T[::-1])
        chosen = keep[order[:10]]
        caption = "The 10 best ok points by " + ", then ".join(
            f"{c} ({s})" for c, s in study.objectives
        )
    cols = [*study.keys, *(c for c, _ in study.objectives)]
    rows = [
        [str(records[i]["index"]), *(_fmt(column([records[i]], c)[0]) for c in cols)]
        for i in chosen
    ]
    return Table(["#", *cols], rows, caption)


def write_report(study: Study, records: Sequence[dict[str, Any]], out_dir: str | Path) -> Path:
    """The study report (``report.html`` + ``report.md``) in ``out_dir``; returns the HTML."""
    from centripush.design.report_kit import render_report

    html_path, _ = render_report(f"Study {study.name}", study_sections(study, records), out_dir)
    return html_path
