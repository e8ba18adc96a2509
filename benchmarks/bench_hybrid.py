"""Benchmark: the exact hybrid simulator against event-driven ``solve_ivp`` peers.

The peer is written as a careful user would write it: the same hybrid modes and
transition rules, one smooth ODE per mode integrated by ``scipy.integrate.solve_ivp``
(LSODA, Radau and BDF with the analytic Jacobian; DOP853 too where the modes are not
stiff), terminal event functions with directions for every switch (restart at each
one), non-terminal events for the extrema of F_c, and ∫F_c dt carried as an extra state
for the mean force.  The events armed after a restart follow the state there: a tip
that separates while still compressed (the damper pulled F_c to zero, δ > 0, as the
stiff pin's impacts do) gets the re-contact event F_c ↑ 0 and the gap-opening event
δ ↓ 0, and the touch event δ ↑ 0 only once the gap is open (armed at δ > 0 it is a
false crossing at the restart, which chattered).

Cases: the 2 s soft-needle static push (paper Fig. 14b), the 1 s stiffer needle
(Fig. 9), the 0.1 s Table 1 approach of the stiff pin (paper Fig. 6–7) and 1 s of the
free platform (the object out of reach).  The reference is ``centripush.models.hybrid``
at rtol = 1e-12 (its convergence is checked in ``tests/test_hybrid.py``).  For each
method and tolerance the script prints the largest relative metric error against the
reference and the best wall time, then for every peer run the speed ratio of our
fastest run that is at least as accurate (ours at the peers' rtols 1e-6, 1e-8, 1e-10, at
the default 1e-9 and at 1e-11: a user picks the tolerance that meets the accuracy), and the
smallest such ratio per case; the
first simulation in a fresh interpreter (the compiled kernel loaded from its cache) is
timed too.  Everything goes to its section of ``benchmarks/RESULTS.md``.

Our side is ``cp.simulate`` as a user calls it (time series recorded, the steady
metrics and τ included), timed with the case's mode data reused (the same case again)
and built anew (a new case each call).  The whole comparison runs ``--rounds`` times
(default 3, peers included; the machine is shared) and the summary gives each round's
smallest ratio, the best and the median, with the load average.

Run: ``.venv/bin/python benchmarks/bench_hybrid.py [--rounds N] [--cases a,b]``
"""

from __future__ import annotations

import dataclasses
import math
import os
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from typing import Any

import numpy as np
from _results import Section
from scipy.integrate import solve_ivp

import centripush as cp
from centripush.design.input.case import bundled_case, load_case
from centripush.models.hybrid import simulation
from centripush.models.parameters import Case, G

_TRACE = False
EXPLICIT = ("DOP853", "RK45")  # no Jacobian argument
# a root within MASK·T of a restart is the event just handled; a segment whose event
# location fails (LSODA's interpolant can put a velocity that starts at 0 a rounding
# error on the wrong side right after a restart) is re-run with the wider MASK_RETRY
# windows, then given up (PeerFailure)
MASK, MASK_RETRY = 1e-9, (1e-7, 1e-5)


class PeerFailure(RuntimeError):
    """The peer could not finish (a Zeno-like chatter of restarts)."""


@dataclass
class Metrics:
    peak: float  # N
    mean: float | None  # N, over the last 20 periods (None if not applicable)
    ripple: float | None  # N
    first_contact: float | None  # s
    episodes: int
    x_object: float  # m, object displacement
    x_platform: float  # m


