"""The real dynamixel_sdk client of each protocol against virtual servos through
VirtualPortHandler, the way a third-party client uses it: the same calls on Protocol 1.0 and 2.0,
then what one protocol has (1.0's broken GroupBulkRead; 2.0's broadcast ping, reboot, factory
reset levels and every group class)."""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Callable
from typing import Any

import pytest
from dynamixel_sdk import (
    COMM_RX_CORRUPT,
    COMM_RX_TIMEOUT,
    COMM_SUCCESS,
    GroupBulkRead,
    GroupBulkWrite,
    GroupSyncRead,
    GroupSyncWrite,
    PacketHandler,
)
from protocols import PROTOCOLS

from hal.control_table import control_table
from hal.errors import NotConnectedError
from hal.ports import open_port
from hal.register_roles import roles_for
from hal.virtual import KinematicJoint, KinematicWorld, ScheduledReply, VirtualBus, VirtualServo
from hal.virtual.port import VirtualPortHandler, open_virtual_port

BAUD = 1_000_000


def _bulk_read_1(port: VirtualPortHandler, group: GroupBulkRead) -> int:
    """GroupBulkRead.txRxPacket without the 4.1.0 bug: send with the 3-argument bulkReadTx."""
    group.makeParam()
    result: int = group.ph.bulkReadTx(port, group.param, 3 * len(group.data_dict))
    if result != COMM_SUCCESS:
        return result
    rx: int = group.rxPacket()
    return rx


def _bulk_read_2(port: VirtualPortHandler, group: GroupBulkRead) -> int:
    result: int = group.txRxPacket()  # works on 2.0, unlike on 1.0 with 4.1.0
    return result


@dataclasses.dataclass(frozen=True)
class Sdk:
    """One protocol's SDK client, the model it talks to, and what that model answers."""

    model: str
    bulk_read: Callable[[VirtualPortHandler, GroupBulkRead], int]
    out_of_range_error: int
    """The error a write to a read-only register gets: range bit (1.0), access error (2.0)."""
    out_of_range_words: str
    """Words of the SDK's description of that error."""

    @property
    def ph(self) -> Any:
        return PacketHandler(control_table(self.model).protocol)

    @property
    def model_number(self) -> int:
        return control_table(self.model).model_number

    def address(self, name: str) -> int:
        return control_table(self.model)[name].address

    @property
    def speed_cap(self) -> tuple[int, int]:
        """Address and size of the speed cap: Moving Speed (1.0) or Profile Velocity (2.0)."""
        register = control_table(self.model)[roles_for(control_table(self.model)).speed_cap]
        return register.address, register.size


SDKS = {
    1.0: Sdk("MX-64", _bulk_read_1, 0x08, "range"),
    2.0: Sdk("XM430-W350", _bulk_read_2, 7, "not available to target address"),
}


def read(sdk: Sdk, port: VirtualPortHandler, servo_id: int, address: int, size: int) -> Any:
    return getattr(sdk.ph, f"read{size}ByteTxRx")(port, servo_id, address)


def write(
    sdk: Sdk, port: VirtualPortHandler, servo_id: int, address: int, size: int, v: int
) -> Any:
    return getattr(sdk.ph, f"write{size}ByteTxRx")(port, servo_id, address, v)


def virtual_bus(model: str) -> VirtualBus:
    """Three ``model`` servos, IDs 11 to 13, on kinematic joints at pi rad (tick 2048)."""
    physics = control_table(model).physical
    joints = [KinematicJoint(physics, initial_angle=math.pi) for _ in range(3)]
    servos = [
        VirtualServo(model=model, servo_id=11 + i, baudrate=BAUD, joint=joint)
        for i, joint in enumerate(joints)
    ]
    return VirtualBus(servos, KinematicWorld(joints))


@pytest.fixture(params=PROTOCOLS)
def sdk(request: pytest.FixtureRequest) -> Sdk:
    return SDKS[request.param]


