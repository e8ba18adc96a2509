"""Reproduction topic: the hybrid (impulse and pushing) simulations of the paper.

Paper Fig. 5 (max impulsive force vs ω), Fig. 6–7 (Table 1 approach from 5 µm),
Fig. 9 and 10 (needle on an aluminium base, static object), Fig. 14b (soft needle at
920 rad/s), Sec. IV (stiff pin against a sensor: an impulse every 1–3 cycles) and the
TRO 2008 soft manipulator (k = 150 N/m, b = 0.01 N·s/m, 947 rad/s, about 30 mN), all
computed by :func:`models.hybrid.simulate` (exact, event driven).  Parameter sets: the
bundled cases named in each section (docs/model.md §6).
"""

from __future__ import annotations

import matplotlib.figure
import numpy as np

from centripush.design.input.case import bundled_case, load_case
from centripush.design.reporting.figures import simulation_figure
from centripush.design.reporting.kit import Figure, Section, Table
from centripush.models.display import rounding_zero
from centripush.models.hybrid import SimulationResult, free_velocity, motion_onset_speed, simulate
from centripush.models.parameters import Case, replace_dotted
from centripush.models.platform import slip_onset_speed

__all__ = ["sections"]

#: paper Fig. 5, max impulsive force read off the plot: (ω [rad/s], F [N])
PAPER_FIG5: tuple[tuple[float, float], ...] = ((800.0, 0.085), (900.0, 0.21), (1000.0, 0.34))
#: paper Sec. IV, measured impulses with the stiff pin: (ω [rad/s], F [N])
PAPER_IMPULSES: tuple[tuple[float, float], ...] = ((800.0, 0.100), (900.0, 0.250))
#: TRO 2008 Fig. 15, mean force of the soft manipulator: (ω [rad/s], F̄ [N])
TRO_MEAN_FORCE: tuple[tuple[float, float], ...] = ((885.0, 0.010), (947.0, 0.030), (1055.0, 0.080))


def _case(name: str) -> Case:
    return load_case(bundled_case(name))


def _episode_peaks(r: SimulationResult) -> list[float]:
    ons = [e.time for e in r.events if e.kind == "contact_on"]
    if not ons:
        return []
    peaks = []
    for a, b in zip(ons, [*ons[1:], r.duration], strict=True):
        m = (r.t >= a) & (r.t <= b)
        if np.any(m):
            peaks.append(float(r.contact_force[m].max()))
    return peaks


def _plot_run(r: SimulationResult, title: str, name: str, caption: str) -> Figure:
    return Figure(name, simulation_figure(r, title), caption)


def _fig5() -> Section:
    wall = _case("stiff-pin-wall")
    pin = _case("stiff-pin-table1")
    speeds = np.arange(750.0, 1051.0, 50.0)
    rows = []
    peaks_wall, peaks_pin = [], []
    for w in speeds:
        rw = simulate(replace_dotted(wall, {"actuator.speed": float(w)}), 0.2, record=False)
        rp = simulate(replace_dotted(pin, {"actuator.speed": float(w)}), 0.1, record=False)
        peaks_wall.append(rw.peak_contact_force)
        peaks_pin.append(rp.peak_contact_force)
        paper = dict(PAPER_FIG5).get(float(w))
        rows.append(
            [
                f"{w:.0f}",
                "–" if paper is None else f"{paper * 1e3:.0f}",
                f"{rw.peak_contact_force * 1e3:.0f} ({rw.contact_episodes})",
                f"{rp.peak_contact_force * 1e3:.0f} ({rp.contact_episodes})",
            ]
        )
    onset = motion_onset_speed(wall)
    fig = matplotlib.figure.Figure(figsize=(6.0, 3.8))
    ax = fig.add_subplot()
    ax.plot(
        speeds,
        np.array(peaks_wall) * 1e3,
        "o-",
        label="model: stiff pin on a wall, μ = 0.4, gap 5 µm",
    )
    ax.plot(speeds, np.array(peaks_pin) * 1e3, "s-", label="model: Table 1 (μ = 0.1), 1 g object")
    pw, pf = np.array(PAPER_FIG5).T
    ax.plot(pw, pf * 1e3, "D", color="C3", label="paper Fig. 5 (read off)")
    ax.set_xlabel("ω [rad/s]")
    ax.set_ylabel("max impulsive force [mN]")
    ax.legend(loc="best", fontsize=8)
    text = f"""\
**Parameter sets**: `stiff-pin-wall` (the paper platform, μ = 0.4, the Table 1 pin
k = 2.5e6 N/m, b = 200 N·s/m, 5 µm from a fixed sensor, 0.2 s) and `stiff-pin-table1`
(Table 1: μ = 0.1, a movable 1 g object, 0.1 s).  The paper does not say which set,
gap or run length Fig. 5 used.

**What differs and why.** The model's impulses are 3–10 times the paper's curve
(85 / 210 / 340 mN at 800 / 900 / 1000 rad/s).  A Kelvin–Voigt impact of the
0.1 kg platform at velocity v peaks near v·sqrt(k M_t) (≈ 500 mN per mm/s here), so
the peak is set by the platform's slip velocity at touch-down, which the paper
calls "random" and does not specify.  On the wall with μ = 0.4 there is **no impact
at all below the motion-onset speed {onset:.0f} rad/s**: the free platform has zero
mean velocity there (see `limits`; the slip-onset speed is
{float(slip_onset_speed(wall.total_mass, wall.actuator.unbalance, 0.4)):.0f} rad/s),
so it never crosses the 5 µm gap.  The paper's numbers lie close to the quasi-static
blocking force F0 sqrt(1+μ²) − μ M_t g (120 / 250 / 410 mN), which suggests its
Fig. 5 is nearer a pressing than an impact force; we could not reproduce it from the
stated model."""
    table = Table(
        [
            "ω [rad/s]",
            "paper Fig. 5 [mN]",
            "wall, μ=0.4: peak [mN] (episodes)",
            "Table 1: peak [mN]",
        ],
        rows,
        "Max contact force of the run (exact event-driven simulation).",
    )
    return Section(
        "Fig. 5: maximum impulsive force",
        [text, table, Figure("fig5-impulsive-force", fig, "Max impulsive force vs ω.")],
    )


