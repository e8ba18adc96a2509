"""The result of a robust design: :class:`RobustResult`, its scenarios, its yield, and the
``robust`` keys of ``optimise --json``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING, Any

import numpy as np

from centripush.models import display
from centripush.models.parameters import Case
from centripush.models.periodic import periodic_json
from centripush.models.status import ResultStatus
from centripush.problems.sensitivity import FRICTION_CALIBRATION_WIDTH

if TYPE_CHECKING:
    import matplotlib.figure

__all__ = [
    "ROBUST_KEYS",
    "RobustResult",
    "RobustStatus",
    "ScenarioOutcome",
    "YieldEstimate",
    "with_scenarios",
]

#: the ``robust`` and ``sensitivities`` keys of ``optimise --json`` (docs/json.md):
#: (key, unit, meaning), nested keys dotted
ROBUST_KEYS: tuple[tuple[str, str, str], ...] = (
    ("robust", "table", "with [uncertainty]: the robust design (docs/model.md §10); else null"),
    ("robust.status", "–", '"optimal" or "infeasible" (the scenario problem)'),
    ("robust.message", "–", "what was solved; the binding scenario and requirement if infeasible"),
    ("robust.mode", "–", '"retune" (ω per scenario) or "fixed" (one ω)'),
    (
        "robust.retune_force",
        "N",
        '"retune": the mean force every scenario\'s ω is set for (the retuning rule); else null',
    ),
    (
        "robust.scenarios",
        "list",
        "each scenario used: `values` {case key: value}, `speed` (rad/s), `predicted` (the "
        "`periodic` keys), `verified` (the `simulate` keys), `verified_ok`",
    ),
    ("robust.worst", "table", "`objective` (N, the largest ripple) and its `scenario` values"),
    (
        "robust.yield",
        "table",
        "`value`: fraction of `draws` periodic-model draws meeting every requirement; `low`, "
        "`high`: its Wilson score 95 % interval",
    ),
    ("robust.binding", "table", "infeasible: the `scenario` and `requirement` that bind"),
    (
        "robust.feasible_box",
        "table",
        "infeasible: the widest scaled box {case key: [low, high]} that is feasible; null "
        "if even the centre is not",
    ),
    (
        "sensitivities",
        "table",
        "of a nominal design: `values` of the parameters, then d`mean_force` (N), "
        "d`ripple` (N), d`time_constant` (s) per unit of `friction`, `friction_static`, "
        "`friction_tied` (μ_s = μ), `mass` (kg), `unbalance` (m_e r, kg·m), `stiffness`, "
        "`damping`, `speed` (0 where the whole effect is at rounding level; the τ column "
        "null where the push settles within one period); null for a robust design",
    ),
    (
        "sensitivities.friction_range",
        "table",
        "`nominal`, `low`, `high` μ between which the design (k, b, ω unchanged) meets the "
        "force band and τ on the periodic model (μ_s shifted alike), `delta` = the largest "
        "symmetric Δμ, `width` = high − low, `met` (false: it misses them at its own μ), "
        "`binding_low`, `binding_high` (the rows that fail beyond)",
    ),
    (
        "sensitivities.mass_range",
        "table",
        "the same for the platform mass M (kg): `nominal`, `low`, `high`, `delta`, `width`, "
        "`met`, `binding_low`, `binding_high`",
    ),
    (
        "sensitivities.fragile",
        "bool",
        f"the friction range does not hold the design's μ ± {FRICTION_CALIBRATION_WIDTH / 2:g} "
        "(what a tilt test calibrates; `problems.sensitivity.FRICTION_CALIBRATION_WIDTH`): "
        "design robustly (docs/robust-design.md)",
    ),
)


class RobustStatus(ResultStatus):
    """Outcome of :func:`optimise_robust`."""

    OPTIMAL = (
        "optimal",
        True,
        "a (locally) minimum worst-case design meets every requirement at every scenario used",
    )
    INFEASIBLE = (
        "infeasible",
        False,
        "no shared design meets every requirement at every scenario; binding names the "
        "scenario and requirement, feasible_box the widest scaled box that is feasible",
    )


@dataclass(frozen=True)
class ScenarioOutcome:
    """One scenario of a robust design."""

    values: dict[str, float]  # uncertain key -> value
    case: Case  # the scenario's case (the design not applied)
    speed: float  # rad/s, this scenario's ω
    predicted: Any  # models.periodic.PeriodicResult at (k, b, ω)
    violation: float  # scaled violation of its rows (0 when met)
    objective: float  # N, the minimised ripple at this scenario
    worst_row: str | None = None  # the most violated row (None when met)
    verification: Any | None = None  # problems.verification.VerificationResult

    def to_dict(self) -> dict[str, Any]:
        """The entry of ``robust.scenarios`` (docs/json.md)."""
        ver = None if self.verification is None else self.verification.to_dict()
        return {
            "values": dict(self.values),
            "speed": self.speed,
            "predicted": None if not self.predicted.ok else periodic_json(self.predicted),
            "verified": None if ver is None else ver["verified"],
            "verified_ok": None if ver is None else ver["verified_ok"],
        }


@dataclass(frozen=True)
class YieldEstimate:
    """The yield of a robust design: draws meeting every requirement, Wilson 95 %."""

    value: float  # –, fraction of the draws that meet every requirement
    low: float  # –, Wilson score interval, 95 %
    high: float
    draws: int
    met: int
    failures: dict[str, int] = field(default_factory=dict)  # failed row -> count

    def to_dict(self) -> dict[str, Any]:
        return {"value": self.value, "low": self.low, "high": self.high, "draws": self.draws}


@dataclass(frozen=True)
class RobustResult:
    """Outcome of :func:`optimise_robust`; scenarios only when ``ok``."""

    status: RobustStatus
    message: str
    mode: str  # "retune" | "fixed"
    design: dict[str, float]  # stiffness, damping, speed (the centre scenario's ω)
    retune_force: float | None = None  # N, "retune": the mean force every ω is set for
    scenarios: tuple[ScenarioOutcome, ...] = ()
    worst: int | None = None  # index of the worst scenario (objective)
    candidates: int = 0  # centre and corners of the box
    unmet: tuple[dict[str, float], ...] = ()  # candidates left out that the design violates
    binding: dict[str, Any] = field(default_factory=dict)  # infeasible: scenario, requirement
    feasible_box: dict[str, list[float]] | None = None  # infeasible: widest feasible box
    feasible_scale: float | None = None  # its half-widths over the case's
    yield_: YieldEstimate | None = None
    diagnostics: dict[str, Any] = field(default_factory=dict)

    @property
    def ok(self) -> bool:
        return self.status.ok

    @property
    def worst_objective(self) -> float | None:
        """N, the largest objective over the scenarios."""
        return None if self.worst is None else self.scenarios[self.worst].objective

    def _rows(self) -> list[display.Row]:
        d = self.design
        verified = [s.verification for s in self.scenarios if s.verification is not None]
        rows: list[display.Row] = [
            ("mode", self.mode, "text"),
            ("stiffness k", d.get("stiffness"), "stiffness"),
            ("damping b", d.get("damping"), "damping"),
            ("speed ω (centre)", d.get("speed"), "speed"),
            ("scenarios", len(self.scenarios), "count"),
            ("worst objective", self.worst_objective, "force"),
            ("verified", f"{sum(v.ok for v in verified)} of {len(verified)}", "text"),
        ]
        if self.yield_ is not None:
            rows.append(("yield", f"{100 * self.yield_.value:.1f} %", "text"))
        return rows

    def __repr__(self) -> str:
        keep = ("stiffness k", "damping b", "speed ω (centre)", "worst objective")
        rows = [r for r in self._rows() if r[0] in keep] if self.ok else []
        return display.repr_line("RobustResult", self.status, rows)

    def _repr_html_(self) -> str:
        return display.html_table(
            f"Robust design ({self.mode})", self.status, self.message, self._rows(), self.ok
        )

    def plot(self) -> matplotlib.figure.Figure:
        """Mean force and ripple of every scenario, predicted (periodic model) and verified
        (hybrid simulation), with the required force band (a new Figure, no pyplot).
        ``ValueError`` when there are no scenarios (an infeasible design)."""
        if not self.scenarios:
            raise ValueError(f"no scenarios to plot: {self.status}: {self.message}")
        fig = display.new_figure(9.0, 3.6)
        ax_f, ax_r = fig.subplots(1, 2)
        x = np.arange(len(self.scenarios))
        unit = display.UNITS["force"][0]
        for ax, metric, name in ((ax_f, "mean_force", "mean force F̄"), (ax_r, "ripple", "ripple")):
            pred = [getattr(s.predicted, metric) for s in self.scenarios]
            sims = [
                None if s.verification is None or s.verification.static.steady is None
                else getattr(s.verification.static.steady, metric)
                for s in self.scenarios
            ]  # fmt: skip
            show = [math.nan if v is None else display.scaled(v, "force") for v in pred]
            ax.plot(x, show, "o", label="predicted (periodic)")
            shown = [math.nan if v is None else display.scaled(v, "force") for v in sims]
            ax.plot(x, shown, "x", ms=8, label="verified (hybrid)")
            ax.set_ylabel(f"{name} [{unit}]")
            ax.set_xlabel("scenario")
            ax.set_xticks(x)
        req = self.scenarios[0].case.requirements
        if req.mean_force is not None:
            lo, hi = (display.scaled(req.mean_force * (1 + s), "force")
                      for s in (-req.mean_force_tolerance, req.mean_force_tolerance))  # fmt: skip
            ax_f.axhspan(lo, hi, color="0.9", zorder=0, label="force band")
        ax_f.legend(fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.2), ncol=3,
                    frameon=False)  # fmt: skip
        ax_f.set_title(f"robust design ({self.mode})", fontsize=10)
        return fig

    def to_dict(self) -> dict[str, Any]:
        """The ``robust`` block of ``optimise --json`` (docs/json.md)."""
        worst = None
        if self.worst is not None:
            worst = {
                "objective": self.worst_objective,
                "scenario": dict(self.scenarios[self.worst].values),
            }
        return {
            "status": self.status.value,
            "message": self.message,
            "mode": self.mode,
            "retune_force": self.retune_force,
            "scenarios": [s.to_dict() for s in self.scenarios],
            "worst": worst,
            "yield": None if self.yield_ is None else self.yield_.to_dict(),
            "binding": dict(self.binding),
            "feasible_box": self.feasible_box,
        }


def with_scenarios(result: RobustResult, scenarios: tuple[ScenarioOutcome, ...]) -> RobustResult:
    """``result`` with its scenarios replaced (e.g. with their verification attached)."""
    return replace(result, scenarios=scenarios)
