"""The virtual servo: what one protocol has (its instructions, error bits or codes, layout), and
what is the same on any, through the bytes on the virtual bus (test_virtual_servo.py has what
both protocols share)."""

from __future__ import annotations

import math

import pytest
from virtual_servo_buses import (
    T2,
    bus_of,
    make_bus,
)
from wires import BAUD, WIRES, Status

from hal import protocol2 as p2
from hal.baud import baudrate_from_register
from hal.control_table import control_table
from hal.protocol1 import (
    BROADCAST_ID,
    BULK_READ,
    FACTORY_RESET,
    PING,
    READ,
    SYNC_WRITE,
    WRITE,
    encode_instruction,
)
from hal.virtual import KinematicJoint, KinematicWorld, VirtualBus, VirtualServo, byte_time

RANGE, ANGLE, CHECKSUM, INSTRUCTION = 0x08, 0x02, 0x10, 0x40  # Protocol 1.0 error bits
VOLTAGE, OVERHEAT, OVERLOAD = 0x01, 0x04, 0x20

# -- Protocol 1.0 only ------------------------------------------------------------------------

P1_WIRE = WIRES[1.0]


def send(
    bus: VirtualBus, servo_id: int, instruction: int, params: bytes = b"", baud: int = BAUD
) -> list[Status]:
    """Send one 1.0 instruction, let 50 ms pass; the status packets."""
    return P1_WIRE.send(bus, servo_id, instruction, params, baud)


def read(bus: VirtualBus, servo_id: int, address: int, length: int) -> tuple[int, bytes]:
    [(_, error, data)] = send(bus, servo_id, READ, bytes([address, length]))
    return error, data


def write(bus: VirtualBus, servo_id: int, address: int, data: bytes) -> int:
    return P1_WIRE.write_at(bus, servo_id, address, data)


def test_read_may_start_inside_a_register_and_span_reserved_bytes() -> None:
    bus = make_bus(1)
    assert read(bus, 1, 1, 2) == (0, bytes([310 >> 8, 41]))
    assert read(bus, 1, 44, 3) == (0, b"\x00\x00\x00")  # Registered, reserved 45, Moving


def test_write_spanning_several_registers_is_applied_whole() -> None:
    bus = make_bus(1)
    assert write(bus, 1, 24, bytes([1, 1, 0, 0, 32])) == 0
    servo = bus.servo(1)
    assert (servo.register_value("torque_enable"), servo.register_value("led")) == (1, 1)


def test_wrong_parameter_count_and_unknown_instruction_are_instruction_errors() -> None:
    bus = make_bus(1)
    assert send(bus, 1, READ, b"\x24") == [(1, INSTRUCTION, b"")]
    assert send(bus, 1, WRITE, b"\x19") == [(1, INSTRUCTION, b"")]
    assert send(bus, 1, 0x08) == [(1, INSTRUCTION, b"")]  # REBOOT is Protocol 2.0 only
    assert send(bus, 1, SYNC_WRITE, bytes([25, 1, 1, 1])) == [(1, INSTRUCTION, b"")]


def test_bulk_read_answers_in_request_order_and_a_repeated_id_once() -> None:
    bus = make_bus(1, 2, 3, overrides={"return_delay_time": 0})
    params = bytes([0, 2, 3, 0, 1, 2, 3, 1, 1, 3, 2, 3, 0])
    replies = send(bus, BROADCAST_ID, BULK_READ, params)
    assert replies == [(3, 0, (310).to_bytes(2, "little")), (2, 0, b"\x02"), (1, 0, b"\x01")]


def test_bulk_read_replies_follow_each_other_with_each_return_delay() -> None:
    bus = make_bus(1, 2, overrides={"return_delay_time": 50})
    bus.write(encode_instruction(BROADCAST_ID, BULK_READ, bytes([0, 1, 1, 3, 1, 2, 3])), BAUD)
    sent = bus.now
    arrivals = []
    while bus.pending():
        next_byte = bus.next_arrival()
        assert next_byte is not None
        bus.wait(next_byte - bus.now)
        arrivals.append((bus.now, bus.read(1)))
    reply_bytes = 7 * byte_time(BAUD)
    assert arrivals[0][0] == pytest.approx(sent + 100e-6 + byte_time(BAUD))
    assert arrivals[7][0] == pytest.approx(sent + 2 * 100e-6 + reply_bytes + byte_time(BAUD))


