"""``limits`` answers the window at any case speed (docs/model.md §8).

The window (slip onset, motion onset, lift-off) is a property of the platform: past
lift-off it is still given, the values at the case speed (blocking force, max load mass,
free velocity) are null with status ``past_liftoff`` (exit 0); below the motion onset the
status is ``no_motion``.  The Python result's status is its JSON's.
"""

from __future__ import annotations

import json
import math
import re
from collections.abc import Callable
from pathlib import Path

import pytest

import centripush as cp
from centripush.design.cli import main
from centripush.design.input.planar_case import bundled_planar_case
from centripush.models.limits import LimitsStatus
from centripush.models.parameters import Case, replace_dotted

CORPUS = Path(__file__).parent / "corpus"
WINDOW = ("slip_onset_speed", "motion_onset_speed", "liftoff_speed")
AT_SPEED = ("blocking_force", "max_load_mass", "free_velocity")

RunCli = Callable[..., tuple[int, str, str]]


def _at_speed(path: Path, tmp_path: Path, speed: float) -> Path:
    out = tmp_path / f"at-{speed:g}.toml"
    out.write_text(re.sub(r"(?m)^speed = .*$", f"speed = {speed}", path.read_text()))
    return out


@pytest.fixture(scope="module")
def nominal(paper_platform: Case) -> dict[str, float]:
    return cp.limits(paper_platform).to_dict()


def test_past_liftoff_gives_the_window_and_nulls_the_values_at_the_speed(
    run_cli: RunCli, paper_platform_path: Path, tmp_path: Path, nominal: dict[str, float]
) -> None:
    code, out, err = run_cli("limits", _at_speed(paper_platform_path, tmp_path, 1300.0), "--json")
    assert code == 0 and err == ""
    data = json.loads(out)
    assert data["status"] == "past_liftoff"
    for key in WINDOW:  # the window of the platform, the same as at 900 rad/s
        assert data[key] == pytest.approx(nominal[key], rel=1e-9)
    assert data["liftoff_speed"] == pytest.approx(1151.15, abs=0.01)
    assert all(data[key] is None for key in AT_SPEED)
    assert "at or above lift-off" in data["message"] and "do not apply" in data["message"]
    # the text output too, exit 0
    code, out, _ = run_cli("limits", _at_speed(paper_platform_path, tmp_path, 1300.0))
    assert code == 0 and "past_liftoff" in out and "n/a" in out


def test_below_the_motion_onset_is_no_motion(
    run_cli: RunCli, paper_platform_path: Path, tmp_path: Path, nominal: dict[str, float]
) -> None:
    code, out, _ = run_cli("limits", _at_speed(paper_platform_path, tmp_path, 600.0), "--json")
    data = json.loads(out)
    assert code == 0 and data["status"] == "no_motion"
    assert "below the motion onset (830.3 rad/s)" in data["message"]
    assert data["free_velocity"] == 0.0 and data["blocking_force"] == 0.0
    for key in WINDOW:
        assert data[key] == pytest.approx(nominal[key], rel=1e-9)
    # between slip onset (701.5) and motion onset (830.3): it slips, but does not advance
    code, out, _ = run_cli("limits", _at_speed(paper_platform_path, tmp_path, 800.0), "--json")
    assert json.loads(out)["status"] == "no_motion"


def test_huge_static_friction_is_no_motion(run_cli: RunCli) -> None:
    code, out, _ = run_cli("limits", CORPUS / "friction-static-1e6.toml", "--json")
    data = json.loads(out)
    assert code == 0 and data["status"] == "no_motion"
    assert data["motion_onset_speed"] is None
    assert "does not move at any speed below lift-off" in data["message"]


@pytest.mark.parametrize(
    ("speed", "word"),
    [(900.0, "ok"), (600.0, "no_motion"), (1300.0, "past_liftoff")],
)
def test_python_status_is_the_json_status(paper_platform: Case, speed: float, word: str) -> None:
    lim = cp.limits(replace_dotted(paper_platform, {"actuator.speed": speed}))
    assert lim.status == word == lim.to_dict()["status"]
    assert lim.status is LimitsStatus(word) and lim.ok == (word == "ok")
    if word == "past_liftoff":
        assert math.isnan(lim.blocking_force) and math.isnan(lim.max_load_mass)
        assert "blocking force" in repr(lim) or "OperatingLimits(past_liftoff" in repr(lim)


