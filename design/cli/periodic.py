"""``centripush periodic CASE [--json]``: the exact periodic push of a case.

The model is ``docs/model.md`` §4; the JSON keys are listed in ``docs/json.md``: the
orbit's numbers, null under a status other than ``ok`` (``below_onset``, ``liftoff``,
``detached``, ``failed``) with the reason in ``message``.  Exit 0 for an orbit, 1
otherwise, 2 on bad input.
"""

from __future__ import annotations

import argparse
import math

from centripush.design.cli.common import read_case
from centripush.design.output import print_json
from centripush.models.conventions import settles_message
from centripush.models.periodic import critical_stiffness, periodic_json, periodic_orbit

__all__ = ["HELP", "NAME", "add_arguments", "run"]

NAME = "periodic"
HELP = "steady periodic push on a static object: mean force, ripple, margins, tau, k_c"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("case", help="case file (TOML)")
    parser.add_argument("--json", action="store_true", help="one JSON object on stdout")


def run(args: argparse.Namespace) -> int:
    case = read_case(args.case)
    res = periodic_orbit(case, derivatives=False)
    notion = case.requirements.detachment
    kc = critical_stiffness(case, notion)
    data = periodic_json(res, None if math.isnan(kc) else kc)
    if args.json:
        print_json(data)
        return 0 if res.status == "ok" else 1
    w = case.actuator.speed
    m = case.manipulator
    print(
        f"case {case.name}: k = {m.stiffness:g} N/m, b = {m.damping:g} N s/m, omega = {w:.1f} rad/s"
    )
    print(f"  status                {res.status}: {res.message}")
    if res.free_velocity is not None:
        print(f"  free velocity         {res.free_velocity * 1e3:10.4f} mm/s")
    if res.status == "ok":
        assert res.mean_force is not None and res.ripple is not None
        assert res.min_force is not None and res.min_compression is not None
        print(f"  mean force            {res.mean_force * 1e3:10.4f} mN")
        print(f"  ripple (peak-peak)    {res.ripple * 1e3:10.4f} mN")
        print(f"  min force             {res.min_force * 1e3:10.4f} mN")
        print(f"  min compression       {res.min_compression * 1e6:10.3f} µm")
        tau, below = res.time_constant, res.time_constant_below
        if below is not None:
            print(f"  time constant         {'n/a':>10}  ({settles_message(below)})")
        else:
            print(
                f"  time constant         {'n/a' if tau is None else f'{tau * 1e3:10.2f} ms':>10}"
            )
        print(f"  period multiple       {res.period_multiple:10d}")
        seq = ", ".join(
            f"{mode} @ {math.degrees(a):.1f} deg"
            for mode, a in zip(res.mode_sequence, res.switching_angles, strict=True)
        )
        print(f"  mode sequence         {seq}")
    kc_text = "n/a" if math.isnan(kc) else f"{kc:10.1f}"
    print(f"  critical stiffness    {kc_text:>10} N/m  ({notion} detachment)")
    return 0 if res.status == "ok" else 1
