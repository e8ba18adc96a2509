"""The compiled CasADi functions of one layout and their cache (the warm path).

:class:`Structure` holds, for one mode sequence (:class:`.switching.Layout`) and its v̄
nodes (:mod:`.tau`), the orbit's rootfinder and the chain (start, p) -> orbit -> the
outputs of :data:`METRICS` (by name), the residual and every admissibility margin.  A
warm solve (new parameters, same sequence) is one buffered CasADi call
(:meth:`Structure.warm`): Newton on the orbit and on the v̄ nodes from their last
solutions, the outputs, the residual, the margins and the derivatives by the
implicit-function theorem on the stacked switching equations (:meth:`Structure.ift`).
The SX functions of a layout and of a load-orbit sequence are built once and cached by
sequence: building CasADi expressions from Python is slow, evaluating a Function on
symbols is cheap.

The warm call runs in CasADi's virtual machine, or as a C library of the same function
once one is built (:meth:`Structure.compile`, :mod:`.native`): the rootfinders there are
CasADi's ``fast_newton`` (Newton from the same start with the same tolerances, in a
form CasADi can generate as C; tests/test_periodic_native.py checks that the results
equal the interpreter's), and the first compiled call of a structure is checked against
the interpreter's.  ``CENTRIPUSH_COMPILE`` (``auto``: in the background after
:data:`.native.COMPILE_AFTER` warm solves of a structure; ``1``: at the first warm
solve; ``0``: never) decides when; a structure's copies share its library.  Switching
compilation off does not unload a library already in use.
"""

from __future__ import annotations

import copy
import math
import threading
from collections import OrderedDict
from typing import Any

import casadi as ca
import numpy as np

from centripush.models.periodic import native
from centripush.models.periodic.admissibility import admissibility
from centripush.models.periodic.load_orbit import LoadOrbit, load_solver
from centripush.models.periodic.result import METRICS
from centripush.models.periodic.switching import (
    ORBIT_METRICS,
    Layout,
    orbit_metrics,
    switching_residuals,
)
from centripush.models.periodic.tau import GAUSS_NODES, tau_nodes

__all__ = ["STEADY_OUTPUTS", "Buffered", "Structure", "output_index", "structure"]

#: the outputs of ``SteadyStateModel.function`` (a subset of :data:`.result.METRICS`)
STEADY_OUTPUTS = (
    "mean_force",
    "ripple",
    "min_force",
    "min_compression",
    "time_constant",
    "rms_ripple",
)
_INDEX = {name: i for i, name in enumerate(METRICS)}
_METRIC = {name: i for i, name in enumerate(ORBIT_METRICS)}
#: the outputs that need the v̄ nodes (NaN when the nodes do not hold)
_NODE_OUTPUTS = [_INDEX["time_constant"], _INDEX["free_velocity"]]


def output_index(name: str) -> int:
    """The position of output ``name`` in :data:`METRICS`."""
    return _INDEX[name]


_LAYOUT_FNS: dict[Layout, tuple[ca.Function, ca.Function, ca.Function, list[str]]] = {}


def _layout_functions(layout: Layout) -> tuple[ca.Function, ca.Function, ca.Function, list[str]]:
    """SX Functions (x, p) -> switching residuals, metrics (the values of
    :func:`orbit_metrics`, in order), admissibility (margins, grid max F_c, grid min F_c),
    and the admissibility messages; cached by layout."""
    if layout not in _LAYOUT_FNS:
        xs = ca.SX.sym("x", layout.size)
        ps = ca.SX.sym("p", 7)
        g = ca.vertcat(*switching_residuals(layout, xs, ps))
        met = orbit_metrics(layout, xs, ps)
        checks, high, low = admissibility(layout, xs, ps)
        _LAYOUT_FNS[layout] = (
            ca.Function("switching", [xs, ps], [g]),
            ca.Function("metrics", [xs, ps], [ca.vertcat(*[met[name] for name in ORBIT_METRICS])]),
            ca.Function(
                "admissibility", [xs, ps], [ca.vertcat(*[c for _, c in checks]), high, low]
            ),
            [msg for msg, _ in checks],
        )
    return _LAYOUT_FNS[layout]


