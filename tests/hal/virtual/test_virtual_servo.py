"""Virtual servos on a virtual bus, on both protocols: every instruction and its errors (the 1.0
error bits, the 2.0 error codes and hardware alert), timing, EEPROM and goal-limit rules. The
same behaviour is checked on Protocol 1.0 (MX-64) and 2.0 (XM430-W350) by one test over
:data:`WIRES`; what one protocol has is grouped at the end."""

from __future__ import annotations

import math

import pytest
from protocols import over_protocols
from virtual_servo_buses import (
    SIGNED,
    T2,
    bus_of,
    make_bus,
)
from wires import BAUD, WIRES

from hal import protocol2 as p2
from hal.control_table import control_table
from hal.register_roles import roles_for
from hal.virtual import KinematicJoint, VirtualServo, byte_time

RANGE, ANGLE, CHECKSUM, INSTRUCTION = 0x08, 0x02, 0x10, 0x40  # Protocol 1.0 error bits
VOLTAGE, OVERHEAT, OVERLOAD = 0x01, 0x04, 0x20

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
