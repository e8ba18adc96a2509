"""Case files: TOML → :class:`~centripush.models.parameters.Case`, errors naming file and key.

:data:`SCHEMA` lists every key of a case file with its type, unit and meaning; the
reference ``docs/case-file.md`` is generated from it (``python -m centripush.design.docs``)
with the defaults of :mod:`centripush.models.parameters`.  Every mistake is reported as
a :class:`CaseError` whose message is ``FILE: KEY: REASON`` on one line.  Besides the
tables, a case file may give ``name`` (top level, str): the case's name in reports
(default: the file's stem).
"""

from __future__ import annotations

from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any

from centripush.design.input.files import DESIGN_FOLDER, CaseError, number, read_toml, shown
from centripush.design.input.uncertainty import EXCLUDED_KEYS, UNCERTAIN_TABLES, attach_uncertainty
from centripush.models.materials import MATERIALS
from centripush.models.parameters import (
    MAX_SIMULATED_PERIODS,
    Actuator,
    Base,
    Bounds,
    Case,
    G,
    Manipulator,
    ParameterError,
    Platform,
    PushedObject,
    Requirements,
    Scenario,
    SupportGeometry,
    check_below_liftoff,
    check_duration,
)
from centripush.models.platform import blocking_force, liftoff_speed

__all__ = [
    "BOUNDARY_RULES",
    "REQUIRED_TABLES",
    "SCHEMA",
    "TABLE_CLASSES",
    "TOP_LEVEL_KEYS",
    "CaseError",
    "Spec",
    "bundled_case",
    "case_from_dict",
    "check_physics",
    "is_planar",
    "load_case",
    "table_defaults",
    "uncertain_keys",
]


@dataclass(frozen=True)
class Spec:
    """One key of the case file: its type, unit and meaning (``docs/case-file.md``).

    ``kind`` is "float" | "int" | "bool" | "str" | "interval" (a two-element array
    [low, high]); ``choices`` the allowed words of a "str" key; ``unit`` the SI unit
    ("–" for pure numbers, with a note where the number is relative); ``doc`` what the
    key means; ``unset`` what an optional key that is left out (None) means.  Defaults
    are those of the :mod:`centripush.models.parameters` dataclasses.
    """

    kind: str
    required: bool = False
    choices: tuple[str, ...] = ()
    unit: str = "–"
    doc: str = ""
    unset: str = "none"


def _f(unit: str, doc: str, unset: str = "none") -> Spec:
    return Spec("float", unit=unit, doc=doc, unset=unset)


def _req(unit: str, doc: str) -> Spec:
    return Spec("float", required=True, unit=unit, doc=doc)


def _iv(unit: str, doc: str) -> Spec:
    return Spec("interval", unit=unit, doc=doc)


_MATERIALS = tuple(MATERIALS)

