"""Reproduction topic: the planar platform of Eq. 2 (ICRA 2006; docs/model.md §12).

Parameter set: the bundled planar case ``paper-robot-planar`` (the paper's motors,
mass and friction; the support, motor and needle positions are assumed, as its file
says).  Four parts: straight motion with equal motors against the 1-D model (the
reduction of §12), turning over a small map of the two motor speeds and with motors of
opposite sense, steering by the motors' phase at equal speeds, and a push with the
needle on and off the centre line.  Every run has
a fixed length (the settling time of ``models.planar.default_duration`` plus the
steady window), so the topic costs a few tens of runs of under a second of motion.
"""

from __future__ import annotations

import math
from dataclasses import replace

import matplotlib.figure
import numpy as np

from centripush.design.input.case import bundled_case, load_case
from centripush.design.input.planar_case import bundled_planar_case, load_any_case
from centripush.design.reporting.kit import Figure, Section, Table
from centripush.models.display import rounding_zero
from centripush.models.hybrid import free_velocity
from centripush.models.parameters import Scenario, replace_dotted
from centripush.models.planar import PlanarCase, PlanarResult, default_duration, simulate_planar

__all__ = ["MAP_SPEEDS", "PHASES_DEG", "planar_case", "sections"]

#: motor speeds of the turning map [rad/s]: multiples of 50 rad/s, so every pair has a
#: common period of 2π/50 s and the steady window is whole periods of both motors
MAP_SPEEDS: tuple[float, ...] = (800.0, 850.0, 900.0, 950.0)
#: s, length of a push run (the stiff needle below settles well within it)
PUSH_DURATION = 1.0
#: N/m, the needle of the push runs: stiffer than Fig. 10's 100 N/m, so that the push
#: settles within the run (τ of about 50 ms instead of about 0.5 s)
PUSH_STIFFNESS = 1000.0
#: m, the lateral offset of the off-centre needle tip
NEEDLE_OFFSET = 5e-3
#: deg, phases of the right motor against the left one at equal speeds (the phase map)
PHASES_DEG: tuple[float, ...] = (0.0, 30.0, 60.0, 90.0, 120.0, 150.0, 180.0)


def planar_case() -> PlanarCase:
    """The bundled case of the paper's robot (``design/cases/planar``)."""
    case = load_any_case(bundled_planar_case("paper-robot-planar"))
    assert isinstance(case, PlanarCase)
    return case


def _speeds(case: PlanarCase, left: float, right: float) -> PlanarCase:
    motors = (replace(case.motors[0], speed=left), replace(case.motors[1], speed=right))
    return replace(case, motors=motors)


def _free(case: PlanarCase, left: float, right: float, phase: float = 0.0) -> PlanarResult:
    """Free motion at motor speeds ``left``, ``right`` [rad/s], the right motor ``phase``
    [rad] ahead of the left one."""
    c = replace(_speeds(case, left, right), push=False)
    if phase:
        right_motor = replace(c.motors[1], phase=c.motors[1].phase + phase)
        c = replace(c, motors=(c.motors[0], right_motor))
    return simulate_planar(c, default_duration(c))


def _mm(v: float | None, digits: int = 4) -> str:
    return "–" if v is None else f"{v * 1e3:.{digits}g}"


