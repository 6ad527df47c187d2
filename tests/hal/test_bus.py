"""hal.bus through the real dynamixel_sdk against the in-process virtual bus (simulated time), on
both protocols: the same behaviour checked on Protocol 1.0 and 2.0 by one test over
:data:`FACTS`, then what one protocol has (1.0's error bits and GroupBulkRead workaround; 2.0's
error codes, hardware alert, SYNC_READ and FAST_SYNC_READ, byte stuffing, REBOOT), and what is
the same code on any protocol (ports, locks, codecs, group registers across models)."""

from __future__ import annotations

import dataclasses
import threading
import time
from types import ModuleType

import pytest
from dynamixel_sdk import (
    GroupBulkRead,
    GroupSyncRead,
    Protocol1PacketHandler,
    Protocol2PacketHandler,
)
from hypothesis import given
from hypothesis import strategies as st
from protocols import over_protocols

from hal import protocol1 as p1
from hal import protocol2 as p2
from hal.baud import baudrate_from_register
from hal.bus import BROADCAST_ID, Bus
from hal.control_table import ControlTable, control_table
from hal.errors import (
    AccessError,
    AngleLimitError,
    BusTimeoutError,
    ChecksumError,
    DataLengthError,
    DataLimitError,
    InputVoltageError,
    InstructionError,
    NotConnectedError,
    OverheatingError,
    OverloadError,
    ProtocolError,
    RangeError,
    RegisterAccessError,
    ResultFailError,
    ServoChecksumError,
    ServoError,
)
from hal.register_roles import RegisterRoles, roles_for
from hal.registers import decode_registers, encode_value, group_register
from hal.scan import scan
from hal.servos import servo_driver
from hal.virtual import PtyServer, ScheduledReply, VirtualBus, VirtualServo, checksum
from hal.virtual.port import VirtualPortHandler
from hal.wire import HARDWARE_ERROR_STATUS_ADDRESS, StuffingProtocol2PacketHandler
from nicu_arm.robot_config import load_robot
from nicu_arm.simulator.hardware import build_kinematic_bus

MX64 = control_table("MX-64")
MX28 = control_table("MX-28")
XM = control_table("XM430-W350")
BAUD = 1_000_000
ERROR_CLASSES = [
    InputVoltageError,
    AngleLimitError,
    OverheatingError,
    RangeError,
    ServoChecksumError,
    OverloadError,
    InstructionError,
]


@dataclasses.dataclass(frozen=True)
class Facts:
    """What the tests over both protocols use on one of them."""

    big: str
    """The model of servo 11 (and 12, 13)."""
    small: str
    """The model of servo 15."""
    robot: str
    """A robot whose servos speak this protocol."""
    signed: str
    """A signed register of ``big``."""
    codes: ModuleType
    """hal.protocol1 or hal.protocol2."""
    named: str
    """How the bus's messages name the protocol after the baud rate."""
    factory_baud: int
    """The baud rate (bps) a FACTORY_RESET sets: register 34 (57,143 bps) on 1.0, 57,600 on 2.0."""

    @property
    def table(self) -> ControlTable:
        return control_table(self.big)

    @property
    def roles(self) -> RegisterRoles:
        return roles_for(self.table)


FACTS = {
    1.0: Facts("MX-64", "MX-28", "nicu", "multi_turn_offset", p1, "", baudrate_from_register(34)),
    2.0: Facts(
        "MX-64(2.0)", "MX-28(2.0)", "nicu-mx2", "homing_offset", p2, ", Protocol 2.0", 57_600
    ),
}


class CountingPort(VirtualPortHandler):
    """A virtual port that counts the instruction packets written to it."""

    def __init__(self, bus: VirtualBus) -> None:
        super().__init__(bus)
        self.packets = 0

    def writePort(self, packet: bytes | list[int]) -> int:  # noqa: N802 (SDK name)
        self.packets += 1
        return super().writePort(packet)


def make_bus(
    *servos: VirtualServo, retries: int = 3, protocol: float = 1.0
) -> tuple[Bus, VirtualBus, CountingPort]:
    virtual = VirtualBus(list(servos))
    port = CountingPort(virtual)
    return Bus(port, BAUD, retries=retries, protocol=protocol), virtual, port


def servo(model: str = "MX-64", servo_id: int = 11) -> VirtualServo:
    return VirtualServo(model, servo_id=servo_id, baudrate=BAUD, overrides={"return_delay_time": 0})


def facts_bus(
    protocol: float, *ids: int, retries: int = 3
) -> tuple[Facts, Bus, VirtualBus, CountingPort]:
    """A bus of ``protocol`` with its big model at ``ids`` (servo 15: its small model)."""
    facts = FACTS[protocol]
    servos = [servo(facts.small if i == 15 else facts.big, i) for i in ids]
    return facts, *make_bus(*servos, retries=retries, protocol=protocol)


def with_status(
    reply: ScheduledReply, error: int | None = None, flip: int | None = None, cut: int | None = None
) -> ScheduledReply:
    """A copy of a 1.0 ``reply`` with another error byte, a flipped byte or only its first bytes."""
    data = bytearray(reply.data)
    if error is not None:
        data[4] = error
        data[-1] = checksum(bytes(data[2:-1]))
    if flip is not None:
        data[flip] ^= 0x01
    if cut is not None:
        data = data[:cut]
    return dataclasses.replace(reply, data=bytes(data))


