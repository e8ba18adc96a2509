"""``centripush simulate CASE [--duration S] [--json] [--out DIR]``: hybrid simulation.

Runs :func:`centripush.models.hybrid.simulate` (exact, event driven) and prints the
metrics of ``docs/json.md``.  ``--out DIR`` writes ``DIR/timeseries.csv`` (t, x_M, v_M,
x_o, v_o, F_c; one row per instant, times strictly increasing) and
``DIR/simulation.svg`` (positions, velocities and contact force).  Exit status 0
on a complete run (``status`` ``ok``, or ``not_steady`` when the last 20 periods are not
steady: ``time_constant`` is then null, ``steady_reached`` false, ``drift`` says how far),
1 when the run stopped early (lift-off, Zeno-like cascade), 2 on bad input.
"""

from __future__ import annotations

import argparse
import io
import sys
from pathlib import Path
from typing import Any

from centripush.design.cli.common import read_any_case
from centripush.design.cli.planar import run_simulate
from centripush.design.input.case import CaseError
from centripush.design.output import (
    atomic_dir,
    claim_out_dir,
    print_json,
    progress,
    say_written,
)
from centripush.design.reporting.figures import simulation_figure
from centripush.design.reporting.kit import svg_text
from centripush.models.conventions import settles_message
from centripush.models.display import display_value
from centripush.models.hybrid import SimulationResult, simulate, simulation_json
from centripush.models.parameters import MAX_SIMULATED_PERIODS, ParameterError, check_duration
from centripush.models.planar import PlanarCase

__all__ = ["HELP", "NAME", "add_arguments", "run", "write_outputs"]

NAME = "simulate"
HELP = "exact hybrid (event-driven) simulation of a case: contact force metrics"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("case", help="case file (TOML)")
    parser.add_argument(
        "--duration",
        type=float,
        default=None,
        help="simulated time in s (default: the case's scenario.duration, else until steady); "
        f"at most {MAX_SIMULATED_PERIODS} periods of the fastest motor",
    )
    parser.add_argument("--json", action="store_true", help="one JSON object on stdout")
    parser.add_argument("--out", default=None, help="directory for timeseries.csv and a figure")


def write_outputs(result: SimulationResult, out_dir: str | Path) -> list[Path]:
    """Write the time series (CSV) and the figure of a recorded run into ``out_dir``
    (both or neither: :func:`~centripush.design.output.atomic_dir`).

    The simulator records an event's instant twice (the states before and after it);
    the CSV keeps the last row of every instant, so its times increase strictly and
    ``centripush identify`` reads it as a trace.
    """
    out = Path(out_dir)
    buf = io.StringIO()
    buf.write("t_s,x_platform_m,v_platform_m_per_s,x_object_m,v_object_m_per_s,contact_force_N\n")
    rows = [
        [f"{v:.12g}" for v in row]
        for row in zip(
            result.t,
            result.x_platform,
            result.v_platform,
            result.x_object,
            result.v_object,
            result.contact_force,
            strict=True,
        )
    ]
    for row, following in zip(rows, [*rows[1:], None], strict=True):
        if following is None or following[0] != row[0]:  # the last row of its instant
            buf.write(",".join(row) + "\n")
    svg = svg_text(simulation_figure(result), "simulation")
    with atomic_dir(out, marker="timeseries.csv") as tmp:
        (tmp / "timeseries.csv").write_text(buf.getvalue(), encoding="utf-8")
        (tmp / "simulation.svg").write_text(svg, encoding="utf-8")
    return [out / "timeseries.csv", out / "simulation.svg"]


def run(args: argparse.Namespace) -> int:
    if args.out is not None:
        claim_out_dir(args.out)
    case = read_any_case(args.case)
    if args.duration is not None:  # bounded work: at most MAX_SIMULATED_PERIODS periods
        period = case.fastest_period if isinstance(case, PlanarCase) else case.period
        try:
            check_duration("--duration", args.duration, period)
        except ParameterError as exc:
            raise CaseError(args.case, exc.key, exc.reason) from None
    if isinstance(case, PlanarCase):  # the planar model, docs/model.md §12
        return run_simulate(case, args)
    duration = args.duration if args.duration is not None else case.scenario.duration
    try:
        with progress(duration or 20.0, f"simulate {case.name}") as bar:
            bar.enabled = bar.enabled and not args.json
            result = simulate(case, args.duration, progress=bar.update)
    except ValueError as exc:
        print(f"centripush: error: {exc}", file=sys.stderr)
        return 2
    data: dict[str, Any] = simulation_json(result)
    if args.out is not None:
        say_written(write_outputs(result, args.out))
    if args.json:
        print_json(data)
    else:
        _print_text(case.name, result)
    if not result.completed:
        print(f"centripush: {result.status}: {result.message}", file=sys.stderr)
        return 1
    if not result.steady_state_reached and result.steady is not None:
        # the adaptive run's own message, else why τ is not reported
        why = [result.message] if result.steady_reached is False else result.null_reasons()
        print(f"centripush: warning: {'; '.join(why)}", file=sys.stderr)
    return 0


def _print_text(name: str, r: SimulationResult) -> None:
    c = r.counts
    print(f"case {name}: {r.status} ({r.message}), {display_value(r.duration, 'time')} simulated")
    print(
        f"  segments {c.get('segments', 0)}, events {c.get('events', 0)}, "
        f"root calls {c.get('root_calls', 0)}"
    )
    print(f"  peak contact force    {r.peak_contact_force * 1e3:10.3f} mN")
    print(f"  contact episodes      {r.contact_episodes:10d}")
    fct = r.first_contact_time
    print(f"  first contact         {'none' if fct is None else f'{fct * 1e3:10.3f} ms':>10}")
    print(f"  lift-off              {r.liftoff!s:>10}")
    print(f"  platform displacement {r.platform_displacement * 1e6:10.3f} µm")
    print(f"  object displacement   {r.object_displacement * 1e6:10.3f} µm")
    s = r.steady
    if s is None:
        print("  steady metrics        n/a (no contact, or run shorter than 20 periods after it)")
    else:
        print(f"  steady mean force     {s.mean_force * 1e3:10.3f} mN  (last 20 periods)")
        print(f"  ripple (peak-peak)    {s.ripple * 1e3:10.3f} mN")
        print(f"  min force             {s.min_force * 1e3:10.3f} mN")
        print(f"  min compression       {s.min_compression * 1e6:10.3f} µm")
        print(f"  force / geom. detach  {s.force_detached!s:>5} / {s.geometric_detached!s}")
        print(f"  drift vs 20 before    {s.drift:10.2e}")
        print(f"  steady state reached  {r.steady_state_reached!s:>10}")
    data = r.to_dict()
    tau, below = data["time_constant"], data["time_constant_below"]
    if tau is None and (r.time_constant is not None or r.time_constant_below is not None):
        text = "n/a (not steady)"
    elif below is not None:
        text = f"{'n/a':>10}  ({settles_message(below)})"
    else:
        text = "n/a" if tau is None else f"{tau * 1e3:10.2f} ms"
    print(f"  time constant         {text:>10}")
