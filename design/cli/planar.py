"""``simulate`` and ``limits`` on planar cases (docs/model.md §12).

``simulate``: :func:`models.planar.simulate_planar`; the JSON of §8 plus ``planar``;
``--out DIR`` writes ``DIR/timeseries.csv`` and ``DIR/planar.svg`` (trajectory with
heading, support loads, yaw, needle force).  Exit 0 on a complete run, 1 when it stopped
(tipping, lift-off) or is shorter than the steady window.

``limits``: the tipping speed (all motor speeds scaled together; a held platform, a = 0,
no needle force: the closed form), the tipping speed of a held platform whose needle
presses with §2's blocking force F_b(ω) = F0 sqrt(1+μ_s²) − μ_s M_t g (the largest force
it can press quasi-statically; equal |speeds| only), the tipping speed of the free,
sliding platform from the dynamics (its loads carry the d'Alembert force of its
acceleration, which the closed form leaves at zero:
:func:`models.planar.dynamics.tipping_speed_sliding`), and the free locomotion at the
case speeds (a planar run without the object).
"""

from __future__ import annotations

import argparse
import io
import math
import sys
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np

from centripush.design.output import atomic_dir, print_json, progress, say_written
from centripush.models.conventions import settles_message
from centripush.models.display import display_value, rounding_zero
from centripush.models.parameters import G
from centripush.models.planar import (
    SUPPORT_NAMES,
    PlanarCase,
    PlanarLimitsStatus,
    PlanarResult,
    PlanarStatus,
    default_duration,
    simulate_planar,
    tipping_speed,
)
from centripush.models.planar.dynamics import tipping_speed_sliding
from centripush.models.planar.loads import tipping_speed_pushing
from centripush.models.planar.result import MOTION_RESOLUTION

__all__ = ["planar_limits_json", "run_limits", "run_simulate", "write_outputs"]


def write_outputs(result: PlanarResult, out_dir: str | Path) -> list[Path]:
    """Write the time series (CSV) and the figure of a planar run into ``out_dir``
    (both or neither: :func:`~centripush.design.output.atomic_dir`)."""
    out = Path(out_dir)
    buf = io.StringIO()
    buf.write(
        "t_s,X_m,Y_m,heading_rad,VX_m_per_s,VY_m_per_s,yaw_rate_rad_per_s,"
        "N_a_N,N_b_N,N_c_N,contact_force_N\n"
    )
    cols = np.column_stack(
        (result.t, result.x, result.y, result.heading, result.velocity,
         result.support_loads, result.contact_force)
    )  # fmt: skip
    for row in cols:
        buf.write(",".join(f"{v:.12g}" for v in row) + "\n")
    fig = result.plot()
    svg = io.StringIO()
    fig.savefig(svg, format="svg")
    with atomic_dir(out, marker="timeseries.csv") as tmp:
        (tmp / "timeseries.csv").write_text(buf.getvalue(), encoding="utf-8")
        (tmp / "planar.svg").write_text(svg.getvalue(), encoding="utf-8")
    return [out / "timeseries.csv", out / "planar.svg"]


def run_simulate(case: PlanarCase, args: argparse.Namespace) -> int:
    """The ``simulate`` subcommand on a planar case."""
    duration = args.duration if args.duration is not None else case.scenario.duration
    try:
        total = duration if duration is not None else default_duration(case)
        with progress(total, f"simulate {case.name} (planar)") as bar:
            bar.enabled = bar.enabled and not args.json
            result = simulate_planar(case, args.duration, progress=bar.update)
    except (ValueError, RuntimeError) as exc:
        print(f"centripush: error: {exc}", file=sys.stderr)
        return 2 if isinstance(exc, ValueError) else 1
    if args.out is not None:
        say_written(write_outputs(result, args.out))
    data = result.to_dict()
    if args.json:
        print_json(data)
    else:
        _print_simulation(case, result, data)
    if result.status == PlanarStatus.NOT_STEADY:  # a complete run: exit 0, as in 1-D
        print(f"centripush: warning: {data['message']}", file=sys.stderr)
    elif not result.status.ok:
        print(f"centripush: {result.status.value}: {data['message']}", file=sys.stderr)
        return 1
    return 0


def _print_simulation(case: PlanarCase, r: PlanarResult, data: dict[str, Any]) -> None:
    span, step = display_value(float(r.t[-1]), "time"), display_value(r.step, "time")
    print(f"case {case.name} (planar): {r.status.value} ({data['message']}), {span}, step {step}")
    m = r.metrics
    loads = np.min(r.support_loads, axis=0)
    print("  min support loads     " + ", ".join(
        f"N_{n} {v * 1e3:.1f} mN" for n, v in zip(SUPPORT_NAMES, loads, strict=True)))  # fmt: skip
    if r.tipping:
        print(f"  tipping               support {r.tipping_support} at "
              f"{display_value(r.tipping_time, 'time')}")  # fmt: skip
    if m is None:
        return
    print(f"  steady window         {display_value(m.window[0], 'time')} .. "
          f"{display_value(m.window[1], 'time')}")  # fmt: skip
    print(f"  inertial load         {display_value(m.inertial_load, 'force'):>10}  (largest load "
          "change by the d'Alembert moment at com_height, included)")  # fmt: skip
    speed = math.hypot(m.velocity_forward, m.velocity_lateral)
    fwd, lat = (rounding_zero(v, speed) for v in (m.velocity_forward, m.velocity_lateral))
    print(f"  velocity fwd / lat    {display_value(fwd, 'velocity'):>10} / "
          f"{display_value(lat, 'velocity')} (body frame)")  # fmt: skip
    # straight (no turning radius): the yaw rate is at rounding level and shows as 0
    straight = m.turning_radius is None
    print(f"  yaw rate              {_yaw(m.yaw_rate, straight):>10}")
    radius = "straight" if straight else display_value(m.turning_radius, "dimension")
    print(f"  turning radius        {radius:>10}")
    if m.mean_force is not None:
        print(f"  steady mean force     {m.mean_force * 1e3:10.3f} mN")
        print(f"  ripple (peak-peak)    {(m.ripple or 0.0) * 1e3:10.3f} mN")
        print(f"  yaw drift             {_yaw(m.yaw_drift, straight):>10}")
        # a slide at rounding level of the platform's mean speed shows as 0
        slide = rounding_zero(m.tip_slide or 0.0, speed)
        print(f"  tip slide             {display_value(slide, 'velocity'):>10}")
    if m.drift is not None:
        print(f"  drift vs window before{m.drift:10.2e}")
    print(f"  steady state reached  {data['steady_reached']!s:>10}")
    tau, below = data["time_constant"], data["time_constant_below"]
    if below is not None:
        print(f"  time constant         {'n/a':>10}  ({settles_message(below)})")
    elif tau is not None:
        print(f"  time constant         {display_value(tau, 'time'):>10}")


