"""``centripush plan CASE``: predicted standard errors of an identification experiment.

``centripush plan CASE [--fit KEYS] [--speeds W,...] [--duration S] [--sample-rate HZ]
[--noise N] [--target KEY=SE,...] [--json]`` runs
:func:`centripush.problems.experiment_plan.plan_experiment` (docs/model.md §11): the
standard errors and correlation ``identify`` would report for one trace per speed, from
the Fisher information of its forward model at the case's values.  Without
``--speeds`` it recommends two or three speeds inside the speed window; with
``--target`` it finds the duration reaching every target.  Exit status 0 when every key
is identifiable (and every target met), 1 otherwise (``not_identifiable``,
``target_not_met``), 2 on bad input (case, keys, a speed outside the window, a target
that is not ``KEY=SE``).
"""

from __future__ import annotations

import argparse

from centripush.design.cli.common import elapsed, read_case
from centripush.design.input.case import CaseError
from centripush.design.output import print_json
from centripush.models.display import UNITS
from centripush.problems.experiment_plan import (
    PLAN_BASELINE,
    PLAN_DURATION,
    PLAN_NOISE,
    PLAN_SAMPLE_RATE,
    ExperimentPlan,
    plan_experiment,
)
from centripush.problems.identification import DEFAULT_FIT, FIT_KEYS, display_kind

__all__ = ["HELP", "NAME", "add_arguments", "run", "text_summary"]

NAME = "plan"
HELP = "predicted standard errors of identify for planned traces; recommended speeds"

#: the option each ValueError prefix of plan_experiment is about
_OPTION = {
    "fit": "--fit",
    "speeds": "--speeds",
    "target": "--target",
    "duration": "--duration",
    "sample_rate": "--sample-rate",
    "noise": "--noise",
    "baseline": "--baseline",
}


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("case", help="case file (TOML): the values the prediction is made at")
    parser.add_argument(
        "--fit",
        default=",".join(DEFAULT_FIT),
        help=f"comma-separated case keys identify would fit (default {','.join(DEFAULT_FIT)}; "
        f"any of {', '.join(FIT_KEYS)})",
    )
    parser.add_argument(
        "--speeds",
        default=None,
        help="motor speeds in rad/s, one trace each (default: two or three recommended)",
    )
    parser.add_argument(
        "--duration",
        default=PLAN_DURATION,
        type=float,
        help=f"each trace's length after first contact, s (default {PLAN_DURATION:g})",
    )
    parser.add_argument(
        "--sample-rate",
        default=PLAN_SAMPLE_RATE,
        type=float,
        help=f"sampling rate, Hz (default {PLAN_SAMPLE_RATE:g})",
    )
    parser.add_argument(
        "--noise",
        default=PLAN_NOISE,
        type=float,
        help=f"white-noise standard deviation, N (default {PLAN_NOISE:g})",
    )
    parser.add_argument(
        "--baseline",
        default=PLAN_BASELINE,
        type=float,
        help=f"each trace's record before first contact, s (default {PLAN_BASELINE:g}): it "
        "fixes the sensor offset",
    )
    parser.add_argument(
        "--target",
        default=None,
        help="KEY=SE,...: find the duration giving each key this standard error (key's unit)",
    )
    parser.add_argument("--json", action="store_true", help="one JSON object on stdout")


def run(args: argparse.Namespace) -> int:
    case = read_case(args.case)
    try:
        with elapsed(f"plan {case.name}", enabled=not args.json) as line:

            def progress(stage: str) -> None:
                line.stage = stage

            plan = plan_experiment(
                case,
                fit=str(args.fit),
                speeds=args.speeds,
                duration=args.duration,
                sample_rate=args.sample_rate,
                noise=args.noise,
                baseline=args.baseline,
                target=args.target,
                progress=progress,
            )
    except ValueError as exc:
        what, _, reason = str(exc).partition(": ")
        if what not in _OPTION:  # not about the input: an internal error (exit 3)
            raise
        option = _OPTION[what]
        given = {
            "--fit": args.fit,
            "--speeds": args.speeds,
            "--target": args.target,
            "--duration": args.duration,
            "--sample-rate": args.sample_rate,
            "--noise": args.noise,
            "--baseline": args.baseline,
        }[option]
        raise CaseError(option, str(given), reason) from None
    if args.json:
        print_json(plan.to_dict())
    else:
        print(text_summary(plan, case.name))
    return 0 if plan.ok else 1


def text_summary(plan: ExperimentPlan, name: str = "") -> str:
    """The terminal summary in display units (models.display.UNITS)."""
    ms = UNITS["time"][1]
    mn = UNITS["force"][1]
    how = "recommended" if plan.recommended else "given"
    lo, hi = plan.window
    lines = [
        f"plan {name}: {plan.status.value}",
        f"  {plan.message}",
        f"  {'speeds':26s} {', '.join(f'{w:.1f}' for w in plan.speeds)} rad/s ({how}; "
        f"window {lo:.1f} … {hi:.1f} rad/s)",
        f"  {'each trace':26s} {plan.duration * ms:.4g} ms after first contact, "
        f"{plan.sample_rate:g} Hz, noise {plan.noise * mn:.3g} mN, "
        f"{plan.baseline * ms:.4g} ms before contact",
    ]
    for key, se in plan.predicted_std_errors.items():
        if se is None:
            lines.append(f"  {key:26s} not identifiable (case value {plan.values[key]:.6g})")
            continue
        unit, factor = UNITS[display_kind(key)]
        unit = unit or FIT_KEYS[key].unit.replace("–", "")
        rel = se / abs(plan.values[key]) if plan.values[key] else float("inf")
        wanted = plan.target.get(key)
        goal = "" if wanted is None else f"; target {wanted * factor:.3g}"
        lines.append(
            f"  {key:26s} σ = {se * factor:.3g} {unit}".rstrip()
            + f"  ({rel * 100:.3g} % of {plan.values[key] * factor:.6g}{goal})"
        )
    if len(plan.parameters) > 1:
        lines.append("  correlation")
        for key, row in zip(plan.parameters, plan.correlation, strict=True):
            cells = " ".join("   n/a" if v is None else f"{v:6.3f}" for v in row)
            lines.append(f"    {key:24s} {cells}")
    return "\n".join(lines)