SCHEMA: dict[str, dict[str, Spec]] = {
    "platform": {
        "mass": _req("kg", "M, the platform body without the eccentric masses"),
        "friction": _req("–", "μ, kinetic Coulomb coefficient platform–surface"),
        "friction_static": _f("–", "μ_s, static coefficient (>= friction)", "= platform.friction"),
    },
    "platform.geometry": {
        "support_front": _req("m", "x of the front support line from the centre of mass (> 0)"),
        "support_rear": _req("m", "x of the rear support line from the centre of mass (< 0)"),
        "motor_height": _req("m", "height of the motor axes above the ground"),
        "com_height": _req("m", "height of the centre of mass above the ground"),
        "motor_offset": _f("m", "x of the motor axes relative to the centre of mass"),
        "needle_height": _f(
            "m",
            "height of the needle's line of action above the ground (the tipping check "
            "takes the contact force there; 0: no tilting moment)",
        ),
    },
    "actuator": {
        "motors": Spec("int", required=True, doc="n, synchronised vibration motors (in phase)"),
        "eccentric_mass": _req("kg", "m_e, eccentric mass of one motor"),
        "eccentricity": _req("m", "r, eccentricity of one motor"),
        "speed": _req("rad/s", "ω, actuation speed (the optimiser's start with bounds.speed)"),
        "phase": _f(
            "rad",
            "θ0, phase at t = 0: θ = ω t + θ0 (only the start of a simulated push depends on "
            "it: the periodic orbit does not, the simulated τ of the verification slightly); "
            "beyond ±2π taken modulo 2π",
        ),
    },
    "manipulator": {
        "stiffness": _req("N/m", "k, manipulator spring (Kelvin–Voigt)"),
        "damping": _req("N·s/m", "b, manipulator damper (replaced by η k / ω with loss_factor)"),
        "natural_length": _f(
            "m", "l0, natural length (the paper's Eq. 5 only)", "not given (needed only for Eq. 5)"
        ),
        "damping_model": Spec(
            "str",
            choices=("viscous", "loss_factor"),
            doc='"viscous": b as given; "loss_factor": b = η k / ω',
        ),
        "loss_factor": _f(
            "–", 'η, with damping_model = "loss_factor"', "not used (viscous damping)"
        ),
    },
    "object": {
        "mass": _req("kg", "m_o, object mass (the tip mass counted in it during contact)"),
        "friction": _req("–", "μ_o, Coulomb coefficient object–surface"),
        "fixed": Spec("bool", doc="the object never moves (a wall or a force sensor)"),
    },
    "scenario": {
        "gap": _f("m", "initial distance tip–object (0: touching at t = 0)"),
        "duration": _f(
            "s",
            f"simulated time, at most {MAX_SIMULATED_PERIODS} periods 2π/ω (about 70 s at "
            "900 rad/s; "
            "`simulate --duration` too); unset: until the push is steady (docs/model.md §3)",
            "chosen by the simulator",
        ),
        "object_start_velocity": _f("m/s", "initial velocity of the object"),
    },
    "requirements": {
        "mean_force": _f("N", "target steady mean force F̄ of the design"),
        "mean_force_tolerance": _f("– (relative)", "allowed relative deviation from mean_force"),
        "time_constant_max": _f("s", "τ_max, largest allowed time constant τ"),
        "liftoff_margin": _f("– (fraction of ω_lift)", "ω <= liftoff_margin · ω_lift"),
        "detachment": Spec(
            "str",
            choices=("force", "geometric"),
            doc="the non-detachment notion the design must meet (docs/model.md §3)",
        ),
        "force_margin": _f("N", 'min F_c >= force_margin (detachment = "force")'),
        "onset_margin": _f(
            "– (factor on the motion-onset speed)", "ω >= onset_margin · motion-onset speed"
        ),
        "objective": Spec(
            "str",
            choices=("ripple", "rms_ripple"),
            unit="– (the ripple the optimiser minimises)",
            doc='peak-to-peak ripple, or "rms_ripple": sqrt((1/T) ∫ (F_c − F̄)² dt)',
        ),
        # robust design (docs/model.md §10), used with [uncertainty]
        "robust": Spec(
            "str",
            choices=("retune", "fixed"),
            doc='with [uncertainty]: "retune" (ω per scenario) or "fixed" (one ω)',
            unset='"retune" with [uncertainty]',
        ),
        "robust_points": Spec("int", doc="scenarios the robust design must satisfy, at most"),
        "yield_draws": Spec("int", doc="Monte Carlo draws of the robust design's yield"),
    },
    "bounds": {
        "stiffness": _iv("N/m", "[low, high] of the design's k"),
        "damping": _iv("N·s/m", "[low, high] of the design's b"),
        "speed": _iv("rad/s", "[low, high] of the design's ω"),
        "base_length": _iv("m", "[low, high] of the base length L (base sizing)"),
        "base_width": _iv("m", "[low, high] of the base width w (base sizing)"),
        "base_thickness": _iv("m", "[low, high] of the sheet gauges t considered (base sizing)"),
        "needle_length": _iv("m", "[low, high] of the needle lengths tried (base sizing)"),
    },
    "base": {
        "material": Spec("str", choices=_MATERIALS, doc="material of the cantilever sheet"),
        "length": _f("m", "L, free length of the sheet", "to be chosen (base sizing)"),
        "width": _f("m", "w, width of the sheet", "to be chosen (base sizing)"),
        "thickness": _f("m", "t, thickness (gauge) of the sheet", "to be chosen (base sizing)"),
        "needle_material": Spec("str", choices=_MATERIALS, doc="material of the needle"),
        "needle_diameter": _f("m", "body diameter of the needle"),
        "needle_length": _f("m", "length of the needle"),
        "safety_factor": _f("–", "root bending stress <= fatigue limit / safety_factor"),
        "frequency_factor": _f("–", "first bending frequency >= frequency_factor · ω"),
        "buckling_factor": _f("–", "needle buckling load >= buckling_factor · peak force"),
    },
}
REQUIRED_TABLES = ("platform", "actuator", "manipulator", "object")

