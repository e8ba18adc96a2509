"""The case keys identify can fit: their physical ranges, display kinds and checks
(docs/model.md §1 symbols, §11)."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from centripush.models.parameters import Case

__all__ = [
    "DEFAULT_FIT",
    "FIT_KEYS",
    "RANGE_FACTOR",
    "FitKey",
    "case_value",
    "check_keys",
    "display_kind",
]


#: the display kind (models.display.UNITS) of a fitted key's SI unit
_KIND_OF_UNIT = {"N/m": "stiffness", "N·s/m": "damping", "kg": "mass", "m": "length"}


def display_kind(key: str) -> str:
    """The kind of quantity (``models.display.UNITS``) a fitted key is shown in."""
    return _KIND_OF_UNIT.get(FIT_KEYS[key].unit, "ratio") if key in FIT_KEYS else "ratio"


#: the keys fitted when none are named (docs/model.md §11)
DEFAULT_FIT = ("platform.friction", "manipulator.stiffness")


@dataclass(frozen=True)
class FitKey:
    """A case key that can be fitted: its physical range and its scale floor."""

    unit: str
    low: float | None = None  # absolute lower bound (None: start value / RANGE_FACTOR)
    high: float | None = None  # absolute upper bound (None: start value · RANGE_FACTOR)
    floor: float = 0.0  # scale of the variable when the start value is 0


#: fittable keys and their physical ranges (docs/model.md §1 symbols); positive keys
#: without an absolute range may move a factor RANGE_FACTOR either way from the case value
FIT_KEYS: dict[str, FitKey] = {
    "platform.friction": FitKey("–", low=1e-3, high=2.0),
    "platform.friction_static": FitKey("–", low=1e-3, high=2.0),
    "manipulator.stiffness": FitKey("N/m"),
    "manipulator.damping": FitKey("N·s/m", low=0.0, floor=1e-3),
    "platform.mass": FitKey("kg"),
    "actuator.eccentric_mass": FitKey("kg"),
    "actuator.eccentricity": FitKey("m"),
}
RANGE_FACTOR = 10.0


def case_value(case: Case, key: str) -> float:
    """The value of the dotted case ``key`` in ``case`` (``platform.friction_static``: μ_s,
    the kinetic friction where the case gives none)."""
    table, _, name = key.partition(".")
    if key == "platform.friction_static":
        return float(case.platform.mu_s)
    return float(getattr(getattr(case, table), name))


def check_keys(case: Case, fit: Sequence[str] | str) -> tuple[str, ...]:
    """The ``fit`` keys (a sequence, or one string separated by commas) as a tuple; raises
    ``ValueError`` ("fit: ...") for none, an unknown key, a repeat, or b under a loss factor."""
    keys = tuple(k.strip() for k in fit.split(",")) if isinstance(fit, str) else tuple(fit)
    if not keys:
        raise ValueError("fit: name at least one case key")
    for key in keys:
        if key not in FIT_KEYS:
            raise ValueError(f"fit: {key!r} cannot be fitted (choose from {', '.join(FIT_KEYS)})")
    if len(set(keys)) != len(keys):
        raise ValueError(f"fit: a key is named twice in {', '.join(keys)}")
    if "manipulator.damping" in keys and case.manipulator.damping_model == "loss_factor":
        raise ValueError(
            'fit: manipulator.damping follows the loss factor (damping_model = "loss_factor")'
        )
    return keys