def _fig67() -> Section:
    case = _case("stiff-pin-table1")
    r = simulate(case)
    peaks = _episode_peaks(r) or [0.0]
    first = r.first_contact_time if r.first_contact_time is not None else float("nan")
    text = f"""\
**Parameter set**: `stiff-pin-table1` (paper Table 1: M = 0.1 kg, m = 1 g, μ = 0.1,
k = 2.5e6 N/m, b = 200 N·s/m, ω = 800 rad/s, 5 µm gap, both at rest).

The model reproduces the paper's qualitative picture: an impulse train of purely
pushing forces ({r.contact_episodes} separate contacts in 0.1 s, first at
{first * 1e3:.2f} ms; peaks {min(peaks):.2f}–{max(peaks):.2f} N), the
object jumping to a high velocity at each impact while the platform's velocity barely
changes, and the tip touching the object only during the impacts.  The object moved
{r.object_displacement * 1e6:.1f} µm, the platform {r.platform_displacement * 1e6:.1f} µm.
The paper gives no numbers for Fig. 6–7 to compare with; its plotted force scale is
not legible in the text.  Counts: {r.counts["segments"]} segments,
{r.counts["events"]} events, {r.counts["root_calls"]} root searches."""
    return Section(
        "Fig. 6–7: the Table 1 approach from 5 µm",
        [
            text,
            _plot_run(
                r,
                "Table 1, 800 rad/s",
                "fig6-7-table1",
                "Positions, velocities and contact force.",
            ),
        ],
    )


def _static(name: str, duration: float) -> SimulationResult:
    return simulate(_case(name), duration)