# -- the solve_ivp peer ------------------------------------------------------------------
def peer_simulate(case: Case, duration: float, rtol: float, method: str = "Radau") -> Metrics:
    """Event-driven hybrid simulation with solve_ivp (``method``) restarted at every event."""
    mt, f0, w, th0 = case.total_mass, case.force_amplitude, case.actuator.speed, case.actuator.phase
    mu, mus = case.platform.friction, case.platform.mu_s
    k, b = case.manipulator.stiffness, case.manipulator.damping
    mo, fo = case.object.mass, case.object.friction * case.object.mass * G
    fixed = case.object.fixed
    gap = case.scenario.gap
    T = case.period
    y = np.array([0.0, 0.0, gap, 0.0, 0.0])  # x_M, v_M, x_o, v_o, ∫F_c
    atol = rtol * np.array([1e-5, 1e-3, 1e-5, 1e-3, 1e-4])
    eps_x, eps_f = 0.0, 0.0  # m, N: no hysteresis (degenerate rest modes skip these events)

    def drive(t: float) -> tuple[float, float]:
        th = w * t + th0
        return f0 * math.sin(th), mt * G + f0 * math.cos(th)

    def phi(y: np.ndarray) -> float:
        return k * (y[0] - y[2]) + b * (y[1] - y[3])

    def rest_platform(t: float, y: np.ndarray, c: bool) -> int:
        u, n = drive(t)
        r = u - (phi(y) if c else 0.0)
        return 0 if abs(r) <= mus * n * (1 + 1e-12) else (1 if r > 0 else -1)

    def rest_object(y: np.ndarray, c: bool) -> int:
        if fixed:
            return 2
        fc = phi(y) if c else 0.0
        return 0 if fc <= fo * (1 + 1e-12) else 1

    p, q, c = rest_platform(0.0, y, False), (2 if fixed else 0), False
    t = 0.0
    ts: list[np.ndarray] = []
    fs: list[np.ndarray] = []
    first_contact: float | None = None
    episodes = 0
    rapid = 0  # consecutive events less than 1e-6 T apart
    t_window = duration - 20 * T
    i_window: float | None = None
    while t < duration * (1 - 1e-15):
        t_next = t_window if t < t_window * (1 - 1e-15) else duration
        pm, qm, cm = p, q, c

        def fun(t: float, y: np.ndarray, pm: int = pm, qm: int = qm, cm: bool = cm) -> np.ndarray:
            u, n = drive(t)
            fc = phi(y) if cm else 0.0
            dv = (u - fc - pm * mu * n) / mt if pm else 0.0
            dvo = (fc - qm * fo) / mo if qm in (1, -1) else 0.0
            return np.array([y[1] if pm else 0.0, dv, y[3] if qm in (1, -1) else 0.0, dvo, fc])

        jac = np.zeros((5, 5))
        if pm:
            jac[0, 1] = 1.0
            if cm:
                jac[1] = [-k / mt, -b / mt, k / mt, b / mt, 0.0]
        if qm in (1, -1):
            jac[2, 3] = 1.0
            if cm:
                jac[3] = [k / mo, b / mo, -k / mo, -b / mo, 0.0]
        if cm:
            jac[4] = [k, b, -k, -b, 0.0]

        events: list = []  # type: ignore[type-arg]
        kinds: list[str] = []

        t_start = t
        mask = [MASK]  # widened for a retry of this segment

        def ev(
            fn,
            kind,
            direction,
            terminal=True,
            events=events,
            kinds=kinds,
            t_start=t_start,
            mask=mask,
        ):  # type: ignore[no-untyped-def]
            # a root at the restart instant itself is the event just handled: hide it
            # (an extremum there too: a spurious one only adds a sample of the orbit)
            def wrapped(t_, y_, fn=fn, mask=mask):  # type: ignore[no-untyped-def]
                if t_ <= t_start + mask[0] * T:
                    return -float(direction) or 1.0
                return fn(t_, y_)

            wrapped.terminal = terminal  # type: ignore[attr-defined]
            wrapped.direction = direction  # type: ignore[attr-defined]
            events.append(wrapped)
            kinds.append(kind)

        if pm == 0:
            ev(
                lambda t, y, cm=cm: drive(t)[0] - (phi(y) if cm else 0) - mus * drive(t)[1],
                "unstick+",
                1,
            )
            ev(
                lambda t, y, cm=cm: drive(t)[0] - (phi(y) if cm else 0) + mus * drive(t)[1],
                "unstick-",
                -1,
            )
        else:
            ev(lambda t, y: y[1], "stop", -pm)
        if qm in (1, -1):
            ev(lambda t, y: y[3], "ostop", -qm)
        elif qm == 0 and cm:
            ev(lambda t, y: phi(y) - fo, "ounstick", 1)
        resting = pm == 0 and qm in (0, 2)  # both bodies at rest: δ and F_c constant
        if cm and not resting:
            ev(lambda t, y: phi(y) + eps_f, "off", -1)
            if pm or qm in (1, -1):  # F_c is constant when both bodies rest
                ev(lambda t, y: _dphi(t, y), "extremum", 0, False)
        elif not cm and not resting:
            if y[0] - y[2] > 0:
                # separated while still compressed (the damper pulled the force to 0):
                # F_c may return before the gap opens; a touch needs the gap open first
                # (arming it here would turn δ > 0 into a false crossing at the restart)
                ev(lambda t, y: phi(y), "recontact", 1)
                ev(lambda t, y: y[0] - y[2], "gap", -1)
            else:
                ev(lambda t, y: y[0] - y[2] - eps_x, "touch", 1)

        def _dphi(t: float, y: np.ndarray) -> float:
            d = fun(t, y)
            return k * (d[0] - d[2]) + b * (d[1] - d[3])

        if _TRACE:
            print("seg", t, t_next, pm, qm, cm, flush=True)

        def solve(  # type: ignore[no-untyped-def]
            t: float = t, t_next: float = t_next, y: np.ndarray = y, events=events, jac=jac
        ) -> Any:
            return solve_ivp(
                fun,
                (t, t_next),
                y,
                method=method,
                rtol=rtol,
                atol=atol,
                events=events,
                max_step=T / 50,  # events are sampled at steps: do not step over a stick phase
                **({} if method in EXPLICIT else {"jac": lambda t, y, jac=jac: jac}),
            )

        for retry in (*MASK_RETRY, None):
            try:
                sol = solve()
                break
            except ValueError as exc:  # brentq: "f(a) and f(b) must have different signs"
                if retry is None:
                    raise PeerFailure(f"event location failed near t = {t:.9g} s: {exc}") from exc
                mask[0] = retry
        samples_t = [sol.t]
        samples_y = [sol.y]
        for i, kind in enumerate(kinds):
            if kind == "extremum" and len(sol.t_events[i]):
                samples_t.append(sol.t_events[i])
                samples_y.append(sol.y_events[i].T)
        tt = np.concatenate(samples_t)
        yy = np.concatenate(samples_y, axis=1)
        ts.append(tt)
        fs.append(np.maximum(k * (yy[0] - yy[2]) + b * (yy[1] - yy[3]), 0.0) if cm else 0 * tt)
        t = float(sol.t[-1])
        y = sol.y[:, -1].copy()
        if sol.status == 0:  # reached the window start or the end
            if t_next == t_window:
                i_window = float(y[4])
            continue
        if sol.status != 1:
            raise RuntimeError(sol.message)
        # the earliest terminal event (ignore a root at the restart point itself)
        best, kind = math.inf, ""
        for i, kd in enumerate(kinds):
            if kd != "extremum" and len(sol.t_events[i]):
                te = float(sol.t_events[i][-1])
                if te < best:
                    best, kind = te, kd
        y = sol.y_events[kinds.index(kind)][-1].copy()
        if best - t_start < 1e-6 * T:
            rapid += 1
            if rapid > 50:
                raise PeerFailure(f"event chatter ({kind}) near t = {best:.9g} s")
        else:
            rapid = 0
        t = best
        if _TRACE:
            print(t, kind, pm, qm, cm, flush=True)
        if kind == "stop":
            y[1] = 0.0
            p = rest_platform(t, y, c)
            if p == pm:
                p = 0
        elif kind == "unstick+":
            p = 1
        elif kind == "unstick-":
            p = -1
        elif kind == "ostop":
            y[3] = 0.0
            q = rest_object(y, c)
            if q == qm:
                q = 0
        elif kind == "ounstick":
            q = 1
        elif kind == "off":
            c = False
        elif kind == "gap":  # the gap opened: same modes, the touch event armed
            pass
        elif kind in ("touch", "recontact"):
            c = True
            episodes += 1
            if first_contact is None:
                first_contact = t
        if c != cm:
            if p == 0:
                p = rest_platform(t, y, c)
            if q == 0:
                q = rest_object(y, c)
        if p == 0:
            y[1] = 0.0
        if q in (0, 2):
            y[3] = 0.0
    tcat = np.concatenate(ts)
    fcat = np.concatenate(fs)
    mean = ripple = None
    if i_window is not None and t_window > (first_contact or math.inf):
        w_ = tcat >= t_window
        mean = (float(y[4]) - i_window) / (20 * T)
        ripple = float(fcat[w_].max() - fcat[w_].min())
    return Metrics(
        peak=float(fcat.max()),
        mean=mean,
        ripple=ripple,
        first_contact=first_contact,
        episodes=episodes,
        x_object=float(y[2] - gap),
        x_platform=float(y[0]),
    )


