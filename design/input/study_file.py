"""The study file: TOML → a validated :class:`Study` (``docs/study-file.md``).

A study names a base case, what to compute at each point (``limits``, ``periodic``,
``simulate`` or ``optimise``), the case keys to vary (``[vary]``) and how to choose
their values (``[sampling]``: grid, Latin hypercube or scrambled Sobol).  Optional keys:
``name``, an inline ``base`` case table, ``design = "optimise"`` (start from the design
the main job chooses for the base case), ``[set]`` (keys given one value at every
point), ``critical_stiffness``, ``[objectives]`` and ``outputs``; a ``[vary]`` entry may
have ``scale = "log"`` or, with lhs/sobol, be a ``normal`` or ``uniform`` distribution.
:data:`STUDY_KEYS` and :data:`VARY_KEYS` describe every key; ``docs/study-file.md`` is
generated from them.

Every mistake is a :class:`StudyError` ``FILE: KEY: REASON`` on one line.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from scipy import stats

from centripush.design.input.case import SCHEMA, CaseError, case_from_dict, load_case
from centripush.design.input.files import DESIGN_FOLDER, number, read_toml, shown
from centripush.design.input.json_keys import COMMAND_KEYS
from centripush.models.parameters import Case, ParameterError, replace_dotted
from centripush.problems.compliance import with_design
from centripush.problems.workflow.main_job import design_case

__all__ = [
    "COMPUTES",
    "DISTRIBUTIONS",
    "METHODS",
    "STUDY_KEYS",
    "VARY_KEYS",
    "Parameter",
    "Study",
    "StudyError",
    "bundled_study",
    "load_study",
    "study_from_dict",
]

COMPUTES = ("limits", "periodic", "simulate", "optimise")
METHODS = ("grid", "lhs", "sobol")
DISTRIBUTIONS = ("normal", "uniform")

#: largest sampling.points, grid count and number of points of a study (a grid's
#: product of counts too, checked before the plan is built): each point is a model run,
#: and a plan beyond this is a typo, not a study
MAX_POINTS = 100_000

#: every top-level key of a study file: (key, type, default, meaning)
STUDY_KEYS: tuple[tuple[str, str, str, str], ...] = (
    ("name", "str", "the file's stem", "the study's name in its report"),
    (
        "base",
        "str or table",
        "required",
        "the base case: a case file path relative to the study file, or an inline case "
        "(the tables of a case file: `[base.platform]`, `[base.actuator]`, ...)",
    ),
    ("compute", "str", "required", "what each point computes: " + ", ".join(COMPUTES)),
    (
        "design",
        "str",
        "none",
        '`"optimise"`: first run the main job (`centripush optimise`) on the base case, '
        "which needs `requirements.mean_force`, and set the chosen k, b and ω at every "
        "point (before `[set]` and the varied keys); the report names the design",
    ),
    (
        "vary",
        "table",
        "required",
        "dotted case keys (float or int keys) to vary, each a table (see below)",
    ),
    ("sampling.method", "str", "`grid`", "grid, lhs (Latin hypercube) or sobol (scrambled Sobol)"),
    (
        "sampling.points",
        f"int in [1, {MAX_POINTS}]",
        "required for lhs/sobol",
        "sample size (lhs, sobol only)",
    ),
    (
        "sampling.seed",
        "int >= 0",
        "required for lhs/sobol",
        "seed of the sampler (lhs, sobol only): the plan is reproducible",
    ),
    (
        "set",
        "table",
        "none",
        "dotted case keys given one value at every point (applied before the varied keys, "
        "not a column of the table)",
    ),
    (
        "critical_stiffness",
        "bool",
        "false",
        "compute k_c(ω) at each `periodic` point (a bracketing search of many orbits); "
        "otherwise the column `critical_stiffness` stays empty",
    ),
    (
        "objectives",
        "table",
        "none",
        'output columns to rank points by, each `"max"` or `"min"`; two objectives give a '
        "Pareto front in the report",
    ),
    (
        "outputs",
        "array of str",
        "the headline outputs of `compute`",
        "the output columns the report's figures show",
    ),
)

#: the keys of one ``[vary]`` entry: (key, type, meaning)
VARY_KEYS: tuple[tuple[str, str, str], ...] = (
    ("values", "array of numbers", "explicit grid values (grid only; excludes every other key)"),
    ("from", "number", "low end of a range (grid with `count`; lhs/sobol: uniform range)"),
    ("to", "number", "high end of a range (> from)"),
    (
        "count",
        f"int in [1, {MAX_POINTS}]",
        "grid points in the range (grid only); the product of a grid's counts (its "
        f"number of points) is at most {MAX_POINTS} too",
    ),
    (
        "scale",
        "str",
        '`"linear"` (default) or `"log"`: geometric spacing on a grid, log-uniform sampling '
        "with lhs/sobol (from > 0)",
    ),
    (
        "distribution",
        "str",
        '`"normal"` (with `mean`, `std`) or `"uniform"` (with `from`, `to`); lhs/sobol only: '
        "the unit sample is mapped through the inverse CDF",
    ),
    ("mean", "number", "mean of a normal distribution, unit of the key"),
    ("std", "number > 0", "standard deviation of a normal distribution, unit of the key"),
)


class StudyError(CaseError):
    """A study file that cannot be used: ``FILE: KEY: REASON``."""


@dataclass(frozen=True)
class Parameter:
    """One varied case key and how its values are chosen."""

    key: str  # dotted case key, e.g. "actuator.speed"
    values: tuple[float, ...] = ()  # grid values (explicit or from a range; ints if integer)
    low: float | None = None  # range, for lhs/sobol (uniform or log-uniform)
    high: float | None = None
    log: bool = False  # geometric spacing / log-uniform sampling
    distribution: str | None = None  # "normal" | "uniform" (lhs/sobol only)
    mean: float | None = None  # normal distribution, units of the key
    std: float | None = None
    integer: bool = False  # the key is a whole number (actuator.motors)

    def from_unit(self, u: np.ndarray) -> np.ndarray:
        """Map unit-cube samples u in [0, 1) to this parameter's values."""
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
    design: str | None = None  # "optimise": the base case holds the optimised k, b, ω
    design_note: str = ""  # what the report says about that design

    @property
    def keys(self) -> tuple[str, ...]:
        """The varied dotted keys, in the order of the table's first columns."""
        return tuple(p.key for p in self.parameters)