def _straight_section(case: PlanarCase) -> Section:
    w = case.motors[0].speed
    run = _free(case, w, w)
    m = run.metrics
    assert m is not None
    one_d = load_case(bundled_case("paper-platform"))
    one_d = replace_dotted(
        one_d, {"actuator.speed": w, "platform.friction": case.platform.friction}
    )
    v1 = free_velocity(one_d)
    rows = [
        ["forward velocity", _mm(m.velocity_forward), _mm(v1), "mm/s"],
        # rounding shows as 0: a lateral velocity at rounding level of the forward one, the
        # yaw rate of a straight run (the stepper's no-turn rule)
        [
            "lateral velocity",
            _mm(rounding_zero(m.velocity_lateral, m.velocity_forward), 3),
            "0",
            "mm/s",
        ],
        [
            "yaw rate",
            "0" if m.turning_radius is None else f"{math.degrees(m.yaw_rate):.3g}",
            "0",
            "deg/s",
        ],
        [
            "least support loads N_a, N_b, N_c",
            ", ".join(f"{v * 1e3:.1f}" for v in m.support_load_min),
            "–",
            "mN",
        ],
        ["d'Alembert part of the loads (largest change)", _mm(m.inertial_load, 3), "–", "mN"],
    ]
    err = m.velocity_forward / v1 - 1.0
    return Section(
        "Planar platform (Eq. 2): straight motion with equal motors",
        [
            "The paper's robot is a plate on three supports driven by two vibration motors "
            "(ICRA 2006, Eq. 2); the 1-D model of the rest of this report is its "
            "simplification. The planar model (docs/model.md §12) runs the bundled case "
            "`design/cases/planar/paper-robot-planar.toml`: the paper's mass, motors and "
            "friction, with support, motor and needle positions that are not published "
            "and were assumed (the case file says which). With the two motors mirrored "
            "about the x axis, at equal speeds and in phase, the platform must go straight "
            f"at the 1-D model's free velocity: at {w:.0f} rad/s the planar run gives "
            f"{m.velocity_forward * 1e3:.4g} mm/s against {v1 * 1e3:.4g} mm/s "
            f"({100 * err:+.3f} %), with no lateral motion or yaw to rounding.",
            Table(
                ["quantity", "planar model", "1-D model (paper-platform)", "unit"],
                rows,
                f"Free motion, both motors at {w:.0f} rad/s, steady window "
                f"{m.window[0]:.3g}–{m.window[1]:.3g} s.",
            ),
            "The support loads include the d'Alembert force −M_t a of the platform's "
            "horizontal acceleration at the CM height (docs/model.md §12; the 1-D tipping "
            "rows, §2, include it too): the last row is the largest change of a load it "
            "makes, against least loads of the order of 0.1 N. What stays left out is the "
            "pitch and roll dynamics: the supports stay on the ground until a load reaches "
            "zero.",
        ],
    )