def _fig9_10_14() -> Section:
    r9 = _static("needle-fig9", 1.0)
    r10 = _static("needle-fig10", 4.0)
    r14 = _static("soft-needle-fig14", 2.0)
    rows = []
    for label, r in (
        ("Fig. 9: k = 1e3, b = 0.1, 900 rad/s", r9),
        ("Fig. 10: k = 1e2, b = 0.1, 900 rad/s", r10),
        ("Fig. 14b: k = 1e2, b = 0.1, 920 rad/s, 2 s", r14),
    ):
        s = r.steady
        assert s is not None
        tau = "–" if r.time_constant is None else f"{r.time_constant * 1e3:.0f}"
        rows.append(
            [
                label,
                f"{s.mean_force * 1e3:.2f}",
                f"{s.ripple * 1e3:.2f}",
                f"{s.min_force * 1e3:.2f}",
                "yes" if s.force_detached else "no",
                tau,
                f"{s.drift:.1e}",
            ]
        )
    s14, s10 = r14.steady, r10.steady
    assert s14 is not None and s10 is not None
    text = f"""\
**Parameter sets**: `needle-fig9`, `needle-fig10`, `soft-needle-fig14` (the paper
platform, μ = 0.4, a static object, from δ = 0 at rest).

- Fig. 9 (k = 1e3 N/m): impulses eliminated (one contact episode, F_c never returns to
  0) but a large ripple — as the paper says.
- Fig. 10 (k = 1e2 N/m): the ripple is suppressed (peak-to-peak
  {r10.steady.ripple * 1e3 if r10.steady else float("nan"):.2f} mN) at the price of a
  time constant of several hundred ms, the trade-off the paper names.
- Fig. 14b (920 rad/s, 2 s): a smooth force, peak-to-peak ripple
  {s14.ripple * 1e3:.2f} mN where the paper's simulation predicts "down to 5 mN"
  (our ripple is lower; the paper does not give the k and b it used, the text's
  "stiffness less than 1e-3 N/m" reads as a typo, we used the Fig. 10 needle).  The
  mean force after 2 s is {s14.mean_force * 1e3:.1f} mN and still rising (drift
  {s14.drift:.1e} per 20 periods); the paper's measured steady force with this needle
  is about 100 mN at 900 rad/s, which the model does not reach with μ = 0.4: see the
  TRO 2008 section for the dependence on the platform mass and speed."""
    table = Table(
        ["run", "mean F̄ [mN]", "ripple [mN]", "min F_c [mN]", "force-detached", "τ [ms]", "drift"],
        rows,
        "Steady metrics over the last 20 periods.",
    )
    return Section(
        "Fig. 9, 10 and 14b: the needle on an aluminium base, static object",
        [
            text,
            table,
            _plot_run(r9, "Fig. 9: k = 1e3 N/m", "fig9-needle-k1e3", "k = 1e3 N/m, 900 rad/s."),
            _plot_run(r14, "Fig. 14b: 920 rad/s", "fig14b-soft-needle", "Soft needle, 920 rad/s."),
        ],
    )


def _wall() -> Section:
    rows = []
    for w in (800.0, 900.0):
        case = replace_dotted(_case("stiff-pin-wall"), {"actuator.speed": w})
        r = simulate(case, 0.3)
        ons = np.array([e.time for e in r.events if e.kind == "contact_on"])
        iv = np.diff(ons) / case.period
        peaks = _episode_peaks(r)
        rows.append(
            [
                f"{w:.0f}",
                f"{dict(PAPER_IMPULSES)[w] * 1e3:.0f}",
                "none" if not peaks else f"{np.median(peaks) * 1e3:.0f}",
                "–"
                if len(iv) == 0
                else f"{iv.min():.1f}–{iv.max():.1f} (median {np.median(iv):.1f})",
            ]
        )
    text = """\
**Parameter set**: `stiff-pin-wall` (paper platform, μ = 0.4, stiff pin, fixed sensor
5 µm away, 0.3 s).  The paper measured impulses of about 250 mN at 900 rad/s and
100 mN at 800 rad/s, one every 1 to 3 actuation cycles.

At 900 rad/s the model gives impulses every 1–4 cycles, in line with the paper's
1–3, but about three to four times stronger (see Fig. 5 for why: the impact
velocity).  At 800 rad/s the model platform does not move at all — 800 rad/s is
below the motion-onset speed (830 rad/s) of the μ = 0.4 platform — while the real
one did hit the sensor: the real friction is not a single symmetric Coulomb
coefficient (any μ_s > μ moves the onset down to the slip onset, 701 rad/s)."""
    table = Table(
        ["ω [rad/s]", "paper impulse [mN]", "model median impulse [mN]", "cycles between impulses"],
        rows,
    )
    return Section("Stiff pin against a wall (paper Sec. IV, Fig. 12)", [text, table])