def test_bulk_read_chain_stops_at_a_missing_servo() -> None:
    bus = make_bus(1, 3)
    replies = send(bus, BROADCAST_ID, BULK_READ, bytes([0, 1, 1, 3, 1, 2, 3, 1, 3, 3]))
    assert [servo_id for servo_id, _, _ in replies] == [1]


def test_eeprom_lock_rejects_eeprom_writes_until_power_cycle() -> None:
    bus = make_bus(1)
    assert write(bus, 1, 47, b"\x01") == 0
    assert write(bus, 1, 3, b"\x05") == RANGE
    assert write(bus, 1, 47, b"\x00") == RANGE  # the lock cannot be lifted
    assert write(bus, 1, 25, b"\x01") == 0  # RAM still writable
    assert send(bus, 1, FACTORY_RESET) == [(1, RANGE, b"")]
    bus.servo(1).power_cycle()
    assert write(bus, 1, 3, b"\x05") == 0
    assert send(bus, 5, PING) == [(5, 0, b"")]


def test_baud_change_applies_after_the_reply_and_a_mismatch_is_silent() -> None:
    bus = make_bus(1)
    assert send(bus, 1, WRITE, bytes([4, 34])) == [(1, 0, b"")]
    assert bus.servo(1).baudrate == baudrate_from_register(34)
    assert send(bus, 1, PING) == []
    assert send(bus, 1, PING, baud=57_600) == [(1, 0, b"")]


def test_factory_reset_restores_id_and_baud() -> None:
    bus = make_bus(4, overrides={"return_delay_time": 0, "cw_angle_limit": 10})
    assert send(bus, 4, FACTORY_RESET) == [(4, 0, b"")]
    servo = bus.servos[0]
    assert (servo.servo_id, servo.baudrate) == (1, baudrate_from_register(34))
    assert servo.register_value("return_delay_time") == 250
    assert servo.register_value("cw_angle_limit") == 0
    assert send(bus, 1, PING, baud=57_600) == [(1, 0, b"")]


def test_overheating_cuts_the_torque_until_cooled_and_re_enabled() -> None:
    bus = make_bus(1)
    servo = bus.servo(1)
    servo.set_temperature(85)
    assert servo.register_value("torque_limit") == 0
    assert send(bus, 1, PING) == [(1, OVERHEAT, b"")]
    assert write(bus, 1, 34, (1023).to_bytes(2, "little")) == OVERHEAT
    assert servo.register_value("torque_limit") == 0  # still hot: shut down again
    servo.set_temperature(40)
    assert write(bus, 1, 34, (800).to_bytes(2, "little")) == 0
    assert servo.register_value("torque_limit") == 800


def test_overload_is_in_the_default_shutdown_mask_but_input_voltage_is_not() -> None:
    bus = make_bus(1)
    servo = bus.servo(1)
    servo.set_supply_voltage(5.0)
    assert send(bus, 1, PING) == [(1, VOLTAGE, b"")]
    assert servo.register_value("torque_limit") == 1023
    assert read(bus, 1, 42, 1) == (VOLTAGE, b"\x32")
    servo.set_supply_voltage(12.0)
    servo.set_overload(True)
    assert send(bus, 1, PING) == [(1, OVERLOAD, b"")]
    assert servo.register_value("torque_limit") == 0
    servo.set_overload(False)
    assert send(bus, 1, PING) == [(1, 0, b"")]


def test_shutdown_mask_with_instruction_bits() -> None:
    bus = make_bus(1, overrides={"shutdown": RANGE})
    assert write(bus, 1, 36, bytes(2)) == RANGE
    assert bus.servo(1).register_value("torque_limit") == 0


def test_moving_and_present_values_follow_the_kinematic_joint() -> None:
    physics = control_table("MX-64").physical
    joint = KinematicJoint(physics, initial_angle=math.pi)
    servo = VirtualServo("MX-64", servo_id=1, baudrate=BAUD, joint=joint)
    bus = VirtualBus([servo], KinematicWorld([joint]))
    assert write(bus, 1, 30, (1024).to_bytes(2, "little")) == 0
    bus.wait(0.5)
    assert read(bus, 1, 46, 1) == (0, b"\x00")  # torque off: limp, not moving
    assert write(bus, 1, 32, (300).to_bytes(2, "little")) == 0  # 34.2 rpm
    assert write(bus, 1, 24, b"\x01") == 0
    bus.wait(0.1)
    error, data = read(bus, 1, 36, 11)
    assert error == 0
    position, speed = int.from_bytes(data[0:2], "little"), int.from_bytes(data[2:4], "little")
    assert 1024 < position < 2048
    assert speed == 300 | 0x400  # clockwise (decreasing ticks)
    assert data[10] == 1  # Moving
    bus.wait(2.0)
    assert read(bus, 1, 36, 2) == (0, (1024).to_bytes(2, "little"))
    assert read(bus, 1, 46, 1) == (0, b"\x00")


