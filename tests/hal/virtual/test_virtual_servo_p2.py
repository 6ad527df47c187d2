"""Protocol 2.0 virtual servos on a virtual bus: each instruction, the error field, the hardware
alert, EEPROM and position-limit rules (the 2.0 twins of test_virtual_servo.py)."""

from __future__ import annotations

import pytest

from hal import protocol2 as p2
from hal.control_table import control_table
from hal.virtual import KinematicJoint, KinematicWorld, VirtualBus, VirtualServo

BAUD = 1_000_000
MODEL = "XM430-W350"
T = control_table(MODEL)


def make_bus(*ids: int, model: str = MODEL, overrides: dict[str, int] | None = None) -> VirtualBus:
    table = control_table(model)
    joints = [KinematicJoint(table.physical, 3.0) for _ in ids]
    servos = [
        VirtualServo(model, servo_id=i, baudrate=BAUD, joint=j, overrides=overrides)
        for i, j in zip(ids, joints, strict=True)
    ]
    return VirtualBus(servos, world=KinematicWorld(joints))


def send(
    bus: VirtualBus, servo_id: int, code: int, params: bytes = b""
) -> list[tuple[int, int, bytes]]:
    """Send one instruction, let 50 ms pass; the status packets as (id, error, data)."""
    bus.write(p2.encode_instruction(servo_id, code, params), BAUD)
    bus.wait(0.05)
    parsed = p2.InstructionParser().feed(bus.read(100_000))
    assert all(p.checksum_ok and p.packet.instruction == p2.STATUS for p in parsed)
    return [(p.packet.servo_id, p.packet.params[0], p.packet.params[1:]) for p in parsed]


def word(value: int) -> bytes:
    return value.to_bytes(2, "little")


def read(bus: VirtualBus, servo_id: int, name: str) -> tuple[int, int]:
    register = T[name]
    [(_, error, data)] = send(bus, servo_id, p2.READ, word(register.address) + word(register.size))
    return error, int.from_bytes(data, "little", signed=register.signed) if data else -1


def write(bus: VirtualBus, servo_id: int, name: str, value: int, code: int = p2.WRITE) -> int:
    register = T[name]
    data = value.to_bytes(register.size, "little", signed=register.signed)
    [(_, error, _)] = send(bus, servo_id, code, word(register.address) + data)
    return error


def test_ping_answers_with_model_number_and_firmware() -> None:
    assert send(make_bus(11), 11, p2.PING) == [(11, 0, bytes([0xFC, 0x03, 45]))]  # 1020


def test_broadcast_ping_is_answered_by_every_servo_in_id_order() -> None:
    bus = make_bus(14, 11, 13)
    assert [reply[0] for reply in send(bus, p2.BROADCAST_ID, p2.PING)] == [11, 13, 14]


def test_read_and_write_of_four_byte_registers() -> None:
    bus = make_bus(1)
    assert write(bus, 1, "profile_velocity", 300) == 0
    assert read(bus, 1, "profile_velocity") == (0, 300)
    assert read(bus, 1, "model_number") == (0, 1020)


def test_torque_cap_starts_from_pwm_limit_and_operating_mode_is_stored() -> None:
    bus = make_bus(1)
    assert read(bus, 1, "goal_pwm") == (0, T["pwm_limit"].initial)
    assert read(bus, 1, "operating_mode") == (0, 3)
    assert write(bus, 1, "operating_mode", 1) == 0
    assert read(bus, 1, "operating_mode") == (0, 1)


@pytest.mark.parametrize(
    ("address", "data", "code"),
    [
        (T["present_position"].address, b"\0\0\0\0", p2.ACCESS_ERROR),  # read-only
        (T["goal_position"].address, b"\0\0", p2.DATA_LENGTH_ERROR),  # half a register
        (14, b"\0", p2.DATA_LENGTH_ERROR),  # a byte of no register
        (T["id"].address, b"\xfd", p2.DATA_RANGE_ERROR),  # outside 0..252
    ],
)
def test_bad_writes_get_their_error_code_and_change_nothing(
    address: int, data: bytes, code: int
) -> None:
    bus = make_bus(1)
    before = bus.servos[0].memory
    [(_, error, _)] = send(bus, 1, p2.WRITE, word(address) + data)
    assert error == code
    assert bus.servos[0].memory[:64] == before[:64]