def _outputs(met: Any, tau: Any, vfree: Any) -> Any:
    """The output column in the order of :data:`.result.METRICS` from the metrics column (the
    values of :func:`orbit_metrics`, in the order of ``ORBIT_METRICS``), τ and v_free."""
    named = {name: met[i] for name, i in _METRIC.items()}
    named.update(time_constant=tau, free_velocity=vfree)
    return ca.vertcat(*[named[name] for name in METRICS])


class Buffered:
    """A casadi.Function evaluated in place on numpy arrays (``Function.buffer``).

    The Python call of a Function converts every argument and result to and from DM,
    which costs more than evaluating the orbit's switching equations.
    Inputs and outputs here must be dense; outputs come back as flat column-major
    copies.  A buffered call does not raise on a failed rootfinder: the caller checks
    the residual (as it does anyway)."""

    def __init__(self, fn: ca.Function):
        for i in range(fn.n_out()):
            if not fn.sparsity_out(i).is_dense():
                raise ValueError(f"{fn.name()}: output {i} is sparse")
        self.fn = fn
        self._buf: Any
        self._buf, self._eval = fn.buffer()
        self._args = [np.zeros(fn.numel_in(i)) for i in range(fn.n_in())]
        self._res = [np.zeros(fn.numel_out(i)) for i in range(fn.n_out())]
        for i, a in enumerate(self._args):
            self._buf.set_arg(i, a.data)
        for i, r in enumerate(self._res):
            self._buf.set_res(i, r.data)

    def __call__(self, *args: Any) -> list[np.ndarray]:
        return [r.copy() for r in self.views(*args)]

    def views(self, *args: Any) -> list[np.ndarray]:
        """The results as the arrays the call writes into: valid until the next call
        (copy what is kept)."""
        for slot, value in zip(self._args, args, strict=True):
            slot[:] = value
        self._eval()
        return self._res


class _Verified:
    """The compiled warm call on probation: its first call at a converged orbit also runs
    the interpreter's and compares every result (to 1e-8 of each result's largest
    magnitude, NaN where the interpreter has NaN); agreement installs the library for the
    structure and its copies, a difference leaves the interpreter (``compiled`` says
    why)."""

    def __init__(self, owner: Structure, derivatives: bool, fast: Buffered):
        self.owner, self.derivatives, self.fast = owner, derivatives, fast

    def __call__(self, *args: Any) -> list[np.ndarray]:
        owner = self.owner
        ref = owner._warm[self.derivatives](*args)
        x, out, resid = ref[0], ref[1], ref[3]
        scale = float(np.max(np.abs(out[np.isfinite(out)]), initial=0.0))
        if not (np.all(np.isfinite(x)) and resid[0] <= 1e-9 * scale):
            return ref  # not a converged orbit: decide at the next call
        got = self.fast(*args)
        state = owner._native
        for i, (a, b) in enumerate(zip(got, ref, strict=True)):
            if i == _RESIDUAL_SLOT or a.size == 0:
                continue
            tol = 1e-8 * float(np.max(np.abs(b[np.isfinite(b)]), initial=0.0))
            if not np.allclose(a, b, rtol=0.0, atol=tol, equal_nan=True):
                state.error = f"the compiled call differs from the interpreter's (result {i})"
                state.calls.clear()
                return ref
        state.calls[self.derivatives] = self.fast
        return got

    views = __call__


#: position of the max |residual| in the warm call's results
_RESIDUAL_SLOT = 3

#: options of the orbit's rootfinder (Newton on the switching equations)
_ROOT_OPTIONS = {
    "abstol": 1e-12,
    "abstolStep": 1e-16,
    "max_iter": 40,
    "error_on_fail": False,
    "show_eval_warnings": False,
}