@pytest.fixture
def bus(sdk: Sdk) -> VirtualBus:
    return virtual_bus(sdk.model)


@pytest.fixture
def port(bus: VirtualBus) -> VirtualPortHandler:
    port = VirtualPortHandler(bus)
    assert port.openPort()
    assert port.setBaudRate(BAUD)
    return port


# -- the same calls on both protocols ---------------------------------------------------------


def test_ping_returns_the_model_number(sdk: Sdk, port: VirtualPortHandler) -> None:
    assert sdk.ph.ping(port, 11) == (sdk.model_number, COMM_SUCCESS, 0)
    assert sdk.ph.ping(port, 99)[1] == COMM_RX_TIMEOUT


def test_read_and_write_one_byte_and_the_speed_cap(sdk: Sdk, port: VirtualPortHandler) -> None:
    led, present_position = sdk.address("led"), sdk.address("present_position")
    speed_cap, size = sdk.speed_cap
    assert sdk.ph.write1ByteTxRx(port, 12, led, 1) == (COMM_SUCCESS, 0)
    assert sdk.ph.read1ByteTxRx(port, 12, led) == (1, COMM_SUCCESS, 0)
    for value in (513, 300):
        assert write(sdk, port, 12, speed_cap, size, value) == (COMM_SUCCESS, 0)
        assert read(sdk, port, 12, speed_cap, size) == (value, COMM_SUCCESS, 0)
    size = control_table(sdk.model)["present_position"].size
    assert read(sdk, port, 12, present_position, size) == (2048, COMM_SUCCESS, 0)


def test_write_errors_reach_the_client(sdk: Sdk, port: VirtualPortHandler) -> None:
    present_position = control_table(sdk.model)["present_position"]
    answer = write(sdk, port, 11, present_position.address, present_position.size, 5)
    assert answer == (COMM_SUCCESS, sdk.out_of_range_error)
    assert sdk.out_of_range_words in sdk.ph.getRxPacketError(sdk.out_of_range_error)


def test_goal_position_moves_the_joint(sdk: Sdk, port: VirtualPortHandler) -> None:
    table = control_table(sdk.model)
    goal, present = table["goal_position"], table["present_position"]
    assert sdk.ph.write1ByteTxRx(port, 11, sdk.address("torque_enable"), 1) == (COMM_SUCCESS, 0)
    assert write(sdk, port, 11, goal.address, goal.size, 3000) == (COMM_SUCCESS, 0)
    port.bus.wait(1.0)
    assert read(sdk, port, 11, present.address, present.size) == (3000, COMM_SUCCESS, 0)


def test_reg_write_and_action(sdk: Sdk, port: VirtualPortHandler) -> None:
    led = sdk.address("led")
    for servo_id in (11, 12):
        assert sdk.ph.regWriteTxRx(port, servo_id, led, 1, [1]) == (COMM_SUCCESS, 0)
    assert sdk.ph.read1ByteTxRx(port, 11, led) == (0, COMM_SUCCESS, 0)
    assert sdk.ph.action(port, 254) == COMM_SUCCESS
    assert sdk.ph.read1ByteTxRx(port, 11, led) == (1, COMM_SUCCESS, 0)
    assert sdk.ph.read1ByteTxRx(port, 12, led) == (1, COMM_SUCCESS, 0)


def test_sync_write(sdk: Sdk, port: VirtualPortHandler) -> None:
    speed_cap, size = sdk.speed_cap
    group = GroupSyncWrite(port, sdk.ph, speed_cap, size)
    for servo_id, speed in ((11, 100), (12, 200), (13, 300)):
        assert group.addParam(servo_id, speed.to_bytes(size, "little"))
    assert group.txPacket() == COMM_SUCCESS
    speeds = [read(sdk, port, servo_id, speed_cap, size)[0] for servo_id in (11, 12, 13)]
    assert speeds == [100, 200, 300]


