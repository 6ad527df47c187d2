"""hal.bus on Protocol 2.0 through the real dynamixel_sdk against the virtual bus: the 2.0 twins
of test_bus.py (the same behaviour through 2.0 packets where the semantics exist), the error
field, the hardware alert, group reads by SYNC_READ, and the SDK workarounds."""

from __future__ import annotations

import dataclasses

import pytest
from dynamixel_sdk import GroupSyncRead, Protocol2PacketHandler

from hal import protocol2 as p2
from hal.bus import BROADCAST_ID, Bus
from hal.control_table import control_table
from hal.errors import (
    AccessError,
    BusTimeoutError,
    ChecksumError,
    DataLengthError,
    DataLimitError,
    InstructionError,
    OverloadError,
    ProtocolError,
    RegisterAccessError,
    ResultFailError,
)
from hal.scan import scan
from hal.servos import servo_driver
from hal.virtual import PtyServer, ScheduledReply, VirtualBus, VirtualServo
from hal.virtual.port import VirtualPortHandler
from hal.wire import HARDWARE_ERROR_STATUS_ADDRESS, StuffingProtocol2PacketHandler
from nicu_arm.robot_config import load_robot
from nicu_arm.simulator.hardware import build_kinematic_bus

BAUD = 1_000_000
MODELS = {1.0: ("MX-64", "MX-28"), 2.0: ("MX-64(2.0)", "MX-28(2.0)")}
XM = control_table("XM430-W350")
BOTH = pytest.mark.parametrize("protocol", [1.0, 2.0])


class CountingPort(VirtualPortHandler):
    """A virtual port that counts the instruction packets written to it."""

    def __init__(self, bus: VirtualBus) -> None:
        super().__init__(bus)
        self.packets = 0

    def writePort(self, packet: bytes | list[int]) -> int:  # noqa: N802 (SDK name)
        self.packets += 1
        return super().writePort(packet)


def make_bus(
    *servos: VirtualServo, retries: int = 3, protocol: float = 2.0
) -> tuple[Bus, VirtualBus, CountingPort]:
    virtual = VirtualBus(list(servos))
    port = CountingPort(virtual)
    return Bus(port, BAUD, retries=retries, protocol=protocol), virtual, port


def servo(model: str = "XM430-W350", servo_id: int = 11) -> VirtualServo:
    return VirtualServo(model, servo_id=servo_id, baudrate=BAUD, overrides={"return_delay_time": 0})


def with_error(reply: ScheduledReply, error: int) -> ScheduledReply:
    """A copy of a 2.0 status packet with another error field (CRC recomputed)."""
    packet = p2.InstructionParser().feed(reply.data)[0].packet
    data = p2.encode_status(packet.servo_id, error, packet.params[1:])
    return dataclasses.replace(reply, data=data)


# -- the same behaviour on both protocols -------------------------------------------------------


@BOTH
def test_ping_read_write_and_sync_write_by_register_name(protocol: float) -> None:
    big, small = MODELS[protocol]
    bus, _, _ = make_bus(servo(big, 11), servo(small, 15), protocol=protocol)
    tables = {11: control_table(big), 15: control_table(small)}
    assert [bus.ping(11), bus.ping(15)] == [tables[11].model_number, tables[15].model_number]
    assert bus.ping(20) is None
    bus.write(11, tables[11], "led", 1)
    assert bus.read(11, tables[11], "led") == 1
    bus.sync_write(tables, "goal_position", {11: 1500, 15: 2500})
    values = bus.bulk_read({sid: (t, ["goal_position", "led"]) for sid, t in tables.items()})
    assert values == {11: {"goal_position": 1500, "led": 1}, 15: {"goal_position": 2500, "led": 0}}


@BOTH
@pytest.mark.parametrize("retries", [1, 3])
def test_retries_are_bounded(protocol: float, retries: int) -> None:
    big, _ = MODELS[protocol]
    bus, _, port = make_bus(servo(big), retries=retries, protocol=protocol)
    with pytest.raises(BusTimeoutError, match=f"after {retries} tr"):
        bus.read(20, control_table(big), "present_position")
    assert port.packets == retries


@BOTH
def test_invalid_writes_are_refused_before_sending(protocol: float) -> None:
    big, _ = MODELS[protocol]
    bus, _, port = make_bus(servo(big), protocol=protocol)
    with pytest.raises(RegisterAccessError, match="read-only"):
        bus.write(11, control_table(big), "present_position", 0)
    assert port.packets == 0


@BOTH
def test_a_corrupted_reply_is_detected_and_retried(protocol: float) -> None:
    big, _ = MODELS[protocol]
    bus, virtual, port = make_bus(servo(big), protocol=protocol)
    seen: list[ScheduledReply] = []

    def corrupt_first(reply: ScheduledReply) -> ScheduledReply:
        seen.append(reply)
        if len(seen) > 1:
            return reply
        data = bytearray(reply.data)
        data[-3] ^= 0x01
        return dataclasses.replace(reply, data=bytes(data))

    virtual.reply_filter = corrupt_first
    assert bus.read(11, control_table(big), "model_number") == control_table(big).model_number
    assert len(seen) == 2 and port.packets == 2 and bus.fault_counts["recovered"] == 1