def test_eeprom_writes_while_torque_is_on_get_the_access_error() -> None:
    bus = make_bus(1)
    assert write(bus, 1, "torque_enable", 1) == 0
    assert write(bus, 1, "return_delay_time", 0) == p2.ACCESS_ERROR
    assert read(bus, 1, "return_delay_time") == (0, 250)
    assert write(bus, 1, "torque_enable", 0) == 0
    assert write(bus, 1, "return_delay_time", 0) == 0


def test_goal_outside_the_position_limits_is_a_data_limit_error_in_position_mode() -> None:
    bus = make_bus(1)
    assert write(bus, 1, "max_position_limit", 3000) == 0
    _, goal = read(bus, 1, "goal_position")
    assert write(bus, 1, "goal_position", 3001) == p2.DATA_LIMIT_ERROR
    assert read(bus, 1, "goal_position") == (0, goal)
    assert write(bus, 1, "goal_position", 3000) == 0
    assert write(bus, 1, "operating_mode", 4) == 0  # extended position: no position limits
    assert write(bus, 1, "goal_position", 5000) == 0


def test_reg_write_then_action_and_action_alone() -> None:
    bus = make_bus(1)
    assert write(bus, 1, "led", 1, code=p2.REG_WRITE) == 0
    assert read(bus, 1, "registered_instruction") == (0, 1)
    assert read(bus, 1, "led") == (0, 0)
    assert send(bus, p2.BROADCAST_ID, p2.ACTION) == []
    assert read(bus, 1, "led") == (0, 1)
    assert send(bus, 1, p2.ACTION) == [(1, p2.INSTRUCTION_ERROR, b"")]


def test_bad_crc_is_answered_with_the_crc_error() -> None:
    bus = make_bus(1)
    packet = bytearray(p2.encode_instruction(1, p2.WRITE, word(65) + b"\x01"))
    packet[-1] ^= 0x55
    bus.write(bytes(packet), BAUD)
    bus.wait(0.05)
    [parsed] = p2.InstructionParser().feed(bus.read(1000))
    assert parsed.packet.params == bytes([p2.CRC_ERROR])
    assert read(bus, 1, "led") == (0, 0)


def test_a_correctly_stuffed_packet_is_taken() -> None:
    """Homing Offset -131,073 is FF FF FD FF: the packet needs stuffing, the servo removes it."""
    bus = make_bus(1)
    assert write(bus, 1, "homing_offset", -131_073) == 0
    assert read(bus, 1, "homing_offset") == (0, -131_073)


@pytest.mark.parametrize(
    ("option", "id_after", "baud_after"), [(0xFF, 1, 57_600), (0x01, 7, 57_600), (0x02, 7, BAUD)]
)
def test_factory_reset_options(option: int, id_after: int, baud_after: int) -> None:
    bus = make_bus(7)
    assert write(bus, 7, "return_delay_time", 3) == 0
    assert send(bus, 7, p2.FACTORY_RESET, bytes([option])) == [(7, 0, b"")]  # old ID answers
    servo = bus.servos[0]
    assert (servo.servo_id, servo.baudrate) == (id_after, baud_after)
    assert servo.register_value("return_delay_time") == 250


def test_factory_reset_with_an_unknown_option_is_an_instruction_error() -> None:
    bus = make_bus(7)
    assert send(bus, 7, p2.FACTORY_RESET, bytes([0x03])) == [(7, p2.INSTRUCTION_ERROR, b"")]
    assert bus.servos[0].servo_id == 7


def test_sync_write_and_sync_read_in_request_order() -> None:
    bus = make_bus(1, 2, 3)
    address = T["profile_velocity"].address
    entries = b"".join(bytes([i]) + (100 * i).to_bytes(4, "little") for i in (1, 2, 3))
    assert send(bus, p2.BROADCAST_ID, p2.SYNC_WRITE, word(address) + word(4) + entries) == []
    replies = send(bus, p2.BROADCAST_ID, p2.SYNC_READ, word(address) + word(4) + bytes([3, 1, 2]))
    assert [(i, int.from_bytes(d, "little")) for i, _, d in replies] == [
        (3, 300),
        (1, 100),
        (2, 200),
    ]


