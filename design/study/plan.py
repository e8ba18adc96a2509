"""The plan of a study: its points in a fixed order, and the tasks they are solved in.

A grid is the Cartesian product of the parameters' values with the first ``[vary]``
key varying slowest; lhs and sobol draw ``points`` samples of the unit cube with
``scipy.stats.qmc`` (seeded) and map them to the parameters' ranges or distributions
(:meth:`Parameter.from_unit`).

Warm groups: in a ``periodic`` grid whose last (fastest-varying) parameter is one of
:data:`WARM_KEYS` (k, b, ω and the platform values of the model's parameter vector:
masses, unbalance, friction), each grid line is cut into runs of at most
:data:`WARM_GROUP` consecutive points, solved as one task along which one
``SteadyStateModel`` is carried (:func:`centripush.design.study.evaluate.evaluate_group`).
A scattered (lhs, sobol) ``periodic`` study that varies only :data:`WARM_KEYS` is ordered
into a chain of near neighbours (:func:`neighbour_chain`: the points along a Hilbert
curve through their per-parameter ranks) and the chain cut into runs of
:func:`chain_run` points (:data:`WARM_CHAIN`, longer in a plan of more than
:data:`CHAIN_RUNS` such runs), so each run is warm as a grid line is (longer runs than a
grid line's: a scattered plan has no lines, and each run's cold start costs as much as
hundreds of warm points).
The groups depend on the plan alone, so the table does not depend on the workers, the
executor or a resume.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np
from scipy.stats import qmc

from centripush.design.input.study_file import Study

__all__ = [
    "CHAIN_RUNS",
    "WARM_CHAIN",
    "WARM_GROUP",
    "WARM_KEYS",
    "Point",
    "chain_run",
    "groups_of",
    "neighbour_chain",
    "plan",
    "points_of",
]

#: keys that enter the periodic model only through its parameter vector (k, b, ω, M_t,
#: n m_e r, μ, μ_s): a model is carried across them, warm along a grid line or a chain
WARM_KEYS = frozenset(
    {
        "manipulator.stiffness",
        "manipulator.damping",
        "actuator.speed",
        "actuator.motors",
        "actuator.eccentric_mass",
        "actuator.eccentricity",
        "platform.mass",
        "platform.friction",
        "platform.friction_static",
    }
)
#: points per warm group (fixed: the table must not depend on the number of workers)
WARM_GROUP = 20
#: points per warm run of a scattered plan's neighbour chain, at least (fixed, as WARM_GROUP)
WARM_CHAIN = 100
#: a scattered plan's chain is cut into at most this many runs (longer runs than
#: WARM_CHAIN in a large plan: each run's cold start costs as much as hundreds of warm
#: points; enough runs to keep a few workers busy)
CHAIN_RUNS = 12


def plan(study: Study) -> list[dict[str, float]]:
    """The study's points in their fixed order (dotted key → value)."""
    params = study.parameters
    if study.method == "grid":
        return [
            {p.key: v for p, v in zip(params, combo, strict=True)}
            for combo in itertools.product(*(p.values for p in params))
        ]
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


@dataclass(frozen=True)
class Point:
    """One point of a plan: its position in the plan, what to compute and the values."""

    index: int
    compute: str  # one of COMPUTES
    values: tuple[tuple[str, float], ...]  # (dotted key, value) in the study's key order
    critical_stiffness: bool = False


def points_of(study: Study) -> list[Point]:
    """The plan as :class:`Point` objects (what ``evaluate.evaluate_point`` takes)."""
    return [
        Point(i, study.compute, tuple(p.items()), study.critical_stiffness)
        for i, p in enumerate(plan(study))
    ]


def groups_of(study: Study) -> list[tuple[Point, ...]]:
    """The plan's points as the tasks ``evaluate.evaluate_group`` solves, in plan order.

    A ``periodic`` grid whose last parameter is in ``WARM_KEYS``: each line along that
    parameter cut into runs of at most ``WARM_GROUP`` points; a scattered ``periodic``
    plan over ``WARM_KEYS`` only: its :func:`neighbour_chain` cut into runs of
    :func:`chain_run` points; otherwise one point per task.  Fixed by the plan alone.
    """
    points = points_of(study)
    last = study.parameters[-1] if study.parameters else None
    if study.compute != "periodic" or last is None:
        return [(p,) for p in points]
    if study.method != "grid":
        if not all(p.key in WARM_KEYS for p in study.parameters):
            return [(p,) for p in points]
        values = np.array([[v for _, v in p.values] for p in points], dtype=float)
        chain = neighbour_chain(values)
        size = chain_run(len(chain))
        return [
            tuple(points[int(i)] for i in chain[start : start + size])
            for start in range(0, len(chain), size)
        ]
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


def _hilbert_keys(cells: np.ndarray, bits: int) -> np.ndarray:
    """The position of each row of ``cells`` (points × d non-negative integers below
    2**bits, bits × d <= 63) along the d-dimensional Hilbert curve (Skilling, "Programming
    the Hilbert curve", AIP Conf. Proc. 707, 381 (2004): axes to transpose, then the
    transpose's bits interleaved)."""
    x = cells.astype(np.uint64)
    d = x.shape[1]
    q = 1 << (bits - 1)
    while q > 1:  # inverse undo
        low = np.uint64(q - 1)
        for i in range(d):
            hit = (x[:, i] & np.uint64(q)) != 0
            x[hit, 0] ^= low
            miss = ~hit
            t = (x[miss, 0] ^ x[miss, i]) & low
            x[miss, 0] ^= t
            x[miss, i] ^= t
        q >>= 1
    for i in range(1, d):  # Gray encode
        x[:, i] ^= x[:, i - 1]
    t = np.zeros(len(x), dtype=np.uint64)
    q = 1 << (bits - 1)
    while q > 1:
        t[(x[:, d - 1] & np.uint64(q)) != 0] ^= np.uint64(q - 1)
        q >>= 1
    x ^= t[:, None]
    key = np.zeros(len(x), dtype=np.uint64)
    for b in range(bits - 1, -1, -1):
        for i in range(d):
            key = (key << np.uint64(1)) | ((x[:, i] >> np.uint64(b)) & np.uint64(1))
    return key


def chain_run(points: int) -> int:
    """Points per warm run of a scattered plan of ``points`` points: :data:`WARM_CHAIN`,
    or more so that there are at most :data:`CHAIN_RUNS` runs."""
    return max(WARM_CHAIN, math.ceil(points / CHAIN_RUNS))


def neighbour_chain(values: np.ndarray) -> list[int]:
    """An order of the rows of ``values`` (points × parameters) in which consecutive
    points are near: the rows along a Hilbert curve through their per-parameter ranks
    (any scale or distribution; ties, rows in one cell of the curve, by row).

    O(n log n) in numpy (a greedy nearest-neighbour chain is O(n²): seconds at 10⁴
    points); a function of ``values`` alone.
    """
    n, d = values.shape if values.ndim == 2 else (len(values), 1)
    if n == 0:
        return []
    values = values.reshape(n, d)
    ranks = np.argsort(np.argsort(values, axis=0, kind="stable"), axis=0, kind="stable")
    bits = max(1, min(math.ceil(math.log2(max(n, 2))), 63 // max(d, 1)))
    cells = (ranks * (2**bits)) // n  # ranks scaled to the curve's grid, 0 .. 2**bits - 1
    if d == 1:
        return [int(i) for i in np.argsort(cells[:, 0], kind="stable")]
    return [int(i) for i in np.argsort(_hilbert_keys(cells, bits), kind="stable")]