#: the dataclass that holds each table's values
TABLE_CLASSES: dict[str, type] = {
    "platform": Platform,
    "platform.geometry": SupportGeometry,
    "actuator": Actuator,
    "manipulator": Manipulator,
    "object": PushedObject,
    "scenario": Scenario,
    "requirements": Requirements,
    "bounds": Bounds,
    "base": Base,
}


def table_defaults(table: str) -> dict[str, object]:
    """The default of every key of ``table`` that has one (``dataclasses.MISSING`` if not)."""
    return {f.name: f.default for f in fields(TABLE_CLASSES[table])}


TOP_LEVEL_KEYS = {"name", "uncertainty"}  # [uncertainty]: design.input.uncertainty

#: how the input boundary treats extreme inputs (``docs/case-file.md``): (input,
#: decision, why); "rejected" is one ``FILE: KEY: REASON`` line and exit 2
BOUNDARY_RULES: tuple[tuple[str, str, str], ...] = (
    (
        "a file that is not UTF-8 text, holds NUL bytes, exceeds 1 MB or is not TOML",
        "rejected, key `(file)` or `(syntax)`",
        "nothing to read",
    ),
    (
        "a whole number too large for a float (a `mass` of 400 digits)",
        "rejected, the key",
        "no float holds it",
    ),
    (
        "a value echoed in an error (a 100,000-character string)",
        "shortened to 60 characters and its length",
        "the error stays one readable line",
    ),
    (
        "values whose products leave the float range: M_t, n m_e r, F0 = n m_e r ω², "
        "T = 2π/ω, ω_lift (`speed = 1.79e308`, `eccentric_mass = 5e-324`)",
        "rejected, the key that makes the product overflow or underflow",
        "every model divides by or multiplies these",
    ),
    (
        f"`scenario.duration` (or `simulate --duration`) beyond {MAX_SIMULATED_PERIODS} "
        "periods of the "
        "(fastest) motor (1e4 s)",
        "rejected, the key (`--duration` for the option)",
        "a recorded run's memory grows with its periods: at the bound it stays well under "
        "2 GB; an adaptive run stops there too",
    ),
    (
        "a boolean where a number goes (`mass = true`), in a file or from Python",
        "rejected, the key",
        "true is not 1 kg; numpy integers and floats are numbers",
    ),
    (
        "`actuator.phase` (or a planar motor's) beyond ±2π (1e300)",
        "answered, the phase taken modulo 2π (exactly)",
        "ω t + θ0 would lose every digit of ω t",
    ),
    (
        "`platform.friction`, `friction_static` or `object.friction` > 1e6",
        "rejected",
        "real coefficients are below ~2; beyond, μ² and μ M_t g leave the float range",
    ),
    (
        "`platform.friction = 0`",
        "rejected",
        "a frictionless platform never sticks: no model of docs/model.md applies",
    ),
    (
        "`platform.friction` below 1e-9 (1e-300)",
        "rejected",
        "ω_slip ≈ sqrt(μ) ω_lift: the motion-onset search would simulate periods of ages",
    ),
    (
        "a tiny `platform.friction` (1e-9)",
        "answered: `limits` as usual; `periodic` status `failed` (no orbit, exit 1); "
        "`optimise` `infeasible` (exit 1) after a bounded search",
        "the platform hardly sticks, the periodic model finds no orbit",
    ),
    (
        "`friction_static` so large (1e6) that ω_slip equals ω_lift to rounding",
        "answered: `motion_onset_speed` null, `free_velocity` 0, `periodic` `below_onset`",
        "the platform never slides below lift-off",
    ),
    (
        "`actuator.speed` at or past lift-off (1300, 1e12 rad/s on the paper platform)",
        "rejected, `actuator.speed`",
        "the platform leaves the ground each cycle; a blocking force there means nothing",
    ),
    (
        "`actuator.speed` below the slip onset (1e-9 rad/s) or the motion onset",
        "answered: `free_velocity` 0 (exact, no simulation below ω_slip), blocking force "
        "0, `periodic` `below_onset` (exit 1)",
        "a valid question with a plain answer",
    ),
    (
        "`manipulator.stiffness` so soft that the largest mean force at the case speed "
        "(F_b, or μ_o m_o g for a movable object) compresses it past `natural_length`",
        "rejected, `manipulator.stiffness` (only with `natural_length`)",
        "a compression longer than the needle is not a push",
    ),
    (
        "`manipulator.damping` (or the high end of `bounds.damping`) above 1e6 N·s/m",
        "rejected",
        "a rigid link, not a damper; the periodic orbit search does not end (b = 1e12)",
    ),
    (
        "a `[base]` dimension (or the high end of its `[bounds]`) above 1 m",
        "rejected, the key",
        "a part of a microrobot's manipulator; `base.width = 1.79e308` divided by zero in "
        "the base-sizing diagnosis",
    ),
    (
        "`actuator.motors` outside [1, 1000]",
        "rejected",
        "no platform carries more; larger counts only overflow products",
    ),
    (
        "a `loss_factor` that makes b = η k / ω non-finite",
        "rejected, `manipulator.loss_factor`",
        "the key the user wrote",
    ),
    (
        "`optimise` without `requirements.mean_force`",
        "rejected, `requirements.mean_force`",
        "the design is for a mean force",
    ),
    (
        "a `[base]` that cannot be sized (`safety_factor = 1e30`)",
        "answered: `optimise` status `no_base`, exit 1, the reason in `message`",
        "k, b, ω without a buildable base is not a design",
    ),
)