# -- comparison ----------------------------------------------------------------------------
def ours(case: Case, duration: float, rtol: float) -> Metrics:
    """``cp.simulate`` as a user calls it (the time series recorded), its metrics: the
    post-processing (steady window, τ, result) is in the time."""
    r = cp.simulate(case, duration, rtol=rtol)
    s = r.steady
    return Metrics(
        peak=r.peak_contact_force,
        mean=None if s is None else s.mean_force,
        ripple=None if s is None else s.ripple,
        first_contact=r.first_contact_time,
        episodes=r.contact_episodes,
        x_object=r.object_displacement,
        x_platform=r.platform_displacement,
    )


def ours_new_case(case: Case, duration: float, rtol: float) -> Metrics:
    """:func:`ours` on a case not simulated before: ``simulate`` keeps the mode data of
    recent cases, forgotten here, so the time includes building them (a sweep)."""
    simulation._SYSTEMS.clear()
    return ours(case, duration, rtol)


def error(m: Metrics, ref: Metrics) -> float:
    """Largest relative error over the metrics both runs have."""
    pairs = [(m.peak, ref.peak), (m.x_platform, ref.x_platform)]
    if ref.ripple is not None and m.ripple is not None:
        pairs.append((m.ripple, ref.ripple))
    if ref.mean is not None and m.mean is not None:
        pairs.append((m.mean, ref.mean))
    if abs(ref.x_object) > 0:
        pairs.append((m.x_object, ref.x_object))
    if ref.first_contact is not None and m.first_contact is not None:
        pairs.append((m.first_contact, ref.first_contact))
    return max(abs(a - b) / abs(b) for a, b in pairs if b != 0)


