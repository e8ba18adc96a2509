"""Designing a planar case (docs/model.md §12, "Designing a planar case"): the 1-D
reduction, the planar verification of the design, ``optimise`` and ``report``."""

from __future__ import annotations

import json
import math
from dataclasses import replace
from pathlib import Path

import pytest
from planar_cases import ME, R, one_d, planar

from centripush.design.cli import main
from centripush.design.input.json_keys import PLANAR_COMMAND_KEYS
from centripush.design.input.planar_case import bundled_planar_case, load_any_case
from centripush.models.parameters import ParameterError, Requirements
from centripush.models.planar import PlanarCase
from centripush.models.planar.reduction import one_d_case, planar_at_design
from centripush.problems.planar_verification import PlanarVerificationStatus, verify_planar
from centripush.problems.verification import verify_design

DESIGN_CASE = bundled_planar_case("paper-robot-planar-design")


def _flat(data: dict, prefix: str = "") -> list[str]:
    keys = []
    for k, v in data.items():
        keys.append(prefix + k)
        if isinstance(v, dict) and k in ("planar_verification", "support_loads"):
            keys += _flat(v, prefix + k + ".")
    return keys


# -- the reduction (closed forms) --------------------------------------------------------
def test_symmetric_case_reduces_to_the_one_d_case() -> None:
    # the 1-D case of tests/planar_cases.py, built by hand: same M_t, F0, μ, k, b, ω
    red, ref = one_d_case(planar()), one_d()
    assert red.total_mass == pytest.approx(ref.total_mass, rel=1e-15)
    assert red.actuator.unbalance == pytest.approx(ref.actuator.unbalance, rel=1e-15)
    assert red.actuator.speed == ref.actuator.speed and red.actuator.phase == 0.0
    assert red.platform.friction == ref.platform.friction
    assert (red.manipulator.stiffness, red.manipulator.damping) == (1e3, 0.1)
    g = red.platform.geometry
    assert g is not None  # motors 2 mm high: the supports projected on the needle axis
    assert (g.support_front, g.support_rear, g.motor_height) == (0.02, -0.015, 0.002)


def test_phases_combine_into_one_sinusoid() -> None:
    # two equal motors Δ apart: |Z| = 2 m r cos(Δ/2) at the mean phase Δ/2
    case = planar()
    delta = 1.0
    motors = (case.motors[0], replace(case.motors[1], phase=delta))
    red = one_d_case(replace(case, motors=motors))
    assert red.actuator.unbalance == pytest.approx(2 * ME * R * math.cos(delta / 2), rel=1e-12)
    assert red.actuator.phase == pytest.approx(delta / 2, rel=1e-12)
    # a negative speed with the forward reversed pushes the same way: θ0 enters as −θ0
    flipped = replace(case.motors[1], speed=-900.0, forward=(-1.0, 0.0), phase=-delta)
    red2 = one_d_case(replace(case, motors=(case.motors[0], flipped)))
    assert red2.actuator.unbalance == pytest.approx(red.actuator.unbalance, rel=1e-12)
    assert red2.actuator.phase == pytest.approx(delta / 2, rel=1e-12)


def test_motors_that_do_not_reduce_are_named() -> None:
    case = planar()
    turned = replace(case.motors[1], forward=(0.9, 0.1))
    with pytest.raises(ParameterError) as err:
        one_d_case(replace(case, motors=(case.motors[0], turned)))
    assert err.value.key == "actuator.motor[1].forward"
    with pytest.raises(ParameterError) as err:
        one_d_case(planar(left=900.0, right=950.0))
    assert err.value.key == "actuator.motor[1].speed"


def test_design_is_put_back_in_every_motors_sense() -> None:
    at = planar_at_design(planar(left=900.0, right=-900.0), 250.0, 0.02, 1000.0)
    assert [m.speed for m in at.motors] == [1000.0, -1000.0]
    assert (at.needle.stiffness, at.needle.damping) == (250.0, 0.02)


def test_case_file_with_motors_that_do_not_reduce_is_an_input_error(tmp_path: Path) -> None:
    text = DESIGN_CASE.read_text(encoding="utf-8").replace(
        "forward = [1.0, 0.0]             # ASSUMED", "forward = [0.0, 1.0]"
    )
    bad = tmp_path / "bad.toml"
    bad.write_text(text, encoding="utf-8")
    assert main(["optimise", str(bad), "--json"]) == 2