def test_bulk_write_and_bulk_read_each_servo_its_own_block() -> None:
    bus = make_bus(1, 2)
    led, velocity = T["led"], T["profile_velocity"]
    params = bytes([1]) + word(led.address) + word(1) + b"\x01"
    params += bytes([2]) + word(velocity.address) + word(4) + (77).to_bytes(4, "little")
    assert send(bus, p2.BROADCAST_ID, p2.BULK_WRITE, params) == []
    request = (
        bytes([2]) + word(velocity.address) + word(4) + bytes([1]) + word(led.address) + word(1)
    )
    assert send(bus, p2.BROADCAST_ID, p2.BULK_READ, request) == [
        (2, 0, (77).to_bytes(4, "little")),
        (1, 0, b"\x01"),
    ]


def test_group_instructions_to_one_id_are_instruction_errors() -> None:
    bus = make_bus(1)
    assert send(bus, 1, p2.SYNC_READ, word(132) + word(4) + b"\x01") == [
        (1, p2.INSTRUCTION_ERROR, b"")
    ]


@pytest.mark.parametrize(
    ("level", "ping", "read_", "write_"),
    [(0, True, False, False), (1, True, True, False), (2, True, True, True)],
)
def test_status_return_level(level: int, ping: bool, read_: bool, write_: bool) -> None:
    bus = make_bus(1, overrides={"status_return_level": level})
    assert bool(send(bus, 1, p2.PING)) is ping
    assert bool(send(bus, 1, p2.READ, word(7) + word(1))) is read_
    assert bool(send(bus, 1, p2.WRITE, word(65) + b"\x01")) is write_


def test_overload_shuts_down_with_the_alert_until_reboot() -> None:
    bus = make_bus(1)
    assert write(bus, 1, "torque_enable", 1) == 0
    bus.servos[0].set_overload(True)
    error, status = read(bus, 1, "hardware_error_status")
    assert (error, status) == (p2.ALERT_BIT, 0x20)
    assert read(bus, 1, "torque_enable") == (p2.ALERT_BIT, 0)
    assert write(bus, 1, "torque_enable", 1) == p2.ALERT_BIT | p2.RESULT_FAIL
    assert send(bus, 1, p2.REBOOT) == [(1, p2.ALERT_BIT, b"")]
    assert read(bus, 1, "hardware_error_status") == (0, 0)
    assert write(bus, 1, "torque_enable", 1) == 0


def test_input_voltage_outside_the_limits_alerts_only_when_in_the_shutdown_mask() -> None:
    bus = make_bus(1)
    bus.set_supply_voltage(8.0)
    assert read(bus, 1, "present_input_voltage") == (0, 80)  # default Shutdown 52: no voltage bit
    bus = make_bus(1, overrides={"shutdown": 0x01})
    bus.set_supply_voltage(8.0)
    assert read(bus, 1, "hardware_error_status") == (p2.ALERT_BIT, 0x01)


def test_present_values_follow_the_shaft_signed() -> None:
    bus = make_bus(1)
    _, start = read(bus, 1, "present_position")
    assert write(bus, 1, "profile_velocity", 50) == 0
    assert write(bus, 1, "goal_position", start - 400) == 0
    assert write(bus, 1, "torque_enable", 1) == 0
    bus.wait(0.05)
    error, velocity = read(bus, 1, "present_velocity")
    assert error == 0 and velocity == pytest.approx(-50, abs=1)
    assert read(bus, 1, "moving") == (0, 1)
    bus.wait(3.0)
    assert read(bus, 1, "present_position") == (0, start - 400)
    assert read(bus, 1, "moving") == (0, 0)


def test_one_bus_carries_one_protocol() -> None:
    with pytest.raises(ValueError, match="one protocol"):
        VirtualBus([VirtualServo("MX-64", servo_id=1), VirtualServo(MODEL, servo_id=2)])
