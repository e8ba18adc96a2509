"""The steady-state model: the exact periodic orbit of a case and its public functions.

:class:`SteadyStateModel` finds the orbit of the static-object push with set-valued
Coulomb friction (docs/model.md §4) and keeps it as a CasADi function of (k, b, ω):

1. the mode sequence is *found*: exact event-driven shooting of the return map
   (:mod:`.shooting`) from a good guess (the stall force of the load orbit), Newton on
   P^m(x) = x for period multiples m = 1..4, the first stable orbit kept;
2. the switching equations of that sequence (:mod:`.switching`) are solved by
   ``casadi.rootfinder`` (Newton), so every metric is a differentiable CasADi expression
   of (k, b, ω, M_t, n m_e r, μ, μ_s); derivatives come from the implicit-function
   theorem (:mod:`.compiled`);
3. after every solve the orbit is validated (:mod:`.admissibility`); a failed check
   triggers re-detection.

The time constant comes from the load orbits without time marching (:mod:`.tau`).
"""

from __future__ import annotations

import math
import threading
from collections import OrderedDict
from collections.abc import Mapping
from typing import Any

import casadi as ca
import numpy as np
from scipy.optimize import brentq

from centripush.models.conventions import moving_threshold, split_time_constant
from centripush.models.parameters import Case, require_case
from centripush.models.periodic.admissibility import choose_extrema, layout_from_orbit
from centripush.models.periodic.compiled import Buffered, Structure, output_index
from centripush.models.periodic.compiled import structure as _structure
from centripush.models.periodic.load_orbit import LoadOrbit, load_solver, platform_orbit
from centripush.models.periodic.load_orbit import mean_velocity as _mean_velocity
from centripush.models.periodic.load_orbit import stall_force as _stall_force
from centripush.models.periodic.result import METRICS, Derivatives, PeriodicResult, PeriodicStatus
from centripush.models.periodic.segments import (
    MODE_NAMES,
    TWO_PI,
    Params,
    params_of,
)
from centripush.models.periodic.shooting import Stuck, find_orbit
from centripush.models.periodic.switching import Layout, orbit_metrics
from centripush.models.periodic.tau import detect_nodes, node_function
from centripush.models.platform import blocking_force, liftoff_speed

__all__ = [
    "SteadyStateModel",
    "critical_stiffness",
    "force_velocity",
    "free_velocity",
    "params_of",
    "periodic_orbit",
    "stall_force",
    "steady_state_function",
    "time_constant",
]

#: positions in the output column of the compiled model
_MEAN, _MAX, _MIN, _TAU, _FREE = (
    output_index(name)
    for name in ("mean_force", "max_force", "min_force", "time_constant", "free_velocity")
)
#: position of the max |residual| [N] in the warm call's results (:meth:`Structure.warm`)
_RESIDUAL = 3


#: structures a model keeps to try before shooting when its sequence stops holding
SEEN_STRUCTURES = 4


