"""The real dynamixel_sdk over a pseudo-terminal served by PtyServer, as with a USB adapter."""

from __future__ import annotations

import os
import stat
from collections.abc import Iterator

import pytest
from dynamixel_sdk import COMM_SUCCESS, GroupBulkRead, PacketHandler, PortHandler

from hal.ports import open_port
from hal.virtual import PtyServer, VirtualBus, VirtualServo

BAUD = 1_000_000
LED, PRESENT_POSITION = 25, 36
ph = PacketHandler(1.0)


@pytest.fixture(params=[False, True], ids=["lockstep", "realtime"])
def server(request: pytest.FixtureRequest) -> Iterator[PtyServer]:
    servos = [VirtualServo("MX-64", servo_id=1, baudrate=BAUD),
              VirtualServo("MX-28", servo_id=2, baudrate=BAUD)]
    with PtyServer(VirtualBus(servos), baudrate=BAUD, realtime=request.param) as server:
        yield server


@pytest.fixture
def port(server: PtyServer) -> Iterator[PortHandler]:
    port = open_port(server.path, BAUD)
    yield port
    port.closePort()


def test_pty_is_private(server: PtyServer) -> None:
    assert stat.S_IMODE(os.stat(server.path).st_mode) == 0o600


def test_ping(port: PortHandler) -> None:
    assert ph.ping(port, 1) == (310, COMM_SUCCESS, 0)
    assert ph.ping(port, 2) == (29, COMM_SUCCESS, 0)


def test_write_then_read(port: PortHandler) -> None:
    assert ph.write1ByteTxRx(port, 2, LED, 1) == (COMM_SUCCESS, 0)
    assert ph.read1ByteTxRx(port, 2, LED) == (1, COMM_SUCCESS, 0)


def test_bulk_read(port: PortHandler) -> None:
    group = GroupBulkRead(port, ph)
    group.addParam(2, 0, 2)
    group.addParam(1, PRESENT_POSITION, 2)
    group.makeParam()
    assert ph.bulkReadTx(port, group.param, 6) == COMM_SUCCESS
    assert group.rxPacket() == COMM_SUCCESS
    assert group.getData(2, 0, 2) == 29
    assert group.getData(1, PRESENT_POSITION, 2) == 2048


def test_path_needs_start() -> None:
    server = PtyServer(VirtualBus([]))
    with pytest.raises(RuntimeError, match="start"):
        _ = server.path