def with_error(reply: ScheduledReply, error: int) -> ScheduledReply:
    """A copy of a 2.0 status packet with another error field (CRC recomputed)."""
    packet = p2.InstructionParser().feed(reply.data)[0].packet
    data = p2.encode_status(packet.servo_id, error, packet.params[1:])
    return dataclasses.replace(reply, data=data)


def flipped(reply: ScheduledReply, at: int) -> ScheduledReply:
    """A copy of ``reply`` with byte ``at`` (negative: from the end) flipped."""
    data = bytearray(reply.data)
    data[at] ^= 0x01
    return dataclasses.replace(reply, data=bytes(data))


def cut(reply: ScheduledReply, keep: int) -> ScheduledReply:
    """A copy of ``reply`` with only its first ``keep`` bytes."""
    return dataclasses.replace(reply, data=reply.data[:keep])


# -- ping, read, write: both protocols ----------------------------------------------------------


@over_protocols
def test_ping_returns_the_model_number(protocol: float) -> None:
    facts, bus, _, _ = facts_bus(protocol, 11, 15)
    assert bus.ping(11) == control_table(facts.big).model_number
    assert bus.ping(15) == control_table(facts.small).model_number


@over_protocols
def test_ping_read_write_and_sync_write_by_register_name(protocol: float) -> None:
    facts, bus, _, _ = facts_bus(protocol, 11, 15)
    tables = {11: control_table(facts.big), 15: control_table(facts.small)}
    assert [bus.ping(11), bus.ping(15)] == [tables[11].model_number, tables[15].model_number]
    assert bus.ping(20) is None
    bus.write(11, tables[11], "led", 1)
    assert bus.read(11, tables[11], "led") == 1
    bus.sync_write(tables, "goal_position", {11: 1500, 15: 2500})
    values = bus.bulk_read({sid: (t, ["goal_position", "led"]) for sid, t in tables.items()})
    assert values == {11: {"goal_position": 1500, "led": 1}, 15: {"goal_position": 2500, "led": 0}}


@over_protocols
def test_absent_servo_times_out_fast_in_simulated_time(protocol: float) -> None:
    facts, bus, virtual, port = facts_bus(protocol, 11)
    start = time.perf_counter()
    assert bus.ping(20) is None
    with pytest.raises(BusTimeoutError) as caught:
        bus.read(20, facts.table, "present_position")
    assert time.perf_counter() - start < 1.0
    assert virtual.now < 0.5  # six SDK packet timeouts of ~34 ms of simulated time
    message = str(caught.value)
    assert f"servo 20 at 1000000 bps{facts.named} on virtual after 3 tries" in message
    assert "check the servo's ID, its baud rate" in message
    assert "nicu-arm" not in message  # the HAL names no command; the application adds hints
    assert isinstance(caught.value, TimeoutError)
    assert port.packets == 6  # 3 PINGs, 3 READs


@over_protocols
@pytest.mark.parametrize("retries", [1, 2, 3, 5])
def test_retries_are_bounded(protocol: float, retries: int) -> None:
    facts, bus, _, port = facts_bus(protocol, 11, retries=retries)
    with pytest.raises(BusTimeoutError, match=f"after {retries} tr"):
        bus.read(20, facts.table, "present_position")
    assert port.packets == retries


@over_protocols
def test_read_and_write_by_register_name(protocol: float) -> None:
    facts, bus, virtual, _ = facts_bus(protocol, 11)
    table = facts.table
    bus.write(11, table, "goal_position", 1234)
    bus.write(11, table, "led", 1)
    assert bus.read(11, table, "goal_position") == 1234
    assert virtual.servo(11).register_value("led") == 1
    assert bus.read(11, table, "model_number") == table.model_number


@over_protocols
def test_signed_registers_are_twos_complement_on_the_wire(protocol: float) -> None:
    facts, bus, virtual, _ = facts_bus(protocol, 11)
    register = facts.table[facts.signed]
    bus.write(11, facts.table, facts.signed, -100)
    raw = virtual.servo(11).memory[register.address : register.end]
    assert raw == (-100).to_bytes(register.size, "little", signed=True)
    assert bus.read(11, facts.table, facts.signed) == -100


@over_protocols
def test_read_registers_reads_one_block(protocol: float) -> None:
    facts, bus, _, port = facts_bus(protocol, 11)
    roles = facts.roles
    names = ["present_position", roles.present_speed, roles.present_voltage, "present_temperature"]
    values = bus.read_registers(11, facts.table, names)
    assert values == {
        "present_position": 2048,
        roles.present_speed: 0,
        roles.present_voltage: 120,
        "present_temperature": 30,
    }
    assert port.packets == 1


def invalid_writes() -> list[tuple[float, str, int, str]]:
    """(protocol, register, value, problem) of writes refused before sending."""
    cases = []
    for protocol, facts in FACTS.items():
        low, high = facts.table["goal_position"].valid_range or (0, 0)
        cases += [
            (protocol, "goal_position", high + 1, f"outside its valid range {low}..{high}"),
            (protocol, "goal_position", low - 1, "outside its valid range"),
            (protocol, "torque_enable", 2, "outside its valid range 0..1"),
            (protocol, "present_position", 100, "read-only"),
            (protocol, "model_number", 29, "read-only"),
        ]
    return cases


