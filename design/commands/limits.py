"""``centripush limits CASE [--json]``: operating window and force capability (MODEL.md §2)."""

from __future__ import annotations

import argparse
from typing import Any

from centripush.design.output import print_json
from centripush.design.planar_case import load_any_case
from centripush.design.planar_commands import run_limits
from centripush.models.hybrid import free_velocity, motion_onset_speed
from centripush.models.parameters import Case
from centripush.models.planar import PlanarCase
from centripush.models.platform import platform_limits

NAME = "limits"
HELP = "operating window, blocking force and max load of a case's platform"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("case", help="case file (TOML)")
    parser.add_argument("--json", action="store_true", help="one JSON object on stdout")


def limits_json(case: Case) -> dict[str, Any]:
    """The ``limits`` keys of MODEL.md §8, SI units."""
    lim = platform_limits(case)
    return {
        "slip_onset_speed": lim.slip_onset_speed,
        "motion_onset_speed": motion_onset_speed(case),  # from the hybrid dynamics
        "liftoff_speed": lim.liftoff_speed,
        "blocking_force": lim.blocking_force,
        "max_load_mass": lim.max_load_mass,
        "free_velocity": free_velocity(case),  # from the hybrid dynamics
    }


def run(args: argparse.Namespace) -> int:
    case = load_any_case(args.case)
    if isinstance(case, PlanarCase):  # the planar model, docs/model.md §12
        return run_limits(case, args)
    data = limits_json(case)
    if args.json:
        print_json(data)
        return 0
    lim = platform_limits(case)
    w = case.actuator.speed
    print(f"case {case.name} at omega = {w:.1f} rad/s")
    print(f"  slip onset speed      {lim.slip_onset_speed:10.1f} rad/s  (TRO 2008 eq. 7)")
    onset = data["motion_onset_speed"]
    print(f"  motion onset speed    {'n/a' if onset is None else f'{onset:10.1f}':>10} rad/s")
    print(f"  lift-off speed        {lim.liftoff_speed:10.1f} rad/s")
    if lim.tipping_speed is not None:
        print(f"  tipping speed         {lim.tipping_speed:10.1f} rad/s  (support moment balance)")
    print(f"  force amplitude F0    {lim.force_amplitude * 1e3:10.2f} mN")
    print(f"  blocking force        {lim.blocking_force * 1e3:10.2f} mN   (Fig. 4a)")
    print(f"  max load mass         {lim.max_load_mass * 1e3:10.2f} g    (Fig. 4b)")
    vfree = data["free_velocity"]
    print(f"  free velocity         {'n/a' if vfree is None else f'{vfree * 1e3:10.3f}':>10} mm/s")
    return 0
