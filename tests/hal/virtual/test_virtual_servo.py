"""Virtual servos on a virtual bus, on both protocols: every instruction and its errors (the 1.0
error bits, the 2.0 error codes and hardware alert), timing, EEPROM and goal-limit rules. The
same behaviour is checked on Protocol 1.0 (MX-64) and 2.0 (XM430-W350) by one test over
:data:`WIRES`; what one protocol has is grouped at the end."""

from __future__ import annotations

import math

import pytest
from protocols import over_protocols
from wires import BAUD, WIRES, Status, Wire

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
from hal.register_roles import roles_for
from hal.virtual import KinematicJoint, KinematicWorld, VirtualBus, VirtualServo, byte_time

RANGE, ANGLE, CHECKSUM, INSTRUCTION = 0x08, 0x02, 0x10, 0x40  # Protocol 1.0 error bits
VOLTAGE, OVERHEAT, OVERLOAD = 0x01, 0x04, 0x20


SIGNED = {1.0: ("multi_turn_offset", -100), 2.0: ("homing_offset", -100)}
"""A signed register of each protocol's model and a negative value for it."""


def bus_of(wire: Wire, *ids: int, overrides: dict[str, int] | None = None) -> VirtualBus:
    """Servos of ``wire``'s model: without joints (1.0), on kinematic joints at 3 rad (2.0)."""
    if wire.protocol == 1.0:
        return make_bus(*ids, model=wire.model, overrides=overrides)
    joints = [KinematicJoint(wire.table.physical, 3.0) for _ in ids]
    servos = [
        VirtualServo(wire.model, servo_id=i, baudrate=BAUD, joint=j, overrides=overrides)
        for i, j in zip(ids, joints, strict=True)
    ]
    return VirtualBus(servos, world=KinematicWorld(joints))


def make_bus(
    *ids: int, model: str = "MX-64", overrides: dict[str, int] | None = None
) -> VirtualBus:
    servos = [VirtualServo(model, servo_id=i, baudrate=BAUD, overrides=overrides) for i in ids]
    return VirtualBus(servos)


# -- both protocols ---------------------------------------------------------------------------


@over_protocols
def test_ping_answers_with_its_status(protocol: float) -> None:
    wire = WIRES[protocol]
    assert wire.send(bus_of(wire, 1, 2), 2, wire.codes.PING) == [(2, 0, wire.ping_data())]


def test_a_2_0_ping_carries_the_model_number_and_firmware() -> None:
    assert WIRES[2.0].ping_data() == bytes([0xFC, 0x03, 45])  # XM430-W350: 1020, firmware 45


@over_protocols
def test_read_model_number_and_initial_values(protocol: float) -> None:
    wire, roles = WIRES[protocol], WIRES[protocol].roles
    bus = bus_of(wire, 7)
    assert wire.read(bus, 7, "model_number") == (0, wire.table.model_number)
    assert wire.read(bus, 7, "id") == (0, 7)
    servo = bus.servo(7)
    initial_cap = wire.table[roles.torque_cap_at_power_on].initial
    assert servo.register_value(roles.torque_cap) == initial_cap == roles.torque_full_scale
    assert servo.register_value("goal_position") == servo.register_value("present_position")
    assert servo.register_value(roles.present_voltage) == 120
    assert servo.register_value("present_temperature") == 30


@pytest.mark.parametrize("model", ["MX-28", "XL430-W250"])
def test_the_torque_cap_starts_from_its_eeprom_register_and_goal_from_the_shaft(
    model: str,
) -> None:
    table = control_table(model)
    roles = roles_for(table)
    joint = KinematicJoint(table.physical, initial_angle=math.pi / 2)
    servo = VirtualServo(model, joint=joint, overrides={roles.torque_cap_at_power_on: 500})
    assert servo.register_value(roles.torque_cap) == 500
    assert servo.register_value("present_position") == 1024
    assert servo.register_value("goal_position") == 1024


@pytest.mark.parametrize(
    ("protocol", "model", "address", "length"),
    [
        (1.0, "MX-64", 0, 0),  # nothing to read
        (1.0, "MX-64", 73, 2),  # past the end of the table
        (1.0, "MX-64", 52, 1),  # the gap 52..67
        (1.0, "MX-28", 68, 2),  # MX-28 has no Current register
        (1.0, "MX-64", 200, 4),
        (2.0, "XM430-W350", 0, 0),  # nothing to read
        (2.0, "XM430-W350", 14, 1),  # a byte of no register
        (2.0, "XM430-W350", 146, 2),  # past the end of the table
        (2.0, "XL430-W250", 38, 2),  # XL430 has no Current Limit
    ],
)
def test_read_outside_the_table_is_a_range_error(
    protocol: float, model: str, address: int, length: int
) -> None:
    wire = WIRES[protocol]
    bus = make_bus(1, model=model)
    params = wire.number(address) + wire.number(length)
    assert wire.send(bus, 1, wire.codes.READ, params) == [(1, wire.range_error, b"")]