@pytest.mark.parametrize(("protocol", "name", "value", "problem"), invalid_writes())
def test_invalid_writes_are_refused_before_sending(
    protocol: float, name: str, value: int, problem: str
) -> None:
    facts, bus, virtual, port = facts_bus(protocol, 11)
    with pytest.raises(RegisterAccessError, match=problem) as caught:
        bus.write(11, facts.table, name, value)
    assert isinstance(caught.value, ValueError)
    with pytest.raises(RegisterAccessError):
        bus.sync_write(facts.table, name, {11: value})
    with pytest.raises(RegisterAccessError):
        bus.reg_write(11, facts.table, name, value)
    assert port.packets == 0 and virtual.now == 0.0


@over_protocols
def test_non_integer_values_are_refused(protocol: float) -> None:
    facts, bus, _, port = facts_bus(protocol, 11)
    with pytest.raises(TypeError):
        bus.write(11, facts.table, "goal_position", 12.5)  # type: ignore[arg-type]
    assert port.packets == 0


@over_protocols
def test_ping_reports_a_present_servo_despite_error_bits(protocol: float) -> None:
    facts, bus, virtual, _ = facts_bus(protocol, 11)
    virtual.servo(11).set_temperature(90)
    assert bus.ping(11) == facts.table.model_number


# -- corrupted replies: both protocols ----------------------------------------------------------


@over_protocols
def test_a_corrupted_reply_is_detected_and_retried(protocol: float) -> None:
    facts, bus, virtual, port = facts_bus(protocol, 11)
    seen: list[ScheduledReply] = []

    def corrupt_first(reply: ScheduledReply) -> ScheduledReply:
        seen.append(reply)
        return flipped(reply, -3) if len(seen) == 1 else reply  # a data byte

    virtual.reply_filter = corrupt_first
    assert bus.read(11, facts.table, "present_position") == 2048
    assert len(seen) == 2 and port.packets == 2 and bus.fault_counts["recovered"] == 1
    assert bus.read(11, facts.table, "model_number") == facts.table.model_number


@over_protocols
def test_persistently_corrupt_replies_raise_checksum_error(protocol: float) -> None:
    facts, bus, virtual, port = facts_bus(protocol, 11)
    virtual.reply_filter = lambda reply: flipped(reply, -2)  # a data byte (1.0), the CRC (2.0)
    with pytest.raises(ChecksumError, match="checksum mismatch") as caught:
        bus.read(11, facts.table, "present_position")
    assert "servo 11" in str(caught.value) and "after 3 tries" in str(caught.value)
    assert port.packets == 3


@over_protocols
def test_a_truncated_reply_is_a_protocol_error_not_a_checksum_error(protocol: float) -> None:
    facts, bus, virtual, _ = facts_bus(protocol, 11)
    virtual.reply_filter = lambda reply: cut(reply, len(reply.data) - 2)
    with pytest.raises(ProtocolError) as caught:
        bus.read(11, facts.table, "present_position")
    assert type(caught.value) is ProtocolError


@over_protocols
def test_a_reply_of_the_wrong_length_is_retried(protocol: float) -> None:
    facts, bus, virtual, port = facts_bus(protocol, 11)
    empty = facts.codes.encode_status(11, 0, b"")
    virtual.reply_filter = lambda reply: dataclasses.replace(reply, data=empty)
    size = facts.table["present_position"].size
    with pytest.raises(ProtocolError, match=f"expected {size} data bytes, got 0"):
        bus.read(11, facts.table, "present_position")
    assert port.packets == 3


@over_protocols
def test_the_bus_resynchronises_after_a_partial_reply(protocol: float) -> None:
    facts, bus, virtual, port = facts_bus(protocol, 11)
    calls: list[int] = []

    def partial_first(reply: ScheduledReply) -> ScheduledReply:
        calls.append(1)
        return cut(reply, 3) if len(calls) == 1 else reply

    virtual.reply_filter = partial_first
    assert bus.read(11, facts.table, "present_position") == 2048
    assert bus.read(11, facts.table, "model_number") == facts.table.model_number
    assert port.packets == 3 and not virtual.pending()


# -- broadcast, sync write, bulk read, REG_WRITE/ACTION, FACTORY_RESET: both protocols ----------


@over_protocols
def test_broadcast_write_reaches_every_servo_and_is_not_answered(protocol: float) -> None:
    facts, bus, virtual, _ = facts_bus(protocol, 11, 15)
    replies: list[ScheduledReply] = []

    def record(reply: ScheduledReply) -> ScheduledReply:
        replies.append(reply)
        return reply

    virtual.reply_filter = record
    bus.write(BROADCAST_ID, facts.table, "led", 1)
    assert replies == [] and not virtual.pending()
    assert virtual.now < 1e-3  # no packet timeout was waited for
    assert virtual.servo(11).register_value("led") == 1
    assert virtual.servo(15).register_value("led") == 1


