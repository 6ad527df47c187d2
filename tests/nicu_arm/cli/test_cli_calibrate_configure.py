"""`nicu-arm calibrate` and `nicu-arm configure` from the command line."""

from __future__ import annotations

from pathlib import Path

import pytest

from hal.bus import Bus
from hal.control_table import control_table
from hal.virtual import VirtualBus
from hal.virtual.port import open_virtual_port
from nicu_arm.calibration import load_calibration
from nicu_arm.cli import main
from nicu_arm.robot_config import load_robot
from nicu_arm.simulator import hardware as simulator_hardware
from nicu_arm.simulator.hardware import VirtualHardware, build_kinematic_bus


@pytest.fixture(autouse=True)
def data_home(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    monkeypatch.setenv("NICU_ARM_HOME", str(tmp_path))
    return tmp_path


@pytest.mark.parametrize(
    ("robot", "limits"),
    [("nicu", "CW/CCW Angle Limits"), ("nicu-mx2", "Min/Max Position Limits"), ("omx", "Min/Max")],
)
def test_sim_calibration_runs_unattended_and_finds_the_offsets(
    robot: str, limits: str, data_home: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    picture = data_home / "zero.png"
    assert main(["calibrate", "--robot", robot, "--backend", "sim", "--render", str(picture)]) == 0
    out = capsys.readouterr().out
    assert "saved" in out and limits in out
    assert picture.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    calibration = load_calibration(data_home / "calibration" / f"{robot}-sim.yaml")
    for joint in load_robot(robot).joints:
        measured = calibration.joint(joint.name)
        assert measured.zero_tick == joint.sim_mounting_offset
        low, high = measured.range
        assert low <= joint.limits[0] and high >= joint.limits[1]


def test_serial_calibration_needs_a_terminal(capsys: pytest.CaptureFixture[str]) -> None:
    code = main(["calibrate", "--backend", "serial", "--port", "/dev/null"])
    assert code == 1
    assert "needs a person at a terminal" in capsys.readouterr().err


@pytest.mark.parametrize(("robot", "servos"), [("nicu", 6), ("nicu-mx2", 6), ("omx", 5)])
def test_configure_writes_and_verifies(
    robot: str, servos: int, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["configure", "--robot", robot, "--port", f"sim:{robot}"]) == 0
    out = capsys.readouterr().out
    assert out.count("verified") == servos
    assert "'temperature_limit': 75" in out
    if load_robot(robot).bus.protocol == 2.0:
        assert "'operating_mode': 3" in out and "'homing_offset': 0" in out
        assert "'profile_velocity'" in out and "'profile_acceleration'" in out


def test_configure_sets_position_mode_on_protocol_2(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    robot = load_robot("omx")
    virtual = build_kinematic_bus(robot)
    client = Bus(open_virtual_port(virtual, robot.bus.baudrate), robot.bus.baudrate, protocol=2.0)
    client.write(12, control_table("XM430-W350"), "operating_mode", 4)
    hardware = VirtualHardware(robot, virtual, virtual.world, robot.urdf_path)
    monkeypatch.setattr(simulator_hardware, "create_simulator", lambda spec: hardware)
    assert main(["configure", "--robot", "omx", "--port", "sim:omx"]) == 0
    assert virtual.servo(12).register_value("operating_mode") == 3


def prepared_bus(robot_name: str, register: str, servo_id: int = 13) -> VirtualBus:
    """The robot's virtual bus with ``register`` set to 1 on one servo, through the real SDK."""
    robot = load_robot(robot_name)
    virtual = build_kinematic_bus(robot)
    port = open_virtual_port(virtual, robot.bus.baudrate)
    client = Bus(port, robot.bus.baudrate, protocol=robot.bus.protocol)
    client.write(servo_id, control_table(robot.joint("shoulder_roll").model), register, 1)
    return virtual


@pytest.mark.parametrize(
    ("robot_name", "register", "message"),
    [
        ("nicu", "torque_enable", "has torque on"),
        ("nicu", "lock", "EEPROM locked"),
        ("nicu-mx2", "torque_enable", "has torque on"),
    ],
)
def test_configure_refuses_and_says_why(
    robot_name: str,
    register: str,
    message: str,
    monkeypatch: pytest.MonkeyPatch,
    capsys: pytest.CaptureFixture[str],
) -> None:
    virtual = prepared_bus(robot_name, register)
    robot = load_robot(robot_name)
    hardware = VirtualHardware(robot, virtual, virtual.world, robot.urdf_path)
    monkeypatch.setattr(simulator_hardware, "create_simulator", lambda spec: hardware)
    assert main(["configure", "--robot", robot_name, "--port", f"sim:{robot_name}"]) == 1
    error = capsys.readouterr().err
    assert "servo 13 (shoulder_roll)" in error and message in error
    assert virtual.servo(13).register_value("temperature_limit") == 80  # factory value kept


def test_terminal_guide_prompts_and_shows_the_live_table() -> None:
    """The real-arm procedure: prompts, a live min/max table, Enter ends each step."""
    import io
    import os

    from nicu_arm.calibration_procedure import JointSpan
    from nicu_arm.cli.calibrate import TerminalGuide

    robot = load_robot("nicu")
    read_end, write_end = os.pipe()
    os.write(write_end, b"\n")  # Enter after placing the zero pose
    source = os.fdopen(read_end, "r")
    out = io.StringIO()
    guide = TerminalGuide(robot, source, out)
    guide.zero_pose()
    assert "zero pose: arm hanging straight down" in out.getvalue()
    calls = []

    def sample() -> dict[str, JointSpan]:
        calls.append(1)
        if len(calls) == 3:
            os.write(write_end, b"\n")  # Enter once the joints went through their ranges
        return {j.name: JointSpan(2000 + len(calls), 1900, 2100 + len(calls)) for j in robot.joints}

    guide.sweep(sample)
    os.close(write_end)
    assert len(calls) >= 3
    assert "move every joint slowly" in out.getvalue()
    assert "shoulder_pitch" in out.getvalue() and "2103" in out.getvalue()
