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
into a chain of near neighbours (:func:`neighbour_chain`: greedy nearest neighbour in
per-parameter ranks, from the plan's first point) and the chain cut into runs of
:data:`WARM_CHAIN` points, so each run is warm as a grid line is (longer runs than a
grid line's: a scattered plan has no lines, and each run's cold start costs as much as
dozens of warm points).
The groups depend on the plan alone, so the table does not depend on the workers, the
executor or a resume.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np
from scipy.stats import qmc

from centripush.design.study.studyfile import Study

__all__ = [
    "WARM_CHAIN",
    "WARM_GROUP",
    "WARM_KEYS",
    "Point",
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
#: points per warm run of a scattered plan's neighbour chain (fixed, as WARM_GROUP)
WARM_CHAIN = 100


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
    ``WARM_CHAIN``; otherwise one point per task.  Fixed by the plan alone.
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
        return [
            tuple(points[int(i)] for i in chain[start : start + WARM_CHAIN])
            for start in range(0, len(chain), WARM_CHAIN)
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


def neighbour_chain(values: np.ndarray) -> list[int]:
    """An order of the rows of ``values`` (points × parameters) in which consecutive
    points are near: greedy nearest neighbour from row 0, distances in per-parameter
    ranks scaled to [0, 1] (any scale or distribution), ties to the lowest row.

    O(n²) arithmetic in numpy; a function of ``values`` alone.
    """
    n = len(values)
    if n == 0:
        return []
    ranks = np.argsort(np.argsort(values, axis=0, kind="stable"), axis=0, kind="stable")
    u = ranks / max(n - 1, 1)
    left = np.ones(n, dtype=bool)
    order = [0]
    left[0] = False
    cur = 0
    for _ in range(n - 1):
        d = np.sum((u - u[cur]) ** 2, axis=1)
        d[~left] = np.inf
        cur = int(np.argmin(d))
        order.append(cur)
        left[cur] = False
    return order