def test_bulk_read(sdk: Sdk, port: VirtualPortHandler) -> None:
    led = sdk.address("led")
    present = control_table(sdk.model)["present_position"]
    assert sdk.ph.write1ByteTxRx(port, 12, led, 1) == (COMM_SUCCESS, 0)
    group = GroupBulkRead(port, sdk.ph)
    assert group.addParam(13, present.address, present.size)
    assert group.addParam(12, led, 1)
    assert group.addParam(11, 0, 2)
    assert sdk.bulk_read(port, group) == COMM_SUCCESS
    assert group.getData(13, present.address, present.size) == 2048
    assert group.getData(12, led, 1) == 1
    assert group.getData(11, 0, 2) == sdk.model_number


def test_corrupted_reply_is_detected(sdk: Sdk, port: VirtualPortHandler) -> None:
    def corrupt(reply: ScheduledReply) -> ScheduledReply:
        data = bytearray(reply.data)
        data[-2] ^= 0x01  # the checksum's byte before it (1.0) or the CRC's low byte (2.0)
        return dataclasses.replace(reply, data=bytes(data))

    present = control_table(sdk.model)["present_position"]
    port.bus.reply_filter = corrupt
    _, result, _ = read(sdk, port, 11, present.address, present.size)
    assert result == COMM_RX_CORRUPT


def test_dropped_and_late_replies_time_out(sdk: Sdk, port: VirtualPortHandler) -> None:
    led = sdk.address("led")
    port.bus.reply_filter = lambda reply: None
    assert sdk.ph.read1ByteTxRx(port, 11, led)[1] == COMM_RX_TIMEOUT
    port.bus.reply_filter = lambda reply: dataclasses.replace(reply, start=reply.start + 0.1)
    assert sdk.ph.read1ByteTxRx(port, 11, led)[1] == COMM_RX_TIMEOUT
    port.bus.wait(0.2)  # the late reply arrives now; the next transaction clears it first
    port.bus.reply_filter = None
    assert sdk.ph.read1ByteTxRx(port, 11, led) == (0, COMM_SUCCESS, 0)


def test_baud_mismatch_is_silent(sdk: Sdk, port: VirtualPortHandler) -> None:
    assert port.setBaudRate(57_600)
    assert sdk.ph.ping(port, 11)[1] == COMM_RX_TIMEOUT


def test_open_port_virtual_and_missing_device(sdk: Sdk, bus: VirtualBus) -> None:
    port = open_virtual_port(bus, BAUD)
    assert isinstance(port, VirtualPortHandler)
    assert sdk.ph.ping(port, 13)[0] == sdk.model_number
    with pytest.raises(NotConnectedError, match="no serial device"):
        open_port("/dev/ttyNOSUCHDEVICE0", BAUD)
    with pytest.raises(NotConnectedError, match="bps"):
        open_port("/dev/ttyNOSUCHDEVICE0", 250_000)


# -- Protocol 1.0 only ------------------------------------------------------------------------

P1 = SDKS[1.0]
P1_PRESENT_POSITION = P1.address("present_position")


def test_absent_servo_times_out_in_simulated_time() -> None:
    port = VirtualPortHandler(virtual_bus(P1.model))
    assert port.openPort() and port.setBaudRate(BAUD)
    started, simulated = time.perf_counter(), port.bus.now
    _, result, _ = P1.ph.ping(port, 99)
    assert result == COMM_RX_TIMEOUT
    assert port.bus.now - simulated == pytest.approx(0.034, abs=0.002)  # 2 x 16 ms + 2 ms
    assert time.perf_counter() - started < 0.02