# -- Protocol 2.0 only ------------------------------------------------------------------------

P2_WIRE = WIRES[2.0]
P2_MODEL = P2_WIRE.model


def word(value: int) -> bytes:
    return value.to_bytes(2, "little")


def make_bus2(*ids: int, overrides: dict[str, int] | None = None) -> VirtualBus:
    return bus_of(P2_WIRE, *ids, overrides=overrides)


def send2(bus: VirtualBus, servo_id: int, code: int, params: bytes = b"") -> list[Status]:
    return P2_WIRE.send(bus, servo_id, code, params)


def read2(bus: VirtualBus, servo_id: int, name: str) -> tuple[int, int]:
    return P2_WIRE.read(bus, servo_id, name)


def write2(bus: VirtualBus, servo_id: int, name: str, value: int, code: int = p2.WRITE) -> int:
    return P2_WIRE.write(bus, servo_id, name, value, code)


def test_broadcast_ping_is_answered_by_every_servo_in_id_order() -> None:
    bus = make_bus2(14, 11, 13)
    assert [reply[0] for reply in send2(bus, p2.BROADCAST_ID, p2.PING)] == [11, 13, 14]


def test_torque_cap_starts_from_pwm_limit_and_operating_mode_is_stored() -> None:
    bus = make_bus2(1)
    assert read2(bus, 1, "goal_pwm") == (0, T2["pwm_limit"].initial)
    assert read2(bus, 1, "operating_mode") == (0, 3)
    assert write2(bus, 1, "operating_mode", 1) == 0
    assert read2(bus, 1, "operating_mode") == (0, 1)


def test_eeprom_writes_while_torque_is_on_get_the_access_error() -> None:
    bus = make_bus2(1)
    assert write2(bus, 1, "torque_enable", 1) == 0
    assert write2(bus, 1, "return_delay_time", 0) == p2.ACCESS_ERROR
    assert read2(bus, 1, "return_delay_time") == (0, 250)
    assert write2(bus, 1, "torque_enable", 0) == 0
    assert write2(bus, 1, "return_delay_time", 0) == 0


def test_a_correctly_stuffed_packet_is_taken() -> None:
    """Homing Offset -131,073 is FF FF FD FF: the packet needs stuffing, the servo removes it."""
    bus = make_bus2(1)
    assert write2(bus, 1, "homing_offset", -131_073) == 0
    assert read2(bus, 1, "homing_offset") == (0, -131_073)


@pytest.mark.parametrize(
    ("option", "id_after", "baud_after"), [(0xFF, 1, 57_600), (0x01, 7, 57_600), (0x02, 7, BAUD)]
)
def test_factory_reset_options(option: int, id_after: int, baud_after: int) -> None:
    bus = make_bus2(7)
    assert write2(bus, 7, "return_delay_time", 3) == 0
    assert send2(bus, 7, p2.FACTORY_RESET, bytes([option])) == [(7, 0, b"")]  # old ID answers
    servo = bus.servos[0]
    assert (servo.servo_id, servo.baudrate) == (id_after, baud_after)
    assert servo.register_value("return_delay_time") == 250


def test_factory_reset_with_an_unknown_option_is_an_instruction_error() -> None:
    bus = make_bus2(7)
    assert send2(bus, 7, p2.FACTORY_RESET, bytes([0x03])) == [(7, p2.INSTRUCTION_ERROR, b"")]
    assert bus.servos[0].servo_id == 7


def test_sync_write_and_sync_read_in_request_order() -> None:
    bus = make_bus2(1, 2, 3)
    address = T2["profile_velocity"].address
    entries = b"".join(bytes([i]) + (100 * i).to_bytes(4, "little") for i in (1, 2, 3))
    assert send2(bus, p2.BROADCAST_ID, p2.SYNC_WRITE, word(address) + word(4) + entries) == []
    replies = send2(bus, p2.BROADCAST_ID, p2.SYNC_READ, word(address) + word(4) + bytes([3, 1, 2]))
    assert [(i, int.from_bytes(d, "little")) for i, _, d in replies] == [
        (3, 300),
        (1, 100),
        (2, 200),
    ]