T2 = WIRES[2.0].table
BAD_WRITES = [  # (protocol, address, data, error)
    (1.0, 36, b"\x00\x00", RANGE),  # Present Position is read-only
    (1.0, 31, b"\x01", RANGE),  # starts inside Goal Position
    (1.0, 30, b"\x00", RANGE),  # ends inside Goal Position
    (1.0, 52, b"\x00", RANGE),  # gap
    (1.0, 73, b"\x00\x00", RANGE),  # past the end
    (1.0, 24, b"\x02", RANGE),  # Torque Enable accepts 0..1
    (1.0, 34, (1024).to_bytes(2, "little"), RANGE),  # Torque Limit 0..1023
    (1.0, 20, (-30000).to_bytes(2, "little", signed=True), RANGE),  # Multi Turn Offset +-24576
    (1.0, 28, b"\x20\x00", RANGE),  # P Gain, then the reserved byte 29
    (1.0, 24, b"\x01\x01\x00\x00\x20\x00\xff\x00", RANGE),  # all fine but the reserved byte 29
    (2.0, T2["present_position"].address, b"\0\0\0\0", p2.ACCESS_ERROR),  # read-only
    (2.0, T2["goal_position"].address, b"\0\0", p2.DATA_LENGTH_ERROR),  # half a register
    (2.0, 14, b"\0", p2.DATA_LENGTH_ERROR),  # a byte of no register
    (2.0, T2["id"].address, b"\xfd", p2.DATA_RANGE_ERROR),  # outside 0..252
]
UNCHANGED_BELOW = {1.0: 36, 2.0: 64}
"""The memory compared before and after a bad write: up to Present Position (1.0), to Torque
Enable (2.0)."""


@pytest.mark.parametrize(("protocol", "address", "data", "error"), BAD_WRITES)
def test_bad_writes_get_their_error_and_change_nothing(
    protocol: float, address: int, data: bytes, error: int
) -> None:
    wire = WIRES[protocol]
    bus = bus_of(wire, 1)
    before = bus.servo(1).memory
    assert wire.write_at(bus, 1, address, data) == error
    assert bus.servo(1).memory[: UNCHANGED_BELOW[protocol]] == before[: UNCHANGED_BELOW[protocol]]


@over_protocols
def test_read_and_write_of_the_speed_cap(protocol: float) -> None:
    wire = WIRES[protocol]
    bus = bus_of(wire, 1)
    assert wire.write(bus, 1, wire.roles.speed_cap, 300) == 0  # 2 bytes (1.0), 4 (2.0)
    assert wire.read(bus, 1, wire.roles.speed_cap) == (0, 300)


@over_protocols
def test_signed_register_round_trip(protocol: float) -> None:
    wire = WIRES[protocol]
    name, value = SIGNED[protocol]
    bus = bus_of(wire, 1)
    assert wire.write(bus, 1, name, value) == 0
    assert bus.servo(1).register_value(name) == value
    assert wire.read(bus, 1, name) == (0, value)


@over_protocols
def test_bad_checksum_is_answered_with_the_checksum_error(protocol: float) -> None:
    wire = WIRES[protocol]
    bus = bus_of(wire, 1)
    led = wire.number(wire.table["led"].address)
    packet = bytearray(wire.codes.encode_instruction(1, wire.codes.WRITE, led + b"\x01"))
    packet[-1] ^= 0x55
    bus.write(bytes(packet), BAUD)
    bus.wait(0.05)
    [parsed] = wire.codes.InstructionParser().feed(bus.read(1000))
    assert wire.status(parsed) == (1, wire.checksum_error, b"")
    assert bus.servo(1).register_value("led") == 0


@over_protocols
@pytest.mark.parametrize(
    ("level", "ping", "read_", "write_"),
    [(0, True, False, False), (1, True, True, False), (2, True, True, True)],
)
def test_status_return_level(
    protocol: float, level: int, ping: bool, read_: bool, write_: bool
) -> None:
    wire = WIRES[protocol]
    bus = bus_of(wire, 1, overrides={"status_return_level": level})
    model_number = wire.number(0) + wire.number(2)
    led = wire.number(wire.table["led"].address)
    assert bool(wire.send(bus, 1, wire.codes.PING)) is ping
    assert bool(wire.send(bus, 1, wire.codes.READ, model_number)) is read_
    assert bool(wire.send(bus, 1, wire.codes.WRITE, led + b"\x01")) is write_
    assert bus.servo(1).register_value("led") == 1


