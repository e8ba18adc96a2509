"""``centripush optimise CASE [--json]``: choose k, b, ω (and the base), verify, report.

JSON keys (MODEL.md §8): ``status``, ``design``, ``predicted``, ``verified``,
``verified_ok``; plus ``message``, ``binding``, ``reachable``, ``constraints``,
``checks``, ``predicted_rms_ripple`` (N) and ``joint`` (the joint problem's result,
with ``[base]``) as extras.  Exit 0 when optimal and verified, 1 when
infeasible, failed or not verified, 2 on bad input.
"""

from __future__ import annotations

import argparse
import sys
from dataclasses import asdict
from typing import Any

from centripush.design.case import load_case
from centripush.design.output import print_json
from centripush.design.workflow import DesignOutcome, design_case_outcome

NAME = "optimise"
HELP = "choose stiffness, damping and speed (and size the base), verify by simulation"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("case", help="case file (TOML) with [requirements] and [bounds]")
    parser.add_argument("--json", action="store_true", help="one JSON object on stdout")


def outcome_json(outcome: DesignOutcome) -> dict[str, Any]:
    """The ``optimise`` JSON of MODEL.md §8 (and extras) for one outcome."""
    from centripush.models.hybrid import simulation_json
    from centripush.models.periodic import periodic_json

    res = outcome.compliance
    design: dict[str, Any] = dict(res.design)
    if outcome.base is not None and outcome.base.status == "optimal":
        design.update(
            {
                "base_material": outcome.base.material,
                "base_length": outcome.base.length,
                "base_width": outcome.base.width,
                "base_thickness": outcome.base.thickness,
            }
        )
    verification = outcome.verification
    return {
        "status": res.status,
        "message": res.message,
        "design": design,
        "predicted": None if res.predicted is None else periodic_json(res.predicted),
        "verified": None if verification is None else simulation_json(verification.static),
        "verified_ok": bool(verification is not None and verification.ok),
        "binding": list(res.binding),
        "reachable": res.reachable,
        "constraints": [asdict(c) for c in res.constraints],
        "checks": [] if verification is None else [asdict(c) for c in verification.checks],
        "predicted_rms_ripple": res.predicted.rms_ripple if res.ok else None,
        "joint": _joint_json(outcome),
    }


def _joint_json(outcome: DesignOutcome) -> dict[str, Any] | None:
    """The joint problem's result (extras): status, message, design, ripple, base mass,
    and ``verified_ok`` when it was simulated (no sequential base exists)."""
    joint = outcome.joint
    if joint is None:
        return None
    return {
        "status": joint.status,
        "message": joint.message,
        "design": dict(joint.design),
        "ripple": None if joint.predicted is None else joint.predicted.ripple,
        "sequential_ripple": joint.sequential_ripple,
        "base_mass": joint.base_mass,
        "verified_ok": None
        if outcome.joint_verification is None
        else outcome.joint_verification.ok,
    }


def exit_status(outcome: DesignOutcome) -> int:
    ok = outcome.compliance.status == "optimal" and outcome.verification is not None
    return 0 if ok and outcome.verification.ok else 1  # type: ignore[union-attr]


def run(args: argparse.Namespace) -> int:
    case = load_case(args.case)
    outcome = design_case_outcome(case)
    if args.json:
        print_json(outcome_json(outcome))
        return exit_status(outcome)
    res = outcome.compliance
    print(f"case {case.name}: {res.status} - {res.message}")
    if res.status == "optimal":
        d = res.design
        print(
            f"  k = {d['stiffness']:.4g} N/m, b = {d['damping']:.4g} N s/m, "
            f"omega = {d['speed']:.2f} rad/s"
        )
        p = res.predicted
        print(
            f"  predicted: mean {p.mean_force * 1e3:.3f} mN, ripple {p.ripple * 1e3:.3f} mN, "
            f"min {p.min_force * 1e3:.3f} mN, tau {p.time_constant:.4g} s"
        )
    if outcome.base is not None:
        print(f"  base: {outcome.base.message}")
    if outcome.verification is not None:
        v = outcome.verification
        print(f"  verified by hybrid simulation: {'OK' if v.ok else 'NOT VERIFIED'}")
        for c in v.checks:
            print(f"    [{'ok' if c.ok else 'FAIL'}] {c.name}: {c.detail}")
    elif res.status != "optimal":
        for name in res.binding:
            print(f"  binding: {name}", file=sys.stdout)
    return exit_status(outcome)