def _tro() -> Section:
    tro = _case("tro2008-soft")
    rows = []
    results = {}
    for mass in (0.1, tro.platform.mass):
        onset = motion_onset_speed(replace_dotted(tro, {"platform.mass": mass}))
        for w, paper in TRO_MEAN_FORCE:
            c = replace_dotted(tro, {"platform.mass": mass, "actuator.speed": w})
            # the default duration (until steady); below the motion onset the push
            # only decays towards 0, which no relative test calls steady: 3 s
            below = w < onset
            r = simulate(c, 3.0 if below else None, record=False)
            s = r.steady
            assert s is not None
            results[(mass, w)] = s.mean_force
            rows.append(
                [
                    f"{mass * 1e3:.0f}",
                    f"{onset:.0f}",
                    f"{w:.0f}",
                    f"{paper * 1e3:.0f}",
                    f"{s.mean_force * 1e3:.2f}",
                    f"{s.ripple * 1e3:.2f}",
                    f"{r.duration * 1e3:.0f}",
                    f"{s.drift:.0e}"
                    + (" (below onset)" if below else "" if r.steady_reached else " (not steady)"),
                ]
            )
    f947 = results[(0.1, 947.0)]
    f947b = results[(tro.platform.mass, 947.0)]
    text = f"""\
**Parameter set**: `tro2008-soft` (k = 150 N/m, b = 0.01 N·s/m, static object) on the
ICRA 2006 motors, μ = 0.4, with the platform mass M = 0.1 kg of the paper and the
M = 0.12 kg of TRO 2008 Table I; each run lasts until its push is steady (the default
duration of `simulate`; the drift column compares the last 20 periods with the 20
before).

**With the paper's platform (M = 0.1 kg) the model gives {f947 * 1e3:.1f} mN at
947 rad/s** against TRO 2008's "about 30 mN", and it follows the whole of TRO Fig. 15
(10 / 30 / 80 mN at 885 / 947 / 1055 rad/s).  With TRO's own M = 0.12 kg the mean
force at 947 rad/s drops to {f947b * 1e3:.1f} mN: the heavier platform's motion onset
moves up to about 909 rad/s, and the rectified force grows from zero at the onset.
So TRO's figures are consistent with the 0.1 kg platform, not with its Table I mass
(the bundled case keeps TRO's 0.12 kg, as the case file says)."""
    table = Table(
        [
            "M [g]",
            "motion onset [rad/s]",
            "ω [rad/s]",
            "TRO Fig. 15 [mN]",
            "model F̄ [mN]",
            "ripple [mN]",
            "run [ms]",
            "drift",
        ],
        rows,
        "Steady mean force over the last 20 periods of a push from δ = 0.",
    )
    return Section("TRO 2008 soft manipulator: mean force about 30 mN", [text, table])


def _onset() -> Section:
    """Motion onset from the dynamics against the slip-onset bound (docs/model.md §2)."""
    base = _case("paper-platform")
    rows = []
    for mu_s in (0.4, 0.45):
        c = replace_dotted(base, {"platform.friction_static": mu_s})
        slip = float(slip_onset_speed(c.total_mass, c.actuator.unbalance, mu_s))
        onset = motion_onset_speed(c)
        rows.append([f"{mu_s:g}", f"{slip:.1f}", f"{onset:.1f}", f"{onset / slip:.3f}"])
    speeds = (720.0, 800.0, 830.0, 840.0, 870.0, 900.0, 950.0, 1000.0, 1050.0)
    vrows = []
    for w in speeds:
        c = replace_dotted(base, {"actuator.speed": w})
        # the mirror-image slips cancel to rounding of the velocity scale F0/(M_t ω)
        v = rounding_zero(free_velocity(c), c.force_amplitude / (c.total_mass * w))
        vrows.append([f"{w:.0f}", f"{v * 1e3:.4f}"])
    return Section(
        "Motion onset from the dynamics (paper Sec. II, TRO 2008 eq. 7)",
        [
            "The paper's lower speed bound is read as the slip-onset speed, where the drive "
            "first exceeds static friction (TRO 2008 eq. 7). The hybrid simulation of the "
            "free platform shows the platform does **not** advance there: with equal static "
            "and kinetic friction the forward and backward slips of each cycle are exact "
            "phase-shifted mirror images while each starts from stick, so they cancel and "
            "the mean velocity is exactly zero. Net motion starts only when the slips merge, "
            "at the motion-onset speed below. With static friction above kinetic the "
            "symmetry breaks and motion starts at slip onset. centripush uses the motion "
            "onset, found from the dynamics, as the lower end of every speed window.",
            Table(
                ["μ_s (μ = 0.4)", "slip onset [rad/s]", "motion onset [rad/s]", "ratio"],
                rows,
                "Paper platform (M = 0.1 kg, two motors, m_e = 0.21 g, r = 1.77 mm).",
            ),
            Table(
                ["ω [rad/s]", "free velocity [mm/s]"],
                vrows,
                "Steady mean velocity of the free platform (hybrid simulation), μ_s = μ = 0.4.",
            ),
        ],
    )


def sections() -> list[Section]:
    """The hybrid-simulation sections of the reproduction report."""
    return [_onset(), _fig5(), _fig67(), _fig9_10_14(), _wall(), _tro()]