# -- the planar verification -------------------------------------------------------------
@pytest.mark.slow
def test_symmetric_ground_height_push_equals_the_one_d_verification() -> None:
    # motors and needle at ground height, needle on the centre line: the planar push is
    # the 1-D one (the reduction), the 1-D hybrid simulation its independent reference
    case = planar(motor_z=0.0, tip=(0.02, 0.0, 0.0))
    case = replace(case, requirements=Requirements(mean_force=0.02))
    design = {"stiffness": 1e3, "damping": 0.1, "speed": 900.0}
    pv = verify_planar(case, design)
    ver = verify_design(one_d_case(case), design, movable=False)
    m, s = pv.result.metrics, ver.static.steady
    assert pv.status == PlanarVerificationStatus.OK
    assert m is not None and s is not None and m.mean_force is not None
    # within the planar stepper's error at its default step (about 4e-3 relative on the
    # free velocity, models/planar/result.py) of the event-driven 1-D run; measured
    # -0.08 %, -0.04 % and -0.21 % (mean force, ripple, τ)
    assert m.mean_force == pytest.approx(s.mean_force, rel=2e-3)
    assert m.ripple == pytest.approx(s.ripple, rel=2e-3)
    assert ver.static.time_constant is not None and m.time_constant is not None
    assert m.time_constant == pytest.approx(ver.static.time_constant, rel=4e-3)
    assert abs(m.yaw_drift or 0.0) < 1e-12 and abs(m.tip_slide or 0.0) < 1e-12


@pytest.mark.slow
def test_a_tip_that_slides_off_a_narrow_face_is_not_verified() -> None:
    case = load_any_case(DESIGN_CASE)
    assert isinstance(case, PlanarCase)
    narrow = replace(case, face_width=2e-9)  # far below the slide of the offset push
    design = {"stiffness": 1e3, "damping": 0.1, "speed": 900.0}
    pv = verify_planar(narrow, design)
    assert pv.status == PlanarVerificationStatus.OFF_FACE and not pv.ok
    assert pv.slide_extent > narrow.face_half_width


# -- optimise and report on the bundled design case --------------------------------------
@pytest.fixture(scope="module")
def optimised(tmp_path_factory: pytest.TempPathFactory) -> dict:
    import contextlib
    import io

    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        code = main(["optimise", str(DESIGN_CASE), "--json"])
    data = json.loads(buf.getvalue())
    data["_exit"] = code
    return data


@pytest.mark.slow
def test_optimise_verifies_the_off_centre_design_on_the_planar_model(optimised: dict) -> None:
    case = load_any_case(DESIGN_CASE)
    assert isinstance(case, PlanarCase)
    assert optimised["status"] == "optimal"
    pv = optimised["planar_verification"]
    assert pv is not None and pv["status"] == "ok"
    assert optimised["verified_ok"] is True and optimised["_exit"] == 0
    # the planar push delivers the 1-D prediction's mean force within 3 %
    predicted = optimised["predicted"]["mean_force"]
    assert pv["mean_force"] == pytest.approx(predicted, rel=0.03)
    # the needle force −F_c d on the platform at the tip has the moment
    # M_z = (tip × (−d)) F_c about the CM: the heading drifts with its sign
    tx, ty = case.needle.tip[0], case.needle.tip[1]
    dx, dy = case.needle.direction
    moment = tx * (-dy) - ty * (-dx)
    assert moment > 0  # the bundled tip is 5 mm to the left
    assert math.copysign(1.0, pv["yaw_drift"]) == math.copysign(1.0, moment)
    assert all(v > 0 for v in pv["support_loads"].values())
    assert pv["tipping"] is False


@pytest.mark.slow
def test_optimise_prints_the_documented_planar_keys(optimised: dict) -> None:
    # the top-level keys (a 1-D case's, of the reduction) and every planar_verification key
    documented = [
        k
        for k, _, _ in PLANAR_COMMAND_KEYS["optimise"]
        if "." not in k or k.startswith("planar_verification.")
    ]
    printed = [k for k in _flat(optimised) if k != "_exit"]
    assert sorted(printed) == sorted(documented)
