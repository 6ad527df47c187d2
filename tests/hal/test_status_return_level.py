"""Status Return Level 0 and 1 on the real SDK: writes unanswered at 1, reads impossible at 0,
and `configure` brings every servo back to 2. In-process and over the pty."""

from __future__ import annotations

import pytest

from hal.bus import Bus
from hal.control_table import control_table
from hal.errors import BusTimeoutError, StatusReturnLevelError
from hal.servos import servo_driver
from hal.virtual import PtyServer, VirtualBus, VirtualServo
from hal.virtual.port import open_virtual_port
from nicu_arm.cli import main
from nicu_arm.robot_config import load_robot
from nicu_arm.simulator.hardware import build_kinematic_bus

BAUD = 1_000_000


MODEL = {1.0: "MX-64", 2.0: "MX-64(2.0)"}
BOTH = pytest.mark.parametrize("protocol", [1.0, 2.0])


def _bus(level: int, protocol: float = 1.0) -> tuple[Bus, VirtualBus]:
    servo = VirtualServo(MODEL[protocol], 1, BAUD, overrides={"status_return_level": level})
    virtual = VirtualBus([servo])
    return Bus(open_virtual_port(virtual, BAUD), BAUD, retries=1, protocol=protocol), virtual


@BOTH
def test_level_1_writes_go_out_without_waiting_once_the_driver_knows(protocol: float) -> None:
    bus, virtual = _bus(1, protocol)
    with pytest.raises(BusTimeoutError):  # the bus still expects a reply to a write
        bus.write(1, control_table(MODEL[protocol]), "led", 1)
    servo = servo_driver(bus, 1, MODEL[protocol])
    servo.connect()  # reads the level: writes are now sent without waiting
    before = virtual.now
    servo.write("goal_position", 1000)
    assert virtual.now - before < 0.001  # no packet timeout waited out
    assert virtual.servo(1).register_value("goal_position") == 1000
    assert servo.read("goal_position") == 1000  # READ is still answered at level 1


@BOTH
def test_level_0_says_that_nothing_can_be_read(protocol: float) -> None:
    bus, _ = _bus(0, protocol)
    with pytest.raises(StatusReturnLevelError, match="Status Return Level is 0"):
        servo_driver(bus, 1, MODEL[protocol]).connect()


@pytest.mark.parametrize("level", [0, 1])
@pytest.mark.parametrize("name", ["nicu", "nicu-mx2"])
def test_configure_over_the_pty_sets_level_2(
    name: str, level: int, capsys: pytest.CaptureFixture[str]
) -> None:
    robot = load_robot(name)
    protocol = robot.bus.protocol
    with PtyServer(build_kinematic_bus(robot)) as server:
        with Bus.open(server.path, BAUD, protocol=protocol) as bus:
            for joint in robot.joints:
                bus.write(joint.servo_id, control_table(joint.model), "status_return_level", level)
        code = main(["status", "--port", server.path, "--robot", name])
        out = capsys.readouterr().out
        if level == 0:  # nothing can be read: status says so and what to run
            assert code == 1 and out.count("Status Return Level 0") == len(robot.joints)
            assert "nicu-arm configure" in out
        else:  # reads are answered at level 1
            assert code == 0
        assert main(["configure", "--port", server.path, "--robot", name]) == 0
        assert capsys.readouterr().out.count("'status_return_level': 2") == len(robot.joints)
        assert main(["status", "--port", server.path, "--robot", name]) == 0
        with Bus.open(server.path, BAUD, protocol=protocol) as bus:
            table = control_table(robot.joints[0].model)
            assert bus.read(11, table, "status_return_level") == 2