class SteadyStateModel:
    """The exact periodic orbit of one case as a CasADi function of (k, b, ω).

    Built once for the mode sequence found at the case's (k, b, ω).  ``function`` is a
    ``casadi.Function("steady", [k, b, omega], [mean_force, ripple, min_force,
    min_compression, time_constant, rms_ripple])`` (N, N, N, m, s, N), differentiable through the
    switching equations (implicit-function theorem), usable inside Opti/nlpsol; it is
    exact where the sequence it was built for holds and warm-started at the last
    validated orbit.  ``solve(k, b, omega)`` returns a validated
    :class:`PeriodicResult`, re-detecting the sequence and rebuilding when it changed
    (``function`` then follows the new sequence).  ``rebuilds`` counts the builds.
    ``derivatives=False`` leaves :attr:`PeriodicResult.derivatives` empty and skips the
    jacobian (and its one-off build) when only values are wanted.
    """

    def __init__(self, case: Case, derivatives: bool = True):
        self.case = case
        self.derivatives = derivatives  # False: results carry no derivatives (studies)
        self._platform = [
            case.total_mass,
            case.actuator.unbalance,
            case.platform.friction,
            case.platform.mu_s,
        ]
        #: the free velocity of every solve by shooting (as a new model's first solve),
        #: not from the v̄ nodes of a warm solve (which near onset may hold a slowly
        #: moving free orbit that shooting does not find); periodic_orbit sets it
        self.shoot_free = False
        self._free: dict[tuple[float, ...], float] = {}  # v̄(0) by (ω, M_t, n m_e r, μ, μ_s)
        #: the free orbits met, by sequence, the last one last (continuation)
        self._free_orbits: OrderedDict[tuple[tuple[int, ...], int], LoadOrbit] = OrderedDict()
        self._struct: Structure | None = None
        self._fn: ca.Function | None = None
        self._fn_x: np.ndarray | None = None
        self.rebuilds = 0
        self._below_onset = False  # was the last solve below onset?
        #: the structures this model solved with (a chain crossing sequence boundaries
        #: back and forth tries them before shooting), by layout and node sequences
        self._seen: OrderedDict[tuple[Any, ...], Structure] = OrderedDict()
        self._seen_mark: tuple[Structure, list[LoadOrbit]] | None = None  # last kept
        self._precheck_passed: tuple[float, ...] | None = None  # (ω, M_t, n m_e r, μ_s)
        self.last: PeriodicResult | None = None
        self.last = self.solve(
            case.manipulator.stiffness, case.manipulator.damping, case.actuator.speed
        )

    def for_case(self, case: Case, cold_guess: bool = False) -> SteadyStateModel:
        """A model of ``case`` (other platform values, e.g. a robust-design scenario)
        warm-started at this model's mode sequence and last orbit.

        The first solve (at ``case``'s k, b, ω) re-detects the sequence by shooting only
        when this one does not hold there, so a family of nearby cases costs one detection.
        ``cold_guess``: that detection starts from the stall force, as a new model's does,
        not from this model's last mean force.
        """
        new = SteadyStateModel.__new__(SteadyStateModel)
        new.case = case
        new.derivatives = self.derivatives
        new._platform = [
            case.total_mass,
            case.actuator.unbalance,
            case.platform.friction,
            case.platform.mu_s,
        ]
        new.shoot_free = self.shoot_free
        new._free = self._free  # a function of the platform values alone
        new._free_orbits = OrderedDict(self._free_orbits)
        new._struct = None if self._struct is None else self._struct.copy()
        new._fn = None
        new._fn_x = None
        new.rebuilds = 0
        new._below_onset = self._below_onset
        new._seen = OrderedDict()
        new._seen_mark = None
        new._precheck_passed = None
        new.last = None if cold_guess else self.last
        new.last = new.solve(
            case.manipulator.stiffness, case.manipulator.damping, case.actuator.speed
        )
        return new

    # -- the CasADi function -------------------------------------------------------
    @property
    def function(self) -> ca.Function:
        """casadi.Function("steady", [k, b, omega], [mean_force, ripple, min_force,
        min_compression, time_constant, rms_ripple]) for the current sequence, warm at the
        last orbit."""
        if self._struct is None:
            msg = "" if self.last is None else self.last.message
            raise RuntimeError(f"no periodic orbit to build on: {msg}")
        if self._fn is None or self._fn_x is not self._struct.x:
            self._fn = self._struct.function(self._platform)
            self._fn_x = self._struct.x
        return self._fn

    @property
    def structure(self) -> Structure | None:
        """The compiled functions of the current mode sequence (None before an orbit)."""
        return self._struct

    @property
    def mode_sequence(self) -> tuple[str, ...]:
        """The mode sequence the current structure solves for."""
        if self._struct is None:
            return ()
        return tuple(MODE_NAMES[m] for m in self._struct.layout.modes)

    # -- solving -------------------------------------------------------------------
    def solve(self, k: float, b: float, omega: float) -> PeriodicResult:
        """Validated periodic orbit at (k [N/m], b [N·s/m], ω [rad/s])."""
        # params_of(self.case, k, b, omega), the platform's values read once
        res = self._solve(Params(float(k), float(b), float(omega), *self._platform))
        self._below_onset = res.status == PeriodicStatus.BELOW_ONSET
        struct = self._struct
        if struct is None or self.shoot_free:
            return res
        mark = self._seen_mark
        if mark is None or mark[0] is not struct or mark[1] is not struct.nodes:
            self._seen_mark = (struct, struct.nodes)  # the same again: nothing to move
            key = (struct.layout, tuple((o.modes, o.multiple) for o in struct.nodes))
            self._seen[key] = struct
            self._seen.move_to_end(key)
            while len(self._seen) > SEEN_STRUCTURES:
                self._seen.popitem(last=False)
        return res

    def _try_seen(self, p: Params) -> PeriodicResult | None:
        """The current structure failed: the other structures this model solved with,
        the most recent first, each warm from its own last orbit; None when none holds
        (then the sequence is detected by shooting).  Not for ``shoot_free`` models."""
        current = self._struct
        for other in reversed(list(self._seen.values())):
            if other is current:
                continue
            self._struct = other
            res = self._try(p, [])
            if res is not None:
                return res
        self._struct = current
        return None

    def _solve(self, p: Params) -> PeriodicResult:
        platform = (p.w, p.m, p.ub, p.mus)  # what the lift-off and onset checks read
        if platform != self._precheck_passed:
            pre = _precheck(p)
            if pre is not None:
                return pre
            self._precheck_passed = platform
        notes: list[str] = []
        if self._below_onset:
            # next to a point below onset (a chain crossing the onset): its one shooting
            # first, not a warm solve that fails below onset
            try:
                vfree = self._free_velocity(p)
            except RuntimeError:
                vfree = math.inf  # the detection below reports it
            if not _advances(p, vfree):
                return _below_onset(p, vfree)
        if self._struct is not None:
            given = None
            if self.shoot_free:
                try:
                    given = self._free_velocity(p)
                except RuntimeError:  # reported by the detection below
                    given = None
            res = self._try(p, notes, vfree=given)
            if res is None and not self.shoot_free:
                res = self._try_seen(p)
            if res is not None:
                return res
        # (re-)detect the mode sequence by shooting
        try:
            vfree = self._free_velocity(p)
        except RuntimeError as exc:  # the free platform has no periodic orbit (μ → 0)
            return PeriodicResult(
                PeriodicStatus.FAILED, f"no periodic orbit of the free platform: {exc}"
            )
        if not _advances(p, vfree):
            return _below_onset(p, vfree)
        guess = math.nan
        if self.last is not None and self.last.mean_force:
            guess = self.last.mean_force
        else:
            guess = _stall_force(p)
        try:
            orbit = find_orbit(p, guess if math.isfinite(guess) else 0.5 * p.f0)
        except Stuck:
            return PeriodicResult(
                PeriodicStatus.BELOW_ONSET, "the platform sticks for ever", free_velocity=vfree
            )
        except RuntimeError as exc:
            return PeriodicResult(
                PeriodicStatus.FAILED, f"no periodic orbit found: {exc}", free_velocity=vfree
            )
        layout, x0 = layout_from_orbit(orbit.segments, orbit.multiple, p)
        fbar0 = float(orbit_metrics(layout, x0, p.vector())["mean_force"])
        nodes = detect_nodes(p, fbar0) if fbar0 > 0 else []
        self._struct = _structure(layout, nodes, x0)
        self.rebuilds += 1
        res = self._try(p, notes, fresh=True, vfree=vfree)
        if res is None:
            res = PeriodicResult(
                PeriodicStatus.FAILED,
                "the switching equations of the detected sequence have no admissible root: "
                + "; ".join(notes),
                free_velocity=vfree,
            )
        return res

    def _free_velocity(self, p: Params) -> float:
        """v̄(0) [m/s] of the free platform at ``p``, kept by its platform values (it
        does not depend on k or b): by shooting (``shoot_free``, or when the last free
        orbit's sequence does not hold here), else by continuation of the last free
        orbit (its switching equations solved from its phases and validated)."""
        key = (p.w, p.m, p.ub, p.mu, p.mus)
        value = self._free.get(key)
        if value is None:
            value = None if self.shoot_free else self._free_continued(p)
            if value is None:
                try:
                    orbit = platform_orbit(p, 0.0)
                except Stuck:
                    orbit = None
                value = 0.0 if orbit is None else orbit.mean_velocity
                if orbit is not None:
                    self._keep_free(orbit)
            if len(self._free) >= 256:
                self._free.clear()
            self._free[key] = value
        return value

    def _keep_free(self, orbit: LoadOrbit) -> None:
        key = (orbit.modes, orbit.multiple)
        self._free_orbits[key] = orbit
        self._free_orbits.move_to_end(key)
        while len(self._free_orbits) > SEEN_STRUCTURES:
            self._free_orbits.popitem(last=False)

    def _free_continued(self, p: Params) -> float | None:
        """v̄(0) [m/s] from the free orbits met (the last one first) at ``p``: Newton on
        a sequence's switching equations from its phases, the first root that is an
        orbit of its sequence (:func:`.load_orbit.load_orbit_margin`); None when none
        is."""
        pv = p.vector()
        for orbit in reversed(list(self._free_orbits.values())):
            phases, resid, vbar, margin = _free_solver(orbit)(orbit.phases, pv)
            if not np.all(np.isfinite(phases)):
                continue
            if not float(resid[0]) <= 1e-9 * p.f0 or not float(margin[0]) <= 0.0:
                continue
            value = float(vbar[0])
            self._keep_free(LoadOrbit(0.0, value, orbit.modes, tuple(phases), orbit.multiple))
            return value
        return None

    def _try(
        self, p: Params, notes: list[str], fresh: bool = False, vfree: float | None = None
    ) -> PeriodicResult | None:
        """Solve with the current structure, validate; None when it does not hold here."""
        struct = self._struct
        assert struct is not None
        pv = p.vector()
        # one call: root, outputs, residual, admissibility margins (and derivatives); a
        # diverged rootfinder returns its last iterate, which the residual rejects
        x0, n0, tangent = struct.x, struct.node_x, struct.tangent
        warm = struct.warm(self.derivatives)

        def attempt(p_last: list[float], dzdp: np.ndarray) -> tuple[list[np.ndarray], float]:
            # started at z_last + dz/dp (p − p_last) (continuation); the call's own arrays
            # (overwritten by its next call): copy what is kept; a NaN or inf in x makes
            # its sum non-finite (the max |residual| skips NaN)
            got = warm.views(x0, n0, pv, p_last, dzdp)  # got[0]: x
            finite = math.isfinite(got[-1][1])  # the sum of x
            return got, got[_RESIDUAL].item() if finite else math.inf

        f0 = p.f0
        if tangent is not None:  # continuation: start from the predicted orbit
            got, r = attempt(*tangent)
            if not r <= 1e-9 * f0:  # the prediction overshot: from the last orbit
                got, r = attempt(pv, struct.no_tangent)
        else:
            got, r = attempt(pv, struct.no_tangent)
        x, out, node_ph, _, checks, high, low, node_margin = got[:8]
        if not r <= 1e-9 * f0:
            notes.append(f"Newton did not converge (residual {r:.2e} N)")
            return None
        worst, _, dz_sum = got[-1].tolist()
        values = out.tolist()
        bad = []
        if worst > 0.0:  # the largest margin: some check fails
            margins = checks.tolist()
            bad = [msg for msg, c in zip(struct.check_messages, margins, strict=True) if c > 0.0]
        if not bad:
            tol = 1e-7 * f0
            if high.item() > values[_MAX] + tol or low.item() < values[_MIN] - tol:
                if not fresh:
                    # same sequence, other extrema: re-layout around this root and retry
                    n2 = 2 * struct.layout.n
                    layout, extra = choose_extrema(struct.layout, x[:n2], p)
                    x0 = np.concatenate([x[:n2], extra])
                    self._struct = _structure(layout, struct.nodes, x0)
                    self.rebuilds += 1
                    return self._try(p, notes, fresh=True, vfree=vfree)
                bad.append("the tracked force extremum is not the global one")
        if bad:
            notes.extend(bad)
            return None
        # column-major [parameter, metric]: kept as [metric, parameter]
        jac = got[8].copy().reshape(7, len(METRICS)).T if self.derivatives else None
        dzdp: np.ndarray | None = got[9].copy() if self.derivatives else None  # column-major
        # the v̄ nodes left their sequences
        if values[_MEAN] > 0 and not node_margin.item() <= 0.0:
            if fresh and vfree is None:
                notes.append("the v̄ nodes of τ do not follow their sequences")
                return None
            if vfree is None:  # below onset needs no nodes: one shooting, not five
                vfree = self._free_velocity(p)
                if not _advances(p, vfree):
                    return _below_onset(p, vfree)
            nodes = detect_nodes(p, values[_MEAN])
            if nodes and not fresh:
                self._struct = _structure(struct.layout, nodes, x)
                self.rebuilds += 1
                return self._try(p, notes, fresh=True, vfree=vfree)
            struct.nodes = nodes
            values[_TAU] = math.nan
            values[_FREE] = math.nan
            if self.derivatives:
                jac = struct.jacobian(x, None, pv)
                dzdp = None
        if vfree is None:
            free = values[_FREE]
            vfree = free if math.isfinite(free) else self._free_velocity(p)
        if not _advances(p, vfree):
            return _below_onset(p, vfree)
        struct.x = x.copy()
        if math.isfinite(values[_TAU]):  # the nodes held: start from them next time
            struct.node_x = node_ph.copy()
        # a usable tangent: every entry finite (their sum is, barring an overflow to inf,
        # which only drops the predictor)
        ok = dzdp is not None and math.isfinite(dz_sum)
        struct.tangent = (pv, dzdp) if ok and dzdp is not None else None
        return _result(struct.layout, x, values, jac, p, vfree, self.case, self.rebuilds)


