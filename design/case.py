"""Case files: TOML → :class:`models.parameters.Case`, with errors that name file and key.

The schema below is the one of MODEL.md §7.  Every mistake is reported as a
:class:`CaseError` whose message is ``FILE: KEY: REASON`` on one line.  Keys beyond
MODEL.md §7 (documented here, with their defaults in ``models.parameters``):

- ``requirements.force_margin`` (N, 0): min F_c >= margin for force non-detachment;
- ``requirements.onset_margin`` (–, 1.02): ω >= margin · motion-onset speed;
- ``requirements.objective`` ("ripple"): what the optimiser minimises, the peak-to-peak
  ripple or ``"rms_ripple"``, sqrt((1/T) ∫ (F_c − F̄)² dt) over the steady period;
- ``manipulator.loss_factor`` (–): η, with ``damping_model = "loss_factor"``;
- ``[platform.geometry]``: ``support_front``, ``support_rear``, ``motor_height``,
  ``com_height`` (m), ``motor_offset`` (m, 0) for the tipping check;
- ``[base]``: ``material``, ``length``, ``width``, ``thickness``, ``needle_material``,
  ``needle_diameter``, ``needle_length``, ``safety_factor``, ``frequency_factor``,
  ``buckling_factor``;
- ``[bounds]``: also ``base_length``, ``base_width``, ``base_thickness``, ``needle_length``;
- ``name`` (top level, str): the case's name in reports (default: the file's stem).
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from centripush.design.materials import MATERIALS
from centripush.models.parameters import (
    Actuator,
    Base,
    Bounds,
    Case,
    Manipulator,
    ParameterError,
    Platform,
    PushedObject,
    Requirements,
    Scenario,
    SupportGeometry,
)
from centripush.models.platform import liftoff_speed


class CaseError(ValueError):
    """A case (or study) file that cannot be used: ``FILE: KEY: REASON``."""

    def __init__(self, path: str | Path, key: str, reason: str) -> None:
        super().__init__(f"{path}: {key}: {reason}")
        self.path = str(path)
        self.key = key
        self.reason = reason


@dataclass(frozen=True)
class Spec:
    """The expected type of one key: float, int, bool, str, interval or an enum."""

    kind: str  # "float" | "int" | "bool" | "str" | "interval"
    required: bool = False
    choices: tuple[str, ...] = ()


F, FR = Spec("float"), Spec("float", required=True)
IV = Spec("interval")

SCHEMA: dict[str, dict[str, Spec]] = {
    "platform": {"mass": FR, "friction": FR, "friction_static": F},
    "platform.geometry": {
        "support_front": FR,
        "support_rear": FR,
        "motor_height": FR,
        "com_height": FR,
        "motor_offset": F,
    },
    "actuator": {
        "motors": Spec("int", required=True),
        "eccentric_mass": FR,
        "eccentricity": FR,
        "speed": FR,
        "phase": F,
    },
    "manipulator": {
        "stiffness": FR,
        "damping": FR,
        "natural_length": F,
        "damping_model": Spec("str", choices=("viscous", "loss_factor")),
        "loss_factor": F,
    },
    "object": {"mass": FR, "friction": FR, "fixed": Spec("bool")},
    "scenario": {"gap": F, "duration": F, "object_start_velocity": F},
    "requirements": {
        "mean_force": F,
        "mean_force_tolerance": F,
        "time_constant_max": F,
        "liftoff_margin": F,
        "detachment": Spec("str", choices=("force", "geometric")),
        "force_margin": F,
        "onset_margin": F,
        "objective": Spec("str", choices=("ripple", "rms_ripple")),
    },
    "bounds": {
        "stiffness": IV,
        "damping": IV,
        "speed": IV,
        "base_length": IV,
        "base_width": IV,
        "base_thickness": IV,
        "needle_length": IV,
    },
    "base": {
        "material": Spec("str", choices=tuple(MATERIALS)),
        "length": F,
        "width": F,
        "thickness": F,
        "needle_material": Spec("str", choices=tuple(MATERIALS)),
        "needle_diameter": F,
        "needle_length": F,
        "safety_factor": F,
        "frequency_factor": F,
        "buckling_factor": F,
    },
}
REQUIRED_TABLES = ("platform", "actuator", "manipulator", "object")
TOP_LEVEL_KEYS = {"name"}


def _check_value(path: str | Path, key: str, spec: Spec, value: Any) -> Any:
    """Type-check one value; returns it converted (ints to float, arrays to tuples)."""

    def number(v: Any, what: str) -> float:
        if isinstance(v, bool) or not isinstance(v, int | float):
            raise CaseError(path, key, f"{what} must be a number, got {type(v).__name__} {v!r}")
        if not math.isfinite(v):
            raise CaseError(path, key, f"{what} must be finite, got {v!r}")
        return float(v)

    if spec.kind == "float":
        return number(value, "value")
    if spec.kind == "int":
        if isinstance(value, bool) or not isinstance(value, int):
            raise CaseError(path, key, f"must be a whole number, got {value!r}")
        return value
    if spec.kind == "bool":
        if not isinstance(value, bool):
            raise CaseError(path, key, f"must be true or false, got {value!r}")
        return value
    if spec.kind == "str":
        if not isinstance(value, str):
            raise CaseError(path, key, f"must be a string, got {value!r}")
        if spec.choices and value not in spec.choices:
            raise CaseError(path, key, f"must be one of {', '.join(spec.choices)}; got {value!r}")
        return value
    if spec.kind == "interval":
        if not isinstance(value, list) or len(value) != 2:
            raise CaseError(path, key, f"must be a two-element array [low, high], got {value!r}")
        lo, hi = number(value[0], "low"), number(value[1], "high")
        if lo > hi:
            raise CaseError(path, key, f"low > high ({lo} > {hi})")
        return (lo, hi)
    raise AssertionError(spec.kind)


def _table(path: str | Path, data: dict[str, Any], name: str) -> dict[str, Any]:
    """Validate the keys of table ``name`` (dotted) and return its converted values."""
    table: Any = data
    present = True
    for part in name.split("."):
        present = present and isinstance(table, dict) and part in table
        table = table.get(part, {}) if isinstance(table, dict) else {}
    if not isinstance(table, dict):
        raise CaseError(path, name, "must be a table")
    schema = SCHEMA[name]
    subtables = {k.split(".")[-1] for k in SCHEMA if k.startswith(name + ".")}
    out: dict[str, Any] = {}
    for key, value in table.items():
        if key in subtables:
            continue
        if key not in schema:
            known = ", ".join(sorted(schema))
            raise CaseError(path, f"{name}.{key}", f"unknown key (known keys: {known})")
        out[key] = _check_value(path, f"{name}.{key}", schema[key], value)
    for key, spec in schema.items():
        if present and spec.required and key not in out:
            raise CaseError(path, f"{name}.{key}", "missing required key")
    return out


def case_from_dict(data: dict[str, Any], path: str | Path = "<case>") -> Case:
    """Build and validate a :class:`Case` from the parsed TOML ``data``."""
    from centripush.design.planar_case import is_planar  # planar cases: docs/model.md §12

    if is_planar(data):
        raise CaseError(
            path, "platform.supports", "a planar case: only simulate and limits take it"
        )
    top_tables = {k.split(".")[0] for k in SCHEMA}
    for key, value in data.items():
        if key in TOP_LEVEL_KEYS:
            continue
        if key not in top_tables:
            raise CaseError(path, key, f"unknown table (known: {', '.join(sorted(top_tables))})")
        if not isinstance(value, dict):
            raise CaseError(path, key, "must be a table, e.g. [" + key + "]")
    for name in REQUIRED_TABLES:
        if name not in data:
            raise CaseError(path, name, "missing required table")
    name = data.get("name", Path(str(path)).stem)
    if not isinstance(name, str):
        raise CaseError(path, "name", f"must be a string, got {name!r}")
    try:
        values = {t: _table(path, data, t) for t in SCHEMA}
        geometry = (
            SupportGeometry(**values["platform.geometry"])
            if "geometry" in data.get("platform", {})
            else None
        )
        case = Case(
            platform=Platform(**values["platform"], geometry=geometry),
            actuator=Actuator(**values["actuator"]),
            manipulator=Manipulator(**values["manipulator"]),
            object=PushedObject(**values["object"]),
            scenario=Scenario(**values["scenario"]),
            requirements=Requirements(**values["requirements"]),
            bounds=Bounds(**values["bounds"]),
            base=Base(**values["base"]) if "base" in data else None,
            name=name,
        )
    except ParameterError as exc:
        raise CaseError(path, exc.key, exc.reason) from None
    _check_requirements_against_bounds(case, path)
    return case


def _check_requirements_against_bounds(case: Case, path: str | Path) -> None:
    """Contradictions between requirements and bounds that no design can resolve."""
    req, bounds = case.requirements, case.bounds
    # the case's values are the optimiser's starting point: they must lie in their bounds
    # (checked here, at the file boundary: models make copies at other values freely)
    for name in ("stiffness", "damping", "speed"):
        bound = getattr(bounds, name)
        if bound is None:
            continue
        value = case.actuator.speed if name == "speed" else getattr(case.manipulator, name)
        lo, hi = bound
        if not lo <= value <= hi:
            where = "actuator.speed" if name == "speed" else f"manipulator.{name}"
            raise CaseError(
                path, f"bounds.{name}", f"the case's {where} = {value} lies outside [{lo}, {hi}]"
            )
    upper = req.liftoff_margin * float(liftoff_speed(case.total_mass, case.actuator.unbalance))
    if bounds.speed is not None and bounds.speed[0] > upper:
        raise CaseError(
            path,
            "bounds.speed",
            f"low bound {bounds.speed[0]:.1f} rad/s exceeds requirements.liftoff_margin "
            f"x lift-off speed = {upper:.1f} rad/s",
        )
    if bounds.speed is None and case.actuator.speed > upper and req.mean_force is not None:
        raise CaseError(
            path,
            "actuator.speed",
            f"{case.actuator.speed} rad/s exceeds requirements.liftoff_margin x lift-off speed "
            f"= {upper:.1f} rad/s and is not free to change (no bounds.speed)",
        )


def load_case(path: str | Path) -> Case:
    """Read and validate the case file ``path``; raises :class:`CaseError`."""
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except OSError as exc:
        raise CaseError(path, "(file)", f"cannot read: {exc.strerror or exc}") from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise CaseError(path, "(syntax)", f"not valid TOML: {exc}") from None
    return case_from_dict(data, path)


def bundled_case(name: str) -> Path:
    """Path of a case shipped in ``design/cases`` (``"paper-platform"``)."""
    return Path(__file__).parent / "cases" / f"{name}.toml"