#: the most runs of one timing: enough for a sub-millisecond run to fill the same 1 s
#: window as the peers (a cap of 100 timed ours over 20–40 ms, one burst of load)
MAX_RUNS = 20_000


def timed(fn, *args, budget: float = 1.0):  # type: ignore[no-untyped-def]
    """(result, best wall time): repeated while the runs total < ``budget`` s (at least
    once, at most :data:`MAX_RUNS` times).

    The shared machine is noisy (bursts of a few tenths of a second that double every
    small numpy call); the best of the runs is the estimate.  Every method gets the same
    window to meet a quiet moment, so a fast method is not judged on a handful of runs
    that all fell in one burst.
    """
    best, spent, runs = math.inf, 0.0, 0
    while runs == 0 or (spent < budget and runs < MAX_RUNS):
        t0 = time.perf_counter()
        out = fn(*args)
        dt = time.perf_counter() - t0
        best, spent, runs = min(best, dt), spent + dt, runs + 1
    return out, best


Row = tuple[str, float, float, float, int]  # method, rtol, max rel error, wall [s], episodes
#: our tolerances: the peers' (PEER_RTOLS), the default 1e-9 and 1e-11 (the reference
#: is 1e-12; the cost hardly depends on rtol)
OUR_RTOLS = (1e-6, 1e-8, 1e-9, 1e-10, 1e-11)


def _fastest_within(runs: list[Row], error_max: float) -> Row | None:
    """The fastest of ``runs`` whose error is at most ``error_max`` (None if none is)."""
    ok = [r for r in runs if r[2] <= error_max]
    return min(ok, key=lambda r: r[3]) if ok else None


PEER_RTOLS = (1e-6, 1e-8, 1e-10)
#: the implicit Runge–Kutta and BDF peers are the slowest here: not at 1e-10
SLOW_PEERS = ("Radau", "BDF")


