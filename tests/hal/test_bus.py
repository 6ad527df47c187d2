"""hal.bus through the real dynamixel_sdk against the in-process virtual bus (simulated time)."""

from __future__ import annotations

import dataclasses
import threading
import time

import pytest
from dynamixel_sdk import GroupBulkRead, Protocol1PacketHandler
from hypothesis import given
from hypothesis import strategies as st

from hal.bus import BROADCAST_ID, Bus
from hal.control_table import ControlTable, control_table
from hal.errors import (
    AngleLimitError,
    BusTimeoutError,
    ChecksumError,
    InputVoltageError,
    InstructionError,
    NotConnectedError,
    OverheatingError,
    OverloadError,
    ProtocolError,
    RangeError,
    RegisterAccessError,
    ServoChecksumError,
    ServoError,
)
from hal.registers import decode_registers, encode_value, group_register
from hal.scan import scan
from hal.virtual import PtyServer, ScheduledReply, VirtualBus, VirtualServo, checksum
from hal.virtual.port import VirtualPortHandler
from nicu_arm.robot_config import load_robot
from nicu_arm.simulator.hardware import build_kinematic_bus

MX64 = control_table("MX-64")
MX28 = control_table("MX-28")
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


class CountingPort(VirtualPortHandler):
    """A virtual port that counts the instruction packets written to it."""

    def __init__(self, bus: VirtualBus) -> None:
        super().__init__(bus)
        self.packets = 0

    def writePort(self, packet: bytes | list[int]) -> int:  # noqa: N802 (SDK name)
        self.packets += 1
        return super().writePort(packet)


def make_bus(*servos: VirtualServo, retries: int = 3) -> tuple[Bus, VirtualBus, CountingPort]:
    virtual = VirtualBus(list(servos))
    port = CountingPort(virtual)
    return Bus(port, BAUD, retries=retries), virtual, port


def servo(model: str = "MX-64", servo_id: int = 11) -> VirtualServo:
    return VirtualServo(model, servo_id=servo_id, baudrate=BAUD, overrides={"return_delay_time": 0})


def with_status(
    reply: ScheduledReply, error: int | None = None, flip: int | None = None, cut: int | None = None
) -> ScheduledReply:
    """A copy of ``reply`` with another error byte, a flipped byte or only its first bytes."""
    data = bytearray(reply.data)
    if error is not None:
        data[4] = error
        data[-1] = checksum(bytes(data[2:-1]))
    if flip is not None:
        data[flip] ^= 0x01
    if cut is not None:
        data = data[:cut]
    return dataclasses.replace(reply, data=bytes(data))


# -- ping, read, write ------------------------------------------------------------------------


def test_ping_returns_the_model_number() -> None:
    bus, _, _ = make_bus(servo("MX-64", 11), servo("MX-28", 15))
    assert bus.ping(11) == 310
    assert bus.ping(15) == 29


def test_absent_servo_times_out_fast_in_simulated_time() -> None:
    bus, virtual, port = make_bus(servo())
    start = time.perf_counter()
    assert bus.ping(20) is None
    with pytest.raises(BusTimeoutError) as caught:
        bus.read(20, MX64, "present_position")
    assert time.perf_counter() - start < 1.0
    assert virtual.now < 0.5  # six SDK packet timeouts of ~34 ms of simulated time
    message = str(caught.value)
    assert "servo 20 at 1000000 bps on virtual after 3 tries" in message
    assert "check the servo's ID, its baud rate" in message
    assert "nicu-arm" not in message  # the HAL names no command; the application adds hints
    assert isinstance(caught.value, TimeoutError)
    assert port.packets == 6  # 3 PINGs, 3 READs


@pytest.mark.parametrize("retries", [1, 2, 5])
def test_retries_are_bounded(retries: int) -> None:
    bus, _, port = make_bus(servo(), retries=retries)
    with pytest.raises(BusTimeoutError, match=f"after {retries} tr"):
        bus.read(20, MX64, "present_position")
    assert port.packets == retries