def _turning_map(case: PlanarCase) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Yaw rate, forward velocity and turning radius over :data:`MAP_SPEEDS` (NaN where
    the run tips).  Only ω_L <= ω_R is simulated: the case is symmetric about the x
    axis, so swapping the motors mirrors the motion (yaw rate of the other sign, the
    same forward velocity; ``tests/test_planar_dynamics.py`` checks the mirror)."""
    n = len(MAP_SPEEDS)
    yaw, forward, radius = (np.full((n, n), np.nan) for _ in range(3))
    for i, left in enumerate(MAP_SPEEDS):
        for j in range(i, n):
            m = _free(case, left, MAP_SPEEDS[j]).metrics
            if m is None:  # tipped
                continue
            yaw[i, j], yaw[j, i] = m.yaw_rate, -m.yaw_rate
            forward[i, j] = forward[j, i] = m.velocity_forward
            if m.turning_radius is not None:
                radius[i, j] = radius[j, i] = m.turning_radius
    return yaw, forward, radius


def _map_figure(yaw: np.ndarray, forward: np.ndarray) -> matplotlib.figure.Figure:
    fig = matplotlib.figure.Figure(figsize=(9.0, 3.8))
    speeds = np.array(MAP_SPEEDS)
    step = speeds[1] - speeds[0]
    extent = (speeds[0] - step / 2, speeds[-1] + step / 2, speeds[0] - step / 2,
              speeds[-1] + step / 2)  # fmt: skip
    for k, (data, title, unit, cmap) in enumerate(
        (
            (np.degrees(yaw), "yaw rate", "deg/s", "RdBu_r"),
            (forward * 1e3, "forward velocity", "mm/s", "viridis"),
        )
    ):
        ax = fig.add_subplot(1, 2, k + 1)
        lim = float(np.nanmax(np.abs(data))) if cmap == "RdBu_r" else None
        im = ax.imshow(data, origin="lower", extent=extent, cmap=cmap,
                       vmin=-lim if lim else None, vmax=lim)  # fmt: skip
        for i, left in enumerate(speeds):
            for j, right in enumerate(speeds):
                v = float(data[i, j])
                text = "tips" if math.isnan(v) else ("0" if abs(v) < 1e-9 else f"{v:.3g}")
                shade = float(np.asarray(im.norm(np.array([v])))[0]) if math.isfinite(v) else 0.5
                dark = shade > 0.8 or shade < 0.2 if cmap == "RdBu_r" else shade < 0.45
                ax.text(right, left, text, ha="center", va="center", fontsize=7,
                        color="white" if dark else "black")  # fmt: skip
        ax.set_xlabel("right motor ω_R [rad/s]")
        ax.set_ylabel("left motor ω_L [rad/s]")
        ax.set_xticks(speeds)
        ax.set_yticks(speeds)
        ax.set_title(f"{title} [{unit}]")
        fig.colorbar(im, ax=ax, shrink=0.85)
    fig.tight_layout()
    return fig


def _turning_section(case: PlanarCase) -> Section:
    yaw, forward, radius = _turning_map(case)
    n = len(MAP_SPEEDS)
    rows = []
    tipped = []
    for i, left in enumerate(MAP_SPEEDS):
        for j in range(i + 1, n):
            right = MAP_SPEEDS[j]
            if math.isnan(yaw[i, j]):
                tipped.append(f"{left:.0f}/{right:.0f}")
                rows.append([f"{left:.0f}", f"{right:.0f}", "tips", "–", "–"])
                continue
            r = None if math.isnan(radius[i, j]) else float(radius[i, j])
            rows.append([f"{left:.0f}", f"{right:.0f}", f"{math.degrees(yaw[i, j]):.3g}",
                         _mm(forward[i, j], 3), _mm(r, 3)])  # fmt: skip
    w = case.motors[0].speed
    opposite = []
    spins = []
    for left, right in ((w, -w), (w, -0.95 * w)):
        run = _free(case, left, right)
        m = run.metrics
        spins.append(m)
        if m is None:
            opposite.append([f"{left:.0f}", f"{right:.0f}", "tips", "–", "–", "–"])
            continue
        opposite.append([f"{left:.0f}", f"{right:.0f}", f"{math.degrees(m.yaw_rate):.3g}",
                         _mm(m.velocity_forward, 3), _mm(m.velocity_lateral, 3),
                         _mm(m.turning_radius, 3)])  # fmt: skip
    ok = [(i, j) for i in range(n) for j in range(i + 1, n) if not math.isnan(yaw[i, j])]
    sign = "positive (to the left)" if all(yaw[i, j] > 0 for i, j in ok) else "mixed"
    blocks: list[str | Table | Figure] = [
        "With unequal speeds the yaw rate over the map is "
        f"{sign} when the right motor is the faster: the faster motor's side advances "
        "and the platform turns away from it. The map below, like the paper's Fig. 4 for "
        "turning, gives the yaw rate and the forward velocity over the two motor speeds "
        f"({n * (n + 1) // 2} runs of about {default_duration(case):.2g} s of motion). Only "
        "ω_L <= ω_R is simulated; the case is symmetric about the x axis, so swapping the "
        "motors mirrors the motion (the other half of the map, checked in the tests).",
        Figure(
            "planar-turning-map",
            _map_figure(yaw, forward),
            "Free motion over the two motor speeds: yaw rate (left, positive to the left) "
            "and body-frame forward velocity (right); cells marked 'tips' stopped with a "
            "support unloaded.",
        ),
        Table(
            [
                "ω_L [rad/s]",
                "ω_R [rad/s]",
                "yaw rate [deg/s]",
                "forward [mm/s]",
                "turning radius [mm]",
            ],
            rows,
            "Pairs with the right motor faster (the mirror pairs turn the other way).",
        ),
    ]
    if tipped:
        blocks.append(
            f"Some unequal pairs tip ({', '.join(tipped)} rad/s) although both speeds lie "
            "below the equal-speed tipping speed: at unequal speeds the motors drift out "
            "of phase, their vertical forces then pull opposite sides down and up, and "
            "the roll moment about the x axis unloads a rear support. The assumed "
            "motor spacing (15 mm either side) against the support span (20 mm) sets "
            "this limit; turning at speed needs the motors nearer the centre line or "
            "wider rear supports."
        )
    equal, unequal = spins
    spin_text = (
        "With the motors turning in opposite senses their vertical forces stay in phase "
        "(no roll moment) and their forward forces cancel, leaving an oscillating moment "
        "about the CM. "
    )
    if equal is not None and unequal is not None:
        spin_text += (
            "At equal and opposite speeds the rectified friction turns the platform only "
            f"slowly ({math.degrees(equal.yaw_rate):.2g} deg/s); a 5 % difference in "
            f"speed gives {math.degrees(unequal.yaw_rate):.2g} deg/s on a turning radius "
            f"of {_mm(unequal.turning_radius, 3)} mm, a turn nearly in place."
        )
    blocks += [
        spin_text,
        Table(
            [
                "ω_L [rad/s]",
                "ω_R [rad/s]",
                "yaw rate [deg/s]",
                "forward [mm/s]",
                "lateral [mm/s]",
                "turning radius [mm]",
            ],
            opposite,
            "Motors of opposite sense (a negative speed is the other sense of rotation).",
        ),
    ]
    return Section("Planar platform: turning with unequal and opposite motor speeds", blocks)


def _phase_figure(rows: list[tuple[float, PlanarResult]]) -> matplotlib.figure.Figure:
    fig = matplotlib.figure.Figure(figsize=(9.0, 3.4))
    deg = np.array([p for p, _ in rows])
    metrics = [r.metrics for _, r in rows]
    for k, (title, unit, value) in enumerate(
        (
            ("yaw rate", "deg/s", lambda m: math.degrees(m.yaw_rate)),
            ("forward velocity", "mm/s", lambda m: m.velocity_forward * 1e3),
        )
    ):
        ax = fig.add_subplot(1, 2, k + 1)
        ys = np.array([np.nan if m is None else value(m) for m in metrics])
        ax.plot(deg, ys, "o-", color="C0")
        for d, y in zip(deg, ys, strict=True):
            if math.isnan(y):
                ax.annotate("tips", (d, 0.0), ha="center", va="bottom", fontsize=8, color="C3")
        ax.axhline(0.0, color="0.7", lw=0.8)
        ax.set_xlabel("phase of the right motor φ_R − φ_L [deg]")
        ax.set_ylabel(f"{title} [{unit}]")
        ax.set_xticks(deg)
        ax.grid(alpha=0.3)
    fig.tight_layout()
    return fig


def _phase_section(case: PlanarCase) -> Section:
    w = case.motors[0].speed
    runs = [(p, _free(case, w, w, math.radians(p))) for p in PHASES_DEG]
    table = []
    for p, run in runs:
        m = run.metrics
        if m is None:
            table.append([f"{p:g}", "tips", "–", "–", "–"])
            continue
        table.append([f"{p:g}", f"{math.degrees(m.yaw_rate):.3g}", _mm(m.velocity_forward, 3),
                      _mm(m.velocity_lateral, 3), _mm(m.turning_radius, 3)])  # fmt: skip
    turning = [(p, r.metrics) for p, r in runs if r.metrics is not None and p > 0]
    strongest = max(turning, key=lambda pm: abs(pm[1].yaw_rate), default=None)
    text = (
        f"At equal speeds ({w:g} rad/s) the two motors keep a constant phase, and a phase "
        "offset steers: the forward forces no longer peak together, so a yaw moment "
        "oscillates at the motor frequency, and the friction at the supports rectifies it "
        "into a steady turn, while the vertical forces, out of phase too, tilt the "
        "platform from side to side. In phase the platform goes straight (the first row: "
        "the reduction above). "
    )
    if strongest is not None:
        p, m = strongest
        side = "right" if m.yaw_rate < 0 else "left"  # the right motor leads by p > 0
        towards = "towards" if side == "right" else "away from"
        text += (
            f"The strongest turn over the sweep is {abs(math.degrees(m.yaw_rate)):.3g} deg/s "
            f"to the {side} at {p:g}° ({towards} the motor that leads), with the "
            f"platform moving at {_mm(m.velocity_forward, 3)} mm/s. "
        )
        mirror = _free(case, w, w, -math.radians(p)).metrics
        if mirror is not None:
            text += (
                f"A phase of −φ is the mirror image of φ (the case is symmetric about the x "
                f"axis): at −{p:g}° the yaw rate is {math.degrees(mirror.yaw_rate):+.3g} deg/s "
                f"and the forward velocity {_mm(mirror.velocity_forward, 3)} mm/s (the runs "
                "start from rest, which the phase does not shift exactly)."
            )
    return Section(
        "Planar platform: steering by the motors' phase",
        [
            text,
            Figure(
                "planar-phase-sweep",
                _phase_figure(runs),
                f"Free motion at equal speeds ({w:g} rad/s) over the phase of the right "
                "motor against the left one: yaw rate (left, positive to the left) and "
                "body-frame forward velocity (right).",
            ),
            Table(
                [
                    "phase φ_R − φ_L [deg]",
                    "yaw rate [deg/s]",
                    "forward [mm/s]",
                    "lateral [mm/s]",
                    "turning radius [mm]",
                ],
                table,
                "Each run over the steady window after the settling time of "
                "models.planar.default_duration.",
            ),
        ],
    )


def _needle_section(case: PlanarCase) -> Section:
    x, _, z = case.needle.tip
    rows = []
    runs = []
    for y in (0.0, NEEDLE_OFFSET):
        c = replace(case, needle=replace(case.needle, tip=(x, y, z), stiffness=PUSH_STIFFNESS),
                    scenario=Scenario(duration=PUSH_DURATION))  # fmt: skip
        run = simulate_planar(c)
        m = run.metrics
        assert m is not None and m.mean_force is not None
        runs.append(m)
        rows.append([f"{y * 1e3:.0f}", _mm(m.mean_force), _mm(m.ripple),
                     "–" if m.drift is None else f"{m.drift:.2g}", f"{m.yaw_drift:.3g}",
                     _mm(m.tip_slide, 3), ", ".join(f"{v * 1e3:.1f}" for v in
                                                    m.support_load_min)])  # fmt: skip
    on, off = runs
    assert on.mean_force is not None and off.mean_force is not None
    return Section(
        "Planar platform: pushing with the needle on and off the centre line",
        [
            "The paper blames its 17 % gap between simulated and measured force on "
            "moments the 1-D model leaves out. The planar model has them: a needle tip "
            f"{NEEDLE_OFFSET * 1e3:.0f} mm off the centre line presses with a moment "
            "about the CM, so the platform yaws while it pushes and the tip slides along "
            f"the (frictionless) face. Here the push is {PUSH_DURATION:g} s against a "
            f"static face from first contact with a needle of k = {PUSH_STIFFNESS:g} N/m, "
            f"b = {case.needle.damping:g} N·s/m (stiffer than the bundled case's "
            f"{case.needle.stiffness:g} N/m of Fig. 10, so that the push settles within "
            "the run); the mean force changes by "
            f"{100 * (off.mean_force / on.mean_force - 1):+.2f} % with the offset.",
            Table(
                [
                    "tip offset y [mm]",
                    "mean force [mN]",
                    "ripple [mN]",
                    "window drift [–]",
                    "yaw drift [rad/s]",
                    "tip slide [mm/s]",
                    "least loads N_a, N_b, N_c [mN]",
                ],
                rows,
                "The push over the last steady window of the run; window drift: the "
                "relative change of the window's mean force against the window before.",
            ),
            "The yaw drift is the heading change per second of steady push and the tip "
            "slide the tip's mean velocity along the face; both are zero on the centre "
            "line by symmetry. A tip friction (`manipulator.tip_friction`) would resist "
            "the slide.",
        ],
    )


def sections() -> list[Section]:
    """The planar topic of the reproduction report."""
    case = planar_case()
    return [
        _straight_section(case),
        _turning_section(case),
        _phase_section(case),
        _needle_section(case),
    ]