def bench(
    label: str, case: Case, duration: float, methods: tuple[str, ...], section: Section | None
) -> tuple[float | None, float | None]:
    """One case: the reference, our runs, every peer method at every tolerance; the
    smallest speed ratio over the peer runs at equal or better accuracy (None if no run
    of ours is as accurate as a peer run), with the case's mode data reused (the same
    case simulated again) and built anew (a new case each call).  ``section``: where the
    tables go (None: printed only)."""
    ours(case, duration, 1e-9)  # the compiled kernel loaded (or compiled) before timing
    ref, t_ref = timed(ours, case, duration, 1e-12)
    print(f"\n== {label}, {duration} s ==  reference: models.hybrid rtol=1e-12 ({t_ref:.4f} s)")
    print(f"   peak {ref.peak:.6e} N, episodes {ref.episodes}, x_M {ref.x_platform:.6e} m")
    rows: list[Row] = []
    new_case: dict[float, float] = {}  # rtol -> wall [s] of a new case
    for rtol in OUR_RTOLS:
        m, dt = timed(ours, case, duration, rtol)
        rows.append(("centripush", rtol, error(m, ref), dt, m.episodes))
        new_case[rtol] = timed(ours_new_case, case, duration, rtol)[1]
    failures: list[str] = []
    for method in methods:
        for rtol in PEER_RTOLS[:2] if method in SLOW_PEERS else PEER_RTOLS:
            try:
                m, dt = timed(peer_simulate, case, duration, rtol, method)
            except (PeerFailure, RuntimeError, ValueError) as exc:
                print(f"   solve_ivp {method} rtol={rtol:.0e}: FAILED: {exc}")
                failures.append(f"- solve_ivp {method} rtol={rtol:.0e}: FAILED: {exc}")
                continue
            rows.append((f"solve_ivp {method}", rtol, error(m, ref), dt, m.episodes))
    load = ", ".join(f"{x:.1f}" for x in os.getloadavg())
    if section is not None:
        section.heading(f"{label}, {duration} s")
        section.note(
            f"reference: centripush.models.hybrid at rtol = 1e-12, {t_ref:.4f} s; "
            f"load average {load} (1, 5, 15 min) after the case"
        )
        section.table(
            ["method", "rtol", "max rel error", "wall s", "new case wall s", "contact episodes"],
            [
                [meth, f"{rtol:.0e}", f"{err:.3e}", dt, new_case.get(rtol, ""), ep]
                if meth == "centripush"
                else [meth, f"{rtol:.0e}", f"{err:.3e}", dt, "", ep]
                for meth, rtol, err, dt, ep in rows
            ],
        )
        for line in failures:
            section.note(line)
    print(f"   {'method':<18} {'rtol':>8} {'max rel err':>12} {'wall [s]':>9} {'episodes':>8}")
    for meth, rtol, err, dt, ep in rows:
        print(f"   {meth:<18} {rtol:8.0e} {err:12.3e} {dt:9.4f} {ep:8d}")

    def say(line: str) -> None:
        print(line)
        if section is not None:
            section.note(f"- {line.strip()}")

    mine = [r for r in rows if r[0] == "centripush"]
    peers = [r for r in rows if r[0].startswith("solve_ivp")]
    worst: float | None = None
    worst_new: float | None = None
    for p in peers:
        # at the accuracy of each peer run: our fastest run that is at least as accurate
        o = _fastest_within(mine, p[2])
        if o is None:
            say(f"   {p[0]} rtol={p[1]:.0e} ({p[2]:.1e}): more accurate than every run of ours")
            continue
        ratio = p[3] / o[3]
        worst = ratio if worst is None else min(worst, ratio)
        ratio_new = p[3] / new_case[o[1]]
        worst_new = ratio_new if worst_new is None else min(worst_new, ratio_new)
        say(
            f"   at {p[0]} rtol={p[1]:.0e} accuracy ({p[2]:.1e}): centripush rtol={o[1]:.0e} "
            f"({o[2]:.1e}) is {ratio:.1f}x faster ({o[3] * 1e3:.2f} ms vs {p[3] * 1e3:.0f} ms; "
            f"new case {ratio_new:.1f}x, {new_case[o[1]] * 1e3:.2f} ms)"
        )
    if worst is not None:
        say(
            f"   smallest ratio at equal or better accuracy, over every peer run: {worst:.1f}x "
            f"(a new case each call: {worst_new:.1f}x)"
        )
    return worst, worst_new