def test_read_and_write_by_register_name() -> None:
    bus, virtual, _ = make_bus(servo())
    bus.write(11, MX64, "goal_position", 1234)
    bus.write(11, MX64, "led", 1)
    assert bus.read(11, MX64, "goal_position") == 1234
    assert virtual.servo(11).register_value("led") == 1
    assert bus.read(11, MX64, "model_number") == 310


def test_signed_registers_are_twos_complement_on_the_wire() -> None:
    bus, virtual, _ = make_bus(servo())
    bus.write(11, MX64, "multi_turn_offset", -100)
    register = MX64["multi_turn_offset"]
    raw = virtual.servo(11).memory[register.address : register.end]
    assert raw == (-100).to_bytes(2, "little", signed=True)
    assert bus.read(11, MX64, "multi_turn_offset") == -100


def test_read_registers_reads_one_block() -> None:
    bus, _, port = make_bus(servo())
    values = bus.read_registers(
        11, MX64, ["present_position", "present_speed", "present_voltage", "present_temperature"]
    )
    assert values == {
        "present_position": 2048,
        "present_speed": 0,
        "present_voltage": 120,
        "present_temperature": 30,
    }
    assert port.packets == 1


@pytest.mark.parametrize(
    ("name", "value", "problem"),
    [
        ("goal_position", 4096, "outside its valid range 0..4095"),
        ("goal_position", -1, "outside its valid range"),
        ("torque_enable", 2, "outside its valid range 0..1"),
        ("present_position", 100, "read-only"),
        ("model_number", 29, "read-only"),
    ],
)
def test_invalid_writes_are_refused_before_sending(name: str, value: int, problem: str) -> None:
    bus, virtual, port = make_bus(servo())
    with pytest.raises(RegisterAccessError, match=problem) as caught:
        bus.write(11, MX64, name, value)
    assert isinstance(caught.value, ValueError)
    with pytest.raises(RegisterAccessError):
        bus.sync_write(MX64, name, {11: value})
    with pytest.raises(RegisterAccessError):
        bus.reg_write(11, MX64, name, value)
    assert port.packets == 0 and virtual.now == 0.0


def test_non_integer_values_are_refused() -> None:
    bus, _, port = make_bus(servo())
    with pytest.raises(TypeError):
        bus.write(11, MX64, "goal_position", 12.5)  # type: ignore[arg-type]
    assert port.packets == 0


# -- error bits -------------------------------------------------------------------------------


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


def test_ping_reports_a_present_servo_despite_error_bits() -> None:
    bus, virtual, _ = make_bus(servo())
    virtual.servo(11).set_temperature(90)
    assert bus.ping(11) == 310


# -- corrupted replies ------------------------------------------------------------------------


def test_a_corrupted_reply_is_detected_and_retried() -> None:
    bus, virtual, port = make_bus(servo())
    seen: list[ScheduledReply] = []

    def corrupt_first(reply: ScheduledReply) -> ScheduledReply:
        seen.append(reply)
        return with_status(reply, flip=5) if len(seen) == 1 else reply

    virtual.reply_filter = corrupt_first
    assert bus.read(11, MX64, "present_position") == 2048
    assert len(seen) == 2 and port.packets == 2


def test_persistently_corrupt_replies_raise_checksum_error() -> None:
    bus, virtual, port = make_bus(servo())
    virtual.reply_filter = lambda reply: with_status(reply, flip=6)
    with pytest.raises(ChecksumError, match="checksum mismatch") as caught:
        bus.read(11, MX64, "present_position")
    assert "servo 11" in str(caught.value) and "after 3 tries" in str(caught.value)
    assert port.packets == 3


