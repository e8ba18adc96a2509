"""Benchmark: the exact hybrid simulator against an event-driven ``solve_ivp`` peer.

The peer is written as a careful user would write it: the same hybrid modes and
transition rules, each mode integrated by ``scipy.integrate.solve_ivp`` with a stiff
method (Radau, analytic Jacobian), terminal event functions with directions for the
mode changes (restart at each one), non-terminal events for the extrema of F_c, and
∫F_c dt carried as an extra state for the mean force.

Cases: the 2 s soft-needle static push (paper Fig. 14b) and the 0.1 s Table 1
approach of the stiff pin (paper Fig. 6–7).  The reference is
``centripush.models.hybrid`` at rtol = 1e-12 (its convergence is checked in
``tests/test_hybrid.py``).  For each method and tolerance the script prints the metric
errors against the reference, the wall time, and the speed ratio at equal (or better)
accuracy, and writes them to its section of ``benchmarks/RESULTS.md``.

Run: ``.venv/bin/python benchmarks/bench_hybrid.py``
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np
from _results import Section
from scipy.integrate import solve_ivp

from centripush.design.case import bundled_case, load_case
from centripush.models.hybrid import simulate
from centripush.models.parameters import Case, G

_TRACE = False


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
    """Event-driven hybrid simulation with solve_ivp (Radau) restarted at every event."""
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

        def ev(fn, kind, direction, terminal=True, events=events, kinds=kinds, t_start=t_start):  # type: ignore[no-untyped-def]
            # a root at the restart instant itself is the event just handled: hide it
            def wrapped(t_, y_, fn=fn):  # type: ignore[no-untyped-def]
                if terminal and t_ <= t_start + 1e-9 * T:
                    return -float(direction) or fn(t_, y_)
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
            ev(lambda t, y: y[0] - y[2] - eps_x, "touch", 1)
            if y[0] - y[2] > 0:
                ev(lambda t, y: phi(y), "recontact", 1)

        def _dphi(t: float, y: np.ndarray) -> float:
            d = fun(t, y)
            return k * (d[0] - d[2]) + b * (d[1] - d[3])

        if _TRACE:
            print("seg", t, t_next, pm, qm, cm, flush=True)
        sol = solve_ivp(
            fun,
            (t, t_next),
            y,
            method=method,
            rtol=rtol,
            atol=atol,
            jac=jac,
            events=events,
            max_step=T / 50,  # events are sampled at steps: do not step over a stick phase
        )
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
    r = simulate(case, duration, rtol=rtol, record=False)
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
    return max(abs(a - b) / abs(b) for a, b in pairs)


def timed(fn, *args):  # type: ignore[no-untyped-def]
    """(result, best wall time): repeated while the runs total < 2 s (at least once, at
    most 100 times).

    The shared machine is noisy (bursts of a few tenths of a second that double every
    small numpy call); the best of the runs is the estimate.  Both methods get the same
    2 s window to meet a quiet moment, so a fast method is not judged on a handful of
    runs that all fell in one burst.
    """
    best, spent, runs = math.inf, 0.0, 0
    while runs == 0 or (spent < 2.0 and runs < 100):
        t0 = time.perf_counter()
        out = fn(*args)
        dt = time.perf_counter() - t0
        best, spent, runs = min(best, dt), spent + dt, runs + 1
    return out, best


Row = tuple[str, float, float, float, int]  # method, rtol, max rel error, wall [s], episodes


def _fastest_within(runs: list[Row], error_max: float) -> Row | None:
    """The fastest of ``runs`` whose error is at most ``error_max`` (None if none is)."""
    ok = [r for r in runs if r[2] <= error_max]
    return min(ok, key=lambda r: r[3]) if ok else None


def bench(name: str, duration: float, peer_rtols: tuple[float, ...], section: Section) -> None:
    case = load_case(bundled_case(name))
    ref, t_ref = timed(ours, case, duration, 1e-12)
    print(f"\n== {name}, {duration} s ==  reference: models.hybrid rtol=1e-12 ({t_ref:.3f} s)")
    print(f"   peak {ref.peak:.6e} N, episodes {ref.episodes}, x_M {ref.x_platform:.6e} m")
    rows: list[Row] = []
    for rtol in (1e-6, 1e-9):
        m, dt = timed(ours, case, duration, rtol)
        rows.append(("hybrid (expm)", rtol, error(m, ref), dt, m.episodes))
    failures: list[str] = []
    for rtol in peer_rtols:
        try:
            m, dt = timed(peer_simulate, case, duration, rtol)
        except PeerFailure as exc:
            print(f"   solve_ivp Radau rtol={rtol:.0e}: FAILED: {exc}")
            failures.append(f"- solve_ivp Radau rtol={rtol:.0e}: FAILED: {exc}")
            continue
        rows.append(("solve_ivp Radau", rtol, error(m, ref), dt, m.episodes))
    section.heading(f"{name}, {duration} s")
    section.note(f"reference: centripush.models.hybrid at rtol = 1e-12, {t_ref:.3f} s")
    section.table(
        ["method", "rtol", "max rel error", "wall s", "contact episodes"],
        [[meth, f"{rtol:.0e}", f"{err:.3e}", dt, ep] for meth, rtol, err, dt, ep in rows],
    )
    for line in failures:
        section.note(line)
    print(f"   {'method':<16} {'rtol':>8} {'max rel err':>12} {'wall [s]':>9} {'episodes':>8}")
    for meth, rtol, err, dt, ep in rows:
        print(f"   {meth:<16} {rtol:8.0e} {err:12.3e} {dt:9.3f} {ep:8d}")

    def say(line: str) -> None:
        print(line)
        section.note(f"- {line.strip()}")

    best_ours = [r for r in rows if r[0].startswith("hybrid")]
    peers = [r for r in rows if r[0].startswith("solve_ivp")]
    for o in best_ours:
        # the cheapest peer run at least as accurate as ours, else the most accurate one
        p = _fastest_within(peers, o[2])
        if p is not None:
            say(
                f"   ours rtol={o[1]:.0e}: {p[3] / o[3]:.1f}x faster than the peer at "
                f"rtol={p[1]:.0e} (peer error / ours: {p[2]:.1e} vs {o[2]:.1e})"
            )
        else:
            p = min(peers, key=lambda r: r[2])
            say(
                f"   ours rtol={o[1]:.0e}: no peer run reached its accuracy ({o[2]:.1e}); "
                f"the most accurate peer ({p[2]:.1e}, rtol={p[1]:.0e}) took "
                f"{p[3] / o[3]:.1f}x longer"
            )

    for p in peers:
        # at the accuracy of each peer run: our fastest run that is at least as accurate
        o = _fastest_within(best_ours, p[2])
        if o is not None:
            say(
                f"   at the peer's rtol={p[1]:.0e} accuracy ({p[2]:.1e}): ours (rtol={o[1]:.0e}, "
                f"{o[2]:.1e}) is {p[3] / o[3]:.1f}x faster ({o[3] * 1e3:.1f} ms vs "
                f"{p[3] * 1e3:.0f} ms)"
            )


if __name__ == "__main__":
    results = Section("bench_hybrid", "exact hybrid simulator against a solve_ivp peer")
    bench("stiff-pin-table1", 0.1, (1e-5, 1e-7, 1e-9), results)
    bench("soft-needle-fig14", 2.0, (1e-5, 1e-7, 1e-9), results)
    results.write()
