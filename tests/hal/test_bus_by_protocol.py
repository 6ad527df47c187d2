"""hal.bus through the real dynamixel_sdk against the in-process virtual bus: what one protocol
has (1.0's error bits and GroupBulkRead workaround; 2.0's error codes, hardware alert,
SYNC_READ and FAST_SYNC_READ, byte stuffing, REBOOT), and what is the same code on any protocol
(ports, locks, codecs, group registers across models)."""

from __future__ import annotations

import dataclasses
import threading

import pytest
from bus_facts import (
    BAUD,
    ERROR_CLASSES,
    MX28,
    MX64,
    XM,
    make_bus,
    servo,
    with_error,
    with_status,
)
from dynamixel_sdk import (
    GroupBulkRead,
    GroupSyncRead,
    Protocol1PacketHandler,
    Protocol2PacketHandler,
)
from hypothesis import given
from hypothesis import strategies as st

from hal import protocol2 as p2
from hal.bus import Bus
from hal.control_table import ControlTable, control_table
from hal.errors import (
    AccessError,
    AngleLimitError,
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
    ServoError,
)
from hal.registers import decode_registers, encode_value, group_register
from hal.scan import scan
from hal.servos import servo_driver
from hal.virtual import ScheduledReply, VirtualBus
from hal.virtual.port import VirtualPortHandler
from hal.wire import HARDWARE_ERROR_STATUS_ADDRESS, StuffingProtocol2PacketHandler
from nicu_arm.robot_config import load_robot
from nicu_arm.simulator.hardware import build_kinematic_bus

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