_FREE_SOLVERS = threading.local()


def _free_solver(orbit: LoadOrbit) -> Buffered:
    """Buffered (phases0, p) -> (phases, max |residual| [N], v̄, admissibility margin) of
    the free platform's orbit of ``orbit``'s sequence (Newton from phases0), built once
    per sequence and thread."""
    cache: dict[tuple[tuple[int, ...], int], Buffered] | None = getattr(_FREE_SOLVERS, "fns", None)
    if cache is None:
        cache = _FREE_SOLVERS.fns = {}
    key = (orbit.modes, orbit.multiple)
    if key not in cache:
        rf, _ = load_solver(orbit.modes, orbit.multiple)
        ph0, pm = ca.MX.sym("ph0", len(orbit.modes)), ca.MX.sym("p", 7)
        ph = rf(ph0, ca.vertcat(pm, 0.0))
        g, vbar, _, margin, _ = node_function(orbit)(ph, pm, 0.0)
        fn = ca.Function("free_orbit", [ph0, pm], [ph, ca.mmax(ca.fabs(g)), vbar, margin])
        cache[key] = Buffered(fn)
    return cache[key]


def _advances(p: Params, vfree: float) -> bool:
    """Does the free platform advance?  v_free above the rounding level of
    :func:`~centripush.models.conventions.moving_threshold` (the test of
    :func:`centripush.models.hybrid.motion_onset_speed`)."""
    return vfree > moving_threshold(p.ub, p.w, p.m)