class _Native:
    """The compiled (C) warm calls of a structure and its copies (:mod:`.native`):
    warm solves served, the build under way and the loaded library by ``derivatives``."""

    def __init__(self) -> None:
        self.solves = 0
        self.builds: dict[bool, native.Build] = {}
        self.calls: dict[bool, Any] = {}  # Buffered of the library, or _Verified first
        self.error: str | None = None


class Structure:
    """Rootfinder and metric expressions for one layout; ``nodes``: v̄ orbits (free + τ)."""

    def __init__(self, layout: Layout, nodes: list[LoadOrbit], x0: np.ndarray):
        self.layout = layout
        self.nodes = nodes
        self.residual, self.metric_fn, self.check_fn, self.check_messages = _layout_functions(
            layout
        )
        self._built_nodes = list(nodes)  # the nodes of the chain (self.nodes may be replaced)
        complete = len(nodes) == 1 + GAUSS_NODES
        self.node_x = np.array([ph for o in nodes for ph in o.phases] if complete else [])
        self.rootfinder = self._rootfinder("newton")
        # symbolic chain (x0, node phases0, p) -> x -> metrics, τ, v_free (rootfinders,
        # warm-started at the last validated orbit and nodes; no derivatives)
        self._chain = self._chain_of("newton")
        x0m, ph0m, pm, outs = self._chain
        self.full = ca.Function("steady_full", [x0m, ph0m, pm], outs[:2])
        self._warm: dict[bool, Buffered] = {}
        # first-order predictor of the next warm start: z(p') ≈ z(p) + dz/dp (p' − p),
        # applied inside the warm call; (p, dz/dp column-major) or None
        self.tangent: tuple[list[float], np.ndarray] | None = None
        #: the tangent input of a warm call that starts at the last orbit itself
        self.no_tangent = np.zeros((layout.size + self.node_x.size) * 7)
        self._ift: dict[bool, Buffered] = {}
        self._native = _Native()
        self.x = np.array(x0, dtype=float)

    def _rootfinder(self, plugin: str) -> ca.Function:
        xs = ca.SX.sym("x", self.layout.size)
        ps = ca.SX.sym("p", 7)
        problem = {"x": xs, "p": ps, "g": self.residual(xs, ps)}
        return ca.rootfinder("orbit", plugin, problem, _ROOT_OPTIONS)

    def _chain_of(self, plugin: str) -> tuple[Any, Any, Any, list[Any]]:
        """(x0, node phases0, p symbols, [x, outputs, node phases, max |residual|,
        admissibility margins, grid max F_c, grid min F_c, node margin]) with the
        rootfinders of ``plugin`` (``"newton"``, or ``"fast_newton"`` for C)."""
        x0m = ca.MX.sym("x0", self.layout.size)
        pm = ca.MX.sym("p", 7)
        rootfinder = self.rootfinder if plugin == "newton" else self._rootfinder(plugin)
        xm = rootfinder(x0m, pm)
        mm = self.metric_fn(xm, pm)
        ph0m = ca.MX.sym("ph0", self.node_x.size)
        if len(self._built_nodes) == 1 + GAUSS_NODES:
            tau, vfree, node_phases, node_margin = self._node_exprs(
                pm, mm[_METRIC["mean_force"]], ph0m, plugin
            )
        else:
            tau, vfree, node_phases = ca.MX(math.nan), ca.MX(math.nan), ca.MX(0, 1)
            node_margin = ca.MX(math.inf)
        out = _outputs(mm, tau, vfree)
        # the warm path in one call: root, outputs, residual, admissibility margins
        chk, hi, lo = self.check_fn(xm, pm)
        resid = ca.mmax(ca.fabs(self.residual(xm, pm)))
        return x0m, ph0m, pm, [xm, out, ca.densify(node_phases), resid, chk, hi, lo, node_margin]

    def _warm_function(self, derivatives: bool, plugin: str) -> ca.Function:
        x0m, ph0m, pm, outs = self._chain if plugin == "newton" else self._chain_of(plugin)
        outs = list(outs)
        dz_sum = ca.MX(0.0)
        if derivatives:
            with_nodes = len(self._built_nodes) == 1 + GAUSS_NODES
            z = ca.vertcat(outs[0], outs[2]) if with_nodes else outs[0]
            jac, dz = self.ift(with_nodes).fn(z, pm)
            outs += [jac, dz]
            dz_sum = ca.sum1(ca.sum2(dz))
        # the tests of the result in three numbers, so the caller reads no array: the
        # largest admissibility margin (> 0: a check fails; fmax skips NaN, as "> 0"
        # does), and the sums of x and of dz/dp (finite iff every entry is, barring an
        # overflow)
        outs.append(ca.vertcat(ca.mmax(outs[4]), ca.sum1(outs[0]), dz_sum))
        chain = ca.Function("steady_chain", [x0m, ph0m, pm], [ca.densify(o) for o in outs])
        # the continuation's predictor in the same call: the rootfinders start at
        # z_last + dz/dp (p − p_last) (at z_last itself when p_last = p, dz/dp = 0)
        nx, nn = self.layout.size, self.node_x.size
        x_last, ph_last = ca.MX.sym("x_last", nx), ca.MX.sym("ph_last", nn)
        p_last, dzdp = ca.MX.sym("p_last", 7), ca.MX.sym("dzdp", nx + nn, 7)
        step = ca.mtimes(dzdp, pm - p_last)
        results = chain.call([x_last + step[:nx], ph_last + step[nx:], pm])
        return ca.Function("steady_warm", [x_last, ph_last, pm, p_last, dzdp], results)

    def copy(self) -> Structure:
        """An independent warm start on the same compiled functions (the orbit, the node
        phases and no continuation tangent of its own)."""
        new = copy.copy(self)
        new.x = self.x.copy()
        new.node_x = self.node_x.copy()
        new.nodes = list(self.nodes)
        new.tangent = None
        return new

    def at(self, nodes: list[LoadOrbit], x0: np.ndarray) -> Structure:
        """An independent structure on these compiled functions started at the orbit
        ``x0`` and the v̄ ``nodes`` (whose sequences must be this structure's): what
        ``Structure(layout, nodes, x0)`` gives, without building anything."""
        new = self.copy()
        new.x = np.array(x0, dtype=float)
        new.nodes = list(nodes)
        complete = len(nodes) == 1 + GAUSS_NODES
        new.node_x = np.array([ph for o in nodes for ph in o.phases] if complete else [])
        return new

    def warm(self, derivatives: bool) -> Any:
        """Buffered (x_last, node phases_last, p, p_last, dz/dp) -> (x, outputs, node
        phases, max |residual| [N], admissibility margins, grid max F_c, grid min F_c, node
        margin[, d outputs/dp, dz/dp; column-major], (largest admissibility margin, sum
        of x, sum of dz/dp)): the warm solve in one CasADi call,
        its rootfinders started at z_last + dz/dp (p − p_last) (``p_last = p`` and
        :attr:`no_tangent`: at z_last); the compiled library
        of that call once there is one (:meth:`compile`, :mod:`.native`), the
        interpreter's otherwise."""
        fast = self._native.calls.get(derivatives)
        if fast is not None:
            return fast
        if derivatives not in self._warm:
            self._warm[derivatives] = Buffered(self._warm_function(derivatives, "newton"))
        state = self._native
        state.solves += 1
        build = state.builds.get(derivatives)
        if build is None:
            mode = native.compile_mode()
            if mode == "on" or (mode == "auto" and state.solves >= native.COMPILE_AFTER):
                self.compile(derivatives, wait=mode == "on")
        elif build.done():
            self._install(derivatives)
        return state.calls.get(derivatives) or self._warm[derivatives]

    def compile(self, derivatives: bool, wait: bool = True) -> native.Build | None:
        """Build (or find in the disk cache) the C library of the warm call
        (:meth:`warm`) with its rootfinders as ``fast_newton`` (the same Newton
        iteration, in a form CasADi generates as C); ``wait``: until it is built,
        else in a background compiler process that :meth:`warm` polls.  Later warm
        calls use it (shared by this structure's copies); the first compares its results
        with the interpreter's and falls back to the interpreter when they differ.
        None when ``CENTRIPUSH_COMPILE`` is off; the build's ``error`` says why there
        is no library."""
        if native.compile_mode() == "off":
            return None
        state = self._native
        if derivatives not in state.builds:
            fn = self._warm_function(derivatives, "fast_newton")
            state.builds[derivatives] = native.Build(fn, wait=wait)
        build = state.builds[derivatives]
        if wait or build.done():
            build.done()
            self._install(derivatives)
        return build

    @property
    def compiled(self) -> str:
        """How the warm calls run: ``"compiled"``, ``"building"`` or ``"interpreted"``
        (with the reason when a build failed)."""
        state = self._native
        if state.calls:
            return "compiled"
        if any(b.path is None and b.error is None for b in state.builds.values()):
            return "building"
        return "interpreted" + (f" ({state.error})" if state.error else "")

    def _install(self, derivatives: bool) -> None:
        state = self._native
        build = state.builds[derivatives]
        if derivatives in state.calls or state.error is not None:
            return
        fn = build.load()
        if fn is None:
            state.error = build.error
            return
        if derivatives not in self._warm:
            self._warm[derivatives] = Buffered(self._warm_function(derivatives, "newton"))
        state.calls[derivatives] = _Verified(self, derivatives, Buffered(fn))

    def _node_exprs(self, p: Any, fbar: Any, start: Any, plugin: str) -> tuple[Any, Any, Any, Any]:
        """(τ of :func:`time_constant` (quadrature of the modified averaged equation),
        v_free, the node phases, the largest admissibility violation of the nodes);
        ``start``: the nodes' initial phases, stacked (each node solved by its
        rootfinder from there)."""
        at = [0]
        for orbit in self._built_nodes:
            at.append(at[-1] + len(orbit.modes))

        def solved(j: int, orbit: LoadOrbit, force: Any) -> Any:
            rf, _ = load_solver(orbit.modes, orbit.multiple, plugin)
            return rf(start[at[j] : at[j + 1]], ca.vertcat(p, force))

        tau, vfree, _, margins, phases = tau_nodes(p, fbar, self._built_nodes, solved)
        return tau, vfree, ca.vertcat(*phases), ca.mmax(ca.vertcat(*margins))

    def ift(self, with_nodes: bool) -> Buffered:
        """Function (z, p) -> (d(outputs of ``full``)/dp [8 x 7], dz/dp) at a solved orbit.

        z = (x, phases of every v̄ node; x alone without them) solves G(z, p) = 0: the
        orbit's switching equations stacked with those of the nodes, whose loads follow
        from F̄(x, p); the outputs are expressions of (z, p).  The implicit-function
        theorem gives d out/dp = out_p − out_z G_z⁻¹ G_p from the SX jacobians of G and
        out and one sparse solve, cheaper than differentiating through the rootfinders.
        A singular G_z
        gives NaN derivatives."""
        if with_nodes not in self._ift:
            layout = self.layout
            nodes = self._built_nodes if with_nodes else []
            xs = ca.SX.sym("x", layout.size)
            ps = ca.SX.sym("p", 7)
            g = [self.residual(xs, ps)]
            met = self.metric_fn(xs, ps)  # F̄, ripple, min F, min δ, max F, RMS ripple
            zs = [xs]
            if len(nodes) == 1 + GAUSS_NODES:
                phs = [ca.SX.sym(f"ph{j}", len(o.modes)) for j, o in enumerate(nodes)]
                zs += phs
                tau, vfree, res, _, _ = tau_nodes(
                    ps, met[_METRIC["mean_force"]], nodes, lambda j, o, f: phs[j]
                )
                g += res
            else:
                tau, vfree = ca.SX(math.nan), ca.SX(math.nan)
            out = _outputs(met, tau, vfree)
            z, gv = ca.vertcat(*zs), ca.vertcat(*g)
            blocks = ca.vertcat(
                ca.horzcat(ca.jacobian(gv, z), ca.jacobian(gv, ps)),
                ca.horzcat(ca.jacobian(out, z), ca.jacobian(out, ps)),
            )
            parts = ca.Function("steady_ift_parts", [z, ps], [blocks])
            # d out/dp = out_p − out_z G_z⁻¹ G_p, the solve inside CasADi (sparse QR)
            zm, pm = ca.MX.sym("z", z.numel()), ca.MX.sym("p", 7)
            mm = parts(zm, pm)
            nz = z.numel()
            dz = -ca.solve(mm[:nz, :nz], mm[:nz, nz:], "qr")  # dz/dp, the orbit's tangent
            jac = mm[nz:, nz:] + ca.mtimes(mm[nz:, :nz], dz)
            self._ift[with_nodes] = Buffered(
                ca.Function("steady_ift", [zm, pm], [ca.densify(jac), ca.densify(dz)])
            )
        return self._ift[with_nodes]

    def jacobian(self, x: np.ndarray, node_phases: np.ndarray | None, p: Any) -> np.ndarray:
        """d(outputs of ``full``)/dp [8 x 7] at a solved orbit, by the implicit-function
        theorem; ``node_phases`` None: rows τ and v_free NaN (the nodes do not hold here)."""
        with_nodes = node_phases is not None and len(self._built_nodes) == 1 + GAUSS_NODES
        z = np.concatenate([x, node_phases]) if with_nodes else x
        flat, _ = self.ift(with_nodes)(z, p)
        jac = flat.reshape(7, len(METRICS)).T  # column-major
        if not with_nodes:
            jac[_NODE_OUTPUTS, :] = math.nan
        return jac

    def function(self, platform: list[float]) -> ca.Function:
        """casadi.Function("steady", [k, b, omega], the outputs :data:`STEADY_OUTPUTS`),
        warm at self.x (and the nodes at self.node_x)."""
        k, b, w = ca.MX.sym("k"), ca.MX.sym("b"), ca.MX.sym("omega")
        p = ca.vertcat(k, b, w, *[ca.MX(v) for v in platform])
        _, out = self.full(ca.DM(self.x), ca.DM(self.node_x), p)
        return ca.Function(
            "steady",
            [k, b, w],
            [out[_INDEX[name]] for name in STEADY_OUTPUTS],
            ["k", "b", "omega"],
            list(STEADY_OUTPUTS),
        )


