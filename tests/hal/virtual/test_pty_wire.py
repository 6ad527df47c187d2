"""The pty behaves like a wire: the client's line speed decides who answers, and a client that
never reads cannot wedge the bus. Through the real dynamixel_sdk."""

from __future__ import annotations

import time
from collections.abc import Iterator

import pytest
from dynamixel_sdk import COMM_RX_TIMEOUT, COMM_SUCCESS, PacketHandler

from hal.bus import Bus
from hal.control_table import control_table
from hal.ports import open_port
from hal.protocol1 import encode_instruction
from hal.virtual import PtyServer, VirtualBus, VirtualServo
from hal.virtual.pty_server import line_speed
from nicu_arm.cli import main
from nicu_arm.robot_config import load_robot
from nicu_arm.simulator.hardware import build_kinematic_bus

ph = PacketHandler(1.0)


@pytest.fixture
def two_rates() -> Iterator[PtyServer]:
    """Servo 1 at 1 Mbps, servo 2 at 57,600 bps (lockstep)."""
    servos = [
        VirtualServo("MX-64", servo_id=1, baudrate=1_000_000),
        VirtualServo("MX-28", servo_id=2, baudrate=57_600),
    ]
    with PtyServer(VirtualBus(servos)) as server:
        yield server


def test_only_the_servo_at_the_clients_rate_answers(two_rates: PtyServer) -> None:
    fast = open_port(two_rates.path, 1_000_000)
    assert line_speed(fast.ser.fileno()) == 1_000_000
    assert ph.ping(fast, 1)[1] == COMM_SUCCESS
    assert ph.ping(fast, 2)[1] == COMM_RX_TIMEOUT
    fast.closePort()
    slow = open_port(two_rates.path, 57_600)
    assert ph.ping(slow, 2)[1] == COMM_SUCCESS
    assert ph.ping(slow, 1)[1] == COMM_RX_TIMEOUT
    slow.closePort()


def test_a_client_that_never_reads_does_not_wedge_the_bus(two_rates: PtyServer) -> None:
    writer = open_port(two_rates.path, 1_000_000)
    read_50 = encode_instruction(1, 0x02, bytes([0, 50]))
    for _ in range(10_000):  # one in ~14 answered (the servo is deaf while it answers): 39 kB
        writer.writePort(read_50)
    deadline = time.monotonic() + 20
    while two_rates.dropped_bytes == 0 and time.monotonic() < deadline:
        time.sleep(0.05)  # the replies fill the pty, and the rest are lost
    writer.closePort()
    assert two_rates.dropped_bytes > 0
    fresh = open_port(two_rates.path, 1_000_000)  # opening flushes what is left in the pty
    assert ph.ping(fresh, 1) == (310, COMM_SUCCESS, 0)
    fresh.closePort()


@pytest.mark.parametrize(("robot", "protocol"), [("nicu", "1.0"), ("nicu-mx2", "2.0")])
def test_scan_over_the_pty_lists_each_servo_once(
    robot: str, protocol: str, capsys: pytest.CaptureFixture[str]
) -> None:
    with PtyServer(build_kinematic_bus(load_robot(robot))) as server:
        code = main(
            [
                "scan",
                "--port",
                server.path,
                "--ids",
                "11-16",
                "--baud",
                "1000000",
                "57600",
                "115200",
            ]
        )
    out = capsys.readouterr().out
    assert code == 0, out
    rows = [line.split() for line in out.splitlines()[1:]]
    assert sorted(int(row[0]) for row in rows) == [11, 12, 13, 14, 15, 16]
    assert {(row[-2], row[-1]) for row in rows} == {("1000000", protocol)}


def test_configure_from_baud_over_the_pty() -> None:
    """Servos at 57,600 bps are moved to the config's 1 Mbps, then answer only there."""
    robot = load_robot("nicu")
    with PtyServer(build_kinematic_bus(robot)) as server:
        with Bus.open(server.path, 1_000_000) as bus:
            for joint in robot.joints:  # back to the factory rate, 57,600 bps (register 34)
                bus.write(joint.servo_id, control_table(joint.model), "baud_rate", 34)
            assert bus.ping(11) is None
        assert main(["configure", "--port", server.path, "--from-baud", "57600"]) == 0
        with Bus.open(server.path, 1_000_000) as bus:
            assert bus.ping(11) == 310
        with Bus.open(server.path, 57_600) as bus:
            assert bus.ping(11) is None
