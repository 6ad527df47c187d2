"""The SDK's own Protocol 2.0 calls against the in-process virtual bus (the 2.0 twins of
test_virtual_port_sdk.py): ping and broadcast ping, reads and writes, REG_WRITE/ACTION, reboot,
factory reset, and every group class, the way a third-party 2.0 client uses them."""

from __future__ import annotations

import math

import pytest
from dynamixel_sdk import (
    COMM_RX_TIMEOUT,
    COMM_SUCCESS,
    GroupBulkRead,
    GroupBulkWrite,
    GroupSyncRead,
    GroupSyncWrite,
    PacketHandler,
)

from hal.control_table import control_table
from hal.virtual import KinematicJoint, KinematicWorld, VirtualBus, VirtualServo
from hal.virtual.port import VirtualPortHandler

BAUD = 1_000_000
MODEL = "XM430-W350"
TORQUE_ENABLE, LED, GOAL_POSITION, PROFILE_VELOCITY, PRESENT_POSITION = 64, 65, 116, 112, 132

ph = PacketHandler(2.0)


@pytest.fixture
def port() -> VirtualPortHandler:
    physics = control_table(MODEL).physical
    joints = [KinematicJoint(physics, initial_angle=math.pi) for _ in range(3)]
    servos = [
        VirtualServo(model=MODEL, servo_id=11 + i, baudrate=BAUD, joint=joint)
        for i, joint in enumerate(joints)
    ]
    port = VirtualPortHandler(VirtualBus(servos, KinematicWorld(joints)))
    assert port.openPort() and port.setBaudRate(BAUD)
    return port


def test_ping_and_broadcast_ping(port: VirtualPortHandler) -> None:
    assert ph.ping(port, 11) == (1020, COMM_SUCCESS, 0)
    assert ph.ping(port, 99)[1] == COMM_RX_TIMEOUT
    found, result = ph.broadcastPing(port)
    assert result == COMM_SUCCESS
    assert found == {11: [1020, 45], 12: [1020, 45], 13: [1020, 45]}


def test_read_write_and_the_error_field(port: VirtualPortHandler) -> None:
    assert ph.write4ByteTxRx(port, 12, PROFILE_VELOCITY, 300) == (COMM_SUCCESS, 0)
    assert ph.read4ByteTxRx(port, 12, PROFILE_VELOCITY) == (300, COMM_SUCCESS, 0)
    assert ph.read4ByteTxRx(port, 12, PRESENT_POSITION) == (2048, COMM_SUCCESS, 0)
    assert ph.write4ByteTxRx(port, 11, PRESENT_POSITION, 5) == (COMM_SUCCESS, 7)
    assert "not available to target address" in ph.getRxPacketError(7)  # the access error


def test_goal_position_moves_the_joint(port: VirtualPortHandler) -> None:
    assert ph.write1ByteTxRx(port, 11, TORQUE_ENABLE, 1) == (COMM_SUCCESS, 0)
    assert ph.write4ByteTxRx(port, 11, GOAL_POSITION, 3000) == (COMM_SUCCESS, 0)
    port.bus.wait(1.0)
    assert ph.read4ByteTxRx(port, 11, PRESENT_POSITION) == (3000, COMM_SUCCESS, 0)


def test_reg_write_action_and_reboot(port: VirtualPortHandler) -> None:
    for servo_id in (11, 12):
        assert ph.regWriteTxRx(port, servo_id, LED, 1, [1]) == (COMM_SUCCESS, 0)
    assert ph.read1ByteTxRx(port, 11, LED) == (0, COMM_SUCCESS, 0)
    assert ph.action(port, 254) == COMM_SUCCESS
    assert [ph.read1ByteTxRx(port, i, LED)[0] for i in (11, 12)] == [1, 1]
    assert ph.reboot(port, 11) == (COMM_SUCCESS, 0)
    assert ph.read1ByteTxRx(port, 11, LED) == (0, COMM_SUCCESS, 0)  # RAM back to power-on


def test_factory_reset_keeping_id_and_baud(port: VirtualPortHandler) -> None:
    assert ph.write1ByteTxRx(port, 13, 9, 0) == (COMM_SUCCESS, 0)  # Return Delay Time
    assert ph.factoryReset(port, 13, 0x02) == (COMM_SUCCESS, 0)
    assert ph.read1ByteTxRx(port, 13, 9) == (250, COMM_SUCCESS, 0)


def test_group_sync_write_and_sync_read(port: VirtualPortHandler) -> None:
    write = GroupSyncWrite(port, ph, PROFILE_VELOCITY, 4)
    for servo_id, speed in ((11, 100), (12, 200), (13, 300)):
        assert write.addParam(servo_id, speed.to_bytes(4, "little"))
    assert write.txPacket() == COMM_SUCCESS
    read = GroupSyncRead(port, ph, PROFILE_VELOCITY, 4)
    for servo_id in (13, 11, 12):
        assert read.addParam(servo_id)
    assert read.txRxPacket() == COMM_SUCCESS
    assert [read.getData(i, PROFILE_VELOCITY, 4) for i in (11, 12, 13)] == [100, 200, 300]


def test_group_bulk_write_and_bulk_read(port: VirtualPortHandler) -> None:
    write = GroupBulkWrite(port, ph)
    assert write.addParam(12, LED, 1, [1])
    assert write.addParam(13, PROFILE_VELOCITY, 4, list((77).to_bytes(4, "little")))
    assert write.txPacket() == COMM_SUCCESS
    read = GroupBulkRead(port, ph)
    assert read.addParam(13, PROFILE_VELOCITY, 4)
    assert read.addParam(12, LED, 1)
    assert read.addParam(11, 0, 2)
    assert read.txRxPacket() == COMM_SUCCESS  # works on 2.0, unlike on 1.0 with 4.1.0
    assert read.getData(13, PROFILE_VELOCITY, 4) == 77
    assert read.getData(12, LED, 1) == 1
    assert read.getData(11, 0, 2) == 1020


def test_group_fast_sync_read(port: VirtualPortHandler) -> None:
    write = GroupSyncWrite(port, ph, PROFILE_VELOCITY, 4)
    for servo_id, speed in ((11, 100), (12, 200), (13, 300)):
        assert write.addParam(servo_id, speed.to_bytes(4, "little"))
    assert write.txPacket() == COMM_SUCCESS
    read = GroupSyncRead(port, ph, PROFILE_VELOCITY, 4)
    for servo_id in (13, 11, 12):
        assert read.addParam(servo_id)
    assert read.fastSyncRead() == COMM_SUCCESS
    assert [read.getData(i, PROFILE_VELOCITY, 4) for i in (11, 12, 13)] == [100, 200, 300]
