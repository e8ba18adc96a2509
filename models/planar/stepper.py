"""The time step of the planar dynamics (docs/model.md §12; run by
:mod:`centripush.models.planar.dynamics`).

Scheme (one step t_k → t_k + h, midpoint Moreau–Jean):

1. q_m = q_k + (h/2) v_k: the geometry (rotation, support and tip offsets, δ_m) at
   the midpoint;
2. the smooth impulses exactly: ∫ sin θ_j dt and ∫ cos θ_j dt over the step in closed
   form, so the motor impulse and each support's ∫N_i dt carry no quadrature error (the
   motor direction is taken at φ_m); the needle force k δ_m + b ġ with ġ at the step's
   mean velocity (the damper implicit: a rank-one term in the step's mass matrix);
3. the friction impulses and the end velocity v_{k+1} from the convex problem of
   :mod:`models.planar.friction`, solved exactly, with bounds c_i = μ ∫N_i dt (μ_s for a
   support that was stuck at the step start; the tip: μ_t h F_c) and the slip
   direction at t_{k+1} (Moreau's choice, which sticks exactly); a step that slides
   throughout (every point sliding at both ends, no slip reversal), or that keeps the
   tip held on the face while the supports slide, takes the direction of the step's
   mean slip velocity instead, and holds the tip's mean tangential velocity at zero
   (:meth:`Stepper.midpoint_slide`);
4. q_{k+1} = q_m + (h/2) v_{k+1};
5. a step whose pattern changes (a point sticks or starts to slip, the needle touches or
   leaves, the tip sticks on the face or its slip reverses) or in which a sliding
   support's slip direction turns by more than TURN_ANGLE h/T (a reversal, or a
   near-stick swinging past) is halved recursively down to h / 2^d, 2^d >= T/h
   (:meth:`Stepper.advance`): a transition's first-order error then falls in a
   sub-step of about h²/T, and a fast turn of the friction direction is followed in
   sub-steps whose turn shrinks with h.

Order: second.  In 1-D phases (every point sliding one way, or stuck) the velocity
update is exact and the position update trapezoidal; the midpoint slip direction keeps
smooth 2-D slip (and a held tip's position) second order, pivots keep their slip
directions, and the refinement above keeps the transitions second order (the reduction
tests, the turning test and ``benchmarks/bench_planar.py`` measure it).  Two things this
rests on: the stick test of :mod:`models.planar.friction` is exact also at a slip onset
whose critical twist is a rotation about a far-away centre (a false stick there delays
the onset by whole steps, a first-order error), and the turn-angle criterion scales with
h.  The support loads take the needle force of the step's start estimate
k δ_m + b ġ(v_k) (replacing it by the step's mean force moved the off-centre push's
metrics far less than the step error does; left as is).

Support loads with the platform's inertia (docs/model.md §12): the friction bounds are
μ ∫N_i dt, and the loads carry the d'Alembert part Na a (:mod:`models.planar.loads`),
whose impulse over the step is exactly Na R(φ_m)ᵀ (v_{k+1} − v_k):

    ∫N_i dt = (weight and motors, closed form) + h (Nf F_n)_i + (Na R(φ_m)ᵀ Δv)_i.

The step's own velocity change is the unknown of the friction problem, so the loads and
v_{k+1} are a fixed point, solved per step by iteration: guess Δv from the last two
steps' accelerations extrapolated to the step's midpoint (zero after a stuck step),
solve, recompute the loads from the new Δv, repeat (with Anderson mixing of the last two
residuals) until the load impulses change by less than LOAD_TOLERANCE (h/T)² W h, a
fixed fraction of the scheme's local error.  This keeps the step's impulse form (the
loads' impulse is exact for the step's Δv, as the motors' is for their phases), hence
the scheme's order; the map contracts by a factor of a few per cent per iteration
(about μ h_c / support span, times the yaw coupling).  Where every support slides, a
load shift that leaves the friction impulse unchanged (all slipping one way: the tilt
moves load between the supports but keeps Σ N_i, so the friction μ Σ N_i is the same)
ends the iteration without another solve (:meth:`Stepper.same_friction`): a straight
push costs about one solve a step, a turning run about two.  Written instead as the
moment balance about the CM (the friction at ground level, −h_c below it; the
d'Alembert force drops out) the coupling is the same: the friction depends on the loads
that depend on it.

The recorded ``support_loads`` are each step's mean loads, (1/h) ∫N_i dt over the step
ending at that row (the loads the friction acted with; row 0 the loads at rest).

Tipping: a step whose mean load of a support is negative stops the run with status
``tipping`` (or ``liftoff`` when the sum of the loads is 0 there), the instant located
by bisection on the closed-form loads within the step, its needle force and
acceleration frozen.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from functools import partial

import numpy as np

from centripush.models.conventions import TAU_FRACTION, split_time_constant
from centripush.models.planar.case import SUPPORT_NAMES, PlanarCase
from centripush.models.planar.friction import (
    PIVOT,
    SLIDE,
    STICK,
    TIP_STUCK,
    SupportProblem,
    Sym3,
    Vec3,
    mul_sym3,
    solve_sym3,
)
from centripush.models.planar.loads import LoadModel, load_model
from centripush.models.planar.result import PlanarMetrics, PlanarResult, PlanarStatus
from centripush.models.planar.window import steady_window

__all__ = [
    "LOAD_ITERATIONS",
    "LOAD_TOLERANCE",
    "TURN_ANGLE",
    "StepState",
    "Stepper",
    "Tipped",
    "keeps_pattern",
]

#: rad per (step / period of the fastest motor): a step in which a sliding support's slip
#: direction turns by more than TURN_ANGLE h / T is refined (0.125 rad at 200 steps; 50 h/T
#: saved about 5 % of the work of a turning run but left about twice its error at 200
#: steps; benchmarks/bench_planar.py measures both)
TURN_ANGLE = 25.0
#: the loads' fixed point per step: at most LOAD_ITERATIONS friction solves, stopped when
#: the load impulses change by at most LOAD_TOLERANCE (h/T)² of the weight's over the step
#: (T the fastest motor's period): a fixed fraction of the scheme's local error, O(h³),
#: so the iteration keeps the scheme's order (benchmarks/bench_planar.py)
LOAD_ITERATIONS = 12
LOAD_TOLERANCE = 0.2


def keeps_pattern(pattern: str, hint: str) -> bool:
    """Did the step keep a smooth sliding pattern (every support sliding, with the tip
    sliding or held) from the step before: then it takes the midpoint rule."""
    return pattern == hint and pattern in (SLIDE, TIP_STUCK)


class StepState:
    """The state at a step boundary, with what the next step needs to know."""

    __slots__ = (
        "acc", "contact", "dv", "h", "hint", "impulse", "loads", "q", "stuck", "tip", "turned",
        "v",
    )  # fmt: skip

    def __init__(
        self,
        q: tuple[float, float, float],
        v: tuple[float, float, float],
        stuck: tuple[bool, bool, bool],
        contact: bool,
        hint: str,
        impulse: float = 0.0,
        tip: int = 0,
    ) -> None:
        self.q, self.v, self.stuck, self.contact, self.hint = q, v, stuck, contact, hint
        self.impulse = impulse  # N s, needle impulse of the step that ended here
        self.loads = (0.0, 0.0, 0.0)  # N s, ∫N_i dt over the step that ended here
        self.dv = (0.0, 0.0)  # m/s, ground-frame V_X, V_Y change over that step
        self.h = 0.0  # s, the length of that step
        #: m/s², ground-frame (a_X, a_Y) of the step before that one and of that one
        self.acc = ((0.0, 0.0), (0.0, 0.0))
        # the tip on the face, with tip friction: its slip sense (±1), 0 stuck or else
        self.tip = tip
        self.turned = False  # a slip direction turned by more than the turn angle


class Tipped(Exception):
    """A support load became negative within the step starting at ``t0`` (the step's
    body-frame needle force and CM acceleration)."""

    def __init__(
        self, t0: float, h: float, f_body: tuple[float, float], acc: tuple[float, float]
    ) -> None:
        self.t0, self.h, self.f_body, self.acc = t0, h, f_body, acc


class Stepper:
    """One run of the scheme (plain floats: the step is a few hundred operations)."""

    def __init__(
        self,
        case: PlanarCase,
        h: float,
        n: int,
        held_force: float | None,
        progress: Callable[[float], None] | None,
    ) -> None:
        self.case, self.h, self.n = case, h, n
        self.held_force = held_force
        self.progress = progress
        p = case.platform
        self.mt = case.total_mass
        self.iz = p.yaw_inertia
        self.minv = (1.0 / self.mt, 1.0 / self.mt, 1.0 / self.iz)
        self.mu, self.mu_s = p.friction, p.mu_s
        self.lm: LoadModel = load_model(case)
        self.supports = tuple((float(x), float(y)) for x, y in p.supports)
        self.motors = [
            (
                m.speed,
                m.phase,
                m.unbalance * m.speed**2,
                m.forward[0],
                m.forward[1],
                m.position[0] * m.forward[1] - m.position[1] * m.forward[0],
                tuple(float(x) for x in m.speed**2 * self.lm.nc[j]),
                tuple(float(x) for x in m.speed**2 * self.lm.ns[j]),
            )
            for j, m in enumerate(case.motors)
        ]
        self.n0 = tuple(float(x) for x in self.lm.n0)
        self.nf = tuple((float(a), float(b)) for a, b in self.lm.nf)
        self.na = tuple((float(a), float(b)) for a, b in self.lm.na)
        #: N s, convergence of the loads' fixed point (of the step's weight impulse)
        self.load_tol = LOAD_TOLERANCE * case.weight
        self.length = max(math.hypot(x, y) for x, y in self.supports)  # m, yaw lever scale
        nd = case.needle
        self.k, self.b, self.mu_t = nd.stiffness, nd.damping, nd.tip_friction
        self.tip = (float(nd.tip[0]), float(nd.tip[1]))
        self.normal = (float(nd.direction[0]), float(nd.direction[1]))  # ground, φ(0) = 0
        self.tangent = (-self.normal[1], self.normal[0])
        self.face = self.normal[0] * self.tip[0] + self.normal[1] * self.tip[1]
        self.face += case.scenario.gap
        self.depth = max(1, math.ceil(math.log2(case.fastest_period / h)))
        self.turn_cos = math.cos(min(0.5 * math.pi, TURN_ANGLE * h / case.fastest_period))
        self.counts = {STICK: 0, PIVOT: 0, SLIDE: 0, "tip_stuck": 0, "dual": 0, "free": 0}
        self.counts["resolves"] = 0
        self.counts["midpoint"] = 0
        self.counts["substeps"] = 0
        self.counts["load_solves"] = 0
        self.counts["load_unconverged"] = 0

    # -- closed-form pieces ------------------------------------------------------------
    def loads_at(
        self, t: float, f_body: tuple[float, float], acc: tuple[float, float] = (0.0, 0.0)
    ) -> tuple[float, float, float]:
        """The loads of :func:`models.planar.loads.support_loads` at ``t`` with the
        body-frame needle force ``f_body`` and CM acceleration ``acc`` [N]."""
        n = list(self.n0)
        for w, th0, _, _, _, _, nc, ns in self.motors:
            th = w * t + th0
            ct, st = math.cos(th), math.sin(th)
            n[0] += ct * nc[0] + st * ns[0]
            n[1] += ct * nc[1] + st * ns[1]
            n[2] += ct * nc[2] + st * ns[2]
        fx, fy = f_body
        ax, ay = acc
        for i in range(3):
            n[i] += self.nf[i][0] * fx + self.nf[i][1] * fy
            n[i] += self.na[i][0] * ax + self.na[i][1] * ay
        return (n[0], n[1], n[2])

    def static_impulses(self, t0: float, h: float) -> list[float]:
        """∫N_i dt over [t0, t0 + h] of the weight and the motors (closed form) [N s]."""
        intn = [self.n0[0] * h, self.n0[1] * h, self.n0[2] * h]
        t1 = t0 + h
        for w, th0, _, _, _, _, nc, ns in self.motors:
            a0, a1 = w * t0 + th0, w * t1 + th0
            isin = (math.cos(a0) - math.cos(a1)) / w
            icos = (math.sin(a1) - math.sin(a0)) / w
            for i in range(3):
                intn[i] += icos * nc[i] + isin * ns[i]
        return intn

    def tip_state(self, q: tuple[float, float, float]) -> tuple[float, float, float, float]:
        """(δ, tangential position, tip offset x, y) at pose q."""
        c, s = math.cos(q[2]), math.sin(q[2])
        rtx = c * self.tip[0] - s * self.tip[1]
        rty = s * self.tip[0] + c * self.tip[1]
        px, py = q[0] + rtx, q[1] + rty
        nx, ny = self.normal
        return nx * px + ny * py - self.face, -ny * px + nx * py, rtx, rty

    def force_at(self, q: tuple[float, float, float], v: tuple[float, float, float]) -> float:
        """F_c = max(0, k δ + b δ̇) while δ > 0 (0 without a face) [N]."""
        if not self.case.push:
            return 0.0
        delta, _, rtx, rty = self.tip_state(q)
        if delta <= 0.0:
            return 0.0
        nx, ny = self.normal
        ddot = nx * v[0] + ny * v[1] + v[2] * (ny * rtx - nx * rty)
        return max(0.0, self.k * delta + self.b * ddot)

    def body_force(self, q: tuple[float, float, float], fc: float) -> tuple[float, float]:
        """Body-frame force of the face on the platform for contact force fc [N]."""
        c, s = math.cos(q[2]), math.sin(q[2])
        nx, ny = self.normal
        return (-fc * (c * nx + s * ny), -fc * (-s * nx + c * ny))

    # -- one step of the scheme --------------------------------------------------------
    def step(self, t0: float, h: float, st: StepState) -> StepState:
        q, v = st.q, st.v
        qm = (q[0] + 0.5 * h * v[0], q[1] + 0.5 * h * v[1], q[2] + 0.5 * h * v[2])
        c, s = math.cos(qm[2]), math.sin(qm[2])
        bx = by = yaw = 0.0
        intn = [self.n0[0] * h, self.n0[1] * h, self.n0[2] * h]
        t1 = t0 + h
        for w, th0, amp, ex, ey, arm, nc, ns in self.motors:
            a0, a1 = w * t0 + th0, w * t1 + th0
            isin = (math.cos(a0) - math.cos(a1)) / w
            icos = (math.sin(a1) - math.sin(a0)) / w
            f = amp * isin
            bx += f * ex
            by += f * ey
            yaw += f * arm
            intn[0] += icos * nc[0] + isin * ns[0]
            intn[1] += icos * nc[1] + isin * ns[1]
            intn[2] += icos * nc[2] + isin * ns[2]
        imp = (c * bx - s * by, s * bx + c * by, yaw)
        rho = tuple((c * x - s * y, s * x + c * y) for x, y in self.supports)
        nx, ny = self.normal
        rtx = c * self.tip[0] - s * self.tip[1]
        rty = s * self.tip[0] + c * self.tip[1]
        delta = nx * (qm[0] + rtx) + ny * (qm[1] + rty) - self.face
        gn = (nx, ny, ny * rtx - nx * rty)
        tx, ty = self.tangent
        gt = (tx, ty, ty * rtx - tx * rty)
        gnv = gn[0] * v[0] + gn[1] * v[1] + gn[2] * v[2]
        f_est = 0.0
        if self.case.push and delta > 0.0:
            f_est = max(0.0, self.k * delta + self.b * gnv)
        base = intn
        mus, mu = self.mu_s, self.mu
        coef = tuple(mus if st.stuck[i] else mu for i in range(3))
        # the loads' impulses ∫N_i dt = base_i + h F_c nfc_i + nag_i · Δv (Δv ground frame):
        # the needle force at the step's start estimate, and the d'Alembert part exactly
        # M_t ∫a dt = M_t Δv (rotated into the body frame at φ_m)
        nfc = tuple(-(nx * (c * f0 - s * f1) + ny * (s * f0 + c * f1)) for f0, f1 in self.nf)
        nag = tuple((c * a0 - s * a1, s * a0 + c * a1) for a0, a1 in self.na)

        def impulses(f: float, dv: tuple[float, float]) -> list[float]:
            return [base[i] + nfc[i] * f * h + nag[i][0] * dv[0] + nag[i][1] * dv[1]
                    for i in range(3)]  # fmt: skip

        mt, iz = self.mt, self.iz
        mv = (mt * v[0] + imp[0], mt * v[1] + imp[1], iz * v[2] + imp[2])
        # fixed point of the loads and the step's velocity change (module docstring):
        # from the last step's acceleration; a stuck step (Δv = 0 again) needs one solve
        # the guess: the last two steps' accelerations extrapolated to this step's midpoint
        if st.h == 0.0 or all(st.stuck):
            dv = (0.0, 0.0)
        else:
            # (linear between equal steps; the last acceleration across a change of step)
            (p0x, p0y), (p1x, p1y) = st.acc
            lam = 1.0 if abs(h - st.h) <= 1e-9 * h else 0.0
            dv = ((p1x + lam * (p1x - p0x)) * h, (p1y + lam * (p1y - p0y)) * h)
        f_load = f_est
        tol = self.load_tol * h * (h / self.case.fastest_period) ** 2
        warm = v
        last: tuple[float, float, float, float] | None = None  # (guess, its image) before
        for _ in range(LOAD_ITERATIONS):
            n = [max(x, 0.0) for x in impulses(f_load, dv)]  # as the friction bounds take them
            v1, pattern, piv, contact, fc = self.solve_step(
                n, coef, partial(impulses, 0.0, dv), f_est, delta, gn, gnv, gt, rho, mv, v,
                warm, st.hint, h,
            )  # fmt: skip
            self.counts["load_solves"] += 1
            f_load = f_est if contact else 0.0
            guess, dv = dv, (v1[0] - v[0], v1[1] - v[1])
            n_new = impulses(f_load, dv)
            dn = (n_new[0] - n[0], n_new[1] - n[1], n_new[2] - n[2])
            if max(abs(dn[0]), abs(dn[1]), abs(dn[2])) <= tol:
                break
            if pattern in (SLIDE, TIP_STUCK) and self.same_friction(dn, rho, v, v1, tol):
                break
            warm = v1
            image = dv
            if last is not None:  # Anderson mixing of the last two residuals
                r0x, r0y = last[2] - last[0], last[3] - last[1]
                r1x, r1y = image[0] - guess[0], image[1] - guess[1]
                ex, ey = r1x - r0x, r1y - r0y
                den = ex * ex + ey * ey
                if den > 0.0:
                    th = (r1x * ex + r1y * ey) / den
                    dv = (image[0] - th * (image[0] - last[2]),
                          image[1] - th * (image[1] - last[3]))  # fmt: skip
            last = (guess[0], guess[1], image[0], image[1])
        else:
            self.counts["load_unconverged"] += 1
        n = n_new
        if min(n) < 0.0:
            fbx, fby = -f_load * (c * nx + s * ny), -f_load * (-s * nx + c * ny)
            ax, ay = c * dv[0] + s * dv[1], -s * dv[0] + c * dv[1]
            raise Tipped(t0, h, (fbx, fby), (ax / h, ay / h))
        ctip = self.mu_t * h * f_est
        self.counts[pattern] += 1
        stuck = (
            (True, True, True)
            if pattern == STICK
            else tuple(i == piv for i in range(3))
            if pattern == PIVOT
            else (False, False, False)
        )
        q1 = (qm[0] + 0.5 * h * v1[0], qm[1] + 0.5 * h * v1[1], qm[2] + 0.5 * h * v1[2])
        hint = pattern if pattern in (STICK, PIVOT, SLIDE, TIP_STUCK) else SLIDE
        tip = 0
        if contact and ctip > 0.0 and pattern not in (STICK, TIP_STUCK):
            slip = gt[0] * v1[0] + gt[1] * v1[1] + gt[2] * v1[2]
            # (a slip at rounding level of the speed, as a dual solution leaves, is none)
            noise = 1e-12 * (abs(gt[0] * v1[0]) + abs(gt[1] * v1[1]) + abs(gt[2] * v1[2]))
            tip = 1 if slip > noise else -1 if slip < -noise else 0
        new = StepState(q1, v1, stuck, contact, hint, fc * h, tip)  # type: ignore[arg-type]
        new.loads, new.dv, new.h = (n[0], n[1], n[2]), dv, h
        new.acc = (st.acc[1], (dv[0] / h, dv[1] / h))
        # a sliding support whose slip direction turns by more than TURN_ANGLE h/T
        # within the step (a reversal, or a near-stick swinging past) is refined too
        if new.stuck == st.stuck and contact == st.contact:
            lim = self.turn_cos
            for px, py in rho:
                u0x, u0y = v[0] - v[2] * py, v[1] + v[2] * px
                u1x, u1y = v1[0] - v1[2] * py, v1[1] + v1[2] * px
                dot = u0x * u1x + u0y * u1y
                if dot < lim * math.sqrt((u0x * u0x + u0y * u0y) * (u1x * u1x + u1y * u1y)):
                    new.turned = True
                    break
        return new

    def solve_step(
        self,
        n: list[float],
        coef: tuple[float, ...],
        n_free: Callable[[], list[float]],
        f_est: float,
        delta: float,
        gn: Vec3,
        gnv: float,
        gt: Vec3,
        rho: tuple[tuple[float, float], ...],
        mv: Vec3,
        v: Vec3,
        warm: Vec3,
        hint: str,
        h: float,
    ) -> tuple[Vec3, str, int, bool, float]:
        """The end velocity of one step with the supports' load impulses ``n`` [N s]
        (>= 0; friction bounds μ n_i), the needle in contact while ``f_est`` > 0: (v1,
        pattern, pivot, contact, the step's mean needle force).  ``n_free`` gives the
        impulses without the needle force, for a step whose damper would pull (no contact
        then); ``warm`` starts the friction problem's search."""
        cs = (coef[0] * n[0], coef[1] * n[1], coef[2] * n[2])
        mt, iz = self.mt, self.iz
        ctip = self.mu_t * h * f_est
        contact = f_est > 0.0
        fc = 0.0
        if contact:
            al = 0.5 * h * self.b
            a = (
                mt + al * gn[0] * gn[0],
                mt + al * gn[1] * gn[1],
                iz + al * gn[2] * gn[2],
                al * gn[0] * gn[1],
                al * gn[0] * gn[2],
                al * gn[1] * gn[2],
            )
            e = h * (self.k * delta + 0.5 * self.b * gnv)
            r = (mv[0] - e * gn[0], mv[1] - e * gn[1], mv[2] - e * gn[2])
            prob = SupportProblem(a, r, rho, cs, gt, ctip, self.minv)
            v1, pattern, piv = prob.solve(warm, hint)
            if keeps_pattern(pattern, hint):
                v1 = self.midpoint_slide(a, r, rho, cs, gt, ctip, v, v1, pattern)
            fc = self.k * delta + self.b * 0.5 * (
                gnv + gn[0] * v1[0] + gn[1] * v1[1] + gn[2] * v1[2]
            )
            if fc < 0.0:  # the damper would pull: no contact in this step
                self.counts["resolves"] += 1
                contact, fc = False, 0.0
                nf = n_free()  # and no needle force in the loads
                cs = (coef[0] * max(nf[0], 0.0), coef[1] * max(nf[1], 0.0),
                      coef[2] * max(nf[2], 0.0))  # fmt: skip
        if not contact:
            a0 = (mt, mt, iz, 0.0, 0.0, 0.0)
            prob = SupportProblem(a0, mv, rho, cs, gt, 0.0, self.minv)
            v1, pattern, piv = prob.solve(warm, hint)
            if keeps_pattern(pattern, hint):
                v1 = self.midpoint_slide(a0, mv, rho, cs, gt, 0.0, v, v1)
        return v1, pattern, piv, contact, fc

    def same_friction(
        self,
        dn: tuple[float, float, float],
        rho: tuple[tuple[float, float], ...],
        v: Vec3,
        v1: Vec3,
        tol: float,
    ) -> bool:
        """With every support sliding, does moving the load impulses by ``dn`` leave the
        friction impulse unchanged: Σ μ dn_i (n_i, (ρ_i × n_i)_z / L) within μ ``tol``, n_i
        the slip directions at both ends of the step?  Then the solve would return the
        same velocity (as when all slide one way: Σ dn_i = 0, the tilt only shifts load),
        and the fixed point is reached without it."""
        length = self.length
        gx = gy = gz = 0.0
        for w in (v, v1):
            fx = fy = fz = 0.0
            for (px, py), d in zip(rho, dn, strict=True):
                ux, uy = w[0] - w[2] * py, w[1] + w[2] * px
                norm = math.hypot(ux, uy)
                if norm == 0.0:
                    return False
                nx, ny = ux / norm, uy / norm
                fx += d * nx
                fy += d * ny
                fz += d * (px * ny - py * nx) / length
            gx, gy, gz = max(gx, abs(fx)), max(gy, abs(fy)), max(gz, abs(fz))
        return max(gx, gy, gz) <= tol

    def midpoint_slide(
        self,
        a: Sym3,
        r: Vec3,
        rho: tuple[tuple[float, float], ...],
        cs: tuple[float, float, float],
        gt: Vec3,
        ctip: float,
        v: Vec3,
        v1: Vec3,
        pattern: str = SLIDE,
    ) -> Vec3:
        """A step that keeps its pattern throughout: friction along the mean slip velocity.

        With every support sliding at both ends the friction force is smooth in v, and the
        backward choice of its direction (u at t_{k+1}) is first order where the slip
        directions turn.  The midpoint choice, A (v − v_f) + Σ c_i G_iᵀ n(G_i w) = 0 with
        w = (v_k + v)/2, is the same convex problem in w with r' = A (v_k + v_f)/2 and
        half the bounds (implicit midpoint rule: second order).  ``pattern`` is SLIDE
        (the tip, with friction, sliding too) or TIP_STUCK (the tip held on the face:
        its mean tangential velocity is then zero, so the held tip does not creep as it
        does when only its end velocity is held).  Kept only when every support (and a
        sliding tip) keeps its slip sense; otherwise the backward solution ``v1`` stands.
        """
        vf = solve_sym3(a, r)
        wf = (0.5 * (v[0] + vf[0]), 0.5 * (v[1] + vf[1]), 0.5 * (v[2] + vf[2]))
        half = (0.5 * cs[0], 0.5 * cs[1], 0.5 * cs[2])
        pw = SupportProblem(a, mul_sym3(a, wf), rho, half, gt, 0.5 * ctip, self.minv)
        start = (0.5 * (v[0] + v1[0]), 0.5 * (v[1] + v1[1]), 0.5 * (v[2] + v1[2]))
        if pattern == SLIDE:
            res = pw.slide(start, max_iter=8)
            w = None if res is None else res[0]
        else:
            w = pw.tip_stuck(start, max_iter=8)
        if w is None:
            return v1
        vn = (2.0 * w[0] - v[0], 2.0 * w[1] - v[1], 2.0 * w[2] - v[2])
        for px, py in rho:
            u0x, u0y = v[0] - v[2] * py, v[1] + v[2] * px
            unx, uny = vn[0] - vn[2] * py, vn[1] + vn[2] * px
            if u0x * unx + u0y * uny <= 0.0:
                return v1
        if pattern == SLIDE and ctip > 0.0:
            s0 = gt[0] * v[0] + gt[1] * v[1] + gt[2] * v[2]
            sn = gt[0] * vn[0] + gt[1] * vn[1] + gt[2] * vn[2]
            if s0 * sn <= 0.0:
                return v1
        self.counts["midpoint"] += 1
        return vn

    def advance(self, t0: float, h: float, st: StepState, depth: int) -> StepState:
        """One step, halved recursively (to h / 2^depth_max) where its pattern changes or
        a slip direction turns fast: the stick/slip or contact transition then falls in a
        sub-step of about h²/T, which keeps the scheme second order through transitions."""
        new = self.step(t0, h, st)
        changed = (
            new.stuck != st.stuck or new.contact != st.contact or new.tip != st.tip or new.turned
        )
        if not changed or depth >= self.depth:
            return new
        self.counts["substeps"] += 1
        half = 0.5 * h
        mid = self.advance(t0, half, st, depth + 1)
        end = self.advance(t0 + half, half, mid, depth + 1)
        end.impulse += mid.impulse
        end.loads = (end.loads[0] + mid.loads[0], end.loads[1] + mid.loads[1],
                     end.loads[2] + mid.loads[2])  # fmt: skip
        return end

    # -- the run -----------------------------------------------------------------------
    def run(self) -> PlanarResult:
        n, h = self.n, self.h
        t = np.arange(n + 1) * h
        q_hist = np.zeros((n + 1, 3))
        v_hist = np.zeros((n + 1, 3))
        loads = np.zeros((n + 1, 3))
        force = np.zeros(n + 1)
        comp = np.zeros(n + 1)
        slide = np.zeros(n + 1)
        applied = np.zeros(n)  # N, mean needle force of each step (impulse / h)
        st = StepState((0.0, 0.0, 0.0), (0.0, 0.0, 0.0), (True, True, True), False, STICK)
        held = self.held_force
        fb0 = self.body_force(st.q, held) if held is not None else (0.0, 0.0)
        d0, s0, _, _ = self.tip_state(st.q)
        comp[0], slide[0] = d0, s0
        loads[0] = self.loads_at(0.0, fb0)
        force[0] = held or 0.0
        status, message = PlanarStatus.OK, "ok"
        tip_time: float | None = None
        tip_support: str | None = None
        last = n
        if min(loads[0]) < 0.0:
            status, message, tip_time, tip_support = self._stop(0.0, 0.0, fb0)
            last = 0
            n = 0
        report_every = max(1, n // 50)
        for k in range(n):
            t0 = k * h
            if held is not None:
                fb = fb0
                base = self.static_impulses(t0, h)
                ld = tuple(base[i] / h + self.nf[i][0] * fb[0] + self.nf[i][1] * fb[1]
                           for i in range(3))  # fmt: skip
                force[k + 1] = held
                applied[k] = held
            else:
                try:
                    st = self.advance(t0, h, st, 0)
                except Tipped as tip:
                    status, message, tip_time, tip_support = self._stop(
                        tip.t0, tip.h, tip.f_body, tip.acc
                    )
                    last = k
                    break
                applied[k] = st.impulse / h
                fc = self.force_at(st.q, st.v)
                fb = self.body_force(st.q, fc)
                force[k + 1] = fc
                ld = (st.loads[0] / h, st.loads[1] / h, st.loads[2] / h)
            q_hist[k + 1], v_hist[k + 1] = st.q, st.v
            delta, sl, _, _ = self.tip_state(st.q)
            comp[k + 1], slide[k + 1] = delta, sl
            loads[k + 1] = ld
            if min(ld) < 0.0:
                status, message, tip_time, tip_support = self._stop(t0, h, fb)
                last = k + 1
                break
            if self.progress is not None and k % report_every == 0:
                self.progress(t0 + h)
        sl_ = slice(0, last + 1)
        return self._result(
            status, message, tip_time, tip_support, t[sl_], q_hist[sl_], v_hist[sl_],
            loads[sl_], force[sl_], comp[sl_], slide[sl_], applied[:last], dict(self.counts),
        )  # fmt: skip

    def _stop(
        self,
        t0: float,
        h: float,
        f_body: tuple[float, float],
        acc: tuple[float, float] = (0.0, 0.0),
    ) -> tuple[PlanarStatus, str, float, str]:
        """The first zero of a support load in [t0, t0 + h] (bisection on the closed
        form, the step's needle force and CM acceleration frozen): status, message, time
        and support."""
        lo, hi = t0, t0 + h
        if min(self.loads_at(lo, f_body, acc)) >= 0.0:
            for _ in range(80):
                mid = 0.5 * (lo + hi)
                if min(self.loads_at(mid, f_body, acc)) < 0.0:
                    hi = mid
                else:
                    lo = mid
        else:
            hi = lo
        ld = self.loads_at(hi, f_body, acc)
        i = int(np.argmin(ld))
        if sum(ld) <= 1e-9 * self.case.weight:
            return PlanarStatus.LIFTOFF, f"lift-off at t = {hi:.6g} s", hi, SUPPORT_NAMES[i]
        msg = f"support {SUPPORT_NAMES[i]} unloaded at t = {hi:.6g} s: the platform tips"
        return PlanarStatus.TIPPING, msg, hi, SUPPORT_NAMES[i]

    # -- metrics ---------------------------------------------------------------------------
    def _result(
        self,
        status: PlanarStatus,
        message: str,
        tip_time: float | None,
        tip_support: str | None,
        t: np.ndarray,
        q: np.ndarray,
        v: np.ndarray,
        loads: np.ndarray,
        force: np.ndarray,
        comp: np.ndarray,
        slide: np.ndarray,
        applied: np.ndarray,
        counts: dict[str, int],
    ) -> PlanarResult:
        h = self.h
        case = self.case
        on = force > 0
        starts = np.flatnonzero(on[1:] & ~on[:-1]) + 1
        episodes = int(len(starts) + (1 if on[0] else 0))
        first = float(t[int(np.argmax(on))]) if np.any(on) else None
        metrics = None
        window, _ = steady_window([m.speed for m in case.motors])
        nw = round(window / h)
        if status == PlanarStatus.OK and len(t) - 1 >= nw:
            metrics = self._metrics(t, q, v, force, comp, slide, applied, loads, nw)
        elif status == PlanarStatus.OK:
            status, message = PlanarStatus.SHORT, PlanarStatus.SHORT.message
        return PlanarResult(
            status=status,
            message=message,
            t=t,
            x=q[:, 0].copy(),
            y=q[:, 1].copy(),
            heading=q[:, 2].copy(),
            velocity=v,
            support_loads=loads,
            contact_force=force,
            compression=comp,
            tip_tangential=slide,
            step=h,
            push=case.push,
            metrics=metrics,
            tipping_time=tip_time,
            tipping_support=tip_support,
            contact_episodes=episodes,
            first_contact_time=first,
            counts=counts,
        )

    def _metrics(
        self,
        t: np.ndarray,
        q: np.ndarray,
        v: np.ndarray,
        force: np.ndarray,
        comp: np.ndarray,
        slide: np.ndarray,
        applied: np.ndarray,
        loads: np.ndarray,
        nw: int,
    ) -> PlanarMetrics:
        h = self.h
        length = nw * h
        i0 = len(t) - 1 - nw
        # body-frame mean velocity: Σ R(φ_m)ᵀ (q_{k+1} − q_k) / window (exact for 1-D)
        dq = np.diff(q[i0:], axis=0)
        phm = 0.5 * (q[i0:-1, 2] + q[i0 + 1 :, 2])
        c, s = np.cos(phm), np.sin(phm)
        fwd = float(np.sum(c * dq[:, 0] + s * dq[:, 1])) / length
        lat = float(np.sum(-s * dq[:, 0] + c * dq[:, 1])) / length
        yaw = float(q[-1, 2] - q[i0, 2]) / length
        speed = math.hypot(fwd, lat)
        span = float(np.max(np.ptp(np.array(self.supports), axis=0)))
        # no turn: the yaw rate at rounding level of the mean speed, or of the window's
        # largest speed when the platform does not move on average either
        vmax = float(np.max(np.hypot(v[i0:, 0], v[i0:, 1])))
        straight = abs(yaw) * span <= 1e-9 * max(speed, vmax, 1e-300) or yaw == 0.0
        radius = None if straight else speed / abs(yaw)
        mean_f = ripple = fmin = cmin = None
        fdet = gdet = None
        yaw_drift = tip_slide = tau = tau_below = None
        # the window before, as in 1-D: where it reaches before t = 0 the platform is
        # at rest there (no displacement, no force), so a short run drifts by much
        j0 = max(i0 - nw, 0)
        dq0 = np.diff(q[j0 : i0 + 1], axis=0)
        ph0 = 0.5 * (q[j0:i0, 2] + q[j0 + 1 : i0 + 1, 2])
        f0 = float(np.sum(np.cos(ph0) * dq0[:, 0] + np.sin(ph0) * dq0[:, 1])) / length
        l0 = float(np.sum(-np.sin(ph0) * dq0[:, 0] + np.cos(ph0) * dq0[:, 1])) / length
        y0 = float(q[i0, 2] - q[j0, 2]) / length
        scale_v = max(speed, 1e-300)
        drift = max(
            math.hypot(fwd - f0, lat - l0) / scale_v,
            abs(yaw - y0) * span / scale_v if speed > 0 else 0.0,
        )
        if self.case.push and np.any(force > 0):
            w = slice(i0, len(t))
            mean_f = float(np.sum(applied[i0:])) * h / length
            fw = force[w]
            ripple = float(fw.max() - fw.min())
            fmin = float(fw.min())
            cmin = float(comp[w].min())
            fdet = bool(fmin <= 0.0)
            gdet = bool(cmin <= 0.0)
            yaw_drift = yaw
            tip_slide = float(slide[-1] - slide[i0]) / length
            before = float(np.sum(applied[j0:i0])) * h / length
            drift = abs(mean_f - before) / mean_f if mean_f > 0 else math.inf
            tau, tau_below = self._time_constant(t, applied, mean_f, fdet)
        # the d'Alembert part of the loads: Na a with each step's mean acceleration
        acc = np.diff(v[:, :2], axis=0) / h
        phs = 0.5 * (q[1:, 2] + q[:-1, 2])
        ax = np.cos(phs) * acc[:, 0] + np.sin(phs) * acc[:, 1]
        ay = -np.sin(phs) * acc[:, 0] + np.cos(phs) * acc[:, 1]
        shift = float(np.max(np.abs(np.column_stack((ax, ay)) @ self.lm.na.T))) if len(ax) else 0.0
        return PlanarMetrics(
            window=(float(t[i0]), float(t[-1])),
            velocity_forward=fwd,
            velocity_lateral=lat,
            yaw_rate=yaw,
            turning_radius=radius,
            support_load_min=tuple(float(x) for x in loads.min(axis=0)),  # type: ignore[arg-type]
            mean_force=mean_f,
            ripple=ripple,
            min_force=fmin,
            min_compression=cmin,
            force_detached=fdet,
            geometric_detached=gdet,
            yaw_drift=yaw_drift,
            tip_slide=tip_slide,
            drift=drift,
            time_constant=tau,
            time_constant_below=tau_below,
            inertial_load=shift,
        )

    def _time_constant(
        self, t: np.ndarray, applied: np.ndarray, mean: float, detached: bool
    ) -> tuple[float | None, float | None]:
        """§4's τ: first t (after first contact) at which the mean of F_c over
        [t − T/2, t + T/2] reaches TAU_FRACTION (63.2 %) of the steady mean; equal
        |speeds| only.  (τ, None), or (None, T) when the push settles within one period
        (:func:`~centripush.models.conventions.split_time_constant`), or (None, None)."""
        speeds = {abs(m.speed) for m in self.case.motors}
        if len(speeds) != 1 or detached or mean <= 0:
            return None, None
        h = self.h
        period = 2.0 * math.pi / speeds.pop()
        integral = np.concatenate(([0.0], np.cumsum(applied) * h))  # ∫F dt at t_k
        times = np.arange(len(integral)) * h
        nz = np.flatnonzero(applied > 0)
        if len(nz) == 0:
            return None, None
        first = float(times[nz[0]])
        target = TAU_FRACTION * mean
        half = 0.5 * period
        tt = times[(times >= first) & (times <= times[-1] - half)]

        def avg(x: np.ndarray) -> np.ndarray:
            hi = np.interp(x + half, times, integral)
            lo = np.interp(np.maximum(x - half, 0.0), times, integral)
            return (hi - lo) / period

        a = avg(tt)
        above = np.flatnonzero(a >= target)
        if len(above) == 0:
            return None, None
        j = int(above[0])
        if j == 0:  # at first contact already: below one period
            return split_time_constant(0.0, period)
        lo, hi = float(tt[j - 1]), float(tt[j])
        for _ in range(50):
            mid = 0.5 * (lo + hi)
            if avg(np.array([mid]))[0] >= target:
                hi = mid
            else:
                lo = mid
        return split_time_constant(hi - first, period)
