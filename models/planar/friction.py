"""The per-step friction problem of the planar time stepping (docs/model.md §12).

With the support loads known over a step, the end-of-step velocity v = (V_x, V_y, Ω) of
the platform solves the strictly convex problem

    min_v  J(v) = ½ vᵀ A v − rᵀ v + Σ_i c_i ‖G_i v‖                     (1)

A (3×3, symmetric positive definite) is the mass matrix (plus the implicit part of the
needle damper), r the momentum the smooth forces give, and each friction block i a
support (G_i the 2×3 map to its point's velocity, c_i = μ ∫N_i dt its friction-impulse
bound) or the needle tip on the object's face (1×3, tangential slip).  The optimality
condition A v − r + Σ G_iᵀ λ_i = 0 with λ_i = c_i u_i/‖u_i‖ when u_i = G_i v ≠ 0 and
‖λ_i‖ <= c_i when u_i = 0 is exactly Moreau's maximal-dissipation Coulomb law for the
impulses −λ_i, so (1) is the discrete friction law, solved exactly:

Patterns.  A rigid body in the plane stuck at two distinct points is at rest, so the
minimiser v* has one of: (i) every point sliding, (ii) one support stuck and the body
pivoting about it, (iii) v* = 0.  :class:`SupportProblem` (three supports and the tip, in
plain floats) has an exact, checkable solution for each:

- (iii) v = 0 is optimal iff some λ with ‖λ_i‖ <= c_i gives Σ G_iᵀ λ_i = r, i.e. iff
  Σ c_i ‖G_i d‖ >= 1 for every twist d on the plane rᵀd = 1 (a 2-D convex minimisation
  with a finite minimiser: :meth:`SupportProblem.stick_exact`);
- (ii) on the pivot line v = Ω w_i (G_i w_i = 0) the other points slide at |Ω| ‖G_j w_i‖,
  so J(Ω w_i) = ½ a Ω² − β Ω + C |Ω| and Ω = sgn β (|β| − C)⁺ / a in closed form;
- (i) J is smooth near v*: damped Newton with Armijo backtracking from a warm start.

A candidate is accepted only when it satisfies the optimality condition (to 1e-12 of
the problem's scale in the A⁻¹-norm, which bounds ‖v − v*‖_A by strong convexity), so
whichever pattern is accepted, it is the unique minimiser.  When no candidate passes,
accelerated projected gradient on the dual (:func:`_dual`: FISTA with restart, provably
convergent: the dual is a convex quadratic over a product of discs, here over generic
:class:`FrictionBlock` s) runs until its duality gap certifies ‖v − v*‖_A <= 1e-9
‖v_f‖_A, polishing with the pattern candidates on the way.  (A generic-block solver of
the same problem, used as a reference by the tests, is ``tests/planar_oracles.py``.)
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator
from dataclasses import dataclass

import numpy as np

__all__ = ["FrictionBlock", "FrictionSolution", "SupportProblem"]

#: relative optimality tolerance of an accepted candidate
TOL = 1e-12
#: relative accuracy ‖v − v*‖_A / ‖v_f‖_A at which the dual iteration stops
DUAL_TOL = 1e-9
DUAL_MAX_ITER = 20_000

STICK, PIVOT, SLIDE, DUAL, FREE = "stick", "pivot", "slide", "dual", "free"
TIP_STUCK = "tip_stuck"


@dataclass(frozen=True)
class FrictionBlock:
    """One friction block: velocity map G (d×3, d = 1 or 2) and impulse bound c >= 0."""

    g: np.ndarray
    c: float
    support: bool  # a support (pivoting about it is a pattern) or the needle tip


@dataclass(frozen=True)
class FrictionSolution:
    """The minimiser of (1) with its multipliers."""

    v: np.ndarray  # (3,) m/s, m/s, rad/s
    lam: tuple[np.ndarray, ...]  # per block, the friction impulse is −G_iᵀ λ_i (N s)
    pattern: str  # "free" | "stick" | "pivot" | "slide" | "dual"
    pivot: int  # the stuck support of a pivot, else −1
    iterations: int


def _objective(a: np.ndarray, r: np.ndarray, blocks: list[FrictionBlock], v: np.ndarray) -> float:
    return float(0.5 * v @ a @ v - r @ v + sum(b.c * np.linalg.norm(b.g @ v) for b in blocks))


def _dual(
    a: np.ndarray,
    a_inv: np.ndarray,
    r: np.ndarray,
    blocks: list[FrictionBlock],
    vf: np.ndarray,
    polish: Callable[[np.ndarray], FrictionSolution | None],
) -> FrictionSolution:
    """FISTA with adaptive restart on  min_λ ½ (r − Gᵀλ)ᵀ A⁻¹ (r − Gᵀλ), ‖λ_i‖ <= c_i.

    Every 25 iterations ``polish`` tries the exact patterns from the current estimate;
    otherwise the iteration stops when the duality gap certifies ‖v − v*‖_A <=
    DUAL_TOL ‖v_f‖_A (pattern "dual"), and raises past DUAL_MAX_ITER unless the gap
    certifies 1e-6.
    """
    dims = [len(b.g) for b in blocks]
    gmat = np.vstack([b.g for b in blocks])  # (Σd, 3)
    w = gmat @ a_inv @ gmat.T
    lip = float(np.linalg.eigvalsh(w)[-1])
    offs = np.cumsum([0, *dims])
    cs = [b.c for b in blocks]

    def project(x: np.ndarray) -> np.ndarray:
        out = x.copy()
        for k in range(len(blocks)):
            seg = out[offs[k] : offs[k + 1]]
            n = float(np.linalg.norm(seg))
            if n > cs[k]:
                out[offs[k] : offs[k + 1]] = seg * (cs[k] / n)
        return out

    def velocity(lam: np.ndarray) -> np.ndarray:
        return a_inv @ (r - gmat.T @ lam)

    def parts(lam: np.ndarray) -> tuple[np.ndarray, ...]:
        return tuple(lam[offs[k] : offs[k + 1]] for k in range(len(blocks)))

    lam = np.zeros(offs[-1])
    y, t_k = lam.copy(), 1.0
    vf_norm = math.sqrt(max(float(vf @ a @ vf), 0.0))
    d_prev = math.inf
    gap = math.inf
    v = vf
    for it in range(1, DUAL_MAX_ITER + 1):
        grad = -(gmat @ velocity(y))
        new = project(y - grad / lip)
        t_new = 0.5 * (1.0 + math.sqrt(1.0 + 4.0 * t_k * t_k))
        y = new + ((t_k - 1.0) / t_new) * (new - lam)
        v = velocity(new)
        d_val = 0.5 * float(v @ a @ v)  # dual objective (to minimise)
        if d_val > d_prev:  # adaptive restart
            y, t_new = new.copy(), 1.0
        lam, t_k, d_prev = new, t_new, d_val
        if it % 25 == 0:
            gap = _objective(a, r, blocks, v) + d_val
            sol = polish(v)
            if sol is not None:
                return FrictionSolution(sol.v, sol.lam, sol.pattern, sol.pivot, it)
            if gap <= 0.5 * (DUAL_TOL * max(vf_norm, 1e-300)) ** 2:
                return FrictionSolution(v, parts(lam), DUAL, -1, it)
    if gap <= 0.5 * (1e-6 * max(vf_norm, 1e-300)) ** 2:
        return FrictionSolution(v, parts(lam), DUAL, -1, DUAL_MAX_ITER)
    raise RuntimeError("friction problem: the dual iteration did not converge")


# -- the specialised solver of the time stepping: three supports and the tip, floats ----
Vec3 = tuple[float, float, float]
Sym3 = tuple[float, float, float, float, float, float]  # a00 a11 a22 a01 a02 a12


def solve_sym3(a: Sym3, b: Vec3) -> Vec3:
    """x with A x = b for a symmetric positive definite 3×3 A (Cholesky, floats)."""
    a00, a11, a22, a01, a02, a12 = a
    l00 = math.sqrt(a00)
    l10 = a01 / l00
    l20 = a02 / l00
    l11 = math.sqrt(a11 - l10 * l10)
    l21 = (a12 - l20 * l10) / l11
    l22 = math.sqrt(a22 - l20 * l20 - l21 * l21)
    y0 = b[0] / l00
    y1 = (b[1] - l10 * y0) / l11
    y2 = (b[2] - l20 * y0 - l21 * y1) / l22
    x2 = y2 / l22
    x1 = (y1 - l21 * x2) / l11
    x0 = (y0 - l10 * x1 - l20 * x2) / l00
    return (x0, x1, x2)


def mul_sym3(a: Sym3, v: Vec3) -> Vec3:
    a00, a11, a22, a01, a02, a12 = a
    return (
        a00 * v[0] + a01 * v[1] + a02 * v[2],
        a01 * v[0] + a11 * v[1] + a12 * v[2],
        a02 * v[0] + a12 * v[1] + a22 * v[2],
    )


def _plane_basis(n: Vec3) -> tuple[Vec3, Vec3]:
    """An orthonormal basis (e1, e2) of the plane normal to the unit vector n."""
    k = (1.0, 0.0, 0.0) if abs(n[0]) < 0.9 else (0.0, 1.0, 0.0)
    e1 = (n[1] * k[2] - n[2] * k[1], n[2] * k[0] - n[0] * k[2], n[0] * k[1] - n[1] * k[0])
    l1 = math.sqrt(e1[0] ** 2 + e1[1] ** 2 + e1[2] ** 2)
    e1 = (e1[0] / l1, e1[1] / l1, e1[2] / l1)
    e2 = (n[1] * e1[2] - n[2] * e1[1], n[2] * e1[0] - n[0] * e1[2], n[0] * e1[1] - n[1] * e1[0])
    return e1, e2


def _dot(a: Vec3, b: Vec3) -> float:
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


class _Sym3View:
    """Quadratic forms of a symmetric 3×3 stored as a00 a11 a22 a01 a02 a12."""

    __slots__ = ("m",)

    def __init__(self, m: list[float]) -> None:
        self.m = m

    def quad(self, x: Vec3, y: Vec3) -> float:
        a00, a11, a22, a01, a02, a12 = self.m
        return _dot(x, mul_sym3((a00, a11, a22, a01, a02, a12), y))


class SupportProblem:
    """Problem (1) for three supports (and optionally the tip), in plain floats.

    ``a`` is A (symmetric, as a00 a11 a22 a01 a02 a12), ``rho`` the ground-frame offsets
    of the supports from the CM, ``c`` their bounds, ``tip`` the row g_t of the tip's
    tangential velocity with its bound ``c_tip`` (0: no tip friction), ``minv`` the
    diagonal of M⁻¹ (M <= A, so ‖x‖_{M⁻¹} bounds ‖x‖_{A⁻¹} in the tolerance).
    """

    __slots__ = ("a", "c", "c_tip", "minv", "r", "rho", "tip", "tol", "twist")

    def __init__(
        self,
        a: Sym3,
        r: Vec3,
        rho: tuple[tuple[float, float], ...],
        c: tuple[float, float, float],
        tip: Vec3,
        c_tip: float,
        minv: Vec3,
    ) -> None:
        self.a, self.r, self.rho, self.c, self.tip, self.c_tip, self.minv = (
            a, r, rho, c, tip, c_tip, minv,
        )  # fmt: skip
        scale = self.mnorm(r)
        for (px, py), ci in zip(rho, c, strict=True):
            scale += ci * math.sqrt(minv[0] + minv[1] + (px * px + py * py) * minv[2])
        if c_tip > 0:
            scale += c_tip * self.mnorm(tip)
        self.tol = TOL * scale
        self.twist: Vec3 | None = None  # set by stick_exact: a start for the slip patterns

    def mnorm(self, x: Vec3) -> float:
        m = self.minv
        return math.sqrt(m[0] * x[0] * x[0] + m[1] * x[1] * x[1] + m[2] * x[2] * x[2])

    def mnorm_dual(self, v: Vec3) -> float:
        """‖v‖_M [kg^½ m/s]."""
        m = self.minv
        return math.sqrt(v[0] * v[0] / m[0] + v[1] * v[1] / m[1] + v[2] * v[2] / m[2])

    def objective(self, v: Vec3) -> float:
        av = mul_sym3(self.a, v)
        val = 0.5 * (av[0] * v[0] + av[1] * v[1] + av[2] * v[2])
        val -= self.r[0] * v[0] + self.r[1] * v[1] + self.r[2] * v[2]
        for (px, py), ci in zip(self.rho, self.c, strict=True):
            val += ci * math.hypot(v[0] - v[2] * py, v[1] + v[2] * px)
        if self.c_tip > 0:
            g = self.tip
            val += self.c_tip * abs(g[0] * v[0] + g[1] * v[1] + g[2] * v[2])
        return val

    # -- patterns ---------------------------------------------------------------------
    def stick(self) -> bool:
        """Is v = 0 optimal?  The witness test, then the exact test on the plane rᵀd = 1."""
        # (with tip friction the test without the tip's term is sufficient: that term
        # only adds a non-negative part to J'(0; d))
        if self.stick_witness() or self.stick_exact():
            return True
        # with tip friction: witnesses that let the tip carry more of the impulse
        return self.c_tip > 0 and any(self.stick_witness(w) for w in (10.0, 100.0, 1e3, 1e4))

    def stick_exact(self) -> bool:
        """v = 0 is optimal iff J'(0; d) = Σ c_i ‖G_i d‖ − rᵀd >= 0 for every twist d.

        A twist with J'(0; d) < 0 has rᵀd > 0 and can be scaled onto the plane rᵀd = 1,
        so the condition is  ψ* = min {ψ(d) : rᵀd = 1} >= 1  with ψ(d) = Σ c_i ‖G_i d‖.
        With two supports loaded ψ is a norm, so the minimum is attained at a finite
        twist of the plane (a parametrisation by the rotation centre is not: the critical
        twist of a nearly translating onset has its centre far away, where a search from
        the supports stops short and wrongly reports stick).  In coordinates z of the
        plane G_i d = b_i + A_i z.  Each answer is proven:

        - slip: a twist with ψ < 1 (then J'(0; d) < 0);
        - stick at a vertex z_i (A_i z_i = −b_i, the rotation about support i): the
          other terms' gradient g there has ‖A_i⁻ᵀ g‖ <= c_i, so z_i is the minimiser
          and ψ* = ψ(z_i) >= 1;
        - stick elsewhere: a dual certificate from the Newton iterate, the multipliers
          λ_i = c_i (û_i − G_i m)/(1 + δ) (û_i the slip directions, m = K⁻¹ e removing
          the residual e of Σ c_i G_iᵀ û_i = κ r, K = Σ c_i G_iᵀ G_i, δ = max ‖G_i m‖)
          lie in the discs and give Σ G_iᵀ λ_i = r κ/(1 + δ): ψ* >= κ/(1 + δ) >= 1; next
          to a vertex, with that support's multiplier solved from the equations instead
          (:meth:`_vertex_certificate`).  Newton runs on the smoothed ψ_ε, ε → 0, so a
          kink next to the minimiser does not stall it.

        Undecided (False, no twist recorded: the other patterns and the certified dual
        iteration decide) only where Newton stalls, e.g. at supports that coincide.
        """
        r, rho = self.r, self.rho
        loaded = [i for i in range(3) if self.c[i] > 0.0]
        if len(loaded) < 2:  # at most one support: only a force at it can be held
            if not loaded:
                return r[0] == 0.0 and r[1] == 0.0 and r[2] == 0.0
            qx, qy = rho[loaded[0]]
            moment = r[2] - (-qy * r[0] + qx * r[1])
            return (math.hypot(r[0], r[1]) <= self.c[loaded[0]] * (1.0 + 1e-12)
                    and abs(moment) * math.sqrt(self.minv[2]) <= self.tol)  # fmt: skip
        # scaled twist (d_x, d_y, L Ω): comparable components
        length = max(math.hypot(qx, qy) for qx, qy in rho)
        if length == 0.0:
            return False  # every support at the CM: undecided
        rt = (r[0], r[1], r[2] / length)
        rn = math.sqrt(rt[0] * rt[0] + rt[1] * rt[1] + rt[2] * rt[2])
        if rn == 0.0:
            return True
        n = (rt[0] / rn, rt[1] / rn, rt[2] / rn)
        e1, e2 = _plane_basis(n)
        d0 = (n[0] / rn, n[1] / rn, n[2] / rn)
        # per loaded support: c, (s_x, s_y) with G d = (d̃_x + s_x d̃_z, d̃_y + s_y d̃_z),
        # b = G d0 and A = G [e1 e2] = [[a0, a1], [a2, a3]]
        terms = []
        k00 = k11 = k22 = k01 = k02 = k12 = 0.0  # K = Σ c G̃ᵀ G̃ (scaled coordinates)
        for i in loaded:
            qx, qy = rho[i]
            sx, sy = -qy / length, qx / length
            b = (d0[0] + sx * d0[2], d0[1] + sy * d0[2])
            am = (e1[0] + sx * e1[2], e2[0] + sx * e2[2], e1[1] + sy * e1[2], e2[1] + sy * e2[2])
            ci = self.c[i]
            terms.append((ci, b, am, sx, sy))
            k00 += ci
            k11 += ci
            k22 += ci * (sx * sx + sy * sy)
            k02 += ci * sx
            k12 += ci * sy
        kmat = (k00, k11, k22, k01, k02, k12)
        limit = 1.0 - 1e-12

        def psi(z1: float, z2: float) -> float:
            return sum(c * math.hypot(b[0] + am[0] * z1 + am[1] * z2,
                                      b[1] + am[2] * z1 + am[3] * z2)
                       for c, b, am, _, _ in terms)  # fmt: skip

        # the vertices: rotations about one support
        best, best_val = (0.0, 0.0), math.inf
        for i, (c, b, am, _, _) in enumerate(terms):
            det = am[0] * am[3] - am[1] * am[2]
            if det == 0.0:
                continue  # that rotation is parallel to the plane: no vertex
            z1 = -(am[3] * b[0] - am[1] * b[1]) / det
            z2 = -(-am[2] * b[0] + am[0] * b[1]) / det
            val = psi(z1, z2)
            if val < best_val:
                best, best_val = (z1, z2), val
            gx = gy = 0.0
            for j, (cj, bj, aj, _, _) in enumerate(terms):
                if j == i:
                    continue
                ux = bj[0] + aj[0] * z1 + aj[1] * z2
                uy = bj[1] + aj[2] * z1 + aj[3] * z2
                nu = math.hypot(ux, uy)
                if nu == 0.0:
                    break  # another support at the same point: no vertex test
                gx += cj * (aj[0] * ux + aj[2] * uy) / nu
                gy += cj * (aj[1] * ux + aj[3] * uy) / nu
            else:
                wx = (am[3] * gx - am[2] * gy) / det  # A_i⁻ᵀ g
                wy = (-am[1] * gx + am[0] * gy) / det
                if math.hypot(wx, wy) <= c:  # the minimiser is this vertex
                    # (a slip there is a rotation about the support: a kink of J, no
                    # start for the all-sliding Newton, so no twist is recorded)
                    return val >= limit
        # a smooth minimiser: damped Newton on ψ_ε = Σ c_i (‖u_i‖² + ε²)^½ with ε going
        # to 0 (a kink of ψ next to the minimiser otherwise stalls Newton), from the
        # plane's origin (d ∝ r); the certificates at every iterate, with ψ's own û_i
        z1 = z2 = 0.0
        if psi(0.0, 0.0) > 2.0 * best_val:  # far from the minimum: start half-way
            z1, z2 = 0.5 * best[0], 0.5 * best[1]
        val = psi(z1, z2)
        low = (z1, z2, val)  # the lowest ψ met
        for eps in (1e-2 / rn, 1e-4 / rn, 1e-6 / rn, 1e-9 / rn, 0.0):
            e2_ = eps * eps

            def psi_eps(a1: float, a2: float, e2_: float = e2_) -> float:
                return sum(c * math.sqrt((b[0] + am[0] * a1 + am[1] * a2) ** 2
                                         + (b[1] + am[2] * a1 + am[3] * a2) ** 2 + e2_)
                           for c, b, am, _, _ in terms)  # fmt: skip

            cur = psi_eps(z1, z2)
            for _ in range(60):
                gx = gy = h11 = h22 = h12 = 0.0
                g3 = [0.0, 0.0, 0.0]  # Σ c G̃ᵀ û (scaled coordinates)
                units = []
                val = 0.0
                for c, b, am, sx, sy in terms:
                    ux = b[0] + am[0] * z1 + am[1] * z2
                    uy = b[1] + am[2] * z1 + am[3] * z2
                    nu = math.hypot(ux, uy)
                    if nu == 0.0:
                        if eps == 0.0:
                            return False  # on a vertex that is not the minimiser: undecided
                        nx, ny = 1.0, 0.0  # any direction; this iterate certifies nothing
                    else:
                        nx, ny = ux / nu, uy / nu
                        units.append((nx, ny, nu))
                    val += c * nu
                    g3[0] += c * nx
                    g3[1] += c * ny
                    g3[2] += c * (sx * nx + sy * ny)
                    q = math.sqrt(nu * nu + e2_)
                    gx += c * (am[0] * ux + am[2] * uy) / q
                    gy += c * (am[1] * ux + am[3] * uy) / q
                    # ∇²(‖u‖² + ε²)^½ = (t tᵀ + (ε/q)² û ûᵀ)/q with t ⟂ û; Aᵀ t, Aᵀ û
                    tx = am[0] * -ny + am[2] * nx
                    ty = am[1] * -ny + am[3] * nx
                    wx = am[0] * nx + am[2] * ny
                    wy = am[1] * nx + am[3] * ny
                    f, fe = c / q, c * e2_ / (q * q * q)
                    h11 += f * tx * tx + fe * wx * wx
                    h22 += f * ty * ty + fe * wy * wy
                    h12 += f * tx * ty + fe * wx * wy
                if val < low[2]:
                    low = (z1, z2, val)
                if len(units) == len(terms):
                    if self._vertex_certificate(terms, units, rt) >= limit:
                        return True
                    kappa = (g3[0] * rt[0] + g3[1] * rt[1] + g3[2] * rt[2]) / (rn * rn)
                    if kappa >= limit:
                        res = (g3[0] - kappa * rt[0], g3[1] - kappa * rt[1],
                               g3[2] - kappa * rt[2])  # fmt: skip
                        try:
                            m = solve_sym3(kmat, res)
                        except (ValueError, ZeroDivisionError):
                            return False  # K singular (supports at one point): undecided
                        delta = max(math.hypot(m[0] + sx * m[2], m[1] + sy * m[2])
                                    for _, _, _, sx, sy in terms)  # fmt: skip
                        if kappa / (1.0 + delta) >= limit:
                            return True
                det = h11 * h22 - h12 * h12
                if det <= 1e-14 * (h11 * h22):
                    break  # degenerate
                s1 = -(h22 * gx - h12 * gy) / det
                s2 = -(h11 * gy - h12 * gx) / det
                slope = gx * s1 + gy * s2
                if -slope <= 1e-15 * cur:
                    break  # this ε converged to rounding
                step = 1.0
                while True:
                    nv = psi_eps(z1 + step * s1, z2 + step * s2)
                    if nv <= cur + 1e-4 * step * slope:
                        break
                    step *= 0.5
                    if step < 1e-10:
                        break
                if step < 1e-10:
                    break  # no decrease at rounding level
                z1, z2, cur = z1 + step * s1, z2 + step * s2, nv
        z1, z2, val = low
        # slip if proven (a smooth twist found is recorded), else undecided
        if val < limit:
            self._slip_start(length, d0, e1, e2, z1, z2, val)
        return False

    @staticmethod
    def _vertex_certificate(
        terms: list[
            tuple[float, tuple[float, float], tuple[float, float, float, float], float, float]
        ],
        units: list[tuple[float, float, float]],
        rt: Vec3,
    ) -> float:
        """A lower bound of ψ* near the vertex of the support slipping slowest: the other
        supports' multipliers c_j û_j as at the iterate, that support's λ_i and κ solved
        from G̃_iᵀ λ_i + Σ_j c_j G̃_jᵀ û_j = κ r̃ (three equations), scaled into its disc:
        ψ* >= κ / max(1, ‖λ_i‖/c_i).  It certifies a minimiser next to a vertex, where
        the slow support's direction û_i is ill-determined; 0 when it does not apply."""
        i = min(range(len(units)), key=lambda j: units[j][2])
        rhs = [0.0, 0.0, 0.0]
        for j, ((c, _, _, sx, sy), (nx, ny, _)) in enumerate(zip(terms, units, strict=True)):
            if j != i:
                rhs[0] -= c * nx
                rhs[1] -= c * ny
                rhs[2] -= c * (sx * nx + sy * ny)
        ci, _, _, sx, sy = terms[i]
        den = sx * rt[0] + sy * rt[1] - rt[2]
        if den == 0.0:
            return 0.0
        kappa = (rhs[2] - sx * rhs[0] - sy * rhs[1]) / den
        lam = math.hypot(rhs[0] + kappa * rt[0], rhs[1] + kappa * rt[1])
        return kappa / max(1.0, lam / ci) if kappa > 0.0 else 0.0

    def _slip_start(
        self,
        length: float,
        d0: Vec3,
        e1: Vec3,
        e2: Vec3,
        z1: float,
        z2: float,
        val: float,
    ) -> None:
        """Record, for the slip patterns' Newton, the minimiser of J along the twist at plane
        coordinates (z1, z2), where ψ = ``val`` < 1: v = t d with t = (1 − ψ) / dᵀA d (J is
        ½ t² dᵀA d − t (1 − ψ) along it); the best start near a slip onset, where v is
        tiny and the warm start and A⁻¹ r are far."""
        d = (
            d0[0] + z1 * e1[0] + z2 * e2[0],
            d0[1] + z1 * e1[1] + z2 * e2[1],
            (d0[2] + z1 * e1[2] + z2 * e2[2]) / length,
        )
        ad = mul_sym3(self.a, d)
        t = (1.0 - val) / (d[0] * ad[0] + d[1] * ad[1] + d[2] * ad[2])
        self.twist = (t * d[0], t * d[1], t * d[2])

    def stick_witness(self, tip_weight: float = 1.0) -> bool:
        """Sufficient test of v = 0: λ_i = c_i G_i m, (Σ c_i G_iᵀ G_i) m = r, in the discs
        (the tip's term weighted by ``tip_weight``: λ_t = w c_t g·m)."""
        k00 = k11 = k22 = k01 = k02 = k12 = 0.0
        for (px, py), ci in zip(self.rho, self.c, strict=True):
            k00 += ci
            k11 += ci
            k02 -= ci * py
            k12 += ci * px
            k22 += ci * (px * px + py * py)
        if self.c_tip > 0:
            g, ct = self.tip, self.c_tip * tip_weight
            k00 += ct * g[0] * g[0]
            k11 += ct * g[1] * g[1]
            k22 += ct * g[2] * g[2]
            k01 += ct * g[0] * g[1]
            k02 += ct * g[0] * g[2]
            k12 += ct * g[1] * g[2]
        try:
            m = solve_sym3((k00, k11, k22, k01, k02, k12), self.r)
        except (ValueError, ZeroDivisionError):
            return False  # K singular (fewer than two loaded supports)
        for (px, py), ci in zip(self.rho, self.c, strict=True):
            if ci > 0 and math.hypot(m[0] - m[2] * py, m[1] + m[2] * px) > 1.0 + 1e-12:
                return False
        if self.c_tip > 0:
            g = self.tip
            if tip_weight * abs(g[0] * m[0] + g[1] * m[1] + g[2] * m[2]) > 1.0 + 1e-12:
                return False
        return True

    def pivot(self, i: int) -> Vec3 | None:
        """The pivot about support i in closed form, or None if not optimal."""
        pix, piy = self.rho[i]
        w = (piy, -pix, 1.0)
        aw = mul_sym3(self.a, w)
        a_ww = aw[0] * w[0] + aw[1] * w[1] + aw[2] * w[2]
        beta = self.r[0] * w[0] + self.r[1] * w[1] + self.r[2] * w[2]
        cc = 0.0
        dirs = []
        for j, ((px, py), cj) in enumerate(zip(self.rho, self.c, strict=True)):
            if j == i:
                dirs.append((0.0, 0.0, 0.0))
                continue
            ux, uy = piy - py, px - pix  # G_j w
            d = math.hypot(ux, uy)
            if d == 0.0:
                return None
            cc += cj * d
            dirs.append((ux / d, uy / d, d))
        gw = 0.0
        if self.c_tip > 0:
            g = self.tip
            gw = g[0] * w[0] + g[1] * w[1] + g[2] * w[2]
            if gw == 0.0:
                return None
            cc += self.c_tip * abs(gw)
        if abs(beta) <= cc:
            return None
        omega = math.copysign(abs(beta) - cc, beta) / a_ww
        sgn = 1.0 if omega > 0 else -1.0
        res = [self.r[0] - omega * aw[0], self.r[1] - omega * aw[1], self.r[2] - omega * aw[2]]
        for j, ((px, py), cj) in enumerate(zip(self.rho, self.c, strict=True)):
            if j == i:
                continue
            lx, ly = cj * sgn * dirs[j][0], cj * sgn * dirs[j][1]
            res[0] -= lx
            res[1] -= ly
            res[2] -= -py * lx + px * ly
        if self.c_tip > 0:
            lt = self.c_tip * (1.0 if omega * gw > 0 else -1.0)
            g = self.tip
            res[0] -= lt * g[0]
            res[1] -= lt * g[1]
            res[2] -= lt * g[2]
        lx, ly = res[0], res[1]  # G_iᵀ λ_i = (λx, λy, −ρy λx + ρx λy)
        if abs(res[2] - (-piy * lx + pix * ly)) * math.sqrt(self.minv[2]) > self.tol:
            return None
        if math.hypot(lx, ly) > self.c[i] * (1.0 + 1e-12):
            return None
        return (omega * w[0], omega * w[1], omega)

    def _sliding_terms(self, v: Vec3) -> tuple[list[float], list[float]] | None:
        """Gradient and Hessian (packed as :data:`Sym3`) at ``v`` of the quadratic part
        plus the dissipation of every sliding support, None where a support's slip
        velocity is zero (the sliding pattern is not differentiable there).  The tip's
        term is left to the caller: its pattern decides whether the tip slides."""
        a, r = self.a, self.r
        av = mul_sym3(a, v)
        grad = [av[0] - r[0], av[1] - r[1], av[2] - r[2]]
        hess = list(a)
        for (px, py), ci in zip(self.rho, self.c, strict=True):
            if ci == 0.0:
                continue
            ux, uy = v[0] - v[2] * py, v[1] + v[2] * px
            nu = math.hypot(ux, uy)
            if nu == 0.0:
                return None
            nx, ny = ux / nu, uy / nu
            grad[0] += ci * nx
            grad[1] += ci * ny
            grad[2] += ci * (-py * nx + px * ny)
            sx, sy = -ny, nx  # I − n nᵀ = s sᵀ
            s2 = -py * sx + px * sy
            f = ci / nu
            hess[0] += f * sx * sx
            hess[1] += f * sy * sy
            hess[2] += f * s2 * s2
            hess[3] += f * sx * sy
            hess[4] += f * sx * s2
            hess[5] += f * sy * s2
        return grad, hess

    def slide(self, v0: Vec3, max_iter: int = 25) -> tuple[Vec3, int] | None:
        """Damped Newton for the all-sliding pattern; None unless optimal."""
        v = v0
        for it in range(max_iter):
            terms = self._sliding_terms(v)
            if terms is None:
                return None
            (g0, g1, g2), (h00, h11, h22, h01, h02, h12) = terms
            if self.c_tip > 0:
                g = self.tip
                s = g[0] * v[0] + g[1] * v[1] + g[2] * v[2]
                if s == 0.0:
                    return None
                sg = self.c_tip * (1.0 if s > 0 else -1.0)
                g0 += sg * g[0]
                g1 += sg * g[1]
                g2 += sg * g[2]
            if self.mnorm((g0, g1, g2)) <= self.tol:
                return v, it
            try:
                d = solve_sym3((h00, h11, h22, h01, h02, h12), (-g0, -g1, -g2))
            except (ValueError, ZeroDivisionError):
                return None  # Hessian singular to rounding: leave it to the other tests
            nv = self._backtrack(v, d, g0 * d[0] + g1 * d[1] + g2 * d[2])
            if nv is None:
                return None  # heading for a kink of J: not this pattern (or start)
            v = nv
        return None

    def _backtrack(self, v: Vec3, d: Vec3, slope: float) -> Vec3 | None:
        """Armijo backtracking from ``v`` along the Newton direction ``d`` (directional
        derivative ``slope`` < 0): the first of the steps 1, 1/2, 1/4, ... that lowers J by
        1e-4 of the linear prediction, the decrease tested to the rounding of J (its
        terms are about |slope| and tol |v|); None below a step of 1/256."""
        j0 = self.objective(v)
        noise = 1e-13 * (abs(j0) + abs(slope) + self.tol * self.mnorm_dual(v))
        step = 1.0
        while step >= 1.0 / 256.0:
            vn = (v[0] + step * d[0], v[1] + step * d[1], v[2] + step * d[2])
            if self.objective(vn) <= j0 + 1e-4 * step * slope + noise:
                return vn
            step *= 0.5
        return None

    def solve(self, warm: Vec3, hint: str) -> tuple[Vec3, str, int]:
        """The exact minimiser: (v, pattern, pivot support or −1)."""
        if max(self.c) == 0.0 and self.c_tip == 0.0:
            return solve_sym3(self.a, self.r), FREE, -1
        # the stick test first: cheap, and Newton crawls towards v = 0 when it holds
        # the previous step's pattern first, cheaply (a short Newton from the warm start);
        # then the stick test, the pivots and Newton from several starts
        if hint == PIVOT:
            for i in range(3):
                if self.c[i] > 0:
                    p = self.pivot(i)
                    if p is not None:
                        return p, PIVOT, i
        elif hint == SLIDE and self.c_tip == 0.0 and not self._at_kink(warm):
            s = self.slide(warm, max_iter=6)
            if s is not None:
                return s[0], SLIDE, -1
        elif hint == TIP_STUCK and self.c_tip > 0.0 and not self._at_kink(warm):
            t = self.tip_stuck(warm, max_iter=6)
            if t is not None:
                return t, TIP_STUCK, -1
        if self.stick():
            return (0.0, 0.0, 0.0), STICK, -1
        for i in range(3):
            if self.c[i] > 0:
                p = self.pivot(i)
                if p is not None:
                    return p, PIVOT, i
        if self.c_tip > 0:
            t = self.tip_stuck(self._start(warm))
            if t is not None:
                return t, TIP_STUCK, -1
        for start in self._starts(warm):
            s = self.slide(start)
            if s is not None:
                return s[0], SLIDE, -1
        return self._fallback(warm)

    def tip_stuck(self, v0: Vec3, max_iter: int = 25) -> Vec3 | None:
        """The pattern "tip stuck on the face, supports sliding": damped Newton on the
        plane g_t·v = 0 (2-D), then the tip's multiplier from the optimality condition
        along g_t, accepted when within c_tip.  None unless optimal."""
        g = self.tip
        gg = g[0] * g[0] + g[1] * g[1] + g[2] * g[2]
        if gg == 0.0:
            return None
        # orthonormal basis e1, e2 of the plane g·v = 0
        n = (g[0] / math.sqrt(gg), g[1] / math.sqrt(gg), g[2] / math.sqrt(gg))
        e1, e2 = _plane_basis(n)
        s = v0[0] * n[0] + v0[1] * n[1] + v0[2] * n[2]
        v = (v0[0] - s * n[0], v0[1] - s * n[1], v0[2] - s * n[2])
        if all(v[0] - v[2] * py == 0.0 and v[1] + v[2] * px == 0.0 for px, py in self.rho):
            v = e1
        for _ in range(max_iter):
            terms = self._sliding_terms(v)
            if terms is None:
                return None
            gr, hs = terms
            # the multiplier of the tip: the gradient's part along g must be −λ_t g
            lam_t = -(gr[0] * g[0] + gr[1] * g[1] + gr[2] * g[2]) / gg
            res = (gr[0] + lam_t * g[0], gr[1] + lam_t * g[1], gr[2] + lam_t * g[2])
            if self.mnorm(res) <= self.tol:
                return v if abs(lam_t) <= self.c_tip * (1.0 + 1e-12) else None
            h = _Sym3View(hs)
            b1, b2 = _dot(res, e1), _dot(res, e2)
            h11 = h.quad(e1, e1)
            h22 = h.quad(e2, e2)
            h12 = h.quad(e1, e2)
            det = h11 * h22 - h12 * h12
            if det <= 0.0:
                return None
            z1 = -(h22 * b1 - h12 * b2) / det
            z2 = -(h11 * b2 - h12 * b1) / det
            d = (z1 * e1[0] + z2 * e2[0], z1 * e1[1] + z2 * e2[1], z1 * e1[2] + z2 * e2[2])
            nv = self._backtrack(v, d, _dot(res, d))
            if nv is None:
                return None
            v = nv
        return None

    def _starts(self, warm: Vec3) -> Iterator[Vec3]:
        """Newton's starts: the slip twist the stick test found (near an onset), the warm
        start, the velocity without friction, and next to each pivot line's minimiser (the
        slide minimiser of a near-pivot lies there)."""
        first = self._start(warm)
        if self.twist is not None:
            yield self.twist
        yield first
        vf = solve_sym3(self.a, self.r)
        if first != vf:
            yield vf
        for i, (px, py) in enumerate(self.rho):
            w = (py, -px, 1.0)
            aw = mul_sym3(self.a, w)
            a_ww = aw[0] * w[0] + aw[1] * w[1] + aw[2] * w[2]
            omega = (self.r[0] * w[0] + self.r[1] * w[1] + self.r[2] * w[2]) / a_ww
            p = (omega * w[0], omega * w[1], omega)
            eps = 1e-3
            yield (
                p[0] + eps * (vf[0] - p[0]),
                p[1] + eps * (vf[1] - p[1]),
                p[2] + eps * (vf[2] - p[2]),
            )
            del i

    def _at_kink(self, v: Vec3) -> bool:
        return any(v[0] - v[2] * py == 0.0 and v[1] + v[2] * px == 0.0 for px, py in self.rho)

    def _start(self, warm: Vec3) -> Vec3:
        """Newton's start: the warm start unless a point is at rest there (a kink of J),
        else the velocity without friction A⁻¹ r."""
        for px, py in self.rho:
            if warm[0] - warm[2] * py == 0.0 and warm[1] + warm[2] * px == 0.0:
                return solve_sym3(self.a, self.r)
        return warm

    def _fallback(self, warm: Vec3) -> tuple[Vec3, str, int]:
        """The dual iteration, polished with this problem's exact pattern tests."""
        a00, a11, a22, a01, a02, a12 = self.a
        amat = np.array([[a00, a01, a02], [a01, a11, a12], [a02, a12, a22]])
        blocks = [
            FrictionBlock(np.array([[1.0, 0.0, -py], [0.0, 1.0, px]]), ci, True)
            for (px, py), ci in zip(self.rho, self.c, strict=True)
        ]
        if self.c_tip > 0:
            blocks.append(FrictionBlock(np.array([self.tip]), self.c_tip, False))
        empty = tuple(np.zeros(len(b.g)) for b in blocks)

        def polish(v: np.ndarray) -> FrictionSolution | None:
            vv = (float(v[0]), float(v[1]), float(v[2]))
            s = self.slide(vv, max_iter=10)
            if s is not None:
                return FrictionSolution(np.array(s[0]), empty, SLIDE, -1, 0)
            if self.c_tip > 0:
                t = self.tip_stuck(vv, max_iter=10)
                if t is not None:
                    return FrictionSolution(np.array(t), empty, TIP_STUCK, -1, 0)
            for i in range(3):
                if self.c[i] > 0:
                    p = self.pivot(i)
                    if p is not None:
                        return FrictionSolution(np.array(p), empty, PIVOT, i, 0)
            return None

        amat_inv = np.linalg.inv(amat)
        vf = amat_inv @ np.array(self.r)
        sol = _dual(amat, amat_inv, np.array(self.r), blocks, vf, polish)
        v = (float(sol.v[0]), float(sol.v[1]), float(sol.v[2]))
        return v, sol.pattern, sol.pivot
