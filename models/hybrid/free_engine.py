"""The free platform's mean velocity under a constant load from the hybrid engine: the
lower-level truth that :mod:`.free_platform`'s closed forms are tested against.

The platform alone (no object, no manipulator) is marched by :func:`.engine.run`, the
compiled kernel of every hybrid simulation, with the same stopping rule as
:func:`~centripush.models.hybrid.free_platform.mean_velocity_under_load`.  Nothing in
a command calls it: it loads the kernel.
"""

from __future__ import annotations

import numpy as np

from centripush.models.hybrid.engine import run
from centripush.models.hybrid.free_platform import check_below_liftoff, repeat_tolerance
from centripush.models.hybrid.modes import XM, XO, System, initial_state
from centripush.models.parameters import Case

__all__ = ["engine_mean_velocity_under_load"]


def engine_mean_velocity_under_load(
    case: Case, force: float, *, max_periods: int = 400, rtol: float = 1e-10
) -> float:
    """Steady mean velocity v̄(F) [m/s] of the platform under a constant opposing force F,
    by the hybrid engine.

    Marched in blocks of five periods until the displacement of a block's last period
    repeats that of the block before (:func:`.free_platform.repeat_tolerance`), at most
    ``max_periods`` periods (then the last period's mean velocity); ``rtol`` is also the
    engine's event-time tolerance (xtol = rtol · T).
    """
    check_below_liftoff(case, force)
    sys = System(case, load=float(force), with_object=False)
    z, m = initial_state(case, sys)
    z[XO] = 0.0
    T = case.period
    t = 0.0
    prev: float | None = None
    block = 5
    for _ in range(max_periods // block):
        times = tuple(t + k * T for k in range(1, block))
        lg = run(sys, z, m, t + block * T, t0=t, rtol=rtol, forced_times=times)
        tt, zz, _ = lg.arrays()
        x_a = float(np.interp(t + (block - 1) * T, tt, zz[:, XM]))
        disp = float(lg.z_final[XM]) - x_a
        t, z = lg.t_final, lg.z_final
        assert lg.modes_final is not None
        m = lg.modes_final
        if prev is not None and abs(disp - prev) <= repeat_tolerance(case, disp, rtol):
            return disp / T
        prev = disp
    assert prev is not None
    return prev / T