#: compiled structures kept per thread (a Buffered call writes into its own arrays, so a
#: structure's functions are not shared across threads)
STRUCTURE_CACHE = 64
_CACHE = threading.local()


def _structure_key(layout: Layout, nodes: list[LoadOrbit]) -> tuple[Any, ...]:
    """What a structure's compiled functions depend on: the layout and the sequences of
    the v̄ nodes (the parameters, the loads and the phases are inputs)."""
    return (layout, tuple((o.modes, o.multiple) for o in nodes))


def structure(layout: Layout, nodes: list[LoadOrbit], x0: np.ndarray) -> Structure:
    """``Structure(layout, nodes, x0)`` on the compiled functions of an earlier structure
    of the same layout and node sequences when this thread built one (the last
    :data:`STRUCTURE_CACHE` kept): the same expressions, so the same numbers, without
    the build (the rootfinder, the chain, the buffered calls and the implicit-function
    jacobian are built once per sequence)."""
    cache: OrderedDict[tuple[Any, ...], Structure] | None = getattr(_CACHE, "structures", None)
    if cache is None:
        cache = _CACHE.structures = OrderedDict()
    key = _structure_key(layout, nodes)
    template = cache.get(key)
    if template is None:
        template = Structure(layout, nodes, x0)
        cache[key] = template
        while len(cache) > STRUCTURE_CACHE:
            cache.popitem(last=False)
    else:
        cache.move_to_end(key)
    return template.at(nodes, x0)
