"""hal.bus through the real dynamixel_sdk against the in-process virtual bus (simulated time): the
same behaviour checked on Protocol 1.0 and 2.0 by one test over :data:`~bus_facts.FACTS`
(test_bus_by_protocol.py has what one protocol has, and what is the same code on any)."""

from __future__ import annotations

import dataclasses
import time

import pytest
from bus_facts import (
    BAUD,
    FACTS,
    CountingPort,
    cut,
    facts_bus,
    flipped,
)
from protocols import over_protocols

from hal.bus import BROADCAST_ID, Bus
from hal.control_table import control_table
from hal.errors import (
    BusTimeoutError,
    ChecksumError,
    OverloadError,
    ProtocolError,
    RegisterAccessError,
)
from hal.register_roles import roles_for
from hal.scan import scan
from hal.virtual import PtyServer, ScheduledReply
from hal.virtual.port import VirtualPortHandler
from nicu_arm.robot_config import load_robot
from nicu_arm.simulator.hardware import build_kinematic_bus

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