def _free(case: Case) -> Case:
    """The case with the object out of reach (gap 1 m): a free platform."""
    return dataclasses.replace(case, scenario=dataclasses.replace(case.scenario, gap=1.0))


def first_call(cache_dir: str | None = None) -> float:
    """Wall time of the first simulation in a fresh interpreter: the compiled kernel
    loaded from its cache, or compiled when ``cache_dir`` is a new (empty) numba cache."""
    code = (
        "import time; t=time.perf_counter();"
        "from centripush.design.input.case import bundled_case, load_case;"
        "from centripush.models.hybrid import simulate;"
        "c=load_case(bundled_case('stiff-pin-table1'));"
        "t1=time.perf_counter(); simulate(c, 0.01, record=False);"
        "print(time.perf_counter()-t1)"
    )
    env = dict(os.environ, **({"NUMBA_CACHE_DIR": cache_dir} if cache_dir else {}))
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True, env=env
    )
    return float(out.stdout.split()[-1])


if __name__ == "__main__":
    results = Section("bench_hybrid", "exact hybrid simulator against solve_ivp peers")
    stiff = ("LSODA", "Radau", "BDF")
    every = (*stiff, "DOP853")
    cases = [
        ("soft static push (soft-needle-fig14)", "soft-needle-fig14", 2.0, every, False),
        ("stiffer static push (needle-fig9)", "needle-fig9", 1.0, every, False),
        ("Table 1 impact approach (stiff-pin-table1)", "stiff-pin-table1", 0.1, stiff, False),
        ("free platform (paper-platform, object out of reach)", "paper-platform", 1.0, every, True),
    ]  # fmt: skip
    rounds = int(sys.argv[sys.argv.index("--rounds") + 1]) if "--rounds" in sys.argv else 3
    if "--cases" in sys.argv:  # a subset (bundled case names, comma-separated)
        keep = sys.argv[sys.argv.index("--cases") + 1].split(",")
        cases = [c for c in cases if c[1] in keep]
    # every round runs every case again, peers included (the machine is shared: the best
    # and the median over the rounds are reported); the tables are the last round's
    ratios: dict[str, list[tuple[float | None, float | None]]] = {c[0]: [] for c in cases}
    loads: list[str] = []
    for r in range(rounds):
        print(f"\n######## round {r + 1} of {rounds}")
        for label, name, duration, methods, free in cases:
            case = load_case(bundled_case(name))
            section = results if r == rounds - 1 else None
            ratios[label].append(
                bench(label, _free(case) if free else case, duration, methods, section)
            )
        loads.append(", ".join(f"{x:.1f}" for x in os.getloadavg()))

    def cell(v: float | None) -> str:
        return "n/a" if v is None else f"{v:.0f}x"

    def stats(vs: list[float | None]) -> tuple[str, str]:
        ok = [v for v in vs if v is not None]
        return (cell(max(ok)), cell(float(np.median(ok)))) if ok else ("n/a", "n/a")

    results.heading("Summary")
    results.note(
        f"{rounds} rounds (every case and peer run again); load average (1, 5, 15 min) "
        f"after each round: {'; '.join(loads)} (2 cores, shared).  Ratio: the smallest, "
        "over every scipy run, of its wall time over that of our fastest run at equal or "
        "better accuracy, through ``cp.simulate`` (time series recorded, steady metrics "
        "and τ included); new case: our time with the case's mode data built anew each call."
    )
    results.table(
        [
            "case",
            *[f"round {r + 1}" for r in range(rounds)],
            "best",
            "median",
            "new case: best",
            "new case: median",
        ],
        [
            [
                label,
                *[cell(w) for w, _ in vs],
                *stats([w for w, _ in vs]),
                *stats([n for _, n in vs]),
            ]
            for label, vs in ratios.items()
        ],
    )
    cached = first_call()
    with tempfile.TemporaryDirectory() as empty:
        compiled = first_call(empty)
    results.note(
        f"- first simulation in a fresh interpreter: {cached:.2f} s with the compiled "
        f"kernel cached, {compiled:.1f} s when it is compiled (once per machine)"
    )
    print(f"\nfirst call: {cached:.2f} s cached, {compiled:.1f} s compiling")
    results.write()