#: the only whole-number key, ``actuator.motors``, lies in [1, MAX_MOTORS]
MAX_MOTORS = 1000


def check_value(path: str | Path, key: str, spec: Spec, value: Any) -> Any:
    """Type-check one value; returns it converted (ints to float, arrays to tuples)."""

    if spec.kind == "float":
        return number(CaseError, path, key, value, "value")
    if spec.kind == "int":
        if isinstance(value, bool) or not isinstance(value, int):
            raise CaseError(path, key, f"must be a whole number, got {shown(value)}")
        if not 1 <= value <= MAX_MOTORS:
            raise CaseError(path, key, f"must lie in [1, {MAX_MOTORS}], got {shown(value)}")
        return value
    if spec.kind == "bool":
        if not isinstance(value, bool):
            raise CaseError(path, key, f"must be true or false, got {shown(value)}")
        return value
    if spec.kind == "str":
        if not isinstance(value, str):
            raise CaseError(path, key, f"must be a string, got {shown(value)}")
        if spec.choices and value not in spec.choices:
            raise CaseError(
                path, key, f"must be one of {', '.join(spec.choices)}; got {shown(value)}"
            )
        return value
    if spec.kind == "interval":
        if not isinstance(value, list) or len(value) != 2:
            raise CaseError(
                path, key, f"must be a two-element array [low, high], got {shown(value)}"
            )
        lo = number(CaseError, path, key, value[0], "low")
        hi = number(CaseError, path, key, value[1], "high")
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
        out[key] = check_value(path, f"{name}.{key}", schema[key], value)
    for key, spec in schema.items():
        if present and spec.required and key not in out:
            raise CaseError(path, f"{name}.{key}", "missing required key")
    return out


def is_planar(data: dict[str, Any]) -> bool:
    """Does the parsed TOML ask for the planar model (docs/model.md §12,
    :mod:`centripush.design.input.planar_case`)?"""
    platform, actuator = data.get("platform"), data.get("actuator")
    return (isinstance(platform, dict) and "supports" in platform) or (
        isinstance(actuator, dict) and "motor" in actuator
    )


def uncertain_keys() -> tuple[str, ...]:
    """Every dotted case key that ``[uncertainty]`` accepts (:mod:`.uncertainty`)."""
    return tuple(
        f"{table}.{key}"
        for table in UNCERTAIN_TABLES
        for key, spec in SCHEMA[table].items()
        if spec.kind == "float" and f"{table}.{key}" not in EXCLUDED_KEYS
    )


