"""``centripush optimise CASE [--json]``: choose k, b, ω (and the base), verify, report.

The JSON is :meth:`problems.workflow.main_job.DesignOutcome.to_dict` (docs/json.md): ``status``,
``design``, ``predicted``, ``verified``, ``verified_ok``; plus ``message``, ``binding``,
``reachable``, ``constraints``, ``checks``, ``predicted_rms_ripple`` (N) and ``joint``
(the joint problem's result, with ``[base]``) as extras.  ``status`` is the word of
:class:`~centripush.problems.workflow.outcome.DesignStatus`; exit 0 when optimal and verified
(``verified_ok``), 1 when infeasible, without a base or not verified, 2 on bad input
(also a case without ``requirements.mean_force``).  For a case with ``[uncertainty]``
(robust design, docs/model.md §10) the plain text adds the scenario table (values, ω,
predicted and verified F̄, ripple, τ, verified), the worst case and the yield; for a
nominal design it adds the ranges of μ and of the platform mass over which the design
holds its force band and τ (:func:`~centripush.design.reporting.robust_sections.fragility_text`,
the report's summary sentence), with the pointer to robust design when it is fragile.
On a terminal a progress line (stage, elapsed time) shows on stderr after 2 s unless
``--json``.  A planar case (docs/model.md §12) is designed on its 1-D reduction and the
design pushed on the planar model (:func:`~centripush.problems.workflow.main_job.design_planar`):
the JSON adds ``planar_verification``, the text its lines, and ``verified_ok`` asks for it.
"""

from __future__ import annotations

import argparse
import sys

from centripush.design.cli.common import elapsed, read_any_case, require
from centripush.design.output import print_json
from centripush.design.reporting.robust_sections import (
    fragility_text,
    scenario_table,
    yield_sentence,
)
from centripush.models import display
from centripush.models.planar import SUPPORT_NAMES, PlanarCase
from centripush.problems.robust import RobustResult
from centripush.problems.workflow.main_job import DesignOutcome, design_case, design_planar

__all__ = [
    "HELP",
    "NAME",
    "add_arguments",
    "exit_status",
    "planar_text",
    "robust_text",
    "run",
]

NAME = "optimise"
HELP = "choose stiffness, damping and speed (and size the base), verify by simulation"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("case", help="case file (TOML) with [requirements] and [bounds]")
    parser.add_argument("--json", action="store_true", help="one JSON object on stdout")


def robust_text(r: RobustResult, objective_label: str = "peak-to-peak ripple") -> list[str]:
    """The robust block of the plain-text output: mode, the scenario table (values, ω,
    predicted and verified F̄, ripple, τ, verified), the worst case and the yield."""
    lines = [f"  robust design ({r.mode}): {r.status}"]
    if not r.ok:
        lines.append(
            f"    binding: {r.binding.get('requirement')} at {r.binding.get('scenario')}; "
            f"widest feasible box {r.feasible_box}"
        )
        return lines
    if r.retune_force is not None:
        lines.append(
            f"    every scenario's speed retuned to a mean force of {r.retune_force * 1e3:.3f} mN"
        )
    headers, rows = scenario_table(r)
    widths = [max(len(h), *(len(row[i]) for row in rows)) for i, h in enumerate(headers)]
    for row in [headers, *rows]:
        cells = "  ".join(c.ljust(w) for c, w in zip(row, widths, strict=True))
        lines.append(f"    {cells}".rstrip())
    if all(s.verification is None for s in r.scenarios):
        lines.append("    scenarios not simulated (verification not asked for)")
    else:
        verified = [s.verification is not None and s.verification.ok for s in r.scenarios]
        lines.append(
            f"    scenarios verified by hybrid simulation: {sum(verified)} of {len(verified)}"
        )
    if r.worst is not None:
        w = r.scenarios[r.worst]
        values = ", ".join(f"{k} = {v:.4g}" for k, v in w.values.items())
        lines.append(f"    worst case: {objective_label} {w.objective * 1e3:.3f} mN at {values}")
    sentence = yield_sentence(r)
    if sentence is not None:
        lines.append(f"    {sentence}")
    return lines


def planar_text(outcome: DesignOutcome) -> list[str]:
    """The planar push of a planar case's design (docs/model.md §12) as text lines."""
    pv = outcome.planar
    assert pv is not None
    m = pv.result.metrics
    dv = display.display_value
    lines = [f"  planar push (the robot as built): {'OK' if pv.ok else 'NOT VERIFIED'} - "
             f"{pv.status.value}: {pv.message}"]  # fmt: skip
    if m is not None:
        tau = pv.to_dict()["time_constant"]
        lines += [
            f"    mean force {dv(m.mean_force, 'force')}, ripple {dv(m.ripple, 'force')}, "
            f"tau {dv(tau, 'time')}",
            f"    yaw drift {dv(m.yaw_drift, 'yaw_rate')}, tip slide {dv(m.tip_slide, 'velocity')}",
        ]
    loads = zip(SUPPORT_NAMES, pv.support_loads, strict=True)
    lines.append(
        "    least support loads " + ", ".join(f"N_{n} {dv(v, 'force')}" for n, v in loads)
    )
    return lines


def exit_status(outcome: DesignOutcome) -> int:
    """0 for an optimal design that the hybrid simulation verified, 1 otherwise (also the
    exit status of ``report`` on a case with a target)."""
    return 0 if outcome.verified_ok else 1


def run(args: argparse.Namespace) -> int:
    given = read_any_case(args.case)
    require(given, args.case, NAME, "requirements.mean_force")
    with elapsed(f"optimise {given.name}", enabled=not args.json):
        if isinstance(given, PlanarCase):  # its 1-D reduction, verified planar too
            outcome = design_planar(given)
        else:
            outcome = design_case(given)
    case = outcome.case
    if args.json:
        print_json(outcome.to_dict())
        return exit_status(outcome)
    res = outcome.compliance
    print(f"case {case.name}: {outcome.status} - {outcome.message}")
    if res.ok:
        d = res.design
        print(
            f"  k = {d['stiffness']:.4g} N/m, b = {d['damping']:.4g} N s/m, "
            f"omega = {d['speed']:.2f} rad/s"
        )
        p = res.predicted
        print(
            f"  predicted: mean {p.mean_force * 1e3:.3f} mN, ripple {p.ripple * 1e3:.3f} mN, "
            f"min {p.min_force * 1e3:.3f} mN, tau {display.display_value(p.time_constant, 'time')}"
        )
    if outcome.sensitivities is not None:
        print(f"  {fragility_text(outcome.sensitivities, case.requirements)}")
    if outcome.base is not None:
        print(f"  base: {outcome.base.message}")
    if outcome.robust is not None:
        for line in robust_text(outcome.robust, case.requirements.objective_label):
            print(line)
    if outcome.verification is not None:
        v = outcome.verification
        where = " (centre scenario)" if outcome.robust is not None else ""
        print(f"  verified by hybrid simulation{where}: {'OK' if v.ok else 'NOT VERIFIED'}")
        for c in v.checks:
            print(f"    [{'ok' if c.ok else 'FAIL'}] {c.name}: {c.detail}")
    elif not res.ok:
        for name in res.binding:
            print(f"  binding: {name}", file=sys.stdout)
    if outcome.planar is not None:
        for line in planar_text(outcome):
            print(line)
    return exit_status(outcome)