@over_protocols
def test_sync_write_sets_every_goal(protocol: float) -> None:
    robot = load_robot(FACTS[protocol].robot)
    virtual = build_kinematic_bus(robot)
    bus = Bus(VirtualPortHandler(virtual), BAUD, protocol=protocol)
    tables = {j.servo_id: control_table(j.model) for j in robot.joints}
    goals = {11: 1000, 12: 1100, 13: 1200, 14: 1300, 15: 1400, 16: 1500}
    assert set(goals) == set(tables)
    bus.sync_write(tables, "goal_position", goals)
    assert not virtual.pending()
    for servo_id, goal in goals.items():
        assert virtual.servo(servo_id).register_value("goal_position") == goal


@over_protocols
def test_bulk_read_of_all_six_nicu_servos(protocol: float) -> None:
    robot = load_robot(FACTS[protocol].robot)
    virtual = build_kinematic_bus(robot)
    port = CountingPort(virtual)
    bus = Bus(port, BAUD, protocol=protocol)
    tables = {j.servo_id: control_table(j.model) for j in robot.joints}
    names = {
        sid: ["present_position", roles_for(t).present_speed, roles_for(t).present_load]
        for sid, t in tables.items()
    }
    values = bus.bulk_read({sid: (table, names[sid]) for sid, table in tables.items()})
    assert port.packets == 1
    assert list(values) == [11, 12, 13, 14, 15, 16]
    for joint in robot.joints:
        _, speed, load = names[joint.servo_id]
        assert values[joint.servo_id] == {
            "present_position": joint.sim_mounting_offset,
            speed: 0,
            load: 0,
        }


@over_protocols
def test_bulk_read_mixed_blocks_and_models(protocol: float) -> None:
    facts, bus, _, _ = facts_bus(protocol, 11, 15)
    big, small = control_table(facts.big), control_table(facts.small)
    voltage = roles_for(small).present_voltage
    values = bus.bulk_read(
        {
            11: (big, ["model_number", "firmware_version"]),
            15: (small, [voltage, "present_temperature"]),
        }
    )
    assert values == {
        11: {"model_number": big.model_number, "firmware_version": 41},
        15: {voltage: 120, "present_temperature": 30},
    }


@over_protocols
def test_bulk_read_with_an_absent_servo_names_it(protocol: float) -> None:
    facts, bus, _, port = facts_bus(protocol, 11, 12)
    with pytest.raises(BusTimeoutError, match="servo 13 at") as caught:
        bus.bulk_read({sid: (facts.table, ["present_position"]) for sid in (11, 13, 12)})
    assert "after 3 tries" in str(caught.value)
    assert port.packets == 3


@over_protocols
def test_bulk_read_retries_a_corrupted_reply(protocol: float) -> None:
    facts, bus, virtual, port = facts_bus(protocol, 11, 12)
    seen: list[int] = []

    def corrupt_second(reply: ScheduledReply) -> ScheduledReply:
        seen.append(reply.servo_id)
        return flipped(reply, -3) if len(seen) == 2 else reply

    virtual.reply_filter = corrupt_second
    values = bus.bulk_read({sid: (facts.table, ["present_position"]) for sid in (11, 12)})
    assert values == {11: {"present_position": 2048}, 12: {"present_position": 2048}}
    assert port.packets == 2


@over_protocols
def test_bulk_read_raises_error_bits(protocol: float) -> None:
    facts, bus, virtual, _ = facts_bus(protocol, 11, 12)
    bus.write(12, facts.table, "torque_enable", 1)
    virtual.servo(12).set_overload(True)
    with pytest.raises(OverloadError) as caught:
        bus.bulk_read({sid: (facts.table, ["present_position"]) for sid in (11, 12)})
    assert caught.value.servo_id == 12


@over_protocols
def test_reg_write_takes_effect_on_action(protocol: float) -> None:
    facts, bus, virtual, _ = facts_bus(protocol, 11, 12)
    table, registered = facts.table, facts.roles.registered
    bus.reg_write(11, table, "goal_position", 3000)
    bus.reg_write(12, table, "goal_position", 1000)
    assert bus.read(11, table, registered) == 1
    assert bus.read(11, table, "goal_position") == 2048
    bus.action()
    assert virtual.servo(11).register_value("goal_position") == 3000
    assert virtual.servo(12).register_value("goal_position") == 1000
    assert bus.read(11, table, registered) == 0


@over_protocols
def test_factory_reset_restores_id_1_at_57600(protocol: float) -> None:
    facts, bus, virtual, _ = facts_bus(protocol, 11)
    bus.write(11, facts.table, "led", 1)
    bus.factory_reset(11)
    assert (virtual.servos[0].servo_id, virtual.servos[0].baudrate) == (1, facts.factory_baud)
    assert bus.ping(11) is None
    bus.set_baudrate(57600)
    assert bus.ping(1) == facts.table.model_number
    with pytest.raises(ValueError):
        bus.factory_reset(BROADCAST_ID)


# -- scan and the pseudo-terminal: both protocols -----------------------------------------------


