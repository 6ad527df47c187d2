"""The pty bus keeps the wire's pace: a client's silence passes while it lasts (no catch-up at its
next request), and a flood is taken at the line rate without leaving a backlog to the next
client. Through the real dynamixel_sdk over the pty, on both protocols and in both clock modes.
The figures (latencies after long pauses, flood acceptance times) come from tools/bus_pace.py."""

from __future__ import annotations

import time
from collections.abc import Iterator

import pytest
from dynamixel_sdk import (
    COMM_RX_TIMEOUT,
    COMM_SUCCESS,
    GroupBulkRead,
    GroupSyncRead,
    PacketHandler,
    PortHandler,
)

from hal.ports import open_port
from hal.virtual import PtyServer, VirtualBus
from hal.virtual.kinematic_joint import KinematicWorld
from nicu_arm.robot_config import load_robot
from nicu_arm.simulator.hardware import build_kinematic_bus

BAUD = 1_000_000
SERVO = 11
# robot -> (protocol, Torque Enable, Goal Position and its size, Present Position)
ROBOTS = {"nicu": (1.0, 24, 30, 2, 36), "nicu-mx2": (2.0, 64, 116, 4, 132)}
PAUSE_S = 0.2


@pytest.fixture(params=["nicu", "nicu-mx2"])
def robot(request: pytest.FixtureRequest) -> str:
    return str(request.param)


@pytest.fixture(params=[False, True], ids=["lockstep", "realtime"])
def realtime(request: pytest.FixtureRequest) -> bool:
    return bool(request.param)


@pytest.fixture
def served(robot: str, realtime: bool) -> Iterator[PtyServer]:
    with PtyServer(build_kinematic_bus(load_robot(robot)), BAUD, realtime=realtime) as server:
        yield server


def _handler(robot: str) -> PacketHandler:
    return PacketHandler(ROBOTS[robot][0])


def _world(bus: VirtualBus) -> KinematicWorld:
    assert isinstance(bus.world, KinematicWorld)
    return bus.world


def test_after_a_pause_ping_and_read_are_answered(served: PtyServer, robot: str) -> None:
    handler = _handler(robot)
    port = open_port(served.path, BAUD)
    try:
        assert handler.ping(port, SERVO)[1] == COMM_SUCCESS
        time.sleep(PAUSE_S)
        assert handler.ping(port, SERVO)[1] == COMM_SUCCESS
        data, result, error = handler.readTxRx(port, SERVO, 0, 50)
        assert (len(data), result, error) == (50, COMM_SUCCESS, 0)
    finally:
        port.closePort()


def test_lockstep_silence_passes_while_it_lasts(robot: str) -> None:
    """An arm left moving gets to its goal and a hot servo cools while the client says nothing:
    the simulated clock, the World and the firmware advance without any traffic."""
    protocol, torque_enable, goal, goal_size, _ = ROBOTS[robot]
    handler = PacketHandler(protocol)
    bus = build_kinematic_bus(load_robot(robot))
    with PtyServer(bus, BAUD) as server:
        port = open_port(server.path, BAUD)
        try:
            joint = _world(bus).joints[0]
            start_angle = joint.state().angle
            assert handler.write1ByteTxRx(port, SERVO, torque_enable, 1)[0] == COMM_SUCCESS
            write = handler.write2ByteTxRx if goal_size == 2 else handler.write4ByteTxRx
            assert write(port, SERVO, goal, 2400)[0] == COMM_SUCCESS  # ~30 deg away
            with server.lock:
                hot = bus.servos[0]
                hot.set_temperature(70.0)
                clock = bus.now
            time.sleep(2 * PAUSE_S)
            with server.lock:  # read without letting the bus catch up: it has already
                assert bus.now - clock >= PAUSE_S
                assert joint.state().angle != start_angle
                assert not joint.state().moving
                assert hot.temperature < 70.0
        finally:
            port.closePort()


def _requests(kind: str, robot: str, port: PortHandler) -> bytes:
    """One request of ``kind`` for every servo of ``robot`` (or servo 11 alone), as the SDK
    sends it."""
    handler = _handler(robot)
    ids = [joint.servo_id for joint in load_robot(robot).joints]
    sent: list[bytes] = []
    write = port.writePort
    port.writePort = lambda packet: sent.append(bytes(packet)) or len(packet)
    try:
        if kind == "read":
            handler.readTx(port, SERVO, 0, 50)
        elif kind == "sync_read":
            group = GroupSyncRead(port, handler, 0, 4)
            for servo_id in ids:
                group.addParam(servo_id)
            group.txPacket()
        else:
            bulk = GroupBulkRead(port, handler)
            for servo_id in ids:
                bulk.addParam(servo_id, 0, 4)
            if handler.getProtocolVersion() == 2.0:
                bulk.txPacket()
            else:  # GroupBulkRead.txPacket of dynamixel-sdk 4.1.0 fails on 1.0
                bulk.makeParam()
                handler.bulkReadTx(port, bulk.param, len(bulk.param))
    finally:
        port.writePort = write
        port.is_using = False  # nothing was sent: the port is free for a transaction
    return sent[0]


