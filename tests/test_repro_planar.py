"""The reproduction report's planar topic (design/reporting/repro/planar.py)."""

from __future__ import annotations

import itertools
import math

import pytest

from centripush.design.reporting.kit import Figure, Table
from centripush.design.reporting.repro import planar
from centripush.models.planar import common_period


def test_map_speeds_have_a_short_common_period() -> None:
    # every pair of the map has whole common periods within the steady window's 1 s
    for a, b in itertools.combinations_with_replacement(planar.MAP_SPEEDS, 2):
        period = common_period([a, b])
        assert period is not None and period <= 1.0


@pytest.mark.slow
def test_planar_topic_sections() -> None:
    straight, turning, phase, needle = planar.sections()
    table = next(b for b in straight.blocks if isinstance(b, Table))
    rows = {r[0]: r for r in table.rows}
    planar_v, one_d_v = (float(v) for v in rows["forward velocity"][1:3])
    # the reduction of docs/model.md §12: within 0.2 % of the 1-D free velocity
    assert math.isclose(planar_v, one_d_v, rel_tol=2e-3)
    assert any(isinstance(b, Figure) for b in turning.blocks)
    pairs = next(b for b in turning.blocks if isinstance(b, Table))
    yaw = [float(r[2]) for r in pairs.rows if r[2] != "tips"]
    assert yaw and all(v > 0 for v in yaw)  # right motor faster: turns left
    push = next(b for b in needle.blocks if isinstance(b, Table))
    on, off = push.rows
    assert abs(float(on[4])) < 1e-12 < abs(float(off[4]))  # yaw drift only off-centre
    # the phase sweep at equal speeds: in phase straight (the reduction's row), a phase
    # offset turns the platform much faster than the speed map does, and at 180° the
    # motors' forces cancel in the mean (no net motion, no turning radius)
    sweep = next(b for b in phase.blocks if isinstance(b, Table))
    rows = {float(r[0]): r for r in sweep.rows}
    assert float(rows[0.0][2]) == pytest.approx(planar_v, rel=5e-3)  # 3 digits printed
    assert abs(float(rows[0.0][1])) < 1e-12 and abs(float(rows[180.0][1])) < 1e-9
    assert rows[180.0][4] == "–"
    assert max(abs(float(r[1])) for r in sweep.rows if r[1] != "tips") > 10 * max(yaw)
    assert any(isinstance(b, Figure) for b in phase.blocks)