@over_protocols
def test_scan_finds_each_servo_in_its_own_protocol(protocol: float) -> None:
    robot = load_robot(FACTS[protocol].robot)
    bus = Bus(VirtualPortHandler(build_kinematic_bus(robot)), 57600)
    probes: list[tuple[int, int]] = []
    rates = [57600, 1_000_000]
    hits = scan(bus, range(20), rates, progress=lambda i, b: probes.append((i, b)))
    assert len(probes) == 20 * len(rates) * 2  # both protocols by default
    assert [(h.servo_id, h.baudrate, h.protocol) for h in hits] == [
        (j.servo_id, BAUD, protocol) for j in robot.joints
    ]
    assert [h.model for h in hits] == [j.model for j in robot.joints]
    assert bus.baudrate == 57600  # restored
    only_other = scan(bus, range(20), [BAUD], protocols=[3.0 - protocol])
    assert only_other == []


@over_protocols
def test_the_same_bus_works_over_a_pseudo_terminal(protocol: float) -> None:
    robot = load_robot(FACTS[protocol].robot)
    tables = {j.servo_id: control_table(j.model) for j in robot.joints}
    with PtyServer(build_kinematic_bus(robot), baudrate=BAUD) as server:
        bus = Bus.open(server.path, BAUD, protocol=protocol)
        try:
            assert [bus.ping(sid) for sid in tables] == [t.model_number for t in tables.values()]
            bus.sync_write(tables, "goal_position", dict.fromkeys(tables, 1500))
            values = bus.bulk_read({sid: (t, ["goal_position"]) for sid, t in tables.items()})
            assert values == {sid: {"goal_position": 1500} for sid in tables}
            high = tables[11]["goal_position"].valid_range or (0, 0)
            with pytest.raises(RegisterAccessError):
                bus.write(11, tables[11], "goal_position", high[1] + 1)
            with pytest.raises(BusTimeoutError, match="after 1 try"):
                Bus(bus.port, BAUD, retries=1, protocol=protocol).read(
                    20, tables[11], "present_position"
                )
        finally:
            bus.close()


# -- Protocol 1.0 only --------------------------------------------------------------------------


def test_the_1_0_goal_range_is_one_turn() -> None:
    assert MX64["goal_position"].valid_range == (0, 4095)


def test_sync_write_with_one_table_for_every_servo() -> None:
    virtual = build_kinematic_bus(load_robot("nicu"))
    bus = Bus(VirtualPortHandler(virtual), BAUD)
    goals = {11: 1000, 12: 1100, 13: 1200, 14: 1300, 15: 1400, 16: 1500}
    bus.sync_write(MX64, "goal_position", goals)
    assert not virtual.pending()
    for servo_id, goal in goals.items():
        assert virtual.servo(servo_id).register_value("goal_position") == goal


def test_the_nicu_answers_pings_with_four_mx64_and_two_mx28() -> None:
    tables = [control_table(j.model) for j in load_robot("nicu").joints]
    assert [t.model_number for t in tables] == [310] * 4 + [29] * 2


@pytest.mark.parametrize("error_class", ERROR_CLASSES)
def test_each_error_bit_raises_its_class_and_is_not_retried(
    error_class: type[ServoError],
) -> None:
    bus, virtual, port = make_bus(servo())
    virtual.reply_filter = lambda reply: with_status(reply, error=error_class.bit)
    with pytest.raises(error_class) as caught:
        bus.write(11, MX64, "led", 1)
    assert caught.value.servo_id == 11
    assert caught.value.bits == error_class.bit
    assert "WRITE" in str(caught.value)
    assert port.packets == 1


def test_real_conditions_surface_as_errors() -> None:
    bus, virtual, _ = make_bus(servo())
    servo11 = virtual.servo(11)
    with pytest.raises(RangeError):
        bus.read_block(11, 52, 2)  # a gap in the control table
    bus.write(11, MX64, "cw_angle_limit", 1000)
    with pytest.raises(AngleLimitError):
        bus.write(11, MX64, "goal_position", 500)
    with pytest.raises(InstructionError):
        bus.action(11)  # nothing registered
    servo11.set_temperature(90)
    with pytest.raises(OverheatingError):
        bus.read(11, MX64, "present_temperature")
    servo11.set_temperature(30)
    servo11.set_supply_voltage(5.0)  # below Min Voltage Limit 6 V
    with pytest.raises(InputVoltageError):
        bus.read(11, MX64, "present_voltage")
    servo11.set_supply_voltage(12.0)
    servo11.set_overload(True)
    with pytest.raises(OverloadError):
        bus.read(11, MX64, "present_load")


def test_upstream_group_bulk_read_is_still_broken_on_protocol_1() -> None:
    """dynamixel-sdk 4.1.0: GroupBulkRead.txPacket passes 4 arguments to a 3-argument
    Protocol1PacketHandler.bulkReadTx. When this test fails, upstream fixed it: Bus.bulk_read may
    go back to GroupBulkRead.txRxPacket."""
    virtual = VirtualBus([servo()])
    port = VirtualPortHandler(virtual)
    port.setBaudRate(BAUD)
    group = GroupBulkRead(port, Protocol1PacketHandler())
    assert group.addParam(11, MX64["present_position"].address, 2)
    with pytest.raises(TypeError, match="positional argument"):
        group.txPacket()


