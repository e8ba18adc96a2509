"""Planar test cases shared by the tests/test_planar*.py files."""

from __future__ import annotations

from dataclasses import replace

from centripush.models.parameters import (
    Actuator,
    Case,
    Manipulator,
    Platform,
    PushedObject,
    Scenario,
)
from centripush.models.planar import Motor, Needle, PlanarCase, PlanarPlatform

M, ME, R, MU = 0.1, 0.21e-3, 1.77e-3, 0.4
SUPPORTS = ((0.02, 0.0), (-0.015, 0.018), (-0.015, -0.018))


def planar(
    *,
    push: bool = True,
    left: float = 900.0,
    right: float = 900.0,
    k: float = 1e3,
    b: float = 0.1,
    tip: tuple[float, float, float] = (0.02, 0.0, 0.002),
    motor_z: float = 0.002,
    tip_friction: float = 0.0,
) -> PlanarCase:
    """Two equal motors mirrored about x (speeds ``left``, ``right``), symmetric supports."""
    pl = PlanarPlatform(M, MU, 3e-5, 0.004, SUPPORTS)
    motors = (
        Motor((0.0, 0.015, motor_z), (1.0, 0.0), left, ME, R, key="actuator.motor[0]"),
        Motor((0.0, -0.015, motor_z), (1.0, 0.0), right, ME, R, key="actuator.motor[1]"),
    )
    nd = Needle(k, b, tip, tip_friction=tip_friction)
    return PlanarCase(pl, motors, nd, Scenario(), PushedObject(1e-3, MU, True), push=push)


def one_d(k: float = 1e3, b: float = 0.1, speed: float = 900.0) -> Case:
    """The 1-D case the symmetric planar case reduces to (docs/model.md §12)."""
    return Case(
        Platform(M, MU), Actuator(2, ME, R, speed), Manipulator(k, b), PushedObject(1e-3, MU, True)
    )


def mirrored(case: PlanarCase) -> PlanarCase:
    """``case`` mirrored about the body x axis (y -> -y; supports b and c swapped)."""
    a, b, c = case.platform.supports
    pl = replace(case.platform, supports=((a[0], -a[1]), (c[0], -c[1]), (b[0], -b[1])))
    motors = tuple(
        replace(m, position=(m.position[0], -m.position[1], m.position[2]),
                forward=(m.forward[0], -m.forward[1]))
        for m in case.motors
    )  # fmt: skip
    nd = case.needle
    needle = replace(nd, tip=(nd.tip[0], -nd.tip[1], nd.tip[2]),
                     direction=(nd.direction[0], -nd.direction[1]))  # fmt: skip
    return replace(case, platform=pl, motors=motors, needle=needle)