def _below_onset(p: Params, vfree: float) -> PeriodicResult:
    return PeriodicResult(
        PeriodicStatus.BELOW_ONSET,
        f"the free platform does not advance at {p.w:.1f} rad/s (v_free = {vfree:.3g} m/s)",
        free_velocity=vfree,
    )


def _precheck(p: Params) -> PeriodicResult | None:
    lift = float(liftoff_speed(p.m, p.ub))
    if p.w >= lift:
        return PeriodicResult(
            PeriodicStatus.LIFTOFF,
            f"omega = {p.w:.1f} rad/s is at or above lift-off ({lift:.1f} rad/s): "
            "N < 0 in the cycle",
        )
    fb = float(blocking_force(p.m, p.ub, p.w, p.mus))
    if fb <= 0:
        return PeriodicResult(
            PeriodicStatus.BELOW_ONSET,
            f"omega = {p.w:.1f} rad/s is below slip onset: the platform never slips",
        )
    return None


def _result(
    layout: Layout,
    x: np.ndarray,
    values: list[float],
    jac: np.ndarray | None,
    p: Params,
    vfree: float,
    case: Case,
    rebuilds: int,
) -> PeriodicResult:
    """The result of a validated orbit: ``values`` the outputs in the order of
    :data:`METRICS`, ``jac`` their derivatives [metric, parameter] (None without)."""
    n = layout.n
    named = dict(zip(METRICS, values, strict=True))
    fbar, fmin, dmin = named["mean_force"], named["min_force"], named["min_compression"]
    # τ < T (the push settles within one period): no τ, its bound T (docs/model.md §4)
    tau, tau_below = split_time_constant(named["time_constant"], TWO_PI / p.w)
    derivs: Mapping[str, Mapping[str, float]] = {}
    if jac is not None:  # μ_s = μ (no friction_static given): one friction parameter
        derivs = Derivatives(jac, tied=case.platform.friction_static is None)
    # the orbit from its first segment start after θ = 0 (mod m T), as shooting finds
    # it (:func:`.shooting.find_orbit`): a structure carried across designs keeps the
    # segment it started from, whose start may have moved across θ = 0
    span = TWO_PI * layout.multiple
    starts = x[: 2 * n].tolist()
    r, first = 0, span  # the segment whose start comes first after 0 (mod span)
    for j in range(n):
        at = math.fmod(starts[j], span)  # np.mod: the same for v >= 0
        if at < 0.0:
            at += span
        if 0.0 < at < first:
            r, first = j, at
    order = [*range(r, n), *range(r)]
    phis = [starts[j] + (span if j < r else 0.0) for j in order]
    modes = tuple(layout.modes[j] for j in order)
    shift = math.floor(phis[0] / TWO_PI) * TWO_PI

    def moved(at: tuple[str, int]) -> tuple[str, int]:
        return (at[0], (at[1] - r) % n)

    diag: dict[str, Any] = {
        "spring_forces": [starts[n + j] for j in order],  # N, k δ at each segment start
        "extrema": {"max": moved(layout.max_at), "min": moved(layout.min_at)},
        "rebuilds": rebuilds,
        "bilateral": {"min_force": fmin, "min_compression": dmin, "mean_force": fbar},
    }
    if fmin <= 0.0 or dmin <= 0.0:
        which = "force (min F_c <= 0)" if fmin <= 0.0 else "geometric (min δ <= 0)"
        return PeriodicResult(
            PeriodicStatus.DETACHED,
            f"the tip detaches: {which}; bilateral orbit min F_c = {fmin:.4g} N, "
            f"min δ = {dmin:.4g} m",
            free_velocity=vfree,
            period_multiple=None,
            diagnostics=diag,
        )
    return PeriodicResult(
        status=PeriodicStatus.OK,
        message="periodic orbit found and validated"
        + (f" (period {layout.multiple} T)" if layout.multiple > 1 else ""),
        mean_force=fbar,
        ripple=named["ripple"],
        rms_ripple=named["rms_ripple"],
        max_force=named["max_force"],
        min_force=fmin,
        min_compression=dmin,
        period_multiple=layout.multiple,
        mode_sequence=tuple(MODE_NAMES[m] for m in modes),
        switching_angles=tuple(v - shift for v in phis),
        time_constant=tau,
        time_constant_below=tau_below,
        free_velocity=vfree,
        derivatives=derivs,
        diagnostics=diag,
        params=p,
    )