_TOP_KEYS = {
    "name",
    "base",
    "compute",
    "design",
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
    out = number(StudyError, path, key, value, "value")
    if integer and out != int(out):
        raise StudyError(path, key, f"must be a whole number, got {shown(value)}")
    return out


def _count(path: str | Path, key: str, value: Any, least: int, most: int = MAX_POINTS) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or not least <= value <= most:
        raise StudyError(
            path, key, f"must be a whole number >= {least} and <= {most}, got {shown(value)}"
        )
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
        raise StudyError(path, f"{where}.scale", f'must be "linear" or "log", got {shown(scale)}')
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
        return Parameter(key, values=_typed(values, integer), integer=integer)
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
    return Parameter(key, values=_typed(grid, integer), low=lo, high=hi, log=log, integer=integer)


def _typed(values: Any, integer: bool) -> tuple[float, ...]:
    """The values of a varied key as the case schema types the key (``Spec("int")``:
    ``actuator.motors`` is a whole number, and a point must give it as an int)."""
    return tuple(int(v) if integer else float(v) for v in values)


def study_from_dict(data: dict[str, Any], path: str | Path = "<study>") -> Study:
    """Build and validate a :class:`Study` from the parsed TOML ``data``."""
    for key in data:
        if key not in _TOP_KEYS:
            raise StudyError(path, key, f"unknown key (known: {', '.join(sorted(_TOP_KEYS))})")
    name = data.get("name", Path(str(path)).stem)
    if not isinstance(name, str):
        raise StudyError(path, "name", f"must be a string, got {shown(name)}")
    if not name or name in (".", "..") or any(c in name for c in "/\\\0") or name != name.strip():
        raise StudyError(
            path, "name", f"must be a plain folder name (no /, \\ or ..), got {shown(name)}"
        )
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
    design = data.get("design")
    design_note = ""
    if design is not None:
        base, design_note = _optimised_base(path, base, design)
    compute = data.get("compute")
    if compute not in COMPUTES:
        raise StudyError(
            path, "compute", f"must be one of {', '.join(COMPUTES)}, got {shown(compute)}"
        )
    sampling = data.get("sampling", {})
    if not isinstance(sampling, dict):
        raise StudyError(path, "sampling", "must be a table")
    for k in sampling:
        if k not in ("method", "points", "seed"):
            raise StudyError(path, f"sampling.{k}", "unknown key (known: method, points, seed)")
    method = sampling.get("method", "grid")
    if method not in METHODS:
        raise StudyError(
            path, "sampling.method", f"must be one of {', '.join(METHODS)}, got {shown(method)}"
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
        seed = _count(path, "sampling.seed", sampling["seed"], 0, 2**32 - 1)
    vary = data.get("vary")
    if not isinstance(vary, dict) or not vary:
        raise StudyError(path, "vary", "missing or empty (a table of dotted case keys)")
    parameters = tuple(_parameter(path, k, v, method) for k, v in vary.items())
    if method == "grid":
        total = math.prod(len(p.values) for p in parameters)
        if total > MAX_POINTS:
            counts = " x ".join(str(len(p.values)) for p in parameters)
            raise StudyError(
                path,
                "vary",
                f"the grid has {counts} = {total} points, more than {MAX_POINTS} "
                "(a study's largest plan)",
            )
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
        raise StudyError(
            path, "critical_stiffness", f"must be true or false, got {shown(critical)}"
        )
    if critical and compute != "periodic":
        raise StudyError(path, "critical_stiffness", 'only with compute = "periodic"')
    objectives_raw = data.get("objectives", {})
    if not isinstance(objectives_raw, dict):
        raise StudyError(path, "objectives", 'must be a table: column = "max" | "min"')
    objectives = []
    for col, sense in objectives_raw.items():
        if sense not in ("max", "min"):
            raise StudyError(
                path, f"objectives.{col}", f'must be "max" or "min", got {shown(sense)}'
            )
        objectives.append((col, sense))
    outputs = data.get("outputs", [])
    if not isinstance(outputs, list) or not all(isinstance(o, str) for o in outputs):
        raise StudyError(path, "outputs", "must be an array of output column names")
    columns = {k for k, _, _ in COMMAND_KEYS[compute]} | {p.key for p in parameters}
    for where, col in [
        *((f"objectives.{c}", c) for c, _ in objectives),
        *(("outputs", o) for o in outputs),
    ]:
        if col not in columns:
            raise StudyError(
                path,
                where,
                f"{shown(col)} is not a column of a {compute} study "
                f"(columns: the varied keys and the {compute} JSON keys of docs/json.md)",
            )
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
        design=design,
        design_note=design_note,
    )


def _optimised_base(path: str | Path, base: Case, design: Any) -> tuple[Case, str]:
    """``design = "optimise"``: the base case at the design the main job chooses."""
    if design != "optimise":
        raise StudyError(path, "design", f'must be "optimise", got {design!r}')
    if base.requirements.mean_force is None:
        raise StudyError(path, "design", "needs requirements.mean_force in the base case")
    outcome = design_case(base)
    if not outcome.compliance.ok:
        raise StudyError(
            path, "design", f"optimise: {outcome.status.value}: {outcome.compliance.message}"
        )
    d = outcome.compliance.design
    note = (
        f"The design is the one `centripush optimise` chooses for the base case "
        f"({outcome.status.value}): k = {d['stiffness']:.5g} N/m, b = {d['damping']:.5g} N·s/m, "
        f"ω = {d['speed']:.5g} rad/s."
    )
    return with_design(base, d), note


def load_study(path: str | Path) -> Study:
    """Read and validate the study file ``path``; raises :class:`StudyError`."""
    return study_from_dict(read_toml(path, StudyError), path)


def bundled_study(name: str) -> Path:
    """Path of a study shipped in ``design/studies`` (``"speed-stiffness-map"``)."""
    return DESIGN_FOLDER / "studies" / f"{name}.toml"
