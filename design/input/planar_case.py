"""Planar case files (docs/model.md §12): TOML → :class:`models.planar.PlanarCase`.

A case with both a ``[platform.supports]`` table and ``[[actuator.motor]]`` tables uses
the planar model.  Schema (SI units; "req." = required):

- ``[platform]``: ``mass`` (req.), ``friction`` (req.), ``friction_static``,
  ``yaw_inertia`` (req., kg m²), ``com_height`` (req., m);
- ``[platform.supports]``: ``a``, ``b``, ``c`` (req., body-frame [x, y], m);
- ``[[actuator.motor]]`` (one or more): ``position`` (req., [x, y, z] m), ``forward``
  ([x, y], default [1, 0]), ``speed`` (req., rad/s, signed, non-zero), ``phase`` (rad, 0),
  ``eccentric_mass`` (req., kg), ``eccentricity`` (req., m); ``[actuator]`` holds
  nothing else;
- ``[manipulator]``: ``stiffness``, ``damping`` (req.), ``tip`` (req., [x, y, z] m),
  ``direction`` ([x, y], default [1, 0]), ``tip_friction`` (0), ``natural_length``
  (accepted, not used by the planar model);
- ``[object]`` (optional: without it the platform moves freely, with it the needle
  pushes a static plane face): ``mass``, ``friction``, ``fixed`` as in §7 (the planar
  face is always static);
- ``[scenario]``: ``gap`` (m, 0), ``duration`` (s); ``name`` at the top level.

- ``[requirements]``, ``[bounds]``: as in a 1-D case (§7), for ``optimise`` and
  ``report``, which design the case's 1-D reduction
  (:func:`models.planar.reduction.one_d_case`) and verify the design on the planar
  model; with ``[requirements]`` the motors must reduce (equal |speeds|, every force
  along the needle), checked here.  ``[object]`` adds ``face_width`` (m): the width of
  the face the needle pushes, for the verification's "the tip slid off the face".

``[base]`` and ``[uncertainty]`` are not used by the planar model yet and are errors.
Every mistake is a :class:`~centripush.design.input.case.CaseError`, one line
``FILE: KEY: REASON``.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

from centripush.design.input.case import (
    CaseError,
    Spec,
    _check_requirements_against_bounds,
    _table,
    case_from_dict,
    check_value,
    is_planar,
)
from centripush.design.input.files import DESIGN_FOLDER, read_toml
from centripush.models.parameters import (
    MAX_SIMULATED_PERIODS,
    Bounds,
    Case,
    ParameterError,
    PushedObject,
    Requirements,
    Scenario,
)
from centripush.models.planar.case import (
    MIN_YAW_INERTIA_RATIO,
    Motor,
    Needle,
    PlanarCase,
    PlanarPlatform,
)
from centripush.models.planar.reduction import one_d_case

__all__ = [
    "REFERENCE",
    "bundled_planar_case",
    "is_planar",
    "load_any_case",
    "planar_case_from_dict",
    "planar_schema",
]

F, FR = Spec("float"), Spec("float", required=True)
V2, V3 = "vec2", "vec3"

PLATFORM = {
    "mass": FR,
    "friction": FR,
    "friction_static": F,
    "yaw_inertia": FR,
    "com_height": FR,
}
SUPPORTS = ("a", "b", "c")
MOTOR: dict[str, tuple[str | Spec, bool]] = {
    "position": (V3, True),
    "forward": (V2, False),
    "speed": (FR, True),
    "phase": (F, False),
    "eccentric_mass": (FR, True),
    "eccentricity": (FR, True),
}
MANIPULATOR: dict[str, tuple[str | Spec, bool]] = {
    "stiffness": (FR, True),
    "damping": (FR, True),
    "tip": (V3, True),
    "direction": (V2, False),
    "tip_friction": (F, False),
    "natural_length": (F, False),
}
OBJECT = {"mass": FR, "friction": FR, "fixed": Spec("bool"), "face_width": F}
SCENARIO = {"gap": F, "duration": F}
TABLES = ("platform", "actuator", "manipulator", "object", "scenario", "requirements", "bounds")
UNSUPPORTED = ("base", "uncertainty")


#: unit, default and meaning of every planar key, table by table (docs/case-file.md,
#: "Planar cases"; :func:`planar_schema` names the keys the parser accepts, and the
#: reference generator fails when the two differ)
REFERENCE: dict[str, dict[str, tuple[str, str, str]]] = {
    "platform": {
        "mass": ("kg", "required", "M, the platform body without the eccentric masses"),
        "friction": ("–", "required", "μ, kinetic Coulomb coefficient at each support"),
        "friction_static": ("–", "= platform.friction", "μ_s, static coefficient (>= μ)"),
        "yaw_inertia": ("kg m²", "required", "I_z about the vertical axis through the CM, "
                        "the whole platform's (rotors included); at least "
                        f"{MIN_YAW_INERTIA_RATIO:g} M_t d², d the largest distance between "
                        "two supports (a uniform plate spanning them: about M_t d²/6)"),
        "com_height": ("m", "required", "height of the CM above the ground: where the "
                       "d'Alembert force −M_t a of its acceleration tilts the platform "
                       "(support loads)"),
    },
    "platform.supports": {
        name: ("m", "required", f"body-frame [x, y] of support `{name}` (the three not "
               "collinear, the CM inside their triangle)")
        for name in SUPPORTS
    },
    "actuator.motor": {
        "position": ("m", "required", "body-frame [x, y, z] of the rotor centre"),
        "forward": ("–", "[1, 0]", "body-frame horizontal direction of the motor's force "
                    "at θ = π/2 (normalised)"),
        "speed": ("rad/s", "required", "ω_j, non-zero; negative: the opposite sense; the "
                  "fastest below the lift-off speed (the motors' vertical forces, speeds "
                  "scaled together, reaching M_t g), as `actuator.speed` of a 1-D case"),
        "phase": ("rad", "0", "θ0_j: θ_j = ω_j t + θ0_j; beyond ±2π taken modulo 2π"),
        "eccentric_mass": ("kg", "required", "m_j, the motor's eccentric mass"),
        "eccentricity": ("m", "required", "r_j, the motor's eccentricity"),
    },
    "manipulator": {
        "stiffness": ("N/m", "required", "k of the needle's Kelvin–Voigt contact"),
        "damping": ("N·s/m", "required", "b of the contact"),
        "tip": ("m", "required", "body-frame [x, y, z] of the needle tip"),
        "direction": ("–", "[1, 0]", "body-frame horizontal axis of the needle (normalised); "
                      "the object's face is normal to it at t = 0"),
        "tip_friction": ("–", "0", "Coulomb coefficient of the tip sliding along the face"),
        "natural_length": ("m", "unused", "accepted for 1-D case files, not used"),
    },
    "object": {
        "mass": ("kg", "required", "as in `[object]` of a 1-D case (the face is static)"),
        "friction": ("–", "required", "as in `[object]` of a 1-D case"),
        "fixed": ("–", "false", "as in `[object]` of a 1-D case (the face is static anyway)"),
        "face_width": ("m", "the support spread", "width of the face along the face, "
                       "centred on the tip's first contact point: a design's planar push "
                       "whose tip slides more than half of it from there slid off the face "
                       "(not verified); default the largest distance between two supports, "
                       "a face as wide as the robot"),
    },
    "scenario": {
        "gap": ("m", "0", "distance of the face in front of the tip at t = 0"),
        "duration": ("s", "adaptive", "run length, at most "
                     f"{MAX_SIMULATED_PERIODS} periods of the fastest motor; default: settle "
                     "(0.5 s free, 1.5 s push) plus the steady window, doubled until the "
                     "window means settle (one run when the speeds beat slower than 20 s)"),
    },
}  # fmt: skip


def planar_schema() -> dict[str, tuple[str, ...]]:
    """The keys the planar parser accepts, table by table (``[[actuator.motor]]`` is
    ``actuator.motor``; ``[object]`` optional, ``[scenario]`` optional)."""
    return {
        "platform": tuple(PLATFORM),
        "platform.supports": SUPPORTS,
        "actuator.motor": tuple(MOTOR),
        "manipulator": tuple(MANIPULATOR),
        "object": tuple(OBJECT),
        "scenario": tuple(SCENARIO),
    }


def _vector(path: str | Path, key: str, value: Any, n: int) -> tuple[float, ...]:
    if not isinstance(value, list) or len(value) != n:
        raise CaseError(path, key, f"must be an array of {n} numbers, got {value!r}")
    out = []
    for v in value:
        if isinstance(v, bool) or not isinstance(v, int | float):
            raise CaseError(path, key, f"components must be numbers, got {v!r}")
        if not math.isfinite(v):
            raise CaseError(path, key, f"components must be finite, got {v!r}")
        out.append(float(v))
    return tuple(out)


def _keys(
    path: str | Path,
    prefix: str,
    table: Any,
    schema: dict[str, tuple[str | Spec, bool]],
) -> dict[str, Any]:
    if not isinstance(table, dict):
        raise CaseError(path, prefix, "must be a table")
    out: dict[str, Any] = {}
    for key, value in table.items():
        if key not in schema:
            known = ", ".join(sorted(schema))
            raise CaseError(path, f"{prefix}.{key}", f"unknown key (known keys: {known})")
        kind = schema[key][0]
        if kind == V2:
            out[key] = _vector(path, f"{prefix}.{key}", value, 2)
        elif kind == V3:
            out[key] = _vector(path, f"{prefix}.{key}", value, 3)
        else:
            assert isinstance(kind, Spec)
            out[key] = check_value(path, f"{prefix}.{key}", kind, value)
    for key, (_, required) in schema.items():
        if required and key not in out:
            raise CaseError(path, f"{prefix}.{key}", "missing required key")
    return out


def _specs(schema: dict[str, Spec]) -> dict[str, tuple[str | Spec, bool]]:
    return {k: (s, s.required) for k, s in schema.items()}


def planar_case_from_dict(data: dict[str, Any], path: str | Path = "<case>") -> PlanarCase:
    """Build and validate a :class:`PlanarCase` from parsed TOML ``data``."""
    for key, value in data.items():
        if key == "name":
            continue
        if key in UNSUPPORTED:
            raise CaseError(path, key, "not used by the planar model (docs/model.md §12) yet")
        if key not in TABLES:
            raise CaseError(path, key, f"unknown table (known: {', '.join(TABLES)})")
        if not isinstance(value, dict):
            raise CaseError(path, key, "must be a table, e.g. [" + key + "]")
    for name in ("platform", "actuator", "manipulator"):
        if name not in data:
            raise CaseError(path, name, "missing required table")
    name = data.get("name", Path(str(path)).stem)
    if not isinstance(name, str):
        raise CaseError(path, "name", f"must be a string, got {name!r}")
    plat_raw = dict(data["platform"])
    supports_raw = plat_raw.pop("supports", None)
    if supports_raw is None:
        raise CaseError(path, "platform.supports", "missing required table (planar case)")
    if plat_raw.get("geometry") is not None:
        raise CaseError(path, "platform.geometry", "not used with [platform.supports]")
    plat = _keys(path, "platform", plat_raw, _specs(PLATFORM))
    sup = _keys(path, "platform.supports", supports_raw, {s: (V2, True) for s in SUPPORTS})
    act = dict(data["actuator"])
    motors_raw = act.pop("motor", None)
    for key in act:
        raise CaseError(path, f"actuator.{key}", "not used with [[actuator.motor]] tables")
    if not isinstance(motors_raw, list) or not motors_raw:
        raise CaseError(path, "actuator.motor", "needs at least one [[actuator.motor]] table")
    try:
        motors = []
        for j, raw in enumerate(motors_raw):
            key = f"actuator.motor[{j}]"
            m = _keys(path, key, raw, MOTOR)
            motors.append(Motor(**m, key=key))
        man = _keys(path, "manipulator", data["manipulator"], MANIPULATOR)
        man.pop("natural_length", None)
        needle = Needle(**man)
        platform = PlanarPlatform(**plat, supports=(sup["a"], sup["b"], sup["c"]))
        obj = None
        face_width = None
        if "object" in data:
            obj_keys = _keys(path, "object", data["object"], _specs(OBJECT))
            face_width = obj_keys.pop("face_width", None)
            obj = PushedObject(**obj_keys)
        scen = Scenario(**_keys(path, "scenario", data.get("scenario", {}), _specs(SCENARIO)))
        # [requirements] and [bounds]: the 1-D tables' keys and checks (design.input.case)
        requirements = Requirements(**_table(path, data, "requirements"))
        bounds = Bounds(**_table(path, data, "bounds"))
        case = PlanarCase(
            platform=platform,
            motors=tuple(motors),
            needle=needle,
            scenario=scen,
            object=obj,
            push=obj is not None,
            name=name,
            requirements=requirements,
            bounds=bounds,
            face_width=face_width,
        )
        case.check_below_liftoff()  # as check_physics does for a 1-D case's speed
        reduced = one_d_case(case) if "requirements" in data else None
    except ParameterError as exc:
        raise CaseError(path, exc.key, exc.reason) from None
    if reduced is not None:  # a design case: its 1-D reduction's requirements and bounds
        _check_requirements_against_bounds(reduced, path)
    return case


def load_any_case(path: str | Path, *, any_speed: bool = False) -> Case | PlanarCase:
    """Read a case file: a planar case (§12) when it has the planar tables, else §7's.

    The file is read through the one input boundary (:func:`design.input.files.read_toml`:
    size, encoding, TOML syntax, huge integers), as every case and study file is.
    ``any_speed``: a §7 case at any speed (:func:`~centripush.design.input.case.case_from_dict`).
    """
    data = read_toml(path, CaseError)
    if is_planar(data):
        return planar_case_from_dict(data, path)
    return case_from_dict(data, path, any_speed=any_speed)


def bundled_planar_case(name: str) -> Path:
    """Path of a planar case shipped in ``design/cases/planar`` (``"paper-robot-planar"``)."""
    return DESIGN_FOLDER / "cases" / "planar" / f"{name}.toml"