def test_a_truncated_reply_is_a_protocol_error_not_a_checksum_error() -> None:
    bus, virtual, _ = make_bus(servo())
    virtual.reply_filter = lambda reply: with_status(reply, cut=6)
    with pytest.raises(ProtocolError) as caught:
        bus.read(11, MX64, "present_position")
    assert type(caught.value) is ProtocolError


def test_a_reply_of_the_wrong_length_is_retried() -> None:
    bus, virtual, port = make_bus(servo())
    virtual.reply_filter = lambda reply: dataclasses.replace(
        reply, data=bytes([0xFF, 0xFF, 11, 2, 0, checksum(bytes([11, 2, 0]))])
    )
    with pytest.raises(ProtocolError, match="expected 2 data bytes, got 0"):
        bus.read(11, MX64, "present_position")
    assert port.packets == 3


def test_the_bus_resynchronises_after_a_partial_reply() -> None:
    bus, virtual, port = make_bus(servo())
    calls: list[int] = []

    def partial_first(reply: ScheduledReply) -> ScheduledReply:
        calls.append(1)
        return with_status(reply, cut=3) if len(calls) == 1 else reply

    virtual.reply_filter = partial_first
    assert bus.read(11, MX64, "present_position") == 2048
    assert bus.read(11, MX64, "model_number") == 310
    assert port.packets == 3 and not virtual.pending()


# -- broadcast, sync write, bulk read, REG_WRITE/ACTION, FACTORY_RESET -------------------------


def test_broadcast_write_reaches_every_servo_and_is_not_answered() -> None:
    bus, virtual, _ = make_bus(servo("MX-64", 11), servo("MX-28", 15))
    replies: list[ScheduledReply] = []

    def record(reply: ScheduledReply) -> ScheduledReply:
        replies.append(reply)
        return reply

    virtual.reply_filter = record
    bus.write(BROADCAST_ID, MX64, "led", 1)
    assert replies == [] and not virtual.pending()
    assert virtual.now < 1e-3  # no packet timeout was waited for
    assert virtual.servo(11).register_value("led") == 1
    assert virtual.servo(15).register_value("led") == 1


def test_sync_write_sets_every_goal() -> None:
    virtual = build_kinematic_bus(load_robot("nicu"))
    bus = Bus(VirtualPortHandler(virtual), BAUD)
    goals = {11: 1000, 12: 1100, 13: 1200, 14: 1300, 15: 1400, 16: 1500}
    bus.sync_write(MX64, "goal_position", goals)
    assert not virtual.pending()
    for servo_id, goal in goals.items():
        assert virtual.servo(servo_id).register_value("goal_position") == goal


def test_bulk_read_of_all_six_nicu_servos() -> None:
    robot = load_robot("nicu")
    virtual = build_kinematic_bus(robot)
    port = CountingPort(virtual)
    bus = Bus(port, BAUD)
    tables = {j.servo_id: control_table(j.model) for j in robot.joints}
    values = bus.bulk_read(
        {
            sid: (table, ["present_position", "present_speed", "present_load"])
            for sid, table in tables.items()
        }
    )
    assert port.packets == 1
    assert list(values) == [11, 12, 13, 14, 15, 16]
    for joint in robot.joints:
        assert values[joint.servo_id] == {
            "present_position": joint.sim_mounting_offset,
            "present_speed": 0,
            "present_load": 0,
        }


def test_bulk_read_mixed_blocks_and_models() -> None:
    bus, _, _ = make_bus(servo("MX-64", 11), servo("MX-28", 15))
    values = bus.bulk_read(
        {
            11: (MX64, ["model_number", "firmware_version"]),
            15: (MX28, ["present_voltage", "present_temperature"]),
        }
    )
    assert values == {
        11: {"model_number": 310, "firmware_version": 41},
        15: {"present_voltage": 120, "present_temperature": 30},
    }


