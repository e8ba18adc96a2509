"""The time constant τ of the periodic push, predicted without time marching
(docs/model.md §4).

τ comes from the loaded platform's force–velocity characteristic v̄(F; ω)
(:mod:`.load_orbit`).  The window average W(t) of F_c over [t − T/2, t + T/2] is k times
the window-mean compression X(t), and X advances at v̄(kX).  Two facts of the first
periods matter when τ is a few periods (stiff springs): (i) contact starts at a slip
start, so the window-mean compression is already ξ̄ > 0 in the first period (the forward
excursion of the free orbit ahead of its ramp, :func:`.load_orbit.mean_offset`): W starts
at F_i = k ξ̄, not at 0; (ii) the platform advances once per period, in the forward slip,
by an amount set by the load at the slip, so the averaged flow is the per-period map
F_{j+1} = F_j + T k v̄(F_j), whose continuous equivalent to second order (modified
equation) is dF/dt = k v̄ (1 − (T/2) k dv̄/dF).  Hence

    τ = ∫_{F_i}^{f F̄} dF / (k v̄(F) (1 − (T/2) k v̄'(F))),   f = TAU_FRACTION (63.2 %),

by :data:`GAUSS_NODES`-point Gauss–Legendre quadrature whose nodes are CasADi rootfinder
solutions of the load orbits (v̄' by the implicit-function theorem; all differentiable).
The v̄ nodes are the free platform (F = 0, which also gives v_free and F_i) followed by
the Gauss nodes.  It assumes a quasi-steady push: where (T/2) k |v̄'| approaches 1 (τ
below about one period) the modified equation and the window-mean picture fail;
F_i >= f F̄ gives 0.  The result reports a τ below one period as none: the push
settles within one period (``time_constant`` None, ``time_constant_below`` = T,
:func:`~centripush.models.conventions.split_time_constant`).
Its agreement with the hybrid simulation is measured by
``benchmarks/bench_periodic.py`` and ``bench_crosscheck.py`` (``benchmarks/RESULTS.md``).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import casadi as ca
import numpy as np

from centripush.models.conventions import TAU_FRACTION
from centripush.models.periodic.load_orbit import (
    LoadOrbit,
    load_orbit_margin,
    load_residuals,
    mean_offset,
    platform_orbit,
)
from centripush.models.periodic.segments import Params
from centripush.models.periodic.shooting import Stuck

__all__ = ["GAUSS_NODES", "detect_nodes", "node_function", "tau_nodes"]

#: Gauss–Legendre nodes of the τ quadrature (each one load orbit to solve)
GAUSS_NODES = 4
_XG, _WG = (v.tolist() for v in np.polynomial.legendre.leggauss(GAUSS_NODES))


def _node_forces_expr(upper: Any, lower: Any) -> list[Any]:
    """Loads of the τ Gauss nodes on [lower, upper] (numbers or CasADi expressions)."""
    return [lower + (upper - lower) * (1.0 + x) / 2.0 for x in _XG]


def _node_forces(fbar: float, f_init: float) -> list[float]:
    """Loads of the v̄ nodes: 0 (free velocity), then the Gauss nodes of τ on
    [F_i, TAU_FRACTION F̄]."""
    upper = TAU_FRACTION * fbar
    return [0.0, *_node_forces_expr(upper, min(f_init, upper))]


def _initial_force(p: Any, orbit: LoadOrbit, phases: Any) -> Any:
    """F_i = k ξ̄ [N]: window-mean force at first contact, from the free orbit (F = 0)."""
    return p[0] * mean_offset(p, 0.0, orbit.modes, phases, orbit.multiple)


_NODE_FNS: dict[tuple[tuple[int, ...], int], ca.Function] = {}


def node_function(orbit: LoadOrbit) -> ca.Function:
    """SX casadi.Function (phases, p, F) -> (residuals, v̄, dv̄/dF, margin, F_i) of one
    load-orbit sequence, cached by sequence.

    Residuals: the switching equations g(φ; p, F) (:func:`load_residuals`); dv̄/dF by the
    implicit-function theorem on them, an expression of solved phases; margin: the
    largest admissibility violation (:func:`load_orbit_margin`, > 0: not an orbit of
    the sequence); F_i = k ξ̄ (:func:`_initial_force`, used for the free orbit).  Built
    once: building CasADi expressions from Python is slow, evaluating a Function on
    symbols is cheap.
    """
    key = (orbit.modes, orbit.multiple)
    if key not in _NODE_FNS:
        n = len(orbit.modes)
        phs, ps, fs = ca.SX.sym("ph", n), ca.SX.sym("p", 7), ca.SX.sym("F")
        res, vbar = load_residuals(ps, fs, orbit.modes, phs, orbit.multiple)
        g = ca.vertcat(*res)
        dph = -ca.solve(ca.jacobian(g, phs), ca.jacobian(g, fs))
        dv = ca.jacobian(vbar, fs) + ca.mtimes(ca.jacobian(vbar, phs), dph)
        margin = load_orbit_margin(ps, fs, orbit, phs)
        f_init = _initial_force(ps, orbit, phs)
        _NODE_FNS[key] = ca.Function("vbar_node", [phs, ps, fs], [g, vbar, dv, margin, f_init])
    return _NODE_FNS[key]


def tau_nodes(
    p: Any, fbar: Any, nodes: list[LoadOrbit], phases_of: Callable[[int, LoadOrbit, Any], Any]
) -> tuple[Any, Any, list[Any], list[Any], list[Any]]:
    """(τ, v_free, the nodes' switching residuals, their admissibility margins, their
    phases) from the v̄ nodes (free platform, then the Gauss nodes of τ), as CasADi
    expressions.  ``phases_of(j, orbit, F)`` gives node j's phases at load F: a
    rootfinder's solution in the warm chain, plain symbols for the implicit-function
    jacobian."""
    free = nodes[0]
    ph0 = phases_of(0, free, 0.0)
    res0, vfree, _, margin0, f_init = node_function(free)(ph0, p, 0.0)
    upper = TAU_FRACTION * fbar
    lower = ca.fmin(f_init, upper)
    residuals, margins, phases, slopes = [res0], [margin0], [ph0], []
    forces = _node_forces_expr(upper, lower)
    for j, (fj, orbit) in enumerate(zip(forces, nodes[1:], strict=True), start=1):
        ph = phases_of(j, orbit, fj)
        rj, vj, dvj, mj, _ = node_function(orbit)(ph, p, fj)
        residuals.append(rj)
        margins.append(mj)
        phases.append(ph)
        slopes.append((vj, dvj))
    return _tau_quadrature(p, upper, lower, slopes), vfree, residuals, margins, phases


def _tau_quadrature(p: Any, upper: Any, lower: Any, slopes: list[tuple[Any, Any]]) -> Any:
    """τ (module docstring) from (v̄, dv̄/dF) at the Gauss nodes on [lower, upper]."""
    half_period = math.pi / p[2]
    acc: Any = 0.0
    for wg, (vj, dvj) in zip(_WG, slopes, strict=True):
        acc = acc + wg / (vj * (1.0 - half_period * p[0] * dvj))
    return (upper - lower) / 2.0 * acc / p[0]


def detect_nodes(p: Params, fbar: float) -> list[LoadOrbit]:
    """Shoot the loaded-platform orbits at the v̄ node loads; [] if any cannot be found."""
    try:
        free = platform_orbit(p, 0.0)
        f_init = float(_initial_force(p.vector(), free, free.phases))
        return [free] + [platform_orbit(p, f) for f in _node_forces(fbar, f_init)[1:]]
    except (Stuck, RuntimeError):
        return []
