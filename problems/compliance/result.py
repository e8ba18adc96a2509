"""The result of the compliance problem: :class:`ComplianceResult`, its status and the
report of every constraint at the design.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field
from typing import TYPE_CHECKING, Any

from centripush.models import display
from centripush.models.periodic import periodic_json
from centripush.models.status import ResultStatus
from centripush.problems.compliance.window import SpeedWindow

if TYPE_CHECKING:
    import matplotlib.figure

__all__ = ["ACTIVE_MARGIN", "ComplianceResult", "ComplianceStatus", "ConstraintReport"]

#: a row is active when its margin is at most this share of its bound (or it has a
#: nonzero multiplier)
ACTIVE_MARGIN = 1e-4


@dataclass(frozen=True)
class ConstraintReport:
    """One constraint at the returned design."""

    name: str  # e.g. "mean_force_low", "time_constant", "speed_max"
    value: float  # the constrained quantity, SI
    bound: float  # its limit, SI
    sense: str  # "<=" or ">="
    margin: float  # bound - value for "<=", value - bound for ">=" (>= 0 when satisfied)
    multiplier: float  # Lagrange multiplier: d(ripple)/d(bound) [N per unit of the bound]
    active: bool
    note: str = ""  # why the value is not the quantity itself (e.g. τ below one period)


class ComplianceStatus(ResultStatus):
    """Outcome of :func:`optimise_compliance`."""

    OPTIMAL = "optimal", True, "a (locally) minimum-ripple design meets every requirement"
    INFEASIBLE = (
        "infeasible",
        False,
        "no design meets the requirements; binding names the requirement to relax",
    )


@dataclass(frozen=True)
class ComplianceResult:
    """Outcome of :func:`optimise_compliance`; no design or prediction unless ``ok``."""

    status: ComplianceStatus
    message: str
    design: dict[str, float]  # stiffness, damping, speed
    predicted: Any  # models.periodic.PeriodicResult at the design (None unless optimal)
    constraints: tuple[ConstraintReport, ...] = ()
    binding: tuple[str, ...] = ()  # the requirement(s) that make it infeasible / are active
    reachable: dict[str, float] = field(default_factory=dict)
    window: SpeedWindow | None = None
    diagnostics: dict[str, Any] = field(default_factory=dict)

    @property
    def ok(self) -> bool:
        """True for an optimal design."""
        return self.status.ok

    def _rows(self) -> list[display.Row]:
        d, p = self.design, self.predicted
        rows: list[display.Row] = [
            ("stiffness k", d.get("stiffness"), "stiffness"),
            ("damping b", d.get("damping"), "damping"),
            ("speed ω", d.get("speed"), "speed"),
        ]
        if p is not None:
            rows += [
                ("mean force", p.mean_force, "force"),
                ("ripple", p.ripple, "force"),
                ("min force", p.min_force, "force"),
                ("time constant τ", p.time_constant, "time"),
            ]
        return rows

    def __repr__(self) -> str:
        keep = ("stiffness k", "damping b", "speed ω", "ripple")
        rows = [r for r in self._rows() if r[0] in keep] if self.ok else []
        binding = "" if self.ok or not self.binding else f", binding {', '.join(self.binding)}"
        return display.repr_line("ComplianceResult", self.status + binding, rows)

    def _repr_html_(self) -> str:
        rows = self._rows()
        active = [c.name for c in self.constraints if c.active]
        rows.append(("active constraints", ", ".join(active) or "none", "text"))
        if self.binding:
            rows.append(("binding", ", ".join(self.binding), "text"))
        return display.html_table(
            "Compliance design (k, b, ω)", self.status, self.message, rows, self.ok
        )

    def plot(self) -> matplotlib.figure.Figure:
        """The predicted periodic orbit at the design (:meth:`PeriodicResult.plot`, a new
        Figure); ``ValueError`` with the status and message when there is no design."""
        if self.predicted is None or not self.predicted.ok:
            raise ValueError(f"no design to plot: {self.status}: {self.message}")
        fig: matplotlib.figure.Figure = self.predicted.plot()
        return fig

    def to_dict(self) -> dict[str, Any]:
        """The result as JSON types (docs/json.md, ``optimise``): status, message, design,
        predicted (``models.periodic.periodic_json``), binding, reachable, constraints
        and predicted_rms_ripple [N] (None unless optimal)."""
        return {
            "status": self.status.value,
            "message": self.message,
            "design": dict(self.design),
            "predicted": None if self.predicted is None else periodic_json(self.predicted),
            "binding": list(self.binding),
            "reachable": self.reachable,
            "constraints": [asdict(c) for c in self.constraints],
            "predicted_rms_ripple": self.predicted.rms_ripple if self.ok else None,
        }