@pytest.mark.parametrize(
    ("speed", "word"), [(800.0, "no_motion"), (900.0, "ok"), (1400.0, "tipping")]
)
def test_planar_limits_answer_the_tipping_speeds_at_any_speed(speed: float, word: str) -> None:
    # the bundled planar robot: 800 rad/s slips but does not advance (1-D onset 830.3
    # rad/s), 1400 rad/s is past its tipping speed (1139.9 rad/s)
    from dataclasses import replace

    from centripush.design.cli.planar import planar_limits_json
    from centripush.design.input.planar_case import bundled_planar_case, load_any_case
    from centripush.models.planar import PlanarCase, PlanarLimitsStatus

    case = load_any_case(bundled_planar_case("paper-robot-planar"))
    assert isinstance(case, PlanarCase)
    case = replace(case, motors=tuple(replace(m, speed=speed) for m in case.motors))
    data = planar_limits_json(case)
    assert data["status"] == word and PlanarLimitsStatus(word).ok == (word == "ok")
    assert data["tipping_speed"] == pytest.approx(1139.92, abs=0.01)
    if word == "no_motion":
        # the time stepping's error, against 0.21 mm/s at 900 rad/s
        assert data["free_velocity"] is not None and abs(data["free_velocity"]) < 1e-7
        assert "does not move" in data["message"]
    if word == "tipping":
        assert data["free_velocity"] is None and "tips" in data["message"]


@pytest.mark.slow
def test_planar_limits_of_a_fast_platform_is_answered(tmp_path: Path) -> None:
    # review: with a tiny unbalance the held tipping speed is 1.6e7 rad/s; the sliding
    # search ran 0.2 s at that speed, past the simulated-time cap, and exited 3
    text = bundled_planar_case("paper-robot-planar").read_text()
    path = tmp_path / "fast.toml"
    path.write_text(re.sub(r"eccentric_mass = \S+", "eccentric_mass = 1e-12", text))
    assert main(["limits", str(path), "--json"]) == 0


def test_past_the_tipping_speed_is_tipping_with_the_held_values_null(paper_platform: Case) -> None:
    """With [platform.geometry] the tipping speed of the held platform has the closed form
    of MODEL.md §2: with the motors at (x_m, h_m) and W = M_t g the rear support unloads at
    F0 = x_f W / sqrt((x_f − x_m)² + h_m²), i.e. ω_tip = sqrt(F0 / (n m_e r)).  Between it
    and lift-off the status is ``tipping``; the blocking force and max load mass are null."""
    from dataclasses import replace

    from centripush.models.parameters import G, SupportGeometry

    geometry = SupportGeometry(
        support_front=0.010, support_rear=-0.030, motor_height=0.012, com_height=0.004
    )
    case = replace(paper_platform, platform=replace(paper_platform.platform, geometry=geometry))
    w, ub = case.total_mass * G, case.actuator.unbalance
    rear = 0.010 * w / math.hypot(0.010 - 0.0, 0.012)
    front = 0.030 * w / math.hypot(0.0 + 0.030, 0.012)
    expected = math.sqrt(min(rear, front) / ub)
    assert expected < cp.limits(case).liftoff_speed  # the support unloads before lift-off
    below = cp.limits(replace_dotted(case, {"actuator.speed": 0.98 * expected}))
    assert below.tipping_speed == pytest.approx(expected, rel=1e-12)
    assert below.status is not LimitsStatus.TIPPING and math.isfinite(below.blocking_force)
    past = cp.limits(replace_dotted(case, {"actuator.speed": 1.01 * expected}))
    data = past.to_dict()
    assert data["status"] == "tipping" and not past.ok
    assert past.tipping_speed == pytest.approx(expected, rel=1e-12)
    assert f"{expected:.1f} rad/s" in data["message"]
    assert math.isnan(data["blocking_force"]) and math.isnan(data["max_load_mass"])
    assert math.isfinite(data["free_velocity"])
    assert "tipping speed" in data["message"]
