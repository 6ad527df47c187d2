"""One firmware on the Protocol 2.0 layout: the same overload, heat and supply dynamics as on
1.0 (test_servo_dynamics.py), with the 2.0 torque cap (Goal PWM), Present Current and the 2.0
shutdown (Torque Enable off, Hardware Error Status latched, alert bit until REBOOT). Seen
through the real dynamixel_sdk (Protocol 2.0) over the in-process virtual port."""

from __future__ import annotations

import math

from dynamixel_sdk import COMM_SUCCESS, PacketHandler
from pushing_joint import PushingJoint

from hal.control_table import control_table
from hal.virtual import VirtualBus, VirtualServo
from hal.virtual.port import VirtualPortHandler

BAUD = 1_000_000
MODEL = "XM430-W350"
T = control_table(MODEL)
CURRENT_LIMIT, TORQUE_ENABLE, GOAL_PWM, GOAL_POSITION = 38, 64, 100, 116
HARDWARE_ERROR, PRESENT_CURRENT, PRESENT_TEMPERATURE = 70, 126, 146
ALERT, OVERHEAT, OVERLOAD = 0x80, 0x04, 0x20
CURRENT_AT_STALL = T["current_limit"].initial  # the roles' convention: 1193 units = 100 % load

ph = PacketHandler(2.0)


def pushing_servo(reaches_goal: bool = False) -> tuple[VirtualServo, VirtualPortHandler]:
    """An XM430-W350 on a PushingJoint, torque on and heading for tick 3000."""
    servo = VirtualServo(MODEL, servo_id=1, baudrate=BAUD, joint=PushingJoint(reaches_goal))
    port = VirtualPortHandler(VirtualBus([servo]))
    assert port.openPort() and port.setBaudRate(BAUD)
    assert ph.write4ByteTxRx(port, 1, GOAL_POSITION, 3000) == (COMM_SUCCESS, 0)
    assert ph.write1ByteTxRx(port, 1, TORQUE_ENABLE, 1) == (COMM_SUCCESS, 0)
    return servo, port


def signed16(value: int) -> int:
    return value - 0x10000 if value & 0x8000 else value


def test_a_blocked_joint_shows_current_at_the_cap_then_overloads_and_shuts_down() -> None:
    _, port = pushing_servo()
    port.bus.wait(0.9)
    current, result, error = ph.read2ByteTxRx(port, 1, PRESENT_CURRENT)
    assert (signed16(current), result, error) == (-CURRENT_AT_STALL, COMM_SUCCESS, 0)
    port.bus.wait(0.2)  # stalled for more than the overload time, 1 s
    assert ph.read1ByteTxRx(port, 1, TORQUE_ENABLE) == (0, COMM_SUCCESS, ALERT)
    assert ph.read1ByteTxRx(port, 1, HARDWARE_ERROR) == (OVERLOAD, COMM_SUCCESS, ALERT)
    port.bus.wait(5.0)  # latched: the alert stays in every status packet
    assert ph.read2ByteTxRx(port, 1, PRESENT_CURRENT) == (0, COMM_SUCCESS, ALERT)
    assert ph.reboot(port, 1) == (COMM_SUCCESS, ALERT)
    assert ph.read1ByteTxRx(port, 1, HARDWARE_ERROR) == (0, COMM_SUCCESS, 0)


def test_a_lower_goal_pwm_lowers_the_torque_cap() -> None:
    _, port = pushing_servo()
    assert ph.write2ByteTxRx(port, 1, GOAL_PWM, 885 // 2) == (COMM_SUCCESS, 0)
    port.bus.wait(0.5)
    current, _, error = ph.read2ByteTxRx(port, 1, PRESENT_CURRENT)
    assert error == 0 and signed16(current) == round(-CURRENT_AT_STALL * (885 // 2) / 885)


def test_sustained_load_heats_the_servo_until_it_overheats_and_shuts_down() -> None:
    servo, port = pushing_servo(reaches_goal=True)
    port.bus.wait(60.0)
    temperature, _, error = ph.read1ByteTxRx(port, 1, PRESENT_TEMPERATURE)
    assert (temperature, error) == (round(30 + 100 * (1 - math.exp(-60 / 180))), 0)
    port.bus.wait(70.0)  # above the 80 degC limit after ~125 s
    assert ph.read1ByteTxRx(port, 1, HARDWARE_ERROR) == (OVERHEAT, COMM_SUCCESS, ALERT)
    assert servo.register_value("torque_enable") == 0  # the default Shutdown mask (52)
    port.bus.wait(60.0)  # limp, it cools; the latch holds until a reboot
    assert ph.read1ByteTxRx(port, 1, HARDWARE_ERROR) == (OVERHEAT, COMM_SUCCESS, ALERT)
    assert ph.reboot(port, 1)[0] == COMM_SUCCESS
    assert ph.write1ByteTxRx(port, 1, TORQUE_ENABLE, 1) == (COMM_SUCCESS, 0)


def test_current_limit_caps_the_torque_too() -> None:
    _, port = pushing_servo()
    assert ph.write1ByteTxRx(port, 1, TORQUE_ENABLE, 0) == (COMM_SUCCESS, 0)
    assert ph.write2ByteTxRx(port, 1, CURRENT_LIMIT, CURRENT_AT_STALL // 4) == (COMM_SUCCESS, 0)
    assert ph.write1ByteTxRx(port, 1, TORQUE_ENABLE, 1) == (COMM_SUCCESS, 0)
    port.bus.wait(0.5)
    current, _, error = ph.read2ByteTxRx(port, 1, PRESENT_CURRENT)
    assert error == 0 and signed16(current) == -(CURRENT_AT_STALL // 4)