def test_bulk_read_with_an_absent_servo_names_it() -> None:
    bus, _, port = make_bus(servo("MX-64", 11), servo("MX-64", 12))
    with pytest.raises(BusTimeoutError, match="servo 13 at") as caught:
        bus.bulk_read({sid: (MX64, ["present_position"]) for sid in (11, 13, 12)})
    assert "after 3 tries" in str(caught.value)
    assert port.packets == 3


def test_bulk_read_retries_a_corrupted_reply() -> None:
    bus, virtual, port = make_bus(servo("MX-64", 11), servo("MX-64", 12))
    seen: list[int] = []

    def corrupt_second(reply: ScheduledReply) -> ScheduledReply:
        seen.append(reply.servo_id)
        return with_status(reply, flip=5) if len(seen) == 2 else reply

    virtual.reply_filter = corrupt_second
    values = bus.bulk_read({sid: (MX64, ["present_position"]) for sid in (11, 12)})
    assert values == {11: {"present_position": 2048}, 12: {"present_position": 2048}}
    assert port.packets == 2


def test_bulk_read_raises_error_bits() -> None:
    bus, virtual, _ = make_bus(servo("MX-64", 11), servo("MX-64", 12))
    virtual.servo(12).set_overload(True)
    with pytest.raises(OverloadError) as caught:
        bus.bulk_read({sid: (MX64, ["present_position"]) for sid in (11, 12)})
    assert caught.value.servo_id == 12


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


def test_reg_write_takes_effect_on_action() -> None:
    bus, virtual, _ = make_bus(servo("MX-64", 11), servo("MX-64", 12))
    bus.reg_write(11, MX64, "goal_position", 3000)
    bus.reg_write(12, MX64, "goal_position", 1000)
    assert bus.read(11, MX64, "registered") == 1
    assert bus.read(11, MX64, "goal_position") == 2048
    bus.action()
    assert virtual.servo(11).register_value("goal_position") == 3000
    assert virtual.servo(12).register_value("goal_position") == 1000
    assert bus.read(11, MX64, "registered") == 0


def test_factory_reset_restores_id_1_at_57600() -> None:
    bus, _, _ = make_bus(servo("MX-64", 11))
    bus.write(11, MX64, "led", 1)
    bus.factory_reset(11)
    assert bus.ping(11) is None
    bus.set_baudrate(57600)
    assert bus.ping(1) == 310
    with pytest.raises(ValueError):
        bus.factory_reset(BROADCAST_ID)


# -- scan -------------------------------------------------------------------------------------


def test_scan_rejects_the_broadcast_id() -> None:
    port = VirtualPortHandler(VirtualBus([servo()]))
    bus = Bus(port, BAUD)
    with pytest.raises(ValueError, match=r"0\.\.253"):
        scan(bus, [254], [BAUD])


# -- port handling and thread safety ----------------------------------------------------------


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


# -- codec helpers ----------------------------------------------------------------------------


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


# -- over a pseudo-terminal, with the SDK's own serial PortHandler ------------------------------


def test_the_same_bus_works_over_a_pseudo_terminal() -> None:
    robot = load_robot("nicu")
    tables = {j.servo_id: control_table(j.model) for j in robot.joints}
    with PtyServer(build_kinematic_bus(robot), baudrate=BAUD) as server:
        bus = Bus.open(server.path, BAUD)
        try:
            assert [bus.ping(sid) for sid in tables] == [310] * 4 + [29] * 2
            bus.sync_write(MX64, "goal_position", dict.fromkeys(tables, 1500))
            values = bus.bulk_read({sid: (t, ["goal_position"]) for sid, t in tables.items()})
            assert values == {sid: {"goal_position": 1500} for sid in tables}
            with pytest.raises(RegisterAccessError):
                bus.write(11, MX64, "goal_position", 5000)
            with pytest.raises(BusTimeoutError, match="after 1 try"):
                Bus(bus.port, BAUD, retries=1).read(20, MX64, "present_position")
        finally:
            bus.close()