# -- Protocol 2.0 only --------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("code", "error_class"),
    [(p2.INSTRUCTION_ERROR, InstructionError), (p2.DATA_LENGTH_ERROR, DataLengthError)],
)
def test_error_codes_from_the_wire_map_to_classes(code: int, error_class: type[Exception]) -> None:
    bus, virtual, _ = make_bus(servo(XM.model), protocol=2.0)
    virtual.reply_filter = lambda reply: with_error(reply, code)
    with pytest.raises(error_class):
        bus.read(11, XM, "present_position")


def test_reboot_brings_ram_back_to_power_on_and_is_protocol_2_only() -> None:
    bus, _, _ = make_bus(servo(XM.model), protocol=2.0)
    bus.write(11, XM, "led", 1)
    bus.reboot(11)
    assert bus.read(11, XM, "led") == 0
    with pytest.raises(ValueError, match=r"Protocol 2\.0"):
        make_bus(servo("MX-64"))[0].reboot(11)


def test_ping_then_read_of_the_model_number_as_on_1_0() -> None:
    bus, _, port = make_bus(servo("XL330-M288", 3), protocol=2.0)
    assert bus.ping(3) == 1200
    assert port.packets == 2  # PING, READ: a servo at Status Return Level 0 is told apart
    assert bus.read_firmware_version(3) == control_table("XL330-M288")["firmware_version"].initial


@pytest.mark.parametrize(
    ("name", "value", "error_class"),
    [
        ("goal_position", 3500, DataLimitError),  # above Max Position Limit 3000
        ("return_delay_time", 0, AccessError),  # EEPROM with torque on
    ],
)
def test_each_error_code_raises_its_class_and_is_not_retried(
    name: str, value: int, error_class: type[Exception]
) -> None:
    bus, _, port = make_bus(servo(XM.model), protocol=2.0)
    bus.write(11, XM, "max_position_limit", 3000)
    bus.write(11, XM, "torque_enable", 1)
    sent = port.packets
    with pytest.raises(error_class) as caught:
        bus.write(11, XM, name, value)
    assert port.packets == sent + 1
    assert "servo 11" in str(caught.value)


def test_a_hardware_alert_is_explained_by_hardware_error_status_until_reboot() -> None:
    bus, virtual, _ = make_bus(servo(XM.model), protocol=2.0)
    driver = servo_driver(bus, 11, "XM430-W350")
    driver.connect()
    driver.torque_on()
    virtual.servo(11).set_overload(True)
    with pytest.raises(OverloadError, match=r"hardware alert \(overload error\).*reboot"):
        bus.bulk_read({11: (XM, ["present_position"])})
    reply = bus.read_status(11, HARDWARE_ERROR_STATUS_ADDRESS, 1)
    assert (reply.error, reply.data) == (p2.ALERT_BIT, b"\x20")
    status = driver.status()
    assert not status.torque_enabled
    assert status.errors == ["hardware alert (overload error)"]
    with pytest.raises(ResultFailError):
        driver.torque_on()
    driver.reboot()
    driver.torque_on()
    assert driver.status().errors == []


def test_group_reads_use_sync_read_when_the_blocks_agree_and_bulk_read_otherwise() -> None:
    bus, virtual, _ = make_bus(servo("MX-64(2.0)", 1), servo("MX-28(2.0)", 2), protocol=2.0)
    instructions: list[int] = []
    write = virtual.write

    def record(data: bytes, baudrate: int) -> None:
        instructions.extend(p.packet.instruction for p in p2.InstructionParser().feed(data))
        write(data, baudrate)

    virtual.write = record  # type: ignore[method-assign]
    mx64, mx28 = control_table("MX-64(2.0)"), control_table("MX-28(2.0)")
    both = bus.bulk_read({1: (mx64, ["present_position"]), 2: (mx28, ["present_position"])})
    assert set(both) == {1, 2} and instructions == [p2.SYNC_READ]
    loads = bus.bulk_read({1: (mx64, ["present_current"]), 2: (mx28, ["present_load", "moving"])})
    assert loads[2]["moving"] == 0 and instructions == [p2.SYNC_READ, p2.BULK_READ]


def test_a_short_status_packet_in_a_sync_read_is_retried_not_an_index_error() -> None:
    """dynamixel-sdk 4.1.0's GroupSyncRead.getData raises IndexError when a servo's status
    carries fewer bytes than asked (an error reply without data). The bus checks each reply's
    length; this test fails once upstream guards getData, so the note can go."""
    servos = [servo(XM.model, servo_id=1), servo(XM.model, servo_id=2)]
    bus, virtual, _ = make_bus(*servos, protocol=2.0)

    def short(reply: ScheduledReply) -> ScheduledReply:
        packet = p2.InstructionParser().feed(reply.data)[0].packet
        return dataclasses.replace(reply, data=p2.encode_status(packet.servo_id, 0, b"\x01"))

    virtual.reply_filter = short
    group = GroupSyncRead(bus.port, Protocol2PacketHandler(), 132, 4)
    for servo_id in (1, 2):
        group.addParam(servo_id)
    group.txRxPacket()
    with pytest.raises(IndexError):
        group.getData(1, 132, 4)
    with pytest.raises(ProtocolError, match="expected 4 data bytes, got 1"):
        bus.bulk_read({1: (XM, ["present_position"]), 2: (XM, ["present_position"])})