@BOTH
def test_scan_finds_each_servo_in_its_own_protocol(protocol: float) -> None:
    robot = load_robot("nicu" if protocol == 1.0 else "nicu-mx2")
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


@BOTH
def test_the_same_bus_works_over_a_pseudo_terminal(protocol: float) -> None:
    robot = load_robot("nicu" if protocol == 1.0 else "nicu-mx2")
    tables = {j.servo_id: control_table(j.model) for j in robot.joints}
    with PtyServer(build_kinematic_bus(robot), baudrate=BAUD) as server:
        bus = Bus.open(server.path, BAUD, protocol=protocol)
        try:
            assert [bus.ping(sid) for sid in tables] == [t.model_number for t in tables.values()]
            bus.sync_write(tables, "goal_position", dict.fromkeys(tables, 1500))
            values = bus.bulk_read({sid: (t, ["goal_position"]) for sid, t in tables.items()})
            assert values == {sid: {"goal_position": 1500} for sid in tables}
            with pytest.raises(BusTimeoutError, match="after 1 try"):
                Bus(bus.port, BAUD, retries=1, protocol=protocol).read(
                    20, tables[11], "present_position"
                )
        finally:
            bus.close()


# -- Protocol 2.0 only ----------------------------------------------------------------------------


def test_ping_then_read_of_the_model_number_as_on_1_0() -> None:
    bus, _, port = make_bus(servo("XL330-M288", 3))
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
    bus, _, port = make_bus(servo())
    bus.write(11, XM, "max_position_limit", 3000)
    bus.write(11, XM, "torque_enable", 1)
    sent = port.packets
    with pytest.raises(error_class) as caught:
        bus.write(11, XM, name, value)
    assert port.packets == sent + 1
    assert "servo 11" in str(caught.value)


@pytest.mark.parametrize(
    ("code", "error_class"),
    [(p2.INSTRUCTION_ERROR, InstructionError), (p2.DATA_LENGTH_ERROR, DataLengthError)],
)
def test_error_codes_from_the_wire_map_to_classes(code: int, error_class: type[Exception]) -> None:
    bus, virtual, _ = make_bus(servo())
    virtual.reply_filter = lambda reply: with_error(reply, code)
    with pytest.raises(error_class):
        bus.read(11, XM, "present_position")


def test_a_hardware_alert_is_explained_by_hardware_error_status_until_reboot() -> None:
    bus, virtual, _ = make_bus(servo())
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
    bus, virtual, _ = make_bus(servo("MX-64(2.0)", 1), servo("MX-28(2.0)", 2))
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
    servos = [servo(servo_id=1), servo(servo_id=2)]
    bus, virtual, _ = make_bus(*servos)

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
    bus, virtual, _ = make_bus(servo())
    bus.write(11, XM, "homing_offset", -131_073)
    assert virtual.servo(11).register_value("homing_offset") == -131_073
    assert bus.read(11, XM, "homing_offset") == -131_073


def test_reboot_and_factory_reset() -> None:
    bus, virtual, _ = make_bus(servo())
    bus.write(11, XM, "led", 1)
    bus.reboot(11)
    assert bus.read(11, XM, "led") == 0
    bus.factory_reset(11)
    assert (virtual.servos[0].servo_id, virtual.servos[0].baudrate) == (1, 57_600)
    with pytest.raises(ValueError, match=r"Protocol 2\.0"):
        make_bus(servo("MX-64"), protocol=1.0)[0].reboot(11)


def test_broadcast_writes_are_not_answered() -> None:
    bus, virtual, _ = make_bus(servo(servo_id=1), servo(servo_id=2))
    bus.write(BROADCAST_ID, XM, "led", 1)
    assert not virtual.pending()
    assert [s.register_value("led") for s in virtual.servos] == [1, 1]


def test_a_bad_crc_in_a_reply_is_a_checksum_error() -> None:
    bus, virtual, _ = make_bus(servo())

    def flip_crc(reply: ScheduledReply) -> ScheduledReply:
        data = bytearray(reply.data)
        data[-1] ^= 0x01
        return dataclasses.replace(reply, data=bytes(data))

    virtual.reply_filter = flip_crc
    with pytest.raises(ChecksumError, match="checksum mismatch"):
        bus.read(11, XM, "present_position")


# -- FAST_SYNC_READ (opt-in) --------------------------------------------------------------------


def fast_bus(*ids: int) -> tuple[Bus, VirtualBus, list[int]]:
    """A fast-reading bus on XM430s; the instruction codes it sends are recorded."""
    virtual = VirtualBus([servo(servo_id=i) for i in ids])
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
