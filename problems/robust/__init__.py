"""Robust design over uncertain platform values (docs/model.md §10).

The case's ``[uncertainty]`` names uncertain case values (intervals or distributions).
A robust design shares k and b (and the base sized for k) between every scenario and
chooses the motor speed per scenario (``requirements.robust = "retune"``: the operator
sets it on the bench) or once for all (``"fixed"``).  It meets every requirement row of
:mod:`problems.requirements` (force band, non-detachment, τ, speed window with the onset
margin, lift-off) at every scenario and minimises the worst scenario's objective.

**Scenarios.** The candidates are the centre and the corners of the scenario box
(intervals as given, a normal distribution at mean ± 2 std).  The selection starts
with the centre and the corners that the nominal optimum at the centre violates (most
violated first), at most ``requirements.robust_points``; after each solve the
candidate the design violates most (with ω retuned for it, in ``"retune"`` mode) is
added, or, when none is violated, the candidate whose objective exceeds the design's
worst (it would be the worst scenario), until there is neither or ``robust_points`` are
used; a candidate left out that way is named in the message.

**The problem** (CasADi Opti, IPOPT), in labelled blocks like
:mod:`problems.compliance`: variables log k, log b, one ω per scenario (one ω in
``"fixed"`` mode) and the epigraph variable t; the exact periodic model of each
scenario (``SteadyStateModel.function`` of that scenario's platform); the requirement
rows at every scenario; t >= objective_s / F* for every s; minimise t.  The periodic
functions are exact for the mode sequence they were built for, so the solve is the
trust-region sequence of :mod:`problems.compliance`: each IPOPT step is boxed around the
current point, every scenario is re-solved with sequence detection, a step is kept when
it is feasible and lowers the worst objective (or lowers the violation of an
infeasible point).  In ``"retune"`` mode the start is the best point of a 5 x 3 scan
over (k, b) with every scenario's ω from the retuning rule.

**One speed** (``"fixed"``).  The speeds at which a (k, b) meets every row at every
scenario can be a window of a fraction of a rad/s at 1000 rad/s, too thin for a local
search to be relied on to land in.  So every (k, b) tried is reduced to that window
exactly (:func:`problems.fixed_speed.speed_interval`: each scenario's band interval,
their intersection with the speed windows, the other rows checked over it) and scored at
its best sample; the search over (k, b) is the same 5 x 3 scan, then, when no scan point
is feasible, Nelder–Mead in the free ones of log k, log b on the least violation over the
interval (from the two least-violating scan points, :data:`.fixed.FIXED_SEARCH_EVALUATIONS`
evaluations each, stopping at the first feasible point); from the best feasible point,
ω is chosen within its interval to minimise the worst objective (bounded Brent) and the
trust-region IPOPT steps above polish (k, b, ω) together.  The widest-box bisection of
an infeasible problem asks the same search, so it never calls a box infeasible for which
the scan or the Nelder–Mead search holds a point with a non-empty interval.

**Retuning rule.** The design carries one force F_aim (``retune_force``, within the
optimiser's band, a variable of the problem); for a scenario or a draw, ω is the speed
in that scenario's speed window at which the periodic model's mean force equals F_aim
(safeguarded Newton with the exact dF̄/dω, ``problems.compliance``; relative 1e-6): on
the bench, the operator turns the speed until the sensor reads F_aim.  The scenario
problem holds F̄_s = F_aim at every scenario, so the scenarios' ω are the rule's.  In
``"fixed"`` mode the speed is the design's.

**Infeasible** robust problems name the scenario and the requirement row with the
largest violation at the least-violating point found, and the widest scaled box that
is feasible: the half-widths of every uncertain value scaled by s in [0, 1] about the
centre, s found by bisection (``SCALE_STEPS`` halvings) on the feasibility of the
robust problem.

**Yield**: the fraction of ``requirements.yield_draws`` seeded draws (seed
:data:`YIELD_SEED`; intervals uniform, normals as given) that meet every requirement on
the periodic model in the user's band, with ω from the retuning rule (``"retune"``) or
the design's ω (``"fixed"``), and its Wilson score 95 % interval.  The speed window of a
draw needs its motion-onset speed (hybrid runs); it is computed only for draws whose ω
lies within 10 % of ``onset_margin`` times the largest onset of the scenarios, or that
lie outside the scenario box (the onset rises with μ and with the mass, so inside the
box the largest corner onset bounds it).

The modules, lowest first: :mod:`.result` (:class:`RobustResult`, its scenarios and
yield, the JSON keys), :mod:`.scenarios` (the candidates, a scenario's model and window,
the retuning rule, a shared design scored at every scenario), :mod:`.problem` (the
IPOPT step, the trust-region steps, the "retune" solve), :mod:`.fixed` (the "fixed"
mode's search over the exact speed intervals), :mod:`.yield_draws` (the yield),
:mod:`.optimise` (scenario selection, the widest feasible box, :func:`optimise_robust`).
"""

from __future__ import annotations

from centripush.problems.robust.optimise import SCALE_STEPS, optimise_robust, scenario_speed
from centripush.problems.robust.result import (
    ROBUST_KEYS,
    RobustResult,
    RobustStatus,
    ScenarioOutcome,
    YieldEstimate,
    with_scenarios,
)
from centripush.problems.robust.scenarios import candidate_scenarios, retune_speed, robust_mode
from centripush.problems.robust.yield_draws import YIELD_SEED, wilson_interval, yield_estimate

__all__ = [
    "ROBUST_KEYS",
    "SCALE_STEPS",
    "YIELD_SEED",
    "RobustResult",
    "RobustStatus",
    "ScenarioOutcome",
    "YieldEstimate",
    "candidate_scenarios",
    "optimise_robust",
    "retune_speed",
    "robust_mode",
    "scenario_speed",
    "wilson_interval",
    "with_scenarios",
    "yield_estimate",
]