@over_protocols
@pytest.mark.parametrize("delay_value", [0, 10, 250])
def test_return_delay_time_schedules_the_reply(protocol: float, delay_value: int) -> None:
    wire = WIRES[protocol]
    bus = bus_of(wire, 1, overrides={"return_delay_time": delay_value})
    request = wire.codes.encode_instruction(1, wire.codes.PING)
    reply = len(wire.codes.encode_status(1, 0, wire.ping_data()))  # 6 bytes (1.0), 14 (2.0)
    bus.write(request, BAUD)
    assert bus.now == pytest.approx(len(request) * byte_time(BAUD))
    first_byte = bus.next_arrival()
    assert first_byte == pytest.approx(bus.now + 2e-6 * delay_value + byte_time(BAUD))
    assert bus.read(100) == b""  # nothing has arrived yet
    bus.wait(2e-6 * delay_value + reply * byte_time(BAUD))
    assert len(bus.read(100)) == reply
    assert not bus.pending()


@over_protocols
def test_broadcast_write_reaches_every_servo_and_nobody_answers(protocol: float) -> None:
    wire = WIRES[protocol]
    bus = bus_of(wire, 1, 2, 3)
    led = wire.number(wire.table["led"].address)
    assert wire.send(bus, wire.codes.BROADCAST_ID, wire.codes.WRITE, led + b"\x01") == []
    assert all(servo.register_value("led") == 1 for servo in bus.servos)


@over_protocols
def test_sync_write_gives_each_servo_its_own_value(protocol: float) -> None:
    wire = WIRES[protocol]
    bus = bus_of(wire, 1, 2, 3)
    speed_cap = wire.table[wire.roles.speed_cap]
    entries = {1: 100, 3: 456}  # servo 2 is not written
    params = wire.number(speed_cap.address) + wire.number(speed_cap.size)
    for servo_id, value in entries.items():
        params += bytes([servo_id]) + value.to_bytes(speed_cap.size, "little")
    assert wire.send(bus, wire.codes.BROADCAST_ID, wire.codes.SYNC_WRITE, params) == []
    speeds = [bus.servo(i).register_value(speed_cap.name) for i in (1, 2, 3)]
    assert speeds == [100, 0, 456]


@over_protocols
def test_reg_write_then_action(protocol: float) -> None:
    wire = WIRES[protocol]
    registered = wire.roles.registered
    bus = bus_of(wire, 1, 2)
    assert wire.write(bus, 1, "led", 1, code=wire.codes.REG_WRITE) == 0
    servo = bus.servo(1)
    assert (servo.register_value(registered), servo.register_value("led")) == (1, 0)
    assert wire.read(bus, 1, registered) == (0, 1)
    assert wire.read(bus, 1, "led") == (0, 0)
    assert wire.send(bus, wire.codes.BROADCAST_ID, wire.codes.ACTION) == []
    assert (servo.register_value(registered), servo.register_value("led")) == (0, 1)
    assert wire.read(bus, 1, "led") == (0, 1)
    nothing_registered = [(1, wire.instruction_error, b"")]
    assert wire.send(bus, 1, wire.codes.ACTION) == nothing_registered


@over_protocols
def test_reg_write_is_validated_when_registered(protocol: float) -> None:
    wire = WIRES[protocol]
    bus = bus_of(wire, 1)
    present = wire.table["present_position"]
    data = bytes(present.size)
    assert wire.write_at(bus, 1, present.address, data, code=wire.codes.REG_WRITE) == wire.read_only
    assert bus.servo(1).register_value(wire.roles.registered) == 0


@over_protocols
def test_goal_outside_the_goal_limits_is_not_taken(protocol: float) -> None:
    wire, roles = WIRES[protocol], WIRES[protocol].roles
    bus = bus_of(wire, 1)
    assert wire.write(bus, 1, roles.goal_low, 1000) == 0
    assert wire.write(bus, 1, roles.goal_high, 3000) == 0
    goal = bus.servo(1).register_value("goal_position")
    for outside in (500, 3001):
        assert wire.write(bus, 1, "goal_position", outside) == wire.goal_limit
        assert bus.servo(1).register_value("goal_position") == goal
        assert wire.read(bus, 1, "goal_position") == (0, goal)
    assert wire.write(bus, 1, "goal_position", 2500) == 0
    assert wire.write(bus, 1, "goal_position", 3000) == 0
    # without goal limits: wheel mode (both limits 0, 1.0) or extended position mode (4, 2.0)
    if protocol == 1.0:
        assert wire.write_at(bus, 1, wire.table[roles.goal_low].address, bytes(4)) == 0
        assert wire.write(bus, 1, "goal_position", 4000) == 0
    else:
        assert wire.write(bus, 1, "operating_mode", 4) == 0
        assert wire.write(bus, 1, "goal_position", 5000) == 0


@over_protocols
def test_id_change_applies_after_the_reply(protocol: float) -> None:
    wire = WIRES[protocol]
    bus = bus_of(wire, 1)
    assert wire.write_at(bus, 1, wire.table["id"].address, bytes([9])) == 0
    assert wire.send(bus, 1, wire.codes.PING) == []
    assert wire.send(bus, 9, wire.codes.PING) == [(9, 0, wire.ping_data())]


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