def steady_state_function(case: Case, derivatives: bool = True) -> SteadyStateModel:
    """The CasADi periodic model of ``case`` built at its (k, b, ω): :class:`SteadyStateModel`."""
    return SteadyStateModel(case, derivatives)


#: the model each thread's :func:`periodic_orbit` carries from call to call (by
#: ``derivatives``)
_CARRIED = threading.local()


def periodic_orbit(case: Case, derivatives: bool = True) -> PeriodicResult:
    """The validated exact periodic orbit of ``case`` (object held static, tip attached);
    ``derivatives=False``: without :attr:`PeriodicResult.derivatives` (cheaper build).

    Warm from the call before (in this thread): when the mode sequence of the last orbit
    holds at ``case`` the call is one warm solve from that orbit (the root of the same
    switching equations, validated as a new model's first solve is); otherwise the
    sequence is detected by shooting from the stall force, as for a new model, and the
    compiled functions of a sequence met before are reused (:func:`.compiled.structure`).
    """
    require_case(case)
    carried: dict[bool, SteadyStateModel] | None = getattr(_CARRIED, "models", None)
    if carried is None:
        carried = _CARRIED.models = {}
    last = carried.get(derivatives)
    if last is not None and last.structure is not None:
        model = last.for_case(case, cold_guess=True)
    else:
        model = SteadyStateModel(case, derivatives)
        model.shoot_free = True
    if model.structure is not None:
        carried[derivatives] = model
    res = model.last
    assert res is not None
    return res