def test_bulk_write_and_bulk_read_each_servo_its_own_block() -> None:
    bus = make_bus2(1, 2)
    led, velocity = T2["led"], T2["profile_velocity"]
    params = bytes([1]) + word(led.address) + word(1) + b"\x01"
    params += bytes([2]) + word(velocity.address) + word(4) + (77).to_bytes(4, "little")
    assert send2(bus, p2.BROADCAST_ID, p2.BULK_WRITE, params) == []
    request = (
        bytes([2]) + word(velocity.address) + word(4) + bytes([1]) + word(led.address) + word(1)
    )
    assert send2(bus, p2.BROADCAST_ID, p2.BULK_READ, request) == [
        (2, 0, (77).to_bytes(4, "little")),
        (1, 0, b"\x01"),
    ]


def test_group_instructions_to_one_id_are_instruction_errors() -> None:
    bus = make_bus2(1)
    assert send2(bus, 1, p2.SYNC_READ, word(132) + word(4) + b"\x01") == [
        (1, p2.INSTRUCTION_ERROR, b"")
    ]


def test_overload_shuts_down_with_the_alert_until_reboot() -> None:
    bus = make_bus2(1)
    assert write2(bus, 1, "torque_enable", 1) == 0
    bus.servos[0].set_overload(True)
    error, status = read2(bus, 1, "hardware_error_status")
    assert (error, status) == (p2.ALERT_BIT, 0x20)
    assert read2(bus, 1, "torque_enable") == (p2.ALERT_BIT, 0)
    assert write2(bus, 1, "torque_enable", 1) == p2.ALERT_BIT | p2.RESULT_FAIL
    assert send2(bus, 1, p2.REBOOT) == [(1, p2.ALERT_BIT, b"")]
    assert read2(bus, 1, "hardware_error_status") == (0, 0)
    assert write2(bus, 1, "torque_enable", 1) == 0


def test_input_voltage_outside_the_limits_alerts_only_when_in_the_shutdown_mask() -> None:
    bus = make_bus2(1)
    bus.set_supply_voltage(8.0)
    assert read2(bus, 1, "present_input_voltage") == (0, 80)  # default Shutdown 52: no voltage bit
    bus = make_bus2(1, overrides={"shutdown": 0x01})
    bus.set_supply_voltage(8.0)
    assert read2(bus, 1, "hardware_error_status") == (p2.ALERT_BIT, 0x01)


def test_present_values_follow_the_shaft_signed() -> None:
    bus = make_bus2(1)
    _, start = read2(bus, 1, "present_position")
    assert write2(bus, 1, "profile_velocity", 50) == 0
    assert write2(bus, 1, "goal_position", start - 400) == 0
    assert write2(bus, 1, "torque_enable", 1) == 0
    bus.wait(0.05)
    error, velocity = read2(bus, 1, "present_velocity")
    assert error == 0 and velocity == pytest.approx(-50, abs=1)
    assert read2(bus, 1, "moving") == (0, 1)
    bus.wait(3.0)
    assert read2(bus, 1, "present_position") == (0, start - 400)
    assert read2(bus, 1, "moving") == (0, 0)


# -- any protocol -----------------------------------------------------------------------------


def test_bad_constructor_arguments() -> None:
    with pytest.raises(ValueError, match="baud"):
        VirtualServo("MX-64", baudrate=200)
    with pytest.raises(KeyError):
        VirtualServo("MX-64", overrides={"no_such_register": 1})
    with pytest.raises(ValueError, match="fit"):
        VirtualServo("MX-64", servo_id=300)


def test_a_negative_initial_angle_does_not_make_the_joint_spin() -> None:
    physics = control_table("MX-64").physical
    joint = KinematicJoint(physics, initial_angle=-0.1)
    servo = VirtualServo("MX-64", joint=joint, baudrate=BAUD)
    bus = VirtualBus([servo], KinematicWorld([joint]))
    assert write(bus, 1, 24, b"\x01") == 0
    bus.wait(0.1)
    assert read(bus, 1, 46, 1) == (0, b"\x00")
    expected = round((2 * math.pi - 0.1) * 4096 / (2 * math.pi))
    assert servo.register_value("present_position") == expected


def test_one_bus_carries_one_protocol() -> None:
    with pytest.raises(ValueError, match="one protocol"):
        VirtualBus([VirtualServo("MX-64", servo_id=1), VirtualServo(P2_MODEL, servo_id=2)])