@pytest.mark.parametrize(
    ("robot", "kind"),
    [
        ("nicu", "read"),
        ("nicu", "bulk_read"),
        ("nicu-mx2", "read"),
        ("nicu-mx2", "sync_read"),
        ("nicu-mx2", "bulk_read"),
    ],
)
def test_a_flood_is_taken_at_once_and_leaves_no_backlog(served: PtyServer, kind: str) -> None:
    """2,000 requests written back to back without reading (old pty server: ~7 s to take them)
    are taken within 2 s; the next client's PING is answered."""
    robot = "nicu" if served.bus.protocol == 1.0 else "nicu-mx2"
    flooder = open_port(served.path, BAUD)
    packet = _requests(kind, robot, flooder)
    start = time.monotonic()
    for _ in range(2000):
        flooder.writePort(packet)
    taken = time.monotonic() - start
    flooder.closePort()
    assert taken < 2.0
    handler = _handler(robot)
    fresh = open_port(served.path, BAUD)
    start = time.monotonic()
    try:
        answered = any(_ping(handler, fresh) for _ in range(10))
    finally:
        fresh.closePort()
    assert answered
    assert time.monotonic() - start < 0.5


def _ping(handler: PacketHandler, port: PortHandler) -> bool:
    """Whether a PING of servo 11 is answered. The flood's last bytes, written after the server
    last read the pty, may cost a PING or two: a timeout, or a stale reply on which the SDK's
    rxPacket raises IndexError (docs/virtual-bus-pace.md, limits)."""
    try:
        return bool(handler.ping(port, SERVO)[1] == COMM_SUCCESS)
    except IndexError:
        return False


def test_after_a_flood_a_client_is_answered_or_times_out_cleanly(robot: str) -> None:
    """A client keeps the port open while another writes 6,000 READ(50) requests on it without
    reading and closes it (or the client floods it itself): every transaction of the first
    client after the flood (the SDK flushes its input before each) is answered with the right
    data or times out as the SDK reports it, never meets a reply to a flood request (wrong data,
    a corrupt packet, an exception inside the SDK); the third on is answered."""
    handler = _handler(robot)
    with PtyServer(build_kinematic_bus(load_robot(robot)), BAUD) as served:
        port = open_port(served.path, BAUD)
        try:
            model, result, _ = handler.ping(port, SERVO)
            assert result == COMM_SUCCESS
            flooder = open_port(served.path, BAUD)
            packet = _requests("read", robot, flooder)
            start = time.monotonic()
            for _ in range(6000):
                flooder.writePort(packet)
            assert time.monotonic() - start < 2.0
            flooder.closePort()
            outcomes = _after_the_flood(handler, port, model)
            assert set(outcomes) <= {"answered", COMM_RX_TIMEOUT}, outcomes
            assert outcomes[2:] == ["answered"] * 4, outcomes
        finally:
            port.closePort()


def test_after_its_own_flood_a_client_is_answered_or_times_out_cleanly(robot: str) -> None:
    """A client that wrote 6,000 READ(50) requests without reading goes on with the same port:
    its transactions after the flood are answered with the right data or time out as the SDK
    reports it, never meet a reply to a flood request; the third on is answered. Lockstep only:
    in realtime a stale reply still reaches the client at times (docs/virtual-bus-pace.md)."""
    handler = _handler(robot)
    served = PtyServer(build_kinematic_bus(load_robot(robot)), BAUD)
    served.start()
    port = open_port(served.path, BAUD)
    try:
        model, result, _ = handler.ping(port, SERVO)
        assert result == COMM_SUCCESS
        packet = _requests("read", robot, port)
        start = time.monotonic()
        for _ in range(6000):
            port.writePort(packet)
        assert time.monotonic() - start < 2.0
        outcomes = _after_the_flood(handler, port, model)
        assert set(outcomes) <= {"answered", COMM_RX_TIMEOUT}, outcomes
        assert outcomes[2:] == ["answered"] * 4, outcomes
    finally:
        port.closePort()
        served.stop()


def _after_the_flood(handler: PacketHandler, port: PortHandler, model: int) -> list[str | int]:
    """Six transactions (PING, READ(50), ...) of servo 11: "answered" for each answered with
    its model number (at address 0), else the SDK's result."""
    outcomes: list[str | int] = []
    for index in range(6):
        if index % 2:
            data, result, _ = handler.readTxRx(port, SERVO, 0, 50)
            right = len(data) == 50 and data[0] | data[1] << 8 == model
        else:
            answer, result, _ = handler.ping(port, SERVO)
            right = answer == model
        outcomes.append("answered" if result == COMM_SUCCESS and right else result)
    return outcomes