def force_velocity(case: Case, force: float) -> float:
    """v̄(F; ω) [m/s] of the platform alone under a constant opposing force F [N]."""
    return _mean_velocity(params_of(case), float(force))


def free_velocity(case: Case) -> float:
    """Mean velocity of the free platform v̄(0) [m/s] at the case's speed."""
    return force_velocity(case, 0.0)


def stall_force(case: Case) -> float:
    """The constant load at which the platform stops on average, v̄(F) = 0 [N]."""
    return _stall_force(params_of(case))


def time_constant(case: Case) -> float | None:
    """τ [s] of docs/model.md §4 predicted from v̄(F) (no time marching, :mod:`.tau`);
    None if there is no attached orbit.

    τ = ∫_{F_i}^{0.632 F̄} dF / (k v̄ (1 − (T/2) k v̄')), F_i = k ξ̄.  It assumes a
    quasi-steady push: where (T/2) k |v̄'| approaches 1 (τ below about one period) the
    modified equation and the window-mean picture fail, and the tip may detach during
    the first periods (the bilateral orbits used here do not model that).  A τ below one
    period (F_i >= 0.632 F̄ included) is None: the push settles within one period
    (:attr:`PeriodicResult.time_constant_below` = T, docs/model.md §4).
    Its agreement with the hybrid simulation is measured by
    ``benchmarks/bench_periodic.py`` and ``benchmarks/bench_crosscheck.py``.
    """
    return periodic_orbit(case, derivatives=False).time_constant


