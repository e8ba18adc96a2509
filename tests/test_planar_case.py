"""Planar case files: parsing and validation (docs/model.md §12; design/input/planar_case.py)."""

from __future__ import annotations

import copy
import tomllib
from pathlib import Path
from typing import Any

import pytest

from centripush.design.input.case import CaseError, case_from_dict, load_case
from centripush.design.input.planar_case import (
    bundled_planar_case,
    load_any_case,
    planar_case_from_dict,
)
from centripush.models.planar import PlanarCase

BUNDLED = bundled_planar_case("paper-robot-planar")


def _data() -> dict[str, Any]:
    return tomllib.loads(BUNDLED.read_text(encoding="utf-8"))


def test_bundled_planar_case_loads() -> None:
    case = load_any_case(BUNDLED)
    assert isinstance(case, PlanarCase)
    assert case.name == "paper-robot-planar"
    assert case.push and len(case.motors) == 2
    # SI at the boundary: the file's 0.21e-3 kg per motor
    assert case.total_mass == pytest.approx(0.1 + 2 * 0.21e-3, rel=1e-15)
    assert case.platform.yaw_inertia == 3.1e-5


def test_one_d_loader_refuses_a_planar_case_in_one_line() -> None:
    with pytest.raises(CaseError) as err:
        load_case(BUNDLED)
    assert "\n" not in str(err.value)
    assert str(BUNDLED) in str(err.value) and "platform.supports" in str(err.value)


def test_one_d_cases_still_load_through_load_any_case() -> None:
    from centripush.design.input.case import bundled_case

    case = load_any_case(bundled_case("paper-platform"))
    assert not isinstance(case, PlanarCase)


def _set(data: dict[str, Any], dotted: str, value: Any) -> dict[str, Any]:
    d = copy.deepcopy(data)
    parts = dotted.split(".")
    t: Any = d
    for p in parts[:-1]:
        t = t[int(p)] if p.isdigit() else t[p]
    if value is None:
        del t[parts[-1]]
    else:
        t[parts[-1]] = value
    return d


@pytest.mark.parametrize(
    ("dotted", "value", "key", "reason"),
    [
        ("platform.supports.c", [-0.06, 0.04], "platform.supports", "collinear"),
        ("platform.supports.a", [-0.03, 0.0], "platform.supports", "not inside"),
        ("platform.supports.b", [0.1, 0.2, 0.3], "platform.supports.b", "2 numbers"),
        ("platform.supports.c", None, "platform.supports.c", "missing"),
        ("platform.yaw_inertia", -1.0, "platform.yaw_inertia", "> 0"),
        ("platform.com_height", None, "platform.com_height", "missing"),
        ("actuator.motor.0.speed", 0.0, "actuator.motor[0].speed", "non-zero"),
        ("actuator.motor.1.position", [0.0, float("nan"), 0.0], "actuator.motor[1].position",
         "finite"),
        ("actuator.motor.1.position", [0.0, 0.01], "actuator.motor[1].position", "3 numbers"),
        ("actuator.motor.0.forward", [0.0, 0.0], "actuator.motor[0].forward", "non-zero"),
        ("actuator.motor.0.spin", 1.0, "actuator.motor[0].spin", "unknown key"),
        ("actuator.motor.0.eccentricity", None, "actuator.motor[0].eccentricity", "missing"),
        ("actuator.speed", 900.0, "actuator.speed", "not used"),
        ("manipulator.tip", None, "manipulator.tip", "missing"),
        ("manipulator.tip_friction", -0.1, "manipulator.tip_friction", ">= 0"),
        ("manipulator.direction", [1.0, "x"], "manipulator.direction", "numbers"),
        ("base", {"material": "Al 6061-T6"}, "base", "not used"),
        # [requirements] and [bounds] of a design case: the 1-D tables' keys and checks
        ("requirements", {"mean_force": 0.05, "foo": 1.0}, "requirements.foo", "unknown key"),
        ("requirements", {"mean_force": -1.0}, "requirements.mean_force", "> 0"),
        ("object.face_width", 0.0, "object.face_width", "> 0"),
        # the input bounds of a 1-D case hold for the planar case (docs/case-file.md)
        ("platform.friction", 1e7, "platform.friction", "<= 1e+06"),
        ("platform.friction", 0.0, "platform.friction", "frictionless"),
        ("platform.friction", 1e-12, "platform.friction", ">= 1e-09"),
        ("platform.friction_static", 1e7, "platform.friction_static", "<= 1e+06"),
        ("manipulator.damping", 1e12, "manipulator.damping", "<= 1e+06"),
        ("manipulator.tip_friction", 1e7, "manipulator.tip_friction", "<= 1e+06"),
    ],
)  # fmt: skip
def test_every_error_is_one_line_naming_file_and_key(
    dotted: str, value: Any, key: str, reason: str
) -> None:
    data = _set(_data(), dotted, value)
    with pytest.raises(CaseError) as err:
        planar_case_from_dict(data, "my.toml")
    msg = str(err.value)
    assert "\n" not in msg
    assert msg.startswith(f"my.toml: {key}: "), msg
    assert reason in msg


def test_a_design_case_needs_motors_that_reduce_to_one_d() -> None:
    # with [requirements] the case is designed on its 1-D reduction (models.planar.reduction)
    design = tomllib.loads(
        bundled_planar_case("paper-robot-planar-design").read_text(encoding="utf-8")
    )
    assert isinstance(planar_case_from_dict(design, "d.toml"), PlanarCase)
    data = _set(design, "actuator.motor.1.forward", [0.0, 1.0])
    with pytest.raises(CaseError) as err:
        planar_case_from_dict(data, "d.toml")
    assert str(err.value).startswith("d.toml: actuator.motor[1].forward: ")
    assert "needle axis" in str(err.value)
    # the 1-D checks of requirements against bounds, on the reduction
    with pytest.raises(CaseError) as err:
        planar_case_from_dict(_set(design, "bounds.speed", [950.0, 1000.0]), "d.toml")
    assert str(err.value).startswith("d.toml: bounds.speed: ") and "outside" in str(err.value)
    # without [requirements] (simulate, limits) any motors are fine
    assert isinstance(planar_case_from_dict(_set(_data(), "actuator.motor.1.forward",
                                                 [0.0, 1.0]), "s.toml"), PlanarCase)  # fmt: skip


def test_without_object_the_platform_moves_freely(tmp_path: Path) -> None:
    data = _data()
    del data["object"]
    case = planar_case_from_dict(data, "free.toml")
    assert not case.push


def test_case_from_dict_names_the_planar_tables() -> None:
    with pytest.raises(CaseError, match="planar case"):
        case_from_dict(_data(), "x.toml")
