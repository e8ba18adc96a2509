"""``centripush optimise CASE [--json]``: choose k, b, ω (and the base), verify, report.

The JSON is :meth:`design.workflow.DesignOutcome.to_dict` (docs/json.md): ``status``,
``design``, ``predicted``, ``verified``, ``verified_ok``; plus ``message``, ``binding``,
``reachable``, ``constraints``, ``checks``, ``predicted_rms_ripple`` (N) and ``joint``
(the joint problem's result, with ``[base]``) as extras.  Exit 0 when optimal and
verified, 1 when infeasible, failed or not verified, 2 on bad input.
"""

from __future__ import annotations

import argparse
import sys

from centripush.design.case import CaseError, load_case
from centripush.design.output import print_json
from centripush.design.workflow import DesignOutcome, DesignStatus, design_case_outcome

NAME = "optimise"
HELP = "choose stiffness, damping and speed (and size the base), verify by simulation"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("case", help="case file (TOML) with [requirements] and [bounds]")
    parser.add_argument("--json", action="store_true", help="one JSON object on stdout")


def exit_status(outcome: DesignOutcome) -> int:
    """0 for a verified optimal design, 1 otherwise."""
    return 0 if outcome.status == DesignStatus.VERIFIED else 1


def run(args: argparse.Namespace) -> int:
    case = load_case(args.case)
    if case.requirements.mean_force is None:
        raise CaseError(args.case, "requirements.mean_force", "missing: optimise designs for it")
    outcome = design_case_outcome(case)
    if args.json:
        print_json(outcome.to_dict())
        return exit_status(outcome)
    res = outcome.compliance
    print(f"case {case.name}: {res.status} - {res.message}")
    if res.ok:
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
    elif not res.ok:
        for name in res.binding:
            print(f"  binding: {name}", file=sys.stdout)
    return exit_status(outcome)