class _CapturingPort:
    """Records what a packet handler writes (a port with nothing behind it)."""

    def __init__(self) -> None:
        self.is_using = False
        self.sent = b""

    def clearPort(self) -> None:  # noqa: N802 (SDK API)
        pass

    def writePort(self, packet: list[int]) -> int:  # noqa: N802 (SDK API)
        self.sent += bytes(packet)
        return len(packet)


def test_the_bus_sends_stuffed_packets() -> None:
    port = _CapturingPort()
    StuffingProtocol2PacketHandler().write4ByteTxOnly(port, 1, 20, 0xFFFDFFFF)
    assert port.sent == p2.encode_instruction(1, p2.WRITE, bytes.fromhex("14 00 FF FF FD FF"))


def test_a_homing_offset_that_needs_stuffing_reaches_the_servo() -> None:
    bus, virtual, _ = make_bus(servo(XM.model), protocol=2.0)
    bus.write(11, XM, "homing_offset", -131_073)
    assert virtual.servo(11).register_value("homing_offset") == -131_073
    assert bus.read(11, XM, "homing_offset") == -131_073


def fast_bus(*ids: int) -> tuple[Bus, VirtualBus, list[int]]:
    """A fast-reading bus on XM430s; the instruction codes it sends are recorded."""
    virtual = VirtualBus([servo(XM.model, servo_id=i) for i in ids])
    sent: list[int] = []
    write = virtual.write

    def record(data: bytes, baudrate: int) -> None:
        sent.extend(p.packet.instruction for p in p2.InstructionParser().feed(data))
        write(data, baudrate)

    virtual.write = record  # type: ignore[method-assign]
    return Bus(VirtualPortHandler(virtual), BAUD, protocol=2.0, fast_sync_read=True), virtual, sent


def test_fast_sync_read_gives_the_same_values_in_one_status_packet() -> None:
    bus, _, sent = fast_bus(1, 2, 3)
    bus.sync_write(XM, "goal_position", {1: 1000, 2: 2000, 3: 3000})
    request = {sid: (XM, ["goal_position", "moving"]) for sid in (3, 1, 2)}
    assert bus.bulk_read(request) == {
        3: {"goal_position": 3000, "moving": 0},
        1: {"goal_position": 1000, "moving": 0},
        2: {"goal_position": 2000, "moving": 0},
    }
    assert sent[-1] == p2.FAST_SYNC_READ
    bulk = {1: (XM, ["led"]), 2: (XM, ["goal_position"])}  # blocks differ: BULK_READ
    assert bus.bulk_read(bulk)[2] == {"goal_position": 2000}
    assert sent[-1] == p2.BULK_READ


def test_a_corrupt_fast_reply_is_retried_and_a_missing_servo_named() -> None:
    bus, virtual, _ = fast_bus(1, 2)
    flips = iter([True])

    def corrupt_once(reply: ScheduledReply) -> ScheduledReply:
        if next(flips, False):
            data = bytearray(reply.data)
            data[-1] ^= 0x01
            return dataclasses.replace(reply, data=bytes(data))
        return reply

    virtual.reply_filter = corrupt_once
    assert bus.bulk_read({1: (XM, ["led"]), 2: (XM, ["led"])}) == {1: {"led": 0}, 2: {"led": 0}}
    assert bus.fault_counts["recovered"] == 1
    virtual.reply_filter = None
    with pytest.raises(ProtocolError, match=r"servo 9 .*FAST_SYNC_READ"):
        bus.bulk_read({1: (XM, ["led"]), 9: (XM, ["led"])})  # 9 is absent: a short packet


def test_fast_sync_read_is_protocol_2_only() -> None:
    with pytest.raises(ValueError, match=r"Protocol 2\.0"):
        make_bus(servo("MX-64"), protocol=1.0)[0].__class__(
            VirtualPortHandler(VirtualBus([])), BAUD, fast_sync_read=True
        )


# -- any protocol: ports, locks, codecs ---------------------------------------------------------


def test_scan_rejects_the_broadcast_id() -> None:
    port = VirtualPortHandler(VirtualBus([servo()]))
    bus = Bus(port, BAUD)
    with pytest.raises(ValueError, match=r"0\.\.253"):
        scan(bus, [254], [BAUD])


def test_a_closed_bus_raises_not_connected() -> None:
    bus, _, _ = make_bus(servo())
    bus.close()
    with pytest.raises(NotConnectedError):
        bus.read(11, MX64, "present_position")


def test_missing_device_raises_not_connected() -> None:
    with pytest.raises(NotConnectedError, match="/dev/does-not-exist"):
        Bus.open("/dev/does-not-exist", BAUD)


def test_buses_on_one_port_share_one_lock() -> None:
    port = VirtualPortHandler(VirtualBus([servo()]))
    first, second = Bus(port, BAUD), Bus(port, BAUD)
    assert first._lock is second._lock
    other = Bus(VirtualPortHandler(VirtualBus([servo()])), BAUD)
    assert other._lock is not first._lock


