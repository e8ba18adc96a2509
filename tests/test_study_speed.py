"""The pieces that make large studies fast, against their slow references.

- the Hilbert neighbour chain against the greedy nearest-neighbour chain it replaced
  (a permutation, a path about as short, far shorter than the plan order);
- the runs of a scattered plan (:func:`chain_run`): fixed by the plan's size;
- the free velocity by continuation along a warm chain against shooting
  (:func:`centripush.models.periodic.free_velocity`), and the statuses of a chain across
  the motion onset against one new model per point;
- a scattered study crossing the onset: serial and pool tables identical.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from centripush.design.input.case import bundled_case, load_case
from centripush.design.input.study_file import study_from_dict
from centripush.design.study import read_results, run_study
from centripush.design.study.plan import CHAIN_RUNS, WARM_CHAIN, chain_run, neighbour_chain
from centripush.models.conventions import moving_threshold
from centripush.models.parameters import replace_dotted
from centripush.models.periodic import SteadyStateModel, free_velocity


def _greedy(values: np.ndarray) -> list[int]:
    """Greedy nearest neighbour from row 0 in rank space (the former chain)."""
    n = len(values)
    ranks = np.argsort(np.argsort(values, axis=0), axis=0).astype(float)
    left = np.ones(n, dtype=bool)
    left[0] = False
    order, cur = [0], 0
    for _ in range(n - 1):
        d = np.sum((ranks - ranks[cur]) ** 2, axis=1)
        d[~left] = np.inf
        cur = int(np.argmin(d))
        order.append(cur)
        left[cur] = False
    return order


def _length(values: np.ndarray, order: list[int]) -> float:
    ranks = np.argsort(np.argsort(values, axis=0), axis=0) / (len(values) - 1)
    return float(np.sum(np.linalg.norm(np.diff(ranks[order], axis=0), axis=1)))


@pytest.mark.parametrize(("n", "d"), [(64, 2), (500, 3), (300, 5)])
def test_hilbert_chain_is_a_short_permutation(n: int, d: int) -> None:
    values = np.random.default_rng(n + d).random((n, d))
    chain = neighbour_chain(values)
    assert sorted(chain) == list(range(n))
    assert chain == neighbour_chain(values.copy())  # a function of the values
    greedy, plain = _length(values, _greedy(values)), _length(values, list(range(n)))
    assert _length(values, chain) < 1.5 * greedy
    assert _length(values, chain) < 0.6 * plain
    # a Hilbert curve through a full 2-D grid of ranks steps to a grid neighbour each time
    grid = np.array([[i, j] for i in range(8) for j in range(8)], dtype=float)
    steps = np.abs(np.diff(grid[neighbour_chain(grid)], axis=0)).sum(axis=1)
    assert set(steps.tolist()) == {1.0}


def test_chain_runs() -> None:
    assert chain_run(48) == WARM_CHAIN
    assert chain_run(WARM_CHAIN * CHAIN_RUNS) == WARM_CHAIN
    assert chain_run(10_000) == math.ceil(10_000 / CHAIN_RUNS)


def test_chain_across_onset_matches_new_models() -> None:
    """A warm chain over ω across the motion onset (free velocity by continuation, one
    shooting below onset): the statuses of one new model per point, and v_free where
    the platform moves equal to shooting's."""
    base = load_case(bundled_case("paper-platform"))
    case = replace_dotted(base, {"manipulator.stiffness": 300.0})
    model = SteadyStateModel(case, derivatives=False)
    speeds = list(np.linspace(1000.0, 760.0, 13)) + list(np.linspace(770.0, 1050.0, 8))
    statuses = set()
    for w in speeds:
        got = model.solve(300.0, 0.1, float(w))
        here = replace_dotted(case, {"actuator.speed": float(w)})
        ref = SteadyStateModel(here, derivatives=False).last
        assert ref is not None and got.status == ref.status, (w, got.message, ref.message)
        statuses.add(str(got.status))
        assert got.free_velocity is not None
        if got.ok:
            vfree = free_velocity(here)
            assert got.free_velocity == pytest.approx(vfree, rel=1e-9)
            assert got.mean_force == pytest.approx(ref.mean_force, rel=1e-9)
        elif got.status == "below_onset":
            assert got.free_velocity <= moving_threshold(
                here.actuator.unbalance, w, here.total_mass
            )
    assert {"ok", "below_onset"} <= statuses


@pytest.mark.slow
def test_scattered_study_across_onset_serial_equals_pool(tmp_path: Path) -> None:
    data = {
        "name": "onset-crossing",
        "base": str(bundled_case("paper-platform")),
        "compute": "periodic",
        "outputs": ["mean_force", "ripple", "min_force", "time_constant"],
        "vary": {
            "actuator.speed": {"from": 750.0, "to": 1120.0},
            "manipulator.stiffness": {"from": 20.0, "to": 1e4, "scale": "log"},
            "manipulator.damping": {"from": 0.02, "to": 0.2, "scale": "log"},
        },
        "sampling": {"method": "sobol", "points": 256, "seed": 5},
    }
    study = study_from_dict(data, tmp_path / "s.toml")
    serial = run_study(study, tmp_path / "serial", workers=1)
    pool = run_study(study, tmp_path / "pool", workers=2)

    def strip(rows: list[dict[str, str]]) -> list[dict[str, str]]:
        return [{k: v for k, v in r.items() if k != "wall_time"} for r in rows]

    rows = strip(read_results(serial.results))
    assert rows == strip(read_results(pool.results))
    statuses = {r["status"] for r in rows}
    assert {"ok", "infeasible"} <= statuses and len(rows) == 256