def case_from_dict(
    data: dict[str, Any], path: str | Path = "<case>", *, any_speed: bool = False
) -> Case:
    """Build and validate a :class:`Case` from the parsed TOML ``data``.

    ``any_speed``: accept any ``actuator.speed``, past lift-off too (the checks of the
    case speed in :func:`check_physics` and against ``requirements.liftoff_margin`` are
    left out): the ``limits`` command answers the window at any speed (docs/model.md §8).
    """
    if is_planar(data):
        raise CaseError(
            path,
            "platform.supports",
            "a planar case: only simulate, limits, optimise and report take it",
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
        raise CaseError(path, "name", f"must be a string, got {shown(name)}")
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
    try:
        check_physics(case, any_speed=any_speed)
    except ParameterError as exc:
        raise CaseError(path, exc.key, exc.reason) from None
    _check_requirements_against_bounds(case, path, any_speed=any_speed)
    return attach_uncertainty(case, data.get("uncertainty"), path, uncertain_keys())


def check_physics(case: Case, *, any_speed: bool = False) -> None:
    """The physical validity of a case's derived quantities (``docs/case-file.md``).

    Raises :class:`ParameterError` naming the key to change when the case lies where
    the models do not apply (the finiteness of M_t, n m_e r, F0 and T is checked by
    :class:`Case` itself, a frictionless platform by
    :class:`~centripush.models.parameters.Platform`):

    - ``actuator.speed`` at or past the lift-off speed ω_lift = sqrt(M_t g / (n m_e r)):
      the platform leaves the ground in every cycle and no model of docs/model.md holds
      (the optimiser's starting point must be valid too; ``bounds.speed`` may reach
      past lift-off, the design's ω is held below ``liftoff_margin`` · ω_lift);
    - ``manipulator.stiffness`` (with ``natural_length``) so small that the largest
      mean force the platform can deliver at its speed (the blocking force F_b, or
      μ_o m_o g for a movable object if smaller) compresses the needle by more than
      its natural length: F̄/k >= l0.

    Speeds below the slip or motion onset are valid: the commands answer them with
    a status (``below_onset``, ``no_motion``) or zero velocities and forces; so is a
    ``friction_static`` so large that the window [ω_slip, ω_lift) is narrower than
    rounding (the motion onset is then "never", ``null``).  ``any_speed`` accepts a
    speed at or past lift-off (and then leaves out the needle's compression at the
    blocking force of that speed): ``limits`` answers any speed.
    """
    if case.scenario.duration is not None:  # bounded work (the simulators check it too)
        check_duration("scenario.duration", case.scenario.duration, case.period)
    mt, ub = case.total_mass, case.actuator.unbalance
    lift = float(liftoff_speed(mt, ub))
    speed = case.actuator.speed
    if any_speed and speed >= lift:
        return  # the needle's force at a speed past lift-off has no meaning either
    check_below_liftoff("actuator.speed", speed, lift)
    l0 = case.manipulator.natural_length
    if l0 is not None:
        fmax = float(blocking_force(mt, ub, speed, case.platform.mu_s))
        if not case.object.fixed:
            fmax = min(fmax, case.object.friction * case.object.mass * G)
        k = case.manipulator.stiffness
        if fmax / k >= l0:
            raise ParameterError(
                "manipulator.stiffness",
                f"{k:.6g} N/m is too soft: the largest mean force at this speed "
                f"({fmax:.6g} N) would compress the needle by {fmax / k:.6g} m, more than "
                f"its natural length {l0:.6g} m",
            )


def _check_requirements_against_bounds(
    case: Case, path: str | Path, *, any_speed: bool = False
) -> None:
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
    fixed_speed = bounds.speed is None and not any_speed
    if fixed_speed and case.actuator.speed > upper and req.mean_force is not None:
        raise CaseError(
            path,
            "actuator.speed",
            f"{case.actuator.speed} rad/s exceeds requirements.liftoff_margin x lift-off speed "
            f"= {upper:.1f} rad/s and is not free to change (no bounds.speed)",
        )


def load_case(path: str | Path, *, any_speed: bool = False) -> Case:
    """Read and validate the case file ``path``; raises :class:`CaseError`.
    ``any_speed``: as :func:`case_from_dict`."""
    return case_from_dict(read_toml(path, CaseError), path, any_speed=any_speed)


def bundled_case(name: str) -> Path:
    """Path of a case shipped in ``design/cases`` (``"paper-platform"``)."""
    return DESIGN_FOLDER / "cases" / f"{name}.toml"