def test_concurrent_transactions_do_not_interleave() -> None:
    bus, _, _ = make_bus(servo("MX-64", 11), servo("MX-28", 15))
    failures: list[BaseException] = []

    def worker(servo_id: int, table_model: str) -> None:
        table = control_table(table_model)
        try:
            for _ in range(200):
                assert bus.read(servo_id, table, "model_number") == table.model_number
        except BaseException as error:  # collected for the main thread
            failures.append(error)

    threads = [
        threading.Thread(target=worker, args=args) for args in [(11, "MX-64"), (15, "MX-28")] * 2
    ]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()
    assert failures == []


@given(st.integers(-24576, 24576))
def test_signed_values_round_trip(value: int) -> None:
    data = encode_value(MX64, "multi_turn_offset", value)
    start = MX64["multi_turn_offset"].address
    decoded = decode_registers(MX64, start, data, ["multi_turn_offset"])
    assert decoded == {"multi_turn_offset": value}


def test_decode_registers_refuses_a_register_outside_the_block() -> None:
    with pytest.raises(ValueError, match="outside the block"):
        decode_registers(MX64, 36, b"\x00\x00", ["present_speed"])


# -- group instructions with each servo's own control table -----------------------------------


def variant(table: ControlTable, model: str, **changes: dict[str, object]) -> ControlTable:
    """``table`` renamed ``model`` with some registers' fields changed (``name={field: value}``)."""
    registers = tuple(
        dataclasses.replace(r, **changes[r.name]) if r.name in changes else r
        for r in table.registers
    )
    return dataclasses.replace(table, model=model, registers=registers)


# goal_position and moving_speed swapped: a model that keeps Goal Position at address 32
SWAPPED = variant(
    MX28, "MX-28 (swapped)", goal_position={"address": 32}, moving_speed={"address": 30}
)


def test_sync_write_with_each_servos_table() -> None:
    bus, virtual, port = make_bus(servo("MX-64", 11), servo("MX-28", 15))
    bus.sync_write({11: MX64, 15: MX28}, "goal_position", {11: 1000, 15: 3000})
    assert port.packets == 1
    assert virtual.servo(11).register_value("goal_position") == 1000
    assert virtual.servo(15).register_value("goal_position") == 3000


def test_sync_write_checks_each_value_against_its_own_model() -> None:
    narrow = variant(MX28, "MX-28 (narrow)", goal_position={"valid_range": (1024, 3072)})
    bus, _, port = make_bus(servo("MX-64", 11), servo("MX-28", 15))
    with pytest.raises(RegisterAccessError, match=r"goal_position = 100 .* on MX-28 \(narrow\)"):
        bus.sync_write({11: MX64, 15: narrow}, "goal_position", {11: 100, 15: 100})
    assert port.packets == 0


def test_sync_write_refuses_models_that_disagree_on_the_address() -> None:
    bus, virtual, port = make_bus(servo("MX-64", 11), servo("MX-28", 15))
    before = virtual.servo(11).register_value("goal_position")
    with pytest.raises(RegisterAccessError) as caught:
        bus.sync_write({11: MX64, 15: SWAPPED}, "goal_position", {11: 1000, 15: 1000})
    message = str(caught.value)
    assert "address 30 (2 bytes) on servo 11 (MX-64)" in message
    assert "address 32 (2 bytes) on servo 15 (MX-28 (swapped))" in message
    assert "nothing was sent" in message
    assert port.packets == 0
    assert virtual.servo(11).register_value("goal_position") == before


def test_sync_write_refuses_models_that_disagree_on_the_size() -> None:
    wide = variant(MX28, "MX-28 (wide)", goal_position={"size": 4})
    with pytest.raises(RegisterAccessError, match="4 bytes"):
        group_register({11: MX64, 15: wide}, "goal_position")


def test_sync_write_needs_a_table_for_every_servo() -> None:
    bus, _, port = make_bus(servo("MX-64", 11), servo("MX-28", 15))
    with pytest.raises(ValueError, match=r"no control table for servo\(s\) \[15\]"):
        bus.sync_write({11: MX64}, "goal_position", {11: 1000, 15: 1000})
    assert port.packets == 0


def test_group_register_of_one_model_or_agreeing_models() -> None:
    assert group_register({11: MX64, 12: MX64}, "goal_position") is MX64["goal_position"]
    assert group_register({11: MX64, 15: MX28}, "torque_enable").address == 24
    with pytest.raises(KeyError, match="current"):
        group_register({11: MX64, 15: MX28}, "current")  # the MX-28 has no Current register
    with pytest.raises(ValueError, match="no servos"):
        group_register({}, "goal_position")


def test_bulk_read_reads_each_servo_at_its_own_tables_addresses() -> None:
    """BULK_READ carries an address per servo: models need not agree, each is read as its own."""
    bus, virtual, _ = make_bus(servo("MX-64", 11), servo("MX-28", 15))
    bus.write(15, MX28, "moving_speed", 321)  # a stock MX-28: its Moving Speed is at address 32
    bus.write(11, MX64, "moving_speed", 123)
    values = bus.bulk_read(
        {11: (MX64, ["moving_speed"]), 15: (SWAPPED, ["goal_position", "moving_speed"])}
    )
    assert values == {
        11: {"moving_speed": 123},
        15: {
            "goal_position": 321,
            "moving_speed": virtual.servo(15).register_value("goal_position"),
        },
    }