def _yaw(rate: float | None, straight: bool) -> str:
    """A yaw rate [rad/s] as shown (deg/s); 0 when the run is straight (rounding level)."""
    return display_value(0.0 if straight and rate is not None else rate, "yaw_rate")


def planar_limits_json(case: PlanarCase) -> dict[str, Any]:
    """The ``limits --json`` object of a planar case (module docstring)."""
    w_tip, i_tip = tipping_speed(case)
    speeds = {abs(m.speed) for m in case.motors}
    pushing: tuple[float, int] | None = None
    if len(speeds) == 1 and case.push:
        unbalance = sum(m.unbalance for m in case.motors)
        mu_s = case.platform.mu_s

        def blocking(w: float) -> float:
            return unbalance * w * w * math.sqrt(1 + mu_s**2) - mu_s * case.total_mass * G

        pushing = tipping_speed_pushing(case, blocking)
        if not math.isfinite(pushing[0]):  # (inf, -1): no support unloads below 1e6 rad/s
            pushing = None
    sliding, sliding_support = tipping_speed_sliding(case, w_tip)
    free = simulate_planar(replace(case, push=False), None)
    m = free.metrics
    ok = free.status == PlanarStatus.OK and m is not None
    wmax = max(speeds)
    status = PlanarLimitsStatus(free.status.value)
    message = f"free run at the case speeds: {free.message}"
    if ok and m is not None and not free.advances:
        status = PlanarLimitsStatus.NO_MOTION
        message = (
            f"the free platform does not move at the case speeds (mean speed "
            f"{math.hypot(m.velocity_forward, m.velocity_lateral):.3g} m/s, yaw rate "
            f"{m.yaw_rate:.3g} rad/s: below {MOTION_RESOLUTION:g} of their largest in the "
            "window, the time stepping's error; below the motion onset)"
        )
    elif ok:
        message = PlanarLimitsStatus.OK.message
    return {
        "status": status.value,
        "message": message,
        "tipping_speed": w_tip,
        "tipping_support": SUPPORT_NAMES[i_tip] if i_tip >= 0 else None,
        "tipping_speed_pushing": None if pushing is None else pushing[0],
        "tipping_support_pushing": None if pushing is None else SUPPORT_NAMES[pushing[1]],
        "tipping_margin": w_tip / wmax - 1.0,
        "tipping_speed_sliding": sliding,
        "tipping_support_sliding": sliding_support,
        "free_velocity": m.velocity_forward if ok and m is not None else None,
        "planar": {
            "velocity": {
                "forward": m.velocity_forward if m is not None else None,
                "lateral": m.velocity_lateral if m is not None else None,
            },
            "yaw_rate": m.yaw_rate if m is not None else None,
            "turning_radius": m.turning_radius if m is not None else None,
        },
    }


def run_limits(case: PlanarCase, args: argparse.Namespace) -> int:
    """The ``limits`` subcommand on a planar case."""
    data = planar_limits_json(case)
    if args.json:
        print_json(data)
        return 0
    wmax = max(abs(m.speed) for m in case.motors)
    print(f"case {case.name} (planar) at |omega| max = {wmax:.1f} rad/s")
    print(f"  tipping speed         {data['tipping_speed']:10.1f} rad/s  "
          f"(support {data['tipping_support']}, held: a = 0, no needle force)")  # fmt: skip
    if data["tipping_speed_sliding"] is not None:
        print(f"  tipping speed, sliding{data['tipping_speed_sliding']:10.1f} rad/s  "
              f"(support {data['tipping_support_sliding']}, free run, inertia)")  # fmt: skip
    if data["tipping_speed_pushing"] is not None:
        w_push, s_push = data["tipping_speed_pushing"], data["tipping_support_pushing"]
        print(f"  tipping speed, pushing{w_push:10.1f} rad/s  "
              f"(support {s_push}, needle at the blocking force)")  # fmt: skip
    v = data["planar"]["velocity"]
    if v["forward"] is not None:
        print(f"  free velocity fwd/lat {v['forward'] * 1e3:10.4f} / {v['lateral'] * 1e3:.4f} mm/s")
        yaw = data["planar"]["yaw_rate"]
        print(f"  yaw rate              {_yaw(yaw, data['planar']['turning_radius'] is None):>10}")
    return 0
