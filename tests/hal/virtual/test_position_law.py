"""The firmware's position loop as a duty: BAM's MX law, the caps, the shaped goal, I and D."""

from __future__ import annotations

import pytest

from hal.motor_model import motor_model
from hal.virtual.joint_model import DriveCommand
from hal.virtual.position_law import PositionLoop

LAW = motor_model("MX-64").firmware
STALL = 8.0  # N*m, the duty cap's scale
NO_LOAD = 7.0  # rad/s


def _drive(
    goal: float,
    *,
    p: int = 32,
    i: int = 0,
    d: int = 0,
    speed: float = NO_LOAD,
    torque: float = STALL,
    enabled: bool = True,
) -> DriveCommand:
    return DriveCommand(enabled, goal, speed, torque, p, i, d)


def _loop() -> PositionLoop:
    return PositionLoop(LAW, STALL, NO_LOAD)


def _duty(drive: DriveCommand, angle: float = 0.0, velocity: float = 0.0) -> float:
    return _loop().duty(drive, angle, velocity, 0.004)


def test_duty_is_bams_p_law_clipped_at_the_firmwares_maximum() -> None:
    assert _duty(_drive(0.1)) == pytest.approx(0.158 * 32 * 0.1)
    assert _duty(_drive(-0.05, p=8)) == pytest.approx(-0.158 * 8 * 0.05)
    assert _duty(_drive(1.0)) == pytest.approx(0.9625)  # full duty past 0.19 rad at P 32
    assert _duty(_drive(-1.0)) == pytest.approx(-0.9625)


def test_torque_limit_caps_the_duty_as_a_fraction_of_its_maximum() -> None:
    assert _duty(_drive(1.0, torque=STALL / 2)) == pytest.approx(0.9625 / 2)


@pytest.mark.parametrize(
    "drive", [_drive(1.0, enabled=False), _drive(1.0, torque=0.0), _drive(1.0, p=0)]
)
def test_a_loop_that_does_not_drive_gives_no_duty(drive: DriveCommand) -> None:
    loop = _loop()
    assert loop.duty(drive, 0.3, 0.0, 0.004) == 0.0
    assert (loop.setpoint, loop.integral) == (0.3, 0.0)


def test_a_speed_cap_below_no_load_moves_the_setpoint_at_that_speed() -> None:
    drive = _drive(1.0, speed=2.0)
    loop = _loop()
    for _ in range(10):
        loop.duty(drive, 0.0, 0.0, 0.01)
    assert loop.setpoint == pytest.approx(0.2)  # 2 rad/s for 0.1 s, from the shaft at 0
    for _ in range(100):
        loop.duty(drive, 0.0, 0.0, 0.01)
    assert loop.setpoint == 1.0  # arrived, and stays
    unshaped = _loop()
    unshaped.duty(_drive(1.0, speed=NO_LOAD), 0.0, 0.0, 0.01)
    assert unshaped.setpoint == 1.0  # no cap: the goal at once


def test_integral_accumulates_and_derivative_brakes() -> None:
    loop, drive = _loop(), _drive(0.01, p=8, i=10)
    for _ in range(100):
        duty = loop.duty(drive, 0.0, 0.0, 0.01)
    assert loop.integral == pytest.approx(0.01)  # 0.01 rad for 1 s
    assert duty == pytest.approx(0.158 * (8 * 0.01 + 10 * 1000 / 2048 * 8 * 0.01))
    braked = _duty(_drive(0.0, d=100), velocity=1.0)
    assert braked == pytest.approx(-0.158 * 100 * 4 / 1000 * 8 * 1.0)