def critical_stiffness(case: Case, notion: str = "force") -> float:
    """k_c(ω) [N/m]: the largest k that keeps the tip attached at the case's b and ω.

    ``notion``: "force" (min F_c > 0) or "geometric" (min δ > 0), both from the
    bilateral orbit (the spring may pull) whose margins cross zero at k_c.  nan when no
    stiffness in [1, M_t ω²/2] N/m is attached.
    """
    if notion not in ("force", "geometric"):
        raise ValueError('notion must be "force" or "geometric"')
    key = "min_force" if notion == "force" else "min_compression"
    model = SteadyStateModel(case, derivatives=False)
    b, w = case.manipulator.damping, case.actuator.speed

    def margin(k: float) -> float:
        res = model.solve(k, b, w)
        if res.ok:
            return float(getattr(res, key))
        bil = res.diagnostics.get("bilateral")
        return math.nan if bil is None else float(bil[key])

    k_hi_limit = 0.5 * case.total_mass * w**2
    k = 10.0
    last_ok = None
    while k < k_hi_limit:
        mk = margin(k)
        if math.isnan(mk):
            return math.nan
        if mk <= 0:
            if last_ok is None:
                return math.nan
            return float(brentq(margin, last_ok, k, xtol=1e-6 * last_ok, rtol=1e-10))
        last_ok = k
        k *= 1.5
    return math.nan