def test_upstream_group_bulk_read_still_broken_on_protocol_1() -> None:
    """dynamixel-sdk 4.1.0 passes 4 arguments to Protocol1PacketHandler.bulkReadTx.

    When this test fails, upstream fixed it: use group.txRxPacket() again.
    """
    bus = VirtualBus([VirtualServo("MX-28", servo_id=1, baudrate=BAUD)])
    port = VirtualPortHandler(bus)
    port.openPort()
    group = GroupBulkRead(port, P1.ph)
    group.addParam(1, P1_PRESENT_POSITION, 2)
    with pytest.raises(TypeError):
        group.txRxPacket()


# -- Protocol 2.0 only ------------------------------------------------------------------------

P2 = SDKS[2.0]
LED, PROFILE_VELOCITY = P2.address("led"), P2.address("profile_velocity")
RETURN_DELAY_TIME = P2.address("return_delay_time")


@pytest.fixture
def port_2() -> VirtualPortHandler:
    port = VirtualPortHandler(virtual_bus(P2.model))
    assert port.openPort() and port.setBaudRate(BAUD)
    return port


def test_broadcast_ping(port_2: VirtualPortHandler) -> None:
    found, result = P2.ph.broadcastPing(port_2)
    assert result == COMM_SUCCESS
    assert found == {11: [1020, 45], 12: [1020, 45], 13: [1020, 45]}


def test_reboot_brings_ram_back_to_power_on(port_2: VirtualPortHandler) -> None:
    assert P2.ph.write1ByteTxRx(port_2, 11, LED, 1) == (COMM_SUCCESS, 0)
    assert P2.ph.reboot(port_2, 11) == (COMM_SUCCESS, 0)
    assert P2.ph.read1ByteTxRx(port_2, 11, LED) == (0, COMM_SUCCESS, 0)


def test_factory_reset_keeping_id_and_baud(port_2: VirtualPortHandler) -> None:
    assert P2.ph.write1ByteTxRx(port_2, 13, RETURN_DELAY_TIME, 0) == (COMM_SUCCESS, 0)
    assert P2.ph.factoryReset(port_2, 13, 0x02) == (COMM_SUCCESS, 0)
    assert P2.ph.read1ByteTxRx(port_2, 13, RETURN_DELAY_TIME) == (250, COMM_SUCCESS, 0)


@pytest.mark.parametrize("read_with", ["txRxPacket", "fastSyncRead"])
def test_group_sync_write_and_sync_read(port_2: VirtualPortHandler, read_with: str) -> None:
    """SYNC_READ, and FAST_SYNC_READ (one status packet for all), after a SYNC_WRITE."""
    write = GroupSyncWrite(port_2, P2.ph, PROFILE_VELOCITY, 4)
    for servo_id, speed in ((11, 100), (12, 200), (13, 300)):
        assert write.addParam(servo_id, speed.to_bytes(4, "little"))
    assert write.txPacket() == COMM_SUCCESS
    read = GroupSyncRead(port_2, P2.ph, PROFILE_VELOCITY, 4)
    for servo_id in (13, 11, 12):
        assert read.addParam(servo_id)
    assert getattr(read, read_with)() == COMM_SUCCESS
    assert [read.getData(i, PROFILE_VELOCITY, 4) for i in (11, 12, 13)] == [100, 200, 300]


def test_group_bulk_write_and_bulk_read(port_2: VirtualPortHandler) -> None:
    write = GroupBulkWrite(port_2, P2.ph)
    assert write.addParam(12, LED, 1, [1])
    assert write.addParam(13, PROFILE_VELOCITY, 4, list((77).to_bytes(4, "little")))
    assert write.txPacket() == COMM_SUCCESS
    read = GroupBulkRead(port_2, P2.ph)
    assert read.addParam(13, PROFILE_VELOCITY, 4)
    assert read.addParam(12, LED, 1)
    assert read.addParam(11, 0, 2)
    assert read.txRxPacket() == COMM_SUCCESS  # works on 2.0, unlike on 1.0 with 4.1.0
    assert read.getData(13, PROFILE_VELOCITY, 4) == 77
    assert read.getData(12, LED, 1) == 1
    assert read.getData(11, 0, 2) == 1020
