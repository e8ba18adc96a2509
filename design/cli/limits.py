"""``centripush limits CASE [--json]``: operating window and force capability.

The numbers are :func:`centripush.models.limits.limits` (``docs/model.md`` §2); the JSON is
its ``to_dict()`` (``docs/json.md``) with ``status`` (``ok``, ``no_motion`` below the
motion onset, ``tipping`` at or past the tipping speed, where the blocking force and the
max load mass are null, ``past_liftoff`` at or past lift-off, where the values at the
case speed are null) and ``message``.  The window is answered at any case speed, so the case file's
speed is not checked against lift-off here.  Exit 0 (the status says which values do not
apply), 2 on bad input.
"""

from __future__ import annotations

import argparse
import math

from centripush.design.cli.common import read_any_case
from centripush.design.output import print_json
from centripush.models.limits import limits
from centripush.models.planar import PlanarCase

__all__ = ["HELP", "NAME", "add_arguments", "run"]

NAME = "limits"
HELP = "operating window, blocking force and max load of a case's platform"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("case", help="case file (TOML)")
    parser.add_argument("--json", action="store_true", help="one JSON object on stdout")


def run(args: argparse.Namespace) -> int:
    case = read_any_case(args.case, any_speed=True)  # the window at any speed (§8)
    if isinstance(case, PlanarCase):  # the planar model, docs/model.md §12
        from centripush.design.cli.planar import run_limits  # start-up: planar only

        return run_limits(case, args)
    lim = limits(case)
    if args.json:
        print_json(lim.to_dict())
        return 0
    w = case.actuator.speed
    print(f"case {case.name} at omega = {w:.1f} rad/s: {lim.status} - {lim.message}")
    print(f"  slip onset speed      {lim.slip_onset_speed:10.1f} rad/s  (TRO 2008 eq. 7)")
    if math.isfinite(lim.motion_onset_speed):
        print(f"  motion onset speed    {lim.motion_onset_speed:10.1f} rad/s")
    else:
        print("  motion onset speed         never (the platform does not move below lift-off)")
    print(f"  lift-off speed        {lim.liftoff_speed:10.1f} rad/s")
    if lim.tipping_speed is not None:
        print(f"  tipping speed         {lim.tipping_speed:10.1f} rad/s  (support moment balance)")
    print(f"  force amplitude F0    {lim.force_amplitude * 1e3:10.2f} mN")
    if lim.past_liftoff or lim.past_tipping:
        why = "past lift-off" if lim.past_liftoff else "past tipping"
        print(f"  blocking force               n/a  ({why})")
        print(f"  max load mass                n/a  ({why})")
    else:
        print(f"  blocking force        {lim.blocking_force * 1e3:10.2f} mN   (Fig. 4a)")
        if math.isfinite(lim.max_load_mass):
            print(f"  max load mass         {lim.max_load_mass * 1e3:10.2f} g    (Fig. 4b)")
        else:
            print("  max load mass          unbounded (object.friction = 0)")
    v = lim.free_velocity
    print(f"  free velocity         {'n/a' if math.isnan(v) else f'{v * 1e3:10.3f}':>10} mm/s")
    return 0
